"""Figures. Every function returns a matplotlib ``Figure``; save it with ``fig.savefig(path)``.

matplotlib is the ``plot`` extra (``pip install 'cdpr[plot]'``); without it every function
raises ``MissingPlotDependency`` (an ``ImportError``) with that one-line hint.

Lengths are drawn in mm for robots smaller than 1.5 m (the seed's test-beds, whose paper uses
mm) and in m otherwise; errors are always in mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple

import numpy as np

from . import _scene
from .errors import CdprError, InvalidInputError
from .robot import Robot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from .cables import SeedResidualStudy
    from .calibration import Calibration
    from .results import ErrorMap, StudyRow, WorkspaceGrid

PLOT_HINT = "figures need matplotlib: pip install 'cdpr[plot]'"

__all__ = ["PLOT_HINT", "MissingPlotDependency", "robot", "workspace", "workspaces", "usable", "error_maps",
           "error_map_rows", "study", "study_label", "seed_residual", "plot_extensions", "save", "run", "closed_loop"]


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


def _wrap(text: str, width_inches: float, fontsize: float) -> str:
    """``text`` broken into lines that fit ``width_inches`` at ``fontsize`` points."""
    import textwrap

    chars = max(20, int(width_inches * 72 / (0.55 * fontsize)))
    return "\n".join(textwrap.fill(line, chars, break_on_hyphens=False) for line in text.split("\n"))


def robot(robot: Robot, pose: Optional[Any] = None, *, model: str = "pulley", title: Optional[str] = None,
          obstacles: Any = None, margin: float = 0.0) -> "Figure":
    """The robot at ``pose`` (default its home): the frame, its anchors and pulleys, the cables
    (from where they leave the frame to where they act on the platform, ``model`` geometry),
    the platform and its pulleys. 2-D for planar robots, 3-D for spatial ones. The platform body,
    the ``obstacles`` and the cables that interfere at ``pose`` (red; ``margin``) are drawn too."""
    plt = _pyplot()
    pose = _scene.pose_to_draw(robot, pose)
    ik = robot.inverse_kinematics(pose, model=model)
    scale, unit = _scene.robot_unit(robot)
    n, d = robot.n_cables, 2 if robot.is_planar else 3
    rot = _scene.rotation(robot, pose)
    position = pose[:d]
    frame = robot.frame_anchors * scale
    platform = (position + robot.platform_anchors @ rot.T) * scale
    frame_exits, platform_exits = ik.frame_exits * scale, ik.platform_exits * scale
    fp, pp = robot.frame_pulleys, robot.platform_pulleys
    name = robot.name or f"{robot.motion} robot"
    heading = title or (f"{name} ({robot.motion}, {n} cables, {_scene.model_text(robot, model)}) at pose "
                        f"({', '.join(_scene.label_number(v) for v in pose)})")
    t = np.linspace(0.0, 2.0 * np.pi, 73)

    if robot.is_planar:
        lo, hi = _scene.frame_box(robot, scale)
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
            radius = _scene.per_cable(fp.radius, n) * scale
            for k, (a, r) in enumerate(zip(frame, radius)):
                ax.plot(a[0] + r * np.cos(t), a[1] + r * np.sin(t), color="0.3", lw=1,
                        label="frame pulleys" if k == 0 else None)
        hull = _scene.hull(platform)
        if len(hull) >= 3:
            ax.fill(*hull.T, color="tab:orange", alpha=0.35, ec="tab:orange", label="platform")
        ax.plot(*platform.T, "o", color="tab:orange", ms=4, label="platform anchors")
        if pp is not None:
            radius = _scene.per_cable(pp.radius, n) * scale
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
    lo, hi = _scene.frame_box(robot, scale)
    corners, edges = _scene.box_edges(lo, hi)
    for e, (i, j) in enumerate(edges):
        ax.plot(*np.c_[corners[i], corners[j]], color="0.7", ls="--", lw=0.8,
                label="frame (anchors' box)" if e == 0 else None)
    ax.scatter(*frame.T, c="k", marker="s", s=18, label="frame anchors", depthshade=False)
    for k, (a, e) in enumerate(zip(frame_exits, platform_exits)):
        ax.plot(*np.c_[a, e], color="tab:blue", lw=1.2, label="cables" if k == 0 else None)
    # Labels sit outside the frame, away from its centre, so that they clear the cables and ticks;
    # anchors closer than a tenth of the frame share one label, e.g. "cables 0, 1".
    centre = frame.mean(axis=0)
    extent = float(np.ptp(frame[:, :2], axis=0).max() or 1.0)
    groups: List[List[int]] = []
    for k, a in enumerate(frame):
        near = [g for g in groups if np.linalg.norm(frame[g[0]] - a) < 0.1 * extent]
        if near:
            near[0].append(k)
        else:
            groups.append([k])
    for group in groups:
        a = frame[max(group, key=lambda k: frame[k, 2])]
        out = np.r_[a[:2] - centre[:2], 0.0]
        out = out / (np.linalg.norm(out) or 1.0)
        text = f"cable {group[0]}" if len(group) == 1 else f"cables {', '.join(map(str, group))}"
        ax.text(*(a + 0.06 * extent * out), text, fontsize=7, ha="center", va="center",
                clip_on=False, bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="0.6", lw=0.5, alpha=0.85))
    if fp is not None:
        circles = _scene.swivel_circles(frame, platform_exits, _scene.axes_per_cable(fp.axis, n),
                                        _scene.per_cable(fp.radius, n) * scale, 1.0, t)
        for k, circle in enumerate(circles):
            if circle is not None:
                ax.plot(*circle, color="0.3", lw=0.9, label="frame pulleys" if k == 0 else None)
    # The platform: the box of its anchors in the platform frame.
    box, edges = _scene.box_edges(robot.platform_anchors.min(axis=0), robot.platform_anchors.max(axis=0))
    world_box = (position + box @ rot.T) * scale
    for e, (i, j) in enumerate(edges):
        ax.plot(*np.c_[world_box[i], world_box[j]], color="tab:orange", lw=1.6, label="platform" if e == 0 else None)
    ax.scatter(*platform.T, c="tab:orange", s=12, label="platform anchors", depthshade=False)
    if pp is not None:
        circles = _scene.swivel_circles(platform, frame, _scene.axes_per_cable(pp.axis, n) @ rot.T,
                                        _scene.per_cable(pp.radius, n) * scale, -1.0, t)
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


def _interference_layer(ax: Any, robot: Robot, pose: np.ndarray, model: str, obstacles: Any, margin: float,
                        scale: float, rotation: np.ndarray) -> Any:
    """Adds the platform body, the obstacles and, at ``pose``, the interfering cables (red) to a
    :func:`robot` axes. Returns the pose's InterferenceResult."""
    obstacles = _scene.obstacle_list(obstacles)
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
            hull = _scene.hull(pts)
            ax.fill(*hull.T, color="tab:green", alpha=0.3, ec="tab:green", label="platform body")
        else:
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            ax.add_collection3d(Poly3DCollection([pts[f] for f in faces], facecolor="tab:green", alpha=0.25,
                                                 edgecolor="darkgreen", lw=0.5, label="platform body"), autolim=False)
    if obstacles and not planar:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        for k, obstacle in enumerate(obstacles):
            polys = [p * scale for p in _scene.obstacle_polygons(obstacle)]
            ax.add_collection3d(Poly3DCollection(polys, facecolor="0.55", alpha=0.35, edgecolor="0.35", lw=0.2,
                                                 label="obstacles" if k == 0 else None), autolim=False)
    elif obstacles:
        for k, obstacle in enumerate(obstacles):
            for p in _scene.obstacle_polygons(obstacle):
                ax.fill(*(p[:, :2] * scale).T, color="0.6", alpha=0.3, label="obstacles" if k == 0 else None)
    return res


