"""cdpr - the command line (console script cdpr, or python -m cdpr).

ROBOT is a robot file (.toml, .json, WireX .wcrfx) or a preset name: seed_planar,
seed_spatial (optionally :conventional or :reflective, e.g. seed_spatial:reflective; or give
--design) and example_6dof. Example robot files ship with the package: python -m cdpr.examples
lists them.

Exit codes: 0 success, 1 when the answer is "no" (FK did not converge, tensions infeasible,
an empty workspace, a pose without cable geometry), 2 bad usage or bad input (cdpr without a
command prints its usage on stderr and exits 2). Errors are one line on stderr. --json prints
one JSON object on stdout, also when the answer is "no". Cables are numbered from 0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import warnings
from typing import Any, Callable, Dict, List, NoReturn, Optional, Sequence, Tuple

import numpy as np

from .text import printable
from .errors import ConvergenceError, GeometryError, InfeasibleError
from .robot import Robot

from ._core import DESIGNS, METHODS, PRESETS
PLOT_EXTENSIONS = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp")
PROG = "cdpr"


class UsageError(Exception):
    """Bad usage or bad input: exit code 2."""


class No(Exception):
    """The answer is "no" (infeasible, no convergence): exit code 1, after the output."""


# -- helpers ---------------------------------------------------------------------------------

def load_robot(spec: str, design: Optional[str] = None, *, motion: Optional[str] = None,
               convert: bool = False) -> Robot:
    """A robot from a file (by extension) or a preset name (``name[:design]``)."""
    from . import io, presets

    name, _, suffix = spec.partition(":")
    if name in PRESETS and not os.path.exists(spec):
        if suffix and design is not None and suffix != design:
            raise UsageError(f"--design {design}: contradicts the robot '{spec}' (give one of them)")
        chosen = suffix or design
        if name == "example_6dof":
            if suffix or design is not None:
                raise UsageError(f"robot: example_6dof has no designs, got '{suffix or design}'")
            return presets.example_6dof()
        chosen = chosen or "conventional"
        if chosen not in DESIGNS:
            raise UsageError(f"robot: design must be one of {', '.join(DESIGNS)}, got '{chosen}'")
        make = presets.seed_planar if name == "seed_planar" else presets.seed_spatial
        return make(chosen)
    if not os.path.exists(spec):
        raise UsageError(f"robot: '{spec}' is neither a file nor a preset ({', '.join(PRESETS)})")
    if os.path.isdir(spec):
        raise UsageError(f"robot: '{spec}' is a directory")
    if design is not None:
        raise UsageError(f"--design: only for the seed presets, not for the robot file '{spec}'")
    ext = os.path.splitext(spec)[1].lower()
    if ext in (".toml", ".json"):
        if motion is not None:
            raise UsageError("--motion: only for WireX and CASPR files (a robot file names its motion)")
        return Robot.from_file(spec)
    if ext == ".wcrfx":
        return io.read_wirex(spec, motion=motion)
    if ext == ".xml":
        if convert:
            raise UsageError(f"IN: '{spec}' looks like a CASPR bodies file: give its cables file too, "
                             f"--cables CABLES.xml")
        raise UsageError(f"robot: '{spec}' looks like a CASPR file; convert it first: "
                         f"{PROG} convert BODIES.xml --cables CABLES.xml OUT.toml")
    raise UsageError(f"robot: '{spec}': unknown extension '{ext}' (expected .toml, .json or .wcrfx)")


def _label(robot: Robot, spec: str) -> str:
    """The robot's name (or file's stem) as the CLI prints it: non-printable characters escaped."""
    return printable(robot.name or os.path.splitext(os.path.basename(spec))[0])


def _tidy(values: Any) -> Any:
    """Rounding noise (|v| < 5e-13) to 0 and no negative zeros, for printing."""
    arr = np.asarray(values, dtype=float)
    return np.where(np.abs(arr) < 5e-13, 0.0, arr) + 0.0


def _num(value: float, digits: int = 6) -> str:
    """One human-facing number: ``digits`` significant digits, no rounding noise, no -0."""
    v = float(_tidy(value))
    return f"{v:.{digits}g}" if math.isfinite(v) else str(v)


_FLOAT = re.compile(r"(?<![\w.\"])-?\d+\.\d+(?:[eE][-+]?\d+)?(?![\w.])")


def _tidy_toml(text: str) -> str:
    """A TOML text for reading: floats to 12 significant digits (no 0.00011624999999999999)."""
    def short(match: "re.Match[str]") -> str:
        value = float(match.group(0))
        text = f"{value:.12g}"
        return text if any(c in text for c in ".en") else text + ".0"
    return _FLOAT.sub(short, text)


def _small(value: float, unit: str = "") -> str:
    """A residual after its name: " = 4.404e-01 N", or " < 1e-12 (rounding)" where it is rounding."""
    v = float(value)
    unit = f" {unit}" if unit else ""
    return f" < 1e-12{unit} (rounding)" if 0 <= v < 1e-12 else f" = {v:.3e}{unit}"


def _fmt(values: Any, digits: int = 6) -> str:
    arr = np.atleast_1d(_tidy(values))
    return "  ".join(f"{round(float(v), digits) + 0.0:.{digits}f}" if math.isfinite(v) else str(v) for v in arr)


def _jsonable(obj: Any) -> Any:
    """NumPy to lists, inf/NaN to null, -0.0 to 0.0."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v + 0.0 if math.isfinite(v) else None
    return obj


