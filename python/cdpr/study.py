"""The seed's tracking-error study (§4) and what lies beyond it.

The controller commands Δl = l_ctrl(q_d) − l_ctrl(home) with its model (normally "point");
the physical robot, with its real pulley geometry, reaches the q_a where
l_real(q_a) = l_real(home) + Δl (least squares when n > dof). Error = |p_a − p_d|; path
error = distance from p_a to the reference path (what the seed's camera measured).
"""

from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

from . import presets, trajectory as traj
from ._core import FK_DEFAULTS
from .errors import ConvergenceError, GeometryError, InvalidInputError
from .results import ErrorMap, Experiment, StudyRow, TrackingResult
from .robot import Robot
from .seed import SEED_SIZES


def tracking_error(robot: Robot, trajectory: traj.Trajectory, *, controller: str = "point", home=None,
                   tol: float = FK_DEFAULTS["tol"], max_iterations: int = FK_DEFAULTS["max_iterations"],
                   cable: str = "rigid", tension_aware: bool = False) -> TrackingResult:
    """Tracking error of ``robot`` (its real pulley geometry) driven by a ``controller``-model
    controller along ``trajectory``, calibrated at ``home`` (default: the trajectory's centre).
    ``cable="elastic"`` or ``"sagging"``: the real robot's cables stretch (and sag) by its
    ``robot.cables``: the platform settles at the equilibrium of the commanded unstrained lengths
    (``tension_aware=True``: the controller commands the real model's unstrained lengths).
    """
    if cable != "rigid":
        from .cables import _tracking_error as cable_tracking_error

        return cable_tracking_error(robot, trajectory, cable=cable, controller=controller,
                                    tension_aware=tension_aware, home=home)
    if trajectory.motion != robot.motion:
        raise InvalidInputError(f"trajectory: made for motion {trajectory.motion}, but the robot is {robot.motion}")
    home = trajectory.centre if home is None else home
    result, converged = robot._track(trajectory, home, controller, float(tol), int(max_iterations))
    if not converged.all():
        k = int(np.flatnonzero(~converged)[0])
        raise ConvergenceError(
            f"forward kinematics did not converge at sample {k} (t = {trajectory.time[k]:.3f} s, "
            f"residual {result.residual[k]:.3e} m)"
        )
    return result


# -- the study -------------------------------------------------------------------------------

def seed_experiments() -> List[Experiment]:
    """The seed's runs, plus the spatial conventional design, which the seed did not test."""
    rows = []
    for robot, designs in (("planar", ("conventional", "reflective")), ("spatial", ("conventional", "reflective"))):
        for design in designs:
            for shape in ("circle", "rhombus"):
                rows.append(Experiment(robot, design, shape))
    return rows


def beyond_experiments(tilt_deg: float = 1.0) -> List[Experiment]:
    """Software compensation, and the reflective design when its conditions fail."""
    tilt = math.radians(tilt_deg)
    variants = {
        "planar": [
            ("platform r = 25 mm", lambda: presets.seed_planar("reflective", platform_radius=0.025), None),
            ("crossed winding", lambda: presets.seed_planar("reflective", platform_sense=("ccw", "cw")), None),
        ],
        "spatial": [
            ("platform r = 25 mm", lambda: presets.seed_spatial("reflective", platform_radius=0.025), None),
            ("crossed winding", lambda: presets.seed_spatial("reflective", platform_axis=(0.0, 0.0, -1.0)), None),
            (f"tilt {tilt_deg:g}° about x", lambda: presets.seed_spatial("reflective", motion="3R3T"),
             (0.0, 0.0, 0.30, tilt, 0.0, 0.0)),
        ],
    }
    rows = []
    for robot in ("planar", "spatial"):
        for shape in ("circle", "rhombus"):
            rows.append(Experiment(robot, "conventional", shape, controller="pulley", variant="pulley-aware controller"))
        for variant, build, centre in variants[robot]:
            for shape in ("circle", "rhombus"):
                rows.append(Experiment(robot, "reflective", shape, variant=variant, build=build, centre=centre))
    return rows


def run_experiment(experiment: Experiment, *, duration: float = 10.0, rate: float = 100.0) -> StudyRow:
    """Runs one experiment: the seed's trajectory size, centred at ``experiment.centre`` or the robot's home."""
    robot = experiment.make_robot()
    centre = experiment.centre if experiment.centre is not None else robot.home
    size = SEED_SIZES[(experiment.robot, experiment.shape)]
    make = traj.circle if experiment.shape == "circle" else traj.rhombus
    trajectory = make(centre, size, duration=duration, rate=rate, motion=robot.motion)
    return StudyRow(experiment, tracking_error(robot, trajectory, controller=experiment.controller))


def run_study(*, beyond: bool = True, duration: float = 10.0, rate: float = 100.0, progress=None) -> List[StudyRow]:
    """Runs the seed's experiments (and, with ``beyond``, the ones beyond the seed); ``progress(done, total)`` after each."""
    experiments = seed_experiments() + (beyond_experiments() if beyond else [])
    rows = []
    for k, experiment in enumerate(experiments):
        rows.append(run_experiment(experiment, duration=duration, rate=rate))
        if progress is not None:
            progress(k + 1, len(experiments))
    return rows


