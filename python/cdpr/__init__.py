"""cdpr — kinematics, statics and dynamics of cable-driven parallel robots.

A Rust core (nalgebra) for the point-to-point model and for the real geometry over frame
pulleys and reflective platform pulleys. See the README for the conventions.

Every submodule is an attribute of the package: the light ones are imported with it, the others
(``cdpr.design``, ``cdpr.plot``, ``cdpr.bench``, ...) on first use, so that ``import cdpr`` does not
import Dask, pandas or matplotlib.
"""

import importlib as _importlib

from . import (cables, calibration, controllers, errors, interference, io, planning, plant, presets, robot, study,
               trajectory, workspace)
from ._core import (CABLES, CALIBRATION_DEFAULTS, CALIBRATION_GROUPS, DESIGNS, FEASIBILITY, FK_DEFAULTS, GRAVITY, LOSSES,
                    MAX_CABLES, METHODS, MODELS, MOTIONS, PRESETS, ROUNDING, ErrorMap, Trajectory, WorkspaceGrid,
                    __version__)
from .cables import Cables, EquilibriumResult, UnstrainedResult
from .calibration import Calibration, calibrate
from .controllers import *  # noqa: F403 (the names of controllers.__all__)
from .errors import *  # noqa: F403
from .planning import *  # noqa: F403
from .plant import *  # noqa: F403
from .interference import Box, ConvexHull, Cylinder, InterferenceResult, Mesh, PathInterference, Sphere, read_obstacles
from .statics import TensionResult, distribute_tensions
from .robot import ControlLoop, FixedPulleys, FKResult, IKResult, LoopState, Motion, Robot, SimulationResult, SwivelPulleys
from .study import TrackingResult, tracking_error
from .runner import LoopRunner, RunReport

__all__ = [
    "__version__",
    "cables",
    "calibration",
    "controllers",
    "hardware",
    "interference",
    "io",
    "log",
    "planning",
    "plant",
    "presets",
    "runner",
    "trajectory",
    "workspace",
    "Cables",
    "UnstrainedResult",
    "EquilibriumResult",
    "calibrate",
    "Calibration",
    "distribute_tensions",
    "TensionResult",
    "tracking_error",
    "TrackingResult",
    "LoopRunner",
    "RunReport",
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
    "monte_carlo",
]
# Each of these modules re-exports core classes only: its list is theirs.
__all__ += controllers.__all__
__all__ += errors.__all__
__all__ += planning.__all__
__all__ += plant.__all__
# These also hold helpers of their own (robot.PLANAR_MOTIONS, interference.write_stl), which stay
# in their module.
__all__ += [name for name in robot.__all__ if name not in ("MOTIONS", "PLANAR_MOTIONS")]
__all__ += [name for name in interference.__all__ if name != "write_stl"]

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
