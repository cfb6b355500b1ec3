"""``cortical demo [--out DIR]``: the embedded default job, end to end.

Trains a small first-order map of the 3-dof planar arm, plans the paper's Figure 4 reach with
the parallelism field, and writes the map, the trajectory (CSV and NPZ), the figures and a
self-contained HTML replay into DIR (default ``out/demo``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import Progress

DEMO_TASK = """\
# Written by 'cortical demo': the paper's Figure 4 reach, with the parallelism field.
robot: {robot}
map: {map}
start: home
target: {{position: [0.2, 2.0, 0.0]}}
duration: 3.0
hold: 2.0
dt: 0.01
fields:
  target: {{weight: 1.0}}
  parallelism: {{weight: 3.0}}
"""


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="train a small map, plan a task, write trajectory, "
                       "figures and an HTML replay")
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    p.add_argument("--elements", type=int, default=400, help="map size M (default 400)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..accuracy import accuracy_summary, evaluate
    from ..errors import SpecError
    from ..figures import plot_errors, plot_map, write_plan_plots
    from ..files import atomic_output
    from ..planner import plan_task
    from ..replay import export_html
    from ..robot import Robot
    from ..task import load_task
    from ..training import train
    from .plan import collision_check, print_summary

    if args.elements < 1:
        raise SpecError("expected a number of elements >= 1", key="--elements",
                        got=args.elements)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    robot_file = Path(__file__).resolve().parents[1] / "robots" / "planar3.yaml"
    if not robot_file.is_file():  # installed without the repo: use the packaged copy
        robot_file = Path(__file__).resolve().parents[1] / "data" / "planar3.yaml"
    robot = Robot.from_file(robot_file)
    settings = robot.map_settings.model_copy(update={"elements": args.elements,
                                                     "postures": 20 * args.elements})
    print(f"1/4 training a {settings.elements}-element first-order map of {robot.name}")
    cmap = train(robot, settings, progress=Progress("train"))
    ev = evaluate(cmap, robot, seed=settings.seed + 1)
    map_file = out / "planar3.npz"
    cmap.meta["accuracy"] = accuracy_summary(ev)
    cmap.save(map_file)
    print(f"    median hand error {ev['median'] * 1000:.1f} mm ({ev['median_pct']:.2f} % of "
          f"reach), wrote {map_file}")
    task_file = out / "demo_task.yaml"
    with atomic_output(task_file, "w") as f:
        f.write(DEMO_TASK.format(robot=robot_file, map=map_file.resolve()))
    print(f"2/4 planning {task_file}")
    task = load_task(task_file)
    result = plan_task(task, robot=robot, cmap=cmap)
    traj, clean = collision_check(task, robot, result.trajectory)
    traj.save(out / "trajectory.npz")
    traj.save(out / "trajectory.csv")
    result = type(result)(traj, result.summary, result.reached and clean, traj.meta["status"])
    print_summary(result, out / "trajectory.csv")
    written = []
    print("3/4 figures")
    written += [plot_map(cmap, robot, out / "map.png"),
                plot_errors(ev, robot, out / "errors.png")]
    written += write_plan_plots(robot, cmap, traj, None, out)
    print("4/4 replay")
    written.append(export_html(traj, out / "replay.html", robot=robot))
    for p in written:
        print(f"wrote {p}")
    return 0 if result.reached else 1
