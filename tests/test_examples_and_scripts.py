"""The shipped example files, the scripts (study.sh runs where it was called; setup is quiet) and
the links between the docs."""

import os
import pathlib
import re
import stat
import subprocess
import sys

import pytest

import cdpr
import cdpr.examples

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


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


def test_the_interference_example_writes_only_into_its_out_folder(tmp_path, monkeypatch):
    """examples/interference_6dof.py writes its room, its STL and its figures into --out, and
    leaves the checkout (docs/ figures, the shipped room) as it was. Run on a coarse grid."""
    pytest.importorskip("matplotlib")
    import importlib.util

    import matplotlib

    matplotlib.use("Agg")
    spec = importlib.util.spec_from_file_location("interference_6dof", EXAMPLES / "interference_6dof.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    grid = cdpr.workspace.grid
    monkeypatch.setattr(cdpr.workspace, "grid", lambda *a, **k: grid(*a, **{**k, "resolution": 0.75}))
    watched = [ROOT / "docs" / "interference_workspace.png", ROOT / "docs" / "interference_robot.png",
               ROOT / "python" / "cdpr" / "examples" / "room.toml", ROOT / "python" / "cdpr" / "examples" / "table.stl"]
    before = [(p.stat().st_mtime_ns, p.read_bytes()) for p in watched]
    monkeypatch.chdir(tmp_path)
    example.main(["--out", "run"])
    assert sorted(os.listdir(tmp_path)) == ["run"]
    assert sorted(os.listdir(tmp_path / "run")) == ["interference_robot.png", "interference_workspace.png",
                                                    "room.toml", "table.stl"]
    # The room it writes is the one the package ships.
    assert (tmp_path / "run" / "room.toml").read_bytes() == watched[2].read_bytes()
    assert (tmp_path / "run" / "table.stl").read_bytes() == watched[3].read_bytes()
    assert [(p.stat().st_mtime_ns, p.read_bytes()) for p in watched] == before
