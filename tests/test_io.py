"""cdpr.io: WireX .wcrfx and CASPR readers against the native robots, and every error case."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cdpr
from cdpr import io

DATA = Path(__file__).parent / "data"
HAS_FROM_DICT = hasattr(cdpr.Robot, "from_dict")


def poses(motion, n=200, seed=1):
    rng = np.random.default_rng(seed)
    centre = {"2T": [0.0, 0.3], "1R3T": [0.0, 0.0, 0.3, 0.0], "3R3T": [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]}[motion]
    spread = {"2T": [0.1, 0.1], "1R3T": [0.08, 0.08, 0.08, 0.5], "3R3T": [0.08, 0.08, 0.08, 0.3, 0.3, 0.5]}[motion]
    return np.asarray(centre) + rng.uniform(-1, 1, (n, len(centre))) * np.asarray(spread)


def read(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return io.read_wirex(path, **kwargs)


def read_c(bodies, cables, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return io.read_caspr(bodies, cables, **kwargs)


def corrupt(tmp_path, name, old, new, count=1):
    text = (DATA / name).read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, count))
    return path


# -- fixtures load and agree with the native robots -----------------------------------------
@pytest.mark.parametrize("model", ["point", "pulley"])
def test_wirex_seed_spatial(model):
    robot = read(DATA / "seed_spatial.wcrfx", motion="1R3T")
    native = cdpr.presets.seed_spatial()
    q = poses("1R3T")
    np.testing.assert_allclose(robot.cable_lengths(q, model=model), native.cable_lengths(q, model=model), rtol=0, atol=1e-12)
    assert robot.winch_radius == native.winch_radius
    for mine, theirs in zip(robot.tension_limits, native.tension_limits):
        np.testing.assert_array_equal(mine, theirs)
    np.testing.assert_allclose(robot.inertia, native.inertia, rtol=1e-15)
    assert robot.mass == native.mass


def test_wirex_seed_spatial_as_stored_3r3t():
    robot = read(DATA / "seed_spatial.wcrfx")
    assert robot.motion == "3R3T"
    native = cdpr.presets.seed_spatial(motion="3R3T")
    q = poses("3R3T")
    for model in ("point", "pulley"):
        np.testing.assert_allclose(robot.cable_lengths(q, model=model), native.cable_lengths(q, model=model), rtol=0, atol=1e-12)


def test_wirex_seed_planar_point_model():
    robot = read(DATA / "seed_planar.wcrfx")
    native = cdpr.presets.seed_planar()
    q = poses("2T")
    np.testing.assert_allclose(robot.cable_lengths(q, model="point"), native.cable_lengths(q, model="point"), rtol=0, atol=1e-12)
    assert robot.frame_pulleys is None  # FixedPulleys' sense cannot be written in WireX
    np.testing.assert_allclose(robot.inertia, native.inertia, rtol=1e-15)


def example_native(pulleys=True):
    frame = [(-2.0, 1.5, 2.0), (2.0, 1.5, 2.0), (2.0, -1.5, 2.0), (-2.0, -1.5, 2.0),
             (-2.0, 1.5, 0.0), (2.0, 1.5, 0.0), (2.0, -1.5, 0.0), (-2.0, -1.5, 0.0)]
    platform = [(-0.30, 0.20, 0.15), (0.30, 0.20, 0.15), (0.30, -0.20, 0.15), (-0.30, -0.20, 0.15),
                (-0.25, 0.25, -0.15), (0.25, 0.25, -0.15), (0.25, -0.25, -0.15), (-0.25, -0.25, -0.15)]
    axes = []
    for a in frame:
        tilt = 0.3 if a[2] > 0 else -0.3
        matrix = np.round(Rotation.from_euler("ZX", [math.atan2(a[1], a[0]), tilt]).as_matrix(), 6)
        axes.append(matrix[:, 2] / np.linalg.norm(matrix[:, 2]))
    inertia = [[0.9, 0.05, -0.02], [0.05, 1.1, 0.01], [-0.02, 0.01, 1.4]]
    return cdpr.Robot("3R3T", frame, platform, frame_pulleys=cdpr.SwivelPulleys(0.05, np.array(axes)) if pulleys else None,
                      mass=12.0, inertia=inertia, tension_limits=(10.0, 900.0), winch_radius=0.05)


def test_wirex_example_3r3t():
    robot = read(DATA / "example_3r3t.wcrfx")
    native = example_native()
    q = poses("3R3T") + [0, 0, 0.7, 0, 0, 0]
    for model in ("point", "pulley"):
        np.testing.assert_allclose(robot.cable_lengths(q, model=model), native.cable_lengths(q, model=model), rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.inertia, native.inertia)


def test_caspr_seed_spatial_and_planar():
    spatial = read_c(DATA / "seed_spatial_bodies.xml", DATA / "seed_spatial_cables.xml")
    native = cdpr.presets.seed_spatial(motion="3R3T")
    q = poses("3R3T")
    np.testing.assert_allclose(spatial.cable_lengths(q), native.cable_lengths(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(spatial.home, native.home, atol=1e-15)
    np.testing.assert_allclose(spatial.inertia, native.inertia, rtol=1e-15)
    assert spatial.gravity == 9.81
    planar = read_c(DATA / "seed_planar_bodies.xml", DATA / "seed_planar_cables.xml")
    native = cdpr.presets.seed_planar()
    q = poses("2T")
    np.testing.assert_allclose(planar.cable_lengths(q), native.cable_lengths(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(planar.home, native.home)
    assert planar.gravity == 0.0  # CASPR's gravity is -z, normal to the x-y plane


def test_caspr_example_3r3t_home_and_lengths():
    robot = read_c(DATA / "example_3r3t_bodies.xml", DATA / "example_3r3t_cables.xml")
    native = example_native(pulleys=False)
    q = poses("3R3T") + [0, 0, 0.7, 0, 0, 0]
    np.testing.assert_allclose(robot.cable_lengths(q), native.cable_lengths(q), rtol=0, atol=1e-12)
    # the home keeps CASPR's rotation Rx(a)·Ry(b)·Rz(c) at q_initial = (0.1, -0.2, 1.0, 0.2, -0.1, 0.3)
    caspr = Rotation.from_euler("XYZ", [0.2, -0.1, 0.3]).as_matrix()
    ours = Rotation.from_euler("xyz", robot.home[3:]).as_matrix()
    np.testing.assert_allclose(ours, caspr, atol=1e-14)
    np.testing.assert_allclose(robot.home[:3], [0.1, -0.2, 1.0])
    # CASPR's own lengths at q_initial: a_i − (p + R_caspr b_i)
    expected = np.linalg.norm(native.frame_anchors - ([0.1, -0.2, 1.0] + native.platform_anchors @ caspr.T), axis=1)
    np.testing.assert_allclose(robot.cable_lengths(robot.home), expected, atol=1e-12)


def test_wirex_and_caspr_agree_on_the_example():
    wirex = read(DATA / "example_3r3t.wcrfx")
    caspr = read_c(DATA / "example_3r3t_bodies.xml", DATA / "example_3r3t_cables.xml")
    q = poses("3R3T") + [0, 0, 0.7, 0, 0, 0]
    np.testing.assert_allclose(wirex.cable_lengths(q), caspr.cable_lengths(q), rtol=0, atol=1e-12)


def test_description_schema():
    keys = {"name", "motion", "frame_anchors", "platform_anchors", "frame_pulleys", "platform_pulleys", "mass",
            "inertia", "centre_of_mass", "gravity", "tension_limits", "winch_radius", "home"}
    d = io.wirex_description(DATA / "seed_spatial.wcrfx", motion="1R3T")
    assert set(d) == keys
    assert d["frame_pulleys"]["kind"] == "swivel" and d["frame_pulleys"]["axis"][0] == [0.0, 0.0, 1.0]
    assert d["platform_pulleys"] is None and d["home"] is None
    c = io.caspr_description(DATA / "seed_planar_bodies.xml", DATA / "seed_planar_cables.xml")
    assert set(c) == keys and c["frame_anchors"] == [[-0.283, 0.6], [0.283, 0.6]]


# -- CASPR's angles against scipy ------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_caspr_angles_match_scipy(seed):
    rng = np.random.default_rng(seed)
    for abc in rng.uniform(-math.pi, math.pi, (50, 3)):
        phi = io.caspr_angles_to_cdpr(abc)
        np.testing.assert_allclose(Rotation.from_euler("xyz", phi).as_matrix(),
                                   Rotation.from_euler("XYZ", abc).as_matrix(), atol=1e-12)
    # gimbal lock keeps the matrix too
    for abc in ([0.3, math.pi / 2, 0.2], [0.0, -math.pi / 2, 1.0]):
        phi = io.caspr_angles_to_cdpr(abc)
        np.testing.assert_allclose(Rotation.from_euler("xyz", phi).as_matrix(),
                                   Rotation.from_euler("XYZ", abc).as_matrix(), atol=1e-9)


def test_caspr_home_through_a_file(tmp_path):
    bodies = corrupt(tmp_path, "example_3r3t_bodies.xml", 'q_initial="0.1 -0.2 1.0 0.2 -0.1 0.3"',
                     'q_initial="0 0 1 1.2 0.9 -2.5"')
    robot = read_c(bodies, DATA / "example_3r3t_cables.xml")
    expected = Rotation.from_euler("XYZ", [1.2, 0.9, -2.5]).as_euler("xyz")
    np.testing.assert_allclose(robot.home[3:], expected, atol=1e-12)


# -- WireX errors and warnings ---------------------------------------------------------------
SPATIAL = "seed_spatial.wcrfx"


def test_wirex_malformed_xml(tmp_path):
    path = corrupt(tmp_path, SPATIAL, "</geometry>", "</geometri>")
    with pytest.raises(ValueError, match="seed_spatial.wcrfx: malformed XML"):
        io.read_wirex(path)


@pytest.mark.parametrize("old,new,match", [
    ('motionpattern="3R3T"', 'motionpattern="2R3T"', "motionpattern='2R3T'"),
    ('a33="1" radius', 'a33="0.5" radius', "far from 1"),
    ('radius="0.030000"', 'radius="0.000000"', "no pulley"),
    ('radius="0.030000"', 'radius="-0.030000"', "negative"),
    ('Ixy="0"', 'Ixy="0.001" Iyx="0.002"', "not symmetric"),
    ('x="-0.283000"', 'x="abc"', r"geometry/chain\[1\]/base@x is not a number"),
    ('mass="0.248000"', 'mass="0"', "mass = 0.0 must be > 0"),
    ('<models version="0.32">', '<robots>', "root element|malformed"),
    ('a11="1" a21="0" a31="0" a12="0" a22="1" a32="0" a13="0" a23="0" a33="1" radius', 'a11="1" radius',
     "only part of its orientation"),
])
def test_wirex_errors(tmp_path, old, new, match):
    path = corrupt(tmp_path, SPATIAL, old, new)
    with pytest.raises(ValueError, match=match):
        io.read_wirex(path)


@pytest.mark.parametrize("chain_winch,match", [("other", "different winch/drum@r_drum"), ("nobody", "names none")])
def test_wirex_winch_selection_errors(tmp_path, chain_winch, match):
    path = corrupt(tmp_path, SPATIAL, '<drum r_drum="0.030000" />',
                   '<drum r_drum="0.030000" /></winch><winch name="other"><cable f_max="13" /><drum r_drum="0.05" />')
    path.write_text(path.read_text().replace('winchtype="seed-winch"', f'winchtype="{chain_winch}"', 1))
    with pytest.raises(ValueError, match=match):
        io.read_wirex(path)


def test_wirex_motion_override_and_bad_motion():
    assert read(DATA / SPATIAL, motion="3T").motion == "3T"
    with pytest.raises(ValueError, match="motion: expected"):
        io.read_wirex(DATA / SPATIAL, motion="2R3T")


def test_wirex_axis_slightly_off_is_normalised(tmp_path):
    path = corrupt(tmp_path, SPATIAL, 'a33="1" radius', 'a33="1.000400" radius')
    d = io.wirex_description(path)
    np.testing.assert_allclose(d["frame_pulleys"]["axis"][0], [0, 0, 1], atol=1e-15)


def test_wirex_fewer_cables_than_dof(tmp_path):
    text = (DATA / "seed_planar.wcrfx").read_text().replace('motionpattern="2T"', 'motionpattern="1R2T"')
    start = text.index('            <chain id="2"')
    end = text.index("</chain>", start) + len("</chain>")
    path = tmp_path / "short.wcrfx"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(ValueError, match="fewer than the 3 dof"):
        io.read_wirex(path)


def test_wirex_planar_out_of_plane(tmp_path):
    path = corrupt(tmp_path, "seed_planar.wcrfx", 'y="0.600000" z="0"', 'y="0.600000" z="0.1"')
    # conventions.md: components a planar robot cannot use are dropped with one warning naming them.
    with pytest.warns(UserWarning, match=r"dropped: geometry/chain\[1\]/base@z = 0.1"):
        robot = io.read_wirex(path)
    np.testing.assert_array_equal(robot.frame_anchors, cdpr.presets.seed_planar().frame_anchors)


def test_wirex_planar_pulleys_warn(tmp_path):
    path = corrupt(tmp_path, "seed_planar.wcrfx", 'radius="0.000000"', 'radius="0.030000"', count=2)
    with pytest.warns(UserWarning, match="cannot be represented for the planar motion 2T"):
        robot = io.read_wirex(path)
    assert robot.frame_pulleys is None


def test_wirex_planar_stored_as_3r3t(tmp_path):
    path = corrupt(tmp_path, "seed_planar.wcrfx", 'motionpattern="2T"', 'motionpattern="3R3T"')
    robot = read(path, motion="2T")
    q = poses("2T")
    np.testing.assert_allclose(robot.cable_lengths(q), cdpr.presets.seed_planar().cable_lengths(q), atol=1e-12)


def test_wirex_invalid_inertia_warns_and_override(tmp_path):
    path = corrupt(tmp_path, SPATIAL, 'Iyy=', 'Jyy=')
    with pytest.warns(UserWarning, match="not a valid inertia"):
        io.read_wirex(path)
    override = np.diag([1.0, 2.0, 2.5])
    robot = read(path, inertia=override)
    np.testing.assert_array_equal(robot.inertia, override)


def test_wirex_missing_inertia_entries_are_zero(tmp_path):
    path = corrupt(tmp_path, SPATIAL, 'Ixy="0" Ixz="0" Iyz="0"', 'Izy="0.000001"')
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = io.wirex_description(path)
    assert d["inertia"][1][2] == d["inertia"][2][1] == 0.000001 and d["inertia"][0][1] == 0.0


def test_wirex_elastic_cable_warns(tmp_path):
    path = corrupt(tmp_path, SPATIAL, 'minimum_load="0.050000"', 'minimum_load="0.050000" elasticity="1.1e11"')
    with pytest.warns(UserWarning, match="elasticity"):
        io.read_wirex(path)


def test_wirex_no_winch_warns_defaults(tmp_path):
    text = (DATA / SPATIAL).read_text()
    start, end = text.index("    <winch"), text.index("</winch>") + len("</winch>")
    path = tmp_path / "nowinch.wcrfx"
    path.write_text(text[:start] + text[end:])
    with pytest.warns(UserWarning, match="no <winch>"):
        robot = io.read_wirex(path)
    assert robot.winch_radius is None and np.all(np.isinf(robot.tension_limits[1]))


def test_wirex_missing_radius_and_matrix_warn(tmp_path):
    path = corrupt(tmp_path, SPATIAL,
                   'a11="1" a21="0" a31="0" a12="0" a22="1" a32="0" a13="0" a23="0" a33="1" radius="0.030000"', '')
    with pytest.warns(UserWarning, match="WireLib's 0.1"):
        d = io.wirex_description(path)
    assert d["frame_pulleys"]["radius"][0] == 0.1


def test_wirex_platform_orientation_warns(tmp_path):
    text = (DATA / SPATIAL).read_text()
    marker = 'z="0.030000" a11="1"'
    path = tmp_path / "tilted.wcrfx"
    path.write_text(text.replace(marker, 'z="0.030000" a11="-1"', 1))
    with pytest.warns(UserWarning, match="platform@a11"):
        io.read_wirex(path)


def test_wirex_centre_of_mass(tmp_path):
    path = corrupt(tmp_path, SPATIAL, '<centerofgravity x="0" y="0" z="0" />', '<centerofgravity x="0" y="0" z="0.01" />')
    assert io.wirex_description(path)["centre_of_mass"] == [0.0, 0.0, 0.01]
    if not HAS_FROM_DICT:
        with pytest.raises(NotImplementedError, match="centre_of_mass"):
            io.read_wirex(path)


# -- CASPR errors and warnings ---------------------------------------------------------------
B, C = "seed_spatial_bodies.xml", "seed_spatial_cables.xml"


def test_caspr_malformed_xml(tmp_path):
    bodies = corrupt(tmp_path, B, "</links>", "</link>")
    with pytest.raises(ValueError, match="seed_spatial_bodies.xml: malformed XML"):
        io.read_caspr(bodies, DATA / C)
    cables = corrupt(tmp_path, C, "</cables>", "")
    with pytest.raises(ValueError, match="seed_spatial_cables.xml: malformed XML"):
        io.read_caspr(DATA / B, cables)


@pytest.mark.parametrize("old,new,match", [
    ('type="SPATIAL_EULER_XYZ"', 'type="S_EULER_XYZ"', "joint@type='S_EULER_XYZ'"),
    ('type="SPATIAL_EULER_XYZ"', 'type="PLANAR_XZ"', "PLANAR_XZ needs 3"),
    ('q_initial="0 0 0.3 0 0 0"', 'q_initial="0 0 0.3"', "has 3 values"),
    ("</link_rigid>", '</link_rigid><link_rigid num="2" name="second"/>', "exactly one <link_rigid>"),
    ("<num>0</num>", "<num>1</num>", "parent/num = 1"),
    ('ref="com"', 'ref="elsewhere"', "ref='elsewhere'"),
])
def test_caspr_body_errors(tmp_path, old, new, match):
    with pytest.raises(ValueError, match=match):
        io.read_caspr(corrupt(tmp_path, B, old, new), DATA / C)


@pytest.mark.parametrize("old,new,match", [
    ('default_cable_set="main"', 'default_cable_set="other"', "no <cable_set id='other'>"),
    ("<cable_ideal ", '<muscle_hill_type name="m"/><cable_ideal ', "muscle_hill_type"),
    ("</attachments>", "<attachment><link>1</link><location>0 0 0</location></attachment></attachments>",
     "exactly two <attachment>"),
    ("<link>1</link>", "<link>2</link>", "one attachment on link 0"),
    ("<force_max>13.0</force_max>", "", "force_max is missing"),
    ('attachment_reference="joint"', 'attachment_reference="base"', "attachment_reference='base'"),
])
def test_caspr_cable_errors(tmp_path, old, new, match):
    with pytest.raises(ValueError, match=match):
        io.read_caspr(DATA / B, corrupt(tmp_path, C, old, new))


def test_caspr_cable_set_argument(tmp_path):
    cables = corrupt(tmp_path, C, 'default_cable_set="main"', 'default_cable_set="gone"')
    assert read_c(DATA / B, cables, cable_set="main").n_cables == 8


def test_caspr_fewer_cables_than_dof(tmp_path):
    text = (DATA / C).read_text()
    start = text.index("    <cable_ideal", text.index("cable 2") - 40)
    end = text.index("  </cable_set>")
    path = tmp_path / "short_cables.xml"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(ValueError, match="fewer than the 6 dof"):
        io.read_caspr(DATA / B, path)


def test_caspr_non_ideal_cable_warns(tmp_path):
    text = (DATA / C).read_text().replace("cable_ideal", "cable_linear_spring", 2)
    path = tmp_path / "springs.xml"
    path.write_text(text)
    with pytest.warns(UserWarning, match="cable_linear_spring"):
        robot = io.read_caspr(DATA / B, path)
    assert robot.n_cables == 8


def test_caspr_planar_out_of_plane(tmp_path):
    cables = corrupt(tmp_path, "seed_planar_cables.xml", "<location>-0.283 0.6 0.0</location>",
                     "<location>-0.283 0.6 0.2</location>")
    with pytest.raises(ValueError, match="has z = 0.2"):
        io.read_caspr(DATA / "seed_planar_bodies.xml", cables)


def test_caspr_inertia_about_joint_and_com_attachments(tmp_path):
    bodies = corrupt(tmp_path, B, "<com_location>0 0 0</com_location>", "<com_location>0.01 0 0.02</com_location>")
    bodies.write_text(bodies.read_text().replace('ref="com"', 'ref="joint"'))
    cables = corrupt(tmp_path, C, 'attachment_reference="joint"', 'attachment_reference="com"', count=8)
    # the box's inertia about the joint, moved to a centre of mass 2 cm away, is no inertia any more
    with pytest.warns(UserWarning, match="not a valid inertia"):
        d = io.caspr_description(bodies, cables)
    c = np.array([0.01, 0.0, 0.02])
    m = cdpr.presets.seed_spatial().mass
    expected = cdpr.presets.seed_spatial().inertia - m * (c @ c * np.eye(3) - np.outer(c, c))
    np.testing.assert_allclose(d["inertia"], expected, rtol=1e-14)
    np.testing.assert_allclose(np.array(d["platform_anchors"]) - c, cdpr.presets.seed_spatial().platform_anchors,
                               atol=1e-15)
    assert d["centre_of_mass"] == c.tolist()
    bodies.write_text(bodies.read_text().replace('ref="joint"', 'ref="com"'))
    if not HAS_FROM_DICT:
        with pytest.raises(NotImplementedError, match="centre_of_mass"):
            io.read_caspr(bodies, cables)


def test_caspr_parent_location_shifts_home(tmp_path):
    bodies = corrupt(tmp_path, B, "<location>0 0 0</location>", "<location>0.1 0.2 0.05</location>")
    robot = read_c(bodies, DATA / C)
    np.testing.assert_allclose(robot.home[:3], [0.1, 0.2, 0.35])


def test_caspr_invalid_inertia_warns(tmp_path):
    with pytest.warns(UserWarning, match="not a valid inertia"):
        io.caspr_description(corrupt(tmp_path, B, "<Ixx>", "<Ixx>-1"), DATA / C)
