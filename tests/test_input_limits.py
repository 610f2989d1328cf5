"""Hostile input, each class run in a child process (under RLIMIT_AS where memory is
the point). Every case must end in a result or a documented exception: never a signal, an abort,
a PanicException or a hang."""

import os
import pathlib
import resource
import subprocess
import sys
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

PRELUDE = textwrap.dedent('''
    import sys, threading
    import numpy as np
    import cdpr
    from cdpr import presets

    def expect(kinds, call, *args, **kwargs):
        """`call` raises one of `kinds` (documented exceptions), with a one-line message."""
        try:
            result = call(*args, **kwargs)
        except kinds as exc:
            assert str(exc), type(exc)
            return exc
        raise AssertionError(f"no exception: {result!r}"[:300])

    def fill_memory():
        """Ballast that leaves about 2 MB under the RLIMIT_AS: less than any batch result."""
        ballast = []
        for size in (16 * 2**20, 2**20):
            try:
                while True:
                    ballast.append(bytearray(size))
            except MemoryError:
                pass
        del ballast[-2:]
        return ballast
''')


#: A child that ignores warnings.
QUIET = """
import warnings
warnings.simplefilter("ignore")
"""
#: A child's control loop `loop` of the example robot at home `q`, with the lengths `l` there.
LOOP_AT_HOME = """
r = presets.example_6dof()
q = np.array(r.home); l = r.cable_lengths(q)
loop = r.control_loop(start=q, cable="rigid")
"""


def child(code, *, memory_mb=None, timeout=240, setup=""):
    """Runs `setup` then `code` in a child Python; fails on a signal, a panic, a hang or a failed
    assert."""
    def limit():
        if memory_mb is not None:
            size = memory_mb * 2**20
            resource.setrlimit(resource.RLIMIT_AS, (size, size))

    env = dict(os.environ, RAYON_NUM_THREADS="2")
    proc = subprocess.run([sys.executable, "-c", PRELUDE + setup + textwrap.dedent(code) + "\nprint('DONE')"],
                          capture_output=True, text=True, timeout=timeout, preexec_fn=limit, env=env, cwd=ROOT)
    assert proc.returncode >= 0, f"killed by signal {-proc.returncode}\n{proc.stderr[-2000:]}"
    assert "PanicException" not in proc.stderr and "panicked" not in proc.stderr, proc.stderr[-2000:]
    assert proc.returncode == 0 and proc.stdout.endswith("DONE\n"), proc.stderr[-2000:]
    return proc


# -- deep and self-referencing structures ------------------------------------------------------

def test_from_dict_refuses_deep_and_self_referencing_structures():
    child('''
        d = presets.example_6dof().to_dict()
        loop = []; loop.append(loop)
        deep = [1.0]
        for _ in range(10**4):
            deep = [deep]
        nested = {}
        inner = nested
        for _ in range(10**4):
            inner["x"] = {}
            inner = inner["x"]
        selfdict = dict(d); selfdict["cables"] = selfdict
        for bad in (dict(d, frame_anchors=loop), dict(d, mass=deep), dict(d, cables=nested), selfdict):
            e = expect(ValueError, cdpr.Robot.from_dict, bad)
            assert "nested" in str(e), e

        class Tolist:
            """An array-like whose tolist() changes the dict being read, and returns itself."""
            dtype, ndim = "float64", 1
            def __init__(self, owner, again):
                self.owner, self.again = owner, again
            def tolist(self):
                self.owner[f"extra{len(self.owner)}"] = 1.0
                return self if self.again else [0.0, 0.0, 0.0]
        dd = dict(d)
        dd["centre_of_mass"] = Tolist(dd, False)
        # The dict is read from a snapshot of its items: the keys added meanwhile are not seen.
        assert np.allclose(cdpr.Robot.from_dict(dd).centre_of_mass, 0.0)
        dd = dict(d)
        dd["centre_of_mass"] = Tolist(dd, True)
        expect(ValueError, cdpr.Robot.from_dict, dd)
        # Vacuity guard: the same dict without the trap loads.
        assert cdpr.Robot.from_dict(d).n_cables == 8
    ''')


def test_huge_integers_are_value_errors():
    child('''
        d = presets.example_6dof().to_dict()
        for bad in (10**400, -10**400, 2**1024):
            e = expect(ValueError, cdpr.Robot.from_dict, dict(d, mass=bad))
            assert "\\n" not in str(e) and len(str(e)) < 400
        r = presets.example_6dof()
        l = r.cable_lengths(r.home)
        for bad in (2**63, 10**400):
            expect(ValueError, r.forward_kinematics, l, max_iterations=bad)
            expect(ValueError, r.control_loop, cable="rigid", max_iterations=bad)
            expect(ValueError, r.simulate, r.home, np.zeros(6), [0.0, 0.1], np.full((2, 8), 100.0),
                   substeps=bad)
        assert r.forward_kinematics(l, max_iterations=2**62).converged
        assert r.simulate(r.home, np.zeros(6), [0.0, 0.1], np.full((2, 8), 100.0), substeps=2).poses.shape == (2, 6)
    ''')


