"""The compiled descent run (cortical.kernels.descent_run): a target's steps in one kernel
call take the steps of a kernel call per step, and the hand chain it senses the hand on is
Pinocchio's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numerics import count_terms
from test_clearance import SLIDER

from cortical import step as step_module
from cortical.bench import problems
from cortical.fields import JointLimitField, ParallelismField, TargetField
from cortical.planner import Planner, PlannerSettings
from cortical.robot import Robot
from cortical.task import TargetSpec


def _plans(robot, cmap, probs, fields, **settings):
    """(run, per step) plans of every problem: a compiled run per target, and a kernel call
    per step."""
    out = []
    for p in probs:
        pair = []
        for runs in (True, False):
            pl = Planner(robot, cmap, fields(p), PlannerSettings(**settings))
            pl.segment_runs = runs
            assert pl._runs == runs  # the run applies to these fields
            pair.append((pl.plan(p.start, [TargetSpec(p.position, p.rotation)]), pl))
        out.append(pair)
    return out


def _same(a, b, atol=1e-9):
    """The same descent (to rounding: the run senses the hand on the chain) and plan."""
    pa, pb = a.planned, b.planned
    assert pa.postures.shape == pb.postures.shape
    assert np.array_equal(pa.times, pb.times)
    assert np.allclose(pa.postures, pb.postures, rtol=0, atol=atol)
    assert np.allclose(pa.virtual_target, pb.virtual_target, rtol=0, atol=atol)
    assert np.allclose(pa.potential[1:], pb.potential[1:], rtol=1e-9, atol=1e-12,
                       equal_nan=True)  # NaN: the refinement segment of smooth: false
    assert a.status == b.status


@pytest.mark.parametrize("hand", ["sensed", "map"])
@pytest.mark.parametrize("kind", ["position", "pose"])
def test_run_takes_the_steps_of_a_kernel_call_per_step(panda, panda_map, hand, kind):
    """Panda reaches with the refinement on (a sensed hold ends on the target or when its
    error stalls, checked in the kernel on the chain's hand), targets near the limits of the
    joint box included (problems draw postures over the whole box)."""
    probs = problems(panda, 6, seed=21, kind=kind)

    def fields(p):
        return [TargetField(1.0, 0.05 if p.rotation is not None else 0.0),
                JointLimitField(panda.lower, panda.upper, 1.0, 0.1)]

    for (a, pa), (b, pb) in _plans(panda, panda_map, probs, fields, hand=hand):
        _same(a, b)
        assert pa._compiled.stats["walk"] == pb._compiled.stats["walk"] > 0
        assert pa._compiled.stats["tree"] == pb._compiled.stats["tree"]


@pytest.mark.parametrize("settings", [{"smooth": False}, {"gradient": "paper"},
                                      {"profile": "linear", "hand": "map"}])
def test_run_under_other_settings(panda, panda_map, settings):
    """The explicit step (no gain control, no previous step), the paper's gradient (eq. 6)
    and the linear virtual target with the map's hand: the same steps as a kernel call per
    step."""
    probs = problems(panda, 2, seed=26, kind="pose")
    for (a, _), (b, _) in _plans(panda, panda_map, probs,
                                 lambda p: [TargetField(1.0, 0.05)], **settings):
        _same(a, b)


def test_run_with_parallelism_and_a_waypoint(planar3, planar3_map):
    """The planar arm's parallelism field (the start's sum of joint angles) and two targets in
    a row: the gain control and the walk carry over from one target's run to the next."""
    start = planar3.posture("home")
    targets = [TargetSpec(planar3.hand_position(np.array(q)), None)
               for q in ([0.5, 1.2, 1.0], [1.2, 0.8, 1.5])]
    from cortical.map import CorticalMap

    m = planar3_map  # with a k-nearest activation (the compiled step's)
    cmap = CorticalMap(m.motor, m.sensory, m.variance, jacobian=m.jacobian, neighbours=16,
                       extra=m.extra)
    res = []
    for runs in (True, False):
        fields = [TargetField(1.0), ParallelismField(0.1),
                  JointLimitField(planar3.lower, planar3.upper, 1.0, 0.1)]
        pl = Planner(planar3, cmap, fields, PlannerSettings())
        pl.segment_runs = runs
        assert pl._runs == runs
        res.append(pl.plan(start, targets))
    _same(*res)
    hand = planar3.hand_position(res[0].planned.postures)
    assert np.min(np.linalg.norm(hand - targets[0].position, axis=1)) < 0.05  # passed near
    s = res[0].summary  # the parallelism field holds the hand off the waypoint: not reached
    assert s["final_error"] <= s["tolerance"]
    (w,) = s["waypoint_errors"]
    assert w["position"] < 0.05 and w["reached"] == (w["position"] <= s["tolerance"])
    assert res[0].reached == w["reached"]


