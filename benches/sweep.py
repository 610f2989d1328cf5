"""Scale benchmark of cdpr.design.sweep: designs per second locally and on 1 and 2 Dask workers,
and the cost of each built-in metric per 10^4 poses.

    python benches/sweep.py [--designs 400] [--workers 1 2] [--poses 10000]
"""

import argparse
import os

from cdpr import presets
from cdpr.bench import design


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=400)
    parser.add_argument("--workers", type=int, nargs="*", default=[1, 2])
    parser.add_argument("--poses", type=int, default=10_000)
    parser.add_argument("--chunk-size", type=int)
    args = parser.parse_args()

    print(f"Cost per design of each metric at ~{args.poses} poses ({os.cpu_count()} CPUs, best of 3):")
    for name, robot in (("planar", presets.seed_planar("reflective")), ("spatial", presets.seed_spatial("reflective"))):
        for metric, poses, seconds in design.metric_costs(robot, args.poses):
            print(f"  {name:8s} {metric:20s} {poses:7d} poses  {1e3 * seconds:8.2f} ms"
                  f"  ({1e3 * seconds * 1e4 / poses:7.2f} ms per 10^4 poses)")
    print()
    design.benchmark(args.designs, args.workers, chunk_size=args.chunk_size)


if __name__ == "__main__":  # the Dask workers re-import this file
    main()
