"""Trajectories against the Panda's published joint limits, before and after time
parameterization, next to OMPL RRTConnect parameterized the same way.

Cases: the shipped Panda task files that use ``maps/panda.npz`` (``panda_reach``,
``panda_pose``, ``panda_shelf``, ``panda_pillars``, ``panda_table``; the regional tasks need
their own regional maps and are left out) and 100 random reaches from the ``ready`` posture
to hand positions of seeded random postures in the map's joint box (``--seed``, default 0;
no obstacles).

Per case and planner:

* **before**: the planner as it was before the change (``smooth=False``: the explicit Euler
  step, the joint-limit field sampled on the map, the refinement appended as its own
  joint-space segment) with the descent's own samples and timing (``dt`` = 10 ms apart):
  what the toolkit exported before;
* **after**: the toolkit's defaults (semi-implicit step, refinement blended into the path,
  TOPP-RA to the velocity and acceleration limits and the jerk-bounding moving average,
  1 kHz);
* **OMPL**: RRTConnect with an IK goal (``ompl_peer.plan_rrtconnect``: 5 s, simplified,
  interpolated at 0.01 rad; seeded), its joint path timed by the same
  ``cortical.timing.parameterize``.

Columns: success (the task reached, the dense collision check clean, within the joint limits
of position, velocity, acceleration and jerk), executed duration [s], peak ratio to the
velocity, acceleration and jerk limits (the largest over the joints; finite differences of the
exported positions), hand path length over the straight line. For the 100 reaches: medians,
and the 90th percentile in brackets.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_timing.py          # ~15 min
    .venv/bin/python benchmarks/bench_timing.py --reaches 10 --out out/timing.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
ROOT = HERE.parent

from ompl_peer import plan_rrtconnect  # noqa: E402

from cortical.assemble import plan_task  # noqa: E402
from cortical.check import check_trajectory  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene  # noqa: E402
from cortical.task import TargetSpec, load_task  # noqa: E402
from cortical.timing import (  # noqa: E402
    Limits,
    TimingSettings,
    kinematic_report,
    parameterize,
)
from cortical.trajectory import Trajectory  # noqa: E402

TASKS = ("panda_reach", "panda_pose", "panda_shelf", "panda_pillars", "panda_table")
PLANNERS = ("before", "after", "ompl")
KINDS = ("velocity", "acceleration", "jerk")


def _row(robot, task, traj: Trajectory, straight: float, reached: bool) -> dict:
    """The measured numbers of one exported trajectory."""
    limits = Limits.of(robot)
    kin = kinematic_report(traj, limits)
    report = check_trajectory(robot.collision_geometry, Scene(task.obstacles), traj)
    hand = robot.hand_position(traj.postures)
    path = float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum())
    within = bool(np.all(traj.postures >= robot.limits_lower - 1e-9)
                  and np.all(traj.postures <= robot.limits_upper + 1e-9))
    return {"success": bool(reached and report.ok and within and kin.ok),
            "reached": bool(reached), "clear": bool(report.ok), "motion_limits": kin.ok,
            "duration": traj.duration,
            **{k: kin.max_ratio(k) for k in KINDS},
            "path_ratio": path / straight if straight > 1e-9 else float("nan")}


def run_case(name: str, task, robot, cmap, seed: int) -> dict:
    """The three planners on one task."""
    out = {"case": name}
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start))
    goal = task.targets[-1].position
    straight = float(np.linalg.norm(robot.hand_position(start) - goal))
    t0 = time.perf_counter()
    before = plan_task(task, robot=robot, cmap=cmap, smooth=False,
                       timing=TimingSettings(rate=task.rate, mode="planned"))
    out["before"] = _row(robot, task, before.planned, straight,
                         before.summary["final_error"] <= task.tolerance)
    after = plan_task(task, robot=robot, cmap=cmap)
    out["after"] = _row(robot, task, after.trajectory, straight,
                        after.summary["final_error"] <= task.tolerance)
    out["after"]["planned_duration"] = after.summary["planned_duration"]
    # the old path (explicit step) timed like the new one: what the smoothing alone changes
    old = parameterize(before.planned.postures, Limits.of(robot), TimingSettings(task.rate))
    out["before"]["timed_duration"] = old.duration
    peer = plan_rrtconnect(robot, robot.collision_geometry, Scene(task.obstacles), start, goal,
                           seed=seed)
    if peer.postures is not None:
        timed = parameterize(peer.postures, Limits.of(robot), TimingSettings(task.rate))
        traj = Trajectory(timed.times, timed.positions, robot.joint_names)
        err = float(np.linalg.norm(robot.hand_position(timed.positions[-1]) - goal))
        out["ompl"] = _row(robot, task, traj, straight, err <= 0.01)
    else:
        out["ompl"] = {"success": False, "status": peer.status}
    out["seconds"] = time.perf_counter() - t0
    return out


def random_reaches(robot, count: int, seed: int) -> list[np.ndarray]:
    """Hand positions of ``count`` seeded random postures in the map's joint box."""
    rng = np.random.default_rng(seed)
    return [robot.hand_position(rng.uniform(robot.lower, robot.upper)) for _ in range(count)]