def test_run_falls_back_to_the_kd_tree_where_the_walk_fails(panda, panda_map, monkeypatch):
    """With walks that keep no element (WALK_FACTOR = 0) every walk fails: the run stops at
    each step, the KD-tree gives the step's k nearest and the run resumes there, as a kernel
    call per step retries."""
    monkeypatch.setattr(step_module, "WALK_FACTOR", 0)
    p = problems(panda, 1, seed=22, kind="position")[0]
    out = []
    for runs in (True, False):
        pl = Planner(panda, panda_map, [TargetField(1.0)],
                     PlannerSettings(refine=False, duration=0.1, hold=0.05))
        pl.segment_runs = runs
        d = pl.descend(p.start, [TargetSpec(p.position, None)])
        out.append((d, pl._compiled.stats))
    (a, sa), (b, sb) = out
    assert sa["tree"] == sb["tree"] == a.steps == b.steps  # every step from the KD-tree
    assert sa["walk"] == 0
    assert np.allclose(np.array(a.postures), np.array(b.postures), rtol=0, atol=1e-9)


def test_run_with_the_sampled_obstacle_field(panda, panda_map):
    """The obstacle clearance sampled on the elements (a compiled field) in the run."""
    from cortical.obstacles import ObstacleField
    from cortical.scene import Scene, parse_obstacles

    scene = Scene(parse_obstacles([{"type": "box", "size": [0.3, 0.3, 0.3],
                                    "position": [0.5, 0.3, 0.3]}]))
    field = ObstacleField(panda.collision_geometry, scene, weight=1.0, margin=0.05,
                          lazy=False, order=0, variance=None, evaluate="map")
    probs = problems(panda, 3, seed=23, kind="position")
    for (a, _), (b, _) in _plans(panda, panda_map, probs, lambda p: [TargetField(1.0), field],
                                 refine=False):
        _same(a, b)


def test_run_with_the_self_collision_field(panda, panda_map, monkeypatch):
    """The self-collision field (python-fcl on the pairs its sphere cover brings near; on by
    default in every task) in the run: the kernel checks its quiet rule (no self pair of
    spheres within twice the margin) before each step and Python gives its terms only where
    the rule fails. Exactly the steps of evaluating it at every step (python-fcl's witness
    points make such descents sensitive to the last bit: both sense the hand on the chain);
    on these pose reaches the rule fails on some steps and holds on the others."""
    from cortical.clearance import sphere_cover
    from cortical.obstacles import SelfCollisionField

    cover = sphere_cover(panda.collision_geometry)
    calls = count_terms(monkeypatch, SelfCollisionField)
    evaluated = {True: 0, False: 0}
    for p in problems(panda, 4, seed=24, kind="pose"):
        pair = []
        for runs in (True, False):
            calls["n"] = 0
            fields = [TargetField(1.0, 0.05), SelfCollisionField(cover, 1.0, 0.03)]
            pl = Planner(panda, panda_map, fields, PlannerSettings())
            pl.segment_runs = runs
            assert pl._runs == runs
            pair.append(pl.plan(p.start, [TargetSpec(p.position, p.rotation)]))
            evaluated[runs] += calls["n"]
        a, b = pair
        assert np.array_equal(a.planned.postures, b.planned.postures)
        assert np.array_equal(a.trajectory.postures, b.trajectory.postures)
    assert 0 < evaluated[True] < evaluated[False]


