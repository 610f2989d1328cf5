"""Issue 16, the most serious class: no silent wrong answer on feasibility. Every method that
claims feasibility agrees with an independent LP (SciPy's HiGHS) for every t_max, including
inf, and a larger upper bound never shrinks the feasible set."""

import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cdpr
from cdpr.cli import main

linprog = pytest.importorskip("scipy.optimize").linprog

T_MAX = (10.0, 1e3, 1e5, 1e7, np.inf)
# The LP is asked about the bounds tightened (or widened) by this relative margin, so that
# rounding at the boundary cannot decide a comparison.
MARGIN = 1e-6


def lp_feasible(a, w, t_min, t_max, widen=0.0):
    """HiGHS: is there t with A t = w and t_min - widen <= t <= t_max + widen (scaled)?"""
    lo = np.asarray(t_min, float) - widen * (1 + np.abs(t_min))
    hi = np.asarray(t_max, float) + widen * (1 + np.abs(np.where(np.isfinite(t_max), t_max, 0)))
    bounds = [(l, None if not np.isfinite(h) else h) for l, h in zip(lo, hi)]
    res = linprog(np.zeros(a.shape[1]), A_eq=a, b_eq=w, bounds=bounds, method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


def assert_agrees(claimed, a, w, t_min, t_max, t=None):
    """`claimed` is checked against the LP on widened/tightened bounds; a claimed-feasible t is
    checked directly."""
    if claimed:
        assert lp_feasible(a, w, t_min, t_max, widen=MARGIN), "claimed feasible, LP says infeasible"
        if t is not None:
            scale = 1 + np.abs(w).max(initial=0) + np.abs(a).max() * np.abs(t).sum()
            assert np.linalg.norm(a @ t - w) <= 1e-9 * scale
            assert np.all(t >= t_min) and np.all(t <= t_max)
    else:
        assert not lp_feasible(a, w, t_min, t_max, widen=-MARGIN), "called infeasible, LP finds tensions"


@st.composite
def problems(draw):
    m = draw(st.integers(1, 6))
    n = m + draw(st.integers(0, 4))
    # Entries on a grid of 0.01 (zeros included): HiGHS drops coefficients below 1e-9, so the
    # reference would misjudge a matrix holding 1e-11.
    entries = st.integers(-100, 100).map(lambda k: k / 100)
    a = np.array(draw(st.lists(entries, min_size=m * n, max_size=m * n))).reshape(m, n)
    t_min = np.array(draw(st.lists(st.floats(0, 1), min_size=n, max_size=n)))
    if draw(st.booleans()):
        t0 = t_min + np.array(draw(st.lists(st.floats(0, 5), min_size=n, max_size=n)))
        w = a @ t0
    else:
        w = np.array(draw(st.lists(st.floats(-5, 5), min_size=m, max_size=m)))
    return a, w, t_min


@settings(max_examples=300, deadline=None)
@given(problems())
def test_exact_agrees_with_the_lp_and_is_monotone_in_t_max(problem):
    a, w, t_min = problem
    before = False
    for t_max in T_MAX:
        upper = np.full(len(t_min), t_max)
        res = cdpr.distribute_tensions(a, w, t_min, upper, method="exact")
        assert_agrees(res.feasible, a, w, t_min, upper, res.tensions)
        assert res.feasible or not before, f"feasible below t_max = {t_max}, not at it"
        before = res.feasible


def test_the_issue_example_is_feasible_for_every_t_max():
    a = np.array([[-2.0, 1, 1, 1], [2, -2, 0, 2]])
    w = np.array([0.0, -2])
    outcomes = []
    for t_max in (100.0, *T_MAX[1:]):
        res = cdpr.distribute_tensions(a, w, np.ones(4), np.full(4, t_max))
        assert res.feasible, t_max
        np.testing.assert_allclose(res.tensions, [4, 6, 1, 1], atol=1e-9)
        outcomes.append(res.feasible)
    # Vacuity guard: the same call does report infeasibility when the bounds forbid (4, 6, 1, 1).
    assert not cdpr.distribute_tensions(a, w, np.ones(4), np.full(4, 5.0)).feasible


def robot_with(t_min, t_max, mass=None):
    d = cdpr.presets.example_6dof().to_dict()
    n = len(d["frame_anchors"])
    d["tension_limits"] = [[t_min] * n, [t_max] * n]
    if mass is not None:
        d["mass"] = mass
    return cdpr.Robot.from_dict(d)


def poses(robot, count, rng):
    home = np.array(robot.home, float)
    q = np.tile(home, (count, 1))
    q[:, :3] += rng.uniform(-0.8, 0.8, (count, 3)) * [1, 1, 0.8]
    q[:, 3:] += rng.uniform(-0.5, 0.5, (count, 3))
    return q


@pytest.mark.parametrize("t_max", T_MAX)
def test_robot_methods_agree_with_the_lp(t_max):
    """wrench_feasible, tensions, the control loop and the workspace grid on example_6dof with a
    heavy payload (bounds active), for each t_max."""
    rng = np.random.default_rng(16)
    robot = robot_with(10.0, t_max, mass=60.0)
    n = robot.n_cables
    t_min, upper = np.full(n, 10.0), np.full(n, t_max)
    q = poses(robot, 120, rng)
    flags = robot.wrench_feasible(q)
    loop = robot.control_loop(start=robot.home)
    outcomes = set()
    for qi, flag in zip(q, flags):
        try:
            a = robot.structure_matrix(qi)
        except cdpr.GeometryError:
            assert not flag
            continue
        w = robot.inverse_dynamics(qi)
        assert_agrees(bool(flag), a, w, t_min, upper)
        res = robot.tensions(qi, check=False)
        assert res.feasible == bool(flag)
        loop.reset(qi)
        state = loop.step(robot.cable_lengths(qi), qi)
        assert state.feasible == bool(flag)
        outcomes.add(bool(flag))
    # 60 kg on 8 cables cannot hang below 10 N each; from 1e3 N on, both outcomes occur.
    assert outcomes == ({False} if t_max == 10.0 else {True, False}), outcomes


def test_workspace_and_cli_grow_with_t_max(tmp_path, capsys):
    """The workspace fraction (library and CLI) never shrinks as t_max grows, and each grid point
    agrees with the LP."""
    fractions, cli_fractions = [], []
    for t_max in T_MAX:
        robot = robot_with(10.0, t_max, mass=60.0)
        result = cdpr.workspace.grid(robot, resolution=0.5)
        fractions.append(result.fraction)
        path = tmp_path / f"r{len(fractions)}.json"
        path.write_text(robot.to_json())
        code = main(["workspace", str(path), "--resolution", "0.5", "--json"])
        out = json.loads(capsys.readouterr().out)
        assert code in (0, 1)
        cli_fractions.append(out["workspaces"][0]["fraction"])
        if t_max in (1e5, np.inf):
            n = robot.n_cables
            mesh = np.meshgrid(*result.axes, indexing="ij")
            grid_points = np.stack([m.ravel() for m in mesh], axis=1)
            checked = 0
            for p, feasible in zip(grid_points, result.feasible.ravel()):
                q = np.concatenate([p, np.zeros(3)])
                try:
                    a = robot.structure_matrix(q)
                except cdpr.GeometryError:
                    continue
                assert_agrees(bool(feasible), a, robot.inverse_dynamics(q), np.full(n, 10.0), np.full(n, t_max))
                checked += 1
            assert checked > 20
    assert fractions == cli_fractions
    assert all(b >= a for a, b in zip(fractions, fractions[1:])), fractions
    # 60 kg cannot hang on cables of at most 10 N; more points as t_max grows to 1e5 N.
    assert fractions[0] == 0 < fractions[1] < fractions[2] <= fractions[-1] <= 1, fractions


def test_the_benchmarks_hard_case_has_active_bounds():
    """The pose that `cdpr bench` and Criterion time as the hard case really activates the bounds:
    the least-norm tensions break t_min, and the exact answer puts cables at t_min."""
    robot = cdpr.presets.example_6dof()
    q = np.array(cdpr._core._EXAMPLE_6DOF_BOUNDS_ACTIVE)
    a, w = robot.structure_matrix(q), robot.inverse_dynamics(q)
    t_min, t_max = robot.tension_limits
    least_norm = np.linalg.pinv(a) @ w
    assert least_norm.min() < t_min.min()
    res = robot.tensions(q)
    assert res.feasible and np.count_nonzero(np.isclose(res.tensions, t_min, rtol=0, atol=1e-9)) >= 1
    assert_agrees(True, a, w, t_min, t_max, res.tensions)
    # The answer is not the least-norm one: the active set (polygon, d = 2) ran.
    assert np.abs(res.tensions - least_norm).max() > 1.0
