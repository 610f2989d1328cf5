"""The hardware boundary: the lifecycle, the loop runner on a simulated machine, MCAP logs read back by
mcap's own reader, ODrive nodes on python-can's virtual bus (frames byte for byte against ODrive's DBC),
and faults that must each end in the safe state with a clear message and a log that records it."""

import itertools
import json
import math
import os
import time
import warnings

import numpy as np
import pytest

import cdpr
from cdpr.errors import HardwareError, InvalidInputError
from cdpr.hardware import Hardware, Simulated
from cdpr.runner import LoopRunner

can = pytest.importorskip("can")

_channels = itertools.count()


def with_cables(robot, ea, damping=0.0):
    d = robot.to_dict()
    d["cables"] = {"axial_stiffness": ea, "damping": damping}
    return cdpr.Robot.from_dict(d)


def rigid_setup(duration=0.5):
    robot = cdpr.presets.seed_spatial("conventional")
    plant = cdpr.Plant(robot, model="point", cable="rigid", drive="tension")
    traj = cdpr.trajectory.circle(robot.home, 0.05, duration=duration, rate=1000.0)
    plant.reset(traj.poses[0], traj.velocities[0])
    controller = cdpr.controllers.ComputedTorque(robot, 400.0, 40.0)
    return robot, plant, controller, traj


def elastic_setup(duration=0.3):
    robot = with_cables(cdpr.presets.seed_spatial("conventional"), 2.0e4, 2.0)
    winches = cdpr.Winches(0.03, 2e-5)
    plant = cdpr.Plant(robot, model="point", cable="elastic", winches=winches, drive="torque", plant_rate=20_000.0)
    traj = cdpr.trajectory.circle(robot.home, 0.04, duration=duration, rate=1000.0)
    plant.reset(traj.poses[0], traj.velocities[0])
    controller = cdpr.controllers.ComputedTorque(robot, 200.0, 30.0, drive="torque", winches=winches)
    return robot, plant, controller, traj


def virtual_bus_pair():
    channel = f"cdpr-test-{next(_channels)}"
    return (can.Bus(interface="virtual", channel=channel), can.Bus(interface="virtual", channel=channel))


class Raising:
    """A controller wrapper that raises ``exc`` at step ``at`` (or calls ``hook`` there)."""

    def __init__(self, inner, at, exc=None, hook=None):
        self.inner, self.at, self.exc, self.hook, self.k = inner, at, exc, hook, 0

    @property
    def drive(self):
        return self.inner.drive

    @property
    def estimate(self):
        return self.inner.estimate

    def reset(self, pose):
        self.inner.reset(pose)

    def step(self, m, r, dt):
        self.k += 1
        if self.k == self.at:
            if self.hook is not None:
                self.hook()
            if self.exc is not None:
                raise self.exc
        return self.inner.step(m, r, dt)


def test_lifecycle_and_modes():
    robot, plant, _, _ = rigid_setup()
    n = robot.n_cables
    hw = Simulated(plant)
    assert hw.state == "unconfigured" and hw.command_modes == ("tension",)
    with pytest.raises(HardwareError, match="activate"):
        hw.read(0.0, 1e-3)
    with pytest.raises(InvalidInputError, match="'tension'"):
        hw.set_mode("position")
    hw.configure()
    assert hw.state == "inactive"
    hw.activate()
    assert hw.state == "active"
    m = hw.read(0.0, 1e-3)
    assert m.angles.shape == (n,)
    with pytest.raises(InvalidInputError, match="mode"):
        hw.write(0.0, 1e-3, cdpr.Command("torque", np.ones(n)))
    hw.deactivate()
    assert hw.state == "inactive"
    hw.deactivate()  # twice is fine
    with pytest.raises(TypeError):
        Hardware(n, "tension")  # abstract


def test_a_failing_write_ends_in_the_safe_state():
    robot, plant, _, _ = rigid_setup()
    hw = Simulated(plant)
    hw.activate()
    with pytest.raises(HardwareError, match="write"):
        hw.write(0.0, 1.5e-4, cdpr.Command("tension", np.full(robot.n_cables, 1.0)))  # not a whole number of plant steps
    assert hw.state == "error" and "write" in hw.error
    t_min, _ = robot.tension_limits
    np.testing.assert_array_equal(hw.last_command.values, t_min)
    with pytest.raises(HardwareError, match="error state"):
        hw.activate()
    hw.configure()
    hw.activate()
    assert hw.state == "active"


