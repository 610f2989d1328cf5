"""Simulated ODrive nodes on a CAN bus, with a :class:`cdpr.Plant` behind them: a dry run of an
:class:`~cdpr.hardware.ODriveCAN` set-up without motors.

Each node answers the documented CANSimple frames (ids, byte layout, little endian). The nodes step
the plant in lock-step with the master: once every node has received its setpoint for a period,
the plant advances by ``period`` seconds with those setpoints (the zero-order hold), and every node
sends its encoder estimate; heartbeats go out every ``heartbeat_period`` seconds of plant time, and
at once on a change of state. A frame that does not follow the protocol (a wrong length, a
non-finite value, an unknown state or mode, a setpoint outside closed-loop control or in another
control mode) is refused: it changes nothing and is listed in ``rejected``.

The plant's drive mode must be the axes' control mode: torque, position (the plant's own servo stands
for the ODrive's) or velocity. Setpoints are converted with the same ``radius``-free mapping as
:class:`~cdpr.hardware.ODriveCAN` (``gear_ratio``, ``directions``).
"""

from __future__ import annotations

import math
import threading

import numpy as np

from .. import _core
from ..errors import InvalidInputError
from . import cansimple as cs
from .odrive import check_directions, check_node_ids, per_cable

__all__ = ["SimulatedODrive"]

_MODES = {
    cs.ControlMode.TORQUE_CONTROL: "torque",
    cs.ControlMode.POSITION_CONTROL: "position",
    cs.ControlMode.VELOCITY_CONTROL: "velocity",
}
_SETPOINT_MODE = {
    cs.Cmd.SET_INPUT_TORQUE: cs.ControlMode.TORQUE_CONTROL,
    cs.Cmd.SET_INPUT_POS: cs.ControlMode.POSITION_CONTROL,
    cs.Cmd.SET_INPUT_VEL: cs.ControlMode.VELOCITY_CONTROL,
}


