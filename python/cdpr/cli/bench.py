"""``cdpr bench``: control-loop timings."""

from __future__ import annotations

import argparse
import math

from .common import UsageError, Progress


def cmd_bench(args: argparse.Namespace) -> int:
    """``cdpr bench``: control-loop timings."""
    from ..bench import loop as loop_bench
    from .._core import _BENCH_MAX_SAMPLES

    for option, value in (("--samples", args.samples), ("--numpy-samples", args.numpy_samples)):
        if not 1 <= value <= _BENCH_MAX_SAMPLES:
            raise UsageError(f"{option}: must be between 1 and {_BENCH_MAX_SAMPLES}, got {value}")
    # The two-loop test runs 1 s at this rate: at least 1 Hz, at most 1 MHz (a step takes µs).
    if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 1e6):
        raise UsageError(f"--rate: must be between 1 and 1e6 Hz, got {args.rate:g}")

    bar = Progress(None, "bench", "entries")
    try:
        rows = loop_bench.measure(args.samples, numpy_samples=args.numpy_samples, progress=bar.callback())
    finally:
        bar.close()
    print(f"Per-call time in µs (p50, p99 of {args.samples} calls timed one by one; point model; FK warm "
          "from 1 mm away; 'NumPy' = the same loop step in NumPy/SciPy/quadprog)")
    print(loop_bench.format_bench(rows))
    if any(row.numpy is None for row in rows if row.call == "loop_step"):
        print("(NumPy/SciPy reference skipped: pip install 'cdpr[bench]' for scipy and quadprog)")
    print(f"\nTwo loops at once, one thread each, {args.rate:.0f} Hz for 1 s on the 6-DoF robot:")
    for k, result in enumerate(loop_bench.two_loops(rate=args.rate)):
        print(f"  loop {k}: {result['steps']} steps, {result['missed']} deadlines missed, "
              f"step p50 {result['p50_us']:.2f} µs, p99 {result['p99_us']:.2f} µs")
    from ..bench.interference import batch_bench

    row = batch_bench()
    print(f"\nCable-cable interference batch ({row['robot']}, {row['cables']} cables, GIL released, all cores): "
          f"{row['rust_poses_per_s']:.3g} poses/s; vectorised NumPy on the same spans {row['numpy_poses_per_s']:.3g} "
          f"poses/s; {row['ratio']:.0f}x (answers agree: {row['agree']})")
    return 0


def register(subparsers) -> None:
    """Adds ``bench``."""
    p = subparsers.add_parser("bench", help="control-loop timings: Rust, Python and a NumPy/SciPy step")
    p.add_argument("--samples", type=int, default=20000, help="calls timed per entry (20000)")
    p.add_argument("--numpy-samples", type=int, default=300, help="NumPy/SciPy steps timed (300)")
    p.add_argument("--rate", type=float, default=2000.0, help="rate of the two-loop test in Hz (2000)")
    p.set_defaults(run=cmd_bench)
