"""What a newcomer trips over (issue 20): wrong or silent answers of the CLI and the API, grids
past the frame, one way to count and to print, files and paths."""

import json
import math
import os
import pathlib
import re
import stat
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cdpr
import cdpr.examples
from cdpr import _grid
from cdpr.cli import main

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def cli(capsys, *args):
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_json(out):
    assert out.count("\n") == 1, out
    return json.loads(out)


# -- wrong or silent answers ---------------------------------------------------------------------

def test_the_pose_with_a_negative_pulley_length_is_a_geometry_error(capsys):
    robot = cdpr.presets.seed_planar()
    # Before: cable 1 had length -0.0128 m (its platform point above and right of its pulley).
    with pytest.raises(cdpr.GeometryError, match="cable 1: .*before its top"):
        robot.inverse_kinematics([0.258, 0.6], model="pulley")
    code, out, err = cli(capsys, "ik", "seed_planar", 0.258, 0.6, "--model", "pulley")
    assert code == 1 and out == "" and "no cable geometry" in err and "cable 1" in err
    # The point model is defined there.
    assert robot.cable_lengths([0.258, 0.6]).min() > 0


# One pose per pulley kind where the pulley geometry is undefined.
UNDEFINED = [
    ("seed_planar", (0.258, 0.6)),                                    # fixed frame pulley, wrap < 0
    ("seed_planar:reflective", (0.258, 0.6)),                         # fixed frame + platform pulleys
    ("seed_planar", (-0.283 + 0.04, 0.6 - 0.03 - 0.01)),             # inside the frame pulley
    ("seed_spatial", (-0.283 + 0.045, -0.283 + 0.0225, 0.3, 0.0)),   # on the frame swivel axis
    ("seed_spatial:reflective", (-0.283 + 0.045, -0.283 + 0.0225, 0.3, 0.0)),
]


@pytest.mark.parametrize("spec, pose", UNDEFINED)
def test_undefined_pulley_geometry_is_no_for_every_pulley_kind(capsys, spec, pose):
    name, _, design = spec.partition(":")
    robot = getattr(cdpr.presets, name)(design or "conventional")
    with pytest.raises(cdpr.GeometryError):
        robot.inverse_kinematics(pose, model="pulley")
    for command in ("ik", "tensions"):
        code, out, err = cli(capsys, command, spec, *pose, "--model", "pulley", "--json")
        assert code == 1, (command, err)
        answer = one_json(out)
        assert answer["defined"] is False and answer["feasible"] is False and "cable" in answer["error"]
        assert err.startswith(f"cdpr {command}: no: no cable geometry")


@settings(max_examples=200, deadline=None)
@given(x=st.floats(-0.34, 0.34), y=st.floats(-0.1, 0.7), design=st.sampled_from(["conventional", "reflective"]),
       r=st.floats(0.02, 0.04), crossed=st.booleans())
def test_pulley_lengths_are_never_negative(x, y, design, r, crossed):
    sense = ("ccw", "cw") if crossed else ("cw", "ccw")
    robot = cdpr.presets.seed_planar(design, **({"platform_radius": r, "platform_sense": sense}
                                                if design == "reflective" else {}))
    try:
        ik = robot.inverse_kinematics([x, y], model="pulley")
    except cdpr.GeometryError:
        return
    assert (ik.lengths >= 0).all() and (ik.free_lengths >= 0).all()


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


def test_the_resolution_limit_is_checked_before_allocating():
    robot = cdpr.presets.seed_spatial()
    with pytest.raises(ValueError, match="use a step of at least"):
        cdpr.workspace.grid(robot, resolution=1e-6)   # 1.9e17 points: would not fit in memory
    # The suggested step is within the limit.
    message = ""
    try:
        cdpr.workspace.grid(robot, resolution=1e-4)
    except ValueError as exc:
        message = str(exc)
    finest = float(re.search(r"at least ([\d.e-]+) m", message).group(1))
    assert math.prod(n + 1 for n in _grid.steps(cdpr.workspace.default_bounds(robot), finest)) <= _grid.MAX_GRID_POINTS


# -- grids ---------------------------------------------------------------------------------------

def test_the_seed_error_map_stays_inside_the_frame(capsys):
    code, out, _ = cli(capsys, "errormap", "seed_planar", "--resolution", 0.5, "--json")
    coarse = one_json(out)["maps"][0]["max_mm"]
    code, out, _ = cli(capsys, "errormap", "seed_planar", "--resolution", 0.01, "--json")
    fine = one_json(out)["maps"][0]["max_mm"]
    # Both grids hold the corners of the ±15 cm square about home, where the error is largest;
    # the old grid reached y = 0.65 above the anchors (122.8 mm).
    assert coarse == pytest.approx(21.258, abs=1e-3) and coarse == pytest.approx(fine, rel=1e-12)
    m = cdpr.study.error_map(cdpr.presets.seed_planar(), resolution=0.5)
    assert [list(a) for a in m.axes] == [[-0.15, 0.0, 0.15], [0.15, 0.3, 0.45]]


