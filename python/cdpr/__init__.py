"""cdpr — kinematics, statics and dynamics of cable-driven parallel robots.

A Rust core (nalgebra) for the point-to-point model and for the real geometry over frame
pulleys and reflective platform pulleys. See the README for the conventions.
"""

from . import cables, calibration, io, presets, study, trajectory, workspace
from ._core import __version__
from .cables import Cables, EquilibriumResult, UnstrainedResult
from .calibration import Calibration, calibrate
from .errors import ConvergenceError, GeometryError, InfeasibleError
from .statics import TensionResult, distribute_tensions
from .robot import ControlLoop, FixedPulleys, FKResult, IKResult, LoopState, Robot, SimulationResult, SwivelPulleys
from .study import TrackingResult, tracking_error

__all__ = [
    "Robot",
    "Cables",
    "UnstrainedResult",
    "EquilibriumResult",
    "cables",
    "calibration",
    "calibrate",
    "Calibration",
    "FixedPulleys",
    "SwivelPulleys",
    "IKResult",
    "FKResult",
    "SimulationResult",
    "ControlLoop",
    "LoopState",
    "GeometryError",
    "ConvergenceError",
    "InfeasibleError",
    "io",
    "presets",
    "trajectory",
    "workspace",
    "distribute_tensions",
    "TensionResult",
    "tracking_error",
    "TrackingResult",
    "__version__",
]
