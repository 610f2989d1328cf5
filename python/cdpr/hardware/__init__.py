"""The boundary between a control loop and a machine: the :class:`Hardware` interface (ros2_control's
lifecycle), a simulated machine (:class:`Simulated`, a :class:`cdpr.Plant` behind the interface) and
ODrive motor controllers over CAN (:class:`ODriveCAN`, and :class:`SimulatedODrive` for a dry run).
The ODrive classes need the ``can`` extra (python-can); they load on first use."""

from __future__ import annotations

import importlib as _importlib

from ..errors import HardwareError
from .base import STATES, Hardware
from .simulated import Simulated

__all__ = ["Hardware", "HardwareError", "STATES", "Simulated", "ODriveCAN", "SimulatedODrive", "cansimple"]

_LAZY = {"ODriveCAN": ".odrive", "SimulatedODrive": ".odrive_sim", "cansimple": ".cansimple"}


def __getattr__(name: str):
    if name in _LAZY:
        module = _importlib.import_module(_LAZY[name], __name__)
        return module if name == "cansimple" else getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
