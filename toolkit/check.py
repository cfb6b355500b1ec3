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
from .geometry import RobotGeometry, pair_distance
from .scene import Scene
from .trajectory import Trajectory

__all__ = ["CollisionReport", "check_trajectory", "check_postures", "densify", "thin",
           "align_postures", "self_touching", "PositionReport", "position_report"]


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
        min_self_clearance_bound: True when min_self_clearance is the sphere cover's lower
            bound of it (``clearance="obstacles"`` or False), not python-fcl's distance.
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
    min_self_clearance_bound: bool = False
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
            "min_self_clearance_bound": self.min_self_clearance_bound,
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
            at_least = ">= " if self.min_self_clearance_bound else ""
            lines.append(f"  min self clearance: {at_least}{1000 * self.min_self_clearance:.1f} "
                         f"mm at t = {self.min_self_clearance_time:.3f} s")
        for t, a, b in self.collisions:
            lines.append(f"  COLLISION at t = {t:.3f} s: {a} - {b}")
        for t, a, b in self.self_collisions:
            lines.append(f"  SELF-COLLISION at t = {t:.3f} s: {a} - {b}")
        return "\n".join(lines)


@dataclass(frozen=True)
class PositionReport:
    """A trajectory's joint positions against the robot's position limits.

    Attributes:
        joint_names: (N,) in the robot's order.
        lower, upper: (N,) the limits [rad or m]: the robot's ``limits_lower``,
            ``limits_upper`` (the URDF's, or the robot file's ``position_limits``; [-pi, pi]
            for a continuous joint), those the planner and the timing keep to.
        worst: (N,) per joint the sample value nearest to (or farthest beyond) a limit.
        times: (N,) when it occurs [s] (the first such sample).
        margin: (N,) its distance inside the limits [rad or m], negative when outside.
        tolerance: a joint counts as outside beyond this margin [rad or m].
    """

    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    worst: np.ndarray
    times: np.ndarray
    margin: np.ndarray
    tolerance: float = 1e-9

    @property
    def ok(self) -> bool:
        """Every joint within its limits (to ``tolerance``) at every sample."""
        return bool(np.all(self.margin >= -self.tolerance))

    def violations(self) -> list[tuple[str, float, float, float, float]]:
        """(joint, worst value, lower, upper, time [s]) of every joint outside its limits."""
        return [(name, float(self.worst[j]), float(self.lower[j]), float(self.upper[j]),
                 float(self.times[j]))
                for j, name in enumerate(self.joint_names) if self.margin[j] < -self.tolerance]

    def to_dict(self) -> dict:
        """JSON-ready mapping (infinite limits and margins as None)."""
        def nums(x):
            return [float(v) if math.isfinite(v) else None for v in np.asarray(x, float)]

        return {"ok": self.ok, "joints": list(self.joint_names),
                "lower": nums(self.lower), "upper": nums(self.upper),
                "worst": nums(self.worst), "time": nums(self.times),
                "margin": nums(self.margin), "tolerance": self.tolerance,
                "violations": [[j, v, *nums([lo, hi]), t]
                               for j, v, lo, hi, t in self.violations()]}

    def summary(self) -> str:
        """A table for the terminal: per joint the limits, the worst value, its margin, when."""
        status = "within limits" if self.ok else "EXCEEDS LIMITS"
        lines = [f"joint position limits: {status}",
                 f"  {'joint':<22}{'lower':>10}{'upper':>10}{'worst':>12}{'margin':>12}"
                 f"{'time':>10}"]
        for j, name in enumerate(self.joint_names):
            mark = "!" if self.margin[j] < -self.tolerance else " "
            lines.append(f"  {name:<22}{self.lower[j]:>10.4g}{self.upper[j]:>10.4g}"
                         f"{self.worst[j]:>12.6g}{self.margin[j]:>11.3g}{mark}"
                         f"{self.times[j]:>9.3f}s")
        lines.append("  (limits, worst value and its margin inside them [rad or m], time of "
                     "the worst value)")
        return "\n".join(lines)


