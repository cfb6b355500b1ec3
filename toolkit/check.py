"""Dense collision checking of trajectories against a scene and the robot itself.

Samples closer together than the bounds below are thinned first (:func:`thin`; a trajectory
timed at 1 kHz moves far less than a centimetre per sample). Between two samples of a
trajectory the postures are interpolated linearly in joint space, with enough intermediate
checks that no point of the robot moves more than ``max_link_step`` [m]
between two checked postures. The bound is kinematic and posture-independent: along a straight
joint motion dmu, a point of collision object g moves at most sum_j reach[g, j] |dmu_j|, with
reach[g, j] the sum of the kinematic chain's offsets from joint j to the object plus the radius
of its bounding sphere (:attr:`cortical.geometry.RobotGeometry.reach`). Every checked posture is
measured with the exact geometry (convex link hulls, python-fcl): the signed distance to the
obstacles, the self-distance of the non-ignored link pairs, and on contact the colliding pairs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import SpecError, TrajectoryError
from .geometry import RobotGeometry
from .scene import Scene
from .trajectory import Trajectory

__all__ = ["CollisionReport", "check_trajectory", "check_postures", "densify", "thin",
           "align_postures"]


@dataclass(frozen=True)
class CollisionReport:
    """Result of a dense collision check.

    Attributes:
        ok: no obstacle contact and no self-collision at any checked posture.
        min_clearance: smallest robot-obstacle signed distance [m] (inf without obstacles).
        min_clearance_time: when it occurs [s] (None without obstacles).
        min_clearance_link, min_clearance_other: the pair at the smallest clearance.
        min_self_clearance: smallest distance between checked self pairs [m].
        min_self_clearance_time: when it occurs [s].
        collisions: (time [s], link, obstacle) at the start of each contact episode of a pair.
        self_collisions: (time [s], link, link) likewise.
        checked_postures: number of postures checked (samples and interpolated ones).
        samples: number of trajectory samples.
        max_link_step: the requested bound on any robot point's motion between checks [m].
        seconds: time the check took [s].
    """

    ok: bool
    min_clearance: float
    min_clearance_time: float | None
    min_clearance_link: str | None
    min_clearance_other: str | None
    min_self_clearance: float
    min_self_clearance_time: float | None
    collisions: list = field(default_factory=list)
    self_collisions: list = field(default_factory=list)
    checked_postures: int = 0
    samples: int = 0
    max_link_step: float = 0.01
    seconds: float = 0.0

    @property
    def status(self) -> str:
        return "clear" if self.ok else "colliding"

    def to_dict(self) -> dict:
        """JSON-ready mapping (inf distances as None), stored in ``trajectory.meta['collision']``.

        ``collisions`` and ``self_collisions`` are lists of [time [s], link, other].
        """
        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)

        return {
            "ok": self.ok,
            "status": self.status,
            "min_clearance": num(self.min_clearance),
            "min_clearance_time": num(self.min_clearance_time),
            "min_clearance_link": self.min_clearance_link,
            "min_clearance_other": self.min_clearance_other,
            "min_self_clearance": num(self.min_self_clearance),
            "min_self_clearance_time": num(self.min_self_clearance_time),
            "collisions": [[float(t), a, b] for t, a, b in self.collisions],
            "self_collisions": [[float(t), a, b] for t, a, b in self.self_collisions],
            "checked_postures": self.checked_postures,
            "samples": self.samples,
            "max_link_step": self.max_link_step,
            "seconds": round(self.seconds, 4),
        }

    def summary(self) -> str:
        """A few lines for the terminal."""
        lines = [f"collision check: {self.status} ({self.checked_postures} postures checked for "
                 f"{self.samples} samples, no robot point moves more than "
                 f"{1000 * self.max_link_step:g} mm between checks)"]
        if math.isfinite(self.min_clearance):
            lines.append(f"  min clearance to obstacles: {1000 * self.min_clearance:.1f} mm at "
                         f"t = {self.min_clearance_time:.3f} s ({self.min_clearance_link} - "
                         f"{self.min_clearance_other})")
        else:
            lines.append("  no obstacles")
        if math.isfinite(self.min_self_clearance):
            lines.append(f"  min self clearance: {1000 * self.min_self_clearance:.1f} mm at "
                         f"t = {self.min_self_clearance_time:.3f} s")
        for t, a, b in self.collisions:
            lines.append(f"  COLLISION at t = {t:.3f} s: {a} - {b}")
        for t, a, b in self.self_collisions:
            lines.append(f"  SELF-COLLISION at t = {t:.3f} s: {a} - {b}")
        return "\n".join(lines)


def align_postures(trajectory: Trajectory, joint_names) -> np.ndarray:
    """The trajectory's postures (T, N) reordered to ``joint_names`` (the robot's mu order).

    Raises TrajectoryError naming the missing and the extra joints when the sets differ.
    """
    names = list(trajectory.joint_names)
    want = list(joint_names)
    missing = [j for j in want if j not in names]
    extra = [j for j in names if j not in want]
    if missing or extra:
        raise TrajectoryError(
            f"trajectory joints do not match the robot's: missing {missing}, unexpected {extra}; "
            f"expected {want}")
    return trajectory.postures[:, [names.index(j) for j in want]]


def densify(geometry: RobotGeometry, times: np.ndarray, postures: np.ndarray,
            max_link_step: float, max_joint_step: float = math.inf
            ) -> tuple[np.ndarray, np.ndarray]:
    """Interpolated check postures so that no robot point moves more than max_link_step [m]
    and no joint more than max_joint_step [rad] between two checked postures.

    Args:
        times: (T,) [s]; postures: (T, N) [rad] in the robot's joint order.
    Returns:
        (C,) times and (C, N) postures, the samples included, C >= T.
    """
    for name, v in (("max_link_step", max_link_step), ("max_joint_step", max_joint_step)):
        if not (v > 0) or math.isnan(v):
            raise SpecError(f"expected a positive {name}, got {v}", key=name, expected="> 0",
                            got=v)
    ts, qs = [times[:1]], [postures[:1]]
    for k in range(len(times) - 1):
        dq = postures[k + 1] - postures[k]
        n = max(1, math.ceil(geometry.motion_bound(dq) / max_link_step),
                math.ceil(float(np.max(np.abs(dq), initial=0.0)) / max_joint_step))
        s = np.arange(1, n + 1) / n
        ts.append(times[k] + s * (times[k + 1] - times[k]))
        qs.append(postures[k] + s[:, None] * dq)
    return np.concatenate(ts), np.concatenate(qs)


def thin(geometry: RobotGeometry, postures: np.ndarray, max_link_step: float,
         max_joint_step: float = math.inf) -> np.ndarray:
    """Indices of the samples to check: the first, the last, and each sample beyond which the
    motion from the last kept one (summed along the samples in between, per collision object)
    would exceed max_link_step [m] or max_joint_step [rad]. Every skipped sample, and the
    path through it, stays within those bounds of a kept one: a trajectory sampled finely
    (1 kHz) is checked as densely as needed, not once per sample.

    Args:
        postures: (T, N) [rad]. Returns: (K,) increasing indices, 0 and T - 1 included.
    """
    steps = np.abs(np.diff(postures, axis=0))
    if len(steps) == 0:
        return np.arange(len(postures))
    link = (geometry.reach @ steps.T).T  # (T-1, G) motion bound of each object per step
    keep = [0]
    acc_link = np.zeros(link.shape[1])
    acc_joint = np.zeros(steps.shape[1])
    for k in range(len(steps)):
        acc_link += link[k]
        acc_joint += steps[k]
        if acc_link.max() > max_link_step or acc_joint.max() > max_joint_step:
            if keep[-1] != k:
                keep.append(k)  # the sample before this step
            acc_link, acc_joint = link[k].copy(), steps[k].copy()
    if keep[-1] != len(postures) - 1:
        keep.append(len(postures) - 1)
    return np.asarray(keep)


def check_postures(geometry: RobotGeometry, scene: Scene | None, times: np.ndarray,
                   postures: np.ndarray, *, self_collision: bool = True) -> dict:
    """Exact checks at the given postures (C, N); the fields of a :class:`CollisionReport`."""
    scene = scene if scene is not None else Scene(())
    best = (math.inf, None, None, None)
    best_self = (math.inf, None)
    collisions, self_collisions = [], []
    active, active_self = set(), set()
    for t, mu in zip(times, postures, strict=True):
        now, now_self = set(), set()
        if len(scene):
            r = geometry.scene_distance(mu, scene)
            if r.distance < best[0]:
                best = (r.distance, float(t), r.link, r.other)
            if r.distance <= 0:
                now = set(geometry.collides(mu, scene, self_collision=False))
                if not now:  # touching within FCL's tolerance: report the closest pair
                    now = {(r.link, r.other)}
        if self_collision:
            s = geometry.self_distance(mu)
            if s.distance < best_self[0]:
                best_self = (s.distance, float(t))
            if s.distance <= 0:
                now_self = set(geometry.collides(mu, None, self_collision=True)) or {
                    (s.link, s.other)}
        collisions += [(float(t), a, b) for a, b in sorted(now - active)]
        self_collisions += [(float(t), a, b) for a, b in sorted(now_self - active_self)]
        active, active_self = now, now_self
    return {
        "ok": not collisions and not self_collisions,
        "min_clearance": best[0], "min_clearance_time": best[1],
        "min_clearance_link": best[2], "min_clearance_other": best[3],
        "min_self_clearance": best_self[0], "min_self_clearance_time": best_self[1],
        "collisions": collisions, "self_collisions": self_collisions,
        "checked_postures": len(times),
    }


def check_trajectory(geometry: RobotGeometry, scene: Scene | None, trajectory: Trajectory,
                     max_link_step: float = 0.01, *, max_joint_step: float = 0.01,
                     self_collision: bool = True) -> CollisionReport:
    """Check a trajectory densely against the scene's obstacles and for self-collision.

    Args:
        geometry: the robot's collision geometry.
        scene: the obstacles (None or empty: self-collision only).
        trajectory: any :class:`cortical.trajectory.Trajectory` whose joint names are the
            robot's (in any order; CSV files of other tools included).
        max_link_step: no robot point moves more than this between two checks [m].
        max_joint_step: no joint moves more than this between two checks [rad] (the
            robometrics rule: a dense check at <= 0.01 rad joint steps).
        self_collision: also check the robot against itself.
    """
    t0 = time.perf_counter()
    postures = align_postures(trajectory, geometry.robot.joint_names)
    keep = thin(geometry, postures, max_link_step, max_joint_step)
    times, dense = densify(geometry, trajectory.times[keep], postures[keep], max_link_step,
                           max_joint_step)
    fields = check_postures(geometry, scene, times, dense, self_collision=self_collision)
    return CollisionReport(samples=len(trajectory), max_link_step=float(max_link_step),
                           seconds=time.perf_counter() - t0, **fields)
