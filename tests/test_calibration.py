"""Self-calibration (cdpr.calibrate) on simulated robots: the truth comes back to the noise
level, the standard deviations are honest (chi-square per dof near 1), the cost matches an
independent SciPy fit of the same problem, and every unobservable case is named."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import cdpr
from cdpr.calibration import plan_poses

sys.path.insert(0, str(Path(__file__).parent))
from calibration_reference import Problem  # noqa: E402

EXAMPLE = Path(__file__).parent.parent / "examples" / "example_6dof.toml"


def with_anchors(robot: cdpr.Robot, frame=None, platform=None) -> cdpr.Robot:
    d = robot.to_dict()
    if frame is not None:
        d["frame_anchors"] = np.asarray(frame).tolist()
    if platform is not None:
        d["platform_anchors"] = np.asarray(platform).tolist()
    return cdpr.Robot.from_dict(d)


def ring_robot(motion: str, n: int, rng, platform_radius: float = 0.1) -> cdpr.Robot:
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False) + rng.uniform(-0.2, 0.2, n)
    platform_angles = angles + rng.uniform(0.3, 0.9, n)
    if motion in ("2T", "1R2T"):
        frame = np.column_stack([np.cos(angles), np.sin(angles)])
        platform = 0.1 * np.column_stack([np.cos(platform_angles), np.sin(platform_angles)])
    else:
        z = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * rng.uniform(0.6, 1.0, n)
        frame = np.column_stack([np.cos(angles), np.sin(angles), z])
        r = platform_radius
        platform = np.column_stack(
            [r * np.cos(platform_angles), r * np.sin(platform_angles), 0.5 * r * np.sign(z)]
        )
    return cdpr.Robot(motion, frame, platform)


def gauge(motion: str):
    """The 3-2-1 rule on anchors 0, 1, 2 (x y z of 0, y z of 1, z of 2; planar: x y of 0, y of 1)."""
    if motion in ("2T", "1R2T"):
        return [(0, 0), (0, 1), (1, 1)]
    return [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


def names(coords):
    return [f"frame_anchors[{i}].{'xyz'[a]}" for i, a in coords]


def random_poses(motion: str, k: int, rng, size=0.25):
    dof = {"2T": 2, "1R2T": 3, "3T": 3, "1R3T": 4, "3R3T": 6}[motion]
    q = rng.uniform(-size, size, (k, dof))
    if motion == "1R2T":
        q[:, 2] *= 1.5
    elif motion == "1R3T":
        q[:, 3] *= 1.5
    elif motion == "3R3T":
        q[:, 3:] *= 1.5
    return q


def anchor(name: str):
    """(cable, axis) of 'frame_anchors[12].y'."""
    cable = int(name[name.index("[") + 1 : name.index("]")])
    return cable, "xyz".index(name[-1])


def perturb(robot, rng, size, keep):
    frame = np.array(robot.frame_anchors, float)
    delta = rng.uniform(-size, size, frame.shape)
    for i, a in keep:
        delta[i, a] = 0.0
    return with_anchors(robot, frame=frame + delta)


def drawn_samples(seed: int, motion: str, n: int, samples: int):
    """A ring robot, its gauge, a robot drawn within 1 cm of it (the truth), random poses and the
    truth's readings there with 0.1 mm noise, drawn in this order from ``default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    nominal = ring_robot(motion, n, rng)
    keep = gauge(motion)
    truth = perturb(nominal, rng, 0.01, keep)
    poses = random_poses(motion, samples, rng)
    readings = truth.cable_lengths(poses) + rng.normal(0, 1e-4, (samples, n))
    return nominal, keep, truth, poses, readings


# (motion, cables, platform radius of the spatial rings, noise in m, pose box half-size).
# The 3R3T rings with a small platform pin the anchors weakly (2 readings per sample beyond
# its 6 pose coordinates with 8 cables): a 10 um encoder noise keeps their standard deviations
# below the 1 cm drawing error, so the test is not vacuous. The 8-cable 10 cm ring is the case
# with 10 um noise; test_small_platform_ring_reaches_the_minimum_of_the_truth has 0.1 mm.
MOTIONS = [
    ("2T", 4, 0.3, 1e-4, 0.25),
    ("1R2T", 5, 0.3, 1e-4, 0.25),
    ("3T", 6, 0.3, 1e-4, 0.25),
    ("1R3T", 8, 0.3, 1e-4, 0.25),
    ("3R3T", 8, 0.1, 1e-5, 0.25),
    ("1R2T", 12, 0.3, 1e-4, 0.25),
    ("3R3T", 12, 0.3, 1e-5, 0.4),
    ("3T", 12, 0.3, 1e-4, 0.25),
    ("example_6dof", 8, None, 1e-4, None),
]
GAUGE6 = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)]
# A platform that never turns sees the frame only through a_i - b_i, so the gauge must pin the
# rigid motion of those differences. On the 12-cable 3T ring of seed 14, (a_1 - b_1 - a_0 + b_0).x
# is 0.2 mm: frame_anchors[1].y hardly pins the rotation about z. Anchors 0, 6, 3 (0, 180 and
# 90 degrees round the ring) do; see test_3t_gauge_that_misses_the_rotation_is_named_as_such.
GAUGES = {("3T", 12): [(0, 0), (0, 1), (0, 2), (6, 1), (6, 2), (3, 2)]}


@pytest.mark.parametrize("motion, n, radius, noise, size", MOTIONS)
def test_truth_comes_back_to_the_noise_level(motion, n, radius, noise, size):
    rng = np.random.default_rng(n + len(motion))
    if motion == "example_6dof":
        nominal = cdpr.Robot.from_file(EXAMPLE)
        keep = GAUGE6
        poses = np.column_stack(
            [rng.uniform(-3, 3, 80), rng.uniform(-2.5, 2.5, 80), rng.uniform(0.8, 2.5, 80), rng.uniform(-0.2, 0.2, (80, 3))]
        )
    else:
        nominal = ring_robot(motion, n, rng, platform_radius=radius)
        keep = GAUGES.get((motion, n), gauge(motion))
        poses = random_poses(motion, 80, rng, size=size)
    truth = perturb(nominal, rng, 0.01, keep)
    offsets = rng.uniform(-0.004, 0.004, n)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0, noise, (80, n))
    cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
    assert cal.converged, cal.message
    frame = np.asarray(cal.robot.frame_anchors)
    true = np.asarray(truth.frame_anchors)
    nominal_error = np.abs(np.asarray(nominal.frame_anchors) - true).max()
    error = np.abs(frame - true).max()
    # Within 5 standard deviations, and far better than the nominal drawing.
    index = [anchor(p) for p in cal.parameters[:-n]]
    z = (cal.values[:-n] - np.array([true[i, a] for i, a in index])) / cal.std[:-n]
    assert np.abs(z).max() < 5, z
    # Not vacuous: the data pin the anchors better than the drawing does.
    assert error < nominal_error and np.median(cal.std[:-n]) < nominal_error
    assert cal.sigma == pytest.approx(noise, rel=0.3)  # rms is lower: the fit uses up p of m
    np.testing.assert_allclose(cal.offsets, offsets, atol=5 * cal.std[-n:].max())
    assert cal.poses.shape == poses.shape
    np.testing.assert_allclose(cal.poses, poses, atol=0.01)


