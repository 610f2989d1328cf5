"""Calibration of the 8-cable 6-DoF example (frame anchors and offsets free, every pose
unknown) against SciPy's least_squares with a sparse Jacobian pattern on the same problem
(tests/calibration_reference.py). Off by default: `pytest tests/bench --benchmark-enable`."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest

import cdpr

sys.path.insert(0, str(Path(__file__).parent.parent))
sys.path.insert(0, str(Path(__file__).parents[2] / "examples" / "calibration"))
from calibration_reference import Problem  # noqa: E402
from simulate_samples import GAUGE, as_built  # noqa: E402

FIXED = [f"frame_anchors[{i}].{'xyz'[a]}" for i, a in GAUGE]


def problem(k: int):
    rng = np.random.default_rng(k)
    nominal = cdpr.presets.example_6dof()
    truth = as_built(nominal, rng)
    poses = np.column_stack(
        [rng.uniform(-3, 3, k), rng.uniform(-2.5, 2.5, k), rng.uniform(0.8, 2.5, k), rng.uniform(-0.15, 0.15, (k, 3))]
    )
    readings = truth.cable_lengths(poses) + rng.uniform(-0.005, 0.005, 8) + rng.normal(0, 2e-4, (k, 8))
    return nominal, readings


@pytest.mark.parametrize("k", [40, 1000])
def test_calibrate_against_scipy(benchmark, k):
    nominal, readings = problem(k)
    cal = benchmark(cdpr.calibrate, nominal, readings, fixed=FIXED)
    assert cal.converged
    if benchmark.disabled:
        # The normal run checks the cost against SciPy on the small problem only (SciPy takes
        # minutes on K = 1000); speed is asserted only with --benchmark-enable.
        if k > 40:
            return
        ours = None
    else:
        ours = benchmark.stats.stats.median
    reference = Problem(nominal, readings, cal.parameters)
    start = np.array([nominal.forward_kinematics(m).pose for m in readings])
    began = time.perf_counter()
    fit = reference.solve(reference.start(cal.nominal, start))
    scipy_time = time.perf_counter() - began
    assert cal.cost <= 2 * fit.cost * (1 + 1e-9)
    if ours is not None:
        benchmark.extra_info.update(
            {"scipy_seconds": scipy_time, "speed_up": scipy_time / ours, "cost": cal.cost, "scipy_cost": 2 * fit.cost}
        )
        assert scipy_time / ours >= 50, (scipy_time, ours)
