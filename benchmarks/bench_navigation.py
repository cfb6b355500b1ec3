"""The navigation suite through the toolkit and through OMPL, side by side, on one time cap.

Every task file of ``benchmarks/scenes/<robot>/`` (made by ``build_nav_suite.py``) is planned

* by the toolkit, with the task file as it is (its defaults: ``load_task`` + ``plan_task``);
  its time is the wall time of ``plan_task`` (field set-up, descent, refinement, record), in a
  warm process (one untimed plan of the robot's first scene first);
* by OMPL RRTConnect with an IK goal (``ompl_peer.plan_rrtconnect``: the IK goal search, then
  RRTConnect with what is left of the cap, simplification, interpolation; seeded with
  ``--seed`` + the scene's index), in the rows of ``--planners`` (:data:`OMPL_ROWS`): ``ompl``
  on the toolkit's collision core (``cortical.collide.Checker`` at clearance 0, on the map's
  sphere cover) with a motion validator on ``core.motion``; ``ompl-discrete``: the same
  checker under OMPL's discrete motion validator; ``ompl-fcl``: python-fcl on every state
  (the peer of earlier releases). Each warmed up once per robot, untimed, as the toolkit;

with the same time cap (``--time-cap``, wall; a plan past it is a failure, for every row), and
every result judged by the same rule (``ompl_peer.evaluate``, the robometrics rule): the dense
check is clean (``check_trajectory`` at <= 1 cm link and <= 0.01 rad joint steps, obstacles
and self-collision), the final hand is within 1 cm of the target (exact forward kinematics),
every posture within the joint limits.

Per robot and row: successes, median and p95 wall time and median CPU time
(``time.process_time``) over all scenes, the medians' ratios to the reference row (``ompl``),
plans over the cap, median joint and hand path lengths, median and least of the minimum
clearance over the successes, and the successes per family. The results file (``--out``,
default ``benchmarks/results/navigation.json``) records the seed, the commit, the machine and
every column's clock and budget; ``python benchmarks/tables.py
benchmarks/results/navigation.json`` renders the tables (:func:`tables.navigation`).

    python benchmarks/bench_navigation.py                       # every robot with scenes
    python benchmarks/bench_navigation.py --robot panda --limit 10 --time-cap 5
    python benchmarks/bench_navigation.py --robot panda --per-family 1   # one of each family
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
from collections import Counter  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import tables  # noqa: E402
from fallback_counts import (  # noqa: E402
    count_fallbacks,
    fallbacks_of,
    route_sources_of,
)
from ompl_peer import evaluate, path_trajectory, plan_rrtconnect  # noqa: E402

from cortical.bench import json_ready, provenance  # noqa: E402
from cortical.files import atomic_output  # noqa: E402

ROOT = HERE.parent
SCENES = HERE / "scenes"
OMPL_ROWS = {"ompl": ("core", "core"), "ompl-discrete": ("core", "discrete"),
             "ompl-fcl": ("fcl", "discrete")}  # row: (state checker, motion validation)
PLANNERS = ("toolkit", *OMPL_ROWS)
REFERENCE = "ompl"  # the ratios' reference row (the fastest OMPL set-up)


def scene_files(robot: str, limit: int | None = None, per_family: int | None = None
                ) -> list[Path]:
    """The robot's task files, in name order (the first ``per_family`` of each family, then at
    most ``limit``)."""
    files = sorted((SCENES / robot).glob("*.yaml"))
    if per_family:
        kept, seen = [], Counter()
        for f in files:
            seen[family_of(f)] += 1
            if seen[family_of(f)] <= per_family:
                kept.append(f)
        files = kept
    return files[:limit] if limit else files


def family_of(path: Path) -> str:
    """'table' from '003_table.yaml'."""
    m = re.match(r"\d+_(.+)\.yaml$", path.name)
    return m.group(1) if m else path.stem


class _Bodies:
    """Robots, maps and sphere covers (the map's, else built) loaded once per robot file
    (planning passes them to plan_task; the OMPL rows' core checker uses the cover)."""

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
            from cortical.clearance import cover_for_map, sphere_cover

            geometry = robot.collision_geometry
            cover = sphere_cover(geometry) if cmap is None else cover_for_map(geometry, cmap)
            self._cache[key] = (robot, cmap, cover)
        return self._cache[key]


def run_toolkit(path: Path, bodies: _Bodies, time_cap: float) -> dict:
    """Plan one task file with the toolkit as it is; the evaluation dict + its wall and CPU
    seconds (``plan_task`` whole); past ``time_cap`` [s] (wall) a failure."""
    from cortical.assemble import plan_task
    from cortical.scene import Scene
    from cortical.task import load_task

    task = load_task(path)
    robot, cmap, _ = bodies.get(task)
    t0, c0 = time.perf_counter(), time.process_time()
    result = plan_task(task, robot=robot, cmap=cmap)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ev = evaluate(robot, robot.collision_geometry, Scene(task.obstacles), result.trajectory,
                  task.targets[-1].position)
    over = wall > time_cap
    ev.update(seconds=wall, cpu_seconds=cpu, over_cap=over, success=ev["success"] and not over,
              descent_refine_seconds=result.summary.get("plan_seconds"),
              status=getattr(result, "status", None), fallbacks=fallbacks_of(result),
              route=route_sources_of(result))
    return ev


def run_ompl(path: Path, bodies: _Bodies, seed: int, time_cap: float, row: str = "ompl"
             ) -> dict:
    """Plan one task file with OMPL RRTConnect + IK goal in row ``row`` (:data:`OMPL_ROWS`);
    the evaluation dict + its wall and CPU seconds; past ``time_cap`` [s] (wall) a failure."""
    from cortical.scene import Scene
    from cortical.task import load_task

    task = load_task(path)
    robot, _, cover = bodies.get(task)
    scene = Scene(task.obstacles)
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start))
    target = task.targets[-1].position
    checker, motion = OMPL_ROWS[row]
    r = plan_rrtconnect(robot, robot.collision_geometry, scene, start, target,
                        time_limit=time_cap, seed=seed, checker=checker, motion=motion,
                        cover=cover)
    traj = None if r.postures is None else path_trajectory(r.postures, robot.joint_names)
    ev = evaluate(robot, robot.collision_geometry, scene, traj, target)
    over = r.total_seconds > time_cap
    ev.update(seconds=r.total_seconds, cpu_seconds=r.total_cpu_seconds, over_cap=over,
              success=ev["success"] and not over, ik_seconds=r.ik_seconds,
              plan_seconds=r.plan_seconds, status=r.status, validity_checks=r.validity_checks,
              motion_checks=r.motion_checks, checker=r.checker, motion=r.motion)
    return ev


