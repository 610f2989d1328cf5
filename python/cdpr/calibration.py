"""Self-calibration: the robot's real geometry from its own cable readings.

At sample k the platform sits at pose q_k (known or not) and the encoders read m_k. The model
(conventions, "Calibration") is g_i·m_k,i = l_i(q_k; θ) + o_i, or with ``reference=q_ref``
(encoders zeroed there) g_i·m_k,i = l_i(q_k; θ) − l_i(q_ref; θ). The solver is the Rust core's
Levenberg–Marquardt with every pose block eliminated by its Schur complement.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .errors import InvalidInputError
from ._core import Robot

_DEFAULTS = _core.CALIBRATION_DEFAULTS
GROUPS: Tuple[str, ...] = _core.CALIBRATION_GROUPS
LOSSES: Tuple[str, ...] = _core.LOSSES
#: Default ``loss_scale`` (m) of the robust losses, from the core: a reading off by more than
#: a millimetre starts to count less.
DEFAULT_LOSS_SCALE: float = float(_DEFAULTS["loss_scale"])
#: Significance of the outlier test (Bonferroni over every residual).
OUTLIER_LEVEL = 0.05


def _t_cdf(t: float, dof: float) -> float:
    """Student-t CDF with ``dof`` degrees of freedom (``math.inf``: the normal CDF), from the
    regularized incomplete beta function I_x(dof/2, 1/2), x = dof/(dof + t²)."""
    if math.isinf(dof):
        return 0.5 * math.erfc(-t / math.sqrt(2.0))
    x = dof / (dof + t * t)
    tail = 0.5 * _beta_inc(0.5 * dof, 0.5, x)
    return 1.0 - tail if t > 0 else tail


def _beta_inc(a: float, b: float, x: float) -> float:
    """Regularized incomplete beta I_x(a, b) by its continued fraction (Lentz), to ~1e-15."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x > (a + 1.0) / (a + b + 2.0):
        return 1.0 - _beta_inc(b, a, 1.0 - x)
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-16:
            break
    return math.exp(log_front) * h / a


def t_quantile(p: float, dof: float) -> float:
    """The p-quantile of Student's t with ``dof`` degrees of freedom (``math.inf``: normal),
    by bisection on the CDF (to 1e-12)."""
    if not (0.0 < p < 1.0) or not dof > 0:
        raise InvalidInputError(f"t_quantile: expected 0 < p < 1 and dof > 0, got p={p!r}, dof={dof!r}")
    if p < 0.5:
        return -t_quantile(1.0 - p, dof)
    low, high = 0.0, 1.0
    while _t_cdf(high, dof) < p:
        high *= 2.0
        if high > 1e300:
            return math.inf
    for _ in range(200):
        middle = 0.5 * (low + high)
        if _t_cdf(middle, dof) < p:
            low = middle
        else:
            high = middle
        if high - low <= 1e-12 * max(1.0, high):
            break
    return 0.5 * (low + high)

