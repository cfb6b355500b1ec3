"""The record of a plan: its summary measured with exact forward kinematics, and its
trajectories (section 5 of the paper's measures).

:func:`record` turns a finished descent (:class:`cortical.descent.Descent`) into a
:class:`PlanResult`: the planned path (the descent's samples at its own timing), the executed
trajectory (that path timed to the robot's limits at the control rate, :func:`timed`), and the
typed :class:`PlanSummary` (:func:`summarize`: errors, path measures, limit margins;
:func:`waypoint_errors`: where the executed trajectory passes each waypoint). A trajectory
over a motion limit is not reported reached.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import pinocchio as pin

from .descent import Descent
from .fallbacks import Fallback, fallbacks_of, names
from .records import NavigationRecord, RefineRecord, TimingRecord
from .timing import Limits, TimingSettings, kinematic_report, parameterize, path_length, retime
from .trajectory import Trajectory

__all__ = ["PlanSummary", "PlanResult", "record", "timed", "summarize", "waypoint_errors"]

JOINT_TOLERANCE = 1e-6  # [rad] a joint goal's end: the descent and the refinement end on it


@dataclass(frozen=True)
class PlanSummary(Mapping):
    """The summary of a plan (typed), measured with exact forward kinematics.

    Also a read-only mapping of its fields (``summary["final_error"]``, ``"message" in
    summary``): the optional fields that are None read as absent, as in the record's JSON
    (:meth:`to_dict`, the trajectory meta's ``summary``).

    Attributes:
        reached: within the tolerance(s), the joint limits and the motion limits.
        final_error: hand position error at the end [m]; orientation_error [rad] or None;
            joint_error: with a joint goal, the largest joint's error at the end [rad] (reached
            within the target's ``joint_tolerance``, else ``JOINT_TOLERANCE``).
        waypoint_errors: with several targets, per waypoint before the last where the executed
            trajectory passes it in order ({position [m], orientation [rad], time [s] on the
            trajectory's clock, reached}; :func:`waypoint_errors`), or None.
        path_length [m], straight_length [m], path_ratio: the hand's path against the
            straight segments through the targets; deviation: largest sideways distance [m];
        orientation_drift [rad]; limit_margin [rad] (negative: outside); within_limits.
        tolerance [m]; duration [s] of the executed trajectory; planned_duration [s].
        steps, descent_seconds, plan_seconds (descent + refinement, wall), plan_cpu_seconds,
        step_seconds (per descent step, the navigation's route searches and the waypoints'
        refinements excluded), gain,
        hand_mode, gradient, compiled,
        virtual_target ("straight" or "navigation").
        refine, timing, kinematics, planned_peaks: the records of the refinement, the
        timing, the motion-limit check and the descent's own peaks (mappings); navigation:
        the routes' records; message: why not reached; batched: plans in the lockstep batch.
        fallbacks: the fallbacks of the method the plan used
        (:class:`cortical.fallbacks.Fallback` values, sorted; [] for none).
    """

    reached: bool
    final_error: float
    path_length: float
    straight_length: float
    path_ratio: float
    deviation: float
    orientation_drift: float
    limit_margin: float
    within_limits: bool
    tolerance: float
    duration: float
    steps: int = 0
    descent_seconds: float = 0.0
    plan_seconds: float = 0.0
    plan_cpu_seconds: float = 0.0
    step_seconds: float = 0.0
    gain: float | None = None
    hand_mode: str = ""
    gradient: str = ""
    compiled: bool = False
    virtual_target: str = "straight"
    planned_duration: float = 0.0
    within_motion_limits: bool = True
    orientation_error: float | None = None
    joint_error: float | None = None
    waypoint_errors: list | None = None
    refine: dict | None = None
    timing: dict | None = None
    kinematics: dict | None = None
    planned_peaks: dict | None = None
    navigation: list | None = None
    message: str | None = None
    batched: int | None = None
    fallbacks: list = field(default_factory=list)

    _OPTIONAL: ClassVar[tuple[str, ...]] = ("orientation_error", "joint_error",
                                            "waypoint_errors",
                                            "navigation", "message", "batched")

    @classmethod
    def from_dict(cls, d: Mapping) -> PlanSummary:
        """From the record's mapping (:meth:`to_dict`); an unknown key is a TypeError."""
        return cls(**d)

    def to_dict(self) -> dict:
        """The JSON-ready mapping (optional fields left out when None)."""
        return {k: v for k, v in self.items()}

    def __getitem__(self, key: str):
        if key not in self.__dataclass_fields__ or key.startswith("_"):
            raise KeyError(key)
        value = getattr(self, key)
        if value is None and key in self._OPTIONAL:
            raise KeyError(key)
        return value

    def __iter__(self):
        return (k for k in self.__dataclass_fields__ if not k.startswith("_") and
                (k not in self._OPTIONAL or getattr(self, k) is not None))

    def __len__(self) -> int:
        return sum(1 for _ in self)


@dataclass(frozen=True)
class PlanResult:
    """What the planner returns: the trajectory, its summary and whether it succeeded.

    ``trajectory`` is the executed motion (timed to the robot's limits at the control rate);
    ``planned`` the descent's own samples at its own timing (``dt`` apart). ``collision``:
    the dense check of the executed trajectory (:func:`cortical.assemble.final_check`, which
    :func:`cortical.assemble.plan_task` runs): a plan is reached only when it is clean, and a
    colliding one has ``status`` "colliding".

    The typed records of its stages (:mod:`cortical.records`; the summary holds their
    mappings): ``navigation`` (a :class:`cortical.records.NavigationRecord` per route),
    ``refine`` (:class:`cortical.records.RefineRecord`, None when it did not run) and
    ``timing`` (:class:`cortical.records.TimingRecord`). ``fallbacks``: the fallbacks of the
    method that made the plan (:class:`cortical.fallbacks.Fallback`), whatever its status."""

    trajectory: Trajectory
    summary: PlanSummary
    reached: bool
    status: str  # "reached", "not_reached" or "no_path" ("colliding" is set by the checker)
    routes: tuple = ()  # the navigation's cortical.navigation.Route per target, if it ran
    planned: Trajectory | None = None  # the descent's own samples and timing (the plan)
    collision: object = None  # the final check's cortical.check.CollisionReport, once run
    fallbacks: frozenset[Fallback] = frozenset()
    navigation: tuple[NavigationRecord, ...] = ()
    refine: RefineRecord | None = None
    timing: TimingRecord | None = None

    @property
    def final_error(self) -> float:
        return self.summary.final_error


def timed(robot, ts: TimingSettings, planned: Trajectory, keep=()) -> Trajectory:
    """The planned path (the descent's samples and timing) as the executed trajectory:
    timed to the robot's limits at the control rate (:func:`cortical.timing.parameterize`),
    or with ``timing.mode: planned`` the descent's own timing resampled at that rate.
    Each sample keeps its planned time (``planned_times``); the virtual target and the
    potential are the descent's at that planned time. ``keep``: indices of planned
    postures the timed path passes exactly (the waypoints)."""
    if ts.mode == "planned":
        times, q, v, a = retime(planned.postures, planned.times, ts.rate)
        planned_t = times + planned.times[0]
    else:
        path = parameterize(planned.postures, Limits.of(robot), ts, keep=keep)
        times, q, v, a = path.times, path.positions, path.velocities, path.accelerations
        s_plan, first = np.unique(path_length(planned.postures), return_index=True)
        planned_t = np.interp(path.s, s_plan, planned.times[first])
    vt = None
    if planned.virtual_target is not None:
        vt = np.stack([np.interp(planned_t, planned.times, planned.virtual_target[:, i])
                       for i in range(3)], axis=1)
    pot = None
    if planned.potential is not None:
        pot = np.interp(planned_t, planned.times, planned.potential)
    return Trajectory(times, q, robot.joint_names, robot.hand_position(q), vt, pot,
                      dict(planned.meta), velocities=v, accelerations=a,
                      planned_times=planned_t)


def record(robot, settings, d: Descent, targets, *, gain: float | None, compiled: bool,
           navigation: bool, batched: int | None = None) -> PlanResult:
    """The plan's record: the planned path (the descent ``d``'s samples at its own timing),
    its summary measured with exact forward kinematics, and the executed trajectory timed to
    the robot's limits at the control rate (:func:`timed`). ``settings``: the planner's
    (:class:`cortical.descent.PlannerSettings`); gain, compiled, navigation: what the descent
    ran with, for the summary; batched: plans in the lockstep batch."""
    s = settings
    P = np.asarray(d.postures)
    planned = Trajectory(np.asarray(d.times), P, robot.joint_names, robot.hand_position(P),
                         np.asarray(d.virtual_targets), np.asarray(d.potentials, float))
    summary = summarize(robot, planned, targets, d.segments, d.start_rotation,
                        tolerance=s.tolerance, orientation_tolerance=s.orientation_tolerance)
    refine = _refine_record(d)
    nav = tuple(NavigationRecord.from_dict(r) for r in d.routes)
    fallbacks = fallbacks_of(refine, nav)
    summary.update(_descent_keys(d), gain=gain, hand_mode=s.hand, gradient=s.gradient,
                   compiled=compiled, refine=refine.to_dict() if refine else None,
                   virtual_target="navigation" if navigation else "straight",
                   fallbacks=names(fallbacks))
    if nav:
        summary["navigation"] = [n.to_dict() for n in nav]
    if d.no_path is not None:
        summary["reached"] = False
        summary["message"] = d.no_path
    # the record: the path timed to the robot's limits at the control rate
    traj, kin, timing = _timed_keys(robot, s, planned, targets, summary)
    if not kin.ok and summary["reached"]:
        summary["reached"] = False
        k, j, r, tk = kin.violations()[0]
        summary["message"] = (f"the trajectory exceeds the {k} limit of {j} by {r:.2f}x at "
                              f"t = {tk:.3f} s")
    reached = bool(summary["reached"])
    if reached:
        status = "reached"
    elif d.no_path:
        status = "no_path"
    else:
        status = "not_reached" if kin.ok else "exceeds_limits"
    if batched is not None:
        summary["batched"] = batched
    typed = PlanSummary.from_dict(summary)
    out = typed.to_dict()
    traj = traj.with_meta(status=status, summary=out, limits=robot.motion_limits,
                          fallbacks=out["fallbacks"])
    if d.routes:
        traj = traj.with_meta(navigation=d.routes)
    planned = planned.with_meta(status=status, summary=out, fallbacks=out["fallbacks"])
    return PlanResult(traj, typed, reached, status, tuple(d.route_objects), planned,
                      fallbacks=fallbacks, navigation=nav, refine=refine, timing=timing)


def _refine_record(d: Descent) -> RefineRecord | None:
    """The refinement's record (the last target's, with the waypoints' it finished), or
    None when it did not run."""
    refined = dict(d.refine or {})
    if d.waypoint_refines:  # what the refinement did at the waypoints it finished
        refined["waypoints"] = list(d.waypoint_refines)
    return RefineRecord.from_dict(refined) if refined else None


def _descent_keys(d: Descent) -> dict:
    """The summary's record of the descent's steps and times."""
    refine_seconds = d.refine.get("seconds", 0.0) if d.refine else 0.0
    # the descent's steps alone: the navigation's route searches and the waypoints'
    # refinements (inside the descent's time) are in their own records
    other = d.navigation_seconds + sum(w.get("seconds", 0.0) for w in d.waypoint_refines)
    return dict(steps=d.steps, descent_seconds=d.seconds,
                plan_seconds=d.seconds + refine_seconds,
                plan_cpu_seconds=d.cpu_seconds + d.refine_cpu_seconds,
                step_seconds=max(d.seconds - other, 0.0) / max(d.steps, 1))


def _timed_keys(robot, s, planned: Trajectory, targets, summary: dict):
    """The executed trajectory (:func:`timed`, passing the waypoints exactly) and its
    motion-limit report; ``summary`` gets the timing's record, the durations, the peaks and
    the waypoints as the trajectory passes them. Returns (trajectory, report, the timing's
    :class:`cortical.records.TimingRecord`)."""
    t2 = time.perf_counter()
    visits = (_visits(_position_scores(planned.hand, [t.position for t in targets[:-1]],
                                       s.tolerance))
              if len(targets) > 1 else ())
    traj = timed(robot, s.timing, planned, keep=visits)
    kin = kinematic_report(traj, Limits.of(robot))
    own = kinematic_report(planned, Limits.of(robot))  # the descent's own timing
    timing = TimingRecord(s.timing.mode, s.timing.rate, s.timing.jerk, s.timing.scale,
                          time.perf_counter() - t2)
    summary.update(planned_duration=planned.duration, duration=traj.duration,
                   planned_peaks={k: own.max_ratio(k) for k in
                                  ("velocity", "acceleration", "jerk")},
                   timing=timing.to_dict(), kinematics=kin.to_dict(), within_motion_limits=kin.ok)
    if len(targets) > 1:  # the waypoints as the executed trajectory passes them
        summary["waypoint_errors"] = waypoint_errors(robot, traj, targets, s.tolerance,
                                                     s.orientation_tolerance)
        if not all(w["reached"] for w in summary["waypoint_errors"]):
            summary["reached"] = False
    return traj, kin, timing


def summarize(robot, traj: Trajectory, targets, segments, start_rotation, *,
              tolerance: float, orientation_tolerance: float) -> dict:
    """Quality of a planned motion, measured with exact forward kinematics.

    final_error [m]; orientation_error [rad] (when the target has one); waypoint_errors
    (with several targets: per waypoint before the last, where the hand passes it in order,
    {position [m], orientation [rad] when asked, time [s], reached}: a plan is reached only when
    every waypoint is, within the same tolerances); path_length [m];
    path_ratio (hand path length / straight-line length through the targets); deviation [m]
    (largest sideways distance of the hand from the straight segments); orientation_drift
    [rad] (largest rotation of the hand from its initial orientation; planar arms: of the sum
    of joint angles); limit_margin [rad] (smallest distance to a URDF joint limit).
    """
    hand = traj.hand
    final = hand[-1]
    last = targets[-1]
    final_error = float(np.linalg.norm(final - last.position))
    out = {"final_error": final_error}
    rot_ok = True
    if last.joints is not None:  # a joint goal: the largest joint error at the end [rad]
        err = np.abs(traj.postures[-1] - last.joints)
        tol = JOINT_TOLERANCE if last.joint_tolerance is None else last.joint_tolerance
        out["joint_error"] = float(err.max())
        rot_ok = bool(np.all(err <= tol))
    if last.rotation is not None:
        R = robot.hand_pose(traj.postures[-1]).rotation
        oe = float(np.linalg.norm(pin.log3(last.rotation @ R.T)))
        out["orientation_error"] = oe
        rot_ok = oe <= orientation_tolerance
    path = float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum())
    straight = float(sum(np.linalg.norm(b - a) for a, b in segments))
    out["path_length"] = path
    out["straight_length"] = straight
    out["path_ratio"] = path / straight if straight > 1e-9 else float("nan")
    # sideways deviation from the segment a->b, over the whole path (nearest segment)
    best = np.full(len(hand), np.inf)
    for a, b in segments:
        ab = np.asarray(b, float) - a
        L2 = float(ab @ ab)
        s = (np.zeros(len(hand)) if L2 < 1e-12
             else np.clip((hand - a) @ ab / L2, 0.0, 1.0))
        best = np.minimum(best, np.linalg.norm(hand - (a + s[:, None] * ab), axis=1))
    out["deviation"] = float(best.max()) if len(hand) else 0.0
    if start_rotation is not None:
        drift = 0.0
        stride = max(1, len(traj) // 200)
        for q in traj.postures[::stride]:
            R = robot.hand_pose(q).rotation
            drift = max(drift, float(np.linalg.norm(pin.log3(start_rotation.T @ R))))
        out["orientation_drift"] = drift
    else:
        sums = traj.postures.sum(1)
        out["orientation_drift"] = float(np.max(np.abs(sums - sums[0])))
    via_ok = True
    if len(targets) > 1:
        out["waypoint_errors"] = waypoint_errors(robot, traj, targets, tolerance,
                                                 orientation_tolerance)
        via_ok = all(w["reached"] for w in out["waypoint_errors"])
    margin = np.minimum(traj.postures - robot.limits_lower, robot.limits_upper - traj.postures)
    out["limit_margin"] = float(margin.min())
    out["within_limits"] = bool(margin.min() >= -1e-9)
    out["reached"] = bool(final_error <= tolerance and rot_ok and via_ok
                          and out["within_limits"])
    out["tolerance"] = tolerance
    out["duration"] = float(traj.times[-1])
    return out


def waypoint_errors(robot, traj: Trajectory, targets, tolerance: float,
                    orientation_tolerance: float) -> list[dict]:
    """The waypoints before the last target, on the trajectory ``traj``: per waypoint where
    the hand passes it in order (:func:`_visits` on the errors in units of the tolerances:
    position / ``tolerance`` [m], and the angle to its rotation / ``orientation_tolerance``
    [rad] when it has one), {position [m], orientation [rad] when the waypoint has one,
    time [s], reached}. A waypoint after a missed one is not reached (the plan did not go on
    from it), whatever its distance."""
    hand = traj.hand if traj.hand is not None else robot.hand_position(traj.postures)
    way = list(targets[:-1])
    scores = _position_scores(hand, [t.position for t in way], tolerance)
    angles = {}
    for j, tg in enumerate(way):
        if tg.rotation is not None:
            angles[j] = np.array([np.linalg.norm(pin.log3(tg.rotation @ robot.hand_pose(q)
                                                          .rotation.T))
                                  for q in traj.postures])
            scores[j] = np.maximum(scores[j], angles[j] / orientation_tolerance)
    out, ok_so_far = [], True
    for j, i in enumerate(_visits(scores)):
        err = {"position": float(np.linalg.norm(hand[i] - way[j].position)),
               "time": float(traj.times[i])}
        if j in angles:
            err["orientation"] = float(angles[j][i])
        ok_so_far = ok_so_far and bool(scores[j, i] <= 1.0)
        err["reached"] = ok_so_far
        out.append(err)
    return out


def _position_scores(hand: np.ndarray, points: list, tolerance: float) -> np.ndarray:
    """(n, T): the distances of the path ``hand`` (T, 3) [m] to each point (n,) in units of
    ``tolerance`` [m]."""
    if not len(points):
        return np.zeros((0, len(hand)))
    return np.linalg.norm(hand[None] - np.asarray(points, float)[:, None], axis=2) / tolerance


def _visits(scores: np.ndarray) -> list[int]:
    """Sample indices i_1 <= ... <= i_n at which a path passes n waypoints in order, from
    their errors ``scores`` (n, T) in units of their tolerances (<= 1: within).

    Each waypoint in turn, from the previous one's sample on: where the path first comes
    within its tolerance, the sample of least error of that pass; when it never does, the
    sample of least error (its closest approach). The first pass leaves the most of the
    path to the waypoints after it, so the path passes every waypoint in order exactly when
    these samples are all within; and a waypoint the path never reaches does not move the
    samples of the ones before it."""
    out, prev = [], 0
    for row in np.asarray(scores, float):
        rest = row[prev:]
        inside = np.flatnonzero(rest <= 1.0)
        if inside.size:
            start = int(inside[0])
            leave = np.flatnonzero(rest[start:] > 1.0)
            end = start + int(leave[0]) if leave.size else len(rest)
            i = prev + start + int(np.argmin(rest[start:end]))
        else:
            i = prev + int(np.argmin(rest))
        out.append(i)
        prev = i
    return out