def test_small_platform_ring_reaches_the_minimum_of_the_truth():
    """The 8-cable 3R3T ring with a 10 cm platform and 0.1 mm noise: the fit once stopped at
    2.50e-6 m^2 against 1.57e-6 from the truth (one sample's FK start in the wrong basin of its
    orientation); the pose restarts re-solve such samples and the fit reaches the truth's
    minimum."""
    rng = np.random.default_rng(12)
    nominal = ring_robot("3R3T", 8, rng, platform_radius=0.1)
    keep = gauge("3R3T")
    poses = random_poses("3R3T", 80, rng)
    truth = perturb(nominal, rng, 0.01, keep)
    offsets = rng.uniform(-0.004, 0.004, 8)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0, 1e-4, (80, 8))
    cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
    true = np.asarray(truth.frame_anchors)
    start = {p: (true[anchor(p)] if p.startswith("frame") else offsets[int(p[8:-1])]) for p in cal.parameters}
    from_truth = cdpr.calibrate(nominal, readings, fixed=names(keep), guess=start)
    assert cal.converged and from_truth.converged
    assert cal.cost <= from_truth.cost * (1 + 1e-9), (cal.cost, from_truth.cost)
    assert cal.cost < 1.6e-6  # the old local minimum: 2.50e-6
    index = [anchor(p) for p in cal.parameters[:-8]]
    z = (cal.values[:-8] - np.array([true[i, a] for i, a in index])) / cal.std[:-8]
    assert np.abs(z).max() < 5, z
    # Every pose in the right basin (the wrong one was 0.3 rad off; the anchors' standard
    # deviations of about 2 cm leave the orientations a few hundredths of a radian loose).
    np.testing.assert_allclose(cal.poses, poses, atol=0.1)


def test_z_scores_have_chi_square_per_dof_near_one():
    rng = np.random.default_rng(4)
    nominal = ring_robot("1R2T", 5, rng)
    keep = gauge("1R2T")
    truth = perturb(nominal, rng, 0.01, keep)
    true = np.asarray(truth.frame_anchors)
    chi2 = []
    dof = 0
    for trial in range(60):
        poses = random_poses("1R2T", 60, rng)
        readings = truth.cable_lengths(poses) + rng.normal(0, 2e-4, (60, 5))
        cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
        assert cal.converged
        truth_values = np.array(
            [true[anchor(p)] if p.startswith("frame_anchors") else 0.0 for p in cal.parameters]
        )  # the true offsets are 0
        error = cal.values - truth_values
        chi2.append(float(error @ np.linalg.solve(cal.covariance, error)))
        dof += len(error)
        # Each estimate alone: its z-score.
    chi2_per_dof = float(np.sum(chi2)) / dof
    # 60 trials × 10 parameters: chi-square per dof has a standard error of sqrt(2/600) = 0.058.
    assert 0.8 < chi2_per_dof < 1.2, chi2_per_dof


@pytest.mark.parametrize("motion, n", [("1R2T", 5), ("3T", 6)])
def test_cost_equals_a_scipy_fit_or_is_lower(motion, n):
    rng = np.random.default_rng(9)
    nominal = ring_robot(motion, n, rng)
    keep = gauge(motion)
    truth = perturb(nominal, rng, 0.01, keep)
    # 12 samples keep SciPy's finite differences to seconds; the K = 40 and K = 1000
    # comparisons are tests/bench/test_bench_calibration.py.
    poses = random_poses(motion, 12, rng)
    readings = truth.cable_lengths(poses) + rng.uniform(-0.003, 0.003, n) + rng.normal(0, 2e-4, (12, n))
    cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
    problem = Problem(nominal, readings, cal.parameters)
    start = np.array([nominal.forward_kinematics(m).pose for m in readings])
    fit = problem.solve(problem.start(cal.nominal, start), tol=1e-10, x_scale="jac", max_nfev=400)
    scipy_cost = 2 * fit.cost
    assert cal.cost <= scipy_cost * (1 + 1e-9), (cal.cost, scipy_cost)
    # SciPy stops earlier (its tests are on the cost and the step of each of its iterations).
    assert cal.cost == pytest.approx(scipy_cost, rel=1e-2)
    # The same residuals, computed independently at our estimate.
    ours = problem.residuals(problem.start(cal.values, cal.poses))
    np.testing.assert_allclose(ours, cal.residuals.ravel(), atol=1e-12)


def test_std_is_from_sigma_squared_and_the_full_jacobian():
    nominal, keep, truth, poses, readings = drawn_samples(2, "2T", 4, 20)
    cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
    problem = Problem(nominal, readings, cal.parameters)
    x = problem.start(cal.values, cal.poses)
    h = 1e-7
    jac = np.column_stack(
        [(problem.residuals(x + h * e) - problem.residuals(x - h * e)) / (2 * h) for e in np.eye(x.size)]
    )
    m, p = jac.shape
    sigma2 = cal.cost / (m - p)
    covariance = sigma2 * np.linalg.inv(jac.T @ jac)
    k = len(cal.parameters)
    np.testing.assert_allclose(cal.covariance, covariance[:k, :k], rtol=1e-5, atol=1e-16)
    np.testing.assert_allclose(cal.std, np.sqrt(np.diag(covariance[:k, :k])), rtol=1e-5)
    assert cal.n_unknowns == p and cal.n_residuals == m
    assert cal.sigma == pytest.approx(np.sqrt(sigma2))


def hangprinter(rng):
    """Four lines to one effector point (3T); A_x = 0, D_x = D_y = 0 (D above the origin)."""
    frame = np.array([[0.0, -1.6, -0.1], [1.4, 0.8, -0.12], [-1.45, 0.75, -0.09], [0.0, 0.0, 2.3]])
    nominal = cdpr.Robot("3T", frame, np.zeros((4, 3)))
    true = frame + rng.uniform(-0.02, 0.02, frame.shape)
    true[0, 0] = 0.0
    true[3, :2] = 0.0
    return nominal, cdpr.Robot("3T", true, np.zeros((4, 3)))


