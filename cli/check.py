"""``cortical check TASK.yaml TRAJECTORY``: dense collision check of any trajectory file, and
its positions, velocities, accelerations and jerks against the robot's limits."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .common import print_warnings, use_geometry_cache


def add_parser(sub) -> None:
    p = sub.add_parser("check", help="check a trajectory for collisions (obstacles, self) "
                       "and against the joint position, velocity, acceleration and jerk limits",
                       description="Check a trajectory file (.csv, .json or .npz, also one made "
                       "by another tool) densely against the task's obstacles and for "
                       "self-collision with the exact geometry: postures are interpolated so "
                       "that no robot point moves more than --max-link-step between checks. "
                       "Also report, per joint, the position nearest to (or beyond) the "
                       "robot's position limits and when it occurs, and the peak velocity, "
                       "acceleration and jerk (finite differences of the positions at the "
                       "recorded times), the ratio to the robot file's limit and when it "
                       "occurs. Exit 0: clean and within the limits, 1: colliding or over a "
                       "limit, 2: bad input.")
    p.add_argument("task", type=Path, help="task file naming the robot and the obstacles")
    p.add_argument("trajectory", type=Path, help="trajectory file (.csv, .json, .npz)")
    p.add_argument("--max-link-step", type=float, default=0.01, metavar="M",
                   help="largest motion of any robot point between two checks [m] (0.01)")
    p.add_argument("--no-self", dest="self_collision", action="store_false",
                   help="skip the self-collision check")
    p.add_argument("--no-limits", dest="limits", action="store_false",
                   help="skip the joint limit checks (position, velocity, acceleration and "
                   "jerk)")
    p.add_argument("--json", action="store_true", help="print the report as JSON (the "
                   "collision report's keys, 'positions' and 'kinematics')")
    p.set_defaults(func=run)


def load_task_scene(path: Path):
    """(robot, obstacles) of a task file, through the task loader; the robot's collision
    geometry comes from the cache beside the task's map when it has one."""
    from ..robot import Robot
    from ..task import load_task

    task = load_task(path)
    robot = Robot.from_file(task.robot_file)
    print_warnings(robot)
    if task.map_file is not None and task.map_file.is_file():
        use_geometry_cache(robot, task.map_file)
    return robot, task.obstacles


def run(args: argparse.Namespace) -> int:
    import math

    from ..check import check_trajectory, position_report
    from ..errors import SpecError, TrajectoryError
    from ..scene import Scene
    from ..timing import Limits, kinematic_report
    from ..trajectory import Trajectory

    step = args.max_link_step
    if not (step > 0 and math.isfinite(step)):
        raise SpecError(f"expected a positive finite distance [m], got {step}",
                        key="--max-link-step", expected="> 0, finite", got=step)
    robot, obstacles = load_task_scene(args.task)
    traj = Trajectory.load(args.trajectory)
    kin = pos = None
    try:
        if args.limits:
            pos = position_report(traj, robot)
            kin = kinematic_report(traj, Limits.of(robot))
        report = check_trajectory(robot.collision_geometry, Scene(obstacles), traj,
                                  max_link_step=args.max_link_step,
                                  self_collision=args.self_collision)
    except TrajectoryError as exc:
        if exc.file is None:
            raise TrajectoryError(exc.message, file=args.trajectory) from None
        raise
    if args.json:
        doc = report.to_dict()
        if pos is not None:
            doc["positions"] = pos.to_dict()
        if kin is not None:
            doc["kinematics"] = kin.to_dict()
        print(json.dumps(doc, indent=2))
    else:
        print(f"{args.trajectory}: {len(traj)} samples, {traj.times[-1]:.3f} s, "
              f"{len(obstacles)} obstacles")
        print(report.summary())
        if pos is not None:
            print(pos.summary())
            for j, v, lo, hi, t in pos.violations():
                print(f"  OVER LIMIT: {j} position {v:.6g} outside [{lo:.6g}, {hi:.6g}] at "
                      f"t = {t:.3f} s")
        if kin is not None:
            print(kin.summary())
            for k, j, r, t in kin.violations():
                print(f"  OVER LIMIT: {j} {k} {r:.2f}x the limit at t = {t:.3f} s")
    within = (pos is None or pos.ok) and (kin is None or kin.ok)
    return 0 if report.ok and within else 1
