"""Robot files (TOML/JSON/dict), equality, pickling and robots across process boundaries."""

import copy
import json
import math
import multiprocessing
import pathlib
import pickle

import numpy as np
import pytest

import cdpr
from cdpr import presets

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
PRESETS = {
    "seed_planar_conventional": lambda: presets.seed_planar("conventional"),
    "seed_planar_reflective": lambda: presets.seed_planar("reflective"),
    "seed_spatial_conventional": lambda: presets.seed_spatial("conventional"),
    "seed_spatial_reflective": lambda: presets.seed_spatial("reflective"),
    "example_6dof": presets.example_6dof,
}


def all_robots():
    robots = [make() for make in PRESETS.values()]
    robots.append(presets.seed_spatial("reflective", platform_radius=0.025, motion="3R3T"))
    robots += [cdpr.Robot.from_file(EXAMPLES / name) for name in ("planar_1r2t.toml", "suspended_3t.toml")]
    robots.append(cdpr.Robot("2T", [(-1.0, 1.0), (1.0, 1.0)], [(0.0, 0.0), (0.0, 0.0)]))  # inf t_max
    return robots


#: Obstacle files of the interference example, not robot files (tests/examples.rs reads them).
OBSTACLE_FILES = {"room.toml"}


@pytest.mark.parametrize("path", [p for p in sorted(EXAMPLES.glob("*.toml")) + sorted(EXAMPLES.glob("*.json"))
                                  if p.name not in OBSTACLE_FILES], ids=lambda p: p.name)
def test_every_example_loads(path):
    if "sweep" in path.name:
        pytest.skip("a sweep spec, not a robot file")
    robot = cdpr.Robot.from_file(path)
    assert np.all(np.isfinite(robot.cable_lengths(robot.home)))
    stem = path.stem
    if stem in PRESETS:
        assert robot == PRESETS[stem]()
        assert robot.name == stem


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_files_round_trip_exactly(tmp_path, suffix):
    for k, robot in enumerate(all_robots()):
        path = tmp_path / f"robot{k}{suffix}"
        robot.to_file(path)
        again = cdpr.Robot.from_file(path)
        assert again == robot
        assert again.to_json() == robot.to_json()
        np.testing.assert_array_equal(again.tension_limits[1], robot.tension_limits[1])


def test_dicts_round_trip_and_accept_numpy():
    for robot in all_robots():
        d = robot.to_dict()
        json.dumps(d)  # plain Python values
        assert cdpr.Robot.from_dict(d) == robot
    d = presets.seed_spatial().to_dict()
    d["frame_anchors"] = np.array(d["frame_anchors"])
    d["mass"] = np.float64(d["mass"])
    assert cdpr.Robot.from_dict(d) == presets.seed_spatial()
    assert presets.example_6dof().to_dict()["tension_limits"][1] == [3000.0] * 8
    unbounded = cdpr.Robot("2T", [(-1.0, 1.0), (1.0, 1.0)], [(0.0, 0.0), (0.0, 0.0)]).to_dict()
    assert unbounded["tension_limits"][1] == [math.inf, math.inf]


def test_keyword_robot_equals_its_file():
    robot = presets.seed_spatial()
    d = robot.to_dict()
    same = cdpr.Robot(
        d["motion"], d["frame_anchors"], d["platform_anchors"],
        frame_pulleys=cdpr.SwivelPulleys(d["frame_pulleys"]["radius"], d["frame_pulleys"]["axis"]),
        mass=d["mass"], inertia=d["inertia"], centre_of_mass=d["centre_of_mass"],
        tension_limits=tuple(d["tension_limits"]), winch_radius=d["winch_radius"], home=d["home"],
        name=d["name"],
    )
    assert same == robot
    assert same != presets.seed_spatial("reflective")
    assert robot != "seed_spatial"


BAD = [
    ("motion = \"2T\"\n", "format: missing key"),
    ("format = 1\nmotion = \"2T\"\nframe_anchors = [[0.0, 1.0], [1.0, 1.0]]\nplatform_anchors = [[0.0, 0.0], [0.0, 0.0]]\ncolour = 3\n",
     "colour: unknown key"),
    ("format = 1\nmotion = \"2T\"\nframe_anchors = [[0.0, 1.0], [1.0]]\nplatform_anchors = [[0.0, 0.0], [0.0, 0.0]]\n",
     r"frame_anchors\[1\]: expected 2 numbers, got 1"),
    ("format = 1\nmotion = \"2T\"\nframe_anchors = [[0.0, 1.0], [1.0, 1.0]]\nplatform_anchors = [[0.0, 0.0], [0.0, 0.0]]\n"
     "[frame_pulleys]\nkind = \"fixed\"\nradius = [0.03, -0.01]\nsense = \"cw\"\n",
     r"frame_pulleys.radius\[1\]: must be finite and > 0"),
    ("format = 1\nmotion = \"2T\"\nframe_anchors = [[0.0, 1.0], [1.0, 1.0]]\nplatform_anchors = [[0.0, 0.0], [0.0, 0.0]]\nmass = nan\n",
     "mass: must be finite and > 0"),
    ("format = 1\nmotion = \"2T\"\nframe_anchors = [[0.0, 1.0], [1.0, 1.0]]\nplatform_anchors = [[0.0, 0.0], [0.0, 0.0]]\nmass = \"heavy\"\n",
     "mass: wrong type"),
]


