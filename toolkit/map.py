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
gets w_j = 0 (see :func:`sensitivity_metric`); w = 1 everywhere is the paper's norm. For large
maps the activation is restricted to the k nearest elements (a KD-tree over the weighted motor
prototypes); the population code then has k non-zero entries per posture. Logits are shifted
by their maximum and clipped at -80 so exp never produces denormal numbers (which slow float
math several times).

Training (:func:`train`) places the motor prototypes by eq. 2 (one posture at a time, or in
mini-batches with k-nearest updates) and then, as variants recorded in the map's ``meta``:
takes the sensory values and Jacobians from the body at the final prototypes (``fit="taylor"``,
first-order maps), fits the sensory values by least squares on fresh postures
(``fit="lstsq"``), adds elements where the held-out error is largest (``refine``), chooses the
variance on held-out postures (``select_variance``), and restricts the postures to a region
(a joint box, or the postures that put the hand in a workspace box: ``workspace``).
"""

from __future__ import annotations

import json
import math
import time
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from .errors import MapError, MapMismatchError, SpecError, UnknownKeyError
from .files import atomic_output
from .spec import MapSettings

__all__ = [
    "PopulationCode",
    "CorticalMap",
    "activation",
    "softmax_logits",
    "learning_step",
    "reconstruct",
    "reconstruct_first_order",
    "schedule",
    "train",
    "evaluate",
    "accuracy_summary",
    "sensitivity_metric",
    "sample_region",
    "fit_offsets",
    "task_region",
    "TRAIN_OPTIONS",
    "METRICS",
    "FITS",
    "LOGIT_FLOOR",
]

LOGIT_FLOOR = -80.0  # exp(-80) ~ 1.8e-35: far above the denormal range of float64 and float32
FORMAT_VERSION = 1
WARM_FACTOR = 4  # the K = 1 query keeps the WARM_FACTOR * k nearest elements as candidates
ROTATION_LENGTH = 0.1  # [m] per rad: weight of the hand rotation in the "pose" metric
METRICS = ("none", "position", "pose")
_ONE = np.ones(1)
FITS = ("average", "taylor", "lstsq")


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


def _batch_step(
    mu_b: np.ndarray, beta_b: np.ndarray, motor: np.ndarray, sensory: np.ndarray,
    rate: float, variance: float, neighbours: int | None, metric: np.ndarray | None = None,
) -> None:
    """Eq. 2 for a mini-batch (B postures), in place.

    Each element i gathers total activation W_i = sum_b U_i(mu_b) and the activation-weighted
    means of the batch's mu_b and beta_b, then moves towards them by 1 - (1 - eta)^W_i: the
    exact result of W_i sequential updates towards one point, so the step never overshoots.
    With ``neighbours`` each posture activates only its k nearest elements (a KD-tree over
    the prototypes, rebuilt for every batch; the sums are sparse products).
    """
    M = len(motor)
    scaled = motor if metric is None else motor * metric
    zb = mu_b if metric is None else mu_b * metric
    if neighbours is None or neighbours >= M:
        U = softmax_logits(-_sq_dist(zb, scaled) / (2.0 * variance))  # (B, M)
        W = U.sum(0)
        s_mu = U.T @ mu_b
        s_beta = U.T @ beta_b
    else:
        tree = cKDTree(scaled, balanced_tree=False, compact_nodes=False)
        d, idx = tree.query(zb, k=neighbours)
        U = softmax_logits(-(d * d) / (2.0 * variance))  # (B, k)
        B = len(mu_b)
        At = sp.csr_matrix((U.ravel(), idx.ravel(), np.arange(0, B * neighbours + 1, neighbours)),
                           shape=(B, M)).T.tocsr()
        W = np.asarray(At.sum(1)).ravel()
        s_mu = At @ mu_b
        s_beta = At @ beta_b
    active = W > 1e-12
    a = 1.0 - (1.0 - rate) ** W[active]
    motor[active] += a[:, None] * (s_mu[active] / W[active, None] - motor[active])
    sensory[active] += a[:, None] * (s_beta[active] / W[active, None] - sensory[active])


def schedule(start: float, end: float, steps: int, kind: str = "geometric") -> np.ndarray:
    """Annealing from ``start`` to ``end`` over ``steps`` steps (inclusive), (steps,)."""
    if steps == 1:
        return np.array([start], float)
    s = np.linspace(0.0, 1.0, steps)
    if kind == "geometric":
        return start * (end / start) ** s
    return start + (end - start) * s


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
    """

    def __init__(self, motor, sensory, variance, jacobian=None, meta=None, neighbours=None,
                 metric=None):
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
        self._tree = None
        self._scaled = None
        self._affine = None
        self._warm = None
        self._last = None
        self._gscale = None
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
        """(M, S * (N + 1)) each element's affine model [beta_i - J_i mu_i | J_i], row-major,
        so that beta_i + J_i (mu - mu_i) = A_i @ [1, mu] (first-order maps)."""
        if self._affine is None:
            if self.jacobian is None:
                raise MapError("the map is not first-order (it has no Jacobians)")
            M, S, N = self.jacobian.shape
            c0 = self.sensory - np.einsum("msn,mn->ms", self.jacobian, self.motor)
            self._affine = np.ascontiguousarray(
                np.concatenate([c0[:, :, None], self.jacobian], axis=2).reshape(M, S * (N + 1)))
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

        For one posture the k nearest elements come from a warm-started search: the last
        tree query kept the WARM_FACTOR * k nearest elements of its point z0 and the distance
        R of the next one; at a new point z (|z - z0| = delta) the k nearest candidates are
        provably the k nearest elements when their largest distance is at most R - delta.
        Otherwise the tree is queried again. The result is exact either way; a descent that
        moves the posture smoothly re-queries only every few steps. The code of the last
        posture is kept, so asking twice for the same posture costs nothing.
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
        else:
            idx, d2 = self._nearest_one(mu if self.metric is None else mu * self.metric)
            U = np.exp(np.maximum((d2.min() - d2) * (0.5 / self.variance), LOGIT_FLOOR))
            U /= U.sum()
        P = self.motor[idx]
        code = PopulationCode(idx[None], U[None], (U @ P)[None])
        self._last = (key, code, P)
        return code

    def _nearest_one(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices (k,) and squared distances (k,) of the k elements nearest to z (weighted)."""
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
        self, mu: np.ndarray, code: PopulationCode | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The map's forward model and its exact derivative at one posture mu (N,).

        Returns beta_hat (S,) and d beta_hat / d mu (S, N), using dU_i/dmu = U_i w^2 (mu_i -
        mu_bar) / sigma^2 (eq. 7, first form) and, for first-order maps, the elements'
        Jacobians (through the cached affine models, one gather and two products).
        """
        mu = np.asarray(mu, float)
        code = code or self.population_code(mu)
        idx, U, mbar = code.index[0], code.weights[0], code.mean_motor[0]
        S, N = self.sensory.shape[1], mu.size
        if self._gscale is None:
            self._gscale = self.metric_sq / self.variance
        last = self._last
        P = (last[2] if last is not None and last[1] is code else self.motor[idx]) - mbar
        if self.jacobian is None:
            local = self.sensory[idx]
            return U @ local, ((local.T * U) @ P) * self._gscale
        A = self.affine[idx]  # (k, S (N + 1))
        x = np.concatenate((_ONE, mu))
        local = (A.reshape(-1, N + 1) @ x).reshape(len(idx), S)
        UA = (U @ A).reshape(S, N + 1)
        return UA @ x, UA[:, 1:] + ((local.T * U) @ P) * self._gscale

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write the map file (``.npz``) atomically: a temporary file, then a rename."""
        path = Path(path)
        meta = dict(self.meta)
        if self.metric is not None:
            meta["metric"] = self.metric.tolist()
        if self.neighbours is not None:
            meta["neighbours"] = self.neighbours
        arrays = {
            "motor": self.motor,
            "sensory": self.sensory,
            "variance": np.array(self.variance),
            "meta": np.array(json.dumps(meta, sort_keys=True)),
        }
        if self.jacobian is not None:
            arrays["jacobian"] = self.jacobian
        with atomic_output(path) as f:
            np.savez(f, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path, robot=None) -> CorticalMap:
        """Read a map file; with ``robot``, check that it was trained for that robot.

        Raises MapError for a missing, truncated or malformed file, and MapMismatchError
        (naming the differing fingerprint entries) for a map of another robot.
        """
        path = Path(path)
        if not path.is_file():
            raise MapError("map file not found", file=path)
        try:
            loaded = np.load(path, allow_pickle=False)
            if not isinstance(loaded, np.lib.npyio.NpzFile):
                raise MapError("not a map file (an .npy array, expected an .npz archive of "
                               "arrays)", file=path)
            with loaded as z:
                names = set(z.files)
                missing = {"motor", "sensory", "variance", "meta"} - names
                if missing:
                    raise MapError(f"map file lacks arrays {sorted(missing)}", file=path)
                motor, sensory = z["motor"], z["sensory"]
                variance = z["variance"]
                jacobian = z["jacobian"] if "jacobian" in names else None
                meta_text = str(z["meta"])
        except MapError:
            raise
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, NotImplementedError,
                zlib.error) as exc:
            raise MapError(f"damaged map file ({type(exc).__name__}: {exc})", file=path) from None
        if variance.shape != ():
            raise MapError(f"array 'variance' must be a scalar, got shape {variance.shape}",
                           file=path)
        try:
            meta = json.loads(meta_text)
        except json.JSONDecodeError:
            raise MapError("array 'meta' is not valid JSON", file=path) from None
        if not isinstance(meta, dict):
            raise MapError("array 'meta' must hold a JSON object", file=path)
        for name, arr in (("motor", motor), ("sensory", sensory), ("variance", variance),
                          ("jacobian", jacobian)):
            if arr is not None and arr.dtype.kind not in "fiu":
                raise MapError(f"array '{name}' must hold real numbers, got dtype {arr.dtype}",
                               file=path)
        _check_meta(meta, motor.shape[1] if motor.ndim == 2 else None, path)
        try:
            cmap = cls(motor, sensory, float(variance), jacobian, meta)
        except MapError as exc:
            raise MapError(exc.message, file=path) from None
        except (TypeError, ValueError) as exc:
            raise MapError(f"malformed map file ({exc})", file=path) from None
        names_j = meta.get("joint_names")
        if names_j is not None and len(names_j) != cmap.motor.shape[1]:
            raise MapError(f"meta lists {len(names_j)} joints but 'motor' has "
                           f"{cmap.motor.shape[1]} columns", file=path)
        if robot is not None:
            cmap.check_robot(robot, file=path)
        return cmap

    def check_robot(self, robot, file=None) -> None:
        """Raise MapMismatchError unless the map's fingerprint equals ``robot.fingerprint``."""
        mine = self.meta.get("fingerprint", {})
        theirs = robot.fingerprint
        diff = {k: (mine.get(k), theirs[k]) for k in theirs if mine.get(k) != theirs[k]}
        if diff:
            raise MapMismatchError(diff, file=file)
        if self.motor.shape[1] != robot.nq or self.sensory.shape[1] != robot.ns:
            raise MapError(f"map arrays are for {self.motor.shape[1]} joints and "
                           f"{self.sensory.shape[1]} sensors; robot has {robot.nq} and {robot.ns}",
                           file=file)


def _check_meta(meta: dict, N: int | None, path) -> None:
    """Raise MapError unless the meta entries the toolkit reads have the right types."""
    def bad(key, expected):
        raise MapError(f"meta '{key}' must be {expected}, got {meta[key]!r:.60}", file=path)

    if "fingerprint" in meta and not isinstance(meta["fingerprint"], dict):
        bad("fingerprint", "a mapping")
    for key in ("joint_names", "sensor_names"):
        v = meta.get(key)
        if v is not None and not (isinstance(v, list) and all(isinstance(x, str) for x in v)):
            bad(key, "a list of names")
    rng = meta.get("range")
    if rng is not None:
        ok = isinstance(rng, dict) and all(
            isinstance(rng.get(k), list) and (N is None or len(rng[k]) == N)
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in rng[k])
            for k in ("lower", "upper"))
        if not ok:
            bad("range", f"{{lower: [{N} numbers], upper: [{N} numbers]}}")
    k = meta.get("neighbours")
    if k is not None and (not isinstance(k, int) or isinstance(k, bool) or k < 1):
        bad("neighbours", "a positive integer or null")
    w = meta.get("metric")
    if w is not None and not (isinstance(w, list) and all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in w)):
        bad("metric", "a list of numbers")
    region = meta.get("region")
    if region is not None and not isinstance(region, dict):
        bad("region", "a mapping")


