"""Example files that ship with the package: the robot files of every preset, two robots of
the project's own (a planar 1R2T and a suspended 3T robot), the design-sweep specs, and the
seed's robots as WireX (.wcrfx) and CASPR (bodies and cables .xml) files, and the room of the
interference example (``room.toml`` with the table ``table.stl``), and the simulated samples of
the calibration example (``calibration_samples.csv``).

``cdpr.examples.path(name)`` is the file's path; ``cdpr.examples.copy(folder)`` writes them all
into a folder of your own; ``python -m cdpr.examples [FOLDER]`` lists them (or copies them).
The repository's ``examples/`` and ``tests/data/`` folders link to these files (one copy).
"""

from __future__ import annotations

import os
import shutil
from typing import List

from ..errors import InvalidInputError

_HERE = os.path.dirname(os.path.abspath(__file__))
_EXTENSIONS = (".toml", ".json", ".wcrfx", ".xml", ".stl", ".csv")

__all__ = ["names", "path", "copy"]


def names() -> List[str]:
    """The example files' names, sorted."""
    return sorted(f for f in os.listdir(_HERE) if f.endswith(_EXTENSIONS))


def path(name: str) -> str:
    """The path of the example file ``name`` (e.g. ``"planar_1r2t.toml"``)."""
    if name not in names():
        raise InvalidInputError(f"name: no example file '{name}'; the examples are {', '.join(names())}")
    return os.path.join(_HERE, name)


def copy(folder: str) -> str:
    """Copies every example file into ``folder`` (made if missing; existing files are kept);
    returns the folder."""
    os.makedirs(folder, exist_ok=True)
    for name in names():
        target = os.path.join(folder, name)
        if not os.path.exists(target):
            shutil.copyfile(os.path.join(_HERE, name), target)
    return folder
