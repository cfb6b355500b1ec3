"""The navigation suite through the toolkit and through OMPL, side by side.

Every task file of ``benchmarks/scenes/<robot>/`` (made by ``build_nav_suite.py``) is planned

* by the toolkit, with the task file as it is (its defaults: ``load_task`` + ``plan_task``),
* by OMPL RRTConnect with an IK goal (``ompl_peer.plan_rrtconnect``: 5 s time limit,
  simplification, interpolation; seeded with ``--seed`` + the scene's index),

and both results are judged by the same rule (``ompl_peer.evaluate``, the robometrics rule):
the dense check is clean (``check_trajectory`` at <= 1 cm link and <= 0.01 rad joint steps,
obstacles and self-collision), the final hand is within 1 cm of the target (exact forward
kinematics), every posture within the joint limits.

Per robot it prints: successes (count, %), median and p95 planning time [s] over all scenes
(the toolkit: ``summary['plan_seconds']``; OMPL: IK + set-up + solve + simplification +
interpolation) and their ratios to OMPL's, median joint path length [rad], median hand path
length [m], median and minimum of the minimum clearance [mm] over the successes, and a
per-family success breakdown. The toolkit's wall time of ``plan_task`` (field set-up
included) is printed as well and stored in the JSON output.

    python benchmarks/bench_navigation.py                       # every robot with scenes
    python benchmarks/bench_navigation.py --robot panda --limit 10 --out out/nav.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from fallback_counts import (  # noqa: E402
    count_fallbacks,
    fallback_cell,
    fallbacks_of,
    route_sources_of,
)
from ompl_peer import evaluate, path_trajectory, plan_rrtconnect  # noqa: E402

from cortical.files import atomic_output  # noqa: E402

ROOT = HERE.parent
SCENES = HERE / "scenes"
PLANNERS = ("toolkit", "ompl")


def scene_files(robot: str, limit: int | None = None) -> list[Path]:
    """The robot's task files, in name order (at most ``limit``)."""
    files = sorted((SCENES / robot).glob("*.yaml"))
    return files[:limit] if limit else files


def family_of(path: Path) -> str:
    """'table' from '003_table.yaml'."""
    m = re.match(r"\d+_(.+)\.yaml$", path.name)
    return m.group(1) if m else path.stem


class _Bodies:
    """Robots and maps loaded once per robot file (planning passes them to plan_task)."""

    def __init__(self) -> None:
        self._cache: dict = {}

    def get(self, task):
        from cortical.map import CorticalMap
        from cortical.robot import Robot

        key = (task.robot_file, task.map_file)
        if key not in self._cache:
            robot = Robot.from_file(task.robot_file)
            cmap = None
            if task.map_file is not None and task.map_file.is_file():
                cmap = CorticalMap.load(task.map_file, robot=robot)
            self._cache[key] = (robot, cmap)
        return self._cache[key]


def run_toolkit(path: Path, bodies: _Bodies) -> dict:
    """Plan one task file with the toolkit as it is; the evaluation dict + seconds."""
    from cortical.assemble import plan_task
    from cortical.scene import Scene
    from cortical.task import load_task

    task = load_task(path)
    robot, cmap = bodies.get(task)
    t0 = time.perf_counter()
    result = plan_task(task, robot=robot, cmap=cmap)
    wall = time.perf_counter() - t0
    ev = evaluate(robot, robot.collision_geometry, Scene(task.obstacles), result.trajectory,
                  task.targets[-1].position)
    seconds = result.summary.get("plan_seconds")
    ev.update(seconds=float(wall if seconds is None else seconds), wall_seconds=wall,
              status=getattr(result, "status", None), fallbacks=fallbacks_of(result),
              route=route_sources_of(result))
    return ev