#: Errors below this (mm, a nanometre) are rounding: the table prints "<1e-6".
ROUNDING_MM = 1e-6


def _mm(metres: float) -> str:
    """Millimetres with 3 decimals; values below a micrometre in scientific notation, and
    below a nanometre (rounding, whose digits mean nothing) as "<1e-6"."""
    mm = 1e3 * metres
    if mm >= 1e-3:
        return f"{mm:.3f}"
    return f"{mm:.0e}" if mm >= ROUNDING_MM else "<1e-6"


def format_table(rows: List[StudyRow]) -> str:
    """One table: max and mean error and path error in mm, beside the seed's measured values."""
    header = ("robot", "design", "controller", "trajectory", "variant", "err max", "err mean",
              "path max", "path mean", "seed max", "seed mean")
    lines = []
    for row in rows:
        e, r = row.experiment, row.result
        seed = e.seed
        lines.append((e.robot, e.design, e.controller, e.shape, e.variant or "—",
                      _mm(r.max), _mm(r.mean), _mm(r.path_max), _mm(r.path_mean),
                      f"{seed[0]:.2f}" if seed else "—", f"{seed[1]:.2f}" if seed else "—"))
    widths = [max(len(h), *(len(line[i]) for line in lines)) for i, h in enumerate(header)]

    def fmt(cells):
        return "  ".join(c.ljust(w) if i < 5 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths)))

    out = [fmt(header), "  ".join("-" * w for w in widths)] + [fmt(line) for line in lines]
    out.append("errors in mm (<1e-6: below a nanometre, i.e. rounding: exact); seed = the seed's camera "
               "measurements (path error) of its prototypes.")
    return "\n".join(out)


# -- beyond the seed: error maps ----------------------------------------------------------------

def error_map(robot: Robot, *, bounds=None, resolution: float = 0.01, controller: str = "point",
              home=None, orientation=None) -> ErrorMap:
    """The study's error at every point of a grid instead of along a trajectory: the controller,
    calibrated at ``home``, commands the pose q_d; the robot reaches q_a (FK of its real geometry,
    started at q_d). Planar robots give a 2-D map; spatial ones a 2-D map in the horizontal plane
    at the home height unless ``bounds`` has three pairs. ``bounds`` (default: ±15 cm planar,
    ±20 cm spatial about home) is clipped to the frame's box, and each axis runs from its low
    to its high bound in equal steps of at most ``resolution`` (``cdpr.workspace.grid``'s rule).
    Computed in parallel in Rust. A point where the cable geometry is undefined or FK fails is
    NaN, and counted in ``failed``.
    """
    home = robot.home if home is None else np.asarray(home, dtype=float)
    if home is None:
        raise InvalidInputError(f"home: the robot has no home (the controller's calibration pose): pass home=, "
                                f"a pose of {robot.dof} numbers for motion {robot.motion}")
    if home.shape != (robot.dof,):
        raise InvalidInputError(f"home: expected shape ({robot.dof},) for motion {robot.motion}, got "
                         f"{None if home is None else home.shape}")
    from . import _grid

    dims = 2 if robot.is_planar else 3
    if bounds is None:
        span = 0.15 if robot.is_planar else 0.2
        bounds = [(home[k] - span, home[k] + span) for k in range(2)]
    bounds = [tuple(map(float, b)) for b in bounds]
    if len(bounds) not in ((2,) if robot.is_planar else (2, 3)) or any(len(b) != 2 or not b[0] < b[1]
                                                                        for b in bounds):
        raise InvalidInputError(f"bounds: expected {'2' if robot.is_planar else '2 or 3'} pairs (low, high) with "
                         f"low < high, got {bounds}")
    if not robot.is_planar and len(bounds) == 2:
        bounds.append((float(home[2]), float(home[2])))
    frame = _grid.frame_box(robot.frame_anchors, dims - 1)
    axes = _grid.axes(_grid.clip(bounds, frame), resolution)
    rotation = home[dims:] if orientation is None else np.asarray(orientation, dtype=float)
    # Every point in the core, in parallel: NaN (counted in ``failed``) where it has no geometry
    # or FK fails, so no point aborts the map.
    return robot._error_map(axes, rotation, home, controller)


def compare_designs(robot: str = "planar", *, resolution: float = 0.01) -> List[Tuple[str, ErrorMap]]:
    """Error maps of the conventional design, the reflective one, and the reflective one with
    a 25 mm platform pulley, for the planar or spatial preset."""
    make = presets.seed_planar if robot == "planar" else presets.seed_spatial
    designs = [("conventional", make("conventional")), ("reflective", make("reflective")),
               ("reflective, platform r = 25 mm", make("reflective", platform_radius=0.025))]
    return [(name, error_map(r, resolution=resolution)) for name, r in designs]

