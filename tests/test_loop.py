"""The control-loop front door: out= buffers, any array-like input, and the fused loop step
against the separate calls it fuses."""

import math
import pickle
import threading

import numpy as np
import pytest

import cdpr
from cdpr import bench as cdpr_bench
from cdpr import presets

SPATIAL_Q = np.array([0.03, -0.02, 0.31, 0.1])
SIX_Q = np.array([0.3, -0.2, 1.6, 0.02, -0.03, 0.05])


@pytest.fixture(scope="module")
def spatial():
    return presets.seed_spatial()


@pytest.fixture(scope="module")
def six():
    return presets.example_6dof()


# -- out= buffers ----------------------------------------------------------------------------

def test_out_buffers_receive_the_same_values(spatial):
    q = SPATIAL_Q
    for model in ("point", "pulley"):
        out = np.full(8, np.nan)
        returned = spatial.cable_lengths(q, model=model, out=out)
        assert returned is out
        np.testing.assert_array_equal(out, spatial.cable_lengths(q, model=model))
        a = np.full((4, 8), np.nan)
        assert spatial.structure_matrix(q, model=model, out=a) is a
        np.testing.assert_array_equal(a, spatial.structure_matrix(q, model=model))
        pose = np.full(4, np.nan)
        lengths = spatial.cable_lengths(q, model=model)
        fk = spatial.forward_kinematics(lengths, model=model, guess=q + 1e-3, out=pose)
        assert fk.pose is pose and fk.converged
        np.testing.assert_allclose(pose, q, atol=1e-9)
        t = np.full(8, np.nan)
        result = spatial.tensions(q, model=model, out=t)
        assert result.tensions is t
        np.testing.assert_array_equal(t, spatial.tensions(q, model=model).tensions)


@pytest.mark.parametrize(
    "out, pattern",
    [
        (np.empty(7), r"out: expected shape \(8,\), got \(7,\)"),
        (np.empty(8, dtype=np.float32), "out: expected a float64 numpy array of shape"),
        ([0.0] * 8, "out: expected a float64 numpy array"),
        (np.empty(16)[::2], "out: must be C-contiguous"),
    ],
)
def test_bad_out_buffers(spatial, out, pattern):
    with pytest.raises(ValueError, match=pattern):
        spatial.cable_lengths(SPATIAL_Q, out=out)


def test_read_only_out_buffer_is_refused(spatial):
    out = np.empty(8)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="out: the array is read-only"):
        spatial.cable_lengths(SPATIAL_Q, out=out)
    with pytest.raises(ValueError, match=r"out: expected shape \(4, 8\)"):
        spatial.structure_matrix(SPATIAL_Q, out=np.empty((8, 4)))
    with pytest.raises(ValueError, match="out: only for a single pose"):
        spatial.cable_lengths(np.tile(SPATIAL_Q, (3, 1)), out=np.empty(8))


# -- inputs of any kind ----------------------------------------------------------------------

def test_lists_float32_fortran_and_strided_inputs_agree(spatial):
    poses = np.array([SPATIAL_Q, SPATIAL_Q + 0.01, SPATIAL_Q - 0.02])
    expected = spatial.cable_lengths(poses)
    for variant in (poses.tolist(), poses.astype(np.float32), np.asfortranarray(poses),
                    np.repeat(poses, 2, axis=0)[::2]):
        got = spatial.cable_lengths(variant)
        tolerance = 1e-6 if getattr(variant, "dtype", None) == np.float32 else 0
        np.testing.assert_allclose(got, expected, atol=tolerance, rtol=0)
    np.testing.assert_array_equal(spatial.cable_lengths(list(SPATIAL_Q)), expected[0])
    np.testing.assert_array_equal(spatial.cable_lengths(np.repeat(SPATIAL_Q, 2)[::2]), expected[0])
    with pytest.raises(ValueError, match="pose: expected an array of numbers"):
        spatial.cable_lengths(["a", "b", "c", "d"])


# -- the fused loop step ---------------------------------------------------------------------

@pytest.mark.parametrize("name, target", [("seed_planar", np.array([0.02, 0.31])),
                                          ("seed_spatial", SPATIAL_Q), ("example_6dof", SIX_Q)])
@pytest.mark.parametrize("model", ["point", "pulley"])
def test_step_equals_the_separate_calls(name, target, model):
    robot = getattr(presets, name)()
    loop = robot.control_loop(model=model, cable="rigid")
    actual = target - 1e-3
    measured = robot.cable_lengths(actual, model=model)
    state = loop.step(measured, target)
    assert state.converged
    np.testing.assert_allclose(state.pose, actual, atol=1e-9)
    expected = robot.tensions(target, model=model)
    np.testing.assert_allclose(state.tensions, expected.tensions, rtol=1e-12, atol=1e-12)
    assert state.feasible == expected.feasible
    np.testing.assert_allclose(state.lengths, robot.cable_lengths(target, model=model), rtol=0, atol=1e-15)
    np.testing.assert_allclose(state.angles, robot.actuator_angles(target, model=model), atol=1e-12)


def test_step_with_dynamics_and_external_wrench(six):
    loop = six.control_loop(cable="rigid")
    v, a = np.array([0.1, 0, -0.2, 0, 0.05, 0.1]), np.array([0.5, -0.3, 1.0, 0.2, 0, -0.4])
    wrench = np.array([5.0, 0, 0, 0, 0, 1.0])
    state = loop.step(six.cable_lengths(SIX_Q), SIX_Q, velocity=v, acceleration=a, wrench=wrench)
    expected = six.tensions(SIX_Q, velocity=v, acceleration=a, wrench=wrench)
    np.testing.assert_allclose(state.tensions, expected.tensions, rtol=1e-12)
    # Independent check: A·t equals the inverse dynamics.
    required = six.inverse_dynamics(SIX_Q, velocity=v, acceleration=a, wrench=wrench)
    np.testing.assert_allclose(six.structure_matrix(SIX_Q) @ state.tensions, required, atol=1e-8)