# -- huge sizes --------------------------------------------------------------------------------

def test_too_many_cables_is_a_value_error():
    child('''
        n = cdpr._core.MAX_CABLES
        assert 8 <= n <= 1024
        def robot(k):
            rng = np.random.default_rng(0)
            return cdpr.Robot.from_dict({"format": 1, "motion": "3T", "frame_anchors": rng.normal(size=(k, 3)).tolist(),
                                         "platform_anchors": np.zeros((k, 3)).tolist()})
        assert robot(n).n_cables == n
        for k in (n + 1, 60000):
            e = expect(ValueError, robot, k)
            assert str(n) in str(e)
        expect(ValueError, cdpr.distribute_tensions, np.ones((1, 10**5)), [1.0], np.zeros(10**5), np.ones(10**5))
    ''', memory_mb=2048)


def test_batches_too_large_for_memory_are_memory_errors():
    child('''
        r = presets.example_6dof()
        home = np.array(r.home)
        # 2.5e6 poses: 120 MB in, 960 MB of structure matrices out, under a 1 GB limit.
        poses = np.tile(home, (2_500_000, 1))
        expect(MemoryError, r.structure_matrix, poses)
        del poses
        # A batch that fits still works in the same process.
        assert r.structure_matrix(np.tile(home, (1000, 1))).shape == (1000, 6, 8)
    ''', memory_mb=1024)


def test_counts_beyond_their_bounds_are_value_errors():
    child('''
        from cdpr import _core
        r = presets.example_6dof()
        q = np.array(r.home)
        for bad in (0, 10**11):
            expect(ValueError, _core._time_rust, r, "cable_lengths", q, q, samples=bad)
        t = np.linspace(0, 1, 11)
        tensions = np.full((11, 8), 100.0)
        expect(ValueError, r.simulate, q, np.zeros(6), t, tensions, substeps=10**7)
        expect(ValueError, r.simulate, q, np.zeros(6), t, tensions, substeps=0)
        assert r.simulate(q, np.zeros(6), t, tensions, substeps=2).poses.shape == (11, 6)
    ''', memory_mb=2048)


# -- mutated buffers and re-entrancy ------------------------------------------------------------

def test_loop_state_arrays_changed_by_the_user_do_not_break_the_next_step():
    child('''
        state = loop.step(l, q)
        expected = {k: np.array(getattr(state, k)) for k in ("pose", "tensions", "lengths", "angles")}
        mutations = [
            lambda a: a.resize(100, refcheck=False),
            lambda a: setattr(a, "dtype", np.float32),
            lambda a: setattr(a, "strides", (0,)),
            lambda a: setattr(a, "shape", (1, a.size)),
            lambda a: a.setflags(write=True) or a.fill(np.nan),
            lambda a: setattr(a, "dtype", np.int8),
        ]
        for mutate in mutations:
            for name in expected:
                array = getattr(state, name)
                try:
                    mutate(array)
                except (ValueError, AttributeError, TypeError):
                    pass
                state = loop.step(l, q)
                for k, v in expected.items():
                    got = getattr(state, k)
                    assert got.dtype == np.float64 and got.shape == v.shape, (k, got.dtype, got.shape)
                    np.testing.assert_allclose(got, v, atol=1e-9, equal_nan=True)
    ''', setup=QUIET + LOOP_AT_HOME)


def test_reading_the_loop_during_a_step_is_a_value_or_a_runtime_error():
    child('''
        state = loop.step(l, q)
        seen = []

        class Reader:
            """An argument whose conversion reads and steps the loop (re-entrancy)."""
            def __init__(self, value):
                self.value = value
            def __array__(self, dtype=None, copy=None):
                for read in (lambda: state.converged, lambda: state.pose, lambda: repr(state),
                             lambda: loop.estimate, lambda: loop.step(l, q).feasible):
                    try:
                        seen.append(read())
                    except RuntimeError as exc:
                        seen.append(exc)
                return np.array(self.value)
        loop.step(l, Reader(q))
        loop.step(Reader(l), q)
        assert len(seen) == 10 and state.converged

        stop = threading.Event()
        errors = []
        def reader():
            while not stop.is_set():
                try:
                    state.converged, state.pose.sum(), state.tensions.sum()
                except RuntimeError:
                    pass
                except BaseException as exc:
                    errors.append(exc)
        threads = [threading.Thread(target=reader) for _ in range(2)]
        for t in threads:
            t.start()
        for _ in range(3000):
            loop.step(l, q)
        stop.set()
        for t in threads:
            t.join()
        assert not errors, errors
    ''', setup=LOOP_AT_HOME)


