"""cdpr.controllers from Python: the wrench projection against SciPy's bounded least squares,
computed torque in closed loop with the plant (by hand and through simulate_loop, the same
object continuing), the safe stop, and bad input."""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

import cdpr
from cdpr.controllers import ComputedTorque, Impedance, JointPID, project_wrench


def random_case(rng, m, n):
    a = rng.uniform(-1.0, 1.0, (m, n))
    w = rng.uniform(-8.0, 8.0, m)
    lo = rng.uniform(0.0, 1.0, n)
    hi = lo + rng.uniform(0.2, 3.0, n)
    weights = rng.uniform(0.1, 2.0, m)
    return a, w, lo, hi, weights


@pytest.mark.parametrize("seed", range(40))
def test_the_projection_equals_scipy_bounded_least_squares(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 7))
    n = int(m + rng.integers(0, 5))
    a, w, lo, hi, weights = random_case(rng, m, n)
    result = project_wrench(a, w, lo, hi, weights=weights)
    assert result.converged
    assert np.all(result.tensions >= lo) and np.all(result.tensions <= hi)
    s = np.sqrt(weights)
    reference = lsq_linear(s[:, None] * a, s * w, bounds=(lo, hi), method="bvls", tol=1e-14, lsmr_tol=None)
    ref_residual = np.linalg.norm(s * (a @ reference.x - w))
    # The weighted wrench of a minimiser is unique (the tensions need not be when n > m).
    assert result.residual == pytest.approx(ref_residual, rel=1e-9, abs=1e-9)
    np.testing.assert_allclose(result.wrench, a @ reference.x, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(result.wrench, a @ result.tensions, rtol=1e-12, atol=1e-12)


def test_the_projection_of_a_feasible_wrench_is_exact():
    robot = cdpr.presets.example_6dof()
    q = np.array(cdpr._core._EXAMPLE_6DOF_BOUNDS_ACTIVE)
    a = robot.structure_matrix(q)
    t = robot.tensions(q)
    result = project_wrench(a, a @ t.tensions, *robot.tension_limits)
    # The tie-breaking term (1e-12 relative) moves the wrench by far less than the tension
    # distribution's own equality tolerance, 1e-10·(1 + ‖w‖∞ + max|A|·‖t‖₁).
    tol = 1e-10 * (1 + np.abs(a @ t.tensions).max() + np.abs(a).max() * np.abs(t.tensions).sum())
    np.testing.assert_allclose(result.wrench, a @ t.tensions, rtol=0, atol=tol)
    assert result.residual < tol


def exact_measurement(plant):
    return plant.measure()


def circle_reference(t, home, rho=0.2, omega=1.0):
    c, s = np.cos(omega * t), np.sin(omega * t)
    pose = home.copy()
    pose[0] += rho * (c - 1.0)
    pose[1] += rho * s
    velocity = np.zeros(6)
    velocity[:2] = rho * omega * np.array([-s, c])
    acceleration = np.zeros(6)
    acceleration[:2] = -rho * omega ** 2 * np.array([c, s])
    return cdpr.Reference(pose, velocity=velocity, acceleration=acceleration)


def test_computed_torque_tracks_a_circle_from_python():
    robot = cdpr.presets.example_6dof()
    home = np.array(robot.home)
    plant = cdpr.Plant(robot)
    controller = ComputedTorque(robot, 2500.0, 100.0)
    first = circle_reference(0.0, home)
    plant.reset(first.pose, first.velocity)
    controller.reset(first.pose)
    worst = 0.0
    for k in range(1500):
        reference = circle_reference(k * 1e-3, home)
        worst = max(worst, np.linalg.norm(plant.state.pose[:3] - reference.pose[:3]))
        measured_pose = plant.state.pose.copy()
        command = controller.step(plant.measure(), reference, 1e-3)
        assert command.feasible and command.fk_converged and not command.safe_stop
        plant.step(command, 1e-3)
    assert worst <= 1e-6
    # Exact sensors: the estimate is the pose of the last measurement.
    np.testing.assert_allclose(controller.estimate, measured_pose, atol=1e-9)


def test_a_controller_continues_from_simulate_loop():
    robot = cdpr.presets.seed_planar("conventional")
    reference = cdpr.trajectory.circle([0.0, 0.30], 0.02, duration=0.5, rate=1000.0)
    controller = ComputedTorque(robot, 400.0, 40.0)
    result = cdpr.simulate_loop(cdpr.Plant(robot), controller, reference)
    assert result.position_error_max < 1e-4
    # The loop left the controller at its last estimate: a step there continues from it.
    np.testing.assert_allclose(controller.estimate, result.estimates[-1], atol=1e-12)
    twin = ComputedTorque(robot, 400.0, 40.0)
    assert not np.allclose(twin.estimate, controller.estimate)


def test_fk_misses_lead_to_the_safe_stop():
    robot = cdpr.presets.example_6dof()
    controller = ComputedTorque(robot, 100.0, 20.0, drive="torque", winches=cdpr.Winches(0.05, 1e-3), max_fk_misses=2)
    reference = cdpr.Reference(robot.home)
    assert not controller.step(cdpr.Measurement(np.zeros(8)), reference, 1e-3).safe_stop
    lost = np.zeros(8)
    lost[1] = 1000.0
    first = controller.step(cdpr.Measurement(lost), reference, 1e-3)
    assert not first.fk_converged and not first.safe_stop
    np.testing.assert_array_equal(controller.estimate, robot.home)
    second = controller.step(cdpr.Measurement(lost), reference, 1e-3)
    assert second.safe_stop and controller.stopped and not second.feasible
    np.testing.assert_array_equal(second.tensions, robot.tension_limits[0])
    np.testing.assert_allclose(second.values, 0.05 * np.asarray(robot.tension_limits[0]))
    controller.reset(robot.home)
    assert not controller.stopped


def test_joint_pid_and_impedance_step_from_python():
    robot = cdpr.presets.example_6dof()
    reference = cdpr.Reference(robot.home)
    m = cdpr.Measurement(np.zeros(8))
    pid = JointPID(robot, 3000.0, 1000.0, 300.0, drive="tension", output_limit=50.0)
    command = pid.step(m, reference, 1e-3)
    assert command.mode == "tension" and command.fk_converged
    np.testing.assert_allclose(command.tensions, robot.tensions(robot.home).tensions, atol=1e-9)
    imp = Impedance(robot, np.diag([3000.0] * 3 + [500.0] * 3), 300.0, pretension=200.0)
    command = imp.step(m, reference, 1e-3)
    a = robot.structure_matrix(robot.home)
    static = robot.tensions(robot.home)
    np.testing.assert_allclose(a @ command.tensions, a @ static.tensions, atol=1e-8)
    assert imp.stiffness.shape == (6, 6) and imp.stiffness[0, 0] == 3000.0
    assert "Impedance(drive='tension'" in repr(imp)
    assert "JointPID(drive='tension', anti_windup='clamp'" in repr(pid)


@pytest.mark.parametrize(
    "make, argument",
    [
        (lambda r: ComputedTorque(r, [1.0, 2.0], 1.0), "kp"),
        (lambda r: ComputedTorque(r, 1.0, float("nan")), "kd[0]"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, drive="current"), "drive"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, cable="sagging"), "cable"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, max_fk_misses=0), "max_fk_misses"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, max_fk_misses=10 ** 400), "max_fk_misses"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, max_iterations=0), "max_iterations"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, method="fastest"), "method"),
        (lambda r: JointPID(r, 1.0, 1.0, 1.0, anti_windup="maybe"), "anti_windup"),
        (lambda r: JointPID(r, 1.0, 1.0, 1.0, feedforward="wrench"), "feedforward"),
        (lambda r: JointPID(r, 1.0, 1.0, 1.0, output_limit=-1.0), "output_limit[0]"),
        (lambda r: JointPID(r, 1.0, 1.0, 1.0, drive="velocity"), "drive"),
        (lambda r: JointPID(r, 1.0, 1.0, 1.0, tracking_time=0.1), "tracking_time"),
        (lambda r: Impedance(r, np.ones((2, 3)), 1.0), "stiffness"),
        (lambda r: Impedance(r, 1.0, 1.0, pretension=1e6), "pretension[0]"),
        (lambda r: ComputedTorque(r, 1.0, 1.0, winches=object()), "winches"),
    ],
)
def test_bad_construction_names_the_argument(make, argument):
    robot = cdpr.presets.example_6dof()
    with pytest.raises(cdpr.InvalidInputError, match=f"^{argument.replace('[', '.').replace(']', '.')}"):
        make(robot)


