"""The study's and the workspace's results are the core's objects: they come from
``cdpr._core``, pickle (across processes, as Dask sends them), and their derived values agree
with NumPy references. Batch FK reports each pose's outcome instead of raising on the first
pose without a geometry, and the error map needs no pose-by-pose fallback."""

import pickle
import subprocess
import sys

import numpy as np
import pytest

import cdpr
from cdpr import _core, presets, study, trajectory as traj, workspace
from conftest import geometry_failures


def planar_trajectory():
    return traj.circle(presets.seed_planar().home, 0.1, duration=1.0, rate=50.0)


def results():
    """One of each result, made by the package's public calls."""
    robot = presets.seed_planar()
    tr = planar_trajectory()
    grid = workspace.grid(robot, resolution=0.05, criteria=("wrench", "interference"))
    return {
        "trajectory": tr,
        "tracking": cdpr.tracking_error(robot, tr),
        "error_map": study.error_map(robot, resolution=0.05),
        "error_map_spatial": study.error_map(presets.seed_spatial(), resolution=0.08),
        "grid": workspace.grid(robot, resolution=0.05),
        "grid_criteria": grid,
    }


FIELDS = {
    _core.Trajectory: ("time", "poses", "velocities", "accelerations", "shape", "size", "centre", "plane",
                       "motion", "positions"),
    _core.TrackingResult: ("time", "desired", "actual", "error", "path_error", "residual", "max", "mean",
                           "path_max", "path_mean"),
    _core.ErrorMap: ("axes", "error", "home", "z", "failed", "max", "mean"),
    _core.WorkspaceGrid: ("axes", "feasible", "model", "orientation", "undefined", "solver_failed", "criteria",
                          "fraction", "points"),
}


