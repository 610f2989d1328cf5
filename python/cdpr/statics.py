"""Feasible cable tensions without a QP solver."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core

METHODS = ("exact", "closed_form", "improved_closed_form", "centroid")


@dataclass(frozen=True)
class TensionResult:
    """Tensions of one state; for a batch every field has a leading (N,) axis (``method`` excepted)."""

    tensions: np.ndarray
    """(n,) newtons. Always within the limits; when infeasible, see ``residual``."""
    feasible: bool
    """A·t = w and t_min ≤ t ≤ t_max hold (within 1e-10 relative)."""
    method: str
    iterations: int
    residual: float
    """‖A·t − w‖₂ of the returned tensions."""


def _limits(name: str, value, n: int) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got shape {array.shape}")
    return np.ascontiguousarray(array)


def distribute_tensions(A, w, t_min, t_max, *, method: str = "exact", reference=None) -> TensionResult:
    """Tensions t with A·t = w and t_min ≤ t ≤ t_max, for any A (m × n, n ≥ m).

    Methods
    -------
    ``"exact"``
        The minimum of ‖t − reference‖₂ (reference None: minimum-norm tensions) under the
        constraints, computed in the (n − m)-dimensional null space: a closed-form interval
        (n − m = 1), the feasible polygon (n − m = 2) or a dual active-set method (any n − m).
        Exact when a solution exists; ``feasible=False`` is a proof that none does.
    ``"closed_form"``
        Pott et al. 2009: t = t_m + A⁺(w − A·t_m), t_m the mid-range tensions.
    ``"improved_closed_form"``
        Pott 2013: fixes the worst violating cable at its bound and repeats.
    ``"centroid"``
        The centroid of the feasible polygon (n − m = 2 only; Gouttefarde et al. 2015);
        continuous along trajectories.

    The closed forms may report ``feasible=False`` where a solution exists; they never
    report violating tensions as feasible.
    """
    a = np.asarray(A, dtype=float)
    if a.ndim != 2:
        raise ValueError(f"A: expected a 2-D structure matrix (m, n), got shape {a.shape}")
    m, n = a.shape
    w = np.ascontiguousarray(np.asarray(w, dtype=float).reshape(-1)) if np.ndim(w) <= 1 else np.asarray(w)
    if w.shape != (m,):
        raise ValueError(f"w: expected shape ({m},), got {np.shape(w)}")
    ref = None if reference is None else np.ascontiguousarray(reference, dtype=float)
    t, feasible, name, iterations, residual = _core.distribute_tensions(
        np.ascontiguousarray(a), w, _limits("t_min", t_min, n), _limits("t_max", t_max, n), method, ref
    )
    return TensionResult(t, feasible, name, iterations, residual)
