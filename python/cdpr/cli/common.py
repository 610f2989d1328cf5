"""The parts that every command shares: loading ROBOT (a file or a preset), the output (one JSON
object on one line, or lines of text), the options every family uses, and the errors (one line on
stderr; exit 1 when the answer is "no", 2 for bad usage or bad input)."""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import sys
import warnings
from typing import Any, Callable, Dict, List, NoReturn, Optional, Sequence, Tuple

import numpy as np

from .._core import DESIGNS, MODELS, PRESETS, ROUNDING, Motion
from ..errors import ConvergenceError, GeometryError, InfeasibleError
from ..robot import Robot
from ..text import printable

PROG = "cdpr"


class UsageError(Exception):
    """Bad usage or bad input: exit code 2."""


class No(Exception):
    """The answer is "no" (infeasible, no convergence): exit code 1, after the output."""


# -- helpers ---------------------------------------------------------------------------------


def load_robot(spec: str, design: Optional[str] = None, *, motion: Optional[str] = None,
               convert: bool = False) -> Robot:
    """A robot from a file (by extension) or a preset name (``name[:design]``)."""
    from .. import io, presets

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


def read_rows(path: str, columns: int, what: str, *, blank: Optional[float] = None) -> np.ndarray:
    """(K, columns) floats from a CSV file, one row a line. Blank lines and lines starting with #
    are skipped; one header line of column names (every cell starting with a letter or ``_``)
    may come before the first row of numbers; any other line that is not numbers is an error
    naming the file and line. An empty cell is ``blank`` (None: the cell is left out)."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"{what}: '{path}' does not exist")
    if os.path.isdir(path):
        raise IsADirectoryError(f"{what}: '{path}' is a directory")
    rows: List[List[float]] = []
    header = False
    with open(path, newline="", encoding="utf-8") as handle:
        for number, row in enumerate(csv.reader(handle), start=1):
            cells = [c.strip() for c in row]
            if not any(cells) or cells[0].startswith("#"):
                continue
            try:
                values = [float(c) if c else blank for c in cells if c or blank is not None]
            except ValueError:
                if not rows and not header and all(c and (c[0].isalpha() or c[0] == "_") for c in cells):
                    header = True
                    continue
                raise UsageError(f"{what}: '{path}' line {number}: not numbers"
                                 + (" (at most one header line of column names)" if not rows else "")
                                 + f": {','.join(cells)[:80]}") from None
            if len(values) != columns:
                raise UsageError(f"{what}: '{path}' line {number}: expected {columns} columns, got {len(values)}")
            rows.append(values)
    if not rows:
        raise UsageError(f"{what}: '{path}' holds no rows of numbers")
    return np.array(rows, dtype=float)


def label(robot: Robot, spec: str) -> str:
    """The robot's name (or file's stem) as the CLI prints it: non-printable characters escaped."""
    return printable(robot.name or os.path.splitext(os.path.basename(spec))[0])


def tidy(values: Any) -> Any:
    """Rounding noise (|v| < ``cdpr._core.ROUNDING``) to 0 and no negative zeros, for printing."""
    arr = np.asarray(values, dtype=float)
    return np.where(np.abs(arr) < ROUNDING, 0.0, arr) + 0.0


def num(value: float, digits: int = 6) -> str:
    """One human-facing number: ``digits`` significant digits, no rounding noise, no -0."""
    v = float(tidy(value))
    return f"{v:.{digits}g}" if math.isfinite(v) else str(v)


_FLOAT = re.compile(r"(?<![\w.\"])-?\d+\.\d+(?:[eE][-+]?\d+)?(?![\w.])")


def tidy_toml(text: str) -> str:
    """A TOML text for reading: floats to 12 significant digits (no 0.00011624999999999999)."""
    def short(match: "re.Match[str]") -> str:
        value = float(match.group(0))
        text = f"{value:.12g}"
        return text if any(c in text for c in ".en") else text + ".0"
    return _FLOAT.sub(short, text)


def small(value: float, unit: str = "") -> str:
    """A residual after its name: " = 4.404e-01 N", or " < 1e-12 (rounding)" where it is rounding."""
    v = float(value)
    unit = f" {unit}" if unit else ""
    return f" < 1e-12{unit} (rounding)" if 0 <= v < 1e-12 else f" = {v:.3e}{unit}"


def fmt(values: Any, digits: int = 6) -> str:
    arr = np.atleast_1d(tidy(values))
    return "  ".join(f"{round(float(v), digits) + 0.0:.{digits}f}" if math.isfinite(v) else str(v) for v in arr)


def jsonable(obj: Any) -> Any:
    """NumPy to lists, inf/NaN to null, -0.0 to 0.0."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v + 0.0 if math.isfinite(v) else None
    return obj


