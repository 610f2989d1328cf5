"""Tension distribution against independent references: a QP solver (quadprog), an LP
feasibility test (scipy), vertex enumeration, and the seed presets' equilibrium."""

import itertools

import numpy as np
import pytest
import quadprog
from scipy.optimize import linprog

import cdpr

SIZES = [(m, m + d) for m in (2, 3, 4, 6) for d in range(0, 5)]


def random_problem(rng, m, n, feasible=True):
    a = rng.normal(size=(m, n))
    t_min = rng.uniform(0.0, 1.0, n)
    t_max = t_min + rng.uniform(1.0, 10.0, n)
    if feasible:
        w = a @ rng.uniform(t_min, t_max)
    else:
        w = a @ rng.uniform(t_min, t_max) + rng.normal(size=m) * 50.0
    return a, w, t_min, t_max


def qp_reference(a, w, t_min, t_max, reference=None):
    """min ½‖t − ref‖² s.t. A t = w, t_min ≤ t ≤ t_max by quadprog (None when it fails)."""
    m, n = a.shape
    ref = np.zeros(n) if reference is None else reference
    c = np.hstack([a.T, np.eye(n), -np.eye(n)])
    b = np.hstack([w, t_min, -t_max])
    try:
        return quadprog.solve_qp(np.eye(n), ref, c, b, meq=m)[0]
    except ValueError:
        return None


def lp_feasible(a, w, t_min, t_max):
    res = linprog(np.zeros(a.shape[1]), A_eq=a, b_eq=w, bounds=list(zip(t_min, t_max)), method="highs")
    return res.status == 0


@pytest.mark.parametrize("m, n", SIZES)
def test_exact_matches_quadprog(m, n):
    """Through the bindings, 5 problems per size (100 in all): the solver itself is checked
    against brute force on many more in src/tensions/tests.rs."""
    rng = np.random.default_rng(100 * m + n)
    for _ in range(5):
        a, w, t_min, t_max = random_problem(rng, m, n)
        reference = rng.uniform(0, 5, n) if rng.random() < 0.5 else None
        result = cdpr.distribute_tensions(a, w, t_min, t_max, reference=reference)
        expected = qp_reference(a, w, t_min, t_max, reference)
        assert expected is not None
        assert result.feasible and result.method == "exact"
        np.testing.assert_allclose(result.tensions, expected, atol=1e-8)
        np.testing.assert_allclose(a @ result.tensions, w, atol=1e-9)
        assert np.all(result.tensions >= t_min - 1e-12) and np.all(result.tensions <= t_max + 1e-12)


@pytest.mark.parametrize("m, n", SIZES)
def test_infeasible_wrenches_are_proved_infeasible(m, n):
    rng = np.random.default_rng(7 * m + n)
    seen_infeasible = 0
    for _ in range(40):
        a, w, t_min, t_max = random_problem(rng, m, n, feasible=False)
        lp = lp_feasible(a, w, t_min, t_max)
        for method in ("exact", "closed_form", "improved_closed_form") + (("centroid",) if n - m == 2 else ()):
            result = cdpr.distribute_tensions(a, w, t_min, t_max, method=method)
            if method == "exact":
                assert result.feasible == lp, (method, result)
            elif result.feasible:  # a closed form may miss a solution, never invent one
                assert lp
                np.testing.assert_allclose(a @ result.tensions, w, atol=1e-8)
        seen_infeasible += not lp
    assert seen_infeasible >= 10


