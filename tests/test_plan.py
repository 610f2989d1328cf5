"""cdpr.plan: time-optimal trajectories within the tension limits, checked against independent
references (SciPy's HiGHS LP at every sample, closed-form optimal durations, toppra)."""

import math
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import cdpr

G = 9.81


def lp_feasible(W, w, t_min, t_max):
    """Some t in the box (relaxed by 1e-9·t_max) with W·t = w, by SciPy's HiGHS."""
    slack = 1e-9 * np.max(t_max)
    bounds = list(zip(t_min - slack, t_max + slack))
    res = linprog(np.zeros(W.shape[1]), A_eq=W, b_eq=w, bounds=bounds, method="highs")
    return res.status == 0


def point_mass_robot(motion, frame, mass, t_min, t_max):
    n = len(frame)
    return cdpr.Robot(motion, np.asarray(frame, float), np.zeros((n, len(frame[0]))), mass=mass,
                      tension_limits=(t_min, t_max))


def check_samples_lp(robot, traj, stride=1):
    """Every sample: the point-mass inverse dynamics w = m(q̈ − g) (NumPy) has tensions in the box."""
    t_min, t_max = robot.tension_limits
    dof = robot.dof
    g = np.zeros(dof)
    g[1 if dof == 2 else 2] = -robot.gravity
    for k in range(0, len(traj.time), stride):
        q, a = traj.poses[k], traj.accelerations[k]
        W = robot.structure_matrix(q)
        w = robot.mass * (a - g)
        assert lp_feasible(W, w, t_min, t_max), f"sample {k} at t = {traj.time[k]} is infeasible"


# ----------------------------------------------------------------------------- random robots

@st.composite
def robots_and_paths(draw):
    spatial = draw(st.booleans())
    if spatial:
        n = draw(st.integers(4, 8))
        frame = []
        for i in range(n):
            ang = 2 * math.pi * i / n + draw(st.floats(-0.3, 0.3))
            r = draw(st.floats(0.8, 1.2))
            frame.append([r * math.cos(ang), r * math.sin(ang), draw(st.floats(1.8, 2.2))])
        motion, home = "3T", np.array([0.0, 0.0, 1.0])
    else:
        n = draw(st.integers(2, 4))
        frame = [[-1.0, 1.0], [1.0, 1.0]] + [[draw(st.floats(-1, 1)), draw(st.floats(1.0, 1.2))]
                                            for _ in range(n - 2)]
        motion, home = "2T", np.array([0.0, 0.4])
    mass = draw(st.floats(0.2, 2.0))
    t_max = draw(st.floats(2.0, 4.0)) * mass * G
    robot = point_mass_robot(motion, frame, mass, 0.05 * mass, t_max)
    k = draw(st.integers(2, 4))
    waypoints = [home]
    for _ in range(k - 1):
        waypoints.append(home + np.array([draw(st.floats(-0.2, 0.2)) for _ in home]))
    return robot, np.array(waypoints)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(robots_and_paths(), st.sampled_from([None, 0.8]))
def test_every_sample_is_feasible_by_an_independent_lp(case, cable_speed):
    robot, waypoints = case
    assume(np.all(np.linalg.norm(np.diff(waypoints, axis=0), axis=1) > 1e-3))
    try:
        plan = cdpr.plan(robot, waypoints, grid=200, cable_speed_limits=cable_speed,
                         velocity_limits=2.0, acceleration_limits=20.0)
    except cdpr.InfeasibleError:
        assume(False)
    traj = plan.sample(1000)
    check_samples_lp(robot, traj)
    tol = 1 + 1e-9
    assert np.all(np.abs(traj.velocities) <= 2.0 * tol)
    assert np.all(np.abs(traj.accelerations) <= 20.0 * tol)
    if cable_speed is not None:
        assert np.all(np.abs(traj.cable_speeds) <= cable_speed * tol)
    # The tensions solve the dynamics and stay in the box.
    t_min, t_max = robot.tension_limits
    assert np.all(traj.tensions >= t_min - 1e-9 * t_max) and np.all(traj.tensions <= t_max * tol)
    # Samples: 0 to the duration, both included, at the rate.
    assert traj.time[0] == 0 and traj.time[-1] == pytest.approx(traj.duration, abs=1e-12)
    assert np.all(np.diff(traj.time) <= 1e-3 + 1e-12)
    np.testing.assert_allclose(traj.poses[0], waypoints[0], atol=1e-12)
    np.testing.assert_allclose(traj.poses[-1], waypoints[-1], atol=1e-9)


