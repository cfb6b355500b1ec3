"""The cortical map: a self-organized forward model (section 3 of the paper).

A map is a neural field of M processing elements. Element i has a motor prototype
``motor[i]`` (mu_i, (N,) [rad]) and a sensory prototype ``sensory[i]`` (beta_i, (S,)); a
first-order map also gives each element a local Jacobian ``jacobian[i]`` ((S, N)).

Equations, as pure functions on arrays:
    eq. 1  :func:`activation`        U_i(mu) = G(|mu - mu_i|) / sum_j G(|mu - mu_j|)
    eq. 2  :func:`learning_step`     d mu_i = eta (mu_k - mu_i) U_i,  d beta_i = eta (beta_k - beta_i) U_i
    eq. 3  :func:`reconstruct`       beta(mu) ~ sum_i beta_i U_i(mu)
           :func:`reconstruct_first_order`  beta(mu) ~ sum_i (beta_i + J_i (mu - mu_i)) U_i(mu)

The Gaussians have variance ``variance`` (sigma^2 [rad^2]). For large maps the activation is
restricted to the k nearest elements (a KD-tree over the motor prototypes); the population
code then has k non-zero entries per posture. Logits are shifted by their maximum and clipped
at -80 so exp never produces denormal numbers (which slow float math several times).
"""

from __future__ import annotations

import json
import math
import time
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from .errors import MapError, MapMismatchError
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
    "LOGIT_FLOOR",
]

LOGIT_FLOOR = -80.0  # exp(-80) ~ 1.8e-35: far above the denormal range of float64 and float32
FORMAT_VERSION = 1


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


def activation(mu: np.ndarray, prototypes: np.ndarray, variance: float) -> np.ndarray:
    """Eq. 1, the population code over all elements.

    Args:
        mu: (K, N) or (N,) postures [rad].
        prototypes: (M, N) motor prototypes mu_i [rad].
        variance: sigma^2 of the Gaussians [rad^2].
    Returns:
        U: (K, M) or (M,), rows sum to one.
    """
    mu = np.asarray(mu, float)
    one = mu.ndim == 1
    U = softmax_logits(-_sq_dist(mu.reshape(1, -1) if one else mu, prototypes) / (2.0 * variance))
    return U[0] if one else U


# ---------------------------------------------------------------------------- eq. 2
def learning_step(
    mu_k: np.ndarray,
    beta_k: np.ndarray,
    motor: np.ndarray,
    sensory: np.ndarray,
    rate: float,
    variance: float,
) -> None:
    """Eq. 2 for one training pair (mu_k (N,), beta_k (S,)), in place on motor (M, N) and
    sensory (M, S): d mu_i = eta (mu_k - mu_i) U_i(mu_k), d beta_i = eta (beta_k - beta_i) U_i."""
    d = mu_k - motor
    U = softmax_logits(-(d * d).sum(-1) / (2.0 * variance))
    motor += rate * U[:, None] * d
    sensory += rate * U[:, None] * (beta_k - sensory)


