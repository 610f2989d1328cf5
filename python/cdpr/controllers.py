"""Controllers that run on the machine, once per control period (Rust core, ``cdpr._core``):
computed torque, per-cable length PID and task-space impedance, each with
``step(measurement, reference, dt) -> Command`` and ``reset(pose)``; and ``project_wrench``, the
bounded least-squares projection they use for an infeasible wrench. Conventions, "Plant and
closed loop"; ``docs/closed_loop.md``, "Controllers"."""

from __future__ import annotations

from ._core import ComputedTorque, Impedance, JointPID, WrenchProjection, project_wrench

__all__ = [
    "ComputedTorque",
    "JointPID",
    "Impedance",
    "WrenchProjection",
    "project_wrench",
]