def test_the_1r2t_workspace_is_inside_its_frame(capsys):
    code, out, err = cli(capsys, "workspace", EXAMPLES / "planar_1r2t.toml", "--json")
    row = one_json(out)["workspaces"][0]
    assert row["bounds"] == [[-1.0, 1.0], [0.0, 1.5]] and row["orientation"] == [0.0]
    (x0, x1), (y0, y1) = row["extent"]
    assert -1.0 <= x0 and x1 <= 1.0 and 0.0 <= y0 and y1 <= 1.5
    code, out, err = cli(capsys, "workspace", EXAMPLES / "planar_1r2t.toml")
    assert "phi = 0 rad" in out


def test_symmetric_robots_get_symmetric_grids(capsys):
    for robot in (cdpr.presets.seed_planar(), cdpr.presets.seed_spatial()):
        result = cdpr.workspace.grid(robot, resolution=0.01)
        for axis in result.axes[:1 if robot.is_planar else 2]:   # the horizontal axes
            np.testing.assert_array_equal(axis, -axis[::-1])
            assert 0.0 in axis
        # The feasible region of a mirror-symmetric robot is mirror-symmetric.
        np.testing.assert_array_equal(result.feasible, result.feasible[::-1])
    code, out, _ = cli(capsys, "workspace", "seed_planar")
    lo, hi = re.search(r"x ∈ \[(\S+), (\S+)\]", out).groups()
    assert float(lo) == -float(hi)


def _random_robot(draw_planar, anchors, b):
    if draw_planar:
        return cdpr.Robot("2T", anchors[:, :2], b[:, :2])
    return cdpr.Robot("3T", anchors, b)


@settings(max_examples=60, deadline=None)
@given(planar=st.booleans(), n=st.integers(4, 6), seed=st.integers(0, 10_000),
       resolution=st.floats(0.003, 2.0), shift=st.floats(-3.0, 3.0), size=st.floats(0.2, 5.0),
       requested=st.booleans())
