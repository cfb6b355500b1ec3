"""A lazy search over the map's lateral connections (lazy A*, after Bohlin & Kavraki's Lazy PRM).

The navigation field (:mod:`cortical.navigation`) is the geodesic distance phi to the goal over
the free part of the map's graph. Computing it on the whole graph asks the clearance of every
element and of every connection on the way, per scene. Most of them never matter: a plan needs
the elements near its way. This search computes phi only where it is needed:

* the map's elements and lateral connections are the graph (:class:`MapGraph`, built once per
  map: the connections as a compressed adjacency, each connection's reverse entry, the
  elements' KD-tree); the start and the goal postures join it through their ``connect``
  nearest elements, and the start joins each goal directly;
* A* runs from the goals towards the start (the heuristic: the joint-space distance to the
  start, admissible for connection lengths |mu_a - mu_b|), so the cost it settles at an
  element is phi there;
* an element's clearance is asked only when the search is about to expand it: the search
  stops with a batch of elements it wants (at most ``batch``), the caller's checker decides
  them all at once (the sphere cover, compiled), and the search resumes where it stopped;
* a connection is checked (densely, at ``edge_step``) only when it lies on the way found;
  a blocked one is switched off and the search runs again (the elements keep their verdicts).

Node states: 0 not asked, 1 free, 2 blocked, 3 uncertain (the spheres come within the clearance
but do not sink into the scene: the search may use them, and python-fcl decides those on the way
found, as it decides the connections).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from .kernels import _pop, _push

__all__ = ["MapGraph", "SceneGraph", "FOUND", "PENDING", "NONE"]

FOUND, PENDING, NONE = 0, 1, 2
_EPS = 1.0  # the appended nodes' neighbours: approximate k nearest (scipy's eps)
_KEY = 1 << 31  # a connection's key a * _KEY + b (a < b node ids)
UNKNOWN, FREE, BLOCKED, UNCERTAIN = 0, 1, 2, 3


@njit(cache=True)
def _heuristic(motor, v, start, eps):
    s = 0.0
    for j in range(motor.shape[1]):
        d = motor[v, j] - start[j]
        s += d * d
    return eps * math.sqrt(s)


@njit(cache=True)
def astar_resume(indptr, indices, weight, edge_state, motor, start, start_id, node_state,
                 g, parent, closed, waiting, hf, hi, n_heap, pending, max_pending, eps):
    """Resume A* over the graph (CSR ``indptr``/``indices``, ``weight`` [rad] and
    ``edge_state`` per entry: 2 blocked) from the goals (already pushed on the heap) towards
    ``start_id``; the heap (hf, hi) holds f = g + |mu - start|.

    A node whose state is 0 (not asked) is not expanded: it is written to ``pending`` (at
    most ``max_pending``) and the search returns PENDING with the count in ``pending[0]``'s
    place (returned as the second value) once the batch is full or the heap is empty. The
    caller decides them and pushes the free ones back (:func:`push_nodes`).
    Returns (status, count or the start's id, heap size)."""
    n_pend = 0
    while n_heap > 0:
        f = hf[0]
        v = hi[0]
        n_heap = _pop(hf, hi, n_heap, 1)
        if closed[v]:
            continue
        st = node_state[v]
        if st == 0:
            if not waiting[v]:
                waiting[v] = True
                pending[n_pend] = v
                n_pend += 1
                if n_pend >= max_pending:
                    return PENDING, n_pend, n_heap
            continue
        if st == 2:
            closed[v] = True
            continue
        if f > g[v] + _heuristic(motor, v, start, eps) + 1e-9:
            continue  # a stale entry
        closed[v] = True
        if v == start_id:
            return FOUND, v, n_heap
        for e in range(indptr[v], indptr[v + 1]):
            if edge_state[e] == 2:
                continue
            u = indices[e]
            if closed[u] or node_state[u] == 2:
                continue
            t = g[v] + weight[e]
            if t < g[u]:
                g[u] = t
                parent[u] = v
                n_heap = _push(hf, hi, n_heap, t + _heuristic(motor, u, start, eps), u, 1)
    if n_pend > 0:
        return PENDING, n_pend, n_heap
    return NONE, 0, n_heap


@njit(cache=True)
def push_nodes(nodes, node_state, waiting, g, motor, start, hf, hi, n_heap, eps):
    """After a batch was decided: the free ones among ``nodes`` back on the heap (their g and
    parent are already set); every one of them no longer waiting. Returns the heap size."""
    for k in range(nodes.shape[0]):
        v = nodes[k]
        waiting[v] = False
        if (node_state[v] == 1 or node_state[v] == 3) and np.isfinite(g[v]):
            n_heap = _push(hf, hi, n_heap, g[v] + _heuristic(motor, v, start, eps), v, 1)
    return n_heap


@dataclass(frozen=True, eq=False)
class MapGraph:
    """The map's lateral connections as a search graph, built once per map.

    Attributes:
        motor: (M, N) the elements' motor prototypes [rad].
        indptr: (M + 1,), indices: (2E,) the symmetric adjacency (CSR), weight (2E,) the
            connection lengths |mu_a - mu_b| [rad]; mirror (2E,): the entry of the reverse
            direction of each entry.
        tree: the KD-tree of the prototypes (joint space).
    """

    motor: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    weight: np.ndarray
    mirror: np.ndarray
    tree: cKDTree

    @classmethod
    def of(cls, motor: np.ndarray, edges: np.ndarray) -> MapGraph:
        """From the prototypes (M, N) and the lateral connections (E, 2)."""
        motor = np.ascontiguousarray(motor, float)
        return cls(motor, *_csr(len(motor), motor, np.asarray(edges, np.int64)),
                   cKDTree(motor))

    @property
    def size(self) -> int:
        return len(self.motor)


def _csr(n: int, motor: np.ndarray, edges: np.ndarray):
    """Symmetric CSR (indptr, indices, weight, mirror) of undirected ``edges`` (E, 2) over n
    nodes; weights |motor[a] - motor[b]| (at least 1e-12)."""
    a, b = edges[:, 0], edges[:, 1]
    w = np.maximum(np.linalg.norm(motor[a] - motor[b], axis=1), 1e-12)
    src = np.r_[a, b]
    dst = np.r_[b, a]
    ww = np.r_[w, w]
    E = len(a)
    rev = np.r_[np.arange(E, 2 * E), np.arange(E)]  # entry k's reverse in the unsorted order
    order = np.argsort(src, kind="stable")
    pos = np.empty_like(order)
    pos[order] = np.arange(len(order))
    indptr = np.zeros(n + 1, np.int64)
    np.add.at(indptr, src + 1, 1)
    indptr = np.cumsum(indptr)
    return (indptr, dst[order].astype(np.int64), ww[order], pos[rev[order]].astype(np.int64))


class SceneGraph:
    """One scene's search graph: the map's graph with the start, goals and grown elements
    appended, and what is known of the clearance of its nodes and connections.

    The map's part keeps its verdicts for the whole scene (all the targets of a task); the
    appended nodes and their connections are rebuilt into one adjacency when they change.
    """

    def __init__(self, graph: MapGraph, initial_state: np.ndarray | None = None) -> None:
        self.graph = graph
        M = graph.size
        self.state = np.zeros(M, np.int8) if initial_state is None else \
            np.asarray(initial_state, np.int8).copy()
        self.edge_state = np.zeros(len(graph.indices), np.int8)
        self.extra = np.zeros((0, graph.motor.shape[1]))
        self.extra_state = np.zeros(0, np.int8)
        self.source = np.zeros(0, np.int8)  # per appended node: 0 start/goal, 1 grown, 2 bridge
        self.links = np.zeros((0, 2), np.int64)  # connections touching appended nodes, a < b
        self.link_state = np.zeros(0, np.int8)
        self._link_keys = None  # (sorted keys a * _KEY + b, their link indices), lazily
        self._built = None
        self._extra_tree = None
        self._nodes = None  # every node's posture (the search's), kept until nodes are added
        self._heap_buffers = None

    # ------------------------------------------------------------------ nodes
    @property
    def size(self) -> int:
        return self.graph.size + len(self.extra)

    def nodes(self, idx) -> np.ndarray:
        idx = np.asarray(idx, np.int64)
        M = self.graph.size
        out = np.empty((len(idx), self.graph.motor.shape[1]))
        inner = idx < M
        out[inner] = self.graph.motor[idx[inner]]
        out[~inner] = self.extra[idx[~inner] - M]
        return out

    def node_state(self) -> np.ndarray:
        return np.r_[self.state, self.extra_state]

    def set_state(self, idx: np.ndarray, values: np.ndarray) -> None:
        idx = np.asarray(idx, np.int64)
        M = self.graph.size
        inner = idx < M
        self.state[idx[inner]] = values[inner]
        self.extra_state[idx[~inner] - M] = values[~inner]

    def add(self, postures: np.ndarray, state: np.ndarray, source: int, k: int) -> np.ndarray:
        """Append nodes (K, N) with their states; each joins its k nearest nodes that are not
        blocked (map elements and appended ones). Returns their ids."""
        postures = np.atleast_2d(np.asarray(postures, float))
        first = self.size
        ids = np.arange(first, first + len(postures))
        if k > 0 and len(postures):
            links = self._nearest(postures, ids, k)
        else:
            links = np.zeros((0, 2), np.int64)
        self.extra = np.vstack([self.extra, postures])
        self.extra_state = np.r_[self.extra_state, np.asarray(state, np.int8)]
        self.source = np.r_[self.source, np.full(len(postures), source, np.int8)]
        self._extra_tree = None
        self._nodes = None
        self._link_new(links)
        return ids

    def _nearest(self, postures: np.ndarray, ids: np.ndarray, k: int) -> np.ndarray:
        """Each new node's k nearest nodes that are not blocked: the map's elements, the nodes
        appended before and the new ones among themselves."""
        M = self.graph.size
        K = len(postures)
        cand_idx, cand_d = [], []
        # approximate nearest (within 1 + _EPS of the exact distances; 3x faster in 7-D)
        d, idx = self.graph.tree.query(postures, k=min(M, min(k, 4)), eps=_EPS)  # a few
        cand_idx.append(np.reshape(idx, (K, -1)))
        cand_d.append(np.reshape(d, (K, -1)))
        if len(self.extra):
            tree = self._extra_tree or cKDTree(self.extra)
            self._extra_tree = tree
            de, ie = tree.query(postures, k=min(len(self.extra), 2 * k), eps=_EPS)
            cand_idx.append(np.reshape(ie, (K, -1)) + M)
            cand_d.append(np.reshape(de, (K, -1)))
        if K > 1:
            dn, inn = cKDTree(postures).query(postures, k=min(K, k + 1), eps=_EPS)
            cand_idx.append(np.reshape(inn, (K, -1)) + ids[0])
            cand_d.append(np.reshape(dn, (K, -1)))
        ci = np.hstack(cand_idx)
        cd = np.hstack(cand_d)
        order = np.argsort(cd, axis=1, kind="stable")
        ci = np.take_along_axis(ci, order, axis=1)
        st = np.r_[self.node_state(), np.zeros(K, np.int8)]
        ok = (ci != ids[:, None]) & (st[ci] != BLOCKED)
        ok &= np.cumsum(ok, axis=1) <= k
        rows = np.broadcast_to(ids[:, None], ci.shape)[ok]
        return np.stack([rows, ci[ok]], axis=1)

    def _link_new(self, pairs: np.ndarray) -> None:
        """Add the connections (L, 2) (each pair once, whichever way it came; pairs already
        connected are left as they are)."""
        if not len(pairs):
            return
        pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
        lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
        key, first = np.unique(lo * _KEY + hi, return_index=True)
        if len(self.links):
            known, _ = self._keys()
            at = np.minimum(np.searchsorted(known, key), len(known) - 1)
            fresh = known[at] != key
            key, first = key[fresh], first[fresh]
        self.links = np.vstack([self.links, np.stack([lo[first], hi[first]], axis=1)])
        self.link_state = np.r_[self.link_state, np.zeros(len(key), np.int8)]
        self._link_keys = None
        self._built = None

    def link(self, a: int, b: int) -> None:
        """Add the connection a - b (at least one of them an appended node)."""
        self._link_new(np.array([[a, b]], np.int64))

    def _keys(self) -> tuple[np.ndarray, np.ndarray]:
        if self._link_keys is None:
            key = self.links[:, 0] * _KEY + self.links[:, 1]
            order = np.argsort(key, kind="stable")
            self._link_keys = (key[order], order)
        return self._link_keys

    def truncate(self) -> None:
        """Drop the appended nodes and their connections (a new target of the same scene);
        the map's elements and connections keep their verdicts."""
        self.extra = self.extra[:0]
        self.extra_state = self.extra_state[:0]
        self.source = self.source[:0]
        self.links = np.zeros((0, 2), np.int64)
        self.link_state = np.zeros(0, np.int8)
        self._link_keys = None
        self._built = None
        self._extra_tree = None
        self._nodes = None

    def free_pairs(self) -> set[tuple[int, int]]:
        """The connections found free, both directions (u, v) and (v, u)."""
        g = self.graph
        out: set[tuple[int, int]] = set()
        rows = np.repeat(np.arange(g.size), np.diff(g.indptr))
        for e in np.flatnonzero(self.edge_state == FREE):
            out.add((int(rows[e]), int(g.indices[e])))
        for a, b in self.links[self.link_state == FREE].tolist():
            out.update({(a, b), (b, a)})
        return out

    def known_edges(self) -> np.ndarray:
        """(E, 2) the connections not found blocked between nodes not found blocked, each
        once (for figures: the graph the search saw)."""
        g = self.graph
        rows = np.repeat(np.arange(g.size), np.diff(g.indptr))
        st = self.node_state()
        keep = (rows < g.indices) & (self.edge_state != BLOCKED)
        e = np.stack([rows[keep], g.indices[keep]], axis=1)
        e = np.vstack([e, self.links[self.link_state != BLOCKED]])
        ok = (st[e[:, 0]] != BLOCKED) & (st[e[:, 1]] != BLOCKED)
        return e[ok]

    # ------------------------------------------------------------------ connections
    def csr(self):
        """The whole graph's adjacency (indptr, indices, weight, edge_state): the map's part
        and the appended links, rebuilt when nodes or links were added; the states follow
        :meth:`set_connection`."""
        if self._built is not None:
            return self._built[:4]
        g = self.graph
        M, V = g.size, self.size
        L = len(self.links)
        links = self.links
        nodes = self.nodes(np.arange(V))
        lw = np.maximum(np.linalg.norm(nodes[links[:, 0]] - nodes[links[:, 1]], axis=1), 1e-12)
        src_m = np.repeat(np.arange(M), np.diff(g.indptr))
        src = np.r_[src_m, links[:, 0], links[:, 1]]
        dst = np.r_[g.indices, links[:, 1], links[:, 0]]
        w = np.r_[g.weight, lw, lw]
        st = np.r_[self.edge_state, self.link_state, self.link_state].astype(np.int8)
        order = np.argsort(src, kind="stable")
        where = np.empty_like(order)  # each unsorted entry's place in the built arrays
        where[order] = np.arange(len(order))
        indptr = np.zeros(V + 1, np.int64)
        np.add.at(indptr, src + 1, 1)
        indptr = np.cumsum(indptr)
        E2 = len(g.indices)
        self._built = (indptr, dst[order].astype(np.int64), w[order], st[order],
                       where[:E2], where[E2:E2 + L], where[E2 + L:])
        return self._built[:4]

    def connection_state(self, a: int, b: int) -> int:
        k = self._key_of(a, b)
        return int(self.edge_state[k]) if k >= 0 else int(self.link_state[-1 - k])

    def set_connection(self, a: int, b: int, value: int) -> None:
        """Record a connection's verdict (both directions)."""
        k = self._key_of(a, b)
        built = self._built
        if k >= 0:
            m = self.graph.mirror[k]
            self.edge_state[k] = self.edge_state[m] = value
            if built is not None:
                built[3][built[4][k]] = built[3][built[4][m]] = value
        else:
            i = -1 - k
            self.link_state[i] = value
            if built is not None:
                built[3][built[5][i]] = built[3][built[6][i]] = value

    def _key_of(self, a: int, b: int) -> int:
        """The map's entry a -> b (>= 0), or -1 - the index of the appended link a - b."""
        if len(self.links):
            key = min(a, b) * _KEY + max(a, b)
            known, order = self._keys()
            at = int(np.searchsorted(known, key))
            if at < len(known) and known[at] == key:
                return -1 - int(order[at])
        g = self.graph
        if a < g.size and b < g.size:
            hit = np.flatnonzero(g.indices[g.indptr[a]:g.indptr[a + 1]] == b)
            if len(hit):
                return int(g.indptr[a] + hit[0])
        raise KeyError(f"no connection {a} - {b}")

    # ------------------------------------------------------------------ the search
    def _all_nodes(self) -> np.ndarray:
        """(V, N) every node's posture, kept until nodes are added."""
        if self._nodes is None:
            self._nodes = self.nodes(np.arange(self.size))
        return self._nodes

    def _heap(self, cap: int) -> tuple[np.ndarray, np.ndarray]:
        """The search's heap buffers (at least ``cap`` entries), kept between searches."""
        if self._heap_buffers is None or len(self._heap_buffers[0]) < cap:
            self._heap_buffers = (np.empty(cap), np.empty(cap, np.int64))
        return self._heap_buffers

    def search(self, start_id: int, goal_ids: np.ndarray, goal_cost: np.ndarray, decide,
               batch: int = 64, eps: float = 1.0) -> tuple[list[int] | None, np.ndarray, int]:
        """A* from the goals to the start over the nodes not blocked and the connections not
        blocked; ``decide(ids)`` returns the states (1 free, 2 blocked, 3 uncertain) of the
        nodes the search asks about (a batch at a time). Returns (the node path start ->
        goal or None, g (V,): phi on the settled nodes [rad] (inf elsewhere), the number of
        nodes asked)."""
        indptr, indices, weight, es = self.csr()
        V = self.size
        nodes = self._all_nodes()
        start = nodes[start_id].copy()
        st = self.node_state()
        g = np.full(V, np.inf)
        parent = np.full(V, -1, np.int64)
        closed = np.zeros(V, np.bool_)
        waiting = np.zeros(V, np.bool_)
        hf, hi = self._heap(len(indices) + V + 16)
        n_heap = 0
        for v, c in zip(goal_ids, goal_cost, strict=True):
            v = int(v)
            if c < g[v]:
                g[v] = float(c)
                n_heap = _push(hf, hi, n_heap,
                               g[v] + eps * float(np.linalg.norm(nodes[v] - start)), v, 1)
        pending = np.empty(batch, np.int64)
        asked = 0
        while True:
            status, n, n_heap = astar_resume(indptr, indices, weight, es, nodes, start,
                                             start_id, st, g, parent, closed, waiting, hf, hi,
                                             n_heap, pending, batch, float(eps))
            if status == PENDING:
                ids = pending[:n].copy()
                values = np.asarray(decide(ids), np.int8)
                st[ids] = values
                self.set_state(ids, values)
                asked += n
                n_heap = push_nodes(ids, st, waiting, g, nodes, start, hf, hi, n_heap,
                                    float(eps))
                continue
            if status == NONE:
                return None, g, asked
            path = [start_id]
            while parent[path[-1]] >= 0:
                path.append(int(parent[path[-1]]))
            return path, g, asked
