"""Interactive views: one self-contained HTML file (plotly, with plotly.js embedded, so nothing
is fetched at view time) that you turn and zoom in a browser.

``robot(robot, pose, filename)`` draws the robot (frame anchors, pulleys, cables, platform);
``workspace(robot, result, filename)`` draws a ``cdpr.workspace.grid`` result with the robot at
its home. plotly is part of the ``plot`` extra (``pip install 'cdpr[plot]'``); without it both
raise ``cdpr.plot.MissingPlotDependency`` (an ``ImportError``).

Each page records what it drew in ``document.body.dataset`` once plotly has rendered it:
``cdprTraces`` (the trace names, e.g. "cable 0") and ``cdprRendered`` ("true"), so a headless
browser can check the page.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional

import numpy as np

from . import _scene
from .robot import Robot

if TYPE_CHECKING:  # pragma: no cover
    from .workspace import WorkspaceGrid

__all__ = ["robot", "workspace", "PLOTLY_HINT"]

PLOTLY_HINT = "interactive views need plotly: pip install 'cdpr[plot]'"

#: One colour per cable (cycled), so that the legend tells them apart; red is kept for contact.
_CABLES = ("#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
_INTERFERING = "#d62728"
_PLATFORM = "#ff7f0e"
_BODY = "#2ca02c"
_OBSTACLE = "#808080"
_FRAME_PULLEY = "#4d4d4d"
_PLATFORM_PULLEY = "#d62728"

# Runs after plotly has drawn the figure: records the traces and whether they were rendered.
_POST_SCRIPT = """
var gd = document.getElementById('{plot_id}');
var names = (gd.data || []).map(function (t) { return t.name || ''; });
document.body.dataset.cdprTraces = JSON.stringify(names);
var rendered = gd._fullLayout && (gd._fullLayout._has('gl3d')
    ? !!(gd._fullLayout.scene && gd._fullLayout.scene._scene && gd._fullLayout.scene._scene.glplot)
    : document.querySelectorAll('.scatterlayer .trace').length > 0);
