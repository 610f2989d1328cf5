"""The boundary between a control loop and a machine, with ros2_control's lifecycle.

A :class:`Hardware` is ``unconfigured`` when made; ``configure()`` makes it ``inactive``,
``activate()`` makes it ``active`` (only then do ``read`` and ``write`` work), ``deactivate()``
brings it back to ``inactive`` through its safe state. Any failure inside ``read`` or ``write``
(a lost node, an axis error, a refused frame) puts it in the ``error`` state: the drives are put
in their safe state first, then the error is raised as a :class:`HardwareError` that says why.

The safe state holds the platform: minimum cable tension (tension, torque and velocity drives)
or the last position (position drives). It never lets a cable go slack on purpose.
"""

from __future__ import annotations

import abc
import math

import numpy as np

from .. import _core
from ..errors import HardwareError, InvalidInputError

__all__ = ["Hardware", "HardwareError", "STATES"]

#: The lifecycle states, in order.
STATES = ("unconfigured", "inactive", "active", "error")


class Hardware(abc.ABC):
    """A machine that a controller drives: winches that read angles and take commands.

    Subclasses implement ``_configure``, ``_activate``, ``_read``, ``_write`` and ``_safe_stop``
    and set ``n_cables`` and ``command_modes``; the public methods add the lifecycle checks,
    the command checks and the error handling, so that every subclass fails the same way.
    """

    #: The drive modes this machine accepts, by name ("tension", "torque", "position", "velocity").
    command_modes: tuple[str, ...] = ()
    #: True when the machine runs on the wall clock (the loop runner must pace it); False when it
    #: is a simulation that advances by the period it is given.
    realtime: bool = True

    def __init__(self, n_cables: int, mode: str):
        self.n_cables = int(n_cables)
        self._state = "unconfigured"
        self._mode = None
        self._error: str | None = None
        self.set_mode(mode)

    # -- lifecycle -------------------------------------------------------------------------

    @property
    def state(self) -> str:
        """``"unconfigured"``, ``"inactive"``, ``"active"`` or ``"error"``."""
        return self._state

    @property
    def error(self) -> str | None:
        """Why the machine is in the ``error`` state (None otherwise)."""
        return self._error

    @property
    def mode(self) -> str:
        """The drive mode that ``write`` expects."""
        return self._mode

    def configure(self) -> None:
        if self._state == "active":
            raise HardwareError("configure: the hardware is active; deactivate() it first")
        self._guarded("configure", self._configure)
        self._state = "inactive"
        self._error = None

    def activate(self) -> None:
        if self._state == "unconfigured":
            self.configure()
        if self._state == "error":
            raise HardwareError(f"activate: the hardware is in the error state ({self._error}); configure() it again")
        if self._state == "active":
            return
        self._guarded("activate", self._activate)
        self._state = "active"

    def deactivate(self) -> None:
        """Puts the drives in their safe state and the machine in ``inactive`` (or keeps ``error``).

        Always safe to call, in any state, any number of times."""
        if self._state in ("active", "error"):
            try:
                self._safe_stop()
            finally:
                if self._state == "active":
                    self._state = "inactive"

    def set_mode(self, mode: str) -> None:
        """Switches the drive mode; refuses a mode the machine does not support."""
        if mode not in self.command_modes:
            raise InvalidInputError(
                f"mode: {type(self).__name__} supports {', '.join(map(repr, self.command_modes))}, got {mode!r}"
            )
        if self._state == "active" and mode != self._mode:
            self._guarded("set_mode", lambda: self._switch_mode(mode))
        self._mode = mode

    # -- the loop's two calls --------------------------------------------------------------

    def read(self, time: float, period: float):
        """What the sensors read now (a ``cdpr.Measurement``)."""
        self._require_active("read")
        return self._guarded("read", lambda: self._read(float(time), float(period)))

    def write(self, time: float, period: float, command) -> None:
        """Sends one command (a ``cdpr.Command`` in the machine's mode) for the next period."""
        self._require_active("write")
        mode = getattr(command, "mode", None)
        if mode != self._mode:
            raise InvalidInputError(f"command: the hardware is in {self._mode!r} mode, the command is {mode!r}")
        if type(command) is _core.Command:  # finite by construction (the core checks it)
            if command.n_cables != self.n_cables:
                self._fail(f"write: the command has {command.n_cables} cables, the machine {self.n_cables}")
        else:
            values = np.asarray(command.values, dtype=float)
            if values.shape != (self.n_cables,) or not np.isfinite(values).all():
                self._fail(f"write: command values must be {self.n_cables} finite numbers, got {values!r}")
        self._guarded("write", lambda: self._write(float(time), float(period), command))

    def true_pose(self):
        """The platform's true pose when the machine knows it (a simulation), else None."""
        return None

    # -- what a subclass provides ----------------------------------------------------------

    def _configure(self) -> None:
        pass

    def _activate(self) -> None:
        pass

    def _switch_mode(self, mode: str) -> None:
        pass

    @abc.abstractmethod
    def _read(self, time: float, period: float): ...

    @abc.abstractmethod
    def _write(self, time: float, period: float, command) -> None: ...

    @abc.abstractmethod
    def _safe_stop(self) -> None: ...

    # -- error handling --------------------------------------------------------------------

    def _require_active(self, what: str) -> None:
        if self._state != "active":
            detail = f" ({self._error})" if self._state == "error" else ""
            raise HardwareError(f"{what}: the hardware is {self._state}{detail}; activate() it first")

    def _guarded(self, what: str, call):
        try:
            return call()
        except HardwareError as exc:
            self._fail(str(exc), cause=exc)
        except Exception as exc:  # a driver's failure, whatever its type, ends in the safe state
            self._fail(f"{what}: {type(exc).__name__}: {exc}", cause=exc)

    def _fail(self, message: str, cause: BaseException | None = None):
        """Safe state first, then the error state, then the exception."""
        self._error = message
        try:
            self._safe_stop()
        except Exception as stop_exc:  # report both: the fault and the failed safe stop
            message = f"{message}; the safe stop failed too: {type(stop_exc).__name__}: {stop_exc}"
            self._error = message
        self._state = "error"
        raise HardwareError(message) from cause


def hold_values(mode: str, angles, radius, t_min, gear_ratio=1.0):
    """The safe-state command values and feed-forward per cable for a drive mode: minimum tension
    (tension), the torque that holds it (torque, and as feed-forward of position and velocity
    drives), the last angle (position) or rest (velocity). Winch side, before any gearing."""
    t_min = np.broadcast_to(np.asarray(t_min, dtype=float), np.shape(angles))
    radius = np.broadcast_to(np.asarray(radius, dtype=float), np.shape(angles))
    hold_torque = radius * t_min
    if mode == "tension":
        return t_min.copy(), np.zeros_like(hold_torque)
    if mode == "torque":
        return hold_torque.copy(), np.zeros_like(hold_torque)
    if mode == "position":
        return np.array(angles, dtype=float), hold_torque.copy()
    if mode == "velocity":
        return np.zeros_like(hold_torque), hold_torque.copy()
    raise InvalidInputError(f"mode: unknown drive mode {mode!r}")


def finite_or_raise(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise InvalidInputError(f"{name}: must be finite, got {value}")
    return value
