"""The end of a plan on the exact body: the refinement tail and route following.

After the descent (:mod:`cortical.descent`) the hand is near the target, within what the map
resolves. The refinement (:func:`cortical.inverse.refine`, damped least squares with the map's
candidate postures and random postures as restarts) finishes it: its correction is blended
into the descent's last stretch (``smooth``: one continuous path) or appended as its own
joint-space segment; a correction whose motion the validator rejects (it collides) is left
out. When the hand still ends off the target after a descent along the navigation's route, the
route itself becomes the stretch's motion (:func:`follow_route`), when it is clear.

What happened is a :class:`Finish` (the correction, the route's fate); the plan's summary
keeps it under the refinement's record as the keys ``blended`` (samples), ``rejected`` and
``route_followed`` (:meth:`Finish.summary_keys`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from enum import Enum

import numpy as np

from . import inverse
from .descent import Descent, GradientDescent
from .task import TargetSpec
from .timing import path_length
from .virtual_target import minimum_jerk

__all__ = ["Correction", "RouteFollow", "Finish", "refine_tail", "follow_route",
           "pass_waypoint", "blend_correction"]

COLLIDES = "the refinement's motion collides"
ROUTE_COLLIDES = "rejected: the route's motion collides"


class Correction(Enum):
    """What became of the refinement's correction."""

    NONE = "none"  # none needed (the refinement left the posture where it was)
    BLENDED = "blended"  # blended into the descent's last stretch
    APPENDED = "appended"  # appended as its own segment
    REJECTED = "rejected"  # its motion collides: left out


class RouteFollow(Enum):
    """What became of following the navigation's route (:func:`follow_route`)."""

    NONE = "none"  # not tried (no route, the hand on the target, the route off it)
    FOLLOWED = "followed"
    REJECTED = "rejected"  # its motion collides


@dataclass(frozen=True)
class Finish:
    """The outcome of the refinement tail: its correction (``blended``: the samples of the
    stretch it was blended into) and the route following."""

    correction: Correction = Correction.NONE
    blended: int = 0
    route: RouteFollow = RouteFollow.NONE

    def summary_keys(self) -> dict:
        """The keys the refinement's record gets: ``rejected`` (why), ``blended`` (samples),
        ``route_followed`` (True, or why not)."""
        out: dict = {}
        if self.correction is Correction.REJECTED:
            out["rejected"] = COLLIDES
        elif self.correction is Correction.BLENDED:
            out["blended"] = self.blended
        if self.route is RouteFollow.FOLLOWED:
            out["route_followed"] = True
        elif self.route is RouteFollow.REJECTED:
            out["route_followed"] = ROUTE_COLLIDES
        return out


def refine_tail(pl: GradientDescent, d: Descent, last: TargetSpec, validator=None) -> dict:
    """The refinement on the exact body (:func:`cortical.inverse.refine`, with the map's
    candidate postures and random postures as restarts) at the end of ``pl``'s descent ``d``
    towards ``last``, blended into the descent's last stretch (``smooth``) or appended as its
    own segment; a refinement motion that ``validator`` (times (K,), postures (K, N)) -> bool
    rejects (it collides) is left out. Updates ``d`` in place; returns (and keeps in
    ``d.refine``) what it did: the refinement's record with :meth:`Finish.summary_keys` and
    its wall time ``seconds``."""
    s = pl.settings
    if not s.refine or d.no_path is not None:
        return d.refine
    t1, c1 = time.perf_counter(), time.process_time()
    mu = d.postures[-1]
    seeds = None
    if pl.cmap is not None and s.restarts and s.candidates:
        def seeds():  # the map's candidates, looked up only when a restart needs them
            return inverse.candidate_postures(pl.cmap, last.position, last.rotation, s.restarts)
    if last.joints is not None:  # a joint goal: the refinement ends on it, as it is
        mu_ref = np.asarray(last.joints, float)
        info = {"converged": True, "joint_goal": True,
                "joint_error": float(np.max(np.abs(mu_ref - mu)))}
    else:
        mu_ref, info = inverse.refine(pl.robot, mu, last, pl.lower, pl.upper,
                                      tolerance=s.tolerance * 1e-2, seeds=seeds,
                                      restarts=s.restarts, seed=s.seed)
    finish = Finish()
    if not np.allclose(mu_ref, mu):
        finish = (_blend(pl, d, mu_ref, validator) if s.smooth
                  else _append(pl, d, mu_ref, last, validator))
    if pl._target_error(d.postures[-1], last) > 1.0:
        finish = Finish(finish.correction, finish.blended,
                        follow_route(pl, d, last, validator))
    info.update(finish.summary_keys())
    info["seconds"] = time.perf_counter() - t1
    d.refine = info
    d.refine_cpu_seconds = time.process_time() - c1
    return info


def _blend(pl: GradientDescent, d: Descent, mu_ref: np.ndarray, validator) -> Finish:
    """The correction to mu_ref blended into the last stretch of ``d`` (in place), unless
    ``validator`` rejects the blended stretch."""
    stretch = d.stretch
    blended = blend_correction(np.asarray(d.postures[stretch:]), mu_ref, pl.lower, pl.upper)
    if validator is not None and not validator(np.asarray(d.times[stretch:]), blended):
        return Finish(Correction.REJECTED)
    d.postures[stretch:] = list(blended)
    return Finish(Correction.BLENDED, len(blended))