def run_ompl(path: Path, bodies: _Bodies, seed: int, time_limit: float) -> dict:
    """Plan one task file with OMPL RRTConnect + IK goal; the evaluation dict + seconds."""
    from cortical.scene import Scene
    from cortical.task import load_task

    task = load_task(path)
    robot, _ = bodies.get(task)
    scene = Scene(task.obstacles)
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start))
    target = task.targets[-1].position
    r = plan_rrtconnect(robot, robot.collision_geometry, scene, start, target,
                        time_limit=time_limit, seed=seed)
    traj = None if r.postures is None else path_trajectory(r.postures, robot.joint_names)
    ev = evaluate(robot, robot.collision_geometry, scene, traj, target)
    ev.update(seconds=r.total_seconds, ik_seconds=r.ik_seconds, plan_seconds=r.plan_seconds,
              status=r.status, validity_checks=r.validity_checks)
    return ev


def _failed(exc: BaseException) -> dict:
    ev = evaluate(None, None, None, None, None)
    ev.update(seconds=math.nan, status="error", error=f"{type(exc).__name__}: {exc}")
    return ev


def run_robot(robot: str, args) -> list[dict]:
    """Both planners on every scene of one robot; one record per scene."""
    files = scene_files(robot, args.limit)
    bodies = _Bodies()
    rows = []
    t0 = time.perf_counter()
    for i, path in enumerate(files):
        row = {"robot": robot, "scene": path.name, "family": family_of(path)}
        for name in PLANNERS:
            try:
                if name == "toolkit":
                    row[name] = run_toolkit(path, bodies)
                else:
                    row[name] = run_ompl(path, bodies, args.seed + i, args.time_limit)
            except Exception as exc:  # a planner's failure is a result, not the bench's end
                if args.debug:
                    traceback.print_exc()
                row[name] = _failed(exc)
        rows.append(row)
        cells = []
        for name in PLANNERS:
            r = row[name]
            mark = "ok" if r["success"] else _why(r)
            cells.append(f"{name} {mark:>22s} {r['seconds']:6.2f} s")
        print(f"  [{i + 1:3d}/{len(files)}] {path.name:22s} " + "   ".join(cells)
              + f"   ({time.perf_counter() - t0:.0f} s)", flush=True)
    return rows


def _why(r: dict) -> str:
    if r.get("status") == "error":
        return "error"
    if r["final_error"] is None:
        return str(r.get("status"))
    if not r["clear"]:
        return "collides"
    if not r["reached"]:
        return f"misses {1000 * r['final_error']:.0f} mm"
    return "out of limits"


def _pct(values, q) -> float:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.percentile(v, q)) if v else math.nan


def summarize(rows: list[dict]) -> dict:
    """Per planner: successes, timing, path lengths, clearance; per family successes."""
    out = {}
    n = len(rows)
    for name in PLANNERS:
        rs = [r[name] for r in rows]
        ok = [r for r in rs if r["success"]]
        secs = [r["seconds"] for r in rs]
        out[name] = {
            "scenes": n, "success": len(ok), "success_rate": len(ok) / n if n else math.nan,
            "median_seconds": _pct(secs, 50), "p95_seconds": _pct(secs, 95),
            "median_joint_path": _pct([r["joint_path"] for r in ok], 50),
            "median_hand_path": _pct([r["hand_path"] for r in ok], 50),
            "median_min_clearance": _pct([r["min_clearance"] for r in ok], 50),
            "min_min_clearance": min((r["min_clearance"] for r in ok
                                      if r["min_clearance"] is not None), default=math.nan),
        }
        if name == "toolkit":
            out[name]["median_wall_seconds"] = _pct([r.get("wall_seconds") for r in rs], 50)
            out[name]["p95_wall_seconds"] = _pct([r.get("wall_seconds") for r in rs], 95)
            out[name]["fallbacks"] = sum(bool(r.get("fallbacks")) for r in rs)
            out[name]["fallbacks_by_kind"] = count_fallbacks(rs)
            out[name]["success_with_fallbacks"] = sum(bool(r.get("fallbacks")) for r in ok)
    ref = out["ompl"]
    for name in PLANNERS:
        s = out[name]
        s["median_ratio"] = s["median_seconds"] / ref["median_seconds"]
        s["p95_ratio"] = s["p95_seconds"] / ref["p95_seconds"]
    families: dict = {}
    for r in rows:
        f = families.setdefault(r["family"], {"scenes": 0, **{p: 0 for p in PLANNERS}})
        f["scenes"] += 1
        for p in PLANNERS:
            f[p] += int(r[p]["success"])
    out["families"] = families
    return out


