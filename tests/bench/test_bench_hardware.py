"""pytest-benchmark: the loop runner as fast as possible on a simulated machine (against the same
read–step–write loop written bare, in the same run), and the ODrive adapter's frame encoding and
decoding for 8 nodes per step. The normal run executes each once, untimed;
``python -m pytest tests/bench/test_bench_hardware.py --benchmark-enable`` times them."""

import numpy as np
import pytest

import cdpr
from cdpr.hardware import Simulated
from cdpr.runner import LoopRunner

can = pytest.importorskip("can")

STEPS = 2000


def setup():
    robot = cdpr.presets.example_6dof()
    plant = cdpr.Plant(robot, model="point", cable="rigid", drive="tension", plant_rate=2000.0)
    reference = cdpr.trajectory.circle(robot.home, 0.1, duration=(STEPS - 1) / 1000.0, rate=1000.0)
    plant.reset(reference.poses[0], reference.velocities[0])
    controller = cdpr.controllers.ComputedTorque(robot, 400.0, 40.0)
    return robot, plant, controller, reference


def test_runner_unpaced(benchmark):
    """Loop iterations per second with the runner (its checks, records and flags) on the plant."""
    robot, plant, controller, reference = setup()
    benchmark.group = "loop on a simulated machine, 2000 steps"

    def run():
        plant.reset(reference.poses[0], reference.velocities[0])
        return LoopRunner(Simulated(plant), controller, reference, rate=1000.0, watchdog=None).run()

    report = benchmark.pedantic(run, rounds=3, iterations=1)
    assert report.completed and report.steps == STEPS
    if benchmark.stats is not None:
        benchmark.extra_info["iterations_per_s"] = STEPS / benchmark.stats.stats.median


def test_bare_loop(benchmark):
    """The same read–step–write loop with no runner: the peer that the runner's overhead is read against."""
    robot, plant, controller, reference = setup()
    benchmark.group = "loop on a simulated machine, 2000 steps"
    poses, vel, acc = reference.poses, reference.velocities, reference.accelerations

    def run():
        plant.reset(poses[0], vel[0])
        controller.reset(poses[0])
        for k in range(STEPS):
            m = plant.measure()
            command = controller.step(m, cdpr.Reference(poses[k], velocity=vel[k], acceleration=acc[k]), 1e-3)
            plant.step(command, 1e-3)
        return plant.state.pose

    pose = benchmark.pedantic(run, rounds=3, iterations=1)
    assert np.all(np.isfinite(pose))


class NullBus:
    """A bus that drops what it is sent and hands back what its inbox holds, so that only the
    adapter's own work (and these two calls) is timed."""

    def __init__(self):
        self.inbox = []

    def send(self, msg):
        pass

    def recv(self, timeout=None):
        return self.inbox.pop() if self.inbox else None


def codec_setup():
    from cdpr.hardware import ODriveCAN, cansimple as cs

    bus = NullBus()
    ids = list(range(8))
    hw = ODriveCAN(bus, ids, radius=0.02, t_min=1.0, mode="torque")
    estimates = [can.Message(arbitration_id=cs.frame_id(i, cs.Cmd.GET_ENCODER_ESTIMATES),
                             data=cs.encode_encoder_estimates(0.1 * i, 0.2), is_extended_id=False) for i in ids]
    hw._heartbeat[:] = [0.0] * 8  # as activate() leaves it
    return bus, hw, estimates


def test_odrive_codec_8_nodes(benchmark):
    """Encoding 8 torque setpoints and decoding 8 encoder estimates, as one loop step does."""
    bus, hw, estimates = codec_setup()
    command = cdpr.Command("torque", np.linspace(0.1, 0.8, 8))
    benchmark.group = "ODrive adapter, 8 nodes"

    def step():
        bus.inbox[:] = estimates
        m = hw._read(0.0, 1e-3)
        hw._write(0.0, 1e-3, command)
        return m

    m = benchmark(step)
    np.testing.assert_allclose(m.angles, 2 * np.pi * 0.1 * np.arange(8), rtol=1e-6)
    np.testing.assert_allclose([float(np.frombuffer(msg.data[:4], "<f4")[0]) for msg in hw._messages["torque"]],
                               np.linspace(0.1, 0.8, 8), rtol=1e-6)


def test_the_same_bus_calls_without_the_adapter(benchmark):
    """The peer: the step's bus calls alone (9 receives, 8 sends of the same frames), so that the
    adapter's own cost is the difference of the two medians."""
    bus, hw, estimates = codec_setup()
    frames = hw._messages["torque"]
    benchmark.group = "ODrive adapter, 8 nodes"

    def step():
        bus.inbox[:] = estimates
        while bus.recv(0.0) is not None:
            pass
        for msg in frames:
            bus.send(msg)

    benchmark(step)
    assert bus.inbox == []
