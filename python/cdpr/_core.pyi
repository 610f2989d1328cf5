"""Type stubs of the Rust extension ``cdpr._core``. Its classes are the package's own:
``cdpr.Robot`` is ``cdpr._core.Robot``, and so on."""

import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "Box",
    "CABLES",
    "Cables",
    "CALIBRATION_DEFAULTS",
    "CALIBRATION_GROUPS",
    "ClosedLoopResult",
    "Command",
    "ComputedTorque",
    "ControlLoop",
    "ConvexHull",
    "Cylinder",
    "DESIGNS",
    "distribute_tensions",
    "Encoders",
    "EquilibriumResult",
    "ErrorMap",
    "FEASIBILITY",
    "FixedPulleys",
    "FK_DEFAULTS",
    "FKResult",
    "GRAVITY",
    "IKResult",
    "Impedance",
    "InterferenceResult",
    "JointPID",
    "LoopState",
    "LOSSES",
    "MAX_CABLES",
    "Measurement",
    "Mesh",
    "METHODS",
    "MODELS",
    "Motion",
    "MOTIONS",
    "PathInterference",
    "plan",
    "Plan",
    "PlannedTrajectory",
    "PlanPath",
    "Plant",
    "PlantState",
    "PRESETS",
    "project_wrench",
    "read_obstacles",
    "Reference",
    "Robot",
    "ROUNDING",
    "simulate_loop",
    "SimulationResult",
    "Sphere",
    "SwivelPulleys",
    "TensionResult",
    "TensionSensors",
    "TrackingResult",
    "Trajectory",
    "UnstrainedResult",
    "Winches",
    "WorkspaceGrid",
    "WrenchProjection",
    "_BENCH_MAX_SAMPLES",
    "_calibrate",
    "_calibration_information",
    "_EXAMPLE_6DOF_BOUNDS_ACTIVE",
    "_planar_hull",
    "_preset",
    "_time_controller_step",
    "_time_rust",
]

__version__: str
MAX_CABLES: int
"""The most cables a robot (or a structure matrix) may have; more raise ValueError."""
_BENCH_MAX_SAMPLES: int
_EXAMPLE_6DOF_BOUNDS_ACTIVE: list[float]

#: Names of the motion patterns, in the order of ``Motion.all()``.
MOTIONS: Tuple[str, ...]
#: Names of the tension-distribution methods.
METHODS: Tuple[str, ...]
#: Codes of the workspace test's outcomes: feasible, infeasible, no_geometry, solver_failed.
FEASIBILITY: dict[str, int]
#: Names of the core's preset robots.
PRESETS: Tuple[str, ...]
#: Names of the seed presets' designs.
DESIGNS: Tuple[str, ...]
#: The default gravitational acceleration (m/s²) of a robot.
GRAVITY: float
#: Magnitude below which a printed number is rounding noise and shows as 0.
ROUNDING: float
#: Names of the cable models (``model=``): "point", "pulley".
MODELS: Tuple[str, ...]
#: Names of the cable mechanics (``cable=``): "rigid", "elastic", "sagging".
CABLES: Tuple[str, ...]
#: Names of the calibration losses (``loss=``).
LOSSES: Tuple[str, ...]
#: Forward kinematics' defaults: ``tol`` (relative to ``Robot.length_scale``), ``max_iterations``
#: and ``max_residual`` (m; a robot smaller than 1 m uses 1e-3·``length_scale``).
FK_DEFAULTS: dict[str, Any]
#: Calibration's defaults: ``model``, ``free`` (groups), ``loss``, ``loss_scale`` (m),
#: ``max_iterations`` and ``tol``.
CALIBRATION_DEFAULTS: dict[str, Any]
#: Names of the calibration's parameter groups (``free=``).
CALIBRATION_GROUPS: Tuple[str, ...]