def _workspace_planar(fig: Any, robot: Robot, result: "WorkspaceGrid", title: str) -> None:
    from matplotlib.patches import Patch

    scale, unit = _scene.robot_unit(robot)
    ax = fig.add_subplot(1, 1, 1)
    x, y = result.axes[0] * scale, result.axes[1] * scale
    ax.pcolormesh(x, y, result.feasible.T, shading="nearest", cmap="Greens", vmin=0, vmax=1.4)
    frame = robot.frame_anchors * scale
    ax.plot(*frame.T, "ks", ms=5)
    t = np.linspace(0, 2 * np.pi, 73)
    pad = 0.0
    if robot.frame_pulleys is not None:
        radius = _scene.per_cable(robot.frame_pulleys.radius, robot.n_cables) * scale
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
               Patch(facecolor=_GRID, edgecolor="0.8", label=f"grid point, not feasible (step {_scene.step_text(result, scale, unit)})"),
               ax.lines[0]]
    handles[2].set_label("frame anchors" + (" and pulleys" if robot.frame_pulleys is not None else ""))
    # Below the panel, so that it covers no anchor.
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8, frameon=False)
    ax.set_title(_wrap(title, 6.0, 10), fontsize=10)


def _workspace_spatial(fig: Any, robot: Robot, result: "WorkspaceGrid", title: str) -> None:
    scale, unit = _scene.robot_unit(robot)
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
    ax1.set_title(f"horizontal slice z = {_scene.label_number(z[k] * scale, 4)} {unit}", fontsize=10)
    ax2 = fig.add_subplot(1, 3, 2)
    region(ax2, x, z, result.feasible[:, j, :], f"x [{unit}]", f"z [{unit}]", frame[:, ::2])
    ax2.plot(frame[:, 0], frame[:, 2], "ks", ms=5, label="frame anchors (x, z)")
    ax2.set_title(f"vertical slice y = {_scene.label_number(y[j] * scale, 4)} {unit}", fontsize=10)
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
        title = titles[k] if titles is not None and titles[k] else _scene.workspace_title(r, result)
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
    scale, unit = _scene.length_unit(span)
    # One colour scale for the row, so that the panels compare at a glance.
    top = max([1e3 * m.max for _, m in maps if np.isfinite(m.max)] + [1e-6])
    for ax, (name, m) in zip(axes, maps):
        image = ax.pcolormesh(m.axes[0] * scale, m.axes[1] * scale, 1e3 * m.error.T, shading="nearest",
                              cmap="magma", vmin=0, vmax=top)
    fig.colorbar(image, ax=list(axes), label="error [mm], one scale for the row", shrink=0.9)
    for ax, (name, m) in zip(axes, maps):
        ax.plot(m.home[0] * scale, m.home[1] * scale, "c+", ms=12, label="home (calibration)")
        where = f", slice z = {_scene.label_number(m.z * scale, 4)} {unit}" if getattr(m, "z", None) is not None else ""
        ax.set_title(f"{name}{where}\nmax {1e3 * m.max:.3g} mm, mean {1e3 * m.mean:.3g} mm; "
                     f"grid step {_scene.step_text(m, scale, unit)}", fontsize=9)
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
    fig = plt.figure(figsize=(5.2 * width, 5.4 * len(rows)), layout="constrained")
    subfigs = np.atleast_1d(fig.subfigures(len(rows), 1)) if len(rows) > 1 else [fig]
    for sub, (title, maps) in zip(subfigs, rows):
        _error_row(sub, maps, title)
    return fig


