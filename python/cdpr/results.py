"""Result types of the studies and the workspace: the modules that compute them (study, cables,
workspace, design) and the one that draws them (plot) import them from here, not each other."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np

from . import presets
from ._deprecation import renamed_field
from .robot import Robot
from .seed import SEED_MEASURED

__all__ = ["TrackingResult", "Experiment", "StudyRow", "ErrorMap", "WorkspaceGrid"]


@dataclass(frozen=True)
class TrackingResult:
    """Tracking errors of one run along a trajectory (``cdpr.tracking_error``)."""

    time: np.ndarray
    desired: np.ndarray
    """Desired poses q_d (N, dof)."""
    actual: np.ndarray
    """Poses q_a the real robot reaches (N, dof)."""
    error: np.ndarray
    """|p_a − p_d| per sample, metres."""
    path_error: np.ndarray
    """Distance from p_a to the reference path per sample, metres."""
    residual: np.ndarray
    """FK length residual per sample (non-zero when n > dof and the commands are inconsistent)."""

    @property
    def max(self) -> float:
        """Largest error, metres."""
        return float(self.error.max())

    @property
    def mean(self) -> float:
        """Mean error, metres."""
        return float(self.error.mean())

    @property
    def path_max(self) -> float:
        """Largest path error, metres."""
        return float(self.path_error.max())

    @property
    def path_mean(self) -> float:
        """Mean path error, metres."""
        return float(self.path_error.mean())


@renamed_field("center", "centre")
@dataclass(frozen=True)
class Experiment:
    """One run of the study: a robot, a design, a trajectory shape and a controller model."""

    robot: str
    """"planar" or "spatial"."""
    design: str
    shape: str
    controller: str = "point"
    variant: str = ""
    """What differs from the preset (empty for the seed's own runs)."""
    build: Optional[object] = field(default=None, compare=False, repr=False)
    centre: Optional[Tuple[float, ...]] = None
    """The trajectory's centre pose (None: the robot's home)."""

    def make_robot(self) -> Robot:
        """The robot of the run: ``build()`` if given, else the seed preset of ``robot`` and ``design``."""
        if self.build is not None:
            return self.build()
        return presets.seed_planar(self.design) if self.robot == "planar" else presets.seed_spatial(self.design)

    @property
    def seed(self) -> Optional[Tuple[float, float]]:
        """The seed's measured (max, mean) error in mm for its own runs, else None."""
        if self.variant or self.controller != "point":
            return None
        return SEED_MEASURED.get((self.robot, self.design, self.shape))


@dataclass(frozen=True)
class StudyRow:
    """An experiment and its result."""

    experiment: Experiment
    result: TrackingResult


@dataclass(frozen=True)
class ErrorMap:
    """Static positioning error over a grid of positions (orientation fixed)."""

    axes: Tuple[np.ndarray, ...]
    error: np.ndarray
    """|p_a − p_d| at each grid point, metres (NaN where the geometry or FK fails)."""
    home: np.ndarray
    z: Optional[float] = None
    """The height of the horizontal slice of a spatial robot's 2-D map (None for planar maps)."""
    failed: int = 0
    """Grid points where the cable geometry is undefined or FK did not converge (NaN in ``error``)."""

    @property
    def max(self) -> float:
        """Largest error over the points where it is defined, metres."""
        return float(np.nanmax(self.error))

    @property
    def mean(self) -> float:
        """Mean error over the points where it is defined, metres."""
        return float(np.nanmean(self.error))


@dataclass(frozen=True)
class WorkspaceGrid:
    """Feasibility of every grid point; ``feasible[i, j(, k)]`` is at (axes[0][i], axes[1][j](, axes[2][k]))."""

    axes: Tuple[np.ndarray, ...]
    feasible: np.ndarray
    model: str
    orientation: np.ndarray
    """The orientation coordinates held fixed over the grid."""
    undefined: int = 0
    """Grid points where the cable geometry is undefined (a cable through its anchor or
    inside its pulley): not feasible."""
    solver_failed: int = 0
    """Grid points where the pulley model's iterative solver did not converge: counted as not
    feasible, but their feasibility is unknown (not "infeasible")."""
    criteria: Optional[Dict[str, np.ndarray]] = None
    """With ``grid(..., criteria=...)``: each criterion's mask ("wrench", "interference");
    ``feasible`` is their intersection, the usable workspace."""

    def volumes(self) -> Dict[str, float]:
        """Volume (m³; m² planar) of each criterion's region and of the usable one ("usable"):
        points times the cell volume."""
        cell = float(np.prod([a[1] - a[0] if len(a) > 1 else 1.0 for a in self.axes]))
        out = {name: float(mask.sum()) * cell for name, mask in (self.criteria or {}).items()}
        out["usable"] = float(self.feasible.sum()) * cell
        return out

    @property
    def fraction(self) -> float:
        """Fraction of the grid's points that are feasible."""
        return float(self.feasible.mean())

    @property
    def points(self) -> np.ndarray:
        """Feasible positions (M, 2 or 3)."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m[self.feasible] for m in mesh], axis=1)

    def extent(self) -> Tuple[Tuple[float, float], ...]:
        """(min, max) of the feasible positions along each axis."""
        pts = self.points
        if len(pts) == 0:
            return tuple((np.nan, np.nan) for _ in self.axes)
        return tuple((float(pts[:, k].min()), float(pts[:, k].max())) for k in range(pts.shape[1]))
