"""The Python fuzz corpus: the public API with random shapes, dtypes, memory orders
and values, and random or corrupted robot files (TOML, JSON, .wcrfx, CASPR XML).

The invariant: every call returns a finite answer or raises a documented exception (a
ValueError subclass, ConvergenceError or MemoryError), never a crash or another exception type;
no NaN in a result that says it succeeded; no converged=True with residual > max_residual; no
feasible=True where A·t ≠ w or t is outside the limits. ``CDPR_FUZZ_EXAMPLES`` sets the number of
examples per test (scripts/test.sh: a few hundred; scripts/fuzz.sh: the full size).
"""

import os
import pathlib
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cdpr
from cdpr import presets
from cdpr.errors import ConvergenceError

EXAMPLES = int(os.environ.get("CDPR_FUZZ_EXAMPLES", "50"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=False,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
DOCUMENTED = (ValueError, ConvergenceError, MemoryError)
DATA = pathlib.Path(__file__).with_name("data")

ROBOTS = {
    "planar": presets.seed_planar(),
    "planar_reflective": presets.seed_planar("reflective"),
    "spatial": presets.seed_spatial(),
    "spatial_reflective": presets.seed_spatial("reflective"),
    "6dof": presets.example_6dof(),
}
EXTREMES = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e300, -1e300, np.nan, np.inf, -np.inf, 1e10]
values = st.one_of(st.floats(-2.0, 2.0), st.sampled_from(EXTREMES), st.floats(allow_nan=True, allow_infinity=True))
dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.bool_, np.complex128, object])


def arrays(shape):
    return hnp.arrays(np.float64, shape, elements=values)


@st.composite
def inputs(draw, width):
    """An input of the right shape most of the time, otherwise a random one; a random dtype and
    memory order sometimes."""
    kind = draw(st.integers(0, 9))
    if kind < 5:
        a = draw(arrays((width,)))
    elif kind < 7:
        a = draw(arrays((draw(st.integers(0, 4)), width)))
    elif kind < 8:
        a = draw(arrays(draw(hnp.array_shapes(min_dims=0, max_dims=3, max_side=7))))
    elif kind < 9:
        return draw(st.one_of(st.none(), st.text(max_size=5), st.lists(values, max_size=8), values))
    else:
        a = draw(arrays((width,)))
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                a = a.astype(draw(dtypes))
        except (TypeError, ValueError, OverflowError):
            pass
    if a.ndim == 2 and draw(st.booleans()):
        a = np.asfortranarray(a)
    if a.ndim >= 1 and a.shape[0] > 1 and draw(st.booleans()):
        a = a[::-1]
    return a


def finite(x):
    return np.all(np.isfinite(np.asarray(x, dtype=float)))


