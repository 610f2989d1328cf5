"""The plant from Python against independent references: Robot.simulate (rigid cables) and SciPy's
DOP853 on the documented equations written out here in NumPy (elastic cables, torque drives)."""

import math

import numpy as np
import pytest

import cdpr

scipy_integrate = pytest.importorskip("scipy.integrate")


def with_cables(robot, ea, damping=0.0):
    d = robot.to_dict()
    d["cables"] = {"axial_stiffness": ea, "damping": damping}
    return cdpr.Robot.from_dict(d)


def test_rigid_plant_equals_simulate():
    robot = cdpr.presets.seed_spatial("reflective")
    plant = cdpr.Plant(robot, model="pulley")
    q0 = np.asarray(robot.home)
    v0 = np.array([0.01, -0.02, 0.0, 0.1])
    plant.reset(q0, v0)
    statics = plant.state.tensions.copy()
    q, v = q0.copy(), v0.copy()
    worst = 0.0
    for k in range(30):
        t = statics * (1.0 + 0.05 * np.sin(0.3 * k * np.arange(1, 9)))
        plant.step(cdpr.Command("tension", t), 1e-3)
        sim = robot.simulate(q, v, [0.0, 1e-3], [t, t], model="pulley", substeps=10)
        q, v = sim.poses[-1], sim.velocities[-1]
        worst = max(worst, np.max(np.abs(plant.state.pose - q)))
    assert worst <= 1e-12


def _rz(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_elastic_plant_with_torque_drives_equals_dop853():
    """Seed spatial robot (1R3T), point model, elastic cables with damping, winches with viscous
    and Coulomb friction; torques piecewise constant per 1 ms. The equations of the conventions
    ("Plant and closed loop"), integrated by SciPy, to 1e-8 m over 1 s."""
    ea, eta = 3.0e3, 0.5
    robot = with_cables(cdpr.presets.seed_spatial("conventional"), ea, eta)
    n = robot.n_cables
    r, J, b, tc, wc = 0.03, 1e-4, 2e-4, 1e-3, 0.5
    winches = cdpr.Winches(r, J, viscous=b, coulomb=tc, coulomb_speed=wc)
    plant = cdpr.Plant(robot, model="point", cable="elastic", winches=winches, drive="torque", plant_rate=20_000.0)
    plant.reset(robot.home)
    s0 = plant.state
    l00 = s0.unstrained_lengths + r * s0.angles
    a = np.asarray(robot.frame_anchors)
    bp = np.asarray(robot.platform_anchors)
    m, izz, g = robot.mass, np.asarray(robot.inertia)[2, 2], robot.gravity

    def rhs(_t, y, tau):
        p, phi, pd, phid = y[0:3], y[3], y[4:7], y[7]
        alpha, alphad = y[8:8 + n], y[8 + n:]
        arm = (_rz(phi) @ bp.T).T
        d = a - (p + arm)
        length = np.linalg.norm(d, axis=1)
        u = d / length[:, None]
        omega = np.array([0.0, 0.0, phid])
        ve = pd + np.cross(omega, arm)
        ldot = -np.einsum("ij,ij->i", u, ve)
        l0 = l00 - r * alpha
        l0dot = -r * alphad
        tension = np.maximum(0.0, (ea * (length - l0) + eta * (ldot - l0dot)) / l0)
        force = (tension[:, None] * u).sum(axis=0) + np.array([0.0, 0.0, -m * g])
        torque = np.cross(arm, tension[:, None] * u).sum(axis=0)[2]
        acc = np.concatenate([force / m, [torque / izz]])
        alphadd = (tau - r * tension - b * alphad - tc * np.tanh(alphad / wc)) / J
        return np.concatenate([pd, [phid], acc, alphad, alphadd])

    y = np.concatenate([s0.pose, s0.velocity, s0.angles, s0.rates])
    base = r * s0.tensions
    worst = 0.0
    for k in range(1000):
        tau = base * (1.0 + 0.08 * np.sin(2 * np.pi * 3.0 * k * 1e-3 * np.arange(1, n + 1) / n))
        plant.step(tau, 1e-3)
        sol = scipy_integrate.solve_ivp(rhs, (0.0, 1e-3), y, method="DOP853", rtol=1e-12, atol=1e-14, args=(tau,))
        y = sol.y[:, -1]
        worst = max(worst, np.max(np.abs(plant.state.pose[:3] - y[:3])))
    assert not plant.state.slack.any()
    moved = np.max(np.abs(plant.state.pose[:3] - np.asarray(robot.home)[:3]))
    assert moved > 1e-4
    assert worst < 1e-8, worst


def test_state_measure_and_repr():
    robot = with_cables(cdpr.presets.seed_planar("conventional"), 2e4)
    plant = cdpr.Plant(robot, cable="elastic", winches=cdpr.Winches(0.03, 2e-5), drive="torque",
                       encoders=cdpr.Encoders(1024), tension_sensors=cdpr.TensionSensors(0.0), delay=1)
    plant.reset([0.01, 0.31])
    m = plant.measure()
    assert isinstance(m, cdpr.Measurement) and m.rates is None
    quantum = 2 * np.pi / 1024
    np.testing.assert_array_equal(m.angles, np.round(plant.state.angles / quantum) * quantum)
    np.testing.assert_array_equal(m.tensions, plant.state.tensions)
    assert "Plant(" in repr(plant) and "elastic" in repr(plant)
    assert repr(cdpr.Winches(0.03, 2e-5, kp=[1.0, 2.0])) == "Winches(0.03, 2e-05, kp=[1.0, 2.0])"
    assert plant.stable_step > 1e-4
    s = plant.state
    assert s.pose.flags.writeable is False


def test_signals_round_trip():
    c = cdpr.Command("torque", [0.1, 0.2], tensions=[1.0, 2.0], feasible=True)
    assert c.mode == "torque" and c.unit == "N·m" and c.feasible and not c.saturated
    assert eval(repr(c), {"Command": cdpr.Command, "array": np.array}) == c
    m = cdpr.Measurement([0.1, 0.2], rates=[0.0, 1.0], time=0.5)
    assert eval(repr(m), {"Measurement": cdpr.Measurement, "array": np.array}) == m
    r = cdpr.Reference([0.0, 0.3], velocity=[0.1, 0.0])
    assert eval(repr(r), {"Reference": cdpr.Reference, "array": np.array}) == r
    assert r.tensions is None and np.all(r.acceleration == 0.0)


@pytest.mark.parametrize("bad", [
    lambda: cdpr.Command("current", [1.0]),
    lambda: cdpr.Command("torque", [np.nan]),
    lambda: cdpr.Command("torque", [1.0], feedforward=[1.0, 2.0]),
    lambda: cdpr.Measurement([[1.0]]),
    lambda: cdpr.Reference([0.0, np.inf]),
    lambda: cdpr.Winches(0.0, 1e-4),
    lambda: cdpr.Winches([0.03, 0.03], [1e-4, 1e-4, 1e-4]),
    lambda: cdpr.Encoders(0),
    lambda: cdpr.TensionSensors(-1.0),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), drive="torque"),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), cable="elastic", winches=cdpr.Winches(0.03, 1e-4),
                       drive="torque"),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), cable="sagging"),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), delay=-1),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), plant_rate=float("nan")),
    lambda: cdpr.Plant(cdpr.presets.seed_planar("conventional"), seed=10**400),
])
def test_bad_construction_raises_invalid_input(bad):
    with pytest.raises(cdpr.InvalidInputError):
        bad()


