"""Type stubs of the Rust extension ``cdpr._core`` (use the ``cdpr`` package API instead)."""

from typing import Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class GeometryError(ValueError): ...
class ConvergenceError(RuntimeError): ...
class InfeasibleError(ValueError): ...

F64 = npt.NDArray[np.float64]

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
