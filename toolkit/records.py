"""The typed records of a plan's stages: the navigation's routes, the refinement, the timing.

Each is a frozen dataclass read from the stage's mapping (``from_dict``: the navigator's
``Route.info``, the refinement tail's record, the timing's) and written back as the plan's
JSON (``to_dict``: the same keys, the optional ones left out when absent). The plan's record
(:func:`cortical.record.record`) keeps them on :class:`cortical.record.PlanResult`
(``navigation``, ``refine``, ``timing``) and their mappings in its summary; what they say
about the method's fallbacks is :func:`cortical.fallbacks.fallbacks_of`'s.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields

from .finish import COLLIDES, ROUTE_COLLIDES, Correction, RouteFollow

__all__ = ["RouteSources", "BridgeRecord", "NavigationRecord", "RefineRecord",
           "TimingRecord"]


def _known(cls) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls) if f.name != "extra")


@dataclass(frozen=True)
class RouteSources:
    """The inner nodes of a route's graph path (start and goal left out) by where they come
    from: ``map`` the map's elements, ``grown`` elements the search grew for this scene,
    ``bridge`` the bridge's tree postures (the JSON's ``route``)."""

    map: int = 0
    grown: int = 0
    bridge: int = 0

    @classmethod
    def from_dict(cls, d: Mapping) -> RouteSources:
        return cls(int(d.get("map", 0)), int(d.get("grown", 0)), int(d.get("bridge", 0)))

    def to_dict(self) -> dict:
        return {"map": self.map, "grown": self.grown, "bridge": self.bridge}


@dataclass(frozen=True)
class BridgeRecord:
    """What the bridge's trees did (RRT-Connect between the graph's two sides): ``rounds``
    run, tree ``nodes``, whether they ``joined`` the sides (the route then crosses them),
    ``seconds`` [s] (the JSON's ``bridge``)."""

    rounds: int
    nodes: int
    joined: bool
    seconds: float

    @classmethod
    def from_dict(cls, d: Mapping) -> BridgeRecord:
        return cls(int(d["rounds"]), int(d["nodes"]), bool(d["joined"]), float(d["seconds"]))

    def to_dict(self) -> dict:
        return {"rounds": self.rounds, "nodes": self.nodes, "joined": self.joined,
                "seconds": self.seconds}


@dataclass(frozen=True)
class NavigationRecord:
    """One route's record (:class:`cortical.navigation.Route`'s ``info`` with the descent's
    ``length`` and ``duration``), a summary's ``navigation`` entry.

    Attributes:
        goals: goal postures at the nearest whole turn of the start; turned_goals: those a
            whole turn away (None: not counted).
        path_elements: the map's elements on the graph path (the lazy search's; the full
            search's: every inner node); route: the inner nodes by source
            (:class:`RouteSources`), None when not recorded.
        length [rad] after shortcuts; duration [s] of the virtual target along it.
        repairs: searches of a blocked way again; grown: elements the search added for this
            scene (not a fallback of the method, counted apart); nodes: the graph's nodes.
        free_fraction: of the elements found free (the lazy search: of those asked).
        bridge: the bridge's record when its trees ran (:class:`BridgeRecord`), else None.
        uncleared_goals: goal postures kept as converged, their clearing failed (a fallback),
            else None; start_clear: False when the start is not clear at the clearance.
        search: "lazy" (absent for the full search); elements_asked, connections_checked,
            exact_nodes: the lazy search's counts; seconds and the stages' (goal_seconds,
            clearance_seconds, graph_seconds, shortcut_seconds) [s]; postures_checked;
            lateral: where the connections came from ("map file", "computed on load").
        extra: the info's other keys, as they are.
    """

    goals: int = 0
    path_elements: int = 0
    length: float = 0.0
    duration: float = 0.0
    repairs: int = 0
    grown: int = 0
    nodes: int = 0
    free_fraction: float = 0.0
    seconds: float = 0.0
    turned_goals: int | None = None
    route: RouteSources | None = None
    bridge: BridgeRecord | None = None
    uncleared_goals: int | None = None
    start_clear: bool | None = None
    search: str | None = None
    elements_asked: int | None = None
    connections_checked: int | None = None
    exact_nodes: int | None = None
    goal_seconds: float | None = None
    clearance_seconds: float | None = None
    graph_seconds: float | None = None
    shortcut_seconds: float | None = None
    postures_checked: int | None = None
    lateral: str | None = None
    extra: Mapping = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: Mapping) -> NavigationRecord:
        """From a route's mapping (its ``postures``, the trajectory meta's, left out)."""
        known = _known(cls)
        kw = {k: d[k] for k in known if k in d}
        if "route" in kw:
            kw["route"] = RouteSources.from_dict(kw["route"])
        if "bridge" in kw:
            kw["bridge"] = BridgeRecord.from_dict(kw["bridge"])
        extra = {k: v for k, v in d.items() if k not in known and k != "postures"}
        return cls(**kw, extra=extra)

    def to_dict(self) -> dict:
        """The JSON mapping: the keys the navigation gave (None ones left out)."""
        out = {}
        for k in _known(type(self)):
            v = getattr(self, k)
            if v is not None:
                out[k] = v.to_dict() if hasattr(v, "to_dict") else v
        out.update(self.extra)
        return out

    @property
    def bridged(self) -> bool:
        """The route crosses the bridge's trees (they joined the graph's sides)."""
        return bool(self.bridge is not None and self.bridge.joined)


