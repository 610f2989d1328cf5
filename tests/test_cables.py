"""Cable mechanics from Python: properties and files, round trips, finite differences, errors."""

import pickle

import numpy as np
import pytest

import cdpr
from cdpr import cables


def six_dof(ea=1e5, rho=0.0025):
    return cables.with_cables(cdpr.presets.example_6dof(), ea, rho)


def test_cables_argument_getter_files_and_pickle():
    base = cdpr.presets.example_6dof()
    assert base.cables is None
    desc = base.to_dict()
    robot = cdpr.Robot(desc["motion"], desc["frame_anchors"], desc["platform_anchors"],
                       cables=cdpr.Cables(axial_stiffness=np.linspace(1e5, 2e5, 8), linear_mass=0.01))
    np.testing.assert_array_equal(robot.cables.axial_stiffness, np.linspace(1e5, 2e5, 8))
    np.testing.assert_array_equal(robot.cables.linear_mass, np.full(8, 0.01))
    assert pickle.loads(pickle.dumps(robot)) == robot
    assert cdpr.Robot.from_toml(robot.to_toml()) == robot
    assert cdpr.Robot.from_dict(robot.to_dict()) == robot
    inextensible = cables.with_cables(base, float("inf"), 0.1)
    assert cdpr.Robot.from_json(inextensible.to_json()) == inextensible
    assert pickle.loads(pickle.dumps(cdpr.Cables(3.0, 0.5))) == cdpr.Cables(3.0, 0.5)


@pytest.mark.parametrize("bad, message", [
    (dict(axial_stiffness=-1.0), "axial_stiffness"),
    (dict(axial_stiffness=1e5, linear_mass=float("nan")), "linear_mass"),
    (dict(axial_stiffness=[[1.0]]), "axial_stiffness"),
])
def test_bad_cables_raise_value_error(bad, message):
    with pytest.raises(ValueError, match=message):
        cdpr.Cables(**bad)


def test_bad_calls_raise_value_error():
    robot = six_dof()
    with pytest.raises(ValueError, match="expected one value per cable"):
        cdpr.Robot("2T", [[0, 1], [1, 1]], [[0, 0], [0, 0]], cables=cdpr.Cables([1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match="cable: expected"):
        robot.unstrained_lengths(cdpr.presets.example_6dof().home, cable="rubber")
    with pytest.raises(ValueError, match="axial_stiffness"):
        cdpr.presets.example_6dof().equilibrium(np.full(8, 7.0), cable="elastic")
    with pytest.raises(ValueError, match="unstrained_lengths"):
        robot.equilibrium(np.full(7, 7.0), cable="elastic")
    with pytest.raises(ValueError, match="point model"):
        cables.with_cables(cdpr.presets.seed_planar("reflective"), 100.0, 0.01).unstrained_lengths(
            [0, 0.3], cable="sagging", model="pulley")


@pytest.mark.parametrize("cable", ["elastic", "sagging"])
def test_round_trip_and_equilibrium(cable):
    robot = six_dof()
    q = np.array([1.0, -0.5, 2.0, 0.03, -0.02, 0.1])
    ik = robot.unstrained_lengths(q, cable=cable)
    assert ik.feasible
    fk = robot.equilibrium(ik.lengths, cable=cable)
    assert fk.converged and fk.residual < 1e-6
    np.testing.assert_allclose(fk.pose, q, atol=1e-9)
    # The forces balance gravity: their sum is m·g up.
    np.testing.assert_allclose(ik.forces.sum(axis=0), [0, 0, 30 * 9.81], atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(ik.forces, axis=1), ik.tensions, rtol=1e-12)


def test_stiffness_matches_finite_differences_in_python():
    robot = cables.with_cables(cdpr.presets.seed_spatial("conventional"), 400.0)
    q = np.array([0.02, -0.01, 0.31, 0.1])
    ik = robot.unstrained_lengths(q, cable="elastic")
    k = robot.stiffness_matrix(q, ik.tensions, cable="elastic")
    h = 1e-7
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = h
        fd = -(robot.cable_wrench(q + dq, ik.lengths, cable="elastic")
               - robot.cable_wrench(q - dq, ik.lengths, cable="elastic")) / (2 * h)
        np.testing.assert_allclose(k[:, j], fd, atol=1e-5 * np.abs(k).max())


def test_natural_frequencies_solve_the_generalised_eigenproblem():
    robot = six_dof(2e5, 0.0)
    q = robot.home
    ik = robot.unstrained_lengths(q, cable="elastic")
    f = robot.natural_frequencies(q, ik.tensions, cable="elastic")
    k = robot.stiffness_matrix(q, ik.tensions, cable="elastic")
    m = robot.mass_matrix(q)
    ref = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(m, 0.5 * (k + k.T))).real)) / (2 * np.pi)
    np.testing.assert_allclose(f, ref, rtol=1e-8)
    assert np.all(np.diff(f) >= 0)


