"""Potential fields sampled on the map's processing elements (sections 4 and 5 of the paper).

A field puts a sample e_i on every element, in relation to its prototype (mu_i, beta_i)
(eq. 4): eps(mu) ~ sum_i e_i U_i(mu). Its gradient follows from the population code
(eq. 7, first form), with mu_bar = sum_j mu_j U_j:

    grad eps(mu) = sum_i e_i dU_i/dmu = (1/sigma^2) sum_i (mu_i - mu_bar) e_i U_i

so the descent of eq. 5 is
    mu_dot = -gamma grad eps = (gamma/sigma^2) sum_i (mu_bar - mu_i) e_i U_i.
The paper's eq. 6 replaces mu_bar by mu (``form="paper"``); the difference,
(mu - mu_bar) e_bar / sigma^2, depends on the field's absolute level and pushes the posture
away from the prototypes (see docs and the planner's comparison).

Fields add with weights (eq. 8): the planner sums ``weight * value`` and ``weight * grad``.

Every field also has an ``exact`` evaluation on the robot's body (Pinocchio forward kinematics
and Jacobians), which is the reference every benchmark compares to.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .map import CorticalMap, PopulationCode

__all__ = [
    "Context",
    "FieldPack",
    "Field",
    "TargetField",
    "ParallelismField",
    "JointLimitField",
    "RepulsionField",
    "PostureField",
    "sampled_gradient",
    "barrier",
]


@dataclass
class Context:
    """What a field needs to know at one step of the descent (one state object per step).

    Attributes:
        t: time [s].
        mu: (N,) current posture [rad].
        virtual_target: (3,) virtual target position x_v(t) [m], base frame.
        target_rotation: (3, 3) desired hand rotation, or None.
        start: (N,) initial posture mu(t0) [rad].
        start_rotation: (3, 3) hand rotation at mu(t0), or None (planar arms).
        sensed: (S,) exact observables at mu (proprioception), or None when not sensed.
        sensed_jacobian: (S, N) exact d beta / d mu at mu, or None.
        hand: "map", "sensed" or "exact": where the target field takes the hand from.
        virtual_posture: (N,) the posture of the virtual target mu_v(t) [rad] while it moves
            along a navigation route, else None.
        predicted: (S,) the map's forward model at mu (eq. 3), and predicted_jacobian (S, N)
            its derivative, when the planner computed them for this step; else None.
        code: the population code at mu (:class:`cortical.map.PopulationCode`, eq. 1) when
            the planner computed it for this step; else None.

    The planner fills one Context per step (:meth:`cortical.descent.GradientDescent.state`; the
    compiled step keeps the same quantities in its kernel's arguments).
    """

    t: float
    mu: np.ndarray
    virtual_target: np.ndarray
    start: np.ndarray
    target_rotation: np.ndarray | None = None
    start_rotation: np.ndarray | None = None
    sensed: np.ndarray | None = None
    sensed_jacobian: np.ndarray | None = None
    hand: str = "sensed"
    virtual_posture: np.ndarray | None = None
    predicted: np.ndarray | None = None
    predicted_jacobian: np.ndarray | None = None
    code: PopulationCode | None = None


def _predicted(cmap: CorticalMap, mu: np.ndarray, code: PopulationCode,
               ctx: Context) -> tuple[np.ndarray, np.ndarray]:
    """The map's forward model and its derivative at mu: the step state's, else computed."""
    if ctx.predicted is not None and ctx.predicted_jacobian is not None:
        return ctx.predicted, ctx.predicted_jacobian
    return cmap.forward_jacobian(mu, code)


@dataclass
class FieldPack:
    """The parameters of the compiled fields (:func:`cortical.kernels.field_terms`), filled
    once per plan by each field's :meth:`Field.pack`.

    Attributes:
        weights: (6,) target, orientation (relative), parallelism, joint limits, repulsion,
            posture (0 = absent).
        lower, upper: (N,) the joint-limit field's limits [rad]; margin: its band [rad];
        limits_on_posture: the joint-limit field evaluated on the posture (else sampled).
        repulse: (N + 1,) the repulsion posture [rad] and its width [rad].
        static: (M,) weighted samples of the static sampled fields (summed), or (0,).
    """

    N: int
    M: int
    weights: np.ndarray = None
    lower: np.ndarray = None
    upper: np.ndarray = None
    margin: float = 1.0
    limits_on_posture: bool = False
    repulse: np.ndarray = None
    static: np.ndarray = None

    def __post_init__(self):
        self.weights = np.zeros(6)
        self.lower, self.upper = np.zeros(self.N), np.zeros(self.N)
        self.repulse = np.r_[np.zeros(self.N), 1.0]
        self.static = np.zeros(0)

    def add_static(self, samples: np.ndarray) -> None:
        """Add weighted samples (M,) of a static sampled field."""
        self.static = samples.copy() if self.static.size == 0 else self.static + samples


def sampled_gradient(
    samples: np.ndarray, cmap: CorticalMap, mu: np.ndarray, code: PopulationCode,
    form: str = "exact",
) -> tuple[float, np.ndarray]:
    """Value and gradient of a sampled field eps(mu) = sum_i e_i U_i(mu) at one posture.

    Args:
        samples: (k,) samples e_i at the active elements ``code.index[0]``.
        cmap: the map (prototypes and variance).
        mu: (N,) posture [rad].
        code: population code at mu (K = 1).
        form: "exact" (eq. 7 first form, with mu_bar) or "paper" (eq. 6, mu in place of mu_bar).
    Returns:
        (value, grad (N,)). On a map with per-joint weights w in eq. 1's norm the gradient
        carries w^2 elementwise (``cmap.metric_sq``).
    """
    if form not in ("exact", "paper"):
        raise ValueError(f"form must be 'exact' or 'paper', got {form!r}")
    U = code.weights[0]
    P = cmap.motor[code.index[0]]
    eu = samples * U
    value = float(eu.sum())
    center = code.mean_motor[0] if form == "exact" else mu
    grad = cmap.metric_sq * (eu @ P - eu.sum() * center) / cmap.variance
    return value, grad


class Field(ABC):
    """A potential field: samples on the elements (eq. 4) and an exact evaluation.

    Subclasses implement :meth:`samples` and :meth:`exact`; they may override
    :meth:`map_value_and_gradient` when a better map-based form exists (the target field's
    first-order and sensed-hand forms).
    """

    name: ClassVar[str] = "field"
    #: evaluated on the body at the posture ("exact") or on the map ("map"): a field's own
    #: setting (the obstacle field's ``evaluate`` key), read by the planner
    evaluate: str = "map"
    #: stiff fields return their own curvature from :meth:`terms` and enter the semi-implicit
    #: step whatever the ``smooth`` setting (obstacle and self-collision repulsion)
    stiff: ClassVar[bool] = False
    #: zero far from contact: left out of the automatic gain (bounded by max_step there)
    contact: ClassVar[bool] = False

    def __init__(self, weight: float = 1.0) -> None:
        self.weight = float(weight)

    def prepare(self, cmap: CorticalMap) -> Field:
        """Sample what the field needs on ``cmap`` before a plan (default: nothing)."""
        return self

    def terms(self, mu: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Value, gradient (N,) and curvature (N, N) at mu (stiff fields only)."""
        raise NotImplementedError(f"the {self.name} field is not stiff")

    def on_posture(self, hand: str, smooth: bool) -> bool:
        """Whether the planner evaluates the field on the posture itself (its ``exact``
        form) rather than on the map: on the exact body, or when the field says so
        (``evaluate``)."""
        return hand == "exact" or self.evaluate == "exact"

    def pack(self, pack: FieldPack, cmap: CorticalMap, hand: str, smooth: bool) -> bool:
        """Put the field's parameters into the compiled fields ``pack`` and return True, or
        return False when it has no compiled form under these settings (the planner then
        evaluates it in Python and adds its terms to the compiled step)."""
        return False

    def quiet_gate(self):
        """For a stiff field evaluated in Python, a rule for the postures where it adds
        nothing, on a sphere cover ``cover`` (:class:`cortical.clearance.SphereCover` with a
        compiled chain): ("self", cover, reach) when its terms are zero wherever every self
        pair of the cover's spheres is at least ``reach`` [m] apart; ("scene", cover, reach,
        obstacles) when they are zero wherever every sphere is at least ``reach`` from every
        obstacle (primitives, as :func:`cortical.kernels.primitive_distances` takes them);
        None (the default) for no such rule. A compiled descent run checks the rules in the
        kernel and asks Python for the fields' terms only where one fails
        (:func:`cortical.kernels.descent_run`)."""
        return None

    @abstractmethod
    def samples(self, cmap: CorticalMap, index: np.ndarray, ctx: Context) -> np.ndarray:
        """Samples e_i of the field at the elements ``index`` (any shape), same shape."""

    @abstractmethod
    def exact(self, robot, mu: np.ndarray, ctx: Context) -> tuple[float, np.ndarray]:
        """Value and gradient (N,) at mu on the exact body (Pinocchio)."""

    def map_value_and_gradient(
        self, cmap: CorticalMap, mu: np.ndarray, code: PopulationCode, ctx: Context,
        form: str = "exact",
    ) -> tuple[float, np.ndarray]:
        """Value and gradient (N,) of the field as represented on the map (eqs. 4, 7)."""
        return sampled_gradient(self.samples(cmap, code.index[0], ctx), cmap, mu, code, form)

    def curvature(self, jacobian: np.ndarray | None, mu: np.ndarray,
                  ctx: Context) -> np.ndarray | None:
        """Gauss-Newton curvature (N, N) of the (unweighted) field at mu, or None when the
        field has no cheap positive semi-definite one. ``jacobian`` (S, N) is d beta / d mu
        at mu (exact or the map's), or None. The planner's semi-implicit step uses it so that
        the descent cannot overshoot and oscillate, whatever the gain."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(weight={self.weight})"


class TargetField(Field):
    """eps_tgt = 1/2 |x_v(t) - x(mu)|^2 (+ orientation_weight/2 |R(mu) - R_T|_F^2).

    Samples: e_i = 1/2 |x_v - x_i|^2 with x_i the element's sensory hand position.
    With a first-order map, or with the hand sensed, the map-based form is the gradient of
    1/2 |x_v - x_hat(mu)|^2 through the map's own forward model: J_hat^T (x - x_v), where
    J_hat is the derivative of the map's reconstruction and x is the map's estimate
    (hand="map") or the sensed hand (hand="sensed"). That is the paper's kinematic inversion
    with the map giving the direction of descent.

    Args:
        weight: k_1 of eq. 8.
        orientation_weight: weight of the rotation term [1/m^2 scale]; needs the map's
            ``orientation`` sensor (3-D arms) and a target rotation.
    """

    name = "target"

    def __init__(self, weight: float = 1.0, orientation_weight: float = 0.0) -> None:
        super().__init__(weight)
        self.orientation_weight = float(orientation_weight)

    def _uses_rotation(self, ctx: Context) -> bool:
        return self.orientation_weight > 0 and ctx.target_rotation is not None

    def pack(self, pack, cmap, hand, smooth):
        if not (cmap.first_order or hand == "sensed") or self.weight <= 0:
            return False
        if self.orientation_weight > 0 and cmap.sensory.shape[1] < 12:
            return False
        pack.weights[0], pack.weights[1] = self.weight, self.orientation_weight
        return True

    def samples(self, cmap, index, ctx):
        x = cmap.sensory[index, :3]
        e = 0.5 * ((x - ctx.virtual_target) ** 2).sum(-1)
        if self._uses_rotation(ctx):
            R = cmap.sensory[index, 3:12]
            dR = R - ctx.target_rotation.reshape(-1)
            e = e + 0.5 * self.orientation_weight * (dR**2).sum(-1)
        return e

    def _residual(self, beta: np.ndarray, ctx: Context) -> tuple[np.ndarray, np.ndarray]:
        """Weighted residual r (so that eps = 1/2 |r|^2) and the beta columns it uses."""
        cols = [0, 1, 2]
        r = beta[:3] - ctx.virtual_target
        if self._uses_rotation(ctx):
            cols += list(range(3, 12))
            w = np.sqrt(self.orientation_weight)
            r = np.concatenate([r, w * (beta[3:12] - ctx.target_rotation.reshape(-1))])
        return r, np.array(cols)

    def _scale(self, ctx: Context) -> np.ndarray | float:
        if not self._uses_rotation(ctx):
            return 1.0
        return np.r_[np.ones(3), np.full(9, np.sqrt(self.orientation_weight))][:, None]

    def map_value_and_gradient(self, cmap, mu, code, ctx, form="exact"):
        if ctx.hand == "map" and not cmap.first_order:
            return super().map_value_and_gradient(cmap, mu, code, ctx, form)
        beta_hat, J_hat = _predicted(cmap, mu, code, ctx)
        beta = ctx.sensed if ctx.hand == "sensed" and ctx.sensed is not None else beta_hat
        r, cols = self._residual(beta, ctx)
        J = J_hat[cols] * self._scale(ctx)
        return 0.5 * float(r @ r), J.T @ r

    def exact(self, robot, mu, ctx):
        if ctx.sensed is not None and ctx.sensed_jacobian is not None:
            beta, J = ctx.sensed, ctx.sensed_jacobian
        else:
            beta, J = robot.observe_jacobian(mu)
        r, cols = self._residual(beta, ctx)
        Jr = J[cols] * self._scale(ctx)
        return 0.5 * float(r @ r), Jr.T @ r

    def curvature(self, jacobian, mu, ctx):
        """J^T J of the residual (hand position, and rotation when used)."""
        if jacobian is None:
            return None
        cols = np.arange(12) if self._uses_rotation(ctx) else np.arange(3)
        Jr = jacobian[cols] * self._scale(ctx)
        return Jr.T @ Jr


class ParallelismField(Field):
    """eps_par = 1/2 |f(mu) - f(mu(t0))|^2: keep the hand's orientation at its initial value.

    For planar arms (no ``orientation`` sensor) f is the sum of the joint angles, the hand's
    absolute orientation (footnote 4 of the paper); for 3-D arms f is the hand rotation
    matrix from the map's ``orientation`` sensor (9 entries), so the field is
    1/2 |R(mu) - R(mu0)|_F^2. Samples: e_i = 1/2 |f(mu_i) - f(mu0)|^2 (f from the element's
    sensory rotation on 3-D arms). With a first-order map the field uses the elements' local
    linear models instead (for planar arms that is exact, as f is linear in mu).
    """

    name = "parallelism"

    def pack(self, pack, cmap, hand, smooth):
        if not cmap.first_order or self.weight <= 0:
            return False
        pack.weights[2] = self.weight
        return True

    def samples(self, cmap, index, ctx):
        if ctx.start_rotation is None:
            f0 = ctx.start.sum()
            return 0.5 * (cmap.motor[index].sum(-1) - f0) ** 2
        R = cmap.sensory[index, 3:12]
        return 0.5 * ((R - ctx.start_rotation.reshape(-1)) ** 2).sum(-1)

    def map_value_and_gradient(self, cmap, mu, code, ctx, form="exact"):
        if not cmap.first_order:
            return super().map_value_and_gradient(cmap, mu, code, ctx, form)
        if ctx.start_rotation is None:
            # First-order form of the planar field: each element's local linear model of
            # f(mu) = sum(mu) is f(mu_i) + 1 . (mu - mu_i) = f(mu), so sum_i U_i 1/2 (f_i(mu) -
            # f0)^2 is 1/2 (f(mu) - f0)^2 exactly.
            d = mu.sum() - ctx.start.sum()
            return 0.5 * d * d, np.full(mu.shape, d)
        beta_hat, J_hat = _predicted(cmap, mu, code, ctx)
        beta = ctx.sensed if ctx.hand == "sensed" and ctx.sensed is not None else beta_hat
        r = beta[3:12] - ctx.start_rotation.reshape(-1)
        return 0.5 * float(r @ r), J_hat[3:12].T @ r

    def exact(self, robot, mu, ctx):
        if ctx.start_rotation is None:
            d = mu.sum() - ctx.start.sum()
            return 0.5 * d * d, np.full(mu.shape, d)
        if ctx.sensed is not None and ctx.sensed_jacobian is not None:
            beta, J = ctx.sensed, ctx.sensed_jacobian
        else:
            beta, J = robot.observe_jacobian(mu)
        r = beta[3:12] - ctx.start_rotation.reshape(-1)
        return 0.5 * float(r @ r), J[3:12].T @ r

    def curvature(self, jacobian, mu, ctx):
        if ctx.start_rotation is None:
            return np.ones((mu.size, mu.size))
        if jacobian is None:
            return None
        return jacobian[3:12].T @ jacobian[3:12]


def barrier(s: np.ndarray | float, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """The one barrier of the fields: b(s) = 1/2 ((margin - s)/margin)^2 for s < margin, else
    0, and db/ds; s the distance to the limit (a joint limit [rad], an obstacle [m]), any
    shape. C1, zero in the interior; its curvature inside the band is 1 / margin^2. The joint
    limits, the obstacle clearance and the self-collision fields all use it."""
    over = np.clip(margin - np.asarray(s, float), 0.0, None) / margin
    return 0.5 * over**2, -over / margin


class JointLimitField(Field):
    """Repulsion near the limits of the map's joint range.

    eps_lim(mu) = sum_j b(mu_j - lo_j) + b(hi_j - mu_j), with the quadratic barrier
    b(s) = 1/2 ((m - s)/m)^2 inside a margin m [rad] of the limit (zero farther away), so it
    is C1 and vanishes in the interior. The range is the map's (``meta.range``) when known.

    Args:
        weight: its weight in eq. 8.
        margin: width of the band near each limit where the field acts [rad].
        lower, upper: (N,) limits [rad].
    """

    name = "joint_limits"

    def __init__(self, lower, upper, weight: float = 1.0, margin: float = 0.1) -> None:
        super().__init__(weight)
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self.margin = float(margin)

    def pack(self, pack, cmap, hand, smooth):
        if self.weight <= 0:
            return False
        pack.weights[3] = self.weight
        pack.lower, pack.upper, pack.margin = self.lower, self.upper, self.margin
        pack.limits_on_posture = self.on_posture(hand, smooth)
        return True

    def on_posture(self, hand: str, smooth: bool) -> bool:
        """Whether the planner evaluates the field on the posture itself: on the exact body,
        and with the hand sensed and the smooth step: the motor vector is known exactly, like
        the sensed hand;
        the sampled form (eq. 4) acts up to a few sigma outside its band, where the step's
        curvature of the barrier is zero, and makes the descent zig-zag there."""
        return hand == "exact" or (smooth and hand == "sensed")

    def value_at(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value (...) and gradient (..., N) at postures mu (..., N)."""
        bl, dl = barrier(mu - self.lower, self.margin)
        bu, du = barrier(self.upper - mu, self.margin)
        return (bl + bu).sum(-1), dl - du

    def samples(self, cmap, index, ctx):
        return self.value_at(cmap.motor[index])[0]

    def exact(self, robot, mu, ctx):
        v, g = self.value_at(mu)
        return float(v), g

    def curvature(self, jacobian, mu, ctx):
        """diag(1 / margin^2) on the joints inside a margin band (the barrier's b'')."""
        inside = (mu - self.lower < self.margin) | (self.upper - mu < self.margin)
        return np.diag(inside / self.margin**2)


class RepulsionField(Field):
    """Repulsion from a configuration mu_hat (section 5): eps_rep = g(|mu - mu_hat|^2).

    g(s) = exp(-s / (2 width^2)), monotonically decreasing; width [rad].
    """

    name = "repulsion"

    def __init__(self, posture, weight: float = 1.0, width: float = 0.3) -> None:
        super().__init__(weight)
        self.posture = np.asarray(posture, float)
        self.width = float(width)

    def pack(self, pack, cmap, hand, smooth):
        if self.weight <= 0:
            return False
        pack.weights[4] = self.weight
        pack.repulse = np.r_[self.posture, self.width]
        return True

    def value_at(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = mu - self.posture
        g = np.exp(-(d * d).sum(-1) / (2 * self.width**2))
        return g, -g[..., None] * d / self.width**2

    def samples(self, cmap, index, ctx):
        return self.value_at(cmap.motor[index])[0]

    def exact(self, robot, mu, ctx):
        v, g = self.value_at(mu)
        return float(v), g


class PostureField(Field):
    """Attraction to the virtual target's posture on a navigation route:
    eps_pos = 1/2 |mu - mu_v(t)|^2 [rad^2] while ``ctx.virtual_posture`` is set, else 0.

    Samples: e_i = 1/2 |mu_i - mu_v|^2. It makes the descent follow the route the navigation
    field found (the hand target alone leaves the arm's redundancy free to cut corners).
    """

    name = "posture"

    def pack(self, pack, cmap, hand, smooth):
        if self.weight <= 0:
            return False
        pack.weights[5] = self.weight
        return True

    def samples(self, cmap, index, ctx):
        if ctx.virtual_posture is None:
            return np.zeros(np.shape(index))
        d = cmap.motor[index] - ctx.virtual_posture
        return 0.5 * (d * d).sum(-1)

    def exact(self, robot, mu, ctx):
        if ctx.virtual_posture is None:
            return 0.0, np.zeros_like(mu)
        d = mu - ctx.virtual_posture
        return 0.5 * float(d @ d), d

    def curvature(self, jacobian, mu, ctx):
        return None if ctx.virtual_posture is None else np.eye(mu.size)

    def map_value_and_gradient(self, cmap, mu, code, ctx, form="exact"):
        return self.exact(None, mu, ctx)
