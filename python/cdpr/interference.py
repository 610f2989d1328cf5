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
    "write_stl",
]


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
