"""The paper's planar experiments, rerun from the shipped task files.

Prints (1) Figure 4: planar3 reaching with the target field alone and with parallelism
weights 0.1 and 1.0, in each hand mode; (2) eq. 6 (paper) against eq. 7 (exact) gradient in
open loop on the paper's planar2 map; (3) the out-of-reach target against the brute-force
closest workspace point. Maps are trained into a temporary folder with the robot files'
settings (seeded), so the numbers are reproducible.

    python benchmarks/planar_experiments.py
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from cortical.assemble import plan_task
from cortical.robot import Robot
from cortical.task import load_task
from cortical.training import train

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    tmp = Path(tempfile.mkdtemp())
    maps = {}
    for name in ("planar2", "planar3"):
        robot = Robot.from_file(ROOT / "robots" / f"{name}.yaml")
        maps[name] = (robot, train(robot))

    print("Figure 4 (planar3, 900-element first-order map): reach [0.2, 2.0] from 'home'")
    print(f"{'task':<26}{'hand':<8}{'refine':<8}{'error mm':>10}{'path/line':>11}"
          f"{'deviation mm':>14}{'drift deg':>11}")
    for task_name in ("planar3_reach", "planar3_parallel", "planar3_parallel_strong"):
        task = load_task(ROOT / "tasks" / f"{task_name}.yaml")
        robot, cmap = maps["planar3"]
        for hand in ("map", "sensed", "exact"):
            for refine in (False, True):
                r = plan_task(replace(task, map_file=tmp / "x.npz"), robot=robot, cmap=cmap,
                              hand=hand, refine=refine)
                s = r.summary
                print(f"{task_name:<26}{hand:<8}{str(refine):<8}{s['final_error'] * 1e3:>10.2f}"
                      f"{s['path_ratio']:>11.3f}{s['deviation'] * 1e3:>14.1f}"
                      f"{math.degrees(s['orientation_drift']):>11.1f}")

    print("\nEq. 6 (paper) vs eq. 7 (exact gradient), planar2 paper map, open loop, no refine")
    print(f"{'target':<20}{'gradient':<10}{'error mm':>10}{'path/line':>11}{'max step rad':>14}")
    robot, cmap = maps["planar2"]
    task = load_task(ROOT / "tasks" / "planar2_reach.yaml")
    for target in ([0.2, 1.6, 0.0], [1.0, 0.5, 0.0], [-0.5, 1.0, 0.0]):
        from cortical.task import TargetSpec

        t2 = replace(task, targets=(TargetSpec(np.array(target)),))
        for form in ("exact", "paper"):
            r = plan_task(t2, robot=robot, cmap=cmap, hand="map", gradient=form, refine=False)
            step = np.abs(np.diff(r.trajectory.postures, axis=0)).max()
            print(f"{str(target):<20}{form:<10}{r.summary['final_error'] * 1e3:>10.1f}"
                  f"{r.summary['path_ratio']:>11.2f}{step:>14.3f}")

    print("\nOut of reach (planar2): final distance vs the closest reachable point")
    task = load_task(ROOT / "tasks" / "planar2_out_of_reach.yaml")
    target = task.targets[0].position
    grid = np.stack(np.meshgrid(np.linspace(robot.lower[0], robot.upper[0], 800),
                                np.linspace(robot.lower[1], robot.upper[1], 800)), -1)
    d = np.linalg.norm(robot.hand_position(grid.reshape(-1, 2)) - target, axis=1)
    print(f"closest reachable distance (800x800 grid): {d.min() * 1e3:.1f} mm")
    for hand in ("map", "sensed", "exact"):
        r = plan_task(task, robot=robot, cmap=cmap, hand=hand)
        print(f"  {hand:<7} final distance {r.summary['final_error'] * 1e3:.1f} mm "
              f"(+{(r.summary['final_error'] - d.min()) * 1e3:.2f} mm), {r.summary['steps']} steps")


if __name__ == "__main__":
    main()
