"""Time-optimal trajectories along a path within the tension limits.

``cdpr.plan(robot, path, ...)`` re-times a path (waypoints or a ``Trajectory``) so that it is as
fast as the cables allow: every tension stays in [t_min, t_max] at every grid point and at every
sample of ``plan.sample(rate)``. The computation is the Rust core's (``cdpr._core``); see
``docs/planning.md`` for the method and ``cdpr/_core.pyi`` for the reference.
"""

from ._core import Plan, PlannedTrajectory, PlanPath, plan

__all__ = ["plan", "Plan", "PlanPath", "PlannedTrajectory"]
