"""Writes this example's samples: SIMULATED readings, not measurements.

The "real" robot is example_6dof with every frame anchor moved by up to ±10 mm (except the six
gauge coordinates, which stay at their drawn values), its encoders read the cable lengths plus
a per-cable offset of up to ±5 mm, and every reading has Gaussian noise of 0.2 mm. The 100
poses are the ones `plan_poses` picks for the information they give (each one wrench-feasible,
in the order of a short tour). Writes samples.csv, as_built_truth.toml and true_offsets.csv
into FOLDER (default: the current directory):

    python examples/calibration/simulate_samples.py [FOLDER]

then calibrate the drawing against them (see README.md in this folder). The samples shipped in
`cdpr.examples` (calibration_samples.csv, which examples/calibration/samples.csv links to) are
this script's output.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import cdpr
from cdpr.calibration import plan_poses

GAUGE = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)]
K = 100


def as_built(nominal: cdpr.Robot, rng: np.random.Generator, name: str | None = None) -> cdpr.Robot:
    """The nominal robot with every frame anchor moved by up to ±10 mm, except the gauge
    coordinates (one uniform draw of the anchors' shape from ``rng``)."""
    description = nominal.to_dict()
    frame = np.asarray(description["frame_anchors"], float)
    delta = rng.uniform(-0.010, 0.010, frame.shape)
    for i, a in GAUGE:
        delta[i, a] = 0.0
    description["frame_anchors"] = (frame + delta).tolist()
    if name is not None:
        description["name"] = name
    return cdpr.Robot.from_dict(description)


def main(folder: Path) -> None:
    rng = np.random.default_rng(2026)
    nominal = cdpr.Robot.from_file(cdpr.examples.path("example_6dof.toml"))
    truth = as_built(nominal, rng, "example_6dof_as_built (simulated)")
    low = np.array([-3.0, -2.5, 0.8, -0.3, -0.3, -0.3])
    high = np.array([3.0, 2.5, 2.5, 0.3, 0.3, 0.3])
    fixed = [f"frame_anchors[{i}].{'xyz'[a]}" for i, a in GAUGE]
    poses = plan_poses(nominal, K, region=(low, high), fixed=fixed, seed=2026)
    offsets = rng.uniform(-0.005, 0.005, 8)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0.0, 2e-4, (K, 8))
    header = ",".join(f"cable {i}" for i in range(8))
    folder.mkdir(parents=True, exist_ok=True)
    np.savetxt(folder / "samples.csv", readings, delimiter=",", header=header, comments="", fmt="%.6f")
    truth.to_file(folder / "as_built_truth.toml")
    np.savetxt(folder / "true_offsets.csv", offsets[None, :], delimiter=",", header=header, comments="", fmt="%.6f")
    print(f"wrote {K} simulated samples to {folder / 'samples.csv'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path.cwd())
