"""pytest-benchmark: one ComputedTorque step from Python, the hard case (6-DoF, 8 cables, tension
bounds active at the pose, FK from 1 mm away: the estimate is reset there before each step,
exact sensors), side by side with the same reset-and-step timed in Rust in the same run
(``cdpr._core._time_controller_step``). The normal run executes each once, untimed;
``python -m pytest tests/bench --benchmark-enable`` times them, and then also checks that the
Python call costs at most 1.3 times the Rust one."""

import numpy as np

import cdpr
from cdpr._core import _EXAMPLE_6DOF_BOUNDS_ACTIVE, _time_controller_step
from cdpr.controllers import ComputedTorque


def hard_case():
    robot = cdpr.presets.example_6dof()
    q = np.array(_EXAMPLE_6DOF_BOUNDS_ACTIVE)
    r = robot.winch_radius
    angles = -(robot.cable_lengths(q) - robot.cable_lengths(robot.home)) / r
    measurement = cdpr.Measurement(angles, rates=np.zeros(8))
    reference = cdpr.Reference(q)
    return robot, q, measurement, reference


def test_computed_torque_step(benchmark):
    robot, q, measurement, reference = hard_case()
    controller = ComputedTorque(robot, 400.0, 40.0)
    start = q + 1e-3

    def step():
        controller.reset(start)
        return controller.step(measurement, reference, 1e-3)

    benchmark.group = "controller_step"
    command = benchmark(step)
    assert command.fk_converged and command.feasible
    np.testing.assert_allclose(controller.estimate, q, atol=1e-9)
    # The same calls in Rust, now.
    rust = _time_controller_step(controller, measurement, reference, 1e-3, start, samples=20000)
    rust_median = float(np.median(rust)) * 1e-9
    benchmark.extra_info["rust_median_s"] = rust_median
    if not benchmark.disabled:
        python_median = benchmark.stats.stats.median
        benchmark.extra_info["python_over_rust"] = python_median / rust_median
        print(f"\nComputedTorque step: Python {python_median * 1e6:.2f} µs, Rust {rust_median * 1e6:.2f} µs, "
              f"ratio {python_median / rust_median:.2f}")
        assert python_median <= 1.3 * rust_median
