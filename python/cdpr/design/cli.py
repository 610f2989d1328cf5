"""The command ``cdpr sweep SPEC.toml`` (and ``python -m cdpr.design``)."""

from __future__ import annotations

import sys
import time

from .plots import plot_sweep
from .runner import _local_cluster, _message, sweep, DISTRIBUTED_HINT
from .spec import load_spec
from .table import format_sweep, write_csv


def add_arguments(parser) -> None:
    """The options of ``cdpr sweep`` on an argparse parser."""
    parser.add_argument("spec", metavar="SPEC.toml", help="the sweep: base robot, parameters, metrics")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:8786)")
    where.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster of N worker processes")
    parser.add_argument("--chunk-size", type=int, help="designs per task (default: about 4 tasks per worker)")
    parser.add_argument("--out", metavar="FILE.csv", help="write the table, one row per design, in the spec's order")
    parser.add_argument("--plot", metavar="FILE.png", help="plot each metric against the first parameter")


def run(args) -> int:
    """``cdpr sweep``: run the spec, print the table, write the CSV and the plot. Exit code 0, 1 when
    some design failed (the table still has every row), 2 for a bad spec or missing Dask."""
    try:
        spec = load_spec(args.spec)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"cdpr sweep: {args.spec}: {_message(exc)}", file=sys.stderr)
        return 2
    cluster = client = None
    try:
        if getattr(args, "workers", None):
            cluster, client = _local_cluster(args.workers)
        elif getattr(args, "scheduler", None):
            try:
                from distributed import Client
            except ImportError:
                print(f"cdpr sweep --scheduler: {DISTRIBUTED_HINT}", file=sys.stderr)
                return 2
            client = Client(args.scheduler)
    except ImportError as exc:
        print(f"cdpr sweep: {exc}", file=sys.stderr)
        return 2
    try:
        where = "locally" if client is None else f"on {len(client.nthreads())} Dask worker(s)"
        print(f"sweep {spec.path}: {len(spec.designs)} designs x {len(spec.metrics)} metrics, {where}",
              file=sys.stderr)
        start = time.perf_counter()
        table = sweep(spec.designs, spec.metrics, client=client, chunk_size=getattr(args, "chunk_size", None),
                      progress=True if sys.stderr.isatty() else None)
        elapsed = time.perf_counter() - start
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    print(format_sweep(table))
    print(f"{len(table)} designs in {elapsed:.2f} s ({len(table) / elapsed:.1f} designs/s)", file=sys.stderr)
    if getattr(args, "out", None):
        write_csv(table, args.out)
        print(f"table written to {args.out}", file=sys.stderr)
    if getattr(args, "plot", None):
        plot_sweep(table, filename=args.plot, params=spec.designs.names, title=spec.title, **spec.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    failed = sum(bool(e) for e in table["error"])
    if failed:
        print(f"{failed} design(s) failed: see the error column", file=sys.stderr)
    return 1 if failed else 0


def main(argv=None) -> int:
    """``python -m cdpr.design SPEC.toml ...``: the sweep command until ``cdpr sweep`` is wired."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m cdpr.design", description="cdpr sweep: design studies")
    add_arguments(parser)
    return run(parser.parse_args(argv))
