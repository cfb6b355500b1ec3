"""The README's robot table: every shipped robot file, trained and planned the same way.

For each ``robots/*.yaml`` (or the names given):

* **joints**: N and their kinds (revolute, continuous, prismatic), from the URDF;
* **map accuracy**: held-out median hand error of a map with the robot file's settings but
  ``--elements`` elements (default 2000), in mm and % of the robot's reach;
* **reach without refinement**: ``--count`` reaches (default 10) from the first named posture
  (or the middle of the joint box) to the hands of random postures, sensed hand, refinement
  off, the task-file defaults otherwise (target, joint-limit and self-collision fields):
  median final error [mm] and the share within 1 cm;
* **reach with refinement**: the same reaches with the refinement on: the share within 1 mm;
* **self-collisions**: the share of the refined reaches whose trajectory touches itself on a
  dense check (python-fcl, every link point moving at most 1 cm between checks);
* **replay**: the size of the self-contained HTML replay of the first reach.

Seeded (``--seed``); prints a Markdown table and writes it with ``--markdown``.

    python benchmarks/robot_table.py                       # every shipped robot
    python benchmarks/robot_table.py kinova baxter --count 5
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import collections  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from cortical.accuracy import evaluate  # noqa: E402
from cortical.assemble import plan_task  # noqa: E402
from cortical.check import check_trajectory  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.replay import export_html  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene  # noqa: E402
from cortical.task import load_task  # noqa: E402
from cortical.training import train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HEADER = ("| robot | joints (kinds) | map accuracy (median) | reach without refinement "
          "(median, within 1 cm) | reach with refinement (within 1 mm) | self-collisions | "
          "replay |\n|---|---|---:|---:|---:|---:|---:|")


def kinds_text(robot: Robot) -> str:
    """'7 (7 revolute)', '6 (3 continuous, 3 revolute)'."""
    c = collections.Counter(robot.joint_kinds)
    return f"{robot.nq} (" + ", ".join(f"{n} {k}" for k, n in sorted(c.items())) + ")"


def row(path: Path, elements: int, count: int, seed: int, folder: Path) -> dict:
    t0 = time.perf_counter()
    robot = Robot.from_file(path)
    settings = robot.map_settings.model_copy(update={
        "elements": elements, "postures": max(10 * elements, 20000),
        "fit_postures": max(20 * elements, 20000)})
    cmap = train(robot, settings)
    map_file = folder / f"{path.stem}.npz"
    cmap.save(map_file)
    ev = evaluate(cmap, robot, 1000, seed=seed + 1)
    start = (next(iter(robot.postures.values())) if robot.postures
             else 0.5 * (robot.lower + robot.upper))
    rng = np.random.default_rng(seed)
    plain, refined, touching, replay_mb = [], [], 0, None
    for k, q in enumerate(robot.sample(count, rng)):
        doc = {"robot": str(path.resolve()), "map": str(map_file), "start": start.tolist(),
               "target": {"position": robot.hand_position(q).tolist()}, "duration": 2.0,
               "dt": 0.01, "seed": seed}
        task_file = folder / f"{path.stem}_{k}.yaml"
        task_file.write_text(yaml.safe_dump(doc))
        task = load_task(task_file)
        a = plan_task(task, robot=robot, cmap=cmap, refine=False)
        plain.append(a.summary["final_error"])
        b = plan_task(task, robot=robot, cmap=cmap)
        refined.append(b.summary["final_error"])
        report = check_trajectory(robot.collision_geometry, Scene([]), b.trajectory,
                                  max_link_step=0.01)
        touching += not report.ok
        if k == 0:
            html = export_html(b.trajectory, folder / f"{path.stem}.html", robot=robot)
            replay_mb = html.stat().st_size / 1e6
    plain, refined = np.array(plain), np.array(refined)
    return {
        "robot": robot.name, "joints": kinds_text(robot),
        "accuracy_mm": 1e3 * ev["median"], "accuracy_pct": ev["median_pct"],
        "plain_mm": 1e3 * float(np.median(plain)), "plain_1cm": float(np.mean(plain <= 0.01)),
        "refined_1mm": float(np.mean(refined <= 1e-3)), "self": touching / count,
        "replay_mb": replay_mb, "seconds": time.perf_counter() - t0, "elements": cmap.size,
    }


def format_row(r: dict) -> str:
    return (f"| {r['robot']} | {r['joints']} | {r['accuracy_mm']:.1f} mm "
            f"({r['accuracy_pct']:.1f} %) | {r['plain_mm']:.1f} mm, {100 * r['plain_1cm']:.0f} % "
            f"| {100 * r['refined_1mm']:.0f} % | {100 * r['self']:.0f} % | "
            f"{r['replay_mb']:.1f} MB |")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("robots", nargs="*", help="robot file stems under robots/ (default: all)")
    p.add_argument("--elements", type=int, default=2000, help="map size M (default 2000)")
    p.add_argument("--count", type=int, default=10, help="reaches per robot (default 10)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--markdown", type=Path, help="write the table here as well")
    args = p.parse_args(argv)
    paths = ([ROOT / "robots" / f"{n}.yaml" for n in args.robots] if args.robots
             else sorted((ROOT / "robots").glob("*.yaml")))
    lines = [HEADER]
    print(f"robot table: M = {args.elements} elements, {args.count} reaches per robot, seed "
          f"{args.seed}\n", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for path in paths:
            r = row(path, args.elements, args.count, args.seed, Path(tmp))
            lines.append(format_row(r))
            print(f"{lines[-1]}   ({r['seconds']:.0f} s)", file=sys.stderr, flush=True)
    table = "\n".join(lines)
    print(table)
    if args.markdown:
        with atomic_output(args.markdown, "w") as f:
            f.write(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
