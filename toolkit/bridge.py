"""The compiled bridge: RRT-Connect (Kuffner & LaValle 2000) on the collision core's kernels.

:func:`connect` joins a set of start postures to a set of goal postures through a narrow
passage. Two trees grow, one from the starts and one from the goals: a round draws a random
posture in the joint box, the active tree takes one step towards it from its nearest node
(at most ``step`` per joint, the L-inf nearest, a linear scan), and, when that step is free,
the other tree steps towards the new node until it is reached (joined) or a step is blocked.
The smaller tree is the active one (in turn while they are equal; the navigation's
:func:`cortical.navigation._bridge` swaps them every round): the tree in the narrow place grows
slowly and so draws most of the random steps. Each step is the straight joint motion checked
at its dense postures (no joint moving more than ``edge_step``,
:func:`cortical.collide.motion_fractions`) coarse to fine (:func:`cortical.collide.
coarse_to_fine`) by the core's ``_verdict`` (``_scan_at``: the core's ``_scan``, each posture
at its own clearance). A batch of rounds is one numba call; the random postures are drawn
outside by ``numpy.random.default_rng(seed)`` a batch at a time, so a seed gives one path.

Clearance: a number [m], or a :class:`Funnel` (the navigation's ``_Funnel`` will do: the
attributes ``clearance``, ``postures``, ``own``, ``radius``), the clearance falling near tight
postures: ``need(q) = max(0, min(c, min_t c_t + (c - c_t) min(1, |q - q_t| / R)))``, each
dense posture of a motion asked its own (so a node is asked the same by every motion through
it, and is checked once, by the step that makes it). The roots must be clear at theirs
(python-fcl decides; those that are not are left out and counted).

The spheres decide in the kernel: a step is free there only when they clear every dense
posture (the cover is conservative: a posture the spheres clear is clear for python-fcl). The
cover overstates a link by its support excess (10-30 mm on a Panda), so in a shelf or a cage
most steps near the goal are blocked by the spheres alone. Those steps are kept (up to 1024
a batch, with the depth of the spheres at the posture found blocked) and, between batches,
python-fcl decides them (:meth:`cortical.collide.CollisionCore.motion` with ``exact``: the
answers of ``Checker.segment_free``), the free ones joining their tree -- all of them but
those whose spheres sink past the object's support excess (+ ``margin``) below the clearance
asked, which python-fcl would find blocked too where link and obstacle are convex (in the MBM
problems no step python-fcl found free was deeper than 2.5 mm past it). A side whose roots are
all tight (a grasp in a cage: its spheres 0.5 mm from the scene, python-fcl 12.8 mm) is first
left by a small tree of exact steps until a node the spheres clear is reached. The path found
is shortcut (random shortcuts, compiled, spheres only) and then checked exactly segment by
segment (``CollisionCore.motion(exact=True)``).

Shapes: A starts, B goals, N joints, P path postures, T tight postures.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .collide import (
    CLEAR,
    SCENE,
    CollisionCore,
    _scene_bounds,
    _verdict,
    coarse_to_fine,
    motion_fractions,
)

__all__ = ["Bridge", "BridgeInfo", "Funnel", "connect"]

_BATCH = 64        # rounds per kernel call
_SHORTCUTS = 200   # random shortcut attempts
_ESCAPE = 200      # exact steps tried to leave a tight root
_PENDING = 1024    # steps the spheres could not clear kept per batch
_MARGIN = 0.005    # [m] a step is left blocked when its spheres are this deep past the excess


class Funnel(NamedTuple):
    """A clearance that falls near tight postures: ``clearance`` [m] far from them,
    ``own[t]`` [m] at ``postures[t]`` (T, N) [rad], linearly in between within ``radius``
    [rad] (Euclidean joint distance)."""

    clearance: float
    postures: np.ndarray
    own: np.ndarray
    radius: float

    @classmethod
    def of(cls, clearance, n: int) -> Funnel:
        """A Funnel from a number [m] (none tight) or an object with ``clearance``,
        ``postures``, ``own``, ``radius`` (such as ``navigation._Funnel``)."""
        if isinstance(clearance, (int, float, np.floating, np.integer)):
            return cls(float(clearance), np.zeros((0, n)), np.zeros(0), 0.0)
        try:
            c, p, own, r = (clearance.clearance, clearance.postures, clearance.own,
                            clearance.radius)
        except AttributeError:
            raise TypeError(f"connect: clearance must be a number [m] or a funnel with "
                            f"clearance, postures, own and radius; got "
                            f"{type(clearance).__name__}") from None
        p = np.ascontiguousarray(np.asarray(p, float).reshape(-1, n))
        own = np.ascontiguousarray(np.asarray(own, float).reshape(-1))
        if len(own) != len(p):
            raise ValueError(f"Funnel: {len(p)} postures but {len(own)} clearances")
        return cls(float(c), p, own, float(r))

    def __call__(self, q: np.ndarray) -> np.ndarray:
        """(K,) the clearance asked [m] at postures q (K, N) (the kernels' ``_need``)."""
        q = np.atleast_2d(q)
        need = np.full(len(q), self.clearance)
        if len(self.own) and self.radius > 0:
            d = np.sqrt(((q[:, None, :] - self.postures[None]) ** 2).sum(axis=2))   # (K, T)
            ramp = self.own + (self.clearance - self.own) * np.minimum(d / self.radius, 1.0)
            need = np.minimum(need, ramp.min(axis=1))
        return np.maximum(need, 0.0)


@dataclass(frozen=True)
class BridgeInfo:
    """What :func:`connect` did.

    joined: a path was found (and cleared by the exact pass). rounds: rounds run.
    nodes: (start tree, goal tree) node counts, roots included. extensions: steps tried.
    sphere_blocked: steps blocked where the spheres reach within the clearance of the scene;
    self_blocked: where self spheres overlap (both: blocked in the kernel, python-fcl could
    find some free). escape_motions: exact (python-fcl) steps tried to leave tight roots;
    escaped: (start side, goal side) whether a root was tight and a node the spheres clear
    was reached from it (None: no root was tight on that side). start, goal: indices of the
    start and goal the path joins (-1 without path). shortcut: postures the shortcuts removed.
    exact_motions: sphere-blocked steps python-fcl decided between batches (``exact_steps``);
    exact_free: those it found free (they join the trees); deep: those left blocked, their
    spheres sunk past the cover's support excess (``margin``). blocked_roots: (starts, goals)
    left out, not clear at their clearance (python-fcl). exact_postures: path postures
    python-fcl decided in the exact pass; exact_clear: the exact pass found every segment
    free. seconds: total; kernel_seconds: in the search kernel; rate: rounds per second of
    the search (kernel calls, their draws and python-fcl's decisions between them);
    kernel_rate: rounds per second of the kernel alone.
    """

    joined: bool
    rounds: int
    nodes: tuple[int, int]
    extensions: int
    sphere_blocked: int
    self_blocked: int
    escape_motions: int
    exact_motions: int
    exact_free: int
    deep: int
    blocked_roots: tuple[int, int]
    escaped: tuple[bool | None, bool | None]
    start: int
    goal: int
    shortcut: int
    exact_postures: int
    exact_clear: bool
    seconds: float
    kernel_seconds: float
    rate: float
    kernel_rate: float


class Bridge(NamedTuple):
    """:func:`connect`'s result: ``path`` (P, N) [rad] from ``starts[info.start]`` to
    ``goals[info.goal]`` or None, and its :class:`BridgeInfo`."""

    path: np.ndarray | None
    info: BridgeInfo


class _Trees(NamedTuple):
    """Both trees (side 0 the starts', 1 the goals'): nodes (2, C, N) [rad], parent (2, C)
    (-1 at a root), count (2,)."""

    nodes: np.ndarray
    parent: np.ndarray
    count: np.ndarray


class _Pending(NamedTuple):
    """Steps the spheres could not clear, for python-fcl: side (K,) of the tree, node (K,) it
    steps from, to (K, N) [rad] the posture it steps to, target (K,) the other tree's node it
    steps towards (-1: a step towards a random posture), reached (K,) whether ``to`` is that
    node's posture (a step that would join the trees), depth (K,) [m] at the posture found
    blocked, the least over the moving objects of (their spheres' least clearance from the
    scene + the object's support excess) minus the clearance asked (0 where the self spheres
    blocked it), count (1,)."""

    side: np.ndarray
    node: np.ndarray
    to: np.ndarray
    target: np.ndarray
    reached: np.ndarray
    depth: np.ndarray
    count: np.ndarray


class _Dense(NamedTuple):
    """Per dense count n (1 .. n_max): fractions[n, :n + 1] (motion_fractions's, to the bit)
    and order[n, :n + 1] (coarse_to_fine(n))."""

    fractions: np.ndarray
    order: np.ndarray


class _Core(NamedTuple):
    """The collision core's kernel arrays and buffers; excess (G,) the cover's support excess
    of each collision object [m], bounds (G, O) a buffer."""

    chain: tuple
    body: tuple
    obs: tuple
    mu: np.ndarray
    R: np.ndarray
    t: np.ndarray
    c: np.ndarray
    oc: np.ndarray
    near: np.ndarray
    excess: np.ndarray
    bounds: np.ndarray


def _core(core: CollisionCore) -> _Core:
    return _Core(core._chain, core._body, core._obs, np.empty_like(core._mu),
                 *core._scratch(True), np.ascontiguousarray(core.cover.excess, float),
                 np.empty_like(core._bounds))


def _dense(step: float, edge_step: float) -> _Dense:
    n_max = math.ceil(step / edge_step) + 2
    fr = np.zeros((n_max + 1, n_max + 1))
    order = np.zeros((n_max + 1, n_max + 1), np.int64)
    for n in range(1, n_max + 1):
        fr[n, : n + 1] = np.linspace(0.0, 1.0, n + 1)
        order[n, : n + 1] = coarse_to_fine(n)
    return _Dense(fr, order)


# ============================================================================ kernels
@njit(cache=True)
def _need(q, funnel):
    """The clearance asked at posture q (N,) [m]."""
    c = funnel.clearance
    out = c
    if funnel.radius > 0.0:
        for k in range(funnel.own.shape[0]):
            d = 0.0
            for j in range(q.shape[0]):
                x = q[j] - funnel.postures[k, j]
                d += x * x
            ramp = funnel.own[k] + (c - funnel.own[k]) * min(math.sqrt(d) / funnel.radius, 1.0)
            out = min(out, ramp)
    return max(out, 0.0)


@njit(cache=True)
def _scan_at(a, b, s, order, start, funnel, core):
    """collide's ``_scan`` with the clearance of each posture its own (``_need``): the postures
    a + s[i] (b - a), i = order[start], ...: (position in ``order`` of the first the spheres
    do not clear, its verdict, its clearance asked [m]), or (len(order), CLEAR, 0)."""
    for m in range(start, order.shape[0]):
        f = s[order[m]]
        for j in range(a.shape[0]):
            core.mu[j] = a[j] + f * (b[j] - a[j])
        need = _need(core.mu, funnel)
        v = _verdict(core.mu, core.chain, core.body, core.obs, need, core.R, core.t, core.c,
                     core.oc, core.near)
        if v != 0:
            return m, v, need
    return order.shape[0], 0, 0.0


@njit(cache=True)
def _free(a, b, s, order, funnel, core):
    """The spheres' verdict of the motion a -> b at fractions s (n + 1,) in ``order``, a (a
    node, cleared when it was made) left out: (CLEAR, or the SCENE / SELF verdict of the first
    posture they do not clear, left in core.mu, and its clearance asked [m])."""
    pos, v, need = _scan_at(a, b, s, order, 1, funnel, core)
    if pos < order.shape[0]:
        return v, need
    return 0, need


@njit(cache=True)
def _verdicts_at(mu, funnel, core, out):
    """Sphere verdicts (K,) of postures mu (K, N), each at its own clearance, into out."""
    for k in range(mu.shape[0]):
        out[k] = _verdict(mu[k], core.chain, core.body, core.obs, _need(mu[k], funnel), core.R,
                          core.t, core.c, core.oc, core.near)


@njit(cache=True)
def _depth(core, need):
    """At posture core.mu: the least over the moving objects of (their spheres' least scene
    clearance + their support excess) minus ``need`` [m]. Below 0, the spheres are sunk past
    the excess: for a convex link and obstacle python-fcl's distance is then below ``need``
    (the support function of the spheres exceeds the link's by at most the excess)."""
    _scene_bounds(core.mu, core.chain, core.body, core.obs, need + 1e-6, core.R, core.t,
                  core.c, core.oc, core.bounds)
    out = np.inf
    for g in range(core.bounds.shape[0]):
        if core.body.moving[g]:
            for o in range(core.bounds.shape[1]):
                out = min(out, core.bounds[g, o] + core.excess[g])
    return out - need


@njit(cache=True)
def _nearest(trees, side, q):
    """The node of tree ``side`` nearest to q (L-inf)."""
    best, arg = np.inf, -1
    nodes = trees.nodes[side]
    for i in range(trees.count[side]):
        d = 0.0
        for j in range(q.shape[0]):
            d = max(d, abs(nodes[i, j] - q[j]))
            if d >= best:
                break
        if d < best:
            best, arg = d, i
    return arg


@njit(cache=True)
def _extend(trees, side, q, step, edge_step, dense, funnel, core, b, stats, pending, aim):
    """One step of tree ``side`` towards q: (new node or -1, whether q was reached). A step
    the spheres cannot clear goes to ``pending`` (with ``aim``, the other tree's node q is,
    when reached; else -1)."""
    u = _nearest(trees, side, q)
    a = trees.nodes[side, u]
    d = 0.0
    for j in range(q.shape[0]):
        d = max(d, abs(q[j] - a[j]))
    if d == 0.0:
        return u, True
    reached = d <= step
    for j in range(q.shape[0]):
        b[j] = q[j] if reached else a[j] + (q[j] - a[j]) * (step / d)
    m = 0.0
    for j in range(q.shape[0]):
        m = max(m, abs(b[j] - a[j]))
    n = max(1, math.ceil(m / edge_step))
    n = min(n, dense.fractions.shape[0] - 1)
    stats[1] += 1
    v, need = _free(a, b, dense.fractions[n, : n + 1], dense.order[n, : n + 1], funnel, core)
    if v != 0:
        stats[2 if v == SCENE else 3] += 1
        k = pending.count[0]
        if k < pending.side.shape[0]:
            pending.depth[k] = 0.0
            if v == SCENE:
                pending.depth[k] = _depth(core, need)
            pending.side[k], pending.node[k] = side, u
            pending.to[k] = b
            pending.target[k] = aim
            pending.reached[k] = reached and aim >= 0
            pending.count[0] = k + 1
        return -1, False
    w = trees.count[side]
    trees.nodes[side, w] = b
    trees.parent[side, w] = u
    trees.count[side] = w + 1
    return w, reached


@njit(cache=True)
def _rounds(samples, first, trees, step, edge_step, dense, funnel, core, room, stats, joined,
            pending):
    """RRT-Connect rounds on samples (K, N) [rad], round ``first`` the first (the smaller tree
    active, tree first % 2 when they are equal); stops when joined (joined = active side, its
    node, the other's node) or when a tree has fewer than ``room`` free slots. Returns the
    rounds run."""
    N = samples.shape[1]
    b = np.empty(N)
    target = np.empty(N)
    cap = trees.nodes.shape[1]
    for k in range(samples.shape[0]):
        if trees.count[0] + room > cap or trees.count[1] + room > cap:
            return k
        # the smaller tree steps towards the random posture (in turn when equal)
        active = (first + k) % 2
        if trees.count[0] != trees.count[1]:
            active = int(trees.count[1] < trees.count[0])
        v, _ = _extend(trees, active, samples[k], step, edge_step, dense, funnel, core, b,
                       stats, pending, -1)
        if v >= 0:
            other = 1 - active
            target[:] = trees.nodes[active, v]
            while trees.count[other] < cap:
                w, reached = _extend(trees, other, target, step, edge_step, dense, funnel,
                                     core, b, stats, pending, v)
                if w < 0:
                    break
                if reached:
                    joined[0], joined[1], joined[2] = active, v, w
                    return k + 1
    return samples.shape[0]


@njit(cache=True)
def _shortcut(path, length, draws, edge_step, funnel, core):
    """Random shortcuts of path[:length] (P, N) in place: for each pair of draws (K, 2) in
    [0, 1), the postures i < j they pick are joined straight when the spheres clear that
    motion, the postures between dropped. Returns the new length."""
    N = path.shape[1]
    for k in range(draws.shape[0]):
        i = int(draws[k, 0] * length)
        j = int(draws[k, 1] * length)
        if i > j:
            i, j = j, i
        if j - i < 2:
            continue
        a, b = path[i], path[j]
        m = 0.0
        for x in range(N):
            m = max(m, abs(b[x] - a[x]))
        n = max(1, math.ceil(m / edge_step))
        s = np.linspace(0.0, 1.0, n + 1)
        if _free(a, b, s, coarse_to_fine(n), funnel, core)[0] != 0:
            continue
        gap = j - i - 1
        for r in range(j, length):
            path[r - gap] = path[r]
        length -= gap
    return length


# ============================================================================ python
def _exact(core: CollisionCore, kc: _Core, a: np.ndarray, b: np.ndarray, edge_step: float,
           funnel: Funnel) -> tuple[bool, int]:
    """Whether the motion a -> b is clear at every dense posture at its own clearance, python-fcl
    deciding where the spheres cannot (:meth:`cortical.collide.CollisionCore.decide`; with one
    clearance all along, :meth:`~cortical.collide.CollisionCore.motion`, the answers of
    ``Checker.segment_free``), and how many postures python-fcl decided."""
    s = motion_fractions(a, b, edge_step)
    mu = a + s[:, None] * (b - a)
    need = funnel(mu)
    if need.min() == need.max():
        m = core.motion(a, b, edge_step, float(need[0]), exact=True)
        return m.free, m.exact
    v = np.empty(len(mu), np.int64)
    _verdicts_at(mu, funnel, kc, v)
    n_exact = 0
    for i in coarse_to_fine(len(s) - 1):
        if v[i] != CLEAR:
            d = core.decide(mu[i: i + 1], float(need[i]))
            n_exact += d.exact
            if not d.clear[0]:
                return False, n_exact
    return True, n_exact


def _escape(core: CollisionCore, kc: _Core, roots: np.ndarray, lower, upper, step: float,
            edge_step: float, funnel: Funnel, rng: np.random.Generator, budget: int):
    """A tree grown from tight roots (R, N) with exact checks (python-fcl where the spheres
    cannot clear) until it reaches a node the spheres clear at its clearance, steps of
    ``step``, half and a quarter of it in turn. Returns (nodes (V, N), parents (V,) with -1 at
    the roots, motions tried, whether a clear node was reached)."""
    nodes = [np.asarray(r, float) for r in roots]
    parents = [-1] * len(nodes)
    for k in range(budget):
        q = rng.uniform(lower, upper)
        pts = np.array(nodes)
        u = int(np.argmin(np.max(np.abs(pts - q), axis=1)))
        a = nodes[u]
        d = float(np.max(np.abs(q - a)))
        h = step * 0.5 ** (k % 3)
        b = q if d <= h else a + (q - a) * (h / d)
        if not _exact(core, kc, a, b, edge_step, funnel)[0]:
            continue
        nodes.append(b)
        parents.append(u)
        if core.verdicts(b, float(funnel(b)[0]))[0] == CLEAR:
            return np.array(nodes), np.array(parents), k + 1, True
    return np.array(nodes), np.array(parents), budget, False


def _chain(trees: _Trees, side: int, v: int) -> list[int]:
    out = [v]
    while trees.parent[side, out[-1]] >= 0:
        out.append(int(trees.parent[side, out[-1]]))
    return out


def _grow(trees: _Trees, cap: int) -> _Trees:
    N = trees.nodes.shape[2]
    nodes = np.zeros((2, cap, N))
    parent = np.full((2, cap), -1, np.int64)
    old = trees.nodes.shape[1]
    nodes[:, :old], parent[:, :old] = trees.nodes, trees.parent
    return _Trees(nodes, parent, trees.count)


def connect(core: CollisionCore, starts: np.ndarray, goals: np.ndarray, lower: np.ndarray,
            upper: np.ndarray, *, step: float = 0.2, edge_step: float = 0.01,
            clearance: float | Funnel = 0.01, rounds: int = 20000, seed: int = 0,
            shortcuts: int = _SHORTCUTS, escape: int = _ESCAPE, exact_steps: int | None = None,
            margin: float = _MARGIN, budget: float | None = None) -> Bridge:
    """A free path from one of ``starts`` (A, N) [rad] to one of ``goals`` (B, N) [rad].

    Args:
        core: the :class:`cortical.collide.CollisionCore` of the robot's cover and the scene.
        starts, goals: the trees' roots; each must be clear at its clearance (python-fcl
            decides; the others are left out, ``info.blocked_roots``).
        lower, upper: (N,) the joint box the random postures are drawn in [rad].
        step: the trees' step [rad per joint]; edge_step: the dense check's [rad].
        clearance: a number [m] or a :class:`Funnel` (see the module).
        rounds: rounds before giving up; seed: of the random postures and shortcuts.
        shortcuts: random shortcut attempts on the path found (0: none).
        escape: exact steps tried to leave a side whose roots are all tight (their spheres
            not clear at their clearance).
        exact_steps: after each batch of rounds, how many of the steps the spheres could not
            clear python-fcl decides (those reaching the other tree first, then the smaller
            tree's; None: all of them, 0: the spheres alone).
        margin: a step whose posture found blocked has some object's spheres more than its
            support excess + ``margin`` [m] below the clearance asked is left blocked, not
            given to python-fcl (blocked for python-fcl too where link and obstacle are
            convex; inf: every step given).
        budget: the time the search may take [s] (checked between batches of rounds; None:
            no limit).
    Returns:
        :class:`Bridge` (path or None, info).
    """
    t0 = time.perf_counter()
    starts = np.ascontiguousarray(np.atleast_2d(np.asarray(starts, float)))
    goals = np.ascontiguousarray(np.atleast_2d(np.asarray(goals, float)))
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    N = starts.shape[1]
    if goals.shape[1] != N or lower.shape != (N,) or upper.shape != (N,):
        raise ValueError(f"connect: starts {starts.shape}, goals {goals.shape}, lower "
                         f"{lower.shape}, upper {upper.shape} do not agree on the joints")
    if not (step > 0 and edge_step > 0):
        raise ValueError(f"connect: step ({step}) and edge_step ({edge_step}) must be > 0")
    funnel = Funnel.of(clearance, N)
    rng = np.random.default_rng(seed)
    kc = _core(core)
    dense = _dense(step, edge_step)
    # the roots clear at their clearance (python-fcl deciding), and a Python tree of exact
    # steps out of a side whose roots are all tight
    sides, escaped, n_escape, kept = [], [None, None], 0, []
    for k, roots in enumerate((starts, goals)):
        need = funnel(roots)
        far = need == funnel.clearance
        ok = np.zeros(len(roots), bool)
        ok[far] = core.decide(roots[far], funnel.clearance).clear
        for i in np.flatnonzero(~far):
            ok[i] = core.decide(roots[i: i + 1], float(need[i])).clear[0]
        kept.append(np.flatnonzero(ok))
        roots = roots[ok]
        clear = np.array([core.verdicts(r, float(c))[0] == CLEAR
                          for r, c in zip(roots, need[ok], strict=True)], bool)
        nodes, parents = roots, np.full(len(roots), -1)
        if len(roots) and not clear.any() and escape > 0:
            nodes, parents, tried, ok = _escape(core, kc, roots, lower, upper, step,
                                                edge_step, funnel, rng, escape)
            n_escape += tried
            escaped[k] = ok
        sides.append((nodes, parents))
    room = math.ceil(float(np.max(upper - lower)) / step) + 4
    cap = max(1024, 2 * max(len(s[0]) for s in sides) + 2 * room)
    trees = _Trees(np.zeros((2, cap, N)), np.full((2, cap), -1, np.int64),
                   np.zeros(2, np.int64))
    for k, (nodes, parents) in enumerate(sides):
        V = len(nodes)
        trees.nodes[k, :V], trees.parent[k, :V] = nodes, parents
        trees.count[k] = V
    stats = np.zeros(4, np.int64)   # rounds, extensions, sphere-blocked, self-blocked
    joined = np.full(3, -1, np.int64)
    pend = _Pending(np.zeros(_PENDING, np.int64), np.zeros(_PENDING, np.int64),
                    np.zeros((_PENDING, N)), np.zeros(_PENDING, np.int64),
                    np.zeros(_PENDING, np.bool_), np.zeros(_PENDING), np.zeros(1, np.int64))
    done, t_kernel, n_exact, n_exact_free, n_deep = 0, 0.0, 0, 0, 0
    t1 = time.perf_counter()
    while done < rounds and joined[0] < 0 and trees.count.min() > 0:
        if budget is not None and time.perf_counter() - t0 > budget:
            break
        samples = rng.uniform(lower, upper, size=(min(_BATCH, rounds - done), N))
        pend.count[0] = 0
        while True:
            tk = time.perf_counter()
            ran = _rounds(samples, done, trees, step, edge_step, dense, funnel, kc, room,
                          stats, joined, pend)
            t_kernel += time.perf_counter() - tk
            done += ran
            if joined[0] >= 0 or ran == len(samples):
                break
            samples = samples[ran:]
            trees = _grow(trees, 2 * trees.nodes.shape[1])
        if joined[0] >= 0 or exact_steps == 0 or pend.count[0] == 0:
            continue
        # python-fcl decides some of the steps the spheres could not clear: those that reach
        # the other tree first, then the smaller tree's (the side in the narrow place), then
        # the others', each in random order
        # (a posture whose spheres sink past the cover's support excess below the clearance
        # asked is blocked for python-fcl too, for convex shapes: those are left)
        K = int(pend.count[0])
        reach = pend.reached[:K]
        small = pend.side[:K] == int(np.argmin(trees.count))
        shallow = pend.depth[:K] >= -margin
        n_deep += int(K - shallow.sum())
        pick = np.r_[rng.permutation(np.flatnonzero(reach & shallow)),
                     rng.permutation(np.flatnonzero(~reach & small & shallow)),
                     rng.permutation(np.flatnonzero(~reach & ~small & shallow))][:exact_steps]
        if max(trees.count) + len(pick) + room > trees.nodes.shape[1]:
            trees = _grow(trees, 2 * trees.nodes.shape[1])
        for k in pick:
            side, u = int(pend.side[k]), int(pend.node[k])
            a, b = trees.nodes[side, u].copy(), pend.to[k].copy()
            n_exact += 1
            if not _exact(core, kc, a, b, edge_step, funnel)[0]:
                continue
            n_exact_free += 1
            w = int(trees.count[side])
            trees.nodes[side, w], trees.parent[side, w] = b, u
            trees.count[side] = w + 1
            if pend.reached[k]:
                joined[:] = (1 - side, int(pend.target[k]), w)
                break
    t_search = time.perf_counter() - t1
    path, start, goal, removed, exact, exact_clear = None, -1, -1, 0, 0, False
    if joined[0] >= 0:
        active, v, w = (int(x) for x in joined)
        ca, cb = _chain(trees, active, v), _chain(trees, 1 - active, w)
        c0, c1 = (ca, cb) if active == 0 else (cb, ca)   # start side, goal side
        start, goal = int(kept[0][c0[-1]]), int(kept[1][c1[-1]])
        # c0[0] and c1[0] are the same posture: the path keeps one
        path = np.vstack([trees.nodes[0, c0[::-1]], trees.nodes[1, c1[1:]]])
        if shortcuts > 0 and len(path) > 2:
            draws = rng.uniform(size=(shortcuts, 2))
            n = _shortcut(path, len(path), draws, edge_step, funnel, kc)
            removed = len(path) - n
            path = path[:n].copy()
        exact_clear = True
        for a, b in zip(path[:-1], path[1:], strict=True):
            free, n = _exact(core, kc, a, b, edge_step, funnel)
            exact += n
            if not free:
                exact_clear = False
                break
        if not exact_clear:
            path = None
    info = BridgeInfo(
        joined=path is not None, rounds=done,
        nodes=(int(trees.count[0]), int(trees.count[1])), extensions=int(stats[1]),
        sphere_blocked=int(stats[2]), self_blocked=int(stats[3]), escape_motions=n_escape,
        exact_motions=n_exact, exact_free=n_exact_free, deep=n_deep,
        blocked_roots=(len(starts) - len(kept[0]), len(goals) - len(kept[1])),
        escaped=(escaped[0], escaped[1]), start=start, goal=goal, shortcut=removed,
        exact_postures=exact, exact_clear=exact_clear,
        seconds=time.perf_counter() - t0, kernel_seconds=t_kernel,
        rate=done / t_search if t_search > 0 else 0.0,
        kernel_rate=done / t_kernel if t_kernel > 0 else 0.0)
    return Bridge(path, info)
