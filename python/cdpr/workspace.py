"""The wrench-feasible workspace (static equilibrium within the tension limits) on a grid."""

from __future__ import annotations

from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from .errors import InvalidInputError
from .results import WorkspaceGrid
from .robot import Robot


def default_bounds(robot: Robot) -> Tuple[Tuple[float, float], ...]:
    """The frame's bounding box; vertically from the floor (0) to the highest anchor when all
    anchors are above the floor."""
    from . import _grid

    return _grid.frame_box(robot.frame_anchors, 1 if robot.is_planar else 2)


def grid(robot: Robot, *, bounds: Optional[Sequence[Tuple[float, float]]] = None, resolution: float = 0.005,
         model: str = "point", wrench=None, orientation=None,
         progress: Optional[Callable[[int, int], None]] = None,
         criteria: Sequence[str] = ("wrench",), obstacles=None, margin: float = 0.0) -> WorkspaceGrid:
    """Wrench-feasible workspace of ``robot`` on a regular grid of positions.

    ``bounds`` is ((x0, x1), (y0, y1)[, (z0, z1)]), by default the frame's box (seed Fig. 10
    scale for the presets), and is clipped to that box. Each axis runs from its low to its high
    bound in equal steps of at most ``resolution`` (an even number of them, so the centre is a
    grid point); more than ``cdpr._grid.MAX_GRID_POINTS`` points is a ValueError, raised before
    anything is allocated. ``orientation`` fixes the rotation coordinates (default zeros).
    Points are evaluated in parallel in Rust; with ``progress``, in slices along x, calling
    ``progress(done, total)`` after each. Points without a cable geometry, and points where the
    pulley solver did not converge, are not feasible; the result counts each (``undefined``,
    ``solver_failed``).

    ``criteria``: any of ``"wrench"`` (wrench-feasible) and ``"interference"`` (interference-free
    with ``obstacles`` and ``margin``, ``model`` geometry). ``feasible`` is then the usable
    workspace, the points that meet every criterion; ``result.criteria`` holds each criterion's
    mask and ``result.volumes()`` their volumes and the intersection's.
    """
    from . import _grid

    criteria = _check_criteria(criteria)
    dims = 2 if robot.is_planar else 3
    frame = default_bounds(robot)
    bounds = frame if bounds is None else tuple(tuple(map(float, b)) for b in bounds)
    if len(bounds) != dims or any(len(b) != 2 or not b[0] < b[1] for b in bounds):
        raise InvalidInputError(f"bounds: expected {dims} pairs (low, high) with low < high, got {bounds}")
    axes = _grid.axes(_grid.clip(bounds, frame), resolution)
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
    # The core reads its outcome codes: feasible where "feasible", and the two failure counts.
    result = WorkspaceGrid._from_codes(axes, codes, model, orientation)
    if criteria == ("wrench",):
        return result
    return _with_criteria(robot, result, poses, criteria, model, obstacles, margin)


CRITERIA = ("wrench", "interference")


def _check_criteria(criteria) -> tuple:
    if isinstance(criteria, str):
        criteria = (criteria,)
    criteria = tuple(criteria)
    bad = [c for c in criteria if c not in CRITERIA]
    if bad or not criteria or len(set(criteria)) != len(criteria):
        raise InvalidInputError(f"criteria: expected distinct names from {CRITERIA}, got {criteria}")
    return criteria


def _with_criteria(robot: Robot, result: WorkspaceGrid, poses: np.ndarray, criteria: tuple, model: str,
                   obstacles, margin: float) -> WorkspaceGrid:
    shape = result.feasible.shape
    masks = {}
    if "wrench" in criteria:
        masks["wrench"] = result.feasible
    if "interference" in criteria:
        masks["interference"] = robot.interference_free(poses, model=model, obstacles=obstacles,
                                                        margin=margin).reshape(shape)
    # ``feasible`` becomes the masks' intersection, the usable workspace.
    return result._with_criteria(masks)

