"""Workspace and error-map grids: inside the frame, symmetric about its centre, in equal steps
of at most the resolution, and limited in size before anything is allocated."""

import math
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cdpr
from cdpr import _grid
from conftest import cli, one_json

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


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


# -- the frame ---------------------------------------------------------------------------------------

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


def _grid_axes(robot, resolution, bounds=None):
    """The axes `workspace.grid` puts its points on, without evaluating them."""
    box = cdpr.workspace.default_bounds(robot)
    return _grid.axes(_grid.clip(box if bounds is None else bounds, box), resolution)


def test_workspace_grids_are_evaluated_on_these_axes():
    rng = np.random.default_rng(7)
    for planar in (True, False):
        anchors = 2.0 * rng.uniform(-1, 1, (5, 3))
        anchors[:, 2] = np.abs(anchors[:, 2]) + 0.1
        robot = _random_robot(planar, anchors, 0.05 * rng.uniform(-1, 1, (5, 3)))
        box = np.array(cdpr.workspace.default_bounds(robot))
        for bounds in (None, [(c - 0.6, c + 0.9) for c in box.mean(axis=1)]):
            result = cdpr.workspace.grid(robot, resolution=0.3, bounds=bounds)
            expected = _grid_axes(robot, 0.3, bounds)
            assert len(result.axes) == len(expected)
            for got, want in zip(result.axes, expected):
                np.testing.assert_array_equal(got, want)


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
    centre, which is a grid point. The axes are those `workspace.grid` evaluates on
    (test_workspace_grids_are_evaluated_on_these_axes); no feasibility is computed here."""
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
        axes = _grid_axes(robot, resolution, bounds)
    except ValueError as exc:
        assert "limit" in str(exc)
        return
    target = box if bounds is None else np.c_[np.maximum(box[:, 0], [b0 for b0, _ in bounds]),
                                              np.minimum(box[:, 1], [b1 for _, b1 in bounds])]
    for axis, (lo, hi) in zip(axes, target):
        assert axis[0] == pytest.approx(lo, abs=TOL) and axis[-1] == pytest.approx(hi, abs=TOL)
        steps = np.diff(axis)
        if len(steps):
            assert len(steps) % 2 == 0
            assert steps.max() <= resolution * (1 + 1e-9)
            np.testing.assert_allclose(steps, steps[0], rtol=1e-9, atol=TOL)
            np.testing.assert_allclose(axis + axis[::-1], lo + hi, rtol=0, atol=TOL)
            assert axis[len(steps) // 2] == pytest.approx(0.5 * (lo + hi), abs=TOL)
    for k, axis in enumerate(axes):
        assert box[k, 0] - TOL <= axis.min() and axis.max() <= box[k, 1] + TOL


def test_error_map_grids_are_clipped_to_the_frame():
    robot = cdpr.presets.seed_planar()
    m = cdpr.study.error_map(robot, bounds=[(-1, 1), (0.2, 0.9)], resolution=0.05)
    assert m.axes[0][0] == -0.283 and m.axes[0][-1] == 0.283 and m.axes[1][-1] == 0.6
    with pytest.raises(ValueError, match="outside the frame"):
        cdpr.study.error_map(robot, bounds=[(1, 2), (0.2, 0.4)])