def _print_json(obj: Dict[str, Any]) -> None:
    print(json.dumps(_jsonable(obj), allow_nan=False))


def _answer(args: argparse.Namespace, out: Dict[str, Any], lines: List[str], no: Optional[str] = None) -> int:
    """Prints a command's answer: ``out`` as one JSON object with --json, else ``lines``. ``no``:
    why the answer is no (exit 1), or None (exit 0)."""
    if args.json:
        _print_json(out)
    else:
        print("\n".join(lines))
    if no is not None:
        raise No(no)
    return 0


class _Progress:
    """A tqdm bar on stderr when stderr is a terminal; silent otherwise. It counts items
    (``unit``: poses, experiments, ...), never fractions."""

    def __init__(self, total: Optional[int], desc: str, unit: str = "it") -> None:
        self.bar = None
        self.total = total
        if _progress_enabled():
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency
                return
            forced = not sys.stderr.isatty()  # CDPR_PROGRESS=1 into a file: every update, kept
            self.bar = tqdm(total=total, desc=desc, unit=f" {unit}", file=sys.stderr, leave=forced,
                            mininterval=0 if forced else 0.1, dynamic_ncols=True)

    def count(self, done: int) -> None:
        """Moves the bar to ``done`` items."""
        if self.bar is not None:
            done = int(done)
            if done != self.bar.n:
                self.bar.update(done - self.bar.n)

    def callback(self, offset: int = 0, out_of: Optional[int] = None) -> Callable[[int, int], None]:
        """A ``progress(done, total)`` for a sub-task of ``out_of`` items that starts at item
        ``offset``; without ``out_of`` the sub-task's own ``done`` and ``total`` are items."""
        def progress(done: int, total: int) -> None:
            if self.bar is None:
                return
            if out_of is None:
                if self.bar.total is None or self.bar.total < offset + total:
                    self.bar.total = offset + total
                self.count(offset + done)
            else:
                self.count(offset + (out_of * done) // max(total, 1))
        return progress

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress_enabled() -> bool:
    """Progress bars on a terminal (``CDPR_PROGRESS=1`` forces them, for tests)."""
    return sys.stderr.isatty() or os.environ.get("CDPR_PROGRESS") == "1"


def _check_plot(filename: Optional[str]) -> None:
    """Before long work: the extension is known, the directory exists, matplotlib is there."""
    if filename is None:
        return
    ext = os.path.splitext(filename)[1].lower()
    if ext not in PLOT_EXTENSIONS:
        raise UsageError(f"--plot: '{filename}': unknown image extension (use .png, .pdf or .svg)")
    folder = os.path.dirname(os.path.abspath(filename))
    if not os.path.isdir(folder):
        raise UsageError(f"--plot: directory '{os.path.dirname(filename)}' does not exist")
    from .plot import PLOT_HINT, MissingPlotDependency

    try:
        import matplotlib
    except ImportError:
        raise MissingPlotDependency(PLOT_HINT) from None
    matplotlib.use("Agg")


def _check_html(filename: Optional[str]) -> None:
    """Before long work: --html names an .html file in a folder that exists, and plotly is there."""
    if filename is None:
        return
    if os.path.splitext(filename)[1].lower() not in (".html", ".htm"):
        raise UsageError(f"--html: '{filename}': write an .html file")
    folder = os.path.dirname(os.path.abspath(filename))
    if not os.path.isdir(folder):
        raise UsageError(f"--html: directory '{os.path.dirname(filename)}' does not exist")
    from .html import _plotly

    _plotly()


def _html_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--html", metavar="FILE", help=f"write {what} to FILE: one self-contained HTML page that "
                   "you turn and zoom in a browser (plotly.js embedded; needs cdpr[plot])")


def _save(fig: Any, filename: str) -> None:
    from . import plot

    plot.save(fig, filename)
    print(f"plot written to {filename}", file=sys.stderr)


def _pose(robot: Robot, values: Sequence[float], what: str = "pose") -> np.ndarray:
    pose = np.asarray(values, dtype=float)
    if pose.shape != (robot.dof,):
        raise UsageError(f"{what}: {robot.motion} needs {robot.dof} numbers "
                         f"({_coordinates(robot)}), got {len(pose)}")
    return pose


def _coordinates(robot: Robot) -> str:
    return {"2T": "x y", "1R2T": "x y phi", "3T": "x y z", "1R3T": "x y z phiz",
            "3R3T": "x y z phix phiy phiz"}[robot.motion]


