"""Designs: rows of parameters and the builder that turns a row into a robot."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..errors import InvalidInputError
from ..robot import Motion, Robot


def _set_path(description: dict, path: str, value) -> None:
    """Set ``description[path]``; ``path`` is dotted, integers index lists (``frame_anchors.0.1``)."""
    keys = path.split(".")
    node: Any = description
    for k, key in enumerate(keys[:-1]):
        if isinstance(node, list):
            node = node[int(key)]
        else:
            if key not in node:
                raise KeyError(f"{path}: the robot description has no {'.'.join(keys[:k + 1])!r}")
            node = node[key]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def _vertical(description: dict) -> int:
    return 1 if Motion(description["motion"]).is_planar else 2


def _frame_span(description: dict, axis: int, value: float) -> None:
    anchors = np.asarray(description["frame_anchors"], dtype=float)
    centre = 0.5 * (anchors[:, axis].min() + anchors[:, axis].max())
    span = anchors[:, axis].max() - anchors[:, axis].min()
    if span <= 0:
        raise InvalidInputError(f"frame anchors have no extent along axis {axis} to scale")
    anchors[:, axis] = centre + (anchors[:, axis] - centre) * (value / span)
    description["frame_anchors"] = anchors.tolist()


def _frame_height(description: dict, value: float) -> None:
    anchors = np.asarray(description["frame_anchors"], dtype=float)
    v = _vertical(description)
    top = anchors[:, v].max()
    if top <= 0:
        raise InvalidInputError("frame.height: the highest frame anchor must be above the floor (0)")
    anchors[:, v] *= value / top
    description["frame_anchors"] = anchors.tolist()


def _scale(key: str):
    def apply(description: dict, value: float) -> None:
        description[key] = (np.asarray(description[key], dtype=float) * value).tolist()
    return apply


#: Named targets besides dotted paths: what each does to the robot description.
TARGETS: Dict[str, Callable[[dict, float], None]] = {
    "frame.width": lambda d, v: _frame_span(d, 0, v),    # x span of the frame anchors, about its centre
    "frame.depth": lambda d, v: _frame_span(d, 1, v),    # y span (spatial robots)
    "frame.height": _frame_height,                       # vertical coordinates scaled so the top anchor is at v
    "frame.scale": _scale("frame_anchors"),              # all frame-anchor coordinates times v
    "platform.scale": _scale("platform_anchors"),        # all platform-anchor coordinates times v
}


def _drop_zero_pulleys(description: dict) -> None:
    """A pulley set whose radii are all 0 is no pulley set (radius 0 = the conventional design)."""
    for key in ("frame_pulleys", "platform_pulleys"):
        pulleys = description.get(key)
        if isinstance(pulleys, dict) and "radius" in pulleys and np.all(np.asarray(pulleys["radius"], float) == 0):
            del description[key]


@dataclass(frozen=True)
class PathBuilder:
    """A picklable builder: the base robot's description with each parameter written at its
    target. A target is a named one from :data:`TARGETS` (``frame.width``, ``frame.depth``,
    ``frame.height``, ``frame.scale``, ``platform.scale``) or a dotted path into the robot-file
    dict (``platform_pulleys.radius``, ``mass``, ``frame_anchors.0.1``); a scalar written over a
    per-cable list applies to every cable. A pulley set whose radii become 0 is removed.

    ``PathBuilder(robot, {"r": "platform_pulleys.radius"})(r=0.02)`` is the robot with 20 mm
    platform pulleys. A parameter without a target is passed to nothing and is an error.
    """

    base: dict
    targets: Mapping[str, str]

    def __init__(self, base: Union[Robot, dict], targets: Mapping[str, str]):
        object.__setattr__(self, "base", base.to_dict() if isinstance(base, Robot) else copy.deepcopy(dict(base)))
        object.__setattr__(self, "targets", dict(targets))

    def __call__(self, **params: float) -> Robot:
        description = copy.deepcopy(self.base)
        for name, value in params.items():
            if name not in self.targets:
                raise KeyError(f"parameter {name!r} has no target in the builder")
            target = self.targets[name]
            value = float(value)
            if target in TARGETS:
                TARGETS[target](description, value)
            else:
                _set_path(description, target, value)
        _drop_zero_pulleys(description)
        return Robot.from_dict(description)


@dataclass(frozen=True)
class RobotList:
    """A builder over given robots: ``RobotList(robots)(index=k)`` is robot k. Sweeping a list of
    robots ships their descriptions (robots pickle through their JSON file)."""

    robots: Tuple[Robot, ...]

    def __call__(self, index: float) -> Robot:
        return self.robots[int(index)]


@dataclass(frozen=True)
class Designs:
    """Rows of parameters (``values[k]`` is design k, in the order of ``names``) and the builder
    that turns a row into a robot: ``builder(**dict(zip(names, values[k])))``."""

    builder: Callable[..., Robot]
    names: Tuple[str, ...]
    values: np.ndarray
    labels: Optional[Tuple[str, ...]] = None
    """A name per design (robot lists), else None."""

    def __len__(self) -> int:
        return len(self.values)

    def params(self, k: int) -> Dict[str, float]:
        """The parameters of design ``k`` by name."""
        return {n: float(v) for n, v in zip(self.names, self.values[k])}

    def build(self, k: int) -> Robot:
        """The robot of design ``k``."""
        return self.builder(**self.params(k))

    @classmethod
    def grid(cls, builder, **axes: Sequence[float]) -> "Designs":
        """The full grid of the given values, the first parameter varying slowest."""
        names = tuple(axes)
        if not names:
            raise InvalidInputError("grid: give at least one parameter")
        mesh = np.meshgrid(*(np.asarray(axes[n], dtype=float).ravel() for n in names), indexing="ij")
        return cls(builder, names, np.stack([m.ravel() for m in mesh], axis=1))

    @classmethod
    def random(cls, builder, n: int, *, seed: int = 0, **ranges: Tuple[float, float]) -> "Designs":
        """``n`` designs, each parameter uniform in its (low, high); seeded, reproducible."""
        names, low, high = cls._ranges(ranges)
        u = np.random.default_rng(seed).random((int(n), len(names)))
        return cls(builder, names, low + u * (high - low))

    @classmethod
    def latin_hypercube(cls, builder, n: int, *, seed: int = 0, **ranges: Tuple[float, float]) -> "Designs":
        """``n`` Latin-hypercube samples: each parameter's range cut into ``n`` equal strata, one
        sample in each, the strata paired at random across parameters; seeded, reproducible."""
        names, low, high = cls._ranges(ranges)
        n = int(n)
        rng = np.random.default_rng(seed)
        u = np.empty((n, len(names)))
        for j in range(len(names)):
            u[:, j] = (rng.permutation(n) + rng.random(n)) / n
        return cls(builder, names, low + u * (high - low))

    @classmethod
    def of(cls, robots: Union[Robot, Sequence[Robot]]) -> "Designs":
        """Given robots, one design each (no parameters)."""
        robots = (robots,) if isinstance(robots, Robot) else tuple(robots)
        labels = tuple(r.name or f"robot {k}" for k, r in enumerate(robots))
        return cls(RobotList(robots), ("index",), np.arange(len(robots), dtype=float)[:, None], labels)

    @staticmethod
    def _ranges(ranges):
        names = tuple(ranges)
        if not names:
            raise InvalidInputError("give at least one parameter range, e.g. radius=(0.0, 0.045)")
        bounds = np.array([tuple(map(float, ranges[n])) for n in names])
        if bounds.shape != (len(names), 2) or np.any(bounds[:, 0] > bounds[:, 1]):
            raise InvalidInputError(f"ranges: expected (low, high) with low <= high, got {ranges}")
        return names, bounds[:, 0], bounds[:, 1]


grid = Designs.grid
random_samples = Designs.random
latin_hypercube = Designs.latin_hypercube


def _as_designs(designs) -> Designs:
    if isinstance(designs, Designs):
        return designs
    if isinstance(designs, Robot) or (isinstance(designs, Sequence) and all(isinstance(r, Robot) for r in designs)):
        return Designs.of(designs)
    raise TypeError("designs: expected a Designs (Designs.grid/random/latin_hypercube), a Robot or a list of robots")