@pytest.mark.parametrize("text, pattern", BAD)
def test_bad_files_name_the_file_and_field(tmp_path, text, pattern):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=pattern) as info:
        cdpr.Robot.from_file(path)
    message = str(info.value)
    assert "bad.toml" in message and "\n" not in message


def test_bad_paths_and_extensions(tmp_path):
    # conventions.md: a missing file is Python's own FileNotFoundError, naming the file.
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        cdpr.Robot.from_file(tmp_path / "missing.toml")
    (tmp_path / "robot.yaml").write_text("x")
    with pytest.raises(ValueError, match="robot.yaml"):
        cdpr.Robot.from_file(tmp_path / "robot.yaml")


def test_pickle_deepcopy_and_repr():
    for robot in all_robots():
        again = pickle.loads(pickle.dumps(robot))
        assert again == robot and again is not robot
        pose = robot.home if robot.home is not None else np.full(robot.dof, 0.1)
        np.testing.assert_array_equal(again.cable_lengths(pose), robot.cable_lengths(pose))
        assert copy.deepcopy(robot) is robot  # immutable
    assert repr(presets.seed_spatial("reflective"))== ("Robot(name='seed_spatial_reflective', motion='1R3T', n_cables=8, "
                                                            "frame and platform pulleys)")
    for pulleys in (cdpr.FixedPulleys(0.03, ("cw", "ccw")), cdpr.SwivelPulleys([0.03, 0.02], [[0, 0, 1], [0, 0, -1]]),
                    cdpr.FixedPulleys([0.03, 0.04], "cw", end_angle=0.5)):
        again = pickle.loads(pickle.dumps(pulleys))
        assert again == pulleys and copy.deepcopy(pulleys) == pulleys
        assert eval(repr(pulleys), {"FixedPulleys": cdpr.FixedPulleys, "SwivelPulleys": cdpr.SwivelPulleys}) == pulleys
    assert cdpr.FixedPulleys(0.03, "cw") != cdpr.FixedPulleys(0.03, "ccw")


def _lengths_in_child(robot_and_poses):
    robot, poses = robot_and_poses
    return robot.cable_lengths(poses, model="pulley"), robot.forward_kinematics(robot.cable_lengths(poses)).pose


def test_robots_cross_process_boundaries():
    jobs = []
    for robot in (presets.seed_planar("reflective"), presets.seed_spatial("conventional"), presets.example_6dof()):
        poses = robot.home + np.random.default_rng(1).normal(0.0, 0.01, (20, robot.dof))
        jobs.append((robot, poses))
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.map(_lengths_in_child, jobs)
    for (robot, poses), (lengths, fk) in zip(jobs, results):
        np.testing.assert_array_equal(lengths, robot.cable_lengths(poses, model="pulley"))
        np.testing.assert_array_equal(fk, robot.forward_kinematics(robot.cable_lengths(poses)).pose)


def test_centre_of_mass_moves_the_static_wrench():
    base = presets.seed_spatial(motion="3R3T").to_dict()
    base["centre_of_mass"] = [0.01, 0.0, -0.02]
    robot = cdpr.Robot.from_dict(base)
    np.testing.assert_array_equal(robot.centre_of_mass, [0.01, 0.0, -0.02])
    q = np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.7])
    w = robot.inverse_dynamics(q)
    m, g = robot.mass, robot.gravity
    c, s = math.cos(0.7), math.sin(0.7)
    rc = np.array([c * 0.01, s * 0.01, -0.02])
    # Hand case: the cables hold m·g up and cancel gravity's moment (R c) × (0, 0, −m g).
    np.testing.assert_allclose(w[:3], [0.0, 0.0, m * g], atol=1e-12)
    np.testing.assert_allclose(w[3:], -np.cross(rc, [0.0, 0.0, -m * g]), atol=1e-12)
