"""Planning by gradient descent in additive fields on the map (sections 4 and 5 of the paper).

One planner, three settings (no separate code paths):

* ``hand``: where the target field takes the hand position from.
    - ``map``: the map's forward model (eq. 3), the paper's open loop;
    - ``sensed``: the robot's exact forward kinematics (proprioception), while the map still
      gives the direction of descent;
    - ``exact``: the exact body: every field evaluated with Pinocchio's kinematics and
      Jacobians, the reference every benchmark compares to.
* ``gradient``: ``exact`` (eq. 7 first form, with mu_bar) or ``paper`` (eq. 6).
* ``refine``: a final damped-least-squares correction on the exact model.

A virtual target x_v(t) moves from the initial hand position to each target along a smooth
profile (minimum jerk by default) over ``duration`` seconds, then holds for up to ``hold``
seconds while the posture settles (less, when the refinement is to finish and the hand is on
the target or stalls). The descent integrates eq. 5 with Euler steps, explicit
mu <- clip(mu - gain * dt * grad eps(mu), box) or (the default, ``smooth``) semi-implicit in
the fields' curvature (:meth:`Planner.step`), each step capped at ``max_step`` [rad].
A target out of reach ends with the hand on the workspace boundary closest to it (the
projected descent slides along the joint box); the residual is reported.

The record (:class:`PlanResult`): the descent's samples at its own timing are the plan
(``planned``); the trajectory (``trajectory``) is that path timed to the robot's velocity,
acceleration and jerk limits at the task's control rate (:mod:`cortical.timing`), with each
sample's planned time. A trajectory over a limit is not reported reached.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np
import pinocchio as pin

from .fields import (
    Context,
    Field,
    JointLimitField,
    ParallelismField,
    PostureField,
    RepulsionField,
    TargetField,
)
from .inverse import refine
from .map import CorticalMap
from .navigation import NoPathError, RouteTarget
from .step import CompiledStep, Segment, compiles
from .task import GRADIENT_FORMS, HAND_MODES, TargetSpec, Task
from .timing import Limits, TimingSettings, kinematic_report, parameterize, path_length, retime
from .trajectory import Trajectory

__all__ = [
    "PlannerSettings",
    "PlanResult",
    "PlanSummary",
    "Planner",
    "Descent",
    "VirtualTarget",
    "minimum_jerk",
    "build_fields",
    "refine",
    "summarize",
    "plan_task",
    "task_planner",
    "with_task_meta",
    "settings_from_task",
    "uses_navigation",
    "auto_gain",
]


def minimum_jerk(tau: np.ndarray | float) -> np.ndarray | float:
    """Minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on tau in [0, 1] (clipped)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


