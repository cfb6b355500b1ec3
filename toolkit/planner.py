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

A plan is a pipeline of three stages, each in its own module:

1. the descent (:mod:`cortical.descent`): a virtual target x_v(t)
   (:mod:`cortical.virtual_target`) moves from the initial hand position to each target along
   a smooth profile (minimum jerk by default) over ``duration`` seconds, then holds for up to
   ``hold`` seconds while the posture settles (less, when the refinement is to finish and the
   hand is on the target or stalls). The descent integrates eq. 5 with Euler steps, explicit
   mu <- clip(mu - gain * dt * grad eps(mu), box) or (the default, ``smooth``) semi-implicit in
   the fields' curvature (:meth:`Planner.step`), each step capped at ``max_step`` [rad]. A
   target out of reach ends with the hand on the workspace boundary closest to it (the
   projected descent slides along the joint box); the residual is reported.
2. the finish (:mod:`cortical.finish`): the refinement on the exact body, blended into the
   descent's last stretch, and the navigation's route followed where the descent could not.
3. the record (:mod:`cortical.record`, :class:`PlanResult`): the descent's samples at its own
   timing are the plan (``planned``); the trajectory (``trajectory``) is that path timed to
   the robot's velocity, acceleration and jerk limits at the task's control rate
   (:mod:`cortical.timing`), with each sample's planned time. A trajectory over a limit is not
   reported reached.

A task file becomes a planner in :mod:`cortical.assemble` (:func:`cortical.assemble.plan_task`).
"""

from __future__ import annotations

import numpy as np

from .descent import Descent, GradientDescent, PlannerSettings
from .fields import Field
from .finish import Finish, RouteFollow, follow_route, pass_waypoint, refine_tail
from .map import CorticalMap
from .record import PlanResult, record
from .task import TargetSpec

__all__ = ["Planner", "PlannerSettings"]


class Planner(GradientDescent):
    """Gradient descent of weighted fields on a map (or on the exact body), finished on the
    exact body and recorded: :meth:`plan`.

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

    The step, the step state and the descent are :class:`cortical.descent.GradientDescent`'s
    (``segment_runs`` among its attributes).
    """

    def __init__(self, robot, cmap: CorticalMap | None, fields: list[Field],
                 settings: PlannerSettings, validator=None, navigator=None) -> None:
        super().__init__(robot, cmap, fields, settings, navigator=navigator)
        self.validator = validator

    def plan(self, start: np.ndarray, targets: list[TargetSpec] | tuple) -> PlanResult:
        """Plan from posture ``start`` (N,) [rad] through ``targets`` in order: the descent
        (:meth:`descend`), the refinement tail (:meth:`refine_tail`) and the record
        (:meth:`record`)."""
        descent = self.descend(start, targets)
        self.refine_tail(descent, targets[-1])
        self.last_descent = descent  # for a finish after the final check (follow_route_after)
        return self.record(descent, targets)

    def follow_route_after(self, targets: list[TargetSpec] | tuple) -> PlanResult | None:
        """The last plan again with the navigation's route itself as the last stretch's motion
        (:func:`cortical.finish.follow_route`), for a plan whose executed trajectory the final
        check found colliding although its route was checked clear (the descent tracking the
        route cut a corner into an obstacle). Returns the new record, or None when there is no
        route to follow or its motion collides too."""
        d = getattr(self, "last_descent", None)
        if d is None or not d.route_objects or d.no_path is not None:
            return None
        if follow_route(self, d, targets[-1], self.validator) is not RouteFollow.FOLLOWED:
            return None
        d.refine = {**(d.refine or {}), **Finish(route=RouteFollow.FOLLOWED).summary_keys(),
                    "route_followed_because": "the descent's path collides"}
        return self.record(d, targets)

    def refine_tail(self, d: Descent, last: TargetSpec) -> dict:
        """The refinement tail on the descent ``d`` (:func:`cortical.finish.refine_tail`,
        motions checked by the validator); returns (and keeps in ``d.refine``) what it did."""
        return refine_tail(self, d, last, self.validator)

    def _follow_route(self, d: Descent, target: TargetSpec, info: dict) -> None:
        """The navigation's route as the stretch's motion (:func:`cortical.finish.follow_route`);
        ``info["route_followed"]`` says what became of it (absent: not tried)."""
        route = follow_route(self, d, target, self.validator)
        info.update(Finish(route=route).summary_keys())

    def _pass_waypoint(self, d: Descent, target: TargetSpec, mu: np.ndarray, t: float
                       ) -> tuple[np.ndarray, float]:
        """A waypoint whose hold ended off the target, finished on the exact body
        (:func:`cortical.finish.pass_waypoint`); the next target starts from there."""
        passed = pass_waypoint(self, d, target, mu, t, self.validator)
        if passed is None:
            return mu, t
        self._previous = None  # the posture may have moved: no step to smooth against
        return passed

    def record(self, d: Descent, targets: list[TargetSpec] | tuple,
               batched: int | None = None) -> PlanResult:
        """The plan's record (:func:`cortical.record.record`): the planned path, its summary
        measured with exact forward kinematics, and the executed trajectory timed to the
        robot's limits at the control rate."""
        return record(self.robot, self.settings, d, targets, gain=self.gain,
                      compiled=self._compiled is not None,
                      navigation=self.navigator is not None, batched=batched)
