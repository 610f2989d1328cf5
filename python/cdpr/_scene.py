"""What the figures (:mod:`cdpr.plot`, matplotlib) and the interactive views (:mod:`cdpr.html`,
plotly) share, with neither imported: the platform's rotation, the hulls and boxes that outline
bodies, the pulleys as circles, obstacles as polygons, the length unit and the labels."""

from __future__ import annotations

from typing import Any, List, Optional, Tuple

import numpy as np

from . import _core, _grid
from ._core import ROUNDING, Box, Cylinder, Mesh, Motion, Sphere, read_obstacles
from .errors import InvalidInputError
from .robot import Robot


def length_unit(span: float) -> Tuple[float, str]:
    """(scale, unit) for lengths: mm below 1.5 m, else m."""
    return (1e3, "mm") if span < 1.5 else (1.0, "m")


def robot_unit(robot: Robot) -> Tuple[float, str]:
    anchors = robot.frame_anchors
    return length_unit(float(np.max(anchors.max(axis=0) - anchors.min(axis=0))))


def rotation(robot: Robot, pose: np.ndarray) -> np.ndarray:
    """Platform rotation at ``pose``: 2×2 (planar) or 3×3, R = Rz·Ry·Rx (the core's)."""
    return Motion(robot.motion).rotation(np.asarray(pose, dtype=float))


def label_number(value: float, digits: int = 3) -> str:
    """A number for a label: ``digits`` significant digits, no rounding noise, no -0."""
    v = float(value)
    v = 0.0 if abs(v) < ROUNDING else v
    return f"{v + 0.0:.{digits}g}"


def model_text(robot: Robot, model: str) -> str:
    """"pulley model", or "point model" where a robot without pulleys makes them the same."""
    if model == "pulley" and not robot.has_pulleys:
        return "no pulleys: point model"
    return f"{model} model"


def orientation_text(robot: Robot, orientation: Any) -> str:
    """The fixed orientation of a workspace, e.g. "φ = 0 rad" (empty without rotations)."""
    values = np.atleast_1d(np.asarray(orientation, dtype=float))
    if values.size == 0:
        return ""
    names = [n.replace("phi", "φ") for n in Motion(robot.motion).coordinate_names[2 if robot.is_planar else 3:]]
    return ", ".join(f"{n} = {label_number(v)} rad" for n, v in zip(names, values))


def frame_box(robot: Robot, scale: float) -> Tuple[np.ndarray, np.ndarray]:
    """The frame's box to draw (scaled). Spatial: the anchors' bounding box (flat where they share
    a height). Planar: the anchors' rectangle from the floor y = 0 when all anchors are above it,
    as the planar frames stand (a row of anchors at one height still makes a frame)."""
    if robot.is_planar:
        box = np.array(_grid.frame_box(robot.frame_anchors, 1)) * scale
        return box[:, 0], box[:, 1]
    anchors = np.asarray(robot.frame_anchors, dtype=float) * scale
    return anchors.min(axis=0), anchors.max(axis=0)


def per_cable(value: Any, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.full(n, float(arr)) if arr.ndim == 0 else arr


def axes_per_cable(value: Any, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.tile(arr, (n, 1)) if arr.ndim == 1 else arr


def hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of planar points (n, 2), counter-clockwise, from the core."""
    return _core._planar_hull(points)


def pose_to_draw(robot: Robot, pose: Optional[Any]) -> np.ndarray:
    """The pose to draw: ``pose`` (checked) or the robot's home."""
    if pose is None:
        if robot.home is None:
            raise InvalidInputError("pose: the robot has no home; give a pose")
        pose = robot.home
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (robot.dof,):
        raise InvalidInputError(f"pose: expected {robot.dof} numbers for motion {robot.motion}, got shape {pose.shape}")
    return pose


def box_edges(lo: np.ndarray, hi: np.ndarray) -> Tuple[np.ndarray, List[Tuple[int, int]]]:
    """The 8 corners (8, 3) of the box [lo, hi] and its edges, as pairs of corner indices."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.count_nonzero(corners[i] != corners[j]) == 1]
    return corners, edges


def swivel_circles(anchors: np.ndarray, towards: np.ndarray, axes: np.ndarray, radius: np.ndarray, side: float,
                    t: np.ndarray) -> List[Optional[np.ndarray]]:
    """Swivel pulleys as circles (3, len(t)), one per cable: pulley k turns about ``axes[k]`` so
    that its plane holds the cable from ``anchors[k]`` towards ``towards[k]``; its centre is
    ``anchors[k] + side·r·û`` (û: the cable's direction normal to the axis; ``side`` +1 on the
    frame, −1 on the platform). None where the cable runs along the axis."""
    circles: List[Optional[np.ndarray]] = []
    for k in range(len(anchors)):
        kk = axes[k] / np.linalg.norm(axes[k])
        v = towards[k] - anchors[k]
        u = v - np.dot(v, kk) * kk
        if np.linalg.norm(u) < 1e-12:
            circles.append(None)
            continue
        u /= np.linalg.norm(u)
        c = anchors[k] + side * radius[k] * u
        circles.append(c[:, None] + radius[k] * (np.outer(u, np.cos(t)) + np.outer(kk, np.sin(t))))
    return circles


def step_text(result: Any, scale: float, unit: str) -> str:
    steps = [float(a[1] - a[0]) * scale for a in result.axes if len(a) > 1]
    if not steps:
        return "one point"
    if max(steps) - min(steps) <= 1e-9 * max(steps):
        return f"{label_number(steps[0])} {unit}"
    return " × ".join(label_number(v) for v in steps) + f" {unit}"


def workspace_title(robot: Robot, result: "WorkspaceGrid") -> str:
    name = robot.name or f"{robot.motion} robot"
    scale, unit = robot_unit(robot)
    turn = orientation_text(robot, result.orientation)
    return (f"{name}: wrench-feasible workspace, {model_text(robot, result.model)}"
            f"{', ' + turn if turn else ''}\n"
            f"({result.feasible.sum()} of {result.feasible.size} grid points, {result.fraction:.0%}; "
            f"grid step {step_text(result, scale, unit)})")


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


def obstacle_list(obstacles) -> list:
    """The obstacles given as a list, a file or None, as a list."""
    if obstacles is None:
        return []
    if isinstance(obstacles, (str, bytes)) or hasattr(obstacles, "__fspath__"):
        return read_obstacles(obstacles)
    return list(obstacles)


