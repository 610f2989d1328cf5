"""Calibration on Hangprinter's own data (tests/data/hangprinter, its README says where each
set comes from): the README's fit digit for digit, the lower basins of the fsr_26 subsets,
robust fits from the least-squares start, a sample whose leverage hides its influence, errors
injected into data3_calculated, and resampling intervals on master_11 (m - p = 2)."""

from __future__ import annotations

import csv
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import cdpr

sys.path.insert(0, str(Path(__file__).parent))
from calibration_reference import Problem  # noqa: E402

DATA = Path(__file__).parent / "data" / "hangprinter"
ORIGIN = np.zeros(3)
#: A_x = D_x = D_y = 0: the gauge of Hangprinter's own solver.
FIXED = ["frame_anchors[0].x", "frame_anchors[3].x", "frame_anchors[3].y"]


def load(name: str):
    """The readings (K, 4) in metres and the nominal robot of one data set."""
    readings = np.loadtxt(DATA / f"{name}.csv", delimiter=",", skiprows=1) / 1000.0
    with open(DATA / "anchors.csv", newline="") as handle:
        rows = [r for r in csv.DictReader(handle) if r["set"] == name]
    anchors = np.array([[float(r[a]) for a in "xyz"] for r in rows]) / 1000.0
    return readings, cdpr.Robot("3T", anchors, np.zeros((4, 3)))


