"""Design studies at scale: sweeps of metrics over robot designs, locally or on a Dask cluster.

A *design* is a :class:`~cdpr.Robot`, or a row of parameters fed to a *builder*, a picklable
callable ``builder(**params) -> Robot`` (for example :class:`PathBuilder`, which edits the base
robot's description at dotted paths such as ``platform_pulleys.radius``). :class:`Designs`
holds the rows: a full grid, or seeded random or Latin-hypercube samples.

A *metric* is a function of one robot, vectorised over poses with the core's batch calls:
:class:`FeasibleWorkspace`, :class:`TrajectoryTensions`, :class:`ErrorMapMetric`,
:class:`ConditionNumber`, or any callable ``f(robot) -> float`` (or ``-> dict`` of floats,
wrapped by :class:`Custom` with its column names).

:func:`sweep` evaluates every metric for every design and returns a structured NumPy array,
one row per design, in the designs' order: ``design`` (the row number), the parameters, the
metrics' columns and ``error`` (empty, or the message of what failed: such a design gets NaN
metrics and the sweep goes on). ``as_frame=True`` returns a pandas DataFrame instead.

With ``client=None`` the sweep runs in this process (the core's batch calls release the GIL and
run on all cores; ``threads=`` runs several designs at once). With a ``dask.distributed.Client`` the rows and the
builder (or the robots' descriptions) go to the cluster, never closures over local state.

Closed-loop Monte Carlo studies run on the same runner: :func:`monte_carlo` draws seeded true
plants about a nominal robot (:class:`Uncertainty`), and the :class:`ClosedLoop` metric drives
each with a controller built on the nominal robot (docs/closed_loop.md, "Monte Carlo").

The command ``cdpr sweep SPEC.toml`` is :func:`add_arguments` and :func:`run`; the spec file
format is in docs/sweeps.md and :func:`load_spec`.
"""

from __future__ import annotations

from .cli import add_arguments, main, run
from .designs import TARGETS, Designs, PathBuilder, RobotList, grid, latin_hypercube, random_samples
from .metrics import METRICS, ConditionNumber, Custom, ErrorMapMetric, FeasibleWorkspace, Metric, TrajectoryTensions
from .metrics import InterferenceFreeWorkspace
from .uncertainty import (CLOSED_LOOP_COLUMNS, ClosedLoop, ControllerFactory, Sample, TrueRobot, Uncertainty,
                          monte_carlo, monte_carlo_designs, plot_monte_carlo)
from .plots import UNITS, plot_sweep
from .runner import DISTRIBUTED_HINT, evaluate_chunk, evaluate_design, sweep
from .spec import PRESETS, Spec, load_spec
from .table import format_sweep, tables_equal, to_frame, write_csv

__all__ = [
    "Designs", "PathBuilder", "RobotList", "Metric", "FeasibleWorkspace", "TrajectoryTensions", "ErrorMapMetric",
    "ConditionNumber", "Custom", "sweep", "to_frame", "write_csv", "plot_sweep", "load_spec", "Spec",
    "add_arguments", "run", "InterferenceFreeWorkspace", "monte_carlo", "monte_carlo_designs", "Uncertainty",
    "ClosedLoop", "ControllerFactory", "TrueRobot", "Sample", "plot_monte_carlo", "CLOSED_LOOP_COLUMNS",
]

