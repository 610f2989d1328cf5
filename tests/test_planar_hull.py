"""The planar hull the plots draw comes from the core: checked against SciPy's Qhull."""

import numpy as np
import pytest

from cdpr import InvalidInputError, _scene

spatial = pytest.importorskip("scipy.spatial")


def signed_area(vertices):
    x, y = vertices.T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.mark.parametrize("seed", range(20))
def test_hull_matches_scipy_and_turns_counter_clockwise(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(int(rng.integers(3, 200)), 2)) * rng.uniform(0.01, 10.0)
    hull = _scene.hull(points)
    reference = spatial.ConvexHull(points)
    assert sorted(map(tuple, hull)) == sorted(map(tuple, points[reference.vertices]))
    assert signed_area(hull) == pytest.approx(reference.volume, rel=1e-12)
    edges = np.roll(hull, -1, axis=0) - hull
    turns = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    assert np.all(turns > 0)


def test_square_with_interior_collinear_and_repeated_points():
    points = [[0, 0], [1, 0], [2, 0], [2, 2], [1, 1], [0, 2], [0, 1], [2, 2], [0.5, 0.25]]
    assert _scene.hull(points).tolist() == [[0, 0], [2, 0], [2, 2], [0, 2]]


def test_few_or_collinear_points_come_back_distinct():
    assert _scene.hull(np.empty((0, 2))).shape == (0, 2)
    assert _scene.hull([[1.0, 2.0], [1.0, 2.0]]).tolist() == [[1.0, 2.0]]
    assert _scene.hull([[2.0, 2.0], [0.0, 0.0], [1.0, 1.0]]).tolist() == [[0.0, 0.0], [2.0, 2.0]]


@pytest.mark.parametrize("bad", [[[0.0, np.nan], [1.0, 0.0], [0.0, 1.0]], [[np.inf, 0.0]], [[1e308 * 10, 0.0]]])
def test_non_finite_points_are_refused(bad):
    with pytest.raises(InvalidInputError, match="points"):
        _scene.hull(bad)


@pytest.mark.parametrize("bad", [np.zeros((3, 3)), np.zeros(4), [["a", "b"]]])
def test_wrong_shapes_are_refused(bad):
    with pytest.raises(InvalidInputError, match="points"):
        _scene.hull(bad)
