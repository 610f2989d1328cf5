"""ODrive's CANSimple protocol (firmware 0.5.x and 0.6.x): frame ids, payload layouts, enums and
error names.

A frame's 11-bit id is ``node_id << 5 | cmd_id`` (node ids 0–63). Every multi-byte value is little
endian. The layouts below are the documented ones (ODrive's ``can-protocol`` table and its DBC files);
``tests/test_hardware_odrive.py`` checks each against the DBC through cantools.

Only what a cable robot's loop needs is here: heartbeat, estop, errors, axis state, controller mode,
position/velocity/torque inputs with feed-forward, encoder estimates, clear errors. Everything is
plain ``struct`` packing, so that encoding a loop's frames costs microseconds.
"""

from __future__ import annotations

import enum
import struct

__all__ = [
    "Cmd",
    "AxisState",
    "ControlMode",
    "InputMode",
    "FIRMWARES",
    "HEARTBEAT_PERIOD",
    "MAX_NODE_ID",
    "frame_id",
    "split_id",
    "axis_error_names",
    "ProtocolError",
    "encode_set_axis_state",
    "encode_set_controller_mode",
    "encode_set_input_pos",
    "encode_set_input_vel",
    "encode_set_input_torque",
    "encode_heartbeat",
    "encode_encoder_estimates",
    "decode_heartbeat",
    "decode_encoder_estimates",
    "decode_set_axis_state",
    "decode_set_controller_mode",
    "decode_set_input_pos",
    "decode_set_input_vel",
    "decode_set_input_torque",
]

#: Largest node id of an 11-bit CANSimple id.
MAX_NODE_ID = 0x3F
#: The firmware families whose layouts this module knows.
FIRMWARES = ("0.5", "0.6")
#: The heartbeat's default period (``heartbeat_rate_ms`` = 100), seconds.
HEARTBEAT_PERIOD = 0.100


class ProtocolError(ValueError):
    """A frame that does not follow the protocol (wrong length, unknown id, non-finite value)."""


class Cmd(enum.IntEnum):
    """Command ids (the low 5 bits of a frame id)."""

    HEARTBEAT = 0x01
    ESTOP = 0x02
    GET_ERROR = 0x03  # 0.6: active errors + disarm reason; 0.5: motor error
    SET_AXIS_STATE = 0x07
    GET_ENCODER_ESTIMATES = 0x09
    SET_CONTROLLER_MODE = 0x0B
    SET_INPUT_POS = 0x0C
    SET_INPUT_VEL = 0x0D
    SET_INPUT_TORQUE = 0x0E
    CLEAR_ERRORS = 0x18


class AxisState(enum.IntEnum):
    UNDEFINED = 0
    IDLE = 1
    STARTUP_SEQUENCE = 2
    FULL_CALIBRATION_SEQUENCE = 3
    MOTOR_CALIBRATION = 4
    SENSORLESS_CONTROL = 5
    ENCODER_INDEX_SEARCH = 6
    ENCODER_OFFSET_CALIBRATION = 7
    CLOSED_LOOP_CONTROL = 8
    LOCKIN_SPIN = 9
    ENCODER_DIR_FIND = 10
    HOMING = 11
    ENCODER_HALL_POLARITY_CALIBRATION = 12
    ENCODER_HALL_PHASE_CALIBRATION = 13
    ANTICOGGING_CALIBRATION = 14


class ControlMode(enum.IntEnum):
    VOLTAGE_CONTROL = 0
    TORQUE_CONTROL = 1
    VELOCITY_CONTROL = 2
    POSITION_CONTROL = 3


class InputMode(enum.IntEnum):
    INACTIVE = 0
    PASSTHROUGH = 1
    VEL_RAMP = 2
    POS_FILTER = 3
    MIX_CHANNELS = 4
    TRAP_TRAJ = 5
    TORQUE_RAMP = 6
    MIRROR = 7
    TUNING = 8


