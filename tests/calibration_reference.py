"""An independent SciPy formulation of the calibration problem (point model), for the tests
and the benchmarks: the same residuals r = g·m − l − o (or g·m − l + l(q_ref)), written in
NumPy from the conventions, solved by ``scipy.optimize.least_squares`` with a sparse Jacobian
pattern (``jac_sparsity``), so finite differences are grouped."""

from __future__ import annotations

import re

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import lil_matrix
from scipy.spatial.transform import Rotation

ANGLE_INDEX = {"2T": [], "1R2T": [2], "3T": [], "1R3T": [3], "3R3T": [3, 4, 5]}
POSITION_DIM = {"2T": 2, "1R2T": 2, "3T": 3, "1R3T": 3, "3R3T": 3}


def _parse(name: str):
    m = re.fullmatch(r"(\w+)\[(\d+)\](?:\.([xyz]))?", name)
    group, cable, axis = m.group(1), int(m.group(2)), m.group(3)
    return group, cable, "xyz".index(axis) if axis else None


def rotations(motion: str, poses: np.ndarray) -> np.ndarray:
    k = poses.shape[0]
    angles = np.zeros((k, 3))
    if motion in ("1R2T", "1R3T"):
        angles[:, 2] = poses[:, -1]
    elif motion == "3R3T":
        angles = poses[:, 3:6]
    return Rotation.from_euler("xyz", angles).as_matrix()


def lengths(motion: str, frame: np.ndarray, platform: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(K, n) point-model lengths; anchors (n, 3), poses (K, dof)."""
    pd = POSITION_DIM[motion]
    position = np.zeros((poses.shape[0], 3))
    position[:, :pd] = poses[:, :pd]
    e = position[:, None, :] + np.einsum("kab,ib->kia", rotations(motion, poses), platform)
    return np.linalg.norm(frame[None, :, :] - e, axis=2)


class Problem:
    """x = [free parameters in the core's order, unknown pose coordinates sample by sample]."""

    def __init__(self, robot, readings, names, poses=None, reference=None):
        self.motion = robot.motion
        self.n = robot.n_cables
        self.dof = robot.dof
        self.readings = np.asarray(readings, float)
        self.k = self.readings.shape[0]
        self.frame = np.zeros((self.n, 3))
        self.platform = np.zeros((self.n, 3))
        pd = POSITION_DIM[self.motion]
        self.frame[:, :pd] = np.asarray(robot.frame_anchors, float)[:, :pd]
        self.platform[:, :pd] = np.asarray(robot.platform_anchors, float)[:, :pd]
        self.names = list(names)
        self.parsed = [_parse(name) for name in self.names]
        self.poses = np.full((self.k, self.dof), np.nan) if poses is None else np.array(poses, float)
        self.unknown = np.isnan(self.poses)
        self.reference = None if reference is None else np.asarray(reference, float)[None, :]
        self.p = len(self.names)

    def unpack(self, x):
        frame = self.frame.copy()
        platform = self.platform.copy()
        offsets = np.zeros(self.n)
        gains = np.ones(self.n)
        for value, (group, cable, axis) in zip(x[: self.p], self.parsed):
            if group == "frame_anchors":
                frame[cable, axis] = value
            elif group == "platform_anchors":
                platform[cable, axis] = value
            elif group == "offsets":
                offsets[cable] = value
            elif group == "gains":
                gains[cable] = value
        poses = self.poses.copy()
        poses[self.unknown] = x[self.p :]
        return frame, platform, offsets, gains, poses

    def residuals(self, x):
        frame, platform, offsets, gains, poses = self.unpack(x)
        l = lengths(self.motion, frame, platform, poses)
        if self.reference is not None:
            return (gains * self.readings - l + lengths(self.motion, frame, platform, self.reference)).ravel()
        return (gains * self.readings - l - offsets).ravel()

    def sparsity(self):
        m = self.k * self.n
        pattern = lil_matrix((m, self.p + int(self.unknown.sum())), dtype=int)
        for j, (group, cable, _axis) in enumerate(self.parsed):
            pattern[cable :: self.n, j] = 1
        column = self.p
        for k in range(self.k):
            for _ in range(int(self.unknown[k].sum())):
                pattern[k * self.n : (k + 1) * self.n, column] = 1
                column += 1
        return pattern

    def start(self, values, poses):
        return np.concatenate([np.asarray(values, float), np.asarray(poses, float)[self.unknown]])

    def solve(self, x0, loss="linear", f_scale=1.0, tol=1e-8, max_nfev=None, x_scale=1.0):
        return least_squares(
            self.residuals,
            x0,
            jac_sparsity=self.sparsity(),
            method="trf",
            loss=loss,
            f_scale=f_scale,
            ftol=tol,
            xtol=tol,
            gtol=tol,
            max_nfev=max_nfev,
            x_scale=x_scale,
        )
