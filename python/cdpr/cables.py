"""Real cables: elastic and sagging cable models, and what they explain of the seed's residual.

``Cables(axial_stiffness=EA, linear_mass=rho)`` goes into ``Robot(..., cables=...)``. The robot's
``unstrained_lengths`` (IK), ``equilibrium`` (FK), ``cable_wrench``, ``stiffness_matrix`` and
``natural_frequencies`` take ``cable="elastic"`` or ``"sagging"``. See docs/cables.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import presets, trajectory as traj
from ._core import Cables, EquilibriumResult, UnstrainedResult
from .errors import ConvergenceError, InvalidInputError
from .results import TrackingResult
from .robot import Robot
from .seed import SEED_MEASURED, SEED_PULLEY_MAX_MM, SEED_SIZES

__all__ = [
    "Cables",
    "UnstrainedResult",
    "EquilibriumResult",
    "with_cables",
    "seed_residual_study",
    "fit_axial_stiffness",
    "FitError",
    "SEED_PULLEY_MAX_MM",
]

def with_cables(robot: Robot, axial_stiffness, linear_mass=0.0) -> Robot:
    """The same robot with other cable properties (through its description)."""
    description = robot.to_dict()
    description["cables"] = {"axial_stiffness": axial_stiffness, "linear_mass": linear_mass}
    return Robot.from_dict(description)


def _tracking_error(robot: Robot, trajectory: traj.Trajectory, *, cable: str = "elastic",
                   controller: str = "point", tension_aware: bool = False, home=None):
    """Tracking error of a robot with real cables (its pulley geometry and its ``robot.cables``).

    The controller is calibrated at ``home`` (default: the trajectory's centre), where the
    unstrained lengths L0_home hold the platform. It commands Δl = l_ctrl(q_d) − l_ctrl(home)
    with the ``controller`` model ("point" by default); the winches pay out L0_home + Δl, and the
    platform settles at the equilibrium of those unstrained lengths. A ``tension_aware``
    controller commands ``unstrained_lengths(q_d)`` of the real model instead (exact).
    Sagging cables use the point model for the real robot (the only model they have).
    The loop over the samples runs in the core; ``residual`` is the wrench balance (N). A sample
    without an equilibrium raises ``ConvergenceError`` naming it.
    """
    if trajectory.motion != robot.motion:
        raise InvalidInputError(f"trajectory: made for motion {trajectory.motion}, but the robot is {robot.motion}")
    if cable not in ("elastic", "sagging"):
        raise InvalidInputError(f"cable: expected 'elastic' or 'sagging', got {cable!r}")
    if robot.cables is None:
        raise InvalidInputError("cable: the robot has rigid cables; give it cables=cdpr.Cables(axial_stiffness=EA, ...)")
    home = np.asarray(trajectory.centre if home is None else home, dtype=float)
    result, converged = robot._track_cables(trajectory, home, controller, cable, bool(tension_aware))
    if not converged.all():
        k = int(np.flatnonzero(~converged)[0])
        raise ConvergenceError(
            f"equilibrium did not converge at sample {k} (t = {trajectory.time[k]:.3f} s, "
            f"residual {result.residual[k]:.3e} N)")
    return result


def _experiment(robot_name: str, shape: str, duration: float, rate: float):
    robot = presets.seed_planar("reflective") if robot_name == "planar" else presets.seed_spatial("reflective")
    make = traj.circle if shape == "circle" else traj.rhombus
    return robot, make(robot.home, SEED_SIZES[(robot_name, shape)], duration=duration, rate=rate)


class FitError(ConvergenceError):
    """The EA fit met a sample without an equilibrium: it stops rather than guess."""


#: What the fits match: the max of |p_a − p_d| ("error") or of the distance to the path ("path").
MEASURES = ("error", "path")


@dataclass(frozen=True)
class Fit:
    """One fitted EA and the tracking it gives when re-evaluated."""

    axial_stiffness: Optional[float]
    """EA (N) whose max error (or max path error) equals the seed's measured max; None when the
    bounds do not bracket it."""
    result: Optional[TrackingResult]
    """The tracking re-evaluated at that EA."""


@dataclass(frozen=True)
class SeedResidualStudy:
    axial_stiffness: np.ndarray
    """The EA values swept (N)."""
    max_error: Dict[Tuple[str, str], np.ndarray]
    """Max |p_a − p_d| (m) per (robot, shape), one per EA."""
    max_path: Dict[Tuple[str, str], np.ndarray]
    """Max distance to the path (m) per (robot, shape), one per EA."""
    fits: Dict[Tuple[str, str, str], Fit]
    """Per (robot, shape, measure) with measure "error" or "path"."""
    linear_mass: float
    lengths: Dict[str, Tuple[float, float]]
    """Per robot: the mean free length and the mean stretched (total) length of the model's
    cables at home (m)."""

    @property
    def fitted(self) -> Dict[Tuple[str, str], Optional[float]]:
        """EA fitted to the max |p_a − p_d| per (robot, shape)."""
        return {(r, s): f.axial_stiffness for (r, s, m), f in self.fits.items() if m == "error"}


def _track(robot, trajectory, ea, rho, cable) -> TrackingResult:
    try:
        return _tracking_error(with_cables(robot, ea, rho), trajectory, cable=cable)
    except ConvergenceError as e:
        raise FitError(f"EA = {ea:.6g} N: {e}; the study stops here (a sample without an equilibrium "
                       "says nothing about the size of the error)") from None


def _measure(result: TrackingResult, measure: str) -> float:
    return result.max if measure == "error" else result.path_max


def fit_axial_stiffness(robot_name: str, shape: str, target_mm: float, *, measure: str = "error",
                        linear_mass: float = 0.0, cable: str = "elastic", duration: float = 10.0,
                        rate: float = 100.0, bounds=(10.0, 1e5), rtol: float = 1e-4) -> Fit:
    """The EA for which the reflective seed robot's max tracking error (``measure="error"``) or
    max path error (``"path"``) equals ``target_mm``: bisection in log EA (the error falls
    monotonically with EA). Raises ``FitError`` when a sample has no equilibrium."""
    if measure not in MEASURES:
        raise InvalidInputError(f"measure: expected 'error' or 'path', got {measure!r}")
    robot, trajectory = _experiment(robot_name, shape, duration, rate)
    target = target_mm * 1e-3
    lo, hi = math.log(bounds[0]), math.log(bounds[1])
    if _measure(_track(robot, trajectory, bounds[1], linear_mass, cable), measure) > target:
        return Fit(None, None)
    if _measure(_track(robot, trajectory, bounds[0], linear_mass, cable), measure) < target:
        return Fit(None, None)
    for _ in range(100):
        if hi - lo < rtol:
            break
        mid = 0.5 * (lo + hi)
        if _measure(_track(robot, trajectory, math.exp(mid), linear_mass, cable), measure) > target:
            lo = mid
        else:
            hi = mid
    ea = math.exp(0.5 * (lo + hi))
    return Fit(ea, _track(robot, trajectory, ea, linear_mass, cable))


def _home_lengths(robot: Robot) -> Tuple[float, float]:
    g = robot.inverse_kinematics(robot.home, model="pulley")
    return float(np.mean(g.free_lengths)), float(np.mean(g.lengths))


def seed_residual_study(axial_stiffness: Optional[Sequence[float]] = None, *, linear_mass: float = 0.0,
                        duration: float = 10.0, rate: float = 100.0, fit: bool = True,
                        progress=None) -> SeedResidualStudy:
    """Max tracking error and max path error of the seed's reflective test-beds against the
    cables' EA, and the EA that reproduces each of the seed's measured maxima, fitted to either
    measure (a hypothesis: the rest of the seed's error is cable stretch)."""
    ea = np.geomspace(10.0, 1e4, 19) if axial_stiffness is None else np.asarray(axial_stiffness, dtype=float)
    max_error, max_path, fits, lengths = {}, {}, {}, {}
    for (robot_name, shape), target in SEED_PULLEY_MAX_MM.items():
        robot, trajectory = _experiment(robot_name, shape, duration, rate)
        lengths[robot_name] = _home_lengths(robot)
        results = [_track(robot, trajectory, v, linear_mass, "elastic") for v in ea]
        max_error[(robot_name, shape)] = np.array([r.max for r in results])
        max_path[(robot_name, shape)] = np.array([r.path_max for r in results])
        if fit:
            for measure in MEASURES:
                fits[(robot_name, shape, measure)] = fit_axial_stiffness(
                    robot_name, shape, target, measure=measure, linear_mass=linear_mass, duration=duration,
                    rate=rate)
        if progress is not None:
            progress(robot_name, shape)
    return SeedResidualStudy(ea, max_error, max_path, fits, linear_mass, lengths)


def _mm(fit: Fit, attribute: str) -> Optional[float]:
    return None if fit is None or fit.result is None else 1e3 * getattr(fit.result, attribute)


def study_rows(study: SeedResidualStudy) -> List[dict]:
    """One dict per experiment (the ``--json`` output of ``cdpr study --cables``); lengths in mm,
    EA in N, None where a fit is missing."""
    rows = []
    for (robot_name, shape), seed_max in SEED_PULLEY_MAX_MM.items():
        e = study.fits.get((robot_name, shape, "error"))
        p = study.fits.get((robot_name, shape, "path"))
        free, total = study.lengths[robot_name]
        rows.append({
            "robot": robot_name,
            "trajectory": shape,
            "seed_max_mm": seed_max,
            "seed_mean_mm": SEED_MEASURED[(robot_name, "reflective", shape)][1],
            "ea_fit_error_N": None if e is None else e.axial_stiffness,
            "ea_fit_path_N": None if p is None else p.axial_stiffness,
            "max_error_mm_at_fit": _mm(e, "max"),
            "mean_error_mm_at_fit": _mm(e, "mean"),
            "max_path_mm_at_fit": _mm(p, "path_max"),
            "mean_path_mm_at_fit": _mm(p, "path_mean"),
            "max_mm": (1e3 * study.max_error[(robot_name, shape)]).tolist(),
            "max_path_mm": (1e3 * study.max_path[(robot_name, shape)]).tolist(),
            "home_free_length_m": free,
            "home_stretched_length_m": total,
        })
    return rows


def format_seed_residual(study: SeedResidualStudy) -> str:
    header = ("robot", "shape", "seed max", "seed mean", "EA fit |e|", "mean |e| at fit", "EA fit path",
              "mean path at fit")
    lines = []
    for row in study_rows(study):
        f = lambda v, d=2: "—" if v is None else f"{v:.{d}f}"  # noqa: E731
        lines.append((row["robot"], row["trajectory"], f(row["seed_max_mm"]), f(row["seed_mean_mm"]),
                      f(row["ea_fit_error_N"], 1), f(row["mean_error_mm_at_fit"], 3), f(row["ea_fit_path_N"], 1),
                      f(row["mean_path_mm_at_fit"], 3)))
    widths = [max(len(h), *(len(line[i]) for line in lines)) for i, h in enumerate(header)]
    fmt = lambda cells: "  ".join(c.ljust(w) if i < 2 else c.rjust(w)  # noqa: E731
                                  for i, (c, w) in enumerate(zip(cells, widths)))
    out = [fmt(header), "  ".join("-" * w for w in widths)] + [fmt(line) for line in lines]
    out.append("mm and N; |e| = |p_a − p_d|, path = distance to the path (what the seed's camera measured).")
    return "\n".join(out)