# The heartbeat's axis-error bits, per firmware family (0.5: ODrive.Axis.Error; 0.6: ODrive.Error).
_AXIS_ERRORS = {
    "0.5": {
        0x00000001: "INVALID_STATE",
        0x00000040: "MOTOR_FAILED",
        0x00000080: "SENSORLESS_ESTIMATOR_FAILED",
        0x00000100: "ENCODER_FAILED",
        0x00000200: "CONTROLLER_FAILED",
        0x00000800: "WATCHDOG_TIMER_EXPIRED",
        0x00001000: "MIN_ENDSTOP_PRESSED",
        0x00002000: "MAX_ENDSTOP_PRESSED",
        0x00004000: "ESTOP_REQUESTED",
        0x00020000: "HOMING_WITHOUT_ENDSTOP",
        0x00040000: "OVER_TEMP",
        0x00080000: "UNKNOWN_POSITION",
    },
    "0.6": {
        0x00000001: "INITIALIZING",
        0x00000002: "SYSTEM_LEVEL",
        0x00000004: "TIMING_ERROR",
        0x00000008: "MISSING_ESTIMATE",
        0x00000010: "BAD_CONFIG",
        0x00000020: "DRV_FAULT",
        0x00000040: "MISSING_INPUT",
        0x00000100: "DC_BUS_OVER_VOLTAGE",
        0x00000200: "DC_BUS_UNDER_VOLTAGE",
        0x00000400: "DC_BUS_OVER_CURRENT",
        0x00000800: "DC_BUS_OVER_REGEN_CURRENT",
        0x00001000: "CURRENT_LIMIT_VIOLATION",
        0x00002000: "MOTOR_OVER_TEMP",
        0x00004000: "INVERTER_OVER_TEMP",
        0x00008000: "VELOCITY_LIMIT_VIOLATION",
        0x00010000: "POSITION_LIMIT_VIOLATION",
        0x01000000: "WATCHDOG_TIMER_EXPIRED",
        0x02000000: "ESTOP_REQUESTED",
        0x04000000: "SPINOUT_DETECTED",
        0x08000000: "BRAKE_RESISTOR_DISARMED",
        0x10000000: "THERMISTOR_DISCONNECTED",
        0x40000000: "CALIBRATION_ERROR",
    },
}

_U32 = struct.Struct("<I4x")  # one u32, the frame padded to 8 bytes as in the DBC
_U32_U32 = struct.Struct("<II")
_F32 = struct.Struct("<f4x")
_F32_F32 = struct.Struct("<ff")
_F32_I16_I16 = struct.Struct("<fhh")
# Heartbeat: axis error (u32), axis state (u8), then three bytes whose meaning depends on the
# firmware (0.5: motor/encoder/controller error flags and the trajectory-done bit 7.7; 0.6: the
# procedure result and the trajectory-done bit 6.0).
_HEARTBEAT = struct.Struct("<IBBBB")
_FF_SCALE = 1000.0  # Set_Input_Pos's feed-forwards are int16 in units of 0.001
_I16 = (-32768, 32767)


def _check_firmware(firmware: str) -> str:
    if firmware not in FIRMWARES:
        raise ValueError(f"firmware: must be one of {FIRMWARES}, got {firmware!r}")
    return firmware


def frame_id(node_id: int, cmd: int) -> int:
    """The 11-bit arbitration id ``node_id << 5 | cmd``."""
    if not 0 <= node_id <= MAX_NODE_ID:
        raise ValueError(f"node_id: must be in 0..{MAX_NODE_ID}, got {node_id}")
    return (node_id << 5) | int(cmd)


def split_id(arbitration_id: int) -> tuple[int, int]:
    """(node_id, cmd_id) of an 11-bit arbitration id."""
    if not 0 <= arbitration_id <= 0x7FF:
        raise ProtocolError(f"arbitration id {arbitration_id:#x} is not an 11-bit id")
    return arbitration_id >> 5, arbitration_id & 0x1F


def axis_error_names(code: int, firmware: str = "0.6") -> list[str]:
    """The names of the bits set in a heartbeat's axis error (unknown bits as ``BIT_n``)."""
    table = _AXIS_ERRORS[_check_firmware(firmware)]
    names = []
    for bit in range(32):
        flag = 1 << bit
        if code & flag:
            names.append(table.get(flag, f"BIT_{bit}"))
    return names


def _finite_f32(name: str, value: float) -> float:
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")) or abs(value) > 3.4028234663852886e38:
        raise ProtocolError(f"{name}: must be a finite float32, got {value}")
    return value


def _ff16(name: str, value: float) -> int:
    scaled = round(_finite_f32(name, value) * _FF_SCALE)
    if not _I16[0] <= scaled <= _I16[1]:
        raise ProtocolError(f"{name}: {value} is outside the int16 range of 0.001 units (±32.767)")
    return scaled


def _payload(data, size: int, what: str) -> bytes:
    if len(data) != size:
        raise ProtocolError(f"{what}: expected {size} data bytes, got {len(data)}")
    return bytes(data)


def encode_set_axis_state(state: int) -> bytes:
    return _U32.pack(int(AxisState(state)))


