"""Figures. Every function returns a matplotlib ``Figure``; save it with ``fig.savefig(path)``.

matplotlib is the ``plot`` extra (``pip install 'cdpr[plot]'``); without it every function
raises ``MissingPlotDependency`` (an ``ImportError``) with that one-line hint.

Lengths are drawn in mm for robots smaller than 1.5 m (the seed's test-beds, whose paper uses
mm) and in m otherwise; errors are always in mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple

import numpy as np

from .errors import CdprError, InvalidInputError
from .robot import Robot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from .results import ErrorMap, StudyRow, WorkspaceGrid

PLOT_HINT = "figures need matplotlib: pip install 'cdpr[plot]'"

__all__ = ["PLOT_HINT", "MissingPlotDependency", "robot", "workspace", "workspaces", "error_maps",
           "error_map_rows", "study", "study_label", "run"]


class MissingPlotDependency(CdprError, ImportError):
    """matplotlib is not installed."""


def _pyplot() -> Any:
    try:
        import matplotlib
        import matplotlib.pyplot as plt
    except ImportError:
        raise MissingPlotDependency(PLOT_HINT) from None
    del matplotlib
    return plt


def _unit(span: float) -> Tuple[float, str]:
    """(scale, unit) for lengths: mm below 1.5 m, else m."""
    return (1e3, "mm") if span < 1.5 else (1.0, "m")


def _robot_unit(robot: Robot) -> Tuple[float, str]:
    anchors = robot.frame_anchors
    return _unit(float(np.max(anchors.max(axis=0) - anchors.min(axis=0))))


def _rotation(robot: Robot, pose: np.ndarray) -> np.ndarray:
    """Platform rotation: 2×2 (planar) or 3×3, R = Rz·Ry·Rx."""
    if robot.is_planar:
        phi = pose[2] if robot.dof == 3 else 0.0
        c, s = np.cos(phi), np.sin(phi)
        return np.array([[c, -s], [s, c]])
    if robot.motion == "3T":
        ax_, ay, az = 0.0, 0.0, 0.0
    elif robot.motion == "1R3T":
        ax_, ay, az = 0.0, 0.0, pose[3]
    else:
        ax_, ay, az = pose[3:6]
    cx, sx, cy, sy, cz, sz = np.cos(ax_), np.sin(ax_), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _num(value: float, digits: int = 3) -> str:
    """A number for a label: ``digits`` significant digits, no rounding noise, no -0."""
    v = float(value)
    v = 0.0 if abs(v) < 5e-13 else v
    return f"{v + 0.0:.{digits}g}"


def _wrap(text: str, width_inches: float, fontsize: float) -> str:
    """``text`` broken into lines that fit ``width_inches`` at ``fontsize`` points."""
    import textwrap

    chars = max(20, int(width_inches * 72 / (0.55 * fontsize)))
    return "\n".join(textwrap.fill(line, chars, break_on_hyphens=False) for line in text.split("\n"))


def _model_text(robot: Robot, model: str) -> str:
    """"pulley model", or "point model" where a robot without pulleys makes them the same."""
    if model == "pulley" and not robot.has_pulleys:
        return "no pulleys: point model"
    return f"{model} model"


def _orientation_text(robot: Robot, orientation: Any) -> str:
    """The fixed orientation of a workspace, e.g. "φ = 0 rad" (empty without rotations)."""
    values = np.atleast_1d(np.asarray(orientation, dtype=float))
    if values.size == 0:
        return ""
    names = {"1R2T": ["φ"], "1R3T": ["φz"], "3R3T": ["φx", "φy", "φz"]}.get(robot.motion, [])
    return ", ".join(f"{n} = {_num(v)} rad" for n, v in zip(names, values))


def _frame_box(robot: Robot, scale: float) -> Tuple[np.ndarray, np.ndarray]:
    """The frame's box (scaled): the anchors' bounding box, from the floor when all anchors are
    above it (so a row of anchors at one height still makes a box)."""
    from ._grid import frame_box

    box = np.array(frame_box(robot.frame_anchors, 1 if robot.is_planar else 2)) * scale
    return box[:, 0], box[:, 1]


def _per_cable(value: Any, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.full(n, float(arr)) if arr.ndim == 0 else arr


def _axes(value: Any, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.tile(arr, (n, 1)) if arr.ndim == 1 else arr


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of planar points, counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, np.unique(np.round(points, 12), axis=0)))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: List[tuple] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: List[tuple] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _pose(robot: Robot, pose: Optional[Any]) -> np.ndarray:
    """The pose to draw: ``pose`` (checked) or the robot's home."""
    if pose is None:
        if robot.home is None:
            raise InvalidInputError("pose: the robot has no home; give a pose")
        pose = robot.home
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (robot.dof,):
        raise InvalidInputError(f"pose: expected {robot.dof} numbers for motion {robot.motion}, got shape {pose.shape}")
    return pose