def _append(pl: GradientDescent, d: Descent, mu_ref: np.ndarray, last: TargetSpec,
            validator) -> Finish:
    """The correction to mu_ref appended to ``d`` as its own joint-space segment (minimum
    jerk; 0.5 s, or the whole duration when a joint moves more than 0.05 rad), unless
    ``validator`` rejects it."""
    s = pl.settings
    mu = d.postures[-1]
    n = max(2, int(round(min(s.duration, 0.5) / s.dt)))
    far = np.max(np.abs(mu_ref - mu)) > 0.05
    n = max(n, int(round(s.duration / s.dt))) if far else n
    t = d.times[-1]
    seg_t = t + s.dt * np.arange(1, n + 1)
    seg = mu + (mu_ref - mu) * minimum_jerk(np.arange(1, n + 1) / n)[:, None]
    if validator is not None and not validator(np.r_[[t], seg_t], np.vstack([mu, seg])):
        return Finish(Correction.REJECTED)
    d.times.extend(seg_t.tolist())
    d.postures.extend(seg)
    d.virtual_targets.extend([np.asarray(last.position, float)] * n)
    d.potentials.extend([np.nan] * n)
    return Finish(Correction.APPENDED)


def follow_route(pl: GradientDescent, d: Descent, target: TargetSpec,
                 validator=None) -> RouteFollow:
    """The navigation's route itself as the motion of the stretch, when the descent along
    it ended off the target and the refinement could not finish (its motion collides, or
    it did not converge): the route's postures (start, graph elements, goal posture on the
    target; every segment checked at the navigation's clearance) followed in joint space,
    minimum jerk over the route's duration, kept (``d`` changed in place) when ``validator``
    finds it clear."""
    if pl.navigator is None or not d.route_objects:
        return RouteFollow.NONE
    route = d.route_objects[-1]
    P = np.asarray(route.postures, float)
    if len(P) < 2 or pl._target_error(P[-1], target) > 1.0:
        return RouteFollow.NONE
    start = np.asarray(d.postures[d.stretch], float)
    if np.max(np.abs(P[0] - start)) > 1e-9:
        P = np.vstack([start, P])
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(seg)]
    if arc[-1] <= 0.0:
        return RouteFollow.NONE
    s = pl.settings
    duration = float(d.routes[-1]["duration"]) if d.routes else s.duration
    n = max(2, int(math.ceil(duration / s.dt)))
    where = arc[-1] * minimum_jerk(np.arange(1, n + 1) / n)
    path = np.stack([np.interp(where, arc, P[:, j]) for j in range(P.shape[1])], axis=1)
    path = np.clip(path, pl.lower, pl.upper)
    t0 = d.times[d.stretch]
    times = t0 + s.dt * np.arange(1, n + 1)
    if validator is not None and not validator(np.r_[[t0], times], np.vstack([start, path])):
        return RouteFollow.REJECTED
    del d.times[d.stretch + 1:], d.postures[d.stretch + 1:]
    del d.virtual_targets[d.stretch + 1:], d.potentials[d.stretch + 1:]
    d.times.extend(times.tolist())
    d.postures.extend(path)
    d.virtual_targets.extend([np.asarray(target.position, float)] * n)
    d.potentials.extend([np.nan] * n)
    return RouteFollow.FOLLOWED


def pass_waypoint(pl: GradientDescent, d: Descent, target: TargetSpec, mu: np.ndarray,
                  t: float, validator=None) -> tuple[np.ndarray, float] | None:
    """A waypoint whose hold ended off the target (a field held the hand off it, or the
    descent stalled): the refinement tail on it (:func:`refine_tail`, kept in
    ``d.waypoint_refines``), so the plan passes it. Returns the posture and time [s] the next
    target starts from, or None when it had nothing to do (no way, or on the target)."""
    if d.no_path is not None or pl._target_error(mu, target) <= 1.0:
        return None
    cpu = d.refine_cpu_seconds
    info = refine_tail(pl, d, target, validator)
    d.waypoint_refines.append(info)
    d.refine, d.refine_cpu_seconds = {}, cpu + d.refine_cpu_seconds
    return d.postures[-1], float(d.times[-1])


def blend_correction(postures: np.ndarray, goal: np.ndarray, lower: np.ndarray,
                      upper: np.ndarray) -> np.ndarray:
    """The refinement's correction as part of the descent's last stretch: postures (K, N)
    shifted by w(s) (goal - postures[-1]), w the minimum-jerk profile of the stretch's
    joint-space arc length s (0 at its start, 1 at its end), so the path ends at ``goal``
    without a separate segment, and the correction grows as the arm moves."""
    arc = path_length(postures)
    w = minimum_jerk(arc / arc[-1]) if arc[-1] > 1e-9 else np.linspace(0.0, 1.0, len(arc))
    out = postures + w[:, None] * (np.asarray(goal, float) - postures[-1])
    out[-1] = goal
    return np.clip(out, lower, upper)