def test_run_with_sphere_obstacles_and_self_collision(panda, panda_map, monkeypatch):
    """The sphere-cover obstacle field on a scene of primitives (a sphere, a box and a
    cylinder about the target) with the self-collision field: the kernel checks both quiet
    rules (no self pair within twice the margin, no sphere within twice the margin of an
    obstacle) and Python gives both fields' terms where one fails; exactly the steps of
    evaluating them at every step."""
    from cortical.clearance import sphere_cover
    from cortical.obstacles import SelfCollisionField, SphereObstacleField
    from cortical.scene import Scene, parse_obstacles

    cover = sphere_cover(panda.collision_geometry)
    calls = count_terms(monkeypatch, SphereObstacleField)
    probs = problems(panda, 3, seed=25, kind="position")
    evaluated = {True: 0, False: 0}
    for p in probs:
        x = p.position  # obstacles about the target: clear at the start, near at the end
        scene = Scene(parse_obstacles([
            {"type": "sphere", "radius": 0.03, "position": (x + [0, 0, 0.13]).tolist()},
            {"type": "box", "size": [0.06, 0.06, 0.06], "position": (x + [0, 0.15, 0]).tolist()},
            {"type": "cylinder", "radius": 0.02, "length": 0.2,
             "position": (x + [0, -0.15, 0]).tolist()}]))
        pair = []
        for runs in (True, False):
            calls["n"] = 0
            fields = [TargetField(1.0), SphereObstacleField(cover, scene, 1.0, 0.05),
                      SelfCollisionField(cover, 1.0, 0.03)]
            pl = Planner(panda, panda_map, fields, PlannerSettings())
            pl.segment_runs = runs
            assert pl._runs == runs
            pair.append(pl.plan(p.start, [TargetSpec(p.position, None)]))
            evaluated[runs] += calls["n"]
        a, b = pair
        assert np.array_equal(a.planned.postures, b.planned.postures)
    assert 0 < evaluated[True] < evaluated[False]


def test_no_run_with_a_mesh_obstacle(panda, panda_map, tmp_path):
    """A mesh obstacle's sphere distances are python-fcl's: no quiet rule, a kernel call per
    step."""
    import trimesh

    from cortical.clearance import sphere_cover
    from cortical.obstacles import SphereObstacleField
    from cortical.scene import Scene, parse_obstacles

    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "ball.stl")
    scene = Scene(parse_obstacles([{"type": "mesh", "file": str(tmp_path / "ball.stl"),
                                    "position": [0.4, 0.2, 0.4]}]))
    field = SphereObstacleField(sphere_cover(panda.collision_geometry), scene, 1.0, 0.05)
    assert field.quiet_gate() is None
    pl = Planner(panda, panda_map, [TargetField(1.0), field], PlannerSettings())
    assert pl._compiled is not None and not pl._runs


def test_run_along_a_navigation_route(panda, panda_map, tmp_path):
    """A task with a thin box on the hand's straight way: the virtual target follows the
    navigation field's route (the posture field along it, then the route's goal posture for
    the hold) with the sphere obstacle and self-collision fields on. The same plan in a
    compiled run per target as with a kernel call per step."""
    import yaml

    from cortical.assemble import task_planner
    from cortical.task import load_task

    panda_map.save(tmp_path / "panda.npz")
    x0 = panda.hand_position(panda.posture("ready"))
    goal = x0 + np.array([0.0, 0.36, 0.0])
    mid = 0.5 * (x0 + goal)
    doc = {"robot": str(Path(__file__).resolve().parents[1] / "robots" / "panda.yaml"),
           "map": str(tmp_path / "panda.npz"), "start": "ready",
           "target": {"position": goal.tolist()}, "duration": 2.0, "dt": 0.01,
           "obstacles": [{"type": "box", "size": [0.12, 0.02, 0.12],
                          "position": mid.tolist()}]}
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(doc))
    task = load_task(tmp_path / "task.yaml")
    out = {}
    for runs in (True, False):
        planner, start, _ = task_planner(task, panda, panda_map)
        planner.segment_runs = runs
        assert planner._runs == runs
        out[runs] = planner.plan(start, task.targets)
    a, b = out[True], out[False]
    assert len(a.routes) == 1 and a.reached  # along the route, to the target
    assert np.array_equal(a.planned.postures, b.planned.postures)
    assert np.array_equal(a.trajectory.postures, b.trajectory.postures)


@pytest.mark.parametrize("name", ["kinova", "ur5"])
def test_run_equals_the_numpy_step_on_other_arms(name):
    """Robots the defaults were not tuned on: the Kinova (continuous joints, whose angle the
    chain takes from mu) and the UR5. A compiled run (the hand sensed on the chain, the
    local activation by walks) against the numpy step (Pinocchio's hand, the KD-tree's k
    nearest): the same plans to 1e-9 rad."""
    from cortical.training import train

    robot = Robot.from_file(Path(__file__).resolve().parents[1] / "robots" / f"{name}.yaml")
    s = robot.map_settings.model_copy(update={"elements": 2000, "postures": 20000, "epochs": 2,
                                              "batch": 1024, "neighbours": 16})
    cmap = train(robot, s)
    start = list(robot.posture(next(iter(robot.postures))))
    for p in problems(robot, 3, seed=3, kind="position", start=start):
        out = []
        for compiled in (True, False):
            fields = [TargetField(1.0), JointLimitField(robot.lower, robot.upper, 1.0, 0.1)]
            pl = Planner(robot, cmap, fields, PlannerSettings(compiled=compiled))
            assert pl._runs == compiled
            out.append(pl.plan(p.start, [TargetSpec(p.position, None)]))
        a, b = out
        assert a.planned.postures.shape == b.planned.postures.shape
        assert np.allclose(a.planned.postures, b.planned.postures, rtol=0, atol=1e-9)
        assert a.status == b.status


