"""Accuracy of a cortical map: held-out evaluation against exact forward kinematics, and the
training region a task needs (:func:`task_region`)."""

from __future__ import annotations

import numpy as np

from .map import CorticalMap
from .sampling import sample_region

__all__ = ["evaluate", "accuracy_summary", "task_region", "ACCURACY_KEYS"]


ACCURACY_KEYS = ("mean", "median", "p95", "max", "reach", "count", "seed")


def accuracy_summary(evaluation: dict) -> dict:
    """The scalar part of :func:`evaluate`'s result, as recorded in a map's ``meta.accuracy``."""
    return {k: evaluation[k] for k in ACCURACY_KEYS}


def evaluate(cmap: CorticalMap, robot, count: int = 2000, seed: int = 1) -> dict:
    """Held-out accuracy of the map's hand position against exact forward kinematics.

    Postures are drawn uniformly in the map's region (its joint box, and its workspace box
    for a regional map) with ``default_rng(seed)``. Returns a dict of mean/median/p95/max hand
    errors [m], the same in % of the robot's reach, the median orientation error (Frobenius
    norm of the rotation-matrix residual, when the map senses orientation), and the postures,
    exact and estimated hand positions (for plots).
    """
    rng = np.random.default_rng(seed)
    lo = np.asarray(cmap.meta.get("range", {}).get("lower", robot.lower))
    hi = np.asarray(cmap.meta.get("range", {}).get("upper", robot.upper))
    workspace = cmap.meta.get("region", {}).get("workspace")
    mu = sample_region(robot, count, rng, lo, hi, workspace)
    beta = robot.observe(mu)
    exact = beta[:, :3]
    est_all = np.concatenate([cmap.forward(mu[i: i + 4096]) for i in range(0, count, 4096)])
    est = est_all[:, :3]
    err = np.linalg.norm(exact - est, axis=1)
    reach = robot.reach
    stats = {
        "mean": float(err.mean()),
        "median": float(np.median(err)),
        "p95": float(np.percentile(err, 95)),
        "max": float(err.max()),
    }
    out = {
        **stats,
        **{f"{k}_pct": 100.0 * v / reach for k, v in stats.items()},
        "reach": reach,
        "count": count,
        "seed": seed,
        "postures": mu,
        "exact": exact,
        "estimate": est,
    }
    if robot.has_orientation:
        sl = robot.sensor_slice("orientation")
        out["orientation_median"] = float(np.median(np.linalg.norm(
            est_all[:, sl] - beta[:, sl], axis=1)))
    return out


def task_region(robot, start, positions, *, margin: float = 0.1, half_width: float = 0.3,
                workspace: bool = True) -> dict:
    """Training options for a regional map of a task: the joint box start +- ``half_width``
    [rad] (within the limits; 0.3, as ``cortical train --region``) and, with ``workspace``,
    the hand box spanning the start hand position and the target ``positions`` (K, 3) [m],
    padded by ``margin`` [m].

    Returns keyword arguments for :func:`train` (``lower``, ``upper``, ``workspace``)."""
    q0 = np.asarray(start, float)
    lo = np.maximum(robot.limits_lower, q0 - half_width)
    hi = np.minimum(robot.limits_upper, q0 + half_width)
    out = {"lower": lo.tolist(), "upper": hi.tolist()}
    if workspace:
        pts = np.vstack([robot.hand_position(q0), np.atleast_2d(np.asarray(positions, float))])
        out["workspace"] = [(pts.min(0) - margin).tolist(), (pts.max(0) + margin).tolist()]
    return out