def test_tracking_error_elastic_and_tension_aware():
    robot = cables.with_cables(cdpr.presets.seed_planar("reflective"), 100.0)
    trajectory = cdpr.trajectory.circle([0.0, 0.30], 0.100, duration=2.0, rate=50.0)
    rigid = cdpr.tracking_error(robot, trajectory)
    assert rigid.max < 1e-9  # the reflective design is exact with rigid cables
    elastic = cdpr.tracking_error(robot, trajectory, cable="elastic")
    assert elastic.max > 1e-5
    aware = cdpr.tracking_error(robot, trajectory, cable="elastic", tension_aware=True)
    assert aware.max < 1e-9
    # Stiffer cables, proportionally smaller error (first order in 1/EA).
    stiff = cdpr.tracking_error(cables.with_cables(robot, 1000.0), trajectory, cable="elastic")
    assert 8.0 < elastic.max / stiff.max < 12.0


def _python_tracking(robot, trajectory, cable, tension_aware=False):
    """The per-sample loop that cdpr.cables.tracking_error ran in Python before the core did it."""
    real = "point" if cable == "sagging" else "pulley"
    home = trajectory.centre
    base = robot.unstrained_lengths(home, cable=cable, model=real)
    l_home = robot.cable_lengths(home, model="point")
    actual = []
    guess = trajectory.poses[0]
    for q_d in trajectory.poses:
        l0 = (robot.unstrained_lengths(q_d, cable=cable, model=real).lengths if tension_aware
              else base.lengths + robot.cable_lengths(q_d, model="point") - l_home)
        eq = robot.equilibrium(l0, cable=cable, model=real, guess=guess)
        assert eq.converged
        actual.append(eq.pose)
        guess = eq.pose
    return np.array(actual)


@pytest.mark.parametrize("name,cable,aware", [("planar", "elastic", False), ("spatial", "elastic", False),
                                              ("spatial", "elastic", True), ("planar", "sagging", False)])
def test_tracking_in_the_core_matches_the_python_loop(name, cable, aware):
    base = cdpr.presets.seed_planar("reflective") if name == "planar" else cdpr.presets.seed_spatial("reflective")
    robot = cables.with_cables(base, 80.0, 0.002 if cable == "sagging" else 0.0)
    trajectory = cdpr.trajectory.circle(base.home, 0.1, duration=2.0, rate=20.0)
    result = cables._tracking_error(robot, trajectory, cable=cable, tension_aware=aware)
    reference = _python_tracking(robot, trajectory, cable, aware)
    np.testing.assert_allclose(result.actual, reference, atol=1e-10, rtol=0)
    width = 2 if robot.is_planar else 3
    np.testing.assert_allclose(result.error, np.linalg.norm(reference[:, :width] - trajectory.poses[:, :width], axis=1),
                               atol=1e-10, rtol=0)
    assert result.max > (1e-9 if aware else 1e-5) or aware
    if aware:
        assert result.max < 1e-9


def test_seed_residual_fits_reproduce_their_targets():
    study = cables.seed_residual_study([20.0, 200.0, 2000.0], duration=2.0, rate=20.0)
    for (robot, shape, measure), fit in study.fits.items():
        target = cdpr.seed.SEED_PULLEY_MAX_MM[(robot, shape)] * 1e-3
        got = fit.result.max if measure == "error" else fit.result.path_max
        assert abs(got - target) <= 0.01 * target, (robot, shape, measure, fit.axial_stiffness, got)
        # Re-evaluating from scratch gives the same number (no state leaks between evaluations).
        again = cables._tracking_error(cables.with_cables(cables._experiment(robot, shape, 2.0, 20.0)[0],
                                                         fit.axial_stiffness),
                                      cables._experiment(robot, shape, 2.0, 20.0)[1])
        assert abs((again.max if measure == "error" else again.path_max) - got) <= 1e-12


def test_a_sample_without_equilibrium_stops_the_fit(monkeypatch):
    # With the exact Jacobian every sample of the seed's runs has an equilibrium down to EA < 1 N,
    # so the failure is injected: an evaluation inside the bracket raises ConvergenceError.
    real = cables._tracking_error
    calls = []

    def failing(robot, trajectory, **kw):
        ea = float(np.atleast_1d(robot.cables.axial_stiffness)[0])
        calls.append(ea)
        if 30.0 < ea < 100.0:
            raise cdpr.ConvergenceError("equilibrium did not converge at sample 7")
        return real(robot, trajectory, **kw)

    monkeypatch.setattr(cables, "_tracking_error", failing)
    with pytest.raises(cables.FitError, match="sample 7.*the study stops here"):
        cables.fit_axial_stiffness("spatial", "circle", 1.64, duration=2.0, rate=20.0)
    assert 30.0 < calls[-1] < 100.0  # it stopped at the first failure, not after it
