"""Result types of the studies and the workspace: the modules that compute them (study, cables,
workspace, design) and the one that draws them (plot) import them from here, not each other.
``TrackingResult``, ``ErrorMap`` and ``WorkspaceGrid`` are the core's (``cdpr._core``): the core
builds them, and they pickle."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

from . import presets
from ._core import ErrorMap, TrackingResult, WorkspaceGrid
from .robot import Robot
from .seed import SEED_MEASURED

__all__ = ["TrackingResult", "Experiment", "StudyRow", "ErrorMap", "WorkspaceGrid"]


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