def position_report(trajectory: Trajectory, robot, tolerance: float = 1e-9) -> PositionReport:
    """Check every sample's joint positions against the robot's position limits.

    Args:
        trajectory: its joints must be the robot's, in any order (:func:`align_postures`).
        robot: a :class:`cortical.robot.Robot` (its ``joint_names``, ``limits_lower`` and
            ``limits_upper``).
        tolerance: allowed excess beyond a limit [rad or m].
    """
    q = align_postures(trajectory, robot.joint_names)                   # (T, N)
    lower = np.asarray(robot.limits_lower, float)
    upper = np.asarray(robot.limits_upper, float)
    margins = np.minimum(q - lower, upper - q)                          # (T, N)
    k = np.argmin(margins, axis=0)                                      # first smallest
    cols = np.arange(q.shape[1])
    return PositionReport(tuple(robot.joint_names), lower.copy(), upper.copy(), q[k, cols],
                          trajectory.times[k], margins[k, cols], float(tolerance))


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
    _check_steps(max_link_step, max_joint_step)
    times, postures = np.asarray(times, float), np.asarray(postures, float)
    dq = np.diff(postures, axis=0)                                     # (T-1, N)
    if not len(dq):
        return times[:1].copy(), postures[:1].copy()
    link = np.max(np.abs(dq) @ geometry.reach.T, axis=1)               # motion_bound per step
    joint = np.max(np.abs(dq), axis=1)
    n = np.maximum(1, np.maximum(np.ceil(link / max_link_step),
                                 np.ceil(joint / max_joint_step) if math.isfinite(
                                     max_joint_step) else 0)).astype(np.int64)
    step = np.repeat(np.arange(len(dq)), n)                            # (C-1,) the step
    first = np.cumsum(n) - n
    s = (np.arange(len(step)) - first[step] + 1) / n[step]             # (0, 1] along it
    ts = times[step] + s * (times[step + 1] - times[step])
    qs = postures[step] + s[:, None] * dq[step]
    return np.r_[times[:1], ts], np.vstack([postures[:1], qs])


def _check_steps(max_link_step: float, max_joint_step: float) -> None:
    """Raise SpecError unless max_link_step is a positive finite number [m] and max_joint_step
    a positive number [rad] (inf: no bound on the joints' steps)."""
    for name, v, finite in (("max_link_step", max_link_step, True),
                            ("max_joint_step", max_joint_step, False)):
        try:
            x = float(v)
        except (TypeError, ValueError):
            x = math.nan
        if not x > 0 or (finite and not math.isfinite(x)):
            what = "positive finite" if finite else "positive"
            raise SpecError(f"expected a {what} {name}, got {v}", key=name,
                            expected="> 0, finite" if finite else "> 0", got=v)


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
    from . import kernels

    link = np.ascontiguousarray((geometry.reach @ steps.T).T)  # (T-1, G) each object's bound
    keep = np.empty(len(postures), np.int64)
    n = kernels.thin_samples(link, np.ascontiguousarray(steps), float(max_link_step),
                             float(max_joint_step), keep)
    return keep[:n].copy()


def check_postures(geometry: RobotGeometry, scene: Scene | None, times: np.ndarray,
                   postures: np.ndarray, *, self_collision: bool = True, cover=None,
                   clearance: bool = True) -> dict:
    """Exact checks at the given postures (C, N); the fields of a :class:`CollisionReport`.

    With the robot's sphere cover (``cover``, a :class:`cortical.clearance.SphereCover`) the
    pairs python-fcl measures are chosen by the cover's lower bounds (:func:`_check_culled`);
    the result is the same. Without ``clearance`` (and with a cover) only the contacts are
    exact: the smallest clearances are the cover's lower bounds of them."""
    scene = scene if scene is not None else Scene(())
    if cover is not None and len(postures) and _cover_blocks(cover) is not None:
        return _check_culled(geometry, cover, scene, np.asarray(times, float),
                             np.asarray(postures, float), self_collision, clearance)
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


# a sphere bound within this of an exact distance [m] may reach it (FCL's GJK tolerance)
_GUARD = 1e-6
_CHUNK = 1024  # postures per pass of the cover's bounds


