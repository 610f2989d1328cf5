"""ODrive motor controllers on a CAN bus (CANSimple, firmware 0.5.x or 0.6.x), one axis per winch.

Needs the ``can`` extra (``pip install 'cdpr[can]'``: python-can). The bus is any python-can bus:
``can.Bus(interface="socketcan", channel="can0")`` on a robot, ``can.Bus(interface="virtual",
channel=...)`` for a dry run against :class:`~cdpr.hardware.SimulatedODrive`.

Units between the loop and a node, per winch i (r the drum radius, G the gear ratio from motor to
drum, s = ±1 the direction that winds cable in):

- winch angle α = s·2π·turns / G; winch rate α̇ = s·2π·(turns/s) / G;
- winch torque τ = s·G·τ_motor; a tension command T is sent as the motor torque s·r·T / G.

The conventions' sign holds: positive winch torque winds cable in and raises α.
"""

from __future__ import annotations

import array
import math
import struct

import numpy as np

from .. import _core
from ..errors import HardwareError, InvalidInputError
from . import cansimple as cs
from .base import Hardware, hold_values

__all__ = ["ODriveCAN", "HEARTBEAT_TIMEOUT"]

#: How long a node may stay silent before the loop stops: 2.5 heartbeat periods at ODrive's default
#: ``heartbeat_rate_ms`` = 100 (one lost heartbeat is tolerated, two are not).
HEARTBEAT_TIMEOUT = 2.5 * cs.HEARTBEAT_PERIOD

_CONTROL_MODE = {
    "tension": cs.ControlMode.TORQUE_CONTROL,
    "torque": cs.ControlMode.TORQUE_CONTROL,
    "position": cs.ControlMode.POSITION_CONTROL,
    "velocity": cs.ControlMode.VELOCITY_CONTROL,
}
_SETPOINT = {
    "tension": cs.Cmd.SET_INPUT_TORQUE,
    "torque": cs.Cmd.SET_INPUT_TORQUE,
    "position": cs.Cmd.SET_INPUT_POS,
    "velocity": cs.Cmd.SET_INPUT_VEL,
}
_F32_4X = struct.Struct("<f4x")
_FF = struct.Struct("<ff")
_POS = struct.Struct("<fhh")
_TWO_PI = 2.0 * math.pi
_isfinite = math.isfinite
_HEARTBEAT = int(cs.Cmd.HEARTBEAT)


def per_cable(name: str, value, n: int, *, positive: bool = True) -> np.ndarray:
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() if np.ndim(value) == 0 else np.asarray(value, dtype=float)
    if a.shape != (n,):
        raise InvalidInputError(f"{name}: expected one value or {n}, got shape {a.shape}")
    if not np.isfinite(a).all() or (positive and not (a > 0).all()):
        raise InvalidInputError(f"{name}: must be finite{' and > 0' if positive else ''}, got {a.tolist()}")
    return a


def check_node_ids(node_ids) -> tuple[int, ...]:
    ids = tuple(int(i) for i in node_ids)
    if not ids:
        raise InvalidInputError("node_ids: give one node id per cable")
    if any(not 0 <= i <= cs.MAX_NODE_ID for i in ids):
        raise InvalidInputError(f"node_ids: must be in 0..{cs.MAX_NODE_ID}, got {list(ids)}")
    if len(set(ids)) != len(ids):
        raise InvalidInputError(f"node_ids: must be distinct, got {list(ids)}")
    return ids


def check_directions(directions, n: int) -> np.ndarray:
    d = np.ones(n) if directions is None else np.asarray(directions, dtype=float)
    if d.shape != (n,) or not np.isin(d, (-1.0, 1.0)).all():
        raise InvalidInputError(f"directions: must be {n} values of +1 or -1, got {directions!r}")
    return d


