"""The plant (the robot as it really is), the signals between a controller and a machine, and
the closed loop. The classes are the Rust core's (``cdpr._core``); conventions, "Plant and closed
loop"."""

from __future__ import annotations

from ._core import (
    ClosedLoopResult,
    Command,
    Encoders,
    Measurement,
    Plant,
    PlantState,
    Reference,
    TensionSensors,
    Winches,
    simulate_loop,
)

__all__ = [
    "Command",
    "Measurement",
    "Reference",
    "Winches",
    "Encoders",
    "TensionSensors",
    "Plant",
    "PlantState",
    "simulate_loop",
    "ClosedLoopResult",
]
