"""Interference: cables against cables, the platform body and obstacles (the core's checks).

``robot.interference(q, obstacles=..., margin=...)`` checks one pose; ``interference_free`` and
``clearance`` check (N, dof) batches in parallel; ``interference_free(path, continuous=True)``
finds the first contact along a path. Shapes: :class:`Box`, :class:`Sphere`, :class:`Cylinder`,
:class:`Mesh` (``Mesh.from_stl``) and, for the platform body, :class:`ConvexHull`. Obstacle files
(TOML ``[[obstacles]]`` tables) load with :func:`read_obstacles`. See docs/guide.md.
"""

from __future__ import annotations

import numpy as np

from ._core import Box, ConvexHull, Cylinder, InterferenceResult, Mesh, PathInterference, Sphere, read_obstacles

__all__ = [
    "Box",
    "Sphere",
    "Cylinder",
    "Mesh",
    "ConvexHull",
    "InterferenceResult",
    "PathInterference",
    "read_obstacles",
    "numpy_min_span_distance",
    "write_stl",
]


def numpy_min_span_distance(frame: np.ndarray, platform: np.ndarray, radii_sum: np.ndarray) -> np.ndarray:
    """Vectorised NumPy reference of the cable–cable check, for benchmarks: the smallest
    (distance − allowed) over all cable pairs, per pose. ``frame``/``platform``: (N, n, 3)
    span end points; ``radii_sum``: (n, n) allowed distances. The same closed-form clamped
    segment distance as the core, written over arrays."""
    n = frame.shape[1]
    i, j = np.triu_indices(n, 1)
    p1, q1, p2, q2 = frame[:, i], platform[:, i], frame[:, j], platform[:, j]
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...k,...k", d1, d1)
    e = np.einsum("...k,...k", d2, d2)
    f = np.einsum("...k,...k", d2, r)
    c = np.einsum("...k,...k", d1, r)
    b = np.einsum("...k,...k", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 0, np.clip((b * f - c * e) / denom, 0, 1), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
        t = np.clip(t, 0, 1)
    gap = r + d1 * s[..., None] - d2 * t[..., None]
    d = np.sqrt(np.einsum("...k,...k", gap, gap))
    return (d - radii_sum[i, j]).min(axis=1)


def write_stl(path, vertices, triangles, *, binary: bool = True, name: str = "cdpr") -> None:
    """Writes a triangle mesh as a binary (default) or ASCII STL file."""
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    corners = v[t]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    if binary:
        record = np.zeros(len(t), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
        record["n"] = normals
        record["v"] = corners
        with open(path, "wb") as fh:
            fh.write(name.encode()[:80].ljust(80, b" "))
            fh.write(np.uint32(len(t)).tobytes())
            fh.write(record.tobytes())
    else:
        lines = [f"solid {name}"]
        for nrm, tri in zip(normals, corners):
            lines.append(f"  facet normal {nrm[0]:.9g} {nrm[1]:.9g} {nrm[2]:.9g}")
            lines.append("    outer loop")
            lines.extend(f"      vertex {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}" for p in tri)
            lines.append("    endloop")
            lines.append("  endfacet")
        lines.append(f"endsolid {name}")
        with open(path, "w") as fh:
            fh.write("\n".join(lines) + "\n")