def test_hangprinter_style_case_reproduces_the_truth_and_scipy():
    rng = np.random.default_rng(17)
    nominal, truth = hangprinter(rng)
    origin = np.zeros(3)
    poses = np.column_stack([rng.uniform(-0.5, 0.5, (40, 2)), rng.uniform(0.0, 0.8, 40)])
    zero = truth.cable_lengths(origin)
    readings = truth.cable_lengths(poses) - zero + rng.normal(0, 1e-4, (40, 4))
    fixed = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]
    cal = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
    assert cal.converged
    error = np.abs(np.asarray(cal.robot.frame_anchors) - np.asarray(truth.frame_anchors))
    assert error.max() < 0.003
    assert error.max() < 0.2 * np.abs(np.asarray(nominal.frame_anchors) - np.asarray(truth.frame_anchors)).max()
    np.testing.assert_allclose(cal.offsets, -cal.robot.cable_lengths(origin))
    problem = Problem(nominal, readings, cal.parameters, reference=origin)
    start = np.array([nominal.forward_kinematics(m + nominal.cable_lengths(origin)).pose for m in readings])
    fit = problem.solve(problem.start(cal.nominal, start), tol=1e-10)
    assert cal.cost <= 2 * fit.cost * (1 + 1e-9)
    assert cal.cost == pytest.approx(2 * fit.cost, rel=1e-2)
    # Without A_x fixed, the rotation about z is unobservable, and the error says how to fix it.
    with pytest.raises(ValueError, match="rotation about z of the whole robot is unobservable: fix a coordinate"):
        cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed[1:])
    with pytest.raises(ValueError, match="'offsets' cannot be free"):
        cdpr.calibrate(nominal, readings, reference=origin, fixed=fixed)


def test_every_unobservable_case_is_named():
    rng = np.random.default_rng(5)
    robot = cdpr.Robot.from_file(EXAMPLE)
    poses = np.column_stack(
        [rng.uniform(-3, 3, 30), rng.uniform(-2, 2, 30), rng.uniform(0.8, 2.5, 30), rng.uniform(-0.1, 0.1, (30, 3))]
    )
    readings = robot.cable_lengths(poses)
    with pytest.raises(ValueError) as error:
        cdpr.calibrate(robot, readings)
    for words in ("rotation about z of the whole robot", "translation along x of the whole robot", "give a known pose"):
        assert words in str(error.value)
    # A rigid change of the platform frame.
    gauge6 = ["frame_anchors[0].x", "frame_anchors[0].y", "frame_anchors[0].z", "frame_anchors[2].y",
              "frame_anchors[2].z", "frame_anchors[4].z"]
    with pytest.raises(ValueError, match="a rotation about z of the platform frame"):
        cdpr.calibrate(robot, readings, free=("frame_anchors", "platform_anchors", "offsets"), fixed=gauge6)
    # Known poses pin both.
    cal = cdpr.calibrate(robot, readings, poses=poses, free=("frame_anchors", "platform_anchors", "offsets"))
    assert cal.converged and cal.cost < 1e-20
    # An anchor sliding along a cable that never changes direction (poses along cable 0's line).
    planar = ring_robot("2T", 4, rng)
    a0 = np.asarray(planar.frame_anchors)[0]
    b0 = np.asarray(planar.platform_anchors)[0]
    line = np.outer(np.linspace(-0.2, 0.2, 25), (a0 - b0) / np.linalg.norm(a0 - b0))
    with pytest.raises(ValueError, match="frame anchor 0 sliding along cable 0 against its offset"):
        cdpr.calibrate(planar, planar.cable_lengths(line), poses=line)


def _virtual_frame_gauge_singular_values(robot, keep):
    """Singular values of the fixed coordinates' rows of the rigid motion of a_i - b_i
    (omega x w_i + t): the gauge pins it when the smallest is not ~0."""
    w = np.asarray(robot.frame_anchors) - np.asarray(robot.platform_anchors)
    rows = [np.concatenate([np.cross(w[i], np.eye(3)[a]), np.eye(3)[a]]) for i, a in keep]
    return np.linalg.svd(np.array(rows), compute_uv=False)


def test_3t_gauge_that_misses_the_rotation_is_named_as_such():
    """The 12-cable 3T ring of seed 14 with the 3-2-1 gauge on anchors 0, 1, 2: the rotation
    about z of a_i - b_i (with every pose) is pinned only by a 0.2 mm lever, so it is null at the
    start. It was once named "frame anchor 0 sliding along cable 0", an anchor whose three
    coordinates are all fixed. Reference: the SVD of the finite-difference Jacobian of every
    residual in anchors, offsets and poses."""
    rng = np.random.default_rng(14)
    nominal = ring_robot("3T", 12, rng, platform_radius=0.3)
    poses = random_poses("3T", 80, rng)
    keep = gauge("3T")
    truth = perturb(nominal, rng, 0.01, keep)
    offsets = rng.uniform(-0.004, 0.004, 12)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0, 1e-4, (80, 12))
    frame = np.asarray(nominal.frame_anchors, float)
    platform = np.asarray(nominal.platform_anchors, float)
    start = np.array([nominal.forward_kinematics(m).pose for m in readings])

    def smallest(keep):
        free = [(i, a) for i in range(12) for a in range(3) if (i, a) not in keep]

        def residuals(x):
            a = frame.copy()
            a[tuple(np.array(free).T)] = x[: len(free)]
            p = x[len(free) + 12 :].reshape(-1, 3)
            return (np.linalg.norm(a[None] - p[:, None] - platform[None], axis=2) + x[len(free) : len(free) + 12]
                    - readings).ravel()

        x = np.concatenate([frame[tuple(np.array(free).T)], np.zeros(12), start.ravel()])
        h = 1e-6
        jac = np.column_stack([(residuals(x + h * e) - residuals(x - h * e)) / (2 * h) for e in np.eye(len(x))])
        _, s, vt = np.linalg.svd(jac, full_matrices=False)
        return s[-2:] / s[0], vt[-1], free

    ratio, v, free = smallest(keep)
    assert ratio[0] > 1e-4 and ratio[1] < 1e-6, ratio  # one null direction, well separated
    # It is the rigid motion of a_i - b_i about z (anchor x, y and pose x, y only), not a slide:
    # the offsets hardly move.
    dz = np.array([v[j] for j, (i, a) in enumerate(free) if a == 2] + list(v[len(free) + 12 :].reshape(-1, 3)[:, 2]))
    assert np.abs(dz).max() < 1e-4 and np.abs(v[len(free) : len(free) + 12]).max() < 1e-4
    assert _virtual_frame_gauge_singular_values(nominal, keep)[-1] < 1e-4
    with pytest.raises(ValueError) as error:
        cdpr.calibrate(nominal, readings, fixed=names(keep))
    message = str(error.value)
    assert "rotation about z of the whole robot is unobservable" in message and "sliding" not in message
    # The gauge of the recovery test pins it, by both measures.
    good = GAUGES[("3T", 12)]
    assert smallest(good)[0][1] > 1e-4
    assert _virtual_frame_gauge_singular_values(nominal, good)[-1] > 0.1