def _box(lo: np.ndarray, hi: np.ndarray) -> Tuple[np.ndarray, List[Tuple[int, int]]]:
    """The 8 corners (8, 3) of the box [lo, hi] and its edges, as pairs of corner indices."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.count_nonzero(corners[i] != corners[j]) == 1]
    return corners, edges


def _swivel_circles(anchors: np.ndarray, towards: np.ndarray, axes: np.ndarray, radius: np.ndarray, side: float,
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


def robot(robot: Robot, pose: Optional[Any] = None, *, model: str = "pulley", title: Optional[str] = None,
          obstacles: Any = None, margin: float = 0.0) -> "Figure":
    """The robot at ``pose`` (default its home): the frame, its anchors and pulleys, the cables
    (from where they leave the frame to where they act on the platform, ``model`` geometry),
    the platform and its pulleys. 2-D for planar robots, 3-D for spatial ones. The platform body,
    the ``obstacles`` and the cables that interfere at ``pose`` (red; ``margin``) are drawn too."""
    plt = _pyplot()
    pose = _pose(robot, pose)
    ik = robot.inverse_kinematics(pose, model=model)
    scale, unit = _robot_unit(robot)
    n, d = robot.n_cables, 2 if robot.is_planar else 3
    rot = _rotation(robot, pose)
    position = pose[:d]
    frame = robot.frame_anchors * scale
    platform = (position + robot.platform_anchors @ rot.T) * scale
    frame_exits, platform_exits = ik.frame_exits * scale, ik.platform_exits * scale
    fp, pp = robot.frame_pulleys, robot.platform_pulleys
    name = robot.name or f"{robot.motion} robot"
    heading = title or (f"{name} ({robot.motion}, {n} cables, {_model_text(robot, model)}) at pose "
                        f"({', '.join(_num(v) for v in pose)})")
    t = np.linspace(0.0, 2.0 * np.pi, 73)

    if robot.is_planar:
        lo, hi = _frame_box(robot, scale)
        aspect = float((hi[1] - lo[1] + 1e-9) / (hi[0] - lo[0] + 1e-9))
        fig, ax = plt.subplots(figsize=(9, min(9.5, max(4.0, 6.2 * aspect + 1.8))), layout="constrained")
        ax.add_patch(plt.Rectangle(lo, *(hi - lo), fill=False, ls="--", color="0.6",
                                   label="frame (anchors' box, from the floor)"))
        ax.plot(*frame.T, "ks", ms=5, label="frame anchors")
        for k, (a, e) in enumerate(zip(frame_exits, platform_exits)):
            ax.plot(*np.c_[a, e], color="tab:blue", lw=1.4, label="cables" if k == 0 else None)
        centre = 0.5 * (lo + hi)
        for k, a in enumerate(frame):
            # The label sits outside the frame, away from the cable.
            off = np.sign(a - centre) * 8 + (a == centre) * 8
            ax.annotate(f"cable {k}", a, textcoords="offset points", xytext=tuple(off), fontsize=8,
                        ha="left" if off[0] > 0 else "right", va="bottom" if off[1] > 0 else "top")
        if fp is not None:
            radius = _per_cable(fp.radius, n) * scale
            for k, (a, r) in enumerate(zip(frame, radius)):
                ax.plot(a[0] + r * np.cos(t), a[1] + r * np.sin(t), color="0.3", lw=1,
                        label="frame pulleys" if k == 0 else None)
        hull = _hull(platform)
        if len(hull) >= 3:
            ax.fill(*hull.T, color="tab:orange", alpha=0.35, ec="tab:orange", label="platform")
        ax.plot(*platform.T, "o", color="tab:orange", ms=4, label="platform anchors")
        if pp is not None:
            radius = _per_cable(pp.radius, n) * scale
            for k, (b, r) in enumerate(zip(platform, radius)):
                ax.plot(b[0] + r * np.cos(t), b[1] + r * np.sin(t), color="tab:red", lw=1,
                        label="platform pulleys" if k == 0 else None)
        ax.plot(*(position * scale), "k+", ms=10, label="platform origin")
        _interference_layer(ax, robot, pose, model, obstacles, margin, scale, rot)
        ax.set_aspect("equal")
        margin = 0.08 * float(np.max(hi - lo))
        ax.set_xlim(min(lo[0], platform[:, 0].min()) - margin, max(hi[0], platform[:, 0].max()) + margin)
        ax.set_ylim(min(lo[1], platform[:, 1].min()) - margin, max(hi[1], platform[:, 1].max()) + margin)
        ax.set_xlabel(f"x [{unit}]")
        ax.set_ylabel(f"y [{unit}] (up)")
        ax.grid(True, alpha=0.3)
        # Below the panel, so that it covers no anchor and is not cut at the figure's edge.
        fig.legend(loc="outside lower center", ncol=4, fontsize=8, frameon=False)
        ax.set_title(_wrap(heading, 8.0, 10), fontsize=10)
        return fig

    fig = plt.figure(figsize=(9, 7.5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    lo, hi = _frame_box(robot, scale)
    corners, edges = _box(lo, hi)
    for e, (i, j) in enumerate(edges):
        ax.plot(*np.c_[corners[i], corners[j]], color="0.7", ls="--", lw=0.8,
                label="frame (anchors' box)" if e == 0 else None)
    ax.scatter(*frame.T, c="k", marker="s", s=18, label="frame anchors", depthshade=False)
    for k, (a, e) in enumerate(zip(frame_exits, platform_exits)):
        ax.plot(*np.c_[a, e], color="tab:blue", lw=1.2, label="cables" if k == 0 else None)
    for k, a in enumerate(frame):
        ax.text(*a, f" cable {k}", fontsize=6)
    if fp is not None:
        circles = _swivel_circles(frame, platform_exits, _axes(fp.axis, n), _per_cable(fp.radius, n) * scale, 1.0, t)
        for k, circle in enumerate(circles):
            if circle is not None:
                ax.plot(*circle, color="0.3", lw=0.9, label="frame pulleys" if k == 0 else None)
    # The platform: the box of its anchors in the platform frame.
    box, edges = _box(robot.platform_anchors.min(axis=0), robot.platform_anchors.max(axis=0))
    world_box = (position + box @ rot.T) * scale
    for e, (i, j) in enumerate(edges):
        ax.plot(*np.c_[world_box[i], world_box[j]], color="tab:orange", lw=1.6, label="platform" if e == 0 else None)
    ax.scatter(*platform.T, c="tab:orange", s=12, label="platform anchors", depthshade=False)
    if pp is not None:
        circles = _swivel_circles(platform, frame, _axes(pp.axis, n) @ rot.T, _per_cable(pp.radius, n) * scale,
                                  -1.0, t)
        for k, circle in enumerate(circles):
            if circle is not None:
                ax.plot(*circle, color="tab:red", lw=0.9, label="platform pulleys" if k == 0 else None)
    _interference_layer(ax, robot, pose, model, obstacles, margin, scale, rot)
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9)), zoom=0.85)
    _few_ticks(ax)
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.set_zlabel(f"z [{unit}] (up)")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 1.0), fontsize=8)
    ax.set_title(_wrap(heading, 8.0, 10), fontsize=10)
    return fig


def _few_ticks(ax: Any, n: int = 4) -> None:
    """At most ``n`` ticks per axis of a 3-D panel, so labels do not overlap."""
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(n))


#: Colours of the workspace maps (the Greens colormap at 1/1.4 and 0).
_FEASIBLE = (0.0, 0.45, 0.15, 0.7)
_GRID = (0.97, 0.99, 0.96)


def _step_text(result: Any, scale: float, unit: str) -> str:
    steps = [float(a[1] - a[0]) * scale for a in result.axes if len(a) > 1]
    if not steps:
        return "one point"
    if max(steps) - min(steps) <= 1e-9 * max(steps):
        return f"{_num(steps[0])} {unit}"
    return " × ".join(_num(v) for v in steps) + f" {unit}"


def _interference_layer(ax: Any, robot: Robot, pose: np.ndarray, model: str, obstacles: Any, margin: float,
                        scale: float, rot: np.ndarray) -> None:
    """The platform body, the obstacles and the interfering cables (cdpr.interference)."""
    from .interference import draw_layer

    draw_layer(ax, robot, pose, model=model, obstacles=obstacles, margin=margin, scale=scale, rotation=rot)


def _workspace_planar(fig: Any, robot: Robot, result: "WorkspaceGrid", title: str) -> None:
    from matplotlib.patches import Patch

    scale, unit = _robot_unit(robot)
    ax = fig.add_subplot(1, 1, 1)
    x, y = result.axes[0] * scale, result.axes[1] * scale
    ax.pcolormesh(x, y, result.feasible.T, shading="nearest", cmap="Greens", vmin=0, vmax=1.4)
    frame = robot.frame_anchors * scale
    ax.plot(*frame.T, "ks", ms=5)
    t = np.linspace(0, 2 * np.pi, 73)
    pad = 0.0
    if robot.frame_pulleys is not None:
        radius = _per_cable(robot.frame_pulleys.radius, robot.n_cables) * scale
        pad = float(radius.max())
        for a, r in zip(frame, radius):
            ax.plot(a[0] + r * np.cos(t), a[1] + r * np.sin(t), color="0.3", lw=1)
    lo = np.minimum(frame.min(axis=0), [x[0], y[0]])
    hi = np.maximum(frame.max(axis=0), [x[-1], y[-1]])
    margin = pad + 0.04 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - margin, hi[0] + margin)
    ax.set_ylim(lo[1] - margin, hi[1] + margin)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    handles = [Patch(color=_FEASIBLE, label="wrench-feasible"),
               Patch(facecolor=_GRID, edgecolor="0.8", label=f"grid point, not feasible (step {_step_text(result, scale, unit)})"),
               ax.lines[0]]
    handles[2].set_label("frame anchors" + (" and pulleys" if robot.frame_pulleys is not None else ""))
    # Below the panel, so that it covers no anchor.
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8, frameon=False)
    ax.set_title(_wrap(title, 6.0, 10), fontsize=10)


def _workspace_spatial(fig: Any, robot: Robot, result: "WorkspaceGrid", title: str) -> None:
    scale, unit = _robot_unit(robot)
    from matplotlib.patches import Patch

    x, y, z = result.axes
    home_z = robot.home[2] if robot.home is not None else 0.5 * (z[0] + z[-1])
    home_y = robot.home[1] if robot.home is not None else 0.5 * (y[0] + y[-1])
    k = int(np.argmin(np.abs(z - home_z)))
    j = int(np.argmin(np.abs(y - home_y)))
    frame = robot.frame_anchors * scale
    background = [Patch(color=_FEASIBLE, label="wrench-feasible"),
                  Patch(facecolor=_GRID, edgecolor="0.8", label="grid point, not feasible")]

    def region(ax, u, v, mask, xlabel, ylabel, anchors):
        ax.pcolormesh(u * scale, v * scale, mask.T, shading="nearest", cmap="Greens", vmin=0, vmax=1.4)
        lo = np.minimum(anchors.min(axis=0), [u[0] * scale, v[0] * scale])
        hi = np.maximum(anchors.max(axis=0), [u[-1] * scale, v[-1] * scale])
        margin = 0.04 * float(np.max(hi - lo))
        ax.set_xlim(lo[0] - margin, hi[0] + margin)
        ax.set_ylim(lo[1] - margin, hi[1] + margin)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)

    ax1 = fig.add_subplot(1, 3, 1)
    region(ax1, x, y, result.feasible[:, :, k], f"x [{unit}]", f"y [{unit}]", frame[:, :2])
    ax1.plot(frame[:, 0], frame[:, 1], "ks", ms=5, label="frame anchors (x, y)")
    ax1.set_title(f"horizontal slice z = {_num(z[k] * scale, 4)} {unit}", fontsize=10)
    ax2 = fig.add_subplot(1, 3, 2)
    region(ax2, x, z, result.feasible[:, j, :], f"x [{unit}]", f"z [{unit}]", frame[:, ::2])
    ax2.plot(frame[:, 0], frame[:, 2], "ks", ms=5, label="frame anchors (x, z)")
    ax2.set_title(f"vertical slice y = {_num(y[j] * scale, 4)} {unit}", fontsize=10)
    # One legend for the slices, below the row: it covers no anchor.
    anchors = ax1.lines[-1]
    anchors.set_label("frame anchors (projected)")
    fig.legend(handles=background + [anchors], loc="outside lower left", ncol=3, fontsize=8, frameon=False)
    ax3 = fig.add_subplot(1, 3, 3, projection="3d")
    pts = result.points
    if len(pts) > 4000:
        pts = pts[np.random.default_rng(0).choice(len(pts), 4000, replace=False)]
    pts = pts * scale
    points = ax3.scatter(*pts.T, s=2, c=pts[:, 2], cmap="viridis", label="feasible points")
    ax3.scatter(*frame.T, c="k", marker="s", s=14, label="frame anchors", depthshade=False)
    fig.colorbar(points, ax=ax3, shrink=0.6, pad=0.02, label=f"z [{unit}]")
    ax3.set_xlabel(f"x [{unit}]")
    ax3.set_ylabel(f"y [{unit}]")
    ax3.set_zlabel(f"z [{unit}]")
    ax3.set_box_aspect(None, zoom=0.8)
    _few_ticks(ax3)
    ax3.legend(loc="upper left", fontsize=7, markerscale=3)
    ax3.set_title(f"feasible volume ({result.fraction:.0%} of the grid)", fontsize=10)
    fig.suptitle(title, fontsize=11)


def _workspace_title(robot: Robot, result: "WorkspaceGrid") -> str:
    name = robot.name or f"{robot.motion} robot"
    scale, unit = _robot_unit(robot)
    turn = _orientation_text(robot, result.orientation)
    return (f"{name}: wrench-feasible workspace, {_model_text(robot, result.model)}"
            f"{', ' + turn if turn else ''}\n"
            f"({result.feasible.sum()} of {result.feasible.size} grid points, {result.fraction:.0%}; "
            f"grid step {_step_text(result, scale, unit)})")


def workspaces(items: Sequence[Tuple[Robot, "WorkspaceGrid"]], *, titles: Optional[Sequence[str]] = None) -> "Figure":
    """One figure for several robots' workspaces (``grid`` results), one row of panels each:
    planar robots get the feasible region with the frame pulleys; spatial ones a horizontal
    slice at the home height, a vertical x–z slice through y = 0 and the feasible volume."""
    plt = _pyplot()
    if not items:
        raise InvalidInputError("workspaces: no robots")
    spatial = any(not r.is_planar for r, _ in items)
    fig = plt.figure(figsize=(16 if spatial else 7, 5.6 * len(items)), layout="constrained")
    subfigs = np.atleast_1d(fig.subfigures(len(items), 1)) if len(items) > 1 else [fig]
    for k, (sub, (r, result)) in enumerate(zip(subfigs, items)):
        title = titles[k] if titles is not None and titles[k] else _workspace_title(r, result)
        if r.is_planar:
            _workspace_planar(sub, r, result, title)
        else:
            _workspace_spatial(sub, r, result, title)
    return fig


def workspace(robot: Robot, result: "WorkspaceGrid", *, title: str = "") -> "Figure":
    """The workspace of one robot; see ``workspaces``."""
    return workspaces([(robot, result)], titles=[title])


def _error_row(fig: Any, maps: Sequence[Tuple[str, "ErrorMap"]], title: str) -> None:
    axes = fig.subplots(1, len(maps), squeeze=False)[0]
    span = max(float(max(m.axes[0][-1] - m.axes[0][0], m.axes[1][-1] - m.axes[1][0])) for _, m in maps)
    scale, unit = _unit(span)
    for ax, (name, m) in zip(axes, maps):
        top = max(1e3 * m.max, 1e-6)
        image = ax.pcolormesh(m.axes[0] * scale, m.axes[1] * scale, 1e3 * m.error.T, shading="nearest",
                              cmap="magma", vmin=0, vmax=top)
        fig.colorbar(image, ax=ax, label="error [mm]", shrink=0.9)
        ax.plot(m.home[0] * scale, m.home[1] * scale, "c+", ms=12, label="home (calibration)")
        where = f", slice z = {_num(m.z * scale, 4)} {unit}" if getattr(m, "z", None) is not None else ""
        ax.set_title(f"{name}{where}\nmax {1e3 * m.max:.3g} mm, mean {1e3 * m.mean:.3g} mm; "
                     f"grid step {_step_text(m, scale, unit)}", fontsize=9)
        ax.set_xlabel(f"x [{unit}]")
        ax.set_ylabel(f"y [{unit}]")
        ax.set_aspect("equal")
        ax.legend(loc="lower right", fontsize=7)
    if title:
        fig.suptitle(_wrap(title, 5.0 * len(maps), 11), fontsize=11)


def error_map_rows(rows: Sequence[Tuple[str, Sequence[Tuple[str, "ErrorMap"]]]]) -> "Figure":
    """Several rows of error maps (``study.error_map``) in one figure: ``rows`` is a list of
    (row title, [(panel name, ErrorMap), ...])."""
    plt = _pyplot()
    if not rows:
        raise InvalidInputError("error_map_rows: no maps")
    width = max(len(maps) for _, maps in rows)
    fig = plt.figure(figsize=(5.2 * width, 4.8 * len(rows)), layout="constrained")
    subfigs = np.atleast_1d(fig.subfigures(len(rows), 1)) if len(rows) > 1 else [fig]
    for sub, (title, maps) in zip(subfigs, rows):
        _error_row(sub, maps, title)
    return fig


def error_maps(maps: Sequence[Tuple[str, "ErrorMap"]], *, title: str = "") -> "Figure":
    """One row of error maps, e.g. ``study.compare_designs(...)``."""
    return error_map_rows([(title, maps)])


def study_label(experiment: Any) -> str:
    """The legend entry of one experiment of the study."""
    text = f"{experiment.design} design, {experiment.controller}-model controller"
    if experiment.controller != "point":
        return text + " (software compensation)"
    return text + (f": {experiment.variant}" if experiment.variant else "")


#: Path errors are drawn at least at this value (m) on the log scale: an exact 0 sits on it.
STUDY_FLOOR_M = 1e-15


def study(rows: Sequence["StudyRow"]) -> "Figure":
    """Path error against time for every experiment of ``study.run_study``, one panel per robot
    and trajectory (log scale, mm)."""
    plt = _pyplot()
    panels = [("planar", "circle"), ("planar", "rhombus"), ("spatial", "circle"), ("spatial", "rhombus")]
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5), sharex=True, layout="constrained")
    for ax, (name, shape) in zip(axes.flat, panels):
        for row in rows:
            e = row.experiment
            if (e.robot, e.shape) != (name, shape):
                continue
            error_mm = 1e3 * np.maximum(row.result.path_error, STUDY_FLOOR_M)  # log-scale floor
            ax.semilogy(row.result.time, error_mm, label=study_label(e), lw=1.2)
        if ax.lines:
            ax.axhline(1e3 * STUDY_FLOOR_M, color="0.5", ls=":", lw=1,
                       label=f"floor {1e3 * STUDY_FLOOR_M:g} mm: an error of exactly 0")
        ax.set_title(f"{name} robot, {shape} (seed §4)", fontsize=10)
        ax.set_ylabel("path error [mm] (below 1e-6: rounding)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Tracking error on the seed's robots (geometric simulation; legend: design, controller model, variant)")
    return fig


def save(fig: "Figure", filename: str) -> None:
    """Writes ``fig`` to ``filename`` and closes it."""
    plt = _pyplot()
    fig.savefig(filename, dpi=120)
    plt.close(fig)


def run(log: Any) -> "Figure":
    """A loop run (``cdpr.log.read``): the lateness of each step against its deadline and the compute
    time, the position error against the true pose (when the machine knew it), the commands per
    cable, and the run's events as vertical lines."""
    plt = _pyplot()
    timing = log.channels.get("/cdpr/timing")
    if timing is None or len(timing["time"]) == 0:
        raise InvalidInputError("log: it holds no steps")
    t = timing["time"]
    command = log.channels["/cdpr/command"]
    truth, reference = log.channels.get("/cdpr/truth"), log.channels.get("/cdpr/reference")
    has_truth = truth is not None and len(truth["time"]) == len(t) and "position_dim" in log.metadata
    rows = 3 if has_truth else 2
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.4 * rows + 0.6), sharex=True, constrained_layout=True)
    ax = axes[0]
    if np.isfinite(timing["wake_error"]).any():
        ax.plot(t, timing["wake_error"] * 1e6, lw=0.7, label="late against the deadline")
    ax.plot(t, timing["compute"] * 1e6, lw=0.7, label="compute")
    ax.plot(t, timing["controller"] * 1e6, lw=0.7, label="controller")
    overrun = timing["overrun"].astype(bool)
    if overrun.any():
        ax.plot(t[overrun], timing["compute"][overrun] * 1e6, "rx", ms=4, label=f"overrun ({int(overrun.sum())})")
    ax.set_ylabel("µs")
    ax.set_yscale("log")
    ax.legend(loc="upper right", fontsize=7, ncol=4)
    meta = log.metadata
    ax.set_title(f"{meta.get('controller', 'controller')} on {meta.get('hardware', 'hardware')} at "
                 f"{meta.get('rate', '?')} Hz: {meta.get('stop_reason', '')}", fontsize=9)
    if has_truth:
        dim = int(log.metadata["position_dim"])
        err = np.linalg.norm(truth["pose"][:, :dim] - reference["pose"][:, :dim], axis=1)
        axes[1].plot(t, err * 1e3, lw=0.8, color="C3")
        axes[1].set_ylabel("position error (mm)")
    ax = axes[-1]
    values = command["values"]
    for i in range(values.shape[1]):
        ax.plot(command["time"], values[:, i], lw=0.7, label=f"cable {i}")
    ax.set_ylabel(f"command ({meta.get('mode', '')})")
    ax.set_xlabel("time (s)")
    ax.legend(loc="upper right", fontsize=6, ncol=min(8, values.shape[1]))
    for time, kind, _ in log.events:
        if kind != "start":
            for a in axes:
                a.axvline(time, color="k", lw=0.6, ls="--")
            axes[0].annotate(kind, (time, 1), xycoords=("data", "axes fraction"), fontsize=7, va="top")
    return fig


