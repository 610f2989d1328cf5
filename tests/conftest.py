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


def n_cables_for(motion: str, extra: int) -> int:
    return DOF[motion] + extra + (0 if POSITION_DIMS[motion] == 2 else 1)


def random_pose(motion: str, rng) -> np.ndarray:
    dims = POSITION_DIMS[motion]
    return np.r_[rng.uniform(-0.2, 0.2, dims), rng.uniform(-0.3, 0.3, DOF[motion] - dims)]


@pytest.fixture(params=MOTIONS)
def motion(request):
    return request.param