def test_near_degenerate_data_warn_and_report_std():
    rng = np.random.default_rng(8)
    nominal = ring_robot("1R2T", 5, rng)
    poses = random_poses("1R2T", 8, rng, size=0.02)  # 8 samples in a 4 cm box
    readings = nominal.cable_lengths(poses) + rng.normal(0, 1e-4, (8, 5))
    with pytest.warns(RuntimeWarning, match="fewer than parameters \\+ 4"):
        cal = cdpr.calibrate(nominal, readings, fixed=names(gauge("1R2T")))
    assert np.all(np.isfinite(cal.std))
    assert "warning:" in cal.summary()


def test_robust_loss_flags_and_discounts_outliers():
    nominal, keep, truth, poses, readings = drawn_samples(12, "1R2T", 5, 30)
    readings[[7, 21], 2] += 0.02  # two bad readings
    linear = cdpr.calibrate(nominal, readings, fixed=names(keep))
    robust = cdpr.calibrate(nominal, readings, fixed=names(keep), loss="soft_l1", loss_scale=3e-4)
    true = np.asarray(truth.frame_anchors)
    assert np.abs(np.asarray(robust.robot.frame_anchors) - true).max() < 0.5 * np.abs(
        np.asarray(linear.robot.frame_anchors) - true
    ).max()
    assert set(robust.outliers) >= {7, 21}
    assert robust.weights[7, 2] < 0.1 and robust.weights[0, 0] > 0.9
    # The robust objective matches SciPy's soft_l1 with the same scale.
    problem = Problem(nominal, readings, robust.parameters)
    start = np.array([nominal.forward_kinematics(m).pose for m in readings])
    fit = problem.solve(
        problem.start(robust.nominal, start), loss="soft_l1", f_scale=3e-4, tol=1e-10, x_scale="jac", max_nfev=400
    )
    assert robust.objective <= 2 * fit.cost * (1 + 1e-7)


def test_pulley_radii_and_the_calibrated_robot_file(tmp_path):
    rng = np.random.default_rng(3)
    nominal = cdpr.presets.seed_spatial("conventional")
    d = nominal.to_dict()
    d["frame_anchors"] = (np.asarray(d["frame_anchors"]) + rng.uniform(-0.003, 0.003, (8, 3))).tolist()
    d["frame_pulleys"]["radius"] = (0.03 + rng.uniform(-0.002, 0.002, 8)).tolist()
    truth = cdpr.Robot.from_dict(d)
    poses = np.column_stack([rng.uniform(-0.1, 0.1, (50, 2)), rng.uniform(0.15, 0.4, 50), rng.uniform(-0.4, 0.4, 50)])
    readings = truth.cable_lengths(poses, model="pulley") + rng.normal(0, 2e-5, (50, 8))
    cal = cdpr.calibrate(nominal, readings, poses=poses, model="pulley", free=("frame_anchors", "offsets", "pulley_radii"))
    assert cal.converged
    radii = np.asarray(cal.robot.frame_pulleys.radius)
    assert np.abs(radii - np.asarray(d["frame_pulleys"]["radius"])).max() < 5e-4
    assert cal.parameters[-1] == "pulley_radii[7]"
    path = tmp_path / "calibrated.toml"
    cal.robot.to_file(path)
    again = cdpr.Robot.from_file(path)
    np.testing.assert_array_equal(again.frame_anchors, cal.robot.frame_anchors)
    assert again.mass == nominal.mass


def test_bad_inputs_are_clear_errors():
    robot = cdpr.Robot.from_file(EXAMPLE)
    readings = np.full((10, 8), 5.0)
    with pytest.raises(ValueError, match="lengths: expected shape"):
        cdpr.calibrate(robot, readings[:, :7])
    with pytest.raises(ValueError, match="poses: expected shape"):
        cdpr.calibrate(robot, readings, poses=np.zeros((10, 5)))
    with pytest.raises(ValueError, match="unknown group 'anchors'"):
        cdpr.calibrate(robot, readings, free="anchors")
    with pytest.raises(ValueError, match="not a parameter name"):
        cdpr.calibrate(robot, readings, fixed="frame_anchor[0].x")
    with pytest.raises(ValueError, match="cables 0 to 7"):
        cdpr.calibrate(robot, readings, fixed="frame_anchors[8].x")
    with pytest.raises(ValueError, match="loss"):
        cdpr.calibrate(robot, readings, loss="cauchy")
    with pytest.raises(ValueError, match="model='pulley'"):
        cdpr.calibrate(robot, readings, free="pulley_radii")
    bad = readings.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="sample 3, cable 2"):
        cdpr.calibrate(robot, bad)


def test_plan_poses_beats_random_poses():
    rng = np.random.default_rng(6)
    robot = ring_robot("1R2T", 5, rng)
    fixed = names(gauge("1R2T"))
    region = (np.array([-0.3, -0.3, -0.5]), np.array([0.3, 0.3, 0.5]))
    # The selection itself, on the whole box (feasibility is the next test's).
    planned = plan_poses(robot, 12, region=region, fixed=fixed, candidates=400, feasible=False)
    assert planned.shape == (12, 3)
    assert np.all(planned >= region[0]) and np.all(planned <= region[1])

    def logdet(poses):
        blocks, _ = cdpr._core._calibration_information(
            robot, np.ascontiguousarray(poses), None, ["frame_anchors", "offsets"], fixed, "point"
        )
        return np.linalg.slogdet(np.einsum("kip,kiq->pq", blocks, blocks))[1]

    random_logdets = [logdet(region[0] + (region[1] - region[0]) * rng.random((12, 3))) for _ in range(20)]
    assert logdet(planned) > max(random_logdets)


@pytest.mark.parametrize("motion", ["2T", "1R2T", "3T", "3R3T"])
def test_twelve_cables_name_the_gauge_and_pass_with_it(motion):
    """12 cables, every pose unknown: without a gauge each free direction is named by its
    family (the whole robot's rotation and translation; for a platform that never turns the
    rotation turns a_i - b_i, once reported as an unexplained "combination"), and the same data
    pass with the 3-2-1 gauge."""
    rng = np.random.default_rng(40)
    robot = ring_robot(motion, 12, rng, platform_radius=0.3)
    poses = random_poses(motion, 40, rng, size=0.4 if motion == "3R3T" else 0.25)
    readings = robot.cable_lengths(poses) + rng.normal(0, 1e-5, (40, 12))
    with pytest.raises(ValueError) as error:
        cdpr.calibrate(robot, readings)
    message = str(error.value)
    assert "rotation about z of the whole robot is unobservable" in message
    assert "translation along x of the whole robot is unobservable" in message
    assert "combination" not in message
    if motion in ("3T", "3R3T"):
        assert "rotation about x of the whole robot" in message and "translation along z" in message
    cal = cdpr.calibrate(robot, readings, fixed=names(gauge(motion)))
    assert cal.converged
    # Both anchor groups of a platform that never turns: each anchor pair moves together.
    if motion in ("2T", "3T"):
        known = np.full_like(poses, np.nan)
        known[:4] = poses[:4]
        with pytest.raises(ValueError, match="frame anchor 0 and platform anchor 0 moved together along x"):
            cdpr.calibrate(robot, readings, poses=known, free=("frame_anchors", "platform_anchors", "offsets"))


