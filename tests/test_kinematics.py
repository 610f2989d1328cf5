"""Point-model kinematics from Python: hand-derived values and finite differences (forward
kinematics: test_forward_kinematics.py)."""

import math

import numpy as np

import cdpr
from conftest import POSITION_DIMS, make_robot, n_cables_for, random_pose


def test_hand_derived_planar_lengths_and_directions():
    robot = cdpr.Robot("2T", [(0.0, 1.0), (1.0, 0.0)], [(0.1, 0.0), (0.0, 0.0)])
    ik = robot.inverse_kinematics([0.2, 0.6])
    np.testing.assert_allclose(ik.lengths, [0.5, math.sqrt(0.64 + 0.36)], rtol=0, atol=1e-15)
    np.testing.assert_allclose(ik.directions[0], [-0.6, 0.8], atol=1e-15)
    assert ik.directions.shape == (2, 2)


def test_hand_derived_spatial_lengths():
    # A cube's corners about a point platform at the centre: every cable is √3·0.5.
    corners = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    robot = cdpr.Robot("3T", corners, np.zeros((8, 3)))
    np.testing.assert_allclose(robot.cable_lengths([0, 0, 0]), math.sqrt(3) * 0.5, atol=1e-15)
    # Schönflies: turning by 90° about z carries b = (0.1, 0, 0) to (0, 0.1, 0).
    robot = cdpr.Robot("1R3T", [(0, 1, 0)] * 5, [(0.1, 0, 0)] * 5)
    np.testing.assert_allclose(robot.cable_lengths([0, 0, 0, math.pi / 2]), 0.9, atol=1e-15)


def test_batch_lengths_match_single_calls(motion):
    rng = np.random.default_rng(1)
    robot = make_robot(motion, n_cables_for(motion, 2))
    poses = np.array([random_pose(motion, rng) for _ in range(50)])
    batch = robot.cable_lengths(poses)
    assert batch.shape == (50, robot.n_cables)
    for pose, row in zip(poses, batch):
        np.testing.assert_array_equal(row, robot.cable_lengths(pose))
    stacked = robot.structure_matrix(poses)
    np.testing.assert_array_equal(stacked[7], robot.structure_matrix(poses[7]))


def test_structure_matrix_is_minus_length_gradient(motion):
    """A = −(∂l/∂q)ᵀ for translations, and for the φ of 1R2T and 1R3T."""
    rng = np.random.default_rng(2)
    for extra in range(3):
        robot = make_robot(motion, n_cables_for(motion, extra), seed=extra)
        q = random_pose(motion, rng)
        a = robot.structure_matrix(q)
        assert a.shape == (robot.dof, robot.n_cables)
        checked = range(robot.dof) if motion != "3R3T" else range(3)
        h = 1e-6
        for j in checked:
            dq = np.zeros(robot.dof)
            dq[j] = h
            fd = -(robot.cable_lengths(q + dq) - robot.cable_lengths(q - dq)) / (2 * h)
            np.testing.assert_allclose(a[j], fd, atol=1e-8)


def test_structure_matrix_moment_about_z_by_hand():
    # One cable straight up from b = (0.1, 0): u = (0, 1), moment (R b) × u = 0.1 about +z.
    robot = cdpr.Robot("1R2T", [(0.1, 1.0), (-1.0, 0.0), (1.0, 0.0)], [(0.1, 0.0), (0, 0), (0, 0)])
    a = robot.structure_matrix([0.0, 0.0, 0.0])
    np.testing.assert_allclose(a[:, 0], [0.0, 1.0, 0.1], atol=1e-15)


def test_actuator_angles_equation_1():
    robot = cdpr.Robot("2T", [(0.0, 1.0), (1.0, 1.0)], np.zeros((2, 2)), winch_radius=0.02, home=(0.0, 0.5))
    alpha = robot.actuator_angles([0.0, 0.6])
    np.testing.assert_allclose(alpha[0], 0.1 / 0.02, atol=1e-12)
    expected = -(math.sqrt(1 + 0.16) - math.sqrt(1 + 0.25)) / 0.02
    np.testing.assert_allclose(alpha[1], expected, atol=1e-12)
    assert robot.actuator_angles([[0.0, 0.6], [0.0, 0.5]]).shape == (2, 2)
    np.testing.assert_allclose(robot.actuator_angles([0.0, 0.5]), 0.0, atol=1e-15)


def test_presets_carry_the_conventions():
    planar = cdpr.presets.seed_planar()
    np.testing.assert_array_equal(planar.frame_anchors, [(-0.283, 0.6), (0.283, 0.6)])
    np.testing.assert_array_equal(planar.platform_anchors, [(-0.04, 0.03), (0.04, 0.03)])
    assert planar.motion == "2T" and planar.mass == 0.112 and planar.winch_radius == 0.03
    np.testing.assert_array_equal(planar.home, [0.0, 0.3])
    np.testing.assert_array_equal(planar.tension_limits[0], [0.05, 0.05])
    np.testing.assert_array_equal(planar.tension_limits[1], [13.0, 13.0])
    spatial = cdpr.presets.seed_spatial("reflective")
    assert spatial.motion == "1R3T" and spatial.n_cables == 8 and spatial.mass == 0.248
    np.testing.assert_array_equal(spatial.frame_anchors[0], [-0.283, -0.283, 0.6])
    np.testing.assert_array_equal(spatial.frame_anchors[1], [-0.283, -0.283, 0.54])
    np.testing.assert_array_equal(spatial.platform_anchors[2], [0.045, -0.0225, 0.03])
    np.testing.assert_array_equal(spatial.platform_anchors[7], [-0.045, 0.0225, -0.03])
    m = 0.248
    np.testing.assert_allclose(np.diag(spatial.inertia), [m * (0.045**2 + 0.06**2) / 12,
                                                         m * (0.09**2 + 0.06**2) / 12,
                                                         m * (0.09**2 + 0.045**2) / 12])
    np.testing.assert_array_equal(spatial.home, [0.0, 0.0, 0.3, 0.0])
