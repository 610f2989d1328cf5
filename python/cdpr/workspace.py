"""The wrench-feasible workspace (static equilibrium within the tension limits) on a grid."""

from __future__ import annotations

from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from ._core import FEASIBILITY
from .errors import InvalidInputError
from .results import WorkspaceGrid  # noqa: F401 (cdpr.workspace.WorkspaceGrid as before)
from .robot import Robot


def default_bounds(robot: Robot) -> Tuple[Tuple[float, float], ...]:
    """The frame's bounding box; vertically from the floor (0) to the highest anchor when all
    anchors are above the floor."""
    anchors = robot.frame_anchors
    lo, hi = anchors.min(axis=0), anchors.max(axis=0)
    vertical = 1 if robot.is_planar else 2
    if lo[vertical] > 0:
        lo = lo.copy()
        lo[vertical] = 0.0
    return tuple((float(a), float(b)) for a, b in zip(lo, hi))


def grid(robot: Robot, *, bounds: Optional[Sequence[Tuple[float, float]]] = None, resolution: float = 0.005,
         model: str = "point", wrench=None, orientation=None,
         progress: Optional[Callable[[int, int], None]] = None) -> WorkspaceGrid:
    """Wrench-feasible workspace of ``robot`` on a regular grid of positions.

    ``bounds`` is ((x0, x1), (y0, y1)[, (z0, z1)]), by default the frame's box (seed Fig. 10
    scale for the presets). ``orientation`` fixes the rotation coordinates (default zeros).
    Points are evaluated in parallel in Rust; with ``progress``, in slices along x, calling
    ``progress(done, total)`` after each. Points without a cable geometry, and points where the
    pulley solver did not converge, are not feasible; the result counts each (``undefined``,
    ``solver_failed``).
    """
    if not (np.isfinite(resolution) and resolution > 0):
        raise InvalidInputError(f"resolution: must be finite and > 0, got {resolution}")
    dims = 2 if robot.is_planar else 3
    bounds = default_bounds(robot) if bounds is None else tuple(tuple(map(float, b)) for b in bounds)
    if len(bounds) != dims or any(len(b) != 2 or not b[0] < b[1] for b in bounds):
        raise InvalidInputError(f"bounds: expected {dims} pairs (low, high) with low < high, got {bounds}")
    axes = tuple(np.arange(b[0], b[1] + 0.5 * resolution, resolution) for b in bounds)
    n_rot = robot.dof - dims
    orientation = np.zeros(n_rot) if orientation is None else np.asarray(orientation, dtype=float)
    if orientation.shape != (n_rot,):
        raise InvalidInputError(f"orientation: expected shape ({n_rot},) for motion {robot.motion}, got {orientation.shape}")
    mesh = np.meshgrid(*axes, indexing="ij")
    positions = np.stack([m.ravel() for m in mesh], axis=1)
    poses = np.hstack([positions, np.tile(orientation, (len(positions), 1))])
    if progress is None:
        codes = robot._wrench_feasibility(poses, model=model, wrench=wrench)
    else:
        chunks = np.array_split(np.arange(len(poses)), len(axes[0]))
        parts = []
        for k, chunk in enumerate(chunks):
            parts.append(robot._wrench_feasibility(poses[chunk], model=model, wrench=wrench))
            progress(k + 1, len(chunks))
        codes = np.concatenate(parts)
    feasible = (codes == FEASIBILITY["feasible"]).reshape(mesh[0].shape)
    return WorkspaceGrid(axes, feasible, model, orientation,
                         undefined=int(np.count_nonzero(codes == FEASIBILITY["no_geometry"])),
                         solver_failed=int(np.count_nonzero(codes == FEASIBILITY["solver_failed"])))


def plot_workspace(robot: Robot, result: WorkspaceGrid, filename: Optional[str] = None, *, title: str = ""):
    """Planar: the feasible region with the frame pulleys. Spatial: a horizontal slice at the
    home height, a vertical x–z slice through y = 0, and the feasible volume
    (``cdpr.plot.workspace``). Written to ``filename`` if given; the figure is returned otherwise."""
    from . import plot

    fig = plot.workspace(robot, result, title=title)
    if filename is None:
        return fig
    plot.save(fig, filename)
    return None