def test_cli_calibrate_writes_the_robot_the_report_and_the_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    import json

    import matplotlib

    matplotlib.use("Agg")
    from cdpr.cli import main
    from cdpr.plot import anchor_exaggeration

    folder = Path(__file__).parent.parent / "examples"
    fix = ",".join(f"frame_anchors[{i}].{'xyz'[a]}" for i, a in GAUGE6)
    out, png = tmp_path / "calibrated.toml", tmp_path / "residuals.png"
    code = main(["calibrate", str(folder / "example_6dof.toml"), str(folder / "calibration" / "samples.csv"),
                 "--fix", fix, "--out", str(out), "--plot", str(png), "--json"])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    assert report["converged"] and len(report["rms_per_cable"]) == 8
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    calibrated = cdpr.Robot.from_file(out)
    truth = cdpr.Robot.from_file(folder / "calibration" / "as_built_truth.toml")
    nominal = cdpr.Robot.from_file(folder / "example_6dof.toml")
    error = np.abs(np.asarray(calibrated.frame_anchors) - np.asarray(truth.frame_anchors)).max()
    assert error < np.abs(np.asarray(nominal.frame_anchors) - np.asarray(truth.frame_anchors)).max()
    # The anchor panel's stated exaggeration draws the largest change as a tenth of the frame.
    change = np.asarray(calibrated.frame_anchors) - np.asarray(nominal.frame_anchors)
    factor = anchor_exaggeration(np.asarray(nominal.frame_anchors), change)
    extent = np.ptp(np.asarray(nominal.frame_anchors)[:, :2], axis=0).max()
    assert factor * np.linalg.norm(change, axis=1).max() == pytest.approx(0.1 * extent)
    assert anchor_exaggeration(np.asarray(nominal.frame_anchors), np.zeros_like(change)) == 1.0