def table(robot: str, s: dict) -> str:
    """The per-robot result tables (markdown)."""
    def mm(x):
        return "-" if not math.isfinite(x) else f"{1000 * x:.1f}"

    def num(x, fmt):
        return "-" if not math.isfinite(x) else format(x, fmt)

    n = s["toolkit"]["scenes"]
    lines = [f"{robot}: {n} scenes",
             "| planner | success | median time [s] | p95 time [s] | median / OMPL "
             "| p95 / OMPL | joint path [rad] | hand path [m] | clearance median [mm] "
             "| clearance min [mm] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, label in (("toolkit", "toolkit (task file as it is)"),
                        ("ompl", "OMPL RRTConnect + IK goal")):
        r = s[name]
        lines.append(
            f"| {label} | {r['success']}/{n} ({100 * r['success_rate']:.0f} %) "
            f"| {num(r['median_seconds'], '.3f')} | {num(r['p95_seconds'], '.3f')} "
            f"| {num(r['median_ratio'], '.2f')} | {num(r['p95_ratio'], '.2f')} "
            f"| {num(r['median_joint_path'], '.2f')} | {num(r['median_hand_path'], '.2f')} "
            f"| {mm(r['median_min_clearance'])} | {mm(r['min_min_clearance'])} |")
    t = s["toolkit"]
    lines.append(f"toolkit plan_task wall time (field set-up included): median "
                 f"{num(t['median_wall_seconds'], '.3f')} s, p95 "
                 f"{num(t['p95_wall_seconds'], '.3f')} s")
    lines.append(f"toolkit fallbacks of the method: {t.get('fallbacks', 0)} plans "
                 f"({t.get('success_with_fallbacks', 0)} of the successes): "
                 f"{fallback_cell(t.get('fallbacks_by_kind') or {})}")
    lines += ["", "| family | scenes | toolkit | OMPL |", "|---|---:|---:|---:|"]
    for f, c in s["families"].items():
        lines.append(f"| {f} | {c['scenes']} | {c['toolkit']} | {c['ompl']} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", action="append", help="robot folder under benchmarks/scenes "
                   "(repeatable; default: every folder with task files)")
    p.add_argument("--limit", type=int, default=None, help="first N scenes per robot")
    p.add_argument("--seed", type=int, default=0, help="OMPL seed offset")
    p.add_argument("--time-limit", type=float, default=5.0, help="RRTConnect time limit [s]")
    p.add_argument("--out", type=Path, default=None, help="write every record as JSON")
    p.add_argument("--debug", action="store_true", help="print tracebacks of planner errors")
    args = p.parse_args(argv)
    if args.out:  # before a run of many minutes, not after it
        args.out.parent.mkdir(parents=True, exist_ok=True)
    robots = args.robot or sorted(d.name for d in SCENES.iterdir()
                                  if d.is_dir() and any(d.glob("*.yaml")))
    t0 = time.perf_counter()
    results = {}
    for robot in robots:
        print(f"{robot}: {len(scene_files(robot, args.limit))} scenes", flush=True)
        rows = run_robot(robot, args)
        results[robot] = {"summary": summarize(rows), "rows": rows}
    print()
    for robot, res in results.items():
        print(table(robot, res["summary"]))
        print()
    print(f"bench time {time.perf_counter() - t0:.0f} s")
    if args.out:
        with atomic_output(args.out, "w") as f:
            json.dump({"seed": args.seed, "time_limit": args.time_limit, "results": results},
                      f, indent=1, default=float)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
