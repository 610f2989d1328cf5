"""The package surface: type stubs match the extension, the command line runs."""

import ast
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from cdpr import _core

STUB = pathlib.Path(cdpr.__file__).with_name("_core.pyi")


def stub_names():
    """Top-level names of the stub, and the public members of each class it declares."""
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body
                                  if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")}
    return top, members


def test_stubs_match_the_extension():
    top, members = stub_names()
    public = {name for name in dir(_core) if not name.startswith("_")} | {"__version__"}
    assert public == {name for name in top if not name.startswith("_")} | {"__version__"}
    for name, declared in members.items():
        cls = getattr(_core, name)
        runtime = {m for m in vars(cls) if not m.startswith("__")}
        if not issubclass(cls, Exception):
            assert runtime == declared, name
    assert pathlib.Path(cdpr.__file__).with_name("py.typed").exists()


def test_public_api_is_exported():
    for name in cdpr.__all__:
        assert hasattr(cdpr, name), name


def run(*args):
    return subprocess.run([sys.executable, "-m", "cdpr", *args], capture_output=True, text=True, timeout=120)


def test_command_line_workspace_and_errormap(tmp_path):
    out = run("workspace", "--resolution", "0.02", "--plot", str(tmp_path / "ws.png"))
    assert out.returncode == 0, out.stderr
    assert "seed_planar_conventional (point model" in out.stdout and "seed_spatial_conventional" in out.stdout
    # One figure, a row of panels per robot.
    assert (tmp_path / "ws.png").stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ws.png"]
    out = run("errormap", "--resolution", "0.02")
    assert out.returncode == 0, out.stderr
    assert "reflective" in out.stdout


def test_error_maps_compare_the_designs():
    maps = dict(cdpr.study.compare_designs("planar", resolution=0.025))
    assert 1e-3 < maps["conventional"].max < 0.05
    assert maps["reflective"].max < 1e-9
    assert 1e-4 < maps["reflective, platform r = 25 mm"].max < maps["conventional"].max
    # Calibrated at home, so the error vanishes there.
    m = maps["conventional"]
    i, j = (int(np.argmin(np.abs(ax - h))) for ax, h in zip(m.axes, m.home))
    assert abs(m.axes[0][i] - m.home[0]) < 1e-12 and abs(m.axes[1][j] - m.home[1]) < 1e-12
    assert m.error[i, j] < 1e-9


def test_robot_description_is_read_only_and_copies_its_inputs():
    frame = np.array([(-1.0, 1.0), (1.0, 1.0)])
    inertia = 0.5
    robot = cdpr.Robot("2T", frame, np.zeros((2, 2)), mass=2.0, inertia=inertia, home=np.array([0.0, 0.5]))
    frame[0, 0] = 7.0  # the caller's array stays theirs
    assert robot.frame_anchors[0, 0] == -1.0
    for name in ("motion", "dof", "n_cables", "mass", "gravity", "home", "inertia", "tension_limits"):
        try:
            setattr(robot, name, None)
        except AttributeError:
            continue
        raise AssertionError(f"{name} is writable")
    for array in (robot.frame_anchors, robot.platform_anchors, robot.home, robot.inertia, *robot.tension_limits):
        assert not array.flags.writeable
    assert robot.inertia[2, 2] == 0.5 and robot.mass == 2.0


def test_readme_example_runs():
    readme = pathlib.Path(__file__).resolve().parents[1] / "README.md"
    blocks = readme.read_text().split("```python\n")
    example = blocks[1].split("```")[0]
    namespace = {}
    exec(compile(example, "README.md", "exec"), namespace)
    assert namespace["fk"].converged
    np.testing.assert_allclose(namespace["fk"].pose, namespace["q"], atol=1e-9)
    assert 1e-3 < namespace["err"].max < 2e-2


def test_readme_robot_file_is_the_example():
    readme = pathlib.Path(__file__).resolve().parents[1] / "README.md"
    block = readme.read_text().split("```toml\n")[1].split("```")[0]
    example = pathlib.Path(__file__).resolve().parents[1] / "examples" / "planar_1r2t.toml"
    assert cdpr.Robot.from_toml(block) == cdpr.Robot.from_file(example)


WHEEL_DIR = os.environ.get("CDPR_WHEEL_DIR")


@pytest.mark.skipif(not WHEEL_DIR, reason="set CDPR_WHEEL_DIR to a folder holding the wheel (.ci/run does, "
                                          "after scripts/wheel.sh)")
