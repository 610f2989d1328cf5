"""Forward kinematics: FK∘IK = id, batches against single calls, the honest `converged` flag,
angle wrapping, and warnings near the Euler-angle singularity."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cdpr
from cdpr import presets
from conftest import MOTIONS, geometry_failures, make_robot, n_cables_for, random_pose
from test_input_limits import child

SIX_Q = np.array([0.3, -0.2, 1.6, 0.02, -0.03, 0.05])


@pytest.fixture(scope="module")
def six():
    return presets.example_6dof()


# -- FK∘IK = id ------------------------------------------------------------------------------

@pytest.mark.parametrize("motion", MOTIONS)
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), extra=st.integers(1, 3))
def test_fk_inverts_ik_from_an_offset_guess(motion, seed, extra):
    rng = np.random.default_rng(seed)
    robot = make_robot(motion, n_cables_for(motion, extra), seed=seed)
    q = random_pose(motion, rng)
    lengths = robot.cable_lengths(q)
    guess = q + rng.uniform(-0.04, 0.04, robot.dof)  # several cm and ~2°
    fk = robot.forward_kinematics(lengths, guess=guess)
    assert fk.converged, fk
    assert fk.residual < 1e-11
    np.testing.assert_allclose(fk.pose, q, atol=1e-9)


@pytest.mark.parametrize("motion", MOTIONS)
def test_fk_square_systems_reproduce_the_lengths(motion):
    """n = dof may have other assembly modes; the identity is then l(FK(l)) = l."""
    rng = np.random.default_rng(4)
    dof = {"2T": 2, "1R2T": 3, "3T": 3, "1R3T": 4, "3R3T": 6}[motion]
    robot = make_robot(motion, dof, seed=4)
    q = random_pose(motion, rng)
    lengths = robot.cable_lengths(q)
    fk = robot.forward_kinematics(lengths, guess=q + 0.02)
    assert fk.converged
    np.testing.assert_allclose(robot.cable_lengths(fk.pose), lengths, atol=1e-11)


def test_fk_batch_matches_single_calls():
    rng = np.random.default_rng(5)
    robot = make_robot("1R3T", 8)
    poses = np.array([random_pose("1R3T", rng) for _ in range(20)])
    lengths = robot.cable_lengths(poses)
    batch = robot.forward_kinematics(lengths, guess=poses + 0.01)
    assert batch.pose.shape == (20, 4) and batch.converged.all()
    np.testing.assert_allclose(batch.pose, poses, atol=1e-9)


def test_fk_without_guess_on_the_presets():
    for robot in (cdpr.presets.seed_planar(), cdpr.presets.seed_spatial()):
        target = np.array(robot.home) + np.r_[0.05, -0.03, np.zeros(robot.dof - 2)]
        fk = robot.forward_kinematics(robot.cable_lengths(target))
        assert fk.converged
        np.testing.assert_allclose(fk.pose, target, atol=1e-9)


def test_fk_unreachable_lengths_report_non_convergence():
    robot = cdpr.Robot("2T", [(-0.5, 0.0), (0.5, 0.0)], np.zeros((2, 2)))
    fk = robot.forward_kinematics([0.1, 0.1], guess=[0.0, 0.1])
    assert not fk.converged
    assert fk.residual > 0.5
    fk = robot.forward_kinematics([0.6, 0.6], guess=[0.0, 0.3], max_iterations=1)
    assert not fk.converged and fk.iterations == 1


# -- FK never claims a fit it did not find ---------------------------------------------------

@pytest.mark.parametrize("name", ["seed_spatial", "example_6dof"])
@pytest.mark.parametrize("kind", ["negative", "zero", "doubled"])
def test_inconsistent_lengths_do_not_converge(name, kind):
    robot = getattr(presets, name)()
    lengths = robot.cable_lengths(robot.home)
    bad = {"negative": -np.ones_like(lengths), "zero": np.zeros_like(lengths), "doubled": 2 * lengths}[kind]
    fk = robot.forward_kinematics(bad)
    # The flag is honest: converged exactly when the recomputed residual is within 1 mm.
    recomputed = np.linalg.norm(robot.cable_lengths(fk.pose) - bad)
    assert fk.converged == (recomputed <= 1e-3)
    # Doubling the seed's paired lengths is consistent (4 distinct lengths, 4 dof); the rest are not.
    if not (kind == "doubled" and name == "seed_spatial"):
        assert not fk.converged and fk.residual > 1e-3
    np.testing.assert_allclose(fk.residual, np.linalg.norm(robot.cable_lengths(fk.pose) - bad), rtol=1e-9)


def test_noise_within_and_beyond_max_residual(six):
    rng = np.random.default_rng(3)
    lengths = six.cable_lengths(SIX_Q)
    small = lengths + rng.normal(0.0, 1e-5, 8)
    fk = six.forward_kinematics(small, guess=SIX_Q)
    assert fk.converged and fk.residual < 1e-3
    np.testing.assert_allclose(fk.pose, SIX_Q, atol=1e-3)
    large = lengths + rng.normal(0.0, 5e-3, 8)
    fk = six.forward_kinematics(large, guess=SIX_Q)
    assert fk.residual > 1e-3 and not fk.converged
    fk = six.forward_kinematics(large, guess=SIX_Q, max_residual=math.inf)
    assert fk.converged  # the least-squares fit itself was found
    with pytest.raises(ValueError, match="max_residual: must be ≥ 0"):
        six.forward_kinematics(lengths, max_residual=-1.0)


def test_singular_start_is_not_converged():
    # A square 2T robot, platform a point, started on the symmetry axis at the frame's height:
    # both cables horizontal, Jᵀr = 0 in y, and lengths that no pose on that line produces.
    robot = cdpr.Robot("2T", [(-1.0, 0.0), (1.0, 0.0)], [(0.0, 0.0), (0.0, 0.0)])
    fk = robot.forward_kinematics([1.5, 1.5], guess=[0.0, 0.0])
    truth = math.sqrt(1.5**2 - 1.0)
    if fk.converged:
        assert abs(abs(fk.pose[1]) - truth) < 1e-9
    else:
        assert fk.residual > 1e-3


def test_fk_wraps_angles(six):
    q = SIX_Q.copy()
    q[5] = 3.5
    fk = six.forward_kinematics(six.cable_lengths(q), guess=q)
    assert fk.converged
    assert -math.pi < fk.pose[5] <= math.pi
    np.testing.assert_allclose(fk.pose[5], 3.5 - 2 * math.pi, atol=1e-9)


def test_fk_residual_is_that_of_the_pose_returned():
    child('''
        for r in (presets.seed_spatial(), presets.example_6dof()):
            q = np.array(r.home)
            l = r.cable_lengths(q)
            for big in (1e14, 1e150, -1e300):
                guess = q.copy(); guess[-1] = big
                fk = r.forward_kinematics(l, guess=guess)
                assert np.all(np.abs(fk.pose[3 if r.dof == 4 else 3:]) <= np.pi)
                true = np.linalg.norm(r.cable_lengths(fk.pose) - l)
                assert abs(fk.residual - true) <= 1e-12 + 1e-9 * true, (big, fk.residual, true)
                if fk.converged:
                    assert true <= 1e-6, (big, true)
                loop = r.control_loop(start=q, cable="rigid")
                loop.reset(guess)
                state = loop.step(l, q)
                true = np.linalg.norm(r.cable_lengths(state.pose) - l)
                assert abs(state.residual - true) <= 1e-12 + 1e-9 * true
                assert not state.converged or true <= 1e-6
    ''')


def test_fk_near_the_euler_singularity_warns():
    robot = presets.example_6dof()
    q = np.array(robot.home, dtype=float)
    q[4] = np.pi / 2 - 1e-5
    lengths = robot.cable_lengths(q)
    with pytest.warns(RuntimeWarning, match="Euler-angle singularity"):
        fk = robot.forward_kinematics(lengths, guess=q)
    assert abs(np.cos(fk.pose[4])) < 1e-3
    with pytest.warns(RuntimeWarning, match="Euler-angle singularity"):
        robot.forward_kinematics(np.vstack([lengths, lengths]), guess=np.vstack([q, q]))
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot.forward_kinematics(robot.cable_lengths(robot.home), guess=robot.home)


# -- batches ---------------------------------------------------------------------------------

def test_batch_fk_reports_each_poses_outcome():
    robot, desired, lengths, single = geometry_failures()
    kinds = {type(s) for s in single}
    assert cdpr.FKResult in kinds and kinds - {cdpr.FKResult}, kinds  # both outcomes occur
    batch = robot.forward_kinematics(lengths, model="pulley", guess=desired, check=False)
    assert batch.pose.shape == desired.shape
    for k, s in enumerate(single):
        if isinstance(s, Exception):
            assert batch.errors[k] == str(s)
            assert not batch.converged[k]
            assert np.all(np.isnan(batch.pose[k])) and np.isnan(batch.residual[k])
        else:
            assert k not in batch.errors
            np.testing.assert_array_equal(batch.pose[k], s.pose)
            assert batch.converged[k] == s.converged
            assert batch.residual[k] == s.residual and batch.iterations[k] == s.iterations
    assert any(not isinstance(s, Exception) and s.converged for s in single)
    # check=True (the default) raises the error of the first failing pose.
    first = next(s for s in single if isinstance(s, Exception))
    with pytest.raises(type(first)) as raised:
        robot.forward_kinematics(lengths, model="pulley", guess=desired)
    assert str(raised.value) == str(first)
    # Bad input raises whatever check says; a solvable batch has no errors.
    bad = lengths.copy()
    bad[3, 0] = np.nan
    with pytest.raises(cdpr.InvalidInputError):
        robot.forward_kinematics(bad, model="pulley", guess=desired, check=False)
    good = robot.forward_kinematics(robot.cable_lengths(desired[:3] * [1, 0] + [0.0, 0.4]), check=False)
    assert good.errors == {} and np.all(good.converged)


def test_a_batch_with_unreachable_lengths_returns_its_outcome():
    robot = presets.seed_planar()
    poses = np.array([[0.0, 0.3], [0.05, 0.35], [-0.05, 0.25]])
    lengths = robot.cable_lengths(poses)
    lengths[1] = [0.01, 0.01]  # two 1 cm cables from anchors 0.57 m apart: no pose has them
    batch = robot.forward_kinematics(lengths, check=False)
    for k in range(3):
        s = robot.forward_kinematics(lengths[k])
        np.testing.assert_array_equal(batch.pose[k], s.pose)
        assert batch.converged[k] == s.converged and batch.residual[k] == s.residual
    assert not batch.converged[1] and batch.residual[1] > 0.1
    assert batch.converged[0] and batch.converged[2]
    np.testing.assert_allclose(batch.pose[[0, 2]], poses[[0, 2]], atol=1e-9)