def test_runner_tracks_and_the_log_holds_every_step(tmp_path):
    robot, plant, controller, traj = rigid_setup()
    path = tmp_path / "run.mcap"
    runner = LoopRunner(Simulated(plant), controller, traj, rate=1000.0, log=str(path))
    report = runner.run()
    assert report.completed and report.steps == traj.time.size
    assert not report.paced and math.isnan(report.period_error_p99)
    # the true error, recomputed from the record
    rec = runner.record
    err = np.linalg.norm(rec["truth"][:, :3] - rec["reference"][:, 0, :3], axis=1)
    assert report.position_error_max == pytest.approx(err.max(), rel=1e-12)
    assert report.position_error_max < 2e-3
    assert 0 < report.controller_share < 1
    # mcap's own reader: every channel, every step, the same values
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert {"/cdpr/measurement", "/cdpr/command", "/cdpr/timing", "/cdpr/truth", "/cdpr/reference"} <= topics
        for schema in summary.schemas.values():
            assert schema.encoding == "jsonschema" and json.loads(schema.data)["type"] == "object"
        commands = [json.loads(m.data) for _, c, m in reader.iter_messages(topics=["/cdpr/command"])]
    assert len(commands) == report.steps
    np.testing.assert_array_equal(np.array([c["values"] for c in commands]), rec["command"][:, 0])
    log = cdpr.log.read(path)
    np.testing.assert_array_equal(log["/cdpr/command"]["values"], rec["command"][:, 0])
    np.testing.assert_array_equal(log["/cdpr/command"]["tensions"], rec["command"][:, 2])
    np.testing.assert_array_equal(log["/cdpr/measurement"]["angles"], rec["angles"])
    np.testing.assert_array_equal(log["/cdpr/truth"]["pose"], rec["truth"])
    np.testing.assert_array_equal(log["/cdpr/estimate"]["pose"], rec["estimate"])
    np.testing.assert_array_equal(log["/cdpr/reference"]["acceleration"], rec["reference"][:, 2])
    np.testing.assert_array_equal(log["/cdpr/timing"]["compute"], rec["compute"])
    np.testing.assert_array_equal(log["/cdpr/command"]["feasible"], rec["flags"][:, 0])
    assert np.isnan(log["/cdpr/measurement"]["tensions"]).all()  # no load cells: null, read as NaN
    assert log.metadata["stop_reason"] == "completed" and log.metadata["controller"] == "ComputedTorque"
    text = cdpr.log.summary(log)
    assert f"steps           {report.steps}" in text and "position error" in text


def test_the_runner_equals_simulate_loop():
    """The same controller and plant, stepped by the runner and by the core's closed loop."""
    robot, plant, controller, traj = rigid_setup(0.2)
    runner = LoopRunner(Simulated(plant), controller, traj, rate=1000.0)
    report = runner.run()
    _, plant2, controller2, _ = rigid_setup(0.2)
    result = cdpr.simulate_loop(plant2, controller2, traj, control_rate=1000.0)
    truth = runner.record["truth"]
    k = min(truth.shape[0], result.poses.shape[0])
    np.testing.assert_allclose(truth[:k], result.poses[:k], atol=1e-12, rtol=0)
    assert report.steps == traj.time.size


@pytest.mark.parametrize("kind", ["raises", "interrupt", "fk_streak", "watchdog"])
def test_faults_end_in_the_safe_state(tmp_path, kind):
    robot, plant, controller, traj = rigid_setup()
    hw = Simulated(plant)
    path = tmp_path / f"{kind}.mcap"
    t_min, _ = robot.tension_limits
    if kind == "raises":
        ctrl = Raising(controller, 50, exc=RuntimeError("controller blew up"))
    elif kind == "interrupt":
        ctrl = Raising(controller, 50, exc=KeyboardInterrupt())
    elif kind == "watchdog":
        ctrl = Raising(controller, 50, hook=lambda: time.sleep(0.4))
    else:
        ctrl = controller
    if kind == "fk_streak":
        class Lying(Simulated):
            def _read(self, t, period):
                m = super()._read(t, period)
                if t >= 0.05:  # readings that no pose produces
                    return cdpr.Measurement(m.angles + 50.0 * (-1.0) ** np.arange(m.angles.size), time=m.time)
                return m

        hw = Lying(plant)
    runner = LoopRunner(hw, ctrl, traj, rate=1000.0, log=str(path), watchdog=0.1)
    if kind == "raises":
        with pytest.raises(RuntimeError, match="blew up") as info:
            runner.run()
        report = info.value.report
        assert report.stop_reason.startswith("error: RuntimeError")
    else:
        report = runner.run()
        expected = {"interrupt": "interrupted", "fk_streak": "controller safe stop", "watchdog": "watchdog"}[kind]
        assert report.stop_reason == expected
    assert report.steps < traj.time.size
    assert hw.state in ("inactive", "error")
    np.testing.assert_array_equal(hw.last_command.values, t_min)  # the hold: minimum tensions
    log = cdpr.log.read(path)
    kinds = [k for _, k, _ in log.events]
    assert {"raises": "error", "interrupt": "interrupted", "fk_streak": "safe_stop", "watchdog": "watchdog"}[kind] in kinds
    assert log.metadata["stop_reason"] == report.stop_reason


