"""``cdpr show``, ``cdpr convert`` and ``cdpr demo``: a robot's description, its files and the presets."""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from .._core import DESIGNS
from ..errors import GeometryError
from ..text import printable
from .common import (No, UsageError, check_html, check_plot, coordinate_names, fmt, html_argument, json_argument, label,
                     load_obstacles, load_robot, model_argument, obstacles_argument, parse_pose, plot_argument,
                     print_json, robot_argument, save, tidy, tidy_toml)


def cmd_convert(args: argparse.Namespace) -> int:
    """``cdpr convert``: a robot file (or a WireX/CASPR file) written as TOML or JSON."""
    from .. import io

    out_ext = os.path.splitext(args.output)[1].lower()
    if out_ext not in (".toml", ".json"):
        raise UsageError(f"OUT: '{args.output}': write a .toml or .json robot file")
    if args.cables is not None:
        for path in (args.input, args.cables):
            if not os.path.isfile(path):
                raise UsageError(f"'{path}': no such file")
        if args.motion is not None:
            raise UsageError("--motion: CASPR files name their motion; only for WireX files")
        robot = io.read_caspr(args.input, args.cables, cable_set=args.cable_set)
    else:
        if args.cable_set is not None:
            raise UsageError("--cable-set: only with --cables (CASPR)")
        robot = load_robot(args.input, args.design, motion=args.motion, convert=True)
    robot.to_file(args.output)
    if args.json:
        print_json({"input": args.input, "cables": args.cables, "output": args.output,
                     "robot": robot.name, "motion": robot.motion, "n_cables": robot.n_cables})
    else:
        print(f"{printable(args.output)}: {printable(robot.name or 'robot')} ({robot.motion}, {robot.n_cables} cables)")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """``cdpr show``: a robot's description (and optionally its figure)."""
    robot = load_robot(args.robot, args.design)
    pose = robot.home if args.pose is None else parse_pose(robot, args.pose)
    if args.plot or args.html:
        check_plot(args.plot)
        check_html(args.html)
        if pose is None:
            raise UsageError(f"--pose: the robot has no home; give the pose to draw "
                             f"({robot.dof} numbers: {coordinate_names(robot)})")
    lengths = None
    if pose is not None:
        try:
            lengths = robot.cable_lengths(pose, model=args.model)
        except GeometryError as exc:
            raise No(f"no cable geometry at this pose: {exc}") from None
    obstacles = load_obstacles(args)
    contact = None
    if obstacles and pose is not None:
        contact = robot.interference(pose, model=args.model, obstacles=obstacles)
    if args.json:
        out = {"robot": json.loads(robot.to_json()), "pose": pose, "model": args.model, "lengths": lengths}
        if args.obstacles:
            out |= {"obstacles": len(obstacles), "free": None if contact is None else bool(contact.free),
                    "clearance": None if contact is None else float(contact.clearance)}
        print_json(out)
    else:
        t_min, t_max = robot.tension_limits
        kinds = [f"{where} {type(p).__name__}" for where, p in (("frame", robot.frame_pulleys),
                                                               ("platform", robot.platform_pulleys)) if p is not None]
        print(f"{label(robot, args.robot)}: motion {robot.motion} ({coordinate_names(robot)}), {robot.n_cables} cables, "
              f"mass {robot.mass:g} kg, pulleys: {', '.join(kinds) or 'none'}")
        print(f"  tension limits [N]  {fmt(t_min, 3)}  ..  {fmt(t_max, 3)}")
        if pose is not None:
            print(f"  pose                {fmt(pose)}")
            print(f"  lengths [m]         {fmt(lengths)}  ({args.model} model)")
        if contact is not None:
            print(f"  obstacles           {len(obstacles)}: free={bool(contact.free)}, clearance "
                  f"{fmt(contact.clearance)} m")
        print("  robot file: (numbers to 12 significant digits; cdpr convert writes the exact file)")
        for line in tidy_toml(robot.to_toml()).splitlines():
            print(f"    {line}")
    if args.plot:
        from .. import plot

        save(plot.robot(robot, pose, model=args.model, obstacles=obstacles or None), args.plot)
    if args.html:
        from .. import html

        html.robot(robot, pose, args.html, model=args.model, obstacles=obstacles or None)
        print(f"interactive view written to {args.html}", file=sys.stderr)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """``cdpr demo``: kinematics of the seed presets at their home poses."""
    from .. import presets

    np.set_printoptions(precision=6, suppress=True)
    for name, robot in (("planar", presets.seed_planar()), ("spatial", presets.seed_spatial())):
        home = robot.home
        lengths = robot.cable_lengths(home)
        fk = robot.forward_kinematics(lengths)
        print(f"{name}: {robot}")
        print(f"  home pose        {tidy(home)}")
        print(f"  point lengths    {tidy(lengths)}")
        print(f"  pulley lengths   {tidy(robot.cable_lengths(home, model='pulley'))}")
        print(f"  FK(lengths)      {tidy(fk.pose)}  converged={fk.converged} iterations={fk.iterations}")
        print(f"  structure matrix\n{tidy(robot.structure_matrix(home))}")
    return 0


def register(subparsers) -> None:
    """Adds ``convert``, ``show``, ``demo``."""
    p = subparsers.add_parser("convert", help="convert a robot (TOML, JSON, WireX, CASPR, preset) to a cdpr TOML/JSON file")
    p.add_argument("input", metavar="IN", help="robot file or preset; with --cables, a CASPR bodies XML file")
    p.add_argument("output", metavar="OUT", help="the robot file to write (.toml or .json)")
    p.add_argument("--cables", metavar="CABLES.xml", help="the CASPR cables file (IN is then the bodies file)")
    p.add_argument("--cable-set", help="the CASPR cable set (default: the file's default_cable_set)")
    p.add_argument("--motion", help="override the WireX motion pattern")
    p.add_argument("--design", choices=DESIGNS, help="design of a seed preset")
    json_argument(p)
    p.set_defaults(run=cmd_convert)

    p = subparsers.add_parser("show", help="print the robot's description and draw it")
    robot_argument(p)
    p.add_argument("--pose", nargs="+", type=float, metavar="Q", help="pose to show (default: home)")
    model_argument(p)
    obstacles_argument(p)
    plot_argument(p, "a drawing of the robot")
    html_argument(p, "the robot")
    json_argument(p)
    p.set_defaults(run=cmd_show)

    p = subparsers.add_parser("demo", help="kinematics of the seed presets at their home poses")
    p.set_defaults(run=cmd_demo)
