"""simulate_loop from Python: a controller written in Python (feed-forward of the reference's
inverse-dynamics tensions) against the plant stepped by hand, the reference's interpolation, the
plot, and bad input."""

import numpy as np
import pytest

import cdpr


class FeedForward:
    """Tension commands of the reference's inverse dynamics (rigid, tension-driven plants)."""

    mode = "tension"

    def __init__(self, robot):
        self.robot = robot
        self.resets = 0

    def reset(self, pose):
        self.resets += 1

    def step(self, measurement, reference, dt):
        t = self.robot.tensions(reference.pose, velocity=reference.velocity, acceleration=reference.acceleration)
        return cdpr.Command("tension", t.tensions, tensions=t.tensions, feasible=bool(t.feasible), fk_converged=True)


def planar_circle(rate=1000.0, duration=1.0):
    return cdpr.trajectory.circle([0.0, 0.30], 0.02, duration=duration, rate=rate)


def test_the_loop_is_the_plant_stepped_by_hand():
    robot = cdpr.presets.seed_planar("conventional")
    reference = planar_circle(duration=1.0)
    controller = FeedForward(robot)
    result = cdpr.simulate_loop(cdpr.Plant(robot), controller, reference)
    assert controller.resets == 1
    n = len(reference.time)
    assert result.samples == n and result.poses.shape == (n, 2) and result.tensions.shape == (n, 2)
    plant = cdpr.Plant(robot)
    plant.reset(reference.poses[0], reference.velocities[0])
    poses = []
    for k in range(n):
        command = controller.step(plant.measure(), cdpr.Reference(reference.poses[k], velocity=reference.velocities[k],
                                                                  acceleration=reference.accelerations[k]), 1e-3)
        poses.append(plant.state.pose.copy())
        np.testing.assert_array_equal(result.commands[k], command.values)
        if k + 1 < n:
            plant.step(command, 1e-3)
    np.testing.assert_array_equal(result.poses, np.array(poses))
    error = np.linalg.norm(result.poses - reference.poses, axis=1)
    np.testing.assert_allclose(result.position_error, error, rtol=0, atol=1e-15)
    assert result.position_error_max == pytest.approx(error.max(), abs=1e-15)
    assert result.position_error_rms == pytest.approx(np.sqrt(np.mean(error ** 2)), rel=1e-12)
    assert result.infeasible_steps == 0 and result.fk_misses == 0
    assert np.all(np.isnan(result.estimates))
    assert "ClosedLoopResult(samples=" in repr(result)


def test_a_reference_at_another_rate_is_interpolated_consistently():
    robot = cdpr.presets.seed_planar("conventional")
    coarse = planar_circle(rate=100.0)
    fine = planar_circle(rate=1000.0)
    result = cdpr.simulate_loop(cdpr.Plant(robot), FeedForward(robot), coarse)
    assert result.samples == len(fine.time)
    # The time law is a quartic and the circle a trigonometric function: the quintic Hermite
    # interpolation from 100 Hz samples is close, not exact.
    assert np.max(np.abs(result.references - fine.poses)) < 1e-8
    exact = cdpr.simulate_loop(cdpr.Plant(robot), FeedForward(robot), fine)
    assert abs(result.position_error_max - exact.position_error_max) < 1e-7


def test_the_plot(tmp_path):
    pytest.importorskip("matplotlib")
    robot = cdpr.presets.seed_planar("conventional")
    result = cdpr.simulate_loop(cdpr.Plant(robot), FeedForward(robot), planar_circle(duration=0.5))
    path = tmp_path / "loop.png"
    fig = result.plot(path)
    assert path.stat().st_size > 10_000
    assert len(fig.axes) >= 3


