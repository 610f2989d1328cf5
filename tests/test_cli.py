"""The command line: exit codes (0 yes, 1 no, 2 bad usage/input), one-line errors, --json."""

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from conftest import cli, one_json

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
DATA = ROOT / "tests" / "data"


def cli_json(capsys, *args):
    code, out, err = cli(capsys, *args, "--json")
    return code, one_json(out), err


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "cdpr", *map(str, args)], capture_output=True, text=True,
                          timeout=300, env=env)


def test_ik_json_matches_the_library(capsys):
    code, out, err = cli_json(capsys, "ik", EXAMPLES / "seed_planar_reflective.toml", 0.05, 0.3, "--model", "pulley")
    assert code == 0 and err == ""
    robot = cdpr.Robot.from_file(EXAMPLES / "seed_planar_reflective.toml")
    ik = robot.inverse_kinematics([0.05, 0.3], model="pulley")
    assert out["robot"] == "seed_planar_reflective" and out["motion"] == "2T" and out["model"] == "pulley"
    np.testing.assert_allclose(out["lengths"], ik.lengths, rtol=0, atol=0)
    np.testing.assert_allclose(out["free_lengths"], ik.free_lengths, rtol=0, atol=0)
    np.testing.assert_allclose(out["directions"], ik.directions)
    assert set(out) == {"robot", "motion", "model", "pose", "defined", "lengths", "free_lengths", "directions",
                        "frame_exits", "platform_exits", "angles"}
    assert len(out["angles"]) == 2


def test_preset_names_and_designs(capsys):
    code, a, _ = cli_json(capsys, "ik", "seed_spatial:reflective", 0, 0, 0.3, 0)
    assert code == 0 and a["robot"] == "seed_spatial_reflective"
    code, b, _ = cli_json(capsys, "ik", "seed_spatial", "--design", "reflective", 0, 0, 0.3, 0)
    assert code == 0 and b == a
    code, c, _ = cli_json(capsys, "ik", "example_6dof", 0, 0, 1.5, 0, 0, 0)
    assert code == 0 and c["robot"] == "example_6dof" and len(c["lengths"]) == 8
    code, _, err = cli(capsys, "ik", "seed_spatial:fancy", 0, 0, 0.3, 0)
    assert code == 2 and "design" in err


def test_fk_round_trip_and_no_convergence(capsys):
    robot = cdpr.presets.example_6dof()
    pose = np.array([0.4, -0.3, 1.2, 0.05, -0.02, 0.1])
    lengths = robot.cable_lengths(pose)
    code, out, _ = cli_json(capsys, "fk", "example_6dof", *lengths, "--guess", *robot.home)
    assert code == 0 and out["converged"] is True
    np.testing.assert_allclose(out["pose"], pose, atol=1e-9)
    assert set(out) == {"robot", "motion", "model", "lengths", "pose", "converged", "iterations", "residual",
                        "max_residual"}
    # Lengths that no pose produces: the answer is "no" (1), the JSON is still printed.
    code, out, err = cli_json(capsys, "fk", "seed_planar", 0.1, 0.1)
    assert code == 1 and out["converged"] is False and out["residual"] > 1e-3
    assert err.count("\n") == 1 and "did not converge" in err


def test_tensions_feasible_and_infeasible(capsys):
    code, out, _ = cli_json(capsys, "tensions", EXAMPLES / "planar_1r2t.toml", 0, 0.75, 0)
    assert code == 0 and out["feasible"] is True and out["method"] == "exact"
    robot = cdpr.Robot.from_file(EXAMPLES / "planar_1r2t.toml")
    np.testing.assert_allclose(out["tensions"], robot.tensions([0, 0.75, 0]).tensions)
    assert set(out) == {"robot", "motion", "model", "pose", "method", "defined", "feasible", "tensions", "residual",
                        "iterations", "t_min", "t_max"}
    code, out, err = cli_json(capsys, "tensions", "seed_planar", 0, 0.59)
    assert code == 1 and out["feasible"] is False and "no tensions" in err
    code, out, _ = cli_json(capsys, "tensions", "seed_spatial", 0, 0, 0.3, 0, "--method", "closed_form")
    assert code == 0 and out["method"] == "closed_form"


