"""The seed's reference trajectories: a circle and a rhombus under a 4th-order Bézier time law.

The time law s(τ), τ = t/T, has control values (0, 0, ½, 1, 1) (it equals 3τ² − 2τ³), so the
velocity is zero at both ends. Samples are taken at ``rate`` Hz, both ends included.
The whole path shares one time law, so a rhombus's velocity turns sharply at its corners.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import _core
from .errors import InvalidInputError

#: The motion patterns (the core's), by name.
_MOTIONS = {m.name: m for m in _core.Motion.all()}
_PLANAR = tuple(name for name, m in _MOTIONS.items() if m.is_planar)
#: The motion a centre of each length means when no motion is given (3 is ambiguous).
_MOTION_BY_DOF = {2: "2T", 4: "1R3T", 6: "3R3T"}


#: Sampled poses of a reference path (the core's: pose arrays (N, dof) in the motion's coordinates,
#: ``positions``, ``path_distance(positions)``, ``reference_path(samples)``).
Trajectory = _core.Trajectory


def _motion_of(centre: np.ndarray, motion: Optional[str]) -> str:
    if motion is not None:
        if motion not in _MOTIONS:
            raise InvalidInputError(f"motion: expected one of {', '.join(map(repr, _MOTIONS))}, got {motion!r}")
        dof = _MOTIONS[motion].dof
        if centre.shape != (dof,):
            raise InvalidInputError(f"centre: expected shape ({dof},) for motion {motion}, got {centre.shape}")
        return motion
    if centre.ndim != 1 or len(centre) not in _MOTION_BY_DOF:
        if centre.ndim == 1 and len(centre) == 3:
            raise InvalidInputError("centre: a 3-vector is (x, y, φ) for '1R2T' or (x, y, z) for '3T': pass motion=")
        raise InvalidInputError(f"centre: expected a pose of length 2, 3, 4 or 6, got shape {centre.shape}")
    return _MOTION_BY_DOF[len(centre)]


def _make(shape: str, centre, size: float, plane: str, duration: float, rate: float,
          motion: Optional[str]) -> Trajectory:
    if centre is None:
        raise InvalidInputError("centre: got None (a robot without a home?): pass the trajectory's centre pose, "
                                "e.g. (x, y) for a 2T robot or (x, y, z, phiz) for a 1R3T one")
    centre = np.asarray(centre, dtype=float)
    motion = _motion_of(centre, motion)
    if motion in _PLANAR and plane != "xy":
        raise InvalidInputError(f"plane: a planar robot moves in 'xy', got {plane!r}")
    if not np.all(np.isfinite(centre)):
        raise InvalidInputError("centre: contains NaN or inf")
    return Trajectory._sample(shape, float(size), centre, plane, float(duration), float(rate), motion)


def circle(centre, diameter: float, *, plane: str = "xy", duration: float = 10.0, rate: float = 100.0,
           motion: Optional[str] = None) -> Trajectory:
    """A circle of ``diameter`` about the pose ``centre``, in ``plane`` ("xy", "xz" or "yz").

    It starts −90° from the plane's first axis and runs counter-clockwise (first axis towards
    the second); the orientation stays at the centre's. ``motion`` is needed only when
    ``centre`` has 3 entries (1R2T or 3T).
    """
    return _make("circle", centre, diameter, plane, duration, rate, motion)


def rhombus(centre, side: float, *, plane: str = "xy", duration: float = 10.0, rate: float = 100.0,
            motion: Optional[str] = None) -> Trajectory:
    """A square of ``side`` turned 45° (vertices at centre ± side/√2 along the plane's axes).

    It starts at the bottom vertex and runs counter-clockwise at constant speed along s.
    """
    return _make("rhombus", centre, side, plane, duration, rate, motion)
