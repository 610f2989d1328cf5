"""One name for one thing: the spelling ``centre`` (the conventions') with no other spelling
accepted, one quote style in messages, and the error hierarchy."""

import math
import pickle
import warnings

import numpy as np
import pytest

import cdpr
from cdpr import bench, presets, study, trajectory as traj
from cdpr.design import load_spec
from cdpr.design.metrics import TrajectoryTensions
from cdpr.results import Experiment

PLANAR = ("2T", [[-1.0, 1.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]])
MINIMAL_TOML = 'format = 1\nmotion = "{motion}"\nframe_anchors = {frame}\nplatform_anchors = {platform}\n'


def toml(motion, frame, platform, extra=""):
    return MINIMAL_TOML.format(motion=motion, frame=frame, platform=platform) + extra


# -- centre ------------------------------------------------------------------------------------

@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_centre_keyword_and_attribute(make):
    size = "diameter" if make is traj.circle else "side"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # neither spelling of the new name warns
        by_keyword = make(centre=(0.01, 0.3), **{size: 0.1}, duration=1.0, rate=20.0)
        by_position = make((0.01, 0.3), 0.1, duration=1.0, rate=20.0)
    np.testing.assert_array_equal(by_keyword.centre, [0.01, 0.3])
    np.testing.assert_array_equal(by_keyword.poses, by_position.poses)


@pytest.mark.parametrize("make", [traj.circle, traj.rhombus])
def test_center_is_not_a_keyword(make):
    size = "diameter" if make is traj.circle else "side"
    with pytest.raises(TypeError, match="center"):
        make(center=(0.01, 0.3), **{size: 0.1}, duration=1.0, rate=20.0)


def test_trajectory_center_attribute_is_deprecated():
    tr = traj.circle((0.01, 0.3), 0.1, duration=1.0, rate=20.0)
    with pytest.warns(DeprecationWarning, match=r"Trajectory.center is deprecated: use .centre"):
        old = tr.center
    assert old is tr.centre


def test_experiment_has_only_centre():
    pose = (0.0, 0.0, 0.30, 0.01, 0.0, 0.0)
    new = Experiment("spatial", "reflective", "circle", centre=pose)
    assert new.centre == pose and not hasattr(new, "center")
    with pytest.raises(TypeError, match="center"):
        Experiment("spatial", "reflective", "circle", center=pose)
    # The study's own rows use the field: the tilted run is centred at its tilted pose.
    tilted = [e for e in study.beyond_experiments() if e.centre is not None]
    assert tilted and all(len(e.centre) == 6 and e.centre[3] > 0 for e in tilted)


def test_trajectory_tensions_centre():
    robot = presets.seed_planar()
    centre = (0.01, 0.30)
    new = TrajectoryTensions(centre=centre, duration=1.0, rate=20.0)
    with pytest.raises(TypeError, match="center"):
        TrajectoryTensions(center=centre, duration=1.0, rate=20.0)
    np.testing.assert_array_equal(new.trajectory(robot).centre, centre)
    # The default centre is the robot's home.
    np.testing.assert_array_equal(TrajectoryTensions(duration=1.0, rate=20.0).trajectory(robot).centre, robot.home)
    assert pickle.loads(pickle.dumps(new)) == new


SPEC = """
[robot]
preset = "seed_planar"
[[parameters]]
name = "r"
target = "platform_pulleys.radius"
values = [0.0]
[[metrics]]
kind = "trajectory_tensions"
{key} = [0.01, 0.30]
duration = 1.0
rate = 20.0
"""


