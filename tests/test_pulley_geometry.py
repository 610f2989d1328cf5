"""Pulley geometry: poses where it is undefined are a GeometryError (and a \"no\" of the CLI) for
every pulley kind, and pulley cable lengths are never negative."""

import pathlib

import pytest
from hypothesis import given, settings, strategies as st

import cdpr
from conftest import cli, one_json

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def test_the_pose_with_a_negative_pulley_length_is_a_geometry_error(capsys):
    robot = cdpr.presets.seed_planar()
    # Cable 1's platform point is above and right of its pulley: the wrap would be negative.
    with pytest.raises(cdpr.GeometryError, match="cable 1: .*before its top"):
        robot.inverse_kinematics([0.258, 0.6], model="pulley")
    code, out, err = cli(capsys, "ik", "seed_planar", 0.258, 0.6, "--model", "pulley")
    assert code == 1 and out == "" and "no cable geometry" in err and "cable 1" in err
    # The point model is defined there.
    assert robot.cable_lengths([0.258, 0.6]).min() > 0


# One pose per pulley kind where the pulley geometry is undefined.
UNDEFINED = [
    ("seed_planar", (0.258, 0.6)),                                    # fixed frame pulley, wrap < 0
    ("seed_planar:reflective", (0.258, 0.6)),                         # fixed frame + platform pulleys
    ("seed_planar", (-0.283 + 0.04, 0.6 - 0.03 - 0.01)),             # inside the frame pulley
    ("seed_spatial", (-0.283 + 0.045, -0.283 + 0.0225, 0.3, 0.0)),   # on the frame swivel axis
    ("seed_spatial:reflective", (-0.283 + 0.045, -0.283 + 0.0225, 0.3, 0.0)),
]


@pytest.mark.parametrize("spec, pose", UNDEFINED)
def test_undefined_pulley_geometry_is_no_for_every_pulley_kind(capsys, spec, pose):
    name, _, design = spec.partition(":")
    robot = getattr(cdpr.presets, name)(design or "conventional")
    with pytest.raises(cdpr.GeometryError):
        robot.inverse_kinematics(pose, model="pulley")
    for command in ("ik", "tensions"):
        code, out, err = cli(capsys, command, spec, *pose, "--model", "pulley", "--json")
        assert code == 1, (command, err)
        answer = one_json(out)
        assert answer["defined"] is False and answer["feasible"] is False and "cable" in answer["error"]
        assert err.startswith(f"cdpr {command}: no: no cable geometry")


@settings(max_examples=200, deadline=None)
@given(x=st.floats(-0.34, 0.34), y=st.floats(-0.1, 0.7), design=st.sampled_from(["conventional", "reflective"]),
       r=st.floats(0.02, 0.04), crossed=st.booleans())
def test_pulley_lengths_are_never_negative(x, y, design, r, crossed):
    sense = ("ccw", "cw") if crossed else ("cw", "ccw")
    robot = cdpr.presets.seed_planar(design, **({"platform_radius": r, "platform_sense": sense}
                                                if design == "reflective" else {}))
    try:
        ik = robot.inverse_kinematics([x, y], model="pulley")
    except cdpr.GeometryError:
        return
    assert (ik.lengths >= 0).all() and (ik.free_lengths >= 0).all()


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-0.3, 0.3), y=st.floats(-0.3, 0.3), z=st.floats(-0.1, 0.7), phi=st.floats(-1.0, 1.0),
       design=st.sampled_from(["conventional", "reflective"]))
def test_swivel_pulley_lengths_are_never_negative(x, y, z, phi, design):
    robot = cdpr.presets.seed_spatial(design)
    try:
        ik = robot.inverse_kinematics([x, y, z, phi], model="pulley")
    except (cdpr.GeometryError, cdpr.ConvergenceError):
        return
    assert (ik.lengths >= 0).all() and (ik.free_lengths >= 0).all()
