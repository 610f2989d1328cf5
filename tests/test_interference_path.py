"""The continuous (path) interference check, `path_interference(path)`:
cable–platform contacts planted between two samples (point and pulley models), random robots
and paths against dense sampling with the per-pose check, and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cdpr

TOLERANCE = 1e-9  # the core's contact tolerance (m)
PATH = np.array([[-0.15, 1.0, 0.0], [1.0, -0.15, 0.0]])
AXIS = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)


def corner_robot(pulley_radius=None):
    """3T, body [−0.1, 0.1]³; cable 0 from the frame origin to the body's vertical edge
    (0.1, 0.1, 0): with a' = −p (the frame anchor in the platform frame) it runs through the
    body exactly when a'_x < 0.1 and a'_y < 0.1. Along PATH, a'(t) = (0.15 − 1.15 t, −1 + 1.15 t)."""
    frame = [[0, 0, 0], [-1, -1, 5], [1, -1, 5], [0, 1, 5]]
    platform = [[0.1, 0.1, 0], [-0.05, -0.05, 0.1], [0.05, -0.05, 0.1], [0, 0.05, 0.1]]
    pulleys = None
    if pulley_radius is not None:
        pulleys = cdpr.SwivelPulleys([pulley_radius, 0.02, 0.02, 0.02], [AXIS, [0, 0, -1], [0, 0, -1], [0, 0, -1]])
    return cdpr.Robot("3T", frame, platform, frame_pulleys=pulleys, platform_body=cdpr.Box([0.2, 0.2, 0.2]))


def lerp(path, s):
    """The pose of path parameter s: sample ⌊s⌋ itself at an integer s, else the interpolation
    (the core's arithmetic, so the reported parameter names the evaluated pose)."""
    k = int(math.floor(s))
    if s == k:
        return np.asarray(path[k], float)
    return path[k] + (s - k) * (path[k + 1] - path[k])


def cone_entry(robot, model):
    """Where cable 0's frame exit, in the platform frame, crosses x = 0.1 (bisection on the
    inverse kinematics' exit points, not on the interference check)."""
    def x(t):
        q = lerp(PATH, t)
        return robot.inverse_kinematics(q, model=model).frame_exits[0][0] - q[0] - 0.1

    lo, hi = 0.0, 0.5
    assert x(lo) > 0 > x(hi)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if x(mid) > 0 else (lo, mid)
    return hi


@pytest.mark.parametrize("model, radius", [("point", None), ("pulley", 0.05)])
def test_a_cable_sweeping_through_the_platform_between_samples_is_found(model, radius):
    robot = corner_robot(radius)
    assert robot.interference_free(PATH, model=model).all()  # the samples miss it
    res = robot.path_interference(PATH, model=model, times=[0.0, 3.0])
    assert not res.free and res.evaluations > 2
    entry = cone_entry(robot, model)
    # Point model: exact anchor, entry at 0.05/1.15. Pulley model: the exit point's ~1e-16 m
    # rounding against the 1e-9 m inside-length criterion moves the decision by ~1e-7 in t.
    early = 1e-12 if model == "point" else 1e-6
    assert entry - early <= res.parameter <= entry + 1e-9
    assert res.time == pytest.approx(3.0 * res.parameter)
    there = robot.interference(lerp(PATH, res.parameter), model=model)
    assert not there.free and there.platform.tolist() == [0]
    before = np.array([lerp(PATH, s) for s in np.linspace(0, res.parameter, 2000, endpoint=False)])
    assert robot.interference_free(before, model=model).all()
    if model == "point":
        assert res.parameter == pytest.approx(0.05 / 1.15, abs=1e-9)
    else:
        # The pulley's exit point leaves the anchor–platform line: another contact parameter.
        assert abs(res.parameter - 0.05 / 1.15) > 1e-3


def test_the_seeds_pulley_robots_take_the_pulley_model():
    for design in ("conventional", "reflective"):
        robot = cdpr.presets.seed_spatial(design)
        assert robot.has_pulleys
        path = np.array([robot.home, robot.home + [0.05, 0.02, 0.03, 0.2]])
        for model in ("point", "pulley"):
            res = robot.path_interference(path, model=model)
            # Free along the path implies free at its samples.
            assert not res.free or robot.interference_free(path, model=model).all()


def test_turning_platform_swivel_axes_are_refused_with_the_reason():
    frame = [[-2, -2, 2], [2, -2, 2], [2, 2, 2], [-2, 2, 2], [1, 0.5, -2], [0, 3, 0.5]]
    platform = [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0], [0, 0, -0.1], [0, 0.1, 0]]
    robot = cdpr.Robot("3R3T", frame, platform, frame_pulleys=cdpr.SwivelPulleys(0.03, [0, 0, -1]),
                       platform_pulleys=cdpr.SwivelPulleys(0.02, [0, 0, -1]))
    tilted = np.array([np.zeros(6), [0, 0, 0, 0.1, 0, 0]])
    with pytest.raises(ValueError, match=r"cable \d+'s platform swivel axis is not held parallel.*samples 0 and 1"):
        robot.path_interference(tilted, model="pulley")
    assert robot.path_interference(tilted, model="point").free in (True, False)
    moved = np.array([np.zeros(6), [0.1, 0.1, 0.1, 0, 0, 0]])
    robot.path_interference(moved, model="pulley")


