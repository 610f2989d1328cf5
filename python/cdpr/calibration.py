"""Self-calibration: the robot's real geometry from its own cable readings.

At sample k the platform sits at pose q_k (known or not) and the encoders read m_k. The model
(conventions, "Calibration") is g_i·m_k,i = l_i(q_k; θ) + o_i, or with ``reference=q_ref``
(encoders zeroed there) g_i·m_k,i = l_i(q_k; θ) − l_i(q_ref; θ). The solver is the Rust core's
Levenberg–Marquardt with every pose block eliminated by its Schur complement.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .errors import InvalidInputError
from ._core import Robot

GROUPS = ("frame_anchors", "platform_anchors", "offsets", "gains", "pulley_radii")
LOSSES = ("linear", "huber", "soft_l1")
#: Default ``loss_scale`` (m) of the robust losses: a reading off by more than a millimetre
#: starts to count less.
DEFAULT_LOSS_SCALE = 1e-3

__all__ = ["Calibration", "calibrate", "plan_poses", "GROUPS", "LOSSES"]


@dataclass(frozen=True, eq=False)
class Calibration:
    """The result of :func:`calibrate`.

    ``parameters`` are named like ``frame_anchors[3].y`` and ordered by group, cable and
    coordinate; ``values``, ``nominal`` and ``std`` follow that order. ``cost`` is Σ r² in m²
    (not halved), r = g·m − l − o. ``std`` is one standard deviation from the covariance
    σ²·(JᵀJ)⁻¹ with σ² = cost/(m − p) (m residuals, p unknowns including the poses); for a
    robust loss, the IRLS-weighted cost and Jacobian.
    """

    robot: Robot
    """The calibrated robot: the nominal description with the estimated geometry."""
    nominal_robot: Robot
    poses: npt.NDArray[np.float64]
    """(K, dof) poses: the known coordinates as given, the rest estimated."""
    offsets: npt.NDArray[np.float64]
    """(n,) offsets o_i; with a reference, −l(q_ref) of the calibrated robot."""
    gains: npt.NDArray[np.float64]
    residuals: npt.NDArray[np.float64]
    """(K, n) residuals r = g·m − l − o, m."""
    weights: npt.NDArray[np.float64]
    """(K, n) IRLS weights of the robust loss (all 1 for ``loss="linear"``)."""
    cost: float
    objective: float
    """What the loss minimised: s²·Σρ(r²/s²) (equal to ``cost`` for the linear loss)."""
    parameters: Tuple[str, ...]
    values: npt.NDArray[np.float64]
    nominal: npt.NDArray[np.float64]
    std: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]
    converged: bool
    """True only when a stopping test (gradient, cost decrease, step or exact fit at the
    rounding level) was met within ``max_iterations``; ``message`` says which."""
    iterations: int
    message: str
    n_residuals: int
    n_unknowns: int
    sigma: float
    """√(cost/(m − p)), m; NaN when m ≤ p."""
    warnings: Tuple[str, ...] = field(default=())

    @property
    def rms(self) -> float:
        """Root mean square of the residuals, m."""
        return float(np.sqrt(self.cost / self.residuals.size))

    @property
    def rms_per_cable(self) -> npt.NDArray[np.float64]:
        """(n,) residual RMS of each cable, m."""
        return np.asarray(np.sqrt(np.mean(self.residuals**2, axis=0)))

    @property
    def change(self) -> npt.NDArray[np.float64]:
        """Estimate minus nominal value, per parameter."""
        return np.asarray(self.values - self.nominal)

    @property
    def outliers(self) -> npt.NDArray[np.intp]:
        """Sample indices with a residual beyond 3σ."""
        if not np.isfinite(self.sigma):
            return np.zeros(0, dtype=np.intp)
        return np.flatnonzero(np.any(np.abs(self.residuals) > 3.0 * self.sigma, axis=1))

    def summary(self, *, unit: str = "mm") -> str:
        """A table of every parameter's nominal value, estimate, change and standard
        deviation, and the residual RMS per cable (lengths in ``unit``: "mm" or "m")."""
        if unit not in ("mm", "m"):
            raise InvalidInputError(f"unit: expected 'mm' or 'm', got {unit!r}")
        factor = 1e3 if unit == "mm" else 1.0
        width = max([len("parameter")] + [len(p) for p in self.parameters])
        lines = [
            f"{'parameter':<{width}}  {'nominal':>12}  {'estimate':>12}  {'change':>10}  {'std':>10}",
        ]
        for name, nominal, value, std in zip(self.parameters, self.nominal, self.values, self.std):
            scale = 1.0 if name.startswith("gains") else factor
            lines.append(
                f"{name:<{width}}  {nominal * scale:12.4f}  {value * scale:12.4f}  "
                f"{(value - nominal) * scale:10.4f}  {std * scale:10.4f}"
            )
        lines.append(f"(lengths in {unit}; gains unitless)")
        lines.append("")
        lines.append(f"{'cable':<8}  {'rms [' + unit + ']':>10}")
        for i, rms in enumerate(self.rms_per_cable):
            lines.append(f"cable {i:<2}  {rms * factor:10.4f}")
        lines.append("")
        lines.append(
            f"samples {self.residuals.shape[0]}, residuals {self.n_residuals}, unknowns {self.n_unknowns} "
            f"(parameters {len(self.parameters)} + pose coordinates {self.n_unknowns - len(self.parameters)})"
        )
        lines.append(f"cost {self.cost:.6e} m^2, rms {self.rms * factor:.4f} {unit}, sigma {self.sigma * factor:.4f} {unit}")
        lines.append(
            f"converged {self.converged} after {self.iterations} iterations ({self.message}); "
            f"outliers (beyond 3 sigma): {list(map(int, self.outliers)) or 'none'}"
        )
        for w in self.warnings:
            lines.append(f"warning: {w}")
        return "\n".join(lines)


def _float_array(name: str, value: Any, ndim: int) -> npt.NDArray[np.float64]:
    try:
        array = np.ascontiguousarray(np.asarray(value, dtype=np.float64))
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"{name}: expected an array of numbers ({error})") from None
    if array.ndim != ndim:
        raise InvalidInputError(f"{name}: expected a {ndim}-D array, got shape {array.shape}")
    return array


def _groups(name: str, value: Union[str, Iterable[str]]) -> Tuple[str, ...]:
    items = (value,) if isinstance(value, str) else tuple(value)
    for item in items:
        if not isinstance(item, str):
            raise InvalidInputError(f"{name}: expected names (str), got {item!r}")
    return items


def calibrate(
    robot: Robot,
    lengths: npt.ArrayLike,
    *,
    poses: Optional[npt.ArrayLike] = None,
    reference: Optional[npt.ArrayLike] = None,
    free: Union[str, Sequence[str]] = ("frame_anchors", "offsets"),
    fixed: Union[str, Sequence[str]] = (),
    model: str = "point",
    loss: str = "linear",
    loss_scale: Optional[float] = None,
    guess: Optional[Mapping[str, float]] = None,
    max_iterations: int = 200,
    tol: float = 1e-12,
) -> Calibration:
    """Estimate the robot's geometry from K samples of its cable readings.

    Args:
        robot: the nominal robot (its structure, and the start for every parameter).
        lengths: (K, n) readings in metres.
        poses: (K, dof) with NaN where a coordinate is unknown (a row of NaN: an unknown
            pose), or None (every pose unknown). Unknown poses start at FK of the nominal robot.
        reference: a pose (dof,) at which every reading is zero by definition; then
            ``"offsets"`` may not be free and ``.offsets`` reports −l(q_ref).
        free: any of ``"frame_anchors"``, ``"platform_anchors"``, ``"offsets"``,
            ``"pulley_radii"`` (frame pulleys, ``model="pulley"``), ``"gains"``.
        fixed: coordinates held at the nominal value, e.g. ``"frame_anchors[3].y"``: how the
            gauge is pinned.
        model: ``"point"`` or ``"pulley"``.
        loss: ``"linear"``, ``"huber"`` or ``"soft_l1"``; ``loss_scale`` in m (default 1 mm).
        guess: start values by parameter name (free parameters only). Offsets start at the
            mean reading minus length over the samples whose pose is fully known; with every
            pose unknown, at 0 (the readings are lengths) or at the mean reading minus the
            lengths at the frame's centre (or home), whichever start FK fits better. A start
            that misses the readings by more than 1 % of the frame warns: give the offsets
            here or use ``reference``. Samples whose pose lands in a wrong basin are re-solved
            from other starts (see the guide's calibration chapter).
        max_iterations: bound on the Levenberg–Marquardt iterations.
        tol: relative stopping tolerance.

    Raises:
        ValueError: bad input, or data that cannot determine some direction of the
            parameters (the message names it and says what to fix or measure).

    Warns when the data are near-degenerate (condition number) or when there are fewer
    samples than parameters + 4; the standard deviations are reported either way.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot: expected a cdpr.Robot, got {type(robot).__name__}")
    n, dof = robot.n_cables, robot.dof
    readings = _float_array("lengths", lengths, 2)
    if readings.shape[1] != n or readings.shape[0] < 1:
        raise InvalidInputError(f"lengths: expected shape (K, {n}) with K >= 1, got {readings.shape}")
    pose_array = None
    if poses is not None:
        pose_array = _float_array("poses", poses, 2)
        if pose_array.shape != (readings.shape[0], dof):
            raise InvalidInputError(f"poses: expected shape ({readings.shape[0]}, {dof}), got {pose_array.shape}")
    reference_array = None
    if reference is not None:
        reference_array = _float_array("reference", reference, 1)
        if reference_array.shape != (dof,) or not np.all(np.isfinite(reference_array)):
            raise InvalidInputError(f"reference: expected a finite pose of length {dof}")
    if loss not in LOSSES:
        raise InvalidInputError(f"loss: expected one of {', '.join(map(repr, LOSSES))}, got {loss!r}")
    scale = DEFAULT_LOSS_SCALE if loss_scale is None else float(loss_scale)
    if not (np.isfinite(scale) and scale > 0):
        raise InvalidInputError(f"loss_scale: must be finite and > 0 (metres), got {loss_scale!r}")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) or max_iterations < 0:
        raise InvalidInputError(f"max_iterations: expected an integer >= 0, got {max_iterations!r}")
    guesses = [(str(k), float(v)) for k, v in (guess or {}).items()]
    result = _core._calibrate(
        robot,
        readings,
        pose_array,
        reference_array,
        list(_groups("free", free)),
        list(_groups("fixed", fixed)),
        model,
        loss,
        scale,
        guesses,
        int(max_iterations),
        float(tol),
    )
    for message in result["warnings"]:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    variance = float(result["variance"])
    return Calibration(
        robot=result["robot"],
        nominal_robot=robot,
        poses=result["poses"],
        offsets=result["offsets"],
        gains=result["gains"],
        residuals=result["residuals"],
        weights=result["weights"],
        cost=float(result["cost"]),
        objective=float(result["objective"]),
        parameters=tuple(result["parameters"]),
        values=result["values"],
        nominal=result["nominal"],
        std=result["std"],
        covariance=result["covariance"],
        converged=bool(result["converged"]),
        iterations=int(result["iterations"]),
        message=str(result["message"]),
        n_residuals=int(result["n_residuals"]),
        n_unknowns=int(result["n_unknowns"]),
        sigma=float(np.sqrt(variance)) if np.isfinite(variance) else float("nan"),
        warnings=tuple(result["warnings"]),
    )