class ODriveCAN(Hardware):
    """One ODrive axis per cable, ``node_ids[i]`` driving cable i.

    ``radius`` is the drum radius (m), ``gear_ratio`` the motor turns per drum turn, ``directions``
    the sign (+1/−1) of a motor turn that winds cable in, ``t_min`` the tension the safe state holds
    (N) — each a scalar or one per cable. ``firmware`` is ``"0.5"`` or ``"0.6"`` (the heartbeat's
    layout and error names). ``mode`` is the drive mode the controller writes: tension (sent as
    torque), torque, position or velocity.

    ``activate()`` sets each axis's controller mode and closed-loop control, and waits up to
    ``activate_timeout`` seconds for each node to report it. ``read`` waits up to
    ``estimate_timeout`` seconds for every node's encoder estimate since the last read; a node whose
    last heartbeat is older than ``heartbeat_timeout`` seconds of loop time, a heartbeat with an axis
    error, or an axis that left closed-loop control stops the loop (:class:`HardwareError`, with the
    error's names). The safe state holds each live axis: the last position (position mode) or the
    torque of ``t_min`` (the other modes). ``release()`` sets the axes idle, which lets the cables
    go slack: only once the platform rests on something.
    """

    command_modes = ("tension", "torque", "position", "velocity")

    def __init__(self, bus, node_ids, *, radius, t_min, gear_ratio=1.0, directions=None, firmware: str = "0.6",
                 mode: str = "torque", heartbeat_timeout: float = HEARTBEAT_TIMEOUT, estimate_timeout: float = 0.01,
                 activate_timeout: float = 1.0, realtime: bool = True):
        self.node_ids = check_node_ids(node_ids)
        n = len(self.node_ids)
        if firmware not in cs.FIRMWARES:
            raise InvalidInputError(f"firmware: must be one of {cs.FIRMWARES}, got {firmware!r}")
        for name, value in (("heartbeat_timeout", heartbeat_timeout), ("estimate_timeout", estimate_timeout),
                            ("activate_timeout", activate_timeout)):
            if not (math.isfinite(float(value)) and float(value) > 0):
                raise InvalidInputError(f"{name}: must be finite and > 0, got {value!r}")
        for name in ("send", "recv"):
            if not callable(getattr(bus, name, None)):
                raise InvalidInputError(f"bus: has no {name}() (expected a python-can bus)")
        self.bus = bus
        self.firmware = firmware
        self.radius = per_cable("radius", radius, n)
        self.gear_ratio = per_cable("gear_ratio", gear_ratio, n)
        self.t_min = per_cable("t_min", t_min, n, positive=False)
        self.directions = check_directions(directions, n)
        self.heartbeat_timeout = float(heartbeat_timeout)
        self.estimate_timeout = float(estimate_timeout)
        self.activate_timeout = float(activate_timeout)
        self.realtime = bool(realtime)
        self._index = {node: i for i, node in enumerate(self.node_ids)}
        self._estimate_ids = {cs.frame_id(node, cs.Cmd.GET_ENCODER_ESTIMATES): i for i, node in enumerate(self.node_ids)}
        # turns → winch angle, and winch torque → motor torque, per cable
        self._angle_per_turn = self.directions * _TWO_PI / self.gear_ratio
        self._motor_per_winch = self.directions / self.gear_ratio
        # Per-node state the loop touches one element at a time: Python lists and arrays, which do
        # that several times faster than NumPy; the estimates' NumPy views share their memory.
        self._positions = array.array("d", bytes(8 * n))  # turns
        self._velocities = array.array("d", bytes(8 * n))  # turns/s
        self._position_view = np.frombuffer(self._positions)
        self._velocity_view = np.frombuffer(self._velocities)
        self._angles = np.zeros(n)
        self._rates = np.zeros(n)
        self._fresh = [False] * n  # an estimate arrived since the last read
        self._heartbeat = [-math.inf] * n  # loop time of each node's last heartbeat
        # motor torque per newton of tension, and per winch N·m (lists: the loop multiplies one by one)
        self._tension_torque = (self.radius * self._motor_per_winch).tolist()
        self._motor_per_winch_list = self._motor_per_winch.tolist()
        self._stale = [False] * n
        self._axis_state = [cs.AxisState.UNDEFINED] * n
        self._clock = 0.0
        self._messages = self._preallocate()
        super().__init__(n, mode)

    def _preallocate(self):
        import can

        def message(node, cmd, remote=False):
            return can.Message(arbitration_id=cs.frame_id(node, cmd), data=bytearray(0 if remote else 8),
                               is_extended_id=False, is_remote_frame=remote, dlc=8)

        # keyed by drive mode (a str hashes faster than the enum of its command)
        return {mode: [message(node, cmd) for node in self.node_ids] for mode, cmd in _SETPOINT.items()}

    # -- lifecycle -------------------------------------------------------------------------

    def _send(self, node: int, cmd: int, payload: bytes = b"") -> None:
        import can

        self.bus.send(can.Message(arbitration_id=cs.frame_id(node, cmd), data=payload, is_extended_id=False))

    def _configure(self) -> None:
        for node in self.node_ids:
            self._send(node, cs.Cmd.CLEAR_ERRORS, b"\x00" if self.firmware == "0.6" else b"")
            self._send(node, cs.Cmd.SET_CONTROLLER_MODE,
                       cs.encode_set_controller_mode(_CONTROL_MODE[self.mode], cs.InputMode.PASSTHROUGH))

    def _activate(self) -> None:
        for node in self.node_ids:
            self._send(node, cs.Cmd.SET_CONTROLLER_MODE,
                       cs.encode_set_controller_mode(_CONTROL_MODE[self.mode], cs.InputMode.PASSTHROUGH))
            self._send(node, cs.Cmd.SET_AXIS_STATE, cs.encode_set_axis_state(cs.AxisState.CLOSED_LOOP_CONTROL))
        self._fresh[:] = self._stale
        self._receive(self.activate_timeout, activating=True)
        missing = [node for node, s in zip(self.node_ids, self._axis_state) if s != cs.AxisState.CLOSED_LOOP_CONTROL]
        if missing:
            raise HardwareError(f"activate: nodes {missing} did not enter closed-loop control within "
                                f"{self.activate_timeout} s")
        if not all(self._fresh):
            stale = [node for node, fresh in zip(self.node_ids, self._fresh) if not fresh]
            raise HardwareError(f"activate: no encoder estimate from nodes {stale} within {self.activate_timeout} s")
        self._heartbeat[:] = [0.0] * self.n_cables  # the loop's clock starts now

    def _switch_mode(self, mode: str) -> None:
        for node in self.node_ids:
            self._send(node, cs.Cmd.SET_CONTROLLER_MODE,
                       cs.encode_set_controller_mode(_CONTROL_MODE[mode], cs.InputMode.PASSTHROUGH))

    def release(self) -> None:
        """Sets every axis idle (the motors stop holding: the cables go slack)."""
        for node in self.node_ids:
            self._send(node, cs.Cmd.SET_AXIS_STATE, cs.encode_set_axis_state(cs.AxisState.IDLE))
        self._state = "inactive" if self._state == "active" else self._state

    # -- the loop --------------------------------------------------------------------------

    def _handle(self, msg, *, checking: bool = True) -> None:
        """A frame other than an encoder estimate: heartbeats are checked, the rest is ignored."""
        if msg.is_extended_id or msg.is_error_frame or msg.is_remote_frame:
            return
        arbitration_id = msg.arbitration_id
        i = self._index.get(arbitration_id >> 5)
        if i is None or arbitration_id & 0x1F != _HEARTBEAT:
            return
        node = self.node_ids[i]
        error, state, _ = cs.decode_heartbeat(msg.data, firmware=self.firmware)
        self._heartbeat[i] = self._clock
        self._axis_state[i] = state
        if error:
            names = ", ".join(cs.axis_error_names(error, self.firmware))
            raise HardwareError(f"node {node} (cable {i}): axis error {error:#010x} ({names})")
        if checking and state != cs.AxisState.CLOSED_LOOP_CONTROL:
            raise HardwareError(f"node {node} (cable {i}): the axis left closed-loop control (state {state.name})")

    def _receive(self, timeout: float, *, activating: bool = False) -> None:
        """Takes the bus's frames until it is drained and every node has sent an encoder estimate
        (and, ``activating``, reports closed-loop control), or until ``timeout`` seconds have passed.
        Encoder estimates, the loop's common frame, are decoded here; the rest go to ``_handle``."""
        import time as _wall

        recv, fresh, estimates = self.bus.recv, self._fresh, self._estimate_ids
        positions, velocities, unpack = self._positions, self._velocities, _FF.unpack_from
        deadline = None
        while True:
            msg = recv(0.0)
            if msg is None:
                if all(fresh) and not (activating and any(s != cs.AxisState.CLOSED_LOOP_CONTROL
                                                          for s in self._axis_state)):
                    return
                if deadline is None:
                    deadline = _wall.monotonic() + timeout
                remaining = deadline - _wall.monotonic()
                if remaining <= 0:
                    return
                msg = recv(remaining)
                if msg is None:
                    continue
            i = estimates.get(msg.arbitration_id)
            if i is None or msg.is_extended_id or msg.is_error_frame or msg.is_remote_frame:
                self._handle(msg, checking=not activating)
                continue
            data = msg.data
            if len(data) != 8:
                raise cs.ProtocolError(f"node {self.node_ids[i]}: encoder estimates: expected 8 data bytes, "
                                       f"got {len(data)}")
            pos, vel = unpack(data)
            if not (_isfinite(pos) and _isfinite(vel)):
                raise cs.ProtocolError(f"node {self.node_ids[i]}: encoder estimates are not finite")
            positions[i] = pos
            velocities[i] = vel
            fresh[i] = True

    def _read(self, time: float, period: float):
        self._clock = time
        self._receive(self.estimate_timeout)
        oldest = min(self._heartbeat)
        if time - oldest > self.heartbeat_timeout:
            i = self._heartbeat.index(oldest)
            raise HardwareError(f"node {self.node_ids[i]} (cable {i}): no heartbeat for "
                                f"{time - oldest:.3f} s (timeout {self.heartbeat_timeout} s)")
        fresh = self._fresh
        if not all(fresh):
            i = fresh.index(False)
            raise HardwareError(f"node {self.node_ids[i]} (cable {i}): no encoder estimate within "
                                f"{self.estimate_timeout} s")
        fresh[:] = self._stale  # an estimate counts for one read
        scale = self._angle_per_turn
        np.multiply(self._position_view, scale, out=self._angles)
        np.multiply(self._velocity_view, scale, out=self._rates)
        return _core.Measurement(self._angles, rates=self._rates, time=time)  # copies both

    def _write(self, time: float, period: float, command) -> None:
        mode = self.mode
        if mode in ("tension", "torque"):  # the feed-forward is unused: a torque frame has none
            self._send_setpoints(mode, command.values, None)
        else:
            self._send_setpoints(mode, command.values, command.feedforward)

    def _send_setpoints(self, mode: str, values: np.ndarray, feedforward: np.ndarray | None) -> None:
        messages = self._messages[mode]
        send = self.bus.send
        if mode in ("tension", "torque"):
            scale = self._tension_torque if mode == "tension" else self._motor_per_winch_list
            pack = _F32_4X.pack_into
            for msg, value, k in zip(messages, values.tolist(), scale):
                pack(msg.data, 0, value * k)
                send(msg)
        elif mode == "position":
            turns = values / self._angle_per_turn
            ff = np.rint(np.asarray(feedforward, dtype=float) * self._motor_per_winch * 1000.0)
            if np.abs(ff).max(initial=0.0) > 32767:
                raise HardwareError("write: a torque feed-forward exceeds the position frame's ±32.767 N·m")
            for msg, p, f in zip(messages, turns.tolist(), ff.astype(int).tolist()):
                _POS.pack_into(msg.data, 0, p, 0, f)
                send(msg)
        else:
            vel = values / self._angle_per_turn
            ff = np.asarray(feedforward, dtype=float) * self._motor_per_winch
            for msg, v, f in zip(messages, vel.tolist(), ff.tolist()):
                _FF.pack_into(msg.data, 0, v, f)
                send(msg)

    def _safe_stop(self) -> None:
        angles = self._position_view * self._angle_per_turn
        values, feedforward = hold_values(self.mode, angles, self.radius, self.t_min)
        self._send_setpoints(self.mode, values, feedforward)
