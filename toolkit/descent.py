"""The descent of eq. 5 in the additive fields on the map (section 4 of the paper).

:class:`GradientDescent` holds what one planner's steps need: the robot, the map, the weighted
fields, the settings (:class:`PlannerSettings`), the joint box and the gain. Each step fills
the step state (:class:`cortical.fields.Context`: the sensed hand and its Jacobian, the
population code and the map's forward model, once per step, :meth:`GradientDescent.state`)
and takes one Euler step (:meth:`GradientDescent.step`) on one of two back ends: the numpy
step (the reference) or the compiled step (:class:`cortical.step.CompiledStep`, one kernel
call per step, or a target's steps in one call), which agree to rounding. The descent
(:meth:`GradientDescent.descent`, a generator that yields each step it needs) moves the
virtual target (:mod:`cortical.virtual_target`) to each target in turn and records its samples
in a :class:`Descent`.

The gain gamma of eq. 5 defaults to :func:`auto_gain` at the start posture of each target.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .errors import NoPathError, SpecError
from .fields import Context, Field
from .map import CorticalMap
from .step import CompiledStep, Segment, compiles
from .task import GRADIENT_FORMS, HAND_MODES, TargetSpec
from .timing import TimingSettings
from .virtual_target import RouteTarget, VirtualTarget

__all__ = ["PlannerSettings", "Descent", "GradientDescent", "auto_gain", "joint_box",
           "EXPLICIT_FACTOR", "SMOOTH_FACTOR", "STALL_STEPS"]


@dataclass(frozen=True)
class PlannerSettings:
    """Settings of the planner (the task file's timing and mode keys).

    Attributes:
        dt: time step [s]; duration: virtual target travel time per target [s];
        hold: extra time to settle after each target [s] (with ``refine`` and the hand
        sensed or exact it ends once the exact hand is on the target within the tolerances,
        or its error stalls: came down by less than one tolerance over STALL_STEPS steps);
        gain: gamma of eq. 5 [1/(s m^2)], None = :func:`auto_gain` at the start posture
        (Gauss-Newton, factor SMOOTH_FACTOR, with ``smooth``; the Hessian, factor
        EXPLICIT_FACTOR, without); max_step: largest joint step per dt [rad];
        profile: "minimum_jerk" or "linear"; hand: "map", "sensed" or "exact";
        gradient: "exact" or "paper"; refine: damped least squares at the end;
        tolerance: success radius [m]; orientation_tolerance [rad]; restarts: when the
        refinement does not converge, restarts from this many of the map's candidate postures
        (:mod:`cortical.inverse`) and as many random postures; seed: their random draws.
        candidates: whether those restarts include the map's candidate postures (False:
        random postures only, the budget a map-free solver gets).
        smooth: the semi-implicit descent step (:meth:`Planner.step`) and the refinement's
        correction blended into the descent's last stretch (one continuous path); False: the
        explicit step and the correction appended as its own joint-space segment (the
        behaviour before both, kept for comparisons).
        compiled: the compiled descent (:mod:`cortical.step`: a target's steps in one numba
            call, or one call per step where a field needs Python at every step) where it
            applies (a k-nearest map, hand map or sensed); False: the numpy step, the
            reference (both agree to rounding).
        timing: :class:`cortical.timing.TimingSettings`, how the planned path is timed
            (control rate, limits, jerk).
    """

    dt: float = 0.01
    duration: float = 2.0
    hold: float = 1.0
    gain: float | None = None
    max_step: float = 0.05
    profile: str = "minimum_jerk"
    hand: str = "sensed"
    gradient: str = "exact"
    refine: bool = True
    tolerance: float = 1e-3
    orientation_tolerance: float = 0.01
    restarts: int = 8
    candidates: bool = True
    seed: int = 0
    settle: float = 1e-6
    smooth: bool = True
    compiled: bool = True
    timing: TimingSettings = TimingSettings()

    def __post_init__(self):
        # task files are validated when they load (cortical.task): a bad value here is a
        # programming error, not bad input
        if self.hand not in HAND_MODES:
            raise ValueError(f"hand must be one of {HAND_MODES}, got {self.hand!r}")
        if self.gradient not in GRADIENT_FORMS:
            raise ValueError(f"gradient must be one of {GRADIENT_FORMS}, got {self.gradient!r}")
        for k in ("dt", "duration", "max_step", "tolerance"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{k} must be a positive number, got {v!r}")


@dataclass
class Descent:
    """The samples of one descent (:meth:`Planner.descend`), before its record.

    times (K,) [s], postures (K, N) [rad], virtual_targets (K, 3) [m], potentials (K,) as
    lists; segments: (start, goal) hand positions per target; routes / route_objects: the
    navigation's routes (records and objects); no_path: the navigation's message when it found
    none; stretch: index of the first sample of the last target's stretch; steps; seconds
    (wall) and cpu_seconds of the descent; refine: what the refinement tail did;
    waypoint_refines: what it did at each waypoint whose hold ended off it;
    navigation_seconds: the navigator's time (its searches, found or not) [s].
    """

    start_rotation: np.ndarray | None
    times: list = field(default_factory=list)
    postures: list = field(default_factory=list)
    virtual_targets: list = field(default_factory=list)
    potentials: list = field(default_factory=list)
    segments: list = field(default_factory=list)
    routes: list = field(default_factory=list)
    route_objects: list = field(default_factory=list)
    no_path: str | None = None
    stretch: int = 0
    steps: int = 0
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    refine: dict = field(default_factory=dict)
    refine_cpu_seconds: float = 0.0
    waypoint_refines: list = field(default_factory=list)
    navigation_seconds: float = 0.0


# auto_gain's factor: the explicit step's (stable below 2) and the semi-implicit step's
EXPLICIT_FACTOR = 0.8
SMOOTH_FACTOR = 3.0
# with the refinement on, the hold ends when the hand's error came down by less than one
# tolerance over the last STALL_STEPS steps: the descent has stalled (a local minimum, a
# target out of reach); the refinement finishes (an error relative to itself would stop a hand
# still sliding along the boundary towards an unreachable target)
STALL_STEPS = 10


def _hessian(robot, fields: list[Field], ctx: Context) -> np.ndarray:
    """(N, N) Hessian of the weighted ``fields`` on the exact body at ctx.mu: central
    differences of their exact gradients."""
    mu = ctx.mu
    n = mu.size
    h = 1e-5
    H = np.zeros((n, n))
    if not fields:
        return H
    for j in range(n):
        grads = []
        for sgn in (1.0, -1.0):
            m = mu.copy()
            m[j] += sgn * h
            g = np.zeros(n)
            for f in fields:
                sub = Context(t=ctx.t, mu=m, virtual_target=ctx.virtual_target,
                              start=ctx.start, target_rotation=ctx.target_rotation,
                              start_rotation=ctx.start_rotation,
                              virtual_posture=ctx.virtual_posture)
                g += f.weight * f.exact(robot, m, sub)[1]
            grads.append(g)
        H[:, j] = (grads[0] - grads[1]) / (2 * h)
    return H


def auto_gain(robot, fields: list[Field], ctx: Context, dt: float, factor: float = 0.8,
              gauss_newton: bool = False) -> float:
    """Default gamma of eq. 5: factor / (dt lambda_max(H)), H the curvature of the weighted
    potential on the exact body at the context's posture (the fields that are zero far from
    contact left out: max_step bounds the steps near it).

    * ``gauss_newton`` False: H is the Hessian (central differences of the exact gradients;
      the target field's part is J^T J). Explicit Euler then contracts the stiffest direction
      by ``factor`` per step (stable below 2) and the hand tracks the virtual target closely.
    * ``gauss_newton`` True: H is the curvature the semi-implicit step uses itself (each
      field's Gauss-Newton :meth:`cortical.fields.Field.curvature` with the exact Jacobian;
      central differences for a field without one): one Jacobian instead of 2N gradients.
      That step contracts the stiffest direction of its quadratic model by 1 / (1 + factor),
      for any factor, and the weaker ones faster the larger it is.

    Steps are still capped at ``max_step``."""
    mu = ctx.mu
    n = mu.size
    smooth_fields = [f for f in fields if not f.contact]
    if gauss_newton:
        J = robot.observe_jacobian(mu)[1]
        H = np.zeros((n, n))
        rest = []
        for f in smooth_fields:
            c = f.curvature(J, mu, ctx)
            if c is None:
                rest.append(f)
            else:
                H += f.weight * c
        H += _hessian(robot, rest, ctx)
    else:
        H = _hessian(robot, smooth_fields, ctx)
    lam = float(np.max(np.abs(np.linalg.eigvalsh(0.5 * (H + H.T)))))
    return factor / (dt * max(lam, 1e-6))


def joint_box(robot, cmap: CorticalMap | None) -> tuple[np.ndarray, np.ndarray]:
    """The joint box the descent stays in: the map's range within the URDF limits."""
    lo, hi = robot.lower.copy(), robot.upper.copy()
    if cmap is not None and "range" in cmap.meta:
        lo = np.maximum(robot.limits_lower, np.asarray(cmap.meta["range"]["lower"]))
        hi = np.minimum(robot.limits_upper, np.asarray(cmap.meta["range"]["upper"]))
    return lo, hi


class GradientDescent:
    """The descent of eq. 5 for one planner: its step state, gain and steps, and the descent
    through the targets (:meth:`descent`). :class:`cortical.planner.Planner` finishes and
    records it.

    Args:
        robot: the :class:`cortical.robot.Robot`.
        cmap: the :class:`cortical.map.CorticalMap` (may be None with hand="exact").
        fields: weighted fields (eq. 8).
        settings: :class:`PlannerSettings`.
        navigator: None for the straight virtual target, or a callable (mu, target, lower,
            upper) -> :class:`cortical.navigation.Route` (the navigation field's way there),
            which the virtual target then follows.

    Attributes:
        segment_runs: with the compiled step, run each target's steps in one kernel call
            where that applies (:meth:`cortical.step.CompiledStep.run_segment`; default
            True); False: a kernel call per step. Both take the same steps (tested); the
            switch is for benchmarks and tests.
    """

    def __init__(self, robot, cmap: CorticalMap | None, fields: list[Field],
                 settings: PlannerSettings, navigator=None) -> None:
        if cmap is None and settings.hand != "exact":
            raise SpecError(f"{settings.hand} needs a map, and none was given (or use hand: "
                            "exact)", key="hand", got=settings.hand)
        self.robot = robot
        self.cmap = cmap
        self.fields = list(fields)
        self.settings = settings
        self.navigator = navigator
        self.lower, self.upper = joint_box(robot, cmap)
        self._damping, self._previous = 1.0, None  # the smooth step's gain control
        self.gain = settings.gain
        self._auto_gain = settings.gain is None
        if cmap is not None and settings.hand != "exact":
            for f in self.fields:
                f.prepare(cmap)
        self._compiled = None
        # a target's steps in one compiled call where that applies (_runs); off: a kernel
        # call per step (the same steps: tested)
        self.segment_runs = True
        if settings.compiled and compiles(cmap, settings.hand):
            self._compiled = CompiledStep(robot, cmap, self.fields, hand=settings.hand,
                                          gradient=settings.gradient, smooth=settings.smooth,
                                          max_step=settings.max_step, lower=self.lower,
                                          upper=self.upper)

    # ------------------------------------------------------------------ one step
    def potential(self, mu: np.ndarray, ctx: Context) -> tuple[float, np.ndarray]:
        """Total weighted potential and its gradient (N,) at mu, as the settings evaluate it."""
        value, grad, _ = self._terms(mu, ctx)
        return value, grad

    def state(self, mu: np.ndarray, ctx: Context):
        """Fill the step state ``ctx`` at mu, once per step: the sensed observables and their
        exact Jacobian (hand sensed or exact), the population code and the map's forward
        model with its derivative (first-order maps, or the hand sensed). Returns the code
        (None on the exact body)."""
        s = self.settings
        ctx.mu = mu
        if s.hand in ("sensed", "exact"):
            ctx.sensed, ctx.sensed_jacobian = self.robot.observe_jacobian(mu)
        ctx.predicted = ctx.predicted_jacobian = ctx.code = None
        if self.cmap is None or s.hand == "exact":
            return None
        code = ctx.code = self.cmap.population_code(mu)
        if self.cmap.first_order or s.hand == "sensed":
            ctx.predicted, ctx.predicted_jacobian = self.cmap.forward_jacobian(
                mu, code, compiled=s.compiled)
        return code

    def _terms(self, mu: np.ndarray, ctx: Context
               ) -> tuple[float, np.ndarray, np.ndarray | None]:
        """Potential, gradient (N,) and the weighted Hessian (N, N) or None: the stiff
        fields' and, with ``smooth``, every field's Gauss-Newton curvature (numpy step).

        A field is evaluated on the posture (its exact form) when it says so
        (:meth:`cortical.fields.Field.on_posture`: on the exact body, ``evaluate: exact``, the
        joint limits with the hand sensed and ``smooth``), else on the map."""
        s = self.settings
        code = self.state(mu, ctx)
        value, grad = 0.0, np.zeros_like(mu)
        stiff = None
        for f in self.fields:
            if f.stiff:
                v, g, H = f.terms(mu)
                stiff = f.weight * H if stiff is None else stiff + f.weight * H
            elif code is None or f.on_posture(s.hand, s.smooth):
                v, g = f.exact(self.robot, mu, ctx)
            else:
                v, g = f.map_value_and_gradient(self.cmap, mu, code, ctx, s.gradient)
            value += f.weight * v
            grad += f.weight * g
        if s.smooth:
            curv = self._curvature(mu, ctx)
            if curv is not None:
                stiff = curv if stiff is None else stiff + curv
        return value, grad, stiff

    def _curvature(self, mu: np.ndarray, ctx: Context) -> np.ndarray | None:
        """The weighted Gauss-Newton curvature (N, N) of the fields that have one (target,
        parallelism, joint limits, posture), with the exact Jacobian when the hand is sensed
        and the map's (first-order maps) otherwise; None when none applies."""
        J = ctx.sensed_jacobian
        if J is None and self.cmap is not None and self.cmap.first_order:
            J = ctx.predicted_jacobian
        total = None
        for f in self.fields:
            if f.weight <= 0 or f.stiff:
                continue
            c = f.curvature(J, mu, ctx)
            if c is not None:
                total = f.weight * c if total is None else total + f.weight * c
        return total

    def step(self, mu: np.ndarray, ctx: Context) -> tuple[np.ndarray, float, np.ndarray]:
        """One Euler step of eq. 5; returns (new mu, potential, applied step).

        dmu = -(I / (gain dt) + H)^-1 grad eps, semi-implicit in H, the Gauss-Newton
        curvature of the stiff fields (obstacle and self-collision repulsion, see
        :class:`cortical.obstacles.SphereObstacleField`) and, with ``smooth`` (the default),
        of the target, parallelism, joint-limit and posture fields too: a step then never
        overshoots the minimum of the fields' local quadratic model, so the descent does not
        oscillate where a field is stiffer than the gain was chosen for (the joint-limit
        barrier's band, a stretched arm); and a step that turns back on the previous one
        halves the gain for the next (recovering by 10 % per step), so the descent settles at
        a balance of fields instead of chattering there. Without stiff fields and ``smooth``
        off it is the explicit step dmu = -gain dt grad eps of eq. 5."""
        if self._compiled is not None:
            self.prepare_step(mu, ctx)
            self._compiled.run()
            return self.stepped()
        value, grad, H = self._terms(mu, ctx)
        k = self.gain * self.settings.dt * self._damping
        if H is not None and np.any(H):
            dmu = -np.linalg.solve(np.eye(len(mu)) / k + H, grad)
        else:
            dmu = -k * grad
        peak = np.max(np.abs(dmu))
        if peak > self.settings.max_step:
            dmu *= self.settings.max_step / peak
        new = np.clip(mu + dmu, self.lower, self.upper)
        applied = new - mu
        if self.settings.smooth:
            # a step that turns back on the previous one halves the gain, which then recovers
            # by 10 % per step: the descent cannot chatter between two postures at a
            # balance of fields (a local minimum, a contact), it settles there
            if self._previous is not None and float(applied @ self._previous) < 0:
                self._damping = max(self._damping * 0.5, 1e-3)
            else:
                self._damping = min(self._damping * 1.1, 1.0)
            self._previous = applied
        return new, value, applied

    def stepped(self) -> tuple[np.ndarray, float, np.ndarray]:
        """The compiled step just run (:meth:`step`, or :func:`cortical.step.step_many` for
        many planners): its (new mu, potential, applied step), with the gain control's state
        updated."""
        new, value, applied, self._damping = self._compiled.finish()
        if self.settings.smooth:
            self._previous = applied
        return new, value, applied

    def prepare_step(self, mu: np.ndarray, ctx: Context) -> None:
        """Fill the compiled step's arguments for a step at mu (its kernel runs later, alone or
        batched with other planners' steps)."""
        self._compiled.prepare(mu, ctx, self.gain * self.settings.dt, self._damping,
                               self._previous)

    def _target_error(self, mu: np.ndarray, target: TargetSpec) -> float:
        """The exact hand's error at mu in units of the tolerances: the larger of the position
        error / ``tolerance`` and (with a target rotation) the angle / ``orientation_tolerance``
        (<= 1: on the target)."""
        s = self.settings
        if target.rotation is None:
            x = self.robot.hand_position(mu)
            return float(np.linalg.norm(x - target.position)) / s.tolerance
        pose = self.robot.hand_pose(mu)
        angle = float(np.linalg.norm(pin.log3(pose.rotation.T @ target.rotation)))
        return max(float(np.linalg.norm(pose.translation - target.position)) / s.tolerance,
                   angle / s.orientation_tolerance)

    def hand_estimate(self, mu: np.ndarray) -> np.ndarray:
        """The hand position as the planner's hand mode sees it, (3,) [m]."""
        if self.settings.hand == "map":
            return self.cmap.forward(mu)[:3]
        return self.robot.hand_position(mu)

    def descend(self, start: np.ndarray, targets: list[TargetSpec] | tuple) -> Descent:
        """The descent of eq. 5 from ``start`` through ``targets``: per target, the virtual
        target (straight, or along the navigation field's route) and the steps until the
        posture settles after the move. Returns the :class:`Descent` (its samples)."""
        run = self.descent(start, targets)
        try:
            mu, ctx = next(run)
            while True:
                mu, ctx = run.send(self.step(mu, ctx))
        except StopIteration as stop:
            return stop.value

    def descent(self, start: np.ndarray, targets: list[TargetSpec] | tuple):
        """The descent as a generator: it yields (mu, ctx) for each step it needs and is sent
        the step's (new mu, potential, applied step); it returns the :class:`Descent`.
        :meth:`descend` sends it :meth:`step`; :func:`cortical.batch.plan_many` runs many in
        lockstep with one compiled call per step for all of them."""
        s = self.settings
        mu, d = self._begin(start)
        t0, c0 = time.perf_counter(), time.process_time()
        t = 0.0
        # with the refinement to finish, the hold ends once the hand (sensed or exact) is on
        # the target within the tolerances; the open loop (the map's hand) holds until it
        # settles
        on_target = s.refine and s.hand != "map"
        for index, target in enumerate(targets):
            if index and on_target:  # the waypoint before: the exact body finishes it
                mu, t = self._pass_waypoint(d, targets[index - 1], mu, t)
            d.stretch = len(d.postures) - 1
            x0 = self.hand_estimate(mu)
            goal = np.asarray(target.position, float)
            d.segments.append((x0, goal))
            leg = self._leg(d, mu, x0, target, index, len(targets))
            if leg is None:  # the navigation found no way there
                break
            vt, route, duration = leg
            ctx = Context(t=0.0, mu=mu, virtual_target=x0, start=np.asarray(start, float),
                          start_rotation=d.start_rotation, hand=s.hand)
            if self._auto_gain:
                self._choose_gain(ctx, mu, target, route)
            n_move = int(round(duration / s.dt))
            n_max = n_move + int(round(s.hold / s.dt))
            local = [k * s.dt for k in range(1, n_max + 1)]
            # the virtual target at every step, computed at once; a route's last stretch is
            # the hand target itself, the posture field holding the route's goal posture
            # (whose hand is on the target, at the goal's clearance: a redundant arm would
            # otherwise drift along its null space)
            track = vt.track(local if route is None else local[:n_move])
            if self._runs:  # all the steps of this target in one compiled call
                mu, t = self._run_segment(d, mu, ctx, target, route, goal, n_move, n_max, t,
                                          *track, on_target)
                continue
            mu, t = yield from self._steps(d, mu, ctx, target, route, n_move, local, t, track,
                                           on_target)
        d.seconds = time.perf_counter() - t0
        d.cpu_seconds = time.process_time() - c0
        return d

    def _begin(self, start: np.ndarray) -> tuple[np.ndarray, Descent]:
        """A descent's start: the gain control and the activation reset, the start posture
        (N,) [rad] clipped to the box, and the :class:`Descent` holding its first sample."""
        self._damping, self._previous = 1.0, None
        if self._compiled is not None:
            self._compiled.reset()
        elif self.cmap is not None:
            self.cmap.reset_activation()
        robot = self.robot
        mu = np.clip(np.asarray(start, float), self.lower, self.upper)
        start_rot = robot.hand_pose(mu).rotation.copy() if robot.has_orientation else None
        d = Descent(start_rotation=start_rot, times=[0.0], postures=[mu.copy()],
                    virtual_targets=[self.hand_estimate(mu)], potentials=[np.nan])
        return mu, d

    def _leg(self, d: Descent, mu: np.ndarray, x0: np.ndarray, target: TargetSpec,
             index: int, count: int):
        """The virtual target to ``target`` (the ``index``-th of ``count``) from mu, hand x0
        (3,) [m]: (the virtual target, the navigation's route or None, its duration [s]); a
        straight line without a navigator, else along the route the navigator found (kept in
        ``d``). None when the navigator found no way (``d.no_path`` says why)."""
        s = self.settings
        if self.navigator is None:
            R0 = self.robot.hand_pose(mu).rotation.copy() if target.rotation is not None else None
            goal = np.asarray(target.position, float)
            vt = VirtualTarget(x0, goal, s.duration, s.profile, R0, target.rotation)
            return vt, None, s.duration
        t_nav = time.perf_counter()
        try:
            route = self.navigator(mu, target, self.lower, self.upper)
        except NoPathError as exc:
            d.no_path = exc.message
            if count > 1:  # which of the targets
                which = f"waypoint {index + 1}" if index < count - 1 else "the last target"
                d.no_path = f"{which} (of {count} targets): {exc.message}"
            return None
        finally:
            d.navigation_seconds += time.perf_counter() - t_nav
        # the route's peak joint speed (1.875 L / T for minimum jerk) stays below half the
        # step cap
        duration = max(s.duration, 3.75 * route.length * s.dt / s.max_step)
        vt = RouteTarget(self.robot, route.postures, duration, target.rotation)
        d.route_objects.append(route)
        d.routes.append({**route.info, "length": route.length, "duration": duration,
                         "postures": route.postures.tolist()})
        return vt, route, duration

    def _choose_gain(self, ctx: Context, mu: np.ndarray, target: TargetSpec, route) -> None:
        """:func:`auto_gain` at the start of a target's stretch (the hand on its virtual
        target, the posture field at mu along a route)."""
        s = self.settings
        ctx.virtual_target = self.robot.hand_position(mu)
        ctx.target_rotation = target.rotation
        ctx.virtual_posture = mu.copy() if route is not None else None
        self.gain = (auto_gain(self.robot, self.fields, ctx, s.dt, SMOOTH_FACTOR, True)
                     if s.smooth else
                     auto_gain(self.robot, self.fields, ctx, s.dt, EXPLICIT_FACTOR))

    def _steps(self, d: Descent, mu: np.ndarray, ctx: Context, target: TargetSpec, route,
               n_move: int, local: list, t: float, track: tuple, on_target: bool):
        """One target's steps, one yield each (see :meth:`descent`), recorded into ``d``: the
        move along the virtual target's ``track`` (positions, rotations, postures) over
        ``n_move`` steps, then the hold until the posture settles, the hand is on the target
        (``on_target``) or its error stalls. Returns (the last posture, the clock [s])."""
        s = self.settings
        positions, rotations, postures = track
        goal = np.asarray(target.position, float)
        errors = []  # the hold's target errors (on_target)
        for k in range(1, len(local) + 1):
            ctx.t, ctx.mu = local[k - 1], mu
            if route is not None and k > n_move:
                ctx.virtual_target, ctx.virtual_posture = goal, route.goal
                ctx.target_rotation = target.rotation
            else:
                ctx.virtual_target = positions[k - 1]
                ctx.target_rotation = None if rotations is None else rotations[k - 1]
                ctx.virtual_posture = None if postures is None else postures[k - 1]
            mu, value, dmu = yield mu, ctx
            t += s.dt
            d.steps += 1
            d.times.append(t)
            d.postures.append(mu)  # a new array each step (never written to)
            d.virtual_targets.append(ctx.virtual_target)  # (3,) rows, never written to
            d.potentials.append(value)
            if k > n_move:
                if np.max(np.abs(dmu)) < s.settle:
                    break
                if on_target:
                    errors.append(self._target_error(mu, target))
                    if errors[-1] <= 1.0 or (len(errors) > STALL_STEPS and errors[-1]
                                             > errors[-1 - STALL_STEPS] - 1.0):
                        break
        return mu, t

    @property
    def _runs(self) -> bool:
        """Whether a target's descent runs in one compiled call
        (:meth:`cortical.step.CompiledStep.run_segment`): the compiled step, every field
        compiled or with a quiet rule (:meth:`cortical.fields.Field.quiet_gate`), and the hand
        the map's or sensed on the compiled chain."""
        return self._compiled is not None and self._compiled.runs and self.segment_runs

    def _run_segment(self, d: Descent, mu: np.ndarray, ctx: Context, target: TargetSpec,
                     route, goal: np.ndarray, n_move: int, n_max: int, t: float,
                     positions: np.ndarray, rotations: np.ndarray | None,
                     postures: np.ndarray | None, on_target: bool) -> tuple[np.ndarray, float]:
        """One target's steps in one compiled call, recorded into ``d`` as the step loop of
        :meth:`descent` records them; returns the last posture and the clock [s]."""
        s = self.settings
        N = len(mu)
        targets = np.empty((n_max, 3))
        rots = np.zeros((n_max, 9))
        has_rot = np.zeros(n_max, np.int64)
        posts = np.zeros((n_max, N))
        has_post = np.zeros(n_max, np.int64)
        m = len(positions)
        targets[:m] = positions
        if rotations is not None:
            rots[:m] = np.reshape(rotations, (m, 9))
            has_rot[:m] = 1
        if postures is not None:
            posts[:m] = postures
            has_post[:m] = 1
        if route is not None:  # the last stretch: the hand target and the route's goal posture
            targets[m:] = goal
            if target.rotation is not None:
                rots[m:] = np.reshape(target.rotation, 9)
                has_rot[m:] = 1
            posts[m:] = route.goal
            has_post[m:] = 1
        # fresh writable arrays: the kernel has one compiled form for all of them
        goal_rot = (np.full((3, 3), np.nan) if target.rotation is None
                    else np.array(target.rotation, float))
        seg = Segment(targets, rots, has_rot, posts, has_post, int(n_move), float(s.dt),
                      float(t), float(s.settle), bool(on_target), np.array(goal, float),
                      goal_rot, float(s.tolerance), float(s.orientation_tolerance), STALL_STEPS)
        run = self._compiled.run_segment(mu, ctx, self.gain * s.dt, self._damping,
                                         self._previous, seg)
        self._damping, self._previous = run.damping, run.previous
        d.steps += run.steps
        d.times.extend(run.times.tolist())
        d.postures.extend(run.postures)  # rows of one new array, never written to
        d.virtual_targets.extend(targets[:run.steps])
        d.potentials.extend(run.potentials.tolist())
        if run.steps:
            return run.postures[-1], float(run.times[-1])
        return mu, t


    def _pass_waypoint(self, d: Descent, target: TargetSpec, mu: np.ndarray, t: float
                       ) -> tuple[np.ndarray, float]:
        """Where a waypoint's hold ended: the posture and time to go on from to the next
        target. The descent alone goes on from where it is; the planner finishes the waypoint
        on the exact body first (:meth:`cortical.planner.Planner._pass_waypoint`)."""
        return mu, t
