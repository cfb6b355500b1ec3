"""Speed of the descent (issue 11): the compiled step, the local activation, batched plans.

Prints, in one run, every figure as a ratio against a baseline timed in the same process:

* **map step** (local activation by the walk over the lateral connections, eq. 1, the forward
  model and its Jacobian: one kernel call) against M = 1,000 ... 200,000 elements, next to the
  numpy step it replaces (warm-started KD-tree + numpy products) and Pinocchio's forward
  kinematics + Jacobian;
* **walk vs KD-tree**: the fraction of steps of real descents whose k nearest elements from
  the walk are the KD-tree's, and how often the KD-tree fallback ran;
* **planner steps**: a whole sensed-hand step (Pinocchio's hand + the compiled fields + the
  step) and a step with the obstacle clearance sampled on the map, compiled against numpy;
* **self-collision and collision checks**: the sphere cover's centres and self gaps at one
  posture (the default self-collision field's cheap part at every step) compiled against
  numpy, and the exact check of planned trajectories with the pairs python-fcl measures
  chosen by the cover against measuring them all (the same reports: checked);
* **batched plans**: plans per second of :func:`cortical.batch.run_lockstep` against the
  sequential loop at 500 tasks (the same plans: checked), the descents alone and whole plans;
* **first call**: the kernels' compile time in a fresh process with an empty numba cache,
  and their load time with the cache warm.

    OMP_NUM_THREADS=1 python benchmarks/bench_speed.py                 # ~25 min (trains maps)
    OMP_NUM_THREADS=1 python benchmarks/bench_speed.py --sizes 1000 20000 --tasks 100

Maps are trained once into maps/speed_<M>.npz (full range, 'pose' metric, one epoch: the cost
of a step depends on M and the graph, not on the last millimetre of accuracy; lateral
connections from 10 postures per element); the 50,000-element
bench map maps/panda_bench.npz (``cortical bench``) is used for the planner parts when present.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cortical import kernels  # noqa: E402
from cortical.bench import exact_cost, plain_step, problems, smooth_path  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.map import WALK_FACTOR, CorticalMap  # noqa: E402
from cortical.robot import Robot  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "maps"


def best_per_call(fn, items, repeats=5, chunk=25):
    """Seconds per item of fn(item): chunks of ``chunk`` items, best of ``repeats`` each."""
    total = 0.0
    for a in range(0, len(items), chunk):
        part = items[a:a + chunk]
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for it in part:
                fn(it)
            best = min(best, time.perf_counter() - t0)
        total += best
    return total / len(items)


def speed_map(robot, M):
    """The map of M elements for the step costs (trained once, then loaded)."""
    from cortical.training import train

    path = MAPS / f"speed_{M}.npz"
    if path.is_file():
        return CorticalMap.load(path, robot=robot)
    s = robot.map_settings.model_copy(update={
        "elements": M, "postures": max(40_000, 2 * M), "epochs": 1, "batch": 4096,
        "neighbours": 32, "order": 1, "init": "postures"})
    print(f"  training a {M}-element map for the step costs ...", flush=True)
    cmap = train(robot, s, metric="pose", self_clearance=False)
    # the lateral connections from 10 postures per element (one epoch of 2 per element leaves
    # the graph sparse; the robot files' maps present 5-15 per element)
    from cortical.lateral import connect_map

    lat = connect_map(cmap, robot, count=10 * M)
    cmap = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, jacobian=cmap.jacobian,
                       meta=cmap.meta, metric=cmap.metric,
                       extra={**cmap.extra, "lateral": lat.edges, "lateral_age": lat.age})
    MAPS.mkdir(exist_ok=True)
    cmap.save(path)
    return cmap


class MapStep:
    """The compiled map step along a path, as the planner runs it (one kernel call): the
    local activation from the last step (the last walk's bubble, or a new walk over the
    lateral connections; the KD-tree on the first step and when a walk fails), eq. 1, the
    forward model and its Jacobian. With ``check``, every step's k nearest are compared with a
    fresh KD-tree query."""

    def __init__(self, cmap, check=False):
        self.cmap = cmap
        self.metric = np.ones(cmap.motor.shape[1]) if cmap.metric is None else cmap.metric
        self.gscale = cmap.metric_sq / cmap.variance
        self.graph = cmap.walk_graph
        k = cmap.neighbours
        N = cmap.motor.shape[1]
        self.active, self.d2 = np.zeros(k, np.int64), np.zeros(k)
        self.bubble = np.zeros(2 + N + WALK_FACTOR * k * (N + 1))
        S = cmap.sensory.shape[1]
        self.code, self.map = np.zeros(k + N), np.zeros(S + S * N)
        self.mu = np.zeros(N)
        self.stamp = np.int64(0)
        order, rank, ws, indptr, indices = self.graph
        # the kernel's arguments: the same objects at every step (the stamp excepted), so the
        # kernel is called without numba's per-call type dispatch (cortical.kernels.entry)
        self.head = (self.mu, self.metric, ws, order, rank, cmap.motor, cmap.affine,
                     cmap.sensory, True, self.gscale, cmap.variance, indptr, indices,
                     cmap.neighbours, WALK_FACTOR * cmap.neighbours, cmap.walk_marks())
        self.tail = (self.active, self.d2, self.bubble, self.code, self.map)
        self.kernel = kernels.entry(kernels.map_step, self.head + (self.stamp,) + self.tail)
        self.started = False
        self.steps = self.trees = self.same = self.walks = 0
        self.check = check

    def __call__(self, mu):
        c = self.cmap
        ok = False
        self.mu[:] = mu
        if self.started:
            visited, ok = self.kernel(*self.head, c.next_stamp(), *self.tail)
            self.walks += visited > 0
        if not ok:
            self.active[:], self.d2[:] = c.nearest_tree(mu * self.metric)
            self.bubble[0] = 0.0
            kernels.code_forward(mu, self.active, self.d2, c.motor, c.affine, c.sensory, True,
                                 self.gscale, c.variance)
            self.trees += 1
        self.started = True
        self.steps += 1
        if self.check:
            ref, _ = c.nearest_exact(mu * self.metric)
            self.same += set(self.active.tolist()) == set(ref.tolist())


def _run_loop():
    """A numba loop of map steps along a path (no Python between steps, as in the compiled
    descent run): the map step's cost without its Python call."""
    from numba import njit

    @njit
    def loop(path, mu, metric, ws, order, rank, motor, affine, sensory, first_order, gscale,
             variance, indptr, indices, k, ef, mark, stamp, active, d2, bubble, code, out_map):
        ok_all = 0
        for i in range(path.shape[0]):
            for n in range(path.shape[1]):
                mu[n] = path[i, n]
            _, ok = kernels.map_step(mu, metric, ws, order, rank, motor, affine, sensory,
                                     first_order, gscale, variance, indptr, indices, k, ef, mark,
                                     stamp + i, active, d2, bubble, code, out_map)
            ok_all += ok
        return ok_all

    return loop


