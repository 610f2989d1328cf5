"""Benchmarks against their baselines, each run in one process and printed by ``cdpr bench``:

- :mod:`cdpr.bench.loop`: every single call and the fused control-loop step, timed call by call
  in Rust (``_core._time_rust``), from Python, and as a NumPy/SciPy step;
- :mod:`cdpr.bench.interference`: a batch of cable–cable checks against vectorised NumPy;
- :mod:`cdpr.bench.design`: design sweeps (designs/s against workers) and the cost of each metric.

Performance figures live here and in Criterion (benches/), never in timed tests.
"""

from .loop import CALLS, NumpyStep, Row, format_bench, measure, robots, two_loops

__all__ = ["CALLS", "NumpyStep", "Row", "format_bench", "measure", "robots", "two_loops"]