def _run(name: str, path: Path, bodies: _Bodies, seed: int, time_cap: float) -> dict:
    """Row ``name`` on one task file."""
    if name == "toolkit":
        return run_toolkit(path, bodies, time_cap)
    return run_ompl(path, bodies, seed, time_cap, name)


def _failed(exc: BaseException) -> dict:
    ev = evaluate(None, None, None, None, None)
    ev.update(seconds=math.nan, status="error", error=f"{type(exc).__name__}: {exc}")
    return ev


def run_robot(robot: str, args) -> list[dict]:
    """Both planners on every scene of one robot; one record per scene."""
    files = scene_files(robot, args.limit, args.per_family)
    bodies = _Bodies()
    rows = []
    for name in args.planners:  # the warm-up: the first scene once per row, untimed
        if files:
            t0 = time.perf_counter()
            try:
                status = _run(name, files[0], bodies, args.seed, args.time_cap)["status"]
            except Exception as exc:
                status = f"error ({type(exc).__name__}: {exc})"
            print(f"  warm-up {name} on {files[0].name} (untimed): "
                  f"{time.perf_counter() - t0:.2f} s, {status}", flush=True)
    t0 = time.perf_counter()
    for i, path in enumerate(files):
        row = {"robot": robot, "scene": path.name, "family": family_of(path)}
        for name in args.planners:
            try:
                row[name] = _run(name, path, bodies, args.seed + i, args.time_cap)
            except Exception as exc:  # a planner's failure is a result, not the bench's end
                if args.debug:
                    traceback.print_exc()
                row[name] = _failed(exc)
        rows.append(row)
        cells = []
        for name in args.planners:
            r = row[name]
            mark = "ok" if r["success"] else _why(r)
            cells.append(f"{name} {mark:>22s} {r['seconds']:6.2f} s")
        print(f"  [{i + 1:3d}/{len(files)}] {path.name:22s} " + "   ".join(cells)
              + f"   ({time.perf_counter() - t0:.0f} s)", flush=True)
    return rows


def _why(r: dict) -> str:
    if r.get("status") == "error":
        return "error"
    if r.get("over_cap"):
        return "over the cap"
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


