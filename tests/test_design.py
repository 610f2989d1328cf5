"""cdpr.design: designs, metrics, sweeps locally and on a Dask LocalCluster, the spec command."""

import math
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from cdpr import design as D
from cdpr import presets

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples")


def radius_designs(n=6):
    builder = D.PathBuilder(presets.seed_planar("reflective"), {"r": "platform_pulleys.radius"})
    return D.Designs.grid(builder, r=np.linspace(0.0, 0.045, n))


METRICS = (D.ErrorMapMetric(resolution=0.02), D.FeasibleWorkspace(resolution=0.02),
           D.TrajectoryTensions(rate=10.0), D.ConditionNumber(resolution=0.02))


def crooked_builder(r):
    """A module-level (picklable) builder that fails for one design."""
    if r > 0.04:
        raise ValueError("no such pulley")
    return presets.seed_planar("reflective", platform_radius=r) if r > 0 else presets.seed_planar()


def negative_metric(robot):
    if robot.platform_pulleys is None:
        raise RuntimeError("needs platform pulleys")
    return -1.0


def test_radius_zero_is_the_conventional_design_and_30mm_is_exact():
    designs = radius_designs(4)  # 0, 15, 30, 45 mm
    assert designs.build(0) == _without_platform(presets.seed_planar("reflective"))
    table = D.sweep(designs, [D.ErrorMapMetric(resolution=0.02)])
    conventional = cdpr.study.error_map(presets.seed_planar("conventional"), resolution=0.02)
    assert table["error_max"][0] == pytest.approx(conventional.max, rel=1e-12)
    assert table["error_max"][2] == 0.0
    assert table["error_max"][1] > 0 and table["error_max"][3] > 0
    assert list(table["error"]) == [""] * 4


def _without_platform(robot):
    d = robot.to_dict()
    del d["platform_pulleys"]
    return cdpr.Robot.from_dict(d)


def test_table_columns_order_and_frame():
    table = D.sweep(radius_designs(3), METRICS)
    assert table.dtype.names == ("design", "r", "error_max", "error_mean", "feasible_fraction", "feasible_volume",
                                 "tension_min", "tension_max", "tension_ratio", "tension_feasible",
                                 "condition_max", "error")
    assert list(table["design"]) == [0, 1, 2]
    np.testing.assert_allclose(table["r"], [0.0, 0.0225, 0.045])
    pd = pytest.importorskip("pandas")
    frame = D.sweep(radius_designs(3), METRICS, as_frame=True)
    assert isinstance(frame, pd.DataFrame) and list(frame.columns) == list(table.dtype.names)
    assert D.tables_equal(table, D.sweep(radius_designs(3), METRICS, threads=1))


def test_samples_are_seeded_and_within_ranges():
    b = D.PathBuilder(presets.seed_planar(), {"w": "frame.width", "m": "mass"})
    for make in (D.Designs.random, D.Designs.latin_hypercube):
        a = make(b, 20, seed=3, w=(0.4, 0.8), m=(0.1, 0.2))
        np.testing.assert_array_equal(a.values, make(b, 20, seed=3, w=(0.4, 0.8), m=(0.1, 0.2)).values)
        assert not np.array_equal(a.values, make(b, 20, seed=4, w=(0.4, 0.8), m=(0.1, 0.2)).values)
        assert np.all((a.values >= [0.4, 0.1]) & (a.values <= [0.8, 0.2]))
    lhs = D.Designs.latin_hypercube(b, 10, seed=0, w=(0.0, 1.0), m=(0.0, 1.0)).values
    for j in range(2):  # one sample per stratum
        assert sorted(np.floor(lhs[:, j] * 10).astype(int)) == list(range(10))
    robot = a.build(0)
    anchors = robot.frame_anchors
    assert anchors[:, 0].max() - anchors[:, 0].min() == pytest.approx(a.values[0, 0])
    assert robot.mass == pytest.approx(a.values[0, 1])


def test_failing_design_is_reported_not_raised():
    designs = D.Designs.grid(crooked_builder, r=[0.0, 0.03, 0.045])
    table = D.sweep(designs, [D.ErrorMapMetric(resolution=0.02), negative_metric])
    assert table["error"][2].startswith("design: ValueError: no such pulley")
    assert math.isnan(table["error_max"][2]) and math.isnan(table["negative_metric"][2])
    # A failing metric blanks only its own columns.
    assert "negative_metric" in table["error"][0] and "needs platform pulleys" in table["error"][0]
    assert math.isnan(table["negative_metric"][0]) and table["error_max"][0] > 0
    assert table["error"][1] == "" and table["negative_metric"][1] == -1.0