def test_arrays_changed_by_a_later_argument_are_rejected_not_read():
    child('''
        measured = l.copy()
        class Shrink:
            def __array__(self, dtype=None, copy=None):
                measured.resize(2, refcheck=False)
                return np.array(q)
        try:
            loop.step(measured, Shrink())
        except ValueError:
            pass
        out = np.zeros(8)
        class Grow:
            def __array__(self, dtype=None, copy=None):
                out.resize(3, refcheck=False)
                return np.array(q)
        try:
            r.cable_lengths(Grow(), out=out)
        except ValueError:
            pass
        assert loop.step(l, q).converged
    ''', setup=QUIET + LOOP_AT_HOME)


# -- files and the command line -----------------------------------------------------------------

def test_missing_files_and_folders_raise_os_errors_from_every_reader(tmp_path):
    child(f'''
        import cdpr.io
        missing = {str(tmp_path / "missing")!r}
        folder = {str(tmp_path)!r}
        readers = [cdpr.Robot.from_file, cdpr.io.read_wirex, lambda p: cdpr.io.read_caspr(p, p)]
        for read in readers:
            for ext in (".toml", ".json", ".wcrfx", ".xml", ".TOML", ".Json"):
                expect(FileNotFoundError, read, missing + ext)
            expect(IsADirectoryError, read, folder)
        r = presets.example_6dof()
        expect(FileNotFoundError, r.to_file, missing + "/sub/r.toml")
        # Extensions in any case, in one place (the core): X.JSON and x.Toml load.
        for ext in (".JSON", ".Toml"):
            r.to_file(folder + "/x" + ext)
            assert cdpr.Robot.from_file(folder + "/x" + ext).n_cables == 8
        expect(ValueError, r.to_file, folder + "/x.txt")
    ''')


def test_names_with_control_characters_round_trip_and_print_escaped(tmp_path):
    child(f'''
        import json, subprocess
        d = presets.example_6dof().to_dict()
        name = "x\\n[[frame_anchors]]\\n\\x1b]0;pwned\\x07\\u200b\\u2028"
        d["name"] = name
        r = cdpr.Robot.from_dict(d)
        assert cdpr.Robot.from_toml(r.to_toml()).name == name
        assert cdpr.Robot.from_json(r.to_json()).name == name
        path = {str(tmp_path / "r.toml")!r}
        with open(path, "w") as f:
            f.write(r.to_toml())
        for args in (["show", path], ["demo"], ["workspace", path, "--resolution", "1.0"]):
            proc = subprocess.run([sys.executable, "-m", "cdpr", *args], capture_output=True, text=True, timeout=200)
            assert proc.returncode in (0, 1), proc.stderr
            for stream in (proc.stdout, proc.stderr):
                assert "\\x1b" not in stream and "\\x07" not in stream and "\\u2028" not in stream
    ''')


BAD_CLI = [
    (["bench", "--samples", "-1"], "--samples"),
    (["bench", "--samples", "0"], "--samples"),
    (["bench", "--samples", str(10**11)], "--samples"),
    (["bench", "--numpy-samples", "0"], "--numpy-samples"),
    (["bench", "--rate", "0"], "--rate"),
    (["bench", "--rate", "-5"], "--rate"),
    (["bench", "--rate", "nan"], "--rate"),
    (["show", "missing.toml"], "missing.toml"),
    (["show", "."], "."),
]


@pytest.mark.parametrize("args,words", BAD_CLI)
def test_bad_command_lines_are_one_line_and_exit_2(args, words):
    proc = subprocess.run([sys.executable, "-m", "cdpr", *args], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stderr.count("\n") == 1 and words in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


def _spec(tmp_path, body):
    path = tmp_path / "spec.toml"
    path.write_text(textwrap.dedent(body))
    return path


#: A valid grid of two designs (the mass), to which a case adds what is wrong.
MASS_GRID = '''
        [robot]
        preset = "example_6dof"
        [[parameters]]
        name = "m"
        target = "mass"
        values = [1.0, 2.0]
'''

SPECS = {
    "grid count 1e11": '''
        [robot]
        preset = "example_6dof"
        [[parameters]]
        name = "m"
        target = "mass"
        low = 1.0
        high = 2.0
        count = 1e11
        [[metrics]]
        kind = "mass"
    ''',
    "samples 1e11": '''
        [robot]
        preset = "example_6dof"
        [sampling]
        method = "random"
        samples = 100000000000
        [[parameters]]
        name = "m"
        target = "mass"
        low = 1.0
        high = 2.0
        [[metrics]]
        kind = "mass"
    ''',
    "plot key": MASS_GRID + '''
        [[metrics]]
        kind = "mass"
        [plot]
        bogus = 1
    ''',
    "trajectory shape": MASS_GRID + '''
        [[metrics]]
        kind = "trajectory_tensions"
        shape = "circel"
    ''',
}


@pytest.mark.parametrize("case", sorted(SPECS))
def test_bad_sweep_specs_fail_before_the_sweep(tmp_path, case):
    path = _spec(tmp_path, SPECS[case])
    proc = subprocess.run([sys.executable, "-m", "cdpr", "sweep", str(path)], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-1000:])
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr[-1000:]


