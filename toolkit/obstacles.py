"""The obstacle potential of section 5, sampled on the map's elements from python-fcl distances.

The paper leaves open how the samples e_i are "downloaded" onto the processing elements. Here
each element's sample is a repulsive function of the minimum signed distance d_i [m] between
the robot's collision geometry, placed at the element's motor prototype mu_i, and the scene:

    e_i = rho(d_i),   rho(d) = 1/2 ((d0 - d) / d0)^2  for d < d0,   0 for d >= d0

with d0 the margin [m]. rho is C1 at d0 (value and slope vanish), grows as the distance shrinks
and stays finite in penetration (d < 0, measured by EPA on the convex link hulls), where it
keeps growing quadratically; Khatib's 1/2 (1/d - 1/d0)^2 is infinite at contact and undefined
inside, so it cannot be sampled on elements whose prototype is in collision. rho(0) = 1/2 and
|rho'(0)| = 1/d0.

The field on the map is eps_obs(mu) = sum_i e_i U_i(mu) (eq. 4); its gradient comes from the
population code (eq. 7, :func:`cortical.fields.sampled_gradient`), so it is smooth even where the
nearest points of the geometry jump from one link to another.

First-order samples (``order=1``, the default). On a map of a 7-joint arm the prototypes are
0.4-1 rad apart, so a field of zero-order samples is blurred over several link widths and its
gradient is nearly zero between elements. As the first-order map stores a Jacobian per element,
each element also stores the gradient of its distance g_i = d d / d mu at mu_i (from the witness
points, at no extra FCL query), and the field is reconstructed from local models:

    eps_obs(mu) = sum_i rho(d_i + g_i . (mu - mu_i)) U_i(mu)

whose gradient is sum_i U_i rho'(.) g_i + sum_i rho(.) dU_i/dmu (eq. 7, first form). Elements
beyond the margin keep rho = 0. ``order=0`` is the paper's eq. 4 with the samples e_i alone.

The field's own population code (``variance``, ``neighbours``). With the map's variance
(0.05 rad^2 for the 20,000-element Panda map) a posture activates essentially one element
(max U_i 0.5-1, mostly > 0.8, along the scenes' paths; the nearest prototype 0.5-1 rad
away), so the sampled field is piecewise constant and its gradient vanishes inside each
element's cell. The field can therefore be read through a broader softmax over the same
elements' samples: U_i with variance ``variance`` over the elements of the map's population
code (or the ``neighbours`` nearest; eq. 1 with another G). ``"auto"`` (the default) takes
max(map variance, (s/2)^2) with s the median distance between neighbouring prototypes:
0.15 rad^2 for the 20,000-element Panda map (own variance 0.05), the map's own 0.004 for the
200-element planar2 map. None = the map's population code as it is.

Building the samples (:meth:`ObstacleField.prepare`) is the expensive part. It is pruned:
  1. the bounding spheres of all link objects are placed at all M prototypes (forward
     kinematics only) and compared with cheap obstacle bounds; an element whose every pair is
     farther than the margin gets e_i = 0 without any FCL query;
  2. for the others, pairs are queried in order of their lower bound and a pair whose bound
     exceeds the margin or the best distance so far is skipped (branch and bound);
  3. the samples are cached per (scene fingerprint, map content hash, margin, robot), in an
     ``.npz`` written atomically under ``cache_dir``.
With ``lazy=True`` nothing is computed up front: the samples of the elements the descent
activates are computed the first time they are needed ("compute only what the descent can
reach").

:meth:`ObstacleField.exact` is the reference: the same rho of the FCL distance at the current
posture, with the gradient rho'(d) n^T J_p from the witness points (n the unit normal, J_p the
Jacobian of the robot's witness point on its link: the gradient of the active pair, which is the
gradient of the minimum wherever it is differentiable) and central finite differences only
when |d| < 1e-6 m, where the normal is undefined.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .errors import CorticalError, MapError, SpecError
from .fields import Context, Field, barrier
from .files import atomic_output, sha256_text
from .geometry import RobotGeometry
from .map import CorticalMap, PopulationCode, softmax_logits
from .scene import Scene

__all__ = ["ObstacleField", "SphereObstacleField", "SelfCollisionField", "repulsion",
           "first_order_value_and_gradient", "auto_variance",
           "map_hash", "CACHE_VERSION"]

CACHE_VERSION = 3  # 3: the base (RobotGeometry.static) left out of the scene distances


#: rho(d) = 1/2 ((d0 - d)/d0)^2 for d < d0 else 0, and rho'(d); d [m] any shape, d0 [m]: the
#: fields' one barrier (:func:`cortical.fields.barrier`) on the clearance
repulsion = barrier


def map_hash(cmap: CorticalMap) -> str:
    """sha256 of the map's motor prototypes (what the obstacle samples depend on)."""
    return sha256_text(np.ascontiguousarray(cmap.motor, dtype=np.float64).tobytes())


