"""Time-optimal planning on the 6-DoF, 8-cable example through its bounds-active pose, 1000 grid
points: cdpr.plan against toppra 0.6.10 (SecondOrderConstraint with the zonotope
H-representation, seidel solver; tests/test_plan.py) on the same path and grid, in one run.
Off by default: ``python -m pytest tests/bench/test_bench_plan.py --benchmark-enable``."""

import sys
from pathlib import Path

import numpy as np
import pytest

import cdpr

sys.path.insert(0, str(Path(__file__).parent.parent))
pytest.importorskip("toppra")
from test_plan import toppra_duration  # noqa: E402

ROBOT = cdpr.presets.example_6dof()
HOME = np.array(ROBOT.home)
ACTIVE = np.array(cdpr._core._EXAMPLE_6DOF_BOUNDS_ACTIVE)
WAYPOINTS = np.array([HOME, ACTIVE, [0.2, -0.3, 1.6, -0.1, 0.1, 0.2]])
GRID = 1000
_DURATIONS = {}


@pytest.mark.benchmark(group="plan-6dof-8cables-1000")
def test_cdpr_plan(benchmark):
    plan = benchmark(cdpr.plan, ROBOT, WAYPOINTS, grid=GRID)
    _DURATIONS["cdpr"] = plan.duration
    traj = plan.sample(1000)  # every sample verified
    assert traj.duration == traj.plan.duration >= plan.duration


@pytest.mark.benchmark(group="plan-6dof-8cables-1000")
def test_toppra_same_path_and_grid(benchmark):
    plan = cdpr.plan(ROBOT, WAYPOINTS, grid=GRID)
    reference = benchmark.pedantic(toppra_duration, args=(ROBOT, plan, plan.grid), rounds=1, iterations=1)
    assert plan.duration == pytest.approx(reference, rel=1e-3) or plan.duration < reference