def test_grids_stay_inside_the_frame(planar, n, seed, resolution, shift, size, requested):
    """Over random robots: a grid is the requested region clipped to the frame's box; its axes
    run from the box's bounds in equal steps of at most the resolution, symmetric about the
    centre, which is a grid point."""
    TOL = 2e-12  # grid values are rounded to 1e-12 m
    rng = np.random.default_rng(seed)
    anchors = shift + size * rng.uniform(-1, 1, (n, 3))
    anchors[:, 2] = np.abs(anchors[:, 2]) + 0.1
    b = 0.05 * rng.uniform(-1, 1, (n, 3))
    robot = _random_robot(planar, anchors, b)
    box = np.array(cdpr.workspace.default_bounds(robot))
    bounds = None
    if requested:
        centre = box.mean(axis=1)
        bounds = [(c - 0.6 * size, c + 0.9 * size) for c in centre]   # partly outside the box
    try:
        result = cdpr.workspace.grid(robot, resolution=resolution, bounds=bounds)
    except ValueError as exc:
        assert "limit" in str(exc)
        return
    target = box if bounds is None else np.c_[np.maximum(box[:, 0], [b0 for b0, _ in bounds]),
                                              np.minimum(box[:, 1], [b1 for _, b1 in bounds])]
    for axis, (lo, hi) in zip(result.axes, target):
        assert axis[0] == pytest.approx(lo, abs=TOL) and axis[-1] == pytest.approx(hi, abs=TOL)
        steps = np.diff(axis)
        if len(steps):
            assert len(steps) % 2 == 0
            assert steps.max() <= resolution * (1 + 1e-9)
            np.testing.assert_allclose(steps, steps[0], rtol=1e-9, atol=TOL)
            np.testing.assert_allclose(axis + axis[::-1], lo + hi, rtol=0, atol=TOL)
            assert axis[len(steps) // 2] == pytest.approx(0.5 * (lo + hi), abs=TOL)
    for k, axis in enumerate(result.axes):
        assert box[k, 0] - TOL <= axis.min() and axis.max() <= box[k, 1] + TOL


def test_error_map_grids_are_clipped_to_the_frame():
    robot = cdpr.presets.seed_planar()
    m = cdpr.study.error_map(robot, bounds=[(-1, 1), (0.2, 0.9)], resolution=0.05)
    assert m.axes[0][0] == -0.283 and m.axes[0][-1] == 0.283 and m.axes[1][-1] == 0.6
    with pytest.raises(ValueError, match="outside the frame"):
        cdpr.study.error_map(robot, bounds=[(1, 2), (0.2, 0.4)])


# -- counting and printing -----------------------------------------------------------------------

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


# -- files and paths -----------------------------------------------------------------------------

def test_the_package_ships_the_examples(tmp_path):
    names = cdpr.examples.names()
    packaged = pathlib.Path(cdpr.examples.path("planar_1r2t.toml")).resolve().parent
    assert {"planar_1r2t.toml", "seed_planar.wcrfx", "seed_spatial_bodies.xml", "seed_spatial_cables.xml",
            "seed_planar_pulley_radius_sweep.toml", "room.toml", "table.stl"} <= set(names)
    # One source: every robot, spec or room file of examples/ (and the seed's field files in
    # tests/data) is a link to the packaged file, so the two cannot drift apart.
    repo_files = [p for p in EXAMPLES.iterdir() if p.suffix in (".toml", ".json", ".wcrfx", ".xml", ".stl")]
    repo_files += [ROOT / "tests" / "data" / n for n in names if (ROOT / "tests" / "data" / n).exists()]
    assert len(repo_files) >= len(names)
    for p in repo_files:
        assert p.is_symlink() and p.resolve() == packaged / p.name, p
    robot = cdpr.Robot.from_file(cdpr.examples.path("planar_1r2t.toml"))
    assert robot.motion == "1R2T"
    folder = cdpr.examples.copy(str(tmp_path / "mine"))
    assert sorted(os.listdir(folder)) == names
    with pytest.raises(ValueError, match="no example file"):
        cdpr.examples.path("nope.toml")
    out = subprocess.run([sys.executable, "-m", "cdpr.examples"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and len(out.stdout.splitlines()) == len(names)


def test_study_script_runs_where_it_was_called(tmp_path):
    """scripts/study.sh sets up in the repository but runs the study in the caller's folder, so
    --plot here.png lands there. Checked with a stand-in env.sh and python."""
    repo = tmp_path / "repo"
    (repo / "scripts").mkdir(parents=True)
    (repo / "scripts" / "study.sh").write_text((ROOT / "scripts" / "study.sh").read_text())
    (repo / "scripts" / "env.sh").write_text('cd "$(dirname "${BASH_SOURCE[0]}")/.."\n')
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "python"
    fake.write_text('#!/bin/sh\npwd\necho "$@"\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    caller = tmp_path / "caller"
    caller.mkdir()
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    out = subprocess.run(["bash", str(repo / "scripts" / "study.sh"), "--plot", "here.png"], cwd=caller,
                         capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [str(caller), "-m cdpr study --plot here.png"]


def test_docs_link_the_users_conventions():
    for doc in ("README.md", "docs/guide.md"):
        text = (ROOT / doc).read_text()
        assert "shared/design" not in text and "docs/conventions.md" in text or "conventions.md" in text, doc
    assert "until the subcommand is wired" not in (ROOT / "docs" / "sweeps.md").read_text()
    conventions = (ROOT / "docs" / "conventions.md").read_text()
    assert "cable 0" in conventions and "R = Rz(φz)·Ry(φy)·Rx(φx)" in conventions


def test_setup_is_quiet():
    script = (ROOT / "scripts" / "env.sh").read_text()
    assert re.search(r"maturin develop --release --quiet >\"\$build_log\" 2>&1", script)


# -- sweeps ----------------------------------------------------------------------------------------

def test_a_sweep_of_a_robot_file_says_so():
    out = subprocess.run([sys.executable, "-m", "cdpr", "sweep", str(EXAMPLES / "planar_1r2t.toml")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "this is a robot file, not a sweep spec" in out.stderr
    assert out.stderr.count(str(EXAMPLES / "planar_1r2t.toml")) == 1 and "unknown keys" not in out.stderr


def test_sweep_tables_and_plots_name_their_units(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from cdpr.design.plots import plot_sweep
    from cdpr.design.spec import load_spec
    from cdpr.design.runner import sweep
    from cdpr.design.table import format_sweep

    spec = load_spec(EXAMPLES / "seed_planar_frame_width_sweep.toml")
    table = sweep(spec.designs, spec.metrics)
    text = format_sweep(table, planar=True)
    header = text.splitlines()[0]
    assert "feasible_volume [m²]" in header and "feasible_fraction [%]" in header and "tension_min [N]" in header
    assert "SI units" in text.splitlines()[-1]
    # Errors are printed in mm (the CSV keeps metres).
    spec = load_spec(EXAMPLES / "seed_planar_pulley_radius_sweep.toml")
    table = sweep(spec.designs, spec.metrics)
    lines = format_sweep(table, planar=True).splitlines()
    assert "error_max [mm]" in lines[0]
    first = float(lines[1].split()[2])
    assert first == pytest.approx(1e3 * table["error_max"][0], rel=1e-5) and 21 < first < 22
    fig = plot_sweep(table, params=spec.designs.names, planar=True)
    for ax in fig.axes:
        if "[%]" in ax.get_ylabel():
            assert ax.get_ylim() == (-3, 103)   # a constant 100 % is not a 96–104 % panel
    assert not any("planar" in ax.get_ylabel() for ax in fig.axes)


# -- figures -------------------------------------------------------------------------------------

@pytest.fixture
def agg():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def _texts(fig):
    out = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    return [t for t in out if t]


def _inside_figure(fig, artist):
    fig.canvas.draw()
    box = artist.get_window_extent(fig.canvas.get_renderer())
    return box.x0 >= -1 and box.y0 >= -1 and box.x1 <= fig.bbox.width + 1 and box.y1 <= fig.bbox.height + 1


def test_robot_figures_count_from_0_and_say_their_model(agg):
    from cdpr import plot

    fig = plot.robot(cdpr.presets.example_6dof())
    texts = _texts(fig)
    assert any("no pulleys: point model" in t for t in texts) and not any("pulley model" in t for t in texts)
    assert "cable 0" in " ".join(texts) and "cable 8" not in " ".join(texts)
    fig = plot.robot(cdpr.presets.seed_planar())
    assert any(t.strip() == "cable 0" for t in _texts(fig)) and any(t.strip() == "cable 1" for t in _texts(fig))
    ax = fig.axes[0]
    box = [p for p in ax.patches if p.get_label().startswith("frame")][0]
    assert box.get_height() == pytest.approx(600) and box.get_y() == 0   # a box from the floor, not a line
    # No legend inside the panel, where it could cover an anchor; none cut at the figure's edge.
    assert ax.get_legend() is None and fig.legends and _inside_figure(fig, fig.legends[0])


def test_workspace_figures_state_the_slice_and_the_background(agg):
    from cdpr import plot

    robot = cdpr.Robot.from_file(EXAMPLES / "planar_1r2t.toml")
    fig = plot.workspace(robot, cdpr.workspace.grid(robot, resolution=0.05))
    texts = " ".join(_texts(fig))
    assert "φ = 0 rad" in texts and "grid step" in texts and "grid point, not feasible" in texts
    ax = fig.axes[0]
    legend = ax.get_legend()
    fig.canvas.draw()
    box = legend.get_window_extent(fig.canvas.get_renderer())
    anchors = ax.transData.transform(robot.frame_anchors)
    assert not any(box.contains(*a) for a in anchors)
    robot = cdpr.presets.seed_spatial()
    fig = plot.workspace(robot, cdpr.workspace.grid(robot, resolution=0.03))
    texts = " ".join(_texts(fig))
    assert "vertical slice y = 0 mm" in texts and "horizontal slice z = 300 mm" in texts and "φz = 0 rad" in texts
    volume = [a for a in fig.axes if a.name == "3d"][0]
    assert all(len(axis.get_major_locator()()) <= 6 for axis in (volume.xaxis, volume.yaxis, volume.zaxis))


def test_error_map_titles_fit(agg):
    from cdpr import plot

    robot = cdpr.presets.seed_planar()
    fig = plot.error_maps([("seed_planar_conventional", cdpr.study.error_map(robot, resolution=0.05))],
                          title="seed_planar_conventional: positioning error of a point-model controller")
    assert _inside_figure(fig, fig._suptitle)


def test_study_figure_explains_its_floor(agg):
    from cdpr import plot

    rows = cdpr.study.run_study(beyond=False, duration=0.5, rate=20.0)
    fig = plot.study(rows)
    assert any("an error of exactly 0" in t for t in _texts(fig))


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-0.3, 0.3), y=st.floats(-0.3, 0.3), z=st.floats(-0.1, 0.7), phi=st.floats(-1.0, 1.0),
       design=st.sampled_from(["conventional", "reflective"]))
def test_swivel_pulley_lengths_are_never_negative(x, y, z, phi, design):
    robot = cdpr.presets.seed_spatial(design)
    try:
        ik = robot.inverse_kinematics([x, y, z, phi], model="pulley")
    except (cdpr.GeometryError, cdpr.ConvergenceError):
        return
    assert (ik.lengths >= 0).all() and (ik.free_lengths >= 0).all()