# -- commands --------------------------------------------------------------------------------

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
        _no_geometry(args, robot, pose, model, exc, cable=args.cable, method=args.method)
    out = {"robot": _label(robot, args.robot), "motion": robot.motion, "model": model, "cable": args.cable,
           "method": args.method, "pose": pose, "unstrained_lengths": result.lengths, "tensions": result.tensions,
           "forces": result.forces, "feasible": bool(result.feasible), "iterations": int(result.iterations)}
    return _answer(args, out, [
        f"{out['robot']} ({robot.motion}, {model} model, {args.cable} cables) at pose {_fmt(pose)}",
        f"  unstrained lengths L0 [m]  {_fmt(result.lengths)}",
        f"  tensions [N]               {_fmt(result.tensions)}",
        f"  feasible={bool(result.feasible)}",
    ], None if result.feasible else "no tensions within the limits hold this pose")


def _no_geometry(args: argparse.Namespace, robot: Robot, pose: np.ndarray, model: str, exc: Exception,
                 **extra: Any) -> NoReturn:
    """A pose without a cable geometry: the answer is no (exit 1); with --json, one object
    that says so first."""
    message = f"no cable geometry at this pose: {exc}"
    if getattr(args, "json", False):
        _print_json({"robot": _label(robot, args.robot), "motion": robot.motion, "model": model, **extra,
                     "pose": pose, "defined": False, "feasible": False, "error": message})
    raise No(message) from None


def cmd_ik(args: argparse.Namespace) -> int:
    """``cdpr ik``: cable lengths (and unstrained lengths) at poses."""
    robot = load_robot(args.robot, args.design)
    pose = _pose(robot, args.pose)
    if args.cable != "rigid":
        return cmd_ik_cables(args, robot, pose)
    if args.method != "exact":
        raise UsageError(f"--method {args.method}: only with --cable elastic or sagging")
    try:
        ik = robot.inverse_kinematics(pose, model=args.model)
    except GeometryError as exc:
        _no_geometry(args, robot, pose, args.model, exc)
    angles = None
    if robot.winch_radius is not None and robot.home is not None:
        angles = robot.actuator_angles(pose, model=args.model)
    out = {"robot": _label(robot, args.robot), "motion": robot.motion, "model": args.model, "pose": pose,
           "defined": True, "lengths": ik.lengths, "free_lengths": ik.free_lengths, "directions": ik.directions,
           "frame_exits": ik.frame_exits, "platform_exits": ik.platform_exits, "angles": angles}
    lines = [f"{out['robot']} ({robot.motion}, {args.model} model) at pose {_fmt(pose)}",
             f"  lengths [m]        {_fmt(ik.lengths)}"]
    if args.model == "pulley" and robot.has_pulleys:
        lines.append(f"  free lengths [m]   {_fmt(ik.free_lengths)}")
    if angles is not None:
        lines.append(f"  winch angles [rad] {_fmt(angles)}  (from home)")
    return _answer(args, out, lines)


def cmd_fk(args: argparse.Namespace) -> int:
    """``cdpr fk``: the pose from cable lengths."""
    robot = load_robot(args.robot, args.design)
    lengths = np.asarray(args.lengths, dtype=float)
    if lengths.shape != (robot.n_cables,):
        raise UsageError(f"lengths: the robot has {robot.n_cables} cables, got {len(lengths)} lengths")
    bad = [k for k, v in enumerate(lengths) if not (math.isfinite(v) and v >= 0)]
    if bad:
        raise UsageError(f"lengths: cable {bad[0]}: a cable length must be finite and >= 0 m, "
                         f"got {_num(lengths[bad[0]])}")
    if not (math.isfinite(args.max_residual) and args.max_residual > 0):
        raise UsageError(f"--max-residual: must be a finite number of metres > 0, got {args.max_residual}")
    guess = None if args.guess is None else _pose(robot, args.guess, "--guess")
    fk = robot.forward_kinematics(lengths, model=args.model, guess=guess, max_residual=args.max_residual)
    out = {"robot": _label(robot, args.robot), "motion": robot.motion, "model": args.model, "lengths": lengths,
           "pose": fk.pose, "converged": bool(fk.converged), "iterations": int(fk.iterations),
           "residual": float(fk.residual), "max_residual": args.max_residual}
    return _answer(args, out, [
        f"{out['robot']} ({robot.motion}, {args.model} model)",
        f"  pose ({_coordinates(robot)})  {_fmt(fk.pose)}",
        f"  converged={bool(fk.converged)}  iterations={int(fk.iterations)}  residual{_small(fk.residual, 'm')}",
    ], None if fk.converged else f"forward kinematics did not converge (residual {float(fk.residual):.3e} m)")