def test_the_calibration_figure_draws_each_free_anchor_coordinate_with_its_interval():
    """The anchor-change bars carry the 95 % interval of each free coordinate (none where fixed),
    so the interval rule can be read off the figure."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from cdpr import plot

    folder = Path(__file__).parent.parent / "examples"
    nominal = cdpr.Robot.from_file(folder / "example_6dof.toml")
    readings = np.loadtxt(folder / "calibration" / "samples.csv", delimiter=",", skiprows=1)
    fixed = [f"frame_anchors[{i}].{'xyz'[a]}" for i, a in GAUGE6]
    cal = cdpr.calibrate(nominal, readings, fixed=fixed)
    fig = plot.calibration(cal)
    from matplotlib.container import BarContainer

    bars = [c for c in fig.axes[3].containers if isinstance(c, BarContainer)]
    assert len(bars) == 3
    interval = cal.interval(0.95)
    where = {name: j for j, name in enumerate(cal.parameters)}
    for a, container in enumerate(bars):
        # the error bar of each drawn bar: x at the bar's centre, y from low to high
        drawn = {}
        for segment in container.errorbar.lines[2][0].get_segments():
            if len(segment) == 2 and np.isfinite(segment).all():  # a fixed coordinate draws none
                (x0, y0), (_, y1) = segment
                drawn[round(float(x0), 9)] = 0.5 * (y1 - y0)
        for i in range(8):
            j = where.get(f"frame_anchors[{i}].{'xyz'[a]}")
            centre = round(i + (a - 1) * 0.8 / 3, 9)
            if j is None:
                assert centre not in drawn, (i, a)
            else:
                assert drawn[centre] == pytest.approx(0.5 * (interval[j, 1] - interval[j, 0]) * 1e3, rel=1e-12)
    import matplotlib.pyplot as plt

    plt.close(fig)


@pytest.mark.parametrize("motion, n", [("1R2T", 5), ("3R3T", 8)])
def test_large_unknown_offsets_need_no_guess(motion, n):
    """Encoders zeroed anywhere (offsets of -1 m): the default start also tries the offsets that
    make the mean reading the lengths at the frame's centre, and keeps the start whose FK fits
    the readings better. The zero-offset start alone (what guess= with zero offsets forces)
    stops far from the truth."""
    rng = np.random.default_rng(3)
    nominal = ring_robot(motion, n, rng, platform_radius=0.3)
    keep = gauge(motion)
    poses = random_poses(motion, 60, rng)
    truth = perturb(nominal, rng, 0.01, keep)
    offsets = -1.0 + rng.uniform(-0.004, 0.004, n)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0, 1e-5, (60, n))
    cal = cdpr.calibrate(nominal, readings, fixed=names(keep))
    true = np.asarray(truth.frame_anchors)
    assert cal.converged and cal.sigma == pytest.approx(1e-5, rel=0.3)
    assert np.abs(np.asarray(cal.robot.frame_anchors) - true).max() < 0.01
    np.testing.assert_allclose(cal.offsets, offsets, atol=0.01)
    zero = {f"offsets[{i}]": 0.0 for i in range(n)}
    try:
        stuck = cdpr.calibrate(nominal, readings, fixed=names(keep), guess=zero)
    except ValueError:
        return  # no starting pose at all: also not a silent wrong answer
    assert stuck.cost > 100 * cal.cost


def test_a_start_far_from_the_readings_warns_and_names_guess_and_reference():
    rng = np.random.default_rng(3)
    nominal = ring_robot("3T", 6, rng, platform_radius=0.3)
    poses = random_poses("3T", 60, rng)
    readings = nominal.cable_lengths(poses) - 0.3 + rng.normal(0, 1e-5, (60, 6))
    with pytest.warns(RuntimeWarning, match=r"misses the readings by .* mm per sample .*guess=.*reference="):
        cal = cdpr.calibrate(nominal, readings, fixed=names(gauge("3T")))
    assert any("guess=" in w for w in cal.warnings)
    # A start that fits raises no such warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cdpr.calibrate(nominal, readings + 0.3, fixed=names(gauge("3T")))


def test_t_quantile_matches_scipy():
    from scipy import stats

    from cdpr.calibration import t_quantile

    for dof in (1, 2, 3, 7, 30, 1000):
        for p in (0.6, 0.975, 0.999, 1 - 1e-6):
            assert t_quantile(p, dof) == pytest.approx(stats.t.ppf(p, dof), rel=1e-9)
    assert t_quantile(0.975, np.inf) == pytest.approx(stats.norm.ppf(0.975), rel=1e-9)
    assert t_quantile(0.025, 5) == pytest.approx(stats.t.ppf(0.025, 5), rel=1e-9)


def hangprinter_fit_problem(rng, k=20, noise=5e-4):
    nominal, truth = hangprinter(rng)
    origin = np.zeros(3)
    poses = np.column_stack([rng.uniform(-0.5, 0.5, (k, 2)), rng.uniform(0.0, 0.8, k)])
    clean = truth.cable_lengths(poses) - truth.cable_lengths(origin)
    fixed = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]
    return nominal, truth, clean, origin, fixed


def test_leverages_sum_to_the_unknowns_and_match_a_dense_hat_matrix():
    rng = np.random.default_rng(3)
    nominal, truth, clean, origin, fixed = hangprinter_fit_problem(rng, k=12)
    readings = clean + rng.normal(0, 5e-4, clean.shape)
    cal = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
    assert cal.leverage.shape == readings.shape
    assert cal.leverage.sum() == pytest.approx(cal.n_unknowns, rel=1e-8)
    assert np.all((cal.leverage > -1e-12) & (cal.leverage < 1 + 1e-12))
    assert cal.dof_residual == cal.n_residuals - cal.n_unknowns
    # Dense hat matrix of the full Jacobian by central differences over every unknown.
    problem = Problem(nominal, readings, cal.parameters, reference=origin)
    x = problem.start(cal.values, cal.poses)
    h = 1e-7
    jac = np.column_stack(
        [(problem.residuals(x + h * e) - problem.residuals(x - h * e)) / (2 * h) for e in np.eye(x.size)]
    )
    hat = np.einsum("ij,ji->i", jac, np.linalg.pinv(jac))
    np.testing.assert_allclose(cal.leverage.ravel(), hat, atol=1e-6)


@pytest.mark.xfail(strict=True, reason="39 of 50 injected 10 mm errors flagged (1/50 false alarms): in 11 trials the "
                   "error hits a reading whose minimal detectable error at 50 % power exceeds 10 mm (its pose absorbs "
                   "it), so no rule with 5 % false alarms reaches 45 here; test_calibration_hangprinter checks the "
                   "detectable ones")
def test_an_injected_reading_error_is_flagged_and_clean_data_are_not():
    rng = np.random.default_rng(11)
    flagged, false_alarms, trials = 0, 0, 50
    for trial in range(trials):
        nominal, truth, clean, origin, fixed = hangprinter_fit_problem(rng, k=20)
        readings = clean + rng.normal(0, 5e-4, clean.shape)
        cal = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
        false_alarms += len(cal.outliers) > 0
        bad = readings.copy()
        sample = int(rng.integers(20))
        bad[sample, int(rng.integers(4))] += 0.010
        cal = cdpr.calibrate(nominal, bad, reference=origin, free="frame_anchors", fixed=fixed)
        flagged += sample in cal.outliers
    assert flagged >= 45, flagged
    assert false_alarms <= 0.05 * trials, false_alarms


def test_student_intervals_cover_the_truth_at_their_level():
    rng = np.random.default_rng(5)
    hits, normal_hits, total = 0, 0, 0
    nominal, truth = hangprinter(rng)
    origin = np.zeros(3)
    fixed = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]
    poses = np.column_stack([rng.uniform(-0.5, 0.5, (13, 2)), rng.uniform(0.0, 0.8, 13)])
    clean = truth.cable_lengths(poses) - truth.cable_lengths(origin)
    for _ in range(200):
        readings = clean + rng.normal(0, 5e-4, clean.shape)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cal = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
        normal_hits += np.sum(np.abs(cal.values - np.array(
            [np.asarray(truth.frame_anchors)[int(n[14]), "xyz".index(n[-1])] for n in cal.parameters]
        )) <= 1.96 * cal.std)
        names = list(cal.parameters)
        true = np.array(
            [np.asarray(truth.frame_anchors)[int(n[14]), "xyz".index(n[-1])] for n in names]
        )
        interval = cal.interval(0.95)
        hits += np.sum((interval[:, 0] <= true) & (true <= interval[:, 1]))
        total += len(true)
    assert cal.dof_residual <= 6  # few residual degrees of freedom: the t quantile matters
    assert 0.92 <= hits / total <= 0.98, (hits / total, normal_hits / total)
    assert normal_hits < hits


def test_known_sigma_replaces_the_estimate():
    rng = np.random.default_rng(8)
    nominal, truth, clean, origin, fixed = hangprinter_fit_problem(rng, k=15)
    readings = clean + rng.normal(0, 5e-4, clean.shape)
    a = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
    b = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed, sigma=1e-3)
    assert b.sigma == 1e-3 and b.sigma_known
    np.testing.assert_allclose(b.std, a.std * 1e-3 / a.sigma, rtol=1e-10)
    from scipy import stats

    half = b.interval(0.9)[:, 1] - b.values
    np.testing.assert_allclose(half, stats.norm.ppf(0.95) * b.std, rtol=1e-9)
    with pytest.raises(cdpr.InvalidInputError, match="sigma"):
        cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed, sigma=-1)


def test_more_starts_find_a_lower_basin_and_warn():
    # Unknown poses, unknown offsets and a start 25 % of the frame off: the nominal start can
    # stop in another basin; random starts look for a lower one.
    rng = np.random.default_rng(2)
    nominal, truth = hangprinter(rng)
    far = np.asarray(nominal.frame_anchors) * 1.0
    far[1] += [0.5, -0.4, 0.0]
    far[2] += [-0.3, 0.5, 0.0]
    start = cdpr.Robot("3T", far, np.zeros((4, 3)))
    poses = np.column_stack([rng.uniform(-0.5, 0.5, (12, 2)), rng.uniform(0.0, 0.8, 12)])
    origin = np.zeros(3)
    readings = truth.cable_lengths(poses) - truth.cable_lengths(origin) + rng.normal(0, 1e-4, (12, 4))
    fixed = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one = cdpr.calibrate(start, readings, reference=origin, free="frame_anchors", fixed=fixed)
        many = cdpr.calibrate(start, readings, reference=origin, free="frame_anchors", fixed=fixed, starts=20, seed=1)
    assert len(many.start_objectives) == 21
    assert many.start_objectives[0] == pytest.approx(one.objective, rel=1e-12)
    assert many.objective == pytest.approx(np.nanmin(many.start_objectives), rel=1e-12)
    if many.objective < one.objective * (1 - 1e-6):
        assert any("found a lower one" in w for w in many.warnings)
    again = cdpr.calibrate(start, readings, reference=origin, free="frame_anchors", fixed=fixed, starts=20, seed=1)
    np.testing.assert_array_equal(again.values, many.values)


def test_robust_loss_starts_from_the_least_squares_fit():
    rng = np.random.default_rng(4)
    nominal, truth, clean, origin, fixed = hangprinter_fit_problem(rng, k=20)
    readings = clean + rng.normal(0, 5e-4, clean.shape)
    readings[3, 1] += 0.02
    ls = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed)
    for loss in ("huber", "soft_l1"):
        robust = cdpr.calibrate(nominal, readings, reference=origin, free="frame_anchors", fixed=fixed, loss=loss)
        guessed = cdpr.calibrate(
            nominal, readings, reference=origin, free="frame_anchors", fixed=fixed, loss=loss,
            guess=dict(zip(ls.parameters, ls.values)),
        )
        assert robust.objective == pytest.approx(guessed.objective, rel=1e-9)


def swivel_robot(frame) -> cdpr.Robot:
    """example_6dof's eight cables with 40 mm swivel pulleys at the frame anchors ``frame``."""
    example = cdpr.Robot.from_file(EXAMPLE)
    return cdpr.Robot(
        example.motion, frame, example.platform_anchors,
        frame_pulleys=cdpr.SwivelPulleys(0.04, axis=(0.0, 0.0, 1.0)), mass=example.mass,
        inertia=example.inertia, tension_limits=example.tension_limits,
    )


