"""Control-loop benchmark: every single call and the fused loop step, timed call by call in
Rust, from Python, and (for the loop step) as a straightforward NumPy/SciPy step, in one run.

``python -m cdpr bench`` prints the table. The NumPy/SciPy reference needs ``scipy`` and
``quadprog`` (``pip install 'cdpr[bench]'``).
"""

from __future__ import annotations

import threading
import math
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core, presets
from ..errors import InvalidInputError
from ..robot import Robot

_SPATIAL = _core.Motion("3R3T")

CALLS = ("cable_lengths", "structure_matrix", "forward_kinematics", "tensions", "distribute_tensions", "loop_step")


def robots() -> List[Tuple[str, Robot, np.ndarray]]:
    """The benchmark robots with a target pose near home."""
    planar, spatial, six = presets.seed_planar(), presets.seed_spatial(), presets.example_6dof()
    return [
        ("seed_planar", planar, np.array([0.03, 0.28])),
        ("seed_spatial", spatial, np.array([0.03, -0.02, 0.31, 0.1])),
        ("example_6dof", six, np.array([0.3, -0.2, 1.6, 0.02, -0.03, 0.05])),
        # The hard case: a tilted pose where the exact method's bounds are active (2 cables at t_min).
        ("example_6dof_bounds_active", six, np.array(_core._EXAMPLE_6DOF_BOUNDS_ACTIVE)),
    ]


def _timer_overhead(samples: int = 20000) -> float:
    clock = time.perf_counter_ns
    laps = np.empty(samples)
    for k in range(samples):
        start = clock()
        laps[k] = clock() - start
    return float(np.median(laps))


