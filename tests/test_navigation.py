"""The navigation field over the lateral connections: no local minimum, around obstacles.

The planar3 wall (tasks/planar3_wall.yaml): the straight virtual target drives the hand into
the wall and the descent stops there; the navigation field leads the arm around it. The Panda
cases run a task file with only robot, map, start, target, duration, dt and obstacles.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import wall_task as _wall_task

from cortical.assemble import plan_task
from cortical.check import check_trajectory
from cortical.lateral import lateral_of
from cortical.navigation import NavigationSettings, NoPathError, navigate
from cortical.scene import Scene, parse_obstacles
from cortical.task import TargetSpec


def _dense_ok(robot, task, traj):
    return check_trajectory(robot.collision_geometry, Scene(task.obstacles), traj,
                            max_link_step=0.01, max_joint_step=0.01)


def test_navigation_gets_around_the_wall_where_the_straight_descent_is_trapped(
        planar3, planar3_nav, tmp_path):
    cmap, path = planar3_nav
    # straight virtual target, strong obstacle field: trapped in front of the wall, clean
    trapped = plan_task(_wall_task(tmp_path, path, virtual_target="straight",
                                   fields={"obstacles": {"weight": 3.0, "margin": 0.2}}),
                        robot=planar3, cmap=cmap)
    assert trapped.status == "not_reached" and trapped.summary["final_error"] > 0.2
    task = _wall_task(tmp_path, path)
    straight = plan_task(task.replace(virtual_target="straight"), robot=planar3, cmap=cmap)
    assert not straight.reached
    result = plan_task(task, robot=planar3, cmap=cmap)  # the task file's defaults
    assert result.reached, result.summary
    assert result.summary["final_error"] < 1e-3
    report = _dense_ok(planar3, task, result.trajectory)
    assert report.ok and report.min_clearance > 0.005
    # the hand went around: below the wall's lower end (y = 1.5) on the way
    assert result.trajectory.hand[:, 1].min() < 1.5
    assert result.summary["virtual_target"] == "navigation"
    assert result.trajectory.meta["navigation"][0]["lateral"] == "map file"


@pytest.mark.parametrize("search", ["full", "lazy"])
def test_navigation_field_has_no_local_minimum_on_the_free_graph(planar3, planar3_nav,
                                                                 tmp_path, search):
    """Every node with a finite field value has a neighbour closer to the goal, unless it is
    a goal node. The full search spreads the field over the whole free graph; the lazy one
    only over the nodes it settled, having asked fewer elements than the map holds."""
    cmap, path = planar3_nav
    task = _wall_task(tmp_path, path)
    task = task.replace(navigation=task.navigation.model_copy(update={"search": search}))
    result = plan_task(task, robot=planar3, cmap=cmap)
    assert result.reached
    route = result.routes[0]
    if search == "lazy":
        assert 0 < route.info["elements_asked"] < cmap.size
    phi, edges = route.node_field, route.edges
    V = len(route.nodes)
    best = np.full(V, np.inf)
    np.minimum.at(best, edges[:, 0], phi[edges[:, 1]])
    np.minimum.at(best, edges[:, 1], phi[edges[:, 0]])
    finite = np.isfinite(phi)
    goal = np.zeros(V, bool)
    goal[route.goal_nodes] = True
    if search == "full":
        assert finite.sum() > 0.5 * cmap.size  # the field covers most of the map
    assert np.all(best[finite & ~goal] < phi[finite & ~goal])
    assert np.all(phi[route.goal_nodes] == 0)
    # the field is zero-free off the goals and infinite on elements in collision
    assert np.all(~np.isfinite(route.field[~route.free]))


def test_no_path_is_reported_not_a_silent_local_minimum(planar3, planar3_nav, tmp_path):
    """A target enclosed by walls: the plan says there is no way and exits 1."""
    cmap, path = planar3_nav
    box = [{"type": "box", "size": [0.7, 0.05, 0.3], "position": [0.2, 1.7, 0.0]},
           {"type": "box", "size": [0.7, 0.05, 0.3], "position": [0.2, 2.3, 0.0]},
           {"type": "box", "size": [0.05, 0.65, 0.3], "position": [-0.15, 2.0, 0.0]},
           {"type": "box", "size": [0.05, 0.65, 0.3], "position": [0.55, 2.0, 0.0]}]
    task = _wall_task(tmp_path, path, obstacles=box)
    result = plan_task(task, robot=planar3, cmap=cmap)
    assert result.status == "no_path" and not result.reached
    assert "no collision-free posture" in result.summary["message"] or \
        "no path" in result.summary["message"]


def test_navigate_raises_no_path_error_when_everything_is_blocked(planar3, planar3_nav):
    from cortical.clearance import sphere_cover

    cmap, _ = planar3_nav
    geometry = planar3.collision_geometry
    scene = Scene(parse_obstacles([{"type": "sphere", "radius": 0.4,
                                    "position": [0.2, 2.0, 0.0]}]))
    lateral, _ = lateral_of(cmap)
    # the target at the sphere's centre: said so
    with pytest.raises(NoPathError, match=r"the target lies inside obstacles\[0\] \(sphere\)"):
        navigate(planar3, cmap, lateral, sphere_cover(geometry), geometry, scene,
                 planar3.postures["home"], TargetSpec(np.array([0.2, 2.0, 0.0])),
                 planar3.lower, planar3.upper, NavigationSettings())
    # a target just outside it (free, but every posture reaching it collides)
    with pytest.raises(NoPathError, match="no collision-free posture"):
        navigate(planar3, cmap, lateral, sphere_cover(geometry), geometry, scene,
                 planar3.postures["home"], TargetSpec(np.array([0.2, 2.41, 0.0])),
                 planar3.lower, planar3.upper, NavigationSettings())


def test_maps_without_lateral_connections_get_them_computed(planar3, planar3_nav, tmp_path):
    cmap, path = planar3_nav
    from cortical.map import CorticalMap

    bare = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, cmap.jacobian, cmap.meta)
    lateral, computed = lateral_of(bare)
    assert computed and lateral.stats()["components"] == 1
    stored, computed = lateral_of(CorticalMap.load(path))
    assert not computed and len(stored) == cmap.meta["lateral"]["edges"]


def test_bridge_joins_the_sides_of_the_graph_where_the_lazy_search_gives_up(planar3,
                                                                             planar3_nav):
    """No repairs and no growth: the lazy search's first path crosses the wall and the search
    gives up; the bridge's trees (RRT-Connect) join the start's side to the goal's and the
    route they give is free on a dense python-fcl check."""
    from cortical.clearance import sphere_cover
    from cortical.navigation import segment_postures

    cmap, _ = planar3_nav
    geometry = planar3.collision_geometry
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.1, 1.2, 0.3],
                                    "position": [0.6, 2.1, 0.0]}]))
    lateral, _ = lateral_of(cmap)
    target = TargetSpec(np.array([0.2, 2.0, 0.0]))
    args = (planar3, cmap, lateral, sphere_cover(geometry), geometry, scene,
            planar3.postures["home"], target, planar3.lower, planar3.upper)
    with pytest.raises(NoPathError, match="no path"):
        navigate(*args, NavigationSettings(repairs=0, grow=0, bridge=0))
    route = navigate(*args, NavigationSettings(repairs=0, grow=0, seed=3))
    assert route.info["bridge"]["joined"]
    dense = np.vstack([segment_postures(a, b, 0.01)
                       for a, b in zip(route.postures[:-1], route.postures[1:], strict=True)])
    assert not any(geometry.collides(q, scene) for q in dense)
    assert np.linalg.norm(planar3.hand_position(route.goal) - target.position) < 1e-4
    np.testing.assert_allclose(route.postures[0], planar3.postures["home"])


def test_an_unreachable_waypoint_is_named_and_the_one_before_is_passed(planar3, planar3_nav,
                                                                       tmp_path):
    """Waypoints around the wall: the first is reached, the second is out of reach (5 m
    away). The plan stops there, says which target it could not reach, and reports the
    first waypoint as passed (where the hand passed it, not pulled back towards the
    unreachable one's closest approach)."""
    cmap, path = planar3_nav
    task = _wall_task(tmp_path, path, target=None, waypoints=[
        {"position": [1.2, 1.2, 0.0]}, {"position": [5.0, 0.0, 0.0]},
        {"position": [0.2, 2.0, 0.0]}])
    result = plan_task(task, robot=planar3, cmap=cmap)
    s = result.summary
    assert result.status == "no_path"
    assert s["message"].startswith("waypoint 2 (of 3 targets): no posture in the joint limits")
    first, second = s["waypoint_errors"]
    assert first["reached"] and first["position"] < 1e-3
    assert not second["reached"] and second["position"] > 1.0


def test_the_route_is_followed_when_the_descent_along_it_ends_off_the_target(
        planar3, planar3_nav, tmp_path):
    """When the descent along the route ends off the target and the refinement cannot
    finish, the stretch becomes the route itself (joint-space, minimum jerk, its postures in
    order) when the validator finds it clear; else nothing changes."""
    from cortical.assemble import task_planner

    cmap, path = planar3_nav
    task = _wall_task(tmp_path, path)
    planner, start, _ = task_planner(task, planar3, cmap)
    d = planner.descend(start, task.targets)
    route = d.route_objects[-1]
    target = task.targets[-1]
    n_before = len(d.postures)
    # the descent as if it had stalled half-way
    half = d.stretch + (n_before - d.stretch) // 2
    for lst in (d.times, d.postures, d.virtual_targets, d.potentials):
        del lst[half + 1:]
    assert planner._target_error(d.postures[-1], target) > 1.0
    saved = planner.validator
    planner.validator = lambda times, postures: False
    info = {}
    planner._follow_route(d, target, info)
    assert info["route_followed"].startswith("rejected") and len(d.postures) == half + 1
    planner.validator = saved
    planner._follow_route(d, target, info)
    assert info["route_followed"] is True
    P = np.asarray(d.postures[d.stretch:])
    np.testing.assert_allclose(P[-1], route.postures[-1], atol=1e-12)
    assert planner._target_error(P[-1], target) <= 1.0
    assert np.all(np.diff(d.times) > 0)
    # every route posture is passed (the polyline through them), in order
    hits = [int(np.argmin(np.max(np.abs(P - q), axis=1))) for q in route.postures]
    assert hits == sorted(hits)
    assert max(np.min(np.max(np.abs(P - q), axis=1)) for q in route.postures) < 0.05


def test_a_spent_time_budget_ends_the_navigation_and_says_so(planar3, planar3_nav, tmp_path):
    """The task's time budget (a MoveIt request's allowed_planning_time) bounds the search:
    spent before a way is found, the plan is no_path and names the budget; a budget that
    suffices changes nothing."""
    cmap, path = planar3_nav
    tight = plan_task(_wall_task(tmp_path, path, time_budget=1e-9), robot=planar3, cmap=cmap)
    assert tight.status == "no_path" and not tight.reached
    assert "time budget of 1e-09 s ran out" in tight.summary["message"]
    ample = plan_task(_wall_task(tmp_path, path, time_budget=60.0), robot=planar3, cmap=cmap)
    free = plan_task(_wall_task(tmp_path, path), robot=planar3, cmap=cmap)
    assert ample.reached and free.reached
    assert np.array_equal(ample.trajectory.postures, free.trajectory.postures)


def test_a_joint_goal_is_reached_exactly_around_the_wall(planar3, planar3_nav, tmp_path):
    """A joint-space goal beyond the wall (a collision-free posture the pose target's route
    ends on) is the navigation's goal as it is: the plan ends on it to 1e-6 rad, collision-free,
    without a goal-posture search; a goal posture inside the wall is no_path, said so."""
    cmap, path = planar3_nav
    pose = plan_task(_wall_task(tmp_path, path), robot=planar3, cmap=cmap)
    assert pose.reached
    goal = np.asarray(pose.routes[0].goal, float)
    task = _wall_task(tmp_path, path, target={"joints": goal.tolist()})
    assert task.targets[0].joints is not None
    result = plan_task(task, robot=planar3, cmap=cmap)
    assert result.reached, result.summary
    assert result.summary["joint_error"] <= 1e-6
    assert np.max(np.abs(result.trajectory.postures[-1] - goal)) <= 1e-6
    assert result.collision.ok
    nav = result.summary["navigation"][0]
    assert nav["goals"] == 1 and nav["goal_seconds"] < 0.05  # no inverse-kinematics search
    inside = goal.copy()
    for q in np.linspace(planar3.lower, planar3.upper, 41):  # a posture in the wall
        if planar3.collision_geometry.collides(q, Scene(task.obstacles)):
            inside = q
            break
    assert not np.allclose(inside, goal)
    blocked = plan_task(_wall_task(tmp_path, path, target={"joints": inside.tolist()}),
                        robot=planar3, cmap=cmap)
    assert blocked.status == "no_path"
    assert "every goal posture collides" in blocked.summary["message"]


def test_a_colliding_descent_along_a_clear_route_follows_the_route(planar3, planar3_nav,
                                                                    tmp_path, monkeypatch):
    """When the final check finds the executed trajectory colliding although the route was
    checked clear (the descent cut a corner), the plan follows the route itself, checks it
    again, and names the fallback and its cause; a route whose motion collides leaves the plan
    colliding."""
    import dataclasses

    import cortical.assemble as assemble

    cmap, path = planar3_nav
    task = _wall_task(tmp_path, path)
    real = assemble.final_check
    calls = []

    def first_collides(robot, task, result):
        checked = real(robot, task, result)
        calls.append(checked)
        if len(calls) == 1:  # as if the descent had cut into the wall
            return dataclasses.replace(checked, status="colliding", reached=False)
        return checked

    monkeypatch.setattr(assemble, "final_check", first_collides)
    result = plan_task(task, robot=planar3, cmap=cmap)
    assert len(calls) == 2
    assert result.reached and result.collision.ok
    assert "route_followed" in result.summary["fallbacks"]
    assert result.summary["refine"]["route_followed_because"] == "the descent's path collides"
    calls.clear()
    monkeypatch.setattr(assemble.Planner, "follow_route_after", lambda self, targets: None)
    stays = plan_task(task, robot=planar3, cmap=cmap)
    assert stays.status == "colliding" and not stays.reached