def first_order_value_and_gradient(
    d: np.ndarray, g: np.ndarray, P: np.ndarray, U: np.ndarray, center: np.ndarray,
    mu: np.ndarray, variance: float, margin: float, scale: np.ndarray | float = 1.0,
) -> tuple[float, np.ndarray]:
    """eps(mu) = sum_i rho(d_i + g_i . (mu - mu_i)) U_i and its gradient (N,).

    Args:
        d: (k,) element distances [m]; g: (k, N) their gradients [m/rad]; P: (k, N) the
        elements' prototypes [rad]; U: (k,) activations; center: (N,) mu_bar (eq. 7 first
        form) or mu (eq. 6); mu: (N,) posture [rad]; variance: sigma^2 [rad^2]; margin: d0 [m];
        scale: (N,) the map's squared per-joint weights of eq. 1's norm (``metric_sq``).
    """
    local_d = d + np.einsum("kn,kn->k", g, mu - P)
    e, slope = repulsion(local_d, margin)
    eu = e * U
    value = float(eu.sum())
    grad = (U * slope) @ g + scale * (eu @ P - eu.sum() * center) / variance
    return value, grad


def auto_variance(cmap: CorticalMap, sample: int = 2000) -> float:
    """max(map variance, (s/2)^2) [rad^2], s the median nearest-neighbour prototype distance
    (over the first ``sample`` elements)."""
    if cmap.size < 2:
        return cmap.variance
    d, _ = cmap.tree.query(cmap.motor[:sample], k=2)
    s = float(np.median(d[:, 1]))
    return max(cmap.variance, 0.25 * s * s)


