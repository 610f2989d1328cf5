"""Closed-loop Monte Carlo on the sweep runner (cdpr.design.monte_carlo): each sample against a
direct simulate_loop of the same plant, the drawn statistics, byte-identical tables here, with
threads and on a Dask LocalCluster, the plot and the command line."""

import json
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from cdpr import design as D, presets, trajectory

ROBOT = presets.seed_planar("conventional")
REFERENCE = trajectory.circle(ROBOT.home, 0.1, duration=2.0, rate=1000.0, motion=ROBOT.motion)
PLANT = {"model": "pulley"}
COLUMNS = D.CLOSED_LOOP_COLUMNS


def direct(robot, controller="computed_torque", **plant):
    """The closed loop run by hand: the controller on the nominal robot, the plant on ``robot``."""
    p = cdpr.Plant(robot, **{**PLANT, **plant})
    c = D.ControllerFactory(controller)(ROBOT, p)
    return cdpr.simulate_loop(p, c, REFERENCE)


def values(result):
    return tuple(float(getattr(result, c)) for c in COLUMNS)


def row_values(row):
    return tuple(float(row[c]) for c in COLUMNS)


def test_without_uncertainty_every_sample_is_the_nominal_loop():
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=3, seed=1, plant=PLANT)
    nominal = values(direct(ROBOT))
    assert table.dtype.names[:5] == ("design", "seed", "geometry_rms", "mass_scale", "delay")
    for row in table:
        assert row["error"] == ""
        assert row["geometry_rms"] == 0.0 and row["mass_scale"] == 1.0 and row["delay"] == 0.0
        assert row_values(row) == nominal  # exactly: the same plant, controller and reference
    assert 5e-3 < nominal[0] < 6e-3 and nominal[6] == 0  # the pulley error (5.4 mm), every step feasible


def test_a_delay_sample_is_the_direct_delayed_plant():
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=6, seed=4, delay=[0, 1, 3], plant=PLANT)
    assert set(table["delay"]) <= {0.0, 1.0, 3.0} and len(set(table["delay"])) > 1
    for row in table:
        assert row_values(row) == values(direct(ROBOT, delay=int(row["delay"]), seed=int(row["seed"])))
    by_delay = {d: table["position_error_max"][table["delay"] == d] for d in set(table["delay"])}
    assert len({float(v[0]) for v in by_delay.values()}) == len(by_delay)  # the delay changes the loop


def test_an_encoder_sample_is_the_direct_quantised_plant():
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=3, seed=2, counts_per_turn=[4096, 65536],
                          encoder_noise=1e-4, plant=PLANT)
    for row in table:
        encoders = cdpr.Encoders(int(row["counts_per_turn"]), noise=1e-4)
        assert row_values(row) == values(direct(ROBOT, encoders=encoders, seed=int(row["seed"])))
    # Each sample's noise comes from its own seed.
    assert len(set(table["seed"])) == 3


def test_geometry_and_mass_draws_have_the_requested_statistics():
    std, mass_error, n = 2e-3, 0.1, 400
    uncertainty = D.Uncertainty(geometry_std=std, mass_error=mass_error)
    designs = D.monte_carlo_designs(ROBOT, uncertainty, samples=n, seed=7, plant=PLANT)
    nominal = ROBOT.to_dict()
    errors = []
    for k in range(0, n, 20):
        sample = designs.build(k)
        d = sample.robot.to_dict()
        e = np.concatenate([(np.asarray(d[key]) - np.asarray(nominal[key])).ravel()
                            for key in ("frame_anchors", "platform_anchors")])
        assert np.sqrt(np.mean(e**2)) == pytest.approx(designs.params(k)["geometry_rms"], rel=1e-12)
        assert d["mass"] == pytest.approx(nominal["mass"] * designs.params(k)["mass_scale"], rel=1e-12)
        assert np.allclose(d["inertia"], np.asarray(nominal["inertia"]) * designs.params(k)["mass_scale"])
        assert sample.plant["seed"] == int(designs.params(k)["seed"])
        errors.append(e)
    errors = np.concatenate(errors)
    # 20 samples x 8 coordinates: the sample std within 4 standard errors of the requested one.
    assert abs(errors.std() / std - 1) < 4 / np.sqrt(2 * errors.size)
    scale = designs.values[:, designs.names.index("mass_scale")]
    assert abs(scale.mean() - 1) < 4 * mass_error / np.sqrt(n)
    assert abs(scale.std() / mass_error - 1) < 4 / np.sqrt(2 * n)