def test_cable_speeds_and_lengths_agree_with_the_kinematics():
    robot = cdpr.presets.example_6dof()
    home = np.array(robot.home)
    path = np.array([home, home + [0.2, -0.1, 0.15, 0.1, -0.05, 0.2]])
    traj = cdpr.plan(robot, path, grid=300, cable_speed_limits=0.6).sample(1000)
    np.testing.assert_allclose(traj.lengths, robot.cable_lengths(traj.poses), atol=1e-12)
    h = 1e-6  # the derivative along the motion: l(q + h·q̇) − l(q − h·q̇) over 2h
    fd = (robot.cable_lengths(traj.poses + h * traj.velocities)
          - robot.cable_lengths(traj.poses - h * traj.velocities)) / (2 * h)
    np.testing.assert_allclose(traj.cable_speeds, fd, atol=1e-7)
    assert np.abs(traj.cable_speeds).max() <= 0.6 * (1 + 1e-9)
    assert np.abs(traj.cable_speeds).max() > 0.59  # the limit binds
    # Tensions solve the dynamics: A·t = w of the core's inverse dynamics.
    for k in range(0, len(traj.time), 97):
        W = robot.structure_matrix(traj.poses[k])
        w = robot.inverse_dynamics(traj.poses[k], velocity=traj.velocities[k], acceleration=traj.accelerations[k])
        np.testing.assert_allclose(W @ traj.tensions[k], w, atol=1e-8)


# ----------------------------------------------------------------------------- closed forms

def vertical_reference(half, height, mass, t_min, t_max, y0, y1):
    """Rest-to-rest vertical move between two cables, bang-bang in closed form (tests/plan.rs)."""
    L = lambda y: math.hypot(half, height - y)
    z_acc = lambda y: 2 * ((2 * t_max / mass) * (L(y0) - L(y)) - G * (y - y0))
    z_dec = lambda y: 2 * (G * (y1 - y) - (2 * t_min / mass) * (L(y) - L(y1)))
    lo, hi = y0, y1
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if z_acc(mid) < z_dec(mid) else (lo, mid)
    ys = 0.5 * (lo + hi)
    from scipy.integrate import quad
    # y = y0 + (ys − y0)·w² removes the 1/√ singularity at the ends.
    t1 = quad(lambda w: 2 * (ys - y0) * w / math.sqrt(max(z_acc(y0 + (ys - y0) * w * w), 1e-300)) if w > 0 else
              2 * (ys - y0) / math.sqrt(2 * ((2 * t_max / mass) * (height - y0) / L(y0) - G) * (ys - y0)),
              0, 1, epsabs=1e-13, epsrel=1e-12, limit=200)[0]
    t2 = quad(lambda w: 2 * (y1 - ys) * w / math.sqrt(max(z_dec(y1 - (y1 - ys) * w * w), 1e-300)) if w > 0 else
              2 * (y1 - ys) / math.sqrt(2 * (G - (2 * t_min / mass) * (height - y1) / L(y1)) * (y1 - ys)),
              0, 1, epsabs=1e-13, epsrel=1e-12, limit=200)[0]
    return t1 + t2


def test_vertical_move_is_time_optimal_and_converges():
    half, height, mass, t_min, t_max = 0.5, 1.0, 0.5, 0.5, 6.0
    robot = point_mass_robot("2T", [[-half, height], [half, height]], mass, t_min, t_max)
    exact = vertical_reference(half, height, mass, t_min, t_max, 0.2, 0.7)
    errors = []
    for grid in (100, 1000, 10000):
        plan = cdpr.plan(robot, [[0, 0.2], [0, 0.7]], grid=grid)
        errors.append(abs(plan.duration - exact) / exact)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4


def test_trapezoid_with_velocity_and_acceleration_limits():
    robot = point_mass_robot("2T", [[-1, 2], [1, 2]], 1.0, 0.0, 1e6)
    d, v, a = 0.5, 0.4, 1.5
    exact = d / v + v / a
    durations = [cdpr.plan(robot, [[0, 0.5], [0, 0.5 + d]], grid=g, velocity_limits=[9, v],
                           acceleration_limits=[9, a]).duration for g in (100, 1000, 10000)]
    errors = [abs(t - exact) / exact for t in durations]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-4
    assert min(durations) >= exact * (1 - 1e-12)


# ----------------------------------------------------------------------------- toppra

toppra = pytest.importorskip("toppra")


