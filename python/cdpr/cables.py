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
from .errors import ConvergenceError
from .results import TrackingResult
from .robot import Robot
from .seed import SEED_PULLEY_MAX_MM, SEED_SIZES

__all__ = [
    "Cables",
    "UnstrainedResult",
    "EquilibriumResult",
    "with_cables",
    "seed_residual_study",
    "fit_axial_stiffness",
    "plot_seed_residual",
    "SEED_PULLEY_MAX_MM",
]

def with_cables(robot: Robot, axial_stiffness, linear_mass=0.0) -> Robot:
    """The same robot with other cable properties (through its description)."""
    description = robot.to_dict()
    description["cables"] = {"axial_stiffness": axial_stiffness, "linear_mass": linear_mass}
    return Robot.from_dict(description)


def _tracking_error(robot: Robot, trajectory: traj.Trajectory, *, cable: str = "elastic",
                   controller_model: str = "point", tension_aware: bool = False, home=None):
    """Tracking error of a robot with real cables (its pulley geometry and its ``robot.cables``).

    The controller is calibrated at ``home`` (default: the trajectory's centre), where the
    unstrained lengths L0_home hold the platform. It commands Δl = l_ctrl(q_d) − l_ctrl(home)
    with ``controller_model`` ("point" by default); the winches pay out L0_home + Δl, and the
    platform settles at the equilibrium of those unstrained lengths. A ``tension_aware``
    controller commands ``unstrained_lengths(q_d)`` of the real model instead (exact).
    Sagging cables use the point model for the real robot (the only model they have).
    """
    if trajectory.motion != robot.motion:
        raise ValueError(f"trajectory: made for motion {trajectory.motion}, but the robot is {robot.motion}")
    if cable not in ("elastic", "sagging"):
        raise ValueError(f"cable: expected 'elastic' or 'sagging', got {cable!r}")
    if robot.cables is None:
        raise ValueError("cable: the robot has rigid cables; give it cables=cdpr.Cables(axial_stiffness=EA, ...)")
    real = "point" if cable == "sagging" else "pulley"
    home = np.asarray(trajectory.center if home is None else home, dtype=float)
    base = robot.unstrained_lengths(home, cable=cable, model=real)
    if not base.feasible:
        raise ValueError("home: no feasible tensions hold the platform at the calibration pose")
    l_home = robot.cable_lengths(home, controller_model)
    poses = trajectory.poses
    actual = np.empty_like(poses)
    residual = np.empty(len(poses))
    guess = poses[0] if len(poses) else home
    for k, q_d in enumerate(poses):
        if tension_aware:
            l0 = robot.unstrained_lengths(q_d, cable=cable, model=real).lengths
        else:
            l0 = base.lengths + robot.cable_lengths(q_d, controller_model) - l_home
        eq = robot.equilibrium(l0, cable=cable, model=real, guess=guess)
        if not eq.converged:
            raise ConvergenceError(
                f"equilibrium did not converge at sample {k} (t = {trajectory.time[k]:.3f} s, "
                f"residual {eq.residual:.3e} N)")
        actual[k] = eq.pose
        residual[k] = eq.residual
        guess = eq.pose
    width = 2 if robot.is_planar else 3
    error = np.linalg.norm(actual[:, :width] - poses[:, :width], axis=1)
    path_error = trajectory.path_distance(actual[:, :width])
    return TrackingResult(trajectory.time, poses, actual, error, path_error, residual)


def _experiment(robot_name: str, shape: str, duration: float, rate: float):
    robot = presets.seed_planar("reflective") if robot_name == "planar" else presets.seed_spatial("reflective")
    make = traj.circle if shape == "circle" else traj.rhombus
    return robot, make(robot.home, SEED_SIZES[(robot_name, shape)], duration=duration, rate=rate)


@dataclass(frozen=True)
class SeedResidualStudy:
    axial_stiffness: np.ndarray
    """The EA values swept (N)."""
    max_error: Dict[Tuple[str, str], np.ndarray]
    """Max tracking error (m) per (robot, shape), one per EA."""
    fitted: Dict[Tuple[str, str], float]
    """EA (N) at which the max error equals the seed's measured maximum."""
    linear_mass: float


