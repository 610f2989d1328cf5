"""The pulley model (``model="pulley"``) from Python, against independent references.

Every reference value is computed here with plain numpy/trigonometry (hand-derived tangent
geometry), never with the library. See the conventions: fixed planar pulleys, swivel
pulleys, reflective platform pulleys and the seed errata.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cdpr
from cdpr import presets

R_SEED = presets.PULLEY_RADIUS  # 0.030 m on both presets, frame and platform

# Workspaces of the presets: boxes about the home pose that keep every cable well clear of
# its pulleys and swivel axes.
PLANAR_BOX = ((-0.15, 0.15), (0.10, 0.45))
SPATIAL_BOX = ((-0.12, 0.12), (-0.12, 0.12), (0.15, 0.45), (-0.3, 0.3))


def planar_poses(rng, n):
    (x0, x1), (y0, y1) = PLANAR_BOX
    return np.c_[rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)]


def spatial_poses(rng, n, motion="1R3T"):
    box = np.array(SPATIAL_BOX)
    q = rng.uniform(box[:, 0], box[:, 1], (n, 4))
    if motion == "3R3T":
        q = np.c_[q[:, :3], np.zeros((n, 2)), q[:, 3]]
    return q


def poses_for(robot, rng, n):
    return planar_poses(rng, n) if robot.is_planar else spatial_poses(rng, n, robot.motion)


def rot_z(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def platform_points(robot, q):
    """e_i = p + R·b_i (1R3T/2T only: R = Rz(φz) or identity)."""
    b = robot.platform_anchors
    if robot.is_planar:
        assert robot.motion == "2T"
        return q[:2] + b
    assert robot.motion == "1R3T"
    return q[:3] + b @ rot_z(q[3]).T


# -- independent references ------------------------------------------------------------------


def ref_fixed(c, r, sense, e):
    """A planar pulley centred at c, cable travelling round it in ``sense`` towards e.

    Returns the tangent angle m (exit = c + r·(cos m, sin m)), the free length, the unit
    direction from e towards the exit, the exit and the wrap from the pulley's top point.
    """
    w = np.asarray(e, float) - np.asarray(c, float)
    d = math.hypot(*w)
    beta, gamma = math.atan2(w[1], w[0]), math.acos(r / d)
    if sense == "cw":  # travel direction at m is (sin m, −cos m)
        m = beta + gamma
        wrap = (math.pi / 2 - m) % (2 * math.pi)
    else:  # ccw: travel direction (−sin m, cos m)
        m = beta - gamma
        wrap = (m - math.pi / 2) % (2 * math.pi)
    m = (m + math.pi) % (2 * math.pi) - math.pi
    exit_ = np.asarray(c, float) + r * np.array([math.cos(m), math.sin(m)])
    free = math.sqrt(d * d - r * r)
    return m, free, (exit_ - e) / free, exit_, wrap


def ref_swivel(a, r, e):
    """A swivel pulley with axis k = (0, 0, 1) at a (cable comes up from below).

    In the pulley's plane, coordinates (û, k) about the centre c = a + r·û: the cable arrives
    at angle π (the point a), runs clockwise over the top and leaves at the tangent angle m.
    """
    a, e = np.asarray(a, float), np.asarray(e, float)
    k = np.array([0.0, 0.0, 1.0])
    w = e - a
    horizontal = w - (w @ k) * k
    u_hat = horizontal / np.linalg.norm(horizontal)
    c = a + r * u_hat
    x, z = (e - c) @ u_hat, (e - c) @ k
    d = math.hypot(x, z)
    m = math.atan2(z, x) + math.acos(r / d)
    m = (m + math.pi) % (2 * math.pi) - math.pi
    exit_ = c + r * (math.cos(m) * u_hat + math.sin(m) * k)
    free = math.sqrt(d * d - r * r)
    wrap = math.pi - m
    swivel = math.atan2(u_hat[1], u_hat[0])
    return dict(length=r * wrap + free, free=free, direction=(exit_ - e) / free, exit=exit_, wrap=wrap,
                swivel=swivel)


def angle_diff(a, b):
    return (np.asarray(a) - np.asarray(b) + math.pi) % (2 * math.pi) - math.pi


# -- fixed planar pulleys by hand --------------------------------------------------------------


def two_cable_robot(first_sense="cw", r=0.05):
    # Cable 0 is the one under test; cable 1 only makes a valid robot.
    return cdpr.Robot("2T", [(0.0, 1.0), (2.0, 1.0)], [(0.0, 0.0), (0.0, 0.0)],
                      frame_pulleys=cdpr.FixedPulleys(r, (first_sense, "ccw")))


@pytest.mark.parametrize("sense, side", [("cw", 1.0), ("ccw", -1.0)])
def test_cable_straight_below_a_fixed_pulley(sense, side):
    # Pulley centre (0, 1), r = 0.05; the platform point straight below the pulley's edge.
    robot = two_cable_robot(sense)
    ik = robot.inverse_kinematics([side * 0.05, 0.4], model="pulley")
    np.testing.assert_allclose(ik.free_lengths[0], 0.6, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.directions[0], [0.0, 1.0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.frame_exits[0], [side * 0.05, 1.0], rtol=0, atol=1e-14)
    # From the top point a quarter turn to the side: wrap π/2.
    np.testing.assert_allclose(ik.frame_wrap[0], math.pi / 2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.lengths[0], 0.6 + 0.05 * math.pi / 2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.platform_exits[0], [side * 0.05, 0.4], rtol=0, atol=1e-15)
    # The point model ignores the pulley: centre to point.
    np.testing.assert_allclose(robot.cable_lengths([side * 0.05, 0.4])[0], math.hypot(0.05, 0.6), atol=1e-15)


@pytest.mark.parametrize("sense, side", [("cw", 1.0), ("ccw", -1.0)])
def test_cable_at_45_degrees(sense, side):
    # The cable leaves at the point 45° up from the side, runs 0.5 m down and outwards at 45°.
    r, free = 0.05, 0.5
    s = math.sqrt(0.5)
    exit_ = np.array([side * r * s, 1.0 + r * s])
    e = exit_ + free * np.array([side * s, -s])
    robot = two_cable_robot(sense, r)
    ik = robot.inverse_kinematics(e, model="pulley")
    np.testing.assert_allclose(ik.frame_exits[0], exit_, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.free_lengths[0], free, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.directions[0], [-side * s, s], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.frame_wrap[0], math.pi / 4, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.lengths[0], free + r * math.pi / 4, rtol=0, atol=1e-14)


def test_fixed_pulleys_match_the_reference_over_the_planar_workspace():
    robot = presets.seed_planar()
    rng = np.random.default_rng(10)
    senses = robot.frame_pulleys.sense
    for q in planar_poses(rng, 100):
        ik = robot.inverse_kinematics(q, model="pulley")
        e = platform_points(robot, q)
        for i in range(2):
            m, free, direction, exit_, wrap = ref_fixed(robot.frame_anchors[i], R_SEED, senses[i], e[i])
            np.testing.assert_allclose(ik.free_lengths[i], free, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.directions[i], direction, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.frame_exits[i], exit_, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.frame_wrap[i], wrap, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.lengths[i], R_SEED * wrap + free, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.platform_exits[i], e[i], rtol=0, atol=1e-15)


def serpentine(step=0.001, rows=15):
    """A boustrophedon through the planar workspace, consecutive poses at most ``step`` apart."""
    (x0, x1), (y0, y1) = PLANAR_BOX
    corners = []
    for j, y in enumerate(np.linspace(y0, y1, rows)):
        corners += [(x0, y), (x1, y)] if j % 2 == 0 else [(x1, y), (x0, y)]
    corners += [(x0, y0), (x1, y1)]  # and back down the diagonal
    points = [np.array(corners[0])]
    for start, end in zip(corners[:-1], corners[1:]):
        start, end = np.array(start), np.array(end)
        count = int(math.ceil(np.linalg.norm(end - start) / step))
        points.extend(start + (end - start) * k / count for k in range(1, count + 1))
    return np.array(points)


@pytest.mark.parametrize("design", presets.DESIGNS)
def test_wrap_is_continuous_along_a_fine_sweep(design):
    robot = presets.seed_planar(design)
    path = serpentine()
    assert len(path) > 4000
    moved = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert np.all((moved > 0.0009) & (moved <= 0.001 + 1e-15))
    lengths = robot.cable_lengths(path, model="pulley")
    # |∂l/∂p| = |u| = 1: no length changes by more than the distance moved.
    assert np.all(np.abs(np.diff(lengths, axis=0)) <= moved[:, None] * (1 + 1e-9) + 1e-13)
    wraps = np.array([robot.inverse_kinematics(q, model="pulley").frame_wrap for q in path])
    free = np.array([robot.inverse_kinematics(q, model="pulley").free_lengths for q in path[::50]])
    # dθ ≤ |dp| / (free length) for a tangent of a point moving |dp|: no 2π jumps.
    bound = moved[:, None] / (free.min() - R_SEED)
    assert np.all(np.abs(np.diff(wraps, axis=0)) <= bound)
    assert np.ptp(wraps[:, 0]) > 0.5  # the sweep does turn the cables
    if design == "reflective":
        plat = np.array([robot.inverse_kinematics(q, model="pulley").platform_wrap for q in path[::7]])
        assert np.all(np.abs(np.diff(plat, axis=0)) <= 7 * bound[::7][: len(plat) - 1])


# -- swivel pulleys by hand -------------------------------------------------------------------


def swivel_robot(r=0.05):
    frame = [(0.0, 0.0, 1.0), (1.0, 0.0, 1.0), (0.0, 1.0, 1.0), (-1.0, -1.0, 1.0)]
    return cdpr.Robot("3T", frame, np.zeros((4, 3)), frame_pulleys=cdpr.SwivelPulleys(r, (0.0, 0.0, 1.0)))


@pytest.mark.parametrize("angle", [0.0, math.pi / 2, 2.0, -2.5])
def test_swivel_cable_straight_below_the_outer_edge(angle):
    # Axis (0, 0, 1): the cable comes up the axis to a = (0, 0, 1), wraps half a turn over
    # the top and drops from the outer edge, 2r from the axis, straight to the platform point.
    r = 0.05
    robot = swivel_robot(r)
    out = np.array([math.cos(angle), math.sin(angle), 0.0])
    e = np.array([0.0, 0.0, 1.0]) + 2 * r * out - np.array([0.0, 0.0, 0.6])
    ik = robot.inverse_kinematics(e, model="pulley")
    np.testing.assert_allclose(ik.free_lengths[0], 0.6, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.directions[0], [0.0, 0.0, 1.0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.frame_exits[0], e + [0.0, 0.0, 0.6], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ik.frame_wrap[0], math.pi, rtol=0, atol=1e-14)
    np.testing.assert_allclose(angle_diff(ik.frame_swivel[0], angle), 0.0, atol=1e-14)
    np.testing.assert_allclose(ik.lengths[0], 0.6 + r * math.pi, rtol=0, atol=1e-14)


def test_swivel_cable_level_with_the_pulley():
    # Platform point level with the axis point, 0.5 m away along x: centre c = (r, 0, 1), e is
    # D = 0.5 − r from c, and the cable leaves at the tangent angle m = acos(r/D) above the
    # horizontal (towards e), after wrapping π − m from a.
    r = 0.05
    robot = swivel_robot(r)
    e = np.array([0.5, 0.0, 1.0])
    D = 0.5 - r
    m = math.acos(r / D)
    ik = robot.inverse_kinematics(e, model="pulley")
    np.testing.assert_allclose(ik.free_lengths[0], math.sqrt(D * D - r * r), atol=1e-14)
    np.testing.assert_allclose(ik.frame_exits[0], [r + r * math.cos(m), 0.0, 1.0 + r * math.sin(m)], atol=1e-14)
    np.testing.assert_allclose(ik.frame_wrap[0], math.pi - m, atol=1e-14)
    np.testing.assert_allclose(ik.lengths[0], r * (math.pi - m) + math.sqrt(D * D - r * r), atol=1e-14)


@pytest.mark.parametrize("design", presets.DESIGNS)
def test_swivel_pulleys_match_the_reference_over_the_spatial_workspace(design):
    robot = presets.seed_spatial(design)
    rng = np.random.default_rng(11)
    for q in spatial_poses(rng, 40):
        ik = robot.inverse_kinematics(q, model="pulley")
        e = platform_points(robot, q)
        for i in range(robot.n_cables):
            ref = ref_swivel(robot.frame_anchors[i], R_SEED, e[i])
            np.testing.assert_allclose(ik.frame_swivel[i], ref["swivel"], rtol=0, atol=1e-13)
            if design == "conventional":
                np.testing.assert_allclose(ik.frame_wrap[i], ref["wrap"], rtol=0, atol=1e-13)
                np.testing.assert_allclose(ik.free_lengths[i], ref["free"], rtol=0, atol=1e-13)
                np.testing.assert_allclose(ik.directions[i], ref["direction"], rtol=0, atol=1e-13)
                np.testing.assert_allclose(ik.frame_exits[i], ref["exit"], rtol=0, atol=1e-13)
                np.testing.assert_allclose(ik.lengths[i], ref["length"], rtol=0, atol=1e-13)
                np.testing.assert_allclose(ik.platform_exits[i], e[i], rtol=0, atol=1e-15)


# -- structure matrix = −∂l/∂q -------------------------------------------------------------------


def fd_gradient(robot, q, rows, h=1e-6):
    out = []
    for j in rows:
        dq = np.zeros(robot.dof)
        dq[j] = h
        out.append(-(robot.cable_lengths(q + dq, model="pulley") - robot.cable_lengths(q - dq, model="pulley")) / (2 * h))
    return np.array(out)


ROBOTS = [("planar", d) for d in presets.DESIGNS] + [("spatial", d) for d in presets.DESIGNS]


def make_preset(kind, design, **kwargs):
    return presets.seed_planar(design, **kwargs) if kind == "planar" else presets.seed_spatial(design, **kwargs)


@pytest.fixture(params=ROBOTS, ids="-".join)
def preset(request):
    """Each seed preset, planar and spatial, of each design."""
    return make_preset(*request.param)


def test_pulley_structure_matrix_is_minus_length_gradient(preset):
    robot = preset
    rng = np.random.default_rng(12)
    for q in poses_for(robot, rng, 8):
        a = robot.structure_matrix(q, model="pulley")
        assert a.shape == (robot.dof, robot.n_cables)
        np.testing.assert_allclose(a, fd_gradient(robot, q, range(robot.dof)), rtol=0, atol=1e-8)


@pytest.mark.parametrize("variant", [dict(platform_radius=0.025), dict(platform_sense=("ccw", "cw"))])
def test_pulley_structure_matrix_gradient_when_the_conditions_fail(variant):
    robot = presets.seed_planar("reflective", **variant)
    rng = np.random.default_rng(13)
    for q in planar_poses(rng, 8):
        np.testing.assert_allclose(robot.structure_matrix(q, model="pulley"), fd_gradient(robot, q, range(2)),
                                   rtol=0, atol=1e-8)


PLANAR_1R2T = dict(
    frame_anchors=[(-0.5, 0.5), (0.5, 0.5), (0.5, -0.5), (-0.5, -0.5)],
    platform_anchors=[(-0.05, 0.03), (0.05, 0.03), (0.05, -0.03), (-0.05, -0.03)],
    frame_pulleys=cdpr.FixedPulleys(0.03, ("cw", "ccw", "cw", "ccw")),
)


# The lower cables end at the side (0 rad) of their platform pulleys: an end point at the bottom
# would lie before the tangent point of a cable arriving from below (a wrap < 0, no geometry).
LOWER_SIDE = (-math.pi / 2, -math.pi / 2, 0.0, 0.0)


@pytest.mark.parametrize("platform", [None, cdpr.FixedPulleys(0.02, ("cw", "ccw", "cw", "ccw"), end_angle=LOWER_SIDE),
                                      cdpr.FixedPulleys([0.02, 0.03, 0.025, 0.02], ("ccw", "ccw", "cw", "cw"),
                                                        end_angle=LOWER_SIDE)])
def test_1r2t_structure_matrix_with_frame_and_platform_pulleys(platform):
    robot = cdpr.Robot("1R2T", **PLANAR_1R2T, platform_pulleys=platform)
    rng = np.random.default_rng(14)
    for _ in range(8):
        q = np.r_[rng.uniform(-0.2, 0.2, 2), rng.uniform(-0.4, 0.4)]
        a = robot.structure_matrix(q, model="pulley")
        np.testing.assert_allclose(a, fd_gradient(robot, q, range(3)), rtol=0, atol=1e-8)
        # Column i is [u; (x − p) × u] with x the point where the force acts.
        ik = robot.inverse_kinematics(q, model="pulley")
        arm = ik.platform_exits - q[:2]
        u = ik.directions
        np.testing.assert_allclose(a[:2], u.T, atol=1e-15)
        np.testing.assert_allclose(a[2], arm[:, 0] * u[:, 1] - arm[:, 1] * u[:, 0], atol=1e-15)


# -- FK ∘ IK with the pulley model -------------------------------------------------------------


def test_pulley_fk_inverts_ik(preset):
    robot = preset
    rng = np.random.default_rng(15)
    for q in poses_for(robot, rng, 5):
        lengths = robot.cable_lengths(q, model="pulley")
        offset = np.r_[rng.choice([-1.0, 1.0], 2) * 0.02, rng.uniform(-0.02, 0.02, robot.dof - 2)]
        for guess in (q + offset, None):
            fk = robot.forward_kinematics(lengths, model="pulley", guess=guess)
            assert fk.converged, (q, guess, fk)
            assert fk.residual < 1e-11
            np.testing.assert_allclose(fk.pose, q, rtol=0, atol=1e-9)


# -- the reflective equivalence (seed §3) ---------------------------------------------------------

PLANAR_REFLECTIVE = presets.seed_planar("reflective")
SPATIAL_REFLECTIVE = presets.seed_spatial("reflective")


def unit_floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


planar_pose = st.tuples(unit_floats(*PLANAR_BOX[0]), unit_floats(*PLANAR_BOX[1])).map(np.array)
spatial_pose = st.tuples(*(unit_floats(*b) for b in SPATIAL_BOX)).map(np.array)


def assert_equivalent(robot, q, constant):
    pulley = robot.inverse_kinematics(q, model="pulley")
    point = robot.inverse_kinematics(q, model="point")
    np.testing.assert_allclose(pulley.lengths - point.lengths, constant, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pulley.free_lengths, point.lengths, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pulley.directions, point.directions, rtol=0, atol=1e-12)
    # The free segment is a_i − e_i translated: both exits are offset by the same vector.
    np.testing.assert_allclose(pulley.frame_exits - robot.frame_anchors,
                               pulley.platform_exits - platform_points(robot, q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.structure_matrix(q, model="pulley"), robot.structure_matrix(q, model="point"),
                               rtol=0, atol=1e-12)


@settings(max_examples=150, deadline=None)
@given(q=planar_pose)
def test_reflective_equivalence_planar(q):
    # Frame wrap π/2 − m plus platform wrap m + π/2 (cw; ccw mirrored): the pulleys add r·π.
    assert_equivalent(PLANAR_REFLECTIVE, q, R_SEED * math.pi)


@settings(max_examples=150, deadline=None)
@given(q=spatial_pose)
def test_reflective_equivalence_spatial(q):
    # Frame wrap π − m plus platform wrap π + m: the pulleys add 2π·r.
    assert_equivalent(SPATIAL_REFLECTIVE, q, 2 * math.pi * R_SEED)


def length_offset_spread(robot, n=200, seed=16):
    q = poses_for(robot, np.random.default_rng(seed), n)
    offset = robot.cable_lengths(q, model="pulley") - robot.cable_lengths(q, model="point")
    return np.ptp(offset, axis=0)


@pytest.mark.parametrize("kind", ["planar", "spatial"])
def test_equivalence_holds_for_equal_radii_over_a_batch(kind):
    # The negative control of the tests below: the same measure is ~0 when the conditions hold.
    assert length_offset_spread(make_preset(kind, "reflective")).max() < 1e-12


@pytest.mark.parametrize("kind, variant", [
    ("planar", dict(platform_radius=0.025)),
    ("spatial", dict(platform_radius=0.025)),
    ("planar", dict(platform_sense=("ccw", "cw"))),
    ("spatial", dict(platform_axis=(0.0, 0.0, -1.0))),
    ("planar", {"design": "conventional"}),
    ("spatial", {"design": "conventional"}),
])
def test_equivalence_fails_when_the_conditions_fail(kind, variant):
    variant = dict(variant)
    robot = make_preset(kind, variant.pop("design", "reflective"), **variant)
    spread = length_offset_spread(robot)
    assert spread.min() > 1e-5, spread
    q = robot.home + np.r_[0.08, 0.05, np.zeros(robot.dof - 2)]
    pulley, point = robot.inverse_kinematics(q, model="pulley"), robot.inverse_kinematics(q, model="point")
    assert np.abs(pulley.directions - point.directions).max() > 1e-5


def test_unequal_radii_planar_by_hand():
    # Same sense (cw, cable 0): the free segment is tangent to both circles at the same normal
    # m, so (c_p − c_f)·m = r_f − r_p: a single pulley of radius r_f − r_p aimed at c_p.
    # Total = free + r_f(π/2 − m) + r_p(m + π/2); for ccw (cable 1) mirrored.
    rf, rp = R_SEED, 0.025
    robot = presets.seed_planar("reflective", platform_radius=rp)
    rng = np.random.default_rng(17)
    for q in planar_poses(rng, 20):
        e = platform_points(robot, q)
        ik = robot.inverse_kinematics(q, model="pulley")
        for i, sense in enumerate(("cw", "ccw")):
            m, free, direction, _, _ = ref_fixed(robot.frame_anchors[i], rf - rp, sense, e[i])
            n = np.array([math.cos(m), math.sin(m)])
            if sense == "cw":
                total = free + rf * (math.pi / 2 - m) + rp * (m + math.pi / 2)
            else:
                total = free + rf * (m - math.pi / 2) + rp * (3 * math.pi / 2 - m)
            np.testing.assert_allclose(ik.free_lengths[i], free, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.directions[i], direction, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.frame_exits[i], robot.frame_anchors[i] + rf * n, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.platform_exits[i], e[i] + rp * n, rtol=0, atol=1e-13)
            np.testing.assert_allclose(ik.lengths[i], total, rtol=0, atol=1e-13)


def test_tilt_breaks_the_spatial_equivalence_more_as_it_grows():
    robot = presets.seed_spatial("reflective", motion="3R3T")
    base = np.array([0.03, -0.02, 0.30, 0.0, 0.0, 0.1])

    def deviation(tilt):
        q = base.copy()
        q[3] = tilt
        offset = robot.cable_lengths(q, model="pulley") - robot.cable_lengths(q, model="point")
        return np.abs(offset - 2 * math.pi * R_SEED).max()

    assert deviation(0.0) < 1e-12
    tilts = [0.002, 0.005, 0.01, 0.02, 0.05]
    deviations = [deviation(t) for t in tilts]
    assert deviations[0] > 1e-6
    assert all(b > a for a, b in zip(deviations, deviations[1:])), deviations
    # First order in the tilt: the deviation per radian stays of one size.
    slopes = np.array(deviations) / tilts
    assert slopes.max() / slopes.min() < 1.5, slopes


# -- the seed errata: the full six-row matrix ----------------------------------------------------


def test_3r3t_structure_matrix_differs_only_in_the_tilt_moments():
    robot = presets.seed_spatial("reflective", motion="3R3T")
    rng = np.random.default_rng(18)
    for q in spatial_poses(rng, 10, motion="3R3T"):
        pulley = robot.structure_matrix(q, model="pulley")
        point = robot.structure_matrix(q, model="point")
        # fx, fy, fz, τz agree (the 1R3T rows of the seed's eq. 13) ...
        np.testing.assert_allclose(pulley[[0, 1, 2, 5]], point[[0, 1, 2, 5]], rtol=0, atol=1e-12)
        # ... τx, τy do not. By hand: the platform pulley's centre lies r away from b_i, away
        # from the frame (−r·h, h the horizontal unit towards the frame), and the force acts at
        # its exit, centre + r·n (n the upward unit normal to u in the cable's vertical plane).
        ik = robot.inverse_kinematics(q, model="pulley")
        u = ik.directions
        h = u * [1.0, 1.0, 0.0]
        h /= np.linalg.norm(h, axis=1, keepdims=True)
        sin_t = u[:, 2]
        cos_t = np.linalg.norm(u[:, :2], axis=1)
        n = -sin_t[:, None] * h + cos_t[:, None] * [0.0, 0.0, 1.0]
        e = q[:3] + robot.platform_anchors @ rot_z(q[5]).T
        np.testing.assert_allclose(ik.platform_exits, e + R_SEED * (n - h), rtol=0, atol=1e-13)
        difference = (pulley - point)[3:5]
        np.testing.assert_allclose(difference.T, (R_SEED * np.cross(n - h, u))[:, :2], rtol=0, atol=1e-13)
        np.testing.assert_allclose(np.cross(n - h, u)[:, 2], 0.0, atol=1e-15)  # horizontal
        # Its size per newton: r·(1 + sin θ), 0.03·(1 + 0.5…0.7) — between 0.03 and 0.06 m.
        size = np.linalg.norm(difference, axis=0)
        np.testing.assert_allclose(size, R_SEED * (1 + sin_t), rtol=1e-12)
        assert np.all((size > 0.03) & (size < 0.06))


def test_3r3t_pulley_structure_matrix_is_the_length_gradient_at_zero_tilt():
    # At φx = φy = φz = 0 the Euler rates are the world angular velocity: A = −∂l/∂q in all
    # six rows, so the τx, τy rows above are the real geometry, not the point model's.
    robot = presets.seed_spatial("reflective", motion="3R3T")
    rng = np.random.default_rng(19)
    for q in spatial_poses(rng, 5, motion="3R3T"):
        q[5] = 0.0
        np.testing.assert_allclose(robot.structure_matrix(q, model="pulley"), fd_gradient(robot, q, range(6)),
                                   rtol=0, atol=1e-8)


# -- errors ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("cable", [0, 1])
def test_platform_anchor_inside_the_frame_pulley_circle(cable):
    robot = presets.seed_planar()
    a, b = robot.frame_anchors[cable], robot.platform_anchors[cable]
    q = a - b + [0.0, 0.01]  # e_i is 1 cm from the centre of a 3 cm pulley
    with pytest.raises(cdpr.GeometryError, match=f"cable {cable}"):
        robot.cable_lengths(q, model="pulley")
    with pytest.raises(cdpr.GeometryError, match=f"cable {cable}"):
        robot.structure_matrix(q, model="pulley")
    robot.cable_lengths(q, model="point")  # the point model has no pulley to be inside


def test_crossed_platform_pulleys_too_close():
    # Crossed winding: an inner tangent, effective radius r_f + r_p = 6 cm.
    robot = presets.seed_planar("reflective", platform_sense=("ccw", "cw"))
    q = robot.frame_anchors[1] - robot.platform_anchors[1] - [0.04, 0.0]
    with pytest.raises(cdpr.GeometryError, match="cable 1"):
        robot.cable_lengths(q, model="pulley")


@pytest.mark.parametrize("design", presets.DESIGNS)
@pytest.mark.parametrize("cable", [2, 4])  # upper cables: the lower one of a pair shares its axis
def test_swivel_degenerate_pose(design, cable):
    robot = presets.seed_spatial(design)
    a, b = robot.frame_anchors[cable], robot.platform_anchors[cable]
    q = np.r_[a[:2] - b[:2], 0.2, 0.0]  # e_i on the frame swivel axis, below a_i
    with pytest.raises(cdpr.GeometryError, match=f"cable {cable}"):
        robot.cable_lengths(q, model="pulley")
    with pytest.raises(cdpr.GeometryError, match=f"cable {cable}"):
        robot.inverse_kinematics(q, model="pulley")
