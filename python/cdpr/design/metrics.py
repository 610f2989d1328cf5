"""Metrics: functions of one robot, vectorised over poses with the core's batch calls."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Tuple

import numpy as np

from .. import study, trajectory as traj, workspace
from ..errors import InvalidInputError
from ..robot import Robot
from ..seed import SEED_SIZES

# Samples of one design's trajectory (10 s at 100 Hz is 1001): a bound keeps a sweep finite.
MAX_TRAJECTORY_SAMPLES = 10**6


class Metric:
    """A function of one robot giving the floats of its ``columns``. Subclasses set ``columns``
    and implement ``evaluate(robot) -> tuple``; instances must pickle (module-level classes)."""

    columns: Tuple[str, ...] = ()

    def evaluate(self, robot: Robot) -> Tuple[float, ...]:  # pragma: no cover - abstract
        """The values of ``columns`` for ``robot``."""
        raise NotImplementedError

    def poses(self, robot: Robot) -> int:
        """How many poses one evaluation computes (for the cost tables)."""
        return 0


def _region(robot: Robot, bounds, resolution: float, orientation=None) -> np.ndarray:
    """Poses on a grid of positions: ``bounds`` ((x0, x1), (y0, y1)[, (z0, z1)]), by default the error
    map's square about home (±0.15 m planar, ±0.2 m spatial, at the home height); the orientation is
    ``orientation`` or the home's."""
    home = robot.home
    if home is None:
        raise InvalidInputError("the robot has no home pose: give the region's bounds and orientation")
    dims = 2 if robot.is_planar else 3
    if bounds is None:
        span = 0.15 if robot.is_planar else 0.2
        bounds = [(home[k] - span, home[k] + span) for k in range(2)]
    axes = [np.arange(lo, hi + 0.5 * resolution, resolution) for lo, hi in bounds]
    if dims == 3 and len(axes) == 2:
        axes.append(np.array([home[2]]))
    mesh = np.meshgrid(*axes, indexing="ij")
    positions = np.stack([m.ravel() for m in mesh], axis=1)
    rotation = home[dims:] if orientation is None else np.asarray(orientation, dtype=float)
    return np.hstack([positions, np.tile(rotation, (len(positions), 1))])


def _grid_size(bounds, resolution) -> int:
    return int(np.prod([len(np.arange(lo, hi + 0.5 * resolution, resolution)) for lo, hi in bounds]))


@dataclass(frozen=True)
class FeasibleWorkspace(Metric):
    """The wrench-feasible fraction of a pose grid (:func:`cdpr.workspace.grid`: by default the
    frame's box, floor to top anchor) and its volume: the feasible points times the grid's cell volume,
    m² for planar robots, m³ for spatial ones."""

    resolution: float = 0.01
    bounds: Optional[Tuple[Tuple[float, float], ...]] = None
    model: str = "point"
    columns: Tuple[str, ...] = ("feasible_fraction", "feasible_volume")

    def evaluate(self, robot):
        """The values of ``columns`` for ``robot`` (see the class)."""
        g = workspace.grid(robot, bounds=self.bounds, resolution=self.resolution, model=self.model)
        # The grid's own cell: its steps are at most `resolution`, equal steps across the bounds.
        return g.fraction, g.volumes()["usable"]

    def poses(self, robot):
        """How many poses one evaluation computes."""
        return _grid_size(self.bounds or workspace.default_bounds(robot), self.resolution)


@dataclass(frozen=True)
class InterferenceFreeWorkspace(Metric):
    """The usable workspace: the grid points (as :class:`FeasibleWorkspace`) that are
    wrench-feasible and interference-free (cable–cable, the platform body, ``obstacles``: shapes
    or an obstacle file; ``margin`` m). Columns: the usable fraction and volume, and the
    interference-free fraction."""

    resolution: float = 0.01
    bounds: Optional[Tuple[Tuple[float, float], ...]] = None
    model: str = "point"
    obstacles: Any = None
    margin: float = 0.0
    columns: Tuple[str, ...] = ("usable_fraction", "usable_volume", "interference_free_fraction")

    def evaluate(self, robot):
        g = workspace.grid(robot, bounds=self.bounds, resolution=self.resolution, model=self.model,
                           criteria=("wrench", "interference"), obstacles=self.obstacles, margin=self.margin)
        # The grid's own cell: its steps are at most `resolution`, equal steps across the bounds.
        return g.fraction, g.volumes()["usable"], float(g.criteria["interference"].mean())

    def poses(self, robot):
        return _grid_size(self.bounds or workspace.default_bounds(robot), self.resolution)