def _max_error(robot, trajectory, ea, rho, cable) -> float:
    """The max error, or inf where some sample has no equilibrium near the last one (very soft
    cables: the commands slacken cables until the platform drops)."""
    try:
        return _tracking_error(with_cables(robot, ea, rho), trajectory, cable=cable).max
    except ConvergenceError:
        return math.inf


def fit_axial_stiffness(robot_name: str, shape: str, target_mm: float, *, linear_mass: float = 0.0,
                        cable: str = "elastic", duration: float = 10.0, rate: float = 100.0,
                        bounds=(1.0, 1e6), rtol: float = 1e-3) -> float:
    """The EA for which the reflective seed robot's max tracking error equals ``target_mm``
    (bisection in log EA; the error falls monotonically with EA)."""
    robot, trajectory = _experiment(robot_name, shape, duration, rate)
    lo, hi = math.log(bounds[0]), math.log(bounds[1])
    target = target_mm * 1e-3
    if _max_error(robot, trajectory, math.exp(hi), linear_mass, cable) > target:
        return math.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _max_error(robot, trajectory, math.exp(mid), linear_mass, cable) > target:
            lo = mid
        else:
            hi = mid
        if hi - lo < rtol:
            break
    return math.exp(0.5 * (lo + hi))


def seed_residual_study(axial_stiffness: Optional[Sequence[float]] = None, *, linear_mass: float = 0.0,
                        duration: float = 10.0, rate: float = 100.0, fit: bool = True,
                        progress=None) -> SeedResidualStudy:
    """Max tracking error of the seed's reflective test-beds against the cables' EA, and the EA
    that reproduces each of the seed's measured maxima (a hypothesis: the rest of the seed's
    error is cable stretch)."""
    ea = np.geomspace(10.0, 1e4, 19) if axial_stiffness is None else np.asarray(axial_stiffness, dtype=float)
    max_error = {}
    fitted = {}
    for (robot_name, shape), target in SEED_PULLEY_MAX_MM.items():
        robot, trajectory = _experiment(robot_name, shape, duration, rate)
        max_error[(robot_name, shape)] = np.array(
            [_max_error(robot, trajectory, v, linear_mass, "elastic") for v in ea])
        if fit:
            fitted[(robot_name, shape)] = fit_axial_stiffness(
                robot_name, shape, target, linear_mass=linear_mass, duration=duration, rate=rate)
        if progress is not None:
            progress(robot_name, shape)
    return SeedResidualStudy(ea, max_error, fitted, linear_mass)


def format_seed_residual(study: SeedResidualStudy) -> str:
    lines = ["robot    shape    seed max (mm)   EA fit (N)"]
    for key, target in SEED_PULLEY_MAX_MM.items():
        fit = study.fitted.get(key, float("nan"))
        lines.append(f"{key[0]:<8} {key[1]:<8} {target:>13.2f}   {fit:>10.1f}")
    return "\n".join(lines)


def plot_seed_residual(study: SeedResidualStudy, filename: str) -> None:
    """Max error vs EA (log-log) per experiment, with the seed's measured maxima marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (key, errors), colour in zip(study.max_error.items(), ["C0", "C1", "C2", "C3"]):
        label = f"{key[0]} {key[1]}"
        errors = np.where(np.isfinite(errors), errors, np.nan)
        ax.loglog(study.axial_stiffness, errors * 1e3, "-o", ms=3, color=colour, label=label)
        target = SEED_PULLEY_MAX_MM[key]
        ax.axhline(target, color=colour, ls=":", lw=0.8)
        if key in study.fitted and math.isfinite(study.fitted[key]):
            ax.plot([study.fitted[key]], [target], "*", ms=12, color=colour)
    ax.set_xlabel("axial stiffness EA of each model cable (N)")
    ax.set_ylabel("max tracking error (mm)")
    ax.set_title("Reflective seed robots, elastic cables: max error vs EA\n(dotted: seed's measured max; star: fit)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(filename, dpi=120)
    plt.close(fig)
