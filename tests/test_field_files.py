"""Constructs found in the field's robot files (WireX config/robots, CASPR's SCDM
models), reproduced in fixtures of our own (tests/data/hostile_*): each loads, with a warning that
names what was dropped, or fails with a message that names what cannot be represented."""

import pathlib
import warnings

import numpy as np
import pytest

import cdpr
from cdpr import io

DATA = pathlib.Path(__file__).with_name("data")


def read(call, *args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = call(*args, **kwargs)
    return robot, " ".join(str(w.message) for w in caught)


def test_wirex_planar_robot_stored_as_3r3t_with_z_components_and_f_max_zero():
    path = DATA / "hostile_planar_as_3r3t.wcrfx"
    with pytest.raises(ValueError, match="motion='2T' or '1R2T'"):
        io.read_wirex(path)
    robot, messages = read(io.read_wirex, path, motion="1R2T")
    # The z components are dropped with one warning naming them; f_max = 0 is unset (inf).
    assert "centerofgravity@z = 0.2" in messages and "chain[1]/base@z = 0.1" in messages
    assert "f_max = 0 (unset)" in messages
    np.testing.assert_array_equal(robot.frame_anchors, [[-1, 1], [1, 1], [1, -1], [-1, -1]])
    np.testing.assert_array_equal(robot.centre_of_mass, [0, 0])
    t_min, t_max = robot.tension_limits
    assert np.all(t_min == 1.0) and np.all(np.isinf(t_max))
    # A negative f_max is still an error.
    bad = path.read_text().replace('f_max="0.0"', 'f_max="-3"')
    other = DATA.parent / "bad_f_max.wcrfx"
    try:
        other.write_text(bad)
        with pytest.raises(ValueError, match="f_max = -3"):
            io.read_wirex(other, motion="1R2T")
    finally:
        other.unlink()


def test_caspr_planar_yz_maps_the_plane_to_x_y():
    robot, _ = read(io.read_caspr, DATA / "hostile_planar_yz_bodies.xml", DATA / "hostile_planar_yz_cables.xml")
    assert robot.motion == "1R2T" and robot.n_cables == 4
    assert robot.gravity == pytest.approx(9.81)  # CASPR's -z is cdpr's -y in the y-z plane
    # Independent check: CASPR's own kinematics of PLANAR_YZ (r = p0 + (0, y, z), R = Rx(theta)).
    world = np.array([[0, -2.0, 3.0], [0, 2.0, 3.0], [0, 2.0, -1.0], [0, -2.0, -1.0]])
    body = np.array([[0, -0.2, 0.1], [0, 0.2, 0.1], [0, 0.2, -0.1], [0, -0.2, -0.1]])
    p0 = np.array([0, 0.5, 0.25])
    for y, z, theta in [(0.1, 0.2, 0.3), (-0.4, 0.6, -0.8), (0.0, 0.0, 0.0)]:
        c, s = np.cos(theta), np.sin(theta)
        rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        ends = p0 + np.array([0, y, z]) + body @ rx.T
        caspr = np.linalg.norm(world - ends, axis=1)
        pose = np.array([p0[1] + y, p0[2] + z, theta])
        np.testing.assert_allclose(robot.cable_lengths(pose), caspr, atol=1e-12)
    np.testing.assert_allclose(robot.home, [0.6, 0.45, 0.3])
    # The inertia about the plane's normal (CASPR's x) is Ixx.
    assert np.asarray(robot.inertia).ravel()[-1] == pytest.approx(0.03)


def test_caspr_spherical_joint_names_what_cannot_be_represented():
    with pytest.raises(ValueError, match="S_EULER_XYZ"):
        io.read_caspr(DATA / "hostile_spherical_bodies.xml", DATA / "hostile_planar_yz_cables.xml")


def test_caspr_planar_xz_maps_the_plane_to_x_y(tmp_path):
    """The same robot turned into CASPR's x-z plane (locations (0, a, b) -> (a, 0, b))."""
    import re

    swap = lambda text: re.sub(r"<location>0 (\S+) (\S+)</location>", r"<location>\1 0 \2</location>", text)
    bodies = (DATA / "hostile_planar_yz_bodies.xml").read_text().replace("PLANAR_YZ", "PLANAR_XZ")
    bodies = bodies.replace("<location>0 0.5 0.25</location>", "<location>0.5 0 0.25</location>")
    (tmp_path / "b.xml").write_text(bodies)
    (tmp_path / "c.xml").write_text(swap((DATA / "hostile_planar_yz_cables.xml").read_text()))
    robot, _ = read(io.read_caspr, tmp_path / "b.xml", tmp_path / "c.xml")
    world = np.array([[-2.0, 0, 3.0], [2.0, 0, 3.0], [2.0, 0, -1.0], [-2.0, 0, -1.0]])
    body = np.array([[-0.2, 0, 0.1], [0.2, 0, 0.1], [0.2, 0, -0.1], [-0.2, 0, -0.1]])
    p0 = np.array([0.5, 0, 0.25])
    for x, z, theta in [(0.1, 0.2, 0.3), (-0.4, 0.6, -0.8)]:
        c, s = np.cos(theta), np.sin(theta)
        ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        caspr = np.linalg.norm(world - (p0 + np.array([x, 0, z]) + body @ ry.T), axis=1)
        np.testing.assert_allclose(robot.cable_lengths([p0[0] + x, p0[2] + z, -theta]), caspr, atol=1e-12)
    np.testing.assert_allclose(robot.home, [0.6, 0.45, -0.3])