class SimulatedODrive:
    """Simulated ODrive axes ``node_ids`` (one per cable of ``plant``) listening on ``bus``.

    ``threaded=True`` (the default) answers frames from a python-can ``Notifier`` thread; with
    ``threaded=False`` call :meth:`process` to handle the frames waiting on the bus. Faults for tests
    and rehearsals: :meth:`stop_heartbeat` and :meth:`inject_error`. :meth:`close` stops the node.
    """

    def __init__(self, bus, node_ids, plant, *, gear_ratio=1.0, directions=None, firmware: str = "0.6",
                 period: float = 0.001, heartbeat_period: float = cs.HEARTBEAT_PERIOD, threaded: bool = True):
        self.node_ids = check_node_ids(node_ids)
        n = len(self.node_ids)
        if n != plant.robot.n_cables:
            raise InvalidInputError(f"node_ids: the plant has {plant.robot.n_cables} cables, got {n} node ids")
        if plant.drive not in ("torque", "position", "velocity"):
            raise InvalidInputError(f"plant: an ODrive drives torque, position or velocity; the plant's drive is "
                                    f"{plant.drive!r}")
        if firmware not in cs.FIRMWARES:
            raise InvalidInputError(f"firmware: must be one of {cs.FIRMWARES}, got {firmware!r}")
        for name, value in (("period", period), ("heartbeat_period", heartbeat_period)):
            if not (math.isfinite(float(value)) and float(value) > 0):
                raise InvalidInputError(f"{name}: must be finite and > 0, got {value!r}")
        self.bus = bus
        self.plant = plant
        self.firmware = firmware
        self.period = float(period)
        self.heartbeat_period = float(heartbeat_period)
        self.gear_ratio = per_cable("gear_ratio", gear_ratio, n)
        self.directions = check_directions(directions, n)
        self._angle_per_turn = self.directions * 2.0 * math.pi / self.gear_ratio
        self._winch_per_motor = self.directions * self.gear_ratio
        self._index = {node: i for i, node in enumerate(self.node_ids)}
        self.axis_state = [cs.AxisState.IDLE] * n
        self.control_mode = [cs.ControlMode.POSITION_CONTROL] * n  # ODrive's default
        self.axis_error = [0] * n
        self.heartbeat_enabled = [True] * n
        self.rejected: list[tuple[int, str]] = []
        self.steps = 0
        self._setpoint = np.zeros(n)
        self._feedforward = np.zeros(n)
        self._pending = np.zeros(n, dtype=bool)
        self._next_heartbeat = 0.0
        self._lock = threading.Lock()
        self._notifier = None
        if threaded:
            import can

            self._notifier = can.Notifier(bus, [self._on_message])

    # -- faults ----------------------------------------------------------------------------

    def stop_heartbeat(self, node: int) -> None:
        """The node stops sending heartbeats (it still answers setpoints)."""
        self.heartbeat_enabled[self._node(node)] = False

    def inject_error(self, node: int, code: int) -> None:
        """The node reports axis error ``code`` in its heartbeats and drops to idle, as an ODrive does."""
        i = self._node(node)
        with self._lock:
            self.axis_error[i] = int(code)
            self.axis_state[i] = cs.AxisState.IDLE
            self._heartbeat(i)

    def close(self) -> None:
        if self._notifier is not None:
            self._notifier.stop()
            self._notifier = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def process(self, timeout: float = 0.0) -> int:
        """Handles the frames waiting on the bus (``threaded=False``); returns how many."""
        count = 0
        msg = self.bus.recv(timeout=timeout)
        while msg is not None:
            self._on_message(msg)
            count += 1
            msg = self.bus.recv(timeout=0.0)
        return count

    # -- frames ----------------------------------------------------------------------------

    def _node(self, node: int) -> int:
        if node not in self._index:
            raise InvalidInputError(f"node: {node} is not one of {list(self.node_ids)}")
        return self._index[node]

    def _send(self, i: int, cmd: int, payload: bytes) -> None:
        import can

        self.bus.send(can.Message(arbitration_id=cs.frame_id(self.node_ids[i], cmd), data=payload,
                                  is_extended_id=False))

    def _heartbeat(self, i: int) -> None:
        if self.heartbeat_enabled[i]:
            self._send(i, cs.Cmd.HEARTBEAT, cs.encode_heartbeat(self.axis_error[i], self.axis_state[i],
                                                                firmware=self.firmware))

    def _estimates(self) -> None:
        m = self.plant.measure()
        turns = np.asarray(m.angles, dtype=float) / self._angle_per_turn
        rates = np.asarray(self.plant.state.rates, dtype=float) / self._angle_per_turn
        for i in range(len(self.node_ids)):
            self._send(i, cs.Cmd.GET_ENCODER_ESTIMATES, cs.encode_encoder_estimates(turns[i], rates[i]))

    def _reject(self, msg, reason: str) -> None:
        self.rejected.append((msg.arbitration_id, reason))

    def _on_message(self, msg) -> None:
        if msg.is_error_frame or msg.is_extended_id:
            return
        node, cmd = msg.arbitration_id >> 5, msg.arbitration_id & 0x1F
        i = self._index.get(node)
        if i is None:
            return
        with self._lock:
            try:
                self._dispatch(i, cmd, msg)
            except cs.ProtocolError as exc:
                self._reject(msg, str(exc))

    def _dispatch(self, i: int, cmd: int, msg) -> None:
        if msg.is_remote_frame:
            if cmd == cs.Cmd.HEARTBEAT:
                self._heartbeat(i)
            elif cmd == cs.Cmd.GET_ENCODER_ESTIMATES:
                self._estimates()
            else:
                self._reject(msg, f"remote request for command {cmd:#04x} is not answered")
            return
        data = bytes(msg.data)
        if cmd == cs.Cmd.SET_AXIS_STATE:
            state = cs.decode_set_axis_state(data)
            if state == cs.AxisState.CLOSED_LOOP_CONTROL:
                if self.axis_error[i]:
                    self._reject(msg, "closed-loop control refused: the axis has an error")
                    return
                if _MODES.get(self.control_mode[i]) != self.plant.drive:
                    self._reject(msg, f"closed-loop control refused: the control mode "
                                      f"{self.control_mode[i].name} is not the plant's drive {self.plant.drive!r}")
                    return
            elif state != cs.AxisState.IDLE:
                self._reject(msg, f"state {state.name} is not simulated")
                return
            self.axis_state[i] = state
            self._pending[i] = False
            self._heartbeat(i)
            if state == cs.AxisState.CLOSED_LOOP_CONTROL:
                self._estimates()
        elif cmd == cs.Cmd.SET_CONTROLLER_MODE:
            control, _ = cs.decode_set_controller_mode(data)
            self.control_mode[i] = control
        elif cmd in _SETPOINT_MODE:
            if cmd == cs.Cmd.SET_INPUT_TORQUE:
                setpoint, feedforward = cs.decode_set_input_torque(data), 0.0
            elif cmd == cs.Cmd.SET_INPUT_POS:
                setpoint, _, feedforward = cs.decode_set_input_pos(data)
            else:
                setpoint, feedforward = cs.decode_set_input_vel(data)
            if self.axis_state[i] != cs.AxisState.CLOSED_LOOP_CONTROL:
                self._reject(msg, f"setpoint while the axis is {self.axis_state[i].name}")
                return
            if self.control_mode[i] != _SETPOINT_MODE[cmd]:
                self._reject(msg, f"{cs.Cmd(cmd).name} in {self.control_mode[i].name}")
                return
            self._setpoint[i], self._feedforward[i] = setpoint, feedforward
            self._pending[i] = True
            if self._pending.all():
                self._advance()
        elif cmd == cs.Cmd.ESTOP:
            self.axis_error[i] |= 0x02000000 if self.firmware == "0.6" else 0x4000
            self.axis_state[i] = cs.AxisState.IDLE
            self._heartbeat(i)
        elif cmd == cs.Cmd.CLEAR_ERRORS:
            self.axis_error[i] = 0
        else:
            self._reject(msg, f"command {cmd:#04x} is not simulated")

    def _advance(self) -> None:
        """Steps the plant by one period with every node's setpoint, then reports."""
        mode = self.plant.drive
        if mode == "torque":
            values, ff = self._setpoint * self._winch_per_motor, np.zeros_like(self._setpoint)
        elif mode == "position":
            values, ff = self._setpoint * self._angle_per_turn, self._feedforward * self._winch_per_motor
        else:
            values, ff = self._setpoint * self._angle_per_turn, self._feedforward * self._winch_per_motor
        self.plant.step(_core.Command(mode, values, feedforward=ff), self.period)
        self.steps += 1
        self._pending[:] = False
        self._estimates()
        now = self.steps * self.period
        if now + 1e-12 >= self._next_heartbeat:
            self._next_heartbeat = now + self.heartbeat_period
            for i in range(len(self.node_ids)):
                self._heartbeat(i)