def cmd_tensions(args: argparse.Namespace) -> int:
    """``cdpr tensions``: feasible cable tensions at a pose."""
    robot = load_robot(args.robot, args.design)
    pose = _pose(robot, args.pose)
    wrench = None if args.wrench is None else np.asarray(args.wrench, dtype=float)
    if wrench is not None and wrench.shape != (robot.dof,):
        raise UsageError(f"--wrench: {robot.motion} needs {robot.dof} numbers, got {len(wrench)}")
    try:
        result = robot.tensions(pose, model=args.model, method=args.method, wrench=wrench, check=False)
    except GeometryError as exc:
        _no_geometry(args, robot, pose, args.model, exc, method=args.method)
    t_min, t_max = robot.tension_limits
    out = {"robot": _label(robot, args.robot), "motion": robot.motion, "model": args.model, "pose": pose,
           "method": result.method, "defined": True, "feasible": bool(result.feasible), "tensions": result.tensions,
           "residual": float(result.residual), "iterations": int(result.iterations),
           "t_min": t_min, "t_max": t_max}
    return _answer(args, out, [
        f"{out['robot']} ({robot.motion}, {args.model} model, method {result.method}) at pose {_fmt(pose)}",
        f"  tensions [N]  {_fmt(result.tensions, 4)}",
        f"  feasible={bool(result.feasible)}  residual |A t - w|{_small(result.residual)}",
    ], None if result.feasible else "no tensions within the limits hold this pose")


def _robots(args: argparse.Namespace) -> List[Tuple[str, Robot]]:
    specs = args.robot or ["seed_planar", "seed_spatial"]
    return [(spec, load_robot(spec, args.design)) for spec in specs]


def _auto_resolution(robot: Robot) -> float:
    """About 60 steps across a planar frame, 45 across a spatial one, rounded to 1 digit."""
    from .workspace import default_bounds

    span = max(hi - lo for lo, hi in default_bounds(robot))
    step = span / (60 if robot.is_planar else 45)
    digits = math.floor(math.log10(step))
    return round(step, -digits)


def _grid_size(robot: Robot, bounds: Sequence[Tuple[float, float]], step: float) -> int:
    """Grid points of ``cdpr.workspace.grid``'s grid; validates the step (--resolution)."""
    from . import _grid

    try:
        counts = _grid.check_resolution(step, bounds, what="--resolution")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return math.prod(n + 1 for n in counts)


def _steps_text(axes: Sequence[np.ndarray]) -> str:
    """The grid's actual steps, e.g. "10 mm" or "x 9.4, y 10 mm"."""
    steps = [1e3 * float(a[1] - a[0]) for a in axes if len(a) > 1]
    if not steps:
        return "one point"
    if max(steps) - min(steps) <= 1e-9 * max(steps):
        return f"{_num(steps[0], 3)} mm"
    return ", ".join(f"{axis} {_num(st, 3)}" for axis, st in zip("xyz", steps)) + " mm"


def _cmd_workspace_usable(args: argparse.Namespace) -> int:
    """``cdpr workspace --interference``: each criterion's volume and the usable workspace's."""
    from .interference import read_obstacles
    from .workspace import default_bounds, grid, plot_usable

    if not (math.isfinite(args.margin) and args.margin >= 0):
        raise UsageError("--margin: must be a finite number of metres >= 0")
    obstacles = read_obstacles(args.obstacles) if args.obstacles else []
    robots = _robots(args)
    steps = [args.resolution if args.resolution is not None else _auto_resolution(r) for _, r in robots]
    for (_, robot), step in zip(robots, steps):
        _grid_size(robot, default_bounds(robot), step)
    rows, results = [], []
    for (spec, robot), step in zip(robots, steps):
        result = grid(robot, resolution=step, model=args.model, criteria=("wrench", "interference"),
                      obstacles=obstacles, margin=args.margin)
        results.append(result)
        unit = "m^2" if robot.is_planar else "m^3"
        rows.append({"robot": _label(robot, spec), "motion": robot.motion, "model": args.model, "resolution": step,
                     "margin": args.margin, "obstacles": len(obstacles), "grid_points": int(result.feasible.size),
                     "unit": unit, "volumes": result.volumes(),
                     "points": {name: int(mask.sum()) for name, mask in result.criteria.items()}
                     | {"usable": int(result.feasible.sum())}})
    if args.json:
        _print_json({"workspaces": rows})
    else:
        for row in rows:
            v = row["volumes"]
            print(f"{row['robot']} ({row['model']} model, grid step {row['resolution']:g} m, margin "
                  f"{row['margin']:g} m, {row['obstacles']} obstacles): wrench-feasible {v['wrench']:.4g} {row['unit']}, "
                  f"interference-free {v['interference']:.4g} {row['unit']}, usable {v['usable']:.4g} {row['unit']} "
                  f"({row['points']['usable']} of {row['grid_points']} grid points)")
    if args.plot:
        for k, ((spec, robot), result) in enumerate(zip(robots, results)):
            target = args.plot if len(robots) == 1 else _indexed(args.plot, k)
            _save(plot_usable(robot, result, obstacles=obstacles or None), target)
    empty = [row["robot"] for row in rows if row["points"]["usable"] == 0]
    if empty:
        raise No(f"no usable grid point for {', '.join(empty)}")
    return 0