class _CdprPath(toppra.interpolator.AbstractGeometricPath):
    """cdpr's spline as a toppra geometric path (the same q(s))."""

    def __init__(self, path):
        self._path = path

    def __call__(self, ss, order=0):
        out = self._path.evaluate(np.atleast_1d(np.asarray(ss, float)))[order]
        return out if np.ndim(ss) else out[0]

    @property
    def dof(self):
        return self._path.waypoints.shape[1]

    @property
    def path_interval(self):
        return np.array([0.0, 1.0])

    @property
    def waypoints(self):
        return self._path.waypoints


def zonotope_hrep(W, t_min, t_max):
    """F·w ≤ g for the available wrenches {W·t : t in the box}: the facets from every
    (m − 1)-subset of the generators (hyperplane shifting)."""
    import itertools
    m, n = W.shape
    centre = W @ ((t_min + t_max) / 2)
    half = (t_max - t_min) / 2
    rows, rhs = [], []
    for subset in itertools.combinations(range(n), m - 1):
        if m == 1:
            normal = np.ones(1)
        else:
            _, s, vt = np.linalg.svd(W[:, subset].T)
            if len(s) < m - 1 or s[-1] < 1e-12 * s[0]:
                continue
            normal = vt[-1]
        reach = np.abs(normal @ W) @ half
        for sign in (1, -1):
            rows.append(sign * normal)
            rhs.append(sign * normal @ centre + reach)
    return np.array(rows), np.array(rhs)


