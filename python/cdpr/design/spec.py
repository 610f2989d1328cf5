"""Sweep spec files (TOML, see docs/sweeps.md)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Tuple

import numpy as np

from .. import presets
from ..errors import InvalidInputError
from ..robot import Robot
from .designs import Designs, PathBuilder
from .metrics import METRICS, Metric, _as_metrics


#: The presets a spec's ``[robot] preset = ...`` names: the core's, by name.
PRESETS = {name: getattr(presets, name) for name in presets.PRESETS}


@dataclass
class Spec:
    """A sweep read from a spec file: the designs, the metrics, and how to plot them."""

    designs: Designs
    metrics: Tuple[Metric, ...]
    path: str = ""
    title: str = ""
    plot: Dict[str, Any] = field(default_factory=dict)


def _load_toml(path):
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    with open(path, "rb") as f:
        return tomllib.load(f)


def load_spec(path) -> Spec:
    """Read a sweep spec (TOML). Keys (see docs/sweeps.md)::

        title = "..."                         # optional, for the plot
        [robot]                               # the base robot: a file (relative to the spec) or a preset
        file = "seed_planar_reflective.toml"  #   or: preset = "seed_planar", args = { design = "reflective" }
        [sampling]                            # optional: method = "grid" (default) | "random" | "latin_hypercube"
        method = "grid"                       #   samples = 100, seed = 0 for random / latin_hypercube
        [[parameters]]
        name = "platform_radius"
        target = "platform_pulleys.radius"    # a dotted path into the robot dict, or frame.width, frame.scale, ...
        values = [0.0, 0.01]                  # grid: explicit values, or low/high/count (linspace)
        low = 0.0; high = 0.045; count = 10   # random / latin_hypercube: low and high
        [[metrics]]
        kind = "error_map"                    # feasible_workspace | trajectory_tensions | error_map | condition_number
        resolution = 0.01                     # the other keys are the metric's fields
        [plot]                                # optional: x_scale = 1000, x_unit = "mm"
    """
    path = os.fspath(path)
    spec = _load_toml(path)
    unknown = set(spec) - {"title", "robot", "sampling", "parameters", "metrics", "plot"}
    if unknown and {"motion", "frame_anchors", "platform_anchors"} & unknown:
        raise InvalidInputError(f"{path}: this is a robot file, not a sweep spec (a sweep spec has [robot], "
                                f"[[parameters]] and [[metrics]] tables; the robot file goes in [robot] file = ...)")
    if unknown:
        raise InvalidInputError(f"{path}: unknown keys {sorted(unknown)}")
    here = os.path.dirname(os.path.abspath(path))
    robot_spec = dict(spec.get("robot", {}))
    if ("file" in robot_spec) == ("preset" in robot_spec):
        raise InvalidInputError(f"{path}: [robot] needs exactly one of file = ... or preset = ...")
    if "file" in robot_spec:
        base = Robot.from_file(os.path.join(here, robot_spec["file"]))
    else:
        name = robot_spec["preset"]
        if name not in PRESETS:
            raise InvalidInputError(f"{path}: [robot] preset {name!r}: expected one of {sorted(PRESETS)}")
        base = PRESETS[name](**robot_spec.get("args", {}))
    parameters = spec.get("parameters", [])
    if not parameters:
        raise InvalidInputError(f"{path}: give at least one [[parameters]] table")
    targets = {}
    for p in parameters:
        if "name" not in p or "target" not in p:
            raise InvalidInputError(f"{path}: each [[parameters]] needs name and target, got {p}")
        targets[p["name"]] = p["target"]
    builder = PathBuilder(base, targets)
    sampling = dict(spec.get("sampling", {}))
    method = sampling.get("method", "grid")
    if method == "grid":
        axes = {}
        for p in parameters:
            if "values" in p:
                axes[p["name"]] = [float(v) for v in p["values"]]
            elif {"low", "high", "count"} <= set(p):
                count = _count(path, f"parameter {p['name']!r}: count", p["count"])
                axes[p["name"]] = np.linspace(float(p["low"]), float(p["high"]), count)
            else:
                raise InvalidInputError(f"{path}: parameter {p['name']!r}: a grid needs values, or low, high and count")
        total = math.prod(len(v) for v in axes.values())
        if total > MAX_DESIGNS:
            raise InvalidInputError(f"{path}: the grid has {total} designs, at most {MAX_DESIGNS}")
        designs = Designs.grid(builder, **axes)
    elif method in ("random", "latin_hypercube"):
        ranges = {p["name"]: (float(p["low"]), float(p["high"])) for p in parameters}
        make = Designs.random if method == "random" else Designs.latin_hypercube
        if "samples" not in sampling:
            raise InvalidInputError(f"{path}: [sampling] method {method!r} needs samples = N")
        samples = _count(path, "[sampling] samples", sampling["samples"])
        designs = make(builder, samples, seed=int(sampling.get("seed", 0)), **ranges)
    else:
        raise InvalidInputError(f"{path}: [sampling] method {method!r}: expected grid, random or latin_hypercube")
    metrics = []
    for m in spec.get("metrics", []):
        m = dict(m)
        kind = m.pop("kind", None)
        if kind not in METRICS:
            raise InvalidInputError(f"{path}: [[metrics]] kind {kind!r}: expected one of {sorted(METRICS)}")
        for key in ("bounds", "centre"):
            if key in m:
                m[key] = tuple(tuple(v) if isinstance(v, list) else v for v in m[key])
        metrics.append(METRICS[kind](**m))
    plot = dict(spec.get("plot", {}))
    unknown = set(plot) - PLOT_KEYS
    if unknown:
        raise InvalidInputError(f"{path}: [plot]: unknown keys {sorted(unknown)}; expected some of {sorted(PLOT_KEYS)}")
    return Spec(designs, _as_metrics(metrics), path, spec.get("title", ""), plot)


# A sweep evaluates every design: more than this is a typo (count = 1e11), not a study.
MAX_DESIGNS = 10**6
# The [plot] keys: the keyword arguments of plot_sweep that a spec may set.
PLOT_KEYS = {"x", "columns", "x_scale", "x_unit"}


def _count(path, what: str, value) -> int:
    """A count from the spec: an integer in [1, MAX_DESIGNS]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (isinstance(value, float)
                                                                          and not value.is_integer()):
        raise InvalidInputError(f"{path}: {what} must be an integer, got {value!r}")
    if not 1 <= value <= MAX_DESIGNS:
        raise InvalidInputError(f"{path}: {what} must be between 1 and {MAX_DESIGNS}, got {value!r}")
    return int(value)
