"""The sweep's table: a pandas DataFrame, CSV, comparison and aligned text."""

from __future__ import annotations

import csv

import numpy as np


def to_frame(table: np.ndarray):
    """The sweep's table as a pandas DataFrame (needs pandas)."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError("to_frame/as_frame=True needs pandas: pip install pandas") from exc
    return pd.DataFrame({name: table[name] for name in table.dtype.names})


def write_csv(table: np.ndarray, path) -> None:
    """One row per design, the table's columns; floats written exactly (shortest repr)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(table.dtype.names)
        for row in table:
            writer.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row.tolist()])


def tables_equal(a: np.ndarray, b: np.ndarray) -> bool:
    """Same columns and the same values, NaN equal to NaN."""
    if a.dtype.names != b.dtype.names or len(a) != len(b):
        return False
    for name in a.dtype.names:
        x, y = a[name], b[name]
        if x.dtype.kind == "f":
            if not np.array_equal(x, y, equal_nan=True):
                return False
        elif list(x) != list(y):
            return False
    return True


def format_sweep(table: np.ndarray) -> str:
    """The table as aligned text (6 significant digits)."""
    names = table.dtype.names
    cells = [[f"{v:.6g}" if isinstance(v, float) else str(v) for v in row.tolist()] for row in table]
    widths = [max(len(n), *(len(c[j]) for c in cells)) if cells else len(n) for j, n in enumerate(names)]
    lines = ["  ".join(n.rjust(w) for n, w in zip(names, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)