def error_maps(maps: Sequence[Tuple[str, "ErrorMap"]], *, title: str = "") -> "Figure":
    """One row of error maps, e.g. ``study.compare_designs(...)``."""
    return error_map_rows([(title, maps)])


def study_label(experiment: Any) -> str:
    """The legend entry of one experiment of the study: its design, controller and variant, the
    cells of its row in ``cdpr.study.format_table``."""
    return f"{experiment.design} / {experiment.controller} / {experiment.variant or '—'}"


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
    fig.suptitle("Tracking error on the seed's robots (geometric simulation; legend: design / controller / "
                 "variant, the columns of the study's table)")
    return fig


def usable(robot: Robot, result: "WorkspaceGrid", *, title: str = "", obstacles: Any = None) -> "Figure":
    """A slice per criterion and the usable workspace (the intersection) highlighted: rows are a
    horizontal slice at the home height and a vertical x–z slice through y = 0 (planar: one row,
    the plane), each row as tall as its slice. Areas/volumes in the titles; one legend."""
    plt = _pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if result.criteria is None:
        raise InvalidInputError("result: expected a grid(..., criteria=...) result")
    names = list(result.criteria) + ["usable"]
    masks = dict(result.criteria, usable=result.feasible)
    volumes = result.volumes()
    planar = robot.is_planar
    ax_ = result.axes
    anchors = robot.frame_anchors
    # Each panel shows the grid and the anchors, with a margin so that no anchor sits on the edge.
    spans = [np.ptp(np.r_[ax_[k], anchors[:, k]]) for k in range(len(ax_))]
    pad = 0.04 * max(spans)
    heights = [spans[1]] if planar else [spans[1], max(spans[2], 0.25 * spans[1])]
    width = 4.2 * len(names)
    panel = (width / len(names)) * 0.8 / (spans[0] + 2 * pad)
    fig, axes = plt.subplots(len(heights), len(names), squeeze=False, layout="constrained",
                             figsize=(width, min(12.0, sum(panel * (h + 2 * pad) for h in heights) + 1.1 * len(heights) + 0.8)),
                             gridspec_kw={"height_ratios": [h + 2 * pad for h in heights]})
    unit = "m²" if planar else "m³"
    colours = {"wrench": "tab:blue", "interference": "tab:purple", "usable": "tab:green"}
    labels = {"wrench": "wrench-feasible", "interference": "interference-free", "usable": "usable (all criteria)"}
    home = robot.home if robot.home is not None else np.zeros(robot.dof)
    if not planar:
        kz = int(np.argmin(np.abs(ax_[2] - home[2])))
        ky = int(np.argmin(np.abs(ax_[1] - 0.0)))
    shown = _scene.obstacle_list(obstacles) if obstacles is not None and not planar else []
    for c, name in enumerate(names):
        mask = masks[name]
        slices = [(mask, 0, 1, "x [m]", "y [m] (up)")] if planar else [
            (mask[:, :, kz], 0, 1, "x [m]", "y [m]"), (mask[:, ky, :], 0, 2, "x [m]", "z [m] (up)")]
        for r, (m, i, j, xl, yl) in enumerate(slices):
            ax = axes[r, c]
            colour = colours.get(name, "tab:gray")
            ax.pcolormesh(ax_[i], ax_[j], m.T.astype(float), shading="nearest",
                          cmap=plt.matplotlib.colors.ListedColormap(["white", colour]), vmin=0, vmax=1,
                          alpha=0.9 if name == "usable" else 0.55)
            ax.plot(*anchors[:, [i, j]].T, "ks", ms=4, clip_on=False)
            for obstacle in shown:
                for polygon in _scene.obstacle_polygons(obstacle):
                    ax.fill(*polygon[:, [i, j]].T, color="0.3", alpha=0.06, lw=0)
            lo = [min(ax_[k][0], anchors[:, k].min()) - pad for k in (i, j)]
            hi = [max(ax_[k][-1], anchors[:, k].max()) + pad for k in (i, j)]
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_aspect("equal")
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            where = "" if planar else (f" (z = {_scene.label_number(ax_[2][kz])} m)" if r == 0
                                       else f" (y = {_scene.label_number(ax_[1][ky])} m)")
            ax.set_title(f"{labels.get(name, name)}{where}\n{volumes[name]:.3g} {unit}", fontsize=9)
    handles = [Patch(facecolor=colours.get(n, "tab:gray"), alpha=0.6, label=labels.get(n, n)) for n in names]
    handles += [Patch(facecolor="white", edgecolor="0.6", label="grid point outside the set"),
                Line2D([], [], color="k", marker="s", ls="", ms=4, label="frame anchors")]
    if shown:
        handles.append(Patch(facecolor="0.3", alpha=0.2, label="obstacles (projected)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
    name = robot.name or f"{robot.motion} robot"
    fig.suptitle(title or f"{name}: usable workspace = " + " ∩ ".join(labels.get(n, n) for n in names if n != "usable"),
                 fontsize=11)
    return fig


def seed_residual(study: "SeedResidualStudy") -> "Figure":
    """Max error and max path error vs EA (log-log) per experiment, the seed's measured maxima
    (dotted) and every fit on its curve (star: |p_a − p_d|; diamond: path error)."""
    from .cables import SEED_PULLEY_MAX_MM, _measure

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5))
    for (key, errors), colour in zip(study.max_error.items(), ["C0", "C1", "C2", "C3"]):
        label = f"{key[0]} {key[1]}"
        ax.loglog(study.axial_stiffness, errors * 1e3, "-", color=colour, label=f"{label}: max |e|")
        ax.loglog(study.axial_stiffness, study.max_path[key] * 1e3, "--", color=colour, label=f"{label}: max path")
        target = SEED_PULLEY_MAX_MM[key]
        ax.axhline(target, color=colour, ls=":", lw=0.8)
        for measure, marker, size, face in (("path", "D", 11, "none"), ("error", "*", 9, colour)):
            fit = study.fits.get((key[0], key[1], measure))
            if fit is not None and fit.result is not None:
                ax.plot([fit.axial_stiffness], [_measure(fit.result, measure) * 1e3], marker, ms=size, mfc=face,
                        mec=colour if face == "none" else "k", mew=1.2 if face == "none" else 0.5, zorder=5)
    ax.set_xlabel("axial stiffness EA of each model cable (N)")
    ax.set_ylabel("max tracking error (mm)")
    ax.set_title("Reflective seed robots, elastic cables: max error vs EA\n"
                 "dotted: seed's measured max; ★ fit to max |e|, ◇ fit to max path error (re-evaluated)",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig



def anchor_exaggeration(nominal: np.ndarray, change: np.ndarray) -> float:
    """The factor by which the calibration figure draws the anchor changes: the largest one
    appears as a tenth of the frame's extent (1 when nothing changed)."""
    largest = float(np.linalg.norm(change, axis=1).max()) if change.size else 0.0
    extent = float(np.ptp(nominal[:, :2], axis=0).max()) if nominal.size else 0.0
    if not (largest > 0.0 and extent > 0.0):
        return 1.0
    return 0.1 * extent / largest


def calibration(cal: "Calibration", *, level: float = 0.95) -> "Figure":
    """Residuals per sample and per cable, the nominal against the calibrated frame anchors (top
    view), and each anchor coordinate's change with its ``level`` confidence interval
    (``cal.interval(level)``; none where the coordinate was fixed)."""
    plt = _pyplot()
    residuals = cal.residuals * 1e3
    k, n = residuals.shape
    fig, grid = plt.subplots(2, 2, figsize=(13, 9))
    axes = grid.ravel()
    ax = axes[0]
    for i in range(n):
        ax.plot(np.arange(k), residuals[:, i], ".", label=f"cable {i}")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("sample")
    ax.set_ylabel("residual [mm]")
    ax.set_title("residuals per sample")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1]
    ax.boxplot([residuals[:, i] for i in range(n)])
    ax.set_xticks(range(1, n + 1), [f"cable {i}" for i in range(n)], rotation=45, fontsize=8)
    ax.set_ylabel("residual [mm]")
    ax.set_title(f"residuals per cable (rms {cal.rms * 1e3:.3f} mm)")
    nominal = np.asarray(cal.nominal_robot.frame_anchors, dtype=float)
    estimate = np.asarray(cal.robot.frame_anchors, dtype=float)
    change = estimate - nominal
    exaggeration = anchor_exaggeration(nominal, change)
    ax = axes[2]
    ax.plot(nominal[:, 0], nominal[:, 1], "o", color="0.4", label="nominal")
    shown = nominal + exaggeration * change
    ax.plot(shown[:, 0], shown[:, 1], "x", color="C3", label=f"calibrated (change x{exaggeration:.3g})")
    for i in range(nominal.shape[0]):
        ax.annotate("", xy=shown[i, :2], xytext=nominal[i, :2], arrowprops={"arrowstyle": "->", "color": "C3"})
        ax.annotate(f"{i}", nominal[i, :2], textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.set_title(f"frame anchors, top view: changes drawn {exaggeration:.3g} times their size")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax = axes[3]
    dims = change.shape[1]
    width = 0.8 / dims
    index = np.arange(nominal.shape[0])
    interval = cal.interval(level)
    where = {name: j for j, name in enumerate(cal.parameters)}
    for a in range(dims):
        half = np.array([np.nan] * len(index))
        for i in index:
            j = where.get(f"frame_anchors[{i}].{'xyz'[a]}")
            if j is not None:
                half[i] = 0.5 * (interval[j, 1] - interval[j, 0]) * 1e3
        ax.bar(index + (a - (dims - 1) / 2) * width, change[:, a] * 1e3, width, yerr=half, capsize=2,
               label="xyz"[a])
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xticks(index, [f"anchor {i}" for i in index], rotation=45, fontsize=8)
    ax.set_ylabel("calibrated - nominal [mm]")
    largest = np.abs(change).max() * 1e3 if change.size else 0.0
    ax.set_title(f"frame anchor changes (largest {largest:.2f} mm), bars: {level:.0%} intervals")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig

def plot_extensions() -> frozenset:
    """The file extensions (".png", ".pdf", ...) that matplotlib writes."""
    _pyplot()
    from matplotlib.backend_bases import FigureCanvasBase

    return frozenset(f".{ext}" for ext in FigureCanvasBase.get_supported_filetypes())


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
    mode, unit = meta.get("mode", ""), meta.get("unit", "")
    ax.set_ylabel(f"command: {mode} ({unit})" if unit else "command")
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
    ax.set_title(title or (f"closed loop: max {1e3 * result.position_error_max:.3g} mm, "
                           f"rms {1e3 * result.position_error_rms:.3g} mm"))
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