class ObstacleField(Field):
    """eps_obs: repulsion from the scene's obstacles, sampled on the map's elements.

    Args:
        geometry: the robot's :class:`cortical.geometry.RobotGeometry`.
        scene: the obstacles (:class:`cortical.scene.Scene`).
        weight: its weight in eq. 8.
        margin: d0, the distance beyond which the field is zero [m].
        cache_dir: folder for cached samples (None: no cache file).
        lazy: compute samples only for the elements the descent activates (default False:
            every element up front; a task file's ``fields.obstacles.lazy`` defaults to true).
        order: 0 for eq. 4 with the samples alone, 1 for first-order local models (default).
        variance: sigma^2 of the field's own activation [rad^2], "auto" (from the prototypes'
            spacing), or None (the map's population code).
        neighbours: k nearest elements of the field's own activation (with ``variance``);
            None: the elements of the map's population code (its k), re-weighted.
        evaluate: "map" (samples on the elements) or "exact" (direct FCL queries at mu; then
            :meth:`prepare` computes nothing).

    Attributes (after :meth:`prepare`):
        distances: (M,) distance per element [m], ``margin`` where farther (NaN: not computed).
        gradients: (M, N) d distance / d mu at each element [m/rad] (0 where farther).
        values: (M,) samples e_i (NaN: not computed, lazy mode).
        stats: dict: elements, near (elements within the margin by the bounds), queries (FCL
            pair queries), seconds, cached (loaded from the cache file), cache_file.
    """

    name = "obstacles"
    contact = True

    def __init__(self, geometry: RobotGeometry, scene: Scene, weight: float = 1.0,
                 margin: float = 0.05, cache_dir: str | Path | None = None,
                 lazy: bool = False, order: int = 1, variance: float | str | None = "auto",
                 neighbours: int | None = None, evaluate: str = "map") -> None:
        super().__init__(weight)
        if variance is not None and variance != "auto" and not (
                isinstance(variance, int | float) and math.isfinite(variance) and variance > 0):
            raise SpecError(f"expected a positive variance [rad^2], got {variance}",
                            key="fields.obstacles.variance", expected="> 0", got=variance)
        if evaluate not in ("map", "exact"):
            raise SpecError(f"expected 'map' or 'exact', got {evaluate!r}",
                            key="fields.obstacles.evaluate", expected=("map", "exact"),
                            got=evaluate)
        self.variance = variance if variance in (None, "auto") else float(variance)
        self._auto_variance: float | None = None
        self.neighbours = None if neighbours is None else int(neighbours)
        self.evaluate = evaluate
        if order not in (0, 1):
            raise SpecError(f"expected order 0 or 1, got {order!r}",
                            key="fields.obstacles.order", expected=(0, 1), got=order)
        self.order = int(order)
        if not (math.isfinite(margin) and margin > 0):
            raise SpecError(f"expected a positive margin [m], got {margin}",
                            key="fields.obstacles.margin", expected="> 0", got=margin)
        self.geometry = geometry
        self.scene = scene
        self.margin = float(margin)
        self.cache_dir = None if cache_dir is None else Path(cache_dir)
        self.lazy = bool(lazy)
        self.values: np.ndarray | None = None
        self.distances: np.ndarray | None = None
        self.gradients: np.ndarray | None = None
        self.stats: dict = {}
        self._cmap_id: int | None = None
        self._prepared_for = None

    # ------------------------------------------------------------------ building
    def cache_key(self, cmap: CorticalMap) -> str:
        """Key of the cached samples: scene, map content, margin, robot, cache format."""
        doc = {"version": CACHE_VERSION, "scene": self.scene.fingerprint, "map": map_hash(cmap),
               "margin": self.margin, "robot": self.geometry.robot.fingerprint}
        return sha256_text(json.dumps(doc, sort_keys=True))

    def cache_file(self, cmap: CorticalMap) -> Path | None:
        if self.cache_dir is None:
            return None
        return self.cache_dir / f"obstacles-{self.cache_key(cmap)[:20]}.npz"

    def prepare(self, cmap: CorticalMap, progress: Callable[[int, int], None] | None = None
                ) -> ObstacleField:
        """Compute (or load from the cache) the sample of every element; returns self.

        Args:
            cmap: the map; its motor prototypes (M, N) must match the robot's N joints.
            progress: called as progress(done, total) over the elements near obstacles.
        """
        if cmap.motor.shape[1] != self.geometry.robot.nq:
            raise MapError(f"map has {cmap.motor.shape[1]} joints, robot "
                           f"{self.geometry.robot.nq}")
        if self.values is not None and self._cmap_id == id(cmap) and self._prepared_for is cmap:
            return self  # prepared for this map already (every planner calls prepare)
        self._prepared_for = cmap
        t0 = time.perf_counter()
        M = cmap.size
        self._cmap_id = id(cmap)
        if self.evaluate == "exact":  # evaluated at the posture: nothing to sample
            self.values = np.zeros(M)
            self.stats = {"elements": M, "near": None, "queries": 0, "seconds": 0.0,
                          "cached": False, "cache_file": None, "lazy": False, "evaluate": "exact"}
            return self
        if self.lazy:
            self.values = np.full(M, np.nan)
            self.distances = np.full(M, np.nan)
            self.gradients = np.zeros((M, cmap.motor.shape[1]))
            self.stats = {"elements": M, "near": None, "queries": 0, "computed": 0,
                          "seconds": 0.0, "cached": False, "cache_file": None, "lazy": True}
            return self
        path = self.cache_file(cmap)
        if path is not None and path.is_file():
            loaded = self._load(path, M, cmap.motor.shape[1])
            if loaded is not None:
                self.distances, self.gradients = loaded
                self.values = repulsion(self.distances, self.margin)[0]
                self.stats = {"elements": M, "near": int(np.sum(self.distances < self.margin)),
                              "queries": 0, "seconds": time.perf_counter() - t0, "cached": True,
                              "cache_file": str(path), "lazy": False}
                return self
        dist, grads, near, queries = self._compute(cmap.motor, progress)
        self.distances, self.gradients = dist, grads
        self.values = repulsion(dist, self.margin)[0]
        self.stats = {"elements": M, "near": near, "queries": queries,
                      "seconds": time.perf_counter() - t0, "cached": False,
                      "cache_file": None if path is None else str(path), "lazy": False}
        if path is not None:
            self._save(path, cmap)
        return self

    def _compute(self, motor: np.ndarray, progress=None
                 ) -> tuple[np.ndarray, np.ndarray, int, int]:
        """Distances (K,) and their gradients (K, N) at postures motor (K, N), pruned.

        Returns (d, grad d, near count, pair queries); d = margin and grad = 0 beyond the margin.
        """
        g, scene, d0 = self.geometry, self.scene, self.margin
        K = len(motor)
        dist = np.full(K, d0)
        grads = np.zeros(motor.shape)
        if len(scene) == 0:
            return dist, grads, 0, 0
        near_idx = []
        for start in range(0, K, 4096):
            c = g.sphere_centers(motor[start: start + 4096])           # (k, G, 3)
            lb = scene.lower_bound(c) - g.radii[None, :, None]         # (k, G, O)
            near_idx.append(start + np.nonzero(lb.min(axis=(1, 2)) < d0)[0])
        near = np.concatenate(near_idx)
        queries = 0
        for n, i in enumerate(near):
            res = g.scene_distance(motor[i], scene, cutoff=d0)
            queries += res.geometry is not None
            dist[i] = min(res.distance, d0)
            if res.geometry is not None and res.distance < d0:
                gd = g.distance_gradient(motor[i], res)
                if gd is not None:
                    grads[i] = gd
            if progress is not None and (n % 500 == 0 or n == len(near) - 1):
                progress(n + 1, len(near))
        return dist, grads, len(near), queries

    def _save(self, path: Path, cmap: CorticalMap) -> None:
        if not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
        meta = {"key": self.cache_key(cmap), "margin": self.margin,
                "scene": [ob.to_dict() for ob in self.scene.obstacles]}
        with atomic_output(path) as f:
            np.savez(f, distances=self.distances, gradients=self.gradients,
                     meta=np.array(json.dumps(meta)))

    def _load(self, path: Path, M: int, N: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Cached distances (M,) and gradients (M, N), or None when damaged or mismatched."""
        try:
            with np.load(path, allow_pickle=False) as z:
                d = np.asarray(z["distances"], float)
                gr = np.asarray(z["gradients"], float)
        except Exception:  # a damaged cache is recomputed, never trusted
            return None
        if d.shape != (M,) or gr.shape != (M, N) or not np.all(np.isfinite(d)):
            return None
        return d, gr

    # ------------------------------------------------------------------ the Field API
    def pack(self, pack, cmap, hand, smooth):
        """Compiled when sampled once per scene at the map's own activation (``evaluate:
        map``, ``lazy: false``, ``order: 0``, no own variance or neighbours): one lookup of
        the elements' samples per step."""
        if (self.evaluate != "map" or self.lazy or self.order != 0 or self.variance is not None
                or self.neighbours is not None or self.weight <= 0 or hand == "exact"):
            return False
        if self.values is None or self._cmap_id != id(cmap):
            self.prepare(cmap)
        pack.add_static(self.weight * self.values)
        return True

    def samples(self, cmap: CorticalMap, index: np.ndarray, ctx: Context | None = None
                ) -> np.ndarray:
        """Samples e_i at the elements ``index`` (any shape), same shape."""
        if self.values is None or self._cmap_id != id(cmap):
            self.prepare(cmap)
        index = np.asarray(index)
        if self.lazy:
            missing = np.unique(index[np.isnan(self.values[index])])
            if missing.size:
                t0 = time.perf_counter()
                d, gr, _, q = self._compute(cmap.motor[missing])
                self.distances[missing] = d
                self.gradients[missing] = gr
                self.values[missing] = repulsion(d, self.margin)[0]
                self.stats["queries"] += q
                self.stats["computed"] += int(missing.size)
                self.stats["seconds"] += time.perf_counter() - t0
        return self.values[index]

    def map_value_and_gradient(self, cmap: CorticalMap, mu: np.ndarray, code, ctx=None,
                               form: str = "exact") -> tuple[float, np.ndarray]:
        """Value and gradient (N,) of the field on the map at mu (N,) (eq. 4 / first order)."""
        mu = np.asarray(mu, float)
        variance = cmap.variance
        scale = cmap.metric_sq  # dU/dmu carries the map's per-joint weights (ones by default)
        if self.variance is not None:
            variance = self.activation_variance(cmap)
            if self.neighbours is None:  # the code's elements, re-weighted
                idx = np.asarray(code.index[0])
            else:
                query = mu if cmap.metric is None else cmap.metric * mu  # the tree's coordinates
                _, idx = cmap.tree.query(query, k=min(self.neighbours, cmap.size))
                idx = np.atleast_1d(idx)
            d2 = (((cmap.motor[idx] - mu) ** 2) * scale).sum(-1)
            U = softmax_logits(-d2[None] / (2.0 * variance))[0]
            code = PopulationCode(idx[None], U[None], (U @ cmap.motor[idx])[None])
        idx, U = code.index[0], code.weights[0]
        P = cmap.motor[idx]
        center = code.mean_motor[0] if form == "exact" else mu
        self.samples(cmap, idx, ctx)  # prepares / fills lazily
        if self.order == 0:
            eu = self.values[idx] * U
            return float(eu.sum()), scale * (eu @ P - eu.sum() * center) / variance
        return first_order_value_and_gradient(
            self.distances[idx], self.gradients[idx], P, U, center, mu, variance, self.margin,
            scale)

    def activation_variance(self, cmap: CorticalMap) -> float:
        """sigma^2 [rad^2] of the field's activation on ``cmap`` (see ``variance``)."""
        if self.variance is None:
            return cmap.variance
        if self.variance != "auto":
            return self.variance
        if self._auto_variance is None or self._cmap_id != id(cmap):
            self._auto_variance = auto_variance(cmap)
        return self._auto_variance

    def exact(self, robot, mu: np.ndarray, ctx: Context | None = None) -> tuple[float, np.ndarray]:
        """Value and gradient (N,) of rho(d(mu)) from direct FCL queries at posture mu (N,)."""
        mu = np.asarray(mu, float)
        if robot is not None and robot is not self.geometry.robot and robot.nq != mu.size:
            raise CorticalError(f"posture has {mu.size} joints, robot {robot.nq}")
        res = self.geometry.scene_distance(mu, self.scene, cutoff=self.margin)
        if res.geometry is None or res.distance >= self.margin:
            return 0.0, np.zeros(mu.size)
        value, slope = repulsion(res.distance, self.margin)
        grad_d = self.geometry.distance_gradient(mu, res)
        if grad_d is None:
            grad_d = self._fd_gradient(mu)
        return float(value), float(slope) * grad_d

    def distance(self, mu: np.ndarray) -> float:
        """Minimum robot-scene distance at mu (N,) [m], capped at the margin."""
        return min(self.geometry.scene_distance(mu, self.scene, cutoff=self.margin).distance,
                   self.margin)

    def _fd_gradient(self, mu: np.ndarray, h: float = 1e-5) -> np.ndarray:
        grad = np.empty(mu.size)
        for j in range(mu.size):
            e = np.zeros(mu.size)
            e[j] = h
            grad[j] = (self.distance(mu + e) - self.distance(mu - e)) / (2 * h)
        return grad

    def __repr__(self) -> str:
        return (f"ObstacleField(weight={self.weight}, margin={self.margin}, "
                f"{len(self.scene)} obstacles, order={self.order}, variance={self.variance}, "
                f"evaluate={self.evaluate!r}, lazy={self.lazy})")


