"""``cdpr plan``: the time-optimal trajectory along waypoints within the tension limits."""

from __future__ import annotations

import argparse
from typing import Any, Dict

import numpy as np

from .common import (UsageError, check_plot, json_argument, label, load_robot, model_argument, num, plot_argument,
                     print_json, read_rows, robot_argument, save)


def figure(plan: Any, traj: Any, robot: Any) -> Any:
    """ṡ(s) against its velocity limit curve (the top of the controllable sets), and the tensions
    over time against their limits."""
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), constrained_layout=True)
    limit = np.where(np.isfinite(plan.speed_limit), plan.speed_limit, np.nan)
    top.plot(plan.grid, limit, color="C3", lw=1.0, label="velocity limit curve (the constraints at s)")
    top.plot(plan.grid, plan.controllable[:, 1], color="0.5", lw=1.0, ls="--",
             label="controllable: largest ṡ from which the end is reachable")
    top.plot(plan.grid, plan.speed, color="C0", lw=1.5, label="planned ṡ")
    top.set_xlabel("path parameter s")
    top.set_ylabel("ṡ (1/s)")
    finite = limit[np.isfinite(limit)]
    if finite.size:
        top.set_ylim(0, 1.1 * max(np.max(plan.speed), np.percentile(finite, 95)))
    top.set_title(f"time-optimal plan: {plan.duration:.4g} s on {len(plan.grid)} grid points")
    top.legend(loc="best", fontsize=8)
    t_min, t_max = robot.tension_limits
    for i in range(traj.tensions.shape[1]):
        bottom.plot(traj.time, traj.tensions[:, i], lw=1.0, label=f"cable {i}")
    for bound, name in ((t_min, "t_min"), (t_max, "t_max")):
        for value in np.unique(bound):
            bottom.axhline(value, color="k", lw=0.8, ls=":")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("tension (N)")
    bottom.set_title(f"tensions ({traj.method} distribution) and their limits (dotted)")
    bottom.legend(loc="best", fontsize=7, ncol=2)
    return fig


def cmd_plan(args: argparse.Namespace) -> int:
    """``cdpr plan ROBOT WAYPOINTS.csv``."""
    from .. import plan as make_plan

    check_plot(args.plot)
    if not (np.isfinite(args.rate) and args.rate > 0):
        raise UsageError(f"--rate: must be finite and > 0, got {args.rate}")
    robot = load_robot(args.robot, args.design)
    waypoints = read_rows(args.waypoints, robot.dof, "WAYPOINTS")
    plan = make_plan(robot, waypoints, model=args.model, grid=args.grid)
    traj = plan.sample(args.rate)
    if args.out is not None:
        n, dof = traj.tensions.shape[1], robot.dof
        header = (["time"] + [f"q{j}" for j in range(dof)] + [f"v{j}" for j in range(dof)]
                  + [f"a{j}" for j in range(dof)] + [f"t{i}" for i in range(n)] + [f"l{i}" for i in range(n)])
        table = np.column_stack([traj.time, traj.poses, traj.velocities, traj.accelerations, traj.tensions,
                                 traj.lengths])
        np.savetxt(args.out, table, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    if args.plot is not None:
        save(figure(plan, traj, robot), args.plot)
    out: Dict[str, Any] = {
        "robot": label(robot, args.robot), "motion": robot.motion, "model": args.model,
        "waypoints": int(len(waypoints)), "grid": int(len(plan.grid)), "duration": plan.duration,
        "sampled_duration": traj.duration, "rate": args.rate, "samples": int(len(traj.time)),
        "refinements": traj.refinements, "tension_min": float(traj.tensions.min()),
        "tension_max": float(traj.tensions.max()), "out": args.out,
    }
    if args.json:
        print_json(out)
    else:
        print(f"{out['robot']}: {len(waypoints)} waypoints, time-optimal duration {num(plan.duration)} s "
              f"({len(plan.grid)} grid points, {args.model} model); {len(traj.time)} samples at {num(args.rate)} Hz, "
              f"tensions {num(out['tension_min'])} .. {num(out['tension_max'])} N"
              + (f", written to {args.out}" if args.out else ""))
    return 0


def register(subparsers: Any) -> None:
    p = subparsers.add_parser("plan", help="time-optimal trajectory along waypoints within the tension limits",
                              description=cmd_plan.__doc__)
    robot_argument(p)
    p.add_argument("waypoints", metavar="WAYPOINTS.csv", help="one pose per row (a header row is allowed)")
    p.add_argument("--rate", type=float, default=1000.0, help="output sample rate in Hz (1000)")
    p.add_argument("--grid", type=int, default=1000, help="grid points along the path (1000)")
    p.add_argument("--out", metavar="FILE", help="write the samples as CSV")
    model_argument(p)
    json_argument(p)
    plot_argument(p, "ṡ(s) with its limit and the tensions over time")
    p.set_defaults(run=cmd_plan)
