"""Interference checks against an independent NumPy reference (conventions.md, "Interference").

Reference: the segment distance from the critical point of the quadratic plus the four
end-point cases; Cyrus–Beck clipping for the body; sampled distances for boxes and meshes.
Every test has interfering and free cases (asserted, so no test is vacuous).
"""

import math

import numpy as np
import pytest

import cdpr


def point_segment(x, p, q):
    d = q - p
    a = d @ d
    s = 0.0 if a == 0 else min(1.0, max(0.0, (x - p) @ d / a))
    return np.linalg.norm(p + s * d - x)


def segment_distance(p1, q1, p2, q2):
    """min over (s, t) ∈ [0, 1]²: the interior critical point if it lies inside, else the
    best of the four boundary edges (each a point–segment distance)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    m = np.array([[d1 @ d1, -(d1 @ d2)], [-(d1 @ d2), d2 @ d2]])
    best = min(point_segment(p1, p2, q2), point_segment(q1, p2, q2),
               point_segment(p2, p1, q1), point_segment(q2, p1, q1))
    if abs(np.linalg.det(m)) > 1e-14 * (m[0, 0] * m[1, 1] + 1e-300):
        s, t = np.linalg.solve(m, np.array([-(d1 @ r), d2 @ r]))
        if 0 <= s <= 1 and 0 <= t <= 1:
            best = min(best, np.linalg.norm(r + s * d1 - t * d2))
    return best


def rotation(angles):
    ax, ay, az = angles
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def spans(robot, q):
    p, r = np.asarray(q[:3]), rotation(q[3:6])
    return robot.frame_anchors, p + robot.platform_anchors @ r.T


def random_robot(rng, n=8, diameter=0.01, body=None):
    frame = rng.uniform(-1, 1, (n, 3)) * [1, 1, 0.2] + [0, 0, 1]
    frame[: n // 2, 2] -= 1.6  # some anchors low, so spans cross
    platform = rng.uniform(-0.15, 0.15, (n, 3))
    return cdpr.Robot("3R3T", frame, platform, cables=cdpr.Cables(diameter=diameter), platform_body=body)


def random_poses(rng, count):
    q = np.zeros((count, 6))
    q[:, :3] = rng.uniform(-0.4, 0.4, (count, 3))
    q[:, 3:] = rng.uniform(-0.6, 0.6, (count, 3))
    return q


def test_cable_distances_match_the_reference_on_random_robots():
    rng = np.random.default_rng(1)
    outcomes = set()
    for _ in range(4):
        robot = random_robot(rng)
        for q in random_poses(rng, 10):
            res = robot.interference(q, margin=0.005)
            a, e = spans(robot, q)
            n = robot.n_cables
            worst = math.inf
            for i in range(n):
                for j in range(i + 1, n):
                    ref = segment_distance(a[i], e[i], a[j], e[j])
                    assert res.distances[i, j] == pytest.approx(ref, abs=1e-12)
                    assert res.distances[j, i] == res.distances[i, j]
                    term = ref - (0.01 + 0.005)
                    worst = min(worst, term)
                    assert ([i, j] in res.cable_pairs.tolist()) == (term < 0)
            assert np.all(np.isinf(np.diag(res.distances)))
            assert res.clearance == pytest.approx(worst, abs=1e-12)
            assert res.free == (worst >= 0)
            outcomes.add(res.free)
    assert outcomes == {True, False}


def test_batches_agree_with_single_poses():
    rng = np.random.default_rng(2)
    robot = random_robot(rng)
    poses = random_poses(rng, 400)
    free = robot.interference_free(poses, margin=0.002)
    clearance = robot.clearance(poses, margin=0.002)
    assert free.dtype == bool and clearance.shape == (400,)
    single = np.array([robot.interference(q, margin=0.002).clearance for q in poses])
    np.testing.assert_allclose(clearance, single, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(free, clearance >= 0)
    assert free.any() and not free.all()
    assert robot.interference_free(poses[0], margin=0.002) == bool(free[0])


def test_shared_end_points_are_not_checked_and_are_reported():
    frame = np.array([[-1, 0, 1], [-1, 0, 1], [1, 0, 1], [0, 1, 1], [0, -1, 1], [1, 1, 0]], float)
    platform = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, -0.1, 0], [0.1, 0.1, 0]], float)
    robot = cdpr.Robot("3R3T", frame, platform, cables=cdpr.Cables(diameter=0.01))
    res = robot.interference(np.zeros(6))
    assert res.unchecked.tolist() == [[0, 1], [1, 2]]
    assert np.isinf(res.distances[0, 1]) and np.isinf(res.distances[1, 2])
    # Cables 0 and 2 meet nowhere but run close by: (-1,0,1)→(0,0,0) and (1,0,1)→(0.1,0,0).
    assert res.distances[0, 2] == pytest.approx(segment_distance(frame[0], platform[0], frame[2], platform[2]))
    checked = [segment_distance(frame[i], platform[i], frame[j], platform[j]) - 0.01
               for i in range(6) for j in range(i + 1, 6) if [i, j] not in res.unchecked.tolist()]
    assert res.clearance == pytest.approx(min(checked), abs=1e-12)
    assert res.free
    close = robot.interference(np.zeros(6), margin=0.2)
    assert not close.free and close.unchecked.tolist() == [[0, 1], [1, 2]]


def cyrus_beck(a, b, normals, offsets):
    d = b - a
    enter, leave = 0.0, 1.0
    for n, h in zip(normals, offsets):
        num, den = h - n @ a, n @ d
        if den == 0:
            if num <= 0:
                return 0.0
            continue
        t = num / den
        if den < 0:
            enter = max(enter, t)
        else:
            leave = min(leave, t)
    return max(0.0, leave - enter) * np.linalg.norm(d)


def box_planes(size, centre, rot):
    normals, offsets = [], []
    for k in range(3):
        for sign in (1, -1):
            n = sign * rot[:, k]
            normals.append(n)
            offsets.append(n @ centre + size[k] / 2)
    return np.array(normals), np.array(offsets)


@pytest.mark.parametrize("as_hull", [False, True])
def test_cables_through_the_platform_body(as_hull):
    rng = np.random.default_rng(3)
    size = np.array([0.3, 0.2, 0.12])
    centre = np.array([0.01, -0.02, 0.0])
    rot = rotation([0.1, -0.2, 0.3])
    if as_hull:
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2
        body = cdpr.ConvexHull(corners @ rot.T + centre)
    else:
        body = cdpr.Box(size, centre=centre, rotation=rot)
    normals, offsets = box_planes(size, centre, rot)
    outcomes = set()
    for _ in range(4):
        robot = random_robot(rng, body=body)
        for q in random_poses(rng, 20):
            res = robot.interference(q)
            p, r = np.asarray(q[:3]), rotation(q[3:])
            expected = []
            inside_max = 0.0
            for i in range(robot.n_cables):
                a_local = r.T @ (robot.frame_anchors[i] - p)
                b_local = robot.platform_anchors[i]
                inside = cyrus_beck(a_local, b_local, normals, offsets)
                if inside > 1e-9:
                    expected.append(i)
                    inside_max = max(inside_max, inside)
            assert res.platform.tolist() == expected
            if expected:
                assert res.clearance <= -inside_max + 1e-12
            outcomes.add(bool(expected))
    assert outcomes == {True, False}


def test_a_cable_leaving_its_body_corner_outwards_is_free():
    # The seed's spatial robot: cables leave the corners of its 90 × 45 × 60 mm box outwards.
    seed = cdpr.presets.seed_spatial("conventional")
    body = cdpr.Box([0.09, 0.045, 0.06])
    robot = cdpr.Robot(seed.motion, seed.frame_anchors, seed.platform_anchors, platform_body=body)
    assert robot.interference(seed.home).platform.tolist() == []
    # A larger body holds the anchors inside: every cable runs through it.
    inside = cdpr.Robot(seed.motion, seed.frame_anchors, seed.platform_anchors, platform_body=cdpr.Box([0.2, 0.2, 0.2]))
    assert inside.interference(seed.home).platform.tolist() == list(range(8))


def point_box_distance(x, size, centre, rot):
    local = (np.atleast_2d(x) - centre) @ rot
    excess = np.maximum(np.abs(local) - size / 2, 0)
    return np.linalg.norm(excess, axis=1)


def point_triangle_distance(x, a, b, c):
    """Distance from points x (S, 3) to triangle abc: the plane's projection where it falls
    inside the triangle, else the nearest edge."""
    x = np.atleast_2d(x)
    n = np.cross(b - a, c - a)
    n = n / np.linalg.norm(n)
    h = (x - a) @ n
    y = x - h[:, None] * n
    inside = np.ones(len(x), bool)
    for p, q in ((a, b), (b, c), (c, a)):
        inside &= np.cross(q - p, y - p) @ n >= 0

    def edge(p, q):
        d = q - p
        s = np.clip((x - p) @ d / (d @ d), 0, 1)
        return np.linalg.norm(p + s[:, None] * d - x, axis=1)

    return np.where(inside, np.abs(h), np.minimum(np.minimum(edge(a, b), edge(b, c)), edge(c, a)))


def sampled(segment_a, segment_b, point_distance, samples=1500):
    """The smallest distance over evenly spaced points of the segment: an upper bound of the
    true distance, above it by at most one step."""
    ts = np.linspace(0, 1, samples)[:, None]
    return float(np.min(point_distance(segment_a + ts * (segment_b - segment_a))))


def test_box_sphere_and_cylinder_obstacles_against_sampled_distances():
    rng = np.random.default_rng(4)
    size, centre, rot = np.array([0.3, 0.2, 0.4]), np.array([0.2, 0.1, 0.3]), rotation([0.3, 0.1, -0.4])
    box = cdpr.Box(size, centre=centre, rotation=rot)
    sphere = cdpr.Sphere(0.1, centre=[-0.3, 0.2, 0.5])
    cyl = cdpr.Cylinder(0.05, 0.6, centre=[0.0, -0.4, 0.4], axis=[1, 0, 0])

    def sphere_d(x):
        return np.maximum(0.0, np.linalg.norm(x - sphere.centre, axis=1) - 0.1)

    def cyl_d(x):
        local = x - cyl.centre
        axial = np.maximum(np.abs(local[:, 0]) - 0.3, 0)
        radial = np.maximum(np.hypot(local[:, 1], local[:, 2]) - 0.05, 0)
        return np.hypot(axial, radial)

    outcomes = set()
    robot = random_robot(rng, diameter=0.004)
    for q in random_poses(rng, 25):
        res = robot.interference(q, obstacles=[box, sphere, cyl], margin=0.01)
        a, e = spans(robot, q)
        contacts = set(map(tuple, res.obstacles.tolist()))
        for i in range(robot.n_cables):
            for k, dist in enumerate([lambda x: point_box_distance(x, size, centre, rot), sphere_d, cyl_d]):
                ref = sampled(a[i], e[i], dist)
                allowed = 0.002 + 0.01
                # The sampled distance is an upper bound within a step's length of the truth.
                step = np.linalg.norm(e[i] - a[i]) / 1499
                if ref - allowed > step:
                    assert (i, k) not in contacts
                elif ref - allowed < 0:
                    assert (i, k) in contacts
                outcomes.add((i, k) in contacts)
        assert res.clearance <= min(
            sampled(a[i], e[i], lambda x: point_box_distance(x, size, centre, rot)) for i in range(robot.n_cables)
        ) - 0.012 + 1e-12
    assert outcomes == {True, False}


def test_mesh_obstacles_against_sampled_distances(tmp_path):
    rng = np.random.default_rng(5)
    # A tetrahedron-ish mesh of a few triangles, written as STL and read back both ways.
    vertices = np.array([[0.0, 0.0, 0.2], [0.4, 0.0, 0.3], [0.0, 0.4, 0.25], [0.1, 0.1, 0.7]])
    triangles = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]])
    cdpr.interference.write_stl(tmp_path / "b.stl", vertices, triangles)
    cdpr.interference.write_stl(tmp_path / "a.stl", vertices, triangles, binary=False)
    mesh = cdpr.Mesh.from_stl(tmp_path / "b.stl")
    ascii_mesh = cdpr.Mesh.from_stl(tmp_path / "a.stl")
    np.testing.assert_allclose(mesh.vertices, vertices, atol=1e-7)  # binary STL stores float32
    np.testing.assert_allclose(ascii_mesh.vertices, vertices, atol=1e-9)
    outcomes = set()
    robot = random_robot(rng, diameter=0.01)
    for q in random_poses(rng, 20):
        res = robot.interference(q, obstacles=[ascii_mesh])
        a, e = spans(robot, q)
        contacts = set(res.obstacles[:, 0].tolist())
        for i in range(robot.n_cables):
            ref = sampled(a[i], e[i], lambda x: np.min([point_triangle_distance(x, *vertices[t]) for t in triangles], axis=0))
            step = np.linalg.norm(e[i] - a[i]) / 1499
            if ref - 0.005 > step:
                assert i not in contacts
            elif ref - 0.005 < 0:
                assert i in contacts
            outcomes.add(i in contacts)
    assert outcomes == {True, False}


def test_the_body_against_the_floor():
    seed = cdpr.presets.seed_spatial("conventional")
    robot = cdpr.Robot(seed.motion, seed.frame_anchors, seed.platform_anchors, platform_body=cdpr.Box([0.09, 0.045, 0.06]))
    floor = cdpr.Box([4, 4, 0.1], centre=[0, 0, -0.05])
    above = robot.interference([0, 0, 0.3, 0], obstacles=[floor])
    assert above.free and above.platform_obstacles.tolist() == []
    assert above.clearance == pytest.approx(min(0.27, above.distances.min()), abs=1e-9)
    sunk = robot.interference([0, 0, 0.02, 0.1], obstacles=[floor])
    assert sunk.platform_obstacles.tolist() == [0]
    # The body sinks 0.01 into the floor, and the cables whose platform ends are below z = 0 run
    # inside the solid floor: term −(length inside) (diameter 0).
    c, s = math.cos(0.1), math.sin(0.1)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    terms = [-0.01]
    for a, b in zip(np.asarray(seed.platform_anchors) @ rz.T + [0, 0, 0.02], np.asarray(seed.frame_anchors)):
        if a[2] < 0:
            terms.append(a[2] / (b[2] - a[2]) * np.linalg.norm(b - a))
    assert len(terms) > 1
    assert sorted(sunk.obstacles[:, 0].tolist()) == [i for i, a in enumerate(np.asarray(seed.platform_anchors) @ rz.T + [0, 0, 0.02]) if a[2] < 0]
    assert not sunk.free and sunk.clearance == pytest.approx(min(terms), abs=1e-9)


def test_continuous_check_finds_a_contact_the_samples_miss():
    # Cables 0 and 1 pass over each other as the platform moves along z (gap ≈ 0.128·z).
    frame = [[-5, 1, 0], [0, 5, 0], [-3, -3, 3], [3, -3, 3]]
    platform = [[0.2, 1, 0], [0, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]]
    robot = cdpr.Robot("3T", frame, platform, cables=cdpr.Cables(diameter=0.005))
    path = np.array([[0, 0, 0.1], [0, 0, -0.1], [0, 0, -0.2]])
    assert robot.interference_free(path).all()
    res = robot.path_interference(path, times=[0.0, 2.0, 4.0])
    assert not res.free and 0 < res.parameter < 0.5
    assert res.time == pytest.approx(2 * res.parameter)
    z = 0.1 - 0.2 * res.parameter
    assert abs(robot.clearance([0, 0, z])) < 1e-8
    fine = np.linspace(0, res.parameter, 2000)[:-1]
    assert (robot.clearance(np.column_stack([0 * fine, 0 * fine, 0.1 - 0.2 * fine])) > 0).all()
    assert robot.path_interference([[0, 0, 0.1], [0, 0, 0.3]]).free


def test_bad_input_is_a_clear_error(tmp_path):
    robot = random_robot(np.random.default_rng(7))
    with pytest.raises(ValueError, match="margin"):
        robot.interference(np.zeros(6), margin=-1)
    with pytest.raises(ValueError, match="obstacles"):
        robot.interference(np.zeros(6), obstacles=[1])
    with pytest.raises(ValueError, match="radius"):
        cdpr.Sphere(-1)
    with pytest.raises(ValueError, match="platform_body"):
        cdpr.Robot("3T", np.eye(3), np.zeros((3, 3)), platform_body=cdpr.ConvexHull([[0, 0, 0], [1, 0, 0], [0, 1, 0]]))
    with pytest.raises(FileNotFoundError):
        cdpr.Mesh.from_stl(tmp_path / "none.stl")
    (tmp_path / "room.toml").write_text('[[obstacles]]\nkind = "sphere"\nradius = "big"\n')
    with pytest.raises(ValueError, match=r"room\.toml.*obstacles\[0\]\.radius"):
        cdpr.read_obstacles(tmp_path / "room.toml")


def test_obstacle_files_and_robot_files_round_trip(tmp_path):
    cdpr.interference.write_stl(tmp_path / "t.stl", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    (tmp_path / "room.toml").write_text(
        '[[obstacles]]\nkind = "box"\nsize = [4, 4, 0.1]\ncentre = [0, 0, -0.05]\n\n'
        '[[obstacles]]\nkind = "cylinder"\nradius = 0.1\nheight = 2\ncentre = [1, 1, 1]\n\n'
        '[[obstacles]]\nkind = "mesh"\nfile = "t.stl"\n'
    )
    room = cdpr.read_obstacles(tmp_path / "room.toml")
    assert [type(o).__name__ for o in room] == ["Box", "Cylinder", "Mesh"]
    robot = random_robot(np.random.default_rng(8), body=cdpr.ConvexHull(np.random.default_rng(9).normal(size=(12, 3)) * 0.1))
    for name in ("r.toml", "r.json"):
        robot.to_file(tmp_path / name)
        back = cdpr.Robot.from_file(tmp_path / name)
        assert back == robot
        assert back.platform_body == robot.platform_body
    res = robot.interference(np.zeros(6), obstacles=tmp_path / "room.toml")
    assert res.obstacles.shape[1] == 2


def test_mesh_takes_any_integer_index_array_like():
    vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    reference = cdpr.Mesh(vertices, np.array([[0, 1, 2]], dtype=np.int64))
    for triangles in ([[0, 1, 2]], ((0, 1, 2),), np.array([[0, 1, 2]], dtype=np.int32),
                      np.array([[0, 1, 2]], dtype=np.uint32), np.array([[0, 1, 2]], dtype=np.uint8)):
        mesh = cdpr.Mesh(vertices, triangles)
        np.testing.assert_array_equal(mesh.triangles, reference.triangles)
    for triangles, words in (([[0.0, 1.0, 2.0]], "integers"), ([[True, False, True]], "integers"),
                             ([["a", "b", "c"]], "integers"), ([0, 1, 2], "shape"),
                             (np.array([[0, 1, 2**63 + 1]], dtype=np.uint64), "index")):
        with pytest.raises(cdpr.InvalidInputError, match=f"triangles.*{words}|triangles\\[0\\].*{words}"):
            cdpr.Mesh(vertices, triangles)


def test_an_obstacle_file_of_another_format_is_refused(tmp_path):
    box = '[[obstacles]]\nkind = "box"\nsize = [0.1, 0.1, 0.1]\n'
    (tmp_path / "one.toml").write_text("format = 1\n" + box)
    (tmp_path / "none.toml").write_text(box)
    (tmp_path / "other.toml").write_text("format = 99\n" + box)
    assert len(cdpr.read_obstacles(tmp_path / "one.toml")) == 1
    assert len(cdpr.read_obstacles(tmp_path / "none.toml")) == 1
    with pytest.raises(cdpr.InvalidInputError, match="format.*unsupported schema version 99"):
        cdpr.read_obstacles(tmp_path / "other.toml")


def _bare_crossing_robot():
    """Four diameter-0 cables; 0 and 1 lie in the plane y = 0 and cross at the home pose."""
    frame = [[-1, 0, 1], [1, 0, 1], [0, -1, 1], [0, 1, 1]]
    platform = [[0.1, 0, 0], [-0.1, 0, 0], [0, 0.1, 0], [0, -0.1, 0]]
    return cdpr.Robot("3T", frame, platform)


def test_bare_cables_that_cross_interfere():
    res = _bare_crossing_robot().interference([0, 0, 0])
    assert not res.free
    assert [0, 1] in res.cable_pairs.tolist()


@pytest.mark.parametrize("kind", ["sphere", "box", "cylinder", "closed mesh", "wall"])
def test_a_bare_cable_through_a_solid_interferes(kind):
    robot = _bare_crossing_robot()
    p, q = np.array([0.1, 0, 0]), np.array([-1.0, 0, 1])
    mid = 0.5 * (p + q)
    lean = np.linalg.norm(q - p) / 1.1  # span length per unit of x
    corners = np.array([[x, y, z] for z in (-0.1, 0.1) for y in (-0.1, 0.1) for x in (-0.1, 0.1)]) + mid
    cube = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
            [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    obstacle, inside = {
        "sphere": (cdpr.Sphere(0.1, centre=mid), 0.2),
        "box": (cdpr.Box([0.2, 0.2, 0.2], centre=mid), 0.2 * lean),
        "cylinder": (cdpr.Cylinder(0.1, 0.4, centre=mid), 0.2 * lean),
        "closed mesh": (cdpr.Mesh(corners, np.array(cube)), 0.2 * lean),
        "wall": (cdpr.Mesh(np.array([[-0.45, -0.5, 0], [-0.45, 0.5, 0], [-0.45, 0.5, 1], [-0.45, -0.5, 1]]),
                           np.array([[0, 1, 2], [0, 2, 3]])), 0.0),
    }[kind]
    res = robot.interference([0, 0, 0], obstacles=[obstacle])
    assert not res.free
    assert [0, 0] in res.obstacles.tolist()
    assert not robot.interference_free([0, 0, 0], obstacles=[obstacle])
    if kind != "wall":
        # Cable–cable pairs interfere too (at distance 0); the obstacle term is −(length inside).
        assert res.clearance == pytest.approx(-inside, abs=1e-9)
