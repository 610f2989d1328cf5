"""Inverse and forward dynamics from Python."""

import math

import numpy as np
import pytest

import cdpr


def test_static_wrench_is_minus_gravity():
    robot = cdpr.presets.seed_planar()
    np.testing.assert_allclose(robot.inverse_dynamics(robot.home), [0.0, 0.112 * 9.81], atol=1e-15)
    np.testing.assert_allclose(robot.inverse_dynamics(robot.home, wrench=[0.5, -0.2]),
                               [-0.5, 0.112 * 9.81 + 0.2], atol=1e-15)
    spatial = cdpr.presets.seed_spatial()
    np.testing.assert_allclose(spatial.inverse_dynamics(spatial.home), [0, 0, 0.248 * 9.81, 0], atol=1e-15)


def test_inverse_dynamics_by_hand():
    # 1R3T: w = [m(p̈ − g); I_zz φ̈] for a rotation about z only.
    robot = cdpr.presets.seed_spatial()
    w = robot.inverse_dynamics([0.01, 0.0, 0.3, 0.2], velocity=[0.1, 0.2, 0.0, 0.7],
                               acceleration=[1.0, -2.0, 0.5, 3.0])
    m, izz = robot.mass, robot.inertia[2, 2]
    np.testing.assert_allclose(w, [m * 1.0, m * -2.0, m * (0.5 + 9.81), izz * 3.0], atol=1e-14)


@pytest.mark.parametrize("preset, size", [("planar", 0.100), ("spatial", 0.150)])
@pytest.mark.parametrize("design", ["conventional", "reflective"])
def test_inverse_dynamics_tensions_reproduce_the_circle(preset, size, design):
    robot = getattr(cdpr.presets, f"seed_{preset}")(design)
    rate_errors = []
    for rate in (100.0, 200.0):
        traj = cdpr.trajectory.circle(robot.home, size, rate=rate)
        tensions = np.array([
            robot.tensions(q, model="pulley", velocity=v, acceleration=a).tensions
            for q, v, a in zip(traj.poses, traj.velocities, traj.accelerations)
        ])
        sim = robot.simulate(traj.poses[0], traj.velocities[0], traj.time, tensions, model="pulley")
        error = np.abs(sim.poses - traj.poses).max()
        rate_errors.append(error)
        assert error < 1e-6, (rate, error)
        np.testing.assert_allclose(sim.velocities, traj.velocities, atol=1e-5)
    # Linear interpolation of the tensions: second order in the sample step.
    assert 3.5 < rate_errors[0] / rate_errors[1] < 4.5


def test_free_fall():
    robot = cdpr.presets.seed_spatial()
    time = np.linspace(0.0, 0.5, 51)
    sim = robot.simulate(robot.home, [0.1, 0, 0, 0], time, np.zeros((51, 8)))
    np.testing.assert_allclose(sim.poses[:, 2], 0.3 - 0.5 * 9.81 * time**2, atol=1e-12)
    np.testing.assert_allclose(sim.poses[:, 0], 0.1 * time, atol=1e-12)


def test_simulate_bad_input():
    robot = cdpr.presets.seed_planar()
    time = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match=r"tensions: expected shape \(11, 2\)"):
        robot.simulate(robot.home, [0, 0], time, np.zeros((10, 2)))
    with pytest.raises(ValueError, match="substeps"):
        robot.simulate(robot.home, [0, 0], time, np.zeros((11, 2)), substeps=0)
    with pytest.raises(ValueError, match="time"):
        robot.simulate(robot.home, [0, 0], time[::-1], np.zeros((11, 2)))
    with pytest.raises(ValueError, match="pull"):
        robot.simulate(robot.home, [0, 0], time, -np.ones((11, 2)))
    with pytest.raises(ValueError, match=r"velocity: expected shape \(2,\)"):
        robot.simulate(robot.home, [0, 0, 0], time, np.zeros((11, 2)))


def test_dynamic_tensions_infeasible_when_accelerating_too_hard():
    robot = cdpr.presets.seed_planar()
    with pytest.raises(cdpr.InfeasibleError):
        robot.tensions(robot.home, acceleration=[0.0, -20.0])  # faster than free fall: cables cannot push
    assert math.isfinite(robot.tensions(robot.home, acceleration=[0.0, -5.0]).tensions.sum())
