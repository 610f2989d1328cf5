"""Writes this example's samples: SIMULATED readings, not measurements.

The "real" robot is examples/example_6dof.toml with every frame anchor moved by up to ±10 mm
(except the six gauge coordinates, which stay at their drawn values), its encoders read the
cable lengths plus a per-cable offset of up to ±5 mm, and every reading has Gaussian noise of
0.2 mm. 60 poses are drawn at random in the hall. Run from the repository root:

    python examples/calibration/simulate_samples.py

then calibrate the drawing against them (see README.md in this folder).
"""

from pathlib import Path

import numpy as np

import cdpr

HERE = Path(__file__).parent
GAUGE = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)]


def main() -> None:
    rng = np.random.default_rng(2026)
    nominal = cdpr.Robot.from_file(HERE.parent / "example_6dof.toml")
    description = nominal.to_dict()
    frame = np.asarray(description["frame_anchors"], float)
    delta = rng.uniform(-0.010, 0.010, frame.shape)
    for i, a in GAUGE:
        delta[i, a] = 0.0
    description["frame_anchors"] = (frame + delta).tolist()
    description["name"] = "example_6dof_as_built (simulated)"
    truth = cdpr.Robot.from_dict(description)
    k = 60
    poses = np.column_stack(
        [rng.uniform(-3.5, 3.5, k), rng.uniform(-2.5, 2.5, k), rng.uniform(0.8, 2.6, k), rng.uniform(-0.2, 0.2, (k, 3))]
    )
    offsets = rng.uniform(-0.005, 0.005, 8)
    readings = truth.cable_lengths(poses) + offsets + rng.normal(0.0, 2e-4, (k, 8))
    header = ",".join(f"cable {i}" for i in range(8))
    np.savetxt(HERE / "samples.csv", readings, delimiter=",", header=header, comments="", fmt="%.6f")
    truth.to_file(HERE / "as_built_truth.toml")
    np.savetxt(HERE / "true_offsets.csv", offsets[None, :], delimiter=",", header=header, comments="", fmt="%.6f")
    print(f"wrote {k} simulated samples to {HERE / 'samples.csv'}")


if __name__ == "__main__":
    main()