def test_a_perturbed_sample_is_the_direct_loop_on_its_true_robot():
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=3, seed=3, geometry_std=1e-3,
                          mass_error=0.1, plant=PLANT)
    designs = D.monte_carlo_designs(ROBOT, D.Uncertainty(geometry_std=1e-3, mass_error=0.1), samples=3, seed=3,
                                    plant=PLANT)
    nominal = values(direct(ROBOT))
    for k, row in enumerate(table):
        true = designs.build(k).robot
        assert row_values(row) == values(direct(true, seed=int(row["seed"])))
        assert row_values(row) != nominal


def test_elastic_samples_draw_the_cables_ea():
    robot = presets.seed_planar("reflective")
    winches = {"radius": robot.winch_radius, "inertia": 1e-5}
    plant = {"model": "pulley", "drive": "torque", "winches": winches}
    reference = trajectory.circle(robot.home, 1e-4, duration=0.1, rate=1000.0, motion=robot.motion)
    slow = D.ControllerFactory("computed_torque", frequency=1.6)
    nominal = cdpr.Robot.from_dict({**robot.to_dict(), "cables": {"axial_stiffness": 1e4}})
    table = D.monte_carlo(nominal, slow, reference, samples=2, seed=5, ea=(5e3, 2e4), plant=plant)
    for row in table:
        assert row["error"] == ""
        assert 5e3 <= row["axial_stiffness"] <= 2e4
        true = cdpr.Robot.from_dict({**robot.to_dict(), "cables": {"axial_stiffness": float(row["axial_stiffness"])}})
        p = cdpr.Plant(true, model="pulley", cable="elastic", drive="torque",
                       winches=cdpr.Winches(robot.winch_radius, 1e-5), seed=int(row["seed"]))
        expected = cdpr.simulate_loop(p, slow(nominal, p), reference)
        assert row_values(row) == values(expected)


# -- the same bytes everywhere ------------------------------------------------------------------------

MC = dict(samples=4, seed=11, geometry_std=5e-4, mass_error=0.05, delay=[0, 1], plant=PLANT)


def csv_bytes(table, tmp_path, name):
    path = tmp_path / name
    D.write_csv(table, path)
    return path.read_bytes()


def test_threads_give_the_same_bytes(tmp_path):
    local = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, **MC)
    threaded = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, threads=2, **MC)
    assert csv_bytes(local, tmp_path, "a.csv") == csv_bytes(threaded, tmp_path, "b.csv")
    again = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, **{**MC, "seed": 12})
    assert csv_bytes(local, tmp_path, "a.csv") != csv_bytes(again, tmp_path, "c.csv")


def test_a_dask_cluster_gives_the_same_bytes(tmp_path):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       env={"RAYON_NUM_THREADS": "1"})
    client = distributed.Client(cluster)
    try:
        remote = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, client=client, chunk_size=1, **MC)
    finally:
        client.close()
        cluster.close()
    local = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, **MC)
    assert D.tables_equal(local, remote)
    assert csv_bytes(local, tmp_path, "a.csv") == csv_bytes(remote, tmp_path, "b.csv")


# -- the rest of the surface ----------------------------------------------------------------------------

def test_the_closed_loop_metric_sweeps_given_true_robots():
    robots = [ROBOT, presets.seed_planar("reflective")]
    table = D.sweep(robots, [D.ClosedLoop(ROBOT, REFERENCE, plant=PLANT)])
    assert row_values(table[0]) == values(direct(ROBOT))
    assert row_values(table[1]) == values(direct(robots[1]))


def test_progress_and_a_failing_sample_are_reported():
    calls = []
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=2, mass_error=50.0, seed=0, plant=PLANT,
                          progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (2, 2)
    failed = [row for row in table if row["mass_scale"] <= 0]
    assert failed and all(row["error"].startswith("design: InvalidInputError: mass_scale") for row in failed)
    assert all(np.isnan(row_values(row)).all() for row in failed)