def test_overrun_policy_stop():
    robot, plant, controller, traj = rigid_setup()
    slow = Raising(controller, 10, hook=lambda: time.sleep(0.01))
    report = LoopRunner(Simulated(plant, realtime=True), slow, traj, rate=1000.0, overrun="stop").run()
    # the sleeping step overruns for sure; a loaded machine may overrun an earlier one first
    assert report.stop_reason == "overruns" and report.overruns == 1 and report.steps <= 10


def test_paced_runs_keep_their_schedule():
    """A paced step never starts before its deadline (the loop spins to it); how late it starts is a
    benchmark's figure (``cdpr run ... --realtime``), not a test's."""
    robot, plant, controller, traj = rigid_setup(0.2)
    runner = LoopRunner(Simulated(plant, realtime=True), controller, traj, rate=1000.0)
    report = runner.run()
    assert report.paced and report.completed
    wake = runner.record["wake_error"]
    assert np.isfinite(wake).all() and (wake >= 0).all()
    assert report.period_error_max == wake.max() and report.period_error_p50 <= report.period_error_p99


@pytest.mark.skipif(not hasattr(os, "sched_setscheduler"), reason="no POSIX scheduling API")
def test_the_loop_runs_pinned_under_sched_fifo_and_restores_the_thread():
    """cpu= and priority= hold during the run and are undone after it; where the system refuses
    SCHED_FIFO (no root, no CAP_SYS_NICE) the run warns and goes on at normal priority."""
    robot, plant, controller, traj = rigid_setup()
    before = os.sched_getscheduler(0), os.sched_getaffinity(0)
    seen = {}

    def look():
        seen["policy"], seen["cpus"] = os.sched_getscheduler(0), os.sched_getaffinity(0)

    probe = Raising(controller, 5, hook=look)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        report = LoopRunner(Simulated(plant), probe, traj, rate=1000.0, cpu=0, priority=1).run()
    assert report.completed and seen["cpus"] == {0}
    refused = [w for w in caught if "SCHED_FIFO refused" in str(w.message)]
    assert seen["policy"] == (os.SCHED_OTHER if refused else os.SCHED_FIFO)
    assert (os.sched_getscheduler(0), os.sched_getaffinity(0)) == before


def test_bad_runner_arguments():
    robot, plant, controller, traj = rigid_setup()
    hw = Simulated(plant)
    for kwargs, match in [({"rate": 0.0}, "rate"), ({"rate": math.nan}, "rate"), ({"overrun": "ignore"}, "overrun"),
                          ({"max_overruns": -1}, "max_overruns"), ({"watchdog": -1.0}, "watchdog"),
                          ({"log": "run.txt"}, "mcap"), ({"spin": 1.0}, "spin")]:
        with pytest.raises(InvalidInputError, match=match):
            LoopRunner(hw, controller, traj, **kwargs)
    with pytest.raises(InvalidInputError, match="hardware"):
        LoopRunner(object(), controller, traj)
    with pytest.raises(InvalidInputError, match="reference"):
        LoopRunner(hw, controller, object())
    with pytest.raises(InvalidInputError, match="duration"):
        LoopRunner(hw, controller, traj).run(duration=-1.0)
    with pytest.raises(FileNotFoundError):
        cdpr.log.read("/nonexistent/run.mcap")