def summarize(rows: list[dict], planners=PLANNERS) -> dict:
    """Per row: successes, wall and CPU times, plans over the cap, path lengths, clearance,
    the medians' ratios to :data:`REFERENCE` (when it ran); per family successes."""
    out = {}
    n = len(rows)
    for name in planners:
        rs = [r[name] for r in rows]
        ok = [r for r in rs if r["success"]]
        secs = [r["seconds"] for r in rs]
        out[name] = {
            "scenes": n, "success": len(ok), "success_rate": len(ok) / n if n else math.nan,
            "median_seconds": _pct(secs, 50), "p95_seconds": _pct(secs, 95),
            "median_cpu_seconds": _pct([r.get("cpu_seconds") for r in rs], 50),
            "over_cap": sum(bool(r.get("over_cap")) for r in rs),
            "median_joint_path": _pct([r["joint_path"] for r in ok], 50),
            "median_hand_path": _pct([r["hand_path"] for r in ok], 50),
            "median_min_clearance": _pct([r["min_clearance"] for r in ok], 50),
            "min_min_clearance": min((r["min_clearance"] for r in ok
                                      if r["min_clearance"] is not None), default=math.nan),
        }
        if name == "toolkit":
            out[name]["fallbacks"] = sum(bool(r.get("fallbacks")) for r in rs)
            out[name]["fallbacks_by_kind"] = count_fallbacks(rs)
            out[name]["success_with_fallbacks"] = sum(bool(r.get("fallbacks")) for r in ok)
    ref = out.get(REFERENCE)
    for name in planners:
        s = out[name]
        s["median_ratio"] = s["median_seconds"] / ref["median_seconds"] if ref else math.nan
        s["p95_ratio"] = s["p95_seconds"] / ref["p95_seconds"] if ref else math.nan
    families: dict = {}
    for r in rows:
        f = families.setdefault(r["family"], {"scenes": 0, **{p: 0 for p in planners}})
        f["scenes"] += 1
        for p in planners:
            f[p] += int(r[p]["success"])
    out["families"] = families
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", action="append", help="robot folder under benchmarks/scenes "
                   "(repeatable; default: every folder with task files)")
    p.add_argument("--limit", type=int, default=None, help="first N scenes per robot")
    p.add_argument("--per-family", type=int, default=None,
                   help="first N scenes of each family per robot")
    p.add_argument("--seed", type=int, default=0, help="OMPL seed offset")
    p.add_argument("--time-cap", "--time-limit", dest="time_cap", type=float, default=5.0,
                   help="time cap of every row [s] (wall): a plan past it is a failure; "
                   "OMPL's RRTConnect gets what is left of it after the IK goal search")
    p.add_argument("--planners", nargs="+", choices=PLANNERS, default=list(PLANNERS),
                   help="the rows to run (default: all)")
    p.add_argument("--out", type=Path, default=HERE / "results" / "navigation.json",
                   help="the results file (JSON)")
    p.add_argument("--debug", action="store_true", help="print tracebacks of planner errors")
    args = p.parse_args(argv)
    run = provenance(args.seed)  # the code checked out when the run starts
    args.out.parent.mkdir(parents=True, exist_ok=True)  # before a run of many minutes
    robots = args.robot or sorted(d.name for d in SCENES.iterdir()
                                  if d.is_dir() and any(d.glob("*.yaml")))
    t0 = time.perf_counter()
    results = {}
    for robot in robots:
        print(f"{robot}: {len(scene_files(robot, args.limit, args.per_family))} scenes",
              flush=True)
        rows = run_robot(robot, args)
        results[robot] = {"summary": summarize(rows, args.planners), "rows": rows}
    cap = f"{args.time_cap:g} s cap (wall), a plan past it a failure"
    columns = {"seconds": {"clock": "wall (time.perf_counter): toolkit plan_task whole; OMPL "
                           "IK goal + checker and OMPL set-up + solve + simplify + interpolate",
                           "budget": cap},
               "cpu_seconds": {"clock": "CPU of the process (time.process_time), the same span",
                               "budget": cap}}
    doc = json_ready({"benchmark": "navigation", **run, "columns": columns,
                  "command": "python benchmarks/bench_navigation.py " + " ".join(
                      argv if argv is not None else sys.argv[1:]),
                  "time_cap": args.time_cap, "planners": args.planners, "reference": REFERENCE,
                  "ompl_rows": {n: {"checker": c, "motion": m} for n, (c, m)
                                in OMPL_ROWS.items() if n in args.planners},
                  "results": results})
    print()
    print(tables.navigation(doc))
    print(f"\nbench time {time.perf_counter() - t0:.0f} s")
    with atomic_output(args.out, "w") as f:
        json.dump(doc, f, indent=1)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