class _SphereField(Field):
    """Base of the fields evaluated on the robot's sphere cover at the current posture.

    They are exact-only (``evaluate = "exact"``): sphere centres come from the body's forward
    kinematics at mu (the compiled chain, :meth:`cortical.clearance.SphereCover.centers_at`),
    the pairs they bring within twice the margin are measured by python-fcl, and the
    repulsion rho of every such distance d below the margin adds up.

    They are stiff (``stiff = True``): near contact their curvature w rho'' = w / margin^2 is
    far above the target's, so an explicit Euler step at the target's gain would overshoot and
    chatter. :meth:`terms` also returns the Gauss-Newton Hessian H = w sum rho''(d) grad d
    grad d^T, and the planner takes their part of the step semi-implicitly,
    dmu = -(I / (gain dt) + H)^-1 grad, stable at any stiffness.
    """

    evaluate = "exact"
    stiff = True
    contact = True

    def __init__(self, cover, weight: float = 1.0, margin: float = 0.05) -> None:
        super().__init__(weight)
        if not (math.isfinite(margin) and margin > 0):
            raise SpecError(f"expected a positive margin [m], got {margin}",
                            key=f"fields.{self.name}.margin", expected="> 0", got=margin)
        self.cover = cover
        self.margin = float(margin)
        self._far: dict = {}  # pair -> (mu0, distance) measured beyond twice its margin

    def samples(self, cmap, index, ctx):
        raise CorticalError(f"the {self.name} field is evaluated on the body, not sampled")

    def exact(self, robot, mu, ctx):
        v, g, _ = self.terms(mu, curvature=False)
        return v, g

    def terms(self, mu: np.ndarray, curvature: bool = True
              ) -> tuple[float, np.ndarray, np.ndarray]:
        """Value, gradient (N,) and Gauss-Newton Hessian (N, N) at mu (unweighted; without
        ``curvature`` the Hessian is left zero).

        The spheres are a conservative cover (their distances are lower bounds) and only
        choose the candidates: every pair of a robot object and an obstacle (or another robot
        object) whose spheres come within the margin. Each candidate then contributes
        rho(d) with d python-fcl's exact distance of the pair and its gradient from the
        witness points (n^T J_p, the pair's normal n and the witness point's Jacobian J_p), so
        the cover's looseness never pushes a posture that is in fact clear and the field is
        continuous where a pair leaves the margin. The Hessian is w rho'' grad d grad d^T
        over the candidates, plus the same damping for the candidate pairs within twice the
        margin, so a step that would carry them deep into the margin is damped.

        A pair measured beyond twice its margin at mu0 is not measured again while its
        distance there minus the most its objects can have moved since
        (:meth:`_pair_reach` . |mu - mu0|, ``geometry.reach``'s bound) stays beyond: it would
        add nothing (the cover is 20-35 mm loose on the Panda's links, so such pairs are
        common candidates)."""
        mu = np.asarray(mu, float)
        n = len(mu)
        zero = (0.0, np.zeros(n), np.zeros((n, n)))
        centers = self.cover.centers_at(mu)
        d, _, pair = self._distances(mu, centers, None, 2 * self.margin)
        if d is None:
            return zero
        value, grad, H = 0.0, np.zeros(n), np.zeros((n, n))
        width = int(pair.max()) + 1
        for code in np.unique(pair[:, 0] * width + pair[:, 1]).tolist():
            key = divmod(code, width)
            k = np.array(key)
            m = self.pair_margin(*key)
            far = self._far.get(key)
            if far is not None and far[1] - self._pair_reach(key) @ np.abs(mu - far[0]) >= 2 * m:
                continue  # still beyond twice the margin: it would add nothing
            dk, gk = self._pair_terms(mu, k)
            if dk >= 2 * m:
                self._far[key] = (mu.copy(), dk)
            if dk >= 2 * m or gk is None:
                continue
            if curvature:
                H += np.outer(gk, gk) / m**2
            if dk < m:
                e, slope = repulsion(dk, m)
                value += float(e)
                grad += float(slope) * gk
        return value, grad, H

    def pair_margin(self, a: int, b: int) -> float:
        """The margin [m] of the candidate pair (a, b): the field's (at most, see
        :meth:`SelfCollisionField.pair_margin`)."""
        return self.margin

    def _pair_reach(self, pair: tuple[int, int]) -> np.ndarray:
        """(N,) [m/rad]: along a straight joint motion dmu the pair's distance changes by at
        most this . |dmu| (the robot object's ``geometry.reach``; an obstacle stays)."""
        return self.cover.geometry.reach[pair[0]]

    def _pair_terms(self, mu, pair) -> tuple[float, np.ndarray | None]:
        """python-fcl's signed distance of one pair of objects at mu [m] and its gradient
        (N,) [m/rad] from the witness points (None where the normal is undefined)."""
        raise NotImplementedError

    def _distances(self, mu, centers, J, reach):
        """Distances d (n,) [m] of the sphere pairs within ``reach`` (None if there are none),
        with the centres' Jacobian J (P, 3, N) their gradients (n, N) [m/rad] (else None),
        and each entry's pair of objects (n, 2) for the exact check."""
        raise NotImplementedError