def test_bad_steps_raise_and_keep_the_state():
    robot = with_cables(cdpr.presets.seed_spatial("reflective"), 1e7)
    plant = cdpr.Plant(robot, model="pulley", cable="elastic", winches=cdpr.Winches(0.03, 1e-6), drive="torque")
    with pytest.raises(cdpr.InvalidInputError, match="largest stable RK4 step"):
        plant.reset(robot.home)
    plant = cdpr.Plant(robot, model="pulley", cable="elastic", winches=cdpr.Winches(0.03, 1e-6), drive="torque",
                       plant_rate=1e6)
    with pytest.raises(cdpr.InvalidInputError, match="reset"):
        plant.step(np.zeros(8), 1e-3)
    plant.reset(robot.home)
    before = plant.state.pose.copy()
    for command, dt in [(np.full(8, np.nan), 1e-3), (np.zeros(7), 1e-3), (np.zeros(8), 1.5e-6),
                        (cdpr.Command("tension", np.zeros(8)), 1e-3), (np.zeros(8), float("inf"))]:
        with pytest.raises(cdpr.InvalidInputError):
            plant.step(command, dt)
    np.testing.assert_array_equal(plant.state.pose, before)
    assert plant.state.time == 0.0


def test_cables_damping_is_a_robot_file_key():
    robot = with_cables(cdpr.presets.seed_planar("conventional"), 2e4, damping=[0.5, 0.25])
    assert list(robot.cables.damping) == [0.5, 0.25]
    again = cdpr.Robot.from_toml(robot.to_toml())
    assert again == robot
    with pytest.raises(cdpr.InvalidInputError):
        cdpr.Cables(axial_stiffness=1e4, damping=-1.0)
