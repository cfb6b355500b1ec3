"""The fallbacks of the method, named in the plan's result and counted (issue 26).

One test per :class:`cortical.fallbacks.Fallback` that forces it on a small planar map and
finds it in ``result.fallbacks``, in the summary's ``fallbacks`` (and the trajectory meta's)
and in the CLI's line; a plain reach has none. Each has its control: the same plan without
what forces the fallback does not name it. The typed records write today's keys.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import wall_task

import cortical.navigation as navigation
from cortical.assemble import plan_task, task_planner
from cortical.cli.plan import print_summary
from cortical.fallbacks import Fallback
from cortical.fields import TargetField
from cortical.inverse import refine
from cortical.planner import Planner, PlannerSettings
from cortical.records import NavigationRecord, RefineRecord
from cortical.scene import Scene
from cortical.task import TargetSpec


def _named(result, *kinds: Fallback) -> None:
    """``result`` names exactly ``kinds``: the result, its summary, its trajectory's meta."""
    names = sorted(k.value for k in kinds)
    assert result.fallbacks == frozenset(kinds)
    assert result.summary["fallbacks"] == names
    assert result.summary.to_dict()["fallbacks"] == names
    assert result.trajectory.meta["fallbacks"] == names
    assert result.trajectory.meta["summary"]["fallbacks"] == names


def _printed(result, capsys) -> str:
    print_summary(result, Path("out.npz"))
    return capsys.readouterr().out


def test_a_plain_reach_has_no_fallbacks(planar3, planar3_map, planar3_nav, tmp_path, capsys):
    start = planar3.posture("home")
    target = TargetSpec(np.array([0.2, 2.0, 0.0]))
    plain = Planner(planar3, planar3_map, [TargetField(1.0)], PlannerSettings()).plan(
        start, [target])
    assert plain.reached
    _named(plain)
    assert "fallbacks: none\n" in _printed(plain, capsys)
    # around the wall on the map's graph: the navigation's own way, no fallback
    cmap, path = planar3_nav
    result = plan_task(wall_task(tmp_path, path), robot=planar3, cmap=cmap)
    assert result.reached
    _named(result)
    route = result.navigation[0].route
    assert route.map > 0 and route.grown == 0 and route.bridge == 0
    out = _printed(result, capsys)
    assert f"route over {route.map} map elements, 0 grown, 0 bridge" in out
    assert "fallbacks: none\n" in out


def test_bridge(planar3, planar3_nav, tmp_path, capsys):
    """No repairs and no growth: the map's graph holds no way past the wall; the bridge's
    trees join its sides, and the route crosses their postures."""
    cmap, path = planar3_nav
    none = plan_task(wall_task(tmp_path, path, navigation={"repairs": 0, "grow": 0,
                                                           "bridge": 0}),
                     robot=planar3, cmap=cmap)
    assert none.status == "no_path"
    _named(none)
    result = plan_task(wall_task(tmp_path, path, navigation={"repairs": 0, "grow": 0,
                                                             "seed": 3}),
                       robot=planar3, cmap=cmap)
    assert result.reached  # the status stays; the record says what made it
    _named(result, Fallback.BRIDGE)
    nav = result.navigation[0]
    assert nav.bridged and nav.route.bridge > 0 and nav.route.grown == 0
    assert result.summary["navigation"][0]["route"]["bridge"] == nav.route.bridge
    out = _printed(result, capsys)
    assert f"{nav.route.map} map elements, 0 grown, {nav.route.bridge} bridge" in out
    assert "fallbacks: bridge\n" in out


def test_grown_elements_are_counted_apart_not_a_fallback(planar3, planar3_nav, tmp_path,
                                                        capsys):
    """Two repairs, no bridge: the search grows elements for this scene and the way crosses
    them; they are map elements (no fallback of their own), counted in the route's record."""
    cmap, path = planar3_nav
    result = plan_task(wall_task(tmp_path, path, navigation={"repairs": 2, "bridge": 0}),
                       robot=planar3, cmap=cmap)
    assert result.status != "no_path"
    nav = result.navigation[0]
    assert nav.grown > 0 and nav.route.grown > 0 and nav.route.bridge == 0
    assert Fallback.BRIDGE not in result.fallbacks
    assert not [f for f in result.summary["fallbacks"] if "grow" in f]
    assert f"{nav.route.grown} grown, 0 bridge" in _printed(result, capsys)


def test_refinement_rejected(planar3, planar3_map, capsys):
    """A validator that finds every refinement motion colliding: the correction is left
    out, and named."""
    start = planar3.posture("home")
    target = TargetSpec(np.array([0.2, 2.0, 0.0]))

    def plan(validator):
        return Planner(planar3, planar3_map, [TargetField(1.0)], PlannerSettings(),
                       validator=validator).plan(start, [target])

    _named(plan(lambda times, postures: True))
    result = plan(lambda times, postures: False)
    _named(result, Fallback.REFINEMENT_REJECTED)
    assert "collides" in result.summary["refine"]["rejected"]
    assert "fallbacks: refinement rejected\n" in _printed(result, capsys)