def encode_set_controller_mode(control_mode: int, input_mode: int = InputMode.PASSTHROUGH) -> bytes:
    return _U32_U32.pack(int(ControlMode(control_mode)), int(InputMode(input_mode)))


def encode_set_input_pos(position: float, velocity_ff: float = 0.0, torque_ff: float = 0.0) -> bytes:
    """Position (rev, float32), velocity and torque feed-forwards (int16, 0.001 rev/s and 0.001 N·m)."""
    return _F32_I16_I16.pack(
        _finite_f32("input_pos", position), _ff16("vel_ff", velocity_ff), _ff16("torque_ff", torque_ff)
    )


def encode_set_input_vel(velocity: float, torque_ff: float = 0.0) -> bytes:
    """Velocity (rev/s) and torque feed-forward (N·m), both float32."""
    return _F32_F32.pack(_finite_f32("input_vel", velocity), _finite_f32("torque_ff", torque_ff))


def encode_set_input_torque(torque: float) -> bytes:
    """Torque (N·m, float32)."""
    return _F32.pack(_finite_f32("input_torque", torque))


def encode_heartbeat(
    axis_error: int, axis_state: int, *, firmware: str = "0.6", trajectory_done: bool = False,
    procedure_result: int = 0,
) -> bytes:
    """The node's heartbeat (what a simulated node sends)."""
    if _check_firmware(firmware) == "0.6":
        return _HEARTBEAT.pack(axis_error, int(axis_state), procedure_result, int(trajectory_done), 0)
    return _HEARTBEAT.pack(axis_error, int(axis_state), 0, 0, 0x80 if trajectory_done else 0)


def encode_encoder_estimates(position: float, velocity: float) -> bytes:
    """Position (rev) and velocity (rev/s) estimates, float32."""
    return _F32_F32.pack(_finite_f32("pos_estimate", position), _finite_f32("vel_estimate", velocity))


def decode_heartbeat(data, *, firmware: str = "0.6") -> tuple[int, AxisState, bool]:
    """(axis_error, axis_state, trajectory_done) of a heartbeat payload."""
    error, state, b5, b6, b7 = _HEARTBEAT.unpack(_payload(data, 8, "heartbeat"))
    try:
        axis_state = AxisState(state)
    except ValueError:
        raise ProtocolError(f"heartbeat: unknown axis state {state}") from None
    done = bool(b6 & 0x01) if _check_firmware(firmware) == "0.6" else bool(b7 & 0x80)
    return error, axis_state, done


def decode_encoder_estimates(data) -> tuple[float, float]:
    """(position rev, velocity rev/s)."""
    position, velocity = _F32_F32.unpack(_payload(data, 8, "encoder estimates"))
    if not (abs(position) < float("inf") and abs(velocity) < float("inf")):
        raise ProtocolError("encoder estimates: not finite")
    return position, velocity


def decode_set_axis_state(data) -> AxisState:
    (state,) = _U32.unpack(_payload(data, 8, "set_axis_state"))
    try:
        return AxisState(state)
    except ValueError:
        raise ProtocolError(f"set_axis_state: unknown state {state}") from None


def decode_set_controller_mode(data) -> tuple[ControlMode, InputMode]:
    control, inp = _U32_U32.unpack(_payload(data, 8, "set_controller_mode"))
    try:
        return ControlMode(control), InputMode(inp)
    except ValueError:
        raise ProtocolError(f"set_controller_mode: unknown mode ({control}, {inp})") from None


def decode_set_input_pos(data) -> tuple[float, float, float]:
    """(position rev, velocity_ff rev/s, torque_ff N·m)."""
    position, vel_ff, torque_ff = _F32_I16_I16.unpack(_payload(data, 8, "set_input_pos"))
    if not abs(position) < float("inf"):
        raise ProtocolError("set_input_pos: position is not finite")
    return position, vel_ff / _FF_SCALE, torque_ff / _FF_SCALE


def decode_set_input_vel(data) -> tuple[float, float]:
    velocity, torque_ff = _F32_F32.unpack(_payload(data, 8, "set_input_vel"))
    if not (abs(velocity) < float("inf") and abs(torque_ff) < float("inf")):
        raise ProtocolError("set_input_vel: not finite")
    return velocity, torque_ff


def decode_set_input_torque(data) -> float:
    (torque,) = _F32.unpack(_payload(data, 8, "set_input_torque"))
    if not abs(torque) < float("inf"):
        raise ProtocolError("set_input_torque: not finite")
    return torque