def test_step_reuses_its_arrays_and_flags_misses(spatial):
    loop = spatial.control_loop(cable="rigid")
    measured = spatial.cable_lengths(SPATIAL_Q)
    first = loop.step(measured, SPATIAL_Q)
    pose, tensions = first.pose, first.tensions
    assert not pose.flags.writeable and not tensions.flags.writeable
    second = loop.step(measured + 1e-4, SPATIAL_Q)
    assert second is first and second.pose is pose  # overwritten in place
    before = loop.estimate
    miss = loop.step(np.zeros(8), SPATIAL_Q)  # no pose has these lengths
    assert not miss.converged and miss.residual > 1e-3
    np.testing.assert_array_equal(loop.estimate, before)  # the warm start is kept
    infeasible = loop.step(measured, SPATIAL_Q, wrench=[0, 0, -1e4, 0])
    assert infeasible.converged and not infeasible.feasible
    loop.reset(SPATIAL_Q + 0.01)
    np.testing.assert_array_equal(loop.estimate, SPATIAL_Q + 0.01)
    with pytest.raises(ValueError, match=r"measured_lengths: expected shape \(8,\)"):
        loop.step(measured[:7], SPATIAL_Q)
    with pytest.raises(ValueError, match="target: contains NaN"):
        loop.step(measured, [math.nan, 0, 0.3, 0])
    with pytest.raises(cdpr.GeometryError):
        loop.step(measured, (spatial.frame_anchors[0] - spatial.platform_anchors[0]).tolist() + [0.0])


def test_loop_without_home_needs_a_start():
    robot = cdpr.Robot("2T", [(-1.0, 1.0), (1.0, 1.0)], [(0.0, 0.0), (0.0, 0.0)])
    with pytest.raises(ValueError, match="start: pass a starting pose"):
        robot.control_loop(cable="rigid")
    loop = robot.control_loop(start=[0.0, 0.5], cable="rigid")
    state = loop.step(robot.cable_lengths([0.1, 0.4]), [0.1, 0.4])
    assert state.converged and np.all(np.isnan(state.angles))  # no winch radius


def test_two_loops_in_two_threads_equal_the_serial_run(six):
    rng = np.random.default_rng(5)
    targets = SIX_Q + rng.normal(0, 0.01, (200, 6))
    measured = six.cable_lengths(targets)

    def run(out):
        loop = six.control_loop(start=SIX_Q, cable="rigid")
        for m, q in zip(measured, targets):
            state = loop.step(m, q)
            out.append((state.pose.copy(), state.tensions.copy()))

    serial = []
    run(serial)
    outs = [[], []]
    threads = [threading.Thread(target=run, args=(o,)) for o in outs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for out in outs:
        for (p, t), (ps, ts) in zip(out, serial):
            np.testing.assert_array_equal(p, ps)
            np.testing.assert_array_equal(t, ts)


def test_results_are_frozen_objects(spatial):
    fk = spatial.forward_kinematics(spatial.cable_lengths(SPATIAL_Q))
    with pytest.raises(AttributeError):
        fk.converged = False
    assert "FKResult(" in repr(fk)
    assert isinstance(fk, cdpr.FKResult)


@pytest.mark.parametrize("name, robot, q", cdpr_bench.robots())
def test_numpy_scipy_reference_step_agrees(name, robot, q):
    """The benchmark's plain NumPy/SciPy step (an independent implementation: least_squares,
    quadprog) gives the fused step's answers."""
    reference = cdpr_bench.NumpyStep(robot)
    measured = robot.cable_lengths(q - 1e-3)
    pose, tensions, lengths = reference.step(measured, q, q)
    state = robot.control_loop(start=q, cable="rigid").step(measured, q)
    np.testing.assert_allclose(state.pose, pose, atol=1e-9)
    np.testing.assert_allclose(state.tensions, tensions, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(state.lengths, lengths, rtol=1e-12)


def test_bench_table_runs():
    rows = cdpr_bench.measure(samples=50, numpy_samples=3)
    table = cdpr_bench.format_bench(rows)
    assert len(rows) == len(cdpr_bench.robots()) * len(cdpr_bench.CALLS)
    assert "loop_step" in table and "example_6dof" in table and "example_6dof_bounds_active" in table
    assert all(np.all(row.rust >= 0) and np.all(row.python > 0) for row in rows)


@pytest.mark.parametrize("cable,model", [("elastic", "point"), ("elastic", "pulley"), ("sagging", "point")])
def test_cable_loop_is_the_equilibrium_and_the_unstrained_lengths(cable, model):
    from cdpr import cables

    robot = cables.with_cables(cdpr.presets.seed_spatial("reflective"), 60.0, 1e-4)
    target = np.array([0.03, -0.02, 0.31, 0.1])
    ik = robot.unstrained_lengths(target, cable=cable, model=model)
    lp = robot.control_loop(model=model, cable=cable)
    out = lp.step(ik.lengths, target)
    assert out.converged and out.feasible
    np.testing.assert_allclose(out.pose, target, atol=1e-9)
    np.testing.assert_allclose(out.lengths, ik.lengths, atol=1e-12)
    np.testing.assert_allclose(out.tensions, ik.tensions, rtol=1e-9)
    with pytest.raises(ValueError, match="cable"):
        robot.control_loop(model=model, cable="stretchy")