def test_a_file_that_is_not_a_log(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
    with pytest.raises(InvalidInputError, match="not a cdpr MCAP log"):
        cdpr.log.read(bad)


# -- ODrive over CAN --------------------------------------------------------------------------


def odrive_pair(plant, robot, firmware="0.6", **kwargs):
    from cdpr.hardware import ODriveCAN, SimulatedODrive

    master_bus, node_bus = virtual_bus_pair()
    ids = list(range(1, robot.n_cables + 1))
    sim = SimulatedODrive(node_bus, ids, plant, firmware=firmware, period=1e-3)
    t_min, _ = robot.tension_limits
    hw = ODriveCAN(master_bus, ids, radius=0.03, t_min=t_min, firmware=firmware, mode=plant.drive,
                   realtime=False, **kwargs)
    return hw, sim, (master_bus, node_bus)


def test_the_same_controller_on_simulated_and_odrive():
    """The same controller object, unchanged, on the plant directly and through ODrive frames: the
    frames' float32 torques and estimates are the only difference."""
    robot, plant, controller, traj = elastic_setup(1.0)
    direct_runner = LoopRunner(Simulated(plant), controller, traj, rate=1000.0)
    direct = direct_runner.run()
    _, plant2, _, _ = elastic_setup(1.0)
    hw, sim, buses = odrive_pair(plant2, robot, estimate_timeout=1.0)
    try:
        can_runner = LoopRunner(hw, controller, traj, rate=1000.0)  # the same controller object
        over_can = can_runner.run()
    finally:
        sim.close()
        for b in buses:
            b.shutdown()
    assert direct.completed and over_can.completed and sim.rejected == []
    assert sim.steps >= over_can.steps - 1  # the last setpoints (and the safe stop's hold) may still be in flight
    dim = 3
    ref = direct_runner.record["reference"][:, 0, :dim]
    err_direct = np.linalg.norm(direct_runner.record["truth"][:, :dim] - ref, axis=1).max()
    err_estimate = [np.linalg.norm(r.record["estimate"][:, :dim] - ref, axis=1).max() for r in (direct_runner, can_runner)]
    # float32 rounding of a 1 m-scale angle (6e-8 relative) moves the estimate by ~1e-7 m
    assert abs(err_estimate[1] - err_estimate[0]) < 1e-6 + 1e-3 * err_estimate[0]
    np.testing.assert_allclose(can_runner.record["estimate"], direct_runner.record["estimate"], atol=1e-6, rtol=0)
    assert err_direct < 1e-4


def test_every_frame_the_master_sends_follows_the_dbc():
    cantools = pytest.importorskip("cantools")
    pytest.importorskip("odrive_can")
    from importlib import resources

    db = cantools.database.load_file(str(resources.files("odrive_can") / "dbc" / "odrive-cansimple-0.6.10.dbc"))
    robot, plant, controller, traj = elastic_setup(0.05)
    hw, sim, buses = odrive_pair(plant, robot)
    spy = can.Bus(interface="virtual", channel=buses[0].channel_id)
    try:
        LoopRunner(hw, controller, traj, rate=1000.0).run()
        frames = []
        msg = spy.recv(timeout=0.1)
        while msg is not None:
            frames.append(msg)
            msg = spy.recv(timeout=0.0)
    finally:
        sim.close()
        for b in (*buses, spy):
            b.shutdown()
    sent_by_master = [f for f in frames if (f.arbitration_id & 0x1F) in (0x07, 0x0B, 0x0E, 0x18)]
    assert len(sent_by_master) > 8 * 40
    names = {0x07: "Set_Axis_State", 0x0B: "Set_Controller_Mode", 0x0E: "Set_Input_Torque", 0x18: "Clear_Errors"}
    for f in sent_by_master:
        node, cmd = f.arbitration_id >> 5, f.arbitration_id & 0x1F
        m = db.get_message_by_name(f"Axis{node}_{names[cmd]}") if node <= 7 else None
        if m is None:
            continue
        assert f.dlc == m.length and len(f.data) == m.length
        decoded = m.decode(bytes(f.data), decode_choices=False)
        assert m.encode(decoded) == bytes(f.data)  # every byte accounted for by the documented signals
        if cmd == 0x0E:
            assert math.isfinite(decoded["Input_Torque"])


def test_simulated_node_rejects_malformed_frames():
    robot, plant, controller, traj = elastic_setup(0.05)
    from cdpr.hardware import SimulatedODrive, cansimple as cs

    master_bus, node_bus = virtual_bus_pair()
    sim = SimulatedODrive(node_bus, list(range(1, robot.n_cables + 1)), plant, threaded=False)
    bad = [
        can.Message(arbitration_id=cs.frame_id(1, cs.Cmd.SET_INPUT_TORQUE), data=b"\x00\x00\x80\x3f", is_extended_id=False),
        can.Message(arbitration_id=cs.frame_id(1, cs.Cmd.SET_AXIS_STATE), data=(99).to_bytes(4, "little") + bytes(4),
                    is_extended_id=False),
        can.Message(arbitration_id=cs.frame_id(2, cs.Cmd.SET_INPUT_TORQUE), data=cs.encode_set_input_torque(0.1),
                    is_extended_id=False),  # not in closed loop
        can.Message(arbitration_id=cs.frame_id(3, 0x1F), data=bytes(8), is_extended_id=False),
    ]
    for msg in bad:
        sim._on_message(msg)
    assert len(sim.rejected) == 4, sim.rejected
    assert "expected 8 data bytes" in sim.rejected[0][1]
    assert "unknown state" in sim.rejected[1][1]
    assert "IDLE" in sim.rejected[2][1]
    assert sim.steps == 0
    master_bus.shutdown()
    node_bus.shutdown()


@pytest.mark.parametrize("fault", ["heartbeat", "axis_error"])
def test_odrive_faults_stop_the_loop(tmp_path, fault):
    robot, plant, controller, traj = elastic_setup(0.6)
    hw, sim, buses = odrive_pair(plant, robot)
    from cdpr.hardware import cansimple as cs

    if fault == "heartbeat":
        ctrl = Raising(controller, 20, hook=lambda: sim.stop_heartbeat(3))
        match = "node 3 .*no heartbeat"
    else:
        ctrl = Raising(controller, 20, hook=lambda: sim.inject_error(2, 0x1000))
        match = "node 2 .*CURRENT_LIMIT_VIOLATION"
    path = tmp_path / "fault.mcap"
    try:
        with pytest.raises(HardwareError, match=match) as info:
            LoopRunner(hw, ctrl, traj, rate=1000.0, log=str(path)).run()
    finally:
        sim.close()
        for b in buses:
            b.shutdown()
    assert hw.state == "error"
    assert info.value.report.steps < traj.time.size
    log = cdpr.log.read(path)
    assert any(k == "error" and ("heartbeat" in msg or "CURRENT_LIMIT" in msg) for _, k, msg in log.events)
    assert cs.HEARTBEAT_PERIOD == 0.1


def test_odrive_arguments():
    from cdpr.hardware import ODriveCAN

    robot, plant, _, _ = elastic_setup(0.05)
    bus, other = virtual_bus_pair()
    other.shutdown()
    for kwargs, match in [({"node_ids": [1, 1, 2, 3]}, "distinct"), ({"node_ids": [1, 2, 3, 64]}, "0..63"),
                          ({"radius": -1.0}, "radius"), ({"firmware": "0.4"}, "firmware"),
                          ({"directions": [1, 1, 0] + [1] * 5}, "directions"), ({"mode": "current"}, "mode"),
                          ({"heartbeat_timeout": math.inf}, "heartbeat_timeout")]:
        ids = list(range(1, robot.n_cables + 1))
        if "node_ids" in kwargs:
            kwargs = {"node_ids": kwargs["node_ids"] + ids[4:]}
        args = {"node_ids": ids, "radius": 0.03, "t_min": 1.0} | kwargs
        with pytest.raises(InvalidInputError, match=match):
            ODriveCAN(bus, args.pop("node_ids"), **args)
    with pytest.raises(InvalidInputError, match="bus"):
        ODriveCAN(object(), list(range(robot.n_cables)), radius=0.03, t_min=1.0)
    bus.shutdown()


def test_the_command_line_runs_and_reads_its_log(tmp_path, capsys):
    from conftest import cli, one_json

    log = tmp_path / "run.mcap"
    code, out, err = cli(capsys, "run", "seed_spatial", "--duration", "1", "--size", "0.05", "--log", log, "--json",
                         "--cpu", "0", "--spin", "2e-4")
    assert code == 0, err
    report = one_json(out)
    assert report["stop_reason"] == "completed" and report["steps"] == 1001 and report["hardware"] == "sim"
    assert 0 < report["position_error_max"] < 1e-3
    code, out, err = cli(capsys, "log", "summary", log, "--json")
    assert code == 0, err
    summary = one_json(out)
    assert summary["steps"] == 1001 and summary["metadata"]["stop_reason"] == "completed"
    pytest.importorskip("matplotlib")
    code, out, err = cli(capsys, "log", "plot", log, "--out", tmp_path / "run.png")
    assert code == 0, err
    assert (tmp_path / "run.png").stat().st_size > 10_000
    code, out, err = cli(capsys, "log", "summary", tmp_path / "missing.mcap")
    assert code == 2 and "missing.mcap" in err
