"""Robot calls with bad input or too much of it: documented errors, never silent garbage, crashes
or other exception types; threads sharing a robot; preset constants from the core."""

import threading

import numpy as np
import pytest

import cdpr
from cdpr import presets
from cdpr.errors import GeometryError


def test_huge_finite_pose_is_a_geometry_error():
    robot = presets.seed_planar()
    with pytest.raises(GeometryError):
        robot.cable_lengths([1e300, 0.3])
    with pytest.raises(GeometryError):
        robot.inverse_kinematics([1e300, 0.3], model="pulley")


def test_workspace_grid_counts_undefined_points():
    robot = presets.seed_planar()
    grid = cdpr.workspace.grid(robot, bounds=[(-0.30, -0.26), (0.55, 0.62)], resolution=0.01, model="pulley")
    assert grid.undefined > 0
    assert grid.solver_failed == 0
    assert not grid.feasible.all()


def test_partial_rows_message_names_the_length():
    robot = presets.seed_spatial()
    with pytest.raises(ValueError, match="poses"):
        robot.wrench_feasible(np.zeros((3, 5)))


def test_four_threads_sharing_one_robot_agree_with_serial():
    robot = presets.seed_spatial("reflective")
    rng = np.random.default_rng(5)
    poses = robot.home + rng.uniform(-0.05, 0.05, (40, robot.dof)) * [1, 1, 1, 0.5]
    serial_batch = robot.cable_lengths(poses, model="pulley")
    serial_single = [robot.cable_lengths(q, model="pulley") for q in poses]
    serial_fk = robot.forward_kinematics(serial_batch, model="pulley").pose
    results, errors = {}, []

    def work(k):
        try:
            for _ in range(5):
                single = [robot.cable_lengths(q, model="pulley") for q in poses]
                batch = robot.cable_lengths(poses, model="pulley")
                fk = robot.forward_kinematics(batch, model="pulley").pose
                fk1 = robot.forward_kinematics(batch[k], model="pulley").pose
            results[k] = (single, batch, fk, fk1)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for k, (single, batch, fk, fk1) in results.items():
        np.testing.assert_array_equal(np.array(single), np.array(serial_single))
        np.testing.assert_array_equal(batch, serial_batch)
        np.testing.assert_array_equal(fk, serial_fk)
        np.testing.assert_array_equal(fk1, serial_fk[k])


def test_a_trajectory_too_long_to_hold_is_a_value_error_not_an_abort():
    with pytest.raises(ValueError, match="too many samples"):
        cdpr.trajectory.circle([0.0, 0.3], 0.1, duration=1e9, rate=1e6)
    with pytest.raises(ValueError, match="too many samples"):
        cdpr.trajectory.circle([0.0, 0.3], 0.1, duration=2.0**40, rate=2.0**12)


def test_python_preset_constants_are_the_cores():
    planar, spatial = presets.seed_planar(), presets.seed_spatial()
    for robot in (planar, spatial):
        assert robot.winch_radius == presets.WINCH_RADIUS
        np.testing.assert_array_equal(robot.tension_limits[0], presets.TENSION_LIMITS[0])
        np.testing.assert_array_equal(robot.tension_limits[1], presets.TENSION_LIMITS[1])
        np.testing.assert_array_equal(robot.frame_pulleys.radius, presets.PULLEY_RADIUS)


def test_xml_with_an_unknown_encoding_is_a_value_error(tmp_path):
    # Found by the fuzz corpus: a corrupted XML declaration raised LookupError.
    path = tmp_path / "bad.wcrfx"
    path.write_text('<?xml version="1.0" encoding="tf-8"?><robot/>')
    with pytest.raises(ValueError, match="malformed XML"):
        cdpr.io.read_wirex(path)