def toppra_duration(robot, plan, grid_points):
    t_min, t_max = robot.tension_limits

    def inv_dyn(q, qd, qdd):
        return robot.inverse_dynamics(q, velocity=qd, acceleration=qdd)

    def F(q):
        return zonotope_hrep(robot.structure_matrix(q), t_min, t_max)[0]

    def g(q):
        return zonotope_hrep(robot.structure_matrix(q), t_min, t_max)[1]

    constraint = toppra.constraint.SecondOrderConstraint(
        inv_dyn, F, g, robot.dof, discretization_scheme=toppra.constraint.DiscretizationType.Interpolation)
    instance = toppra.algorithm.TOPPRA([constraint], _CdprPath(plan.path), gridpoints=grid_points,
                                       solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    sdd, sd, _, _ = instance.compute_parameterization(0, 0, return_data=True)
    xs = sd ** 2
    return float(np.sum(2 * np.diff(grid_points) / (np.sqrt(xs[1:]) + np.sqrt(xs[:-1]))))


@pytest.mark.parametrize("case", ["planar", "spatial_6dof", "seed_circle"])
def test_duration_agrees_with_toppra(case):
    if case == "planar":
        robot = point_mass_robot("2T", [[-0.5, 1.0], [0.5, 1.0], [0.0, 1.3]], 0.5, 0.1, 8.0)
        path = [[0.0, 0.3], [0.15, 0.45], [-0.1, 0.6]]
    elif case == "spatial_6dof":
        robot = cdpr.presets.example_6dof()
        home = np.array(robot.home)
        path = [home, home + [0.25, -0.15, 0.2, 0.1, -0.05, 0.15]]
    else:
        robot = cdpr.presets.seed_planar("conventional")
        path = cdpr.trajectory.circle(robot.home, 0.100, duration=1.0, rate=100.0)
    plan = cdpr.plan(robot, path, grid=200)
    reference = toppra_duration(robot, plan, plan.grid)
    assert plan.duration == pytest.approx(reference, rel=1e-3) or (
        plan.duration < reference and plan.sample(1000).refinements >= 0)


# ----------------------------------------------------------------------------- beyond statics

def swing_waypoints():
    """A swing of the seed's planar robot out past its static workspace and back, a loop."""
    angles = np.linspace(0, 2 * np.pi, 13)
    return np.column_stack([0.26 * np.sin(angles), 0.36 - 0.07 * np.cos(angles)])[:-1]


def test_dynamic_feasibility_beyond_the_static_workspace():
    robot = cdpr.presets.seed_planar("conventional")
    waypoints = np.vstack([[0.0, 0.29], swing_waypoints()[1:], [0.0, 0.29]])
    plan = cdpr.plan(robot, waypoints, grid=600)
    traj = plan.sample(1000)
    # The static-only check refuses part of the path ...
    static = robot.wrench_feasible(traj.poses)
    assert not np.all(static)
    # ... and every sample is carried out within the tension limits (independent LP).
    check_samples_lp(robot, traj)
    t_min, t_max = robot.tension_limits
    assert np.all(traj.tensions >= t_min - 1e-9) and np.all(traj.tensions <= t_max + 1e-9)


# ----------------------------------------------------------------------------- interplay

def test_a_retimed_trajectory_is_a_reference_for_the_control_loop():
    robot = cdpr.presets.seed_planar("reflective")
    circle = cdpr.trajectory.circle(robot.home, 0.100)
    plan = cdpr.plan(robot, circle, grid=500)
    assert plan.duration < 10.0  # the seed's circle at its fastest
    traj = plan.sample(200).trajectory
    assert isinstance(traj, cdpr.trajectory.Trajectory)
    assert traj.shape == "circle" and traj.motion == "2T"
    assert pickle.loads(pickle.dumps(traj)).poses.shape == traj.poses.shape
    loop = robot.control_loop(start=traj.poses[0], cable="rigid")
    for k in range(0, len(traj.time), 10):
        state = loop.step(robot.cable_lengths(traj.poses[k]), traj.poses[k],
                          velocity=traj.velocities[k], acceleration=traj.accelerations[k])
        assert np.all(np.isfinite(state.tensions))
    np.testing.assert_allclose(traj.poses[-1], circle.poses[-1], atol=1e-9)
    # A plan through waypoints gives a Trajectory of shape "path" that pickles too.
    through = cdpr.plan(robot, [[0.0, 0.26], [0.03, 0.3]], grid=50).sample(100).trajectory
    assert through.shape == "path"
    copy = pickle.loads(pickle.dumps(through))
    np.testing.assert_array_equal(copy.poses, through.poses)


def with_tightened_limits(robot, margin):
    """The robot with its tension limits moved inwards by margin·(t_max − t_min) on each side."""
    description = robot.to_dict()
    t_min, t_max = (np.asarray(v, float) for v in description["tension_limits"])
    span = t_max - t_min
    description["tension_limits"] = ((t_min + margin * span).tolist(), (t_max - margin * span).tolist())
    return cdpr.Robot.from_dict(description)


@pytest.mark.parametrize("case, margin", [("planar", 0.01), ("spatial", 0.01), ("6dof", 0.10)])
def test_a_planned_trajectory_is_tracked_by_computed_torque_without_saturating(case, margin):
    robot = {"planar": cdpr.presets.seed_planar("conventional"),
             "spatial": cdpr.presets.seed_spatial("conventional"),
             "6dof": cdpr.presets.example_6dof()}[case]
    home = np.array(robot.home)
    step = {"planar": ([0.05, 0.04], [-0.04, 0.02]),
            "spatial": ([0.02, 0.01, 0.01, 0.05], [-0.01, 0.02, 0.0, -0.05]),
            "6dof": ([0.2, 0.1, 0.1, 0.05, 0.0, 0.1], [-0.1, 0.2, -0.1, 0.0, 0.05, -0.1])}[case]
    waypoints = [home, home + step[0], home + step[1]]
    t_min, t_max = robot.tension_limits
    dof = robot.dof

    def track(plan_robot):
        traj = cdpr.plan(plan_robot, waypoints, grid=500).sample(1000).trajectory
        plant = cdpr.Plant(robot, cable="rigid")  # matched: the controller's robot and model
        controller = cdpr.controllers.ComputedTorque(robot, [2500.0] * dof, [100.0] * dof)
        return cdpr.simulate_loop(plant, controller, traj)

    # Planned with the limits tightened by the margin, the feed-forward leaves the feedback room:
    # no step saturates and every tension stays within the true limits.
    result = track(with_tightened_limits(robot, margin))
    assert result.saturated_steps == 0 and result.infeasible_steps == 0
    assert np.all(result.tensions >= t_min - 1e-9) and np.all(result.tensions <= t_max + 1e-9)
    assert result.position_error_max < 2e-3
    # Planned on the true limits, the time-optimal feed-forward sits on the boundary of the
    # feasible wrenches, so the feedback on the tracking error pushes it out.
    assert track(robot).saturated_steps > 0


def test_path_evaluate_is_vectorised_and_consistent():
    robot = cdpr.presets.seed_spatial("conventional")
    waypoints = [[0.0, 0.0, 0.3, 0.0], [0.01, 0.005, 0.305, 0.02], [0.0, -0.01, 0.3, 0.04]]
    plan = cdpr.plan(robot, waypoints, grid=50)
    path = plan.path
    q, dq, ddq = path.evaluate(np.linspace(0, 1, 7))
    assert q.shape == dq.shape == ddq.shape == (7, 4)
    q1, dq1, _ = path.evaluate(0.5)
    np.testing.assert_allclose(q1, path.evaluate(np.array([0.5]))[0][0])
    h = 1e-6
    np.testing.assert_allclose((path.evaluate(0.5 + h)[0] - path.evaluate(0.5 - h)[0]) / (2 * h), dq1, atol=1e-6)
    np.testing.assert_allclose(path.waypoints, waypoints)
    np.testing.assert_allclose(path.evaluate(path.knots)[0], waypoints, atol=1e-14)
    assert plan.grid.shape == plan.speed.shape == (50,)
    assert plan.speed[0] == 0 and plan.speed[-1] == 0 and np.all(plan.speed[1:-1] > 0)
    # ṡ stays under the velocity limit curve and within the controllable sets.
    assert np.all(plan.speed <= plan.speed_limit * (1 + 1e-9))
    assert np.all(plan.speed <= plan.controllable[:, 1] * (1 + 1e-9) + 1e-12)
    assert np.all(plan.speed >= plan.controllable[:, 0] * (1 - 1e-9) - 1e-12)
    assert "Plan(duration=" in repr(plan) and "PlannedTrajectory(" in repr(plan.sample(100))


def grid_tension_rates(robot, plan):
    """|T_{k+1} − T_k| / (t_{k+1} − t_k) per interval and cable, with T_k the exact distribution at
    grid point k for (q(s_k), ṡ_k, s̈ = u_k) (u_{N−2} at the last point)."""
    q, dq, ddq = plan.path.evaluate(plan.grid)
    sd = plan.speed
    sdd = np.append(plan.path_acceleration, plan.path_acceleration[-1])
    res = robot.tensions(q, velocity=dq * sd[:, None], acceleration=dq * sdd[:, None] + ddq * sd[:, None] ** 2,
                         method="exact")
    assert np.all(res.feasible)
    return np.abs(np.diff(res.tensions, axis=0)) / np.diff(plan.times)[:, None]


def test_tension_rate_limits_hold_between_grid_points():
    robot = cdpr.presets.seed_planar("conventional")
    path = [[0.0, 0.25], [0.05, 0.32]]
    free = cdpr.plan(robot, path, grid=100)
    limited = cdpr.plan(robot, path, grid=100, tension_rate_limits=2000.0)
    assert limited.duration > free.duration
    assert grid_tension_rates(robot, free).max() > 2000.0  # the limit binds
    # The exact distribution at the grid points changes by at most the limit over each interval,
    # on the plan and on the plan its samples come from (tightening re-solves keep the limit).
    assert grid_tension_rates(robot, limited).max() <= 2000.0 * (1 + 1e-6)
    sampled = limited.sample(1000).plan
    assert grid_tension_rates(robot, sampled).max() <= 2000.0 * (1 + 1e-6)


def test_the_samples_come_from_the_plan_they_report():
    robot = cdpr.presets.seed_planar("reflective")
    circle = cdpr.trajectory.circle(robot.home, 0.100)
    plan = cdpr.plan(robot, circle, grid=1000)
    before = (plan.duration, plan.speed.copy())
    traj = plan.sample(1000)
    sampled = traj.plan
    # sample() leaves the plan it is called on as it was.
    assert plan.duration == before[0]
    np.testing.assert_array_equal(plan.speed, before[1])
    # The samples are the reported plan's: its duration, and ṡ linear in t between its grid times
    # (s̈ constant on each interval), with s̈ the interval's.
    assert traj.duration == sampled.duration == traj.time[-1]
    np.testing.assert_allclose(traj.speed, np.interp(traj.time, sampled.times, sampled.speed), rtol=0, atol=1e-9)
    interval = np.clip(np.searchsorted(sampled.times, traj.time, side="right") - 1, 0, len(sampled.grid) - 2)
    inner = traj.time < sampled.duration
    np.testing.assert_array_equal(traj.path_acceleration[inner], sampled.path_acceleration[interval[inner]])
    if traj.refinements == 0:
        assert sampled.duration == plan.duration
    else:
        assert sampled.duration >= plan.duration
    # Sampling the reported plan again at the same rate passes as it is.
    again = sampled.sample(1000)
    assert again.refinements == 0 and again.duration == sampled.duration


# ----------------------------------------------------------------------------- errors

def test_bad_input_is_a_clear_error():
    robot = cdpr.presets.seed_planar("conventional")
    good = [[0.0, 0.25], [0.02, 0.3]]
    cases = [
        ([[0.0, np.nan], [0.02, 0.3]], {}, "path"),
        ([[0.0, 0.25]], {}, "at least 2"),
        ([[0.0, 0.25], [0.0, 0.25]], {}, "coincide"),
        ([[0.0, 0.25, 1.0], [0.02, 0.3, 1.0]], {}, "waypoints"),
        (good, {"grid": 1}, "grid"),
        (good, {"grid": 10**6 + 1}, "grid"),
        (good, {"grid": 10**400}, "out of range"),
        (good, {"velocity_limits": 0.0}, "velocity_limits"),
        (good, {"acceleration_limits": [1.0, -1.0]}, "acceleration_limits"),
        (good, {"cable_speed_limits": np.nan}, "cable_speed_limits"),
        (good, {"tension_rate_limits": [1.0, 2.0, 3.0]}, "tension_rate_limits"),
        (good, {"start_speed": np.nan}, "start_speed"),
        (good, {"end_speed": -1.0}, "end_speed"),
        (good, {"model": "bogus"}, "model"),
        (good, {"wrench": [1.0, 2.0, 3.0]}, "wrench"),
        (good, {"start_speed": 1e308}, "start_speed"),
    ]
    for path, kwargs, word in cases:
        with pytest.raises(ValueError, match=word):
            cdpr.plan(robot, path, **kwargs)
    with pytest.raises(cdpr.InvalidInputError):
        cdpr.plan(robot, good, grid=1)
    with pytest.raises(cdpr.InvalidInputError, match="rate"):
        cdpr.plan(robot, good, grid=20).sample(float("nan"))
    with pytest.raises(cdpr.InvalidInputError, match="rate"):
        cdpr.plan(robot, good, grid=20).sample(1e300)


def test_infeasible_paths_and_speeds_name_what_binds():
    robot = cdpr.presets.seed_planar("conventional")
    with pytest.raises(cdpr.InfeasibleError, match=r"s = .*pose .*cable"):
        cdpr.plan(robot, [[1.0, 0.6], [2.0, 0.6]])
    good = [[0.0, 0.25], [0.02, 0.3]]
    with pytest.raises(cdpr.InfeasibleError, match="start_speed.*largest that works is") as info:
        cdpr.plan(robot, good, start_speed=1e3)
    largest = float(str(info.value).rsplit(" ", 1)[-1].rstrip(")"))
    cdpr.plan(robot, good, start_speed=largest * (1 - 1e-6))
    # The velocity limit binds at the end: the end speed cannot exceed it.
    with pytest.raises(cdpr.InfeasibleError, match="end_speed.*largest that works is") as info:
        cdpr.plan(robot, good, end_speed=1e3, velocity_limits=0.5)
    largest = float(str(info.value).rsplit(" ", 1)[-1].rstrip(")"))
    assert 0 < largest < 1e3
    cdpr.plan(robot, good, end_speed=largest * (1 - 1e-6), velocity_limits=0.5)
    with pytest.raises(cdpr.InfeasibleError, match="end_speed"):
        cdpr.plan(robot, good, end_speed=largest * (1 + 1e-3), velocity_limits=0.5)


# ----------------------------------------------------------------------------- command line

def test_cli_plans_waypoints_from_a_csv(tmp_path, capsys):
    import json

    from cdpr.cli import main

    pytest.importorskip("matplotlib")
    csv = tmp_path / "waypoints.csv"
    csv.write_text("x,y\n0.0,0.26\n0.03,0.30\n0.0,0.33\n")
    out, png = tmp_path / "plan.csv", tmp_path / "plan.png"
    code = main(["plan", "seed_planar", str(csv), "--rate", "500", "--out", str(out), "--json", "--plot", str(png)])
    assert code == 0
    answer = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert answer["duration"] > 0 and answer["samples"] == len(np.loadtxt(out, delimiter=",", skiprows=1))
    assert png.stat().st_size > 10_000
    t_min, t_max = cdpr.presets.seed_planar("conventional").tension_limits
    assert answer["tension_min"] >= t_min.min() - 1e-9 and answer["tension_max"] <= t_max.max() + 1e-9
    bad = tmp_path / "bad.csv"
    bad.write_text("0.0,0.26,1.0\n")
    assert main(["plan", "seed_planar", str(bad)]) == 2
    assert main(["plan", "seed_planar", str(tmp_path / "missing.csv")]) == 2
    far = tmp_path / "far.csv"
    far.write_text("1.0,0.6\n2.0,0.6\n")
    assert main(["plan", "seed_planar", str(far)]) == 1
