"""Forward kinematics in any unit of length (the robot's ``length_scale``), and a planar robot's
cable layers in the cable–cable check. References: the pose that produced the lengths, the scale
relation L(s·robot) = s·L(robot), and hand-derived distances of spans in parallel planes."""

import math
import pickle

import numpy as np
import pytest

import cdpr
from cdpr import presets
from cdpr.cli import main

SCALES = (1e-9, 1e-3, 1.0, 1e6)


def scaled(robot, s):
    """`robot` with every length multiplied by `s` (inertia by s²)."""
    d = robot.to_dict()
    positions = 2 if robot.is_planar else 3
    d["frame_anchors"] = (np.asarray(d["frame_anchors"]) * s).tolist()
    d["platform_anchors"] = (np.asarray(d["platform_anchors"]) * s).tolist()
    d["home"] = [v * s if k < positions else v for k, v in enumerate(d["home"])]
    for key in ("centre_of_mass", "winch_radius"):
        if key in d:
            d[key] = (np.asarray(d[key]) * s).tolist()
    if "inertia" in d:
        d["inertia"] = (np.asarray(d["inertia"]) * s * s).tolist()
    for key in ("frame_pulleys", "platform_pulleys"):
        if key in d:
            d[key] = dict(d[key], radius=(np.asarray(d[key]["radius"]) * s).tolist())
    return cdpr.Robot.from_dict(d)


@pytest.mark.parametrize("name, model, pose", [
    ("example_6dof", "point", [0.55, -0.75, 1.85, -0.25, 0.3, 0.03]),
    ("seed_spatial", "pulley", [0.05, -0.04, 0.32, 0.1]),
])
def test_fk_of_ik_is_the_pose_in_any_unit(name, model, pose):
    robot = getattr(presets, name)()
    positions = 3
    for s in SCALES:
        big = scaled(robot, s)
        assert big.length_scale == pytest.approx(s * robot.length_scale, rel=1e-14)
        truth = np.array([v * s if k < positions else v for k, v in enumerate(pose)])
        fk = big.forward_kinematics(big.cable_lengths(truth, model=model), model=model)
        assert fk.converged, (s, fk)
        assert fk.residual <= 1e-10 * big.length_scale, (s, fk)
        np.testing.assert_allclose(fk.pose[:positions], truth[:positions], rtol=0, atol=1e-8 * big.length_scale)
        np.testing.assert_allclose(fk.pose[positions:], truth[positions:], rtol=0, atol=1e-8)


def test_lengths_no_pose_produces_are_not_converged_in_any_unit():
    robot = presets.example_6dof()
    for s in SCALES:
        big = scaled(robot, s)
        lengths = big.cable_lengths(big.home)
        lengths[0] *= 1.05
        fk = big.forward_kinematics(lengths, guess=big.home)
        # The least-squares miss is the same fraction of the robot's size at every scale, far
        # above the default max_residual of 1e-3·min(L, 1 m).
        assert fk.residual > 1e-3 * min(big.length_scale, 1.0), (s, fk)
        assert not fk.converged, (s, fk)


def crossed_planar_robot(layer=None, diameter=0.0):
    """2T: cables 0 and 1 cross at the origin (along y = x and y = −x), 2 and 3 cross nothing."""
    cables = None if layer is None and diameter == 0.0 else cdpr.Cables(diameter=diameter, layer=layer)
    return cdpr.Robot(motion="2T", frame_anchors=[[-1, -1], [1, -1], [-1, 1], [1, 1]],
                      platform_anchors=[[0.1, 0.1], [-0.1, 0.1], [-0.1, 0.2], [0.1, 0.2]], cables=cables)


def test_crossed_planar_cables_pass_each_other_in_different_layers():
    flat = crossed_planar_robot()
    result = flat.interference([0.0, 0.0])
    assert not result.free and [list(p) for p in result.cable_pairs] == [[0, 1]]
    robot = crossed_planar_robot(layer=[0.01, -0.01, 0.0, 0.0], diameter=0.005)
    result = robot.interference([0.0, 0.0], margin=0.001)
    assert result.free
    # Parallel planes 0.02 apart whose projections cross: the spans are 0.02 apart.
    assert result.distances[0, 1] == pytest.approx(0.02, abs=1e-15)
    # Cables 0 and 2: (−0.1, 0.2) is 0.3/√2 from the line y = x in the plane, and 0.01 out of it.
    assert result.distances[0, 2] == pytest.approx(math.hypot(0.3 / math.sqrt(2), 0.01), abs=1e-15)
    assert result.clearance == pytest.approx(0.02 - 0.005 - 0.001, abs=1e-15)
    np.testing.assert_array_equal(robot.clearance(np.zeros((3, 2)), margin=0.001), np.full(3, result.clearance))
    assert robot.interference_free(np.zeros((2, 2)), margin=0.001).all()
    thick = crossed_planar_robot(layer=[0.01, -0.01, 0.0, 0.0], diameter=0.025)
    assert thick.interference([0.0, 0.0]).clearance == pytest.approx(0.02 - 0.025, abs=1e-15)


def test_layers_are_cables_and_robot_file_keys():
    cables = cdpr.Cables(layer=[0.0, 0.01, 0.0, -0.01])
    np.testing.assert_array_equal(cables.layer, [0.0, 0.01, 0.0, -0.01])
    assert cdpr.Cables().layer == 0.0 and "layer" not in repr(cdpr.Cables())
    assert "layer=[0.0, 0.01, 0.0, -0.01]" in repr(cables)
    assert pickle.loads(pickle.dumps(cables)) == cables and cables != cdpr.Cables()
    robot = crossed_planar_robot(layer=[0.01, -0.01, 0.0, 0.0])
    again = cdpr.Robot.from_toml(robot.to_toml())
    np.testing.assert_array_equal(again.cables.layer, [0.01, -0.01, 0.0, 0.0])
    for bad, match in ((math.nan, "layer: must be finite"), ([0.0, math.inf], "layer: must be finite")):
        with pytest.raises(cdpr.InvalidInputError, match=match):
            cdpr.Cables(layer=bad)
    with pytest.raises(ValueError, match=r"cables.layer\[1\].*spatial"):
        cdpr.Robot(motion="3T", frame_anchors=np.eye(3), platform_anchors=np.zeros((3, 3)),
                   cables=cdpr.Cables(layer=[0.0, 0.1, 0.0]))


def test_the_workspace_answer_says_why_crossed_planar_cables_interfere(tmp_path, capsys):
    flat = tmp_path / "planar4.toml"
    flat.write_text(crossed_planar_robot().to_toml())
    code = main(["workspace", str(flat), "--interference", "--resolution", "0.05"])
    err = capsys.readouterr().err
    assert code != 0 and "crossed cables always meet" in err and "layer" in err, err
    layered = tmp_path / "layered.toml"
    layered.write_text(crossed_planar_robot(layer=[0.01, -0.01, 0.0, 0.0]).to_toml())
    main(["workspace", str(layered), "--interference", "--resolution", "0.05"])
    assert "crossed cables always meet" not in capsys.readouterr().err