ROBOTS = ["panda", "ur5", "kinova", "so100", "planar2"]


@pytest.mark.parametrize("name", ROBOTS)
def test_hand_chain_is_pinocchio_hand_frame(name, rng):
    """The chain's hand frame (placement and world-aligned Jacobian) is Pinocchio's at random
    postures (Kinova: continuous joints), and its Jacobian the finite difference of its
    placement."""
    robot = Robot.from_file(Path(__file__).resolve().parents[1] / "robots" / f"{name}.yaml")
    chain = robot.hand_chain
    assert chain is not None
    for mu in robot.sample(5, rng):
        J6, H = chain.frame(mu)
        J6p, Hp = robot.hand_frame(mu)
        assert np.allclose(H, Hp, rtol=0, atol=1e-12)
        assert np.allclose(J6, J6p, rtol=0, atol=1e-12)
    h, mu = 1e-6, robot.sample(1, rng)[0]
    J6, H = chain.frame(mu)
    for j in range(len(mu)):
        e = np.zeros(len(mu))
        e[j] = h
        Hp, Hm = chain.frame(mu + e)[1], chain.frame(mu - e)[1]
        assert np.allclose((Hp[:3, 3] - Hm[:3, 3]) / (2 * h), J6[:3, j], atol=1e-7)
        dR = (Hp[:3, :3] - Hm[:3, :3]) / (2 * h)
        w = J6[3:, j]
        skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        assert np.allclose(dR, skew @ H[:3, :3], atol=1e-7)


def test_hand_chain_with_prismatic_and_continuous_joints(tmp_path, rng):
    """An unaligned prismatic joint and an unaligned continuous joint: the chain's hand frame
    is Pinocchio's."""
    (tmp_path / "slider.urdf").write_text(SLIDER)
    (tmp_path / "slider.yaml").write_text("name: slider\nurdf: slider.urdf\n"
                                          "joints: [slide, turn]\nend_effector: hand\n")
    robot = Robot.from_file(tmp_path / "slider.yaml")
    chain = robot.hand_chain
    assert chain is not None and chain.arrays[3].any()
    for mu in robot.sample(5, rng):
        J6, H = chain.frame(mu)
        J6p, Hp = robot.hand_frame(mu)
        assert np.allclose(H, Hp, rtol=0, atol=1e-12)
        assert np.allclose(J6, J6p, rtol=0, atol=1e-12)


# the compiled and the numpy step on obstacle plans: python-fcl's witness points and the
# fields' gates make such descents sensitive to the last bit, so the two part after some
# steps (measured: up to 6e-4 rad of a posture, 6e-4 m of the hand on these scenes; a review
# saw 3.3e-3 rad on one of 8 Panda plans; on the same kind of scene with other seeds up to
# 1.2e-2 rad between two reaching plans, and reached / not reached on one of 23; the
# descents agree to rounding, 1e-18 to 1e-15 rad, over their first steps, and the recorded
# paths differ from their first sample on only through the refinement's correction blended
# back along the stretch): what must agree is the outcome
FINAL_TOL = 1e-2  # [rad]: the final postures, largest joint difference
HAND_TOL = 1e-2  # [m]: the descents' hand paths, largest distance at the same step


def _obstacle_task(panda, tmp_path, p, offset=0.12):
    """A Panda task from 'ready' to the problem's target, with a sphere and a box 12 cm on
    either side of the hand's straight way and a cylinder 20 cm above the target (the sphere
    obstacle and self-collision fields of every task on, no navigation)."""
    import yaml

    from cortical.task import load_task

    x0, x = panda.hand_position(p.start), p.position
    mid = 0.5 * (x0 + x)
    side = np.cross(x - x0, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    doc = {"robot": str(Path(__file__).resolve().parents[1] / "robots" / "panda.yaml"),
           "map": str(tmp_path / "panda.npz"), "start": "ready",
           "target": {"position": x.tolist()}, "duration": 2.0, "dt": 0.01,
           "virtual_target": "straight",
           "obstacles": [
               {"type": "sphere", "radius": 0.04, "position": (mid + offset * side).tolist()},
               {"type": "box", "size": [0.08, 0.08, 0.08],
                "position": (mid - offset * side).tolist()},
               {"type": "cylinder", "radius": 0.03, "length": 0.2,
                "position": (x + [0.0, 0.0, 0.2]).tolist()}]}
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(doc))
    return load_task(tmp_path / "task.yaml")


