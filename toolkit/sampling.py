"""Random postures in a joint box (the training data, the lateral connections' samples, the
accuracy's test postures), optionally only those whose hand lies in a workspace box.

Imported by :mod:`cortical.training`, :mod:`cortical.lateral` and :mod:`cortical.accuracy`;
imports none of them.
"""

from __future__ import annotations

import numpy as np

from .errors import SpecError

__all__ = ["sample_region"]


def sample_region(robot, count: int, rng: np.random.Generator, lower=None, upper=None,
                  workspace=None, *, max_draws: int = 50_000_000) -> np.ndarray:
    """Postures (count, N) [rad] uniform in the joint box, and with ``workspace`` = (lo (3,),
    hi (3,)) [m] only those whose hand lies in that box (rejection sampling, so the postures
    are uniform over the region). Raises SpecError when the box is (almost) unreachable."""
    lo = robot.lower if lower is None else np.asarray(lower, float)
    hi = robot.upper if upper is None else np.asarray(upper, float)
    if workspace is None:
        return rng.uniform(lo, hi, size=(count, robot.nq))
    wlo, whi = (np.asarray(v, float) for v in workspace)
    out, have, draws = [], 0, 0
    batch = max(1024, 2 * count)
    while have < count:
        mu = rng.uniform(lo, hi, size=(batch, robot.nq))
        x = robot.hand_position(mu)
        ok = np.all((x >= wlo) & (x <= whi), axis=1)
        out.append(mu[ok])
        have += int(ok.sum())
        draws += batch
        rate = have / draws
        if have < count and (draws >= max_draws or (draws >= 20_000 and rate < 1e-3)):
            raise SpecError(f"only {have} of {draws} postures in the joint box put the hand in "
                            f"the workspace box; narrow the joint box or widen the workspace",
                            key="workspace", got=[wlo.tolist(), whi.tolist()])
        batch = int(min(max(1024, 1.2 * (count - have) / max(rate, 1e-3)), 2_000_000))
    return np.concatenate(out)[:count]
