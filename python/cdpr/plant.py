"""The plant (the robot as it really is), the signals between a controller and a machine, and
the closed loop. The classes are the Rust core's (``cdpr._core``); conventions, "Plant and closed
loop"."""

from __future__ import annotations

import inspect
import math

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
from .errors import CdprError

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

#: The keyword options of ``Plant(robot, *, ...)``, read from the core's signature (plant files and
#: Monte Carlo plants take these keys).
PLANT_OPTIONS = tuple(name for name, p in inspect.signature(Plant).parameters.items() if p.kind is p.KEYWORD_ONLY)

# -- the seed in closed loop ------------------------------------------------------------------

#: Stiff computed-torque gains of the closed-loop study: ω_n = 2π·20 rad/s, critically damped.
STIFF_GAINS = ((2 * math.pi * 20.0) ** 2, 2 * 2 * math.pi * 20.0)
#: The winches of the elastic variants (assumed: the seed does not give its motors' inertia).
STUDY_WINCH_INERTIA = 1e-5


def _with_cables(robot, axial_stiffness: float):
    d = robot.to_dict()
    d["cables"] = {"axial_stiffness": axial_stiffness}
    from .robot import Robot

    return Robot.from_dict(d)


def closed_loop_run(robot, trajectory, *, gains=STIFF_GAINS, cable: str = "rigid", encoders=None, delay: int = 0,
                    control_rate: float = 1000.0, plant_rate: float = 10_000.0):
    """One closed-loop run of the seed's study: a point-model ``ComputedTorque`` on the true
    pulley plant of ``robot`` (rigid cables and tension drives, or elastic cables of
    ``robot.cables`` with torque drives on winches of the robot's winch radius and
    ``STUDY_WINCH_INERTIA``), exact sensors unless ``encoders``/``delay`` say otherwise."""
    from .controllers import ComputedTorque

    kp, kd = gains
    dof = robot.dof
    if cable == "rigid":
        plant = Plant(robot, model="pulley", encoders=encoders, delay=delay, plant_rate=plant_rate)
        controller = ComputedTorque(robot, [kp] * dof, [kd] * dof, model="point")
    else:
        winches = Winches(robot.winch_radius, STUDY_WINCH_INERTIA)
        plant = Plant(robot, model="pulley", cable="elastic", winches=winches, drive="torque", encoders=encoders,
                      delay=delay, plant_rate=plant_rate)
        controller = ComputedTorque(robot, [kp] * dof, [kd] * dof, model="point", drive="torque", winches=winches,
                                    cable="elastic")
    return simulate_loop(plant, controller, trajectory, control_rate=control_rate)


def closed_loop_study(*, duration: float = 10.0, progress=None) -> list:
    """The seed's experiments in closed loop (rows of dicts, errors in mm): the open-loop study's
    maximum error next to the closed loop's at stiff gains with exact sensors, rigid cables;
    then, on the spatial robots' circle, how gains, cable elasticity, encoder quantisation and
    delay change it."""
    from . import study, trajectory as traj
    from .seed import SEED_SIZES

    jobs = []
    for experiment in study.seed_experiments():
        jobs.append((experiment, "seed", {}))
    for design in ("conventional", "reflective"):
        spatial = study.Experiment("spatial", design, "circle")
        for variant, options in (
            ("soft gains (ω_n = 2π·2 rad/s)", {"gains": ((2 * math.pi * 2.0) ** 2,
                                                          2 * 2 * math.pi * 2.0)}),
            ("encoders 4096 counts/turn", {"encoders": Encoders(4096)}),
            ("encoders 65536 counts/turn", {"encoders": Encoders(65536)}),
            ("delay 1 period", {"delay": 1}),
            ("delay 3 periods", {"delay": 3}),
            ("elastic, EA = 1e4 N", {"cable": "elastic", "axial_stiffness": 1e4}),
            ("elastic, EA = 1e3 N", {"cable": "elastic", "axial_stiffness": 1e3}),
        ):
            jobs.append((spatial, variant, options))
    rows = []
    for k, (experiment, variant, options) in enumerate(jobs):
        options = dict(options)
        robot = experiment.make_robot()
        make = traj.circle if experiment.shape == "circle" else traj.rhombus
        trajectory = make(robot.home, SEED_SIZES[(experiment.robot, experiment.shape)], duration=duration,
                          rate=1000.0, motion=robot.motion)
        open_loop = study.tracking_error(robot, trajectory, home=robot.home)
        ea = options.pop("axial_stiffness", None)
        if ea is not None:
            robot = _with_cables(robot, ea)
        try:
            result = closed_loop_run(robot, trajectory, **options)
            row = {"max_mm": 1e3 * result.position_error_max, "rms_mm": 1e3 * result.position_error_rms,
                   "infeasible_steps": result.infeasible_steps, "saturated_steps": result.saturated_steps,
                   "fk_misses": result.fk_misses, "slack_events": result.slack_events, "error": None}
        except CdprError as error:  # a run the plant or controller refuses is a row that says why
            row = {"max_mm": None, "rms_mm": None, "infeasible_steps": None, "saturated_steps": None,
                   "fk_misses": None, "slack_events": None, "error": str(error)}
        rows.append({"robot": experiment.robot, "design": experiment.design, "shape": experiment.shape,
                     "variant": variant, "open_loop_max_mm": 1e3 * open_loop.max, **row})
        if progress is not None:
            progress(k + 1, len(jobs))
    return rows


def format_closed_loop_study(rows) -> str:
    """The study's rows as a text table."""
    header = f"{'robot':8} {'design':13} {'shape':8} {'variant':30} {'open max':>10} {'closed max':>11} " \
             f"{'closed rms':>11} {'infeasible':>10} {'fk miss':>8} {'slack':>6}"
    lines = [header, "-" * len(header)]

    def mm(value):
        return "—" if value is None else ("<1e-6" if value < 1e-6 else f"{value:.4g}")

    for r in rows:
        lines.append(f"{r['robot']:8} {r['design']:13} {r['shape']:8} {r['variant'][:30]:30} "
                     f"{mm(r['open_loop_max_mm']):>10} {mm(r['max_mm']):>11} {mm(r['rms_mm']):>11} "
                     f"{'—' if r['infeasible_steps'] is None else r['infeasible_steps']:>10} "
                     f"{'—' if r['fk_misses'] is None else r['fk_misses']:>8} "
                     f"{'—' if r['slack_events'] is None else r['slack_events']:>6}")
        if r["error"]:
            lines.append(f"    refused: {r['error']}")
    return "\n".join(lines)
