"""Cable–cable interference of a batch: the core's ``interference_free`` (all cores) against a
vectorised NumPy reference on the same spans."""

from __future__ import annotations

import time

import numpy as np

from .. import _core, presets


def numpy_min_span_distance(frame: np.ndarray, platform: np.ndarray, radii_sum: np.ndarray) -> np.ndarray:
    """Vectorised NumPy reference of the cable–cable check, for benchmarks: the smallest
    (distance − allowed) over all cable pairs, per pose. ``frame``/``platform``: (N, n, 3)
    span end points; ``radii_sum``: (n, n) allowed distances. The same closed-form clamped
    segment distance as the core, written over arrays."""
    n = frame.shape[1]
    i, j = np.triu_indices(n, 1)
    p1, q1, p2, q2 = frame[:, i], platform[:, i], frame[:, j], platform[:, j]
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...k,...k", d1, d1)
    e = np.einsum("...k,...k", d2, d2)
    f = np.einsum("...k,...k", d2, r)
    c = np.einsum("...k,...k", d1, r)
    b = np.einsum("...k,...k", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 0, np.clip((b * f - c * e) / denom, 0, 1), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
        t = np.clip(t, 0, 1)
    gap = r + d1 * s[..., None] - d2 * t[..., None]
    d = np.sqrt(np.einsum("...k,...k", gap, gap))
    return (d - radii_sum[i, j]).min(axis=1)


def bench_poses(robot, count: int, seed: int = 0) -> np.ndarray:
    """(count, dof) poses about the robot's home: ±0.3 of the frame's half-size in position,
    ±0.3 rad in each rotation, the same for every run of a seed."""
    rng = np.random.default_rng(seed)
    home = np.zeros(robot.dof) if robot.home is None else np.asarray(robot.home)
    d = 2 if robot.is_planar else 3
    half = 0.5 * (robot.frame_anchors.max(axis=0) - robot.frame_anchors.min(axis=0))
    poses = np.tile(home, (count, 1))
    poses[:, :d] += rng.uniform(-0.3, 0.3, (count, d)) * half
    poses[:, d:] += rng.uniform(-0.3, 0.3, (count, robot.dof - d))
    return poses


def numpy_spans(robot, poses: np.ndarray):
    """Point-model span end points (N, n, 3) of spatial poses, in NumPy (the core's rotation)."""
    motion = _core.Motion(robot.motion)
    frame = np.broadcast_to(robot.frame_anchors, (len(poses), *robot.frame_anchors.shape))
    rot = np.stack([motion.rotation(q) for q in poses]) if robot.dof > 3 else None
    b = robot.platform_anchors
    platform = poses[:, None, :3] + (b @ rot.transpose(0, 2, 1) if rot is not None else b)
    return frame, platform


def batch_bench(robot=None, count: int = 1_000_000, numpy_count: int = 100_000, repeats: int = 3):
    """Cable–cable interference of a batch, side by side: the core's ``interference_free``
    (all cores) and :func:`numpy_min_span_distance` (vectorised NumPy, spans given: the NumPy
    side does not even pay for its kinematics). Returns poses/s of each and their ratio, and
    checks that both give the same answer."""
    robot = presets.example_6dof() if robot is None else robot
    poses = bench_poses(robot, count)
    robot.interference_free(poses[:1000])
    rust = min(_timed(lambda: robot.interference_free(poses), time.perf_counter) for _ in range(repeats))
    small = poses[:numpy_count]
    frame, platform = numpy_spans(robot, small)
    cables = robot.cables
    diameter = np.zeros(robot.n_cables) if cables is None else np.broadcast_to(cables.diameter, (robot.n_cables,))
    allowed = (diameter[:, None] + diameter[None, :]) / 2
    numpy_time = min(_timed(lambda: numpy_min_span_distance(frame, platform, allowed), time.perf_counter)
                     for _ in range(repeats))
    free_numpy = numpy_min_span_distance(frame, platform, allowed) >= 0
    agree = bool(np.array_equal(free_numpy, robot.interference_free(small)))
    return {"robot": robot.name or robot.motion, "cables": robot.n_cables, "rust_poses_per_s": count / rust,
            "numpy_poses_per_s": numpy_count / numpy_time, "ratio": (count / rust) / (numpy_count / numpy_time),
            "agree": agree, "free_fraction": float(free_numpy.mean())}


def _timed(call, clock) -> float:
    t0 = clock()
    call()
    return clock() - t0
