"""A :class:`cdpr.Plant` behind the :class:`~cdpr.hardware.Hardware` interface."""

from __future__ import annotations

import numpy as np

from .. import _core
from .base import Hardware, hold_values

__all__ = ["Simulated"]


class Simulated(Hardware):
    """The plant as a machine: ``read`` is ``plant.measure()``, ``write`` holds the command for one
    period and advances the plant by it (the zero-order hold of ``cdpr.simulate_loop``).

    ``realtime=False`` (the default) runs as fast as the computer allows, on the plant's own clock;
    ``realtime=True`` tells the loop runner to pace it to the wall clock, as it would a real robot.
    The mode is the plant's drive mode. The safe state holds the platform: minimum tensions, the
    torque that holds them, or the last angles.
    """

    def __init__(self, plant, *, realtime: bool = False):
        self.plant = plant
        self.command_modes = (plant.drive,)
        self.realtime = bool(realtime)
        super().__init__(plant.robot.n_cables, plant.drive)
        t_min, _ = plant.robot.tension_limits
        self._t_min = np.asarray(t_min, dtype=float)
        self.last_command = None
        self._radius = np.asarray(plant.winches.radius, dtype=float) if plant.winches is not None else None

    def _read(self, time: float, period: float):
        return self.plant.measure()

    def _write(self, time: float, period: float, command) -> None:
        self.plant.step(command, period)
        self.last_command = command

    def _safe_stop(self) -> None:
        radius = self._radius if self._radius is not None else np.zeros(self.n_cables)
        values, feedforward = hold_values(self.mode, self.plant.state.angles, radius, self._t_min)
        # The plant applies a command only while it is stepped: the hold is kept as the command in
        # force (``last_command``) for whoever advances the plant next.
        self.last_command = _core.Command(self.mode, values, feedforward=feedforward)

    def true_pose(self):
        return self.plant.state.pose
