"""The sweep: every metric for every design, in this process or on a Dask cluster."""

from __future__ import annotations

import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from typing import List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..errors import InvalidInputError
from .designs import Designs, _as_designs
from .metrics import Custom, Metric, _as_metrics
from .table import to_frame

DISTRIBUTED_HINT = "a Dask cluster needs dask.distributed: pip install 'cdpr[distributed]'"


def _message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")


def evaluate_design(builder, params: Mapping[str, float], metrics: Sequence[Metric]) -> Tuple[List[float], str]:
    """The metric values of one design and its error message ("" if none). Never raises for the
    design's or a metric's failure: those give NaN and a message that names the metric."""
    width = sum(len(m.columns) for m in metrics)
    try:
        robot = builder(**params)
    except Exception as exc:  # the design itself is invalid
        return [math.nan] * width, f"design: {_message(exc)}"
    values: List[float] = []
    errors = []
    for m in metrics:
        try:
            out = tuple(float(v) for v in m.evaluate(robot))
            if len(out) != len(m.columns):
                raise InvalidInputError(f"returned {len(out)} values for columns {m.columns}")
            values.extend(out)
        except Exception as exc:
            values.extend([math.nan] * len(m.columns))
            name = "/".join(m.columns) if isinstance(m, Custom) else type(m).__name__
            errors.append(f"{name}: {_message(exc)}")
    return values, "; ".join(errors)


def evaluate_chunk(builder, names: Sequence[str], rows: np.ndarray, metrics: Sequence[Metric]):
    """Evaluate the designs ``rows`` (k, len(names)): (values (k, width), messages [k]). A Dask task."""
    values, messages = [], []
    for row in np.atleast_2d(rows):
        v, e = evaluate_design(builder, {n: float(x) for n, x in zip(names, row)}, metrics)
        values.append(v)
        messages.append(e)
    return np.array(values, dtype=float).reshape(len(messages), -1), messages


def _progress_bar(progress, total):
    """``progress``: None/False (nothing), True (a tqdm bar on stderr), or a callable(done, total)."""
    if progress is True:
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover
            return lambda done: None, lambda: None
        bar = tqdm(total=total, unit="design", file=sys.stderr)
        state = {"n": 0}

        def update(done):
            bar.update(done - state["n"])
            state["n"] = done
        return update, bar.close
    if callable(progress):
        return (lambda done: progress(done, total)), (lambda: None)
    return (lambda done: None), (lambda: None)


def _chunks(n: int, size: int) -> List[Tuple[int, int]]:
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def sweep(designs, metrics, *, client=None, chunk_size: Optional[int] = None, threads: Optional[int] = None,
          progress=None, as_frame: bool = False):
    """Evaluate ``metrics`` for every design; one row per design, in the designs' order.

    designs: a :class:`Designs`, a Robot or a list of robots. metrics: Metric instances or callables
    ``f(robot) -> float`` (a dict maps column names to callables). client: None runs here, ``threads``
    designs at a time (default 1: each batch call already runs on every core, and more threads
    measured slower on 2 CPUs; more can help when designs have few poses); a
    ``dask.distributed.Client`` runs ``chunk_size`` designs per task on its cluster (default: about
    four tasks per worker thread). progress: True for a tqdm bar, or a callable(done, total).

    Returns a structured array with fields ``design`` (int), the parameters (or ``name`` for robot
    lists), every metric column (float, NaN where it failed) and ``error`` (str, "" when none); with
    ``as_frame=True`` a pandas DataFrame of the same columns (see :func:`to_frame`).
    """
    designs = _as_designs(designs)
    metrics = _as_metrics(metrics)
    n = len(designs)
    width = sum(len(m.columns) for m in metrics)
    values = np.full((n, width), np.nan)
    messages = [""] * n
    update, close = _progress_bar(progress, n)
    done = 0
    try:
        if client is None:
            size = int(chunk_size or 1)
            workers = int(threads or 1)
            spans = _chunks(n, size)
            with ThreadPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(evaluate_chunk, designs.builder, designs.names, designs.values[a:b], metrics)
                           for a, b in spans]
                for (a, b), future in zip(spans, futures):
                    values[a:b], messages[a:b] = future.result()
                    done += b - a
                    update(done)
        else:
            try:
                from distributed import as_completed
            except ImportError as exc:
                raise ImportError(f"sweep(client=...): {DISTRIBUTED_HINT}") from exc
            if chunk_size is None:
                slots = max(1, sum(client.nthreads().values()))
                chunk_size = max(1, math.ceil(n / (4 * slots)))
            spans = _chunks(n, int(chunk_size))
            # The builder (the base robot's description, or the robots) and the metrics go to every
            # worker once; each task carries only its rows of parameters.
            builder, shipped_metrics = client.scatter([designs.builder, metrics], broadcast=True, hash=False)
            futures = [client.submit(evaluate_chunk, builder, designs.names, designs.values[a:b], shipped_metrics,
                                     pure=False) for a, b in spans]
            index = {f.key: span for f, span in zip(futures, spans)}
            for future in as_completed(futures):
                a, b = index[future.key]
                try:
                    values[a:b], messages[a:b] = future.result()
                except Exception as exc:  # the task itself failed (a worker died, unpicklable metric...)
                    messages[a:b] = [f"task: {_message(exc)}"] * (b - a)
                done += b - a
                update(done)
                future.release()
    finally:
        close()
    table = _table(designs, metrics, values, messages)
    return to_frame(table) if as_frame else table


def _table(designs: Designs, metrics, values, messages) -> np.ndarray:
    columns = [c for m in metrics for c in m.columns]
    if designs.labels is not None:
        head = [("name", object)]
    else:
        head = [(name, float) for name in designs.names]
    dtype = [("design", np.int64)] + head + [(c, float) for c in columns] + [("error", object)]
    table = np.zeros(len(designs), dtype=dtype)
    table["design"] = np.arange(len(designs))
    if designs.labels is not None:
        table["name"] = list(designs.labels)
    else:
        for j, name in enumerate(designs.names):
            table[name] = designs.values[:, j]
    for j, c in enumerate(columns):
        table[c] = values[:, j]
    table["error"] = messages
    return table


def _local_cluster(n_workers: int):
    """A LocalCluster of ``n_workers`` one-thread processes; each worker's core (rayon) gets its share
    of the CPUs, so that the workers do not fight over them."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ImportError(f"--workers: {DISTRIBUTED_HINT}") from exc
    share = max(1, (os.cpu_count() or 1) // n_workers)
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                           env={"RAYON_NUM_THREADS": str(share)})
    return cluster, Client(cluster)
