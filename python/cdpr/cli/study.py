"""``cdpr errormap`` and ``cdpr study``: the positioning error over the workspace and along trajectories."""

from __future__ import annotations

import argparse

import numpy as np
from typing import Any, List, Tuple

from .._core import MODELS
from ..robot import Robot
from .common import UsageError, label, num, print_json, Progress, check_plot, save, load_robots, steps_text, robot_argument, json_argument, plot_argument


def cmd_errormap(args: argparse.Namespace) -> int:
    """``cdpr errormap``: the static positioning error over a grid."""
    from .. import presets
    from ..study import error_map

    check_plot(args.plot)
    groups: List[Tuple[str, List[Tuple[str, Robot]]]] = []
    if not args.robot:
        for name, make in (("seed_planar", presets.seed_planar), ("seed_spatial", presets.seed_spatial)):
            groups.append((f"{name}: point-model positioning error of three designs",
                           [("conventional", make("conventional")), ("reflective", make("reflective")),
                            ("reflective, platform r = 25 mm", make("reflective", platform_radius=0.025))]))
    else:
        for spec, robot in load_robots(args):
            if robot.home is None:
                raise UsageError(f"robot: {label(robot, spec)} has no home (the controller's calibration pose)")
            groups.append((f"{label(robot, spec)}: positioning error of a {args.controller}-model controller",
                           [(label(robot, spec), robot)]))
    total = sum(len(g[1]) for g in groups)
    bar = Progress(total, "error maps", "maps")
    rows: List[Tuple[str, List[Tuple[str, Any]]]] = []
    done = 0
    try:
        for title, items in groups:
            maps = []
            for name, robot in items:
                try:
                    maps.append((name, error_map(robot, resolution=args.resolution,
                                                 controller=args.controller)))
                except ValueError as exc:
                    if "resolution" in str(exc):
                        raise UsageError(str(exc).replace("resolution:", "--resolution:", 1)) from None
                    raise
                done += 1
                bar.count(done)
            rows.append((title, maps))
    finally:
        bar.close()
    out = [{"group": title, "name": name, "max_mm": 1e3 * m.max, "mean_mm": 1e3 * m.mean, "z": m.z,
            "home": m.home, "steps": [float(a[1] - a[0]) if len(a) > 1 else None for a in m.axes],
            "bounds": [[float(a[0]), float(a[-1])] for a in m.axes]} for title, maps in rows for name, m in maps]
    if args.json:
        print_json({"controller": args.controller, "resolution": args.resolution, "maps": out})
    else:
        for title, maps in rows:
            print(f"{title} (calibrated at home):")
            for name, m in maps:
                where = f"   slice z = {num(m.z, 4)} m" if m.z is not None else ""
                print(f"  {name:32s} max {1e3 * m.max:9.4f} mm   mean {1e3 * m.mean:9.4f} mm   "
                      f"grid step {steps_text(m.axes)}{where}")
    if args.plot:
        from .. import plot

        save(plot.error_map_rows(rows), args.plot)
    return 0


def cmd_study_cables(args: argparse.Namespace) -> int:
    """The seed's last millimetre: max error of the reflective test-beds against the cables' EA."""
    from .. import cables

    check_plot(args.plot)
    bar = Progress(4, "cable study", "experiments")
    done = [0]

    def progress(*_: object) -> None:
        done[0] += 1
        bar.count(done[0])

    try:
        study = cables.seed_residual_study(duration=args.duration, rate=args.rate, progress=progress)
    finally:
        bar.close()
    if args.json:
        print_json({"axial_stiffness": study.axial_stiffness.tolist(), "experiments": cables.study_rows(study)})
    else:
        print("Reflective seed robots with elastic cables: the EA whose max tracking error equals the "
              "seed's measurement (a hypothesis; see docs/cables.md)")
        print(cables.format_seed_residual(study))
    if args.plot:
        from .. import plot

        save(plot.seed_residual(study), args.plot)
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    """``cdpr study``: the seed's tracking-error study (or, with ``--cables``, the seed-residual study)."""
    from ..study import beyond_experiments, format_table, run_study, seed_experiments

    if args.monte_carlo is not None:
        raise UsageError("--monte-carlo: needs --closed-loop (a closed-loop study)")
    if args.cables:
        return cmd_study_cables(args)
    check_plot(args.plot)
    total = len(seed_experiments()) + (0 if args.seed_only else len(beyond_experiments()))
    bar = Progress(total, "study", "experiments")
    try:
        rows = run_study(beyond=not args.seed_only, duration=args.duration, rate=args.rate,
                         progress=bar.callback())
    finally:
        bar.close()
    if args.json:
        out = []
        for row in rows:
            e, r = row.experiment, row.result
            seed = e.seed
            out.append({"robot": e.robot, "design": e.design, "controller": e.controller, "trajectory": e.shape,
                        "variant": e.variant, "max_mm": 1e3 * r.max, "mean_mm": 1e3 * r.mean,
                        "path_max_mm": 1e3 * r.path_max, "path_mean_mm": 1e3 * r.path_mean,
                        "seed_max_mm": seed[0] if seed else None, "seed_mean_mm": seed[1] if seed else None})
        print_json({"duration": args.duration, "rate": args.rate, "rows": out})
    else:
        print("Tracking error of the seed's experiments (geometric simulation; seed §4)")
        print(format_table(rows))
    if args.plot:
        from .. import plot

        save(plot.study(rows), args.plot)
    return 0


