"""The map's lateral connections: a graph over its processing elements.

The elements of a cortical map are connected to their neighbours on the field (the paper's
figure 2 has a bank of lateral, gating connections). Here the connections are learned by the
competitive Hebbian rule of topology-representing networks (Martinetz & Schulten 1994): every
training posture mu_k connects its first and second winner (the two elements whose prototypes
are nearest to mu_k in the map's weighted norm, eq. 1), and ages every other connection of its
first winner by one; a connection older than ``max_age`` is removed. The result is the part of
the Delaunay graph of the prototypes that the postures actually populate (the "induced Delaunay
triangulation"): two elements are connected when some posture lies between them, so a path
over the connections stays where the map has seen the body move.

The rule runs inside :func:`cortical.training.train`, over the final prototypes (after eq. 2 has
converged and the error-driven elements have been placed), presenting the training postures
once more: with prototypes that no longer move, ageing removes only connections that another
posture has since shown to be crossed by a nearer element. Maps trained before the connections
existed get them computed on load from fresh postures of the map's range (``connect_map``).

Stored in the map file as ``lateral`` (E, 2) int32 element pairs (i < j) and ``lateral_age``
(E,) int32 ages at the end of training.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from .sampling import sample_region

__all__ = ["Lateral", "competitive_hebbian", "connect_map", "lateral_of", "MAX_AGE"]

MAX_AGE = 50  # wins of an element after which a connection it did not refresh is removed


@dataclass(frozen=True, eq=False)
class Lateral:
    """Lateral connections of a map of ``size`` elements.

    Attributes:
        edges: (E, 2) int32 element pairs, i < j, sorted, unique.
        age: (E,) int32 age of each connection (wins of an endpoint since it was refreshed).
        size: M, number of elements.
    """

    edges: np.ndarray
    age: np.ndarray
    size: int

    def __post_init__(self):
        e = np.asarray(self.edges)
        if e.ndim != 2 or e.shape[1] != 2:
            raise ValueError(f"lateral edges must be (E, 2), got shape {e.shape}")
        if len(e) and (e.min() < 0 or e.max() >= self.size or np.any(e[:, 0] >= e[:, 1])):
            raise ValueError(f"lateral edges must be pairs i < j of elements 0..{self.size - 1}")
        if np.shape(self.age) != (len(e),):
            raise ValueError(f"lateral_age must be ({len(e)},), got {np.shape(self.age)}")

    def __len__(self) -> int:
        return len(self.edges)

    def degree(self) -> np.ndarray:
        """(M,) number of connections of each element."""
        return np.bincount(self.edges.ravel(), minlength=self.size)

    def adjacency(self, motor: np.ndarray) -> sp.csr_matrix:
        """(M, M) symmetric sparse matrix of connection lengths |mu_i - mu_j| [rad]."""
        i, j = self.edges[:, 0], self.edges[:, 1]
        w = np.linalg.norm(motor[i] - motor[j], axis=1)
        w = np.maximum(w, 1e-12)  # a zero would read as "no edge"
        a = sp.coo_matrix((np.r_[w, w], (np.r_[i, j], np.r_[j, i])),
                          shape=(self.size, self.size))
        return a.tocsr()

    def components(self) -> np.ndarray:
        """(M,) connected-component label of every element."""
        from scipy.sparse.csgraph import connected_components

        a = sp.coo_matrix((np.ones(len(self.edges)), (self.edges[:, 0], self.edges[:, 1])),
                          shape=(self.size, self.size))
        return connected_components(a, directed=False)[1]

    def stats(self) -> dict:
        """Edges, mean/min/max degree, isolated elements, components."""
        d = self.degree()
        comp = self.components()
        return {"edges": int(len(self)), "mean_degree": float(d.mean()),
                "min_degree": int(d.min()), "max_degree": int(d.max()),
                "isolated": int(np.sum(d == 0)),
                "components": int(comp.max() + 1) if len(comp) else 0}


def _key(a: np.ndarray, b: np.ndarray, M: int) -> np.ndarray:
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return lo.astype(np.int64) * M + hi


def competitive_hebbian(prototypes: np.ndarray, postures: np.ndarray, *,
                        max_age: int = MAX_AGE, batch: int = 4096,
                        tree: cKDTree | None = None) -> Lateral:
    """The competitive Hebbian rule with edge ageing over fixed prototypes.

    Args:
        prototypes: (M, N) prototypes in the map's weighted coordinates (``cmap.scaled``).
        postures: (K, N) postures in the same coordinates, presented in this order.
        max_age: a connection is removed once its endpoint has won this many times without
            refreshing it.
        batch: postures handled together; within a batch every first winner refreshes its
            connection and ages its others by its number of wins in the batch.
        tree: a KD-tree over ``prototypes`` (built when None).
    Returns:
        :class:`Lateral`.
    """
    M = len(prototypes)
    if M < 2:
        return Lateral(np.zeros((0, 2), np.int32), np.zeros(0, np.int32), M)
    tree = tree or cKDTree(prototypes)
    keys = np.zeros(0, np.int64)
    age = np.zeros(0, np.int64)
    for a in range(0, len(postures), batch):
        _, idx = tree.query(postures[a: a + batch], k=2)
        first, second = idx[:, 0], idx[:, 1]
        wins = np.bincount(first, minlength=M)
        # age every connection of a winner by its wins in this batch
        if len(keys):
            i, j = keys // M, keys % M
            age += wins[i] + wins[j]
        new = np.unique(_key(first, second, M))
        pos = np.searchsorted(keys, new)
        hit = (pos < len(keys)) & (keys[np.minimum(pos, len(keys) - 1)] == new) if len(keys) \
            else np.zeros(len(new), bool)
        age[pos[hit]] = 0
        fresh = new[~hit]
        if len(fresh):
            keys = np.concatenate([keys, fresh])
            age = np.concatenate([age, np.zeros(len(fresh), np.int64)])
            order = np.argsort(keys, kind="stable")
            keys, age = keys[order], age[order]
        keep = age <= max_age
        keys, age = keys[keep], age[keep]
    edges = np.stack([keys // M, keys % M], axis=1).astype(np.int32)
    return Lateral(edges, age.astype(np.int32), M)


def connect_map(cmap, robot=None, *, count: int | None = None, seed: int | None = None
                ) -> Lateral:
    """Lateral connections for a map trained without them: the competitive Hebbian rule over
    its prototypes with ``count`` (default 15 M) fresh postures drawn uniformly in the map's
    joint range (``meta.range``) with ``default_rng(seed)`` (default: the map's seed + 7)."""
    M, N = cmap.motor.shape
    rng_meta = cmap.meta.get("range") or {}
    lo = np.asarray(rng_meta.get("lower", cmap.motor.min(0)), float)
    hi = np.asarray(rng_meta.get("upper", cmap.motor.max(0)), float)
    seed = (int(cmap.meta.get("seed") or 0) + 7) if seed is None else seed
    rng = np.random.default_rng(seed)
    count = count or 15 * M
    workspace = (cmap.meta.get("region") or {}).get("workspace")
    if workspace is not None and robot is not None:
        mu = sample_region(robot, count, rng, lo, hi, workspace)
    else:
        mu = rng.uniform(lo, hi, size=(count, N))
    z = mu if cmap.metric is None else mu * cmap.metric
    return competitive_hebbian(cmap.scaled, z, tree=cmap.tree)


def lateral_of(cmap, robot=None) -> tuple[Lateral, bool]:
    """The map's lateral connections and whether they were computed now (False: read from
    the map file's ``lateral`` and ``lateral_age`` arrays). A map without them gets them from
    :func:`connect_map`, kept on the map (``cmap._cache["lateral"]``: the caller who holds
    the map holds them); retraining stores them in the file."""
    extra = getattr(cmap, "extra", {}) or {}
    if "lateral" in extra:
        from .errors import MapError

        edges = np.asarray(extra["lateral"])
        age = np.asarray(extra.get("lateral_age", np.zeros(len(edges))))
        try:
            return Lateral(edges.astype(np.int32), age.astype(np.int32), cmap.size), False
        except ValueError as exc:
            raise MapError(f"array 'lateral': {exc}",
                           file=cmap.meta.get("file")) from None
    computed = cmap._cache.get("lateral")
    if computed is None:
        computed = cmap._cache["lateral"] = connect_map(cmap, robot)
    return computed, True
