"""Every number option of the core (each float or int parameter the stub `cdpr/_core.pyi`
declares) refuses a value it cannot hold with an `InvalidInputError` that names it: an integer
beyond the float range (10**400) or the int64 range (2**64), a string, and NaN. Never Python's
`OverflowError` or `TypeError`."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import cdpr
from cdpr import InvalidInputError, _core
from cdpr.cables import with_cables

STUB = Path(_core.__file__).with_name("_core.pyi")

# Parameters that hold no number option of the bindings here: calibration's private entry (its
# own engineer's file and tests), a memo, an int8 code array, a tuple and a list of pairs.
NOT_OPTIONS = {("_calibrate", "*"), ("Robot.__deepcopy__", "_memo"), ("WorkspaceGrid._from_codes", "codes"),
               ("_preset", "platform_axis")}


def number_parameters():
    """(function, parameter, 'float' or 'int') of every number parameter in the stub."""
    found = []

    def walk(body, prefix):
        for node in body:
            if isinstance(node, ast.ClassDef):
                walk(node.body, node.name + ".")
            elif isinstance(node, ast.FunctionDef):
                name = prefix + node.name
                for a in node.args.args + node.args.kwonlyargs:
                    text = ast.unparse(a.annotation) if a.annotation else ""
                    if (name, "*") in NOT_OPTIONS or (name, a.arg) in NOT_OPTIONS or "_ArrayLike" in text:
                        continue
                    if text in ("float", "Optional[float]"):
                        found.append((name, a.arg, "float"))
                    elif text in ("int", "Optional[int]"):
                        found.append((name, a.arg, "int"))

    walk(ast.parse(STUB.read_text()).body, "")
    return found


def planar():
    return cdpr.presets.seed_planar()


def elastic():
    return with_cables(cdpr.presets.seed_planar("reflective"), 100.0, 0.01)


def trajectory():
    return cdpr.trajectory.circle((0.0, 0.3), 0.1, duration=1.0, rate=10.0)


Q = np.array([0.0, 0.3])


def robot_args(robot):
    return dict(motion=robot.motion, frame_anchors=robot.frame_anchors, platform_anchors=robot.platform_anchors)


# A valid call of each function, taking the option under test as a keyword.
CALLS = {
    "Robot.__new__": lambda **kw: cdpr.Robot(**robot_args(planar()), **kw),
    "Robot.equilibrium": lambda **kw: elastic().equilibrium(elastic().unstrained_lengths(Q, cable="elastic").lengths,
                                                            cable="elastic", **kw),
    "Robot.forward_kinematics": lambda **kw: planar().forward_kinematics(planar().cable_lengths(Q), **kw),
    "Robot.interference": lambda **kw: planar().interference(Q, **kw),
    "Robot.interference_free": lambda **kw: planar().interference_free(Q, **kw),
    "Robot.path_interference": lambda **kw: planar().path_interference(np.array([Q, Q + 0.01]), **kw),
    "Robot.clearance": lambda **kw: planar().clearance(Q, **kw),
    "Robot.simulate": lambda **kw: planar().simulate(Q, np.zeros(2), [0.0, 0.1], np.full((2, 2), 10.0), **kw),
    "Robot.control_loop": lambda **kw: planar().control_loop(cable="rigid", **kw),
    "Robot._track": lambda **kw: planar()._track(trajectory(), planar().home, "point",
                                                 **{"tol": 1e-10, "max_iterations": 50, **kw}),
    "Sphere.__new__": lambda **kw: cdpr.Sphere(**{"radius": 0.1, **kw}),
    "Cylinder.__new__": lambda **kw: cdpr.Cylinder(**{"radius": 0.1, "height": 0.2, **kw}),
    "_preset": lambda **kw: _core._preset("seed_planar", **kw),
    "_time_rust": lambda **kw: _core._time_rust(planar(), "cable_lengths", Q, Q, **{"samples": 10, **kw}),
    "Trajectory.__new__": lambda **kw: _core.Trajectory(**{**trajectory_args(), **kw}),
    "Trajectory._sample": lambda **kw: _core.Trajectory._sample(**{**sample_args(), **kw}),
    "Trajectory.reference_path": lambda **kw: trajectory().reference_path(**kw),
    "ErrorMap.__new__": lambda **kw: _core.ErrorMap(**{**error_map_args(), **kw}),
    "WorkspaceGrid.__new__": lambda **kw: _core.WorkspaceGrid(**{**grid_args(), **kw}),
    "plan": lambda **kw: cdpr.plan(planar(), np.array([Q, Q + [0.02, 0.01]]), **{"grid": 20, **kw}),
    "Plan.sample": lambda **kw: cdpr.plan(planar(), np.array([Q, Q + [0.02, 0.01]]), grid=20).sample(**{"rate": 100.0, **kw}),
    "Measurement.__new__": lambda **kw: cdpr.Measurement(np.zeros(4), **kw),
    "Encoders.__new__": lambda **kw: cdpr.Encoders(**{"counts_per_turn": 4096.0, **kw}),
    "TensionSensors.__new__": lambda **kw: cdpr.TensionSensors(**{"noise": 0.1, **kw}),
    "Plant.__new__": lambda **kw: cdpr.Plant(planar(), **kw),
    "Plant.step": lambda **kw: plant().step(cdpr.Command("tension", np.full(planar().n_cables, 5.0)), **{"dt": 1e-3, **kw}),
    "simulate_loop": lambda **kw: cdpr.simulate_loop(plant(), controller("ComputedTorque"), trajectory(), **kw),
    "ComputedTorque.__new__": lambda **kw: controller("ComputedTorque", **kw),
    "ComputedTorque.step": lambda **kw: controller("ComputedTorque").step(*signals(), **{"dt": 1e-3, **kw}),
    "JointPID.__new__": lambda **kw: controller("JointPID", **kw),
    "JointPID.step": lambda **kw: controller("JointPID").step(*signals(), **{"dt": 1e-3, **kw}),
    "Impedance.__new__": lambda **kw: controller("Impedance", **kw),
    "Impedance.step": lambda **kw: controller("Impedance").step(*signals(), **{"dt": 1e-3, **kw}),
    "_time_controller_step": lambda **kw: _core._time_controller_step(
        controller("ComputedTorque"), *signals(), **{"dt": 1e-3, "start": Q, "samples": 2, **kw}),
}


def plant():
    p = cdpr.Plant(planar())
    p.reset(Q)
    return p


def controller(kind, **kw):
    gains = {"ComputedTorque": (100.0, 20.0), "JointPID": (1000.0, 0.0, 50.0), "Impedance": (1000.0, 50.0)}[kind]
    drive = {"drive": "tension"} if kind != "JointPID" else {}
    if kind == "JointPID":
        gains = (1000.0, 0.0, 50.0)
        return cdpr.controllers.JointPID(planar(), *gains, drive="torque", winches=cdpr.Winches(0.02, 1e-5), **kw)
    return getattr(cdpr.controllers, kind)(planar(), *gains, **drive, **kw)


def signals():
    robot = planar()
    return cdpr.Measurement(np.zeros(robot.n_cables)), cdpr.Reference(Q)


def sample_args():
    return dict(shape="circle", size=0.1, centre=[0.0, 0.3], plane="xy", duration=1.0, rate=10.0, motion="2T")


def trajectory_args():
    t = trajectory()
    return dict(time=t.time, poses=t.poses, velocities=t.velocities, accelerations=t.accelerations,
                shape=t.shape, size=t.size, centre=t.centre, plane=t.plane, motion=t.motion)


def error_map_args():
    axes = (np.array([0.0, 0.1]), np.array([0.2, 0.3]))
    return dict(axes=axes, error=np.zeros((2, 2)), home=np.zeros(2))


def grid_args():
    axes = (np.array([0.0, 0.1]), np.array([0.2, 0.3]))
    return dict(axes=axes, feasible=np.zeros((2, 2), bool), model="point", orientation=np.zeros(1))


def bad_values(kind):
    values = {"10**400": 10**400, "'x'": "x", "nan": math.nan}
    if kind == "int":
        values["2**64"] = 2**64
    return values


CASES = [(f, p, label, value) for f, p, kind in number_parameters() for label, value in bad_values(kind).items()]


def test_every_number_parameter_has_a_call():
    assert sorted({f for f, _, _ in number_parameters()}) == sorted(CALLS)


@pytest.mark.parametrize("function, parameter, label, value", CASES,
                         ids=[f"{f}-{p}-{label}" for f, p, label, _ in CASES])
def test_a_value_out_of_reach_is_an_invalid_input_error_naming_the_option(function, parameter, label, value):
    CALLS[function]()  # the base call is valid
    with pytest.raises(InvalidInputError, match=parameter):
        CALLS[function](**{parameter: value})


@pytest.mark.parametrize("value", [10**400, "x", math.nan, -1.0])
def test_the_workspace_grid_step_is_an_invalid_input_error_naming_it(value):
    with pytest.raises(InvalidInputError, match="resolution"):
        cdpr.workspace.grid(planar(), resolution=value)