def test_spec_key_centre_and_no_center(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.format(key="centre"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (metric,) = load_spec(path).metrics
    assert metric.centre == (0.01, 0.30)
    path.write_text(SPEC.format(key="center"))
    with pytest.raises(TypeError, match="center"):
        load_spec(path)


def test_bad_centre_messages_say_centre():
    for bad in [(0.0, 0.0, 0.3), (0.0, math.nan), None]:
        with pytest.raises(cdpr.InvalidInputError, match=r"^centre: "):
            traj.circle(bad, 0.1)


# -- format_bench ------------------------------------------------------------------------------

def test_bench_table_has_one_name():
    rows = [bench.Row("seed_planar", "cable_lengths", np.array([1000.0, 2000.0]), np.array([3000.0, 4000.0]), None)]
    text = bench.format_bench(rows)
    assert text.splitlines()[2].split()[:2] == ["seed_planar", "cable_lengths"]
    assert not hasattr(bench, "format_table")
    # A long robot name widens its column: every line's call starts where the header's does.
    long = rows + [bench.Row("example_6dof_bounds_active", "tensions", rows[0].rust, rows[0].python, None)]
    lines = bench.format_bench(long).splitlines()
    assert len({line.index(word) for line, word in zip(lines[:1] + lines[2:], ["call", "cable_lengths", "tensions"])}) == 1
    # study.format_table is the study's table, and only that.
    assert study.format_table.__module__ == "cdpr.study"


# -- one quote style ---------------------------------------------------------------------------

@pytest.mark.parametrize("keyword, file_extra, message", [
    (dict(frame_pulleys=cdpr.FixedPulleys(0.02, "up")), '[frame_pulleys]\nkind = "fixed"\nradius = 0.02\nsense = "up"\n',
     "frame_pulleys.sense: expected 'cw' or 'ccw', got 'up'"),
    (dict(frame_pulleys=cdpr.FixedPulleys(0.02, ["cw", "up"])),
     '[frame_pulleys]\nkind = "fixed"\nradius = 0.02\nsense = ["cw", "up"]\n',
     "frame_pulleys.sense[1]: expected 'cw' or 'ccw', got 'up'"),
])
def test_keyword_and_file_paths_give_the_same_message(keyword, file_extra, message):
    motion, frame, platform = PLANAR
    with pytest.raises(cdpr.InvalidInputError) as by_keyword:
        cdpr.Robot(motion, frame, platform, **keyword)
    with pytest.raises(cdpr.InvalidInputError) as by_file:
        cdpr.Robot.from_toml(toml(motion, frame, platform, file_extra))
    assert str(by_keyword.value) == message
    assert str(by_file.value) == message


def test_file_messages_quote_like_python():
    frame3 = [[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, -1.0, 1.0]]
    platform3 = [[0.0, 0.0, 0.0]] * 3
    cases = [
        (toml("2R", *PLANAR[1:]), "motion: expected one of '2T', '1R2T', '3T', '1R3T', '3R3T', got '2R'"),
        (toml("3T", frame3, platform3, "inertia = 1.0\n"), "motion is '3T'"),
        (toml(*PLANAR, '[frame_pulleys]\nkind = "fixed"\nradius = 0.02\n'), "a sense, 'cw' or 'ccw'"),
        (toml(*PLANAR, 'tension_limits = [0, "lots"]\n'), "'inf'"),
    ]
    for text, part in cases:
        with pytest.raises(cdpr.InvalidInputError) as info:
            cdpr.Robot.from_toml(text)
        assert part in str(info.value)
        assert '"' not in str(info.value)
    with pytest.raises(cdpr.InvalidInputError) as info:
        cdpr.Robot("2R", *PLANAR[1:])  # the keyword path says the same
    assert str(info.value) == cases[0][1]


# -- the error hierarchy -----------------------------------------------------------------------

def elastic_planar():
    return cdpr.cables.with_cables(presets.seed_planar("reflective"), 2000.0)


@pytest.mark.parametrize("call, pattern", [
    (lambda: cdpr.Cables(axial_stiffness=-1.0), "axial_stiffness: must be > 0"),
    (lambda: cdpr.Cables(linear_mass=math.nan), "linear_mass: must be finite"),
    (lambda: cdpr.Cables(diameter=-0.001), "diameter: must be finite"),
    (lambda: cdpr.Cables(axial_stiffness=[[1.0, 2.0]]), "axial_stiffness: expected a number or a 1-D array"),
    (lambda: cdpr.Robot(*PLANAR, cables=cdpr.Cables([1.0, 2.0, 3.0])),
     r"cables.axial_stiffness: expected one value per cable \(2\), got 3"),
    (lambda: cdpr.Robot(*PLANAR, cables="steel"), "cables: expected a cdpr.Cables or None"),
    (lambda: elastic_planar().unstrained_lengths(elastic_planar().home, cable="rubber"),
     "cable: expected 'rigid', 'elastic' or 'sagging', got 'rubber'"),
    (lambda: elastic_planar().equilibrium([1.0, 1.0], cable="elastic", tol=0.0), "tol: must be finite and > 0"),
    (lambda: elastic_planar().equilibrium([1.0, 1.0], cable="elastic", max_iterations=0),
     "max_iterations: must be ≥ 1"),
])
def test_cable_errors_are_cdpr_errors(call, pattern):
    with pytest.raises(cdpr.InvalidInputError, match=pattern) as info:
        call()
    assert isinstance(info.value, cdpr.CdprError) and isinstance(info.value, ValueError)


def test_python_cable_errors_are_cdpr_errors():
    robot = elastic_planar()
    planar_trajectory = traj.circle(robot.home, 0.1, duration=1.0, rate=10.0)
    spatial_trajectory = traj.circle(presets.seed_spatial().home, 0.1, duration=1.0, rate=10.0)
    calls = [
        (lambda: study.tracking_error(robot, spatial_trajectory, cable="elastic"), "trajectory: made for motion"),
        (lambda: cdpr.cables._tracking_error(robot, planar_trajectory, cable="rigid"), "cable: expected 'elastic' or"),
        (lambda: study.tracking_error(presets.seed_planar(), planar_trajectory, cable="elastic"),
         "the robot has rigid cables"),
        (lambda: cdpr.cables.fit_axial_stiffness("planar", "circle", 1.0, measure="size"), "measure: expected"),
    ]
    for call, pattern in calls:
        with pytest.raises(cdpr.InvalidInputError, match=pattern) as info:
            call()
        assert isinstance(info.value, ValueError)


# -- the drawing helpers that plot.py and html.py share (cdpr._scene) -----------------------------------------

@pytest.mark.parametrize("side", [1.0, -1.0])
def test_swivel_circles_pass_through_the_anchor_in_the_cable_plane(side):
    from cdpr._scene import box_edges as _box, swivel_circles as _swivel_circles

    rng = np.random.default_rng(3)
    anchors, towards, axes = rng.normal(size=(5, 3)), rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    towards[4] = anchors[4] + 2.0 * axes[4]  # the cable along the axis: no circle
    radius = rng.uniform(0.01, 0.1, 5)
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    circles = _swivel_circles(anchors, towards, axes, radius, side, t)
    assert [c is None for c in circles] == [False] * 4 + [True]
    for k in range(4):
        c = circles[k]
        centre = c[:, :-1].mean(axis=1)  # 72 equally spaced points (the last repeats the first)
        np.testing.assert_allclose(np.linalg.norm(c - centre[:, None], axis=0), radius[k], rtol=1e-12)
        # The anchor is on the circle, and the circle's plane holds the axis and the cable.
        assert np.min(np.linalg.norm(c - anchors[k][:, None], axis=0)) < 1e-12
        normal = np.cross(c[:, 1] - centre, c[:, 20] - centre)
        for direction in (axes[k], towards[k] - anchors[k]):
            assert abs(np.dot(normal, direction)) < 1e-12 * np.linalg.norm(normal) * np.linalg.norm(direction)
        # The centre lies on the side of the cable (+1) or away from it (−1).
        assert side * np.dot(centre - anchors[k], towards[k] - anchors[k]) > 0
    corners, edges = _box(np.zeros(3), np.array([1.0, 2.0, 3.0]))
    assert len(edges) == 12
    lengths = sorted(float(np.linalg.norm(corners[i] - corners[j])) for i, j in edges)
    assert lengths == [1.0] * 4 + [2.0] * 4 + [3.0] * 4