class SphereObstacleField(_SphereField):
    """eps_obs = sum over spheres p and obstacles o of rho(d_po), rho of :func:`repulsion`.

    d_po: signed distance from sphere p of the cover to obstacle o [m]; its gradient in the
    sphere centre is taken by central differences (h = 0.1 mm) of the same distance function
    (exact for the planes and curves of the primitives away from their edges), then carried to
    the joints by the centre's Jacobian.
    """

    name = "obstacles"

    def __init__(self, cover, scene: Scene, weight: float = 1.0, margin: float = 0.05) -> None:
        super().__init__(cover, weight, margin)
        self.scene = scene

    def quiet_gate(self):
        """("scene", cover, twice the margin, the obstacles as
        :func:`cortical.kernels.primitive_distances` takes them): :meth:`terms` is zero where
        no sphere comes within twice the margin of an obstacle. None without the cover's
        compiled chain or with a mesh obstacle (its distances are python-fcl's)."""
        from .clearance import _primitives

        if self.cover._kin is None or any(ob.type == "mesh" for ob in self.scene.obstacles):
            return None
        if len(self.scene) == 0:
            none = (np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))
            return ("scene", self.cover, 2 * self.margin, none)
        return ("scene", self.cover, 2 * self.margin, _primitives(self.scene))

    def _pair_terms(self, mu, pair):
        from .geometry import pair_distance

        g, o = int(pair[0]), int(pair[1])
        geom = self.cover.geometry
        self.cover.place_objects(mu, (g,))
        d, pr, po = pair_distance(geom.objects[g], self.scene.objects[o], self.scene.signed[o])
        diff = pr - po
        norm = float(np.linalg.norm(diff))
        if abs(d) < 1e-6 or norm < 1e-6:  # the normal is undefined (as distance_gradient)
            return d, None
        nrm = diff / norm * (1.0 if d > 0 else -1.0)
        return d, nrm @ self.cover.point_jacobian(mu, g, pr)

    def _distances(self, mu, c, J, reach):
        from .clearance import sphere_distances

        if len(self.scene) == 0:
            return None, None, None
        r = self.cover.scene_radius  # the base's spheres are never near (no posture moves it)
        d = sphere_distances(c[None], r, self.scene)[0]          # (P, O)
        p, o = np.nonzero(d < reach)
        if not len(p):
            return None, None, None
        pair = np.stack([self.cover.obj[p], o], axis=1)
        if J is None:
            return d[p, o], None, pair
        h = 1e-4
        cp = c[p]
        probe = np.concatenate([cp[None] + h * e[:, None, :] for e in (np.eye(3), -np.eye(3))])
        dp = sphere_distances(probe, r[p], self.scene)           # (6, n, O)
        rows = np.arange(len(p))
        grad_c = ((dp[:3, rows, o] - dp[3:, rows, o]) / (2 * h)).T   # (n, 3)
        return d[p, o], np.einsum("nk,nkj->nj", grad_c, J[p]), pair