document.body.dataset.cdprRendered = rendered ? 'true' : 'false';
"""


def _plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError:
        from .plot import MissingPlotDependency

        raise MissingPlotDependency(PLOTLY_HINT) from None
    return go


def _polyline(points: List[np.ndarray]) -> List[Optional[float]]:
    """Coordinates of several polylines in one trace, separated by None (plotly's gaps)."""
    out: List[Optional[float]] = []
    for line in points:
        out.extend(float(v) for v in line)
        out.append(None)
    return out


def _mesh(go: Any, vertices: np.ndarray, faces: Any, name: str, color: str, opacity: float) -> Any:
    """A closed 3-D body as a plotly Mesh3d (polygon faces split into triangle fans)."""
    triangles = [(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)]
    i, j, k = (np.array(c, dtype=int) for c in zip(*triangles))
    return go.Mesh3d(x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=i, j=j, k=k, name=name,
                     color=color, opacity=opacity, showlegend=True, flatshading=True)


def _robot_traces(go: Any, robot: Robot, pose: np.ndarray, model: str, scale: float,
                  obstacles: Any = None, margin: float = 0.0) -> List[Any]:
    """The robot's traces: frame anchors, frame pulleys, one trace per cable (its own colour; red
    where it interferes at ``pose``), the platform, its body and pulleys, the obstacles and, for a
    spatial robot, the floor (z = 0 when the anchors are above it), in display units."""
    ik = robot.inverse_kinematics(pose, model=model)
    obstacles = _scene.obstacle_list(obstacles)
    contact = robot.interference(pose, model=model, obstacles=obstacles, margin=margin)
    bad = (set(contact.cable_pairs.ravel().tolist()) | set(contact.platform.tolist())
           | set(contact.obstacles[:, 0].tolist()))
    n, d = robot.n_cables, 2 if robot.is_planar else 3
    rot = _scene.rotation(robot, pose)
    frame = robot.frame_anchors * scale
    platform = (pose[:d] + robot.platform_anchors @ rot.T) * scale
    frame_exits, platform_exits = ik.frame_exits * scale, ik.platform_exits * scale
    t = np.linspace(0.0, 2.0 * np.pi, 49)
    spatial = not robot.is_planar

    def line(xyz: np.ndarray, name: str, color: str, width: float = 3, dash: Optional[str] = None,
             legend: bool = True, group: Optional[str] = None) -> Any:
        style = dict(color=color, width=width, dash=dash) if dash else dict(color=color, width=width)
        common = dict(mode="lines", name=name, line=style, showlegend=legend, legendgroup=group or name)
        if spatial:
            return go.Scatter3d(x=xyz[0], y=xyz[1], z=xyz[2], **common)
        return go.Scatter(x=xyz[0], y=xyz[1], **common)

    def markers(points: np.ndarray, name: str, color: str, symbol: str, size: float, text=None) -> Any:
        common = dict(mode="markers+text" if text is not None else "markers", name=name, text=text,
                      textposition="top center", marker=dict(color=color, symbol=symbol, size=size))
        if spatial:
            return go.Scatter3d(x=points[:, 0], y=points[:, 1], z=points[:, 2], **common)
        return go.Scatter(x=points[:, 0], y=points[:, 1], **common)

    traces = [markers(frame, "frame anchors", "black", "square", 4 if spatial else 8,
                      text=[f"cable {k}" for k in range(n)])]
    for k in range(n):
        xyz = np.c_[frame_exits[k][:d], platform_exits[k][:d]]
        if k in bad:
            traces.append(line(xyz, f"cable {k}", _INTERFERING, width=7, dash="dash"))
        else:
            traces.append(line(xyz, f"cable {k}", _CABLES[k % len(_CABLES)], width=4))
    circles: List[np.ndarray] = []
    fp, pp = robot.frame_pulleys, robot.platform_pulleys
    if fp is not None:
        radius = _scene.per_cable(fp.radius, n) * scale
        if robot.is_planar:
            circles = [np.c_[a[0] + r * np.cos(t), a[1] + r * np.sin(t)].T for a, r in zip(frame, radius)]
        else:
            axes = _scene.axes_per_cable(fp.axis, n)
            circles = [c for c in _scene.swivel_circles(frame, platform_exits, axes, radius, 1.0, t)
                       if c is not None]
        if circles:
            traces.append(line(np.array([_polyline([c[i] for c in circles]) for i in range(d)]),
                               "frame pulleys", _FRAME_PULLEY, width=2))
    # The platform: the outline (planar) or the edges of the box (spatial) of its anchors.
    if robot.is_planar:
        hull = _scene.hull(platform)
        if len(hull) >= 3:
            hull = np.vstack([hull, hull[:1]])
            traces.append(go.Scatter(x=hull[:, 0], y=hull[:, 1], mode="lines", fill="toself", name="platform",
                                     line=dict(color=_PLATFORM), opacity=0.6))
    else:
        box, pairs = _scene.box_edges(robot.platform_anchors.min(axis=0), robot.platform_anchors.max(axis=0))
        world = (pose[:3] + box @ rot.T) * scale
        edges = [np.c_[world[i], world[j]].T for i, j in pairs]
        traces.append(line(np.array([_polyline([e[:, i] for e in edges]) for i in range(3)]), "platform",
                           _PLATFORM, width=4))
    traces.append(markers(platform, "platform anchors", _PLATFORM, "circle", 3 if spatial else 6))
    body = robot._platform_body_mesh()
    if body is not None:
        vertices, faces = body
        world = (pose[:d] + np.asarray(vertices)[:, :d] @ rot.T) * scale
        if spatial:
            traces.append(_mesh(go, world, faces, "platform body", _BODY, 0.35))
        else:
            outline = _scene.hull(world)
            outline = np.vstack([outline, outline[:1]])
            traces.append(go.Scatter(x=outline[:, 0], y=outline[:, 1], mode="lines", fill="toself",
                                     name="platform body", line=dict(color=_BODY), opacity=0.35))
    if spatial:
        for k, obstacle in enumerate(obstacles):
            polygons = [np.asarray(polygon, dtype=float) * scale for polygon in _scene.obstacle_polygons(obstacle)]
            starts = np.cumsum([0] + [len(polygon) for polygon in polygons])
            faces = [list(range(start, start + len(polygon))) for start, polygon in zip(starts, polygons)]
            trace = _mesh(go, np.vstack(polygons), faces, "obstacles", _OBSTACLE, 0.3)
            trace.update(legendgroup="obstacles", showlegend=k == 0)
            traces.append(trace)
        lo, hi = _scene.frame_box(robot, scale)
        if lo[2] >= 0.0:
            pad = 0.05 * float(max(hi[0] - lo[0], hi[1] - lo[1]))
            x0, x1, y0, y1 = lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad
            traces.append(go.Mesh3d(x=[x0, x1, x1, x0], y=[y0, y0, y1, y1], z=[0.0] * 4, i=[0, 0], j=[1, 2],
                                    k=[2, 3], name="floor", color="#d9d9d9", opacity=0.4, showlegend=True,
                                    hoverinfo="skip"))
    if pp is not None:
        radius = _scene.per_cable(pp.radius, n) * scale
        if robot.is_planar:
            rings = [np.c_[b[0] + r * np.cos(t), b[1] + r * np.sin(t)].T for b, r in zip(platform, radius)]
        else:
            axes = _scene.axes_per_cable(pp.axis, n) @ rot.T
            rings = [c for c in _scene.swivel_circles(platform, frame, axes, radius, -1.0, t)
                     if c is not None]
        if rings:
            traces.append(line(np.array([_polyline([c[i] for c in rings]) for i in range(d)]),
                               "platform pulleys", _PLATFORM_PULLEY, width=2))
    return traces


def _layout(robot: Robot, title: str, unit: str) -> dict:
    if robot.is_planar:
        return dict(title=title, xaxis=dict(title=f"x [{unit}]"),
                    yaxis=dict(title=f"y [{unit}] (up)", scaleanchor="x", scaleratio=1),
                    legend=dict(orientation="h", y=-0.15), template="plotly_white")
    # An oblique view from the front right and above, so that no two cables line up in depth.
    camera = dict(eye=dict(x=1.6, y=-0.95, z=0.8), up=dict(x=0, y=0, z=1))
    return dict(title=dict(text=title, x=0.5, xanchor="center"), margin=dict(l=10, r=10, t=90, b=10),
                scene=dict(xaxis_title=f"x [{unit}]", yaxis_title=f"y [{unit}]", zaxis_title=f"z [{unit}] (up)",
                           aspectmode="data", camera=camera),
                legend=dict(orientation="v", x=1.0, xanchor="right", y=0.5, bgcolor="rgba(255,255,255,0.7)"),
                template="plotly_white")


def _write(fig: Any, filename: str) -> None:
    fig.write_html(filename, include_plotlyjs=True, full_html=True, post_script=_POST_SCRIPT,
                   config={"displaylogo": False})


def robot(robot: Robot, pose: Optional[Any] = None, filename: Optional[str] = None, *, model: str = "pulley",
          title: Optional[str] = None, obstacles: Any = None, margin: float = 0.0) -> Any:
    """The robot at ``pose`` (default its home) as an interactive plotly figure: the frame
    anchors (labelled "cable 0", ...), the pulleys, one trace per cable ("cable k", from where it
    leaves the frame to where it acts on the platform, ``model`` geometry; each its own colour, red
    and dashed where it interferes with a cable, the platform body or one of the ``obstacles``,
    within ``margin``), the platform and its body, the obstacles and the floor.
    Written to ``filename`` (one self-contained .html file) if given; the figure is returned."""
    go = _plotly()
    pose = _scene.pose_to_draw(robot, pose)
    scale, unit = _scene.robot_unit(robot)
    name = robot.name or f"{robot.motion} robot"
    heading = title or (f"{name} ({robot.motion}, {robot.n_cables} cables, {_scene.model_text(robot, model)}) at pose "
                        f"({', '.join(_scene.label_number(v) for v in pose)})")
    fig = go.Figure(_robot_traces(go, robot, pose, model, scale, obstacles, margin), layout=_layout(robot, heading, unit))
    if filename is not None:
        _write(fig, filename)
    return fig


def workspace(robot: Robot, result: "WorkspaceGrid", filename: Optional[str] = None, *,
              title: Optional[str] = None) -> Any:
    """A workspace grid (``cdpr.workspace.grid``) as an interactive plotly figure: the feasible
    grid points (coloured by height for spatial robots) with the robot at its home (or at the
    grid's centre when it has none). Written to ``filename`` if given; the figure is returned."""
    go = _plotly()
    scale, unit = _scene.robot_unit(robot)
    pts = result.points * scale
    # A grid of several criteria shows where all hold: the usable workspace.
    what = "usable (all criteria)" if result.criteria is not None and len(result.criteria) > 1 else "wrench-feasible"
    if robot.is_planar:
        x, y = result.axes[0] * scale, result.axes[1] * scale
        traces = [go.Heatmap(x=x, y=y, z=result.feasible.T.astype(float), name=what,
                             colorscale=[[0, "rgb(247,252,245)"], [1, "rgb(35,139,69)"]], showscale=False,
                             zmin=0, zmax=1, hovertemplate="x %{x}, y %{y}: " + what + " %{z}<extra></extra>")]
    else:
        traces = [go.Scatter3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="markers", name=what,
                               marker=dict(size=2, color=pts[:, 2], colorscale="Viridis", opacity=0.5,
                                           colorbar=dict(title=f"z [{unit}]")))]
    home = robot.home
    if home is None:
        centre = [0.5 * (a[0] + a[-1]) for a in result.axes]
        home = np.concatenate([centre, result.orientation])
    try:
        traces += _robot_traces(go, robot, np.asarray(home, dtype=float), result.model, scale)
    except ValueError:
        pass  # no cable geometry at the home: the grid alone
    heading = title or _scene.workspace_title(robot, result).replace("\n", "<br>")
    fig = go.Figure(traces, layout=_layout(robot, heading, unit))
    if filename is not None:
        _write(fig, filename)
    return fig