def test_wheel_installs_into_a_clean_venv_without_rust(tmp_path):
    wheels = sorted(pathlib.Path(WHEEL_DIR).resolve().glob("cdpr-*.whl"))
    assert len(wheels) == 1, wheels
    assert "manylinux_2_17" in wheels[0].name or "manylinux_2_28" in wheels[0].name
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    # No Rust on the PATH: the wheel must not need it.
    path = os.pathsep.join(d for d in os.environ["PATH"].split(os.pathsep)
                           if d and not (pathlib.Path(d, "cargo").exists() or pathlib.Path(d, "rustc").exists()))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "CARGO_HOME")}
    env["PATH"] = str(venv / "bin") + os.pathsep + path
    python = str(venv / "bin" / "python")
    install = subprocess.run([python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(wheels[0])],
                             capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert install.returncode == 0, install.stderr
    check = ("import cdpr, pathlib, sys\n"
             "assert pathlib.Path(cdpr.__file__).is_relative_to(pathlib.Path(sys.prefix)), cdpr.__file__\n"
             "r = cdpr.presets.seed_planar()\n"
             "fk = r.forward_kinematics(r.cable_lengths(r.home))\n"
             "assert fk.converged\n"
             "print(cdpr.__version__)\n")
    out = subprocess.run([python, "-c", check], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    cli = str(venv / "bin" / "cdpr")
    out = subprocess.run([cli, "ik", "seed_planar", "0", "0.3", "--json"], capture_output=True, text=True, env=env,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["lengths"] == pytest.approx([0.36324784927099013] * 2)
    out = subprocess.run([cli, "fk", "seed_planar", "0.1", "0.1"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 1
    # matplotlib is an extra: a clean install says how to get it.
    out = subprocess.run([cli, "show", "seed_planar", "--plot", "r.png"], capture_output=True, text=True, env=env,
                         cwd=tmp_path)
    assert out.returncode == 2 and "pip install 'cdpr[plot]'" in out.stderr
    # The example files ship in the wheel (the guide's section 6 uses them).
    out = subprocess.run([python, "-m", "cdpr.examples", "ex"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    out = subprocess.run([cli, "convert", "ex/seed_spatial_bodies.xml", "--cables", "ex/seed_spatial_cables.xml",
                          "caspr.toml"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr


def test_every_submodule_is_reachable_without_heavy_imports():
    """``import cdpr`` reaches every submodule as an attribute (lazily) without importing Dask,
    pandas or matplotlib; using one of them imports what it needs."""
    code = (
        "import sys, cdpr\n"
        "heavy = ('dask', 'distributed', 'pandas', 'matplotlib')\n"
        "names = sorted(cdpr._SUBMODULES)\n"
        "mods = [getattr(cdpr, n) for n in names]\n"
        "assert all(m.__name__ == 'cdpr.' + n for m, n in zip(mods, names)), mods\n"
        "assert callable(cdpr.design.sweep) and callable(cdpr.plot.robot) and callable(cdpr.io.read_wirex)\n"
        "loaded = sorted(m for m in sys.modules if m.split('.')[0] in heavy)\n"
        "print(len(names), loaded)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    count, loaded = out.stdout.split(" ", 1)
    assert int(count) >= 14
    assert loaded.strip() == "[]"
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        getattr(cdpr, "nonexistent")


def test_the_core_tables_are_the_only_ones():
    """Motions, methods, workspace outcomes, presets and defaults come from the core; the
    keyword defaults of ``Robot`` are the core's (a signature can only show literals)."""
    import inspect

    motions = cdpr.Motion.all()
    assert tuple(m.name for m in motions) == _core.MOTIONS == cdpr.robot.MOTIONS
    assert {m.name: m.dof for m in motions} == cdpr.io.DOF
    assert [m.name for m in motions if m.is_planar] == list(cdpr.robot.PLANAR_MOTIONS)
    assert cdpr.Motion("1R3T").coordinates == (0, 1, 2, 5) and cdpr.Motion("3R3T").dof == 6
    with pytest.raises(cdpr.InvalidInputError, match="motion: expected one of '2T'"):
        cdpr.Motion("2R")
    assert cdpr.statics.METHODS == _core.METHODS
    assert sorted(_core.FEASIBILITY.values()) == [0, 1, 2, 3]
    assert cdpr.presets.PRESETS == _core.PRESETS and all(callable(getattr(cdpr.presets, n)) for n in _core.PRESETS)
    defaults = inspect.signature(cdpr.Robot).parameters
    assert defaults["gravity"].default == _core.GRAVITY == cdpr.io.GRAVITY
    robot = cdpr.Robot("2T", [[-1.0, 1.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]])
    assert robot.gravity == _core.GRAVITY and robot.mass == defaults["mass"].default
    assert not robot.inertia.any()  # a point mass, as from a robot file without inertia


#: Hand-kept copies of a core table or default, as they would be written in Python: each is read
#: from ``cdpr._core`` instead (MODELS, CABLES, LOSSES, MOTIONS and Motion, Motion.rotation,
#: ROUNDING, FK_DEFAULTS).
COPIES = {
    "the cable models": r"""["']point["'],\s*["']pulley["']""",
    "the cable mechanics": r"""["']rigid["'],\s*["']elastic["'],\s*["']sagging["']""",
    "the losses": r"""["']linear["'],\s*["']huber["'],\s*["']soft_l1["']""",
    "a motion table": r"""\{\s*["'](2T|1R2T|3T|1R3T|3R3T)["']\s*:""",
    "coordinate names": r"""["'](y|z|phi[xyz])["']\s*,\s*["']phi""",
    "the rotation Rz·Ry·Rx": r"rz\s*@\s*ry\s*@\s*rx|cz\s*\*\s*sy\s*\*\s*sx",
    "the rounding cutoff": r"5e-13",
    "FK's defaults": r"max_iterations:\s*int\s*=\s*100\b|max_residual:\s*float\s*=\s*1e-3",
}


@pytest.mark.parametrize("what", sorted(COPIES))
def test_python_holds_no_copy_of_a_core_table(what):
    import re

    pattern = re.compile(COPIES[what])
    package = pathlib.Path(cdpr.__file__).parent
    # calibration.py and its command are the calibration's own (they read CALIBRATION_DEFAULTS).
    own = {package / "calibration.py", package / "cli" / "calibration.py"}
    hits = [f"{path.relative_to(package)}:{number}: {line.strip()}"
            for path in sorted(package.rglob("*.py")) if path not in own
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
            if pattern.search(line)]
    assert not hits, f"{what} written in Python:\n" + "\n".join(hits)
    # The pattern finds the copy it names.
    samples = {"the cable models": '("point", "pulley")', "the cable mechanics": "('rigid', 'elastic', 'sagging')",
               "the losses": '("linear", "huber", "soft_l1")', "a motion table": '{"1R3T": 4}',
               "coordinate names": '["x", "y", "phi"]', "the rotation Rz·Ry·Rx": "[[cz * cy, cz * sy * sx - sz * cx, ...]]",
               "the rounding cutoff": "abs(v) < 5e-13", "FK's defaults": "max_iterations: int = 100"}
    assert pattern.search(samples[what])


def test_the_cli_and_the_library_read_the_core_choices():
    from cdpr.cli import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    choices = {}
    for name, sub in commands.items():
        for action in sub._actions:
            if action.choices is not None:
                choices.setdefault(action.dest, set()).add(tuple(action.choices))
    assert choices["model"] == {_core.MODELS} and choices["controller"] == {_core.MODELS}
    assert choices["cable"] == {_core.CABLES} and choices["method"] == {_core.METHODS}
    assert choices["design"] == {_core.DESIGNS}
    # One default for --model everywhere: the point model.
    defaults = {sub.get_default("model") for sub in commands.values() if any(a.dest == "model" for a in sub._actions)}
    assert defaults == {"point"}
    assert commands["fk"].get_default("max_residual") == _core.FK_DEFAULTS["max_residual"]
    import inspect

    from cdpr.study import tracking_error

    parameters = inspect.signature(tracking_error).parameters
    assert parameters["tol"].default == _core.FK_DEFAULTS["tol"]
    assert parameters["max_iterations"].default == _core.FK_DEFAULTS["max_iterations"]


def test_the_core_rotation_is_rz_ry_rx():
    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def ry(a):
        return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    rng = np.random.default_rng(7)
    for _ in range(20):
        x, y, z, ax, ay, az = rng.uniform(-3, 3, 6)
        np.testing.assert_allclose(cdpr.Motion("3R3T").rotation(np.array([x, y, z, ax, ay, az])),
                                   rz(az) @ ry(ay) @ rx(ax), atol=1e-15)
        np.testing.assert_allclose(cdpr.Motion("1R3T").rotation(np.array([x, y, z, az])), rz(az), atol=1e-15)
        np.testing.assert_allclose(cdpr.Motion("1R2T").rotation(np.array([x, y, az])), rz(az)[:2, :2], atol=1e-15)
    np.testing.assert_array_equal(cdpr.Motion("3T").rotation(np.zeros(3)), np.eye(3))
    np.testing.assert_array_equal(cdpr.Motion("2T").rotation(np.zeros(2)), np.eye(2))
    assert [m.coordinate_names for m in cdpr.Motion.all()] == [
        ("x", "y"), ("x", "y", "phi"), ("x", "y", "z"), ("x", "y", "z", "phiz"), ("x", "y", "z", "phix", "phiy", "phiz")]
    with pytest.raises(cdpr.InvalidInputError, match="pose: 3R3T needs 6 numbers, got 3"):
        cdpr.Motion("3R3T").rotation(np.zeros(3))


def test_every_error_raised_on_purpose_is_a_cdpr_error():
    robot = cdpr.Robot("2T", [[-1.0, 1.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]])
    for error in (cdpr.GeometryError, cdpr.InfeasibleError, cdpr.InvalidInputError):
        assert issubclass(error, cdpr.CdprError) and issubclass(error, ValueError)
    assert issubclass(cdpr.ConvergenceError, cdpr.CdprError) and issubclass(cdpr.ConvergenceError, RuntimeError)
    with pytest.raises(cdpr.InvalidInputError):
        robot.cable_lengths([0.0, 0.0, 0.0])
    with pytest.raises(cdpr.GeometryError):
        robot.cable_lengths([1.0, 1.0])
    with pytest.raises(cdpr.InvalidInputError):
        cdpr.trajectory.circle([0.0, 0.3], -1.0)
