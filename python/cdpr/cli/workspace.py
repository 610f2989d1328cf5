"""``cdpr workspace``: the wrench-feasible (and interference-free) workspace on a grid."""

from __future__ import annotations

import argparse
import sys
from .common import (No, Progress, auto_resolution, check_html, check_plot, coordinate_names, grid_size, html_argument, indexed,
                     json_argument, label, load_obstacles, load_robots, margin_argument, margin_value, model_argument,
                     num, obstacles_argument, plot_argument, print_json, robot_argument, save, steps_text)


def cmd_workspace(args: argparse.Namespace) -> int:
    """``cdpr workspace``: the wrench-feasible workspace on a grid; with --interference (or
    --obstacles) also interference-free, and the usable workspace is where both hold."""
    from ..workspace import default_bounds, grid

    check_plot(args.plot)
    check_html(args.html)
    usable = bool(args.interference or args.obstacles)
    margin = margin_value(args.margin)
    obstacles = load_obstacles(args)
    criteria = ("wrench", "interference") if usable else ("wrench",)
    robots = load_robots(args)
    steps = [args.resolution if args.resolution is not None else auto_resolution(r) for _, r in robots]
    sizes = [grid_size(r, default_bounds(r), step) for (_, r), step in zip(robots, steps)]
    bar = Progress(sum(sizes), "workspace", "poses")
    results = []
    try:
        for k, ((spec, robot), step) in enumerate(zip(robots, steps)):
            results.append(grid(robot, resolution=step, model=args.model, criteria=criteria, obstacles=obstacles,
                                margin=margin, progress=bar.callback(sum(sizes[:k]), sizes[k])))
    finally:
        bar.close()
    rows = []
    for (spec, robot), step, result in zip(robots, steps, results):
        row = {"robot": label(robot, spec), "motion": robot.motion, "model": args.model, "resolution": step,
               "steps": [float(a[1] - a[0]) if len(a) > 1 else None for a in result.axes],
               "bounds": [[float(a[0]), float(a[-1])] for a in result.axes],
               "orientation": result.orientation,
               "grid_points": int(result.feasible.size), "feasible_points": int(result.feasible.sum()),
               "fraction": result.fraction, "extent": [list(e) for e in result.extent()]}
        if usable:
            row |= {"margin": margin, "obstacles": len(obstacles), "unit": "m^2" if robot.is_planar else "m^3",
                    "volumes": result.volumes(),
                    "points": {name: int(mask.sum()) for name, mask in result.criteria.items()}
                    | {"usable": int(result.feasible.sum())}}
        rows.append(row)
    if args.json:
        print_json({"workspaces": rows})
    else:
        for row, result, (_, robot) in zip(rows, results, robots):
            turn = ""
            if len(result.orientation):
                names = coordinate_names(robot).split()[2 if robot.is_planar else 3:]
                turn = ", " + ", ".join(f"{n} = {num(v)} rad" for n, v in zip(names, result.orientation))
            head = f"{row['robot']} ({row['model']} model, grid step {steps_text(result.axes)}{turn}"
            if usable:
                v, unit = row["volumes"], row["unit"]
                print(f"{head}, margin {margin:g} m, {len(obstacles)} obstacles): wrench-feasible "
                      f"{v['wrench']:.4g} {unit}, interference-free {v['interference']:.4g} {unit}, usable "
                      f"{v['usable']:.4g} {unit} ({row['feasible_points']} of {row['grid_points']} grid points)")
            else:
                extent = ", ".join(f"{axis} \u2208 [{num(lo, 4)}, {num(hi, 4)}]"
                                   for axis, (lo, hi) in zip("xyz", row["extent"]))
                print(f"{head}): {row['feasible_points']} of {row['grid_points']} grid points feasible "
                      f"({row['fraction']:.1%}); {extent} m")
    if args.plot:
        from .. import plot

        if usable:
            for k, ((_, robot), result) in enumerate(zip(robots, results)):
                target = args.plot if len(robots) == 1 else indexed(args.plot, k)
                save(plot.usable(robot, result, obstacles=obstacles or None), target)
        else:
            save(plot.workspaces([(r, res) for (_, r), res in zip(robots, results)]), args.plot)
    if args.html:
        from .. import html

        for k, ((_, robot), result) in enumerate(zip(robots, results)):
            target = args.html if len(robots) == 1 else indexed(args.html, k)
            html.workspace(robot, result, target)
            print(f"interactive view written to {target}", file=sys.stderr)
    empty = [row["robot"] for row in rows if row["feasible_points"] == 0]
    if empty:
        flat = [row["robot"] for row, (_, robot) in zip(rows, robots)
                if usable and row["points"]["interference"] == 0 and in_one_layer(robot)]
        why = (f" ({', '.join(flat)}: a planar robot's cables all lie in its plane, where crossed cables always "
               "meet, so every crossed pair interferes; give them different layers, [cables] layer in the robot "
               "file)") if flat else ""
        raise No(f"no {'usable' if usable else 'feasible'} grid point for {', '.join(empty)}{why}")
    return 0


def in_one_layer(robot) -> bool:
    """Whether `robot` is planar with every cable in the plane z = 0 (no ``layer``)."""
    if not robot.is_planar:
        return False
    if robot.cables is None:
        return True
    layer = robot.cables.layer
    return all(float(z) == 0.0 for z in (layer if hasattr(layer, "__len__") else [layer]))


def register(subparsers) -> None:
    """Adds ``workspace``."""
    p = subparsers.add_parser("workspace", help="wrench-feasible workspace on a grid (seed Fig. 10)")
    robot_argument(p, many=True)
    model_argument(p)
    p.add_argument("--resolution", type=float, help="grid step in m (default: about 60 steps across a "
                   "planar frame, 45 across a spatial one; 0.01 for the seed presets)")
    plot_argument(p, "one figure (a row of panels per robot)")
    html_argument(p, "the workspace (one file per robot, FILE_0.html, ... for several)")
    json_argument(p)
    p.set_defaults(run=cmd_workspace)

    p.add_argument("--interference", action="store_true",
                   help="also interference-free (cable-cable, platform body, obstacles): the usable workspace")
    obstacles_argument(p)
    margin_argument(p)
