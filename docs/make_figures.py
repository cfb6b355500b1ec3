"""Regenerate the README's pictures in docs/img/ with the toolkit itself.

    .venv/bin/python docs/make_figures.py [--out docs/img] [--no-screenshot]

Writes:
    map_planar2.png        Figure 1 left: a planar2 map trained with cortical.training.train
    errors_planar2.png     Figure 1 right: its error vectors (cortical.accuracy.evaluate)
    sticks_planar3.png     Figure 4: planar3 reaching, stick figures, hand and virtual target
    sticks_planar3_parallel.png   the same reach, keeping the hand's orientation
    field_planar3.png      Figure 3: the target-distance field at three instants
    replay_panda.png       a screenshot of `cortical replay --html` for a Panda motion
                           (headless Chromium; skipped with --no-screenshot)
    timing_panda.png       the shelf task's exported trajectory: joint positions, velocities
                           and accelerations over time with Franka's published limits

Every motion drawn is planned by the toolkit (``plan_task`` on the shipped task files), on
maps trained here with the robot files' settings.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from cortical.accuracy import evaluate  # noqa: E402
from cortical.figures import (  # noqa: E402
    plot_errors,
    plot_field,
    plot_map,
    plot_sticks,
    target_field_snapshots,  # noqa: E402
)
from cortical.replay import export_html, screenshot  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.training import train  # noqa: E402


def planar2_figures(out: Path) -> list[Path]:
    robot = Robot.from_file(ROOT / "robots/planar2.yaml")
    cmap = train(robot)
    ev = evaluate(cmap, robot, count=400)
    return [plot_map(cmap, robot, out / "map_planar2.png"),
            plot_errors(ev, robot, out / "errors_planar2.png")]


def _plan(task_name: str, robot, cmap):
    from cortical.assemble import plan_task
    from cortical.task import load_task

    return plan_task(load_task(ROOT / "tasks" / f"{task_name}.yaml"), robot=robot,
                     cmap=cmap).trajectory


def planar3_figures(out: Path, robot=None, cmap=None, plain=None, parallel=None) -> list[Path]:
    """Figure 3 and 4 pictures from real plans of the shipped tasks planar3_reach and
    planar3_parallel_strong (or the trajectories given as ``plain``/``parallel``)."""
    robot = robot or Robot.from_file(ROOT / "robots/planar3.yaml")
    cmap = cmap or train(robot)
    plain = plain or _plan("planar3_reach", robot, cmap)
    parallel = parallel or _plan("planar3_parallel_strong", robot, cmap)
    written = [
        plot_sticks(robot, plain, out / "sticks_planar3.png",
                    title="planar3, target field only (tasks/planar3_reach.yaml)"),
        plot_sticks(robot, parallel, out / "sticks_planar3_parallel.png",
                    title="planar3, target + parallelism 3.0 (tasks/planar3_parallel_strong.yaml)"),
    ]
    written.append(plot_field(cmap, target_field_snapshots(cmap, plain),
                              out / "field_planar3.png", plain,
                              label="target field ε_i = ½|x_v − β_i|² [m²]"))
    return written


def navigation_figure(out: Path, robot=None, cmap=None) -> Path:
    """The planar3 wall (tasks/planar3_wall.yaml): the navigation field on the elements and
    the plan that follows it, next to the straight virtual target's plan."""
    from dataclasses import replace

    from cortical.assemble import plan_task
    from cortical.figures import plot_navigation
    from cortical.task import load_task

    robot = robot or Robot.from_file(ROOT / "robots/planar3.yaml")
    cmap = cmap or train(robot)
    task = load_task(ROOT / "tasks" / "planar3_wall.yaml")
    result = plan_task(task, robot=robot, cmap=cmap)
    straight = plan_task(replace(task, virtual_target="straight"), robot=robot, cmap=cmap)
    return plot_navigation(robot, cmap, result.routes[0], result.trajectory,
                           out / "navigation_planar3.png", straight=straight.trajectory,
                           title="planar3 behind a wall (tasks/planar3_wall.yaml)")


def _panda():
    """The Panda and maps/panda.npz (trained if missing)."""
    from cortical.map import CorticalMap

    robot = Robot.from_file(ROOT / "robots/panda.yaml")
    map_file = ROOT / "maps" / "panda.npz"
    if map_file.is_file():
        cmap = CorticalMap.load(map_file, robot)
    else:
        map_file.parent.mkdir(exist_ok=True)
        cmap = train(robot)
        cmap.save(map_file)
    return robot, cmap


def timing_figure(out: Path) -> Path:
    """The shelf task's trajectory as exported (timed to Franka's limits at 1 kHz)."""
    from cortical.figures import plot_timing

    robot, cmap = _panda()
    traj = _plan("panda_shelf", robot, cmap)
    s = traj.meta["summary"]
    return plot_timing(traj, out / "timing_panda.png", robot.motion_limits,
                       title=f"Panda into the shelf (tasks/panda_shelf.yaml): {s['duration']:.2f}"
                       f" s at {s['timing']['rate']:g} Hz (planned {s['planned_duration']:.2f} s)"
                       ", dashed: Franka's limits")


def panda_screenshot(out: Path) -> Path:
    """A replay of the shipped shelf scene (planned on maps/panda.npz, trained if missing)."""
    robot, cmap = _panda()
    traj = _plan("panda_shelf", robot, cmap)
    with tempfile.TemporaryDirectory() as tmp:
        html = export_html(traj, Path(tmp) / "replay.html", robot, frame=int(len(traj) * 0.6))
        return screenshot(html, out / "replay_panda.png", width=900, height=600)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    p.add_argument("--no-screenshot", action="store_true")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    written = planar2_figures(args.out) + planar3_figures(args.out)
    written.append(navigation_figure(args.out))
    written.append(timing_figure(args.out))
    if not args.no_screenshot:
        written.append(panda_screenshot(args.out))
    for w in written:
        print(f"wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