def closed_loop(result: Any, path: Optional[Any] = None, *, title: str = "") -> "Figure":
    """A ``ClosedLoopResult`` over time: the translational pose error (and the orientation error,
    when the motion has angles), the plant's tensions with their limits, and the winch torques.
    Saves to ``path`` when given."""
    plt = _pyplot()
    t = np.asarray(result.time)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(t, 1e3 * np.asarray(result.position_error), color="C0", label="position")
    ax.set_ylabel("position error (mm)")
    if np.any(np.asarray(result.orientation_error) > 0):
        twin = ax.twinx()
        twin.plot(t, 1e3 * np.asarray(result.orientation_error), color="C1", label="orientation")
        twin.set_ylabel("orientation error (mrad)", color="C1")
    ax.set_title(title or (f"closed loop: max {_num(1e3 * result.position_error_max)} mm, "
                           f"rms {_num(1e3 * result.position_error_rms)} mm"))
    ax = axes[1]
    tensions = np.asarray(result.tensions)
    for i in range(tensions.shape[1]):
        ax.plot(t, tensions[:, i], lw=1.0, label=f"cable {i}")
    for limit, style in ((np.asarray(result.t_min), ":"), (np.asarray(result.t_max), "--")):
        finite = limit[np.isfinite(limit)]
        for value in np.unique(finite):
            ax.axhline(value, color="k", ls=style, lw=0.8)
    ax.set_ylabel("tension (N)")
    if tensions.shape[1] <= 8:
        ax.legend(fontsize=7, ncol=4, loc="best")
    ax = axes[2]
    torques = np.asarray(result.torques)
    for i in range(torques.shape[1]):
        ax.plot(t, torques[:, i], lw=1.0)
    ax.set_ylabel("winch torque (N·m)" if result.drive != "tension" else "r·T (N·m)")
    ax.set_xlabel("time (s)")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