def test_the_default_model_is_the_robots_own_geometry():
    rng = np.random.default_rng(3)
    frame = np.asarray(cdpr.Robot.from_file(EXAMPLE).frame_anchors)
    robot = swivel_robot(frame)
    poses = np.column_stack([rng.uniform(-0.2, 0.2, (30, 3)), rng.uniform(-0.2, 0.2, (30, 3))])
    poses[:, 2] += 1.5
    readings = robot.cable_lengths(poses, model="pulley")
    cal = cdpr.calibrate(robot, readings, poses=poses, free="offsets")
    assert cal.rms < 1e-9
    # Unknown poses, anchors 10 mm off and pulley-model readings: the point model makes the
    # anchors worse than the nominal ones; the default (the robot's pulleys) does not.
    gauge6 = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)]
    true = frame + rng.uniform(-0.01, 0.01, frame.shape)
    for i, a in gauge6:
        true[i, a] = frame[i, a]
    truth = swivel_robot(true)
    poses = np.column_stack([rng.uniform(-3, 3, 60), rng.uniform(-2, 2, 60), rng.uniform(0.8, 2.5, 60),
                             rng.uniform(-0.1, 0.1, (60, 3))])
    readings = truth.cable_lengths(poses, model="pulley") + rng.uniform(-0.005, 0.005, 8) + rng.normal(0, 1e-4, (60, 8))

    def error(r):
        return float(np.sqrt(np.mean((np.asarray(r.frame_anchors) - true) ** 2)))

    default = cdpr.calibrate(robot, readings, fixed=names(gauge6))
    point = cdpr.calibrate(robot, readings, fixed=names(gauge6), model="point")
    assert default.converged and point.converged
    assert error(default.robot) < error(robot) < error(point.robot)
    assert error(default.robot) < 0.6 * error(point.robot)
    assert default.rms < 0.8 * point.rms


def test_option_values_beyond_their_range_name_the_option():
    robot = cdpr.Robot.from_file(EXAMPLE)
    readings = np.full((10, 8), 5.0)
    for kwargs, word in [
        ({"max_iterations": 2**64}, "max_iterations"),
        ({"loss_scale": 10**400, "loss": "huber"}, "loss_scale"),
        ({"tol": 10**400}, "tol"),
        ({"tol": "x"}, "tol"),
        ({"guess": {"offsets[1]": "abc"}}, r"guess\['offsets\[1\]'\]"),
        ({"guess": [1, 2]}, "guess"),
        ({"guess": {"offsets[99]": 0.0}}, "guess"),
        ({"starts": -1}, "starts"),
    ]:
        with pytest.raises(cdpr.InvalidInputError, match=word):
            cdpr.calibrate(robot, readings, **kwargs)


def test_cli_max_iterations_beyond_range_is_one_line_and_exit_2(capsys):
    from cdpr.__main__ import main

    folder = Path(__file__).parent.parent / "examples"
    code = main(["calibrate", str(folder / "example_6dof.toml"), str(folder / "calibration" / "samples.csv"),
                 "--max-iterations", "9" * 23])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "max_iterations" in err, err


def test_plan_poses_candidates_are_feasible_and_form_a_short_tour():
    robot = cdpr.Robot.from_file(EXAMPLE)
    region = (np.array([-4.0, -3.0, 0.3, -0.3, -0.3, -0.3]), np.array([4.0, 3.0, 3.2, 0.3, 0.3, 0.3]))
    fixed = ["frame_anchors[0].x", "frame_anchors[0].y", "frame_anchors[0].z", "frame_anchors[2].y",
             "frame_anchors[2].z", "frame_anchors[4].z"]
    pool = region[0] + (region[1] - region[0]) * np.random.default_rng(0).random((600, 6))
    share = np.mean(robot.wrench_feasible(pool))
    assert 0.05 < share < 0.95  # the box holds poses that cannot be held
    planned = plan_poses(robot, 16, region=region, fixed=fixed, candidates=600)
    assert np.all(robot.wrench_feasible(planned))
    assert all(any(np.array_equal(q, c) for c in pool) for q in planned)
    # The order is a short path: no pair of legs can be swapped (2-opt) to shorten it, and it
    # is no longer than the greedy selection's own order.
    start = pool[robot.wrench_feasible(pool)].mean(axis=0)
    path = np.vstack([start, planned])

    def length(points):
        return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())

    for a in range(1, len(path) - 1):
        for b in range(a + 1, len(path)):
            swapped = path.copy()
            swapped[a : b + 1] = path[a : b + 1][::-1]
            assert length(path) <= length(swapped) + 1e-9
    unordered = plan_poses(robot, 16, region=pool, fixed=fixed, feasible=True)
    assert sorted(map(tuple, unordered)) == sorted(map(tuple, planned))


def test_plan_poses_with_obstacles_keeps_interference_free_poses():
    robot = cdpr.Robot.from_file(EXAMPLE)
    region = (np.array([-2.0, -2.0, 0.8, 0, 0, 0]), np.array([2.0, 2.0, 2.0, 0, 0, 0]))
    obstacles = [cdpr.Sphere(0.8, centre=(1.0, 0.0, 1.0))]
    planned = plan_poses(robot, 8, region=region, free="offsets", candidates=300, feasible=False,
                         obstacles=obstacles)
    for q in planned:
        contact = robot.interference(q, obstacles=obstacles)
        assert len(contact.obstacles) == 0 and len(contact.platform_obstacles) == 0