@final
class Motion:
    """A motion pattern: which of (x, y, z, φx, φy, φz) the pose vector holds."""

    def __new__(cls, name: str) -> "Motion": ...
    @staticmethod
    def all() -> list["Motion"]:
        """Every motion pattern, in the order 2T, 1R2T, 3T, 1R3T, 3R3T."""
    @property
    def name(self) -> str:
        """Its name, e.g. "1R3T"."""
    @property
    def dof(self) -> int:
        """Degrees of freedom: the length of a pose vector."""
    @property
    def coordinates(self) -> Tuple[int, ...]:
        """Indices into (x, y, z, φx, φy, φz) of the pose coordinates (and of the wrench rows)."""
    @property
    def is_planar(self) -> bool:
        """Whether the motion is planar (2T, 1R2T)."""
    @property
    def position_dim(self) -> int:
        """Number of position coordinates: 2 planar, 3 spatial."""
    @property
    def coordinate_names(self) -> Tuple[str, ...]:
        """Names of the pose vector's coordinates, e.g. ("x", "y", "phi") for 1R2T."""
    def rotation(self, pose: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The platform's rotation at ``pose``: 2×2 for a planar motion, else 3×3, R = Rz·Ry·Rx."""
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...

_F64 = npt.NDArray[np.float64]
_ArrayLike = Union[float, Sequence[float], Sequence[Sequence[float]], npt.ArrayLike]

@final
class FixedPulleys:
    """Planar pulleys (x–y plane).

    On the frame they are centred at the frame anchors; on the platform, at the platform
    anchors. ``sense[i]`` is ``"cw"`` or ``"ccw"`` (seen from +z): the direction in which
    cable i travels round the pulley on its way from the winch to the platform. ``radius``
    and ``sense`` are per cable, or one value for all. ``end_angle`` (platform pulleys only)
    is the platform-frame angle of the point where the cable ends on the pulley (default
    −π/2, the bottom). Frame wraps are measured from the pulley's top point.
    """

    def __new__(
        cls, radius: _ArrayLike, sense: Union[str, Sequence[str]], end_angle: Optional[_ArrayLike] = None
    ) -> FixedPulleys: ...
    @property
    def radius(self) -> Union[float, Tuple[float, ...]]: ...
    @property
    def sense(self) -> Union[str, Tuple[str, ...]]: ...
    @property
    def end_angle(self) -> Union[float, Tuple[float, ...]]: ...

@final
class SwivelPulleys:
    """Swivel pulleys for spatial robots.

    On the frame, the frame anchor lies on the swivel axis and ``axis`` is the direction in
    which the incoming cable travels along it as it reaches the anchor ((0, 0, 1): the cable
    comes up from below). On the platform, ``axis`` is in the platform frame: the direction in
    which the cable travels along the platform pulley's swivel axis at its end, the platform
    anchor. ``axis`` has shape (3,) for all cables or (n, 3).
    """

    def __new__(cls, radius: _ArrayLike, axis: Optional[_ArrayLike] = None) -> SwivelPulleys: ...
    @property
    def radius(self) -> Union[float, Tuple[float, ...]]: ...
    @property
    def axis(self) -> Union[Tuple[float, float, float], Tuple[Tuple[float, float, float], ...]]: ...

@final
class IKResult:
    """Inverse kinematics of one pose. Vectors have 2 components (planar) or 3 (spatial)."""

    @property
    def lengths(self) -> _F64:
        """Total cable lengths (n,). Pulley model: r·wrap + free length (+ platform wrap)."""
    @property
    def directions(self) -> _F64:
        """Unit vectors (n, d) from the platform towards the frame, along the free segment."""
    @property
    def free_lengths(self) -> _F64: ...
    @property
    def frame_wrap(self) -> _F64: ...
    @property
    def frame_swivel(self) -> _F64: ...
    @property
    def platform_wrap(self) -> _F64: ...
    @property
    def platform_swivel(self) -> _F64: ...
    @property
    def frame_exits(self) -> _F64:
        """Points (n, d) where the cables leave the frame (the anchors in the point model)."""
    @property
    def platform_exits(self) -> _F64:
        """Points (n, d) where the cable forces act on the platform, world frame."""

@final
class FKResult:
    """Forward kinematics. One set of lengths gives scalars (``converged`` a bool,
    ``iterations`` an int, ``residual`` a float); a batch (N, n) gives arrays with a leading
    (N,) axis (``converged`` a bool array, ``iterations`` an int array, ``residual`` a float
    array)."""

    @property
    def pose(self) -> _F64:
        """The pose (dof,), or (N, dof) for a batch; angles wrapped to (−π, π]."""
    @property
    def converged(self) -> Union[bool, npt.NDArray[np.bool_]]:
        """True only if the solver met its stopping test and ``residual`` ≤ ``max_residual``:
        a bool for one set of lengths, an (N,) bool array for a batch."""
    @property
    def iterations(self) -> Union[int, npt.NDArray[np.int64]]:
        """Solver iterations: an int, or (N,) for a batch."""
    @property
    def residual(self) -> Union[float, _F64]:
        """‖l(pose) − lengths‖₂ in metres: a float, or (N,) for a batch."""
    @property
    def errors(self) -> dict[int, str]:
        """A batch solved with ``check=False``: pose index → the error of each pose without a
        cable geometry or an FK start (its ``pose`` and ``residual`` are NaN, ``converged``
        False). Empty otherwise."""

@final
class TensionResult:
    """Tensions of one state; for a batch every field but ``method`` has a leading (N,) axis."""

    @property
    def tensions(self) -> _F64:
        """(n,) newtons. Always within the limits; when infeasible, see ``residual``."""
    @property
    def feasible(self) -> Any:
        """A·t = w and t_min ≤ t ≤ t_max hold: ‖A·t − w‖ ≤ 1e-10·(1 + |w|∞ + max|A|·Σ|t|)."""
    @property
    def method(self) -> str: ...
    @property
    def iterations(self) -> Any: ...
    @property
    def residual(self) -> Any:
        """‖A·t − w‖₂ of the returned tensions."""

@final
class SimulationResult:
    """Forward dynamics: the state at each time sample."""

    @property
    def time(self) -> _F64: ...
    @property
    def poses(self) -> _F64:
        """(N, dof)."""
    @property
    def velocities(self) -> _F64:
        """(N, dof), time derivatives of the pose coordinates."""

@final
class LoopState:
    """The outputs of a ``ControlLoop``'s last step. The same object and the same arrays
    (read-only) are returned by every step and overwritten by the next one: copy what you keep."""

    @property
    def pose(self) -> _F64:
        """FK's estimate (dof,) of the pose, from the measured lengths."""
    @property
    def converged(self) -> bool:
        """FK met its stopping test with residual ≤ max_residual."""
    @property
    def residual(self) -> float:
        """‖l(pose) − measured‖₂ in metres."""
    @property
    def iterations(self) -> int: ...
    @property
    def tensions(self) -> _F64:
        """(n,) tensions for the target's wrench (static, or inverse dynamics)."""
    @property
    def feasible(self) -> bool:
        """A·t = w within the tension limits for ``tensions``."""
    @property
    def tension_residual(self) -> float:
        """‖A·t − w‖₂ of ``tensions``."""
    @property
    def lengths(self) -> _F64:
        """Commanded cable lengths (n,) at the target pose."""
    @property
    def angles(self) -> _F64:
        """Commanded actuator angles (n,), α = −(l − l_home)/r_w (NaN without a winch radius)."""

@final
class ControlLoop:
    """A control loop for one robot, made by ``Robot.control_loop``. It owns its scratch, its
    FK options and its warm start; ``step`` is one call into Rust that allocates nothing."""

    def step(
        self,
        measured_lengths: _ArrayLike,
        target_pose: _ArrayLike,
        *,
        velocity: Optional[_ArrayLike] = None,
        acceleration: Optional[_ArrayLike] = None,
        wrench: Optional[_ArrayLike] = None,
    ) -> LoopState:
        """FK of ``measured_lengths`` warm-started from the last converged estimate (or its
        constant-velocity extrapolation), tensions for the target's wrench (inverse dynamics
        when ``velocity``/``acceleration`` are given, else statics; plus the external
        ``wrench``), and the commanded lengths and actuator angles at ``target_pose``.

        An FK miss (``converged=False``; the warm start then stays at the last converged
        estimate) and infeasible tensions are flagged in the result, not raised. Bad input
        raises ``ValueError``; a target where the cable geometry is undefined raises
        ``GeometryError``.
        """
    def reset(self, pose: _ArrayLike) -> None:
        """Re-seeds the warm start at ``pose`` and forgets the velocity."""
    @property
    def robot(self) -> Robot: ...
    @property
    def model(self) -> str: ...
    @property
    def method(self) -> str: ...
    @property
    def estimate(self) -> _F64:
        """The warm start of the next step (a copy)."""

@final
class Cables:
    """Cable properties: axial stiffness EA (N; inf: inextensible) and linear mass ρ (kg/m),
    each a number for all cables or one per cable."""

    @property
    def axial_stiffness(self) -> Union[float, _F64]: ...
    @property
    def linear_mass(self) -> Union[float, _F64]: ...
    @property
    def diameter(self) -> Union[float, _F64]:
        """Cable diameter in m (default 0): used by the interference checks only."""
    @property
    def damping(self) -> Union[float, _F64]:
        """Cable damping η in N·s (default 0): the elastic plant's spring–damper."""
    @property
    def layer(self) -> Union[float, _F64]:
        """A planar robot's out-of-plane layer of each cable in m (default 0): the z at which
        the cable's span runs in the cable–cable interference check, so that crossed cables in
        different layers pass each other (in one plane, crossed cables always meet). Nonzero
        only for a planar robot."""
    def __new__(
        cls,
        axial_stiffness: Optional[_ArrayLike] = None,
        linear_mass: Optional[_ArrayLike] = None,
        diameter: Optional[_ArrayLike] = None,
        damping: Optional[_ArrayLike] = None,
        layer: Optional[_ArrayLike] = None,
    ) -> Cables: ...

@final
class UnstrainedResult:
    @property
    def lengths(self) -> _F64: ...
    @property
    def tensions(self) -> _F64: ...
    @property
    def forces(self) -> _F64: ...
    @property
    def feasible(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def fx(self) -> Optional[_F64]: ...
    @property
    def fz(self) -> Optional[_F64]: ...

@final
class EquilibriumResult:
    @property
    def pose(self) -> _F64: ...
    @property
    def tensions(self) -> _F64: ...
    @property
    def forces(self) -> _F64: ...
    @property
    def converged(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...

@final
class Robot:
    """A cable-driven parallel robot: the validated, immutable description in the Rust core.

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
        About the centre of mass, in the platform frame.
    centre_of_mass : (2,) planar or (3,) spatial, optional
        In the platform frame; default the platform origin.
    gravity : float
        Along −y (planar) or −z (spatial).
    tension_limits : (t_min, t_max)
        Scalars or per-cable arrays, 0 ≤ t_min ≤ t_max; default (0, inf).
    winch_radius : float, optional
        Drum radius r_w for the actuator angles (eq. 1).
    home : pose, optional
        The calibration pose (e.g. the workspace centre).
    name : str, optional
        A label (presets and robot files carry one).

    Robots compare equal when their descriptions are equal, pickle (through their JSON robot
    file), and are immutable: copies are the robot itself. Every attribute is read back from the core (read-only arrays). Array arguments accept
    anything NumPy converts to float64; a contiguous float64 array is used without a copy.
    """

    def __new__(
        cls,
        motion: str,
        frame_anchors: _ArrayLike,
        platform_anchors: _ArrayLike,
        *,
        frame_pulleys: Optional[Union[FixedPulleys, SwivelPulleys]] = None,
        platform_pulleys: Optional[Union[FixedPulleys, SwivelPulleys]] = None,
        mass: float = 1.0,
        inertia: Optional[_ArrayLike] = None,
        centre_of_mass: Optional[_ArrayLike] = None,
        gravity: float = 9.81,
        tension_limits: Optional[Tuple[_ArrayLike, _ArrayLike]] = None,
        winch_radius: Optional[float] = None,
        home: Optional[_ArrayLike] = None,
        name: Optional[str] = None,
        cables: Optional[Cables] = None,
        platform_body: Optional[Union[Box, ConvexHull]] = None,
    ) -> Robot: ...
    def __copy__(self) -> Robot: ...
    def __deepcopy__(self, _memo: dict[int, Any]) -> Robot: ...
    @property
    def cables(self) -> Optional[Cables]:
        """The cable properties per cable, or None for rigid, massless cables (the default)."""
    def unstrained_lengths(self, pose: _ArrayLike, *, cable: str, model: str = "point", method: str = "exact",
                           wrench: Optional[_ArrayLike] = None) -> UnstrainedResult:
        """Unstrained lengths L0 that hold ``pose`` in static equilibrium (external ``wrench``,
        motion rows). Tensions by ``method`` on the structure matrix of the directions in which the
        cables pull (elastic: chords, then L0 = l/(1 + t/EA); sagging: tangents at the platform end,
        iterated to a fixed point with Irvine's catenary)."""
    def equilibrium(self, unstrained_lengths: _ArrayLike, *, cable: str, model: str = "point",
                    guess: Optional[_ArrayLike] = None, wrench: Optional[_ArrayLike] = None,
                    tol: Optional[float] = None, max_iterations: Optional[int] = None) -> EquilibriumResult:
        """The pose where cables of unstrained lengths L0 hold the platform: damped Newton with the
        analytic stiffness, from ``guess`` or the rigid FK of L0. ``converged`` iff the wrench
        residual ≤ tol·(1 + m|g| + |wrench| + Σt) (tol 1e-10), checked on the returned pose."""
    def cable_wrench(self, pose: _ArrayLike, unstrained_lengths: _ArrayLike, *, cable: str,
                     model: str = "point") -> _F64:
        """The cables' wrench (dof,) on the platform at fixed L0 (moments about the origin)."""
    def stiffness_matrix(self, pose: _ArrayLike, tensions: _ArrayLike, *, cable: str,
                         model: str = "point") -> _F64:
        """K (dof, dof): δW = −K·δx at fixed L0, δx = [δp; δθ] (δθ a world rotation vector; δφ for
        z-only motions), with the geometric term of the tensions."""
    def natural_frequencies(self, pose: _ArrayLike, tensions: _ArrayLike, *, cable: str,
                            model: str = "point") -> _F64:
        """Natural frequencies (Hz, ascending) of K v = ω² M v (K plus gravity's stiffness when
        the centre of mass is off the origin, symmetrised); NaN for an unstable mode."""
    def mass_matrix(self, pose: _ArrayLike) -> _F64:
        """Mass matrix in δx = [δp; δθ], motion rows and columns."""
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> Robot:
        """A robot from a TOML or JSON robot file (chosen by extension). A bad file raises
        ``ValueError`` naming the file, the field (e.g. ``frame_pulleys.radius[3]``) and the fault."""
    def to_file(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the robot file, TOML or JSON by extension; ``from_file`` reads back an equal robot."""
    @staticmethod
    def from_dict(description: dict[str, Any]) -> Robot:
        """A robot from a dict in the robot-file schema (lists or NumPy arrays)."""
    def to_dict(self) -> dict[str, Any]:
        """The robot file as a dict (canonical form; an unbounded t_max is inf)."""
    @staticmethod
    def from_toml(text: str) -> Robot: ...
    def to_toml(self) -> str:
        """The robot file as TOML (canonical form: one value per cable)."""
    @staticmethod
    def from_json(text: str) -> Robot: ...
    def to_json(self) -> str:
        """The robot file as JSON (an unbounded t_max is null)."""
    @property
    def motion(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def n_cables(self) -> int: ...
    @property
    def is_planar(self) -> bool: ...
    @property
    def length_scale(self) -> float:
        """The robot's length scale L in m: the diagonal of the box that holds the frame
        anchors (or the platform anchors, when larger). Forward kinematics' ``tol`` is relative
        to it, and its default ``max_residual`` is 1e-3·min(L, 1 m)."""
    @property
    def has_pulleys(self) -> bool: ...
    @property
    def frame_anchors(self) -> _F64: ...
    @property
    def platform_anchors(self) -> _F64: ...
    @property
    def frame_pulleys(self) -> Optional[Union[FixedPulleys, SwivelPulleys]]: ...
    @property
    def platform_pulleys(self) -> Optional[Union[FixedPulleys, SwivelPulleys]]: ...
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> _F64:
        """3×3, about the centre of mass, platform frame."""
    @property
    def centre_of_mass(self) -> _F64:
        """(2,) or (3,), platform frame."""
    @property
    def name(self) -> Optional[str]: ...
    @property
    def gravity(self) -> float: ...
    @property
    def tension_limits(self) -> Tuple[_F64, _F64]:
        """(t_min, t_max), per cable."""
    @property
    def winch_radius(self) -> Optional[float]: ...
    @property
    def home(self) -> Optional[_F64]:
        """The calibration pose, if any."""
    def cable_lengths(
        self, pose: _ArrayLike, *, model: str = "point", out: Optional[_F64] = None, check: bool = True
    ) -> _F64:
        """Cable lengths: (n,) for a pose, (N, n) for a batch (computed in parallel).
        ``out``: a float64 (n,) array to write into (single pose); it is returned.
        ``check=False`` (a batch): a pose without a cable geometry gives a NaN row instead of
        raising ``GeometryError``; bad input always raises."""
    def inverse_kinematics(self, pose: _ArrayLike, *, model: str = "point") -> IKResult:
        """Lengths, directions and (pulley model) wraps, swivels and exit points of one pose."""
    def actuator_angles(self, pose: _ArrayLike, home: Optional[_ArrayLike] = None, *, model: str = "point") -> _F64:
        """Eq. 1: α = −(l(pose) − l(home)) / r_w. (n,) or (N, n) for a batch."""
    def structure_matrix(self, pose: _ArrayLike, *, model: str = "point", out: Optional[_F64] = None) -> _F64:
        """Structure matrix A (dof, n), columns [u_i; (x_i − p) × u_i] in the motion's rows.
        A batch (N, dof) gives (N, dof, n). ``out``: a float64 (dof, n) array (single pose)."""
    def forward_kinematics(
        self,
        lengths: _ArrayLike,
        *,
        model: str = "point",
        guess: Optional[_ArrayLike] = None,
        tol: Optional[float] = None,
        max_iterations: Optional[int] = None,
        max_residual: Optional[float] = None,
        out: Optional[_F64] = None,
        check: bool = True,
    ) -> FKResult:
        """Pose from cable lengths by damped Newton (Levenberg–Marquardt).

        Least squares when n > dof. Without ``guess`` it starts from the best point of a grid
        in the box that holds the spheres of radius l_i + |b_i| about the a_i. A batch of
        lengths (N, n) is solved in parallel (``guess`` then (N, dof)).

        ``tol`` (default 1e-12, relative to the robot's ``length_scale`` L: the solver stops
        when the residual is ≤ tol·L or the step, positions in units of L, is ≤ tol·(1 + |q̂|)),
        ``max_iterations`` (default 100) and ``max_residual`` (metres, default 1e-3: a 1 mm
        misfit, what mm-level length sensors allow; 1e-3·L for a robot smaller than 1 m) default
        to the core's ``FkOptions``, so that a robot solves alike in any unit. ``converged`` is True only when the solver met its stopping
        test *and* ``residual`` ≤ ``max_residual``; pass ``max_residual=inf`` to accept any
        least-squares fit. ``out``: a float64 (dof,) array for the pose (single solve).

        A pose without a cable geometry along the way (GeometryError) or without an FK start
        (ConvergenceError) raises for a single solve, and for a batch with ``check=True`` (the
        first such pose). A batch with ``check=False`` returns every pose's outcome instead:
        such poses are NaN with ``converged`` False, and ``errors`` maps their indices to the
        messages; the other poses are solved as one by one. Bad input always raises.

        3R3T: a pose near the Euler-angle singularity, |cos φy| < 1e-3, raises a
        ``RuntimeWarning`` (once per call site): φx and φz turn about nearly the same axis
        there, so only their sum or difference is determined.
        """
    def inverse_dynamics(
        self,
        pose: _ArrayLike,
        *,
        velocity: Optional[_ArrayLike] = None,
        acceleration: Optional[_ArrayLike] = None,
        wrench: Optional[_ArrayLike] = None,
    ) -> _F64:
        """The cable wrench w (dof,) that makes the platform follow (pose, velocity,
        acceleration) under gravity and the external ``wrench``: A·t must equal w.

        Newton–Euler about the platform origin: w = [m(p̈ − g); I_w ω̇ + ω × I_w ω] − F_ext.
        Without velocity and acceleration it is the static wrench −F_g − F_ext.
        """
    def tensions(
        self,
        pose: _ArrayLike,
        *,
        model: str = "point",
        method: str = "exact",
        velocity: Optional[_ArrayLike] = None,
        acceleration: Optional[_ArrayLike] = None,
        wrench: Optional[_ArrayLike] = None,
        check: bool = True,
        out: Optional[_F64] = None,
    ) -> TensionResult:
        """Cable tensions within the limits for static equilibrium under gravity, or for the
        motion (velocity, acceleration) by inverse dynamics, plus an external ``wrench``.

        A batch of states ((N, dof) poses, and velocities/accelerations of the same shape) is
        solved in parallel; the result's fields then have a leading (N,) axis. Raises
        ``InfeasibleError`` when no tensions exist (``check=False`` returns the result with
        ``feasible=False`` instead). ``out``: a float64 (n,) array for the tensions.
        """
    @property
    def platform_body(self) -> Optional[Union[Box, ConvexHull]]:
        """The platform body (platform frame), or None."""
    def _platform_body_mesh(self) -> Optional[Tuple[_F64, list[list[int]]]]: ...
    def interference(
        self, pose: _ArrayLike, *, model: str = "point", obstacles: _Obstacles = None, margin: float = 0.0
    ) -> InterferenceResult:
        """Interference at one pose: cable–cable, cable–platform body, cable–obstacle and
        platform body–obstacle (conventions.md, "Interference")."""
    def interference_free(
        self, poses: _ArrayLike, *, model: str = "point", obstacles: _Obstacles = None, margin: float = 0.0
    ) -> Union[bool, npt.NDArray[np.bool_]]:
        """Whether each pose is interference-free: (N, dof) → (N,) bool in parallel; one pose →
        bool. A pose without a cable geometry is not free."""
    def path_interference(
        self,
        path: Union[_ArrayLike, Trajectory],
        *,
        model: str = "point",
        obstacles: _Obstacles = None,
        margin: float = 0.0,
        times: Optional[_ArrayLike] = None,
    ) -> PathInterference:
        """The first contact along a path ((N, dof) poses, or a Trajectory), checked between
        the samples too by conservative advancement (``model="point"`` or ``"pulley"``; cables
        entering the platform body included). ``times`` (N,) gives the contact's ``time``.
        Raises ValueError for a non-finite path, and for pulley geometry without a motion bound
        (platform swivel axes that turn out of parallel with the frame's, platform pulley exits
        on the body)."""
    def clearance(
        self, poses: _ArrayLike, *, model: str = "point", obstacles: _Obstacles = None, margin: float = 0.0
    ) -> Union[float, _F64]:
        """Clearance (m; < 0 interferes): (N, dof) → (N,) in parallel; one pose → float."""
    def wrench_feasible(
        self, poses: _ArrayLike, *, model: str = "point", wrench: Optional[_ArrayLike] = None
    ) -> Union[bool, npt.NDArray[np.bool_]]:
        """Whether tensions within the limits hold each pose in static equilibrium (plus the
        external ``wrench``). (N, dof) → bool (N,), computed in parallel; a single pose gives a
        bool. A pose where the cable geometry is undefined is not feasible."""
    def _wrench_feasibility(
        self, poses: _ArrayLike, *, model: str = "point", wrench: Optional[_ArrayLike] = None
    ) -> _F64:
        """Outcome codes (N,) int8 of the static-equilibrium test: 0 feasible, 1 infeasible,
        2 no cable geometry, 3 the pulley model's solver did not converge."""
    def simulate(
        self,
        pose: _ArrayLike,
        velocity: _ArrayLike,
        time: _ArrayLike,
        tensions: _ArrayLike,
        *,
        model: str = "point",
        wrench: Optional[_ArrayLike] = None,
        substeps: int = 4,
    ) -> SimulationResult:
        """Integrates the platform's motion under cable ``tensions`` (N, n) given at ``time`` (N,).

        Fixed-step classic RK4, ``substeps`` steps per sample interval; tensions are
        interpolated linearly between samples (this O(h²) interpolation, not RK4, dominates the
        error). Starts at (``pose``, ``velocity``) at time[0], under gravity and the constant
        external ``wrench``; rotations the motion blocks are ignored.
        """
    def control_loop(
        self,
        *,
        model: str = "point",
        method: str = "exact",
        start: Optional[_ArrayLike] = None,
        home: Optional[_ArrayLike] = None,
        tol: Optional[float] = None,
        max_iterations: Optional[int] = None,
        max_residual: Optional[float] = None,
        extrapolate: bool = True,
        cable: str,
    ) -> ControlLoop:
        """A ``ControlLoop`` whose FK starts at ``start`` (default: ``home``). Actuator angles
        are measured from the lengths at ``home`` (default: the robot's home; needed when the
        robot has a winch radius). FK options as in ``forward_kinematics``; ``extrapolate``
        warm-starts FK at 2·q_k − q_(k−1) of the last two converged estimates.
        ``cable`` (required): ``"rigid"`` (the measured lengths are the cable lengths), or
        ``"elastic"`` or ``"sagging"`` (the robot's ``cables``): the measured lengths are
        the unstrained lengths L0, FK is their ``equilibrium`` (residual in N), the commands
        are ``unstrained_lengths(target)`` and the angles count from the L0 that hold home."""
    def _track(
        self,
        trajectory: Trajectory,
        home: _ArrayLike,
        controller_model: str,
        tol: float,
        max_iterations: int,
    ) -> Tuple[TrackingResult, npt.NDArray[np.bool_]]:
        """The tracking study along ``trajectory`` and FK's convergence per sample."""
    def _error_map(
        self, axes: Tuple[_F64, ...], rotation: _ArrayLike, home: _ArrayLike, controller_model: str
    ) -> ErrorMap:
        """The static error map on the grid ``axes`` (``cdpr.study.error_map``)."""
    def _track_cables(
        self,
        trajectory: Trajectory,
        home: _ArrayLike,
        controller_model: str,
        cable: str,
        tension_aware: bool,
    ) -> Tuple[TrackingResult, npt.NDArray[np.bool_]]:
        """The tracking study with real cables along ``trajectory`` and the equilibrium's convergence per sample."""

@final
class Box:
    """A box: ``size`` (edge lengths; 2 for a planar body), ``centre``, ``rotation`` (angles
    φx, φy, φz or a 3×3 matrix). An obstacle (world frame) or a platform body."""

    def __new__(cls, size: _ArrayLike, *, centre: Optional[_ArrayLike] = None, rotation: Optional[_ArrayLike] = None) -> Box: ...
    @property
    def size(self) -> _F64: ...
    @property
    def centre(self) -> _F64: ...
    @property
    def rotation(self) -> _F64: ...

@final
class Sphere:
    """A solid sphere obstacle (world frame)."""

    def __new__(cls, radius: float, *, centre: Optional[_ArrayLike] = None) -> Sphere: ...
    @property
    def radius(self) -> float: ...
    @property
    def centre(self) -> _F64: ...

@final
class Cylinder:
    """A solid cylinder obstacle: ``centre`` is the middle of its axis."""

    def __new__(
        cls, radius: float, height: float, *, centre: Optional[_ArrayLike] = None, axis: Optional[_ArrayLike] = None
    ) -> Cylinder: ...
    @property
    def radius(self) -> float: ...
    @property
    def height(self) -> float: ...
    @property
    def centre(self) -> _F64: ...
    @property
    def axis(self) -> _F64: ...

@final
class Mesh:
    """A triangle-mesh obstacle (world frame); its surface is checked."""

    def __new__(cls, vertices: _ArrayLike, triangles: npt.ArrayLike) -> Mesh: ...
    @staticmethod
    def from_stl(path: Union[str, os.PathLike[str]]) -> Mesh:
        """A mesh from a binary or ASCII STL file."""
    @property
    def vertices(self) -> _F64: ...
    @property
    def triangles(self) -> npt.NDArray[np.int64]: ...

@final
class ConvexHull:
    """The convex hull of points (platform frame): a platform body."""

    def __new__(cls, points: _ArrayLike) -> ConvexHull: ...
    @property
    def points(self) -> _F64: ...

_Obstacles = Optional[Union[str, os.PathLike[str], Sequence[Union[Box, Sphere, Cylinder, Mesh]]]]

@final
class InterferenceResult:
    """One pose's interference checks."""

    @property
    def free(self) -> bool: ...
    @property
    def clearance(self) -> float: ...
    @property
    def distances(self) -> _F64: ...
    @property
    def cable_pairs(self) -> npt.NDArray[np.int64]: ...
    @property
    def unchecked(self) -> npt.NDArray[np.int64]: ...
    @property
    def platform(self) -> npt.NDArray[np.int64]: ...
    @property
    def obstacles(self) -> npt.NDArray[np.int64]: ...
    @property
    def platform_obstacles(self) -> npt.NDArray[np.int64]: ...

@final
class PathInterference:
    """The first contact along a path (continuous check)."""

    @property
    def free(self) -> bool: ...
    @property
    def parameter(self) -> Optional[float]: ...
    @property
    def time(self) -> Optional[float]: ...
    @property
    def evaluations(self) -> int: ...

def read_obstacles(path: Union[str, os.PathLike[str]]) -> list[Union[Box, Sphere, Cylinder, Mesh]]:
    """Obstacles from an obstacle file (TOML ``[[obstacles]]`` tables)."""

def _planar_hull(points: _ArrayLike) -> _F64:
    """Convex hull of (n, 2) finite points as (k, 2) vertices, counter-clockwise from the
    lowest-x point; repeated and collinear points dropped; fewer than 3 distinct points (or
    collinear ones) come back as their distinct points (the segment's ends)."""

def distribute_tensions(
    a: _ArrayLike,
    w: _ArrayLike,
    t_min: _ArrayLike,
    t_max: _ArrayLike,
    *,
    method: str = "exact",
    reference: Optional[_ArrayLike] = None,
) -> TensionResult:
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

def _preset(
    name: str,
    design: str = "conventional",
    *,
    platform_radius: Optional[float] = None,
    platform_sense: Optional[Tuple[str, ...]] = None,
    platform_axis: Optional[Tuple[float, ...]] = None,
    motion: Optional[str] = None,
) -> Robot: ...
def _time_rust(
    robot: Robot,
    call: str,
    pose: _ArrayLike,
    guess: Optional[_ArrayLike],
    *,
    model: str = "point",
    method: str = "exact",
    samples: int = 20000,
) -> Any: ...
def _calibrate(
    robot: Robot,
    lengths: _F64,
    poses: Optional[_F64],
    reference: Optional[_F64],
    free: Union[str, Sequence[str]],
    fixed: Union[str, Sequence[str]],
    model: str,
    loss: str,
    loss_scale: Optional[float],
    guess: Optional[Mapping[str, float]],
    max_iterations: Optional[int],
    tol: Optional[float],
    starts: int,
    seed: int,
    jackknife: bool = False,
    bootstrap: Optional[int] = None,
) -> dict[str, Any]:
    """Self-calibration in the core (GIL released) from the nominal start and ``starts``
    seeded random starts, with jackknife or ``bootstrap`` replicates fitted in parallel;
    ``cdpr.calibrate`` wraps the result. None: the core's default."""

def _calibration_information(
    robot: Robot,
    poses: _F64,
    reference: Optional[_F64],
    free: Union[str, Sequence[str]],
    fixed: Union[str, Sequence[str]],
    model: str,
) -> Tuple[_F64, list[str]]:
    """Per candidate pose the projected Jacobian (K, n, p) and the parameter names."""

@final
class Trajectory:
    """Sampled poses of a reference path; pose arrays are (N, dof) in the motion's coordinates
    (``cdpr.trajectory.circle`` and ``rhombus`` make them)."""

    def __new__(
        cls,
        time: Any,
        poses: Any,
        velocities: Any,
        accelerations: Any,
        shape: str,
        size: float,
        centre: Any,
        plane: str,
        motion: str,
    ) -> Trajectory: ...
    @staticmethod
    def _sample(
        shape: str, size: float, centre: _ArrayLike, plane: str, duration: float, rate: float, motion: str
    ) -> Trajectory:
        """The sampled trajectory (the arguments checked by ``cdpr.trajectory``)."""
    @property
    def time(self) -> _F64: ...
    @property
    def poses(self) -> _F64: ...
    @property
    def velocities(self) -> _F64: ...
    @property
    def accelerations(self) -> _F64: ...
    @property
    def shape(self) -> str:
        """"circle" or "rhombus"."""
    @property
    def size(self) -> float:
        """Diameter (circle) or side (rhombus), metres."""
    @property
    def centre(self) -> _F64:
        """The centre pose (dof,)."""
    @property
    def plane(self) -> str: ...
    @property
    def motion(self) -> str: ...
    @property
    def positions(self) -> _F64:
        """Positions (N, 2) planar or (N, 3) spatial."""
    def path_distance(self, positions: _ArrayLike) -> _F64:
        """Distance of each position (N, 2 or 3) to the reference path."""
    def reference_path(self, samples: int = 400) -> _F64:
        """Points along the closed reference path (for plots), (samples, 2 or 3)."""

@final
class TrackingResult:
    """Tracking errors of one run along a trajectory (``cdpr.tracking_error``)."""

    def __new__(cls, time: Any, desired: Any, actual: Any, error: Any, path_error: Any, residual: Any) -> TrackingResult: ...
    @property
    def time(self) -> _F64: ...
    @property
    def desired(self) -> _F64:
        """Desired poses q_d (N, dof)."""
    @property
    def actual(self) -> _F64:
        """Poses q_a the real robot reaches (N, dof)."""
    @property
    def error(self) -> _F64:
        """|p_a − p_d| per sample, metres."""
    @property
    def path_error(self) -> _F64:
        """Distance from p_a to the reference path per sample, metres."""
    @property
    def residual(self) -> _F64:
        """FK length residual per sample (non-zero when n > dof and the commands are inconsistent)."""
    @property
    def max(self) -> float:
        """Largest error, metres."""
    @property
    def mean(self) -> float:
        """Mean error, metres."""
    @property
    def path_max(self) -> float:
        """Largest path error, metres."""
    @property
    def path_mean(self) -> float:
        """Mean path error, metres."""

@final
class ErrorMap:
    """Static positioning error over a grid of positions (orientation fixed)."""

    def __new__(
        cls, axes: Tuple[_F64, ...], error: Any, home: Any, z: Optional[float] = None, failed: int = 0
    ) -> ErrorMap: ...
    @property
    def axes(self) -> Tuple[_F64, ...]: ...
    @property
    def error(self) -> _F64:
        """|p_a − p_d| at each grid point, metres (NaN where the geometry or FK fails)."""
    @property
    def home(self) -> _F64: ...
    @property
    def z(self) -> Optional[float]:
        """The height of the horizontal slice of a spatial robot's 2-D map (None for planar maps)."""
    @property
    def failed(self) -> int:
        """Grid points where the cable geometry is undefined or FK did not converge (NaN in ``error``)."""
    @property
    def max(self) -> float:
        """Largest error over the points where it is defined, metres."""
    @property
    def mean(self) -> float:
        """Mean error over the points where it is defined, metres."""

@final
class WorkspaceGrid:
    """Feasibility of every grid point; ``feasible[i, j(, k)]`` is at (axes[0][i], axes[1][j](, axes[2][k]))."""

    def __new__(
        cls,
        axes: Tuple[_F64, ...],
        feasible: Any,
        model: str,
        orientation: Any,
        undefined: int = 0,
        solver_failed: int = 0,
        criteria: Optional[dict[str, npt.NDArray[np.bool_]]] = None,
    ) -> WorkspaceGrid: ...
    @staticmethod
    def _from_codes(axes: Tuple[_F64, ...], codes: npt.NDArray[np.int8], model: str, orientation: Any) -> WorkspaceGrid:
        """The grid from ``Robot._wrench_feasibility``'s codes of its points."""
    def _with_criteria(self, criteria: dict[str, npt.NDArray[np.bool_]]) -> WorkspaceGrid:
        """The grid with each criterion's mask and ``feasible`` their intersection."""
    @property
    def axes(self) -> Tuple[_F64, ...]: ...
    @property
    def feasible(self) -> npt.NDArray[np.bool_]: ...
    @property
    def model(self) -> str: ...
    @property
    def orientation(self) -> _F64:
        """The orientation coordinates held fixed over the grid."""
    @property
    def undefined(self) -> int:
        """Grid points where the cable geometry is undefined (a cable through its anchor or
        inside its pulley): not feasible."""
    @property
    def solver_failed(self) -> int:
        """Grid points where the pulley model's iterative solver did not converge: counted as not
        feasible, but their feasibility is unknown (not "infeasible")."""
    @property
    def criteria(self) -> Optional[dict[str, npt.NDArray[np.bool_]]]:
        """With ``grid(..., criteria=...)``: each criterion's mask ("wrench", "interference");
        ``feasible`` is their intersection, the usable workspace."""
    def volumes(self) -> dict[str, float]:
        """Volume (m³; m² planar) of each criterion's region and of the usable one ("usable"):
        points times the cell volume."""
    @property
    def fraction(self) -> float:
        """Fraction of the grid's points that are feasible."""
    @property
    def points(self) -> _F64:
        """Feasible positions (M, 2 or 3)."""
    def extent(self) -> Tuple[Tuple[float, float], ...]:
        """(min, max) of the feasible positions along each axis."""

# ---------------------------------------------------------------------------------------------
# Time-optimal planning (cdpr.plan; docs/planning.md)

@final
class PlanPath:
    """The geometric path q(s), s ∈ [0, 1], of a plan: a C² natural cubic spline through the
    waypoints in the pose coordinates (angles unwrapped), s proportional to the chord length."""

    def evaluate(self, s: _ArrayLike) -> Tuple[_F64, _F64, _F64]:
        """(q, dq/ds, d²q/ds²) at s (clamped to [0, 1]): (dof,) arrays for a scalar, (N, dof) for
        an (N,) array."""
    @property
    def knots(self) -> _F64:
        """The s of each waypoint."""
    @property
    def waypoints(self) -> _F64:
        """The waypoints (K, dof), angles unwrapped."""

@final
class PlannedTrajectory:
    """The samples of a plan, from 0 to the duration (both included; the last interval may be
    shorter). Every sample is verified: the exact tension distribution is feasible and the
    velocity, acceleration and cable speed limits hold."""

    @property
    def time(self) -> _F64: ...
    @property
    def poses(self) -> _F64:
        """(N, dof)."""
    @property
    def velocities(self) -> _F64:
        """(N, dof)."""
    @property
    def accelerations(self) -> _F64:
        """(N, dof)."""
    @property
    def tensions(self) -> _F64:
        """(N, n), by ``method``."""
    @property
    def lengths(self) -> _F64:
        """(N, n), of the plan's cable model."""
    @property
    def cable_speeds(self) -> _F64:
        """(N, n): dl/dt."""
    @property
    def s(self) -> _F64:
        """The path parameter at each sample."""
    @property
    def speed(self) -> _F64:
        """ds/dt at each sample."""
    @property
    def path_acceleration(self) -> _F64:
        """d²s/dt² at each sample."""
    @property
    def duration(self) -> float:
        """The duration of the plan sampled (the plan's, or longer after tightening)."""
    @property
    def refinements(self) -> int:
        """Tightening rounds the verification took (0: the plan passed as it was)."""
    @property
    def plan(self) -> Plan:
        """The plan these samples come from: the one ``sample`` was called on when
        ``refinements`` is 0, else its tightened re-solve (its ``duration``, ``speed`` and
        ``times`` are the samples')."""
    @property
    def method(self) -> str: ...
    @property
    def trajectory(self) -> Trajectory:
        """The same samples as a ``Trajectory`` (a reference for the closed loop). A re-timed
        ``Trajectory`` keeps its shape, size, centre and plane; waypoints give shape "path"."""

@final
class Plan:
    """A time-optimal re-timing of a path within the tension limits (``cdpr.plan``)."""

    @property
    def duration(self) -> float: ...
    @property
    def grid(self) -> _F64:
        """The grid s_i."""
    @property
    def speed(self) -> _F64:
        """ds/dt at each s_i."""
    @property
    def path_acceleration(self) -> _F64:
        """d²s/dt² on each interval [s_i, s_{i+1}] (constant there)."""
    @property
    def times(self) -> _F64:
        """The time at each s_i."""
    @property
    def controllable(self) -> _F64:
        """(N, 2): the range of ds/dt at each s_i from which the end is still reachable."""
    @property
    def speed_limit(self) -> _F64:
        """The velocity limit curve: the largest ds/dt at each s_i (with its interval) that the
        constraints there allow, whatever comes after (inf where nothing bounds it)."""
    @property
    def path(self) -> PlanPath: ...
    @property
    def model(self) -> str: ...
    def sample(self, rate: Optional[float] = None, *, method: str = "exact") -> PlannedTrajectory:
        """Samples at ``rate`` Hz (default 1000), each verified with the exact tension distribution (tensions
        returned by ``method``). Where a sample fails, the grid points around it are tightened
        and the plan re-solved (``refinements``; ``duration`` then grows slightly). This plan is
        left as it is: the plan actually sampled is the result's ``plan``."""

def plan(
    robot: Robot,
    path: Any,
    *,
    model: str = "point",
    grid: Optional[int] = None,
    velocity_limits: Optional[_ArrayLike] = None,
    acceleration_limits: Optional[_ArrayLike] = None,
    cable_speed_limits: Optional[_ArrayLike] = None,
    tension_rate_limits: Optional[_ArrayLike] = None,
    wrench: Optional[_ArrayLike] = None,
    start_speed: Optional[float] = None,
    end_speed: Optional[float] = None,
) -> Plan:
    """The fastest re-timing of ``path`` ((K, dof) waypoints, or a ``Trajectory`` whose poses are
    re-timed) that keeps every tension within the robot's limits. Defaults: ``grid=1000``,
    ``start_speed=end_speed=0``.

    At each of the ``grid`` points (uniform in s), the dynamics W(q)·t = M(q)·q̈ + C(q, q̇) + g − w
    with q̈ = q′·s̈ + q″·ṡ² must have tensions in the box; the feasible (s̈, ṡ²) set is its exact
    projection, a polygon. Limits (a scalar for every entry or one per coordinate / cable, all
    > 0): |q̇_j| ≤ velocity_limits, |q̈_j| ≤ acceleration_limits, |l̇_i| ≤ cable_speed_limits (m/s),
    and |Δt_i|/Δt ≤ tension_rate_limits (N/s) between grid points. ``wrench``: an external wrench
    on the platform (dof). ``start_speed``/``end_speed``: ds/dt at s = 0 and 1.

    Raises ``InfeasibleError`` when no speed carries out the path at some s (naming s, the pose
    and the binding cable or limit), or when a start or end speed is outside the speeds that
    work (naming them); ``InvalidInputError`` for bad input."""

# ---------------------------------------------------------------------------------------------
# Signals, plant and closed loop (conventions, "Plant and closed loop")

@final
class Command:
    """What a controller writes for one control period, per cable: ``values`` in the unit of
    ``mode`` ("tension" N, "torque" N·m, "position" rad, "velocity" rad/s), the feed-forward
    motor torque of position and velocity drives (N·m), the tensions the controller intends (N)
    and its flags. Frozen; the arrays are read-only copies."""

    def __new__(
        cls,
        mode: str,
        values: _ArrayLike,
        *,
        feedforward: Optional[_ArrayLike] = None,
        tensions: Optional[_ArrayLike] = None,
        feasible: bool = False,
        saturated: bool = False,
        fk_converged: bool = False,
        safe_stop: bool = False,
    ) -> Command:
        """``values`` sets the number of cables; ``feedforward`` and ``tensions`` default to
        zeros. Non-finite values and an unknown mode raise ``InvalidInputError``."""
    @property
    def mode(self) -> str: ...
    @property
    def unit(self) -> str:
        """The unit of ``values``."""
    @property
    def values(self) -> _F64: ...
    @property
    def feedforward(self) -> _F64: ...
    @property
    def tensions(self) -> _F64: ...
    @property
    def feasible(self) -> bool:
        """The intended tensions are within [t_min, t_max] and produce the wrench asked for."""
    @property
    def saturated(self) -> bool:
        """A limit (tension, torque, rate, output) changed what the control law asked for."""
    @property
    def fk_converged(self) -> bool:
        """The pose estimate of this step comes from a converged FK."""
    @property
    def safe_stop(self) -> bool:
        """The controller gave up tracking: it holds the winches at minimum tension."""
    @property
    def n_cables(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Measurement:
    """What the sensors read at one instant, per cable: winch angles α (rad; paying cable out
    lowers α), and the rates (rad/s) and load-cell tensions (N) where sensed."""

    def __new__(
        cls,
        angles: _ArrayLike,
        *,
        rates: Optional[_ArrayLike] = None,
        tensions: Optional[_ArrayLike] = None,
        time: float = 0.0,
    ) -> Measurement: ...
    @property
    def time(self) -> float:
        """Time of the reading (s)."""
    @property
    def angles(self) -> _F64: ...
    @property
    def rates(self) -> Optional[_F64]:
        """None without rate sensing."""
    @property
    def tensions(self) -> Optional[_F64]:
        """None without tension sensors."""
    @property
    def n_cables(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Reference:
    """The state a controller tracks: pose coordinates, their time derivatives (as in
    ``Robot.simulate``; zeros when omitted) and optionally the tensions planned with them."""

    def __new__(
        cls,
        pose: _ArrayLike,
        *,
        velocity: Optional[_ArrayLike] = None,
        acceleration: Optional[_ArrayLike] = None,
        tensions: Optional[_ArrayLike] = None,
    ) -> Reference: ...
    @property
    def pose(self) -> _F64: ...
    @property
    def velocity(self) -> _F64: ...
    @property
    def acceleration(self) -> _F64: ...
    @property
    def tensions(self) -> Optional[_F64]:
        """None without planned tensions."""
    @property
    def dof(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...

_PerCable = Union[float, Sequence[float], npt.ArrayLike]

@final
class Winches:
    """The winches: drum radius r (m), reflected rotor inertia J (kg·m²), viscous b (N·m·s) and
    Coulomb τc (N·m) friction smoothed as τc·tanh(α̇/coulomb_speed), the motor torque limit
    (N·m), and the drive's own gains kp (N·m/rad), kd (N·m·s/rad) for position drives and kv
    (N·m·s/rad) for velocity drives. Each a number for every cable or one per cable:
    J·α̈ = τ − r·T − b·α̇ − τc·tanh(α̇/ω), τ = clip(τ_cmd, −τmax, τmax); positive τ winds in."""

    def __new__(
        cls,
        radius: _PerCable,
        inertia: _PerCable,
        *,
        viscous: Optional[_PerCable] = None,
        coulomb: Optional[_PerCable] = None,
        coulomb_speed: Optional[_PerCable] = None,
        torque_limit: Optional[_PerCable] = None,
        kp: Optional[_PerCable] = None,
        kd: Optional[_PerCable] = None,
        kv: Optional[_PerCable] = None,
    ) -> Winches:
        """Defaults: viscous 0, coulomb 0, coulomb_speed 0.01 rad/s, torque_limit inf, no
        gains."""
    @property
    def radius(self) -> Any: ...
    @property
    def inertia(self) -> Any: ...
    @property
    def viscous(self) -> Any: ...
    @property
    def coulomb(self) -> Any: ...
    @property
    def coulomb_speed(self) -> Any: ...
    @property
    def torque_limit(self) -> Any: ...
    @property
    def kp(self) -> Optional[Any]: ...
    @property
    def kd(self) -> Optional[Any]: ...
    @property
    def kv(self) -> Optional[Any]: ...

@final
class Encoders:
    """Winch encoders: reading = round((α + n)/Δ)·Δ, Δ = 2π/counts_per_turn, n ~ N(0, noise²)
    (rad), seeded by the plant."""

    def __new__(cls, counts_per_turn: float, *, noise: float = 0.0) -> Encoders: ...
    @property
    def counts_per_turn(self) -> float: ...
    @property
    def noise(self) -> float: ...
    @property
    def quantum(self) -> float:
        """2π/counts_per_turn (rad)."""

@final
class TensionSensors:
    """Load cells: reading = T + N(0, noise²) (N), seeded by the plant."""

    def __new__(cls, noise: float = 0.0) -> TensionSensors: ...
    @property
    def noise(self) -> float: ...

@final
class PlantState:
    """A snapshot of a plant's state (conventions, "Plant and closed loop")."""

    @property
    def time(self) -> float:
        """Time since the reset (s)."""
    @property
    def pose(self) -> _F64: ...
    @property
    def velocity(self) -> _F64:
        """The time derivatives of the pose coordinates, as in ``Robot.simulate``."""
    @property
    def angles(self) -> _F64:
        """Winch angles α (rad)."""
    @property
    def rates(self) -> _F64: ...
    @property
    def unstrained_lengths(self) -> _F64:
        """L0 = L0,0 − r·α (m); rigid cables: the lengths."""
    @property
    def lengths(self) -> _F64:
        """Cable lengths of the plant's model (m; pulley: wraps included)."""
    @property
    def length_rates(self) -> _F64:
        """Their exact time derivatives (m/s)."""
    @property
    def tensions(self) -> _F64:
        """Elastic: max(0, (EA·(l − L0) + η·(l̇ − L̇0))/L0); rigid: clip(t_cmd, 0, t_max)."""
    @property
    def slack(self) -> npt.NDArray[np.bool_]:
        """The cable carries no tension."""

@final
class Plant:
    """The robot as it really is, integrated with classic RK4 at ``plant_rate`` (conventions,
    "Plant and closed loop"). ``robot`` is the true robot (it may differ from a controller's in
    anything); ``model`` its cable geometry ("point" or "pulley"); ``cable`` "rigid" (the
    commanded tensions act, clipped to [0, t_max]; drive "tension" only) or "elastic" (pull-only
    spring–dampers with the robot's ``Cables`` EA and damping, paid out by ``winches``; drive
    "torque", "position" or "velocity"). ``encoders`` None reads exact angles and rates;
    ``tension_sensors`` None reads no tensions; ``delay`` is in control periods (calls of
    ``measure``); ``seed`` seeds the sensor noise. ``step`` and ``measure`` allocate nothing in
    Rust."""

    def __new__(
        cls,
        robot: Robot,
        *,
        model: str = "point",
        cable: str = "rigid",
        winches: Optional[Winches] = None,
        drive: str = "tension",
        encoders: Optional[Encoders] = None,
        tension_sensors: Optional[TensionSensors] = None,
        delay: int = 0,
        plant_rate: float = 10_000.0,
        seed: int = 0,
    ) -> Plant: ...
    def reset(self, pose: _ArrayLike, velocity: Optional[_ArrayLike] = None, *, angles: Optional[_ArrayLike] = None) -> None:
        """Puts the platform at ``pose`` moving at ``velocity`` (default 0); time 0, noise
        re-seeded. Elastic cables are taut at the static tensions of the robot's tension
        distribution (method "exact"; an infeasible pose raises): L0 = ``unstrained_lengths``,
        the winches at α = −(L0 − L0_home)/r (L0_home: those lengths at home) so L0,0 = L0 + r·α =
        L0_home for any reset pose; given ``angles`` move the winches
        from there. Rigid cables: α = (L0,0 − l)/r, L0,0 = l_home, or l + r·angles. Elastic: also
        computes the largest stable RK4 step (``stable_step``) and raises ``InvalidInputError``
        for a plant step beyond it."""
    def step(self, command: Union[Command, _ArrayLike], dt: float) -> None:
        """Advances by ``dt`` (a whole number of plant steps) under ``command`` held constant: a
        ``Command`` of the plant's drive mode, or an (n,) array in its unit (N, N·m, rad,
        rad/s). Bad input raises and leaves the state as it was."""
    def measure(self) -> Measurement:
        """Reads the sensors and returns the reading taken ``delay`` calls earlier."""
    def set_external(self, wrench: Optional[_ArrayLike]) -> None:
        """The external wrench on the platform (dof, motion rows), held until changed."""
    @property
    def state(self) -> PlantState:
        """A snapshot of the state after the last reset or step."""
    @property
    def robot(self) -> Robot: ...
    @property
    def winches(self) -> Optional[Winches]: ...
    @property
    def model(self) -> str: ...
    @property
    def cable(self) -> str: ...
    @property
    def drive(self) -> str: ...
    @property
    def plant_rate(self) -> float: ...
    @property
    def delay(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def stable_step(self) -> float:
        """The largest stable RK4 step at the reset state (s; inf for rigid cables)."""
    @property
    def slack_events(self) -> int:
        """Taut-to-slack transitions over the plant steps since the reset."""
    @property
    def n_cables(self) -> int: ...
    @property
    def dof(self) -> int: ...

@final
class ClosedLoopResult:
    """Time series at the control rate of ``simulate_loop`` (sample k: the state at t_k and the
    command issued there) and their metrics. Lengths in m, angles in rad."""

    @property
    def samples(self) -> int: ...
    @property
    def time(self) -> _F64: ...
    @property
    def poses(self) -> _F64:
        """True poses (N, dof)."""
    @property
    def estimates(self) -> _F64:
        """The controller's pose estimates (N, dof; NaN when it keeps none)."""
    @property
    def references(self) -> _F64: ...
    @property
    def tensions(self) -> _F64: ...
    @property
    def unstrained_lengths(self) -> _F64: ...
    @property
    def commands(self) -> _F64:
        """Command values in the drive's unit (N, n)."""
    @property
    def torques(self) -> _F64:
        """Motor torques after their limits (N, n); tension drives: r·T."""
    @property
    def slack(self) -> npt.NDArray[np.bool_]:
        """(N, n): slack at t_k or at any plant step of the period ending there."""
    @property
    def saturated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def fk_missed(self) -> npt.NDArray[np.bool_]: ...
    @property
    def feasible(self) -> npt.NDArray[np.bool_]: ...
    @property
    def safe_stop(self) -> npt.NDArray[np.bool_]: ...
    @property
    def controller_time(self) -> _F64:
        """Wall time of each controller step (s)."""
    @property
    def position_error(self) -> _F64:
        """‖p − p_ref‖ over the translational coordinates (m), (N,)."""
    @property
    def orientation_error(self) -> _F64:
        """Rotation angle between R and R_ref (rad), (N,)."""
    @property
    def position_error_max(self) -> float: ...
    @property
    def position_error_rms(self) -> float: ...
    @property
    def orientation_error_max(self) -> float: ...
    @property
    def tension_max(self) -> float: ...
    @property
    def tension_min(self) -> float: ...
    @property
    def t_min(self) -> _F64: ...
    @property
    def t_max(self) -> _F64: ...
    @property
    def slack_events(self) -> int: ...
    @property
    def infeasible_steps(self) -> int: ...
    @property
    def saturated_steps(self) -> int: ...
    @property
    def fk_misses(self) -> int: ...
    @property
    def controller_time_mean(self) -> float: ...
    @property
    def controller_time_max(self) -> float: ...
    @property
    def control_rate(self) -> float: ...
    @property
    def plant_rate(self) -> float: ...
    @property
    def drive(self) -> str: ...
    def plot(self, path: Optional[Any] = None, **kwargs: Any) -> Any:
        """``cdpr.plot.closed_loop``: pose error, tensions with limits, winch torques."""

def simulate_loop(
    plant: Plant,
    controller: Any,
    reference: Any,
    *,
    control_rate: float = 1000.0,
    plant_rate: Optional[float] = None,
    disturbance: Optional[_ArrayLike] = None,
    start: Optional[_ArrayLike] = None,
) -> ClosedLoopResult:
    """Runs ``controller`` against ``plant`` along ``reference`` (a ``Trajectory``: time,
    poses, velocities, accelerations of the plant's motion; sampled at another rate it is
    interpolated to the control rate by quintic Hermite, so poses, velocities and accelerations
    stay consistent). Zero-order hold; ``control_rate`` divides the plant rate (``plant_rate``
    sets the plant's, which keeps it). The plant and the controller are reset at ``start`` (default: the
    reference's first pose and velocity). ``disturbance``: an external wrench (dof,) or one row
    per control instant (N, dof). ``controller``: an object with ``step(measurement, reference,
    dt)`` returning a ``Command`` (or an (n,) array in the drive's unit) and optionally
    ``reset(pose)`` and ``mode``. One call into Rust with the GIL released between Python
    controller calls."""

# --- Controllers (cdpr.controllers) -----------------------------------------------------------
# Every controller estimates the pose from the measured winch angles (lengths l = l_home − r·α,
# r the drum radii of ``winches`` or the robot's winch radius; ``cable="elastic"``: unstrained
# lengths and the equilibrium FK) with the control loop's warm-started FK, and writes a Command
# in its ``drive`` mode: "tension" (N), "torque" (N·m: r·T plus, with ``winches``, the inertia and
# friction feed-forward J·α̈_ref + b·α̇_ref + τc·tanh(α̇_ref/ω), clipped to the torque limit),
# "position" (the reference's winch angles, with that torque as feed-forward) or "velocity".
# Safety: an FK miss holds the last converged estimate (``fk_converged=False``);
# ``max_fk_misses`` misses in a row latch the safe stop (minimum tensions; position drives hold
# the angles measured at the stop, torque drives command r·t_min) until ``reset``; a non-finite
# command becomes the safe stop. ``step`` allocates nothing in Rust. docs/closed_loop.md.

@final
class ComputedTorque:
    """Computed torque: q̈_cmd = q̈_ref + kd·(q̇_ref − q̇̂) + kp·(q_ref − q̂) (angle errors wrapped),
    the wrench of inverse dynamics at the estimate, and the tensions of ``method`` for it. An
    infeasible wrench is replaced by the feasible one closest to it (``project_wrench`` with the
    weights ``weights``: 1 for force rows, 1/L² for moment rows, L the frame anchors' largest
    distance from their centroid), flagged ``feasible=False, saturated=True``. ``kp`` (1/s²) and
    ``kd`` (1/s): a scalar or one per coordinate. The velocity estimate comes from the measured
    winch rates when the measurement has them, else from second-order backward differences."""

    def __new__(
        cls,
        robot: Robot,
        kp: _ArrayLike,
        kd: _ArrayLike,
        *,
        drive: str = "tension",
        winches: Optional[Winches] = None,
        method: str = "exact",
        model: str = "point",
        cable: str = "rigid",
        home: Optional[_ArrayLike] = None,
        max_fk_misses: Optional[int] = None,
        tol: Optional[float] = None,
        max_iterations: Optional[int] = None,
        max_residual: Optional[float] = None,
    ) -> ComputedTorque: ...
    def step(self, measurement: Measurement, reference: Reference, dt: float) -> Command:
        """One control period (``dt`` in s). Bad input raises ``InvalidInputError`` and changes
        nothing."""
    def reset(self, pose: _ArrayLike) -> None:
        """Forgets the history (velocity, FK misses, the safe stop) and seeds the estimate."""
    @property
    def robot(self) -> Robot: ...
    @property
    def drive(self) -> str: ...
    @property
    def kp(self) -> npt.NDArray[np.float64]: ...
    @property
    def kd(self) -> npt.NDArray[np.float64]: ...
    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """The projection's weights per wrench row."""
    @property
    def estimate(self) -> npt.NDArray[np.float64]:
        """The pose estimate of the last step."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]: ...
    @property
    def wrench(self) -> npt.NDArray[np.float64]:
        """The wrench the control law asked for in the last step."""
    @property
    def fk_misses(self) -> int:
        """FK misses in a row."""
    @property
    def stopped(self) -> bool:
        """The safe stop is latched."""

@final
class JointPID:
    """Per-cable length PID (defaults: ``feedforward="tensions"``, ``anti_windup="clamp"``,
    ``max_fk_misses=None``, i.e. 5, for every controller): e = l − l_ref (l_ref from the reference's inverse kinematics),
    u = kp·e + I + kd·ė (ė from the winch rates when measured), clipped to ±``output_limit`` and
    its change to ±``rate_limit``·dt. Torque and tension drives: u is a tension correction in N
    added to the feed-forward tensions (the reference's planned tensions, else the tension
    distribution of its inverse dynamics; ``feedforward=None``: none), clipped to [t_min, t_max];
    position drives: u is a length correction in m. ``anti_windup``: "clamp" (conditional
    integration), "back_calculation" (tracking time ``tracking_time``, default √(T_i·T_d)) or
    None. Overshoot bound (tested): on a saturating step, the relative overshoot stays within the
    unsaturated loop's plus 2 % of the step."""

    def __new__(
        cls,
        robot: Robot,
        kp: _ArrayLike,
        ki: _ArrayLike,
        kd: _ArrayLike,
        *,
        feedforward: Optional[str] = ...,
        anti_windup: Optional[str] = ...,
        tracking_time: Optional[float] = None,
        output_limit: Optional[_ArrayLike] = None,
        rate_limit: Optional[_ArrayLike] = None,
        drive: str = "torque",
        winches: Optional[Winches] = None,
        method: str = "exact",
        model: str = "point",
        cable: str = "rigid",
        home: Optional[_ArrayLike] = None,
        max_fk_misses: Optional[int] = None,
        tol: Optional[float] = None,
        max_iterations: Optional[int] = None,
        max_residual: Optional[float] = None,
    ) -> JointPID: ...
    def step(self, measurement: Measurement, reference: Reference, dt: float) -> Command: ...
    def reset(self, pose: _ArrayLike) -> None:
        """Forgets the history (integrators included) and seeds the estimate."""
    @property
    def robot(self) -> Robot: ...
    @property
    def drive(self) -> str: ...
    @property
    def anti_windup(self) -> Optional[str]: ...
    @property
    def integral(self) -> npt.NDArray[np.float64]: ...
    @property
    def error(self) -> npt.NDArray[np.float64]:
        """The length errors e = l − l_ref of the last step (m)."""
    @property
    def estimate(self) -> npt.NDArray[np.float64]: ...
    @property
    def fk_misses(self) -> int: ...
    @property
    def stopped(self) -> bool: ...

@final
class Impedance:
    """Task-space impedance: w = required_wrench(q̂, q̇̂, q̈_ref) + K·(q_ref − q̂) + D·(q̇_ref − q̇̂),
    with the exact tensions nearest ``pretension`` (the internal-force level, from the null space
    of the structure matrix); realised at the estimate, so the platform's stiffness is K (rigid
    cables; elastic cables: K in series with theirs, docs/closed_loop.md).
    ``stiffness`` and ``damping``: a scalar, a diagonal (dof,) or a (dof, dof) matrix."""

    def __new__(
        cls,
        robot: Robot,
        stiffness: _ArrayLike,
        damping: _ArrayLike,
        *,
        pretension: Optional[_ArrayLike] = None,
        drive: str = "tension",
        winches: Optional[Winches] = None,
        method: str = "exact",
        model: str = "point",
        cable: str = "rigid",
        home: Optional[_ArrayLike] = None,
        max_fk_misses: Optional[int] = None,
        tol: Optional[float] = None,
        max_iterations: Optional[int] = None,
        max_residual: Optional[float] = None,
    ) -> Impedance: ...
    def step(self, measurement: Measurement, reference: Reference, dt: float) -> Command: ...
    def reset(self, pose: _ArrayLike) -> None: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def drive(self) -> str: ...
    @property
    def stiffness(self) -> npt.NDArray[np.float64]: ...
    @property
    def damping(self) -> npt.NDArray[np.float64]: ...
    @property
    def pretension(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def estimate(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocity(self) -> npt.NDArray[np.float64]: ...
    @property
    def wrench(self) -> npt.NDArray[np.float64]: ...
    @property
    def fk_misses(self) -> int: ...
    @property
    def stopped(self) -> bool: ...

@final
class WrenchProjection:
    """The outcome of ``project_wrench``."""

    @property
    def tensions(self) -> npt.NDArray[np.float64]: ...
    @property
    def wrench(self) -> npt.NDArray[np.float64]:
        """A·t: the feasible wrench closest to the one asked for (unique)."""
    @property
    def residual(self) -> float:
        """√(Σ weights·(A·t − w)²)."""
    @property
    def converged(self) -> bool:
        """The optimality (KKT) conditions hold."""
    @property
    def iterations(self) -> int: ...

def project_wrench(
    structure: _ArrayLike,
    wrench: _ArrayLike,
    t_min: _ArrayLike,
    t_max: _ArrayLike,
    *,
    weights: Optional[_ArrayLike] = None,
    start: Optional[_ArrayLike] = None,
) -> WrenchProjection:
    """Bounded weighted least squares: the tensions t in [t_min, t_max] minimising
    Σ weights·(A·t − w)² (``structure`` A: (m, n), m ≤ 6), by a primal active-set method with at
    most 4·n + 20 iterations; ties (n > m) broken towards ``start`` (default: the bounds'
    middle) by a 1e-12 relative regularisation."""

def _time_controller_step(
    controller: Any,
    measurement: Measurement,
    reference: Reference,
    dt: float,
    start: _ArrayLike,
    *,
    samples: int = 20000,
) -> npt.NDArray[np.float64]:
    """Nanoseconds of each of ``samples`` Rust calls of ``reset(start)`` then ``step`` on a
    ``cdpr.controllers`` controller (benchmarks only)."""