@dataclass(frozen=True)
class VirtualTarget:
    """x_v(t): from ``start`` [m] to ``goal`` [m] over ``duration`` [s], then holds.

    With rotations, the rotation moves along the geodesic R0 exp(s log(R0^T RT)).
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float
    profile: str = "minimum_jerk"
    start_rotation: np.ndarray | None = None
    goal_rotation: np.ndarray | None = None
    _log: np.ndarray | None = field(default=None, repr=False, compare=False)

    def progress(self, t: float) -> float:
        tau = min(max(t / self.duration, 0.0), 1.0)
        if self.profile != "minimum_jerk":
            return tau
        return tau**3 * (10 - 15 * tau + 6 * tau**2)  # minimum_jerk(tau), on a float

    def position(self, t: float) -> np.ndarray:
        return self.start + (self.goal - self.start) * self.progress(t)

    def track(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, None]:
        """The target at many times (T,) [s] at once: positions (T, 3) [m], rotations
        (T, 3, 3) (None without a goal rotation) and postures (None: it moves the hand only),
        what :meth:`position` and :meth:`rotation` give at each time (to rounding)."""
        tau = np.clip(np.asarray(times, float) / self.duration, 0.0, 1.0)
        s = minimum_jerk(tau) if self.profile == "minimum_jerk" else tau
        positions = self.start + (self.goal - self.start) * s[:, None]
        if self.goal_rotation is None:
            return positions, None, None
        if self.start_rotation is None:
            return positions, np.broadcast_to(self.goal_rotation, (len(s), 3, 3)), None
        from scipy.spatial.transform import Rotation

        steps = Rotation.from_rotvec(s[:, None] * self._turn()).as_matrix()
        return positions, self.start_rotation @ steps, None

    def _turn(self) -> np.ndarray:
        """log3(R0^T RT) (3,) [rad], computed once."""
        if self._log is None:
            object.__setattr__(self, "_log", pin.log3(self.start_rotation.T @ self.goal_rotation))
        return self._log

    def rotation(self, t: float) -> np.ndarray | None:
        if self.goal_rotation is None:
            return None
        if self.start_rotation is None:
            return self.goal_rotation
        return self.start_rotation @ pin.exp3(self._turn() * self.progress(t))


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


@dataclass(frozen=True)
class PlanSummary(Mapping):
    """The summary of a plan (typed), measured with exact forward kinematics.

    Also a read-only mapping of its fields (``summary["final_error"]``, ``"message" in
    summary``): the optional fields that are None read as absent, as in the record's JSON
    (:meth:`to_dict`, the trajectory meta's ``summary``).

    Attributes:
        reached: within the tolerance(s), the joint limits and the motion limits.
        final_error: hand position error at the end [m]; orientation_error [rad] or None;
            joint_error: with a joint goal, the largest joint's error at the end [rad] (reached
            within ``JOINT_TOLERANCE``).
        waypoint_errors: with several targets, per waypoint before the last where the executed
            trajectory passes it in order ({position [m], orientation [rad], time [s] on the
            trajectory's clock, reached}; :func:`waypoint_errors`), or None.
        path_length [m], straight_length [m], path_ratio: the hand's path against the
            straight segments through the targets; deviation: largest sideways distance [m];
        orientation_drift [rad]; limit_margin [rad] (negative: outside); within_limits.
        tolerance [m]; duration [s] of the executed trajectory; planned_duration [s].
        steps, descent_seconds, plan_seconds (descent + refinement, wall), plan_cpu_seconds,
        step_seconds (per descent step, the navigation's route searches and the waypoints'
        refinements excluded), gain,
        hand_mode, gradient, compiled,
        virtual_target ("straight" or "navigation").
        refine, timing, kinematics, planned_peaks: the records of the refinement, the
        timing, the motion-limit check and the descent's own peaks (mappings); navigation:
        the routes' records; message: why not reached; batched: plans in the lockstep batch.
    """

    reached: bool
    final_error: float
    path_length: float
    straight_length: float
    path_ratio: float
    deviation: float
    orientation_drift: float
    limit_margin: float
    within_limits: bool
    tolerance: float
    duration: float
    steps: int = 0
    descent_seconds: float = 0.0
    plan_seconds: float = 0.0
    plan_cpu_seconds: float = 0.0
    step_seconds: float = 0.0
    gain: float | None = None
    hand_mode: str = ""
    gradient: str = ""
    compiled: bool = False
    virtual_target: str = "straight"
    planned_duration: float = 0.0
    within_motion_limits: bool = True
    orientation_error: float | None = None
    joint_error: float | None = None
    waypoint_errors: list | None = None
    refine: dict | None = None
    timing: dict | None = None
    kinematics: dict | None = None
    planned_peaks: dict | None = None
    navigation: list | None = None
    message: str | None = None
    batched: int | None = None

    _OPTIONAL: ClassVar[tuple[str, ...]] = ("orientation_error", "joint_error",
                                            "waypoint_errors",
                                            "navigation", "message", "batched")

    @classmethod
    def from_dict(cls, d: Mapping) -> PlanSummary:
        """From the record's mapping (:meth:`to_dict`); an unknown key is a TypeError."""
        return cls(**d)

    def to_dict(self) -> dict:
        """The JSON-ready mapping (optional fields left out when None)."""
        return {k: v for k, v in self.items()}

    def __getitem__(self, key: str):
        if key not in self.__dataclass_fields__ or key.startswith("_"):
            raise KeyError(key)
        value = getattr(self, key)
        if value is None and key in self._OPTIONAL:
            raise KeyError(key)
        return value

    def __iter__(self):
        return (k for k in self.__dataclass_fields__ if not k.startswith("_") and
                (k not in self._OPTIONAL or getattr(self, k) is not None))

    def __len__(self) -> int:
        return sum(1 for _ in self)


@dataclass(frozen=True)
class PlanResult:
    """What the planner returns: the trajectory, its summary and whether it succeeded.

    ``trajectory`` is the executed motion (timed to the robot's limits at the control rate);
    ``planned`` the descent's own samples at its own timing (``dt`` apart)."""

    trajectory: Trajectory
    summary: PlanSummary
    reached: bool
    status: str  # "reached", "not_reached" or "no_path" ("colliding" is set by the checker)
    routes: tuple = ()  # the navigation's cortical.navigation.Route per target, if it ran
    planned: Trajectory | None = None  # the descent's own samples and timing (the plan)

    @property
    def final_error(self) -> float:
        return self.summary.final_error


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
JOINT_TOLERANCE = 1e-6  # [rad] a joint goal's end: the refinement ends on the goal as it is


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


def settings_from_task(task: Task) -> PlannerSettings:
    return PlannerSettings(
        dt=task.dt, duration=task.duration, hold=task.hold, gain=task.gain,
        max_step=task.max_step, profile=task.profile, hand=task.hand, gradient=task.gradient,
        refine=task.refine, tolerance=task.tolerance,
        orientation_tolerance=task.orientation_tolerance, restarts=task.restarts, seed=task.seed,
        timing=TimingSettings(rate=task.rate, mode=task.timing.mode, jerk=task.timing.jerk,
                              scale=task.timing.scale),
    )


def build_fields(robot, cmap: CorticalMap | None, task: Task) -> list[Field]:
    """The weighted fields of a task (eq. 8), in the order target, parallelism, joint limits,
    repulsion, obstacles. Fields with weight 0 are left out."""
    f = task.fields
    fields: list[Field] = [TargetField(f.target.weight, f.target.orientation_weight)]
    if f.parallelism is not None:
        fields.append(ParallelismField(f.parallelism.weight))
    if f.joint_limits is not None:
        lo, hi = _box(robot, cmap)
        m = f.joint_limits.margin
        for t in task.targets:  # a joint goal inside the band: the band ends at the goal
            if t.joints is not None and len(t.joints) == len(lo):
                q = np.asarray(t.joints, float)
                lo = np.minimum(lo, q - m)
                hi = np.maximum(hi, q + m)
        fields.append(JointLimitField(lo, hi, f.joint_limits.weight, m))
    if f.repulsion is not None:
        posture = robot.posture(f.repulsion.posture, key="fields.repulsion.posture",
                                file=task.file)
        fields.append(RepulsionField(posture, f.repulsion.weight, f.repulsion.width))
    if task.obstacles:
        from .obstacles import ObstacleField, SphereObstacleField
        from .scene import Scene
        from .task import ObstacleFieldFile

        o = f.obstacles or ObstacleFieldFile()
        if f.obstacles is None and uses_navigation(task, cmap):
            # the route keeps the navigation's clearance: the field guards only that
            o = ObstacleFieldFile(margin=max(task.navigation.clearance, 1e-3))
        scene = Scene(task.obstacles)
        if o.evaluate == "spheres":
            from .clearance import cover_for_map, sphere_cover

            geometry = robot.collision_geometry
            cover = sphere_cover(geometry) if cmap is None else cover_for_map(geometry, cmap)
            fields.append(SphereObstacleField(cover, scene, o.weight, o.margin))
        else:
            fields.append(ObstacleField(robot.collision_geometry, scene, weight=o.weight,
                                        margin=o.margin, cache_dir=_cache_dir(task),
                                        lazy=o.lazy, order=o.order, variance=o.variance,
                                        evaluate=o.evaluate))
    from .task import SelfCollisionFile

    sc = f.self_collision or SelfCollisionFile()  # on by default; weight 0 switches it off
    if sc.weight != 0.0 and robot.collision_geometry.self_pairs:
        from .clearance import cover_for_map, sphere_cover
        from .obstacles import SelfCollisionField

        geometry = robot.collision_geometry
        cover = sphere_cover(geometry) if cmap is None else cover_for_map(geometry, cmap)
        fields.append(SelfCollisionField(cover, sc.weight, sc.margin))
    if uses_navigation(task, cmap):
        fields.append(PostureField(task.navigation.weight))
    return [fl for fl in fields if fl.weight != 0.0]


def uses_navigation(task: Task, cmap: CorticalMap | None) -> bool:
    """Whether the task's virtual target follows the navigation field (``virtual_target``:
    ``navigation``, or ``auto`` with obstacles) rather than a straight line; it needs a map."""
    if cmap is None or task.virtual_target == "straight":
        return False
    return task.virtual_target == "navigation" or bool(task.obstacles)


def navigation_settings(task: Task):
    from .navigation import NavigationSettings

    n = task.navigation
    limits = task.fields.joint_limits
    return NavigationSettings(goals=n.goals, repairs=n.repairs, grow=n.grow,
                              clearance=n.clearance, goal_clearance=n.goal_clearance,
                              edge_step=n.edge_step, connect=n.connect,
                              shortcuts=n.shortcuts, bridge=n.bridge, seed=n.seed,
                              search=n.search, funnel=n.funnel,
                              limit_margin=limits.margin if limits is not None else 0.0)


def _cache_dir(task: Task) -> Path | None:
    if task.map_file is None:
        return None
    return task.map_file.parent


def _box(robot, cmap: CorticalMap | None) -> tuple[np.ndarray, np.ndarray]:
    """The joint box the descent stays in: the map's range within the URDF limits."""
    lo, hi = robot.lower.copy(), robot.upper.copy()
    if cmap is not None and "range" in cmap.meta:
        lo = np.maximum(robot.limits_lower, np.asarray(cmap.meta["range"]["lower"]))
        hi = np.minimum(robot.limits_upper, np.asarray(cmap.meta["range"]["upper"]))
    return lo, hi


class Planner:
    """Gradient descent of weighted fields on a map (or on the exact body).

    Args:
        robot: the :class:`cortical.robot.Robot`.
        cmap: the :class:`cortical.map.CorticalMap` (may be None with hand="exact").
        fields: weighted fields (eq. 8).
        settings: :class:`PlannerSettings`.
        validator: a check of a motion segment (times, postures) -> bool, used to reject a
            refinement that would collide.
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
                 settings: PlannerSettings, validator=None, navigator=None) -> None:
        from .errors import SpecError

        if cmap is None and settings.hand != "exact":
            raise SpecError(f"hand: {settings.hand} needs a map", key="hand", got=settings.hand)
        self.robot = robot
        self.cmap = cmap
        self.fields = list(fields)
        self.settings = settings
        self.validator = validator
        self.navigator = navigator
        self.lower, self.upper = _box(robot, cmap)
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

    # ------------------------------------------------------------------ a plan
    def timed(self, planned: Trajectory, keep=()) -> Trajectory:
        """The planned path (the descent's samples and timing) as the executed trajectory:
        timed to the robot's limits at the control rate (:func:`cortical.timing.parameterize`),
        or with ``timing.mode: planned`` the descent's own timing resampled at that rate.
        Each sample keeps its planned time (``planned_times``); the virtual target and the
        potential are the descent's at that planned time. ``keep``: indices of planned
        postures the timed path passes exactly (the waypoints)."""
        ts = self.settings.timing
        robot = self.robot
        if ts.mode == "planned":
            times, q, v, a = retime(planned.postures, planned.times, ts.rate)
            planned_t = times + planned.times[0]
        else:
            timed = parameterize(planned.postures, Limits.of(robot), ts, keep=keep)
            times, q, v, a = timed.times, timed.positions, timed.velocities, timed.accelerations
            s_plan, first = np.unique(path_length(planned.postures), return_index=True)
            planned_t = np.interp(timed.s, s_plan, planned.times[first])
        vt = None
        if planned.virtual_target is not None:
            vt = np.stack([np.interp(planned_t, planned.times, planned.virtual_target[:, i])
                           for i in range(3)], axis=1)
        pot = None
        if planned.potential is not None:
            pot = np.interp(planned_t, planned.times, planned.potential)
        return Trajectory(times, q, robot.joint_names, robot.hand_position(q), vt, pot,
                          dict(planned.meta), velocities=v, accelerations=a,
                          planned_times=planned_t)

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

    def plan(self, start: np.ndarray, targets: list[TargetSpec] | tuple) -> PlanResult:
        """Plan from posture ``start`` (N,) [rad] through ``targets`` in order: the descent
        (:meth:`descend`), the refinement tail (:meth:`refine_tail`) and the record
        (:meth:`record`)."""
        descent = self.descend(start, targets)
        self.refine_tail(descent, targets[-1])
        return self.record(descent, targets)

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
        robot = self.robot
        self._damping, self._previous = 1.0, None
        if self._compiled is not None:
            self._compiled.reset()
        elif self.cmap is not None:
            self.cmap.reset_activation()
        mu = np.clip(np.asarray(start, float), self.lower, self.upper)
        start_rot = robot.hand_pose(mu).rotation.copy() if robot.has_orientation else None
        d = Descent(start_rotation=start_rot, times=[0.0], postures=[mu.copy()],
                    virtual_targets=[self.hand_estimate(mu)], potentials=[np.nan])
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
            route = None
            duration = s.duration
            if self.navigator is not None:
                t_nav = time.perf_counter()
                try:
                    route = self.navigator(mu, target, self.lower, self.upper)
                except NoPathError as exc:
                    d.no_path = exc.message
                    if len(targets) > 1:  # which of the targets
                        which = (f"waypoint {index + 1}" if index < len(targets) - 1
                                 else "the last target")
                        d.no_path = f"{which} (of {len(targets)} targets): {exc.message}"
                    break
                finally:
                    d.navigation_seconds += time.perf_counter() - t_nav
                # the route's peak joint speed (1.875 L / T for minimum jerk) stays below
                # half the step cap
                duration = max(s.duration, 3.75 * route.length * s.dt / s.max_step)
                vt = RouteTarget(robot, route.postures, duration, target.rotation)
                d.route_objects.append(route)
                d.routes.append({**route.info, "length": route.length, "duration": duration,
                                 "postures": route.postures.tolist()})
            else:
                R0 = robot.hand_pose(mu).rotation.copy() if target.rotation is not None else None
                vt = VirtualTarget(x0, goal, s.duration, s.profile, R0, target.rotation)
            ctx = Context(t=0.0, mu=mu, virtual_target=x0, start=np.asarray(start, float),
                          start_rotation=start_rot, hand=s.hand)
            if self._auto_gain:
                ctx.virtual_target = robot.hand_position(mu)
                ctx.target_rotation = target.rotation
                ctx.virtual_posture = mu.copy() if route is not None else None
                self.gain = (auto_gain(robot, self.fields, ctx, s.dt, SMOOTH_FACTOR, True)
                             if s.smooth else
                             auto_gain(robot, self.fields, ctx, s.dt, EXPLICIT_FACTOR))
            n_move = int(round(duration / s.dt))
            n_max = n_move + int(round(s.hold / s.dt))
            local = [k * s.dt for k in range(1, n_max + 1)]
            # the virtual target at every step, computed at once; a route's last stretch is
            # the hand target itself, the posture field holding the route's goal posture
            # (whose hand is on the target, at the goal's clearance: a redundant arm would
            # otherwise drift along its null space)
            positions, rotations, postures = vt.track(local if route is None else
                                                      local[:n_move])
            if self._runs:  # all the steps of this target in one compiled call
                mu, t = self._run_segment(d, mu, ctx, target, route, goal, n_move, n_max, t,
                                          positions, rotations, postures, on_target)
                continue
            errors = []  # the hold's target errors (on_target)
            for k in range(1, n_max + 1):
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
        d.seconds = time.perf_counter() - t0
        d.cpu_seconds = time.process_time() - c0
        return d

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
        """A waypoint whose hold ended off the target (a field held the hand off it, or the
        descent stalled): the refinement tail on it (:meth:`refine_tail`, kept in
        ``d.waypoint_refines``), so the plan passes it; the next target starts from there.
        Returns the posture and time to go on from."""
        if d.no_path is not None or self._target_error(mu, target) <= 1.0:
            return mu, t
        cpu = d.refine_cpu_seconds
        info = self.refine_tail(d, target)
        d.waypoint_refines.append(info)
        d.refine, d.refine_cpu_seconds = {}, cpu + d.refine_cpu_seconds
        self._previous = None  # the posture may have moved: no step to smooth against
        return d.postures[-1], float(d.times[-1])

    def refine_tail(self, d: Descent, last: TargetSpec) -> dict:
        """The refinement on the exact body (:func:`cortical.inverse.refine`, with the map's
        candidate postures and random postures as restarts), blended into the descent's last
        stretch (``smooth``) or appended as its own segment; a refinement motion that the
        validator rejects (it collides) is left out. Updates ``d`` in place; returns (and
        keeps in ``d.refine``) what it did."""
        s = self.settings
        if not s.refine or d.no_path is not None:
            return d.refine
        t1, c1 = time.perf_counter(), time.process_time()
        mu = d.postures[-1]
        seeds = None
        if self.cmap is not None and s.restarts and s.candidates:
            from .inverse import candidate_postures

            def seeds():  # the map's candidates, looked up only when a restart needs them
                return candidate_postures(self.cmap, last.position, last.rotation, s.restarts)
        if last.joints is not None:  # a joint goal: the refinement ends on it, as it is
            mu_ref = np.asarray(last.joints, float)
            info = {"converged": True, "joint_goal": True,
                    "joint_error": float(np.max(np.abs(mu_ref - mu)))}
        else:
            mu_ref, info = refine(self.robot, mu, last, self.lower, self.upper,
                                  tolerance=s.tolerance * 1e-2, seeds=seeds,
                                  restarts=s.restarts, seed=s.seed)
        stretch = d.stretch
        if not np.allclose(mu_ref, mu) and s.smooth:
            blended = _blend_correction(np.asarray(d.postures[stretch:]), mu_ref,
                                        self.lower, self.upper)
            if self.validator is not None and not self.validator(
                    np.asarray(d.times[stretch:]), blended):
                info["rejected"] = "the refinement's motion collides"
            else:
                d.postures[stretch:] = list(blended)
                info["blended"] = len(blended)
        elif not np.allclose(mu_ref, mu):
            n = max(2, int(round(min(s.duration, 0.5) / s.dt)))
            far = np.max(np.abs(mu_ref - mu)) > 0.05
            n = max(n, int(round(s.duration / s.dt))) if far else n
            t = d.times[-1]
            seg_t = t + s.dt * np.arange(1, n + 1)
            seg = mu + (mu_ref - mu) * minimum_jerk(np.arange(1, n + 1) / n)[:, None]
            if self.validator is not None and not self.validator(
                    np.r_[[t], seg_t], np.vstack([mu, seg])):
                info["rejected"] = "the refinement's motion collides"
            else:
                d.times.extend(seg_t.tolist())
                d.postures.extend(seg)
                d.virtual_targets.extend([np.asarray(last.position, float)] * n)
                d.potentials.extend([np.nan] * n)
        if self._target_error(d.postures[-1], last) > 1.0:
            self._follow_route(d, last, info)
        info["seconds"] = time.perf_counter() - t1
        d.refine = info
        d.refine_cpu_seconds = time.process_time() - c1
        return info

    def _follow_route(self, d: Descent, target: TargetSpec, info: dict) -> None:
        """The navigation's route itself as the motion of the stretch, when the descent along
        it ended off the target and the refinement could not finish (its motion collides, or
        it did not converge): the route's postures (start, graph elements, goal posture on the
        target; every segment checked at the navigation's clearance) followed in joint space,
        minimum jerk over the route's duration, kept when the validator finds it clear.
        ``info["route_followed"]`` says so."""
        if self.navigator is None or not d.route_objects:
            return
        route = d.route_objects[-1]
        P = np.asarray(route.postures, float)
        if len(P) < 2 or self._target_error(P[-1], target) > 1.0:
            return
        start = np.asarray(d.postures[d.stretch], float)
        if np.max(np.abs(P[0] - start)) > 1e-9:
            P = np.vstack([start, P])
        seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
        arc = np.r_[0.0, np.cumsum(seg)]
        if arc[-1] <= 0.0:
            return
        s = self.settings
        duration = float(d.routes[-1]["duration"]) if d.routes else s.duration
        n = max(2, int(math.ceil(duration / s.dt)))
        where = arc[-1] * minimum_jerk(np.arange(1, n + 1) / n)
        path = np.stack([np.interp(where, arc, P[:, j]) for j in range(P.shape[1])], axis=1)
        path = np.clip(path, self.lower, self.upper)
        t0 = d.times[d.stretch]
        times = t0 + s.dt * np.arange(1, n + 1)
        if self.validator is not None and not self.validator(np.r_[[t0], times],
                                                             np.vstack([start, path])):
            info["route_followed"] = "rejected: the route's motion collides"
            return
        del d.times[d.stretch + 1:], d.postures[d.stretch + 1:]
        del d.virtual_targets[d.stretch + 1:], d.potentials[d.stretch + 1:]
        d.times.extend(times.tolist())
        d.postures.extend(path)
        d.virtual_targets.extend([np.asarray(target.position, float)] * n)
        d.potentials.extend([np.nan] * n)
        info["route_followed"] = True

    def record(self, d: Descent, targets: list[TargetSpec] | tuple,
               batched: int | None = None) -> PlanResult:
        """The plan's record: the planned path (the descent's samples at its own timing),
        its summary measured with exact forward kinematics, and the executed trajectory
        timed to the robot's limits at the control rate (:meth:`timed`)."""
        s = self.settings
        robot = self.robot
        P = np.asarray(d.postures)
        hand = robot.hand_position(P)
        traj = Trajectory(np.asarray(d.times), P, robot.joint_names, hand,
                          np.asarray(d.virtual_targets), np.asarray(d.potentials, float))
        summary = summarize(robot, traj, targets, d.segments, d.start_rotation,
                            tolerance=s.tolerance, orientation_tolerance=s.orientation_tolerance)
        refine_seconds = d.refine.get("seconds", 0.0) if d.refine else 0.0
        # the descent's steps alone: the navigation's route searches and the waypoints'
        # refinements (inside the descent's time) are in their own records
        other = d.navigation_seconds + sum(w.get("seconds", 0.0) for w in d.waypoint_refines)
        refined = dict(d.refine or {})
        if d.waypoint_refines:  # what the refinement did at the waypoints it finished
            refined["waypoints"] = list(d.waypoint_refines)
        summary.update(steps=d.steps, descent_seconds=d.seconds,
                       plan_seconds=d.seconds + refine_seconds,
                       plan_cpu_seconds=d.cpu_seconds + d.refine_cpu_seconds,
                       step_seconds=max(d.seconds - other, 0.0) / max(d.steps, 1),
                       gain=self.gain,
                       hand_mode=s.hand, gradient=s.gradient, refine=refined or None,
                       compiled=self._compiled is not None,
                       virtual_target="navigation" if self.navigator is not None else "straight")
        if d.routes:
            summary["navigation"] = [{k: v for k, v in r.items() if k != "postures"}
                                     for r in d.routes]
        if d.no_path is not None:
            summary["reached"] = False
            summary["message"] = d.no_path
        # the record: the path timed to the robot's limits at the control rate
        t2 = time.perf_counter()
        planned = traj
        visits = (_visits(_position_scores(planned.hand, [t.position for t in targets[:-1]],
                                           s.tolerance))
                  if len(targets) > 1 else ())
        traj = self.timed(planned, keep=visits)
        kin = kinematic_report(traj, Limits.of(robot))
        own = kinematic_report(planned, Limits.of(robot))  # the descent's own timing
        summary.update(planned_duration=planned.duration, duration=traj.duration,
                       planned_peaks={k: own.max_ratio(k) for k in
                                      ("velocity", "acceleration", "jerk")},
                       timing={"mode": s.timing.mode, "rate": s.timing.rate,
                               "jerk": s.timing.jerk, "scale": s.timing.scale,
                               "seconds": time.perf_counter() - t2},
                       kinematics=kin.to_dict(), within_motion_limits=kin.ok)
        if len(targets) > 1:  # the waypoints as the executed trajectory passes them
            summary["waypoint_errors"] = waypoint_errors(robot, traj, targets, s.tolerance,
                                                         s.orientation_tolerance)
            if not all(w["reached"] for w in summary["waypoint_errors"]):
                summary["reached"] = False
        if not kin.ok and summary["reached"]:
            summary["reached"] = False
            k, j, r, tk = kin.violations()[0]
            summary["message"] = (f"the trajectory exceeds the {k} limit of {j} by {r:.2f}x at "
                                  f"t = {tk:.3f} s")
        reached = bool(summary["reached"])
        if reached:
            status = "reached"
        elif d.no_path:
            status = "no_path"
        else:
            status = "not_reached" if kin.ok else "exceeds_limits"
        if batched is not None:
            summary["batched"] = batched
        typed = PlanSummary.from_dict(summary)
        record = typed.to_dict()
        traj = traj.with_meta(status=status, summary=record, limits=robot.motion_limits)
        if d.routes:
            traj = traj.with_meta(navigation=d.routes)
        planned = planned.with_meta(status=status, summary=record)
        return PlanResult(traj, typed, reached, status, tuple(d.route_objects), planned)


def _blend_correction(postures: np.ndarray, goal: np.ndarray, lower: np.ndarray,
                      upper: np.ndarray) -> np.ndarray:
    """The refinement's correction as part of the descent's last stretch: postures (K, N)
    shifted by w(s) (goal - postures[-1]), w the minimum-jerk profile of the stretch's
    joint-space arc length s (0 at its start, 1 at its end), so the path ends at ``goal``
    without a separate segment, and the correction grows as the arm moves."""
    arc = path_length(postures)
    w = minimum_jerk(arc / arc[-1]) if arc[-1] > 1e-9 else np.linspace(0.0, 1.0, len(arc))
    out = postures + w[:, None] * (np.asarray(goal, float) - postures[-1])
    out[-1] = goal
    return np.clip(out, lower, upper)


# ---------------------------------------------------------------------------- summary
def summarize(robot, traj: Trajectory, targets, segments, start_rotation, *,
              tolerance: float, orientation_tolerance: float) -> dict:
    """Quality of a planned motion, measured with exact forward kinematics.

    final_error [m]; orientation_error [rad] (when the target has one); waypoint_errors
    (with several targets: per waypoint before the last, where the hand passes it in order,
    {position [m], orientation [rad] when asked, time [s], reached}: a plan is reached only when
    every waypoint is, within the same tolerances); path_length [m];
    path_ratio (hand path length / straight-line length through the targets); deviation [m]
    (largest sideways distance of the hand from the straight segments); orientation_drift
    [rad] (largest rotation of the hand from its initial orientation; planar arms: of the sum
    of joint angles); limit_margin [rad] (smallest distance to a URDF joint limit).
    """
    hand = traj.hand
    final = hand[-1]
    last = targets[-1]
    final_error = float(np.linalg.norm(final - last.position))
    out = {"final_error": final_error}
    rot_ok = True
    if last.joints is not None:  # a joint goal: the largest joint error at the end [rad]
        je = float(np.max(np.abs(traj.postures[-1] - last.joints)))
        out["joint_error"] = je
        rot_ok = je <= JOINT_TOLERANCE
    if last.rotation is not None:
        R = robot.hand_pose(traj.postures[-1]).rotation
        oe = float(np.linalg.norm(pin.log3(last.rotation @ R.T)))
        out["orientation_error"] = oe
        rot_ok = oe <= orientation_tolerance
    path = float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum())
    straight = float(sum(np.linalg.norm(b - a) for a, b in segments))
    out["path_length"] = path
    out["straight_length"] = straight
    out["path_ratio"] = path / straight if straight > 1e-9 else float("nan")
    # sideways deviation from the segment a->b, over the whole path (nearest segment)
    best = np.full(len(hand), np.inf)
    for a, b in segments:
        ab = np.asarray(b, float) - a
        L2 = float(ab @ ab)
        s = (np.zeros(len(hand)) if L2 < 1e-12
             else np.clip((hand - a) @ ab / L2, 0.0, 1.0))
        best = np.minimum(best, np.linalg.norm(hand - (a + s[:, None] * ab), axis=1))
    out["deviation"] = float(best.max()) if len(hand) else 0.0
    if start_rotation is not None:
        drift = 0.0
        stride = max(1, len(traj) // 200)
        for q in traj.postures[::stride]:
            R = robot.hand_pose(q).rotation
            drift = max(drift, float(np.linalg.norm(pin.log3(start_rotation.T @ R))))
        out["orientation_drift"] = drift
    else:
        sums = traj.postures.sum(1)
        out["orientation_drift"] = float(np.max(np.abs(sums - sums[0])))
    via_ok = True
    if len(targets) > 1:
        out["waypoint_errors"] = waypoint_errors(robot, traj, targets, tolerance,
                                                 orientation_tolerance)
        via_ok = all(w["reached"] for w in out["waypoint_errors"])
    margin = np.minimum(traj.postures - robot.limits_lower, robot.limits_upper - traj.postures)
    out["limit_margin"] = float(margin.min())
    out["within_limits"] = bool(margin.min() >= -1e-9)
    out["reached"] = bool(final_error <= tolerance and rot_ok and via_ok
                          and out["within_limits"])
    out["tolerance"] = tolerance
    out["duration"] = float(traj.times[-1])
    return out


def waypoint_errors(robot, traj: Trajectory, targets, tolerance: float,
                    orientation_tolerance: float) -> list[dict]:
    """The waypoints before the last target, on the trajectory ``traj``: per waypoint where
    the hand passes it in order (:func:`_visits` on the errors in units of the tolerances:
    position / ``tolerance`` [m], and the angle to its rotation / ``orientation_tolerance``
    [rad] when it has one), {position [m], orientation [rad] when the waypoint has one,
    time [s], reached}. A waypoint after a missed one is not reached (the plan did not go on
    from it), whatever its distance."""
    hand = traj.hand if traj.hand is not None else robot.hand_position(traj.postures)
    way = list(targets[:-1])
    scores = _position_scores(hand, [t.position for t in way], tolerance)
    angles = {}
    for j, tg in enumerate(way):
        if tg.rotation is not None:
            angles[j] = np.array([np.linalg.norm(pin.log3(tg.rotation @ robot.hand_pose(q)
                                                          .rotation.T))
                                  for q in traj.postures])
            scores[j] = np.maximum(scores[j], angles[j] / orientation_tolerance)
    out, ok_so_far = [], True
    for j, i in enumerate(_visits(scores)):
        err = {"position": float(np.linalg.norm(hand[i] - way[j].position)),
               "time": float(traj.times[i])}
        if j in angles:
            err["orientation"] = float(angles[j][i])
        ok_so_far = ok_so_far and bool(scores[j, i] <= 1.0)
        err["reached"] = ok_so_far
        out.append(err)
    return out


def _position_scores(hand: np.ndarray, points: list, tolerance: float) -> np.ndarray:
    """(n, T): the distances of the path ``hand`` (T, 3) [m] to each point (n,) in units of
    ``tolerance`` [m]."""
    if not len(points):
        return np.zeros((0, len(hand)))
    return np.linalg.norm(hand[None] - np.asarray(points, float)[:, None], axis=2) / tolerance


def _visits(scores: np.ndarray) -> list[int]:
    """Sample indices i_1 <= ... <= i_n at which a path passes n waypoints in order, from
    their errors ``scores`` (n, T) in units of their tolerances (<= 1: within).

    Each waypoint in turn, from the previous one's sample on: where the path first comes
    within its tolerance, the sample of least error of that pass; when it never does, the
    sample of least error (its closest approach). The first pass leaves the most of the
    path to the waypoints after it, so the path passes every waypoint in order exactly when
    these samples are all within; and a waypoint the path never reaches does not move the
    samples of the ones before it."""
    out, prev = [], 0
    for row in np.asarray(scores, float):
        rest = row[prev:]
        inside = np.flatnonzero(rest <= 1.0)
        if inside.size:
            start = int(inside[0])
            leave = np.flatnonzero(rest[start:] > 1.0)
            end = start + int(leave[0]) if leave.size else len(rest)
            i = prev + start + int(np.argmin(rest[start:end]))
        else:
            i = prev + int(np.argmin(rest))
        out.append(i)
        prev = i
    return out


def _plain(value):
    """A settings value for the JSON record (dataclasses as mappings)."""
    from dataclasses import asdict, is_dataclass

    return asdict(value) if is_dataclass(value) else value


def _collision_validator(robot, task: Task):
    """A check that a motion segment (times (K,), postures (K, N)) is collision-free against
    the task's obstacles and the robot itself, used to reject a refinement that would cut
    through them. A segment that starts in self-collision is only asked not to add new
    colliding pairs (the descent may have been unable to leave one). None when the robot has
    no collision geometry and the task no obstacles."""
    from .check import check_trajectory
    from .errors import RobotError
    from .scene import Scene

    try:
        geometry = robot.collision_geometry
    except RobotError:
        if task.obstacles:
            raise
        return None
    scene = Scene(task.obstacles)

    def ok(times: np.ndarray, postures: np.ndarray) -> bool:
        seg = Trajectory(times, postures, robot.joint_names)
        report = check_trajectory(geometry, scene, seg, clearance=False)
        if report.collisions:
            return False
        before = {(a, b) for a, b in geometry.collides(postures[0], None)}
        return all((a, b) in before for _, a, b in report.self_collisions)

    return ok


def check_start_clear(robot, start: np.ndarray, task: Task) -> None:
    """Raise SpecError (key ``start``) naming every colliding pair when the start posture
    already collides with an obstacle or with the robot itself: no plan from there can be
    collision-free. Parts that touch by design go in the robot file's ``disable_collisions``."""
    from .errors import SpecError
    from .scene import Scene

    hits = robot.collision_geometry.collides(start, Scene(task.obstacles))
    if not hits:
        return
    own = {f.name for f in robot.full_model.frames}
    pairs = ", ".join(f"{a} - {b}" for a, b in hits)
    selfs = [(a, b) for a, b in hits if b in own]
    hint = ""
    if selfs:
        listed = ", ".join(f"[{a}, {b}]" for a, b in selfs)
        hint = (f"; if these parts touch by design, list them in the robot file "
                f"({robot.source or robot.urdf_path}): disable_collisions: [{listed}] (or in an "
                "SRDF's <disable_collisions>)")
    raise SpecError(f"the start posture already collides: {pairs}{hint}", key="start",
                    file=task.file)


def plan_task(task: Task, robot=None, cmap: CorticalMap | None = None, *, graph=None,
              **overrides) -> PlanResult:
    """Plan a task end to end: load robot and map (checked against the robot), build the
    fields, run the planner. ``overrides`` replace PlannerSettings fields; ``graph``: the
    map's search graph when the caller keeps it (:class:`cortical.warm.WarmPlanner`)."""
    planner, start, meta = task_planner(task, robot, cmap, graph=graph, **overrides)
    return with_task_meta(planner.plan(start, planner.targets), meta)


def resolve_targets(robot, task: Task) -> tuple[TargetSpec, ...]:
    """The task's targets with joint-space goals checked (N values within the joint limits)
    and given the hand's pose at the goal posture (position, and rotation when the robot
    senses it), which the record and the hand-target fields use."""
    from dataclasses import replace

    out = []
    for i, t in enumerate(task.targets):
        if t.joints is None:
            out.append(t)
            continue
        key = "target.joints" if len(task.targets) == 1 else f"waypoints[{i}].joints"
        q = robot.posture(list(t.joints), key=key, file=task.file)
        robot.check_limits(q, key=key, file=task.file, what="joint goal")
        pose = robot.hand_pose(q)
        rot = pose.rotation.copy() if robot.has_orientation else None
        out.append(replace(t, position=pose.translation.copy(), rotation=rot, joints=q))
    return tuple(out)


def task_planner(task: Task, robot=None, cmap: CorticalMap | None = None, *, graph=None,
                 **overrides) -> tuple[Planner, np.ndarray, dict]:
    """What :func:`plan_task` plans with: the task's :class:`Planner` (robot, map checked
    against it, fields, navigation, validator), its start posture (N,) [rad], checked within
    the limits and clear of collisions, and the record's metadata."""
    from dataclasses import replace

    from .robot import Robot

    if robot is None:
        robot = Robot.from_file(task.robot_file)
        if task.map_file is not None and task.map_file.is_file():
            from .geometry import geometry_cache_file

            robot.geometry_cache = geometry_cache_file(task.map_file)
    hand = overrides.get("hand", task.hand)
    if cmap is None and task.map_file is not None:
        if hand != "exact" or task.map_file.is_file():
            cmap = CorticalMap.load(task.map_file, robot=robot)
    settings = replace(settings_from_task(task), **overrides)
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start),
                          key="start", file=task.file)
    robot.check_limits(start, key="start", file=task.file, what="start posture")
    check_start_clear(robot, start, task)
    fields = build_fields(robot, cmap, task)
    navigator = None
    if uses_navigation(task, cmap) and settings.hand != "exact":
        from .navigation import navigator_for
        from .scene import Scene

        navigator = navigator_for(robot, cmap, Scene(task.obstacles), navigation_settings(task),
                                  graph=graph)
    planner = Planner(robot, cmap, fields, settings, validator=_collision_validator(robot, task),
                      navigator=navigator)
    planner.targets = resolve_targets(robot, task)
    meta = {
        "robot_file": str(task.robot_file),
        "task_file": str(task.file) if task.file else None,
        "map_file": str(task.map_file) if task.map_file else None,
        "task_fingerprint": task.fingerprint,
        "robot_fingerprint": robot.fingerprint,
        "map_seed": None if cmap is None else cmap.meta.get("seed"),
        "seed": task.seed,
        "targets": [t.position.tolist() for t in planner.targets],
        "obstacles": [o.to_dict() for o in task.obstacles],
        "settings": {k: _plain(getattr(settings, k)) for k in settings.__dataclass_fields__},
        "fields": [{"name": f.name, "weight": f.weight} for f in fields],
    }
    if task.obstacles:  # the base touching the scene (a robot on its table): left out
        from .scene import Scene

        contacts = robot.collision_geometry.static_contacts(Scene(task.obstacles))
        if contacts:
            meta["static_contacts"] = [f"{a} - {b}" for a, b in contacts]
    return planner, start, meta


def with_task_meta(result: PlanResult, meta: dict) -> PlanResult:
    """The result with the task's metadata on its trajectories."""
    traj = result.trajectory.with_meta(**meta)
    return PlanResult(traj, result.summary, result.reached, result.status, result.routes,
                      result.planned.with_meta(**meta))
