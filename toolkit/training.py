"""Training a cortical map: self-supervised soft competitive learning (eq. 2 of the paper).

:func:`train` places the motor prototypes by eq. 2 (:func:`cortical.map.learning_step`, one
posture at a time, or in mini-batches with k-nearest updates, :func:`_batch_step`) while the
learning rate and the variance anneal (:func:`schedule`), and then, as variants recorded in
the map's ``meta``: takes the sensory values and Jacobians from the body at the final
prototypes (``fit="taylor"``, first-order maps), fits the sensory values by least squares on
fresh postures (``fit="lstsq"``, :func:`fit_offsets`), adds elements where the held-out error
is largest (``refine``), chooses the variance on held-out postures (``select_variance``), and
restricts the postures to a region (a joint box, or the postures that put the hand in a
workspace box: ``workspace``, :func:`cortical.sampling.sample_region`). The per-joint weights
of eq. 1's norm come from :func:`sensitivity_metric`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from .errors import SpecError, UnknownKeyError
from .lateral import MAX_AGE, competitive_hebbian
from .map import CorticalMap, _sq_dist, learning_step, softmax_logits
from .mapfile import FORMAT_VERSION
from .sampling import sample_region
from .spec import MapSettings

__all__ = [
    "schedule",
    "train",
    "sensitivity_metric",
    "fit_offsets",
    "TRAIN_OPTIONS",
    "METRICS",
    "FITS",
]

ROTATION_LENGTH = 0.1  # [m] per rad: weight of the hand rotation in the "pose" metric
METRICS = ("none", "position", "pose")
FITS = ("average", "taylor", "lstsq")


# ---------------------------------------------------------------------------- eq. 2, batched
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


def _checked(robot, s: MapSettings, options: dict) -> tuple:
    """The training options resolved and checked before any work: (options, lower, upper,
    workspace, fit, refine, metric, metric name); a SpecError names the setting."""
    opt = _options(s, options)
    if s.elements < 2:
        raise SpecError("expected at least 2 elements", key="elements", got=s.elements)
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
    return opt, lo, hi, workspace, fit, refine, metric, metric_name


def train(
    robot,
    settings: MapSettings | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
    self_clearance: bool = True,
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
        self_clearance: store the robot's sphere cover and every prototype's self clearance
            (the navigation's; seconds to build on robots with many collision objects). A map
            without them gets them computed when a plan first needs them.
    """
    s = settings or robot.map_settings
    try:
        opt, lo, hi, workspace, fit, refine, metric, metric_name = _checked(robot, s, options)
    except SpecError as exc:  # a setting of the robot file's map block: name file and block
        key = exc.key
        if (exc.file is None and key is not None and key != "range" and key not in options
                and getattr(robot, "source", None) is not None):
            exc.file, exc.key = str(robot.source), f"map.{key}"
            exc.args = (str(exc),)
        raise
    rng = np.random.default_rng(s.seed)
    t0 = time.perf_counter()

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
    if M > M0:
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
        if fit == "lstsq":  # the chosen variance's fit, to convergence (unless it diverged,
            # as a fit of very few elements can: more than twice the held-out error)
            final = score(best[1], n_iter - short, best[2])
            best = final if final[0] <= 2.0 * best[0] else best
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
    # lateral connections: the competitive Hebbian rule over the final prototypes, presenting
    # the training (and fit) postures once more in a fresh order (cortical.lateral)
    t_lat = time.perf_counter()
    shown = np.concatenate([mu_train, mu_fit]) if need_fresh else mu_train
    shown = shown[rng.permutation(len(shown))]
    scaled = motor if metric is None else motor * metric
    lateral = competitive_hebbian(scaled, shown if metric is None else shown * metric)
    extra = {"lateral": lateral.edges, "lateral_age": lateral.age}
    meta["lateral"] = {**lateral.stats(), "postures": len(shown), "max_age": MAX_AGE,
                       "seconds": round(time.perf_counter() - t_lat, 3)}
    if self_clearance:
        extra.update(_self_clearance(robot, motor))
    meta["train_seconds"] = round(time.perf_counter() - t0, 3)
    return CorticalMap(motor, sensory, variance, jacobian, meta, metric=metric, extra=extra)


def _self_clearance(robot, motor: np.ndarray) -> dict[str, np.ndarray]:
    """The robot's sphere cover (``cover_*`` arrays) and the self clearance of every prototype
    [m] (``self_clearance``, scene-independent:
    :meth:`cortical.clearance.ElementClearance.self_exact`), stored in the map file; nothing
    when the robot has no collision geometry."""
    from .clearance import ElementClearance, cover_arrays, sphere_cover
    from .errors import RobotError

    try:
        geometry = robot.collision_geometry
    except RobotError:
        return {}
    cover = sphere_cover(geometry)
    out = cover_arrays(cover)
    if geometry.self_pairs:
        out["self_clearance"] = np.asarray(ElementClearance(cover, motor).self_exact(), float)
    return out

