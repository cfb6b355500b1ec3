"""The compiled bridge (cortical.bridge.connect) against the navigation's Python _bridge on
hard MotionBenchMaker Panda problems: start = task.start, goal = task.targets[-1].joints,
directly (one start, one goal), at 10 mm funnelled to 5 mm at the goal and at 0 mm.

    python benchmarks/bench_bridge.py [--rounds 20000] [--python-rounds 1500] [--seed 0]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cortical import navigation
from cortical.bridge import connect
from cortical.clearance import sphere_cover
from cortical.collide import Checker
from cortical.navigation import NavigationSettings, _Funnel
from cortical.robot import Robot
from cortical.scene import Scene
from cortical.task import load_task

MBM = Path("/work/main/out/mbm/tasks")
ROBOT = Path(__file__).resolve().parents[1] / "robots" / "panda_mbm.yaml"
HARD = ["cage_0001", "cage_0006", "cage_0007", "cage_0009", "cage_0012",
        "bookshelf_small_0006", "bookshelf_small_0009", "bookshelf_tall_0002",
        "bookshelf_thin_0004"]


class _Pair:
    """The two-node graph _bridge grows on (start 0, goal 1)."""

    def __init__(self, nodes):
        self.nodes = nodes

    def add(self, postures, free, k):
        pass

    def link(self, a, b):
        pass


def python_bridge(cover, geometry, scene, start, goal, lower, upper, c, funnel, rounds, seed):
    s = NavigationSettings(clearance=c, bridge=rounds, seed=seed)
    checker = Checker(cover, scene, c)
    own = {k: min(c, geometry.scene_distance(q, scene).distance) for k, q in
           enumerate((start, goal))}
    info: dict = {}
    t = time.perf_counter()
    path = navigation._bridge(_Pair(np.array([start, goal])), 0, [1], set(), own, checker,
                              lower, upper, s, np.random.default_rng(seed), info, funnel)
    return path is not None, time.perf_counter() - t, info["bridge"]["rounds"]


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rounds", type=int, default=20000)
    p.add_argument("--python-rounds", type=int, default=1500)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-python", action="store_true")
    p.add_argument("--problems", nargs="*", default=HARD)
    a = p.parse_args(argv)
    robot = Robot.from_file(ROBOT)
    geometry = robot.collision_geometry
    cover = sphere_cover(geometry)
    lower, upper = robot.lower, robot.upper
    warm = True
    print("problem              clear  own[mm]  compiled: ok rounds  s     r/s kernel  blocked  "
          "exact/free escape | python: ok rounds  s    r/s")
    for name in a.problems:
        task = load_task(MBM / f"{name}.yaml")
        scene = Scene(task.obstacles)
        checker = Checker(cover, scene, 0.01)
        core = checker.core
        start = np.asarray(task.start, float)
        goal = np.asarray(task.targets[-1].joints, float)
        own = np.array([min(0.01, geometry.scene_distance(q, scene).distance)
                        for q in (start, goal)])
        for c in (0.01, 0.0):
            if c > 0:
                floor = own.copy()
                floor[1] = min(floor[1], 0.005)
                funnel = _Funnel(c, np.array([start, goal]), floor, 0.5)
                clearance = funnel
            else:
                funnel, clearance = None, 0.0
            if warm:  # numba's compilation (or cache load) left out of the times
                connect(core, [start], [goal], lower, upper, clearance=clearance,
                        rounds=a.rounds, seed=a.seed)
                warm = False
            res = connect(core, [start], [goal], lower, upper, clearance=clearance,
                          rounds=a.rounds, seed=a.seed)
            i = res.info
            if res.path is not None:  # python-fcl at every dense posture
                dense = np.vstack([navigation.segment_postures(x, y, 0.01)
                                   for x, y in zip(res.path[:-1], res.path[1:], strict=True)])
                hits = sum(bool(geometry.collides(q, scene)) for q in dense)
                if hits:
                    print(f"  !! {hits} dense postures in contact")
            esc = "" if i.escaped[1] is None else "+" if i.escaped[1] else "-"
            line = (f"{name:20s} {1000 * c:4.0f}  {1000 * own[0]:4.1f}/{1000 * own[1]:4.1f}  "
                    f"{'yes' if i.joined else 'no ':3s} {i.rounds:6d} {i.seconds:6.2f} "
                    f"{i.rate:6.0f} {i.kernel_rate:6.0f} {i.sphere_blocked:6d}/{i.extensions:<6d} "
                    f"{i.exact_motions:5d}/{i.exact_free:<4d} {i.escape_motions:3d}{esc}")
            if not a.no_python:
                ok, sec, n = python_bridge(cover, geometry, scene, start, goal, lower, upper,
                                           c, funnel, a.python_rounds, a.seed)
                line += f" | {'yes' if ok else 'no ':3s} {n:6d} {sec:6.2f} {n / sec:6.0f}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