@pytest.mark.parametrize("args, words", [
    (("ik", "seed_planar", 0, 0.3, 1), "needs 2 numbers"),
    (("ik", "no_such_robot", 0, 0.3), "neither a file nor a preset"),
    (("ik", "seed_planar", 0, 0.3, "--model", "elastic"), "invalid choice"),
    (("ik",), "required"),
    (("fk", "seed_planar", 0.4), "2 cables"),
    (("tensions", "seed_planar", 0, 0.3, "--method", "magic"), "invalid choice"),
    (("ik", "seed_planar", "zero", 0.3), "invalid float"),
    (("frobnicate",), "invalid choice"),
    (("convert", "seed_planar", "out.yaml"), ".toml or .json"),
    (("workspace", "seed_planar", "--plot", "ws.bmp"), "extension"),
    (("workspace", "seed_planar", "--resolution", "-1"), "resolution"),
])
def test_bad_usage_is_exit_2_with_one_line(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(capsys, *args)
    assert code == 2
    assert err.count("\n") == 1 and words in err and "Traceback" not in err, err


def test_bad_robot_file_is_exit_2(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('format = 1\nmotion = "2T"\nframe_anchors = [[0, 1]]\n')
    code, _, err = cli(capsys, "ik", bad, 0, 0.5)
    assert code == 2 and err.startswith("cdpr ik: error:") and err.count("\n") == 1
    code, _, err = cli(capsys, "show", DATA / "seed_planar_bodies.xml")
    assert code == 2 and "convert" in err


def test_workspace_json_and_one_figure(capsys, tmp_path):
    code, out, _ = cli_json(capsys, "workspace", "seed_planar", "seed_spatial:reflective", "--resolution", 0.02,
                            "--plot", tmp_path / "ws.png")
    assert code == 0
    rows = out["workspaces"]
    assert [r["robot"] for r in rows] == ["seed_planar_conventional", "seed_spatial_reflective"]
    for row in rows:
        assert set(row) == {"robot", "motion", "model", "resolution", "steps", "bounds", "orientation", "grid_points", "feasible_points",
                            "fraction", "extent"}
        assert 0 < row["feasible_points"] <= row["grid_points"]
    assert [p.name for p in tmp_path.iterdir()] == ["ws.png"]
    # A robot whose workspace is empty: the answer is no.
    code, out, err = cli_json(capsys, "workspace", EXAMPLES / "planar_1r2t.toml", "--model", "point",
                              "--resolution", 0.1)
    assert code in (0, 1) and (code == 1) == (out["workspaces"][0]["feasible_points"] == 0)


def test_errormap_json_and_plot(capsys, tmp_path):
    code, out, _ = cli_json(capsys, "errormap", "--resolution", 0.03, "--plot", tmp_path / "em.png")
    assert code == 0 and len(out["maps"]) == 6
    by_name = {(m["group"].split(":")[0], m["name"]): m for m in out["maps"]}
    assert by_name[("seed_planar", "conventional")]["max_mm"] > 1
    assert by_name[("seed_planar", "reflective")]["max_mm"] < 1e-6
    assert by_name[("seed_spatial", "conventional")]["z"] == pytest.approx(0.30)
    assert (tmp_path / "em.png").stat().st_size > 10_000
    code, out, _ = cli_json(capsys, "errormap", "seed_planar:reflective", "--resolution", 0.05)
    assert code == 0 and len(out["maps"]) == 1 and out["maps"][0]["z"] is None


def test_study_json(capsys, tmp_path):
    code, out, _ = cli_json(capsys, "study", "--seed-only", "--duration", 2, "--rate", 20,
                            "--plot", tmp_path / "study.png")
    assert code == 0 and len(out["rows"]) == 8
    row = out["rows"][0]
    assert set(row) == {"robot", "design", "controller", "trajectory", "variant", "max_mm", "mean_mm",
                        "path_max_mm", "path_mean_mm", "seed_max_mm", "seed_mean_mm"}
    assert row["seed_max_mm"] == 6.89
    assert (tmp_path / "study.png").stat().st_size > 10_000


def test_convert_all_formats(capsys, tmp_path):
    reference = cdpr.io.read_caspr(DATA / "seed_planar_bodies.xml", DATA / "seed_planar_cables.xml")
    code, out, _ = cli(capsys, "convert", DATA / "seed_planar_bodies.xml", "--cables", DATA / "seed_planar_cables.xml",
                       tmp_path / "caspr.toml")
    assert code == 0 and cdpr.Robot.from_file(tmp_path / "caspr.toml") == reference
    code, out, _ = cli_json(capsys, "convert", DATA / "seed_spatial.wcrfx", tmp_path / "wirex.json")
    assert code == 0 and out["n_cables"] == 8
    assert cdpr.Robot.from_file(tmp_path / "wirex.json") == cdpr.io.read_wirex(DATA / "seed_spatial.wcrfx")
    code, _, _ = cli(capsys, "convert", tmp_path / "wirex.json", tmp_path / "again.toml")
    assert code == 0 and cdpr.Robot.from_file(tmp_path / "again.toml") == cdpr.Robot.from_file(tmp_path / "wirex.json")
    code, _, _ = cli(capsys, "convert", "seed_planar:reflective", tmp_path / "p.toml")
    assert code == 0 and cdpr.Robot.from_file(tmp_path / "p.toml") == cdpr.presets.seed_planar("reflective")


def test_show_prints_and_draws(capsys, tmp_path):
    for k, robot in enumerate(["seed_planar:reflective", "seed_spatial:reflective", "example_6dof",
                               EXAMPLES / "planar_1r2t.toml", EXAMPLES / "suspended_3t.toml"]):
        code, out, err = cli(capsys, "show", robot, "--plot", tmp_path / f"r{k}.png")
        assert code == 0, err
        assert "robot file:" in out and "motion" in out
        assert (tmp_path / f"r{k}.png").stat().st_size > 10_000
    code, out, _ = cli_json(capsys, "show", "seed_planar")
    assert code == 0 and out["robot"]["motion"] == "2T" and len(out["lengths"]) == 2
    assert cdpr.Robot.from_dict({k: v for k, v in out["robot"].items()}) == cdpr.presets.seed_planar()


def test_demo_prints_no_negative_zero(capsys):
    code, out, _ = cli(capsys, "demo")
    assert code == 0 and "structure matrix" in out
    import re

    assert not re.search(r"-0\.(?!\d)", out), out


def test_console_script_and_module_agree():
    script = shutil.which("cdpr", path=os.path.dirname(sys.executable))
    assert script is not None
    a = subprocess.run([script, "ik", "seed_planar", "0", "0.3", "--json"], capture_output=True, text=True)
    b = run("ik", "seed_planar", 0, 0.3, "--json")
    assert a.returncode == b.returncode == 0 and a.stdout == b.stdout


def test_broken_pipe_is_quiet():
    read, write = os.pipe()
    os.close(read)  # every write to stdout fails with EPIPE
    try:
        out = subprocess.run([sys.executable, "-m", "cdpr", "demo"], stdout=write, stderr=subprocess.PIPE,
                             text=True, timeout=120)
    finally:
        os.close(write)
    assert "Traceback" not in out.stderr and "BrokenPipe" not in out.stderr, out.stderr
    assert out.returncode == 0


def test_without_matplotlib_one_line_hint(tmp_path):
    (tmp_path / "sitecustomize.py").write_text("import sys\nsys.modules['matplotlib'] = None\n")
    env = dict(os.environ, PYTHONPATH=str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = run("show", "seed_planar", "--plot", tmp_path / "r.png", env=env)
    assert out.returncode == 2
    assert out.stderr == "cdpr show: error: figures need matplotlib: pip install 'cdpr[plot]'\n"
    # Everything else still works without it.
    out = run("ik", "seed_planar", 0, 0.3, env=env)
    assert out.returncode == 0
    code = ("import cdpr.plot\ntry:\n    cdpr.plot.robot(cdpr.presets.seed_planar())\n"
            "except ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", "import cdpr\n" + code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "figures need matplotlib: pip install 'cdpr[plot]'"


def test_progress_is_silent_when_stderr_is_not_a_terminal():
    out = run("errormap", "--resolution", 0.05)
    assert out.returncode == 0 and out.stderr == ""


def test_study_cables_fits_the_seed_maxima():
    out = subprocess.run([sys.executable, "-m", "cdpr", "study", "--cables", "--duration", "2", "--rate", "20",
                          "--json"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert len(result["experiments"]) == 4
    keys = {"robot", "trajectory", "seed_max_mm", "seed_mean_mm", "ea_fit_error_N", "ea_fit_path_N",
            "mean_error_mm_at_fit", "mean_path_mm_at_fit"}
    for e in result["experiments"]:
        assert keys <= set(e)
        # The error falls as the cables stiffen.
        assert e["max_mm"][0] > e["max_mm"][-1] and e["max_path_mm"][0] > e["max_path_mm"][-1]
        # Each fit, re-evaluated, reproduces its own target within 1 %.
        assert e["ea_fit_error_N"] is not None and e["ea_fit_path_N"] is not None
        assert abs(e["max_error_mm_at_fit"] - e["seed_max_mm"]) <= 0.01 * e["seed_max_mm"]
        assert abs(e["max_path_mm_at_fit"] - e["seed_max_mm"]) <= 0.01 * e["seed_max_mm"]
        assert 0 < e["mean_error_mm_at_fit"] < e["max_error_mm_at_fit"]
        assert 0 < e["mean_path_mm_at_fit"] < e["max_path_mm_at_fit"]


@pytest.mark.parametrize("cable", ["elastic", "sagging"])
def test_ik_with_cable_mechanics(tmp_path, cable):
    d = cdpr.presets.example_6dof().to_dict()
    d["cables"] = {"axial_stiffness": 2.0e5, "linear_mass": 0.05}  # a Dyneema-like line
    robot = cdpr.Robot.from_dict(d)
    path = tmp_path / "robot.toml"
    robot.to_file(path)
    pose = [0.2, -0.1, 1.6, 0.0, 0.0, 0.1]
    out = subprocess.run([sys.executable, "-m", "cdpr", "ik", str(path), *map(str, pose), "--cable", cable, "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    expected = robot.unstrained_lengths(pose, cable=cable)
    np.testing.assert_allclose(result["unstrained_lengths"], expected.lengths, rtol=1e-12)
    # Independent: the equilibrium of those unstrained lengths is the pose again.
    back = robot.equilibrium(result["unstrained_lengths"], cable=cable, guess=pose)
    assert back.converged
    np.testing.assert_allclose(back.pose, pose, atol=1e-9)
    rigid = subprocess.run([sys.executable, "-m", "cdpr", "ik", "example_6dof", *map(str, pose), "--cable", cable],
                           capture_output=True, text=True, timeout=120)
    assert rigid.returncode == 2 and "rigid cables" in rigid.stderr


# -- one shape for every command ------------------------------------------------------------------

def sphere_on_cable_0(tmp_path, radius=0.2):
    """An obstacle file: a sphere centred on cable 0 of example_6dof at its home (the span from
    (-6, -4.5, 3.5) to (-0.3, -0.25, 1.7), whose midpoint it holds)."""
    centre = 0.5 * (np.array([-6.0, -4.5, 3.5]) + np.array([-0.3, -0.25, 1.7]))
    path = tmp_path / "sphere.toml"
    path.write_text(f'[[obstacles]]\nkind = "sphere"\nradius = {radius}\ncentre = {centre.tolist()}\n')
    return path


def robot_with_cables(tmp_path, diameter=0.001):
    """example_6dof with cables of ``diameter`` (m), as a robot file."""
    description = cdpr.presets.example_6dof().to_dict()
    description["cables"] = {"diameter": diameter}
    path = tmp_path / "thick.toml"
    cdpr.Robot.from_dict(description).to_file(path)
    return path


def test_interference_at_one_pose(capsys, tmp_path):
    robot = cdpr.presets.example_6dof()
    home = robot.home
    # The command says what the library says.
    for pose in (home, home + [0.5, -0.3, 0.2, 0.1, -0.05, 0.2]):
        expected = robot.interference(pose)
        code, out, err = cli_json(capsys, "interference", "example_6dof", *pose)
        assert code == (0 if expected.free else 1) and out["free"] is bool(expected.free)
        assert out["clearance"] == pytest.approx(expected.clearance, rel=1e-12, abs=1e-15)
        assert out["cable_pairs"] == expected.cable_pairs.tolist() and out["obstacles"] == 0
        assert out["model"] == "point" and out["defined"] is True
    # A sphere on the middle of cable 0 (1 mm thick): cable 0 touches obstacle 0; the answer is no.
    thick, obstacles = robot_with_cables(tmp_path), sphere_on_cable_0(tmp_path)
    code, out, err = cli_json(capsys, "interference", thick, *home, "--obstacles", obstacles)
    assert code == 1 and out["free"] is False and out["obstacles"] == 1
    assert [0, 0] in out["cable_obstacles"] and out["clearance"] < 0
    assert "no: the pose interferes" in err and err.count("\n") == 1
    code, text, _ = cli(capsys, "interference", thick, *home, "--obstacles", obstacles)
    assert code == 1 and "free=False" in text and "(0, 0)" in text
    code, _, err = cli(capsys, "interference", "example_6dof", 0, 0)
    assert code == 2 and "6 numbers" in err
    code, _, err = cli(capsys, "interference", "example_6dof", *home, "--margin", "nan")
    assert code == 2 and "--margin" in err


def test_show_with_obstacles(capsys, tmp_path):
    thick, obstacles = robot_with_cables(tmp_path), sphere_on_cable_0(tmp_path)
    code, out, _ = cli_json(capsys, "show", thick, "--obstacles", obstacles)
    assert code == 0 and out["obstacles"] == 1 and out["free"] is False and out["clearance"] < 0
    assert out["model"] == "point"  # --model's one default
    code, text, _ = cli(capsys, "show", thick, "--obstacles", obstacles)
    assert code == 0 and "1: free=False" in text
    pytest.importorskip("matplotlib")
    code, _, err = cli(capsys, "show", thick, "--obstacles", obstacles, "--plot", tmp_path / "show.png")
    assert code == 0 and (tmp_path / "show.png").stat().st_size > 10_000


def test_workspace_interference_json_extends_the_workspace_schema(capsys):
    args = ("workspace", "seed_planar", "--resolution", "0.02")
    code, plain, _ = cli_json(capsys, *args)
    assert code == 0
    code, usable, _ = cli_json(capsys, *args, "--interference")
    (plain,), (usable,) = plain["workspaces"], usable["workspaces"]
    assert set(plain) <= set(usable)
    assert set(usable) - set(plain) == {"margin", "obstacles", "unit", "volumes", "points"}
    assert usable["grid_points"] == plain["grid_points"] and usable["steps"] == plain["steps"]
    assert usable["feasible_points"] == usable["points"]["usable"] <= plain["feasible_points"]
    assert usable["points"]["wrench"] == plain["feasible_points"]


def test_summaries_print_the_real_grid_step(capsys):
    robot = cdpr.presets.seed_planar()
    grid = cdpr.workspace.grid(robot, resolution=0.04)
    steps = {round(1e3 * float(a[1] - a[0]), 1) for a in grid.axes}
    assert all(s < 40.0 for s in steps)  # equal steps across the frame, at most the resolution
    code, text, _ = cli(capsys, "workspace", "seed_planar", "--resolution", "0.04")
    assert code == 0
    shown = ", ".join(f"{axis} {s:g}" for axis, s in zip("xy", [round(1e3 * float(a[1] - a[0]), 1) for a in grid.axes]))
    assert (f"grid step {steps.pop():g} mm" if len(steps) == 1 else f"grid step {shown} mm") in text
    code, text, _ = cli(capsys, "workspace", "seed_planar", "--resolution", "0.04", "--interference")
    assert code == 0 and "grid step 0.04 m" not in text and " mm" in text


def test_html_takes_interference_and_several_robots(capsys, tmp_path):
    pytest.importorskip("plotly")
    target = tmp_path / "ws.html"
    code, _, err = cli(capsys, "workspace", "seed_planar", "seed_spatial", "--resolution", "0.05", "--html", target)
    assert code == 0 and (tmp_path / "ws_0.html").exists() and (tmp_path / "ws_1.html").exists()
    code, _, err = cli(capsys, "workspace", "seed_planar", "--resolution", "0.05", "--interference", "--html", target)
    assert code == 0 and target.stat().st_size > 100_000


def test_calibrate_json_is_one_line_and_reference_takes_numbers(capsys, tmp_path):
    nominal = cdpr.presets.example_6dof()
    description = nominal.to_dict()
    anchors = np.asarray(description["frame_anchors"], dtype=float)
    anchors[[1, 3, 5, 7]] += np.array([[3e-3, -2e-3, 1e-3], [-2e-3, 1e-3, 2e-3], [1e-3, 2e-3, -3e-3], [2e-3, -1e-3, 1e-3]])
    description["frame_anchors"] = anchors.tolist()
    truth = cdpr.Robot.from_dict(description)
    rng = np.random.default_rng(2)
    poses = nominal.home + np.c_[rng.uniform(-1, 1, (40, 3)), rng.uniform(-0.1, 0.1, (40, 3))]
    reference = nominal.home
    readings = truth.cable_lengths(poses) - truth.cable_lengths(reference)
    samples = tmp_path / "samples.csv"
    np.savetxt(samples, readings, delimiter=",")
    # The gauge: anchor 0 whole, anchor 2's y and z, anchor 4's z (held at their true values).
    fixed = ["frame_anchors[0].x", "frame_anchors[0].y", "frame_anchors[0].z", "frame_anchors[2].y",
             "frame_anchors[2].z", "frame_anchors[4].z"]
    code, out, err = cli_json(capsys, "calibrate", "example_6dof", samples, "--free", "frame_anchors",
                              "--fix", ",".join(fixed), "--reference", *reference)
    assert code == 0 and out["converged"]
    library = cdpr.calibrate(nominal, readings, reference=reference, free="frame_anchors", fixed=fixed)
    estimates = {p["name"]: p["estimate"] for p in out["parameters"]}
    assert estimates == {name: pytest.approx(v, abs=1e-12) for name, v in zip(library.parameters, library.values)}
    np.testing.assert_allclose([estimates[f"frame_anchors[{i}].{'xyz'[a]}"] for i, a in ((1, 0), (3, 2), (7, 1))],
                               [anchors[1, 0], anchors[3, 2], anchors[7, 1]], atol=1e-8)
    code, _, err = cli(capsys, "calibrate", "example_6dof", samples, "--free", "frame_anchors",
                       "--reference", "0,0,1.5,0,0,0")
    assert code == 2 and "--reference" in err