def test_route_followed(planar3, planar3_nav, tmp_path, capsys):
    """The descent along the route stalls half-way and the refinement's motion is rejected:
    the route itself becomes the stretch's motion (both named)."""
    cmap, path = planar3_nav
    task = wall_task(tmp_path, path)
    planner, start, _ = task_planner(task, planar3, cmap)
    d = planner.descend(start, task.targets)
    half = d.stretch + (len(d.postures) - d.stretch) // 2
    for samples in (d.times, d.postures, d.virtual_targets, d.potentials):
        del samples[half + 1:]
    checks = []
    clear = planner.validator

    def first_rejected(times, postures):  # the refinement's motion, as if it collided
        checks.append(len(postures))
        return len(checks) > 1 and clear(times, postures)

    planner.validator = first_rejected
    planner.refine_tail(d, task.targets[-1])
    result = planner.record(d, task.targets)
    assert len(checks) == 2 and result.summary["refine"]["route_followed"] is True
    assert result.refine.route.name == "FOLLOWED"
    _named(result, Fallback.REFINEMENT_REJECTED, Fallback.ROUTE_FOLLOWED)
    assert "fallbacks: refinement rejected, route followed\n" in _printed(result, capsys)


def test_random_restart(planar2, planar2_map, capsys):
    """The descent ends where damped least squares cannot reach the target (2.4 m off): a
    restart finishes it. The map's candidates are the method (no fallback); a random
    posture is a fallback."""
    start = np.array([2.05, 2.52])
    target = TargetSpec(planar2.hand_position(np.array([-0.5, 0.37])))

    def plan(**changes):
        s = PlannerSettings(**{"hand": "exact", "restarts": 8, **changes})
        return Planner(planar2, planar2_map, [TargetField(1.0)], s).plan(start, [target])

    stuck = plan(restarts=0)
    assert not stuck.reached and not stuck.summary["refine"]["converged"]
    _named(stuck)
    by_map = plan()
    assert by_map.reached and by_map.refine.restart == "map"
    _named(by_map)
    result = plan(candidates=False)
    assert result.reached and result.summary["refine"]["restart"] == "random"
    _named(result, Fallback.RANDOM_RESTART)
    assert "fallbacks: random restart\n" in _printed(result, capsys)


def test_refine_tells_a_random_restart_from_a_map_candidate(planar2):
    start = np.array([2.05, 2.52])
    target = TargetSpec(planar2.hand_position(np.array([-0.5, 0.37])))
    lo, hi = planar2.lower, planar2.upper
    _, info = refine(planar2, start, target, lo, hi)
    assert not info["converged"] and "restart" not in info
    _, info = refine(planar2, start, target, lo, hi, seeds=np.array([[-0.4, 0.4]]))
    assert info["converged"] and info["restart"] == "map"
    _, info = refine(planar2, start, target, lo, hi, seeds=np.array([start]), restarts=8)
    assert info["converged"] and info["restart"] == "random" and info["restarts_used"] > 1


def test_uncleared_goal(planar3, planar3_nav, tmp_path, monkeypatch, capsys):
    """The goals' clearing makes every goal worse (here: into the wall): the converged goal
    postures are kept as they are, and named."""
    cmap, path = planar3_nav
    task = wall_task(tmp_path, path)
    _named(plan_task(task, robot=planar3, cmap=cmap))
    in_wall, info = refine(planar3, planar3.posture("home"),
                           TargetSpec(np.array([0.6, 2.1, 0.0])), planar3.lower, planar3.upper)
    assert info["converged"] and planar3.collision_geometry.collides(in_wall,
                                                                     Scene(task.obstacles))
    monkeypatch.setattr(navigation, "_clearer", lambda robot, q, *a, **k: in_wall.copy())
    result = plan_task(task, robot=planar3, cmap=cmap)
    assert result.status != "no_path"
    _named(result, Fallback.UNCLEARED_GOAL)
    assert result.navigation[0].uncleared_goals >= 1
    assert result.summary["navigation"][0]["uncleared_goals"] >= 1
    assert "fallbacks: uncleared goal\n" in _printed(result, capsys)


@pytest.mark.parametrize("search", ["lazy", "full"])
def test_the_typed_records_write_todays_keys(planar3, planar3_nav, tmp_path, search):
    """A route's info and the refinement's record, read into their typed records, write the
    same mapping back; the full search records the route's nodes by source as well."""
    cmap, path = planar3_nav
    task = wall_task(tmp_path, path, navigation={"search": search})
    result = plan_task(task, robot=planar3, cmap=cmap)
    route = result.routes[0]
    info = {**route.info, "length": route.length,
            "duration": result.summary["navigation"][0]["duration"]}
    assert NavigationRecord.from_dict(info).to_dict() == info
    assert result.summary["navigation"][0] == info
    assert set(info["route"]) == {"map", "grown", "bridge"}
    assert sum(info["route"].values()) == len(route.graph_path) - 2
    ref = result.summary["refine"]
    assert RefineRecord.from_dict(ref).to_dict() == ref
    assert result.timing.to_dict() == result.summary["timing"]
