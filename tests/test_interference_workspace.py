"""The usable workspace (wrench-feasible and interference-free) of `cdpr.workspace.grid`, the
`InterferenceFreeWorkspace` design metric and `cdpr workspace --interference --obstacles`,
against an independent NumPy computation of the interference on the same small grid (the
reference segment distance of test_interference.py; point–segment distance for a sphere)."""

import json

import numpy as np
import pytest

import cdpr
from cdpr.cli import main
from cdpr.design import InterferenceFreeWorkspace
from cdpr.workspace import grid

from test_interference import point_segment, segment_distance

MARGIN = 0.03
SPHERE = (0.06, np.array([0.12, 0.0, 0.3]))  # radius, centre
RESOLUTION = 0.05


@pytest.fixture(scope="module")
def robot():
    return cdpr.presets.seed_spatial("conventional")


def reference_free(robot, poses):
    """Interference-free by the definitions (conventions.md): cable pairs closer than the
    margin (zero diameters) and spans closer than the margin to the sphere interfere; pairs
    sharing an end point are not checked."""
    radius, centre = SPHERE
    frame = robot.frame_anchors
    out = []
    for q in poses:
        platform = q[:3] + robot.platform_anchors  # φz = 0: no rotation
        free = True
        for i in range(robot.n_cables):
            if point_segment(centre, frame[i], platform[i]) - radius < MARGIN:
                free = False
            for j in range(i + 1, robot.n_cables):
                ends = [frame[i], platform[i]], [frame[j], platform[j]]
                if min(np.linalg.norm(x - y) for x in ends[0] for y in ends[1]) <= 1e-9:
                    continue
                if segment_distance(frame[i], platform[i], frame[j], platform[j]) < MARGIN:
                    free = False
        out.append(free)
    return np.array(out)


def room(tmp_path):
    radius, centre = SPHERE
    path = tmp_path / "room.toml"
    path.write_text(f'[[obstacles]]\nkind = "sphere"\nradius = {radius}\ncentre = {centre.tolist()}\n')
    return path


@pytest.fixture(scope="module")
def expected(robot):
    """Independent masks and volumes on the grid the library uses."""
    wrench = grid(robot, resolution=RESOLUTION)
    positions = np.stack([m.ravel() for m in np.meshgrid(*wrench.axes, indexing="ij")], axis=1)
    poses = np.hstack([positions, np.zeros((len(positions), 1))])
    free = reference_free(robot, poses).reshape(wrench.feasible.shape)
    cell = float(np.prod([a[1] - a[0] for a in wrench.axes]))
    usable = wrench.feasible & free
    # Not vacuous: each criterion keeps and removes points, and the intersection is smaller.
    assert free.any() and not free.all()
    assert wrench.feasible.any() and not wrench.feasible.all()
    assert 0 < usable.sum() < min(free.sum(), wrench.feasible.sum())
    return {"wrench": wrench.feasible, "interference": free, "usable": usable, "cell": cell}


def test_grid_criteria_volumes_match_the_reference(robot, expected, tmp_path):
    result = grid(robot, resolution=RESOLUTION, criteria=("wrench", "interference"),
                  obstacles=room(tmp_path), margin=MARGIN)
    np.testing.assert_array_equal(result.criteria["interference"], expected["interference"])
    np.testing.assert_array_equal(result.criteria["wrench"], expected["wrench"])
    np.testing.assert_array_equal(result.feasible, expected["usable"])
    volumes = result.volumes()
    for name in ("wrench", "interference", "usable"):
        assert volumes[name] == pytest.approx(expected[name].sum() * expected["cell"], rel=1e-12)


def test_interference_free_workspace_metric(robot, expected):
    radius, centre = SPHERE
    metric = InterferenceFreeWorkspace(resolution=RESOLUTION, obstacles=[cdpr.Sphere(radius, centre=centre)],
                                       margin=MARGIN)
    usable_fraction, usable_volume, free_fraction = metric.evaluate(robot)
    assert usable_fraction == pytest.approx(expected["usable"].mean(), rel=1e-12)
    assert usable_volume == pytest.approx(expected["usable"].sum() * expected["cell"], rel=1e-12)
    assert free_fraction == pytest.approx(expected["interference"].mean(), rel=1e-12)
    # Without the sphere and the margin more is usable, and no more than the wrench region.
    relaxed = InterferenceFreeWorkspace(resolution=RESOLUTION).evaluate(robot)
    assert usable_volume < relaxed[1] <= expected["wrench"].sum() * expected["cell"] * (1 + 1e-12)


def test_cli_workspace_interference_reports_the_reference(robot, expected, tmp_path, capsys):
    robot.to_file(tmp_path / "seed.toml")
    code = main(["workspace", str(tmp_path / "seed.toml"), "--interference", "--obstacles", str(room(tmp_path)),
                 "--margin", str(MARGIN), "--resolution", str(RESOLUTION), "--json"])
    row = json.loads(capsys.readouterr().out)["workspaces"][0]
    assert code == 0
    assert row["obstacles"] == 1 and row["margin"] == MARGIN
    assert row["grid_points"] == expected["usable"].size
    for name in ("wrench", "interference", "usable"):
        assert row["points"][name] == int(expected[name].sum())
        assert row["volumes"][name] == pytest.approx(expected[name].sum() * expected["cell"], rel=1e-12)
    # The text output names each volume.
    code = main(["workspace", str(tmp_path / "seed.toml"), "--interference", "--resolution", str(RESOLUTION)])
    text = capsys.readouterr().out
    assert code == 0 and "usable" in text and "interference-free" in text


def test_continuous_check_takes_the_pulley_model():
    pulley = cdpr.presets.seed_spatial("conventional")
    path = np.array([pulley.home, pulley.home + [0.01, 0, 0, 0]])
    assert pulley.interference_free(path, continuous=True).free
    assert pulley.has_pulleys
    assert pulley.interference_free(path, model="pulley", continuous=True).free