def _batch_step(
    mu_b: np.ndarray, beta_b: np.ndarray, motor: np.ndarray, sensory: np.ndarray,
    rate: float, variance: float, neighbours: int | None,
) -> None:
    """Eq. 2 for a mini-batch (B postures), in place.

    Each element i gathers total activation W_i = sum_b U_i(mu_b) and the activation-weighted
    means of the batch's mu_b and beta_b, then moves towards them by 1 - (1 - eta)^W_i: the
    exact result of W_i sequential updates towards one point, so the step never overshoots.
    With ``neighbours`` each posture activates only its k nearest elements (KD-tree).
    """
    M = len(motor)
    if neighbours is None or neighbours >= M:
        U = softmax_logits(-_sq_dist(mu_b, motor) / (2.0 * variance))  # (B, M)
        W = U.sum(0)
        s_mu = U.T @ mu_b
        s_beta = U.T @ beta_b
    else:
        d2, idx = cKDTree(motor).query(mu_b, k=neighbours)
        U = softmax_logits(-d2 / (2.0 * variance))  # (B, k)
        W = np.bincount(idx.ravel(), weights=U.ravel(), minlength=M)
        flat = idx.ravel()
        wu = U.ravel()[:, None]
        s_mu = np.zeros_like(motor)
        np.add.at(s_mu, flat, wu * np.repeat(mu_b, neighbours, axis=0))
        s_beta = np.zeros_like(sensory)
        np.add.at(s_beta, flat, wu * np.repeat(beta_b, neighbours, axis=0))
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
    """A trained map: prototypes, variance, optional Jacobians, and its metadata.

    Attributes:
        motor: (M, N) motor prototypes mu_i [rad].
        sensory: (M, S) sensory prototypes beta_i (hand position first [m]).
        variance: sigma^2 [rad^2] used by the activation.
        jacobian: (M, S, N) local Jacobians for a first-order map, else None.
        meta: dict, the map file's ``meta`` (fingerprint, names, settings, seed, ...).
        neighbours: k of the k-nearest activation, or None for the full softmax.
    """

    def __init__(self, motor, sensory, variance, jacobian=None, meta=None, neighbours=None):
        self.motor = np.ascontiguousarray(motor, dtype=float)
        self.sensory = np.ascontiguousarray(sensory, dtype=float)
        self.variance = float(variance)
        self.jacobian = None if jacobian is None else np.ascontiguousarray(jacobian, dtype=float)
        self.meta = dict(meta or {})
        if neighbours is None:
            neighbours = self.meta.get("neighbours")
        self.neighbours = None if neighbours is None or neighbours >= len(self.motor) else int(neighbours)
        self._tree = None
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

    @property
    def size(self) -> int:
        """M, the number of processing elements."""
        return self.motor.shape[0]

    @property
    def first_order(self) -> bool:
        return self.jacobian is not None

    @property
    def tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.motor)
        return self._tree

    def population_code(self, mu: np.ndarray) -> PopulationCode:
        """Eq. 1 at postures mu (K, N) (or (N,), giving K = 1)."""
        mu = np.atleast_2d(np.asarray(mu, float))
        if self.neighbours is None:
            U = activation(mu, self.motor, self.variance)
            idx = np.broadcast_to(np.arange(self.size), U.shape)
        else:
            d, idx = self.tree.query(mu, k=self.neighbours)
            U = softmax_logits(-(d * d) / (2.0 * self.variance))
        mean = np.einsum("kj,kjn->kn", U, self.motor[idx])
        return PopulationCode(idx, U, mean)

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

        Returns beta_hat (S,) and d beta_hat / d mu (S, N), using dU_i/dmu = U_i (mu_i - mu_bar)
        / sigma^2 (eq. 7, first form) and, for first-order maps, the elements' Jacobians.
        """
        mu = np.asarray(mu, float)
        code = code or self.population_code(mu)
        idx, U, mbar = code.index[0], code.weights[0], code.mean_motor[0]
        P = self.motor[idx]  # (k, N)
        if self.jacobian is None:
            local = self.sensory[idx]
            J = np.zeros((self.sensory.shape[1], mu.size))
        else:
            Ji = self.jacobian[idx]
            local = self.sensory[idx] + np.einsum("jsn,jn->js", Ji, mu - P)
            J = np.einsum("j,jsn->sn", U, Ji)
        beta = U @ local
        dU = (U[:, None] * (P - mbar)) / self.variance  # (k, N)
        J = J + local.T @ dU
        return beta, J

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write the map file (``.npz``) atomically: a temporary file, then a rename."""
        path = Path(path)
        arrays = {
            "motor": self.motor,
            "sensory": self.sensory,
            "variance": np.array(self.variance),
            "meta": np.array(json.dumps(self.meta, sort_keys=True)),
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
            with np.load(path, allow_pickle=False) as z:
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
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
            raise MapError(f"damaged map file ({type(exc).__name__}: {exc})", file=path) from None
        if variance.shape != ():
            raise MapError(f"array 'variance' must be a scalar, got shape {variance.shape}",
                           file=path)
        try:
            meta = json.loads(meta_text)
        except json.JSONDecodeError:
            raise MapError("array 'meta' is not valid JSON", file=path) from None
        try:
            cmap = cls(motor, sensory, float(variance), jacobian, meta)
        except MapError as exc:
            exc.file = str(path)
            raise MapError(exc.message, file=path) from None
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


# ---------------------------------------------------------------------------- training
def train(
    robot,
    settings: MapSettings | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
) -> CorticalMap:
    """Learn a map of ``robot`` by self-supervised soft competitive learning (eq. 2).

    Pseudo-random postures are drawn uniformly in the robot's joint box with
    ``numpy.random.default_rng(settings.seed)``; Pinocchio's forward kinematics gives their
    observables. The training set is presented ``epochs`` times (shuffled each time) while the
    learning rate and the variance anneal from their start to their end value. With
    ``batch > 1`` the mini-batch form of eq. 2 is used (see ``_batch_step``); with
    ``order = 1`` each element also gets the body's Jacobian and observables at its final
    prototype (taken from Pinocchio).

    Args:
        robot: a :class:`cortical.robot.Robot`.
        settings: training settings (default: the robot file's ``map:`` block).
        progress: called as progress(done, total) with presentations done so far.
    """
    s = settings or robot.map_settings
    rng = np.random.default_rng(s.seed)
    t0 = time.perf_counter()
    mu_train = robot.sample(s.postures, rng)
    beta_train = robot.observe(mu_train)
    if s.init == "postures":
        pick = rng.choice(s.postures, size=s.elements, replace=s.elements > s.postures)
        motor = mu_train[pick].copy()
    else:
        motor = robot.sample(s.elements, rng)
    sensory = np.repeat(beta_train.mean(0, keepdims=True), s.elements, axis=0)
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
                              variances[step])
            else:
                _batch_step(mu_train[sel], beta_train[sel], motor, sensory, rates[step],
                            variances[step], s.neighbours)
            step += 1
            done += len(sel)
            if progress is not None and (step % 200 == 0 or done == total):
                progress(done, total)
    jacobian = None
    if s.order == 1:
        jacobian = np.empty((s.elements, robot.ns, robot.nq))
        for i, m in enumerate(motor):
            sensory[i], jacobian[i] = robot.observe_jacobian(m)
    meta = {
        "format": FORMAT_VERSION,
        "robot": robot.name,
        "fingerprint": robot.fingerprint,
        "joint_names": list(robot.joint_names),
        "sensor_names": list(robot.sensor_names),
        "range": {"lower": robot.lower.tolist(), "upper": robot.upper.tolist()},
        "settings": s.model_dump(mode="json"),
        "seed": s.seed,
        "order": s.order,
        "neighbours": s.neighbours,
        "train_seconds": round(time.perf_counter() - t0, 3),
    }
    return CorticalMap(motor, sensory, variances[-1], jacobian, meta)