# ---------------------------------------------------------------------------- helpers
def sensitivity_metric(robot, kind: str = "position", *, lower=None, upper=None,
                       count: int = 1000, seed: int = 0) -> np.ndarray:
    """Per-joint weights w (N,) of eq. 1's norm: how much each joint moves the sensed hand.

    w_j = RMS over ``count`` postures (uniform in the box, ``default_rng(seed)``) of |dx/dmu_j|
    [m/rad] for ``kind="position"``, or of sqrt(|dx/dmu_j|^2 + (0.1 m)^2 |omega_j|^2) for
    ``"pose"``. Weights below 1e-9 of the largest are set to exactly 0 (a joint that cannot
    move the hand position, like the Panda's last joint). Normalized so that the RMS of the
    non-zero weights is 1 (variances stay in rad^2 of a typical joint).
    """
    if kind not in ("position", "pose"):
        raise SpecError(f"expected one of {METRICS[1:]}", key="metric", got=kind)
    lo = robot.lower if lower is None else np.asarray(lower, float)
    hi = robot.upper if upper is None else np.asarray(upper, float)
    mu = np.random.default_rng(seed).uniform(lo, hi, size=(count, robot.nq))
    acc = np.zeros(robot.nq)
    for m in mu:
        _, J = robot.hand_jacobian(m)
        acc += (J[:3] ** 2).sum(0)
        if kind == "pose":
            acc += ROTATION_LENGTH**2 * (J[3:] ** 2).sum(0)
    w = np.sqrt(acc / count)
    w[w < 1e-9 * w.max()] = 0.0
    return w / math.sqrt(np.mean(w[w > 0] ** 2))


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


