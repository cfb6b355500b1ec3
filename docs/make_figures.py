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

The planar3 motions here are synthetic (exact-kinematics damped least squares tracking a
virtual target that moves from the hand to the target with a smooth time law), not plans;
call :func:`planar3_figures` with real planner output to replace them.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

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
from cortical.trajectory import Trajectory  # noqa: E402


def smooth(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk time law on [0, 1]."""
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def tracking_motion(robot: Robot, start, target, duration: float = 2.0, steps: int = 101,
                    parallel: float = 0.0) -> Trajectory:
    """A reach of a planar arm: the virtual target moves straight from the hand to ``target``;
    the posture follows by damped least squares on the exact Jacobian (x-y rows); with
    ``parallel`` > 0 a null-space term keeps sum(mu) (the hand's orientation) at its start."""
    mu = robot.posture(start)
    x0 = robot.hand_position(mu)
    target = np.asarray(target, float)
    times = np.linspace(0.0, duration, steps)
    vt = x0 + smooth(times / duration)[:, None] * (target - x0)
    phi0 = mu.sum()
    out = []
    for xv in vt:
        for _ in range(5):
            _, J = robot.hand_jacobian(mu)
            J = J[:2]
            err = (xv - robot.hand_position(mu))[:2]
            Jp = J.T @ np.linalg.inv(J @ J.T + 1e-4 * np.eye(2))
            step = Jp @ err
            if parallel:
                null = np.eye(robot.nq) - Jp @ J
                step += null @ (parallel * (phi0 - mu.sum()) * np.ones(robot.nq))
            mu = np.clip(mu + step, robot.limits_lower, robot.limits_upper)
        out.append(mu.copy())
    q = np.array(out)
    meta = {"robot_file": str(robot.source), "targets": [target.tolist()], "obstacles": [],
            "status": "synthetic", "summary": "synthetic tracking motion (docs/make_figures.py)"}
    return Trajectory(times, q, robot.joint_names, robot.hand_position(q), vt, None, meta)


def panda_motion(robot: Robot) -> Trajectory:
    """A Panda motion from 'ready' to a posture turned and reaching forward-left."""
    a = robot.posture("ready")
    b = a + np.array([1.1, 0.45, 0.2, 0.9, 0.0, -0.35, 0.3])
    times = np.linspace(0.0, 3.0, 61)
    q = a + smooth(times / 3.0)[:, None] * (b - a)
    hand = robot.hand_position(q)
    vt = hand[0] + smooth(times / 3.0)[:, None] * (hand[-1] - hand[0])
    meta = {"robot_file": str(robot.source), "targets": [hand[-1].tolist()],
            "obstacles": [{"type": "box", "size": [0.3, 0.3, 0.02], "position": [0.45, 0.35, 0.15],
                           "rpy": [0.0, 0.0, 0.4]},
                          {"type": "sphere", "radius": 0.07, "position": [0.55, -0.2, 0.45]}],
            "status": "synthetic", "summary": "synthetic Panda motion (docs/make_figures.py)"}
    return Trajectory(times, q, robot.joint_names, hand, vt, None, meta)


def planar2_figures(out: Path) -> list[Path]:
    robot = Robot.from_file(ROOT / "robots/planar2.yaml")
    cmap = train(robot)
    ev = evaluate(cmap, robot, count=400)
    return [plot_map(cmap, robot, out / "map_planar2.png"),
            plot_errors(ev, robot, out / "errors_planar2.png")]


def _plan(task_name: str, robot, cmap):
    from cortical.planner import plan_task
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

    from cortical.figures import plot_navigation
    from cortical.planner import plan_task
    from cortical.task import load_task

    robot = robot or Robot.from_file(ROOT / "robots/planar3.yaml")
    cmap = cmap or train(robot)
    task = load_task(ROOT / "tasks" / "planar3_wall.yaml")
    result = plan_task(task, robot=robot, cmap=cmap)
    straight = plan_task(replace(task, virtual_target="straight"), robot=robot, cmap=cmap)
    return plot_navigation(robot, cmap, result.routes[0], result.trajectory,
                           out / "navigation_planar3.png", straight=straight.trajectory,
                           title="planar3 behind a wall (tasks/planar3_wall.yaml)")


def panda_screenshot(out: Path) -> Path:
    """A replay of the shipped shelf scene (planned on maps/panda.npz, trained if missing)."""
    from cortical.map import CorticalMap

    robot = Robot.from_file(ROOT / "robots/panda.yaml")
    map_file = ROOT / "maps" / "panda.npz"
    if map_file.is_file():
        cmap = CorticalMap.load(map_file, robot)
    else:
        map_file.parent.mkdir(exist_ok=True)
        cmap = train(robot)
        cmap.save(map_file)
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
    if not args.no_screenshot:
        written.append(panda_screenshot(args.out))
    for w in written:
        print(f"wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
