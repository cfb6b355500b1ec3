"""Cost of the obstacle field on the 20,000-element Panda map and a three-box scene.

Prints, from one run:
  * building the samples of all 20,000 elements: naive (every link-obstacle pair at every
    element; measured on a seeded subset and scaled) against the pruned build (bounding
    spheres, then branch-and-bound FCL queries), and loading the per-scene cache;
  * the per-step cost of the field during descent: the cached map field (population code +
    first-order reconstruction, and the paper's zero-order eq. 4) against the exact option
    (direct FCL distance + witness-point Jacobian at the posture), as ratios;
  * the single-pair and all-pairs FCL query costs at one posture.

    python benchmarks/bench_obstacles.py [--map maps/panda.npz]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from cortical.geometry import RobotGeometry, pair_distance
from cortical.map import CorticalMap
from cortical.obstacles import ObstacleField
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles
from cortical.training import train

ROOT = Path(__file__).resolve().parents[1]
BOXES = [
    {"type": "box", "size": [0.2, 0.2, 0.2], "position": [0.5, 0.3, 0.3]},
    {"type": "box", "size": [0.2, 0.2, 0.2], "position": [0.5, -0.3, 0.3]},
    {"type": "box", "size": [0.1, 0.6, 0.1], "position": [0.4, 0.0, 0.8], "rpy": [0, 0, 0.3]},
]


def per_call(fn, args_list) -> float:
    """Mean seconds per call of fn over the argument list."""
    t0 = time.perf_counter()
    for a in args_list:
        fn(a)
    return (time.perf_counter() - t0) / len(args_list)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", type=Path, default=ROOT / "maps" / "panda.npz")
    p.add_argument("--naive-subset", type=int, default=500)
    args = p.parse_args(argv)
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    if args.map.is_file():
        cmap = CorticalMap.load(args.map, robot=robot)
    else:
        print(f"{args.map} not found: training the robot file's map (seeded)")
        cmap = train(robot)
    t0 = time.perf_counter()
    geom = RobotGeometry(robot)
    t_geom = time.perf_counter() - t0
    scene = Scene(parse_obstacles(BOXES))
    M = cmap.size
    print(f"Panda map: {M} elements, variance {cmap.variance:g} rad^2; scene: three boxes; "
          f"robot geometry: {len(geom.objects)} objects ({t_geom:.2f} s to build)")

    # ---- FCL query costs at one posture
    rng = np.random.default_rng(0)
    mus = robot.sample(200, rng)
    geom.place(mus[0])
    pairs = [(g, o) for g in range(len(geom.objects)) for o in range(len(scene))]
    t_pair = per_call(lambda go: pair_distance(geom.objects[go[0]], scene.objects[go[1]]),
                      pairs * 20)

    def all_pairs(mu):
        geom.place(mu)
        return min(pair_distance(geom.objects[g], scene.objects[o])[0] for g, o in pairs)

    t_all = per_call(all_pairs, mus)
    print(f"one pair query {t_pair * 1e6:.1f} us; all {len(pairs)} link-obstacle pairs of a "
          f"posture (with placement) {t_all * 1e3:.2f} ms")

    # ---- build: naive (subset, scaled) vs pruned vs cache
    sub = cmap.motor[np.random.default_rng(1).choice(M, args.naive_subset, replace=False)]
    t_naive = per_call(all_pairs, sub) * M
    with tempfile.TemporaryDirectory() as tmp:
        field = ObstacleField(geom, scene, margin=0.05, cache_dir=tmp)
        t0 = time.perf_counter()
        field.prepare(cmap)
        t_build = time.perf_counter() - t0
        st = field.stats
        again = ObstacleField(geom, scene, margin=0.05, cache_dir=tmp)
        t0 = time.perf_counter()
        again.prepare(cmap)
        t_cache = time.perf_counter() - t0
        if not again.stats["cached"]:
            raise SystemExit("cache was not used")
        field10 = ObstacleField(geom, scene, margin=0.10)
        t0 = time.perf_counter()
        field10.prepare(cmap)
        t_build10 = time.perf_counter() - t0
    print(f"\nbuild the samples of {M} elements (margin 0.05 m):")
    print(f"  naive, all pairs at every element   {t_naive:8.2f} s  (measured on "
          f"{args.naive_subset}, scaled)")
    print(f"  pruned (spheres + branch and bound) {t_build:8.2f} s  = naive / "
          f"{t_naive / t_build:.1f}; {st['near']} elements within the margin by the bounds, "
          f"{st['queries']} with an FCL query, {int(np.sum(field.values > 0))} non-zero")
    print(f"  pruned, margin 0.10 m               {t_build10:8.2f} s  "
          f"({field10.stats['near']} near elements)")
    print(f"  cached (load the .npz)              {t_cache * 1e3:8.1f} ms = build / "
          f"{t_build / t_cache:.0f}")

    # ---- per-step cost: postures near the obstacles, as during a descent
    near = cmap.motor[field.distances < 0.05]
    steps = near[np.random.default_rng(2).choice(len(near), 300)] + \
        np.random.default_rng(3).normal(0, 0.05, (300, robot.nq))
    f1 = ObstacleField(geom, scene, margin=0.05)
    f1.values, f1.distances, f1.gradients = field.values, field.distances, field.gradients
    f1._cmap_id = id(cmap)
    f0 = ObstacleField(geom, scene, margin=0.05, order=0, variance=None)
    f0.values, f0.distances, f0.gradients = field.values, field.distances, field.gradients
    f0._cmap_id = id(cmap)

    def map_step(f):
        return lambda mu: f.map_value_and_gradient(cmap, mu, cmap.population_code(mu), None)

    t_map1 = per_call(map_step(f1), steps)
    t_map0 = per_call(map_step(f0), steps)
    t_exact = per_call(lambda mu: field.exact(robot, mu, None), steps)
    t_code = per_call(lambda mu: cmap.population_code(mu), steps)
    print(f"\nper descent step (value + gradient at one posture; {len(steps)} postures near "
          "the boxes):")
    print(f"  map field, first order, auto variance {t_map1 * 1e6:8.1f} us")
    print(f"  map field, eq. 4 (paper), map's code  {t_map0 * 1e6:8.1f} us  (population code "
          f"alone {t_code * 1e6:.1f} us)")
    print(f"  exact: FCL distance + Jacobian        {t_exact * 1e6:8.1f} us")
    print(f"  ratios: exact / map first order = {t_exact / t_map1:.2f}, "
          f"exact / map eq. 4 = {t_exact / t_map0:.2f}; without the population code "
          f"(computed once per step for all fields): exact / map first order = "
          f"{t_exact / max(t_map1 - t_code, 1e-9):.1f}, exact / map eq. 4 = "
          f"{t_exact / max(t_map0 - t_code, 1e-9):.1f}")

    # ---- lazy: only the elements the descent activates (shelf task, map evaluation)
    from cortical.assemble import build_fields, settings_from_task
    from cortical.planner import Planner
    from cortical.task import load_task

    task = load_task(ROOT / "tasks" / "panda_shelf.yaml")
    start = robot.posture(task.start)
    shelf = Scene(task.obstacles)
    fields = [f for f in build_fields(robot, cmap, task) if f.name != "obstacles"]
    lazy = ObstacleField(geom, shelf, weight=1.0, margin=0.1, lazy=True)
    full = ObstacleField(geom, shelf, weight=1.0, margin=0.1)
    t0 = time.perf_counter()
    full.prepare(cmap)
    t_full = time.perf_counter() - t0
    planner = Planner(robot, cmap, [*fields, lazy], settings_from_task(task))
    t0 = time.perf_counter()
    planner.plan(start, task.targets)
    t_plan = time.perf_counter() - t0
    print("\nlazy samples on the shelf task (5 boxes, margin 0.1 m, map evaluation): the descent "
          f"activated {lazy.stats['computed']} of {M} elements, {lazy.stats['seconds']:.2f} s "
          f"of sampling inside a {t_plan:.2f} s plan, against {t_full:.2f} s to sample all "
          f"{M} elements up front")


if __name__ == "__main__":
    main()