def fit_offsets(A: sp.csr_matrix, rhs: np.ndarray, *, damping: float = 1e-2,
                iterations: int = 100, tol: float = 1e-6,
                x0: np.ndarray | None = None) -> np.ndarray:
    """Least squares min |A x - rhs|^2 + damping^2 |x|^2 by CGLS (Jacobi-preconditioned).

    Args:
        A: (K, M) sparse population codes of K fit postures (rows sum to one).
        rhs: (K, S) what the elements' sensory values must explain.
        x0: (M, S) starting point (a previous, shorter solve), or None (zero).
    Returns:
        x: (M, S); columns of A that no posture activates get 0.
    """
    col = np.asarray(A.multiply(A).sum(0)).ravel()
    D = 1.0 / np.sqrt(col + damping**2)
    As = (A @ sp.diags(D)).tocsr()
    At = As.T.tocsr()
    lam2 = (damping * D) ** 2  # damping of x = D y, in y
    if x0 is None:
        y = np.zeros((A.shape[1], rhs.shape[1]))
        r = rhs.copy()
    else:
        y = x0 / D[:, None]
        r = rhs - As @ y
    s = At @ r - lam2[:, None] * y
    p = s.copy()
    gamma = (s * s).sum(0)
    g0 = gamma.copy()
    for _ in range(iterations):
        q = As @ p
        delta = (q * q).sum(0) + (lam2[:, None] * p * p).sum(0)
        alpha = gamma / np.maximum(delta, 1e-300)
        y += alpha * p
        r -= alpha * q
        s = At @ r - lam2[:, None] * y
        gnew = (s * s).sum(0)
        if np.all(gnew <= tol**2 * g0):
            break
        p = s + (gnew / np.maximum(gamma, 1e-300)) * p
        gamma = gnew
    return D[:, None] * y


