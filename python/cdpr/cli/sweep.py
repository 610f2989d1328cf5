"""``cdpr sweep``: design sweeps from a spec file (:mod:`cdpr.design`), locally or on a Dask cluster."""

from __future__ import annotations


def register(subparsers) -> None:
    """Adds ``sweep``."""
    from ..design.cli import add_arguments, run

    p = subparsers.add_parser("sweep", help="design sweeps from a spec file, locally or on a Dask cluster")
    add_arguments(p)
    p.set_defaults(run=run)