def test_compiled_and_numpy_obstacle_plans_agree_in_outcome(panda, panda_map, tmp_path):
    """Panda plans past three primitives near the arm, with the sphere obstacle and
    self-collision fields active, planned with the compiled step (a run per target) and with
    the numpy step: both reach the target, both are collision-free on the dense check (the
    plan's final check), their final postures agree to FINAL_TOL and their hand paths to
    HAND_TOL. The plans do part (beyond rounding) on some of these scenes: the tolerances are
    the test's, not a bound that holds by construction."""
    from cortical.assemble import final_check, task_planner
    from cortical.obstacles import SelfCollisionField, SphereObstacleField

    panda_map.save(tmp_path / "panda.npz")
    ready = list(panda.posture("ready"))
    probs = problems(panda, 4, seed=25, kind="position", start=ready)[1:4]
    parted = 0
    for p in probs:
        task = _obstacle_task(panda, tmp_path, p)
        out = {}
        for compiled in (True, False):
            planner, start, _ = task_planner(task, panda, panda_map, compiled=compiled)
            kinds = {type(f) for f in planner.fields}
            assert {SphereObstacleField, SelfCollisionField} <= kinds
            assert planner._runs == compiled
            out[compiled] = final_check(panda, task, planner.plan(start, task.targets))
        a, b = out[True], out[False]
        for r in (a, b):
            assert r.reached and r.status == "reached", r.status
            assert r.collision is not None and r.collision.ok
            assert not r.collision.collisions and not r.collision.self_collisions
            assert r.collision.min_clearance > 0.0
        final = np.abs(a.trajectory.postures[-1] - b.trajectory.postures[-1]).max()
        assert final <= FINAL_TOL, final
        ha, hb = (panda.hand_position(r.planned.postures) for r in (a, b))
        assert ha.shape == hb.shape  # the same number of descent steps
        hand = np.linalg.norm(ha - hb, axis=1).max()
        assert hand <= HAND_TOL, hand
        parted += not np.allclose(a.planned.postures, b.planned.postures, rtol=0, atol=1e-9)
    assert parted >= 1  # the scenes do exercise a parting of the two steps


def test_run_is_bit_identical_to_a_kernel_call_per_step_with_the_map_hand(panda, panda_map):
    """With the map's hand (no chain: the run's stand-in chain and, without Python fields, its
    stand-in quiet rules) and with the sphere obstacle and self-collision fields' rules, the
    run's named arguments (cortical.kernels.MapArrays, StepViews, RunSegment, QuietGates ...)
    give exactly the postures, potentials and gain state of one planner_step call per step."""
    from cortical.clearance import sphere_cover
    from cortical.obstacles import SelfCollisionField, SphereObstacleField
    from cortical.scene import Scene, parse_obstacles

    cover = sphere_cover(panda.collision_geometry)
    for p in problems(panda, 3, seed=27, kind="pose"):
        x = p.position
        scene = Scene(parse_obstacles([
            {"type": "sphere", "radius": 0.03, "position": (x + [0, 0, 0.13]).tolist()},
            {"type": "box", "size": [0.06, 0.06, 0.06], "position": (x + [0, 0.15, 0]).tolist()}]))
        for extra in ([], [SphereObstacleField(cover, scene, 1.0, 0.05),
                           SelfCollisionField(cover, 1.0, 0.03)]):
            pair = []
            for runs in (True, False):
                fields = [TargetField(1.0, 0.05),
                          JointLimitField(panda.lower, panda.upper, 1.0, 0.1), *extra]
                pl = Planner(panda, panda_map, fields, PlannerSettings(hand="map"))
                pl.segment_runs = runs
                assert pl._runs == runs
                pair.append(pl.plan(p.start, [TargetSpec(p.position, p.rotation)]))
            a, b = pair
            assert np.array_equal(a.planned.postures, b.planned.postures)
            assert np.array_equal(a.planned.potential, b.planned.potential, equal_nan=True)
            assert np.array_equal(a.planned.times, b.planned.times)
