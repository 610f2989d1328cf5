"""The robot description and its per-pose functions (a thin layer over ``cdpr._core``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .errors import InfeasibleError
from .statics import TensionResult

ArrayLike = Union[float, Sequence[float], np.ndarray]

MOTIONS = ("2T", "1R2T", "3T", "1R3T", "3R3T")
PLANAR_MOTIONS = ("2T", "1R2T")


@dataclass(frozen=True)
class FixedPulleys:
    """Planar pulleys (x–y plane).

    On the frame they are centred at the frame anchors; on the platform, at the platform
    anchors. ``sense[i]`` is ``"cw"`` or ``"ccw"`` (seen from +z): the direction in which
    cable i travels round the pulley on its way from the winch to the platform. ``radius``
    and ``sense`` are per cable, or one value for all. ``end_angle`` (platform pulleys only)
    is the platform-frame angle of the point where the cable ends on the pulley.

    Frame wraps are measured from the pulley's top point; platform wraps up to ``end_angle``.
    """

    radius: ArrayLike
    sense: Union[str, Sequence[str]]
    end_angle: ArrayLike = -math.pi / 2


@dataclass(frozen=True)
class SwivelPulleys:
    """Swivel pulleys for spatial robots.

    On the frame, the frame anchor lies on the swivel axis and ``axis`` is the direction in
    which the incoming cable travels along it as it reaches the anchor ((0, 0, 1): the cable
    comes up from below). On the platform, ``axis`` is given in the platform frame: the
    direction in which the cable travels along the platform pulley's swivel axis at its end,
    the platform anchor. ``axis`` has shape (3,) for all cables or (n, 3).
    """

    radius: ArrayLike
    axis: ArrayLike = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class IKResult:
    """Inverse kinematics of one pose. Vectors have 2 components (planar) or 3 (spatial)."""

    lengths: np.ndarray
    """Total cable lengths (n,). Pulley model: r·wrap + free length (+ platform wrap)."""
    directions: np.ndarray
    """Unit vectors (n, d) from the platform towards the frame, along the free segment."""
    free_lengths: np.ndarray
    frame_wrap: np.ndarray
    frame_swivel: np.ndarray
    platform_wrap: np.ndarray
    platform_swivel: np.ndarray
    frame_exits: np.ndarray
    """Points (n, d) where the cables leave the frame (the anchors in the point model)."""
    platform_exits: np.ndarray
    """Points (n, d) where the cable forces act on the platform, world frame."""


@dataclass(frozen=True)
class SimulationResult:
    """Forward dynamics: the state at each time sample."""

    time: np.ndarray
    poses: np.ndarray
    """(N, dof)."""
    velocities: np.ndarray
    """(N, dof), time derivatives of the pose coordinates."""


@dataclass(frozen=True)
class FKResult:
    """Forward kinematics. For a batch, every field has a leading (N,) axis."""

    pose: np.ndarray
    converged: Union[bool, np.ndarray]
    iterations: Union[int, np.ndarray]
    residual: Union[float, np.ndarray]
    """‖l(pose) − lengths‖₂ in metres."""


def _per_cable(name: str, value: ArrayLike, n: int) -> list:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got shape {array.shape}")
    return array.tolist()


def _senses(name: str, sense: Union[str, Sequence[str]], n: int) -> list:
    senses = [sense] * n if isinstance(sense, str) else list(sense)
    if len(senses) != n:
        raise ValueError(f"{name}: expected one sense or {n}, got {len(senses)}")
    return senses


def _axes(name: str, axis: ArrayLike, n: int) -> np.ndarray:
    array = np.asarray(axis, dtype=float)
    if array.shape == (3,):
        array = np.tile(array, (n, 1))
    if array.shape != (n, 3):
        raise ValueError(f"{name}: expected shape (3,) or ({n}, 3), got {array.shape}")
    return np.ascontiguousarray(array)


def _pulley_kwargs(prefix: str, pulleys, n: int) -> dict:
    if pulleys is None:
        return {}
    name = f"{prefix}_pulleys"
    if isinstance(pulleys, FixedPulleys):
        kwargs = {
            f"{prefix}_kind": "fixed",
            f"{prefix}_radius": _per_cable(f"{name}.radius", pulleys.radius, n),
            f"{prefix}_sense": _senses(f"{name}.sense", pulleys.sense, n),
        }
        if prefix == "platform":
            kwargs["platform_end_angle"] = _per_cable(f"{name}.end_angle", pulleys.end_angle, n)
        return kwargs
    if isinstance(pulleys, SwivelPulleys):
        return {
            f"{prefix}_kind": "swivel",
            f"{prefix}_radius": _per_cable(f"{name}.radius", pulleys.radius, n),
            f"{prefix}_axis": _axes(f"{name}.axis", pulleys.axis, n),
        }
    raise ValueError(f"{name}: expected FixedPulleys, SwivelPulleys or None, got {type(pulleys).__name__}")


def _anchors(name: str, anchors, width: int) -> np.ndarray:
    array = np.array(anchors, dtype=float)
    if array.ndim != 2 or array.shape[1] != width:
        raise ValueError(f"{name}: expected shape (n, {width}), got {array.shape}")
    return np.ascontiguousarray(array)


def _inertia(inertia, planar: bool) -> np.ndarray:
    if inertia is None:
        return np.zeros((3, 3))
    array = np.asarray(inertia, dtype=float)
    if array.ndim == 0:
        if not planar:
            raise ValueError("inertia: a scalar inertia is only for planar motions; give a 3×3 matrix")
        return np.diag([0.0, 0.0, float(array)])
    if array.shape != (3, 3):
        raise ValueError(f"inertia: expected a 3×3 matrix{' or a scalar' if planar else ''}, got shape {array.shape}")
    return np.array(array, dtype=float)


class Robot:
    """A cable-driven parallel robot.

    Parameters
    ----------
    motion : {"2T", "1R2T", "3T", "1R3T", "3R3T"}
        Motion pattern; the pose vector is (x, y), (x, y, φ), (x, y, z), (x, y, z, φz) or
        (x, y, z, φx, φy, φz) with R = Rz·Ry·Rx.
    frame_anchors, platform_anchors : array (n, 2) planar or (n, 3) spatial
        Frame anchors a_i (pulley centres / swivel-axis points) and platform anchors b_i
        (platform frame). Cable i runs from a_i to b_i.
    frame_pulleys, platform_pulleys : FixedPulleys, SwivelPulleys or None
        The real geometry used by ``model="pulley"``.
    mass : float
    inertia : 3×3 array, scalar (planar, about z) or None (a point mass)
        About the platform origin, in the platform frame.
    gravity : float
        Along −y (planar) or −z (spatial).
    tension_limits : (t_min, t_max)
        Scalars or per-cable arrays, 0 ≤ t_min ≤ t_max.
    winch_radius : float, optional
        Drum radius r_w for the actuator angles (eq. 1).
    home : pose, optional
        The calibration pose (e.g. the workspace centre).
    """

    def __init__(
        self,
        motion: str,
        frame_anchors,
        platform_anchors,
        *,
        frame_pulleys: Optional[Union[FixedPulleys, SwivelPulleys]] = None,
        platform_pulleys: Optional[Union[FixedPulleys, SwivelPulleys]] = None,
        mass: float = 1.0,
        inertia=None,
        gravity: float = 9.81,
        tension_limits: Tuple[ArrayLike, ArrayLike] = (0.0, math.inf),
        winch_radius: Optional[float] = None,
        home=None,
    ):
        if motion not in MOTIONS:
            raise ValueError(f"motion: expected one of {', '.join(map(repr, MOTIONS))}, got {motion!r}")
        planar = motion in PLANAR_MOTIONS
        width = 2 if planar else 3
        frame = _anchors("frame_anchors", frame_anchors, width)
        platform = _anchors("platform_anchors", platform_anchors, width)
        n = frame.shape[0]
        if platform.shape[0] != n:
            raise ValueError(
                f"platform_anchors: has {platform.shape[0]} anchors but frame_anchors has {n}"
            )
        try:
            t_min, t_max = tension_limits
        except (TypeError, ValueError):
            raise ValueError("tension_limits: expected a pair (t_min, t_max)") from None
        self._core = _core.RobotCore(
            motion,
            frame,
            platform,
            mass=float(mass),
            inertia=_inertia(inertia, planar),
            gravity=float(gravity),
            t_min=_per_cable("tension_limits[0]", t_min, n),
            t_max=_per_cable("tension_limits[1]", t_max, n),
            winch_radius=None if winch_radius is None else float(winch_radius),
            **_pulley_kwargs("frame", frame_pulleys, n),
            **_pulley_kwargs("platform", platform_pulleys, n),
        )
        self._frame_anchors = frame
        self._platform_anchors = platform
        self._frame_anchors.flags.writeable = False
        self._platform_anchors.flags.writeable = False
        self._frame_pulleys = frame_pulleys
        self._platform_pulleys = platform_pulleys
        self._mass = float(mass)
        self._inertia = _inertia(inertia, planar)
        self._gravity = float(gravity)
        self._tension_limits = (np.array(_per_cable("t_min", t_min, n)), np.array(_per_cable("t_max", t_max, n)))
        self._winch_radius = None if winch_radius is None else float(winch_radius)
        self._home = None if home is None else self._pose(home, "home").copy()
        for array in (self._inertia, *self._tension_limits) + (() if self._home is None else (self._home,)):
            array.flags.writeable = False

    # -- description -------------------------------------------------------------------
    @property
    def motion(self) -> str:
        return self._core.motion

    @property
    def dof(self) -> int:
        return self._core.dof

    @property
    def n_cables(self) -> int:
        return self._core.n_cables

    @property
    def frame_anchors(self) -> np.ndarray:
        return self._frame_anchors

    @property
    def platform_anchors(self) -> np.ndarray:
        return self._platform_anchors

    @property
    def frame_pulleys(self) -> Optional[Union[FixedPulleys, SwivelPulleys]]:
        return self._frame_pulleys

    @property
    def platform_pulleys(self) -> Optional[Union[FixedPulleys, SwivelPulleys]]:
        return self._platform_pulleys

    @property
    def mass(self) -> float:
        return self._mass

    @property
    def inertia(self) -> np.ndarray:
        """3×3, about the platform origin, platform frame."""
        return self._inertia

    @property
    def gravity(self) -> float:
        return self._gravity

    @property
    def tension_limits(self) -> Tuple[np.ndarray, np.ndarray]:
        """(t_min, t_max), per cable."""
        return self._tension_limits

    @property
    def winch_radius(self) -> Optional[float]:
        return self._winch_radius

    @property
    def home(self) -> Optional[np.ndarray]:
        """The calibration pose, if any."""
        return self._home

    @property
    def is_planar(self) -> bool:
        return self.motion in PLANAR_MOTIONS

    def __repr__(self) -> str:
        pulleys = "pulleys" if self._core.has_pulleys else "no pulleys"
        if self.platform_pulleys is not None:
            pulleys = "frame and platform pulleys"
        return f"Robot(motion={self.motion!r}, n_cables={self.n_cables}, {pulleys})"

    # -- helpers -----------------------------------------------------------------------
    def _pose(self, pose, name: str = "pose") -> np.ndarray:
        array = np.ascontiguousarray(pose, dtype=float)
        if array.shape != (self.dof,):
            raise ValueError(f"{name}: expected shape ({self.dof},) for motion {self.motion}, got {array.shape}")
        return array

    def _poses(self, pose, name: str = "pose"):
        """Returns (array, batched): a (dof,) pose or an (N, dof) batch."""
        array = np.ascontiguousarray(pose, dtype=float)
        if array.ndim == 1 and array.shape == (self.dof,):
            return array, False
        if array.ndim == 2 and array.shape[1] == self.dof:
            return array, True
        raise ValueError(
            f"{name}: expected shape ({self.dof},) or (N, {self.dof}) for motion {self.motion}, got {array.shape}"
        )

    # -- kinematics --------------------------------------------------------------------
    def cable_lengths(self, pose, model: str = "point") -> np.ndarray:
        """Cable lengths: (n,) for a pose, (N, n) for a batch (computed in parallel)."""
        array, batched = self._poses(pose)
        if batched:
            return self._core.lengths_batch(array, model)
        return self._core.lengths(array, model)

    def inverse_kinematics(self, pose, model: str = "point") -> IKResult:
        """Lengths, directions and (pulley model) wraps, swivels and exit points of one pose."""
        return IKResult(**self._core.inverse_kinematics(self._pose(pose), model))

    def actuator_angles(self, pose, home=None, model: str = "point") -> np.ndarray:
        """Eq. 1: α = −(l(pose) − l(home)) / r_w. (n,) or (N, n) for a batch."""
        if home is None:
            if self.home is None:
                raise ValueError("home: pass a home pose (this robot has no default home)")
            home = self.home
        array, batched = self._poses(pose)
        angles = self._core.actuator_angles(np.atleast_2d(array), self._pose(home, "home"), model)
        return angles if batched else angles[0]

    def structure_matrix(self, pose, model: str = "point") -> np.ndarray:
        """Structure matrix A (dof, n), columns [u_i; (x_i − p) × u_i] in the motion's rows.

        A batch (N, dof) gives (N, dof, n).
        """
        array, batched = self._poses(pose)
        if batched:
            return self._core.structure_matrix_batch(array, model)
        return self._core.structure_matrix(array, model)

    def forward_kinematics(
        self,
        lengths,
        model: str = "point",
        guess=None,
        tol: float = 1e-12,
        max_iterations: int = 100,
    ) -> FKResult:
        """Pose from cable lengths by damped Newton (Levenberg–Marquardt).

        Least squares when n > dof. Without ``guess`` it starts from the best point of a grid
        in the box that holds the spheres of radius l_i + |b_i| about the a_i. A batch of
        lengths (N, n) is solved in parallel (``guess`` then (N, dof)). Check ``converged``:
        a pose that does not reproduce the lengths is never reported as converged.
        """
        if max_iterations < 1:
            raise ValueError(f"max_iterations: must be ≥ 1, got {max_iterations}")
        array = np.ascontiguousarray(lengths, dtype=float)
        n = self.n_cables
        if array.ndim == 1:
            if array.shape != (n,):
                raise ValueError(f"lengths: expected shape ({n},) or (N, {n}), got {array.shape}")
            g = None if guess is None else self._pose(guess, "guess")
            pose, converged, iterations, residual = self._core.forward_kinematics(
                array, model, g, float(tol), int(max_iterations)
            )
            return FKResult(pose, converged, iterations, residual)
        if array.ndim == 2 and array.shape[1] == n:
            g = None
            if guess is not None:
                g = np.ascontiguousarray(guess, dtype=float)
                if g.shape != (array.shape[0], self.dof):
                    raise ValueError(f"guess: expected shape ({array.shape[0]}, {self.dof}), got {g.shape}")
            return FKResult(*self._core.forward_kinematics_batch(array, model, g, float(tol), int(max_iterations)))
        raise ValueError(f"lengths: expected shape ({n},) or (N, {n}), got {array.shape}")

    # -- statics and dynamics ----------------------------------------------------------
    def _wrench(self, wrench, name: str = "wrench"):
        if wrench is None:
            return None
        array = np.ascontiguousarray(wrench, dtype=float)
        if array.shape != (self.dof,):
            raise ValueError(f"{name}: expected shape ({self.dof},) in the motion's wrench rows, got {array.shape}")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name}: contains NaN or inf")
        return array

    def inverse_dynamics(self, pose, velocity=None, acceleration=None, wrench=None) -> np.ndarray:
        """The cable wrench w (dof,) that makes the platform follow (pose, velocity,
        acceleration) under gravity and the external ``wrench``: A·t must equal w.

        Newton–Euler about the platform origin: w = [m(p̈ − g); I_w ω̇ + ω × I_w ω] − F_ext.
        Without velocity and acceleration it is the static wrench −F_g − F_ext.
        """
        pose = self._pose(pose)
        if velocity is None and acceleration is None:
            return self._core.static_wrench(self._wrench(wrench))
        velocity = np.zeros(self.dof) if velocity is None else self._pose(velocity, "velocity")
        acceleration = np.zeros(self.dof) if acceleration is None else self._pose(acceleration, "acceleration")
        return self._core.required_wrench(pose, velocity, acceleration, self._wrench(wrench))

    def tensions(self, pose, *, model: str = "point", method: str = "exact", velocity=None, acceleration=None,
                 wrench=None, check: bool = True) -> TensionResult:
        """Cable tensions within the limits for static equilibrium under gravity, or for the
        motion (velocity, acceleration) by inverse dynamics, plus an external ``wrench``.

        A batch of states ((N, dof) poses, and velocities/accelerations of the same shape) is
        solved in parallel; the result's fields then have a leading (N,) axis. Raises
        ``InfeasibleError`` when no tensions exist (``check=False`` returns the result with
        ``feasible=False`` instead).
        """
        array, batched = self._poses(pose)
        if batched:
            rates = []
            for name, value in (("velocity", velocity), ("acceleration", acceleration)):
                rates.append(None if value is None else np.ascontiguousarray(value, dtype=float))
                if rates[-1] is not None and rates[-1].shape != array.shape:
                    raise ValueError(f"{name}: expected shape {array.shape} like the poses, got {rates[-1].shape}")
            t, feasible, iterations, residual = self._core.tensions_batch(array, rates[0], rates[1],
                                                                          self._wrench(wrench), model, method)
            result = TensionResult(t, feasible, method, iterations, residual)
            if check and not feasible.all():
                k = int(np.flatnonzero(~feasible)[0])
                raise InfeasibleError(
                    f"no tensions within the limits at sample {k} of {len(feasible)} "
                    f"(pose {np.array2string(array[k], precision=4)}, method {method}, residual {residual[k]:.3e})"
                )
            return result
        required = self.inverse_dynamics(array, velocity, acceleration, wrench)
        t, feasible, name, iterations, residual = self._core.tensions_for_wrench(array, model, required, method)
        result = TensionResult(t, feasible, name, iterations, residual)
        if check and not feasible:
            raise InfeasibleError(
                f"no tensions within the limits produce the wrench {np.array2string(required, precision=4)} "
                f"at pose {np.array2string(array, precision=4)} (method {name}, residual {residual:.3e})"
            )
        return result

    def wrench_feasible(self, poses, *, model: str = "point", wrench=None) -> np.ndarray:
        """Whether tensions within the limits hold each pose in static equilibrium (plus the
        external ``wrench``). (N, dof) → bool (N,), computed in parallel; a single pose gives a bool.
        A pose where the cable geometry is undefined is not feasible.
        """
        array, batched = self._poses(poses)
        feasible = self._core.wrench_feasible(np.atleast_2d(array), model, self._wrench(wrench))
        return feasible if batched else bool(feasible[0])

    def simulate(self, pose, velocity, time, tensions, *, model: str = "point", wrench=None,
                 substeps: int = 4) -> SimulationResult:
        """Integrates the platform's motion under cable ``tensions`` (N, n) given at ``time`` (N,).

        Fixed-step classic RK4, ``substeps`` steps per sample interval; tensions are
        interpolated linearly between samples (this O(h²) interpolation, not RK4, dominates the
        error: about h²/12 of the tensions' second derivative). Starts at (``pose``, ``velocity``)
        at time[0]. Newton–Euler about the platform origin (the centre of mass) under gravity
        and the constant external ``wrench``; rotations the motion blocks are ignored.
        """
        if int(substeps) < 1:
            raise ValueError(f"substeps: must be ≥ 1, got {substeps}")
        time = np.ascontiguousarray(time, dtype=float)
        if time.ndim != 1:
            raise ValueError(f"time: expected a 1-D array, got shape {time.shape}")
        tensions = np.ascontiguousarray(tensions, dtype=float)
        if tensions.shape != (len(time), self.n_cables):
            raise ValueError(f"tensions: expected shape ({len(time)}, {self.n_cables}), got {tensions.shape}")
        poses, velocities = self._core.simulate(
            self._pose(pose), self._pose(velocity, "velocity"), time, tensions, model, self._wrench(wrench),
            int(substeps)
        )
        return SimulationResult(time, poses, velocities)
