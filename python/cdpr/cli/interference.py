"""``cdpr interference``: interference at one pose (cable–cable, cable–platform body,
cable–obstacle, platform body–obstacle)."""

from __future__ import annotations

import argparse
from typing import Any, Dict, List

import numpy as np

from ..errors import GeometryError
from .common import (answer, fmt, json_argument, label, load_obstacles, load_robot, margin_argument, margin_value,
                     model_argument, no_geometry, obstacles_argument, parse_pose, robot_argument)


def _rows(array: Any) -> List[Any]:
    """An index array as JSON: a list of ints (one index per entry) or of [i, j] pairs."""
    return np.asarray(array, dtype=np.int64).tolist()


def cmd_interference(args: argparse.Namespace) -> int:
    """``cdpr interference``: whether a pose is free, its clearance and what touches what."""
    robot = load_robot(args.robot, args.design)
    pose = parse_pose(robot, args.pose)
    margin = margin_value(args.margin)
    obstacles = load_obstacles(args)
    try:
        result = robot.interference(pose, model=args.model, obstacles=obstacles, margin=margin)
    except GeometryError as exc:
        no_geometry(args, robot, pose, args.model, exc, free=False)
    out: Dict[str, Any] = {"robot": label(robot, args.robot), "motion": robot.motion, "model": args.model,
                           "pose": pose, "margin": margin, "obstacles": len(obstacles), "defined": True,
                           "free": bool(result.free), "clearance": float(result.clearance),
                           "cable_pairs": _rows(result.cable_pairs), "platform": _rows(result.platform),
                           "cable_obstacles": _rows(result.obstacles),
                           "platform_obstacles": _rows(result.platform_obstacles),
                           "unchecked": _rows(result.unchecked)}
    lines = [f"{out['robot']} ({robot.motion}, {args.model} model, margin {margin:g} m, {len(obstacles)} obstacles) "
             f"at pose {fmt(pose)}",
             f"  free={out['free']}  clearance {fmt(out['clearance'])} m"]
    for key, what in (("cable_pairs", "cable pairs touching (cable, cable)"),
                      ("platform", "cables touching the platform body (cable)"),
                      ("cable_obstacles", "cables touching obstacles (cable, obstacle)"),
                      ("platform_obstacles", "platform body touching obstacles (obstacle)"),
                      ("unchecked", "cable pairs not checked (cable, cable)")):
        if out[key]:
            lines.append(f"  {what}: {' '.join(str(tuple(row)) if isinstance(row, list) else str(row) for row in out[key])}")
    return answer(args, out, lines, None if result.free else "the pose interferes")


def register(subparsers) -> None:
    """Adds ``interference``."""
    p = subparsers.add_parser("interference", help="interference at one pose: cables, platform body, obstacles")
    robot_argument(p)
    p.add_argument("pose", nargs="+", type=float, metavar="POSE", help="pose coordinates (m, rad)")
    model_argument(p)
    obstacles_argument(p)
    margin_argument(p)
    json_argument(p)
    p.set_defaults(run=cmd_interference)
