"""A seeded suite of generated Panda obstacle tasks, planned with and without the obstacle field.

Each task (``default_rng(seed + i)``): a start posture near 'ready' (each joint +-0.3 rad), a
target position from the forward kinematics of another posture near 'ready' (+-0.6 rad,
hand above z = 0.15 m and at least 0.2 m from the start hand), and 1-3 obstacles (box,
sphere, cylinder; random size and orientation) placed around the straight hand path between
30 % and 70 % of its length (5 cm spread). A task is kept only when the start posture and the
posture that generated the target are free (>= 3 cm from every obstacle, no self-collision),
so every task has a collision-free goal posture; the path between them may be blocked.

Variants (the ``fields.obstacles`` block of the task):
    none   no obstacle field (weight 0)
    exact  weight 0.3, margin 0.05 m, evaluated at the posture with direct FCL queries
    exact_w1  the same with weight 1
    exact_norefine  weight 0.3 without the planner's final (obstacle-blind) refinement
    map    weight 1.0, margin 0.1 m, samples on the 20,000 elements (first order, auto variance)

Success = final hand error <= 1 cm (exact FK) and the dense collision check is clean (obstacles
and self-collision, no robot point moving more than 1 cm between checks). Planning time is
the planner's own (field preparation included: built once per task, then cached).

    python benchmarks/obstacle_suite.py [--count 50] [--seed 1000] [--map maps/panda.npz]
        [--variants none,exact,exact_w1,map] [--json out/obstacle_suite.json]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cortical.assemble import plan_task
from cortical.check import check_trajectory
from cortical.files import atomic_output
from cortical.geometry import RobotGeometry
from cortical.map import CorticalMap
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles
from cortical.task import FieldsFile, ObstacleFieldFile, TargetSpec, load_task

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "none": None,
    "exact": {"weight": 0.3, "margin": 0.05, "evaluate": "exact"},
    "exact_w1": {"weight": 1.0, "margin": 0.05, "evaluate": "exact"},
    "exact_norefine": {"weight": 0.3, "margin": 0.05, "evaluate": "exact", "refine": False},
    "map": {"weight": 1.0, "margin": 0.1, "evaluate": "map"},
}


def generate(robot, geometry, count: int, seed: int) -> list[dict]:
    """``count`` tasks: dicts with start (N,), target (3,), obstacles (raw list), seed."""
    ready = robot.postures["ready"]
    lo, hi = robot.limits_lower, robot.limits_upper
    tasks = []
    i = 0
    while len(tasks) < count:
        rng = np.random.default_rng(seed + i)
        i += 1
        start = np.clip(ready + rng.uniform(-0.3, 0.3, robot.nq), lo, hi)
        goal = np.clip(ready + rng.uniform(-0.6, 0.6, robot.nq), lo, hi)
        x0, xt = robot.hand_position(start), robot.hand_position(goal)
        if xt[2] < 0.15 or np.linalg.norm(xt - x0) < 0.2:
            continue
        raw = []
        for _ in range(int(rng.integers(1, 4))):
            s = rng.uniform(0.3, 0.7)
            pos = x0 + s * (xt - x0) + rng.normal(0.0, 0.05, 3)
            kind = str(rng.choice(["box", "sphere", "cylinder"]))
            ob = {"type": kind, "position": [float(v) for v in pos]}
            if kind == "box":
                ob["size"] = [float(v) for v in rng.uniform(0.04, 0.12, 3)]
            elif kind == "sphere":
                ob["radius"] = float(rng.uniform(0.03, 0.07))
            else:
                ob["radius"] = float(rng.uniform(0.02, 0.05))
                ob["length"] = float(rng.uniform(0.1, 0.4))
            if kind != "sphere":
                ob["rpy"] = [float(v) for v in rng.uniform(-math.pi, math.pi, 3)]
            raw.append(ob)
        scene = Scene(parse_obstacles(raw))
        free = all(geometry.scene_distance(q, scene).distance >= 0.03
                   and geometry.self_distance(q).distance > 0 for q in (start, goal))
        if free:
            tasks.append({"index": len(tasks), "seed": seed + i - 1, "start": start,
                          "target": xt, "obstacles": raw})
    return tasks


def run(count: int = 50, seed: int = 1000, map_file: Path | None = None,
        variants=("none", "exact", "exact_w1", "map"), cache_dir: Path | None = None) -> dict:
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    geometry = RobotGeometry(robot)
    map_file = Path(map_file or ROOT / "maps" / "panda.npz")
    cmap = CorticalMap.load(map_file, robot=robot)
    template = load_task(ROOT / "tasks" / "panda_reach.yaml")
    cache = Path(cache_dir or tempfile.mkdtemp(prefix="obstacle_suite_"))
    tasks = generate(robot, geometry, count, seed)
    rows = {v: [] for v in variants}
    for t in tasks:
        obstacles = parse_obstacles(t["obstacles"])
        scene = Scene(obstacles)
        for v in variants:
            spec = dict(VARIANTS[v] or {})
            refine = spec.pop("refine", template.refine)
            fields = FieldsFile(obstacles=ObstacleFieldFile(**spec) if spec else None)
            task = replace(template, file=None, map_file=cache / "panda.npz",
                           start=tuple(float(x) for x in t["start"]),
                           targets=(TargetSpec(np.asarray(t["target"])),), duration=3.0,
                           obstacles=obstacles, fields=fields, refine=refine)
            t0 = time.perf_counter()
            result = plan_task(task, robot=robot, cmap=cmap)
            seconds = time.perf_counter() - t0
            report = check_trajectory(geometry, scene, result.trajectory, 0.01)
            hits = report.collisions + report.self_collisions
            descent_end = float(result.trajectory.times[result.summary["steps"]])
            rows[v].append({"task": t["index"], "final_error": result.final_error,
                            "first_collision_time": min(h[0] for h in hits) if hits else None,
                            "collision_in_refinement": bool(hits) and min(
                                h[0] for h in hits) > descent_end,
                            "clear": report.ok, "min_clearance": report.min_clearance,
                            "self_collision": bool(report.self_collisions),
                            "success": bool(result.final_error <= 0.01 and report.ok),
                            "plan_seconds": seconds, "check_seconds": report.seconds})
    summary = {}
    for v, rs in rows.items():
        clear = np.array([r["min_clearance"] for r in rs])
        summary[v] = {
            "tasks": len(rs),
            "success_rate": float(np.mean([r["success"] for r in rs])),
            "collision_free_rate": float(np.mean([r["clear"] for r in rs])),
            "reached_rate": float(np.mean([r["final_error"] <= 0.01 for r in rs])),
            "self_collision_rate": float(np.mean([r["self_collision"] for r in rs])),
            "collision_in_refinement_rate": float(np.mean([r["collision_in_refinement"]
                                                           for r in rs])),
            "median_min_clearance": float(np.median(clear)),
            "p10_min_clearance": float(np.percentile(clear, 10)),
            "median_plan_seconds": float(np.median([r["plan_seconds"] for r in rs])),
            "max_plan_seconds": float(np.max([r["plan_seconds"] for r in rs])),
            "median_check_seconds": float(np.median([r["check_seconds"] for r in rs])),
            "settings": VARIANTS[v],
        }
    return {"count": count, "seed": seed, "map": str(map_file), "summary": summary,
            "rows": rows, "tasks": [{**t, "start": t["start"].tolist(),
                                     "target": t["target"].tolist()} for t in tasks]}


def table(result: dict) -> str:
    lines = ["| obstacle field | success (<= 1 cm, no collision) | collision-free | reached "
             "| median min clearance | 10th pct clearance | median plan time "
             "| self-collisions | collisions first met in the refinement |",
             "|---|---|---|---|---|---|---|---|---|"]
    for v, s in result["summary"].items():
        lines.append(
            f"| {v} | {100 * s['success_rate']:.0f} % | {100 * s['collision_free_rate']:.0f} % "
            f"| {100 * s['reached_rate']:.0f} % | {1000 * s['median_min_clearance']:.1f} mm "
            f"| {1000 * s['p10_min_clearance']:.1f} mm | {s['median_plan_seconds']:.2f} s "
            f"| {100 * s['self_collision_rate']:.0f} % "
            f"| {100 * s['collision_in_refinement_rate']:.0f} % |")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--count", type=int, default=50)
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--map", type=Path, default=None)
    p.add_argument("--variants", default="none,exact,exact_w1,map")
    p.add_argument("--json", type=Path, default=None, help="write all rows as JSON")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    result = run(args.count, args.seed, args.map, tuple(args.variants.split(",")))
    print(f"{args.count} generated Panda obstacle tasks (seed {args.seed}), map {result['map']}")
    print(table(result))
    print(f"suite time {time.perf_counter() - t0:.0f} s")
    if args.json:
        with atomic_output(args.json, "w") as f:
            json.dump(result, f, indent=1, default=float)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
