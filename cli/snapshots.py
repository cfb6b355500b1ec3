"""Samples of the target field at three instants of a plan (for the paper's Figure 3)."""

from __future__ import annotations

import numpy as np


def field_snapshots(cmap, traj, count: int = 3):
    """[(t [s], samples (M,), virtual target (3,))] at the start, middle and end of the
    virtual target's motion: e_i = 1/2 |x_v(t) - x_i|^2 on every element."""
    if cmap is None or traj.virtual_target is None:
        return []
    vt = traj.virtual_target
    moving = np.flatnonzero(np.linalg.norm(np.diff(vt, axis=0), axis=1) > 1e-12)
    last = int(moving[-1]) + 1 if moving.size else len(vt) - 1
    picks = np.linspace(0, last, count).round().astype(int)
    out = []
    for k in picks:
        e = 0.5 * ((cmap.sensory[:, :3] - vt[k]) ** 2).sum(-1)
        out.append((float(traj.times[k]), e, vt[k].copy()))
    return out
