import json
import math
import os

import numpy as np
import pytest
from hypothesis import settings

import cdpr

# CI replays the same examples every run; locally hypothesis explores new ones.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

# The core's motion table: names, position coordinates and degrees of freedom.
MOTIONS = cdpr.MOTIONS
POSITION_DIMS = {m.name: m.position_dim for m in cdpr.Motion.all()}
DOF = {m.name: m.dof for m in cdpr.Motion.all()}


def make_robot(motion: str, n: int, seed: int = 0, **kwargs) -> cdpr.Robot:
    """Frame anchors round a 1 m circle/box, platform anchors on a 0.1 m one, turned
    against the frame (similar polygons would be an architecture singularity)."""
    rng = np.random.default_rng(seed)
    angles = 2 * math.pi * (np.arange(n) + rng.uniform(-0.2, 0.2, n)) / n
    platform_angles = angles + rng.uniform(0.3, 0.9, n)
    if POSITION_DIMS[motion] == 2:
        frame = np.c_[np.cos(angles), np.sin(angles)]
        platform = 0.1 * np.c_[np.cos(platform_angles), np.sin(platform_angles)]
    else:
        z = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * rng.uniform(0.6, 1.0, n)
        frame = np.c_[np.cos(angles), np.sin(angles), z]
        platform = np.c_[0.1 * np.cos(platform_angles), 0.1 * np.sin(platform_angles), 0.05 * np.sign(z)]
    return cdpr.Robot(motion, frame, platform, **kwargs)


def geometry_failures():
    """Lengths of poses across the left frame pulley of the planar preset (centre (-0.283, 0.6),
    radius 30 mm; test_study's failing region): per pose, FK's outcome or its error."""
    robot = cdpr.presets.seed_planar()
    xs, ys = np.meshgrid(np.linspace(-0.30, -0.10, 6), np.linspace(0.30, 0.62, 9), indexing="ij")
    desired = np.c_[xs.ravel(), ys.ravel()]
    # A point-model controller's commands, solved with the pulley model, started at q_d (the
    # error map's FK).
    home = robot.home
    lengths = robot.cable_lengths(desired) + robot.cable_lengths(home, model="pulley") - robot.cable_lengths(home)
    single = []
    for q, l in zip(desired, lengths):
        try:
            single.append(robot.forward_kinematics(l, model="pulley", guess=q))
        except (cdpr.GeometryError, cdpr.ConvergenceError) as e:
            single.append(e)
    return robot, desired, lengths, single


def n_cables_for(motion: str, extra: int) -> int:
    return DOF[motion] + extra + (0 if POSITION_DIMS[motion] == 2 else 1)


def random_pose(motion: str, rng) -> np.ndarray:
    dims = POSITION_DIMS[motion]
    return np.r_[rng.uniform(-0.2, 0.2, dims), rng.uniform(-0.3, 0.3, DOF[motion] - dims)]


@pytest.fixture(params=MOTIONS)
def motion(request):
    return request.param


def cli(capsys, *args):
    """Runs `cdpr ARGS...` in this process: (exit code, stdout, stderr)."""
    from cdpr.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_json(out):
    """The one JSON object printed on one line."""
    assert out.count("\n") == 1, out
    return json.loads(out)