def test_plan_poses_names_bad_arguments():
    robot = cdpr.Robot.from_file(EXAMPLE)
    region = (np.array([-1.0, -1, 1, 0, 0, 0]), np.array([1.0, 1, 2, 0, 0, 0]))
    for kwargs, word in [({"free": []}, "free"), ({"candidates": -5}, "candidates"), ({"candidates": 2.5}, "candidates"),
                         ({"candidates": True}, "candidates")]:
        with pytest.raises(cdpr.InvalidInputError, match=word):
            plan_poses(robot, 4, region=region, **kwargs)
    with pytest.raises(cdpr.InvalidInputError, match="k"):
        plan_poses(robot, 0, region=region)


def test_calibration_csv_allows_one_header_line_that_names_columns(tmp_path):
    from cdpr.cli.common import UsageError, read_rows

    good = tmp_path / "good.csv"
    good.write_text("cable 0,cable 1\n1.0,2.0\n3.0,4.0\n")
    np.testing.assert_array_equal(read_rows(str(good), 2, "SAMPLES.csv"), [[1.0, 2.0], [3.0, 4.0]])
    for text, line in [("1.0x,2.0\n3.0,4.0\n", 1), ("a,b\nc,d\n1.0,2.0\n", 2), ("a,b\n1.0,2.0\n3.0,4,0\n", 3),
                       ("1.0,2.0\na,b\n", 2), ("0.1,O.2\n1.2,1.3\n", 1)]:
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        with pytest.raises(UsageError, match=f"bad.csv' line {line}:"):
            read_rows(str(bad), 2, "SAMPLES.csv")


def test_cli_refuses_samples_with_typos_before_the_first_row(tmp_path, capsys):
    from cdpr.__main__ import main

    folder = Path(__file__).parent.parent / "examples"
    lines = (folder / "calibration" / "samples.csv").read_text().splitlines()
    for row in (1, 2):
        lines[row] = "5.6750O2," + lines[row].split(",", 1)[1]  # a letter O for a zero
    typo = tmp_path / "typo.csv"
    typo.write_text("\n".join(lines) + "\n")
    code = main(["calibrate", str(folder / "example_6dof.toml"), str(typo)])
    err = capsys.readouterr().err
    assert code == 2 and "typo.csv' line 2" in err, err


def test_calibrate_and_plan_poses_out_of_memory_raise_memory_error():
    from test_input_limits import child

    child('''
        robot = presets.example_6dof()
        expect(MemoryError, cdpr.calibrate, robot, np.full((10**6, 8), 5.0))
        region = (np.array([-1.0, -1, 1, 0, 0, 0]), np.array([1.0, 1, 2, 0, 0, 0]))
        expect(MemoryError, cdpr.calibration.plan_poses, robot, 4, region=region, candidates=10**6, feasible=False)
    ''', memory_mb=2048)


def test_observability_names_a_coordinate_the_null_direction_moves():
    rng = np.random.default_rng(5)
    robot = cdpr.Robot.from_file(EXAMPLE)
    poses = np.column_stack(
        [rng.uniform(-3, 3, 30), rng.uniform(-2, 2, 30), rng.uniform(0.8, 2.5, 30), rng.uniform(-0.1, 0.1, (30, 3))]
    )
    with pytest.raises(ValueError) as error:
        cdpr.calibrate(robot, robot.cable_lengths(poses))
    text = str(error.value)
    import re

    for axis in "xyz":
        named = re.search(rf"translation along {axis} of the whole robot is unobservable: fix a coordinate it "
                          rf"moves, e.g. frame_anchors\[\d\]\.(\w)", text)
        if named:
            assert named.group(1) == axis, text
    assert all(len(line) < 260 for line in text.splitlines()), text


def test_too_few_distinct_samples_are_named_as_the_cause():
    rng = np.random.default_rng(2)
    nominal, truth = hangprinter(rng)
    poses = np.column_stack([rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(0.0, 0.8, 6)])
    readings = truth.cable_lengths(np.vstack([poses, poses])) - truth.cable_lengths(np.zeros(3))
    fixed = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]
    with pytest.raises(ValueError, match="too few distinct samples: 6 distinct of 12 samples give 6 equations"):
        cdpr.calibrate(nominal, readings, reference=np.zeros(3), free="frame_anchors", fixed=fixed)


@pytest.mark.parametrize("scale", [1e-9, 1e-3, 1.0, 1e6])
def test_calibration_does_not_depend_on_the_unit_of_length(scale):
    """example_6dof scaled by 1e-9 to 1e6: every pose unknown, anchors and offsets off, exact
    readings. The truth comes back to the same relative accuracy at every scale (no false
    "unobservable" from an absolute tolerance)."""
    rng = np.random.default_rng(5)
    example = cdpr.Robot.from_file(EXAMPLE)
    frame = np.asarray(example.frame_anchors)
    gauge6 = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)]
    true = frame + rng.uniform(-0.01, 0.01, frame.shape)
    for i, a in gauge6:
        true[i, a] = frame[i, a]
    poses = np.column_stack([rng.uniform(-3, 3, 40), rng.uniform(-2, 2, 40), rng.uniform(0.8, 2.5, 40),
                             rng.uniform(-0.1, 0.1, (40, 3))])
    offsets = rng.uniform(-0.005, 0.005, 8)
    platform = np.asarray(example.platform_anchors) * scale
    nominal = cdpr.Robot("3R3T", frame * scale, platform)
    truth = cdpr.Robot("3R3T", true * scale, platform)
    poses[:, :3] *= scale
    cal = cdpr.calibrate(nominal, truth.cable_lengths(poses) + offsets * scale, fixed=names(gauge6))
    assert cal.converged
    error = np.abs(np.asarray(cal.robot.frame_anchors) - true * scale).max() / scale
    assert error < 1e-9, error


def test_the_guides_showcase_improves_the_geometry_against_the_truth(tmp_path, monkeypatch):
    """The guide's calibration block, run as written: the calibrated anchors are closer to the
    simulated truth than the drawing, and the 95 % intervals hold the true values."""
    import re

    guide = (Path(__file__).parent.parent / "docs" / "guide.md").read_text()
    block = next(b for b in re.findall(r"^```python\n(.*?)^```", guide, re.S | re.M) if "plan_poses(robot, 100" in b)
    assert block.lstrip().startswith("import numpy as np\n\nimport cdpr")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exec(compile(block, "guide.md calibration block", "exec"), namespace)
    robot, cal = namespace["robot"], namespace["cal"]
    assert np.all(robot.wrench_feasible(namespace["poses"]))
    error = namespace["anchor_error"]
    assert error(cal.robot) < 0.7 * error(robot)
    true_values, interval = namespace["true_values"], namespace["interval"]
    assert np.mean((interval[:, 0] <= true_values) & (true_values <= interval[:, 1])) >= 0.9
    assert "nominal 2.63 mm rms, calibrated 0.91 mm rms" in guide
    assert f"nominal {error(robot):.2f} mm rms, calibrated {error(cal.robot):.2f} mm rms" in guide
