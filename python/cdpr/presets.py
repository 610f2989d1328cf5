"""The seed's test-beds (Table 1) and a hall-sized 6-DoF example, as fixed by the conventions.

The robots are defined once, in the Rust core (``cdpr::presets``); these functions return them.
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

from . import _core
from .robot import Robot

#: Names of the presets and of the seed presets' designs (the core's).
PRESETS: Tuple[str, ...] = _core.PRESETS
DESIGNS: Tuple[str, ...] = _core.DESIGNS

# The seed's dimensions, read back from the core's preset (they are defined there only).
_SEED = _core._preset("seed_planar")
PULLEY_RADIUS: float = float(_SEED.frame_pulleys.radius[0])
WINCH_RADIUS: float = float(_SEED.winch_radius)
TENSION_LIMITS: Tuple[float, float] = (float(_SEED.tension_limits[0][0]), float(_SEED.tension_limits[1][0]))
del _SEED


def seed_planar(design: str = "conventional", *, platform_radius: Optional[float] = None,
                platform_sense: Tuple[str, str] = ("cw", "ccw")) -> Robot:
    """The seed's 2-DoF planar robot ("2T", 2 cables, y up), home (0, 0.30).

    ``design="conventional"``: frame pulleys only (point attachment on the platform).
    ``design="reflective"``: adds platform pulleys of the same radius and sense.
    ``platform_radius`` (default: the frame pulleys' 30 mm) and ``platform_sense`` vary the
    reflective pulleys for studies of what happens when the seed's conditions fail.
    """
    return _core._preset("seed_planar", design, platform_radius=platform_radius,
                         platform_sense=tuple(platform_sense))


def seed_spatial(design: str = "conventional", *, platform_radius: Optional[float] = None,
                 platform_axis: Sequence[float] = (0.0, 0.0, 1.0), motion: str = "1R3T") -> Robot:
    """The seed's 4-DoF spatial robot ("1R3T", 8 cables in four vertical parallelogram pairs),
    home (0, 0, 0.30, 0).

    Corners in order (−,−), (+,−), (+,+), (−,+); at each corner the upper cable, then the lower.
    ``motion="3R3T"`` gives the same robot with all six coordinates (to study tilt).
    """
    return _core._preset("seed_spatial", design, platform_radius=platform_radius,
                         platform_axis=tuple(float(v) for v in platform_axis), motion=motion)


def example_6dof() -> Robot:
    """A 6-DoF ("3R3T"), 8-cable robot of hall size, this project's own layout: a 12 × 9 × 3.5 m
    frame and a 0.6 × 0.5 × 0.4 m, 30 kg box platform. At each corner, in the order (−,−), (+,−),
    (+,+), (−,+), the upper cable runs to the platform's upper corner on the same side and the
    lower cable crosses in x to the opposite lower corner (structure matrix condition ≈ 13 at
    home). No pulleys; tension limits (10, 3000) N; winch radius 0.05 m; home (0, 0, 1.5, 0, 0, 0)."""
    return _core._preset("example_6dof")
