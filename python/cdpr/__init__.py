"""cdpr — kinematics, statics and dynamics of cable-driven parallel robots.

A Rust core (nalgebra) for the point-to-point model and for the real geometry over frame
pulleys and reflective platform pulleys. See the README for the conventions.

Every submodule is an attribute of the package: the light ones are imported with it, the others
(``cdpr.design``, ``cdpr.plot``, ``cdpr.bench``, ...) on first use, so that ``import cdpr`` does not
import Dask, pandas or matplotlib.
"""

import importlib as _importlib

from . import cables, calibration, interference, io, planning, presets, study, trajectory, workspace
from ._core import (CABLES, CALIBRATION_DEFAULTS, CALIBRATION_GROUPS, DESIGNS, FEASIBILITY, FK_DEFAULTS, GRAVITY, LOSSES,
                    MAX_CABLES, METHODS, MODELS, MOTIONS, PRESETS, ROUNDING, ErrorMap, Trajectory, WorkspaceGrid,
                    __version__)
from .cables import Cables, EquilibriumResult, UnstrainedResult
from .calibration import Calibration, calibrate
from .errors import CdprError, ConvergenceError, GeometryError, HardwareError, InfeasibleError, InvalidInputError
from .planning import Plan, PlannedTrajectory, PlanPath, plan
from .controllers import ComputedTorque, Impedance, JointPID, WrenchProjection, project_wrench
from .interference import Box, ConvexHull, Cylinder, InterferenceResult, Mesh, PathInterference, Sphere, read_obstacles
from .statics import TensionResult, distribute_tensions
from .robot import ControlLoop, FixedPulleys, FKResult, IKResult, LoopState, Motion, Robot, SimulationResult, SwivelPulleys
from .study import TrackingResult, tracking_error
from .plant import (ClosedLoopResult, Command, Encoders, Measurement, Plant, PlantState, Reference, TensionSensors,
                    Winches, simulate_loop)
from .runner import LoopRunner, RunReport

__all__ = [
    "Robot",
    "Motion",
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
    "CdprError",
    "InvalidInputError",
    "GeometryError",
    "ConvergenceError",
    "InfeasibleError",
    "HardwareError",
    "LoopRunner",
    "RunReport",
    "hardware",
    "log",
    "io",
    "presets",
    "trajectory",
    "workspace",
    "distribute_tensions",
    "TensionResult",
    "tracking_error",
    "TrackingResult",
    "MAX_CABLES",
    "MOTIONS",
    "METHODS",
    "MODELS",
    "CABLES",
    "LOSSES",
    "FEASIBILITY",
    "PRESETS",
    "DESIGNS",
    "GRAVITY",
    "ROUNDING",
    "FK_DEFAULTS",
    "CALIBRATION_DEFAULTS",
    "CALIBRATION_GROUPS",
    "Trajectory",
    "ErrorMap",
    "WorkspaceGrid",
    "__version__",
    "Box",
    "Sphere",
    "Cylinder",
    "Mesh",
    "ConvexHull",
    "InterferenceResult",
    "PathInterference",
    "read_obstacles",
    "interference",
    "plan",
    "Plan",
    "PlannedTrajectory",
    "PlanPath",
    "ComputedTorque",
    "JointPID",
    "Impedance",
    "WrenchProjection",
    "project_wrench",
    "controllers",
    "planning",
    "plant",
    "runner",
    "monte_carlo",
]

#: Submodules imported on first attribute access (module-level ``__getattr__``, PEP 562).
_SUBMODULES = frozenset({"bench", "cables", "cli", "controllers", "design", "errors", "examples", "hardware", "html",
                         "interference", "io", "log", "plant", "planning", "plot", "presets", "results", "robot",
                         "runner", "seed", "statics", "study", "trajectory", "workspace"})


def __getattr__(name: str):
    if name in _SUBMODULES:
        return _importlib.import_module(f"{__name__}.{name}")
    if name == "monte_carlo":  # cdpr.design.monte_carlo, imported on first use with cdpr.design
        return _importlib.import_module(f"{__name__}.design").monte_carlo
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _SUBMODULES)
