"""What the command line prints: JSON also when the answer is no, errors for options that would
be ignored, usage and help, progress counts, numbers without float noise, and messages that name
what to pass."""

import os
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from conftest import cli, one_json

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def test_json_is_printed_when_the_answer_is_no(capsys):
    code, out, err = cli(capsys, "tensions", "seed_planar", 0.25, 0.55, "--json")
    answer = one_json(out)
    assert code == 1 and answer["feasible"] is False and answer["defined"] is True
    code, out, _ = cli(capsys, "fk", "seed_planar", 0.1, 0.1, "--json")
    assert code == 1 and one_json(out)["converged"] is False
    code, out, _ = cli(capsys, "ik", "seed_planar", 0.02, 0.28, "--json")
    assert code == 0 and one_json(out)["defined"] is True


@pytest.mark.parametrize("args, message", [
    (("ik", "example_6dof", 0, 0, 1, 0, 0, 0, "--cable", "sagging", "--model", "pulley"),
     "--cable sagging: sagging cables have only the point model"),
    (("ik", "seed_spatial:reflective", 0, 0, 0.3, 0, "--design", "conventional"), "contradicts"),
    (("ik", EXAMPLES / "planar_1r2t.toml", 0, 0.75, 0, "--design", "reflective"), "--design: only for the seed"),
    (("ik", "example_6dof", 0, 0, 1, 0, 0, 0, "--design", "reflective"), "example_6dof has no designs"),
    (("ik", "seed_planar", 0, 0.3, "--method", "centroid"), "--method centroid: only with --cable"),
    (("fk", "seed_planar", -0.1, 0.3), "lengths: cable 0: a cable length must be finite and >= 0 m, got -0.1"),
    (("fk", "seed_planar", 0.3, "nan"), "lengths: cable 1: a cable length must be finite"),
    (("fk", "seed_planar", 0.3, 0.3, "--max-residual", "0"), "--max-residual"),
    (("workspace", "seed_planar", "--resolution", "0"), "--resolution: must be a finite step > 0 m, got 0"),
    (("workspace", "seed_planar", "--resolution", "-0.01"), "--resolution: must be a finite step > 0 m"),
    (("workspace", "seed_planar", "--resolution", "nan"), "--resolution: must be a finite step > 0 m"),
    (("workspace", "seed_planar", "--resolution", "1e-9"), "more than the limit of 5,000,000"),
    (("errormap", "seed_planar", "--resolution", "0"), "--resolution: must be a finite step > 0 m, got 0"),
    (("errormap", "seed_planar", "--resolution", "1e-9"), "more than the limit of 5,000,000"),
])
def test_options_that_would_be_ignored_are_errors(capsys, args, message):
    code, out, err = cli(capsys, *args)
    assert code == 2 and out == "" and message in err, err
    assert err.count("\n") == 1


def test_bare_cdpr_prints_usage_on_stderr():
    out = subprocess.run([sys.executable, "-m", "cdpr"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and out.stdout == "" and out.stderr.startswith("usage: cdpr")


def test_help_is_plain_text_for_wheel_users():
    out = subprocess.run([sys.executable, "-m", "cdpr", "--help"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and "``" not in out.stdout and "docs/" not in out.stdout
    assert "python -m cdpr.examples" in out.stdout


def test_progress_bars_count_items():
    env = dict(os.environ, CDPR_PROGRESS="1")
    out = subprocess.run([sys.executable, "-m", "cdpr", "study", "--seed-only", "--duration", "0.5", "--rate", "20"],
                         capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    counts = re.findall(r"(\d+(?:\.\d+)?)/(\d+(?:\.\d+)?) \[", out.stderr)
    assert counts and ("8", "8") in counts and " experiments/s" in out.stderr, out.stderr
    assert all("." not in done + total for done, total in counts), counts
    out = subprocess.run([sys.executable, "-m", "cdpr", "workspace", "seed_planar", "--resolution", "0.05"],
                         capture_output=True, text=True, timeout=300, env=env)
    counts = re.findall(r"(\d+(?:\.\d+)?)/(\d+(?:\.\d+)?) \[", out.stderr)
    assert counts and all("." not in d + t for d, t in counts) and " poses/s" in out.stderr, out.stderr
    assert counts[-1][0] == counts[-1][1] == str(13 * 13)


def test_human_numbers_have_no_float_noise(capsys):
    code, out, _ = cli(capsys, "show", "seed_spatial")
    assert "0.00011625" in out and "00011624999" not in out
    assert not re.search(r"\d\.\d*(9999999|0000000)\d", out), out
    code, out, _ = cli(capsys, "workspace", "seed_spatial", "--resolution", "0.05")
    assert not re.search(r"e-1\d|\d\.\d*(9999999|0000000)\d", out), out
    # Residuals at rounding say so instead of printing 6.081e-16.
    code, out, _ = cli(capsys, "tensions", "seed_spatial", 0.02, 0, 0.3, 0)
    assert code == 0 and "residual |A t - w| < 1e-12 (rounding)" in out and not re.search(r"\d\.\d+e-1", out)
    code, out, _ = cli(capsys, "fk", "seed_planar", 0.1, 0.1)
    assert code == 1 and re.search(r"residual = \d\.\d{3}e-01 m", out)


def test_scalar_radius_errors_name_the_field_as_written(tmp_path):
    text = (EXAMPLES / "seed_spatial_conventional.toml").read_text()
    text = re.sub(r"(\[frame_pulleys\][^\[]*?)radius = \[[^\]]*\]", r"\1radius = -0.01", text, flags=re.S)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"frame_pulleys\.radius: must be finite and > 0, got -0\.01") as info:
        cdpr.Robot.from_file(path)
    assert "radius[" not in str(info.value)


def test_no_home_says_what_to_pass():
    robot = cdpr.Robot("2T", [[-1, 1], [1, 1]], [[0, 0], [0, 0]])
    with pytest.raises(ValueError, match="centre: got None .*pass the trajectory's centre pose"):
        cdpr.trajectory.circle(robot.home, 0.1)
    with pytest.raises(ValueError, match="home: the robot has no home .* pass home="):
        cdpr.study.error_map(robot)


def test_convert_of_a_caspr_bodies_file_asks_for_its_cables(capsys, tmp_path):
    code, _, err = cli(capsys, "convert", ROOT / "tests" / "data" / "seed_spatial_bodies.xml", tmp_path / "x.toml")
    assert code == 2 and "--cables CABLES.xml" in err and "convert it first" not in err


def test_a_sweep_of_a_robot_file_says_so():
    out = subprocess.run([sys.executable, "-m", "cdpr", "sweep", str(EXAMPLES / "planar_1r2t.toml")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "this is a robot file, not a sweep spec" in out.stderr
    assert out.stderr.count(str(EXAMPLES / "planar_1r2t.toml")) == 1 and "unknown keys" not in out.stderr


def test_the_bench_table_columns_line_up_with_long_names():
    from cdpr import bench

    times = np.array([1000.0, 2000.0]), np.array([3000.0, 4000.0])
    rows = [bench.Row("seed_planar", "cable_lengths", *times, np.array([9000.0])),
            bench.Row("example_6dof_bounds_active", "loop_step", *times, None)]
    lines = bench.format_bench(rows).splitlines()
    # Every column starts where the header's does: "Rust p50" ends at the same place on each line.
    end = lines[0].index("Rust p50") + len("Rust p50")
    for line in lines[2:]:
        assert line[end - 1] != " " and line[end] == " ", line
        assert line.split()[2] == "1.500", line
    assert lines[3].startswith("example_6dof_bounds_active loop_step ")
