"""A robot standing on its table: the base (the objects no motor joint moves) is left out of
every query against the scene, so a table touching it does not block every posture, while the
moving links still collide with it."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from cortical.assemble import check_start_clear
from cortical.check import check_postures
from cortical.clearance import ElementClearance, scene_clearance, sphere_cover
from cortical.navigation import free_elements
from cortical.scene import Scene, parse_obstacles

# the table top 5 mm above the base plane: the Panda's link0 (and its spheres) sit in it
TABLE = [{"type": "box", "size": [1.6, 1.6, 0.1], "position": [0.3, 0.0, -0.045]}]


@pytest.fixture(scope="module")
def cell(panda):
    geom = panda.collision_geometry
    return geom, sphere_cover(geom), Scene(parse_obstacles(TABLE))


def _low_postures(panda, geom, scene, count=3):
    """Postures whose moving links reach into the table (python-fcl, every object)."""
    rng = np.random.default_rng(4)
    out = []
    for q in panda.sample(400, rng):
        geom.place(q)
        if any(not geom.static[g] and geom.objects[g].getTranslation()[2] < -0.02
               for g in range(len(geom.objects))):
            out.append(q)
        if len(out) == count:
            break
    assert len(out) == count
    return out


def test_the_base_is_static_and_reported(panda, cell):
    geom, cover, scene = cell
    static = [geom.links[g] for g in np.nonzero(geom.static)[0]]
    assert static and set(static) == {"panda_link0"}
    assert ("panda_link0", scene.label(0)) in geom.static_contacts(scene)
    assert geom.static_contacts(Scene([])) == []
    assert np.all(np.isinf(cover.scene_radius[cover.joint == 0]))
    assert np.array_equal(cover.scene_radius[cover.joint != 0], cover.radius[cover.joint != 0])


def test_ready_on_the_table_is_clear_but_reaching_into_it_collides(panda, cell):
    geom, cover, scene = cell
    ready = panda.posture("ready")
    assert geom.collides(ready, scene) == []
    assert geom.scene_distance(ready, scene).distance > 0.05
    check_start_clear(panda, ready, SimpleNamespace(obstacles=scene.obstacles, file=None))
    low = np.array(_low_postures(panda, geom, scene))
    for q in low:
        hits = geom.collides(q, scene)
        assert hits and all(link != "panda_link0" for link, _ in hits)
        assert geom.scene_distance(q, scene).distance < 0
    times = np.arange(len(low), dtype=float)
    for c in (None, cover):  # the plain check and the cover's culled one agree
        report = check_postures(geom, scene, times, low, self_collision=False, cover=c)
        assert len(report["collisions"]) >= len(low) and not report["ok"]
        assert "panda_link0" not in str(report["collisions"])
        assert report["min_clearance"] < 0


def test_sphere_clearances_leave_the_base_out(panda, panda_map, cell):
    """The cover's scene clearance is a lower bound of python-fcl's (the base left out in
    both), the elements' clearance equals the dense one, and most elements are free (all were
    blocked while the base counted)."""
    geom, cover, scene = cell
    mu = panda.sample(200, np.random.default_rng(9))
    dense = scene_clearance(cover.centers(mu), cover.scene_radius, scene)
    exact = np.array([geom.scene_distance(q, scene).distance for q in mu])
    apart = exact > 0  # (in penetration the spheres do not bound the depth, only its sign)
    assert np.all(dense[apart] <= exact[apart] + 1e-9) and np.all(dense[~apart] <= 0)
    assert apart.mean() > 0.5
    with_base = scene_clearance(cover.centers(mu), cover.radius, scene)
    assert np.all(with_base < 0)  # the base's spheres are in the table
    ec = ElementClearance(cover, mu)
    assert np.max(np.abs(ec.scene(scene, cutoff=math.inf) - dense)) < 1e-5
    free = free_elements(panda_map, cover, scene, 0.01)["free"]
    assert free.mean() > 0.5


def test_descent_over_the_table_keeps_its_quiet_rule(panda, panda_map, cell, monkeypatch):
    """The sphere obstacle field on the table: its quiet rule in the compiled run leaves the
    base's spheres out (they are always in the table), so Python adds its terms only where a
    moving sphere comes near; the run takes the steps of a kernel call per step."""
    from numerics import count_terms

    from cortical.fields import TargetField
    from cortical.obstacles import SphereObstacleField
    from cortical.planner import Planner, PlannerSettings
    from cortical.task import TargetSpec

    geom, cover, scene = cell
    calls = count_terms(monkeypatch, SphereObstacleField)
    goal = np.array([0.5, 0.1, 0.35])  # well above the table
    plans, steps = [], 0
    for runs in (True, False):
        calls["n"] = 0
        pl = Planner(panda, panda_map, [TargetField(1.0), SphereObstacleField(cover, scene, 1.0,
                                                                             0.05)],
                     PlannerSettings())
        pl.segment_runs = runs
        assert pl._runs == runs
        plans.append(pl.plan(panda.posture("ready"), [TargetSpec(goal, None)]))
        if runs:
            steps, python = plans[-1].summary["steps"], calls["n"]
    a, b = plans
    assert np.array_equal(a.planned.postures, b.planned.postures)
    assert a.reached and python < 0.2 * steps


def test_the_workbench_task_plans_into_the_bin(panda, panda_map):
    """tasks/panda_bench_bin.yaml: the Panda on its bench reaches into the bin (the start
    check passed, which the bench touching the base used to fail), collision-free, and the
    trajectory names the base contact it left out."""
    from conftest import TASKS

    from cortical.assemble import plan_task
    from cortical.check import check_trajectory
    from cortical.task import load_task

    task = load_task(TASKS / "panda_bench_bin.yaml")
    scene = Scene(task.obstacles)
    res = plan_task(task, robot=panda, cmap=panda_map)
    assert res.reached, res.summary.get("message")
    assert res.trajectory.meta["static_contacts"] == ["panda_link0 - obstacles[0] (box)"]
    rep = check_trajectory(panda.collision_geometry, scene, res.trajectory)
    assert rep.ok and rep.min_clearance > 0


def test_goal_postures_survive_a_clearing_that_makes_them_worse(panda, panda_map, cell,
                                                               monkeypatch):
    """When the clearing step (null-space steps along the sphere fields) leads every goal
    into contact, the converged goals are kept: the plan is not told that no collision-free
    posture reaches the target."""
    from cortical import navigation
    from cortical.task import TargetSpec

    geom, cover, scene = cell
    target = TargetSpec(np.array([0.5, 0.1, 0.35]))
    checker = navigation._Checker(cover, scene, 0.01)
    args = (panda, panda_map, target, geom, scene, checker, panda.lower, panda.upper)
    good = navigation.goal_postures(*args, count=3, start=panda.posture("ready"))
    assert len(good) == 3
    low = _low_postures(panda, geom, scene, 1)[0]  # a posture in the table

    monkeypatch.setattr(navigation, "_clearer", lambda *a, **k: low)
    kept = navigation.goal_postures(*args, count=3, start=panda.posture("ready"))
    assert len(kept) >= 1
    for q in kept:
        assert np.linalg.norm(panda.hand_position(q) - target.position) < 1e-4
        assert checker.clear(q, 0.0)[0]


def test_free_elements_where_the_spheres_are_near_are_decided_exactly(panda, panda_map, cell):
    """Elements whose spheres are clear of the scene but within the clearance are free when
    python-fcl's distance says so (the cover is loose by up to 30 mm): the same answer as
    the exact distance, element by element; elements whose spheres sink into the scene are
    blocked."""
    geom, cover, scene = cell
    clearance = 0.03
    fe = free_elements(panda_map, cover, scene, clearance)
    band = np.flatnonzero((fe["scene"] >= 0) & (fe["scene"] < clearance) & (fe["self"] > 0))
    assert fe["exact"] == len(band) > 10
    exact = np.array([geom.scene_distance(panda_map.motor[k], scene).distance
                      for k in band[:60]])
    assert np.array_equal(fe["free"][band[:60]], exact >= clearance - 1e-9)
    assert fe["free"][band].any()  # what the spheres alone would have blocked
    clear = fe["scene"] >= clearance
    assert np.array_equal(fe["free"][clear], fe["self"][clear] > 0)
    assert not fe["free"][fe["scene"] < 0].any()
