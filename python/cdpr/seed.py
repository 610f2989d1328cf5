"""The seed's data: its measured tracking errors and the sizes of its trajectories (§4). The
robots themselves, with their home poses, are the core's presets (``cdpr.presets``)."""

from __future__ import annotations

from typing import Dict, Tuple

__all__ = ["SEED_MEASURED", "SEED_SIZES", "SEED_PULLEY_MAX_MM"]

#: The seed's measured (max, mean) tracking errors in mm (§4.2.2, §4.3.2).
SEED_MEASURED = {
    ("planar", "conventional", "circle"): (6.89, 2.24),
    ("planar", "conventional", "rhombus"): (9.00, 2.01),
    ("planar", "reflective", "circle"): (1.26, 0.28),
    ("planar", "reflective", "rhombus"): (0.76, 0.17),
    ("spatial", "reflective", "circle"): (1.64, 0.44),
    ("spatial", "reflective", "rhombus"): (1.01, 0.46),
}

#: Trajectory sizes of the seed's runs (m).
SEED_SIZES = {("planar", "circle"): 0.100, ("planar", "rhombus"): 0.050,
              ("spatial", "circle"): 0.150, ("spatial", "rhombus"): 0.075}

#: The seed's measured maximum tracking errors (mm) of its pulley-equipped (reflective) robots.
SEED_PULLEY_MAX_MM: Dict[Tuple[str, str], float] = {
    (robot, shape): measured[0] for (robot, design, shape), measured in SEED_MEASURED.items() if design == "reflective"
}