def in_run(step, path, repeats=5):
    """Seconds per map step of ``step`` (a :class:`MapStep`) along ``path`` inside one numba
    loop, best of ``repeats``, each from the path's first posture's bubble."""
    loop = _run_loop()
    c = step.cmap
    best = math.inf
    for _ in range(repeats + 1):  # the first compiles
        step.bubble[0] = 0.0
        step(path[0])
        stamp = c.reserve_stamps(len(path))
        t0 = time.perf_counter()
        ok = loop(path[1:], *step.head[:16], np.int64(stamp), *step.tail)
        best = min(best, time.perf_counter() - t0)
        if ok != len(path) - 1:  # a walk failed: the Python step's KD-tree fallback is needed
            return math.nan
    return best / (len(path) - 1)


def part_map_step(robot, sizes, out):
    path = smooth_path(robot, 2000, seed=3)
    exact = exact_cost(robot, path[:500])
    print("\n## Map step against M (walk + eq. 1 + forward model and Jacobian, one kernel "
          "call; 2,000-step smooth path, best of 5 per 25-step chunk, one core)")
    print(f"Pinocchio in this process: FK + Jacobian {exact['fk_jac'] * 1e6:.1f} us, the "
          f"toolkit's observe_jacobian {exact['observe_jacobian'] * 1e6:.1f} us\n")
    print("| M | map step us | in a compiled run us | without new walks us | per new walk us | "
          "numpy step us | numpy / map | map / Pinocchio FK+J | same k nearest as the KD-tree | "
          "new walks | KD-tree queries |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for M in sizes:
        cmap = speed_map(robot, M)
        cmap.tree  # noqa: B018 (built outside the timing)
        _ = cmap.affine
        step = MapStep(cmap)
        step(path[0])
        sec = best_per_call(step, path)
        run_sec = in_run(step, path)
        # the same steps at one posture: every step a warm hit of the first step's bubble
        still_sec = in_run(step, np.repeat(path[:1], len(path), axis=0))
        numpy_sec = best_per_call(lambda mu, c=cmap: plain_step(c, mu), path[:500])
        check = MapStep(cmap, check=True)
        for mu in path:
            check(mu)
        same = check.same / check.steps
        fallback = check.trees / len(path)
        walks = check.walks / len(path)
        per_walk = (run_sec - still_sec) / max(walks, 1e-9)
        rows.append({"M": M, "map_step": sec, "in_run": run_sec, "still": still_sec,
                     "per_walk": per_walk, "numpy_step": numpy_sec,
                     "same": same, "fallback": fallback, "walks": walks})
        print(f"| {M:,} | {sec * 1e6:.2f} | {run_sec * 1e6:.2f} | {still_sec * 1e6:.2f} | "
              f"{per_walk * 1e6:.0f} | {numpy_sec * 1e6:.1f} | "
              f"{numpy_sec / sec:.1f} | "
              f"{sec / exact['fk_jac']:.2f} | {100 * same:.2f} % | {100 * walks:.1f} % | "
              f"{100 * fallback:.2f} % |", flush=True)
    flat = max(r["map_step"] for r in rows) / min(r["map_step"] for r in rows)
    flat_run = max(r["in_run"] for r in rows) / min(r["in_run"] for r in rows)
    flat_still = max(r["still"] for r in rows) / min(r["still"] for r in rows)
    walks = [r["walks"] for r in rows]
    print(f"\nslowest / fastest map step over the sizes: {flat:.2f}x ({flat_run:.2f}x in a "
          f"compiled run, {flat_still:.2f}x without new walks). What grows is how often a new "
          f"walk is needed ({100 * min(walks):.1f} % to {100 * max(walks):.1f} % of the steps): "
          "the bubble of a fixed number of elements shrinks in joint space as M grows (its "
          "radius as M^(-1/N)), so a path of a given length leaves it more often")
    out["map_step"] = {"rows": rows, "exact": exact, "flat": flat, "flat_in_run": flat_run,
                       "flat_without_walks": flat_still}


def bench_map(robot):
    path = MAPS / "panda_bench.npz"
    if not path.is_file():
        path = MAPS / "panda.npz"
    return CorticalMap.load(path, robot=robot), path


def _plan_steps(robot, cmap, probs, fields_fn, compiled, hand="sensed", runs=True):
    """Seconds per descent step and the walk statistics over plans of ``probs`` (``runs``
    off: a kernel call per step instead of a compiled run per target)."""
    from cortical.planner import Planner, PlannerSettings
    from cortical.task import TargetSpec

    steps = sec = 0.0
    walk = {"walk": 0, "tree": 0, "same": 0, "python": 0, "steps": 0}
    for i, p in enumerate([probs[0], *probs]):  # the first untimed: the kernels' loading
        # (a first call's cost, reported by the first-call part) is not a step's
        pl = Planner(robot, cmap, fields_fn(), PlannerSettings(hand=hand, compiled=compiled,
                                                                refine=False))
        pl.segment_runs = runs
        d = pl.descend(p.start, [TargetSpec(p.position, p.rotation)])
        if i == 0:
            continue
        steps += d.steps
        sec += d.seconds
        if pl._compiled is not None:
            walk["walk"] += pl._compiled.stats["walk"]
            walk["tree"] += pl._compiled.stats["tree"]
            walk["python"] += pl._compiled.stats["python"]
        walk["steps"] += d.steps
    return sec / steps, walk


def walk_agreement(robot, cmap, probs):
    """Along real descents (sensed hand): the fraction of walked steps whose k nearest are
    the KD-tree's."""
    from cortical.fields import TargetField
    from cortical.planner import Planner, PlannerSettings
    from cortical.task import TargetSpec

    same = walked = steps = 0
    for p in probs:
        pl = Planner(robot, cmap, [TargetField(1.0, 0.05 if p.rotation is not None else 0.0)],
                     PlannerSettings(refine=False))
        pl.segment_runs = False  # a kernel call per step, to compare each step's k nearest
        # (a compiled run takes the same steps: tests/test_segment_runs.py)
        cs = pl._compiled
        run = pl.descent(p.start, [TargetSpec(p.position, p.rotation)])
        try:
            mu, ctx = next(run)
            while True:
                res = pl.step(mu, ctx)
                steps += 1
                if cs.walked:
                    walked += 1
                    ref, _ = cmap.nearest_exact(cs.mu * cs.metric)
                    same += set(cs.args["active"].tolist()) == set(ref.tolist())
                mu, ctx = run.send(res)
        except StopIteration:
            pass
    return same / max(walked, 1), walked / max(steps, 1), steps


def part_planner_step(robot, out, count):
    from cortical.fields import TargetField
    from cortical.obstacles import ObstacleField
    from cortical.scene import Scene, parse_obstacles

    cmap, path = bench_map(robot)
    print(f"\n## Planner steps ({path.name}, M = {cmap.size:,}; {count} reaches from 'ready', "
          "descent only, seconds per step)")
    probs = problems(robot, count, seed=0, kind="position")
    exact = exact_cost(robot, smooth_path(robot, 300, seed=4))
    rows = {}
    for name, fn in (
            ("sensed hand, target field", lambda: [TargetField(1.0)]),
            ("map hand (open loop), target field", lambda: [TargetField(1.0)])):
        hand = "map" if name.startswith("map") else "sensed"
        c, walk = _plan_steps(robot, cmap, probs, fn, True, hand)
        s, _ = _plan_steps(robot, cmap, probs, fn, True, hand, runs=False)
        n, _ = _plan_steps(robot, cmap, probs, fn, False, hand)
        rows[name] = (c, s, n, walk)
    # the obstacle clearance sampled once per scene on every element (a box beside the arm)
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.3, 0.3, 0.3],
                                    "position": [0.5, 0.3, 0.3]}]))
    field = ObstacleField(robot.collision_geometry, scene, weight=1.0, margin=0.05,
                          lazy=False, order=0, variance=None, evaluate="map")
    t0 = time.perf_counter()
    field.prepare(cmap)
    prep = time.perf_counter() - t0
    fn = lambda: [TargetField(1.0), field]  # noqa: E731
    c, walk = _plan_steps(robot, cmap, probs, fn, True)
    s, _ = _plan_steps(robot, cmap, probs, fn, True, runs=False)
    n, _ = _plan_steps(robot, cmap, probs, fn, False)
    rows["sensed hand, target + sampled obstacle field"] = (c, s, n, walk)
    # every task's default: the self-collision field on the compiled sphere cover
    from cortical.clearance import sphere_cover
    from cortical.obstacles import SelfCollisionField

    selfc = SelfCollisionField(sphere_cover(robot.collision_geometry), 1.0, 0.03)
    fn = lambda: [TargetField(1.0), selfc]  # noqa: E731
    c, walk = _plan_steps(robot, cmap, probs, fn, True)
    s, _ = _plan_steps(robot, cmap, probs, fn, True, runs=False)
    n, _ = _plan_steps(robot, cmap, probs, fn, False)
    rows["sensed hand, target + self-collision field (a task's default)"] = (c, s, n, walk)
    print("| step | compiled us | kernel call per step us | numpy us | numpy / compiled | "
          "compiled / Pinocchio observe_jacobian | walked steps |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, (c, s, n, walk) in rows.items():
        frac = walk["walk"] / max(walk["walk"] + walk["tree"], 1)
        print(f"| {name} | {c * 1e6:.1f} | {s * 1e6:.1f} | {n * 1e6:.1f} | {n / c:.1f} | "
              f"{c / exact['observe_jacobian']:.2f} | {100 * frac:.1f} % |")
    w = rows["sensed hand, target + self-collision field (a task's default)"][3]
    print(f"\n(compiled: a target's steps in one kernel call, cortical.kernels.descent_run; the "
          f"self-collision field's quiet rule is checked in the kernel and its python-fcl terms "
          f"computed in Python where a self pair of spheres comes within twice its margin: on "
          f"{100 * w['python'] / max(w['steps'], 1):.1f} % of these steps)")
    print(f"\n(the obstacle samples of all {cmap.size:,} elements: {prep:.1f} s once per scene, "
          f"{field.stats.get('near')} elements within the margin)")
    pos = problems(robot, count, seed=1, kind="position")
    pose = problems(robot, count, seed=1, kind="pose")
    sp, wp, n1 = walk_agreement(robot, cmap, pos)
    so, wo, n2 = walk_agreement(robot, cmap, pose)
    print(f"\nwalk vs KD-tree along real descents: same k nearest on {100 * sp:.2f} % of the "
          f"walked steps (positions, {n1} steps, {100 * wp:.1f} % walked) and {100 * so:.2f} % "
          f"(poses, {n2} steps, {100 * wo:.1f} % walked)")
    out["planner_step"] = {"rows": {k: {"compiled": v[0], "per_step_kernel": v[1],
                                        "numpy": v[2]} for k, v in rows.items()},
                           "exact": exact, "walk_same": {"position": sp, "pose": so},
                           "obstacle_prepare_seconds": prep}


def _numpy_self_gaps(cover, mu):
    """The baseline of the compiled cover: centres by Pinocchio's forward kinematics and a
    numpy placement per joint, gaps by numpy."""
    from cortical.clearance import _place

    R, t = cover._joint_poses_pinocchio(np.asarray(mu, float)[None])
    c = _place(R, t, cover.joint, cover.local)[0]
    sp = cover.self_pairs
    return np.linalg.norm(c[sp[:, 0]] - c[sp[:, 1]], axis=1) - cover.radius[sp[:, 0]] \
        - cover.radius[sp[:, 1]]


def part_collision(robot, out, count):
    """The self-collision field (on by default in every task) and the exact collision check
    of planned trajectories, on the compiled sphere cover against their plain forms."""
    from cortical.check import check_trajectory
    from cortical.clearance import sphere_cover
    from cortical.fields import TargetField
    from cortical.obstacles import SelfCollisionField
    from cortical.planner import Planner, PlannerSettings
    from cortical.scene import Scene, parse_obstacles
    from cortical.task import TargetSpec

    geom = robot.collision_geometry
    cover = sphere_cover(geom)
    field = SelfCollisionField(cover, 1.0, 0.03)
    mus = robot.sample(200, np.random.default_rng(5))
    assert all(np.allclose(cover.self_gaps(cover.centers_at(m)), _numpy_self_gaps(cover, m),
                           atol=1e-12) for m in mus[:20])
    compiled = best_per_call(lambda m: cover.self_gaps(cover.centers_at(m)), list(mus))
    plain = best_per_call(lambda m: _numpy_self_gaps(cover, m), list(mus))
    terms = best_per_call(field.terms, list(mus))
    print(f"\n## Self-collision and collision checks (Panda: {cover.size} spheres, "
          f"{len(cover.self_pairs)} sphere self pairs, {len(geom.self_pairs)} object pairs)")
    print("| per posture | compiled cover us | numpy cover us | numpy / compiled |")
    print("|---|---:|---:|---:|")
    print(f"| sphere centres + self gaps | {compiled * 1e6:.1f} | {plain * 1e6:.1f} | "
          f"{plain / compiled:.1f} |")
    print(f"| whole self-collision field at random postures (python-fcl on the near pairs) | "
          f"{terms * 1e6:.1f} | | |")
    # the exact check of planned trajectories: a box beside the arm, self-collision on
    cmap, _ = bench_map(robot)
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.3, 0.3, 0.3],
                                    "position": [0.5, 0.3, 0.3]}]))
    trajs = []
    for p in problems(robot, count, seed=2, kind="position"):
        pl = Planner(robot, cmap, [TargetField(1.0), field], PlannerSettings())
        trajs.append(pl.plan(p.start, [TargetSpec(p.position, p.rotation)]).trajectory)
    rows, same = {}, 0
    for name, kw in (("with the smallest clearances (cortical plan's report)", {}),
                     ("contacts only (the refinement's validator)", {"clearance": False})):
        t_fast = t_plain = 0.0
        for tr in trajs:
            t0 = time.perf_counter()
            fast = check_trajectory(geom, scene, tr, cover=cover, **kw)
            t1 = time.perf_counter()
            ref = check_trajectory(geom, scene, tr, cover=False)
            t_plain += time.perf_counter() - t1
            t_fast += t1 - t0
            same += (fast.collisions == ref.collisions and fast.ok == ref.ok
                     and fast.self_collisions == ref.self_collisions
                     and (bool(kw) or abs(fast.min_clearance - ref.min_clearance) < 1e-9))
        rows[name] = (t_fast / len(trajs), t_plain / len(trajs))
    print(f"\n{len(trajs)} planned Panda reaches (1 kHz, {min(len(t.times) for t in trajs)}-"
          f"{max(len(t.times) for t in trajs)} samples), checked against a box and "
          "themselves; same report as the plain check in "
          f"{same} of {2 * len(trajs)}:")
    print("| check | culled by the cover ms | plain ms | plain / culled |")
    print("|---|---:|---:|---:|")
    for name, (f, p) in rows.items():
        print(f"| {name} | {f * 1e3:.1f} | {p * 1e3:.1f} | {p / f:.1f} |")
    out["collision"] = {"centers_gaps": {"compiled": compiled, "numpy": plain},
                        "self_field_terms": terms, "check": rows, "same": same,
                        "plans": len(trajs)}