# ---------------------------------------------------------------------------- training
TRAIN_OPTIONS: dict[str, tuple[object, str]] = {
    "metric": ("none", "per-joint weights of eq. 1's norm: 'none' (the paper's), 'position' "
               "(how much each joint moves the hand; 0 for joints that cannot), 'pose' "
               "(position and 0.1 m x rotation), or N numbers"),
    "fit": (None, "sensory values: 'average' (eq. 2's running averages), 'taylor' (the body's "
            "values, and Jacobians, at the final prototypes), 'lstsq' (the values that "
            "minimize the map's error on fresh postures, least squares); default 'taylor' "
            "for first-order maps, else 'average'"),
    "refine": (0.0, "fraction of the M elements placed last, at the fresh postures where the "
               "map of the others errs most (error-driven placement)"),
    "select_variance": (False, "choose sigma^2 by the held-out median hand error: True "
                        "(from the final variance, in factors of 2 while the error falls) or "
                        "a list of candidates [rad^2]"),
    "fit_postures": (None, "fresh postures for 'lstsq' and 'refine' (default 4 M)"),
    "holdout": (2000, "held-out postures for select_variance"),
    "iterations": (60, "CGLS iterations of the least-squares fit"),
    "workspace": (None, "hand box ((3,), (3,)) [m]: train only on postures that put the "
                  "hand inside (a regional map)"),
    "lower": (None, "(N,) joint box lower corner [rad] (default: the robot's range)"),
    "upper": (None, "(N,) joint box upper corner [rad]"),
}


