"""pytest-benchmark: the closed loop of the 8-cable 6-DoF example with elastic cables (10 s at
1 kHz control, 10 kHz plant: 10⁵ plant steps) from Python, and the same loop written with
NumPy/SciPy (the peer step `cdpr.bench.NumpyStep`, FK by least_squares and tensions by quadprog,
plus an RK4 plant in NumPy) over a shorter run, per simulated second. The normal run executes
each once, untimed; `python -m pytest tests/bench --benchmark-enable` times them, and then the
second also checks that the NumPy/SciPy loop takes at least 100 times as long per 10 s simulated."""

import numpy as np
import pytest

import cdpr
from cdpr import bench

EA, RADIUS, INERTIA = 2e5, 0.03, 1e-2
GAINS = (400.0, 40.0)
# Median seconds of the timed runs in this session, by loop.
MEDIANS = {}


def robot():
    d = cdpr.presets.example_6dof().to_dict()
    d["cables"] = {"axial_stiffness": EA}
    return cdpr.Robot.from_dict(d)


def reference(duration):
    r = robot()
    return cdpr.trajectory.circle(r.home, 0.2, duration=duration, rate=1000.0)


def rust_loop(duration):
    r = robot()
    winches = cdpr.Winches(RADIUS, INERTIA)
    plant = cdpr.Plant(r, cable="elastic", winches=winches, drive="torque")
    controller = cdpr.controllers.ComputedTorque(r, [GAINS[0]] * 6, [GAINS[1]] * 6, drive="torque", winches=winches,
                                                 cable="elastic")
    return cdpr.simulate_loop(plant, controller, reference(duration))


class NumpyLoop:
    """The loop in NumPy/SciPy, for timing: the peer step (point-model FK of the lengths the
    winches paid out, stretched by the static tensions, and tensions by quadprog) commanding
    torques r·t, and an RK4 elastic plant (point model, 3R3T, centre of mass at the origin)."""

    def __init__(self):
        self.robot = robot()
        self.step = bench.NumpyStep(self.robot)
        self.m = self.robot.mass
        self.inertia = np.asarray(self.robot.inertia)

    def lengths(self, q):
        rotation = self.step._rotation(q[3:])
        d = self.step.a - (q[:3] + self.step.b @ rotation.T)
        return np.linalg.norm(d, axis=1), d, rotation

    def rhs(self, y, tau, l00):
        q, v, alpha, alphad = y[:6], y[6:12], y[12:20], y[20:]
        length, d, rotation = self.lengths(q)
        u = d / length[:, None]
        l0 = l00 - RADIUS * alpha
        t = np.maximum(0.0, EA * (length - l0) / l0)
        arm = self.step.b @ rotation.T
        force = (t[:, None] * u).sum(0) + np.array([0.0, 0.0, -self.m * 9.81])
        torque = np.cross(arm, t[:, None] * u).sum(0)
        phi = q[3:]
        (sy, cy), (sz, cz) = (np.sin(phi[1]), np.cos(phi[1])), (np.sin(phi[2]), np.cos(phi[2]))
        e = np.array([[cz * cy, -sz, 0.0], [sz * cy, cz, 0.0], [-sy, 0.0, 1.0]])
        omega = e @ v[3:]
        iw = rotation @ self.inertia @ rotation.T
        # E·φ̈ + Ė·φ̇ = ω̇; the Ė term is dropped for this timing reference (small rates).
        omega_dot = np.linalg.solve(iw, torque - np.cross(omega, iw @ omega))
        acc = np.concatenate([force / self.m, np.linalg.solve(e, omega_dot)])
        return np.concatenate([v, acc, alphad, (tau - RADIUS * t) / INERTIA])

    def run(self, duration):
        traj = reference(duration)
        q0 = traj.poses[0]
        length, _, _ = self.lengths(q0)
        static = self.robot.tensions(q0).tensions
        l0 = length * EA / (EA + static)
        l00 = l0.copy()
        y = np.concatenate([q0, np.zeros(6), np.zeros(8), np.zeros(8)])
        h = 1e-4
        for k in range(len(traj.time)):
            q = y[:6]
            measured = l00 - RADIUS * y[12:20]
            pose, tensions, _ = self.step.step(measured * (1 + static / EA), q, traj.poses[k])
            tau = RADIUS * tensions
            for _ in range(10):
                k1 = self.rhs(y, tau, l00)
                k2 = self.rhs(y + 0.5 * h * k1, tau, l00)
                k3 = self.rhs(y + 0.5 * h * k2, tau, l00)
                k4 = self.rhs(y + h * k3, tau, l00)
                y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return y


def test_simulate_loop_10s_elastic_8_cables(benchmark):
    benchmark.group = "closed loop, 10 s at 1 kHz / 10 kHz, 8 cables, elastic"
    result = benchmark.pedantic(rust_loop, args=(10.0,), rounds=3, iterations=1)
    assert result.samples == 10_001 and result.fk_misses == 0
    assert result.position_error_max < 1e-3 and result.slack_events == 0
    if not benchmark.disabled:
        MEDIANS["rust"] = benchmark.stats.stats.median
        print(f"\nsimulate_loop, 10 s: {MEDIANS['rust'] * 1e3:.0f} ms")


def test_numpy_scipy_loop_per_simulated_second(benchmark):
    pytest.importorskip("scipy")
    pytest.importorskip("quadprog")
    benchmark.group = "closed loop, 10 s at 1 kHz / 10 kHz, 8 cables, elastic"
    loop = NumpyLoop()
    # 0.05 s of the loop; the time per simulated second is 20× the measurement.
    y = benchmark.pedantic(loop.run, args=(0.05,), rounds=1, iterations=1)
    assert np.all(np.isfinite(y))
    if not benchmark.disabled and "rust" in MEDIANS:
        numpy_10s = benchmark.stats.stats.median * 200.0
        ratio = numpy_10s / MEDIANS["rust"]
        benchmark.extra_info["numpy_over_rust"] = ratio
        print(f"\nNumPy/SciPy loop: {numpy_10s:.0f} s per 10 s simulated, {ratio:.0f}x the Rust loop")
        assert ratio >= 100.0
