"""The cortical map: a self-organized forward model (section 3 of the paper).

A map is a neural field of M processing elements. Element i has a motor prototype
``motor[i]`` (mu_i, (N,) [rad]) and a sensory prototype ``sensory[i]`` (beta_i, (S,)); a
first-order map also gives each element a local Jacobian ``jacobian[i]`` ((S, N)).

Equations, as pure functions on arrays:
    eq. 1  :func:`activation`        U_i(mu) = G(|mu - mu_i|) / sum_j G(|mu - mu_j|)
    eq. 2  :func:`learning_step`     d mu_i = eta (mu_k - mu_i) U_i(mu_k),
                                     d beta_i = eta (beta_k - beta_i) U_i(mu_k)
    eq. 3  :func:`reconstruct`       beta(mu) ~ sum_i beta_i U_i(mu)
           :func:`reconstruct_first_order`  beta(mu) ~ sum_i (beta_i + J_i (mu - mu_i)) U_i(mu)

The Gaussians have variance ``variance`` (sigma^2 [rad^2]). The norm of eq. 1 is L2, optionally
weighted per joint by a ``metric`` w (N,): |mu - mu_i|_w^2 = sum_j w_j^2 (mu_j - mu_ij)^2 [rad^2].
A joint that cannot move the sensed quantity (the Panda's last joint for the hand position)
gets w_j = 0 (see :func:`cortical.training.sensitivity_metric`); w = 1 everywhere is the
paper's norm. For large maps the activation is restricted to the k nearest elements (a KD-tree
over the weighted motor prototypes); the population code then has k non-zero entries per
posture. Logits are shifted by their maximum and clipped at -80 so exp never produces denormal
numbers (which slow float math several times).

Elsewhere: training (eq. 2 over a training set, and its variants) is
:mod:`cortical.training`; the map file is :mod:`cortical.mapfile` (``CorticalMap.save`` and
``CorticalMap.load`` delegate to it); held-out accuracy is :mod:`cortical.accuracy`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from . import mapformat
from .errors import MapError

__all__ = [
    "PopulationCode",
    "CorticalMap",
    "activation",
    "softmax_logits",
    "learning_step",
    "reconstruct",
    "reconstruct_first_order",
    "LOGIT_FLOOR",
]

LOGIT_FLOOR = -80.0  # exp(-80) ~ 1.8e-35: far above the denormal range of float64 and float32
WARM_FACTOR = 4  # the K = 1 query keeps the WARM_FACTOR * k nearest elements as candidates
WALK_MIN_DEGREE = 3  # elements with fewer lateral connections join the walk via their nearest
WALK_FACTOR = 5  # a walk keeps the WALK_FACTOR * k nearest elements it finds (its "ef"), and
# the next steps trust the inner 3k of them (cortical.kernels.BUBBLE_TRUST): on the
# 50,000-element Panda map the k nearest are then the KD-tree's on 99.9 % of the walked steps of
# position descents and 99.8 % of pose descents (benchmarks/bench_speed.py)
ACTIVATIONS = ("walk", "tree")
_ONE = np.ones(1)
_EMPTY2 = np.zeros((0, 0))


# ---------------------------------------------------------------------------- eq. 1
def softmax_logits(logits: np.ndarray) -> np.ndarray:
    """Row-wise softmax of logits (K, M) -> (K, M); shifted by the row max, clipped at -80."""
    shifted = logits - logits.max(axis=-1, keepdims=True)
    np.maximum(shifted, LOGIT_FLOOR, out=shifted)
    w = np.exp(shifted)
    w /= w.sum(axis=-1, keepdims=True)
    return w


def _sq_dist(mu: np.ndarray, prototypes: np.ndarray) -> np.ndarray:
    """|mu_k - mu_i|^2, mu (K, N), prototypes (M, N) -> (K, M)."""
    d = (mu * mu).sum(-1)[:, None] - 2.0 * mu @ prototypes.T + (prototypes * prototypes).sum(-1)
    return np.maximum(d, 0.0)


def activation(
    mu: np.ndarray, prototypes: np.ndarray, variance: float, metric: np.ndarray | None = None
) -> np.ndarray:
    """Eq. 1, the population code over all elements.

    Args:
        mu: (K, N) or (N,) postures [rad].
        prototypes: (M, N) motor prototypes mu_i [rad].
        variance: sigma^2 of the Gaussians [rad^2].
        metric: (N,) per-joint weights w of the norm, or None (w = 1, the paper's norm).
    Returns:
        U: (K, M) or (M,), rows sum to one.
    """
    mu = np.asarray(mu, float)
    one = mu.ndim == 1
    mu2 = mu.reshape(1, -1) if one else mu
    if metric is not None:
        mu2, prototypes = mu2 * metric, prototypes * metric
    U = softmax_logits(-_sq_dist(mu2, prototypes) / (2.0 * variance))
    return U[0] if one else U


# ---------------------------------------------------------------------------- eq. 2
def learning_step(
    mu_k: np.ndarray,
    beta_k: np.ndarray,
    motor: np.ndarray,
    sensory: np.ndarray,
    rate: float,
    variance: float,
    metric: np.ndarray | None = None,
) -> None:
    """Eq. 2 for one training pair (mu_k (N,), beta_k (S,)), in place on motor (M, N) and
    sensory (M, S): d mu_i = eta (mu_k - mu_i) U_i(mu_k), d beta_i = eta (beta_k - beta_i) U_i."""
    d = mu_k - motor
    dw = d if metric is None else d * metric
    U = softmax_logits(-(dw * dw).sum(-1) / (2.0 * variance))
    motor += rate * U[:, None] * d
    sensory += rate * U[:, None] * (beta_k - sensory)



# ---------------------------------------------------------------------------- eq. 3
def reconstruct(U: np.ndarray, sensory: np.ndarray) -> np.ndarray:
    """Eq. 3: beta_hat = sum_i beta_i U_i. U (K, M), sensory (M, S) -> (K, S)."""
    return U @ sensory


def reconstruct_first_order(
    U: np.ndarray, mu: np.ndarray, motor: np.ndarray, sensory: np.ndarray, jacobian: np.ndarray
) -> np.ndarray:
    """First-order forward model: beta_hat = sum_i (beta_i + J_i (mu - mu_i)) U_i.

    U (K, M), mu (K, N), motor (M, N), sensory (M, S), jacobian (M, S, N) -> (K, S).
    """
    d = mu[:, None, :] - motor[None]  # (K, M, N)
    local = sensory[None] + np.einsum("msn,kmn->kms", jacobian, d)
    return np.einsum("km,kms->ks", U, local)


class PopulationCode(NamedTuple):
    """Activity of the field for K postures.

    index: (K, k) element indices (k = M for the full softmax).
    weights: (K, k) activations U, rows sum to one.
    mean_motor: (K, N) mu_bar = sum_i mu_i U_i (the first form of eq. 7).
    """

    index: np.ndarray
    weights: np.ndarray
    mean_motor: np.ndarray


# ---------------------------------------------------------------------------- the map
class CorticalMap:
    """A trained map: prototypes, variance, optional Jacobians and metric, and its metadata.

    The arrays are read-only after construction (the KD-tree and the per-element affine
    models are cached on first use).

    Attributes:
        motor: (M, N) motor prototypes mu_i [rad].
        sensory: (M, S) sensory prototypes beta_i (hand position first [m]).
        variance: sigma^2 [rad^2] used by the activation.
        jacobian: (M, S, N) local Jacobians for a first-order map, else None.
        meta: dict, the map file's ``meta`` (fingerprint, names, settings, seed, ...).
        neighbours: k of the k-nearest activation, or None for the full softmax.
        metric: (N,) per-joint weights of eq. 1's norm, or None (all ones).
        extra: dict name -> array, the map file's optional arrays
            (:data:`cortical.mapformat.OPTIONAL_ARRAYS`; empty unless given or loaded).
    """

    def __init__(self, motor, sensory, variance, jacobian=None, meta=None, neighbours=None,
                 metric=None, extra=None):
        self.motor = np.ascontiguousarray(motor, dtype=float)
        self.sensory = np.ascontiguousarray(sensory, dtype=float)
        self.variance = float(variance)
        self.jacobian = None if jacobian is None else np.ascontiguousarray(jacobian, dtype=float)
        self.meta = dict(meta or {})
        if neighbours is None:
            neighbours = self.meta.get("neighbours")
        self.neighbours = (None if neighbours is None or neighbours >= len(self.motor)
                           else int(neighbours))
        if metric is None:
            metric = self.meta.get("metric")
        self.metric = None if metric is None else np.ascontiguousarray(metric, dtype=float)
        self.extra = {name: np.asarray(arr) for name, arr in (extra or {}).items()}
        self._tree = None
        self._scaled = None
        self._affine = None
        self._warm = None
        self._last = None
        self._gscale = None
        self._graph = None  # the lateral connections as CSR (indptr, indices), built on use
        self._walk_graph = None  # the same in walk order (see walk_graph)
        self._walk = None  # (z, active elements, bubble radius) of the last single posture
        self._mark, self._stamp = None, 0
        # what other modules build from the map once and keep while it lives: the KD-trees
        # of the sensory prototypes ("inverse_trees", cortical.inverse) and the lateral
        # connections computed for a map without them ("lateral", cortical.lateral.lateral_of)
        self._cache: dict = {}
        self.activation = "walk" if "lateral" in self.extra else "tree"
        self.activation_stats = {"walk": 0, "tree": 0}
        self._check()

    def _check(self, file=None) -> None:
        M = self.motor.shape[0] if self.motor.ndim == 2 else -1
        if self.motor.ndim != 2 or M < 1:
            raise MapError(f"array 'motor' must be (M, N), got shape {self.motor.shape}", file=file)
        N = self.motor.shape[1]
        if self.sensory.ndim != 2 or self.sensory.shape[0] != M:
            raise MapError(f"array 'sensory' must be ({M}, S), got shape {self.sensory.shape}",
                           file=file)
        S = self.sensory.shape[1]
        if self.jacobian is not None and self.jacobian.shape != (M, S, N):
            raise MapError(f"array 'jacobian' must be ({M}, {S}, {N}), got shape "
                           f"{self.jacobian.shape}", file=file)
        if not (math.isfinite(self.variance) and self.variance > 0):
            raise MapError(f"'variance' must be a positive number, got {self.variance}", file=file)
        for name in ("motor", "sensory", "jacobian"):
            arr = getattr(self, name)
            if arr is not None and not np.all(np.isfinite(arr)):
                raise MapError(f"array '{name}' holds NaN or infinite values", file=file)
        if self.metric is not None:
            w = self.metric
            if w.shape != (N,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
                raise MapError(f"'metric' must be {N} finite non-negative weights, not all zero; "
                               f"got {w.tolist()}", file=file)

    @property
    def size(self) -> int:
        """M, the number of processing elements."""
        return self.motor.shape[0]

    @property
    def first_order(self) -> bool:
        return self.jacobian is not None

    @property
    def metric_sq(self) -> np.ndarray:
        """(N,) squared weights w^2 of the norm (ones for the paper's norm).

        The derivative of the activation is dU_i/dmu = U_i w^2 (mu_i - mu_bar) / sigma^2, so a
        sampled field's gradient (eq. 7) is multiplied by this vector elementwise.
        """
        return np.ones(self.motor.shape[1]) if self.metric is None else self.metric**2

    @property
    def scaled(self) -> np.ndarray:
        """(M, N) motor prototypes in the weighted coordinates w * mu_i (the KD-tree's points)."""
        if self._scaled is None:
            self._scaled = self.motor if self.metric is None else np.ascontiguousarray(
                self.motor * self.metric)
        return self._scaled

    @property
    def tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.scaled)
        return self._tree

    @property
    def affine(self) -> np.ndarray:
        """(M, (N + 1) * S) each element's affine model A_i = [beta_i - J_i mu_i | J_i]
        (S, N + 1), so that beta_i + J_i (mu - mu_i) = A_i @ [1, mu] (first-order maps),
        stored by columns: row i is A_i^T row-major (its first S entries beta_i - J_i mu_i,
        then column n of J_i), the layout the compiled forward model reads contiguously."""
        if self._affine is None:
            if self.jacobian is None:
                raise MapError("the map is not first-order (it has no Jacobians)")
            M, S, N = self.jacobian.shape
            c0 = self.sensory - np.einsum("msn,mn->ms", self.jacobian, self.motor)
            self._affine = np.ascontiguousarray(np.concatenate(
                [c0[:, None, :], self.jacobian.transpose(0, 2, 1)], axis=1).reshape(
                    M, (N + 1) * S))
        return self._affine

    def nbytes(self) -> dict:
        """Memory held by the map's arrays and caches [bytes], by name."""
        out = {name: getattr(self, name).nbytes for name in ("motor", "sensory")}
        if self.jacobian is not None:
            out["jacobian"] = self.jacobian.nbytes
        if self._affine is not None:
            out["affine"] = self._affine.nbytes
        if self._scaled is not None and self._scaled is not self.motor:
            out["scaled"] = self._scaled.nbytes
        if self._tree is not None:
            t = self._tree
            nodes = max(1, t.size // max(1, t.leafsize))
            out["tree"] = t.indices.nbytes + t.data.nbytes + 64 * nodes
        return out

    # ------------------------------------------------------------------ activation
    def population_code(self, mu: np.ndarray) -> PopulationCode:
        """Eq. 1 at postures mu (K, N) (or (N,), giving K = 1).

        For one posture the k nearest elements are found locally (``activation``):

        * ``walk`` (the default when the map has lateral connections): from the previous
          posture's active elements, by walking the lateral connections
          (:func:`cortical.kernels.walk_nearest`): the active bubble moves with the posture.
          The KD-tree is the fallback when there is no previous bubble or the posture jumped
          farther than the bubble's radius (the k-th element's distance).
        * ``tree``: a warm-started KD-tree search, exact: the last tree query kept the
          WARM_FACTOR * k nearest elements of its point z0 and the distance R of the next
          one; at a new point z (|z - z0| = delta) the k nearest candidates are provably the
          k nearest elements when their largest distance is at most R - delta. Otherwise the
          tree is queried again.

        ``activation_stats`` counts the single-posture searches of each kind. The code of the
        last posture is kept, so asking twice for the same posture costs nothing.
        """
        mu = np.asarray(mu, float)
        if mu.ndim == 1 or mu.shape[0] == 1:
            return self._code_one(mu.reshape(-1))
        if self.neighbours is None:
            U = activation(mu, self.motor, self.variance, self.metric)
            idx = np.broadcast_to(np.arange(self.size), U.shape)
        else:
            z = mu if self.metric is None else mu * self.metric
            d, idx = self.tree.query(z, k=self.neighbours)
            U = softmax_logits(-(d * d) / (2.0 * self.variance))
        mean = np.einsum("kj,kjn->kn", U, self.motor[idx])
        return PopulationCode(idx, U, mean)

    def _code_one(self, mu: np.ndarray) -> PopulationCode:
        key = mu.tobytes()
        last = self._last
        if last is not None and last[0] == key:
            return last[1]
        if self.neighbours is None:
            U = activation(mu, self.motor, self.variance, self.metric)
            idx = np.arange(self.size)
            P = self.motor[idx]
            mbar = U @ P
        else:
            from . import kernels

            idx, d2 = self.nearest_one(mu if self.metric is None else mu * self.metric)
            U, mbar = kernels.population_code(idx, d2, self.motor, self.variance)
            P = None
        code = PopulationCode(idx[None], U[None], mbar[None])
        self._last = (key, code, P)
        return code

    @property
    def lateral_graph(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The lateral connections (file array ``lateral``) as a CSR adjacency (indptr (M + 1,),
        indices (2E,)), int64; None when the map has none."""
        if self._graph is None and "lateral" in self.extra:
            self._graph = _adjacency(np.asarray(self.extra["lateral"], np.int64).reshape(-1, 2),
                                     self.size)
        return self._graph

    def reset_activation(self) -> None:
        """Forget the last posture's bubble and caches (the next single-posture code starts
        with a KD-tree query): a plan then does not depend on what was planned before."""
        self._walk = self._warm = self._last = None

    @property
    def walk_graph(self) -> tuple[np.ndarray, ...] | None:
        """The lateral connections laid out for the walk: (order (M,) walk position -> element,
        rank (M,) element -> walk position, scaled (M, N) the weighted prototypes in walk
        order, indptr, indices the CSR adjacency over walk positions), all contiguous; None
        without lateral connections. Walk order is the KD-tree's leaf order, so elements near
        on the field are near in memory (a walk step then reads a few cache lines, not a
        scattered row per element).

        An element with fewer than ``WALK_MIN_DEGREE`` lateral connections (one that seldom
        or never won with another during training: an isolated element no walk could reach)
        is also linked, both ways, to its ``WALK_MIN_DEGREE`` nearest prototypes; the map's
        ``lateral`` array (the navigation graph) is unchanged."""
        if self._walk_graph is None and self.lateral_graph is not None:
            order = np.asarray(self.tree.indices, np.int64)
            rank = np.empty_like(order)
            rank[order] = np.arange(len(order))
            edges = np.asarray(self.extra["lateral"], np.int64).reshape(-1, 2)
            few = np.flatnonzero(np.diff(self.lateral_graph[0]) < WALK_MIN_DEGREE)
            if few.size and self.size > WALK_MIN_DEGREE:
                _, near = self.tree.query(self.scaled[few], k=WALK_MIN_DEGREE + 1)
                a, b = np.repeat(few, WALK_MIN_DEGREE + 1), near.ravel()
                # pairs as keys lo * M + hi: the new ones, once each
                key = np.unique(np.minimum(a, b)[a != b] * self.size + np.maximum(a, b)[a != b])
                is_few = np.zeros(self.size, bool)
                is_few[few] = True
                e = edges[is_few[edges[:, 0]] | is_few[edges[:, 1]]]  # the ones they have
                key = np.setdiff1d(key, np.minimum(e[:, 0], e[:, 1]) * self.size
                                   + np.maximum(e[:, 0], e[:, 1]))
                links = np.stack([key // self.size, key % self.size], 1)
                edges = np.concatenate([edges, links])  # the lateral ones first, as before
            indptr, indices = _adjacency(rank[edges], self.size)
            self._walk_graph = (order, rank, np.ascontiguousarray(self.scaled[order]), indptr,
                                indices)
        return self._walk_graph

    def walk_seeds(self, z: np.ndarray) -> np.ndarray | None:
        """The previous bubble's active elements (k,) when the walk may start from them at z
        (weighted coordinates): activation ``walk``, lateral connections present, and z within
        the bubble's radius of its point; else None (the KD-tree is the fallback)."""
        walk = self._walk
        if self.activation != "walk" or walk is None or self.lateral_graph is None:
            return None
        z0, active, radius = walk
        return active if math.dist(z, z0) <= radius else None

    def walk_marks(self) -> np.ndarray:
        """(M,) int64 scratch of the walk (visited stamps)."""
        if self._mark is None:
            self._mark, self._stamp = np.full(self.size, -1, np.int64), 0
        return self._mark

    def next_stamp(self) -> int:
        """A fresh stamp for one walk over :meth:`walk_marks`."""
        if self._stamp >= 2**62 or self._mark is None:
            self.walk_marks().fill(-1)
            self._stamp = 0
        self._stamp += 1
        return self._stamp

    def reserve_stamps(self, n: int) -> int:
        """The first of ``n`` fresh consecutive stamps for walks over :meth:`walk_marks` (a
        compiled descent run takes one per step)."""
        if self._mark is None or self._stamp + n >= 2**62:
            self.walk_marks().fill(-1)
            self._stamp = 0
        first = self._stamp + 1
        self._stamp += n
        return first

    def walked(self, z: np.ndarray, active: np.ndarray, radius: float) -> None:
        """Record a walk's result: the new bubble (its point, active elements, radius)."""
        self.activation_stats["walk"] += 1
        self._walk = (np.array(z, float), np.array(active, np.int64), float(radius))

    def nearest_one(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices (k,) and squared distances (k,) of the k elements nearest to z (weighted
        coordinates): the walk from the last bubble when it may start (:meth:`walk_seeds`),
        else the warm-started KD-tree."""
        k = self.neighbours
        seeds = self.walk_seeds(z)
        if seeds is not None:
            from . import kernels

            order, rank, scaled, indptr, indices = self.walk_graph
            idx, d2, _ = kernels.walk_nearest(z, scaled, indptr, indices, rank[seeds], k,
                                              WALK_FACTOR * k, self.walk_marks(),
                                              self.next_stamp())
            if len(idx) == k:
                idx = order[idx]
                self.walked(z, idx, math.sqrt(d2[-1]))
                return idx, d2
        self.activation_stats["tree"] += 1
        idx, d2 = self.nearest_tree(z)
        self._walk = (z.copy(), idx, math.sqrt(d2[-1]))
        return idx, d2

    def nearest_tree(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest elements of z from the warm-started KD-tree (exact): indices (k,)
        int64 and squared distances (k,), ascending (ties by index), whatever was asked
        before."""
        idx, d2 = self._tree_nearest(z)
        order = np.lexsort((idx, d2))  # canonical: by distance, ties by index
        return np.asarray(idx[order], np.int64), d2[order]

    def nearest_exact(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest elements of z (N,) (weighted coordinates) from a fresh KD-tree query:
        indices (k,) and squared distances (k,), ascending (the reference for the walk)."""
        d, i = self.tree.query(z, k=self.neighbours or self.size)
        return np.atleast_1d(i), np.atleast_1d(d) ** 2

    def _tree_nearest(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = self.neighbours
        warm = self._warm
        if warm is not None:
            z0, cand, cz, radius = warm
            diff = cz - z
            d2 = np.einsum("ij,ij->i", diff, diff)
            sel = np.argpartition(d2, k - 1)[:k]
            d2k = d2[sel]
            if math.sqrt(d2k.max()) + math.dist(z, z0) <= radius:
                return cand[sel], d2k
        C = WARM_FACTOR * k
        if C >= self.size:
            cand, radius = np.arange(self.size), math.inf
        else:
            d, i = self.tree.query(z, k=C + 1)
            cand, radius = i[:C], float(d[C])
        cz = self.scaled[cand]
        self._warm = (z.copy(), cand, cz, radius)
        diff = cz - z
        d2 = np.einsum("ij,ij->i", diff, diff)
        sel = np.argpartition(d2, k - 1)[:k]
        return cand[sel], d2[sel]

    # ------------------------------------------------------------------ forward model
    def forward(self, mu: np.ndarray, code: PopulationCode | None = None) -> np.ndarray:
        """The map's forward model: eq. 3 (or its first-order form). mu (K, N) -> (K, S)."""
        mu = np.asarray(mu, float)
        one = mu.ndim == 1
        mu2 = np.atleast_2d(mu)
        code = code or self.population_code(mu2)
        idx, U = code.index, code.weights
        if self.jacobian is None:
            beta = np.einsum("kj,kjs->ks", U, self.sensory[idx])
        else:
            d = mu2[:, None, :] - self.motor[idx]  # (K, k, N)
            local = self.sensory[idx] + np.einsum("kjsn,kjn->kjs", self.jacobian[idx], d)
            beta = np.einsum("kj,kjs->ks", U, local)
        return beta[0] if one else beta

    def forward_jacobian(
        self, mu: np.ndarray, code: PopulationCode | None = None, compiled: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """The map's forward model and its exact derivative at one posture mu (N,).

        Returns beta_hat (S,) and d beta_hat / d mu (S, N), using dU_i/dmu = U_i w^2 (mu_i -
        mu_bar) / sigma^2 (eq. 7, first form) and, for first-order maps, the elements'
        Jacobians (through the cached affine models). ``compiled``: the numba kernel
        (:func:`cortical.kernels.forward_jacobian`); False: the numpy products (the
        reference; both agree to rounding).
        """
        mu = np.asarray(mu, float)
        code = code or self.population_code(mu)
        idx, U, mbar = code.index[0], code.weights[0], code.mean_motor[0]
        S, N = self.sensory.shape[1], mu.size
        if self._gscale is None:
            self._gscale = self.metric_sq / self.variance
        if compiled:
            from . import kernels

            A = self.affine if self.jacobian is not None else _EMPTY2
            return kernels.forward_jacobian(mu, np.asarray(idx, np.int64), U, mbar, self.motor,
                                            A, self.sensory, self.jacobian is not None,
                                            self._gscale)
        P = self.motor[idx] - mbar
        if self.jacobian is None:
            local = self.sensory[idx]
            return U @ local, ((local.T * U) @ P) * self._gscale
        A = self.affine[idx]  # (k, (N + 1) S): the A_i^T
        x = np.concatenate((_ONE, mu))
        local = np.einsum("kws,w->ks", A.reshape(len(idx), N + 1, S), x)
        UA = (U @ A).reshape(N + 1, S).T  # (S, N + 1)
        return UA @ x, UA[:, 1:] + ((local.T * U) @ P) * self._gscale

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path, extra: dict[str, np.ndarray] | None = None) -> Path:
        """Write the map file (``.npz``) atomically: :func:`cortical.mapformat.save`."""
        return mapformat.save(self, path, extra=extra)

    @classmethod
    def load(cls, path: str | Path, robot=None) -> CorticalMap:
        """Read a map file; with ``robot``, check that it was trained for that robot
        (:func:`cortical.mapformat.read`).

        Raises MapError for a missing, truncated or malformed file, and MapMismatchError
        (naming the differing fingerprint entries) for a map of another robot.
        """
        return mapformat.read(path, cls, robot)

    def check_robot(self, robot, file=None) -> None:
        """Raise MapMismatchError unless the map's fingerprint equals ``robot.fingerprint``
        (:func:`cortical.mapformat.check_robot`)."""
        mapformat.check_robot(self, robot, file=file)


def _adjacency(edges: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges (E, 2) int64 over ``size`` nodes as a CSR adjacency (indptr
    (size + 1,), indices (2E,)), int64, each node's neighbours in edge order."""
    src = np.concatenate([edges[:, 0], edges[:, 1]])
    dst = np.concatenate([edges[:, 1], edges[:, 0]])
    # numpy's stable sort of 16-bit keys is a radix sort (3x faster on 20,000 elements)
    order = np.argsort(src.astype(np.uint16) if size <= 1 << 16 else src, kind="stable")
    indptr = np.zeros(size + 1, np.int64)
    np.cumsum(np.bincount(src, minlength=size), out=indptr[1:])
    return indptr, np.ascontiguousarray(dst[order])