def test_exact_finds_solutions_the_improved_closed_form_misses():
    # A hand-made case: the feasible interval is λ ∈ [0.219, 0.976], yet Pott 2013 gives up.
    a = np.array([[-0.1, 0.8, -0.1], [0.4, 0.6, -0.9]])
    w, t_min, t_max = np.array([0.6, 0.3]), np.zeros(3), np.array([2.5, 0.9, 0.6])
    assert not cdpr.distribute_tensions(a, w, t_min, t_max, method="improved_closed_form").feasible
    exact = cdpr.distribute_tensions(a, w, t_min, t_max)
    assert exact.feasible
    np.testing.assert_allclose(exact.tensions, qp_reference(a, w, t_min, t_max), atol=1e-8)
    # Random narrow problems (tensions biased towards the upper bounds).
    rng = np.random.default_rng(3)
    misses = 0
    for trial in range(3000):
        m = (2, 3, 4, 6)[trial % 4]
        n = m + 1 + (trial // 4) % 3
        a, _, t_min, t_max = random_problem(rng, m, n)
        w = a @ (t_min + np.sqrt(rng.uniform(size=n)) * (t_max - t_min))
        icf = cdpr.distribute_tensions(a, w, t_min, t_max, method="improved_closed_form")
        exact = cdpr.distribute_tensions(a, w, t_min, t_max)
        assert exact.feasible
        if not icf.feasible:
            misses += 1
            np.testing.assert_allclose(exact.tensions, qp_reference(a, w, t_min, t_max), atol=1e-8)
    assert misses >= 3


def polygon_centroid_by_enumeration(a, w, t_min, t_max):
    """Centroid of {λ : t_min ≤ t_p + N λ ≤ t_max} by intersecting every pair of lines."""
    t_p = np.linalg.lstsq(a, w, rcond=None)[0]
    null = np.linalg.svd(a)[2][a.shape[0]:].T  # n × 2
    rows = np.vstack([null, -null])
    rhs = np.hstack([t_max - t_p, t_p - t_min])
    vertices = []
    for i, j in itertools.combinations(range(len(rows)), 2):
        mat = rows[[i, j]]
        if abs(np.linalg.det(mat)) < 1e-12:
            continue
        v = np.linalg.solve(mat, rhs[[i, j]])
        if np.all(rows @ v <= rhs + 1e-9):
            vertices.append(v)
    vertices = np.array(vertices)
    centre = vertices.mean(axis=0)
    order = np.argsort(np.arctan2(*(vertices - centre).T[::-1]))
    v = vertices[order]
    x, y = v[:, 0], v[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2
    cx = ((x + np.roll(x, -1)) * cross).sum() / (6 * area)
    cy = ((y + np.roll(y, -1)) * cross).sum() / (6 * area)
    return t_p + null @ np.array([cx, cy])


@pytest.mark.parametrize("m", [2, 3, 4, 6])
def test_centroid_matches_vertex_enumeration(m):
    rng = np.random.default_rng(m)
    for _ in range(30):
        a, w, t_min, t_max = random_problem(rng, m, m + 2)
        result = cdpr.distribute_tensions(a, w, t_min, t_max, method="centroid")
        assert result.feasible
        np.testing.assert_allclose(result.tensions, polygon_centroid_by_enumeration(a, w, t_min, t_max), atol=1e-8)


def test_centroid_needs_redundancy_two():
    a = np.eye(2, 3)
    with pytest.raises(ValueError, match="centroid"):
        cdpr.distribute_tensions(a, [1.0, 1.0], 0.0, 10.0, method="centroid")


def test_bad_tension_inputs():
    a = np.ones((2, 3))
    with pytest.raises(ValueError, match="method: expected 'exact'"):
        cdpr.distribute_tensions(a, [1.0, 1.0], 0.0, 1.0, method="qp")
    with pytest.raises(ValueError, match=r"w: expected shape \(2,\)"):
        cdpr.distribute_tensions(a, [1.0], 0.0, 1.0)
    with pytest.raises(ValueError, match=r"t_min: expected a scalar or shape \(3,\)"):
        cdpr.distribute_tensions(a, [1.0, 1.0], [0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="NaN|non-finite|finite"):
        cdpr.distribute_tensions(a, [np.nan, 1.0], 0.0, 1.0)
    with pytest.raises(ValueError):
        cdpr.distribute_tensions(a, [1.0, 1.0], 2.0, 1.0)
    with pytest.raises(ValueError):
        cdpr.distribute_tensions(np.ones((3, 2)), [1.0, 1.0, 1.0], 0.0, 1.0)


@pytest.mark.parametrize("preset", ["planar", "spatial"])
@pytest.mark.parametrize("design", ["conventional", "reflective"])
@pytest.mark.parametrize("model", ["point", "pulley"])
def test_presets_balance_gravity_at_the_centre(preset, design, model):
    robot = getattr(cdpr.presets, f"seed_{preset}")(design)
    result = robot.tensions(robot.home, model=model)
    a = robot.structure_matrix(robot.home, model=model)
    gravity = np.zeros(robot.dof)
    gravity[1 if robot.is_planar else 2] = -robot.mass * robot.gravity
    np.testing.assert_allclose(a @ result.tensions + gravity, 0.0, atol=1e-10)
    assert np.all(result.tensions >= 0.05 - 1e-12)


def test_planar_workspace_between_and_below_the_pulleys():
    robot = cdpr.presets.seed_planar()
    inside = [(0.0, 0.3), (-0.2, 0.1), (0.2, 0.45), (0.0, 0.02)]
    for pose in inside:
        t = robot.tensions(pose)
        assert t.feasible and np.all(t.tensions > 0)
    outside = [(-0.35, 0.3), (0.4, 0.5), (0.0, 0.62), (0.0, 0.8)]
    for pose in outside:
        assert not robot.wrench_feasible(pose)
        with pytest.raises(cdpr.InfeasibleError, match="no tensions within the limits"):
            robot.tensions(pose)
    assert robot.tensions((0.0, 0.8), check=False).feasible is False


def test_wrench_feasible_batch_matches_single_calls():
    robot = cdpr.presets.seed_spatial()
    rng = np.random.default_rng(0)
    poses = np.c_[rng.uniform(-0.3, 0.3, (200, 2)), rng.uniform(0.0, 0.6, 200), rng.uniform(-0.5, 0.5, 200)]
    batch = robot.wrench_feasible(poses)
    assert batch.dtype == bool and 20 < batch.sum() < 200
    for pose, feasible in zip(poses[:40], batch[:40]):
        assert robot.wrench_feasible(pose) == feasible
        assert robot.tensions(pose, check=False).feasible == feasible


def test_workspace_grid_of_both_presets():
    from cdpr.workspace import grid

    planar = grid(cdpr.presets.seed_planar(), resolution=0.01)
    assert planar.feasible.shape == (len(planar.axes[0]), len(planar.axes[1]))
    (x0, x1), (y0, y1) = planar.extent()
    assert -0.283 < x0 < -0.15 and 0.15 < x1 < 0.283 and y1 < 0.6
    spatial = grid(cdpr.presets.seed_spatial(), resolution=0.02)
    assert spatial.feasible.ndim == 3 and 0.2 < spatial.fraction < 0.9
    # The home pose is inside.
    i, j, k = (np.argmin(np.abs(ax - v)) for ax, v in zip(spatial.axes, (0.0, 0.0, 0.3)))
    assert spatial.feasible[i, j, k]


def test_default_limits_are_unbounded_above():
    """tension_limits=(0, inf) by default: the exact method handles the infinite bound."""
    robot = cdpr.Robot("2T", [(-1.0, 1.0), (1.0, 1.0), (0.0, 1.5)], np.zeros((3, 2)), mass=2.0)
    result = robot.tensions([0.1, 0.2])
    a = robot.structure_matrix([0.1, 0.2])
    np.testing.assert_allclose(a @ result.tensions, [0.0, 2.0 * 9.81], atol=1e-10)
    np.testing.assert_allclose(result.tensions, qp_reference(a, [0.0, 2.0 * 9.81], np.zeros(3), np.full(3, 1e9)),
                               atol=1e-8)
    with pytest.raises(ValueError, match="needs finite upper bounds"):
        robot.tensions([0.1, 0.2], method="closed_form")