def evaluate(cmap: CorticalMap, robot, count: int = 2000, seed: int = 1) -> dict:
    """Held-out accuracy of the map's hand position against exact forward kinematics.

    Postures are drawn uniformly in the map's joint box with ``default_rng(seed)``.
    Returns a dict of mean/median/p95/max hand errors [m], the same in % of the robot's
    reach, and the postures, exact and estimated hand positions (for plots).
    """
    rng = np.random.default_rng(seed)
    lo = np.asarray(cmap.meta.get("range", {}).get("lower", robot.lower))
    hi = np.asarray(cmap.meta.get("range", {}).get("upper", robot.upper))
    mu = rng.uniform(lo, hi, size=(count, robot.nq))
    exact = robot.hand_position(mu)
    est = np.concatenate([cmap.forward(mu[i: i + 4096])[:, :3] for i in range(0, count, 4096)])
    err = np.linalg.norm(exact - est, axis=1)
    reach = robot.reach
    stats = {
        "mean": float(err.mean()),
        "median": float(np.median(err)),
        "p95": float(np.percentile(err, 95)),
        "max": float(err.max()),
    }
    return {
        **stats,
        **{f"{k}_pct": 100.0 * v / reach for k, v in stats.items()},
        "reach": reach,
        "count": count,
        "seed": seed,
        "postures": mu,
        "exact": exact,
        "estimate": est,
    }