def assert_same(a, b):
    """Equal values (arrays, tuples and dicts of them; NaN equal to NaN)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys()
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b or (a != a and b != b), (a, b)


def test_results_are_the_cores_objects():
    made = results()
    expected = {"trajectory": _core.Trajectory, "tracking": _core.TrackingResult, "error_map": _core.ErrorMap,
                "error_map_spatial": _core.ErrorMap, "grid": _core.WorkspaceGrid,
                "grid_criteria": _core.WorkspaceGrid}
    for name, obj in made.items():
        assert type(obj) is expected[name], name
        assert type(obj).__module__ == "cdpr._core"
    # The package's names are the core's classes, not copies.
    assert traj.Trajectory is _core.Trajectory
    assert cdpr.TrackingResult is study.TrackingResult is cdpr.results.TrackingResult is _core.TrackingResult
    assert study.ErrorMap is cdpr.results.ErrorMap is _core.ErrorMap
    assert workspace.WorkspaceGrid is cdpr.results.WorkspaceGrid is _core.WorkspaceGrid
    # With real cables too (the equilibrium's tracking loop).
    elastic = cdpr.cables.with_cables(presets.seed_planar("reflective"), 1e4, 0.0)
    result = cdpr.tracking_error(elastic, planar_trajectory(), cable="elastic")
    assert type(result) is _core.TrackingResult and result.max > 0
    np.testing.assert_array_equal(result.desired, planar_trajectory().poses)
    # Frozen: attributes cannot be rebound.
    with pytest.raises(AttributeError):
        made["tracking"].error = None


@pytest.mark.parametrize("name", ["trajectory", "tracking", "error_map", "error_map_spatial", "grid",
                                  "grid_criteria"])
def test_results_pickle_round_trip(name):
    obj = results()[name]
    back = pickle.loads(pickle.dumps(obj))
    assert type(back) is type(obj)
    for field in FIELDS[type(obj)]:
        assert_same(getattr(obj, field), getattr(back, field))
    if isinstance(obj, _core.WorkspaceGrid):
        assert_same(obj.volumes(), back.volumes())
        assert_same(obj.extent(), back.extent())
    if isinstance(obj, _core.Trajectory):
        assert_same(obj.reference_path(50), back.reference_path(50))


def test_results_unpickle_in_another_process(tmp_path):
    path = tmp_path / "results.pickle"
    made = results()
    path.write_bytes(pickle.dumps(made))
    code = ("import pickle, sys; r = pickle.load(open(sys.argv[1], 'rb')); "
            "print(type(r['tracking']).__module__, r['tracking'].max, r['grid'].fraction, r['error_map'].failed, "
            "r['trajectory'].motion)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    module, maximum, fraction, failed, motion = out.stdout.split()
    assert module == "cdpr._core"
    assert float(maximum) == made["tracking"].max
    assert float(fraction) == made["grid"].fraction
    assert int(failed) == made["error_map"].failed
    assert motion == made["trajectory"].motion


def test_derived_values_match_numpy():
    made = results()
    t = made["tracking"]
    assert t.max == float(t.error.max()) and t.mean == float(t.error.mean())
    assert t.path_max == float(t.path_error.max()) and t.path_mean == float(t.path_error.mean())
    assert t.max > 1e-4  # the conventional design errs: the values are not all zero
    for m in (made["error_map"], made["error_map_spatial"]):
        assert m.max == float(np.nanmax(m.error)) and m.mean == float(np.nanmean(m.error))
        assert m.failed == int(np.isnan(m.error).sum())
    spatial = made["error_map_spatial"]
    assert spatial.error.ndim == 2 and len(spatial.axes) == 2
    assert spatial.z == float(presets.seed_spatial().home[2])
    assert made["error_map"].z is None
    for g in (made["grid"], made["grid_criteria"]):
        # The reference: the dataclass's NumPy code.
        mesh = np.meshgrid(*g.axes, indexing="ij")
        points = np.stack([m[g.feasible] for m in mesh], axis=1)
        np.testing.assert_array_equal(g.points, points)
        assert g.fraction == float(g.feasible.mean())
        assert 0 < g.fraction < 1
        extent = tuple((float(points[:, k].min()), float(points[:, k].max())) for k in range(points.shape[1]))
        assert g.extent() == extent
        cell = float(np.prod([a[1] - a[0] if len(a) > 1 else 1.0 for a in g.axes]))
        volumes = {name: float(mask.sum()) * cell for name, mask in (g.criteria or {}).items()}
        volumes["usable"] = float(g.feasible.sum()) * cell
        assert g.volumes() == volumes
    g = made["grid_criteria"]
    np.testing.assert_array_equal(g.feasible, g.criteria["wrench"] & g.criteria["interference"])
    np.testing.assert_array_equal(g.criteria["wrench"], made["grid"].feasible)
    assert made["grid"].criteria is None
    # Trajectory: positions and the distance of its own samples to its path (zero).
    tr = made["trajectory"]
    np.testing.assert_array_equal(tr.positions, tr.poses[:, :2])
    assert np.max(tr.path_distance(tr.positions)) < 1e-12
    assert abs(tr.path_distance([tr.centre[0], tr.centre[1]])[0] - 0.05) < 1e-12  # the radius


def test_an_empty_workspace_has_nan_extent():
    g = workspace.grid(presets.seed_planar(), resolution=0.05)
    empty = _core.WorkspaceGrid(g.axes, np.zeros_like(g.feasible), g.model, g.orientation)
    assert empty.points.shape == (0, 2) and empty.fraction == 0.0
    assert all(lo != lo and hi != hi for lo, hi in empty.extent())


def error_map_reference(robot, m, controller_model="point"):
    """The error map pose by pose from the public per-pose API (the old fallback loop)."""
    home = m.home
    offset = robot.cable_lengths(home, model="pulley") - robot.cable_lengths(home, model=controller_model)
    axes = list(m.axes) + ([np.array([m.z])] if m.z is not None else [])
    mesh = np.meshgrid(*axes, indexing="ij")
    dims = len(axes)
    positions = np.stack([g.ravel() for g in mesh], axis=1)
    desired = np.hstack([positions, np.tile(home[dims:], (len(positions), 1))])
    out = np.full(len(desired), np.nan)
    for k, q_d in enumerate(desired):
        try:
            commanded = offset + robot.cable_lengths(q_d, model=controller_model)
            fk = robot.forward_kinematics(commanded, model="pulley", guess=q_d, max_residual=np.inf)
        except (cdpr.GeometryError, cdpr.ConvergenceError):
            continue
        if fk.converged:
            out[k] = np.linalg.norm(fk.pose[:dims] - q_d[:dims])
    return out.reshape(m.error.shape)


@pytest.mark.parametrize("kind", ["planar", "spatial"])
def test_error_map_matches_the_pose_by_pose_reference(kind):
    robot = presets.seed_planar() if kind == "planar" else presets.seed_spatial()
    bounds = [(-0.30, -0.20), (0.50, 0.62)] if kind == "planar" else None
    m = study.error_map(robot, bounds=bounds, resolution=0.02)
    reference = error_map_reference(robot, m)
    np.testing.assert_array_equal(np.isnan(m.error), np.isnan(reference))
    np.testing.assert_allclose(m.error, reference, rtol=1e-12, atol=1e-15)
    assert np.isfinite(m.error).any()
    if kind == "planar":
        assert m.failed > 0  # the region reaches into a frame pulley


def test_batch_cable_lengths_report_each_poses_outcome():
    # Poses across the left frame pulley of the planar preset: inside the pulley the pulley
    # model has no cable geometry.
    robot, desired, _, _ = geometry_failures()
    single = []
    for q in desired:
        try:
            single.append(robot.cable_lengths(q, model="pulley"))
        except cdpr.GeometryError as e:
            single.append(e)
    failed = [isinstance(s, Exception) for s in single]
    assert any(failed) and not all(failed)  # both outcomes occur
    batch = robot.cable_lengths(desired, model="pulley", check=False)
    for k, s in enumerate(single):
        if failed[k]:
            assert np.all(np.isnan(batch[k]))
        else:
            np.testing.assert_array_equal(batch[k], s)
    with pytest.raises(cdpr.GeometryError):
        robot.cable_lengths(desired, model="pulley")
    bad = desired.copy()
    bad[0, 0] = np.nan
    with pytest.raises(cdpr.InvalidInputError):
        robot.cable_lengths(bad, model="pulley", check=False)


def test_plan_poses_skips_candidates_without_a_geometry():
    robot, desired, _, _ = geometry_failures()
    defined = np.isfinite(robot.cable_lengths(desired, model="pulley", check=False)).all(axis=1)
    chosen = cdpr.calibration.plan_poses(robot, 4, region=desired, model="pulley", free=("frame_anchors",),
                                         fixed=("frame_anchors[0].x", "frame_anchors[0].y", "frame_anchors[1].y"))
    assert len(chosen) == 4
    for q in chosen:
        assert any(np.array_equal(q, d) for d in desired[defined])