def _cover_blocks(cover) -> np.ndarray | None:
    """Start of each collision object's spheres in the cover (G,), or None when the spheres
    are not grouped by object in object order (then the cover does not serve the check)."""
    obj = cover.obj
    G = len(cover.geometry.objects)
    starts = np.flatnonzero(np.r_[True, np.diff(obj) != 0]) if len(obj) else np.zeros(0, int)
    if len(starts) != G or not np.array_equal(obj[starts], np.arange(G)):
        return None
    return starts


def _cover_bounds(geometry: RobotGeometry, cover, scene: Scene, R: np.ndarray, t: np.ndarray,
                  c: np.ndarray, self_collision: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds of python-fcl's distances at K postures given their joint placements
    R (K, J, 3, 3), t (K, J, 3) and sphere centres c (K, P, 3) [m]: robot-obstacle (K, G O)
    [m], pair (g, o) in column g O + o, the smallest sphere clearance of object g's spheres
    (:func:`cortical.clearance.sphere_distances`, mesh obstacles by their cheap bound); and
    self (K, len(self_pairs)) [m] in ``geometry.self_pairs`` order, the smallest gap of the
    pair's spheres (:func:`cortical.kernels.grouped_gaps`), or for the object pairs the cover
    leaves out, the gap of the objects' bounding balls."""
    from .clearance import _place, sphere_distances

    K = len(R)
    starts = _cover_blocks(cover)
    lb_scene = np.zeros((K, 0))
    if len(scene):
        d = sphere_distances(c, cover.scene_radius, scene, cutoff=-math.inf)  # (K, P, O)
        lb_scene = np.minimum.reduceat(d, starts, axis=1).reshape(K, -1)
    pairs = geometry.self_pairs if self_collision else []
    lb_self = np.full((K, len(pairs)), -math.inf)
    if not len(pairs):
        return lb_scene, lb_self
    sp = cover.self_pairs
    cols, missing = _pair_columns(geometry, cover)
    if len(sp):
        from . import kernels

        kernels.grouped_gaps(np.ascontiguousarray(c), cover.radius, sp, cols, lb_self)
        lb_self[:, missing] = -math.inf  # the pairs the cover leaves out
    if missing:
        b = _place(R, t, geometry.joints, geometry.centers)            # (K, G, 3)
        for i in missing:
            g, h = pairs[i]
            lb_self[:, i] = (np.linalg.norm(b[:, g] - b[:, h], axis=-1)
                             - geometry.radii[g] - geometry.radii[h])
    return lb_scene, lb_self


def _pair_columns(geometry: RobotGeometry, cover) -> tuple[np.ndarray, list[int]]:
    """For :func:`_cover_bounds`: the column of ``geometry.self_pairs`` of each sphere pair of
    the cover (its objects' pair), and the self pairs no sphere pair stands for; the same at
    every call, kept on the cover."""
    key = ("pair_columns", id(geometry))
    found = cover._cache.get(key)
    if found is None:
        G = len(geometry.objects)
        column = {g * G + h: i for i, (g, h) in enumerate(geometry.self_pairs)}
        sp = cover.self_pairs
        cols = np.array([column[int(a) * G + int(b)] for a, b in
                         zip(cover.obj[sp[:, 0]], cover.obj[sp[:, 1]], strict=True)], np.int64)
        missing = sorted(set(range(len(geometry.self_pairs))) - set(cols.tolist()))
        found = cover._cache[key] = (cols, missing)
    return found


def self_touching(cover, postures: np.ndarray) -> np.ndarray:
    """(K,) bool: whether some pair of ``geometry.self_pairs`` touches (python-fcl's signed
    distance <= 0) at each posture (K, N) [rad] -- ``geometry.self_distance(mu).distance <= 0``
    at every posture, with python-fcl measuring only the pairs whose sphere-cover bound
    (:func:`_cover_bounds`) is <= 0."""
    geometry = cover.geometry
    mu = np.atleast_2d(np.asarray(postures, float))
    if _cover_blocks(cover) is None:
        return np.array([geometry.self_distance(m).distance <= 0 for m in mu])
    R, t, c = cover.poses_and_centers(mu)
    _, lb = _cover_bounds(geometry, cover, Scene(()), R, t, c, True)
    Ro, to = geometry.object_placements(R, t)
    out = np.zeros(len(mu), bool)
    for k, col in zip(*np.nonzero(lb <= _GUARD), strict=True):
        if out[k]:
            continue
        g, h = geometry.self_pairs[col]
        geometry.place_objects(Ro[k], to[k], (g, h))
        out[k] = pair_distance(geometry.objects[g], geometry.objects[h], True)[0] <= 0
    return out


def _check_culled(geometry: RobotGeometry, cover, scene: Scene, times: np.ndarray,
                  postures: np.ndarray, self_collision: bool, clearance: bool = True) -> dict:
    """:func:`check_postures` with the pairs python-fcl measures chosen by the sphere cover.

    The cover contains each object, so its sphere clearances are lower bounds of python-fcl's
    distances and are <= 0 where the objects touch (:mod:`cortical.clearance`). At every
    posture, python-fcl measures the pairs whose bound is <= 0 (within ``_GUARD``), and where
    one of them touches, the posture's colliding pairs are found as in the plain check
    (:meth:`cortical.geometry.RobotGeometry.collides`). The smallest clearances go through
    all (posture, pair) bounds in increasing order, measuring each until the bound exceeds
    the smallest distance found (starting from the pairs in contact, all measured: in
    penetration the spheres do not bound the depth): the same minimum (the earliest posture
    on a tie) as measuring every pair at every posture. Without ``clearance``, the smallest
    clearances are lower bounds: the smaller of the smallest bound and the distances
    measured."""
    K = len(postures)
    R, t, c = cover.poses_and_centers(postures)
    parts = [_cover_bounds(geometry, cover, scene, R[a:a + _CHUNK], t[a:a + _CHUNK],
                           c[a:a + _CHUNK], self_collision) for a in range(0, K, _CHUNK)]
    lb_scene = np.concatenate([p[0] for p in parts])
    lb_self = np.concatenate([p[1] for p in parts])
    O, pairs = len(scene), geometry.self_pairs
    Ro, to = geometry.object_placements(R, t)                           # (K, G, 3, 3), (K, G, 3)
    exact: dict = {}
    measured = [(math.inf, -1, -1), (math.inf, -1, -1)]  # per kind: the smallest measured

    def scene_d(k: int, col: int) -> float:
        if (0, k, col) not in exact:
            g, o = divmod(col, O)
            geometry.place_objects(Ro[k], to[k], (g,))
            d = exact[0, k, col] = pair_distance(geometry.objects[g], scene.objects[o],
                                                 scene.signed[o])[0]
            measured[0] = min(measured[0], (d, k, col))
        return exact[0, k, col]

    def self_d(k: int, col: int) -> float:
        if (1, k, col) not in exact:
            g, h = pairs[col]
            geometry.place_objects(Ro[k], to[k], (g, h))
            d = exact[1, k, col] = pair_distance(geometry.objects[g], geometry.objects[h],
                                                 True)[0]
            measured[1] = min(measured[1], (d, k, col))
        return exact[1, k, col]

    def touching(lb: np.ndarray, dist, label, self_pairs: bool) -> dict[int, set]:
        hits: dict[int, set] = {}
        ks, cols = np.nonzero(lb <= _GUARD)
        for k in np.unique(ks):
            mine = cols[ks == k]
            d = np.array([dist(int(k), int(c)) for c in mine])
            if d.min() > 0:
                continue
            mu = postures[k]
            now = (geometry.collides(mu, None, self_collision=True) if self_pairs else
                   geometry.collides(mu, scene, self_collision=False))
            hits[int(k)] = set(now) or {label(int(mine[int(np.argmin(d))]))}
        return hits

    def smallest(lb: np.ndarray, dist, kind: int) -> tuple[float, int, int]:
        flat = lb.ravel()
        best = (math.inf, -1, -1)
        if not flat.size:
            return best
        # the pairs in contact (bound <= _GUARD) are measured already: in penetration the
        # spheres do not bound the depth, so they all count; elsewhere the bound holds
        best = measured[kind]
        exact = clearance is True or (clearance == "obstacles" and kind == 0)
        if not exact and clearance is not False and best[0] <= 0:
            return best  # in contact: the depth measured (the spheres do not bound it)
        if not exact:  # a lower bound
            i = int(np.argmin(flat))
            return min(best, (float(flat[i]), *divmod(i, lb.shape[1])))
        # the candidates: bounds no greater than a distance known (the least bound's pair's)
        i0 = int(np.argmin(flat))
        k0, c0 = divmod(i0, lb.shape[1])
        cap = min(best[0], dist(k0, c0)) + _GUARD
        cand = np.flatnonzero(flat <= cap)
        for i in cand[np.argsort(flat[cand], kind="stable")]:
            if flat[i] - _GUARD > best[0]:
                break
            k, col = divmod(int(i), lb.shape[1])
            d = dist(k, col)
            if (d, k) < best[:2]:
                best = (d, k, col)
        return best

    out = {"ok": True, "min_clearance": math.inf, "min_clearance_time": None,
           "min_clearance_link": None, "min_clearance_other": None,
           "min_self_clearance": math.inf, "min_self_clearance_time": None,
           "collisions": [], "self_collisions": [], "checked_postures": K}
    hits, hits_self = {}, {}
    if O:
        def obstacle_pair(col):
            g, o = divmod(col, O)
            return geometry.links[g], scene.label(o)

        hits = touching(lb_scene, scene_d, obstacle_pair, False)
        d, k, col = smallest(lb_scene, scene_d, 0)
        if k >= 0:
            link, other = obstacle_pair(col)
            out.update(min_clearance=d, min_clearance_time=float(times[k]),
                       min_clearance_link=link, min_clearance_other=other)
    if self_collision and len(pairs):
        def link_pair(col):
            g, h = pairs[col]
            return geometry.links[g], geometry.links[h]

        hits_self = touching(lb_self, self_d, link_pair, True)
        d, k, _ = smallest(lb_self, self_d, 1)
        if k >= 0:
            out.update(min_self_clearance=d, min_self_clearance_time=float(times[k]))
        if clearance is not True and d > 0:  # the spheres' bound (contacts stay exact)
            out["min_self_clearance_bound"] = True
    active, active_self, last = set(), set(), -2
    for k in sorted(set(hits) | set(hits_self)):  # the postures in between touch nothing
        if k != last + 1:
            active, active_self = set(), set()
        now, now_self = hits.get(k, set()), hits_self.get(k, set())
        tk = float(times[k])
        out["collisions"] += [(tk, a, b) for a, b in sorted(now - active)]
        out["self_collisions"] += [(tk, a, b) for a, b in sorted(now_self - active_self)]
        active, active_self, last = now, now_self, k
    out["ok"] = not out["collisions"] and not out["self_collisions"]
    return out


def check_trajectory(geometry: RobotGeometry, scene: Scene | None, trajectory: Trajectory,
                     max_link_step: float = 0.01, *, max_joint_step: float = 0.01,
                     self_collision: bool = True, cover=None, clearance: bool = True
                     ) -> CollisionReport:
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
        cover: the robot's sphere cover (:class:`cortical.clearance.SphereCover`), which
            chooses the pairs python-fcl measures (:func:`check_postures`; the same report,
            faster); None: the cover if one is known without building it
            (:func:`cortical.clearance.known_cover`: a planner or a map file made it); False:
            none.
        clearance: measure the smallest clearances exactly; without, only the contacts are
            exact and (with a cover) the clearances are the cover's lower bounds of them
            (for a yes / no check); ``"obstacles"``: the clearance to the obstacles exact,
            the robot's to itself the cover's lower bound (the plan's final check: the
            exact self clearance measures thousands of pairs whose loose bounds lie below
            it).
    """
    if cover is None:
        from .clearance import known_cover

        cover = known_cover(geometry)
    _check_steps(max_link_step, max_joint_step)
    t0 = time.perf_counter()
    postures = align_postures(trajectory, geometry.robot.joint_names)
    keep = thin(geometry, postures, max_link_step, max_joint_step)
    times, dense = densify(geometry, trajectory.times[keep], postures[keep], max_link_step,
                           max_joint_step)
    fields = check_postures(geometry, scene, times, dense, self_collision=self_collision,
                            cover=cover or None, clearance=clearance)
    return CollisionReport(samples=len(trajectory), max_link_step=float(max_link_step),
                           seconds=time.perf_counter() - t0, **fields)