def time_python(call: Callable[[], object], samples: int, overhead: float) -> np.ndarray:
    """Nanoseconds of each of ``samples`` calls, timed one by one (the clock's cost subtracted)."""
    clock = time.perf_counter_ns
    for _ in range(samples // 10 + 1):
        call()
    laps = np.empty(samples)
    for k in range(samples):
        start = clock()
        call()
        laps[k] = clock() - start
    return np.maximum(laps - overhead, 0.0)


def python_calls(robot: Robot, q: np.ndarray, guess: np.ndarray, model: str = "point",
                 method: str = "exact") -> Dict[str, Callable[[], object]]:
    """The Python calls, with ``out=`` buffers so that no step allocates its results."""
    lengths = robot.cable_lengths(q, model=model)
    a = robot.structure_matrix(q, model=model)
    w = robot.inverse_dynamics(q)
    t_min, t_max = robot.tension_limits
    buf_l, buf_a = np.empty(robot.n_cables), np.empty((robot.dof, robot.n_cables))
    buf_q, buf_t = np.empty(robot.dof), np.empty(robot.n_cables)
    loop = robot.control_loop(model=model, method=method, start=guess, home=robot.home)

    def step():
        loop.reset(guess)
        return loop.step(lengths, q)

    return {
        "cable_lengths": lambda: robot.cable_lengths(q, model, out=buf_l),
        "structure_matrix": lambda: robot.structure_matrix(q, model, out=buf_a),
        "forward_kinematics": lambda: robot.forward_kinematics(lengths, model, guess, out=buf_q),
        "tensions": lambda: robot.tensions(q, model=model, method=method, check=False, out=buf_t),
        "distribute_tensions": lambda: _core.distribute_tensions(a, w, t_min, t_max, method=method),
        "loop_step": step,
    }


class NumpyStep:
    """The same loop step written plainly with NumPy and SciPy (point model): FK by
    ``scipy.optimize.least_squares`` with the analytic Jacobian, NumPy IK and structure matrix,
    and minimum-norm tensions within the limits by ``quadprog``."""

    def __init__(self, robot: Robot):
        from scipy.optimize import least_squares  # noqa: F401 (checked here, used in step)
        import quadprog  # noqa: F401

        self.robot = robot
        self.motion = robot.motion
        self.coords = list(_core.Motion(robot.motion).coordinates)
        width = 2 if robot.is_planar else 3
        self.a = np.zeros((robot.n_cables, 3))
        self.a[:, :width] = robot.frame_anchors
        self.b = np.zeros((robot.n_cables, 3))
        self.b[:, :width] = robot.platform_anchors
        self.t_min, self.t_max = (np.asarray(x, dtype=float) for x in robot.tension_limits)
        self.wrench = robot.inverse_dynamics(robot.home)

    def _full(self, q):
        full = np.zeros(6)
        full[self.coords] = q
        return full

    @staticmethod
    def _rotation(angles):
        """R = Rz·Ry·Rx of (φx, φy, φz), the core's."""
        return _SPATIAL.rotation(np.concatenate([np.zeros(3), angles]))

    def ik(self, q):
        """Lengths, unit vectors and the columns' moment arms at ``q``."""
        full = self._full(q)
        rb = self.b @ self._rotation(full[3:]).T
        d = self.a - (full[:3] + rb)
        lengths = np.linalg.norm(d, axis=1)
        return lengths, d / lengths[:, None], rb

    def structure(self, q):
        _, u, rb = self.ik(q)
        return np.vstack([u.T, np.cross(rb, u).T])[self.coords]

    def _jacobian(self, q):
        full = self._full(q)
        _, u, rb = self.ik(q)
        moment = np.cross(rb, u)
        (sy, cy), (sz, cz) = (np.sin(full[4]), np.cos(full[4])), (np.sin(full[5]), np.cos(full[5]))
        rates = np.array([[cz * cy, -sz, 0.0], [sz * cy, cz, 0.0], [-sy, 0.0, 1.0]])
        jac = -np.hstack([u, moment @ rates])
        return jac[:, self.coords]

    def fk(self, lengths, guess):
        from scipy.optimize import least_squares

        result = least_squares(lambda q: self.ik(q)[0] - lengths, guess, jac=self._jacobian,
                               method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
        return result.x

    def tensions(self, q):
        import quadprog

        a = self.structure(q)
        n = a.shape[1]
        constraints = np.hstack([a.T, np.eye(n), -np.eye(n)])
        bounds = np.concatenate([self.wrench, self.t_min, -self.t_max])
        return quadprog.solve_qp(np.eye(n), np.zeros(n), constraints, bounds, meq=a.shape[0])[0]

    def step(self, measured, target, guess):
        pose = self.fk(measured, guess)
        tensions = self.tensions(target)
        lengths, _, _ = self.ik(target)
        return pose, tensions, lengths


@dataclass
class Row:
    robot: str
    call: str
    rust: np.ndarray
    python: np.ndarray
    numpy: Optional[np.ndarray] = None


def measure(samples: int = 20000, *, numpy_samples: int = 300, model: str = "point",
            progress: Optional[Callable[[int, int], None]] = None) -> List[Row]:
    """Times every call on every benchmark robot: Rust, Python, and the NumPy/SciPy step."""
    overhead = _timer_overhead()
    try:
        import quadprog  # noqa: F401
        import scipy  # noqa: F401
        have_reference = True
    except ImportError:
        have_reference = False
    rows = []
    todo = robots()
    for k, (name, robot, q) in enumerate(todo):
        guess = q + 1e-3
        calls = python_calls(robot, q, guess, model)
        for call in CALLS:
            rust = _core._time_rust(robot, call, q, guess, model=model, samples=samples)
            python = time_python(calls[call], samples, overhead)
            rows.append(Row(name, call, rust, python))
        if have_reference and model == "point":
            reference = NumpyStep(robot)
            lengths = robot.cable_lengths(q)
            rows[-1].numpy = time_python(lambda: reference.step(lengths, q, guess), numpy_samples, overhead)
        if progress:
            progress(k + 1, len(todo))
    return rows


def two_loops(rate: float = 2000.0, duration: float = 1.0) -> List[Dict[str, float]]:
    """Two threads, each with its own ``ControlLoop`` on the 6-DoF robot, each stepping at
    ``rate`` Hz against a deadline. Reports, per thread, the steps done, the deadlines missed
    and the step's p50/p99 in µs."""
    if not (math.isfinite(rate) and 1.0 <= rate <= 1e6):
        raise InvalidInputError(f"rate: must be between 1 and 1e6 Hz, got {rate!r}")
    if not (math.isfinite(duration) and 0 < duration <= 3600):
        raise InvalidInputError(f"duration: must be between 0 and 3600 s, got {duration!r}")
    robot = presets.example_6dof()
    q = np.array([0.3, -0.2, 1.6, 0.02, -0.03, 0.05])
    lengths = robot.cable_lengths(q)
    results: List[Dict[str, float]] = [{}, {}]

    def run(slot: int) -> None:
        loop = robot.control_loop(start=q + 1e-3)
        period = 1.0 / rate
        laps, missed = [], 0
        start = time.perf_counter()
        deadline = start
        while deadline - start < duration:
            deadline += period
            t0 = time.perf_counter_ns()
            loop.step(lengths, q)
            laps.append(time.perf_counter_ns() - t0)
            remaining = deadline - time.perf_counter()
            if remaining < 0:
                missed += 1
            else:
                time.sleep(remaining)
        laps_array = np.array(laps, dtype=float)
        results[slot] = {"steps": len(laps), "missed": missed, "p50_us": float(np.median(laps_array)) / 1e3,
                         "p99_us": float(np.percentile(laps_array, 99)) / 1e3}

    threads = [threading.Thread(target=run, args=(slot,)) for slot in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return results


def _us(values: Optional[np.ndarray], q: float) -> float:
    return float("nan") if values is None else float(np.percentile(values, q)) / 1e3


def format_bench(rows: Sequence[Row]) -> str:
    """One line per (robot, call): p50 and p99 in µs of Rust, Python and NumPy/SciPy, and the
    ratios; the robot column is as wide as its longest name."""
    width = max([len("robot")] + [len(row.robot) for row in rows])
    header = (f"{'robot':<{width}} {'call':<20} {'Rust p50':>9} {'p99':>7} {'Python p50':>11} {'p99':>7} "
              f"{'Py−Rust':>8} {'Py/Rust':>8} {'NumPy p50':>10} {'NumPy/Py':>9}")
    lines = [header, "-" * len(header)]
    for row in rows:
        rust50, rust99, py50, py99 = _us(row.rust, 50), _us(row.rust, 99), _us(row.python, 50), _us(row.python, 99)
        numpy50 = _us(row.numpy, 50)
        reference = f"{numpy50:10.1f} {numpy50 / py50:8.0f}×" if row.numpy is not None else f"{'':10} {'':9}"
        lines.append(f"{row.robot:<{width}} {row.call:<20} {rust50:9.3f} {rust99:7.3f} {py50:11.3f} {py99:7.3f} "
                     f"{py50 - rust50:8.3f} {py50 / rust50:7.2f}× {reference}")
    return "\n".join(lines)
