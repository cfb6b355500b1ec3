"""Rotations from the file formats' orientation keys (shared by obstacles and targets).

``rpy``: fixed-axis roll, pitch, yaw [rad], R = Rz(yaw) Ry(pitch) Rx(roll), as in URDF.
``quaternion``: [x, y, z, w], scalar last.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["rpy_to_matrix", "quaternion_to_matrix"]


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """Fixed-axis roll-pitch-yaw [rad] (3,) -> rotation (3, 3), R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternion [x, y, z, w] (scalar last) (4,) -> rotation (3, 3)."""
    x, y, z, w = (float(v) for v in np.asarray(q, float) / np.linalg.norm(q))
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
