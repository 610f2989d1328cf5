"""``cdpr ik``, ``cdpr fk`` and ``cdpr tensions``: kinematics and statics at one pose."""

from __future__ import annotations

import argparse
import math

import numpy as np

from .._core import CABLES, FK_DEFAULTS, METHODS
from ..errors import GeometryError
from .common import UsageError, load_robot, label, num, small, fmt, answer, parse_pose, coordinate_names, no_geometry, robot_argument, model_argument, json_argument


def cmd_ik_cables(args: argparse.Namespace, robot, pose) -> int:
    """IK with cable mechanics: the unstrained lengths L0 that hold the pose."""
    if args.cable == "sagging" and args.model != "point":
        raise UsageError(f"--cable sagging: sagging cables have only the point model, not --model {args.model}")
    if robot.cables is None:
        raise UsageError(f"--cable {args.cable}: the robot has rigid cables (give it a [cables] table)")
    model = args.model
    try:
        result = robot.unstrained_lengths(pose, cable=args.cable, model=model, method=args.method)
    except GeometryError as exc:
        no_geometry(args, robot, pose, model, exc, cable=args.cable, method=args.method)
    out = {"robot": label(robot, args.robot), "motion": robot.motion, "model": model, "cable": args.cable,
           "method": args.method, "pose": pose, "unstrained_lengths": result.lengths, "tensions": result.tensions,
           "forces": result.forces, "feasible": bool(result.feasible), "iterations": int(result.iterations)}
    return answer(args, out, [
        f"{out['robot']} ({robot.motion}, {model} model, {args.cable} cables) at pose {fmt(pose)}",
        f"  unstrained lengths L0 [m]  {fmt(result.lengths)}",
        f"  tensions [N]               {fmt(result.tensions)}",
        f"  feasible={bool(result.feasible)}",
    ], None if result.feasible else "no tensions within the limits hold this pose")


def cmd_ik(args: argparse.Namespace) -> int:
    """``cdpr ik``: cable lengths (and unstrained lengths) at poses."""
    robot = load_robot(args.robot, args.design)
    pose = parse_pose(robot, args.pose)
    if args.cable != "rigid":
        return cmd_ik_cables(args, robot, pose)
    if args.method != "exact":
        raise UsageError(f"--method {args.method}: only with --cable elastic or sagging")
    try:
        ik = robot.inverse_kinematics(pose, model=args.model)
    except GeometryError as exc:
        no_geometry(args, robot, pose, args.model, exc)
    angles = None
    if robot.winch_radius is not None and robot.home is not None:
        angles = robot.actuator_angles(pose, model=args.model)
    out = {"robot": label(robot, args.robot), "motion": robot.motion, "model": args.model, "pose": pose,
           "defined": True, "lengths": ik.lengths, "free_lengths": ik.free_lengths, "directions": ik.directions,
           "frame_exits": ik.frame_exits, "platform_exits": ik.platform_exits, "angles": angles}
    lines = [f"{out['robot']} ({robot.motion}, {args.model} model) at pose {fmt(pose)}",
             f"  lengths [m]        {fmt(ik.lengths)}"]
    if args.model == "pulley" and robot.has_pulleys:
        lines.append(f"  free lengths [m]   {fmt(ik.free_lengths)}")
    if angles is not None:
        lines.append(f"  winch angles [rad] {fmt(angles)}  (from home)")
    return answer(args, out, lines)