def _fmt(x, digits=2):
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _stat(rows, key, q):
    vals = [r[key] for r in rows if key in r and r[key] is not None]
    return float(np.percentile(vals, q)) if vals else None


def table(results: list[dict], reaches: int) -> str:
    """The README's table (markdown)."""
    head = ("| case | planner | success | executed duration [s] | peak / velocity limit | "
            "peak / acceleration limit | peak / jerk limit | hand path / line |\n"
            "|---|---|---|---|---|---|---|---|")
    lines = [head]
    label = {"before": "cortical before (descent timing)", "after": "cortical after (timed)",
             "ompl": "OMPL RRTConnect (timed)"}
    for r in results:
        if r["case"].startswith("reach_"):
            continue
        for p in PLANNERS:
            row = r[p]
            if "duration" not in row:
                lines.append(f"| {r['case']} | {label[p]} | no ({row.get('status')}) | "
                             "- | - | - | - | - |")
                continue
            lines.append(f"| {r['case']} | {label[p]} | {'yes' if row['success'] else 'no'} | "
                         f"{_fmt(row['duration'])} | {_fmt(row['velocity'])} | "
                         f"{_fmt(row['acceleration'])} | {_fmt(row['jerk'])} | "
                         f"{_fmt(row['path_ratio'])} |")
    reach = [r for r in results if r["case"].startswith("reach_")]
    if reach:
        for p in PLANNERS:
            rows = [r[p] for r in reach if "duration" in r[p]]
            ok = sum(r[p]["success"] for r in reach)
            cells = [f"{_fmt(_stat(rows, k, 50))} [{_fmt(_stat(rows, k, 90))}]"
                     for k in ("duration", *KINDS, "path_ratio")]
            lines.append(f"| {len(reach)} random reaches | {label[p]} | {ok}/{len(reach)} | "
                         + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", type=Path, default=ROOT / "maps" / "panda.npz")
    ap.add_argument("--reaches", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tasks", nargs="*", default=list(TASKS))
    ap.add_argument("--out", type=Path, help="write every number as JSON")
    args = ap.parse_args(argv)
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    cmap = CorticalMap.load(args.map, robot=robot)
    results = []
    for name in args.tasks:
        task = load_task(ROOT / "tasks" / f"{name}.yaml")
        r = run_case(name, task, robot, cmap, args.seed)
        results.append(r)
        print(f"{name}: {r['seconds']:.1f} s", flush=True)
    base = load_task(ROOT / "tasks" / "panda_reach.yaml")
    for i, goal in enumerate(random_reaches(robot, args.reaches, args.seed)):
        task = base.replace(targets=(TargetSpec(goal),))
        r = run_case(f"reach_{i:03d}", task, robot, cmap, args.seed + i)
        results.append(r)
        print(f"reach {i}: " + ", ".join(
            f"{p} {'ok' if r[p]['success'] else 'FAIL'}" for p in PLANNERS), flush=True)
    text = table(results, args.reaches)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with atomic_output(args.out, "w") as f:
            json.dump({"seed": args.seed, "map": str(args.map), "results": results,
                       "table": text}, f, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
