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
        tensions = robot.tensions(traj.poses, model="pulley", velocity=traj.velocities,
                                  acceleration=traj.accelerations).tensions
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


@pytest.mark.parametrize("method", ["exact", "closed_form", "improved_closed_form", "centroid"])
def test_batch_tensions_match_single_calls(method):
    robot = cdpr.presets.seed_spatial("reflective", motion="3R3T")  # 8 cables, 6 rows: n − m = 2
    traj = cdpr.trajectory.circle(robot.home, 0.15, rate=20.0)
    batch = robot.tensions(traj.poses, model="pulley", method=method, velocity=traj.velocities,
                           acceleration=traj.accelerations)
    assert batch.tensions.shape == (len(traj.time), 8) and batch.feasible.all()
    for k in (0, 57, 200):
        single = robot.tensions(traj.poses[k], model="pulley", method=method, velocity=traj.velocities[k],
                                acceleration=traj.accelerations[k])
        np.testing.assert_allclose(batch.tensions[k], single.tensions, rtol=0, atol=1e-12)
        a = robot.structure_matrix(traj.poses[k], model="pulley")
        w = robot.inverse_dynamics(traj.poses[k], velocity=traj.velocities[k], acceleration=traj.accelerations[k])
        np.testing.assert_allclose(a @ batch.tensions[k], w, atol=1e-9)


def test_centroid_tensions_are_continuous_along_the_circle():
    """Continuous tensions: the largest step between samples halves when the rate doubles
    (a jump would stay the same size)."""
    robot = cdpr.presets.seed_spatial("reflective", motion="3R3T")
    steps = []
    for rate in (200.0, 400.0, 800.0):
        traj = cdpr.trajectory.circle(robot.home, 0.15, rate=rate)
        t = robot.tensions(traj.poses, method="centroid", velocity=traj.velocities,
                           acceleration=traj.accelerations).tensions
        steps.append(np.abs(np.diff(t, axis=0)).max())
    assert 1.8 < steps[0] / steps[1] < 2.2 and 1.8 < steps[1] / steps[2] < 2.2, steps


def test_batch_tensions_report_the_first_infeasible_sample():
    robot = cdpr.presets.seed_planar()
    poses = np.array([[0.0, 0.3], [0.0, 0.8], [0.0, 0.2]])
    with pytest.raises(cdpr.InfeasibleError, match="sample 1 of 3"):
        robot.tensions(poses)
    result = robot.tensions(poses, check=False)
    np.testing.assert_array_equal(result.feasible, [True, False, True])
    with pytest.raises(ValueError, match=r"velocity: expected shape \(3, 2\)"):
        robot.tensions(poses, velocity=np.zeros((2, 2)))
