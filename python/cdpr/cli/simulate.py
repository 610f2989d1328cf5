"""``cdpr simulate``: a controller against the plant in closed loop; ``cdpr study --closed-loop``:
the seed's experiments in closed loop."""

from __future__ import annotations

import argparse
import math
from typing import Any, Dict


from .._core import MODELS
from ..plant import PLANT_OPTIONS
from .common import (UsageError, answer, check_plot, json_argument, label, load_robot, num, plot_argument,
                     robot_argument, save)

CONTROLLERS = ("computed_torque", "joint_pid", "impedance")
#: The reference paths (cdpr.trajectory's).
SHAPES = ("circle", "rhombus")
#: The plant-file keys (JSON or TOML): those of ``cdpr.Plant`` and its parts.
PLANT_KEYS = PLANT_OPTIONS


def register(subparsers) -> None:
    """Adds ``simulate``, and ``--closed-loop`` to ``study``."""
    p = subparsers.add_parser("simulate", help="a controller against the true robot (the plant) in closed loop")
    robot_argument(p)
    p.add_argument("--controller", dest="control_law", default="computed_torque", choices=CONTROLLERS,
                   help="the controller (computed_torque)")
    p.add_argument("--plant", metavar="FILE",
                   help="plant file (.json or .toml) with keys " + ", ".join(PLANT_KEYS)
                   + " (default: the robot with pulleys, rigid cables, tension drives, exact sensors)")
    p.add_argument("--controller-model", default="point", choices=MODELS,
                   help="the controller's cable model (point)")
    p.add_argument("--shape", default="circle", choices=SHAPES, help="reference path (circle)")
    p.add_argument("--size", type=float, default=None,
                   help="diameter or side in m (default: the seed's size for the seed presets, else 0.1)")
    p.add_argument("--duration", type=float, default=10.0, help="seconds (10)")
    p.add_argument("--control-rate", type=float, default=1000.0, help="Hz (1000)")
    p.add_argument("--frequency", type=float, default=20.0, help="the controller's bandwidth ω_n/2π in Hz (20)")
    plot_argument(p, "pose error, tensions and winch torques against time")
    json_argument(p)
    p.set_defaults(run=cmd_simulate)

    study = subparsers.choices.get("study")
    if study is not None:
        study.add_argument("--closed-loop", action="store_true",
                           help="instead: the seed's experiments with a point-model computed-torque controller "
                                "on the true pulley plant, and the effect of gains, elasticity, encoders and delay")
        previous = study.get_default("run")

        def run_study(args: argparse.Namespace) -> int:
            return cmd_study_closed_loop(args) if args.closed_loop else previous(args)

        study.set_defaults(run=run_study)


def _plant_options(path: str) -> Dict[str, Any]:
    import json
    import os

    from .. import Encoders, TensionSensors, Winches

    ext = os.path.splitext(path)[1].lower()
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as error:
        raise UsageError(f"--plant: cannot read '{path}': {error.strerror}") from None
    try:
        if ext == ".json":
            table = json.loads(raw)
        elif ext == ".toml":
            import tomllib

            table = tomllib.loads(raw.decode())
        else:
            raise UsageError(f"--plant: '{path}': expected a .json or .toml file")
    except (ValueError, UnicodeDecodeError) as error:
        raise UsageError(f"--plant: '{path}': {error}") from None
    if not isinstance(table, dict):
        raise UsageError("--plant: expected a table of plant options")
    unknown = sorted(set(table) - set(PLANT_KEYS))
    if unknown:
        raise UsageError(f"--plant: unknown keys {', '.join(unknown)} (expected {', '.join(PLANT_KEYS)})")
    options = dict(table)
    for key, make in (("winches", Winches), ("encoders", Encoders), ("tension_sensors", TensionSensors)):
        if key in options:
            value = options[key]
            if not isinstance(value, dict):
                raise UsageError(f"--plant: '{key}' must be a table")
            positional = {"winches": ("radius", "inertia"), "encoders": ("counts_per_turn",),
                          "tension_sensors": ()}[key]
            try:
                options[key] = make(*[value[k] for k in positional],
                                    **{k: v for k, v in value.items() if k not in positional})
            except KeyError as error:
                raise UsageError(f"--plant: '{key}' needs {error.args[0]}") from None
            except TypeError as error:
                raise UsageError(f"--plant: '{key}': {error}") from None
    return options


