"""Interference: cables against cables, the platform body and obstacles (the core's checks).

``robot.interference(q, obstacles=..., margin=...)`` checks one pose; ``interference_free`` and
``clearance`` check (N, dof) batches in parallel; ``path_interference(path)``
finds the first contact along a path. Shapes: :class:`Box`, :class:`Sphere`, :class:`Cylinder`,
:class:`Mesh` (``Mesh.from_stl``) and, for the platform body, :class:`ConvexHull`. Obstacle files
(TOML ``[[obstacles]]`` tables) load with :func:`read_obstacles`. See docs/guide.md.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidInputError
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


# -- drawings ------------------------------------------------------------------------------------

def _box_mesh(size, centre, rotation):
    half = np.asarray(size, float) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return corners @ np.asarray(rotation).T + np.asarray(centre, float), faces


def _cylinder_mesh(c, k=24):
    axis = np.asarray(c.axis, float) / np.linalg.norm(c.axis)
    u = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    ring = c.radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))
    bottom = c.centre - axis * c.height / 2 + ring
    top = c.centre + axis * c.height / 2 + ring
    vertices = np.vstack([bottom, top])
    faces = [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    faces += [list(range(k)), list(range(k, 2 * k))]
    return vertices, faces


def _sphere_mesh(s, k=12):
    th, ph = np.meshgrid(np.linspace(0, np.pi, k), np.linspace(0, 2 * np.pi, 2 * k), indexing="ij")
    pts = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
    vertices = s.centre + s.radius * pts
    m = 2 * k
    faces = [[i * m + j, i * m + (j + 1) % m, (i + 1) * m + (j + 1) % m, (i + 1) * m + j]
             for i in range(k - 1) for j in range(m)]
    return vertices, faces


def obstacle_polygons(obstacle):
    """Polygons (a list of (k, 3) arrays) that draw an obstacle."""
    if isinstance(obstacle, Box):
        v, f = _box_mesh(obstacle.size, obstacle.centre, obstacle.rotation)
    elif isinstance(obstacle, Cylinder):
        v, f = _cylinder_mesh(obstacle)
    elif isinstance(obstacle, Sphere):
        v, f = _sphere_mesh(obstacle)
    elif isinstance(obstacle, Mesh):
        v, f = obstacle.vertices, obstacle.triangles.tolist()
    else:
        raise InvalidInputError(f"obstacles: expected a cdpr.Box, Sphere, Cylinder or Mesh, got {obstacle!r}")
    return [v[list(face)] for face in f]


def _as_obstacle_list(obstacles):
    if obstacles is None:
        return []
    if isinstance(obstacles, (str, bytes)) or hasattr(obstacles, "__fspath__"):
        return read_obstacles(obstacles)
    return list(obstacles)


def draw_layer(ax, robot, pose, *, model="pulley", obstacles=None, margin=0.0, scale=1.0, rotation=None):
    """Adds the platform body, the obstacles and, at ``pose``, the interfering cables (red) to a
    :func:`cdpr.plot.robot` axes. Returns the pose's InterferenceResult."""
    obstacles = _as_obstacle_list(obstacles)
    res = robot.interference(pose, model=model, obstacles=obstacles, margin=margin)
    ik = robot.inverse_kinematics(pose, model=model)
    bad = set(res.cable_pairs.ravel().tolist()) | set(res.platform.tolist()) | set(res.obstacles[:, 0].tolist())
    planar = robot.is_planar
    for k, i in enumerate(sorted(bad)):
        a, e = ik.frame_exits[i] * scale, ik.platform_exits[i] * scale
        ax.plot(*np.c_[a, e], color="tab:red", lw=2.2, label="interfering cables" if k == 0 else None)
    mesh = robot._platform_body_mesh()
    d = 2 if planar else 3
    if mesh is not None:
        vertices, faces = mesh
        world = (np.asarray(pose[:d]) if planar else np.asarray(pose[:3])) * 1.0
        rot = rotation if rotation is not None else np.eye(3)
        pts = (vertices[:, :d] @ rot[:d, :d].T + world) * scale
        if planar:
            from .plot import _hull

            hull = _hull(pts)
            ax.fill(*hull.T, color="tab:green", alpha=0.3, ec="tab:green", label="platform body")
        else:
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            ax.add_collection3d(Poly3DCollection([pts[f] for f in faces], facecolor="tab:green", alpha=0.25,
                                                 edgecolor="darkgreen", lw=0.5, label="platform body"), autolim=False)
    if obstacles and not planar:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        for k, obstacle in enumerate(obstacles):
            polys = [p * scale for p in obstacle_polygons(obstacle)]
            ax.add_collection3d(Poly3DCollection(polys, facecolor="0.55", alpha=0.35, edgecolor="0.35", lw=0.2,
                                                 label="obstacles" if k == 0 else None), autolim=False)
    elif obstacles:
        for k, obstacle in enumerate(obstacles):
            for p in obstacle_polygons(obstacle):
                ax.fill(*(p[:, :2] * scale).T, color="0.6", alpha=0.3, label="obstacles" if k == 0 else None)
    return res