def test_bad_steps_name_the_argument_and_change_nothing():
    robot = cdpr.presets.example_6dof()
    controller = ComputedTorque(robot, 100.0, 20.0)
    reference = cdpr.Reference(robot.home)
    with pytest.raises(cdpr.InvalidInputError, match="^measurement.angles: contains NaN"):
        controller.step(cdpr.Measurement(np.full(8, np.nan)), reference, 1e-3)
    with pytest.raises(cdpr.InvalidInputError, match="^measurement.angles: expected length 8"):
        controller.step(cdpr.Measurement(np.zeros(7)), reference, 1e-3)
    with pytest.raises(cdpr.InvalidInputError, match="^reference.pose: expected length 6"):
        controller.step(cdpr.Measurement(np.zeros(8)), cdpr.Reference(np.zeros(3)), 1e-3)
    with pytest.raises(cdpr.InvalidInputError, match="^measurement: expected a cdpr.Measurement"):
        controller.step(np.zeros(8), reference, 1e-3)
    with pytest.raises(cdpr.InvalidInputError, match="^reference: expected a cdpr.Reference"):
        controller.step(cdpr.Measurement(np.zeros(8)), robot.home, 1e-3)
    for dt in (0.0, -1e-3, float("nan"), float("inf")):
        with pytest.raises(cdpr.InvalidInputError, match="^dt"):
            controller.step(cdpr.Measurement(np.zeros(8)), reference, dt)
    with pytest.raises(cdpr.InvalidInputError, match="^pose"):
        controller.reset(np.full(6, np.nan))
    assert controller.fk_misses == 0 and not controller.stopped