def print_json(obj: Dict[str, Any]) -> None:
    print(json.dumps(jsonable(obj), allow_nan=False))


def answer(args: argparse.Namespace, out: Dict[str, Any], lines: List[str], no: Optional[str] = None) -> int:
    """Prints a command's answer: ``out`` as one JSON object with --json, else ``lines``. ``no``:
    why the answer is no (exit 1), or None (exit 0)."""
    if args.json:
        print_json(out)
    else:
        print("\n".join(lines))
    if no is not None:
        raise No(no)
    return 0


class Progress:
    """A tqdm bar on stderr when stderr is a terminal; silent otherwise. It counts items
    (``unit``: poses, experiments, ...), never fractions."""

    def __init__(self, total: Optional[int], desc: str, unit: str = "it") -> None:
        self.bar = None
        self.total = total
        if progress_enabled():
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


def progress_enabled() -> bool:
    """Progress bars on a terminal (``CDPR_PROGRESS=1`` forces them, for tests)."""
    return sys.stderr.isatty() or os.environ.get("CDPR_PROGRESS") == "1"


def check_plot(filename: Optional[str]) -> None:
    """Before long work: matplotlib is there, it writes the extension, the directory exists."""
    if filename is None:
        return
    from ..plot import PLOT_HINT, MissingPlotDependency

    try:
        import matplotlib
    except ImportError:
        raise MissingPlotDependency(PLOT_HINT) from None
    matplotlib.use("Agg")
    from ..plot import plot_extensions

    ext = os.path.splitext(filename)[1].lower()
    if ext not in plot_extensions():
        raise UsageError(f"--plot: '{filename}': unknown image extension (use .png, .pdf or .svg)")
    folder = os.path.dirname(os.path.abspath(filename))
    if not os.path.isdir(folder):
        raise UsageError(f"--plot: directory '{os.path.dirname(filename)}' does not exist")


def check_html(filename: Optional[str]) -> None:
    """Before long work: --html names an .html file in a folder that exists, and plotly is there."""
    if filename is None:
        return
    if os.path.splitext(filename)[1].lower() not in (".html", ".htm"):
        raise UsageError(f"--html: '{filename}': write an .html file")
    folder = os.path.dirname(os.path.abspath(filename))
    if not os.path.isdir(folder):
        raise UsageError(f"--html: directory '{os.path.dirname(filename)}' does not exist")
    from ..html import _plotly

    _plotly()


def html_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--html", metavar="FILE", help=f"write {what} to FILE: one self-contained HTML page that "
                   "you turn and zoom in a browser (plotly.js embedded; needs cdpr[plot])")


def save(fig: Any, filename: str) -> None:
    from .. import plot

    plot.save(fig, filename)
    print(f"plot written to {filename}", file=sys.stderr)


def parse_pose(robot: Robot, values: Sequence[float], what: str = "pose") -> np.ndarray:
    pose = np.asarray(values, dtype=float)
    if pose.shape != (robot.dof,):
        raise UsageError(f"{what}: {robot.motion} needs {robot.dof} numbers "
                         f"({coordinate_names(robot)}), got {len(pose)}")
    return pose


def coordinate_names(robot: Robot) -> str:
    """The robot's pose coordinates, e.g. "x y phi"."""
    return " ".join(Motion(robot.motion).coordinate_names)


