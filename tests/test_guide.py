"""docs/guide.md runs: its ```python blocks in one namespace, its ```toml blocks written to the file
named on their first line, and its `cdpr …` shell lines with the exit code they document
(`# exit N`, else 0), all in document order in one folder."""

import contextlib
import io
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

import pytest

import cdpr

ROOT = pathlib.Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide.md"
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


README = ROOT / "README.md"


def blocks(doc=GUIDE):
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(doc.read_text())]


def test_the_guide_has_code():
    kinds = [kind for kind, _ in blocks()]
    assert kinds.count("python") >= 6 and "toml" in kinds and "bash" in kinds


def run_cdpr(args, script=None):
    """`cdpr ARGS`: (exit code, stderr). In this process (the guide's commands cost seconds of
    interpreter start-up each), or through the console script `script` when given."""
    if script is not None:
        out = subprocess.run([script, *args], capture_output=True, text=True, timeout=600)
        return out.returncode, out.stderr
    from cdpr.cli import main

    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse
            code = exc.code
    return code or 0, err.getvalue()


def test_the_guide_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")   # the --html lines
    # No tests/ or examples/ folder: the guide works for a wheel user (cdpr.examples ships its files).
    monkeypatch.chdir(tmp_path)
    script = shutil.which("cdpr", path=os.path.dirname(sys.executable))
    assert script is not None, "the cdpr console script is not installed next to this python"
    namespace = {"__name__": "guide"}
    shell_lines = 0
    for k, (kind, text) in enumerate(blocks()):
        if kind == "python":
            exec(compile(text, f"{GUIDE.name}, python block {k}", "exec"), namespace)
        elif kind == "toml":
            name = text.splitlines()[0].lstrip("# ").strip()
            (tmp_path / name).write_text(text)
        elif kind == "bash":
            for line in text.splitlines():
                command, _, comment = line.partition("#")
                words = shlex.split(command)
                if not words or words[0] != "cdpr" and words[:3] != ["python", "-m", "cdpr"]:
                    continue
                args = words[1:] if words[0] == "cdpr" else words[3:]
                expected = int(re.search(r"exit (\d)", comment).group(1)) if "exit" in comment else 0
                # The first line through the console script, the others in this process.
                code, err = run_cdpr(args, script if shell_lines == 0 else None)
                assert code == expected, (line, err)
                assert "Traceback" not in err, (line, err)
                shell_lines += 1
                if "--plot" in args:
                    plot = args[args.index("--plot") + 1]
                    assert (tmp_path / plot).stat().st_size > 10_000, line
    assert shell_lines >= 10
    for name in ("my_robot.png", "my_workspace.png", "maps.png", "seed_study.png", "study.png", "errormap.png",
                 "workspace.png", "caspr_robot.toml", "caspr_robot.json", "wirex_robot.toml"):
        assert (tmp_path / name).stat().st_size > 500, name


def test_the_readme_runs(tmp_path, monkeypatch):
    """README.md's ```python blocks in one namespace, its robot file (the ```toml block) and the
    `cdpr` lines of its ```bash blocks, in a folder that sees the checkout's examples/ and tests/
    (the README is read in a checkout) and takes the files the blocks write."""
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")   # cdpr show --html
    for name in ("examples", "tests"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "readme"}
    counts = {"python": 0, "toml": 0, "bash": 0}
    for k, (kind, text) in enumerate(blocks(README)):
        if kind == "python":
            exec(compile(text, f"README.md, python block {k}", "exec"), namespace)
        elif kind == "toml" and text.startswith("format = 1"):   # a whole robot file
            (tmp_path / "readme_robot.toml").write_text(text)
            robot = cdpr.Robot.from_file(tmp_path / "readme_robot.toml")
            assert robot == cdpr.Robot.from_file(ROOT / "examples" / f"{robot.name}.toml")
        elif kind == "toml" and text.startswith("# room.toml"):  # an obstacle file
            (tmp_path / "room.toml").write_text(text)
            shutil.copy(ROOT / "examples" / "table.stl", tmp_path / "table.stl")
            room = cdpr.read_obstacles(tmp_path / "room.toml")
            assert repr(room) == repr(cdpr.read_obstacles(ROOT / "examples" / "room.toml"))
        elif kind == "toml":                                    # tables added to a robot file
            (tmp_path / "with_tables.toml").write_text((ROOT / "examples" / "example_6dof.toml").read_text() + text)
            robot = cdpr.Robot.from_file(tmp_path / "with_tables.toml")
            assert robot.to_dict()["cables"]["diameter"] == [0.01] * robot.n_cables
            assert robot.to_dict()["platform_body"]["size"] == [0.6, 0.5, 0.4]
        elif kind == "bash":
            for line in text.splitlines():
                for command in line.partition("#")[0].split(";"):
                    words = shlex.split(command)
                    if not words or words[0] != "cdpr":
                        continue
                    if words[1:] == ["bench"]:   # the timing itself is cdpr bench's test
                        words += ["--samples", "200", "--numpy-samples", "3"]
                    code, err = run_cdpr(words[1:])
                    expected = 1 if "exit 1" in line.partition("#")[2] else 0
                    assert code in {0, expected}, (command, err)
                    counts["bash"] += 1
        else:
            continue
        counts[kind] += kind != "bash"
    assert counts["python"] >= 4 and counts["toml"] == 3 and counts["bash"] >= 10, counts
    assert (tmp_path / "my_robot.toml").exists() and (tmp_path / "robot.png").stat().st_size > 10_000


# -- quoted outputs ------------------------------------------------------------------------------
# A ```text block right after `<!-- output of: COMMAND -->` in the README or the guide is what
# COMMAND prints. `python tests/test_guide.py` rewrites every such block from the program.

QUOTED = re.compile(r"<!-- output of: (?P<command>[^>]*?) -->\n```text\n(?P<text>.*?)^```", re.S | re.M)
DOCS = (ROOT / "README.md", GUIDE)


def _program_output(command):
    words = shlex.split(command)
    assert words[0] == "cdpr" or words[:3] == ["python", "-m", "cdpr"], command
    args = words[1:] if words[0] == "cdpr" else words[3:]
    out = subprocess.run([sys.executable, "-m", "cdpr", *args], capture_output=True, text=True, timeout=900,
                         cwd=ROOT)
    assert out.returncode == 0, (command, out.stderr)
    return "\n".join(line.rstrip() for line in out.stdout.splitlines()) + "\n"


def quoted_outputs():
    return [(doc, m.group("command"), m.group("text")) for doc in DOCS for m in QUOTED.finditer(doc.read_text())]


def test_the_docs_quote_outputs():
    commands = [command for _, command, _ in quoted_outputs()]
    assert "python -m cdpr study" in commands and any(c.startswith("cdpr errormap") for c in commands)


@pytest.mark.parametrize("doc, command, text", quoted_outputs(), ids=lambda v: str(v)[:40])
def test_quoted_outputs_are_the_programs(doc, command, text):
    quoted = "\n".join(line.rstrip() for line in text.splitlines()) + "\n"
    assert quoted == _program_output(command), f"{doc.name}: `{command}` prints something else; " \
                                               "run python tests/test_guide.py to regenerate"


def regenerate():
    for doc in DOCS:
        text = doc.read_text()

        def fresh(m):
            return f"<!-- output of: {m.group('command')} -->\n```text\n{_program_output(m.group('command'))}```"

        doc.write_text(QUOTED.sub(fresh, text))
        print(f"{doc.name}: regenerated")


if __name__ == "__main__":
    regenerate()
