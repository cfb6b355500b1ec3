"""``cortical demo [--out DIR]``: the embedded default job, end to end.

Trains a small first-order map of the Panda (7 joints, whole joint range, with its lateral
connections), plans a reach into a shelf compartment around the shelf's boards (the navigation
field on the map's lateral connections; the same task with a straight virtual target is
planned for comparison: it gets in too since the semi-implicit step's default gain tracks the
straight line closely), and writes the map, the trajectory (CSV and NPZ), the figures and
a self-contained HTML replay into DIR (default ``out/demo``). The robot and task files are
embedded here and written next to the outputs, so the demo needs no source tree (the Panda
comes from example-robot-data).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import Progress

DEMO_ROBOT = """\
# Written by 'cortical demo': the Panda from example-robot-data, fingers locked.
name: panda
urdf: example-robot-data:panda_description/urdf/panda.urdf
srdf: example-robot-data:panda_description/srdf/panda.srdf
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4,
         panda_joint5, panda_joint6, panda_joint7]
locked: {{panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}}
end_effector: panda_hand
sensors: [position, orientation]
postures:
  ready: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
limits:    # Franka's published joint limits, as robots/panda.yaml
  velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
  acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
  jerk: [7500, 3750, 5000, 6250, 7500, 10000, 10000]
  source: "Franka FCI documentation, robot and interface specifications (joint space limits)"
map:
  elements: {elements}
  postures: {postures}
  epochs: 2
  rate: [0.3, 0.05]
  variance: [0.3, 0.05]
  order: 1
  batch: 4096
  neighbours: 32
  init: postures
  metric: pose
  fit: lstsq
  select_variance: true
  refine: 0.3
  seed: 0
"""

DEMO_TASK = """\
# Written by 'cortical demo': from 'ready' into a shelf compartment. Only robot, map, start,
# target, timing and obstacles: the obstacle field, self-collision avoidance and the
# navigation over the map's lateral connections are the defaults.
robot: {robot}
map: {map}
start: ready
target: {{position: [0.72, -0.15, 0.45]}}   # in the compartment, right of its middle
duration: 3.0
dt: 0.01
obstacles:   # boxes: size = full edge lengths [m], position in the robot's base frame
  - {{type: box, size: [0.3, 0.6, 0.02], position: [0.7, 0.0, 0.25]}}     # bottom board
  - {{type: box, size: [0.3, 0.6, 0.02], position: [0.7, 0.0, 0.62]}}     # top board
  - {{type: box, size: [0.02, 0.6, 0.4], position: [0.86, 0.0, 0.435]}}   # back wall
  - {{type: box, size: [0.3, 0.02, 0.4], position: [0.7, 0.31, 0.435]}}   # left side
  - {{type: box, size: [0.3, 0.02, 0.4], position: [0.7, -0.31, 0.435]}}  # right side
"""


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="train a small Panda map, plan into a shelf around its "
                       "boards, write trajectory, figures and an HTML replay")
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    p.add_argument("--elements", type=int, default=4000, help="map size M (default 4000)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..accuracy import accuracy_summary, evaluate
    from ..assemble import plan_task
    from ..errors import SpecError
    from ..figures import plot_sticks
    from ..files import atomic_output
    from ..replay import export_html
    from ..robot import Robot
    from ..task import load_task
    from ..training import train
    from .plan import print_summary

    if args.elements < 1:
        raise SpecError("expected a number of elements >= 1", key="--elements",
                        got=args.elements)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    robot_file = out / "panda.yaml"
    with atomic_output(robot_file, "w") as f:
        f.write(DEMO_ROBOT.format(elements=args.elements, postures=10 * args.elements))
    robot = Robot.from_file(robot_file)
    print(f"1/4 training a {args.elements}-element first-order map of the {robot.name} "
          "(whole joint range, with lateral connections)")
    cmap = train(robot, progress=Progress("train"))
    ev = evaluate(cmap, robot, seed=robot.map_settings.seed + 1)
    map_file = out / "panda.npz"
    cmap.meta["accuracy"] = accuracy_summary(ev)
    cmap.save(map_file)
    lat = cmap.meta["lateral"]
    print(f"    median hand error {ev['median'] * 1000:.1f} mm ({ev['median_pct']:.2f} % of "
          f"reach), {lat['edges']} lateral connections (mean degree {lat['mean_degree']:.1f}), "
          f"wrote {map_file}")
    task_file = out / "demo_task.yaml"
    with atomic_output(task_file, "w") as f:
        f.write(DEMO_TASK.format(robot=robot_file.resolve(), map=map_file.resolve()))
    print(f"2/4 planning {task_file} (into the shelf, around its boards)")
    task = load_task(task_file)
    result = plan_task(task, robot=robot, cmap=cmap)  # checked densely on the exact geometry
    traj = result.trajectory
    traj.save(out / "trajectory.npz")
    traj.save(out / "trajectory.csv")
    print_summary(result, out / "trajectory.csv")
    print("3/4 figures")
    written = [plot_sticks(robot, traj, out / "sticks.png",
                           title="Panda into the shelf (navigation field on the lateral "
                           "connections)")]
    straight = plan_task(task.replace(virtual_target="straight"), robot=robot, cmap=cmap)
    straight_traj = straight.trajectory
    written.append(plot_sticks(robot, straight_traj, out / "sticks_straight.png",
                               title="the same task with a straight virtual target "
                               f"({straight_traj.meta['status']})"))
    print(f"    straight virtual target for comparison: {straight_traj.meta['status']}, final "
          f"hand error {straight.summary['final_error'] * 1000:.0f} mm")
    print("4/4 replay")
    written.append(export_html(traj, out / "replay.html", robot=robot))
    for p in written:
        print(f"wrote {p}")
    return 0 if result.reached else 1
