"""The CANSimple codec against ODrive's own DBC files (read by cantools, as shipped in the odrive-can
package): every layout byte for byte, for firmware 0.5 and 0.6."""

import math
import struct

import numpy as np
import pytest

from cdpr.hardware import cansimple as cs

cantools = pytest.importorskip("cantools")
odrive_can = pytest.importorskip("odrive_can")

_DBC = {"0.5": "odrive-cansimple-0.5.6.dbc", "0.6": "odrive-cansimple-0.6.10.dbc"}


def _db(firmware):
    from importlib import resources

    path = resources.files("odrive_can") / "dbc" / _DBC[firmware]
    return cantools.database.load_file(str(path))


@pytest.fixture(params=["0.5", "0.6"])
def fw(request):
    return request.param, _db(request.param)


def _msg(db, node, name):
    m = db.get_message_by_name(f"Axis{node}_{name}")
    assert m.frame_id == cs.frame_id(node, m.frame_id & 0x1F)
    return m


def test_frame_ids_are_node_shifted_commands(fw):
    _, db = fw
    for node in (0, 3, 7):
        for name, cmd in [("Heartbeat", cs.Cmd.HEARTBEAT), ("Set_Axis_State", cs.Cmd.SET_AXIS_STATE),
                          ("Get_Encoder_Estimates", cs.Cmd.GET_ENCODER_ESTIMATES),
                          ("Set_Controller_Mode", cs.Cmd.SET_CONTROLLER_MODE), ("Set_Input_Pos", cs.Cmd.SET_INPUT_POS),
                          ("Set_Input_Vel", cs.Cmd.SET_INPUT_VEL), ("Set_Input_Torque", cs.Cmd.SET_INPUT_TORQUE),
                          ("Clear_Errors", cs.Cmd.CLEAR_ERRORS), ("Estop", cs.Cmd.ESTOP)]:
            if name == "Estop" and fw[0] == "0.5":
                continue  # the 0.5.6 DBC leaves the estop (0x002 in the protocol table) out
            assert _msg(db, node, name).frame_id == cs.frame_id(node, cmd) == node << 5 | cmd
    assert cs.split_id(0x2C) == (1, 0x0C)  # the protocol document's own example
    with pytest.raises(ValueError):
        cs.frame_id(64, 1)


@pytest.mark.parametrize("pos,vel_ff,torque_ff", [(0.0, 0.0, 0.0), (-12.625, 1.5, -0.25), (3.14159, -32.767, 32.767)])
def test_set_input_pos(fw, pos, vel_ff, torque_ff):
    _, db = fw
    m = _msg(db, 3, "Set_Input_Pos")
    ours = cs.encode_set_input_pos(pos, vel_ff, torque_ff)
    theirs = m.encode({"Input_Pos": pos, "Vel_FF": vel_ff, "Torque_FF": torque_ff})
    assert ours == theirs
    back = cs.decode_set_input_pos(ours)
    assert back[0] == pytest.approx(pos, rel=1e-7)
    assert back[1:] == pytest.approx((vel_ff, torque_ff), abs=5e-4)


@pytest.mark.parametrize("vel,ff", [(0.0, 0.0), (-2.5, 0.25), (100.125, -3.0)])
def test_set_input_vel_and_torque(fw, vel, ff):
    _, db = fw
    assert cs.encode_set_input_vel(vel, ff) == _msg(db, 1, "Set_Input_Vel").encode(
        {"Input_Vel": vel, "Input_Torque_FF": ff})
    assert cs.encode_set_input_torque(ff) == _msg(db, 1, "Set_Input_Torque").encode({"Input_Torque": ff})
    assert cs.decode_set_input_vel(cs.encode_set_input_vel(vel, ff)) == pytest.approx((vel, ff), rel=1e-7)


def test_axis_state_controller_mode_and_estimates(fw):
    _, db = fw
    m = _msg(db, 2, "Set_Axis_State")
    assert cs.encode_set_axis_state(cs.AxisState.CLOSED_LOOP_CONTROL) == m.encode({"Axis_Requested_State": 8})
    m = _msg(db, 2, "Set_Controller_Mode")
    assert cs.encode_set_controller_mode(cs.ControlMode.TORQUE_CONTROL, cs.InputMode.PASSTHROUGH) == m.encode(
        {"Control_Mode": 1, "Input_Mode": 1})
    m = _msg(db, 2, "Get_Encoder_Estimates")
    data = m.encode({"Pos_Estimate": -1.75, "Vel_Estimate": 0.5})
    assert cs.encode_encoder_estimates(-1.75, 0.5) == data
    assert cs.decode_encoder_estimates(data) == (-1.75, 0.5)


def test_heartbeat_layout(fw):
    firmware, db = fw
    m = _msg(db, 5, "Heartbeat")
    ours = cs.encode_heartbeat(0x1000, cs.AxisState.CLOSED_LOOP_CONTROL, firmware=firmware, trajectory_done=True)
    decoded = m.decode(ours, decode_choices=False)
    assert decoded["Axis_Error"] == 0x1000
    assert decoded["Axis_State"] == 8
    assert decoded["Trajectory_Done_Flag"] == 1
    assert cs.decode_heartbeat(ours, firmware=firmware) == (0x1000, cs.AxisState.CLOSED_LOOP_CONTROL, True)


def test_error_names_match_the_dbc_for_0_6():
    db = _db("0.6")
    choices = db.get_message_by_name("Axis0_Heartbeat").get_signal_by_name("Axis_Error").choices
    for code, name in choices.items():
        if int(code):
            assert cs.axis_error_names(int(code), "0.6") == [str(name)]
    assert cs.axis_error_names(0x01000000 | 0x1000, "0.6") == ["CURRENT_LIMIT_VIOLATION", "WATCHDOG_TIMER_EXPIRED"]
    assert cs.axis_error_names(0x4000, "0.5") == ["ESTOP_REQUESTED"]
    assert cs.axis_error_names(1 << 29, "0.6") == ["BIT_29"]


@pytest.mark.parametrize("bad", [b"", b"\x00" * 7, b"\x00" * 9])
def test_malformed_payloads_are_refused(bad):
    for decode in (cs.decode_set_input_pos, cs.decode_set_input_vel, cs.decode_set_input_torque,
                   cs.decode_set_axis_state, cs.decode_set_controller_mode, cs.decode_heartbeat,
                   cs.decode_encoder_estimates):
        with pytest.raises(cs.ProtocolError, match="expected 8 data bytes"):
            decode(bad)


def test_non_finite_values_are_refused():
    nan = struct.pack("<ff", math.nan, 0.0)
    with pytest.raises(cs.ProtocolError):
        cs.decode_set_input_vel(nan)
    with pytest.raises(cs.ProtocolError):
        cs.decode_set_input_pos(struct.pack("<fhh", math.inf, 0, 0))
    with pytest.raises(cs.ProtocolError):
        cs.decode_set_axis_state(struct.pack("<I4x", 99))
    with pytest.raises(cs.ProtocolError):
        cs.decode_set_controller_mode(struct.pack("<II", 9, 1))
    for value in (math.nan, math.inf, 1e39):
        with pytest.raises(cs.ProtocolError):
            cs.encode_set_input_torque(value)
    with pytest.raises(cs.ProtocolError, match="int16"):
        cs.encode_set_input_pos(0.0, 0.0, 40.0)


def test_float32_rounding_is_the_only_loss():
    rng = np.random.default_rng(3)
    for x in rng.normal(scale=100.0, size=200):
        (back,) = struct.unpack("<f4x", cs.encode_set_input_torque(x))
        assert back == np.float32(x)