def cmd_study_monte_carlo(args: argparse.Namespace) -> int:
    """``cdpr study --closed-loop --monte-carlo N``: the seed's spatial circle in closed loop over N
    seeded true plants (``cdpr.design.monte_carlo``)."""
    from .. import design, presets, trajectory
    from ..design.runner import _local_cluster
    from ..seed import SEED_SIZES

    check_plot(args.plot)
    robot = presets.seed_spatial(args.design)
    reference = trajectory.circle(robot.home, SEED_SIZES[("spatial", "circle")], duration=args.duration,
                                  rate=1000.0, motion=robot.motion)
    cluster = client = None
    if args.workers is not None:
        cluster, client = _local_cluster(args.workers)
    bar = Progress(args.monte_carlo, "Monte Carlo", "samples")
    try:
        table = design.monte_carlo(robot, "computed_torque", reference, samples=args.monte_carlo, seed=args.seed,
                                   geometry_std=args.geometry_std, mass_error=args.mass_error,
                                   counts_per_turn=args.counts_per_turn, delay=args.delay,
                                   plant={"model": "pulley"}, client=client,
                                   progress=lambda done, total: bar.count(done))
    finally:
        bar.close()
        if client is not None:
            client.close()
            cluster.close()
    if args.plot:
        save(design.plot_monte_carlo(table, title=f"seed spatial {args.design}, circle"), args.plot)
    errors = table["position_error_max"]
    summary = {"median_mm": 1e3 * float(np.nanmedian(errors)), "p95_mm": 1e3 * float(np.nanpercentile(errors, 95)),
               "max_mm": 1e3 * float(np.nanmax(errors))} if np.isfinite(errors).any() else {}
    if args.json:
        print_json({"robot": robot.name, "samples": args.monte_carlo, "seed": args.seed,
                    "geometry_std": args.geometry_std, "mass_error": args.mass_error, "position_error_max": summary,
                    "rows": [{name: row[name].item() if hasattr(row[name], "item") else row[name]
                              for name in table.dtype.names} for row in table]})
    else:
        print(f"{robot.name}: point-model computed torque on {args.monte_carlo} true pulley plants (circle, "
              f"{num(args.duration)} s; anchors ± {num(1e3 * args.geometry_std)} mm, mass ± {num(100 * args.mass_error)} %)")
        print(design.format_sweep(table, False))
        if summary:
            print(f"position error max: median {summary['median_mm']:.4g} mm, 95th percentile "
                  f"{summary['p95_mm']:.4g} mm, worst {summary['max_mm']:.4g} mm")
    return 1 if any(table["error"]) else 0


def monte_carlo_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``cdpr study --closed-loop --monte-carlo N``."""
    g = p.add_argument_group("closed-loop Monte Carlo (with --closed-loop)")
    g.add_argument("--monte-carlo", type=int, metavar="N", help="instead: N seeded true plants about the seed's "
                   "spatial robot, the circle in closed loop")
    g.add_argument("--design", default="reflective", choices=("conventional", "reflective"),
                   help="the seed robot's design (reflective)")
    g.add_argument("--geometry-std", type=float, default=1e-3, help="anchor-coordinate error std in m (0.001)")
    g.add_argument("--mass-error", type=float, default=0.1, help="relative mass std (0.1)")
    g.add_argument("--counts-per-turn", type=int, nargs="+", help="encoder resolutions drawn from (exact)")
    g.add_argument("--delay", type=int, nargs="+", default=[0], help="delays in control periods drawn from (0)")
    g.add_argument("--seed", type=int, default=0, help="the study's seed (0)")
    g.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N workers")


def register(subparsers) -> None:
    """Adds ``errormap``, ``study``."""
    p = subparsers.add_parser("errormap", help="static positioning error of a point-model controller over the workspace")
    robot_argument(p, many=True)
    p.add_argument("--controller", default="point", choices=MODELS,
                   help="the controller's model (point)")
    p.add_argument("--resolution", type=float, default=0.01, help="grid step in m (0.01)")
    plot_argument(p, "one figure (a row of maps per robot; by default the design comparison)")
    json_argument(p)
    p.set_defaults(run=cmd_errormap)

    p = subparsers.add_parser("study", help="the seed's tracking-error study, and beyond")
    p.add_argument("--seed-only", action="store_true", help="only the seed's experiments")
    p.add_argument("--cables", action="store_true",
                   help="instead: sweep the cables' EA and fit the seed's measured maxima (elastic cables)")
    p.add_argument("--duration", type=float, default=10.0, help="seconds per trajectory (10)")
    p.add_argument("--rate", type=float, default=100.0, help="samples per second (100)")
    monte_carlo_arguments(p)
    plot_argument(p, "the error against time")
    json_argument(p)
    p.set_defaults(run=cmd_study)
