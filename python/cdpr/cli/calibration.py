"""``cdpr calibrate ROBOT SAMPLES.csv``: self-calibration from the command line.

SAMPLES.csv has one row per sample and one column per cable (one header line of column names
may come first); POSES.csv one row per sample and one column per pose coordinate, NaN or
empty for unknown. The report prints each parameter's nominal value, estimate, change and
standard deviation, and the residual RMS per cable.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, List, Optional

import numpy as np

from .._core import DESIGNS, MODELS
from ..errors import InvalidInputError
from .common import read_rows
from ..calibration import DEFAULT_LOSS_SCALE, GROUPS, LOSSES, Calibration, calibrate


def _list(text: Optional[str]) -> List[str]:
    if not text:
        return []
    # Parameter and group names hold no commas.
    return [item.strip() for item in text.split(",") if item.strip()]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The `calibrate` subcommand's arguments."""
    p.add_argument("robot", metavar="ROBOT", help="nominal robot file (.toml, .json) or preset")
    p.add_argument("samples", metavar="SAMPLES.csv", help="readings: one row a sample, one column a cable (m)")
    p.add_argument("--design", choices=DESIGNS, help="design of a seed preset")
    p.add_argument("--poses", metavar="POSES.csv", help="known poses: one row a sample, NaN or empty for unknown")
    p.add_argument("--free", default="frame_anchors,offsets",
                   help=f"comma-separated groups to estimate, of {', '.join(GROUPS)} (frame_anchors,offsets)")
    p.add_argument("--fix", default="", help="comma-separated coordinates held at nominal, e.g. "
                   "frame_anchors[0].x,frame_anchors[0].y")
    p.add_argument("--reference", nargs="+", type=float, metavar="R",
                   help="the pose where every reading is zero (its coordinates, like --pose)")
    p.add_argument("--model", default=None, choices=MODELS,
                   help="cable model (the robot's own: pulley when it has pulleys)")
    p.add_argument("--loss", default=LOSSES[0], choices=LOSSES, help=f"loss ({LOSSES[0]})")
    p.add_argument("--loss-scale", type=float, help=f"robust loss scale, m ({DEFAULT_LOSS_SCALE:g})")
    p.add_argument("--max-iterations", type=int, default=None, help="iteration bound (the core's default)")
    p.add_argument("--starts", type=int, default=0, help="further seeded random starts (0)")
    p.add_argument("--units", default="m", choices=("m", "mm"),
                   help="unit of the readings, --reference and the JSON's lengths (m); the table is in mm")
    p.add_argument("--firmware", choices=("M669", "M665"),
                   help="also print the fitted anchors as a Hangprinter firmware line (4 cables)")
    p.add_argument("--out", metavar="FILE", help="write the calibrated robot to FILE (.toml or .json)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE", help="draw the residuals and the anchors to FILE (needs cdpr[plot])")


def _report(cal: Calibration, unit: str = "m") -> dict[str, Any]:
    """The JSON report; lengths in ``unit`` (its "unit" key), cost and objective in unit²."""
    f = 1e3 if unit == "mm" else 1.0

    def length(name: str, value: float) -> float:
        return float(value) if name.startswith("gains") else float(value) * f

    return {
        "unit": unit,
        "parameters": [
            {"name": name, "nominal": length(name, nominal), "estimate": length(name, value),
             "change": length(name, value - nominal), "std": length(name, std) if np.isfinite(std) else None}
            for name, nominal, value, std in zip(cal.parameters, cal.nominal, cal.values, cal.std)
        ],
        "rms_per_cable": [float(v) * f for v in cal.rms_per_cable],
        "offsets": [float(v) * f for v in cal.offsets],
        "gains": [float(v) for v in cal.gains],
        "cost": cal.cost * f * f,
        "objective": cal.objective * f * f,
        "rms": cal.rms * f,
        "sigma": cal.sigma * f if np.isfinite(cal.sigma) else None,
        "converged": cal.converged,
        "iterations": cal.iterations,
        "message": cal.message,
        "outliers": [int(k) for k in cal.outliers],
        "warnings": list(cal.warnings),
    }




def run(args: argparse.Namespace) -> int:
    """Runs `cdpr calibrate`."""
    from .common import UsageError, check_plot as _check_plot, load_robot, parse_pose, print_json

    robot = load_robot(args.robot, args.design)
    _check_plot(args.plot)
    if args.out is not None and os.path.splitext(args.out)[1].lower() not in (".toml", ".json"):
        raise UsageError(f"--out: '{args.out}': use a .toml or .json file")
    scale = 1e-3 if args.units == "mm" else 1.0
    readings = read_rows(args.samples, robot.n_cables, "SAMPLES.csv", blank=float("nan")) * scale
    poses = None
    if args.poses:
        poses = read_rows(args.poses, robot.dof, "POSES.csv", blank=float("nan"))
        if poses.shape[0] != readings.shape[0]:
            raise InvalidInputError(f"{args.poses}: {poses.shape[0]} rows, but {args.samples} has {readings.shape[0]}")
    reference = None
    if args.reference is not None:
        reference = np.array(parse_pose(robot, args.reference, "--reference"), dtype=float)
        reference[: 2 if robot.motion in ("2T", "1R2T") else 3] *= scale  # its position, not its angles
    cal = calibrate(
        robot,
        readings,
        poses=poses,
        reference=reference,
        free=_list(args.free),
        fixed=_list(args.fix),
        model=args.model,
        loss=args.loss,
        loss_scale=args.loss_scale,
        max_iterations=args.max_iterations,
        starts=args.starts,
    )
    if args.out:
        cal.robot.to_file(args.out)
        print(f"calibrated robot written to {args.out}", file=sys.stderr)
    if args.plot:
        from .. import plot

        plot.save(plot.calibration(cal), args.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    line = cal.firmware(args.firmware) if args.firmware else None
    if args.json:
        report = _report(cal, args.units)
        if line is not None:
            report["firmware"] = line
        print_json(report)
    else:
        print(cal.summary())
        if line is not None:
            print(line)
    return 0 if cal.converged else 1


def register(subparsers) -> None:
    """Adds ``calibrate``."""
    p = subparsers.add_parser("calibrate", help="self-calibration: the robot's geometry from its cable readings")
    add_arguments(p)
    p.set_defaults(run=run)
