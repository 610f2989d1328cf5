"""Impedance on an elastic plant: the static deflection under a known external wrench against the
cables' stiffness (Robot.stiffness_matrix) and the controller's K, combined as derived in
docs/closed_loop.md ("Impedance on elastic cables")."""

import numpy as np
import pytest

import cdpr

BASE = cdpr.presets.example_6dof()
HOME = BASE.home
WRENCH = np.array([40.0, -25.0, 60.0, 5.0, -3.0, 4.0])


def elastic_robot(ea=1e5, damping=200.0):
    d = BASE.to_dict()
    d["cables"] = {"axial_stiffness": ea, "damping": damping}
    return cdpr.Robot.from_dict(d)


def at_rest(seconds, rate=1000.0):
    n = int(seconds * rate) + 1
    return cdpr.Trajectory(np.arange(n) / rate, np.tile(HOME, (n, 1)), np.zeros((n, 6)), np.zeros((n, 6)),
                           "circle", 1e-9, HOME, "xy", "3R3T")


def stiffness(k):
    """A full symmetric positive-definite task-space stiffness, translations and rotations."""
    return k * np.array([[1.0, 0.1, 0, 0, 0, 0], [0.1, 0.8, 0, 0, 0, 0], [0, 0, 1.2, 0, 0, 0],
                         [0, 0, 0, 0.3, 0, 0], [0, 0, 0, 0, 0.25, 0.02], [0, 0, 0, 0, 0.02, 0.2]])


def tension_stiffness(robot, pose, tensions, h=1e-6):
    """K_T = −∂(A(q)·T)/∂q at fixed tensions: central differences of the structure matrix."""
    out = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        a = robot.structure_matrix(np.array([pose + e, pose - e]))
        out[:, j] = -(a[0] - a[1]) @ tensions / (2 * h)
    return out


def settle(robot, k, wrench):
    winches = cdpr.Winches(robot.winch_radius, 1e-2, viscous=0.05)
    plant = cdpr.Plant(robot, cable="elastic", drive="torque", winches=winches)
    m = robot.mass
    damping = np.diag([2 * np.sqrt(k * m)] * 3 + [2 * np.sqrt(0.25 * k * 1.3)] * 3)
    controller = cdpr.Impedance(robot, stiffness(k), damping, drive="torque", winches=winches, cable="elastic")
    result = cdpr.simulate_loop(plant, controller, at_rest(5.0), disturbance=wrench)
    assert result.infeasible_steps == 0 and result.slack_events == 0 and result.fk_misses == 0
    assert np.abs(plant.state.velocity).max() < 1e-4, "not settled"
    return plant.state, controller


@pytest.mark.parametrize("scale", [0.1, 0.3])
def test_elastic_deflection_is_the_cables_in_series_with_the_controller(scale):
    robot, k = elastic_robot(), 5e3
    wrench = scale * WRENCH
    state, controller = settle(robot, k, wrench)
    q, tensions = state.pose, state.tensions
    deflection = q - HOME
    kc = robot.stiffness_matrix(q, tensions, cable="elastic")
    kt = tension_stiffness(robot, q, tensions)
    cables = np.linalg.solve(kc, wrench)                       # the stretch at fixed L0
    expected = cables + np.linalg.solve(stiffness(k), wrench - kt @ cables)
    assert np.abs(deflection - expected).max() <= 0.01 * np.abs(expected).max()
    for i in range(6):
        assert abs(deflection[i] - expected[i]) <= 0.01 * abs(expected[i]), i
    # Both parts, on their own: the platform's offset from the estimate is the cables' (the
    # estimate is the equilibrium of the paid-out lengths under gravity alone), and the estimate's
    # offset from the reference is the controller's K.
    assert np.abs(q - controller.estimate - cables).max() <= 0.01 * np.abs(cables).max()
    commanded = np.linalg.solve(stiffness(k), wrench - kt @ (q - controller.estimate))
    assert np.abs(controller.estimate - HOME - commanded).max() <= 0.01 * np.abs(commanded).max()
    # The plain series formula (K⁻¹ + K_c⁻¹)·F leaves out the tensions' geometric term: here it is
    # off by more than 1 %, which is why the test needs K_T.
    series = cables + np.linalg.solve(stiffness(k), wrench)
    assert np.abs(deflection - series).max() > 0.03 * np.abs(series).max()


def test_rigid_limit_is_the_requested_stiffness():
    # Stiffer cables: the cables' share of the compliance shrinks and the deflection tends to K⁻¹·F.
    shares = []
    for ea in (1e5, 1e6):
        robot = elastic_robot(ea)
        state, _ = settle(robot, 5e3, 0.1 * WRENCH)
        target = np.linalg.solve(stiffness(5e3), 0.1 * WRENCH)
        shares.append(np.abs(state.pose - HOME - target).max() / np.abs(target).max())
    assert shares[1] < 0.3 * shares[0]


AWAY = HOME + np.array([0.2, -0.1, 0.15, 0.05, -0.03, 0.1])


@pytest.mark.parametrize("cable", ["rigid", "elastic"])
@pytest.mark.parametrize("make", ["computed_torque", "joint_pid", "impedance"])
def test_estimates_agree_with_the_plant_at_a_reset_away_from_home(cable, make):
    robot = elastic_robot(2e4, 0.0)
    winches = cdpr.Winches(robot.winch_radius, 1e-2)
    drive = "tension" if cable == "rigid" else "torque"
    if make == "joint_pid" and cable == "rigid":
        pytest.skip("JointPID commands torques or angles")
    options = dict(drive=drive, cable=cable) | ({} if cable == "rigid" else dict(winches=winches))
    n = robot.n_cables
    controller = {
        "computed_torque": lambda: cdpr.ComputedTorque(robot, [100.0] * 6, [20.0] * 6, **options),
        "joint_pid": lambda: cdpr.JointPID(robot, [1e3] * n, [0.0] * n, [50.0] * n, **options),
        "impedance": lambda: cdpr.Impedance(robot, 1e3, 100.0, **options),
    }[make]()
    plant = cdpr.Plant(robot, **({} if cable == "rigid" else dict(cable="elastic", drive="torque", winches=winches)))
    for pose in (HOME, AWAY):
        plant.reset(pose)
        controller.reset(pose)
        command = controller.step(plant.measure(), cdpr.Reference(pose), 1e-3)
        assert command.fk_converged
        np.testing.assert_allclose(controller.estimate, plant.state.pose, rtol=0, atol=1e-9)


def test_elastic_reset_keeps_the_winch_zero_at_home():
    # The winches pay out unstrained cable: L0,0 = L0 + r·α is the same machine for every reset
    # pose, the unstrained lengths at home; α is −(L0 − L0_home)/r (the rigid α = −(l − l_home)/r
    # with l → L0).
    robot = elastic_robot(2e4, 0.0)
    r = robot.winch_radius
    plant = cdpr.Plant(robot, cable="elastic", drive="torque", winches=cdpr.Winches(r, 1e-2))
    home_lengths = robot.unstrained_lengths(HOME, cable="elastic").lengths
    for pose in (HOME, AWAY):
        plant.reset(pose)
        s = plant.state
        np.testing.assert_allclose(s.unstrained_lengths + r * s.angles, home_lengths, rtol=0, atol=1e-12)
        at_pose = robot.unstrained_lengths(pose, cable="elastic").lengths
        np.testing.assert_allclose(s.unstrained_lengths, at_pose, rtol=0, atol=1e-12)
    assert np.abs(s.angles - (-(s.lengths - robot.inverse_kinematics(HOME).lengths) / r)).max() > 1e-4