def no_geometry(args: argparse.Namespace, robot: Robot, pose: np.ndarray, model: str, exc: Exception,
                 **extra: Any) -> NoReturn:
    """A pose without a cable geometry: the answer is no (exit 1); with --json, one object
    that says so first."""
    message = f"no cable geometry at this pose: {exc}"
    if getattr(args, "json", False):
        print_json({"robot": label(robot, args.robot), "motion": robot.motion, "model": model, **extra,
                     "pose": pose, "defined": False, "feasible": False, "error": message})
    raise No(message) from None


def load_robots(args: argparse.Namespace) -> List[Tuple[str, Robot]]:
    specs = args.robot or ["seed_planar", "seed_spatial"]
    return [(spec, load_robot(spec, args.design)) for spec in specs]


def auto_resolution(robot: Robot) -> float:
    """About 60 steps across a planar frame, 45 across a spatial one, rounded to 1 digit."""
    from ..workspace import default_bounds

    span = max(hi - lo for lo, hi in default_bounds(robot))
    step = span / (60 if robot.is_planar else 45)
    digits = math.floor(math.log10(step))
    return round(step, -digits)


def grid_size(robot: Robot, bounds: Sequence[Tuple[float, float]], step: float) -> int:
    """Grid points of ``cdpr.workspace.grid``'s grid; validates the step (--resolution)."""
    from .. import _grid

    try:
        counts = _grid.check_resolution(step, bounds, what="--resolution")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return math.prod(n + 1 for n in counts)


def steps_text(axes: Sequence[np.ndarray]) -> str:
    """The grid's actual steps, e.g. "10 mm" or "x 9.4, y 10 mm"."""
    steps = [1e3 * float(a[1] - a[0]) for a in axes if len(a) > 1]
    if not steps:
        return "one point"
    if max(steps) - min(steps) <= 1e-9 * max(steps):
        return f"{num(steps[0], 3)} mm"
    return ", ".join(f"{axis} {num(st, 3)}" for axis, st in zip("xyz", steps)) + " mm"


def indexed(path: str, k: int) -> str:
    stem, dot, ext = path.rpartition(".")
    return f"{stem}_{k}.{ext}" if dot else f"{path}_{k}"


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def robot_argument(p: argparse.ArgumentParser, *, many: bool = False) -> None:
    if many:
        p.add_argument("robot", nargs="*", metavar="ROBOT",
                       help="robot files or presets (default: seed_planar and seed_spatial)")
    else:
        p.add_argument("robot", metavar="ROBOT", help="robot file (.toml, .json, .wcrfx) or preset "
                       "(seed_planar[:design], seed_spatial[:design], example_6dof)")
    p.add_argument("--design", choices=DESIGNS, help="design of a seed preset (default conventional)")


def model_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", default="point", choices=MODELS,
                   help="point-to-point model or the real pulley geometry (point)")


def json_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")


def plot_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--plot", metavar="FILE", help=f"write {what} to FILE (.png, .pdf, .svg; needs cdpr[plot])")


def one_line_warnings() -> None:
    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
        print(f"{PROG}: warning: {message}", file=sys.stderr)

    warnings.showwarning = show


def obstacles_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--obstacles", metavar="FILE", help="an obstacle file (TOML [[obstacles]])")


def margin_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--margin", type=float, default=0.0, help="clearance margin in m for interference (default 0)")


def margin_value(margin: float) -> float:
    """--margin: a finite number of metres >= 0."""
    if not (math.isfinite(margin) and margin >= 0):
        raise UsageError("--margin: must be a finite number of metres >= 0")
    return margin


def load_obstacles(args: argparse.Namespace) -> list:
    """The obstacles of --obstacles (none without it)."""
    from ..interference import read_obstacles

    return read_obstacles(args.obstacles) if getattr(args, "obstacles", None) else []


def run(args: argparse.Namespace) -> int:
    """Runs the parsed command ``args.run(args)``: its exit code, or the error as one line on stderr
    (exit 1 when the answer is no, 2 for bad usage or bad input)."""
    one_line_warnings()
    where = f"{PROG} {args.command}"
    try:
        code = args.run(args)
        sys.stdout.flush()
        return code
    except (No, InfeasibleError, ConvergenceError, GeometryError) as exc:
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
