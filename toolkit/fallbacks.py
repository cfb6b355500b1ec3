"""The fallbacks of the method: what replaced the planner's own way when it did not suffice.

A plan's status ("reached", ...) says where it ended; its :class:`Fallback` set says what
made it so (:attr:`cortical.record.PlanResult.fallbacks`, the summary's ``fallbacks``: their
values, sorted). Each is set from the stages' records (:mod:`cortical.records`) by
:func:`fallbacks_of`.

Not fallbacks, and so not named here:

* the lazy search's growth (grown elements are map elements for this scene; counted apart,
  :attr:`cortical.records.RouteSources.grown` and ``NavigationRecord.grown``);
* the map's candidate postures as the refinement's restarts (the map as inverse model, section
  2 of the paper; ``RefineRecord.restart == "map"``);
* the walk's KD-tree look-up when the bubble walk fails (the same nearest element, found
  slower), lateral connections computed on load (the same connections), the funnel's lower
  clearance at a tight goal (the navigation's setting), random seeds among the navigation's
  goal candidates (its search for goal postures);
* goal postures within the joint-limit field's margin when none outside it reaches the target
  (the margin is kept "when it can": the plain reach around the planar3 wall has its goals
  there).
"""

from __future__ import annotations

from enum import Enum

from .finish import Correction, RouteFollow
from .records import NavigationRecord, RefineRecord

__all__ = ["Fallback", "fallbacks_of", "names", "label"]


class Fallback(Enum):
    """A fallback that replaced part of the method in a plan (value: the JSON's name)."""

    BRIDGE = "bridge"
    """The route crosses the bridge's random trees (RRT-Connect): the map's graph, grown,
    held no way (``NavigationRecord.bridge.joined``)."""
    ROUTE_FOLLOWED = "route_followed"
    """The motion of a stretch is the route's postures in joint space, not the descent: it
    ended off the target and the refinement could not finish (``RouteFollow.FOLLOWED``)."""
    UNCLEARED_GOAL = "uncleared_goal"
    """The route's goal postures are converged postures whose clearing failed, kept because
    no cleared one was found (``NavigationRecord.uncleared_goals``)."""
    RANDOM_RESTART = "random_restart"
    """The refinement's posture came from a random restart: neither the descent's posture
    nor the map's candidates converged (``RefineRecord.restart == "random"``)."""
    REFINEMENT_REJECTED = "refinement_rejected"
    """The refinement's correction was left out: its motion collides
    (``Correction.REJECTED``); the plan ends where the descent did."""


def fallbacks_of(refine: RefineRecord | None, navigation=()) -> frozenset[Fallback]:
    """The fallbacks a plan used, from its refinement's record (the waypoints' included) and
    its routes' records (:class:`NavigationRecord`, one per target)."""
    out: set[Fallback] = set()
    for r in refine.each() if refine is not None else ():
        if r.route is RouteFollow.FOLLOWED:
            out.add(Fallback.ROUTE_FOLLOWED)
        if r.restart == "random":
            out.add(Fallback.RANDOM_RESTART)
        if r.correction is Correction.REJECTED:
            out.add(Fallback.REFINEMENT_REJECTED)
    for n in navigation:
        n = n if isinstance(n, NavigationRecord) else NavigationRecord.from_dict(n)
        if n.bridged:
            out.add(Fallback.BRIDGE)
        if n.uncleared_goals:
            out.add(Fallback.UNCLEARED_GOAL)
    return frozenset(out)


def names(fallbacks) -> list[str]:
    """The JSON's list: the fallbacks' values, sorted."""
    return sorted(f.value for f in fallbacks)


def label(name: str) -> str:
    """A fallback's name as the CLI prints it (``route_followed`` -> ``route followed``)."""
    return name.replace("_", " ")