def test_bad_input():
    robot = cdpr.presets.seed_planar("conventional")
    plant = cdpr.Plant(robot)
    reference = planar_circle(duration=0.1)
    spatial = cdpr.trajectory.circle([0.0, 0.0, 0.30, 0.0], 0.02, duration=0.1, rate=1000.0)
    with pytest.raises(cdpr.InvalidInputError, match="motion"):
        cdpr.simulate_loop(plant, FeedForward(robot), spatial)
    with pytest.raises(cdpr.InvalidInputError, match="divide"):
        cdpr.simulate_loop(plant, FeedForward(robot), reference, control_rate=3000.0)
    with pytest.raises(cdpr.InvalidInputError, match="Trajectory"):
        cdpr.simulate_loop(plant, FeedForward(robot), object())

    class Nan(FeedForward):
        def step(self, measurement, reference, dt):
            return np.array([np.nan, 1.0])

    with pytest.raises(cdpr.InvalidInputError, match="NaN"):
        cdpr.simulate_loop(plant, Nan(robot), reference)

    class Raises(FeedForward):
        def step(self, measurement, reference, dt):
            raise RuntimeError("boom")

    with pytest.raises(cdpr.InvalidInputError, match="boom"):
        cdpr.simulate_loop(plant, Raises(robot), reference)

    class Torque(FeedForward):
        mode = "torque"

    with pytest.raises(cdpr.InvalidInputError, match="drive"):
        cdpr.simulate_loop(plant, Torque(robot), reference)
    with pytest.raises(cdpr.InvalidInputError, match="disturbance"):
        cdpr.simulate_loop(plant, FeedForward(robot), reference, disturbance=np.zeros(3))


def _seed_loop(design, *, kp=1.6e4, kd=250.0, duration=4.0):
    robot = cdpr.presets.seed_spatial(design)
    reference = cdpr.trajectory.circle(robot.home, 0.150, duration=duration, rate=1000.0)
    plant = cdpr.Plant(robot, model="pulley")
    controller = cdpr.controllers.ComputedTorque(robot, [kp] * 4, [kd] * 4, model="point")
    return robot, reference, cdpr.simulate_loop(plant, controller, reference)


def test_the_seed_reflective_robot_in_closed_loop_is_exact():
    """The point-model controller on the true pulley plant: the reflective pulleys make the point
    model exact, so the closed loop tracks to below 1e-6 m."""
    _, _, result = _seed_loop("reflective")
    assert result.fk_misses == 0 and result.infeasible_steps == 0
    assert result.position_error_max < 1e-6, result.position_error_max


def test_the_seed_conventional_robot_in_closed_loop_reproduces_the_open_loop_error():
    """With stiff gains and exact sensors the closed loop tracks the controller's (point-model)
    estimate, so the true error approaches the open-loop study's."""
    robot, reference, result = _seed_loop("conventional")
    open_loop = cdpr.tracking_error(robot, reference, home=robot.home)
    assert result.fk_misses == 0
    assert abs(result.position_error_max - open_loop.max) <= 0.05 * open_loop.max, (result.position_error_max,
                                                                                     open_loop.max)


def test_the_command_line(capsys, tmp_path):
    import json

    from cdpr import cli

    assert cli.main(["simulate", "seed_spatial:reflective", "--duration", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plant"] == {"model": "pulley", "cable": "rigid", "drive": "tension", "plant_rate": 10000.0, "delay": 0}
    assert out["position_error_max"] < 1e-6 and out["fk_misses"] == 0
    plant_file = tmp_path / "plant.json"
    plant_file.write_text(json.dumps({"cable": "elastic", "drive": "torque", "model": "pulley",
                                      "winches": {"radius": 0.03, "inertia": 1e-4}}))
    robot_file = tmp_path / "robot.toml"
    d = cdpr.presets.seed_planar("reflective").to_dict()
    d["cables"] = {"axial_stiffness": 2e4, "damping": 1.0}
    cdpr.Robot.from_dict(d).to_file(str(robot_file))
    assert cli.main(["simulate", str(robot_file), "--controller", "joint_pid", "--plant", str(plant_file),
                     "--duration", "1", "--frequency", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plant"]["cable"] == "elastic" and out["slack_events"] == 0
    plant_file.write_text(json.dumps({"cable": "elastic", "colour": "red"}))
    assert cli.main(["simulate", str(robot_file), "--plant", str(plant_file)]) == 2
    assert "unknown keys colour" in capsys.readouterr().err