def call(f, *args, **kwargs):
    """Runs f; a documented exception is a valid answer (returns None)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return f(*args, **kwargs)
        except DOCUMENTED:
            return None


@FUZZ
@given(name=st.sampled_from(sorted(ROBOTS)), data=st.data())
def test_fuzz_public_api(name, data):
    robot = ROBOTS[name]
    n, dof = robot.n_cables, robot.dof
    model = data.draw(st.sampled_from(["point", "pulley"]))
    pose = data.draw(inputs(dof))
    r = call(robot.cable_lengths, pose, model=model)
    if r is not None:
        assert finite(r)
    ik = call(robot.inverse_kinematics, pose, model=model)
    if ik is not None:
        assert finite(ik.lengths) and finite(ik.directions)
    a = call(robot.structure_matrix, pose, model=model)
    if a is not None:
        assert finite(a)
    method = data.draw(st.sampled_from(["exact", "closed_form", "improved_closed_form", "centroid", "bogus"]))
    t = call(robot.tensions, pose, model=model, method=method, check=False)
    if t is not None:
        feasible = np.atleast_1d(t.feasible)
        tensions = np.atleast_2d(t.tensions)
        assert not np.any(np.isnan(tensions[feasible]))
        t_min, t_max = robot.tension_limits
        tol = 1e-9 * max(1.0, float(np.max(np.where(np.isfinite(t_max), t_max, 0))))
        assert np.all(tensions[feasible] >= np.asarray(t_min) - tol)
        assert np.all(tensions[feasible] <= np.asarray(t_max) + tol)
    call(robot.wrench_feasible, pose, model=model)
    lengths = data.draw(inputs(n))
    if data.draw(st.booleans()):
        good = call(robot.cable_lengths, pose, model=model)
        if good is not None:
            lengths = good
    guess = data.draw(st.one_of(st.none(), inputs(dof)))
    max_residual = data.draw(st.sampled_from([None, 1e-3, 0.0, np.inf, -1.0, np.nan]))
    fk = call(robot.forward_kinematics, lengths, model=model, guess=guess, max_residual=max_residual)
    if fk is not None:
        converged = np.atleast_1d(fk.converged)
        residual = np.atleast_1d(fk.residual)
        bound = 1e-3 if max_residual is None else max_residual
        assert np.all(residual[converged] <= bound)
        assert not np.any(np.isnan(np.atleast_2d(fk.pose)[converged]))
    call(robot.inverse_dynamics, pose, velocity=data.draw(st.one_of(st.none(), inputs(dof))))


def corrupt(data, text):
    b = bytearray(text.encode())
    for _ in range(data.draw(st.integers(1, 4))):
        if not b:
            break
        at = data.draw(st.integers(0, len(b) - 1))
        op = data.draw(st.integers(0, 3))
        if op == 0:
            b[at] = data.draw(st.integers(0, 127))
        elif op == 1:
            del b[at]
        elif op == 2:
            b[at:at] = data.draw(st.sampled_from([b"nan", b"inf", b"1e999", b"-", b"<", b">", b'"', b"=", b"]"]))
        else:
            del b[at:]
    return b.decode("utf-8", errors="replace")


@FUZZ
@given(name=st.sampled_from(sorted(ROBOTS)), json=st.booleans(), data=st.data())
def test_fuzz_robot_files(name, json, data):
    robot = ROBOTS[name]
    text = cdpr.Robot.to_json(robot) if json else cdpr.Robot.to_toml(robot)
    bad = corrupt(data, text)
    r = call(cdpr.Robot.from_json if json else cdpr.Robot.from_toml, bad)
    if r is not None and r.home is not None:
        lengths = call(r.cable_lengths, r.home, model="pulley")
        if lengths is not None:
            assert finite(lengths)


@FUZZ
@given(stem=st.sampled_from(["seed_planar", "seed_spatial", "example_3r3t"]), kind=st.sampled_from(["wirex", "caspr"]),
       data=st.data())
def test_fuzz_wirex_and_caspr_files(stem, kind, data, tmp_path_factory):
    out = tmp_path_factory.mktemp("fuzz")
    if kind == "wirex":
        path = out / f"{stem}.wcrfx"
        path.write_text(corrupt(data, (DATA / f"{stem}.wcrfx").read_text()))
        r = call(cdpr.io.read_wirex, path)
    else:
        bodies, cables = out / "b_bodies.xml", out / "b_cables.xml"
        which = data.draw(st.sampled_from(["bodies", "cables", "both"]))
        b_text = (DATA / f"{stem}_bodies.xml").read_text()
        c_text = (DATA / f"{stem}_cables.xml").read_text()
        bodies.write_text(corrupt(data, b_text) if which in ("bodies", "both") else b_text)
        cables.write_text(corrupt(data, c_text) if which in ("cables", "both") else c_text)
        r = call(cdpr.io.read_caspr, bodies, cables)
    if r is not None and r.home is not None:
        lengths = call(r.cable_lengths, r.home)
        if lengths is not None:
            assert finite(lengths)


# -- deep and self-referencing structures, mutated buffers, huge sizes, huge angles --

def nested(draw_depth, leaf, kind):
    value = leaf
    for _ in range(draw_depth):
        value = {"x": value} if kind == "dict" else (value,) if kind == "tuple" else [value]
    return value


@FUZZ
@given(key=st.sampled_from(["mass", "frame_anchors", "inertia", "cables", "home", "tension_limits", "extra"]),
       depth=st.one_of(st.integers(0, 40), st.integers(40, 5000)), kind=st.sampled_from(["list", "dict", "tuple"]),
       cycle=st.booleans())
def test_fuzz_deep_and_self_referencing_dicts(key, depth, kind, cycle):
    d = ROBOTS["6dof"].to_dict()
    value = nested(depth, 1.0, kind)
    if cycle:
        loop = []
        loop.append([value, loop])
        value = loop
    d[key] = value
    r = call(cdpr.Robot.from_dict, d)
    assert r is None or r.n_cables == 8


MUTATIONS = {
    "resize": lambda a: a.resize(3, refcheck=False),
    "dtype32": lambda a: setattr(a, "dtype", np.float32),
    "dtype8": lambda a: setattr(a, "dtype", np.int8),
    "strides": lambda a: setattr(a, "strides", (0,)),
    "shape": lambda a: setattr(a, "shape", (1, a.size)),
    "write": lambda a: a.setflags(write=True) or a.fill(np.nan),
}


@FUZZ
@given(steps=st.lists(st.tuples(st.sampled_from(["pose", "tensions", "lengths", "angles"]),
                                st.sampled_from(sorted(MUTATIONS))), max_size=8))
def test_fuzz_mutated_loop_buffers(steps):
    robot = ROBOTS["6dof"]
    q = np.array(robot.home)
    lengths = robot.cable_lengths(q)
    loop = robot.control_loop(start=q, cable="rigid")
    reference = robot.control_loop(start=q, cable="rigid").step(lengths, q)
    state = loop.step(lengths, q)
    for name, mutation in steps:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                MUTATIONS[mutation](getattr(state, name))
            except (ValueError, AttributeError, TypeError):
                pass
        state = loop.step(lengths, q)
    for name in ("pose", "tensions", "lengths", "angles"):
        np.testing.assert_allclose(getattr(state, name), getattr(reference, name), atol=1e-9, equal_nan=True)


@FUZZ
@given(name=st.sampled_from(sorted(ROBOTS)), exponent=st.floats(0, 300), sign=st.sampled_from([1.0, -1.0]),
       which=st.integers(0, 5))
def test_fuzz_huge_angles_in_the_guess(name, exponent, sign, which):
    robot = ROBOTS[name]
    angles = [i for i in range(robot.dof) if robot.dof > 2 and (i >= 3 or robot.dof == 3 and i == 2)]
    if not angles:
        return
    q = np.array(robot.home)
    lengths = robot.cable_lengths(q)
    guess = q.copy()
    guess[angles[which % len(angles)]] = sign * 10.0**exponent
    fk = call(robot.forward_kinematics, lengths, guess=guess)
    if fk is not None:
        true = np.linalg.norm(robot.cable_lengths(fk.pose) - lengths)
        assert abs(fk.residual - true) <= 1e-12 + 1e-9 * true
        assert not fk.converged or true <= 1e-3


@FUZZ
@given(n=st.one_of(st.integers(1, 300), st.integers(257, 100_000)), m=st.integers(1, 7))
def test_fuzz_huge_sizes(n, m):
    a = np.ones((m, n))
    t = call(cdpr.distribute_tensions, a, np.full(m, float(n)), np.zeros(n), np.full(n, 2.0))
    if n > cdpr._core.MAX_CABLES or n < m:
        assert t is None
    elif t is not None and t.feasible:
        assert np.allclose(a @ t.tensions, n)
