"""The map as an inverse model: candidate postures for a sensory goal.

Section 2 of the paper: a forward model learned first, the inverse obtained from it. Here the
simplest inverse lookup: the elements whose sensory prototypes beta_i lie nearest to the goal
(hand position, and rotation when given) propose their motor prototypes mu_i as starting
postures. The planner's refinement uses them as restarts when the descent ends in a posture
from which damped least squares cannot reach the goal (typically a joint limit between the
current and the goal branch of the inverse kinematics).
"""

from __future__ import annotations

import weakref

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["candidate_postures", "ROTATION_SCALE"]

ROTATION_SCALE = 0.3  # [m] per unit of rotation-matrix (Frobenius) distance

_trees: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _tree(cmap, with_rotation: bool) -> cKDTree:
    cache = _trees.setdefault(cmap, {})
    if with_rotation not in cache:
        pts = cmap.sensory[:, :3]
        if with_rotation:
            pts = np.c_[pts, ROTATION_SCALE * cmap.sensory[:, 3:12]]
        cache[with_rotation] = cKDTree(pts)
    return cache[with_rotation]


def candidate_postures(cmap, position, rotation=None, k: int = 8) -> np.ndarray:
    """Motor prototypes (k, N) [rad] of the k elements nearest to the goal in sensory space.

    Args:
        cmap: a CorticalMap; rotation goals need its ``orientation`` sensor (columns 3:12).
        position: (3,) goal hand position [m].
        rotation: (3, 3) goal hand rotation, or None.
        k: number of candidates.
    """
    with_rot = rotation is not None and cmap.sensory.shape[1] >= 12
    goal = np.asarray(position, float)
    if with_rot:
        goal = np.r_[goal, ROTATION_SCALE * np.asarray(rotation, float).reshape(-1)]
    k = min(k, cmap.size)
    _, idx = _tree(cmap, with_rot).query(goal, k=k)
    return cmap.motor[np.atleast_1d(idx)].copy()