def test_hostile_paths_are_clear_errors():
    robot = corner_robot(0.05)
    for model in ("point", "pulley"):
        with pytest.raises(ValueError, match="sample 1 has a NaN or inf"):
            robot.path_interference(np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]), model=model)
        with pytest.raises(ValueError, match="step from sample 0 to 1 overflows"):
            robot.path_interference(np.array([[0.0, 0.0, 0.0], [1e300, -1e300, 1e300]]), model=model)
        with pytest.raises(ValueError):
            robot.path_interference(np.zeros((2, 4)), model=model)


# --- Random robots and paths against dense sampling -------------------------------------------

def random_robot(rng, pulleys):
    motion = ["3T", "1R3T", "3R3T"][rng.integers(3)]
    dof = {"3T": 3, "1R3T": 4, "3R3T": 6}[motion]
    n = dof + 1 + int(rng.integers(3))
    half = rng.uniform(0.05, 0.2, 3)
    platform = rng.choice([-1.0, 1.0], (n, 3)) * half
    frame = np.column_stack([rng.uniform(-2, 2, (n, 2)), rng.choice([-1.0, 1.0], n) * rng.uniform(1, 2, n)])
    kw = {}
    if pulleys:
        axes = np.column_stack([np.zeros((n, 2)), -np.sign(frame[:, 2])])
        kw["frame_pulleys"] = cdpr.SwivelPulleys(rng.uniform(0.01, 0.08, n), axes)
    return cdpr.Robot(motion, frame, platform, platform_body=cdpr.Box(2 * half),
                      cables=cdpr.Cables(diameter=rng.uniform(0, 0.01, n)), **kw)


def random_path(rng, robot):
    coordinates = {"3T": [0, 1, 2], "1R3T": [0, 1, 2, 5], "3R3T": list(range(6))}[str(robot.motion)]
    dof = len(coordinates)
    rotations = np.array([i >= 3 for i in coordinates])
    return np.where(rotations, rng.uniform(-0.6, 0.6, (3, dof)), rng.uniform(-0.5, 0.5, (3, dof)))


NEAR_MISS = 1e-3  # m: below this clearance the advancement may hit its step limit (its error)


def dense_first_contact(robot, path, model, per_step=2000):
    """The first of 2000 samples a step whose clearance is ≤ the contact tolerance (NaN when the
    cable geometry is undefined before it, None when there is none) and the least clearance
    before it."""
    s = np.linspace(0, len(path) - 1, per_step * (len(path) - 1) + 1)
    k = np.minimum(np.floor(s).astype(int), len(path) - 2)
    poses = path[k] + (s - k)[:, None] * (path[k + 1] - path[k])
    c = robot.clearance(poses, model=model)
    hit = np.flatnonzero(~(c > TOLERANCE))
    if hit.size == 0:
        return None, c.min()
    least = c[:hit[0]].min() if hit[0] else math.inf
    return (math.nan if math.isnan(c[hit[0]]) else s[hit[0]]), least


OUTCOMES = set()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), pulleys=st.booleans())
def test_the_continuous_check_never_misses_a_densely_sampled_contact(seed, pulleys):
    rng = np.random.default_rng(seed)
    robot = random_robot(rng, pulleys)
    path = random_path(rng, robot)
    for model in ("point", "pulley"):
        dense, least = dense_first_contact(robot, path, model)
        if dense is not None and math.isnan(dense):
            continue
        try:
            res = robot.path_interference(path, model=model)
        except ValueError as e:
            # The documented worst case: the step limit, only on a contact or a near miss.
            assert "no decision within" in str(e) and (dense is not None or least < NEAR_MISS), (e, least)
            continue
        if res.free:
            assert dense is None, f"reported free, densely sampled contact at {dense}"
            OUTCOMES.add((model, "free"))
            continue
        if dense is not None:
            assert res.parameter <= dense + 1e-6
        there = robot.interference(lerp(path, res.parameter), model=model)
        assert there.clearance <= TOLERANCE
        OUTCOMES.add((model, "body" if there.platform.size else "contact"))


def test_the_random_paths_were_not_vacuous():
    # Runs after the property test (file order): free paths, contacts and contacts through the
    # body all occurred, with both models.
    if not OUTCOMES:
        test_the_continuous_check_never_misses_a_densely_sampled_contact()
    for model in ("point", "pulley"):
        for outcome in ("free", "body"):
            assert (model, outcome) in OUTCOMES, OUTCOMES


def test_path_interference_reads_like_python():
    robot = corner_robot(None)
    hit = robot.path_interference(PATH, times=[0.0, 3.0])
    assert repr(hit) == (f"PathInterference(free=False, parameter={hit.parameter!r}, time={hit.time!r}, "
                         f"evaluations={hit.evaluations!r})")
    untimed = robot.path_interference(PATH)
    assert untimed.time is None and "time=None" in repr(untimed) and "Some(" not in repr(untimed)
    clear = robot.path_interference([PATH[0], PATH[0]])
    assert repr(clear) == f"PathInterference(free=True, parameter=None, time=None, evaluations={clear.evaluations})"