__all__ = ["Calibration", "calibrate", "plan_poses", "t_quantile", "GROUPS", "LOSSES"]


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
    """√(cost/(m − p)), m; NaN when m ≤ p. With ``sigma=`` given to :func:`calibrate`, that
    known value."""
    leverage: npt.NDArray[np.float64]
    """(K, n) leverage h of every residual: the diagonal of the hat matrix J(JᵀJ)⁻¹Jᵀ over
    every unknown (geometry and pose coordinates); Σh = number of unknowns."""
    start_objectives: npt.NDArray[np.float64]
    """Objective reached from each start (start 0: nominal or ``guess``; NaN: failed)."""
    sigma_known: bool = False
    """True when ``sigma`` is the known reading noise given to :func:`calibrate` (the
    intervals then use the normal distribution), False when it is estimated (Student t)."""
    warnings: Tuple[str, ...] = field(default=())
    resampling: Optional[str] = None
    """``"jackknife"`` or ``"bootstrap"`` when :func:`calibrate` refitted resampled data, else None."""
    replicates: Optional[npt.NDArray[np.float64]] = None
    """(R, p) the parameters of each resampled fit (NaN rows: a replicate that did not
    converge); None without resampling."""

    @property
    def resampled_std(self) -> Optional[npt.NDArray[np.float64]]:
        """(p,) the resampling estimate of each parameter's standard deviation, from the
        converged replicates: the jackknife's √((K−1)/K·Σ(θ₍ₖ₎ − θ̄)²), or the bootstrap
        replicates' sample std; None without resampling, NaN with fewer than 2 converged."""
        if self.replicates is None:
            return None
        good = self.replicates[np.all(np.isfinite(self.replicates), axis=1)]
        if len(good) < 2:
            return np.full(self.values.shape, np.nan)
        if self.resampling == "jackknife":
            spread = good - good.mean(axis=0)
            return np.asarray(np.sqrt((len(good) - 1) / len(good) * np.sum(spread * spread, axis=0)))
        return np.asarray(np.std(good, axis=0, ddof=1))

    @property
    def dof_residual(self) -> int:
        """Residual degrees of freedom m − p (residuals minus unknowns, poses included)."""
        return int(self.n_residuals - self.n_unknowns)

    @property
    def standardized_residuals(self) -> npt.NDArray[np.float64]:
        """(K, n) r/(σ√(1 − h)): each residual over its own standard deviation (internally
        studentized with σ̂, or with the known σ). NaN where h = 1 or σ is undefined."""
        with np.errstate(divide="ignore", invalid="ignore"):
            spread = self.sigma * np.sqrt(np.clip(1.0 - self.leverage, 0.0, None))
            return np.asarray(np.where(spread > 0, self.residuals / spread, np.nan))

    @property
    def studentized_residuals(self) -> npt.NDArray[np.float64]:
        """(K, n) externally studentized residuals: Student t with m − p − 1 degrees of
        freedom for clean data (σ estimated without the residual itself); with a known σ,
        the standardized residuals."""
        t = self.standardized_residuals
        if self.sigma_known:
            return t
        nu = self.dof_residual
        if nu <= 1:
            return np.full_like(t, np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(t * np.sqrt((nu - 1) / np.clip(nu - t * t, 1e-300, None)))

    @property
    def influence(self) -> npt.NDArray[np.float64]:
        """(K, 3) per sample: the largest leverage of its residuals, the largest |studentized
        residual|, and Cook's distance Σ_i t_i²·h_i/(1 − h_i)/p over its readings (p the
        number of unknowns), which measures how far the sample moves the fit."""
        t = self.standardized_residuals
        with np.errstate(divide="ignore", invalid="ignore"):
            cook = np.nansum(t * t * self.leverage / (1.0 - self.leverage), axis=1) / max(self.n_unknowns, 1)
        return np.column_stack(
            [np.max(self.leverage, axis=1), np.nanmax(np.abs(self.studentized_residuals), axis=1), cook]
        )

    def interval(self, level: float = 0.95, *, method: str = "t") -> npt.NDArray[np.float64]:
        """(p, 2) confidence intervals. ``method="t"``: value ± t·std, t the Student quantile
        with m − p degrees of freedom (the normal one with a known ``sigma``), NaN when m ≤ p.
        ``"jackknife"``: value ± t·resampled_std with K − 1 degrees of freedom; ``"bootstrap"``:
        the percentile interval of the converged replicates (both need that resampling). NaN
        when fewer than half the replicates converged (a resampling of few samples repeats
        some and can leave a direction unobservable)."""
        if not (isinstance(level, (float, int)) and not isinstance(level, bool) and 0.0 < float(level) < 1.0):
            raise InvalidInputError(f"level: expected a number strictly between 0 and 1, got {level!r}")
        if method not in ("t", "jackknife", "bootstrap"):
            raise InvalidInputError(f"method: expected 't', 'jackknife' or 'bootstrap', got {method!r}")
        if method != "t":
            if self.resampling != method or self.replicates is None:
                raise InvalidInputError(
                    f"method: {method!r} needs calibrate(..., "
                    + ("jackknife=True" if method == "jackknife" else "bootstrap=N") + ")"
                )
            good = self.replicates[np.all(np.isfinite(self.replicates), axis=1)]
            if len(good) < max(2, (len(self.replicates) + 1) // 2):
                return np.full((len(self.values), 2), np.nan)
            if method == "bootstrap":
                tail = 50.0 * (1.0 - float(level))
                return np.column_stack([np.percentile(good, tail, axis=0), np.percentile(good, 100.0 - tail, axis=0)])
            std = self.resampled_std
            assert std is not None
            half = t_quantile(0.5 + 0.5 * float(level), len(good) - 1) * std
            return np.column_stack([self.values - half, self.values + half])
        dof = math.inf if self.sigma_known else self.dof_residual
        if dof <= 0:
            return np.full((len(self.values), 2), np.nan)
        half = t_quantile(0.5 + 0.5 * float(level), dof) * self.std
        return np.column_stack([self.values - half, self.values + half])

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
    def outlier_threshold(self) -> float:
        """|studentized residual| beyond which a reading is an outlier: the two-sided
        Bonferroni bound at ``OUTLIER_LEVEL`` over the m readings (so that clean data are
        flagged in at most that share of fits: fewer bounds, e.g. m − p, flag 7 % of clean
        Hangprinter fits), t with m − p − 1 degrees of freedom (normal with a known σ)."""
        dof = math.inf if self.sigma_known else self.dof_residual - 1
        if dof <= 0:
            return math.nan
        return t_quantile(1.0 - OUTLIER_LEVEL / (2.0 * max(self.n_residuals, 1)), dof)

    def minimal_detectable_error(self, power: float = 0.8) -> npt.NDArray[np.float64]:
        """(K, n) the smallest error of each reading that :attr:`outliers` finds with
        probability ``power`` (Baarda's minimal detectable bias): σ·(threshold + z_power)/√(1 − h),
        m. Where the poses absorb a reading (h near 1, e.g. a vertical line at a sample near the
        floor), an error there is not visible in the residuals at all, whatever the rule."""
        if not (isinstance(power, (float, int)) and not isinstance(power, bool) and 0.0 < float(power) < 1.0):
            raise InvalidInputError(f"power: expected a number strictly between 0 and 1, got {power!r}")
        with np.errstate(divide="ignore", invalid="ignore"):
            spread = np.sqrt(np.clip(1.0 - self.leverage, 0.0, None))
            size = self.sigma * (self.outlier_threshold + t_quantile(float(power), math.inf))
            return np.asarray(np.where(spread > 0, size / spread, np.inf))

    @property
    def outliers(self) -> npt.NDArray[np.intp]:
        """Sample indices with a studentized residual beyond :attr:`outlier_threshold`."""
        threshold = self.outlier_threshold
        if not np.isfinite(threshold):
            return np.zeros(0, dtype=np.intp)
        t = np.nan_to_num(np.abs(self.studentized_residuals), nan=0.0)
        return np.flatnonzero(np.any(t > threshold, axis=1))

    def firmware(self, form: str = "M669") -> str:
        """The fitted frame anchors of a four-cable spatial robot (A, B, C, D = cables 0 to 3)
        as a Hangprinter firmware line, in mm: RepRapFirmware's ``M669 K6 A… B… C… D…`` (D its
        z, or x:y:z when D is off the z axis), or Marlin's legacy ``M665 W… E… R… T… Y… U… I…
        O… P…`` (A_y, A_z, B_x, B_y, B_z, C_x, C_y, C_z, D_z, with A_x = D_x = D_y = 0)."""
        anchors = np.asarray(self.robot.frame_anchors, dtype=float) * 1e3
        if anchors.shape != (4, 3):
            raise InvalidInputError(f"firmware: needs a spatial robot of 4 cables, got anchors of shape {anchors.shape}")
        a, b, c, d = anchors
        if form == "M669":
            top = f"D{d[2]:.2f}" if d[0] == 0.0 and d[1] == 0.0 else f"D{d[0]:.2f}:{d[1]:.2f}:{d[2]:.2f}"
            return "M669 K6 " + " ".join(f"{name}{p[0]:.2f}:{p[1]:.2f}:{p[2]:.2f}" for name, p in zip("ABC", (a, b, c))) + " " + top
        if form == "M665":
            if a[0] != 0.0 or d[0] != 0.0 or d[1] != 0.0:
                raise InvalidInputError("form: M665 has no A_x, D_x or D_y; fix them at 0 (or use 'M669')")
            values = (a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2], d[2])
            return "M665 " + " ".join(f"{letter}{v:.2f}" for letter, v in zip("WERTYUIOP", values))
        raise InvalidInputError(f"form: expected 'M669' or 'M665', got {form!r}")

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
            f"outliers (studentized residual beyond {self.outlier_threshold:.2f}): "
            f"{list(map(int, self.outliers)) or 'none'}; residual degrees of freedom {self.dof_residual}"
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


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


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
    free: Union[str, Sequence[str]] = tuple(_DEFAULTS["free"]),
    fixed: Union[str, Sequence[str]] = (),
    model: Optional[str] = None,
    loss: str = str(_DEFAULTS["loss"]),
    loss_scale: Optional[float] = None,
    guess: Optional[Mapping[str, float]] = None,
    max_iterations: Optional[int] = None,
    tol: Optional[float] = None,
    starts: int = 0,
    seed: int = 0,
    sigma: Optional[float] = None,
    jackknife: bool = False,
    bootstrap: Optional[int] = None,
) -> Calibration:
    """Estimate the robot's geometry from K samples of its cable readings.

    Args:
        robot: the nominal robot (its structure, and the start for every parameter).
        lengths: (K, n) readings in metres.
        poses: (K, dof) with NaN where a coordinate is unknown (a row of NaN: an unknown
            pose), or None (every pose unknown). Unknown poses start at FK of the nominal robot.
        reference: a pose (dof,) at which every reading is zero by definition; then
            ``"offsets"`` may not be free and ``.offsets`` reports −l(q_ref).
        free: any of ``GROUPS``: ``"frame_anchors"``, ``"platform_anchors"``, ``"offsets"``,
            ``"gains"``, ``"pulley_radii"`` (frame pulleys, ``model="pulley"``).
        fixed: coordinates held at the nominal value, e.g. ``"frame_anchors[3].y"``: how the
            gauge is pinned.
        model: ``"point"`` or ``"pulley"``; None: the robot's own geometry (``"pulley"`` when it
            has frame or platform pulleys).
        loss: one of ``LOSSES``; ``loss_scale`` in m (default ``DEFAULT_LOSS_SCALE``). A robust
            loss starts from the least-squares fit.
        guess: start values by parameter name (free parameters only).
        max_iterations, tol: Levenberg–Marquardt bound and relative stopping tolerance (None:
            the core's defaults).
        starts: further seeded random starts (``seed``) around the nominal geometry, each a full
            fit in the core; the fit of lowest objective is returned, with a RuntimeWarning
            naming both objectives when it is not the first start's.
        sigma: the known standard deviation of a reading (m, e.g. the encoder resolution), used
            in place of the estimate σ̂ for ``std``, ``covariance`` and the intervals.
        jackknife: also refit with every sample left out once (K fits in the core, started
            from this fit): ``.replicates``, ``.resampled_std``, ``.interval(method="jackknife")``.
        bootstrap: also refit this many resamplings of the samples drawn with replacement
            (``seed``): ``.interval(method="bootstrap")``. Not with ``jackknife``.

    Raises:
        InvalidInputError: bad input, or data that cannot determine some direction of the
            parameters (the message names it and says what to fix or measure).
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot: expected a cdpr.Robot, got {type(robot).__name__}")
    readings = _float_array("lengths", lengths, 2)
    pose_array = None if poses is None else _float_array("poses", poses, 2)
    reference_array = None if reference is None else _float_array("reference", reference, 1)
    if model is None:
        model = "pulley" if (robot.frame_pulleys is not None or robot.platform_pulleys is not None) else "point"
    known = None
    if sigma is not None:
        try:
            known = float(sigma)
        except (TypeError, ValueError, OverflowError):
            raise InvalidInputError(f"sigma: expected a number (m), got {sigma!r}") from None
        if not (np.isfinite(known) and known > 0):
            raise InvalidInputError(f"sigma: must be finite and > 0 (m), got {sigma!r}")
    result = _core._calibrate(
        robot,
        readings,
        pose_array,
        reference_array,
        free,
        fixed,
        model,
        loss,
        loss_scale,
        guess,
        max_iterations,
        tol,
        starts,
        seed,
        _flag("jackknife", jackknife),
        bootstrap,
    )
    for message in result["warnings"]:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    variance = float(result["variance"])
    estimated = float(np.sqrt(variance)) if np.isfinite(variance) else float("nan")
    std = result["std"]
    covariance = result["covariance"]
    if known is not None:
        # The core's covariance is σ̂²·S⁻¹: rescale it to σ²·S⁻¹.
        ratio = known**2 / variance if variance > 0 else float("nan")
        covariance = covariance * ratio
        std = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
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
        std=std,
        covariance=covariance,
        converged=bool(result["converged"]),
        iterations=int(result["iterations"]),
        message=str(result["message"]),
        n_residuals=int(result["n_residuals"]),
        n_unknowns=int(result["n_unknowns"]),
        sigma=estimated if known is None else known,
        leverage=result["leverage"],
        start_objectives=result["start_objectives"],
        sigma_known=known is not None,
        warnings=tuple(result["warnings"]),
        resampling=result.get("resampling"),
        replicates=result.get("replicates"),
    )


#: Candidate poses whose information is computed by one core call (bounds its buffers).
_PLAN_CHUNK = 4096


def _count(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InvalidInputError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def _interference_free(robot: Robot, pool: npt.NDArray[np.float64], model: str, obstacles: Any, margin: float) -> npt.NDArray[np.bool_]:
    """Per candidate: no contact with the platform body or an obstacle, and no cable pair in
    contact other than the pairs that touch at every candidate (cables that share an anchor
    corner: structural, not a place to avoid)."""
    results = [robot.interference(q, model=model, obstacles=obstacles, margin=margin) for q in pool]
    pairs = [set(map(tuple, np.asarray(r.cable_pairs).tolist())) for r in results]
    structural = set.intersection(*pairs) if pairs else set()
    return np.array(
        [
            len(r.platform) == 0 and len(r.obstacles) == 0 and len(r.platform_obstacles) == 0 and len(r.unchecked) == 0
            and pair <= structural
            for r, pair in zip(results, pairs)
        ],
        dtype=bool,
    )


def _tour(poses: npt.NDArray[np.float64], start: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
    """An order of ``poses`` that makes a short path from ``start``: nearest neighbour, then
    2-opt moves while one shortens the open path (distances in pose coordinates)."""
    k = len(poses)
    left = list(range(k))
    order: list[int] = []
    here = start
    while left:
        nearest = min(left, key=lambda j: float(np.linalg.norm(poses[j] - here)))
        order.append(nearest)
        left.remove(nearest)
        here = poses[nearest]
    points = np.vstack([start[None, :], poses])
    path = [0] + [j + 1 for j in order]
    dist = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    improved = True
    while improved:
        improved = False
        for a in range(1, len(path) - 1):
            for b in range(a + 1, len(path)):
                after = dist[path[b], path[b + 1]] if b + 1 < len(path) else 0.0
                before = dist[path[a - 1], path[a]] + after
                new_after = dist[path[a], path[b + 1]] if b + 1 < len(path) else 0.0
                if dist[path[a - 1], path[b]] + new_after < before - 1e-12:
                    path[a : b + 1] = path[a : b + 1][::-1]
                    improved = True
    return np.asarray([j - 1 for j in path[1:]], dtype=np.intp)


def plan_poses(
    robot: Robot,
    k: int,
    *,
    region: Union[Tuple[npt.ArrayLike, npt.ArrayLike], npt.ArrayLike],
    free: Union[str, Sequence[str]] = tuple(_DEFAULTS["free"]),
    fixed: Union[str, Sequence[str]] = (),
    model: str = "point",
    reference: Optional[npt.ArrayLike] = None,
    candidates: int = 2000,
    seed: int = 0,
    feasible: bool = True,
    obstacles: Any = None,
    margin: float = 0.0,
) -> npt.NDArray[np.float64]:
    """Pick k poses that maximise the information about the free parameters (D-optimal), in
    the order of a short tour.

    ``region`` is a box ``(low, high)`` of poses (dof,) each, sampled at ``candidates``
    uniform random poses (``seed``), or an (N, dof) array of candidate poses. Candidates where
    the cable geometry is undefined are dropped; with ``feasible`` (default) so are those that
    tensions within the limits cannot hold (``robot.wrench_feasible``), and when the robot has
    a platform body or ``obstacles`` are given, those with a contact (``robot.interference``
    with ``margin``) between a cable and the body or an obstacle, the body and an obstacle, or
    two cables (except pairs that touch at every candidate, such as cables from one corner). Every pose counts as unknown when measured,
    so a pose's information is what is left after its own pose is eliminated (the Schur
    complement). The greedy choice maximises log det(εI + Σ B_kᵀB_k), ε small: directions that
    no pose can pin (an unfixed gauge) do not stop the choice. The chosen poses are returned
    (k, dof) ordered as a short path (nearest neighbour and 2-opt) from ``reference``, or from
    the candidates' centre.
    """
    k = _count("k", k, 1)
    dof = robot.dof
    if not isinstance(free, str) and len(_groups("free", free)) == 0:
        raise InvalidInputError(f"free: expected at least one of {', '.join(GROUPS)}, got {free!r}")
    if isinstance(region, tuple) and len(region) == 2:
        count = _count("candidates", candidates, 1)
        low = _float_array("region[0]", region[0], 1)
        high = _float_array("region[1]", region[1], 1)
        if low.shape != (dof,) or high.shape != (dof,) or np.any(high < low):
            raise InvalidInputError(f"region: expected (low, high) poses of length {dof} with low <= high")
        rng = np.random.default_rng(seed)
        pool = low + (high - low) * rng.random((count, dof))
    else:
        pool = _float_array("region", region, 2)
        if pool.shape[1] != dof:
            raise InvalidInputError(f"region: expected candidate poses of shape (N, {dof}), got {pool.shape}")
    pool = np.ascontiguousarray(pool)
    keep = np.isfinite(robot.cable_lengths(pool, model=model, check=False)).all(axis=1)
    why = "a defined cable geometry"
    if feasible:
        keep &= np.asarray(robot.wrench_feasible(pool, model=model), dtype=bool)
        why += ", wrench-feasible"
    if obstacles is not None or robot.platform_body is not None:
        keep &= _interference_free(robot, pool, model, obstacles, margin)
        why += ", interference-free"
    if keep.sum() < k:
        raise InvalidInputError(f"region: only {keep.sum()} of {len(pool)} candidate poses have {why}, need {k}")
    pool = np.ascontiguousarray(pool[keep])
    reference_array = None if reference is None else _float_array("reference", reference, 1)
    first, names = _core._calibration_information(robot, pool[:_PLAN_CHUNK], reference_array, free, fixed, model)
    p = len(names)
    if p == 0:
        raise InvalidInputError("free: no free parameter is left once fixed is held")
    blocks = np.empty((len(pool), first.shape[1], p))
    blocks[: len(first)] = first
    for start in range(_PLAN_CHUNK, len(pool), _PLAN_CHUNK):
        part, _ = _core._calibration_information(
            robot, pool[start : start + _PLAN_CHUNK], reference_array, free, fixed, model
        )
        blocks[start : start + len(part)] = part
    scale = float(np.einsum("kip,kip->", blocks, blocks)) / max(p, 1)
    epsilon = 1e-9 * scale + 1e-300
    inverse = np.eye(p) / epsilon
    identity = np.eye(blocks.shape[1])
    # inner[k] = B_k A⁻¹ B_kᵀ for every candidate, kept up to date by the Woodbury identity
    # as each chosen block B_b enters A: O(K·n²·p) a step instead of O(K·n·p²).
    inner = np.empty((len(pool), blocks.shape[1], blocks.shape[1]))
    for start in range(0, len(pool), _PLAN_CHUNK):
        part = blocks[start : start + _PLAN_CHUNK]
        inner[start : start + len(part)] = np.matmul(part, part.transpose(0, 2, 1)) / epsilon
    chosen: list[int] = []
    available = np.ones(len(pool), dtype=bool)
    for _ in range(k):
        # log det(I + B A⁻¹ Bᵀ): the gain of each candidate (the determinant lemma).
        gain = np.linalg.slogdet(inner + identity)[1]
        gain[~available] = -np.inf
        best = int(np.argmax(gain))
        chosen.append(best)
        available[best] = False
        block = blocks[best]
        y = inverse @ block.T
        s_inverse = np.linalg.inv(identity + block @ y)
        for start in range(0, len(pool), _PLAN_CHUNK):
            x = np.matmul(blocks[start : start + _PLAN_CHUNK], y)
            inner[start : start + len(x)] -= np.matmul(np.matmul(x, s_inverse), x.transpose(0, 2, 1))
        inverse -= y @ s_inverse @ y.T
    picked = pool[chosen]
    origin = reference_array if reference_array is not None and reference_array.shape == (dof,) else pool.mean(axis=0)
    return np.asarray(picked[_tour(picked, origin)])