def part_batched(robot, out, count):
    from cortical.batch import run_lockstep
    from cortical.fields import TargetField
    from cortical.planner import Planner, PlannerSettings
    from cortical.task import TargetSpec

    cmap, path = bench_map(robot)
    probs = problems(robot, count, seed=2, kind="position")
    targets = [[TargetSpec(p.position, None)] for p in probs]
    starts = [p.start for p in probs]
    print(f"\n## Batched plans ({count} position reaches, {path.name}; the same plans, one "
          "at a time and in lockstep)")

    def planners(runs=True):
        out = [Planner(robot, cmap, [TargetField(1.0)], PlannerSettings()) for _ in probs]
        for p in out:
            p.segment_runs = runs
        return out

    rows = {}
    # descents alone: one at a time with a kernel call per step (the baseline), in lockstep
    # (step_many: one kernel call per step for all), and one at a time with a compiled run per
    # target (what plans use)
    ps = planners(runs=False)
    t0 = time.perf_counter()
    seq_d = [p.descend(s, t) for p, s, t in zip(ps, starts, targets, strict=True)]
    seq_descent = time.perf_counter() - t0
    ps = planners()
    t0 = time.perf_counter()
    run_d = [p.descend(s, t) for p, s, t in zip(ps, starts, targets, strict=True)]
    run_descent = time.perf_counter() - t0
    ps = planners(runs=False)
    t0 = time.perf_counter()
    runs = [p.descent(s, t) for p, s, t in zip(ps, starts, targets, strict=True)]
    from cortical.step import step_many

    pending = {i: next(r) for i, r in enumerate(runs)}
    bat_d = [None] * len(runs)
    while pending:
        for i, (mu, ctx) in pending.items():
            ps[i].prepare_step(mu, ctx)
        step_many([ps[i]._compiled for i in pending])
        for i in list(pending):
            try:
                pending[i] = runs[i].send(ps[i].stepped())
            except StopIteration as stop:
                bat_d[i] = stop.value
                del pending[i]
    bat_descent = time.perf_counter() - t0
    same = all(np.array_equal(np.asarray(a.postures), np.asarray(b.postures))
               for a, b in zip(seq_d, bat_d, strict=True))
    # the compiled run senses the hand on the chain (Pinocchio's to 1e-12): equal to rounding
    close = all(np.allclose(np.asarray(a.postures), np.asarray(b.postures), atol=1e-9, rtol=0)
                for a, b in zip(seq_d, run_d, strict=True))
    rows["descents, lockstep (step_many)"] = (seq_descent, bat_descent, same)
    rows["descents, a compiled run per target"] = (seq_descent, run_descent, close)
    # whole plans (descent, refinement, record with TOPP-RA timing)
    ps = planners()
    t0 = time.perf_counter()
    seq = [p.plan(s, t) for p, s, t in zip(ps, starts, targets, strict=True)]
    seq_plan = time.perf_counter() - t0
    t0 = time.perf_counter()
    bat = run_lockstep(planners(), starts, targets)
    bat_plan = time.perf_counter() - t0
    same_plans = all(np.array_equal(a.trajectory.postures, b.trajectory.postures)
                     for a, b in zip(seq, bat, strict=True))
    rows["whole plans, run_lockstep"] = (seq_plan, bat_plan, same_plans)
    print("| part | baseline plans/s | plans/s | ratio | same result |")
    print("|---|---:|---:|---:|---|")
    for name, (a, b, ok) in rows.items():
        print(f"| {name} | {count / a:.1f} | {count / b:.1f} | {a / b:.2f} | {ok} |")
    rec = seq_plan - run_descent
    print(f"\n(baselines: descents one at a time with a kernel call per step; whole plans one at "
          f"a time, plan()) of a sequential plan: descent {1e3 * run_descent / count:.1f} ms, "
          f"refinement and record (TOPP-RA timing at 1 kHz, summary) {1e3 * rec / count:.1f} "
          f"ms; reached {sum(r.reached for r in bat)}/{count}")
    out["batched"] = {k: {"baseline": a, "measured": b, "same": ok}
                      for k, (a, b, ok) in rows.items()}