def _controller(name: str, robot, plant, model: str, frequency: float):
    from .. import controllers

    omega = 2 * math.pi * frequency
    dof = robot.dof
    cable, drive = plant.cable, plant.drive
    common = dict(model=model, drive=drive, winches=plant.winches, cable=cable)
    if name == "computed_torque":
        return controllers.ComputedTorque(robot, [omega ** 2] * dof, [2 * omega] * dof, **common)
    if name == "impedance":
        stiffness = robot.mass * omega ** 2
        return controllers.Impedance(robot, [stiffness] * dof, [2 * robot.mass * omega] * dof, **common)
    if drive == "tension":
        raise UsageError("--controller joint_pid: commands winch torques or angles; give a --plant with "
                         "cable = 'elastic' and drive = 'torque' or 'position'")
    n = robot.n_cables
    if drive == "position":
        # A length correction: the drive's servo follows the corrected angle.
        kp, kd = [1.0] * n, [0.0] * n
    else:
        # A tension correction per cable: the platform's mass at the bandwidth, critically damped.
        kp, kd = [robot.mass * omega ** 2] * n, [2 * robot.mass * omega] * n
    return controllers.JointPID(robot, kp, [0.0] * n, kd, **common)


def cmd_simulate(args: argparse.Namespace) -> int:
    from .. import Plant, simulate_loop, trajectory
    from ..seed import SEED_SIZES

    check_plot(args.plot)
    robot = load_robot(args.robot, args.design)
    if robot.home is None:
        raise UsageError("robot: needs a home pose (the reference's centre)")
    options = _plant_options(args.plant) if args.plant else {"model": "pulley" if robot.has_pulleys else "point"}
    plant = Plant(robot, **options)
    controller = _controller(args.control_law, robot, plant, args.controller_model, args.frequency)
    name = (robot.name or "").rsplit("_", 1)[0]
    kind = {"seed_planar": "planar", "seed_spatial": "spatial"}.get(name)
    size = args.size if args.size is not None else SEED_SIZES.get((kind, args.shape), 0.1)
    make = trajectory.circle if args.shape == "circle" else trajectory.rhombus
    reference = make(robot.home, size, duration=args.duration, rate=args.control_rate, motion=robot.motion)
    result = simulate_loop(plant, controller, reference, control_rate=args.control_rate)
    out = {
        "robot": label(robot, args.robot), "controller": args.control_law, "controller_model": args.controller_model,
        "plant": {"model": plant.model, "cable": plant.cable, "drive": plant.drive, "plant_rate": plant.plant_rate,
                  "delay": plant.delay},
        "shape": args.shape, "size": size, "duration": args.duration, "control_rate": args.control_rate,
        "position_error_max": result.position_error_max, "position_error_rms": result.position_error_rms,
        "orientation_error_max": result.orientation_error_max, "tension_min": result.tension_min,
        "tension_max": result.tension_max, "slack_events": result.slack_events,
        "infeasible_steps": result.infeasible_steps, "saturated_steps": result.saturated_steps,
        "fk_misses": result.fk_misses, "controller_time_mean": result.controller_time_mean,
    }
    lines = [
        f"{out['robot']}: {args.control_law} ({args.controller_model} model) on the {plant.model} plant, "
        f"{plant.cable} cables, {plant.drive} drives; {args.shape} {num(size)} m, {num(args.duration)} s at "
        f"{num(args.control_rate)} Hz",
        f"position error: max {num(1e3 * result.position_error_max)} mm, rms {num(1e3 * result.position_error_rms)} mm",
        f"orientation error: max {num(1e3 * result.orientation_error_max)} mrad",
        f"tensions: {num(result.tension_min)} to {num(result.tension_max)} N; slack events {result.slack_events}; "
        f"infeasible steps {result.infeasible_steps}; saturated steps {result.saturated_steps}; "
        f"FK misses {result.fk_misses}",
        f"controller: {num(1e6 * result.controller_time_mean)} µs per step",
    ]
    if args.plot:
        save(result.plot(), args.plot)
    return answer(args, out, lines)


def cmd_study_closed_loop(args: argparse.Namespace) -> int:
    from ..plant import closed_loop_study, format_closed_loop_study
    from .study import cmd_study_monte_carlo

    if getattr(args, "monte_carlo", None) is not None:
        return cmd_study_monte_carlo(args)
    if getattr(args, "plot", None):
        raise UsageError("--plot: not available with --closed-loop")
    rows = closed_loop_study(duration=args.duration)
    lines = ["The seed's experiments in closed loop: a point-model computed-torque controller on the true pulley "
             "plant (errors in mm; see docs/closed_loop.md)", format_closed_loop_study(rows)]
    return answer(args, {"experiments": rows}, lines)


__all__ = ["register", "CONTROLLERS"]
