"""The sweep's table: a pandas DataFrame, CSV, comparison and aligned text."""

from __future__ import annotations

import csv

import numpy as np

from .._core import ROUNDING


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


def format_sweep(table: np.ndarray, planar=None) -> str:
    """The table as aligned text (6 significant digits): each metric in its unit (errors in mm,
    shares in %, tensions in N), named in its header; parameters in SI units, as in the robot
    file. The CSV keeps SI units and full precision."""
    from .plots import UNITS, unit_of

    names = table.dtype.names
    scales, headers = [], []
    for n in names:
        scale, unit = unit_of(n, planar) if n in UNITS else (1, "")
        scales.append(scale)
        headers.append(f"{n} [{unit}]" if unit else n)

    def cell(v, scale):
        if isinstance(v, float):
            v = v * scale
            return f"{0.0 if abs(v) < ROUNDING * scale else v + 0.0:.6g}"
        return str(v)

    # A sample's seed is an integer: printed whole, so that it reproduces the sample.
    cells = [[str(int(v)) if n == "seed" and isinstance(v, float) and v.is_integer() else cell(v, sc)
              for n, v, sc in zip(names, row.tolist(), scales)] for row in table]
    widths = [max(len(h), *(len(c[j]) for c in cells)) if cells else len(h) for j, h in enumerate(headers)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(headers, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
    lines.append("parameters in SI units (m, rad, kg), as in the robot file")
    return "\n".join(lines)
