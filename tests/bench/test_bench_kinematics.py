"""Benchmarks of the per-pose kinematics and of a parallel batch (pytest-benchmark).

The normal run executes each benchmark once, untimed (pyproject adds
``--benchmark-disable``), so that its reference check runs. Time them with
``python -m pytest tests/bench --benchmark-enable``. Every benchmark also checks its result
against an independent value computed here.
"""

import math

import numpy as np
import pytest

from cdpr import presets

R = presets.PULLEY_RADIUS
MODELS = ("point", "pulley")
ROBOTS = [(kind, design) for kind in ("planar", "spatial") for design in presets.DESIGNS]
POSE = {"planar": np.array([0.043, 0.271]), "spatial": np.array([0.031, -0.024, 0.322, 0.12])}


def make(kind, design):
    return presets.seed_planar(design) if kind == "planar" else presets.seed_spatial(design)


def platform_points(robot, q):
    if robot.is_planar:
        return q[:2] + robot.platform_anchors
    c, s = math.cos(q[3]), math.sin(q[3])
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return q[:3] + robot.platform_anchors @ rz.T


def ref_fixed_length(c, r, sense, e):
    """Planar pulley: r·wrap (from the top point) + free length, by hand."""
    w = e - c
    d = math.hypot(*w)
    beta, gamma = math.atan2(w[1], w[0]), math.acos(r / d)
    if sense == "cw":
        wrap = (math.pi / 2 - (beta + gamma)) % (2 * math.pi)
    else:
        wrap = ((beta - gamma) - math.pi / 2) % (2 * math.pi)
    return r * wrap + math.sqrt(d * d - r * r)


def ref_swivel_length(a, r, e):
    """Swivel pulley, axis +z: r·(π − m) + free length in the pulley's plane, by hand."""
    w = e - a
    u_hat = np.array([w[0], w[1], 0.0]) / math.hypot(w[0], w[1])
    x, z = (e - a - r * u_hat) @ u_hat, w[2]
    d = math.hypot(x, z)
    m = math.atan2(z, x) + math.acos(r / d)
    m = (m + math.pi) % (2 * math.pi) - math.pi
    return r * (math.pi - m) + math.sqrt(d * d - r * r)


def reference_lengths(robot, design, q, model):
    e = platform_points(robot, q)
    point = np.linalg.norm(robot.frame_anchors - e, axis=1)
    if model == "point":
        return point
    if design == "reflective":  # the seed's equivalence: a constant r·π (planar) or 2π·r (spatial)
        return point + (math.pi * R if robot.is_planar else 2 * math.pi * R)
    if robot.is_planar:
        senses = robot.frame_pulleys.sense
        return np.array([ref_fixed_length(a, R, s, p) for a, s, p in zip(robot.frame_anchors, senses, e)])
    return np.array([ref_swivel_length(a, R, p) for a, p in zip(robot.frame_anchors, e)])


@pytest.fixture(params=[(kind, design, model) for kind, design in ROBOTS for model in MODELS], ids="-".join)
def case(request):
    """(kind, design, model, robot): each seed robot with each cable model."""
    kind, design, model = request.param
    return kind, design, model, make(kind, design)


def fd_structure(robot, q, model, h=1e-6):
    rows = []
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = h
        rows.append(-(robot.cable_lengths(q + dq, model=model) - robot.cable_lengths(q - dq, model=model)) / (2 * h))
    return np.array(rows)


def test_bench_cable_lengths(benchmark, case):
    kind, design, model, robot = case
    q = POSE[kind]
    lengths = benchmark(robot.cable_lengths, q, model=model)
    np.testing.assert_allclose(lengths, reference_lengths(robot, design, q, model), rtol=0, atol=1e-12)


def test_bench_structure_matrix(benchmark, case):
    kind, design, model, robot = case
    q = POSE[kind]
    a = benchmark(robot.structure_matrix, q, model=model)
    assert a.shape == (robot.dof, robot.n_cables)
    np.testing.assert_allclose(a, fd_structure(robot, q, model), rtol=0, atol=1e-8)


def test_bench_forward_kinematics_warm_start(benchmark, case):
    kind, design, model, robot = case
    q = POSE[kind]
    lengths = robot.cable_lengths(q, model=model)
    guess = q + 0.001  # warm start: the previous control cycle's pose, 1 mm / 1 mrad away
    fk = benchmark(robot.forward_kinematics, lengths, model=model, guess=guess)
    assert fk.converged and fk.residual < 1e-11
    np.testing.assert_allclose(fk.pose, q, rtol=0, atol=1e-9)


def test_bench_batch_of_10000_cable_lengths(benchmark, case):
    kind, design, model, robot = case
    rng = np.random.default_rng(0)
    n = 10_000
    if kind == "planar":
        poses = np.c_[rng.uniform(-0.15, 0.15, n), rng.uniform(0.10, 0.45, n)]
    else:
        poses = np.c_[rng.uniform(-0.12, 0.12, (n, 2)), rng.uniform(0.15, 0.45, n), rng.uniform(-0.3, 0.3, n)]
    lengths = benchmark(robot.cable_lengths, poses, model=model)
    assert lengths.shape == (n, robot.n_cables)
    for k in range(0, n, 997):
        np.testing.assert_allclose(lengths[k], reference_lengths(robot, design, poses[k], model), rtol=0, atol=1e-12)
    if model == "point":  # the whole batch, vectorised
        if kind == "planar":
            e = poses[:, None, :] + robot.platform_anchors
        else:
            c, s = np.cos(poses[:, 3]), np.sin(poses[:, 3])
            b = robot.platform_anchors
            e = np.stack([c[:, None] * b[:, 0] - s[:, None] * b[:, 1], s[:, None] * b[:, 0] + c[:, None] * b[:, 1],
                          np.broadcast_to(b[:, 2], (n, len(b)))], axis=-1) + poses[:, None, :3]
        np.testing.assert_allclose(lengths, np.linalg.norm(robot.frame_anchors - e, axis=-1), rtol=0, atol=1e-13)
