"""The seed's tracking-error study (§4): trajectories, ``cdpr.tracking_error`` and the table.

The reference trajectories are rebuilt here from the conventions (Bernstein form of the
4th-order Bézier time law, circle and rhombus by hand), and the tracking error is recomputed
from the public per-pose API, independently of the library's batch ``track``.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from cdpr import presets, study
from cdpr import trajectory as traj

AXES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
SQRT2 = math.sqrt(2.0)


# -- references -----------------------------------------------------------------------------------


def bezier_time_law(tau):
    """s, ds/dτ, d²s/dτ² of the Bézier curve with control values (0, 0, ½, 1, 1)."""
    p = np.array([0.0, 0.0, 0.5, 1.0, 1.0])
    tau = np.asarray(tau, float)

    def bernstein(n, k):
        return math.comb(n, k) * tau**k * (1 - tau) ** (n - k)

    s = sum(p[k] * bernstein(4, k) for k in range(5))
    ds = 4 * sum((p[k + 1] - p[k]) * bernstein(3, k) for k in range(4))
    d2s = 12 * sum((p[k + 2] - 2 * p[k + 1] + p[k]) * bernstein(2, k) for k in range(3))
    return s, ds, d2s


def reference(shape, centre, size, plane, duration, rate):
    """Positions, velocities, accelerations (N, 3) and the path parameter u ∈ [0, 4] (rhombus)."""
    n = int(round(duration * rate)) + 1
    t = np.linspace(0.0, duration, n)
    s, ds, d2s = bezier_time_law(t / duration)
    sd, sdd = ds / duration, d2s / duration**2
    c = np.zeros(3)
    c[: min(3, len(centre))] = centre[:3] if len(centre) > 2 else centre[:2]
    e1, e2 = np.zeros(3), np.zeros(3)
    i, j = AXES[plane]
    e1[i], e2[j] = 1.0, 1.0
    if shape == "circle":
        r = size / 2
        th = -math.pi / 2 + 2 * math.pi * s
        thd, thdd = 2 * math.pi * sd, 2 * math.pi * sdd
        radial = np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2
        tangent = -np.sin(th)[:, None] * e1 + np.cos(th)[:, None] * e2
        pos = c + r * radial
        vel = r * thd[:, None] * tangent
        acc = r * thdd[:, None] * tangent - r * (thd**2)[:, None] * radial
        return t, pos, vel, acc, None
    a = size / SQRT2
    vertices = np.array([c - a * e2, c + a * e1, c + a * e2, c - a * e1, c - a * e2])
    u = 4 * s
    k = np.minimum(np.floor(u).astype(int), 3)
    edge = vertices[k + 1] - vertices[k]
    pos = vertices[k] + (u - k)[:, None] * edge
    vel = 4 * sd[:, None] * edge
    acc = 4 * sdd[:, None] * edge
    return t, pos, vel, acc, u


def centre_of(robot_kind):
    return (0.0, 0.30) if robot_kind == "planar" else (0.0, 0.0, 0.30, 0.0)


SEED_RUNS = [("planar", "circle"), ("planar", "rhombus"), ("spatial", "circle"), ("spatial", "rhombus")]


def seed_trajectory(kind, shape, centre=None, **kwargs):
    make = traj.circle if shape == "circle" else traj.rhombus
    return make(centre or centre_of(kind), study.SEED_SIZES[(kind, shape)], **kwargs)


def robot_of(kind, design="conventional", **kwargs):
    return presets.seed_planar(design, **kwargs) if kind == "planar" else presets.seed_spatial(design, **kwargs)


# -- trajectories ---------------------------------------------------------------------------------


@pytest.mark.parametrize("duration, rate", [(10.0, 100.0), (2.0, 50.0), (1.5, 20.0), (0.1, 1000.0)])
@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_sample_count_and_times(make, duration, rate):
    tr = make((0.0, 0.3), 0.1, duration=duration, rate=rate)
    n = int(round(duration * rate)) + 1
    assert tr.poses.shape == (n, 2) and tr.velocities.shape == (n, 2) and tr.accelerations.shape == (n, 2)
    np.testing.assert_allclose(tr.time, np.arange(n) / rate, rtol=0, atol=1e-12)
    assert tr.time[0] == 0.0 and abs(tr.time[-1] - duration) < 1e-12


def test_bezier_time_law_is_the_smoothstep():
    # Independent check of the reference itself: (0, 0, ½, 1, 1) gives 3τ² − 2τ³.
    tau = np.linspace(0, 1, 11)
    s, ds, d2s = bezier_time_law(tau)
    np.testing.assert_allclose(s, 3 * tau**2 - 2 * tau**3, atol=1e-15)
    np.testing.assert_allclose(ds, 6 * tau - 6 * tau**2, atol=1e-14)
    np.testing.assert_allclose(d2s, 6 - 12 * tau, atol=1e-13)


@pytest.mark.parametrize("shape", ["circle", "rhombus"])
@pytest.mark.parametrize("centre, plane", [
    ((0.0, 0.3), "xy"),
    ((0.01, -0.02, 0.3, 0.2), "xy"),
    ((0.01, -0.02, 0.3, 0.2), "xz"),
    ((0.01, -0.02, 0.3, 0.2), "yz"),
    ((0.01, -0.02, 0.3, 0.05, -0.04, 0.2), "xz"),
])
def test_trajectory_matches_the_hand_reference(shape, centre, plane):
    size = 0.15 if shape == "circle" else 0.075
    make = traj.circle if shape == "circle" else traj.rhombus
    tr = make(centre, size, plane=plane, duration=4.0, rate=50.0)
    t, pos, vel, acc, u = reference(shape, np.array(centre), size, plane, 4.0, 50.0)
    dims = 2 if len(centre) == 2 else 3
    np.testing.assert_allclose(tr.time, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.positions, pos[:, :dims], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.poses[:, dims:], np.tile(centre[dims:], (len(t), 1)), rtol=0, atol=0)
    np.testing.assert_array_equal(tr.velocities[:, dims:], 0.0)
    np.testing.assert_array_equal(tr.accelerations[:, dims:], 0.0)
    # Velocities and accelerations; on the rhombus not at its corners (the path turns there).
    keep = np.ones(len(t), bool) if u is None else np.abs(u - np.round(u)) > 1e-9
    np.testing.assert_allclose(tr.velocities[keep, :dims], vel[keep, :dims], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.accelerations[keep, :dims], acc[keep, :dims], rtol=0, atol=1e-12)
    assert tr.shape == shape and tr.plane == plane and tr.size == size
    assert tr.motion == {2: "2T", 4: "1R3T", 6: "3R3T"}[len(centre)]


@pytest.mark.parametrize("make, size", [(traj.circle, 0.1), (traj.rhombus, 0.05)])
def test_start_point(make, size):
    tr = make((0.02, 0.3), size)
    below = size / 2 if make is traj.circle else size / SQRT2
    np.testing.assert_allclose(tr.positions[0], [0.02, 0.3 - below], rtol=0, atol=1e-15)
    np.testing.assert_allclose(tr.positions[-1], [0.02, 0.3 - below], rtol=0, atol=1e-15)


@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
def test_runs_counter_clockwise(make, plane):
    centre = (0.01, 0.02, 0.3, 0.0)
    tr = make(centre, 0.1, plane=plane)
    i, j = AXES[plane]
    rel = tr.positions - np.array(centre[:3])
    angle = np.unwrap(np.arctan2(rel[:, j], rel[:, i]))
    assert np.all(np.diff(angle) >= -1e-12)  # first axis towards the second
    np.testing.assert_allclose(angle[-1] - angle[0], 2 * math.pi, atol=1e-9)
    k = 3 - i - j
    np.testing.assert_allclose(tr.positions[:, k], centre[k], atol=0)  # stays in the plane


@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_velocity_is_zero_at_both_ends(make):
    tr = make((0.0, 0.0, 0.3, 0.0), 0.1, plane="xz")
    np.testing.assert_allclose(tr.velocities[[0, -1]], 0.0, atol=1e-15)
    assert np.linalg.norm(tr.velocities[len(tr.time) // 4]) > 0.01
    # The acceleration is not zero there (s''(0) = 6/T²): the velocity is not trivially zero.
    assert np.linalg.norm(tr.accelerations[0]) > 1e-3


@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_velocities_and_accelerations_are_finite_differences_of_the_poses(make):
    tr = make((0.0, 0.0, 0.3, 0.1), 0.15, duration=10.0, rate=100.0)
    dt = 0.01
    fd_vel = (tr.poses[2:] - tr.poses[:-2]) / (2 * dt)
    fd_acc = (tr.poses[2:] - 2 * tr.poses[1:-1] + tr.poses[:-2]) / dt**2
    keep = np.ones(len(fd_vel), bool)
    if make is traj.rhombus:  # skip the samples next to the corners, where the path turns
        speed = tr.velocities[1:-1]
        turn = np.abs(np.diff(np.sign(np.round(speed[:, :2] / 1e-9)), axis=0)).sum(axis=1) > 0
        near = np.convolve(turn.astype(float), np.ones(5), mode="same") > 0
        keep[: len(near)] &= ~near
        keep[1:][: len(near)] &= ~near
        assert keep.sum() > 950
    vmax = np.abs(tr.velocities).max()
    amax = np.abs(tr.accelerations).max()
    np.testing.assert_allclose(fd_vel[keep], tr.velocities[1:-1][keep], rtol=0, atol=1e-4 * vmax)
    np.testing.assert_allclose(fd_acc[keep], tr.accelerations[1:-1][keep], rtol=0, atol=1e-3 * amax)


def test_rhombus_vertices():
    side = 0.05
    centre = np.array([0.01, 0.3])
    tr = traj.rhombus(centre, side, duration=10.0, rate=100.0)
    a = side / SQRT2
    rel = tr.positions - centre
    # Every sample lies on |x| + |y| = s/√2 (a square turned 45°), ...
    np.testing.assert_allclose(np.abs(rel).sum(axis=1), a, atol=1e-12)
    # ... the middle sample (s = ½) is the top vertex, and the path reaches all four.
    np.testing.assert_allclose(rel[500], [0.0, a], atol=1e-12)
    step = np.linalg.norm(np.diff(tr.positions, axis=0), axis=1).max()
    for vertex in ([a, 0.0], [0.0, a], [-a, 0.0], [0.0, -a]):
        assert np.linalg.norm(rel - vertex, axis=1).min() < step
    assert rel[:, 0].max() <= a + 1e-15 and rel[:, 1].min() >= -a - 1e-15


def test_spatial_circle_in_the_xz_plane():
    tr = traj.circle((0.01, 0.02, 0.3, 0.2), 0.15, plane="xz")
    np.testing.assert_allclose(tr.poses[0], [0.01, 0.02, 0.3 - 0.075, 0.2], atol=1e-15)
    np.testing.assert_allclose(tr.poses[:, 1], 0.02, atol=0)  # y fixed
    np.testing.assert_allclose(tr.poses[:, 3], 0.2, atol=0)  # φz fixed
    assert tr.poses[10, 0] > 0.01  # from the bottom towards +x: counter-clockwise in x–z
    np.testing.assert_allclose(np.linalg.norm(tr.positions[:, [0, 2]] - [0.01, 0.3], axis=1), 0.075, atol=1e-12)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(centre=(0.0, 0.3), size=0.1, plane="xz"), "plane"),
    (dict(centre=(0.0, 0.0, 0.3, 0.0), size=0.1, plane="zx"), "plane"),
    (dict(centre=(0.0, 0.0, 0.3), size=0.1), "centre"),
    (dict(centre=(0.0, 0.0, 0.3, 0.0, 0.0), size=0.1), "centre"),
    (dict(centre=(0.0, math.nan), size=0.1), "centre"),
    (dict(centre=(0.0, 0.3), size=-0.1), "size"),
    (dict(centre=(0.0, 0.3), size=0.0), "size"),
    (dict(centre=(0.0, 0.3), size=math.inf), "size"),
    (dict(centre=(0.0, 0.3), size=0.1, rate=0.0), "rate"),
    (dict(centre=(0.0, 0.3), size=0.1, duration=-1.0), "duration"),
    (dict(centre=(0.0, 0.3), size=0.1, duration=0.015), "duration"),
    (dict(centre=(0.0, 0.3), size=0.1, motion="1R3T"), "centre"),
    (dict(centre=(0.0, 0.3), size=0.1, motion="4T"), "motion"),
])
@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_bad_trajectory_inputs(make, kwargs, pattern):
    kwargs = dict(kwargs)
    centre, size = kwargs.pop("centre"), kwargs.pop("size")
    with pytest.raises(ValueError, match=pattern):
        make(centre, size, **kwargs)


def test_three_vector_centre_with_motion():
    tr = traj.circle((0.0, 0.0, 0.3), 0.1, motion="3T", plane="xz")
    assert tr.motion == "3T" and tr.poses.shape == (1001, 3)
    tr = traj.circle((0.0, 0.3, 0.1), 0.1, motion="1R2T")
    assert tr.motion == "1R2T" and tr.positions.shape == (1001, 2)
    np.testing.assert_array_equal(tr.poses[:, 2], 0.1)


# -- tracking error -------------------------------------------------------------------------------


def path_distance_reference(tr, points):
    """Distance of 3-D points to the circle or rhombus of ``tr`` (by hand)."""
    c = np.zeros(3)
    c[: 2 if tr.motion in ("2T", "1R2T") else 3] = tr.centre[: 2 if tr.motion in ("2T", "1R2T") else 3]
    p = np.zeros((len(points), 3))
    p[:, : points.shape[1]] = points
    i, j = AXES[tr.plane]
    k = 3 - i - j
    rel = p - c
    if tr.shape == "circle":
        rho = np.hypot(rel[:, i], rel[:, j])
        return np.hypot(rho - tr.size / 2, rel[:, k])
    a = tr.size / SQRT2
    e1, e2 = np.eye(3)[i], np.eye(3)[j]
    v = [-a * e2, a * e1, a * e2, -a * e1, -a * e2]
    best = np.full(len(p), np.inf)
    for v0, v1 in zip(v[:-1], v[1:]):
        d = v1 - v0
        w = np.clip(((rel - v0) @ d) / (d @ d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(rel - v0 - w[:, None] * d, axis=1))
    return best


def tracking_reference(robot, tr, controller="point", every=25):
    """q_a from the per-pose API: l_real(q_a) = l_real(home) + l_ctrl(q_d) − l_ctrl(home)."""
    home = tr.centre
    base = robot.cable_lengths(home, model="pulley")
    ctrl_home = robot.cable_lengths(home, model=controller)
    rows = range(0, len(tr.time), every)
    actual = []
    for k in rows:
        q_d = tr.poses[k]
        target = base + robot.cable_lengths(q_d, model=controller) - ctrl_home
        fk = robot.forward_kinematics(target, model="pulley", guess=q_d)
        assert fk.converged or fk.residual < 1e-6  # least squares for n > dof: converged to a minimum
        actual.append(fk.pose)
    return np.array(list(rows)), np.array(actual)


@pytest.mark.parametrize("kind, shape", SEED_RUNS)
def test_tracking_error_matches_a_per_pose_reference(kind, shape):
    robot = robot_of(kind)
    tr = seed_trajectory(kind, shape)
    result = cdpr.tracking_error(robot, tr)
    rows, actual = tracking_reference(robot, tr)
    np.testing.assert_allclose(result.actual[rows], actual, rtol=0, atol=1e-9)
    dims = tr.positions.shape[1]
    np.testing.assert_allclose(result.error, np.linalg.norm(result.actual[:, :dims] - tr.positions, axis=1),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(result.path_error, path_distance_reference(tr, result.actual[:, :dims]),
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result.desired, tr.poses)
    np.testing.assert_array_equal(result.time, tr.time)
    assert result.max == result.error.max() and result.mean == pytest.approx(result.error.mean(), abs=0)
    assert result.path_max == result.path_error.max()


@pytest.mark.parametrize("shape", ["circle", "rhombus"])
def test_planar_conventional_error_is_several_mm(shape):
    result = cdpr.tracking_error(presets.seed_planar(), seed_trajectory("planar", shape))
    assert 1e-3 < result.max < 20e-3, result.max
    assert 0.2e-3 < result.mean < result.max
    # Calibrated at the centre: a command that returns there has no error.
    at_home = cdpr.tracking_error(presets.seed_planar(), traj.circle((0.0, 0.3), 1e-9, duration=1.0, rate=10.0))
    assert at_home.max < 1e-9


@pytest.mark.parametrize("kind, shape", SEED_RUNS)
def test_reflective_design_has_no_error(kind, shape):
    result = cdpr.tracking_error(robot_of(kind, "reflective"), seed_trajectory(kind, shape))
    assert result.max < 1e-9, result.max
    assert result.path_max < 1e-9
    # The same trajectory on the conventional design does err: the test can tell them apart.
    assert cdpr.tracking_error(robot_of(kind), seed_trajectory(kind, shape)).max > 1e-3


@pytest.mark.parametrize("kind, shape", SEED_RUNS)
def test_pulley_aware_controller_compensates_the_conventional_design(kind, shape):
    result = cdpr.tracking_error(robot_of(kind), seed_trajectory(kind, shape), controller="pulley")
    assert result.max < 1e-9, result.max


@pytest.mark.parametrize("kind, shape", SEED_RUNS)
def test_unequal_radii_give_a_small_but_real_error(kind, shape):
    robot = robot_of(kind, "reflective", platform_radius=0.025)
    result = cdpr.tracking_error(robot, seed_trajectory(kind, shape))
    assert 1e-5 < result.max < 1e-2, result.max


@pytest.mark.parametrize("kind, design, variant", [
    ("planar", "conventional", {}), ("spatial", "conventional", {}),
    ("planar", "reflective", dict(platform_radius=0.025)), ("planar", "reflective", dict(platform_sense=("ccw", "cw"))),
    ("spatial", "reflective", dict(platform_axis=(0.0, 0.0, -1.0))),
])
@pytest.mark.parametrize("shape", ["circle", "rhombus"])
def test_path_error_never_exceeds_the_error(kind, design, variant, shape):
    result = cdpr.tracking_error(robot_of(kind, design, **variant), seed_trajectory(kind, shape))
    # The desired point lies on the path, so the distance to the path is at most |p_a − p_d|.
    assert np.all(result.path_error <= result.error + 1e-15)
    assert result.path_error.max() > 1e-6  # non-trivial


def test_tilted_spatial_reflective_error_grows_with_tilt():
    robot = presets.seed_spatial("reflective", motion="3R3T")
    maxima = []
    for tilt_deg in (0.0, 0.5, 1.0, 2.0):
        centre = (0.0, 0.0, 0.30, math.radians(tilt_deg), 0.0, 0.0)
        maxima.append(cdpr.tracking_error(robot, traj.circle(centre, 0.15, duration=2.0, rate=20.0)).max)
    assert maxima[0] < 1e-9
    assert all(b > a for a, b in zip(maxima, maxima[1:])), maxima


def test_home_argument_and_mismatched_motion():
    robot = presets.seed_planar()
    tr = seed_trajectory("planar", "circle")
    default = cdpr.tracking_error(robot, tr)
    explicit = cdpr.tracking_error(robot, tr, home=(0.0, 0.30))
    np.testing.assert_array_equal(default.error, explicit.error)
    moved = cdpr.tracking_error(robot, tr, home=(0.02, 0.28))
    assert np.abs(moved.error - default.error).max() > 1e-5
    with pytest.raises(ValueError, match="trajectory"):
        cdpr.tracking_error(robot, seed_trajectory("spatial", "circle"))
    with pytest.raises(ValueError, match="controller|model"):
        cdpr.tracking_error(robot, tr, controller="exact")


# -- the study's table ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def seed_rows():
    return study.run_study(beyond=False)


def table_lines(text):
    lines = text.splitlines()
    header = lines[0].split()
    assert header[:4] == ["robot", "design", "controller", "trajectory"]
    assert set(lines[1].replace(" ", "")) == {"-"}
    return [line.split() for line in lines[2:-1]], lines[-1]


def test_study_table_has_one_row_per_seed_experiment(seed_rows):
    experiments = study.seed_experiments()
    assert len(seed_rows) == len(experiments) == 8
    text = study.format_table(seed_rows)
    cells, footer = table_lines(text)
    assert "mm" in footer
    assert len(cells) == len(experiments)
    seen = set()

    def mm(cell, value):
        """A printed cell: 3 decimals, or "<1e-6" exactly when the value is below a nanometre."""
        assert (cell == "<1e-6") == (value < 1e-6), (cell, value)
        return 0.0 if cell == "<1e-6" else float(cell)

    for row, line in zip(seed_rows, cells):
        e = row.experiment
        robot, design, controller, shape, variant, err_max, err_mean, path_max, path_mean, seed_max, seed_mean = line
        r = row.result
        err_max, err_mean = mm(err_max, 1e3 * r.max), mm(err_mean, 1e3 * r.mean)
        path_max, path_mean = mm(path_max, 1e3 * r.path_max), mm(path_mean, 1e3 * r.path_mean)
        assert (robot, design, controller, shape, variant) == (e.robot, e.design, "point", e.shape, "—")
        seen.add((robot, design, shape))
        np.testing.assert_allclose(err_max, 1e3 * r.max, atol=5.1e-4)  # printed with 3 decimals
        np.testing.assert_allclose(err_mean, 1e3 * r.mean, atol=5.1e-4)  # printed with 3 decimals
        np.testing.assert_allclose(path_max, 1e3 * r.path_max, atol=5.1e-4)  # printed with 3 decimals
        np.testing.assert_allclose(path_mean, 1e3 * r.path_mean, atol=5.1e-4)  # printed with 3 decimals
        measured = cdpr.seed.SEED_MEASURED.get((robot, design, shape))
        if measured is None:
            assert (robot, design) == ("spatial", "conventional")  # the seed did not test it
            assert (seed_max, seed_mean) == ("—", "—")
        else:
            assert (float(seed_max), float(seed_mean)) == measured
        if design == "reflective":
            assert 1e3 * r.max < 1e-6  # mm: exact to rounding
        else:
            assert 1.0 < err_max < 20.0
    assert seen == {(k, d, s) for k in ("planar", "spatial") for d in presets.DESIGNS for s in ("circle", "rhombus")}


def test_seed_measured_values_are_the_papers():
    assert cdpr.seed.SEED_MEASURED == {
        ("planar", "conventional", "circle"): (6.89, 2.24),
        ("planar", "conventional", "rhombus"): (9.00, 2.01),
        ("planar", "reflective", "circle"): (1.26, 0.28),
        ("planar", "reflective", "rhombus"): (0.76, 0.17),
        ("spatial", "reflective", "circle"): (1.64, 0.44),
        ("spatial", "reflective", "rhombus"): (1.01, 0.46),
    }
    assert study.SEED_SIZES == {("planar", "circle"): 0.100, ("planar", "rhombus"): 0.050,
                                ("spatial", "circle"): 0.150, ("spatial", "rhombus"): 0.075}


def test_study_rows_match_direct_tracking(seed_rows):
    for row in seed_rows:
        e = row.experiment
        direct = cdpr.tracking_error(robot_of(e.robot, e.design), seed_trajectory(e.robot, e.shape))
        np.testing.assert_array_equal(row.result.error, direct.error)


def test_command_line_study_seed_only():
    # Not timed: performance lives in the benchmarks. The timeout only guards against a hang.
    out = subprocess.run([sys.executable, "-m", "cdpr", "study", "--seed-only"], capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert "Tracking error" in lines[0]
    cells, _ = table_lines("\n".join(lines[1:]))
    assert len(cells) == 8
    text = out.stdout
    for measured in cdpr.seed.SEED_MEASURED.values():
        assert f"{measured[0]:.2f}" in text and f"{measured[1]:.2f}" in text
    assert "pulley-aware" not in text  # --seed-only: nothing beyond the seed


def test_error_map_marks_failed_poses_nan_and_counts_them():
    # The grid reaches into the left frame pulley (centre (-0.283, 0.6), radius 30 mm), where the
    # pulley geometry is undefined: NaN there, counted, and the rest of the map is computed.
    robot = cdpr.presets.seed_planar()
    m = cdpr.study.error_map(robot, bounds=[(-0.30, -0.26), (0.50, 0.62)], resolution=0.01)
    assert m.failed > 0
    assert m.failed == int(np.isnan(m.error).sum())
    assert np.isfinite(m.error).sum() > 0
