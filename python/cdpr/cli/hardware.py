"""``cdpr run`` (a controller on a machine, at a fixed rate) and ``cdpr log`` (what a run recorded)."""

from __future__ import annotations

import argparse
import math
from typing import Any, Dict

import numpy as np

from ..errors import HardwareError
from ..runner import OVERRUN_POLICIES
from .simulate import CONTROLLERS
from .common import (UsageError, answer, check_plot, json_argument, label, load_robot, model_argument, robot_argument,
                     save)

HARDWARE = ("sim", "odrive-sim", "odrive-can")


def _with_stiffness(robot, ea: float):
    if robot.cables is not None and np.all(np.isfinite(robot.cables.axial_stiffness)):
        return robot
    d = robot.to_dict()
    d["cables"] = dict(d.get("cables") or {}, axial_stiffness=ea)
    from ..robot import Robot

    return Robot.from_dict(d)


def _reference(args, robot):
    from .. import trajectory

    if args.reference in ("circle", "rhombus"):
        make = trajectory.circle if args.reference == "circle" else trajectory.rhombus
        return make(robot.home, args.size, duration=args.duration, rate=args.rate)
    data = np.loadtxt(args.reference, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != robot.dof + 1:
        raise UsageError(f"--reference {args.reference}: expected columns time and {robot.dof} pose coordinates, "
                         f"got {data.shape[1]} columns")
    from types import SimpleNamespace

    t, q = data[:, 0], data[:, 1:]
    v = np.gradient(q, t, axis=0)
    return SimpleNamespace(time=t, poses=q, velocities=v, accelerations=np.gradient(v, t, axis=0), motion=robot.motion)


def _controller(args, robot, drive, winches):
    from .. import controllers

    if args.control_law == "computed_torque":
        return controllers.ComputedTorque(robot, args.kp, args.kd, drive=drive, winches=winches)
    if args.control_law == "impedance":
        return controllers.Impedance(robot, args.kp * robot.mass, args.kd * robot.mass, drive=drive, winches=winches)
    if drive not in ("torque", "position"):
        raise UsageError("--controller joint_pid drives torque or position: add --plant-cable elastic")
    return controllers.JointPID(robot, args.kp * robot.mass, 0.0, args.kd * robot.mass, drive=drive, winches=winches)


def cmd_run(args: argparse.Namespace) -> int:
    """``cdpr run``: the controller on the machine along the reference; the run's report."""
    from .. import Plant, Winches
    from ..hardware import Simulated
    from ..runner import LoopRunner

    robot = load_robot(args.robot, args.design)
    check_plot(args.plot)
    if args.hardware != "sim" and args.plant_cable != "elastic":
        args.plant_cable = "elastic"  # ODrive nodes drive torques: the plant behind them has elastic cables
    plant_robot = _with_stiffness(robot, args.ea) if args.plant_cable == "elastic" else robot
    radius = args.radius or robot.winch_radius or 0.03
    winches = Winches(radius, args.inertia) if args.plant_cable == "elastic" else None
    drive = "tension" if args.plant_cable == "rigid" else "torque"
    reference = _reference(args, robot)
    controller = _controller(args, robot, drive, winches)
    t_min, _ = robot.tension_limits
    closers = []
    if args.hardware in ("sim", "odrive-sim"):
        plant = Plant(plant_robot, model=args.model, cable=args.plant_cable, winches=winches, drive=drive)
        plant.reset(reference.poses[0], reference.velocities[0])
        if args.hardware == "sim":
            hardware = Simulated(plant, realtime=args.realtime)
        else:
            import can

            from ..hardware import ODriveCAN, SimulatedODrive

            channel = "cdpr-dry-run"
            master, nodes = can.Bus(interface="virtual", channel=channel), can.Bus(interface="virtual", channel=channel)
            ids = list(range(robot.n_cables))
            sim = SimulatedODrive(nodes, ids, plant, period=1.0 / args.rate)
            closers += [sim.close, nodes.shutdown, master.shutdown]
            hardware = ODriveCAN(master, ids, radius=radius, t_min=t_min, mode=drive, realtime=args.realtime,
                                 estimate_timeout=1.0)
    else:
        import can

        from ..hardware import ODriveCAN

        if args.node_ids is None or len(args.node_ids) != robot.n_cables:
            raise UsageError(f"--node-ids: give {robot.n_cables} node ids, one per cable")
        bus = can.Bus(interface=args.interface, channel=args.channel)
        closers.append(bus.shutdown)
        hardware = ODriveCAN(bus, args.node_ids, radius=radius, t_min=t_min, gear_ratio=args.gear_ratio,
                             firmware=args.firmware, mode=drive)
    runner = LoopRunner(hardware, controller, reference, rate=args.rate, log=args.log, overrun=args.overrun,
                        cpu=args.cpu, priority=args.priority, spin=args.spin)
    failure = None
    try:
        report = runner.run()
    except HardwareError as exc:
        failure, report = exc, exc.report
    finally:
        for close in closers:
            close()
    out: Dict[str, Any] = {"robot": label(robot, args.robot), "hardware": args.hardware,
                           "controller": args.control_law, "rate": args.rate,
                           **{k: getattr(report, k) for k in report.__dataclass_fields__}}
    lines = [f"{out['robot']}: {args.control_law} on {args.hardware} at {args.rate:g} Hz", report.summary()]
    if args.plot:
        from .. import log as _log, plot

        if not args.log:
            raise UsageError("--plot draws the run's log: give --log FILE.mcap too")
        save(plot.run(_log.read(args.log)), args.plot)
    return answer(args, out, lines, no=None if failure is None and report.stop_reason in ("completed", "interrupted")
                  else f"the run stopped: {report.stop_reason}")


def cmd_log(args: argparse.Namespace) -> int:
    """``cdpr log summary|plot``."""
    from .. import log as _log

    run_log = _log.read(args.file)
    if args.action == "summary":
        text = _log.summary(run_log)
        timing = run_log.channels.get("/cdpr/timing", {})
        out = {"file": args.file, "metadata": run_log.metadata, "steps": len(timing.get("time", [])),
               "events": [list(e) for e in run_log.events]}
        for key in ("wake_error", "compute", "controller"):
            x = timing.get(key)
            if x is not None and np.isfinite(x).any():
                x = x[np.isfinite(x)]
                out[key] = {"p50": float(np.percentile(x, 50)), "p99": float(np.percentile(x, 99)),
                            "max": float(x.max())}
        return answer(args, out, [text])
    if not args.out:
        raise UsageError("cdpr log plot: give --out FILE.png")
    check_plot(args.out)
    from .. import plot

    save(plot.run(run_log), args.out)
    return answer(args, {"file": args.file, "out": args.out}, [f"wrote {args.out}"])


def _positive(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {text}")
    return value


def register(subparsers) -> None:
    """Adds ``run`` and ``log``."""
    p = subparsers.add_parser("run", help="run a controller on a machine (simulated, or ODrive over CAN) at a fixed rate")
    robot_argument(p)
    p.add_argument("--hardware", choices=HARDWARE, default="sim",
                   help="sim: the plant; odrive-sim: simulated ODrive nodes on a virtual CAN bus; odrive-can: real "
                        "ODrives (needs cdpr[can]) (sim)")
    p.add_argument("--controller", dest="control_law", choices=CONTROLLERS, default="computed_torque",
                   help="(computed_torque)")
    p.add_argument("--reference", default="circle",
                   help="circle, rhombus, or a CSV file with a header and columns time, pose... (circle)")
    p.add_argument("--size", type=_positive, default=0.1, help="circle diameter or rhombus side, m (0.1)")
    p.add_argument("--duration", type=_positive, default=10.0, help="seconds of circle or rhombus (10)")
    p.add_argument("--rate", type=_positive, default=1000.0, help="loop rate, Hz (1000)")
    p.add_argument("--kp", type=_positive, default=200.0, help="position gain, 1/s² (200)")
    p.add_argument("--kd", type=_positive, default=30.0, help="velocity gain, 1/s (30)")
    model_argument(p)
    p.add_argument("--plant-cable", dest="plant_cable", choices=("rigid", "elastic"), default="rigid",
                   help="the plant's cables: rigid (tension drives) or elastic (torque drives) (rigid)")
    p.add_argument("--ea", type=_positive, default=1e5, help="EA of elastic cables when the robot has none, N (1e5)")
    p.add_argument("--radius", type=_positive, help="winch drum radius, m (the robot's winch_radius, else 0.03)")
    p.add_argument("--inertia", type=_positive, default=1e-5, help="winch rotor inertia, kg·m² (1e-5)")
    p.add_argument("--realtime", action="store_true", help="pace a simulation to the wall clock")
    p.add_argument("--overrun", choices=OVERRUN_POLICIES, default="warn", help="(warn)")
    p.add_argument("--spin", type=float, default=5e-4,
                   help="how long before each deadline the loop stops sleeping and spins, s (5e-4)")
    p.add_argument("--cpu", type=int, help="pin the loop to this core (default: not pinned)")
    p.add_argument("--priority", type=int,
                   help="run the loop under SCHED_FIFO at this priority, 1-99, where the system permits "
                        "(root or CAP_SYS_NICE); a warning says when it does not (default: normal priority)")
    p.add_argument("--log", metavar="FILE.mcap", help="write every step to an MCAP log")
    p.add_argument("--plot", metavar="FILE", help="draw the log (needs --log and cdpr[plot])")
    p.add_argument("--interface", default="socketcan", help="python-can interface for odrive-can (socketcan)")
    p.add_argument("--channel", default="can0", help="CAN channel for odrive-can (can0)")
    p.add_argument("--node-ids", type=int, nargs="+", help="ODrive node ids, one per cable")
    p.add_argument("--gear-ratio", type=_positive, default=1.0, help="motor turns per drum turn (1)")
    p.add_argument("--firmware", choices=("0.5", "0.6"), default="0.6", help="ODrive firmware family (0.6)")
    json_argument(p)
    p.set_defaults(run=cmd_run)

    p = subparsers.add_parser("log", help="show what a run recorded (an MCAP log)")
    p.add_argument("action", choices=("summary", "plot"))
    p.add_argument("file", metavar="FILE.mcap")
    p.add_argument("--out", metavar="FILE", help="the figure (plot)")
    json_argument(p)
    p.set_defaults(run=cmd_log)

