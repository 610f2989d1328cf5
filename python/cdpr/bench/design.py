"""Design sweeps at scale: the sweep benchmark (designs/s against workers) and the cost of each metric."""

from __future__ import annotations

import math
import os
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import presets, workspace
from ..robot import Robot
from ..design.designs import Designs, PathBuilder
from ..design.metrics import ConditionNumber, ErrorMapMetric, FeasibleWorkspace, Metric, TrajectoryTensions, _as_metrics
from ..design.runner import _local_cluster, sweep
from ..design.spec import load_spec
from ..design.table import tables_equal


def _metrics_for_poses(robot: Robot, n_poses: int) -> List[Metric]:
    """The built-in metrics sized to about ``n_poses`` poses each on ``robot``."""
    side = math.sqrt(n_poses)
    region = 0.3 if robot.is_planar else 0.4  # the error map's default square
    box = workspace.default_bounds(robot)
    if robot.is_planar:
        ws_res = math.sqrt((box[0][1] - box[0][0]) * (box[1][1] - box[1][0]) / n_poses)
    else:
        ws_res = (np.prod([hi - lo for lo, hi in box]) / n_poses) ** (1 / 3)
    return [FeasibleWorkspace(resolution=ws_res), TrajectoryTensions(rate=(n_poses - 1) / 10.0),
            ErrorMapMetric(resolution=region / (side - 1)), ConditionNumber(resolution=region / (side - 1))]


def metric_costs(robot: Robot, n_poses: int = 10_000, repeat: int = 3) -> List[Tuple[str, int, float]]:
    """(metric, poses, best seconds of ``repeat``) for each built-in metric sized to ~``n_poses`` poses,
    in this process with all cores."""
    rows = []
    for m in _metrics_for_poses(robot, n_poses):
        best = math.inf
        for _ in range(repeat):
            start = time.perf_counter()
            m.evaluate(robot)
            best = min(best, time.perf_counter() - start)
        rows.append((type(m).__name__, m.poses(robot), best))
    return rows


def benchmark(n_designs: int = 200, workers: Sequence[int] = (1, 2), *, spec: Optional[str] = None,
              chunk_size: Optional[int] = None, out=sys.stdout) -> Dict[str, float]:
    """Designs per second of a sweep (the planar radius example by default, ``n_designs`` random
    radii) locally and on LocalClusters of each worker count (cluster start-up not timed; one warm-up
    sweep first). Prints and returns {label: designs/s}."""
    if spec is None:
        builder = PathBuilder(presets.seed_planar("reflective"), {"platform_radius": "platform_pulleys.radius"})
        designs = Designs.random(builder, n_designs, seed=0, platform_radius=(0.0, 0.045))
        metrics = _as_metrics([ErrorMapMetric(resolution=0.005), TrajectoryTensions(model="pulley")])
    else:
        s = load_spec(spec)
        designs, metrics = s.designs, s.metrics
    poses = sum(m.poses(designs.build(0)) for m in metrics)
    print(f"{len(designs)} designs, {len(metrics)} metrics, ~{poses} poses per design, {os.cpu_count()} CPUs",
          file=out)
    rates = {}

    def timed(label, **kwargs):
        sweep(Designs(designs.builder, designs.names, designs.values[: max(1, len(designs) // 10)]), metrics,
              **kwargs)
        start = time.perf_counter()
        table = sweep(designs, metrics, **kwargs)
        elapsed = time.perf_counter() - start
        rates[label] = len(designs) / elapsed
        print(f"  {label:28s} {elapsed:8.3f} s  {rates[label]:9.1f} designs/s", file=out)
        return table

    reference = timed("local, 1 thread", threads=1)
    timed(f"local, {os.cpu_count()} threads", threads=os.cpu_count())
    for n in workers:
        cluster, client = _local_cluster(n)
        try:
            table = timed(f"Dask LocalCluster, {n} worker(s)", client=client, chunk_size=chunk_size)
            if not tables_equal(reference, table):
                print("    (the cluster's table differs from the local one!)", file=out)
        finally:
            client.close()
            cluster.close()
    return rates