@pytest.mark.parametrize("args", [["--chunk-size", "-1"], ["--chunk-size", "0"], ["--workers", "-1"],
                                  ["--plot", "no/such/folder/x.png"], ["--out", "no/such/folder/x.csv"]])
def test_bad_sweep_options_fail_before_the_sweep(tmp_path, args):
    path = _spec(tmp_path, SPECS["plot key"].replace("[plot]\n        bogus = 1", ""))
    proc = subprocess.run([sys.executable, "-m", "cdpr", "sweep", str(path), *args], capture_output=True,
                          text=True, timeout=60, cwd=tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-1000:])
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr[-1000:]
    assert "sweep " not in proc.stderr  # failed before the sweep started


def test_sweep_chunk_size_must_be_positive():
    child('''
        from cdpr import design
        robots = [presets.example_6dof()]
        for bad in (0, -1, 1.5):
            expect(ValueError, design.sweep, robots, {"m": lambda r: r.mass}, chunk_size=bad)
        assert len(design.sweep(robots, {"m": lambda r: r.mass}, chunk_size=1)) == 1
    ''')


# -- batch results that do not fit in memory ---------------------------------------------------

def test_batch_results_that_do_not_fit_are_memory_errors():
    child('''
        r = presets.seed_planar()
        small = np.zeros((10, 2)) + [0.0, 0.3]
        r.clearance(small); r.interference_free(small); r.wrench_feasible(small)  # the thread pool
        poses = np.zeros((30_000_000, 2))
        poses[:, 1] = 0.3
        ballast = fill_memory()
        for call in (r.clearance, r.interference_free, r.wrench_feasible, r._wrench_feasibility, r.cable_lengths):
            exc = expect(MemoryError, call, poses)
            assert "PyObject pointer is null" not in str(exc)
        del ballast
    ''', memory_mb=1024, timeout=120)


def test_simulation_tension_and_path_results_that_do_not_fit_are_memory_errors():
    child('''
        r = presets.seed_planar()
        count = 10_000_000
        time = np.arange(count) * 1e-3
        tensions = np.full((count, 2), 1.0)
        poses = np.zeros((count, 2))
        poses[:, 1] = 0.3
        s = np.linspace(0.0, 1.0, count)
        path = cdpr.plan(r, [[0.0, 0.2], [0.0, 0.4]], grid=50).path
        calls = ((r.simulate, (r.home, np.zeros(2), time, tensions)), (r.tensions, (poses,)), (path.evaluate, (s,)))
        for call, args in calls:  # each works on a few samples (and the thread pool exists)
            call(*(a[:3] if isinstance(a, np.ndarray) and len(a) == count else a for a in args))
        ballast = fill_memory()
        for call, args in calls:
            expect(MemoryError, call, *args)
        del ballast
        assert r.simulate(r.home, np.zeros(2), time[:5], tensions[:5]).poses.shape == (5, 2)
    ''', memory_mb=1024, timeout=120)


def test_a_closed_loop_whose_record_does_not_fit_is_a_memory_error():
    child('''
        class Hold:
            mode = "tension"
            def step(self, measurement, reference, dt):
                return np.full(2, 1.0)
        r = presets.seed_planar()
        # 999 s at 10 kHz: 10^7 control instants, about 1.5 GB of record, under a 1 GB limit.
        reference = cdpr.trajectory.circle(r.home, 0.02, duration=999.0, rate=1.0)
        expect(MemoryError, cdpr.simulate_loop, cdpr.Plant(r), Hold(), reference, control_rate=1e4, plant_rate=1e4)
        short = cdpr.trajectory.circle(r.home, 0.02, duration=0.1, rate=1000.0)
        assert cdpr.simulate_loop(cdpr.Plant(r), Hold(), short).samples == 101
    ''', memory_mb=1024, timeout=120)