def fit(robot, readings, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return cdpr.calibrate(robot, readings, reference=ORIGIN, free="frame_anchors", fixed=FIXED, **options)


def test_master_11_equals_the_readme_and_its_interval_uses_two_degrees_of_freedom():
    from scipy import stats

    readings, robot = load("master_11")
    cal = fit(robot, readings)
    assert cal.converged
    assert cal.cost * 1e6 == pytest.approx(0.254896, abs=1e-6)
    # The README's line: M665 W-1164.31 E-143.53 R998.78 T585.33 Y-114.98 U-977.11 I518.88 O-105.60 P2874.87
    readme = [-1164.31, -143.53, 998.78, 585.33, -114.98, -977.11, 518.88, -105.60, 2874.87]
    np.testing.assert_allclose(cal.values * 1e3, readme, atol=0.0051)
    assert cal.dof_residual == 2
    half = cal.interval(0.95)[:, 1] - cal.values
    np.testing.assert_allclose(half, stats.t.ppf(0.975, 2) * cal.std, rtol=1e-9)


def test_master_11_jackknife_equals_refits_without_each_sample():
    readings, robot = load("master_11")
    cal = fit(robot, readings, jackknife=True)
    assert cal.resampling == "jackknife" and cal.replicates.shape == (11, 9)
    start = dict(zip(cal.parameters, cal.values))
    for k in range(11):
        alone = fit(robot, np.delete(readings, k, axis=0), guess=start)
        if alone.converged:
            np.testing.assert_allclose(cal.replicates[k], alone.values, rtol=1e-9, atol=1e-12)
        else:
            assert np.isnan(cal.replicates[k]).all()
    good = cal.replicates[np.isfinite(cal.replicates).all(axis=1)]
    k = len(good)
    jack = np.sqrt((k - 1) / k * ((good - good.mean(axis=0)) ** 2).sum(axis=0))
    np.testing.assert_allclose(cal.resampled_std, jack, rtol=1e-12)
    # With 2 residual degrees of freedom the linearised std is far too small: the jackknife
    # says so.
    assert np.all(cal.resampled_std > 2 * cal.std)
    from scipy import stats

    interval = cal.interval(0.9, method="jackknife")
    np.testing.assert_allclose(interval[:, 1] - cal.values, stats.t.ppf(0.95, k - 1) * jack, rtol=1e-9)
    with pytest.raises(cdpr.InvalidInputError, match="method"):
        cal.interval(0.9, method="bootstrap")


def test_bootstrap_is_seeded_and_refuses_an_interval_when_most_replicates_fail():
    readings, robot = load("data3_calculated")
    noisy = readings + np.random.default_rng(2).normal(0, 5e-4, readings.shape)
    a = fit(robot, noisy, bootstrap=40, seed=5)
    b = fit(robot, noisy, bootstrap=40, seed=5)
    np.testing.assert_array_equal(a.replicates, b.replicates)
    good = a.replicates[np.isfinite(a.replicates).all(axis=1)]
    assert len(good) >= 20
    interval = a.interval(0.9, method="bootstrap")
    np.testing.assert_allclose(interval[:, 0], np.percentile(good, 5, axis=0))
    np.testing.assert_allclose(interval[:, 1], np.percentile(good, 95, axis=0))
    # Eleven samples drawn with replacement repeat some: most resamplings leave a direction
    # unobservable, and no interval is claimed from the few that fit.
    readings, robot = load("master_11")
    few = fit(robot, readings, bootstrap=40, seed=5)
    assert np.isfinite(few.replicates).all(axis=1).sum() < 20
    assert np.isnan(few.interval(0.9, method="bootstrap")).all()
    with pytest.raises(cdpr.InvalidInputError, match="bootstrap"):
        fit(robot, readings, bootstrap=10, jackknife=True)
    with pytest.raises(cdpr.InvalidInputError, match="bootstrap"):
        fit(robot, readings, bootstrap=0)


@pytest.mark.parametrize("drop, single, best", [(16, 291.246, 220.849), (25, 214.133, 158.684)])
def test_fsr_26_subsets_stop_in_a_higher_basin_that_starts_escape(drop, single, best):
    readings, robot = load("fsr_26")
    subset = np.delete(readings, drop, axis=0)
    one = fit(robot, subset)
    assert one.converged and one.cost * 1e6 == pytest.approx(single, abs=1e-3)
    assert not any("found a lower one" in w for w in one.warnings)
    many = fit(robot, subset, starts=20, seed=0)
    assert many.converged and many.cost * 1e6 == pytest.approx(best, abs=1e-3)
    assert any("found a lower one" in w for w in many.warnings)
    # Both are minima of the same problem for an independent SciPy solver.
    problem = Problem(robot, subset, many.parameters, reference=ORIGIN)
    for cal in (one, many):
        again = problem.solve(problem.start(cal.values, cal.poses), tol=1e-12)
        assert 2 * again.cost == pytest.approx(cal.cost, rel=1e-6)


def test_fsr_26_robust_fits_start_from_least_squares():
    readings, robot = load("fsr_26")
    least_squares = fit(robot, readings)
    for loss, objective in (("huber", 103.295), ("soft_l1", 95.404)):
        robust = fit(robot, readings, loss=loss)
        assert robust.converged and robust.objective * 1e6 == pytest.approx(objective, abs=1e-3)
        guessed = fit(robot, readings, loss=loss, guess=dict(zip(least_squares.parameters, least_squares.values)))
        assert robust.objective == pytest.approx(guessed.objective, rel=1e-9)


def test_fsr_26_sample_25_hides_its_influence_behind_its_leverage():
    readings, robot = load("fsr_26")
    cal = fit(robot, readings)
    assert np.abs(cal.residuals[25]).max() < 2e-3
    leverage, _, _ = cal.influence[25]
    assert leverage > 0.95
    without = fit(robot, np.delete(readings, 25, axis=0), starts=20, seed=0)
    assert np.abs(without.values - cal.values).max() > 0.5


def test_data3_injected_errors_are_flagged_where_the_residuals_can_see_them():
    """10 mm into one reading, 0.5 mm noise, 50 trials. A reading that a pose absorbs (line D,
    nearly vertical, at a sample near the floor: h near 1) cannot show an error in any residual;
    ``minimal_detectable_error`` says which readings those are, and every other is flagged."""
    readings, robot = load("data3_calculated")
    rng = np.random.default_rng(0)
    flagged = false_alarms = 0
    trials = 50
    for _ in range(trials):
        noisy = readings + rng.normal(0, 5e-4, readings.shape)
        clean = fit(robot, noisy)
        false_alarms += len(clean.outliers) > 0
        mde = clean.minimal_detectable_error(0.99)
        hidden = mde > 0.010
        assert hidden[:, 3].sum() > 0  # line D at samples near the floor
        sample, cable = [int(i) for i in np.argwhere(~hidden)[rng.integers((~hidden).sum())]]
        bad = noisy.copy()
        bad[sample, cable] += 0.010
        flagged += sample in fit(robot, bad).outliers
    assert flagged >= 45, flagged
    assert false_alarms <= 0.05 * trials, false_alarms


def test_cli_in_millimetres_prints_the_readme_firmware_line(tmp_path, capsys):
    import json

    from cdpr.__main__ import main

    _, robot = load("master_11")
    robot.to_file(str(tmp_path / "hangprinter.toml"))
    args = ["calibrate", str(tmp_path / "hangprinter.toml"), str(DATA / "master_11.csv"), "--units", "mm",
            "--reference", "0", "0", "0", "--free", "frame_anchors", "--fix", ",".join(FIXED)]
    assert main(args + ["--firmware", "M665"]) == 0
    out = capsys.readouterr().out
    assert "M665 W-1164.31 E-143.53 R998.78 T585.33 Y-114.98 U-977.11 I518.88 O-105.60 P2874.87" in out
    assert main(args + ["--json", "--firmware", "M669"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["unit"] == "mm"
    assert report["cost"] == pytest.approx(0.254896, abs=1e-6)
    by_name = {p["name"]: p["estimate"] for p in report["parameters"]}
    assert by_name["frame_anchors[3].z"] == pytest.approx(2874.87, abs=0.006)
    assert report["firmware"].startswith("M669 K6 A0.00:-1164.31:-143.53 B998.78:585.33:-114.98 ")
    assert report["firmware"].endswith(" D2874.87")
    cal = fit(robot, np.loadtxt(DATA / "master_11.csv", delimiter=",", skiprows=1) / 1000.0)
    with pytest.raises(cdpr.InvalidInputError, match="form"):
        cal.firmware("M999")