def cmd_fk(args: argparse.Namespace) -> int:
    """``cdpr fk``: the pose from cable lengths."""
    robot = load_robot(args.robot, args.design)
    lengths = np.asarray(args.lengths, dtype=float)
    if lengths.shape != (robot.n_cables,):
        raise UsageError(f"lengths: the robot has {robot.n_cables} cables, got {len(lengths)} lengths")
    bad = [k for k, v in enumerate(lengths) if not (math.isfinite(v) and v >= 0)]
    if bad:
        raise UsageError(f"lengths: cable {bad[0]}: a cable length must be finite and >= 0 m, "
                         f"got {num(lengths[bad[0]])}")
    if not (math.isfinite(args.max_residual) and args.max_residual > 0):
        raise UsageError(f"--max-residual: must be a finite number of metres > 0, got {args.max_residual}")
    guess = None if args.guess is None else parse_pose(robot, args.guess, "--guess")
    fk = robot.forward_kinematics(lengths, model=args.model, guess=guess, max_residual=args.max_residual)
    out = {"robot": label(robot, args.robot), "motion": robot.motion, "model": args.model, "lengths": lengths,
           "pose": fk.pose, "converged": bool(fk.converged), "iterations": int(fk.iterations),
           "residual": float(fk.residual), "max_residual": args.max_residual}
    return answer(args, out, [
        f"{out['robot']} ({robot.motion}, {args.model} model)",
        f"  pose ({coordinate_names(robot)})  {fmt(fk.pose)}",
        f"  converged={bool(fk.converged)}  iterations={int(fk.iterations)}  residual{small(fk.residual, 'm')}",
    ], None if fk.converged else f"forward kinematics did not converge (residual {float(fk.residual):.3e} m)")


def cmd_tensions(args: argparse.Namespace) -> int:
    """``cdpr tensions``: feasible cable tensions at a pose."""
    robot = load_robot(args.robot, args.design)
    pose = parse_pose(robot, args.pose)
    wrench = None if args.wrench is None else np.asarray(args.wrench, dtype=float)
    if wrench is not None and wrench.shape != (robot.dof,):
        raise UsageError(f"--wrench: {robot.motion} needs {robot.dof} numbers, got {len(wrench)}")
    try:
        result = robot.tensions(pose, model=args.model, method=args.method, wrench=wrench, check=False)
    except GeometryError as exc:
        no_geometry(args, robot, pose, args.model, exc, method=args.method)
    t_min, t_max = robot.tension_limits
    out = {"robot": label(robot, args.robot), "motion": robot.motion, "model": args.model, "pose": pose,
           "method": result.method, "defined": True, "feasible": bool(result.feasible), "tensions": result.tensions,
           "residual": float(result.residual), "iterations": int(result.iterations),
           "t_min": t_min, "t_max": t_max}
    return answer(args, out, [
        f"{out['robot']} ({robot.motion}, {args.model} model, method {result.method}) at pose {fmt(pose)}",
        f"  tensions [N]  {fmt(result.tensions, 4)}",
        f"  feasible={bool(result.feasible)}  residual |A t - w|{small(result.residual)}",
    ], None if result.feasible else "no tensions within the limits hold this pose")


def register(subparsers) -> None:
    """Adds ``ik``, ``fk``, ``tensions``."""
    p = subparsers.add_parser("ik", help="inverse kinematics: cable lengths of a pose")
    robot_argument(p)
    p.add_argument("pose", nargs="+", type=float, metavar="POSE", help="pose coordinates (m, rad)")
    model_argument(p)
    p.add_argument("--cable", default="rigid", choices=CABLES,
                   help="cable mechanics: elastic or sagging give the unstrained lengths L0 that hold the pose "
                        "(needs the robot's [cables] table; sagging uses the point model)")
    p.add_argument("--method", default="exact", choices=METHODS,
                   help="tension method for --cable (exact)")
    json_argument(p)
    p.set_defaults(run=cmd_ik)

    p = subparsers.add_parser("fk", help="forward kinematics: the pose of cable lengths")
    robot_argument(p)
    p.add_argument("lengths", nargs="+", type=float, metavar="LENGTH", help="one length per cable (m)")
    p.add_argument("--guess", nargs="+", type=float, metavar="Q", help="start pose (default: a grid search)")
    p.add_argument("--max-residual", type=float, default=FK_DEFAULTS["max_residual"],
                   help=f"largest length misfit that counts as converged, m ({FK_DEFAULTS['max_residual']:g})")
    model_argument(p)
    json_argument(p)
    p.set_defaults(run=cmd_fk)

    p = subparsers.add_parser("tensions", help="cable tensions holding a pose in static equilibrium")
    robot_argument(p)
    p.add_argument("pose", nargs="+", type=float, metavar="POSE", help="pose coordinates (m, rad)")
    p.add_argument("--method", default="exact", choices=METHODS, help="tension distribution (exact)")
    p.add_argument("--wrench", nargs="+", type=float, metavar="W", help="external wrench on the platform")
    model_argument(p)
    json_argument(p)
    p.set_defaults(run=cmd_tensions)
