"""Plots of a sweep's table."""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np


#: How plots and printed tables show a column: (scale, unit). A feasible volume is an area (m²)
#: for planar robots: see ``unit_of``.
UNITS = {"error_max": (1e3, "mm"), "error_mean": (1e3, "mm"), "tension_min": (1, "N"), "tension_max": (1, "N"),
         "feasible_fraction": (100, "%"), "tension_feasible": (100, "%"),
         "feasible_volume": (1, "m³"), "position_error_max": (1e3, "mm"), "position_error_rms": (1e3, "mm"),
         "orientation_error_max": (1e3, "mrad"), "geometry_rms": (1e3, "mm")}


def unit_of(column: str, planar: Optional[bool] = None):
    """(scale, unit) of a column; the feasible volume of planar robots is in m²."""
    scale, unit = UNITS.get(column, (1, ""))
    if column == "feasible_volume" and planar:
        unit = "m²"
    return scale, unit


def plot_sweep(table: np.ndarray, x: Optional[str] = None, columns: Optional[Sequence[str]] = None,
               filename: Optional[str] = None, *, params: Optional[Sequence[str]] = None, title: str = "",
               x_scale: float = 1.0, x_unit: str = "", planar: Optional[bool] = None):
    """Each metric column against the parameter ``x`` (default the table's first parameter), one panel
    each; failed designs are marked with red crosses on the x axis. ``params``: the table's parameter
    columns (default just ``x``), which are not plotted as metrics. ``x_scale``/``x_unit`` rescale the
    x axis (e.g. 1e3, "mm"). ``planar``: the robots are planar (a feasible "volume" in m²).
    Returns the matplotlib figure, and writes ``filename`` if given."""
    import matplotlib

    if filename is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = table.dtype.names
    x = names[1] if x is None else x
    skip = {"design", "name", "error", x, *(params or ())}
    if columns is None:
        columns = [n for n in names if n not in skip and table.dtype[n].kind == "f"]
    fig, axes = plt.subplots(len(columns), 1, figsize=(7, 1.0 + 2.2 * len(columns)), sharex=True, squeeze=False,
                             layout="constrained")  # room for the title
    xs = table[x] * x_scale
    failed = np.array([bool(e) for e in table["error"]], dtype=bool)
    for ax, c in zip(axes[:, 0], columns):
        scale, unit = unit_of(c, planar)
        values = table[c] * scale
        ax.plot(xs, values, "o-", ms=4)
        if unit == "%":
            ax.set_ylim(-3, 103)  # a share: the whole range, so a constant 100 % is not a 96–104 % panel
        elif np.isfinite(values).any() and np.nanmax(values) == np.nanmin(values):
            v = float(np.nanmax(values))
            ax.set_ylim(v - max(abs(v), 1.0) * 0.5, v + max(abs(v), 1.0) * 0.5)
        if failed.any():
            ax.plot(xs[failed], np.zeros(failed.sum()), "rx", label="failed design")
            ax.legend(fontsize=8)
        ax.set_ylabel(c + (f" [{unit}]" if unit else ""), fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel(x + (f" [{x_unit}]" if x_unit else ""))
    if title:
        fig.suptitle(title)
    if filename is not None:
        fig.savefig(filename, dpi=110)
        plt.close(fig)
    return fig
