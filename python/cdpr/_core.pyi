"""Type stubs of the Rust extension ``cdpr._core`` (use the ``cdpr`` package API instead)."""

from typing import Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class GeometryError(ValueError): ...
class ConvergenceError(RuntimeError): ...
class InfeasibleError(ValueError): ...

F64 = npt.NDArray[np.float64]

def distribute_tensions(
    a: F64, w: F64, t_min: F64, t_max: F64, method: str, reference: Optional[F64] = None
) -> Tuple[F64, bool, str, int, float]: ...
def sample_path(
    shape: str, size: float, centre: Sequence[float], plane: str, duration: float, rate: float
) -> Tuple[F64, F64, F64, F64]: ...
def path_distance(shape: str, size: float, centre: Sequence[float], plane: str, points: F64) -> F64: ...

class RobotCore:
    def __init__(
        self,
        motion: str,
        frame_anchors: F64,
        platform_anchors: F64,
        *,
        mass: float,
        inertia: F64,
        gravity: float,
        t_min: Sequence[float],
        t_max: Sequence[float],
        winch_radius: Optional[float] = None,
        frame_kind: Optional[str] = None,
        frame_radius: Optional[Sequence[float]] = None,
        frame_sense: Optional[Sequence[str]] = None,
        frame_axis: Optional[F64] = None,
        platform_kind: Optional[str] = None,
        platform_radius: Optional[Sequence[float]] = None,
        platform_sense: Optional[Sequence[str]] = None,
        platform_axis: Optional[F64] = None,
        platform_end_angle: Optional[Sequence[float]] = None,
    ) -> None: ...
    @property
    def motion(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def n_cables(self) -> int: ...
    @property
    def has_pulleys(self) -> bool: ...
    def lengths(self, pose: F64, model: str) -> F64: ...
    def lengths_batch(self, poses: F64, model: str) -> F64: ...
    def inverse_kinematics(self, pose: F64, model: str) -> dict[str, F64]: ...
    def structure_matrix(self, pose: F64, model: str) -> F64: ...
    def structure_matrix_batch(self, poses: F64, model: str) -> F64: ...
    def actuator_angles(self, poses: F64, home: F64, model: str) -> F64: ...
    def forward_kinematics(
        self, lengths: F64, model: str, guess: Optional[F64], tol: float, max_iterations: int
    ) -> Tuple[F64, bool, int, float]: ...
    def forward_kinematics_batch(
        self, lengths: F64, model: str, guess: Optional[F64], tol: float, max_iterations: int
    ) -> Tuple[F64, npt.NDArray[np.bool_], npt.NDArray[np.uint64], F64]: ...
    def track(
        self,
        desired: F64,
        home: F64,
        controller_model: str,
        path: Optional[Tuple[str, float, Sequence[float], str]],
        tol: float,
        max_iterations: int,
    ) -> dict[str, np.ndarray]: ...
    def static_wrench(self, external: Optional[F64] = None) -> F64: ...
    def required_wrench(self, pose: F64, velocity: F64, acceleration: F64, external: Optional[F64] = None) -> F64: ...
    def tensions_for_wrench(self, pose: F64, model: str, wrench: F64, method: str) -> Tuple[F64, bool, str, int, float]: ...
    def wrench_feasible(self, poses: F64, model: str, external: Optional[F64] = None) -> npt.NDArray[np.bool_]: ...
    def simulate(
        self,
        q0: F64,
        v0: F64,
        time: F64,
        tensions: F64,
        model: str,
        external: Optional[F64],
        substeps: int,
    ) -> Tuple[F64, F64]: ...
    def tensions_batch(
        self,
        poses: F64,
        velocities: Optional[F64],
        accelerations: Optional[F64],
        external: Optional[F64],
        model: str,
        method: str,
    ) -> Tuple[F64, npt.NDArray[np.bool_], npt.NDArray[np.uint64], F64]: ...