@dataclass(frozen=True)
class RefineRecord:
    """What the refinement tail did at a target (:func:`cortical.finish.refine_tail`).

    Attributes:
        converged; iterations; restarts_used; error [m] of its posture (None for a joint
            goal, which it ends on as it is: joint_goal, joint_error [rad]).
        restart: where its posture came from when a restart gave it: "map" (a candidate of
            the map's) or "random" (a random posture: a fallback), else None.
        correction: what became of it (:class:`cortical.finish.Correction`; REJECTED: its
            motion collides); blended: the samples it was blended into; route: the
            route's following (:class:`cortical.finish.RouteFollow`).
        seconds [s]; waypoints: the records at the waypoints it finished (the last target's
            record only).
        extra: the record's other keys, as they are.
    """

    converged: bool | None = None
    iterations: int | None = None
    restarts_used: int | None = None
    error: float | None = None
    restart: str | None = None
    joint_goal: bool | None = None
    joint_error: float | None = None
    correction: Correction = Correction.NONE
    blended: int | None = None
    route: RouteFollow = RouteFollow.NONE
    seconds: float | None = None
    waypoints: tuple[RefineRecord, ...] = ()
    extra: Mapping = field(default_factory=dict)

    _PLAIN = ("converged", "iterations", "restarts_used", "error", "restart", "joint_goal",
              "joint_error")

    @classmethod
    def from_dict(cls, d: Mapping) -> RefineRecord:
        kw = {k: d[k] for k in cls._PLAIN if k in d}
        correction = (Correction.REJECTED if "rejected" in d else
                      Correction.BLENDED if "blended" in d else Correction.NONE)
        followed = d.get("route_followed")
        route = (RouteFollow.FOLLOWED if followed is True else
                 RouteFollow.NONE if followed is None else RouteFollow.REJECTED)
        taken = {*cls._PLAIN, "rejected", "blended", "route_followed", "seconds", "waypoints"}
        return cls(**kw, correction=correction, blended=d.get("blended"), route=route,
                   seconds=d.get("seconds"),
                   waypoints=tuple(cls.from_dict(w) for w in d.get("waypoints") or ()),
                   extra={k: v for k, v in d.items() if k not in taken})

    def to_dict(self) -> dict:
        """The JSON mapping: the keys of the refinement's record (:meth:`Finish.summary_keys`
        among them), ``waypoints`` when it finished any."""
        out = {k: getattr(self, k) for k in self._PLAIN if getattr(self, k) is not None}
        out.update(self.extra)
        if self.correction is Correction.REJECTED:
            out["rejected"] = COLLIDES
        elif self.blended is not None:
            out["blended"] = self.blended
        if self.route is RouteFollow.FOLLOWED:
            out["route_followed"] = True
        elif self.route is RouteFollow.REJECTED:
            out["route_followed"] = ROUTE_COLLIDES
        if self.seconds is not None:
            out["seconds"] = self.seconds
        if self.waypoints:
            out["waypoints"] = [w.to_dict() for w in self.waypoints]
        return out

    def each(self) -> tuple[RefineRecord, ...]:
        """This record and its waypoints' (every refinement of the plan)."""
        return (self, *self.waypoints)


@dataclass(frozen=True)
class TimingRecord:
    """How the planned path was timed (:func:`cortical.record.timed`): ``mode``, control
    ``rate`` [Hz], ``jerk`` limited, ``scale`` of the limits, ``seconds`` [s] it took."""

    mode: str
    rate: float
    jerk: bool
    scale: float
    seconds: float

    def to_dict(self) -> dict:
        return {"mode": self.mode, "rate": self.rate, "jerk": self.jerk, "scale": self.scale,
                "seconds": self.seconds}
