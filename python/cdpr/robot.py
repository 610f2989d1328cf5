"""The robot and its per-pose functions. ``Robot`` is the Rust core's robot itself
(``cdpr._core.Robot``); this module only re-exports it with its pulley and result types."""

from __future__ import annotations

from ._core import (
    ControlLoop,
    FixedPulleys,
    FKResult,
    IKResult,
    LoopState,
    Motion,
    Robot,
    SimulationResult,
    SwivelPulleys,
)

from ._core import MOTIONS

#: Names of the planar motion patterns.
PLANAR_MOTIONS = tuple(m.name for m in Motion.all() if m.is_planar)

__all__ = [
    "Robot",
    "FixedPulleys",
    "SwivelPulleys",
    "IKResult",
    "FKResult",
    "SimulationResult",
    "ControlLoop",
    "LoopState",
    "Motion",
    "MOTIONS",
    "PLANAR_MOTIONS",
]
