"""Time per descent step and per plan on a 20,000-element Panda map, next to the exact body.

Same seeded targets (forward kinematics of random postures within the limits), fixed start
'ready', the task defaults (target field, joint-limit field). One process, one core; the
ratios are against the exact body (every field evaluated with Pinocchio) in the same run.

    OMP_NUM_THREADS=1 python benchmarks/bench_descent.py [--map maps/panda.npz] [--count 50]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cortical.fields import JointLimitField, TargetField  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.planner import Planner, PlannerSettings  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.task import TargetSpec  # noqa: E402
from cortical.training import train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", type=Path, default=ROOT / "maps" / "panda.npz")
    p.add_argument("--count", type=int, default=50)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    if args.map.is_file():
        cmap = CorticalMap.load(args.map, robot)
    else:
        print(f"training {args.map} (robot file settings)")
        cmap = train(robot)
        args.map.parent.mkdir(exist_ok=True)
        cmap.save(args.map)
    rng = np.random.default_rng(args.seed)
    targets = robot.hand_position(robot.sample(args.count, rng))
    start = robot.posture("ready")
    fields = [TargetField(1.0), JointLimitField(robot.lower, robot.upper, 1.0, 0.1)]
    rows = {}
    for hand in ("exact", "map", "sensed"):
        for refine in (False, True):
            steps, plans, errs = [], [], []
            for x in targets:
                planner = Planner(robot, cmap, fields, PlannerSettings(hand=hand, refine=refine))
                t0 = time.process_time()
                res = planner.plan(start, [TargetSpec(x)])
                plans.append(time.process_time() - t0)
                steps.append(res.summary["step_seconds"])
                errs.append(res.summary["final_error"])
            ok = float(np.mean(np.array(errs) < 1e-3))
            rows[(hand, refine)] = (np.median(steps), np.median(plans), ok)
    ref_step, ref_plan, _ = rows[("exact", False)]
    print(f"Panda, M = {cmap.size}, {args.count} targets, start 'ready' (CPU time, one core)")
    print(f"{'hand':<8}{'refine':<8}{'step us':>10}{'step / exact':>14}{'plan ms':>10}"
          f"{'plan / exact':>14}{'<= 1 mm':>9}")
    for (hand, refine), (step, plan, ok) in rows.items():
        print(f"{hand:<8}{str(refine):<8}{step * 1e6:>10.1f}{step / ref_step:>14.2f}"
              f"{plan * 1e3:>10.1f}{plan / ref_plan:>14.2f}{ok:>9.0%}")


if __name__ == "__main__":
    main()