@dataclass(frozen=True)
class TrajectoryTensions(Metric):
    """Cable tensions along a trajectory (a seed circle or rhombus about ``centre``, default the
    home; ``size`` default the seed's: 100 mm planar circle, 150 mm spatial), by inverse dynamics
    (``dynamic=True``) or statics. Columns: the min and max tension over the feasible samples,
    their ratio max/min, and the fraction of samples with feasible tensions. NaN where none is."""

    shape: str = "circle"
    size: Optional[float] = None
    centre: Optional[Tuple[float, ...]] = None
    duration: float = 10.0
    rate: float = 100.0
    model: str = "point"
    method: str = "exact"
    dynamic: bool = True
    columns: Tuple[str, ...] = ("tension_min", "tension_max", "tension_ratio", "tension_feasible")

    def __post_init__(self):
        if self.shape not in ("circle", "rhombus"):
            raise InvalidInputError(f"trajectory_tensions: shape {self.shape!r}: expected 'circle' or 'rhombus'")
        for name in ("duration", "rate"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidInputError(f"trajectory_tensions: {name} must be a finite number > 0, got {value!r}")
        if self.duration * self.rate > MAX_TRAJECTORY_SAMPLES:
            raise InvalidInputError(f"trajectory_tensions: duration x rate = {self.duration * self.rate:g} samples, "
                             f"at most {MAX_TRAJECTORY_SAMPLES} per design")

    def trajectory(self, robot):
        """The trajectory the tensions are computed along."""
        centre = robot.home if self.centre is None else np.asarray(self.centre, dtype=float)
        if centre is None:
            raise InvalidInputError("trajectory_tensions: the robot has no home pose: give the trajectory's centre")
        size = self.size
        if size is None:
            size = SEED_SIZES[("planar" if robot.is_planar else "spatial", self.shape)]
        make = traj.circle if self.shape == "circle" else traj.rhombus
        return make(centre, size, duration=self.duration, rate=self.rate, motion=robot.motion)

    def evaluate(self, robot):
        """The values of ``columns`` for ``robot`` (see the class)."""
        t = self.trajectory(robot)
        kwargs = dict(velocity=t.velocities, acceleration=t.accelerations) if self.dynamic else {}
        result = robot.tensions(t.poses, model=self.model, method=self.method, check=False, **kwargs)
        ok = np.asarray(result.feasible, dtype=bool)
        fraction = float(ok.mean())
        if not ok.any():
            return math.nan, math.nan, math.nan, fraction
        tensions = result.tensions[ok]
        lo, hi = float(tensions.min()), float(tensions.max())
        return lo, hi, (hi / lo if lo > 0 else math.inf), fraction

    def poses(self, robot):
        """How many poses one evaluation computes."""
        return int(round(self.duration * self.rate)) + 1


@dataclass(frozen=True)
class ErrorMapMetric(Metric):
    """The max and mean positioning error (m) of a point-model controller calibrated at home, over a
    region (:func:`cdpr.study.error_map`: by default ±0.15 m about home planar, ±0.2 m at the home
    height spatial). NaN points (FK failed) are left out of both."""

    resolution: float = 0.01
    bounds: Optional[Tuple[Tuple[float, float], ...]] = None
    controller: str = "point"
    columns: Tuple[str, ...] = ("error_max", "error_mean")

    def evaluate(self, robot):
        """The values of ``columns`` for ``robot`` (see the class)."""
        m = study.error_map(robot, bounds=self.bounds, resolution=self.resolution,
                            controller=self.controller)
        if np.all(np.isnan(m.error)):
            return math.nan, math.nan
        return m.max, m.mean

    def poses(self, robot):
        """How many poses one evaluation computes."""
        return len(_region(robot, self.bounds, self.resolution))


@dataclass(frozen=True)
class ConditionNumber(Metric):
    """The worst (largest) 2-norm condition number of the structure matrix over a region (the error
    map's by default), and the fraction of its poses where the geometry is defined. inf where the
    matrix loses rank."""

    resolution: float = 0.01
    bounds: Optional[Tuple[Tuple[float, float], ...]] = None
    model: str = "point"
    columns: Tuple[str, ...] = ("condition_max",)

    def evaluate(self, robot):
        """The values of ``columns`` for ``robot`` (see the class)."""
        a = robot.structure_matrix(_region(robot, self.bounds, self.resolution), model=self.model)
        a = a[np.all(np.isfinite(a), axis=(1, 2))]
        if len(a) == 0:
            return (math.nan,)
        s = np.linalg.svd(a, compute_uv=False)
        with np.errstate(divide="ignore"):
            return (float(np.max(s[:, 0] / s[:, -1])),)

    def poses(self, robot):
        """How many poses one evaluation computes."""
        return len(_region(robot, self.bounds, self.resolution))


@dataclass(frozen=True)
class Custom(Metric):
    """A user's metric: ``function(robot)`` returns a float (one column) or a mapping or sequence of
    floats, one per name in ``columns``. ``function`` must pickle to run on a cluster (a module-level
    function; Dask's cloudpickle also takes lambdas that close over nothing large)."""

    function: Callable[[Robot], Any]
    columns: Tuple[str, ...] = ()

    def __post_init__(self):
        if not self.columns:
            object.__setattr__(self, "columns", (getattr(self.function, "__name__", "metric"),))

    def evaluate(self, robot):
        """The values of ``columns`` for ``robot`` (see the class)."""
        value = self.function(robot)
        if isinstance(value, Mapping):
            return tuple(float(value[c]) for c in self.columns)
        if np.ndim(value) == 0:
            return (float(value),)
        return tuple(float(v) for v in value)


#: Built-in metrics by the name used in spec files.
METRICS = {"feasible_workspace": FeasibleWorkspace, "trajectory_tensions": TrajectoryTensions,
           "error_map": ErrorMapMetric, "condition_number": ConditionNumber,
           "interference_free_workspace": InterferenceFreeWorkspace}


def _as_metrics(metrics) -> Tuple[Metric, ...]:
    if isinstance(metrics, (Metric,)) or callable(metrics):
        metrics = [metrics]
    if isinstance(metrics, Mapping):
        metrics = [m if isinstance(m, Metric) else Custom(m, (name,)) for name, m in metrics.items()]
    out = tuple(m if isinstance(m, Metric) else Custom(m) for m in metrics)
    columns = [c for m in out for c in m.columns]
    duplicated = sorted({c for c in columns if columns.count(c) > 1})
    if duplicated:
        raise InvalidInputError(f"metrics: duplicated column names {duplicated}")
    if not out:
        raise InvalidInputError("metrics: give at least one")
    return out