def test_robot_lists_and_custom_metrics():
    robots = [presets.seed_planar(), presets.seed_planar("reflective")]
    table = D.sweep(robots, {"cables": lambda r: r.n_cables, "pulleys": lambda r: float(r.has_pulleys)})
    assert list(table["name"]) == [r.name for r in robots]
    assert list(table["cables"]) == [2.0, 2.0]


def test_client_without_dask_or_bad_spec_gives_clear_messages(tmp_path, monkeypatch):
    bad = tmp_path / "bad.toml"
    bad.write_text('[robot]\npreset = "nope"\n[[parameters]]\nname = "a"\ntarget = "mass"\nvalues = [1.0]\n')
    parser = __import__("argparse").ArgumentParser()
    D.add_arguments(parser)
    assert D.run(parser.parse_args([str(bad)])) == 2
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"cdpr\[distributed\]"):
        D.sweep(radius_designs(2), METRICS, client=object())


def test_robots_pickle_across_processes(tmp_path):
    robot = radius_designs(3).build(1)
    path = tmp_path / "robot.pickle"
    path.write_bytes(pickle.dumps(robot))
    code = ("import pickle, sys; r = pickle.load(open(sys.argv[1], 'rb')); "
            "print(repr(float(r.cable_lengths(r.home, model='pulley').sum())))")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert float(out.stdout) == float(robot.cable_lengths(robot.home, model="pulley").sum())


def test_spec_command_writes_csv_in_spec_order(tmp_path):
    spec = os.path.join(EXAMPLES, "seed_planar_pulley_radius_sweep.toml")
    parser = __import__("argparse").ArgumentParser()
    D.add_arguments(parser)
    out, plot = tmp_path / "r.csv", tmp_path / "r.png"
    assert D.run(parser.parse_args([spec, "--out", str(out), "--plot", str(plot)])) == 0
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[:3] == ["design", "platform_radius", "error_max"]
    assert len(lines) == 20 and [int(l.split(",")[0]) for l in lines[1:]] == list(range(19))
    assert plot.stat().st_size > 0


# -- on a Dask cluster ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       env={"RAYON_NUM_THREADS": "1"})
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_cluster_gives_the_local_table(client):
    designs = radius_designs(6)
    local = D.sweep(designs, METRICS)
    remote = D.sweep(designs, METRICS, client=client, chunk_size=2)
    assert D.tables_equal(local, remote)
    assert D.tables_equal(local, D.sweep(designs, METRICS, client=client, chunk_size=1))


def test_cluster_reports_failing_designs(client):
    designs = D.Designs.grid(crooked_builder, r=[0.0, 0.045])
    table = D.sweep(designs, [D.ErrorMapMetric(resolution=0.02), negative_metric], client=client)
    assert D.tables_equal(table, D.sweep(designs, [D.ErrorMapMetric(resolution=0.02), negative_metric]))
    assert table["error"][1].startswith("design: ValueError")


def test_cluster_sweeps_robot_lists(client):
    robots = [presets.seed_planar(), presets.seed_spatial("reflective")]
    metrics = [D.ErrorMapMetric(resolution=0.05)]
    assert D.tables_equal(D.sweep(robots, metrics), D.sweep(robots, metrics, client=client))


def test_feasible_volume_uses_the_grids_own_cell():
    # The grid spreads equal steps over the bounds, at most `resolution` each: the volume is the
    # feasible count times the product of the actual steps, not resolution**dim.
    robot = cdpr.presets.seed_planar()
    fraction, volume = D.FeasibleWorkspace(resolution=0.03).evaluate(robot)
    g = cdpr.workspace.grid(robot, resolution=0.03)
    steps = [float(np.diff(axis)[0]) for axis in g.axes]
    assert any(abs(s - 0.03) > 1e-4 for s in steps)  # a case where the two differ
    assert volume == pytest.approx(float(g.feasible.sum()) * np.prod(steps), rel=1e-12)
    assert fraction == pytest.approx(float(g.feasible.mean()), rel=1e-12)
    assert 0 < fraction < 1