def plan_poses(
    robot: Robot,
    k: int,
    *,
    region: Union[Tuple[npt.ArrayLike, npt.ArrayLike], npt.ArrayLike],
    free: Union[str, Sequence[str]] = ("frame_anchors", "offsets"),
    fixed: Union[str, Sequence[str]] = (),
    model: str = "point",
    reference: Optional[npt.ArrayLike] = None,
    candidates: int = 2000,
    seed: int = 0,
) -> npt.NDArray[np.float64]:
    """Pick k poses that maximise the information about the free parameters (D-optimal).

    ``region`` is a box ``(low, high)`` of poses (dof,) each, sampled at ``candidates``
    uniform random poses (``seed``), or an (N, dof) array of candidate poses. Poses where the
    cable geometry is undefined are dropped. Every pose counts as unknown when measured, so a
    pose's information is what is left after its own pose is eliminated (the Schur complement).
    The greedy choice maximises log det(εI + Σ B_kᵀB_k), ε small: directions that no pose can
    pin (an unfixed gauge) do not stop the choice. Returns (k, dof) poses.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise InvalidInputError(f"k: expected an integer >= 1, got {k!r}")
    dof = robot.dof
    if isinstance(region, tuple) and len(region) == 2:
        low = _float_array("region[0]", region[0], 1)
        high = _float_array("region[1]", region[1], 1)
        if low.shape != (dof,) or high.shape != (dof,) or np.any(high < low):
            raise InvalidInputError(f"region: expected (low, high) poses of length {dof} with low <= high")
        rng = np.random.default_rng(seed)
        pool = low + (high - low) * rng.random((int(candidates), dof))
    else:
        pool = _float_array("region", region, 2)
        if pool.shape[1] != dof:
            raise InvalidInputError(f"region: expected candidate poses of shape (N, {dof}), got {pool.shape}")
    defined = np.isfinite(robot.cable_lengths(np.ascontiguousarray(pool), model=model, check=False)).all(axis=1)
    if defined.sum() < k:
        raise InvalidInputError(f"region: only {defined.sum()} candidate poses have a defined cable geometry, need {k}")
    pool = np.ascontiguousarray(pool[defined])
    reference_array = None if reference is None else _float_array("reference", reference, 1)
    blocks, _names = _core._calibration_information(
        robot, pool, reference_array, list(_groups("free", free)), list(_groups("fixed", fixed)), model
    )
    p = blocks.shape[2]
    gram = np.einsum("kip,kiq->kpq", blocks, blocks)
    scale = float(np.trace(gram.sum(axis=0))) / max(p, 1)
    information = np.eye(p) * (1e-9 * scale + 1e-300)
    chosen: list[int] = []
    available = np.ones(len(pool), dtype=bool)
    for _ in range(k):
        inverse = np.linalg.inv(information)
        # log det(I + B A⁻¹ Bᵀ) for every candidate (the determinant lemma).
        inner = np.einsum("kip,pq,kjq->kij", blocks, inverse, blocks)
        inner += np.eye(inner.shape[1])
        gain = np.linalg.slogdet(inner)[1]
        gain[~available] = -np.inf
        best = int(np.argmax(gain))
        chosen.append(best)
        available[best] = False
        information = information + gram[best]
    return np.asarray(pool[chosen])
