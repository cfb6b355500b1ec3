"""The navigation field: a potential spread from the goal over the map's lateral connections.

A field of local potentials (eq. 8) has local minima: among obstacles the descent stops in
front of them. The map's lateral connections (:mod:`cortical.lateral`) carry a field without
them: the geodesic distance to the goal over the free part of the graph,

    phi_i = min over free paths i -> goal of the summed connection lengths |mu_a - mu_b| [rad],

computed by Dijkstra's algorithm (``scipy.sparse.csgraph``) from the goal postures, with the
elements in collision inhibited (left out of the graph). phi is a field on the elements like
any other (eq. 4); on the free graph its only minima are the goal elements: every free element
with a finite phi has a neighbour with a smaller one (its predecessor towards the goal). The
virtual target descends it: from the start it follows the chain of decreasing phi to the goal.

The steps (:func:`navigate`):

1. **Free elements.** The clearance of every element against the scene and against the robot
   itself (:mod:`cortical.clearance`, a sphere cover of the links placed at every prototype);
   an element is free when both are at least ``clearance`` [m].
2. **Goal postures.** The map as inverse model proposes the elements whose sensory prototypes
   lie nearest to the target; the exact refinement (damped least squares on the body) turns
   them into postures that put the hand on the target (keeping ``limit_margin`` from the
   joint limits when it can); those that collide (python-fcl,
   obstacles and self) are rejected. Up to ``goals`` distinct ones are kept.
3. **The field.** Start and goals join the graph through their ``connect`` nearest free
   elements; Dijkstra from the goals gives phi on every element.
4. **Lazy edges.** Only the connections on the path are checked, densely (joint steps of at
   most ``edge_step`` [rad], sphere-cover clearance); a blocked one is removed and the field
   recomputed, at most ``repairs`` times.
5. **Growth.** When the map is too sparse near a goal (its nearest free element farther than
   ``sparse`` [rad]) or the free graph holds no path (a narrow passage), ``grow`` elements
   are added around the goals and along the start-goal segment, connected to their nearest
   nodes, and the search runs (again), at most twice more. The map grows locally,
   for this scene only; the plan's metadata records how many elements were added.
6. **Bridge.** When even the grown graph holds no way (a goal deep in a compartment, a narrow
   window), two trees grow from the parts of the graph joined to the start and to the goals
   by connections found free, towards random postures and then towards each other
   (RRT-Connect, each step checked like a connection), at most ``bridge`` rounds; their
   postures become nodes of the graph.
7. **Shortcut and smoothing.** Random shortcuts between path postures that are free, then
   corner cutting (Chaikin) when the smoothed path stays free.

The planner's virtual target then moves along the path (minimum jerk in time), see
:class:`cortical.virtual_target.RouteTarget`; the descent tracks it with the target, posture,
joint-limit, self-collision and obstacle fields, and the last stretch is the plain hand target.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from .bridge import connect
from .clearance import self_clearance, sphere_distances
from .collide import Checker, CollisionCore
from .errors import NoPathError
from .fields import barrier
from .search import BLOCKED, FREE, UNCERTAIN, UNKNOWN, MapGraph, SceneGraph

__all__ = ["NavigationSettings", "Route", "NoPathError", "navigate",
           "goal_postures", "navigation_field", "free_elements", "segment_postures",
           "navigator_for", "map_graph"]


@dataclass(frozen=True)
class NavigationSettings:
    """Settings of the navigation (a task file's ``navigation:`` block).

    Attributes:
        goals: collision-free goal postures to look for.
        repairs: times a blocked path is recomputed before growing the map.
        grow: elements added around the goals and the start-goal segment when no path exists.
        clearance: least clearance of a free element (sphere cover) and along a path (sphere
            cover, else python-fcl) [m]; the connections that touch the start or a goal ask
            only the clearance that posture has.
        goal_clearance: least clearance of a goal posture [m].
        edge_step: joint step of the dense edge check [rad].
        connect: nearest free elements that start, goals and grown elements join.
        shortcuts: random shortcut attempts.
        sparse: the map grows near the goals before the first search when a goal's nearest
            free element is farther than this [rad].
        bridge: rounds of the trees that join the start's and the goals' sides of the graph
            through a narrow passage when even the grown graph holds no way (0: none).
        bridge_step: the trees' step [rad per joint].
        limit_margin: goal postures keep this distance from the joint limits when they can
            [rad] (the joint-limit field's margin, so the descent can rest at the goal).
        seed: seed of the random draws (growth, shortcuts, goal restarts).
        search: ``lazy`` (the default: :mod:`cortical.search`, an element's and a
            connection's clearance asked only when the search wants to use it) or ``full``
            (the clearance of every element first, then Dijkstra over the free graph).
        funnel: with the lazy search, within this joint distance [rad] of a start or goal
            posture whose own clearance is below ``clearance`` (a grasp), the clearance
            asked of elements and connections falls linearly to that posture's own, so the
            way can reach into where the goal sits.
        greedy: the lazy search's A* heuristic weight (1: the shortest way over the graph,
            phi exact on the settled nodes; above 1 fewer elements asked, a longer way).
        budget: the time the navigation may take [s] (the task's ``time_budget``, a MoveIt
            request's ``allowed_planning_time``): the lazy search and the bridge stop when it
            is spent, and the plan says so (``no_path``). None: no limit.
    """

    goals: int = 8
    repairs: int = 100
    grow: int = 2000
    clearance: float = 0.01
    goal_clearance: float = 0.005
    edge_step: float = 0.01
    connect: int = 10
    shortcuts: int = 40
    sparse: float = 0.3
    limit_margin: float = 0.1
    bridge: int = 20000
    bridge_step: float = 0.2
    seed: int = 0
    search: str = "lazy"
    funnel: float = 0.5
    greedy: float = 1.0
    budget: float | None = None


@dataclass(frozen=True)
class Route:
    """A collision-free way from the start to a goal posture.

    Attributes:
        postures: (P, N) the path's postures [rad], start first, goal last (after shortcut
            and smoothing).
        graph_path: (Q, N) the postures of the graph path before shortcut.
        goal: (N,) the goal posture reached.
        field: (M,) the navigation field phi on the map's elements [rad] (inf: off the free
            graph or unreachable).
        free: (M,) which elements are free.
        info: what happened (counts and seconds of each stage), for the plan's metadata.
        nodes: (V, N) every node of the searched graph [rad]: the map's M elements, then the
            start, the goals and the grown elements.
        edges: (E, 2) the graph's connections that were not found blocked.
        node_field: (V,) phi on every node [rad]; goal_nodes: (G,) the goals' node indices.
    """

    postures: np.ndarray
    graph_path: np.ndarray
    goal: np.ndarray
    field: np.ndarray
    free: np.ndarray
    info: dict = field(default_factory=dict)
    nodes: np.ndarray | None = None
    edges: np.ndarray | None = None
    node_field: np.ndarray | None = None
    goal_nodes: np.ndarray | None = None

    @property
    def length(self) -> float:
        """Joint-space length of the path [rad]."""
        return float(np.linalg.norm(np.diff(self.postures, axis=0), axis=1).sum())


def segment_postures(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """Postures (n + 1, N) from a to b (both included), no joint moving more than ``step``."""
    n = max(1, math.ceil(float(np.max(np.abs(b - a))) / step))
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    return a + s * (b - a)


_TIE = 1e-9  # [m] a clearance this close to the one asked counts as that one


class _Checker:
    """Sphere-cover clearance of postures against a scene and the robot itself."""

    def __init__(self, cover, scene, clearance: float):
        self.cover, self.scene, self.clearance = cover, scene, clearance
        self.postures_checked = 0
        self.exact_checked = 0

    def clear(self, mu: np.ndarray, clearance: float | None = None, *, exact: bool = True
              ) -> np.ndarray:
        """(K,) bool: postures mu (K, N) whose scene clearance is at least ``clearance`` [m]
        (default: the navigation's) and that do not collide with themselves.

        The sphere cover decides where it is clear (its clearance is a lower bound); where it
        is not, python-fcl's exact distance decides (``exact``, the default) or the posture
        counts as blocked (``exact=False``)."""
        mu = np.atleast_2d(mu)
        self.postures_checked += len(mu)
        c = self.cover.centers(mu)
        ok = np.ones(len(mu), bool)
        if len(self.scene):
            need = self.clearance if clearance is None else clearance
            # (K, P, O), at least ``need`` where a mesh's cheap bound is: the same answer
            d = sphere_distances(c, self.cover.scene_radius, self.scene, cutoff=need)
            ok = d.reshape(len(mu), -1).min(axis=1) >= need
            if exact and not ok.all():
                idx = np.nonzero(~ok)[0]
                self.exact_checked += len(idx)
                ok[idx] = self._scene_exact(mu[idx], d[idx], need)
        sc = self_clearance(c, self.cover)
        bad = ok & (sc <= 0)
        ok &= sc > 0
        if np.any(bad):  # python-fcl decides where the spheres overlap
            from .check import self_touching

            ok[bad] = ~self_touching(self.cover, mu[bad])
        return ok

    def least(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K,) the spheres' least clearance to the scene at postures mu (K, N) [m] (at most
        the navigation's clearance where a mesh's cheap bound is), and (K,) bool: clear of
        the robot itself (the spheres, python-fcl where they overlap)."""
        mu = np.atleast_2d(mu)
        self.postures_checked += len(mu)
        c = self.cover.centers(mu)
        if len(self.scene):
            d = sphere_distances(c, self.cover.scene_radius, self.scene, cutoff=self.clearance)
            least = d.reshape(len(mu), -1).min(axis=1)
        else:
            least = np.full(len(mu), np.inf)
        sc = self_clearance(c, self.cover)
        ok = sc > 0
        if not ok.all():
            from .check import self_touching

            bad = np.flatnonzero(~ok)
            ok[bad] = ~self_touching(self.cover, mu[bad])
        return least, ok

    def _scene_exact(self, mu: np.ndarray, d: np.ndarray, need: float) -> np.ndarray:
        """(K,) bool: python-fcl's scene clearance of postures mu (K, N) is at least ``need``
        [m] -- ``geometry.scene_distance(mu, scene, cutoff=need).distance >= need`` (to
        ``_TIE``) -- given their spheres' distances d (K, P, O) (:func:`sphere_distances` with
        cutoff ``need``), measuring only the (object, obstacle) pairs whose sphere bound is
        below ``need``, each object placed alone from the cover's compiled chain."""
        from .check import _cover_blocks
        from .geometry import pair_distance

        cover, scene, geom = self.cover, self.scene, self.cover.geometry
        starts = _cover_blocks(cover)
        if starts is None:
            return np.array([geom.scene_distance(m, scene, cutoff=need).distance >= need
                             for m in mu])
        lb = np.minimum.reduceat(d, starts, axis=1)                        # (K, G, O)
        out = np.ones(len(mu), bool)
        for k in range(len(mu)):
            for g, o in zip(*np.nonzero(lb[k] < need + 1e-6), strict=True):
                cover.place_objects(mu[k], (int(g),))
                # 1 nm: a start's or goal's own clearance is the clearance asked of the
                # connections at it, measured on Pinocchio's placement (this one agrees to
                # 1e-12, not bit for bit)
                d = pair_distance(geom.objects[g], scene.objects[o], scene.signed[o])[0]
                if d < need - _TIE:
                    out[k] = False
                    break
        return out

    def segment_free(self, a: np.ndarray, b: np.ndarray, step: float,
                     clearance: float | None = None) -> bool:
        """Whether the straight joint motion a -> b is clear at joint steps <= ``step``: the
        spheres of every posture, then python-fcl for those the spheres cannot clear, the
        postures nearest the spheres' worst first, stopping at the first blocked one."""
        dense = segment_postures(a, b, step)
        sphere_ok = self.clear(dense, clearance, exact=False)
        if np.all(sphere_ok):
            return True
        for k in np.nonzero(~sphere_ok)[0]:
            if not self.clear(dense[k], clearance)[0]:
                return False
        return True


class _CoreChecker(Checker):
    """The compiled collision core's checker (:class:`cortical.collide.Checker`), with the
    least clearances the lazy search's verdicts ask (:meth:`_Checker.least`)."""

    def least(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K,) the spheres' least clearance to the scene at postures mu (K, N) [m], and (K,)
        bool: clear of the robot itself (the spheres, python-fcl where they overlap)."""
        mu = np.atleast_2d(mu)
        self.postures_checked += len(mu)
        c = self.core.least(mu)
        ok = c.self > 0
        if not ok.all():
            from .check import self_touching

            bad = np.flatnonzero(~ok)
            ok[bad] = ~self_touching(self.cover, mu[bad])
        return np.asarray(c.scene, float), ok


def checker_for(cover, scene, clearance: float):
    """The navigation's posture and motion checker: the compiled collision core
    (:mod:`cortical.collide`) when the robot's joints form its compiled chain, else the
    sphere cover in numpy (:class:`_Checker`); the same answers (tested)."""
    if cover.geometry.chain is not None:
        return _CoreChecker(cover, scene, clearance)
    return _Checker(cover, scene, clearance)


def _elements(cmap, cover):
    """The elements' clearance computer for a cover (:class:`cortical.clearance.
    ElementClearance`), kept in the map's own cache (per cover)."""
    from .clearance import ElementClearance

    per_map = cmap._cache.setdefault("element_clearance", {})
    if id(cover) not in per_map or per_map[id(cover)].cover is not cover:
        per_map[id(cover)] = ElementClearance(cover, cmap.motor)
    return per_map[id(cover)]


def free_elements(cmap, cover, scene, clearance: float, self_clearance=None) -> dict:
    """Clearance of every element and which are free.

    Returns a dict: ``scene`` (M,) [m], ``self`` (M,) [m], ``free`` (M,) bool, ``seconds``.
    ``self_clearance`` (M,) may come from the map file (it does not depend on the scene).
    """
    t0 = time.perf_counter()
    ec = _elements(cmap, cover)
    c_self = ec.self_exact() if self_clearance is None else np.asarray(self_clearance)
    c_scene = ec.scene(scene) if len(scene) else np.full(cmap.size, np.inf)
    free = (c_scene >= clearance) & (c_self > 0.0)
    # where the spheres stay clear of the scene but within the clearance, python-fcl decides
    # (the cover is up to 30 mm loose: a table at the base would otherwise leave every element
    # of the UR10 blocked by its shoulder's spheres, 8 mm above the table, 38 mm exactly).
    # Spheres sunk into the scene count as blocked: deciding those sunk by less than 10 mm
    # exactly freed the UR5's elements on a table at its base plane (its shoulder's spheres
    # 1.7 mm in it at every posture, 24 mm clear exactly: 0 -> 55 % free), but the tight
    # postures it freed by a window's frame cost the Panda's window cell its way (no_path)
    near = np.flatnonzero((c_scene >= 0.0) & (c_scene < clearance) & (c_self > 0.0))
    if len(near):
        from .clearance import sphere_distances

        checker = _Checker(cover, scene, clearance)
        for a in range(0, len(near), 4096):
            k = near[a:a + 4096]
            mu = cmap.motor[k]
            d = sphere_distances(cover.centers(mu), cover.scene_radius, scene, cutoff=clearance)
            free[k] = checker._scene_exact(mu, d, clearance)
    return {"scene": c_scene, "self": c_self, "free": free, "exact": len(near),
            "seconds": time.perf_counter() - t0}


def goal_postures(robot, cmap, target, geometry, scene, checker: _Checker, lower, upper, *,
                  count: int = 8, seed: int = 0, start: np.ndarray | None = None,
                  goal_clearance: float = 0.0, limit_margin: float = 0.0,
                  info: dict | None = None) -> np.ndarray:
    """Up to ``count`` distinct collision-free postures (G, N) that put the hand on ``target``.

    Candidates: the start posture (the inverse-kinematics branch nearest to it), the map's
    inverse lookup (the elements whose sensory prototypes are nearest to the target), then
    random postures in the box; each refined on the exact body, moved away from obstacles in
    the null space of the hand task, and kept when it converges and its clearance (sphere
    cover, else python-fcl) is at least ``goal_clearance`` [m].

    The refinement first keeps ``limit_margin`` [rad] (at most a quarter of each joint's
    range) from the joint limits, where the joint-limit field does not act, so the descent can
    rest at the goal; only when no goal is found there does it use the whole box.
    ``info`` gets ``uncleared_goals`` (their count) when the goals are converged postures the
    clearing could not improve (a fallback: :attr:`cortical.fallbacks.Fallback.UNCLEARED_GOAL`).
    """
    from .inverse import candidate_postures

    seeds = [] if start is None else [np.asarray(start, float)]
    seeds += list(candidate_postures(cmap, target.position, target.rotation, k=4 * count))
    rng = np.random.default_rng(seed)
    seeds += list(rng.uniform(lower, upper, size=(25 * count, len(lower))))
    m = np.minimum(limit_margin, 0.25 * (upper - lower))
    boxes = [(lower + m, upper - m)] if limit_margin > 0 else []
    for lo, hi in boxes + [(lower, upper)]:
        out = _goals_in(robot, target, geometry, scene, checker, lo, hi, seeds, count,
                        goal_clearance, start, info)
        if len(out):
            return out
    return out


def _goals_in(robot, target, geometry, scene, checker: _Checker, lower, upper, seeds, count,
              goal_clearance, start=None, flags: dict | None = None) -> np.ndarray:
    """The goal postures found from ``seeds`` inside the box [lower, upper], each joint that
    turns freely a whole number of turns nearest to ``start`` (:func:`nearest_turn`: the same
    placement, without a swing round a full turn); after them (beyond ``count``), the goals
    that had turns taken off as they were found."""
    from .inverse import nearest_turn, refine
    from .obstacles import SelfCollisionField, SphereObstacleField

    out: list[np.ndarray] = []
    turns: list[np.ndarray] = []  # per goal in out: the whole turns nearest_turn took off
    fallback: list[np.ndarray] = []
    repel = [SphereObstacleField(checker.cover, scene, 1.0, 0.1),
             SelfCollisionField(checker.cover, 1.0, 0.05)]
    for q0 in seeds:
        q, info = refine(robot, np.clip(q0, lower, upper), target, lower, upper,
                         tolerance=1e-5)
        shift = np.zeros(len(q))
        if start is not None:
            wrapped = nearest_turn(q, start, lower, upper, robot.periodic)
            shift, q = q - wrapped, wrapped
        if not info["converged"] or any(np.max(np.abs(q - g)) < 0.2 for g in out):
            continue
        if not checker.clear(q, 0.0)[0]:  # in contact: rarely worth clearing
            continue
        cleared = _clearer(robot, q, target, repel, lower, upper, checker)
        if checker.clear(cleared, goal_clearance)[0]:
            if any(np.max(np.abs(cleared - g)) < 0.2 for g in out):
                continue
            out.append(cleared)
            turns.append(shift)
            if len(out) >= count:
                break
        elif len(fallback) < count and checker.clear(q, goal_clearance)[0] and not any(
                np.max(np.abs(q - g)) < 0.2 for g in fallback):
            # the clearing made it worse (its null-space steps follow the sphere fields'
            # gradients, which can lead into contact): the converged posture, kept for when
            # no cleared one is found
            fallback.append(q)
    # each goal also as found, whole turns away (the same placement, clear as well): the
    # way to the nearest turn may be blocked where the one round the turn is free
    for g, shift in zip(list(out), turns, strict=True):
        other = g + shift
        if (np.any(shift != 0.0) and np.all(other >= lower) and np.all(other <= upper)
                and not any(np.max(np.abs(other - h)) < 0.2 for h in out)):
            out.append(other)
    if not out and fallback and flags is not None:  # flagged: the plan counts this fallback
        flags["uncleared_goals"] = len(fallback)
    return np.array(out or fallback).reshape(-1, len(lower))


def _clearer(robot, q: np.ndarray, target, repel, lower, upper, checker: _Checker, *,
             iterations: int = 30, step: float = 0.05) -> np.ndarray:
    """Move a goal posture away from obstacles and itself in the null space of the hand task,
    until its sphere clearance reaches twice the navigation's clearance.

    Gradient steps on the repulsion fields projected on the null space of the hand Jacobian
    (position, and orientation when the target has one), each capped at ``step`` [rad],
    followed by a damped-least-squares correction of the hand; returns the last posture that
    still reaches the target (within 1e-5 m)."""
    from .inverse import refine

    best = q
    for _ in range(iterations):
        if checker.clear(q, 2 * checker.clearance, exact=False)[0]:
            break
        g = _sphere_push(checker.cover, repel, q)
        if not np.any(g):
            break
        _, J = robot.hand_jacobian(q)
        Jt = J if target.rotation is not None else J[:3]
        N = np.eye(len(q)) - np.linalg.pinv(Jt) @ Jt
        dq = -N @ g
        peak = np.max(np.abs(dq))
        if peak < 1e-6:
            break
        q = np.clip(q + dq * min(1.0, step / peak), lower, upper)
        q, info = refine(robot, q, target, lower, upper, tolerance=1e-5, iterations=20)
        if not info["converged"]:
            break
        best = q
    return best


def _sphere_push(cover, repel, q: np.ndarray) -> np.ndarray:
    """(N,) the gradient of the repulsion fields ``repel`` (the scene's, then the robot's
    own) on the sphere cover alone at posture q [rad]: the spheres' distances (lower bounds of
    the exact ones) pushed apart, rho'(d) n^T J per sphere within each field's margin (no
    python-fcl: the goal's clearance is then confirmed by the checker)."""
    c, J = cover.centers_jacobian(q)
    scene_field, self_field = repel
    g = np.zeros(len(q))
    d, G, _ = scene_field._distances(q, c, J, scene_field.margin)
    if d is not None:
        g += scene_field.weight * (barrier(d, scene_field.margin)[1] @ G)
    pairs = cover.self_pairs
    if len(pairs):
        a, b = pairs[:, 0], pairs[:, 1]
        diff = c[a] - c[b]
        dist = np.linalg.norm(diff, axis=1)
        gap = dist - cover.radius[a] - cover.radius[b]
        near = gap < self_field.margin
        if np.any(near):
            n = diff[near] / np.maximum(dist[near], 1e-12)[:, None]
            Gs = np.einsum("nk,nkj->nj", n, J[a[near]] - J[b[near]])
            g += self_field.weight * (barrier(gap[near], self_field.margin)[1] @ Gs)
    return g


def navigation_field(adjacency: sp.csr_matrix, sources: np.ndarray, source_cost: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Geodesic distance to the goal over a graph, and the way down it.

    Args:
        adjacency: (V, V) sparse connection lengths (only free nodes connected), symmetric or
            each undirected connection once.
        sources: (G,) node indices joined to the goal; source_cost: (G,) their cost [rad].
    Returns:
        phi (V,) [rad] (inf where unreachable) and pred (V,) the next node towards the goal
        (-1 for the goal-joined sources themselves and unreachable nodes).
    """
    V = adjacency.shape[0]
    # a virtual goal node V joined to the sources (connections are undirected: one entry each)
    a = sp.coo_matrix(adjacency)
    rows = np.r_[a.row, np.full(len(sources), V)]
    cols = np.r_[a.col, sources]
    w = np.r_[a.data, np.maximum(source_cost, 1e-12)]
    big = sp.csr_matrix((w, (rows, cols)), shape=(V + 1, V + 1))
    dist, pred = dijkstra(big, directed=False, indices=V, return_predecessors=True)
    dist = dist[:V].copy()
    dist[sources] = np.minimum(dist[sources], source_cost)  # the 1e-12 floor of the links
    pred = pred[:V].copy()
    pred[pred == V] = -1
    pred[pred < 0] = -1
    return dist, pred


class _Graph:
    """The map's free graph for one scene, with start, goals and grown nodes appended.

    Connections are kept as arrays (u, v, length) with an ``alive`` mask; a blocked one is
    switched off, and the sparse matrix is rebuilt for each search (cheap next to Dijkstra).
    """

    def __init__(self, motor: np.ndarray, edges: np.ndarray, free: np.ndarray):
        self.nodes = np.asarray(motor, float)
        self.free = free.copy()
        keep = free[edges[:, 0]] & free[edges[:, 1]]
        e = edges[keep].astype(np.int64)
        self.u, self.v = e[:, 0], e[:, 1]
        self.w = np.maximum(np.linalg.norm(self.nodes[self.u] - self.nodes[self.v], axis=1),
                            1e-12)
        self.alive = np.ones(len(self.u), bool)
        self._index: np.ndarray | None = None  # edge keys min * V + max, for removal
        self._tree = None

    def matrix(self) -> sp.coo_matrix:
        """(V, V) connection lengths, each undirected connection once."""
        n = len(self.nodes)
        return sp.coo_matrix((self.w[self.alive], (self.u[self.alive], self.v[self.alive])),
                             shape=(n, n))

    def tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.nodes)
        return self._tree

    def add(self, postures: np.ndarray, free: np.ndarray, k: int) -> np.ndarray:
        """Append nodes (K, N); join the free ones to their k nearest free nodes."""
        first = len(self.nodes)
        self.nodes = np.vstack([self.nodes, postures])
        self.free = np.r_[self.free, free]
        self._tree = None
        n = len(self.nodes)
        new = np.arange(first, n)
        src = new[free]
        if len(src) and k > 0:
            kk = min(n, 4 * k + 1)
            d, idx = self.tree().query(self.nodes[src], k=kk)
            d, idx = d.reshape(len(src), -1), idx.reshape(len(src), -1)
            ok = self.free[idx] & (idx != src[:, None])
            rank = np.cumsum(ok, axis=1)
            ok &= rank <= k
            rows = np.broadcast_to(src[:, None], idx.shape)[ok]
            self.u = np.r_[self.u, rows]
            self.v = np.r_[self.v, idx[ok]]
            self.w = np.r_[self.w, np.maximum(d[ok], 1e-12)]
            self.alive = np.r_[self.alive, np.ones(int(ok.sum()), bool)]
            self._index = None
        return new

    def link(self, a: int, b: int) -> None:
        """Add the connection a - b (both already nodes)."""
        self.u, self.v = np.r_[self.u, a], np.r_[self.v, b]
        self.w = np.r_[self.w, max(float(np.linalg.norm(self.nodes[a] - self.nodes[b])), 1e-12)]
        self.alive = np.r_[self.alive, True]
        self._index = None

    def remove_edge(self, a: int, b: int) -> None:
        if self._index is None:
            self._index = np.minimum(self.u, self.v) * len(self.nodes) + np.maximum(self.u,
                                                                                     self.v)
        key = min(a, b) * len(self.nodes) + max(a, b)
        self.alive[self._index == key] = False


def _obstacles_at(scene, point) -> list[str]:
    """The labels of the scene's obstacles that contain ``point`` (3,) [m] (python-fcl: a
    0.1 mm sphere there in contact with them)."""
    import fcl

    probe = fcl.CollisionObject(fcl.Sphere(1e-4), fcl.Transform(np.asarray(point, float)))
    request = fcl.CollisionRequest()
    return [scene.label(i) for i, ob in enumerate(scene.objects)
            if fcl.collide(probe, ob, request, fcl.CollisionResult())]


def navigate(robot, cmap, lateral, cover, geometry, scene, start: np.ndarray, target,
             lower: np.ndarray, upper: np.ndarray, settings: NavigationSettings | None = None,
             *, self_clearance: np.ndarray | None = None, memo: dict | None = None) -> Route:
    """A collision-free way from ``start`` (N,) to a posture that puts the hand on ``target``.

    Args:
        robot: the :class:`cortical.robot.Robot`; cmap: its map; lateral: the map's
            :class:`cortical.lateral.Lateral` connections; cover: the robot's
            :class:`cortical.clearance.SphereCover`; geometry: its RobotGeometry (exact
            python-fcl checks of the goals); scene: the obstacles.
        target: a :class:`cortical.task.TargetSpec`.
        lower, upper: (N,) the joint box [rad].
        self_clearance: (M,) the elements' self clearance, when the map file stores it.
        memo: a dict kept across the targets of one scene (the navigator's): the elements'
            clearances and which are free are computed once per scene.
    Raises:
        NoPathError when no goal posture is free or the free graph holds no path, even grown.
    """
    s = settings or NavigationSettings()
    t0 = time.perf_counter()
    info: dict = {}
    checker = checker_for(cover, scene, s.clearance)
    start = np.asarray(start, float)
    t1 = time.perf_counter()
    joints = getattr(target, "joints", None)
    if joints is not None:  # a joint-space goal is the goal posture, as it is
        goals = np.asarray(joints, float).reshape(1, -1)
        if not checker.clear(goals[0], 0.0)[0]:
            hits = geometry.collides(goals[0], scene)
            what = ", ".join(f"{a} - {b}" for a, b in hits[:3]) if hits else "the sphere cover"
            raise NoPathError(f"every goal posture collides: the joint goal is in contact "
                              f"({what})")
    else:
        goals = goal_postures(robot, cmap, target, geometry, scene, checker, lower, upper,
                              count=s.goals, seed=s.seed, start=start,
                              goal_clearance=s.goal_clearance, limit_margin=s.limit_margin,
                              info=info)
    info["goal_seconds"] = time.perf_counter() - t1
    info["goals"] = len(goals)
    if not len(goals):
        from .inverse import refine

        # the obstacles aside, does any posture in the box reach the target at all?
        q, done = refine(robot, start, target, lower, upper, restarts=8, seed=s.seed)
        if not done["converged"]:
            off = float(np.linalg.norm(robot.hand_position(q) - target.position))
            raise NoPathError(f"no posture in the joint limits puts the hand on the target "
                              f"(out of reach: damped least squares from the start and 8 "
                              f"random restarts, obstacles aside, ends {off * 1000:.0f} mm off)")
        inside = _obstacles_at(scene, target.position)
        if inside:
            raise NoPathError(f"the target lies inside {', '.join(inside)}: no posture puts "
                              "the hand there without collision")
        raise NoPathError("every goal posture collides: no collision-free posture puts the hand "
                          "on the target (the map's candidates and random restarts all collide "
                          "or do not converge)")
    if not checker.clear(start)[0]:
        info["start_clear"] = False
    if s.search == "lazy":
        return _lazy_route(robot, cmap, lateral, geometry, scene, checker, start, goals,
                           lower, upper, s, info, t0, self_clearance, memo)
    fe = _free_of(cmap, cover, scene, s, self_clearance, memo, info)
    graph = _Graph(cmap.motor, lateral.edges, fe["free"])
    rng = np.random.default_rng(s.seed)
    t2 = time.perf_counter()
    # start and goals are nodes of the graph too
    special = np.vstack([start[None], goals])
    ids = graph.add(special, np.ones(len(special), bool), s.connect)
    start_id, goal_ids = int(ids[0]), ids[1:]
    # start and goals may sit closer to the obstacles than the clearance asked of the way:
    # the connections that touch them ask only what they have
    need = {int(v): min(s.clearance, geometry.scene_distance(q, scene).distance)
            if len(scene) else s.clearance for v, q in zip(ids, special, strict=True)}
    repairs = 0
    grown = 0
    path = None
    checked: set[tuple[int, int]] = set()
    # a map too sparse near the goals grows there before the first search
    near = graph.tree().query(goals, k=2)[0][:, 1]
    sparse = bool(np.any(near > s.sparse)) and s.grow > 0
    if sparse:
        grown += _grow(graph, start, goals, checker, lower, upper, s, rng)
    # the goals kept whole turns away from their nearest turn (:func:`_goals_in`) join the
    # search only when the nearest-turn goals' graph holds no way (then starting the field at
    # the length of their turns [rad])
    from .inverse import nearest_turn

    turned = np.linalg.norm(goals - nearest_turn(goals, start, lower, upper, robot.periodic),
                            axis=1)
    near_turn = turned < 1e-9
    info["turned_goals"] = int((~near_turn).sum())
    info["goals"] = int(near_turn.sum())
    rounds = [(goal_ids[near_turn], turned[near_turn])]
    if not near_turn.all():
        rounds.append((goal_ids, turned))
    budgets = [s.repairs] + ([s.repairs] * 2 if s.grow > 0 else [])
    for sources, cost in rounds:
        for attempt, budget in enumerate(budgets):
            if attempt:  # python-fcl decides where the spheres cannot (narrow passages)
                grown += _grow(graph, start, goals, checker, lower, upper, s, rng, exact=True,
                               spread=0.25 * (attempt + 1))
            for _ in range(budget + 1):
                phi, pred = navigation_field(graph.matrix(), sources, cost)
                if not np.isfinite(phi[start_id]):
                    break
                chain = [start_id]
                while pred[chain[-1]] >= 0:
                    chain.append(int(pred[chain[-1]]))
                blocked = []
                for u, v in zip(chain[:-1], chain[1:], strict=True):
                    if (u, v) in checked:  # found free by an earlier search
                        continue
                    if checker.segment_free(graph.nodes[u], graph.nodes[v], s.edge_step,
                                            min(need.get(u, s.clearance),
                                                need.get(v, s.clearance))):
                        checked.update({(u, v), (v, u)})
                    else:
                        blocked.append((u, v))
                if not blocked:
                    path = chain
                    break
                repairs += 1
                for u, v in blocked:
                    graph.remove_edge(u, v)
            if path is not None:
                break
        if path is not None:
            break
    first_bridged = len(graph.nodes)  # the bridge's postures are appended from here
    if path is None and s.bridge > 0:
        # a narrow passage the growth did not open (a goal deep in a compartment): the two
        # sides of the graph are joined by trees grown from each towards the other
        path = _bridge(graph, start_id, goal_ids, checked, need, checker, lower, upper, s,
                       rng, info)
    info.update(repairs=repairs, grown=grown, graph_seconds=time.perf_counter() - t2,
                nodes=len(graph.nodes))
    if path is None:
        advice = _no_path_advice(robot, cmap, lower, upper)
        raise NoPathError(
            f"the free graph holds no path from the move's start posture to any of "
            f"{len(goals)} goal postures ({100 * info['free_fraction']:.0f} % of {cmap.size} "
            f"elements free, {grown} added, {repairs} repairs); the way may be too narrow for the "
            f"navigation's clearance ({1000 * s.clearance:.0f} mm), or not exist; try {advice}")
    inner = np.asarray(path[1:-1], np.int64)  # the way's nodes by source, as the lazy search's
    info["route"] = {"map": int(np.sum(inner < cmap.size)), "grown": int(np.sum(
        (inner >= cmap.size + len(special)) & (inner < first_bridged))),
        "bridge": int(np.sum(inner >= first_bridged))}
    t3 = time.perf_counter()
    waypoints = graph.nodes[path]
    short = _shortcut(waypoints, checker, s, rng)
    smooth = _smooth(short, checker, s)
    info["shortcut_seconds"] = time.perf_counter() - t3
    info["path_elements"] = len(path) - 2
    info["postures_checked"] = checker.postures_checked
    info["seconds"] = time.perf_counter() - t0
    field_m = phi[: cmap.size].copy()
    goal = waypoints[-1]
    edges = np.stack([graph.u[graph.alive], graph.v[graph.alive]], axis=1)
    return Route(smooth, waypoints, goal, field_m, fe["free"], info, graph.nodes, edges, phi,
                 np.asarray(goal_ids))


def _free_of(cmap, cover, scene, s: NavigationSettings, self_clearance, memo, info) -> dict:
    """The scene's free elements (:func:`free_elements`), once per scene through ``memo``."""
    key = ("free", s.clearance)
    if memo is not None and key in memo:  # the scene's free elements, from an earlier target
        fe = {**memo[key], "free": memo[key]["free"].copy(), "seconds": 0.0}
    else:
        fe = free_elements(cmap, cover, scene, s.clearance, self_clearance)
        if memo is not None:
            memo[key] = {**fe, "free": fe["free"].copy()}
    info["clearance_seconds"] = fe["seconds"]
    info["free_fraction"] = float(fe["free"].mean())
    return fe


class _Funnel:
    """The clearance the lazy search asks of a node [m]: the navigation's, falling linearly
    to a tight start's or goal's own clearance within ``radius`` [rad] of it."""

    def __init__(self, clearance: float, postures: np.ndarray, own: np.ndarray,
                 radius: float) -> None:
        tight = own < clearance
        self.clearance, self.radius = clearance, radius
        self.postures, self.own = postures[tight], own[tight]

    def __call__(self, q: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(q)
        need = np.full(len(q), self.clearance)
        if len(self.own) and self.radius > 0:
            d = np.linalg.norm(q[:, None, :] - self.postures[None], axis=2)   # (K, T)
            ramp = self.own + (self.clearance - self.own) * np.minimum(d / self.radius, 1.0)
            need = np.minimum(need, ramp.min(axis=1))
        return np.maximum(need, 0.0)


def _decider(checker: _Checker, sg: SceneGraph, funnel: _Funnel):
    """The lazy search's node verdicts: free when the spheres clear the clearance asked there
    (:class:`_Funnel`; self-collision decided as :meth:`_Checker.clear` does), uncertain when
    they come within it without sinking into the scene (python-fcl decides those the way
    uses), else blocked."""

    def decide(ids: np.ndarray) -> np.ndarray:
        q = sg.nodes(ids)
        least, self_ok = checker.least(q)
        need = funnel(q)
        out = np.full(len(ids), BLOCKED, np.int8)
        out[self_ok & (least >= need - _TIE)] = FREE
        out[self_ok & (least < need - _TIE) & (least >= 0.0)] = UNCERTAIN
        return out

    return decide


def map_graph(robot, cmap) -> MapGraph:
    """The search graph of ``cmap``'s lateral connections (:class:`cortical.search.MapGraph`),
    for a caller that keeps it between scenes (:class:`cortical.warm.WarmPlanner`)."""
    from .lateral import lateral_of

    return MapGraph.of(cmap.motor, lateral_of(cmap, robot)[0].edges)


def _scene_graph(cmap, lateral, self_clearance, memo) -> SceneGraph:
    """The scene's search graph over the map (kept in ``memo`` for the scene's targets: the
    elements' and connections' verdicts hold for all of them), the map's part built once per
    navigator."""
    if memo is not None and "scene_graph" in memo:
        sg = memo["scene_graph"]
        sg.truncate()
        return sg
    graph = memo.get("map_graph") if memo is not None else None
    if graph is None:
        graph = MapGraph.of(cmap.motor, lateral.edges)
    initial = None
    if self_clearance is not None:  # the map file's self clearance: in self-contact, blocked
        initial = np.where(np.asarray(self_clearance) > 0.0, UNKNOWN, BLOCKED)
    sg = SceneGraph(graph, initial)
    if memo is not None:
        memo["scene_graph"] = sg
        memo["map_graph"] = graph
    return sg


def _lazy_route(robot, cmap, lateral, geometry, scene, checker: _Checker, start, goals,
                lower, upper, s: NavigationSettings, info: dict, t0: float, self_clearance,
                memo) -> Route:
    """The way over the map by the lazy search (:mod:`cortical.search`): start and goals join
    the graph (and each other directly); A* from the goals asks the clearance of the elements
    it expands, a batch at a time; the connections (and uncertain elements) on the way found
    are checked, a blocked one switched off and the search run again; when no way is left the
    map grows near the goals and along the start-goal segments (grown elements, unasked until
    the search wants them), and as a last resort the bridge's trees join the two sides."""
    t2 = time.perf_counter()
    sg = _scene_graph(cmap, lateral, self_clearance, memo)
    M = cmap.size
    rng = np.random.default_rng(s.seed)
    from .inverse import nearest_turn

    special = np.vstack([start[None], goals])
    ids = sg.add(special, np.full(len(special), FREE, np.int8), 0, s.connect)
    start_id, goal_ids = int(ids[0]), ids[1:]
    for g in goal_ids:  # the direct way
        sg.link(start_id, int(g))
    own = np.array([min(s.clearance, geometry.scene_distance(q, scene).distance)
                    if len(scene) else s.clearance for q in special])
    # towards a goal the clearance asked falls to the goal clearance (a grasp in a cage: its
    # own 12.8 mm, the spheres' 0.5 mm, and within 0.05 rad 25 % of the postures 10 mm clear)
    floor = own.copy()
    floor[1:] = np.minimum(floor[1:], s.goal_clearance)
    funnel = _Funnel(s.clearance, special, floor, s.funnel)
    need = _NeedOf(sg, funnel, {int(v): float(c) for v, c in zip(ids, own, strict=True)})
    turned = np.linalg.norm(goals - nearest_turn(goals, start, lower, upper, robot.periodic),
                            axis=1)
    near_turn = turned < 1e-9
    info["turned_goals"] = int((~near_turn).sum())
    info["goals"] = int(near_turn.sum())
    decide = _decider(checker, sg, funnel)
    counts = {"asked": 0, "edges_checked": 0, "exact_nodes": 0, "searches": 0}
    # the map first: it grows only where the search over it finds no way (a map sparse near
    # the goals grown there first would leave the way to the grown elements alone)
    grown = 0
    rounds = [(goal_ids[near_turn], turned[near_turn])]
    if not near_turn.all():
        rounds.append((goal_ids, turned))
    attempts = 3 if s.grow > 0 else 1
    path = None
    phi = None
    for sources, cost in rounds:
        for attempt in range(attempts):
            _within_budget(s, t0, "the lazy search")
            if attempt:
                grown += _grow_lazy(sg, start, goals, lower, upper, s, rng,
                                    spread=0.25 * (attempt + 1))
            path, phi = _lazy_way(sg, start_id, sources, cost, decide, checker, need, s, counts,
                                  t0)
            if path is not None:
                break
        if path is not None:
            break
    if path is None and s.bridge > 0:
        _within_budget(s, t0, "the lazy search")
        left = None if s.budget is None else s.budget - (time.perf_counter() - t0)
        path = _compiled_bridge(sg, start_id, goal_ids, checker, lower, upper, s, funnel, info,
                                left)
        if path is None:
            _within_budget(s, t0, "the bridge")
    info.update(repairs=counts["searches"] - 1 if path is not None else counts["searches"],
                grown=grown, graph_seconds=time.perf_counter() - t2, nodes=sg.size,
                search="lazy", elements_asked=counts["asked"],
                connections_checked=counts["edges_checked"], exact_nodes=counts["exact_nodes"])
    if path is None:
        info["free_fraction"] = float(np.mean(sg.state == FREE))
        advice = _no_path_advice(robot, cmap, lower, upper)
        raise NoPathError(
            f"no way between the free goal and the start: no path over the map's "
            f"connections from the move's start posture to any of {len(goals)} "
            f"goal postures (lazy search, {counts['asked']} of {M} elements asked, {grown} added, "
            f"{counts['searches']} searches); the way may be too narrow for the navigation's "
            f"clearance ({1000 * s.clearance:.0f} mm), or not exist; try {advice}")
    info["route"] = _route_sources(sg, path, M)
    t3 = time.perf_counter()
    waypoints = sg.nodes(path)
    short = _shortcut(waypoints, checker, s, rng)
    smooth = _smooth(short, checker, s)
    info["shortcut_seconds"] = time.perf_counter() - t3
    info["path_elements"] = info["route"]["map"]
    info["postures_checked"] = checker.postures_checked
    info["seconds"] = time.perf_counter() - t0
    info["free_fraction"] = float(np.mean(sg.state == FREE))
    V = sg.size
    node_field = phi.copy() if phi is not None and len(phi) == V else np.full(V, np.inf)
    # phi where the search decided the node: not asked (its tentative cost) or blocked, inf
    st = sg.node_state()
    node_field[(st == BLOCKED) | (st == UNKNOWN)] = np.inf
    # free as the search used them: found free, or uncertain (the spheres within the
    # clearance, not in the scene; python-fcl decided those on the way)
    free_m = (sg.state == FREE) | (sg.state == UNCERTAIN)
    return Route(smooth, waypoints, waypoints[-1], node_field[:M].copy(), free_m, info,
                 sg.nodes(np.arange(V)), sg.known_edges(), node_field, np.asarray(goal_ids))


def _no_path_advice(robot, cmap, lower, upper) -> str:
    """What a no-path message suggests: more elements, or (on a whole-range map) a regional
    map of the task."""
    regional = "region" in cmap.meta or not (np.allclose(lower, robot.limits_lower)
                                             and np.allclose(upper, robot.limits_upper))
    return ("a map with more elements" if regional else "a map with more elements or a "
            "regional map of the task (cortical train TASK.yaml --region)")


def _within_budget(s: NavigationSettings, t0: float, what: str) -> None:
    """Raise NoPathError when the navigation's time budget (``s.budget`` [s], from ``t0``,
    ``time.perf_counter``) is spent."""
    if s.budget is not None and time.perf_counter() - t0 > s.budget:
        raise NoPathError(f"the time budget of {s.budget:g} s ran out in {what}, before a "
                          "way was found")


def _lazy_way(sg: SceneGraph, start_id: int, sources, cost, decide, checker: _Checker,
              need: dict, s: NavigationSettings, counts: dict, t0: float):
    """Searches until the way found is clear (its uncertain elements decided by python-fcl,
    its connections checked densely), at most ``s.repairs`` repairs. Returns (node path or
    None, phi on the graph's nodes)."""
    phi = None
    for _ in range(s.repairs + 1):
        _within_budget(s, t0, "the lazy search")
        counts["searches"] += 1
        path, phi, asked = sg.search(start_id, sources, cost, decide, eps=s.greedy)
        counts["asked"] += asked
        if path is None:
            return None, phi
        unsure = [v for v in path if sg.node_state()[v] == UNCERTAIN]
        if unsure:
            counts["exact_nodes"] += len(unsure)
            ok = np.array([checker.clear(sg.nodes([v])[0], need.get(v, s.clearance))[0]
                           for v in unsure])
            sg.set_state(np.asarray(unsure), np.where(ok, FREE, BLOCKED).astype(np.int8))
            if not ok.all():
                continue
        clear = True
        for u, v in zip(path[:-1], path[1:], strict=True):
            if sg.connection_state(u, v) == FREE:
                continue
            counts["edges_checked"] += 1
            a, b = sg.nodes([u, v])
            if checker.segment_free(a, b, s.edge_step, min(need.get(u, s.clearance),
                                                           need.get(v, s.clearance))):
                sg.set_connection(u, v, FREE)
            else:
                sg.set_connection(u, v, BLOCKED)
                clear = False
                break
        if clear:
            return path, phi
    return None, phi


class _NeedOf:
    """The clearance asked at a node [m] (its own for start and goals, else the funnel's),
    as a mapping node id -> clearance with ``get``, for the connections' checks and the
    bridge."""

    def __init__(self, sg: SceneGraph, funnel: _Funnel, own: dict[int, float]) -> None:
        self.sg, self.funnel, self.own = sg, funnel, dict(own)

    def get(self, v: int, default: float) -> float:
        if v in self.own:
            return self.own[v]
        if v >= self.sg.size:  # a bridge posture not yet in the graph
            return default
        c = float(self.funnel(self.sg.nodes([v]))[0])
        self.own[v] = c
        return c

    def __setitem__(self, v: int, value: float) -> None:
        self.own[v] = value


def _compiled_bridge(sg: SceneGraph, start_id: int, goal_ids, checker, lower, upper,
                     s: NavigationSettings, funnel: _Funnel, info: dict,
                     budget: float | None) -> list[int] | None:
    """The last resort of the lazy search: the compiled bridge (:func:`cortical.bridge.
    connect`, RRT-Connect on the collision core) between the parts of the graph joined to the
    start and to the goals by connections found free; its postures become nodes of the graph
    (source: bridge). Returns the node path start -> goal, or None."""
    pairs = sg.free_pairs()
    prev = [_free_tree([start_id], pairs), _free_tree(goal_ids, pairs)]
    ids = [np.fromiter(p, np.int64, len(p)) for p in prev]
    core = checker.core if isinstance(checker, Checker) else CollisionCore(checker.cover,
                                                                           checker.scene)
    res = connect(core, sg.nodes(ids[0]), sg.nodes(ids[1]), lower, upper, step=s.bridge_step,
                  edge_step=s.edge_step, clearance=funnel, rounds=s.bridge, seed=s.seed,
                  budget=budget)
    b = res.info
    info["bridge"] = {"rounds": b.rounds, "nodes": int(sum(b.nodes)), "joined": b.joined,
                      "seconds": b.seconds, "exact_motions": b.exact_motions,
                      "sphere_blocked": b.sphere_blocked, "compiled": True}
    if res.path is None:
        return None
    a, z = int(ids[0][b.start]), int(ids[1][b.goal])
    head, tail = [a], [z]
    while prev[0][head[-1]] >= 0:
        head.append(prev[0][head[-1]])
    while prev[1][tail[-1]] >= 0:
        tail.append(prev[1][tail[-1]])
    inner = res.path[1:-1]
    new = sg.add(inner, np.full(len(inner), FREE, np.int8), 2, 0).tolist() if len(inner) \
        else []
    way = [a, *new, z]
    for u, v in zip(way[:-1], way[1:], strict=True):
        sg.link(u, v)
        sg.set_connection(u, v, FREE)
    return head[::-1] + new + tail


def _route_sources(sg: SceneGraph, path: list[int], M: int) -> dict:
    """The way's inner nodes by where they come from: the map's elements, grown elements and
    the bridge's postures (start and goal left out)."""
    inner = np.asarray(path[1:-1], np.int64)
    src = sg.source[inner[inner >= M] - M] if len(inner) else np.zeros(0, np.int8)
    return {"map": int(np.sum(inner < M)), "grown": int(np.sum(src == 1)),
            "bridge": int(np.sum(src == 2))}


def _growth_postures(start, goals, lower, upper, s: NavigationSettings,
                     rng: np.random.Generator, spread: float) -> np.ndarray:
    """``s.grow`` postures (K, N) [rad] to grow: half around the goals, half along the
    start-goal segments, normally distributed with ``spread`` [rad] per joint, in the box."""
    n_goal = s.grow // 2
    n_seg = s.grow - n_goal
    g = goals[rng.integers(len(goals), size=n_goal)]
    near_goal = g + rng.normal(scale=spread, size=g.shape)
    g2 = goals[rng.integers(len(goals), size=n_seg)]
    t = rng.uniform(size=(n_seg, 1))
    seg = start + t * (g2 - start) + rng.normal(scale=spread, size=g2.shape)
    return np.clip(np.vstack([near_goal, seg]), lower, upper)


def _grow_lazy(sg: SceneGraph, start, goals, lower, upper, s: NavigationSettings,
               rng: np.random.Generator, spread: float = 0.25) -> int:
    """Grow :func:`_growth_postures` as elements whose clearance is not asked until the
    search wants them; each joins its ``connect`` nearest nodes."""
    new = _growth_postures(start, goals, lower, upper, s, rng, spread)
    sg.add(new, np.full(len(new), UNKNOWN, np.int8), 1, s.connect)
    return len(new)


def _grow(graph: _Graph, start, goals, checker: _Checker, lower, upper, s: NavigationSettings,
          rng: np.random.Generator, exact: bool = False, spread: float = 0.25) -> int:
    """Add the free ones of :func:`_growth_postures` as nodes (the full search's growth)."""
    new = _growth_postures(start, goals, lower, upper, s, rng, spread)
    free = checker.clear(new, exact=exact)
    graph.add(new, free, s.connect)
    return int(free.sum())


def _free_tree(seeds, checked: set) -> dict[int, int]:
    """The nodes joined to ``seeds`` by connections found free, each with the next node on its
    way to a seed (-1 at the seeds): a breadth-first tree."""
    nbrs: dict[int, list[int]] = {}
    for u, v in checked:
        nbrs.setdefault(u, []).append(v)
    prev = {int(x): -1 for x in seeds}
    todo = list(prev)
    while todo:
        nxt = []
        for u in todo:
            for v in nbrs.get(u, ()):
                if v not in prev:
                    prev[v] = u
                    nxt.append(v)
        todo = nxt
    return prev


def _bridge(graph: _Graph, start_id: int, goal_ids, checked: set, need: dict,
            checker: _Checker, lower, upper, s: NavigationSettings, rng: np.random.Generator,
            info: dict, funnel=None) -> list[int] | None:
    """Join the start's side of the graph to the goals' side through a narrow passage.

    Two trees grow from the nodes already joined to the start and to the goals by connections
    found free, towards random postures in the box and then towards each other (RRT-Connect,
    Kuffner & LaValle 2000), in steps of at most ``s.bridge_step`` [rad] per joint, each step
    checked densely like any connection. Their postures become nodes of the graph. Returns the
    node path start -> goal, or None after ``s.bridge`` rounds.
    """
    t0 = time.perf_counter()
    # each tree starts as the part of the graph joined to its side by connections found free;
    # parent leads every node back to the start (side 0) or to a goal (side 1)
    parent = [_free_tree([start_id], checked), _free_tree(goal_ids, checked)]
    members = [list(parent[0]), list(parent[1])]
    pts = [graph.nodes[members[0]].copy(), graph.nodes[members[1]].copy()]
    step = s.bridge_step
    base = len(graph.nodes)
    new_pts: list[np.ndarray] = []  # the trees' postures: nodes base, base + 1, ...
    new_links: list[tuple[int, int]] = []

    def node(u: int) -> np.ndarray:
        return graph.nodes[u] if u < base else new_pts[u - base]

    def extend(side: int, q: np.ndarray) -> tuple[int, bool]:
        """One step of tree ``side`` towards q: (new node or -1, whether q was reached)."""
        near = int(np.argmin(np.max(np.abs(pts[side] - q), axis=1)))
        u = members[side][near]
        a = node(u)
        d = float(np.max(np.abs(q - a)))
        reached = d <= step
        b = q if reached else a + (q - a) * (step / d)
        c = need.get(u, s.clearance)
        if funnel is not None:  # the lazy search's: less clearance asked near a tight goal
            c = min(c, float(funnel(b)[0]))
        if not checker.segment_free(a, b, s.edge_step, c):
            return -1, False
        v = base + len(new_pts)
        new_pts.append(b)
        new_links.append((u, v))
        checked.update({(u, v), (v, u)})
        if c < s.clearance and not checker.clear(b)[0]:
            need[v] = c
        parent[side][v] = u
        members[side].append(v)
        pts[side] = np.vstack([pts[side], b])
        return v, reached

    def chain(side: int, v: int) -> list[int]:
        """From v back to the side's start or goal."""
        out = [v]
        while parent[side][out[-1]] >= 0:
            out.append(parent[side][out[-1]])
        return out

    active = 0
    result = None
    rounds = 0
    while rounds < s.bridge:
        if s.budget is not None and rounds % 50 == 0 and time.perf_counter() - t0 > s.budget:
            break  # the time budget (from the bridge's start: the caller checks its own)
        rounds += 1
        q = rng.uniform(lower, upper)
        v, _ = extend(active, q)
        if v >= 0:
            other = 1 - active
            target = node(v)
            while True:
                w, reached = extend(other, target)
                if w < 0:
                    break
                if reached:
                    a, b = chain(active, v), chain(other, w)
                    # v and w are the same posture: the route keeps one of them
                    result = a[::-1] + b[1:] if active == 0 else b[::-1] + a[1:]
                    break
            if result is not None:
                break
        active = 1 - active
    if new_pts:
        graph.add(np.array(new_pts), np.ones(len(new_pts), bool), 0)
        for u, v in new_links:
            graph.link(u, v)
    info["bridge"] = {"rounds": rounds, "nodes": len(members[0]) + len(members[1]),
                      "joined": result is not None,
                      "seconds": time.perf_counter() - t0}
    return result


def _shortcut(path: np.ndarray, checker: _Checker, s: NavigationSettings,
              rng: np.random.Generator) -> np.ndarray:
    """Random shortcuts: replace the part between two path postures by a straight free one."""
    pts = [p for p in path]
    for _ in range(s.shortcuts):
        if len(pts) < 3:
            break
        i, j = sorted(rng.choice(len(pts), size=2, replace=False))
        if j - i < 2:
            continue
        if checker.segment_free(pts[i], pts[j], s.edge_step):
            pts = pts[: i + 1] + pts[j:]
    # a last greedy pass from the start
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not checker.segment_free(pts[i], pts[j], s.edge_step):
            j -= 1
        out.append(pts[j])
        i = j
    return np.array(out)


def _smooth(path: np.ndarray, checker: _Checker, s: NavigationSettings,
            iterations: int = 3) -> np.ndarray:
    """Chaikin corner cutting (endpoints kept) while the result stays free."""
    cur = path
    for _ in range(iterations):
        if len(cur) < 3:
            break
        q = 0.75 * cur[:-1] + 0.25 * cur[1:]
        r = 0.25 * cur[:-1] + 0.75 * cur[1:]
        inner = np.empty((2 * (len(cur) - 1), cur.shape[1]))
        inner[0::2], inner[1::2] = q, r
        cand = np.vstack([cur[:1], inner[1:-1], cur[-1:]])
        dense = np.vstack([segment_postures(a, b, s.edge_step)
                           for a, b in zip(cand[:-1], cand[1:], strict=True)])
        if not np.all(checker.clear(dense)):
            break
        cur = cand
    return cur


def navigator_for(robot, cmap, scene, settings: NavigationSettings | None = None, *,
                  graph: MapGraph | None = None):
    """The planner's navigator for a scene: a callable (mu, target, lower, upper) -> Route
    over ``cmap``'s lateral connections (read from the map file, or computed; the route's
    ``info["lateral"]`` says which). ``graph``: the map's search graph when the caller keeps
    one (:func:`map_graph`; else it is built here, once per scene)."""
    from .clearance import cover_for_map
    from .lateral import lateral_of

    geometry = robot.collision_geometry
    cover = cover_for_map(geometry, cmap)
    lateral, computed = lateral_of(cmap, robot)
    self_c = (getattr(cmap, "extra", {}) or {}).get("self_clearance")
    memo: dict = {}  # the scene's free elements, once for all the targets
    if graph is not None:
        memo["map_graph"] = graph

    def navigator(mu, target, lower, upper) -> Route:
        route = navigate(robot, cmap, lateral, cover, geometry, scene, mu, target, lower,
                         upper, settings, self_clearance=self_c, memo=memo)
        route.info["lateral"] = "computed on load" if computed else "map file"
        return route

    return navigator