FIRST_CALL = """
import time, numpy as np
t0 = time.perf_counter()
from cortical import kernels
from cortical.fields import TargetField
from cortical.planner import Planner, PlannerSettings
from cortical.map import CorticalMap
from cortical.robot import Robot
from cortical.task import TargetSpec
r = Robot.from_file({robot!r})
m = CorticalMap.load({map!r}, robot=r)
t1 = time.perf_counter()
p = Planner(r, m, [TargetField(1.0)], PlannerSettings(refine=False, duration=0.05, hold=0))
p.descend(r.posture('ready'), [TargetSpec(r.hand_position(r.posture('ready')) + 0.01, None)])
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def part_first_call(out):
    robot_file = str(ROOT / "robots" / "panda.yaml")
    map_file = str(bench_map(Robot.from_file(robot_file))[1])
    code = FIRST_CALL.format(robot=robot_file, map=map_file)
    res = {}
    with tempfile.TemporaryDirectory() as cold:
        for name, env in (("empty cache", {"NUMBA_CACHE_DIR": cold}),
                          ("warm cache", {"NUMBA_CACHE_DIR": cold})):
            r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                               env={**os.environ, **env}, check=True)
            res[name] = float(r.stdout.split()[1])
    print("\n## First call of the compiled step (a fresh process: the first descent step, "
          "loading robot and map excluded)")
    print(f"compile with an empty numba cache: {res['empty cache']:.1f} s; with the cache "
          f"warm (another process compiled it): {res['warm cache']:.2f} s "
          f"({res['empty cache'] / res['warm cache']:.0f}x less)")
    out["first_call"] = res


def part_startup(out):
    task = ROOT / "tasks" / "panda_reach.yaml"
    exe = Path(sys.executable).with_name("cortical")
    with tempfile.TemporaryDirectory() as tmp:
        def wall(cmd):
            best = math.inf
            for _ in range(3):
                t0 = time.perf_counter()
                subprocess.run(cmd, capture_output=True, check=False)
                best = min(best, time.perf_counter() - t0)
            return best

        imp = wall([sys.executable, "-c", "import cortical"])
        plan = wall([str(exe), "plan", str(task), "-o", str(Path(tmp) / "t.csv")])
    print(f"\n## Start-up (best of 3): python -c 'import cortical' {imp:.2f} s; cortical plan "
          f"tasks/panda_reach.yaml {plan:.2f} s ({plan - imp:.2f} s beyond the import, "
          f"{plan / imp:.1f}x)")
    out["startup"] = {"import": imp, "plan": plan}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+",
                    default=[1000, 5000, 20_000, 50_000, 200_000])
    ap.add_argument("--tasks", type=int, default=500, help="plans of the batched part")
    ap.add_argument("--count", type=int, default=50, help="reaches of the planner-step part")
    ap.add_argument("--parts", nargs="+", default=["first", "map", "planner", "collision",
                                                   "batched", "startup"])
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    out: dict = {}
    if "first" in args.parts:
        part_first_call(out)
    if "map" in args.parts:
        part_map_step(robot, args.sizes, out)
    if "planner" in args.parts:
        part_planner_step(robot, out, args.count)
    if "collision" in args.parts:
        part_collision(robot, out, min(args.count, 30))
    if "batched" in args.parts:
        part_batched(robot, out, args.tasks)
    if "startup" in args.parts:
        part_startup(out)
    if args.json:
        with atomic_output(args.json, "w") as f:
            json.dump(out, f, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