def plot_usable(robot, result, *, title: str = "", obstacles=None):
    """A slice per criterion and the usable workspace (the intersection) highlighted: rows are a
    horizontal slice at the home height and a vertical x–z slice through y = 0 (planar: one row,
    the plane). Areas/volumes in the titles."""
    from .plot import _pyplot

    plt = _pyplot()
    if result.criteria is None:
        raise InvalidInputError("result: expected a grid(..., criteria=...) result")
    names = list(result.criteria) + ["usable"]
    masks = dict(result.criteria, usable=result.feasible)
    volumes = result.volumes()
    planar = robot.is_planar
    rows = 1 if planar else 2
    fig, axes = plt.subplots(rows, len(names), figsize=(4.2 * len(names), 3.8 * rows + 0.6),
                             layout="constrained", squeeze=False)
    unit = "m²" if planar else "m³"
    colours = {"wrench": "tab:blue", "interference": "tab:purple", "usable": "tab:green"}
    ax_ = result.axes
    home = robot.home if robot.home is not None else np.zeros(robot.dof)
    if not planar:
        kz = int(np.argmin(np.abs(ax_[2] - home[2])))
        ky = int(np.argmin(np.abs(ax_[1] - 0.0)))
    for c, name in enumerate(names):
        mask = masks[name]
        slices = [(mask, ax_[0], ax_[1], "x [m]", "y [m] (up)" if planar else "y [m]")] if planar else [
            (mask[:, :, kz], ax_[0], ax_[1], "x [m]", "y [m]"),
            (mask[:, ky, :], ax_[0], ax_[2], "x [m]", "z [m] (up)")]
        for r, (m, u, v, xl, yl) in enumerate(slices):
            ax = axes[r, c]
            colour = colours.get(name, "tab:gray")
            ax.pcolormesh(u, v, m.T.astype(float), cmap=plt.matplotlib.colors.ListedColormap(["white", colour]),
                          vmin=0, vmax=1, shading="nearest", alpha=0.9 if name == "usable" else 0.55)
            ax.plot(*robot.frame_anchors[:, [0, 1] if (planar or r == 0) else [0, 2]].T, "ks", ms=4)
            ax.set_aspect("equal")
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            where = "" if planar else (f" (z = {ax_[2][kz]:.2f} m)" if r == 0 else f" (y = {ax_[1][ky]:.2f} m)")
            label = {"wrench": "wrench-feasible", "interference": "interference-free",
                     "usable": "usable (all criteria)"}.get(name, name)
            ax.set_title(f"{label}{where}\n{volumes[name]:.3g} {unit}", fontsize=9)
            if obstacles is not None and not planar:
                for obstacle in _as_obstacle_list(obstacles):
                    for p in obstacle_polygons(obstacle):
                        q = p[:, [0, 1]] if r == 0 else p[:, [0, 2]]
                        ax.fill(*q.T, color="0.3", alpha=0.06, lw=0)
    fig.suptitle(title or f"{robot.name or robot.motion}: usable workspace = "
                 + " ∩ ".join(n for n in names if n != "usable"), fontsize=11)
    return fig


# -- benchmark ------------------------------------------------------------------------------------

def bench_poses(robot, count: int, seed: int = 0) -> np.ndarray:
    """(count, dof) poses about the robot's home: ±0.3 of the frame's half-size in position,
    ±0.3 rad in each rotation, the same for every run of a seed."""
    rng = np.random.default_rng(seed)
    home = np.zeros(robot.dof) if robot.home is None else np.asarray(robot.home)
    d = 2 if robot.is_planar else 3
    half = 0.5 * (robot.frame_anchors.max(axis=0) - robot.frame_anchors.min(axis=0))
    poses = np.tile(home, (count, 1))
    poses[:, :d] += rng.uniform(-0.3, 0.3, (count, d)) * half
    poses[:, d:] += rng.uniform(-0.3, 0.3, (count, robot.dof - d))
    return poses


def numpy_spans(robot, poses: np.ndarray):
    """Point-model span end points (N, n, 3) of spatial poses, in NumPy (R = Rz·Ry·Rx)."""
    from .plot import _rotation

    frame = np.broadcast_to(robot.frame_anchors, (len(poses), *robot.frame_anchors.shape))
    rot = np.stack([_rotation(robot, q) for q in poses]) if robot.dof > 3 else None
    b = robot.platform_anchors
    platform = poses[:, None, :3] + (b @ rot.transpose(0, 2, 1) if rot is not None else b)
    return frame, platform


def batch_bench(robot=None, count: int = 1_000_000, numpy_count: int = 100_000, repeats: int = 3):
    """Cable–cable interference of a batch, side by side: the core's ``interference_free``
    (all cores) and :func:`numpy_min_span_distance` (vectorised NumPy, spans given: the NumPy
    side does not even pay for its kinematics). Returns poses/s of each and their ratio, and
    checks that both give the same answer."""
    import time

    from . import presets

    robot = presets.example_6dof() if robot is None else robot
    poses = bench_poses(robot, count)
    robot.interference_free(poses[:1000])
    rust = min(_timed(lambda: robot.interference_free(poses), time.perf_counter) for _ in range(repeats))
    small = poses[:numpy_count]
    frame, platform = numpy_spans(robot, small)
    cables = robot.cables
    diameter = np.zeros(robot.n_cables) if cables is None else np.broadcast_to(cables.diameter, (robot.n_cables,))
    allowed = (diameter[:, None] + diameter[None, :]) / 2
    numpy_time = min(_timed(lambda: numpy_min_span_distance(frame, platform, allowed), time.perf_counter)
                     for _ in range(repeats))
    free_numpy = numpy_min_span_distance(frame, platform, allowed) >= 0
    agree = bool(np.array_equal(free_numpy, robot.interference_free(small)))
    return {"robot": robot.name or robot.motion, "cables": robot.n_cables, "rust_poses_per_s": count / rust,
            "numpy_poses_per_s": numpy_count / numpy_time, "ratio": (count / rust) / (numpy_count / numpy_time),
            "agree": agree, "free_fraction": float(free_numpy.mean())}


def _timed(call, clock) -> float:
    t0 = clock()
    call()
    return clock() - t0