@pytest.mark.parametrize("kwargs, name", [
    (dict(samples=0), "samples"),
    (dict(samples=1.5), "samples"),
    (dict(geometry_std=float("nan")), "geometry_std"),
    (dict(geometry_std=-1.0), "geometry_std"),
    (dict(mass_error=1e400), "mass_error"),
    (dict(ea=(2e4, 1e4)), "ea"),
    (dict(ea=0.0), "ea"),
    (dict(ea=1e4), "ea: the elastic plant needs winches"),
    (dict(counts_per_turn=0), "counts_per_turn"),
    (dict(counts_per_turn=10**400), "counts_per_turn"),
    (dict(delay=-1), "delay"),
    (dict(delay=[]), "delay"),
    (dict(encoder_noise=1e-3), "encoder_noise"),
    (dict(plant={"bogus": 1}), "plant"),
    (dict(plant={"delay": 2}), "plant"),
    (dict(plant={"winches": cdpr.Winches(0.01, 1e-5)}), "plant"),
    (dict(control_rate=0.0), "control_rate"),
    (dict(seed=-1), "seed"),
])
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(cdpr.InvalidInputError, match=name):
        D.monte_carlo(ROBOT, "computed_torque", REFERENCE, **{"samples": 1, **kwargs})


def test_bad_controller_and_reference_are_refused():
    with pytest.raises(cdpr.InvalidInputError, match="controller"):
        D.monte_carlo(ROBOT, "pid", REFERENCE, samples=1)
    with pytest.raises(cdpr.InvalidInputError, match="controller"):
        D.monte_carlo(ROBOT, 3, REFERENCE, samples=1)
    spatial = presets.seed_spatial()
    with pytest.raises(cdpr.InvalidInputError, match="reference"):
        D.monte_carlo(spatial, "computed_torque", REFERENCE, samples=1)
    with pytest.raises(cdpr.InvalidInputError, match="reference"):
        D.monte_carlo(ROBOT, "computed_torque", np.zeros((3, 2)), samples=1)


def test_top_level_name_and_plot(tmp_path):
    assert cdpr.monte_carlo is D.monte_carlo
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=3, seed=0, geometry_std=1e-3, plant=PLANT)
    path = tmp_path / "mc.png"
    fig = D.plot_monte_carlo(table, filename=str(path), title="planar")
    assert path.stat().st_size > 0
    assert "3 samples" in fig.texts[0].get_text()


def cli(*args):
    return subprocess.run([sys.executable, "-m", "cdpr", "study", *args], capture_output=True, text=True, timeout=300)


def test_command_line_runs_the_seed_study_over_samples(tmp_path):
    out = cli("--closed-loop", "--monte-carlo", "2", "--duration", "2", "--geometry-std", "0", "--mass-error", "0",
              "--delay", "0", "1", "--seed", "3", "--json", "--plot", str(tmp_path / "mc.png"))
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)["rows"]
    assert [row["design"] for row in rows] == [0, 1]
    robot = presets.seed_spatial("reflective")
    reference = trajectory.circle(robot.home, 0.15, duration=2.0, rate=1000.0, motion=robot.motion)
    for row in rows:
        expected = cdpr.plant.closed_loop_run(robot, reference, delay=int(row["delay"]))
        assert row["position_error_max"] == expected.position_error_max
        assert row["infeasible_steps"] == expected.infeasible_steps
    assert (tmp_path / "mc.png").stat().st_size > 0
    refused = cli("--monte-carlo", "2")
    assert refused.returncode == 2 and "--monte-carlo: needs --closed-loop" in refused.stderr
    refused = cli("--closed-loop", "--monte-carlo", "0")
    assert refused.returncode != 0 and "samples" in refused.stderr


def test_the_printed_table_gives_each_seed_whole():
    table = D.monte_carlo(ROBOT, "computed_torque", REFERENCE, samples=2, seed=5, plant=PLANT)
    text = D.format_sweep(table, True)
    for row in table:
        assert f" {int(row['seed'])} " in text
    assert "position_error_max [mm]" in text and "orientation_error_max [mrad]" in text