def _options(settings, options: dict) -> dict:
    unknown = set(options) - set(TRAIN_OPTIONS)
    if unknown:
        name = sorted(unknown)[0]
        raise UnknownKeyError(name, TRAIN_OPTIONS)
    out = {}
    for name, (default, _) in TRAIN_OPTIONS.items():
        value = options.get(name, getattr(settings, name, default))
        out[name] = default if value is None and default is not None else value
    return out


def _resolve_metric(metric, robot, lo, hi) -> tuple[np.ndarray | None, str]:
    if metric is None or (isinstance(metric, str) and metric == "none"):
        return None, "none"
    if isinstance(metric, str):
        return sensitivity_metric(robot, metric, lower=lo, upper=hi), metric
    w = np.asarray(metric, float)
    if w.shape != (robot.nq,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
        raise SpecError(f"expected {robot.nq} finite non-negative weights, not all zero",
                        key="metric", got=list(np.ravel(w)))
    return w, "custom"


class _Codes(NamedTuple):
    """k-nearest codes of a set of postures against fixed prototypes (variance-free part)."""

    idx: np.ndarray  # (K, k)
    d2: np.ndarray  # (K, k) squared weighted distances
    lin: np.ndarray | None  # (K, k, C) J_i (mu - mu_i) on the fitted columns, first-order maps


def _codes(mu, motor, jacobian, metric, k, cols, tree=None) -> _Codes:
    z = mu if metric is None else mu * metric
    tree = tree or cKDTree(motor if metric is None else motor * metric)
    d, idx = tree.query(z, k=k)
    if k == 1:
        d, idx = d[:, None], idx[:, None]
    lin = None
    if jacobian is not None:
        lin = np.empty(idx.shape + (len(cols),))
        Jc = jacobian[:, cols, :]
        for a in range(0, len(mu), 8192):
            b = slice(a, a + 8192)
            lin[b] = np.einsum("kjcn,kjn->kjc", Jc[idx[b]], mu[b, None, :] - motor[idx[b]])
    return _Codes(idx, d * d, lin)


def _predict(codes: _Codes, U: np.ndarray, values: np.ndarray) -> np.ndarray:
    """sum_j U_j (values_j + lin_j), (K, C)."""
    local = values[codes.idx]
    if codes.lin is not None:
        local = local + codes.lin
    return np.einsum("kj,kjc->kc", U, local)


def train(
    robot,
    settings: MapSettings | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
    **options,
) -> CorticalMap:
    """Learn a map of ``robot`` by self-supervised soft competitive learning (eq. 2).

    Pseudo-random postures are drawn uniformly in the robot's joint box (or the region of
    ``options``) with ``numpy.random.default_rng(settings.seed)``; Pinocchio's forward
    kinematics gives their observables. The training set is presented ``epochs`` times
    (shuffled each time) while the learning rate and the variance anneal from their start to
    their end value. With ``batch > 1`` the mini-batch form of eq. 2 is used (see
    ``_batch_step``); with ``order = 1`` each element also gets the body's Jacobian at its
    final prototype (taken from Pinocchio).

    Options (keyword arguments, or MapSettings fields of the same names; see
    ``TRAIN_OPTIONS``): metric, fit, refine, select_variance, fit_postures, holdout,
    iterations, workspace, lower, upper. Every choice is recorded in ``meta["variant"]``.

    Args:
        robot: a :class:`cortical.robot.Robot`.
        settings: training settings (default: the robot file's ``map:`` block).
        progress: called as progress(done, total) with presentations done so far.
    """
    s = settings or robot.map_settings
    opt = _options(s, options)
    rng = np.random.default_rng(s.seed)
    t0 = time.perf_counter()
    lo = robot.lower if opt["lower"] is None else np.asarray(opt["lower"], float)
    hi = robot.upper if opt["upper"] is None else np.asarray(opt["upper"], float)
    if lo.shape != (robot.nq,) or hi.shape != (robot.nq,) or not np.all(lo < hi):
        raise SpecError(f"expected a joint box of {robot.nq} lower < upper values",
                        key="range", got=[lo.tolist(), hi.tolist()])
    lo, hi = np.maximum(lo, robot.limits_lower), np.minimum(hi, robot.limits_upper)
    workspace = opt["workspace"]
    if workspace is not None:
        workspace = [np.asarray(v, float).tolist() for v in workspace]
        if len(workspace) != 2 or any(len(v) != 3 for v in workspace) or not np.all(
                np.less(workspace[0], workspace[1])):
            raise SpecError("expected a hand box [[x, y, z], [x, y, z]] with lower < upper [m]",
                            key="workspace", got=workspace)
    fit = opt["fit"] or ("taylor" if s.order == 1 else "average")
    if fit not in FITS:
        raise SpecError(f"expected one of {FITS}", key="fit", got=fit)
    refine = float(opt["refine"])
    if not 0.0 <= refine < 1.0:
        raise SpecError("expected a fraction in [0, 1)", key="refine", got=refine)
    metric, metric_name = _resolve_metric(opt["metric"], robot, lo, hi)

    def draw(n):
        return sample_region(robot, n, rng, lo, hi, workspace)

    mu_train = draw(s.postures)
    beta_train = robot.observe(mu_train)
    M = s.elements
    M0 = M - int(round(refine * M))
    if s.init == "postures":
        pick = rng.choice(s.postures, size=M0, replace=M0 > s.postures)
        motor = mu_train[pick].copy()
    else:
        motor = draw(M0)
    sensory = np.repeat(beta_train.mean(0, keepdims=True), M0, axis=0)
    total = s.epochs * s.postures
    n_updates = math.ceil(s.postures / s.batch) * s.epochs
    rates = schedule(s.rate[0], s.rate[1], n_updates, s.schedule)
    variances = schedule(s.variance[0], s.variance[1], n_updates, s.schedule)
    step = 0
    done = 0
    for _ in range(s.epochs):
        order = rng.permutation(s.postures)
        for start in range(0, s.postures, s.batch):
            sel = order[start: start + s.batch]
            if s.batch == 1:
                k = sel[0]
                learning_step(mu_train[k], beta_train[k], motor, sensory, rates[step],
                              variances[step], metric)
            else:
                _batch_step(mu_train[sel], beta_train[sel], motor, sensory, rates[step],
                            variances[step], s.neighbours, metric)
            step += 1
            done += len(sel)
            if progress is not None and (step % 200 == 0 or done == total):
                progress(done, total)
    t_eq2 = time.perf_counter() - t0
    variance = float(variances[-1])
    k = M if s.neighbours is None else min(s.neighbours, M)
    order1 = s.order == 1
    cols = list(range(3)) if order1 else list(range(robot.ns))
    need_fresh = fit == "lstsq" or refine > 0 or opt["select_variance"]
    if need_fresh:
        n_fit = int(opt["fit_postures"] or 4 * M)
        mu_fit = draw(n_fit)
        beta_fit = robot.observe(mu_fit)
        mu_val = draw(int(opt["holdout"]))
        beta_val = robot.observe(mu_val)

    def body_values(P):
        if not order1:
            return robot.observe(P), None
        B = np.empty((len(P), robot.ns))
        J = np.empty((len(P), robot.ns, robot.nq))
        for i, m in enumerate(P):
            B[i], J[i] = robot.observe_jacobian(m)
        return B, J

    jacobian = None
    if fit != "average" or order1:
        body, jacobian = body_values(motor)
        if fit != "average":
            sensory = body
    variant = {"metric": metric_name, "fit": fit, "refine": refine, "placement": "eq2",
               "batch": s.batch, "neighbours": s.neighbours,
               "select_variance": bool(opt["select_variance"])}
    if need_fresh:
        variant.update(fit_postures=len(mu_fit), holdout=len(mu_val))
    if fit == "lstsq":
        variant.update(iterations=int(opt["iterations"]), fit_columns=cols)
    if refine > 0:
        # error-driven placement: the fresh postures where the map of M0 elements errs most
        ck = _codes(mu_fit, motor, jacobian, metric, min(k, 8, M0), cols)
        est = _predict(ck, softmax_logits(-ck.d2 / (2 * variance)), sensory[:, cols])
        err = np.linalg.norm(est[:, :3] - beta_fit[:, :3], axis=1)
        new = np.argsort(err)[::-1][: M - M0]
        motor = np.concatenate([motor, mu_fit[new]])
        b2, j2 = body_values(mu_fit[new])
        sensory = np.concatenate([sensory, b2 if fit != "average" else beta_fit[new]])
        if jacobian is not None:
            jacobian = np.concatenate([jacobian, j2])
        keep = np.ones(len(mu_fit), bool)
        keep[new] = False
        mu_fit, beta_fit = mu_fit[keep], beta_fit[keep]
        variant["placement"] = "eq2+error"
        variant["refine_threshold"] = float(err[new[-1]])
    sv = opt["select_variance"]
    candidates = [float(v) for v in sv] if sv and sv is not True else [variance]
    fitted = sensory
    if fit == "lstsq" or sv:
        tree = cKDTree(motor if metric is None else motor * metric)
        cv = _codes(mu_val, motor, jacobian, metric, k, cols, tree)
        cf = _codes(mu_fit, motor, jacobian, metric, k, cols, tree) if fit == "lstsq" else None
        scores = {}
        best = (math.inf, variance, sensory)

        n_iter = int(opt["iterations"])
        short = max(1, n_iter // 3)

        def score(v, iterations=short, x0=None):
            values = sensory
            if fit == "lstsq":
                U = softmax_logits(-cf.d2 / (2 * v))
                K = len(mu_fit)
                A = sp.csr_matrix((U.ravel(), cf.idx.ravel(), np.arange(0, K * k + 1, k)),
                                  shape=(K, len(motor)))
                base = sensory[:, cols]
                rhs = beta_fit[:, cols] - _predict(cf, U, base)
                values = sensory.copy()
                x0 = None if x0 is None else x0[:, cols] - base
                values[:, cols] = base + fit_offsets(A, rhs, iterations=iterations, x0=x0)
            Uv = softmax_logits(-cv.d2 / (2 * v))
            e = float(np.median(np.linalg.norm(
                _predict(cv, Uv, values[:, cols])[:, :3] - beta_val[:, :3], axis=1)))
            scores[f"{v:.6g}"] = e
            return e, v, values

        for v in candidates:
            best = min(best, score(v), key=lambda t: t[0])
        if sv is True:  # walk in factors of 2 from the final variance while the error falls
            for factor in (2.0, 0.5):
                v = best[1]
                while True:
                    v *= factor
                    trial = score(v)
                    if trial[0] >= best[0]:
                        break
                    best = trial
        if fit == "lstsq":  # the chosen variance's fit, to convergence
            best = score(best[1], n_iter - short, best[2])
        _, variance, fitted = best
        variant["heldout_median"] = scores
    sensory = fitted
    meta = {
        "format": FORMAT_VERSION,
        "robot": robot.name,
        "fingerprint": robot.fingerprint,
        "joint_names": list(robot.joint_names),
        "sensor_names": list(robot.sensor_names),
        "range": {"lower": lo.tolist(), "upper": hi.tolist()},
        "settings": s.model_dump(mode="json"),
        "seed": s.seed,
        "order": s.order,
        "neighbours": s.neighbours,
        "variant": variant,
        "eq2_seconds": round(t_eq2, 3),
        "train_seconds": round(time.perf_counter() - t0, 3),
    }
    if metric is not None:
        meta["metric"] = metric.tolist()
    if workspace is not None:
        meta["region"] = {"workspace": workspace}
    return CorticalMap(motor, sensory, variance, jacobian, meta, metric=metric)


ACCURACY_KEYS = ("mean", "median", "p95", "max", "reach", "count", "seed")


def accuracy_summary(evaluation: dict) -> dict:
    """The scalar part of :func:`evaluate`'s result, as recorded in a map's ``meta.accuracy``."""
    return {k: evaluation[k] for k in ACCURACY_KEYS}


def evaluate(cmap: CorticalMap, robot, count: int = 2000, seed: int = 1) -> dict:
    """Held-out accuracy of the map's hand position against exact forward kinematics.

    Postures are drawn uniformly in the map's region (its joint box, and its workspace box
    for a regional map) with ``default_rng(seed)``. Returns a dict of mean/median/p95/max hand
    errors [m], the same in % of the robot's reach, the median orientation error (Frobenius
    norm of the rotation-matrix residual, when the map senses orientation), and the postures,
    exact and estimated hand positions (for plots).
    """
    rng = np.random.default_rng(seed)
    lo = np.asarray(cmap.meta.get("range", {}).get("lower", robot.lower))
    hi = np.asarray(cmap.meta.get("range", {}).get("upper", robot.upper))
    workspace = cmap.meta.get("region", {}).get("workspace")
    mu = sample_region(robot, count, rng, lo, hi, workspace)
    beta = robot.observe(mu)
    exact = beta[:, :3]
    est_all = np.concatenate([cmap.forward(mu[i: i + 4096]) for i in range(0, count, 4096)])
    est = est_all[:, :3]
    err = np.linalg.norm(exact - est, axis=1)
    reach = robot.reach
    stats = {
        "mean": float(err.mean()),
        "median": float(np.median(err)),
        "p95": float(np.percentile(err, 95)),
        "max": float(err.max()),
    }
    out = {
        **stats,
        **{f"{k}_pct": 100.0 * v / reach for k, v in stats.items()},
        "reach": reach,
        "count": count,
        "seed": seed,
        "postures": mu,
        "exact": exact,
        "estimate": est,
    }
    if robot.has_orientation:
        sl = robot.sensor_slice("orientation")
        out["orientation_median"] = float(np.median(np.linalg.norm(
            est_all[:, sl] - beta[:, sl], axis=1)))
    return out


def task_region(robot, start, positions, *, margin: float = 0.1, half_width: float = 0.5,
                workspace: bool = True) -> dict:
    """Training options for a regional map of a task: the joint box start +- ``half_width``
    [rad] (within the limits) and, with ``workspace``, the hand box spanning the start hand
    position and the target ``positions`` (K, 3) [m], padded by ``margin`` [m].

    Returns keyword arguments for :func:`train` (``lower``, ``upper``, ``workspace``)."""
    q0 = np.asarray(start, float)
    lo = np.maximum(robot.limits_lower, q0 - half_width)
    hi = np.minimum(robot.limits_upper, q0 + half_width)
    out = {"lower": lo.tolist(), "upper": hi.tolist()}
    if workspace:
        pts = np.vstack([robot.hand_position(q0), np.atleast_2d(np.asarray(positions, float))])
        out["workspace"] = [(pts.min(0) - margin).tolist(), (pts.max(0) + margin).tolist()]
    return out
