"""Closed-loop Monte Carlo studies on the sweep runner: a controller built on the nominal robot
drives many seeded true plants (geometry, mass, cable EA, encoder resolution, delay drawn per
sample), one row per sample.

Every sample is a design of :func:`~cdpr.design.sweep`: the parent draws the scalar parameters
and a seed per sample (:meth:`Uncertainty.draw`), the builder (:class:`TrueRobot`) rebuilds the
sample's true robot and plant options from them (the anchor errors come from the sample's seed),
and the metric (:class:`ClosedLoop`) runs ``simulate_loop`` against it. Nothing depends on where
or in which order a sample runs, so a table is the same, bit for bit, locally, with threads and
on a Dask cluster.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..errors import InvalidInputError
from ..plant import PLANT_OPTIONS
from ..robot import Robot
from .designs import Designs
from .metrics import Metric

#: The plant keyword arguments a Monte Carlo plant takes (those of ``cdpr.Plant``); ``winches``,
#: ``encoders`` and ``tension_sensors`` are given as dicts of their constructors' arguments.
PLANT_KEYS = tuple(key for key in PLANT_OPTIONS if key != "seed")  # each sample sets its own seed
#: The columns of :class:`ClosedLoop`: properties of ``cdpr.ClosedLoopResult``.
CLOSED_LOOP_COLUMNS = ("position_error_max", "position_error_rms", "orientation_error_max", "tension_min",
                       "tension_max", "slack_events", "infeasible_steps", "saturated_steps", "fk_misses")
#: Positional arguments of the plant's parts, given as dicts.
_PARTS = {"winches": ("radius", "inertia"), "encoders": ("counts_per_turn",), "tension_sensors": ("noise",)}


def _finite(name: str, value, *, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name}: expected a number, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value >= low):
        raise InvalidInputError(f"{name}: must be finite and >= {low:g}, got {value!r}")
    return value


def _whole(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low or value > 2**31:
        raise InvalidInputError(f"{name}: expected whole numbers >= {low} (at most 2**31), got {value!r}")
    return int(value)


def _choices(name: str, value, low: int) -> Optional[Tuple[int, ...]]:
    """None, a whole number, or a sequence of them (one drawn per sample)."""
    if value is None:
        return None
    values = tuple(value) if isinstance(value, (list, tuple, np.ndarray)) else (value,)
    if not values:
        raise InvalidInputError(f"{name}: give at least one value")
    return tuple(_whole(name, v, low) for v in values)


def _ea_range(value) -> Optional[Tuple[float, float]]:
    """None (the plant's cables as given), a number (every sample) or (low, high) (uniform)."""
    if value is None:
        return None
    if isinstance(value, (list, tuple, np.ndarray)):
        if len(value) != 2:
            raise InvalidInputError(f"ea: expected a number or (low, high), got {value!r}")
        low, high = (_finite("ea", v) for v in value)
        if not 0 < low <= high:
            raise InvalidInputError(f"ea: expected 0 < low <= high, got {value!r}")
        return low, high
    ea = _finite("ea", value)
    if ea <= 0:
        raise InvalidInputError(f"ea: must be > 0, got {value!r}")
    return ea, ea


@dataclass(frozen=True)
class Uncertainty:
    """What differs between the nominal robot and each sample's true plant.

    - ``geometry_std`` (m): the std of a Gaussian error added to every coordinate of every frame
      and platform anchor (pulleys move with their anchors).
    - ``mass_error``: the relative std of the platform's mass; the inertia scales with it.
    - ``ea`` (N): the true cables' axial stiffness (elastic plant): a number, or (low, high) drawn
      uniformly. None keeps the plant's cables.
    - ``counts_per_turn``: the encoders' resolution, or a sequence drawn from uniformly; None
      reads exact angles. ``encoder_noise`` (rad): their noise std.
    - ``delay``: the measurement delay in control periods, or a sequence drawn from uniformly.
    """

    geometry_std: float = 0.0
    mass_error: float = 0.0
    ea: Any = None
    counts_per_turn: Any = None
    encoder_noise: float = 0.0
    delay: Any = 0

    def __post_init__(self):
        object.__setattr__(self, "geometry_std", _finite("geometry_std", self.geometry_std))
        object.__setattr__(self, "mass_error", _finite("mass_error", self.mass_error))
        object.__setattr__(self, "encoder_noise", _finite("encoder_noise", self.encoder_noise))
        object.__setattr__(self, "ea", _ea_range(self.ea))
        object.__setattr__(self, "counts_per_turn", _choices("counts_per_turn", self.counts_per_turn, 1))
        object.__setattr__(self, "delay", _choices("delay", self.delay, 0))
        if self.encoder_noise > 0 and self.counts_per_turn is None:
            raise InvalidInputError("encoder_noise: needs counts_per_turn (the encoders it is the noise of)")

    def names(self) -> Tuple[str, ...]:
        """The drawn parameters' columns, in the table's order."""
        names = ["seed", "geometry_rms", "mass_scale"]
        if self.ea is not None:
            names.append("axial_stiffness")
        if self.counts_per_turn is not None:
            names.append("counts_per_turn")
        names.append("delay")
        return tuple(names)

    def draw(self, robot: Robot, samples: int, seed: int) -> np.ndarray:
        """The parameters of ``samples`` samples (samples, len(names())), seeded: per sample its
        own seed (the anchor errors and the sensor noise), the rms of its anchor errors, the mass
        scale, and where given the EA, the encoder resolution and the delay."""
        rng = np.random.default_rng(seed)
        seeds = rng.integers(0, 2**32, samples)
        mass = 1.0 + self.mass_error * rng.standard_normal(samples)
        columns = [seeds.astype(float), np.array([_anchor_errors(robot, int(s), self.geometry_std)[1] for s in seeds]),
                   mass]
        if self.ea is not None:
            low, high = self.ea
            columns.append(low + (high - low) * rng.random(samples))
        if self.counts_per_turn is not None:
            columns.append(np.asarray(self.counts_per_turn, dtype=float)[rng.integers(0, len(self.counts_per_turn),
                                                                                       samples)])
        columns.append(np.asarray(self.delay, dtype=float)[rng.integers(0, len(self.delay), samples)])
        return np.column_stack(columns)


def _anchor_errors(robot: Union[Robot, dict], seed: int, std: float):
    """The frame and platform anchors of ``robot`` (a robot or its description) with errors of
    std ``std`` drawn from ``seed``, and the rms of the errors."""
    description = robot.to_dict() if isinstance(robot, Robot) else robot
    frame = np.asarray(description["frame_anchors"], dtype=float)
    platform = np.asarray(description["platform_anchors"], dtype=float)
    noise = np.random.default_rng(seed).standard_normal(frame.size + platform.size) * std
    frame = frame + noise[:frame.size].reshape(frame.shape)
    platform = platform + noise[frame.size:].reshape(platform.shape)
    return (frame, platform), float(np.sqrt(np.mean(noise**2)))


@dataclass(frozen=True)
class Sample:
    """One sample's true robot and the keyword arguments of its ``cdpr.Plant``."""

    robot: Robot
    plant: Dict[str, Any]


def _plant_kwargs(options: Mapping[str, Any], seed: int = 0) -> Dict[str, Any]:
    """``cdpr.Plant``'s keyword arguments from ``options`` (parts given as dicts)."""
    from .. import plant as _plant

    unknown = sorted(set(options) - set(PLANT_KEYS))
    if unknown:
        raise InvalidInputError(f"plant: unknown keys {unknown}; expected some of {list(PLANT_KEYS)}")
    kwargs: Dict[str, Any] = {"seed": int(seed)}
    makers = {"winches": _plant.Winches, "encoders": _plant.Encoders, "tension_sensors": _plant.TensionSensors}
    for key, value in options.items():
        if key in makers and value is not None:
            if not isinstance(value, Mapping):
                raise InvalidInputError(f"plant: {key!r} must be a dict of the arguments of cdpr.{makers[key].__name__}")
            positional = _PARTS[key]
            missing = [k for k in positional if k not in value]
            if missing:
                raise InvalidInputError(f"plant: {key!r} needs {missing}")
            value = makers[key](*[value[k] for k in positional], **{k: v for k, v in value.items()
                                                                     if k not in positional})
        kwargs[key] = value
    return kwargs


def _check_plant(options: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
    options = dict(options or {})
    _plant_kwargs(options)  # refuses a bad key or part now, not in every sample
    return options


@dataclass(frozen=True)
class TrueRobot:
    """The builder of a Monte Carlo sweep: a sample's parameters (:meth:`Uncertainty.draw`) give
    its :class:`Sample`: the nominal description with the anchor errors drawn from ``seed`` (std
    ``geometry_std``), the mass and inertia times ``mass_scale``, the cables' EA
    ``axial_stiffness``; and the plant options ``plant`` with the sample's encoders, delay and
    sensor seed. ``geometry_rms`` is the table's record of the drawn errors (they come from
    ``seed``). Picklable: it holds the nominal robot's description."""

    base: dict
    geometry_std: float = 0.0
    encoder_noise: float = 0.0
    plant: Dict[str, Any] = field(default_factory=dict)

    def __call__(self, seed: float, geometry_rms: float = 0.0, mass_scale: float = 1.0,
                 axial_stiffness: Optional[float] = None, counts_per_turn: Optional[float] = None,
                 delay: float = 0.0) -> Sample:
        description = copy.deepcopy(self.base)
        if self.geometry_std > 0:
            (frame, platform), _ = _anchor_errors(description, int(seed), self.geometry_std)
            description["frame_anchors"] = frame.tolist()
            description["platform_anchors"] = platform.tolist()
        if not mass_scale > 0:
            raise InvalidInputError(f"mass_scale: the drawn mass scale {mass_scale!r} is not > 0 (mass_error too large)")
        if mass_scale != 1.0:
            description["mass"] = description["mass"] * mass_scale
            description["inertia"] = (np.asarray(description["inertia"], dtype=float) * mass_scale).tolist()
        options = dict(self.plant)
        if axial_stiffness is not None:
            cables = dict(description.get("cables") or {})
            cables["axial_stiffness"] = float(axial_stiffness)
            description["cables"] = cables
            options["cable"] = "elastic"
        if counts_per_turn is not None:
            options["encoders"] = {"counts_per_turn": int(counts_per_turn), "noise": self.encoder_noise}
        options["delay"] = int(delay)
        return Sample(Robot.from_dict(description), _plant_kwargs(options, int(seed)))


@dataclass(frozen=True)
class ControllerFactory:
    """A picklable controller maker: ``kind`` ("computed_torque", "impedance" or "joint_pid") on the
    nominal robot with the plant's drive, cable kind and winches, critically damped at the
    bandwidth ``frequency`` (Hz): computed torque kp = ω², kd = 2ω; impedance K = m·ω², D = 2·m·ω
    (m the mass); joint PID (torque or position drives) a per-cable tension correction of
    m·ω², 2·m·ω per metre (torque) or a unit length correction (position). ``model``: the
    controller's cable model."""

    kind: str = "computed_torque"
    frequency: float = 20.0
    model: str = "point"

    def __post_init__(self):
        if self.kind not in ("computed_torque", "impedance", "joint_pid"):
            raise InvalidInputError(f"controller: {self.kind!r}: expected 'computed_torque', 'impedance' or 'joint_pid'")
        _finite("frequency", self.frequency)

    def __call__(self, robot: Robot, plant) -> Any:
        from .. import controllers

        omega = 2 * math.pi * self.frequency
        common = dict(model=self.model, drive=plant.drive, winches=plant.winches, cable=plant.cable)
        if self.kind == "computed_torque":
            return controllers.ComputedTorque(robot, [omega**2] * robot.dof, [2 * omega] * robot.dof, **common)
        m = robot.mass
        if self.kind == "impedance":
            return controllers.Impedance(robot, [m * omega**2] * robot.dof, [2 * m * omega] * robot.dof, **common)
        n = robot.n_cables
        kp, kd = ([1.0] * n, [0.0] * n) if plant.drive == "position" else ([m * omega**2] * n, [2 * m * omega] * n)
        return controllers.JointPID(robot, kp, [0.0] * n, kd, **common)


def _as_factory(controller) -> Callable[[Robot, Any], Any]:
    if isinstance(controller, str):
        return ControllerFactory(controller)
    if not callable(controller):
        raise InvalidInputError(f"controller: expected a name or a callable(robot, plant) -> controller, got {controller!r}")
    return controller


@dataclass(frozen=True)
class ClosedLoop(Metric):
    """The closed loop's metrics against one true plant: ``controller(robot, plant)`` (a
    :class:`ControllerFactory`, a name, or any picklable callable) is built on the nominal
    ``robot`` and run by ``cdpr.simulate_loop`` along ``reference`` at ``control_rate``. A design
    is a :class:`Sample` (a Monte Carlo sweep), or a Robot: the true robot with the ``plant``
    options. Columns: ``CLOSED_LOOP_COLUMNS`` (m, rad, N, counts)."""

    robot: Robot
    reference: Any
    controller: Any = "computed_torque"
    control_rate: float = 1000.0
    plant: Dict[str, Any] = field(default_factory=dict)
    columns: Tuple[str, ...] = CLOSED_LOOP_COLUMNS

    def __post_init__(self):
        if not isinstance(self.robot, Robot):
            raise InvalidInputError(f"robot: expected the nominal cdpr.Robot, got {type(self.robot).__name__}")
        object.__setattr__(self, "controller", _as_factory(self.controller))
        object.__setattr__(self, "plant", _check_plant(self.plant))
        rate = _finite("control_rate", self.control_rate)
        if rate <= 0:
            raise InvalidInputError(f"control_rate: must be > 0, got {self.control_rate!r}")
        for name in ("time", "poses", "velocities", "accelerations"):
            if not hasattr(self.reference, name):
                raise InvalidInputError(f"reference: expected a cdpr.Trajectory, got {type(self.reference).__name__}")
        if np.shape(self.reference.poses)[1:] != (self.robot.dof,):
            raise InvalidInputError(f"reference: poses of {np.shape(self.reference.poses)[1:]} coordinates, "
                                    f"the robot has {self.robot.dof}")

    def run(self, design: Union[Sample, Robot]):
        """The ``cdpr.ClosedLoopResult`` of ``design`` (a Sample or a true Robot)."""
        from ..plant import Plant, simulate_loop

        sample = design if isinstance(design, Sample) else Sample(design, _plant_kwargs(self.plant))
        plant = Plant(sample.robot, **sample.plant)
        controller = self.controller(self.robot, plant)
        return simulate_loop(plant, controller, self.reference, control_rate=self.control_rate)

    def evaluate(self, design: Union[Sample, Robot]):
        """The values of ``columns`` for ``design`` (see the class)."""
        result = self.run(design)
        return tuple(float(getattr(result, c)) for c in self.columns)

    def poses(self, robot) -> int:
        """The control steps of one run."""
        return len(self.reference.time)


def monte_carlo_designs(robot: Robot, uncertainty: Uncertainty, *, samples: int, seed: int = 0,
                        plant: Optional[Mapping[str, Any]] = None) -> Designs:
    """The samples of a Monte Carlo study as sweep designs (see :func:`monte_carlo`)."""
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot: expected a cdpr.Robot, got {type(robot).__name__}")
    samples = _whole("samples", samples, 1)
    seed = _whole("seed", seed, 0)
    drawn = sorted({"delay", "encoders", "seed"} & set(plant or {}))
    if drawn:
        raise InvalidInputError(f"plant: {drawn} are set per sample: give delay=, counts_per_turn= and seed= instead")
    if uncertainty.ea is not None and not (plant or {}).get("winches"):
        raise InvalidInputError("ea: the elastic plant needs winches and a drive, e.g. plant={'drive': 'torque', "
                                "'winches': {'radius': 0.03, 'inertia': 1e-2}}")
    builder = TrueRobot(robot.to_dict(), uncertainty.geometry_std, uncertainty.encoder_noise, _check_plant(plant))
    return Designs(builder, uncertainty.names(), uncertainty.draw(robot, samples, seed))


def monte_carlo(robot: Robot, controller, reference, *, samples: int = 100, seed: int = 0,
                geometry_std: float = 0.0, mass_error: float = 0.0, ea=None, counts_per_turn=None,
                encoder_noise: float = 0.0, delay=0, plant: Optional[Mapping[str, Any]] = None,
                control_rate: float = 1000.0, client=None, threads: Optional[int] = None,
                chunk_size: Optional[int] = None, progress=None, as_frame: bool = False):
    """A closed-loop Monte Carlo study: ``samples`` true plants drawn about the nominal ``robot``
    (see :class:`Uncertainty` for ``geometry_std``, ``mass_error``, ``ea``, ``counts_per_turn``,
    ``encoder_noise`` and ``delay``), each driven along ``reference`` by ``controller`` (a
    :class:`ControllerFactory`, its kind's name, or a picklable ``f(robot, plant) ->
    controller``) built on the nominal robot. ``plant``: the options of every sample's
    ``cdpr.Plant`` (``model``, ``cable``, ``drive``, ``winches`` as a dict, ``plant_rate``...);
    default: the point model, rigid cables, tension drives, exact sensors.

    Returns the sweep's table (:func:`cdpr.design.sweep`), one row per sample: ``design``, the
    drawn parameters (``seed``, ``geometry_rms``, ``mass_scale``, then ``axial_stiffness``,
    ``counts_per_turn`` where drawn, and ``delay``), the closed loop's ``CLOSED_LOOP_COLUMNS``
    and ``error``. The same ``seed`` gives the same table bit for bit, here (``threads=``) or on
    a Dask ``client``. ``progress=True`` shows a tqdm bar."""
    from .runner import sweep

    uncertainty = Uncertainty(geometry_std, mass_error, ea, counts_per_turn, encoder_noise, delay)
    designs = monte_carlo_designs(robot, uncertainty, samples=samples, seed=seed, plant=plant)
    metric = ClosedLoop(robot, reference, controller, control_rate, dict(plant or {}))
    return sweep(designs, [metric], client=client, threads=threads, chunk_size=chunk_size, progress=progress,
                 as_frame=as_frame)


def plot_monte_carlo(table: np.ndarray, columns: Sequence[str] = ("position_error_max", "position_error_rms"),
                     filename: Optional[str] = None, *, bins: int = 20, title: str = ""):
    """Histograms of the Monte Carlo table's ``columns`` (errors in mm, mrad), the failed samples
    counted in the title. Returns the matplotlib figure, and writes ``filename`` if given."""
    import matplotlib

    if filename is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import unit_of

    failed = int(sum(bool(e) for e in table["error"]))
    fig, axes = plt.subplots(1, len(columns), figsize=(4.2 * len(columns), 3.4), squeeze=False, layout="constrained")
    for ax, c in zip(axes[0], columns):
        scale, unit = unit_of(c)
        values = table[c][np.isfinite(table[c])] * scale
        ax.hist(values, bins=bins, color="tab:blue", alpha=0.8)
        if values.size:
            for q, style in ((50, "-"), (95, "--")):
                ax.axvline(np.percentile(values, q), color="k", ls=style, lw=1, label=f"{q}th percentile")
            ax.legend(fontsize=8)
        ax.set_xlabel(c + (f" [{unit}]" if unit else ""))
        ax.set_ylabel("samples")
        ax.grid(True, alpha=0.3)
    fig.suptitle((title + "; " if title else "") + f"{len(table)} samples" + (f", {failed} failed" if failed else ""))
    if filename is not None:
        fig.savefig(filename, dpi=110)
        plt.close(fig)
    return fig
