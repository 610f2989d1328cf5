"""Regular grids of positions: the requested region clipped to the frame, with a step that
divides it. One rule for the workspace, the error maps and the sweeps."""

from __future__ import annotations

import math
from typing import Sequence, Tuple

import numpy as np

from .errors import InvalidInputError

#: The most grid points one grid may have (checked before anything is allocated).
MAX_GRID_POINTS = 5_000_000


def frame_box(anchors: np.ndarray, vertical: int) -> Tuple[Tuple[float, float], ...]:
    """The frame anchors' bounding box; vertically from the floor (0) when all anchors are
    above it."""
    lo, hi = anchors.min(axis=0).astype(float), anchors.max(axis=0).astype(float)
    if lo[vertical] > 0:
        lo[vertical] = 0.0
    return tuple((float(a), float(b)) for a, b in zip(lo, hi))


def clip(bounds: Sequence[Tuple[float, float]], box: Sequence[Tuple[float, float]],
         what: str = "bounds") -> Tuple[Tuple[float, float], ...]:
    """``bounds`` intersected with ``box``; a ValueError when nothing is left along an axis."""
    out = []
    for axis, ((lo, hi), (box_lo, box_hi)) in enumerate(zip(bounds, box)):
        a, b = max(float(lo), box_lo), min(float(hi), box_hi)
        if not a <= b:
            raise InvalidInputError(f"{what}: {'xyz'[axis]} ∈ [{_g(lo)}, {_g(hi)}] lies outside the frame's "
                             f"[{_g(box_lo)}, {_g(box_hi)}] m")
        out.append((a, b))
    return tuple(out)


def _g(v: float) -> str:
    return f"{float(v):.6g}"


def steps(bounds: Sequence[Tuple[float, float]], resolution: float) -> Tuple[int, ...]:
    """Intervals per axis: the fewest, and even (so the centre is a grid point), whose step is at
    most ``resolution``. A zero-width axis has one point."""
    counts = []
    for lo, hi in bounds:
        span = hi - lo
        if span <= 0:
            counts.append(0)
            continue
        n = max(1, math.ceil(span / resolution - 1e-9))
        counts.append(n + (n % 2))
    return tuple(counts)


def check_resolution(resolution: float, bounds: Sequence[Tuple[float, float]],
                     limit: int = MAX_GRID_POINTS, what: str = "resolution") -> Tuple[int, ...]:
    """Validates ``resolution`` (finite, > 0, at most ``limit`` grid points) before allocating;
    returns the intervals per axis."""
    try:
        resolution = float(resolution)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what}: must be a number of metres, got {resolution!r}") from None
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidInputError(f"{what}: must be a finite step > 0 m, got {resolution:g}")
    counts = steps(bounds, resolution)
    points = math.prod(n + 1 for n in counts)
    if points > limit:
        # The finest step, to 2 significant digits, whose grid stays within the limit.
        spans = [hi - lo for lo, hi in bounds if hi > lo]
        finest = (math.prod(spans) / limit) ** (1.0 / max(len(spans), 1))
        digits = math.floor(math.log10(finest)) - 1
        finest = round(math.ceil(finest / 10 ** digits) * 10 ** digits, -digits)
        while math.prod(n + 1 for n in steps(bounds, finest)) > limit:
            finest = round(finest + 10 ** digits, -digits)
        raise InvalidInputError(f"{what}: {resolution:g} m gives {points:.2g} grid points, more than the "
                         f"limit of {limit:,}; use a step of at least {finest:.2g} m")
    return steps(bounds, resolution)


def axes(bounds: Sequence[Tuple[float, float]], resolution: float,
         limit: int = MAX_GRID_POINTS, what: str = "resolution") -> Tuple[np.ndarray, ...]:
    """Grid axes over ``bounds``: each runs from low to high (both included) in equal steps of
    at most ``resolution``, symmetric about the centre, which is a grid point."""
    counts = check_resolution(resolution, bounds, limit, what)
    out = []
    for (lo, hi), n in zip(bounds, counts):
        # Bounds such as 0.3 + 0.15 = 0.44999999999999996 are 0.45 (within 1e-12 m).
        lo, hi = round(lo, 12) + 0.0, round(hi, 12) + 0.0
        if n == 0:
            out.append(np.array([lo]))
            continue
        centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        k = np.arange(n + 1, dtype=float)
        values = centre + half * ((2.0 * k - n) / n)
        values[0], values[-1], values[n // 2] = lo, hi, centre
        out.append(np.clip(np.round(values, 12), lo, hi) + 0.0)
    return tuple(out)