def resting_distance(geometry: RobotGeometry, g: int, h: int, samples: int = 64) -> float:
    """The median python-fcl distance [m] of the robot's objects g and h over ``samples``
    postures drawn uniformly in the joint box (numpy default_rng(0)):
    :meth:`cortical.geometry.RobotGeometry.resting_distance` (memoized per geometry, and read
    from the geometry cache beside the map when there is one)."""
    return geometry.resting_distance(g, h, samples)


class SelfCollisionField(_SphereField):
    """eps_self = sum over the cover's self pairs (p, q) of rho(|c_p - c_q| - r_p - r_q).

    The gradient is exact: rho'(d) n^T (J_p - J_q), n the unit vector from c_q to c_p.
    """

    name = "self_collision"
    RESTING_SAMPLES = 64  # seeded random postures per pair for its resting distance

    def _pair_reach(self, pair: tuple[int, int]) -> np.ndarray:
        reach = self.cover.geometry.reach
        return reach[pair[0]] + reach[pair[1]]

    def quiet_gate(self):
        """("self", cover, twice the margin): :meth:`terms` is zero where no self pair of
        spheres comes within twice the margin (None without the cover's compiled chain)."""
        return ("self", self.cover, 2 * self.margin) if self.cover._kin is not None else None

    def pair_margin(self, g: int, h: int) -> float:
        """The margin of the object pair (g, h) [m]: the field's, or half the pair's resting
        distance (:func:`resting_distance`) when that is smaller and positive. Parts that sit
        close by design (the UR5's forearm and second wrist link, 13-14 mm apart at most
        postures) would otherwise be pushed apart at every step, against the target."""
        half = 0.5 * resting_distance(self.cover.geometry, g, h, self.RESTING_SAMPLES)
        return half if 0.0 < half < self.margin else self.margin

    def _pair_terms(self, mu, pair):
        from .geometry import pair_distance

        g, h = int(pair[0]), int(pair[1])
        geom, cover = self.cover.geometry, self.cover
        cover.place_objects(mu, (g, h))
        d, pg, ph = pair_distance(geom.objects[g], geom.objects[h], True)
        diff = pg - ph
        norm = float(np.linalg.norm(diff))
        if abs(d) < 1e-6 or norm < 1e-9:
            return d, None
        nrm = diff / norm * (1.0 if d > 0 else -1.0)
        return d, nrm @ (cover.point_jacobian(mu, g, pg) - cover.point_jacobian(mu, h, ph))

    def _distances(self, mu, c, J, reach):
        pairs = self.cover.self_pairs
        if len(pairs) == 0:
            return None, None, None
        d = self.cover.self_gaps(c)
        near = np.flatnonzero(d < reach)
        if not len(near):
            return None, None, None
        p, q = pairs[near, 0], pairs[near, 1]
        pair = np.stack([self.cover.obj[p], self.cover.obj[q]], axis=1)
        if J is None:
            return d[near], None, pair
        diff = c[p] - c[q]
        n = diff / np.maximum(np.linalg.norm(diff, axis=1), 1e-12)[:, None]
        return d[near], np.einsum("nk,nkj->nj", n, J[p] - J[q]), pair