def _indexed(path: str, k: int) -> str:
    stem, dot, ext = path.rpartition(".")
    return f"{stem}_{k}.{ext}" if dot else f"{path}_{k}"


def cmd_workspace(args: argparse.Namespace) -> int:
    """``cdpr workspace``: the wrench-feasible workspace on a grid."""
    from .workspace import default_bounds, grid

    _check_plot(args.plot)
    _check_html(args.html)
    if args.interference or args.obstacles:
        if args.html:
            raise UsageError("--html: not available with --interference (use --plot)")
        return _cmd_workspace_usable(args)
    robots = _robots(args)
    if args.html and len(robots) != 1:
        raise UsageError(f"--html: one robot at a time, got {len(robots)} (name the ROBOT)")
    steps = [args.resolution if args.resolution is not None else _auto_resolution(r) for _, r in robots]
    sizes = [_grid_size(r, default_bounds(r), step) for (_, r), step in zip(robots, steps)]
    bar = _Progress(sum(sizes), "workspace", "poses")
    results = []
    try:
        for k, ((spec, robot), step) in enumerate(zip(robots, steps)):
            results.append(grid(robot, resolution=step, model=args.model,
                                progress=bar.callback(sum(sizes[:k]), sizes[k])))
    finally:
        bar.close()
    rows = []
    for (spec, robot), step, result in zip(robots, steps, results):
        rows.append({"robot": _label(robot, spec), "motion": robot.motion, "model": args.model, "resolution": step,
                     "steps": [float(a[1] - a[0]) if len(a) > 1 else None for a in result.axes],
                     "bounds": [[float(a[0]), float(a[-1])] for a in result.axes],
                     "orientation": result.orientation,
                     "grid_points": int(result.feasible.size), "feasible_points": int(result.feasible.sum()),
                     "fraction": result.fraction, "extent": [list(e) for e in result.extent()]})
    if args.json:
        _print_json({"workspaces": rows})
    else:
        for row, result, (_, robot) in zip(rows, results, robots):
            extent = ", ".join(f"{axis} ∈ [{_num(lo, 4)}, {_num(hi, 4)}]" for axis, (lo, hi) in zip("xyz", row["extent"]))
            turn = ""
            if len(result.orientation):
                names = {"1R2T": ["phi"], "1R3T": ["phiz"]}.get(robot.motion, ["phix", "phiy", "phiz"])
                turn = ", " + ", ".join(f"{n} = {_num(v)} rad" for n, v in zip(names, result.orientation))
            print(f"{row['robot']} ({row['model']} model, grid step {_steps_text(result.axes)}{turn}): "
                  f"{row['feasible_points']} of {row['grid_points']} grid points feasible "
                  f"({row['fraction']:.1%}); {extent} m")
    if args.plot:
        from . import plot

        _save(plot.workspaces([(r, res) for (_, r), res in zip(robots, results)]), args.plot)
    if args.html:
        from . import html

        html.workspace(robots[0][1], results[0], args.html)
        print(f"interactive view written to {args.html}", file=sys.stderr)
    empty = [row["robot"] for row in rows if row["feasible_points"] == 0]
    if empty:
        raise No(f"no feasible grid point for {', '.join(empty)}")
    return 0


def cmd_errormap(args: argparse.Namespace) -> int:
    """``cdpr errormap``: the static positioning error over a grid."""
    from . import presets
    from .study import error_map

    _check_plot(args.plot)
    groups: List[Tuple[str, List[Tuple[str, Robot]]]] = []
    if not args.robot:
        for name, make in (("seed_planar", presets.seed_planar), ("seed_spatial", presets.seed_spatial)):
            groups.append((f"{name}: point-model positioning error of three designs",
                           [("conventional", make("conventional")), ("reflective", make("reflective")),
                            ("reflective, platform r = 25 mm", make("reflective", platform_radius=0.025))]))
    else:
        for spec, robot in _robots(args):
            if robot.home is None:
                raise UsageError(f"robot: {_label(robot, spec)} has no home (the controller's calibration pose)")
            groups.append((f"{_label(robot, spec)}: positioning error of a {args.controller}-model controller",
                           [(_label(robot, spec), robot)]))
    total = sum(len(g[1]) for g in groups)
    bar = _Progress(total, "error maps", "maps")
    rows: List[Tuple[str, List[Tuple[str, Any]]]] = []
    done = 0
    try:
        for title, items in groups:
            maps = []
            for name, robot in items:
                try:
                    maps.append((name, error_map(robot, resolution=args.resolution,
                                                 controller_model=args.controller)))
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
        _print_json({"controller": args.controller, "resolution": args.resolution, "maps": out})
    else:
        for title, maps in rows:
            print(f"{title} (calibrated at home):")
            for name, m in maps:
                where = f"   slice z = {_num(m.z, 4)} m" if m.z is not None else ""
                print(f"  {name:32s} max {1e3 * m.max:9.4f} mm   mean {1e3 * m.mean:9.4f} mm   "
                      f"grid step {_steps_text(m.axes)}{where}")
    if args.plot:
        from . import plot

        _save(plot.error_map_rows(rows), args.plot)
    return 0


