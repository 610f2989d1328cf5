"""The command ``cdpr sweep SPEC.toml`` (and ``python -m cdpr.design``)."""

from __future__ import annotations

import os
import sys
import time

from .plots import plot_sweep
from .runner import _local_cluster, _message, sweep, DISTRIBUTED_HINT
from .spec import load_spec
from .table import format_sweep, write_csv
from ..text import printable as _printable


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
        if isinstance(exc, ValueError) and str(exc).startswith(f"{args.spec}: "):
            print(f"cdpr sweep: error: {exc}", file=sys.stderr)  # the message names the file already
        else:
            print(f"cdpr sweep: {args.spec}: {_message(exc)}", file=sys.stderr)
        return 2
    # Everything that can be checked before the sweep is: a bad option or output fails in a second,
    # not after the whole sweep.
    chunk_size, workers = getattr(args, "chunk_size", None), getattr(args, "workers", None)
    for option, value in (("--chunk-size", chunk_size), ("--workers", workers)):
        if value is not None and value < 1:
            print(f"cdpr sweep: {option}: must be >= 1, got {value}", file=sys.stderr)
            return 2
    for option in ("out", "plot"):
        target = getattr(args, option, None)
        folder = os.path.dirname(os.path.abspath(target)) if target else None
        if folder is not None and not os.path.isdir(folder):
            print(f"cdpr sweep: --{option} {_printable(target)}: the folder {_printable(folder)} does not exist",
                  file=sys.stderr)
            return 2
    cluster = client = None
    try:
        if workers is not None:
            cluster, client = _local_cluster(workers)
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
        table = sweep(spec.designs, spec.metrics, client=client, chunk_size=chunk_size,
                      progress=True if sys.stderr.isatty() else None)
        elapsed = time.perf_counter() - start
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    planar = spec.designs.build(0).is_planar if len(spec.designs) else None
    print(format_sweep(table, planar))
    print(f"{len(table)} designs in {elapsed:.2f} s ({len(table) / elapsed:.1f} designs/s)", file=sys.stderr)
    if getattr(args, "out", None):
        write_csv(table, args.out)
        print(f"table written to {args.out}", file=sys.stderr)
    if getattr(args, "plot", None):
        plot_sweep(table, filename=args.plot, params=spec.designs.names, title=spec.title, planar=planar,
                   **spec.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    failed = sum(bool(e) for e in table["error"])
    if failed:
        print(f"{failed} design(s) failed: see the error column", file=sys.stderr)
    return 1 if failed else 0


def main(argv=None) -> int:
    """``python -m cdpr.design SPEC.toml ...``: the same as ``cdpr sweep``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m cdpr.design", description="cdpr sweep: design studies")
    add_arguments(parser)
    return run(parser.parse_args(argv))