def cmd_study_cables(args: argparse.Namespace) -> int:
    """The seed's last millimetre: max error of the reflective test-beds against the cables' EA."""
    from . import cables

    _check_plot(args.plot)
    bar = _Progress(4, "cable study", "experiments")
    done = [0]

    def progress(*_: object) -> None:
        done[0] += 1
        bar.count(done[0])

    try:
        study = cables.seed_residual_study(duration=args.duration, rate=args.rate, progress=progress)
    finally:
        bar.close()
    if args.json:
        _print_json({"axial_stiffness": study.axial_stiffness.tolist(), "experiments": cables.study_rows(study)})
    else:
        print("Reflective seed robots with elastic cables: the EA whose max tracking error equals the "
              "seed's measurement (a hypothesis; see docs/cables.md)")
        print(cables.format_seed_residual(study))
    if args.plot:
        cables.plot_seed_residual(study, args.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    """``cdpr study``: the seed's tracking-error study (or, with ``--cables``, the seed-residual study)."""
    from .study import beyond_experiments, format_table, run_study, seed_experiments

    if args.cables:
        return cmd_study_cables(args)
    _check_plot(args.plot)
    total = len(seed_experiments()) + (0 if args.seed_only else len(beyond_experiments()))
    bar = _Progress(total, "study", "experiments")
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
        _print_json({"duration": args.duration, "rate": args.rate, "rows": out})
    else:
        print("Tracking error of the seed's experiments (geometric simulation; seed §4)")
        print(format_table(rows))
    if args.plot:
        from . import plot

        _save(plot.study(rows), args.plot)
    return 0


def cmd_convert(args: argparse.Namespace) -> int:
    """``cdpr convert``: a robot file (or a WireX/CASPR file) written as TOML or JSON."""
    from . import io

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
        _print_json({"input": args.input, "cables": args.cables, "output": args.output,
                     "robot": robot.name, "motion": robot.motion, "n_cables": robot.n_cables})
    else:
        print(f"{printable(args.output)}: {printable(robot.name or 'robot')} ({robot.motion}, {robot.n_cables} cables)")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """``cdpr show``: a robot's description (and optionally its figure)."""
    robot = load_robot(args.robot, args.design)
    pose = robot.home if args.pose is None else _pose(robot, args.pose)
    if args.plot or args.html:
        _check_plot(args.plot)
        _check_html(args.html)
        if pose is None:
            raise UsageError(f"--pose: the robot has no home; give the pose to draw "
                             f"({robot.dof} numbers: {_coordinates(robot)})")
    lengths = None
    if pose is not None:
        try:
            lengths = robot.cable_lengths(pose, model=args.model)
        except GeometryError as exc:
            raise No(f"no cable geometry at this pose: {exc}") from None
    if args.json:
        _print_json({"robot": json.loads(robot.to_json()), "pose": pose, "model": args.model, "lengths": lengths})
    else:
        t_min, t_max = robot.tension_limits
        kinds = [f"{where} {type(p).__name__}" for where, p in (("frame", robot.frame_pulleys),
                                                               ("platform", robot.platform_pulleys)) if p is not None]
        print(f"{_label(robot, args.robot)}: motion {robot.motion} ({_coordinates(robot)}), {robot.n_cables} cables, "
              f"mass {robot.mass:g} kg, pulleys: {', '.join(kinds) or 'none'}")
        print(f"  tension limits [N]  {_fmt(t_min, 3)}  ..  {_fmt(t_max, 3)}")
        if pose is not None:
            print(f"  pose                {_fmt(pose)}")
            print(f"  lengths [m]         {_fmt(lengths)}  ({args.model} model)")
        print("  robot file: (numbers to 12 significant digits; cdpr convert writes the exact file)")
        for line in _tidy_toml(robot.to_toml()).splitlines():
            print(f"    {line}")
    if args.plot:
        from . import plot

        _save(plot.robot(robot, pose, model=args.model), args.plot)
    if args.html:
        from . import html

        html.robot(robot, pose, args.html, model=args.model)
        print(f"interactive view written to {args.html}", file=sys.stderr)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """``cdpr demo``: kinematics of the seed presets at their home poses."""
    from . import presets

    np.set_printoptions(precision=6, suppress=True)
    for name, robot in (("planar", presets.seed_planar()), ("spatial", presets.seed_spatial())):
        home = robot.home
        lengths = robot.cable_lengths(home)
        fk = robot.forward_kinematics(lengths)
        print(f"{name}: {robot}")
        print(f"  home pose        {_tidy(home)}")
        print(f"  point lengths    {_tidy(lengths)}")
        print(f"  pulley lengths   {_tidy(robot.cable_lengths(home, model='pulley'))}")
        print(f"  FK(lengths)      {_tidy(fk.pose)}  converged={fk.converged} iterations={fk.iterations}")
        print(f"  structure matrix\n{_tidy(robot.structure_matrix(home))}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """``cdpr bench``: control-loop timings."""
    from . import bench as loop_bench
    from ._core import _BENCH_MAX_SAMPLES

    for option, value in (("--samples", args.samples), ("--numpy-samples", args.numpy_samples)):
        if not 1 <= value <= _BENCH_MAX_SAMPLES:
            raise UsageError(f"{option}: must be between 1 and {_BENCH_MAX_SAMPLES}, got {value}")
    # The two-loop test runs 1 s at this rate: at least 1 Hz, at most 1 MHz (a step takes µs).
    if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 1e6):
        raise UsageError(f"--rate: must be between 1 and 1e6 Hz, got {args.rate:g}")

    bar = _Progress(None, "bench", "entries")
    try:
        rows = loop_bench.measure(args.samples, numpy_samples=args.numpy_samples, progress=bar.callback())
    finally:
        bar.close()
    print(f"Per-call time in µs (p50, p99 of {args.samples} calls timed one by one; point model; FK warm "
          "from 1 mm away; 'NumPy' = the same loop step in NumPy/SciPy/quadprog)")
    print(loop_bench.format_bench(rows))
    if any(row.numpy is None for row in rows if row.call == "loop_step"):
        print("(NumPy/SciPy reference skipped: pip install 'cdpr[bench]' for scipy and quadprog)")
    print(f"\nTwo loops at once, one thread each, {args.rate:.0f} Hz for 1 s on the 6-DoF robot:")
    for k, result in enumerate(loop_bench.two_loops(rate=args.rate)):
        print(f"  loop {k}: {result['steps']} steps, {result['missed']} deadlines missed, "
              f"step p50 {result['p50_us']:.2f} µs, p99 {result['p99_us']:.2f} µs")
    from .interference import batch_bench

    row = batch_bench()
    print(f"\nCable-cable interference batch ({row['robot']}, {row['cables']} cables, GIL released, all cores): "
          f"{row['rust_poses_per_s']:.3g} poses/s; vectorised NumPy on the same spans {row['numpy_poses_per_s']:.3g} "
          f"poses/s; {row['ratio']:.0f}x (answers agree: {row['agree']})")
    return 0


# -- the parser ------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _robot_argument(p: argparse.ArgumentParser, *, many: bool = False) -> None:
    if many:
        p.add_argument("robot", nargs="*", metavar="ROBOT",
                       help="robot files or presets (default: seed_planar and seed_spatial)")
    else:
        p.add_argument("robot", metavar="ROBOT", help="robot file (.toml, .json, .wcrfx) or preset "
                       "(seed_planar[:design], seed_spatial[:design], example_6dof)")
    p.add_argument("--design", choices=DESIGNS, help="design of a seed preset (default conventional)")


def _model(p: argparse.ArgumentParser, default: str = "point") -> None:
    p.add_argument("--model", default=default, choices=("point", "pulley"),
                   help=f"point-to-point model or the real pulley geometry ({default})")


def _json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _plot(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--plot", metavar="FILE", help=f"write {what} to FILE (.png, .pdf, .svg; needs cdpr[plot])")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the command line."""

    parser = _Parser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    from . import __version__

    parser.add_argument("--version", action="version", version=f"cdpr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("ik", help="inverse kinematics: cable lengths of a pose")
    _robot_argument(p)
    p.add_argument("pose", nargs="+", type=float, metavar="POSE", help="pose coordinates (m, rad)")
    _model(p)
    p.add_argument("--cable", default="rigid", choices=("rigid", "elastic", "sagging"),
                   help="cable mechanics: elastic or sagging give the unstrained lengths L0 that hold the pose "
                        "(needs the robot's [cables] table; sagging uses the point model)")
    p.add_argument("--method", default="exact", choices=METHODS,
                   help="tension method for --cable (exact)")
    _json(p)
    p.set_defaults(run=cmd_ik)

    p = sub.add_parser("fk", help="forward kinematics: the pose of cable lengths")
    _robot_argument(p)
    p.add_argument("lengths", nargs="+", type=float, metavar="LENGTH", help="one length per cable (m)")
    p.add_argument("--guess", nargs="+", type=float, metavar="Q", help="start pose (default: a grid search)")
    p.add_argument("--max-residual", type=float, default=1e-3,
                   help="largest length misfit that counts as converged, m (1e-3)")
    _model(p)
    _json(p)
    p.set_defaults(run=cmd_fk)

    p = sub.add_parser("tensions", help="cable tensions holding a pose in static equilibrium")
    _robot_argument(p)
    p.add_argument("pose", nargs="+", type=float, metavar="POSE", help="pose coordinates (m, rad)")
    p.add_argument("--method", default="exact", choices=METHODS, help="tension distribution (exact)")
    p.add_argument("--wrench", nargs="+", type=float, metavar="W", help="external wrench on the platform")
    _model(p)
    _json(p)
    p.set_defaults(run=cmd_tensions)

    p = sub.add_parser("workspace", help="wrench-feasible workspace on a grid (seed Fig. 10)")
    _robot_argument(p, many=True)
    _model(p)
    p.add_argument("--resolution", type=float, help="grid step in m (default: about 60 steps across a "
                   "planar frame, 45 across a spatial one; 0.01 for the seed presets)")
    _plot(p, "one figure (a row of panels per robot)")
    _html_argument(p, "the workspace of one robot")
    _json(p)
    p.set_defaults(run=cmd_workspace)

    p.add_argument("--interference", action="store_true",
                   help="also interference-free (cable-cable, platform body, obstacles): the usable workspace")
    p.add_argument("--obstacles", metavar="FILE", help="an obstacle file (TOML [[obstacles]]); implies --interference")
    p.add_argument("--margin", type=float, default=0.0, help="clearance margin in m for --interference (default 0)")

    p = sub.add_parser("errormap", help="static positioning error of a point-model controller over the workspace")
    _robot_argument(p, many=True)
    p.add_argument("--controller", default="point", choices=("point", "pulley"),
                   help="the controller's model (point)")
    p.add_argument("--resolution", type=float, default=0.01, help="grid step in m (0.01)")
    _plot(p, "one figure (a row of maps per robot; by default the design comparison)")
    _json(p)
    p.set_defaults(run=cmd_errormap)

    p = sub.add_parser("study", help="the seed's tracking-error study, and beyond")
    p.add_argument("--seed-only", action="store_true", help="only the seed's experiments")
    p.add_argument("--cables", action="store_true",
                   help="instead: sweep the cables' EA and fit the seed's measured maxima (elastic cables)")
    p.add_argument("--duration", type=float, default=10.0, help="seconds per trajectory (10)")
    p.add_argument("--rate", type=float, default=100.0, help="samples per second (100)")
    _plot(p, "the error against time")
    _json(p)
    p.set_defaults(run=cmd_study)

    p = sub.add_parser("convert", help="convert a robot (TOML, JSON, WireX, CASPR, preset) to a cdpr TOML/JSON file")
    p.add_argument("input", metavar="IN", help="robot file or preset; with --cables, a CASPR bodies XML file")
    p.add_argument("output", metavar="OUT", help="the robot file to write (.toml or .json)")
    p.add_argument("--cables", metavar="CABLES.xml", help="the CASPR cables file (IN is then the bodies file)")
    p.add_argument("--cable-set", help="the CASPR cable set (default: the file's default_cable_set)")
    p.add_argument("--motion", help="override the WireX motion pattern")
    p.add_argument("--design", choices=DESIGNS, help="design of a seed preset")
    _json(p)
    p.set_defaults(run=cmd_convert)

    p = sub.add_parser("show", help="print the robot's description and draw it")
    _robot_argument(p)
    p.add_argument("--pose", nargs="+", type=float, metavar="Q", help="pose to show (default: home)")
    _model(p, "pulley")
    _plot(p, "a drawing of the robot")
    _html_argument(p, "the robot")
    _json(p)
    p.set_defaults(run=cmd_show)

    p = sub.add_parser("bench", help="control-loop timings: Rust, Python and a NumPy/SciPy step")
    p.add_argument("--samples", type=int, default=20000, help="calls timed per entry (20000)")
    p.add_argument("--numpy-samples", type=int, default=300, help="NumPy/SciPy steps timed (300)")
    p.add_argument("--rate", type=float, default=2000.0, help="rate of the two-loop test in Hz (2000)")
    p.set_defaults(run=cmd_bench)

    p = sub.add_parser("demo", help="kinematics of the seed presets at their home poses")
    p.set_defaults(run=cmd_demo)

    from . import design

    p = sub.add_parser("sweep", help="design sweeps from a spec file, locally or on a Dask cluster")
    design.add_arguments(p)
    p.set_defaults(run=design.run)

    from . import calibration_cli

    p = sub.add_parser("calibrate", help="self-calibration: the robot's geometry from its cable readings")
    calibration_cli.add_arguments(p)
    p.set_defaults(run=calibration_cli.run)
    return parser


def _one_line_warnings() -> None:
    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
        print(f"{PROG}: warning: {message}", file=sys.stderr)

    warnings.showwarning = show


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: give a command (see {PROG} --help)", file=sys.stderr)
        return 2
    _one_line_warnings()
    where = f"{PROG} {args.command}"
    try:
        code = args.run(args)
        sys.stdout.flush()
        return code
    except No as exc:
        print(f"{where}: no: {printable(exc)}", file=sys.stderr)
        return 1
    except (InfeasibleError, ConvergenceError) as exc:
        print(f"{where}: no: {printable(exc)}", file=sys.stderr)
        return 1
    except GeometryError as exc:
        print(f"{where}: no: {printable(exc)}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader (e.g. `head`) stopped: not an error. Silence the flush at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130
    except (UsageError, ValueError, ImportError, OSError, MemoryError) as exc:
        message = printable(" ".join(str(exc).split()) or type(exc).__name__)
        print(f"{where}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
