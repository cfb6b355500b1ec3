"""``cortical train ROBOT.yaml [-o MAP.npz] [--plots DIR]``: learn a cortical map."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import OutputError, SpecError
from ..files import check_output_path
from .common import Progress, print_warnings, write_geometry_cache

if TYPE_CHECKING:
    from ..spec import MapSettings


REGION_RESTARTS = 32  # --region's random restarts for a collision-free solution of a target
HALF_WIDTH = 0.3  # --half-width's default [rad]: the library's (cortical.accuracy.task_region)


def add_parser(sub) -> None:
    p = sub.add_parser("train", help="learn a cortical map of a robot (eqs. 1-3)",
                       description="Learn a map by self-supervised soft competitive learning on "
                       "random postures whose observables Pinocchio's forward kinematics "
                       "supplies, then report its held-out accuracy against exact FK.")
    p.add_argument("robot", type=Path, help="robot file (robots/<name>.yaml) or a task file "
                   "(trains the map the task names, over the robot's range)")
    p.add_argument("-o", "--output", type=Path, help="map file to write (default: the task's "
                   "map, or maps/<robot>.npz)")
    p.add_argument("--plots", type=Path, metavar="DIR", help="write Figure 1 (the map and "
                   "the error vectors) as PNG files into DIR")
    p.add_argument("--elements", type=int, help="override map.elements (M)")
    p.add_argument("--postures", type=int, help="override map.postures")
    p.add_argument("--epochs", type=int, help="override map.epochs")
    p.add_argument("--seed", type=int, help="override map.seed")
    p.add_argument("--holdout", type=int, default=2000, help="held-out postures for accuracy")
    p.add_argument("--region", action="store_true",
                   help="with a task file: train a regional map of the postures the task needs "
                   "(joint box around the start and an exact solution of each target, +- "
                   "--half-width; hand box around the start and targets + 0.1 m)")
    p.add_argument("--half-width", type=float, default=None,
                   help=f"joint half-width of the region [rad] (default {HALF_WIDTH}; with "
                   "--region)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def resolve(args) -> tuple[object, Path, dict]:
    """Robot, output path and region options (for ``train``) from a robot or task file."""
    import numpy as np

    from ..files import load_yaml
    from ..robot import Robot

    if args.half_width is not None and not args.region:
        raise SpecError("applies to the region of --region only", key="--half-width",
                        got=args.half_width)
    if args.half_width is None:
        args.half_width = HALF_WIDTH
    if args.output is not None and args.output.suffix.lower() != ".npz":
        raise SpecError("expected a map file name ending in .npz", key="-o",
                        got=str(args.output))
    data, _ = load_yaml(args.robot, kind="robot or task file")
    region: dict = {}
    if "urdf" in data:
        if args.region:
            raise SpecError("--region needs a task file (it trains the region the task needs)",
                            key="--region", file=args.robot)
        robot = Robot.from_file(args.robot)
        out = args.output or Path("maps") / f"{robot.name}.npz"
    elif "robot" in data:
        from ..accuracy import task_region
        from ..task import load_task

        task = load_task(args.robot)
        robot = Robot.from_file(task.robot_file)
        out = args.output or task.map_file
        if out is None:
            raise SpecError("the task names no map; give -o MAP.npz", file=args.robot, key="map")
        if args.region:
            if not (args.half_width > 0):
                raise SpecError("expected a positive half-width [rad]", key="--half-width",
                                got=args.half_width)
            start = robot.posture(task.start if isinstance(task.start, str)
                                  else list(task.start), key="start", file=task.file)
            region = task_region(robot, start, [t.position for t in task.targets],
                                 half_width=args.half_width)
            # widen the joint box to hold an exact solution of every target (damped least
            # squares from the start), so the descent and the refinement can reach them;
            # among obstacles a collision-free one (from the start, then seeded random
            # restarts)
            scene = None
            if task.obstacles:
                from ..scene import Scene

                scene = Scene(task.obstacles)
            for i, t in enumerate(task.targets):
                goal, info = _region_goal(robot, start, t, scene)
                if info.get("colliding"):
                    print(f"warning: {args.robot}: target {i + 1}: every solution found "
                          f"(damped least squares from the start and {REGION_RESTARTS} "
                          "random restarts) collides; the region holds a colliding one",
                          flush=True)
                if info["converged"]:
                    region["lower"] = np.maximum(robot.limits_lower, np.minimum(
                        region["lower"], goal - args.half_width)).tolist()
                    region["upper"] = np.minimum(robot.limits_upper, np.maximum(
                        region["upper"], goal + args.half_width)).tolist()
                else:
                    off = float(np.linalg.norm(robot.hand_position(goal) - t.position))
                    print(f"warning: {args.robot}: target {i + 1}: damped least squares from "
                          f"the start ends {off * 1000:.0f} mm off it (out of reach?): the "
                          "region does not hold a solution of it", flush=True)
    else:
        raise SpecError("expected a robot file (with 'urdf') or a task file (with 'robot')",
                        file=args.robot)
    return robot, out, region


def _make_folder(folder: Path, what: str) -> None:
    """Create an output folder (and its parents); OutputError if that is not possible."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{what} '{folder}' exists and is not a folder", file=folder) from None
    except OSError as exc:
        raise OutputError(f"cannot create {what} '{folder}': {exc.strerror or exc}",
                          file=folder) from None


def settings_from_args(robot, args) -> MapSettings:
    """The robot file's map settings with the command line's overrides, validated; an error
    names the option (``--elements: expected a number greater than or equal to 1; got 0``)."""
    from ..spec import MapSettings, validate

    overrides = {k: getattr(args, k) for k in ("elements", "postures", "epochs", "seed")
                 if getattr(args, k, None) is not None}
    data = {**robot.map_settings.model_dump(), **overrides}
    try:
        return validate(MapSettings, data)
    except SpecError as exc:
        problems = [SpecError(p.message, key=f"--{p.key}" if p.key in overrides else p.key,
                              expected=p.expected, got=p.got) for p in exc.problems]
        problems[0].problems = problems
        raise problems[0] from None


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from ..accuracy import accuracy_summary, evaluate
    from ..training import train

    if args.holdout < 1:
        raise SpecError("expected a number of postures >= 1", key="--holdout",
                        got=args.holdout)
    robot, out, region = resolve(args)
    print_warnings(robot)
    if args.output is None and str(out.parent) not in ("", "."):
        _make_folder(out.parent, "map folder")
    check_output_path(out)
    settings = settings_from_args(robot, args)
    if args.plots is not None:
        _make_folder(args.plots, "plots folder")
    print(f"training a map of {robot.name}: M={settings.elements} elements, "
          f"{settings.postures} postures x {settings.epochs} epochs, order {settings.order}, "
          f"seed {settings.seed}")
    if region:
        print(f"region: joints {np.round(region['lower'], 3).tolist()} .. "
              f"{np.round(region['upper'], 3).tolist()} rad, hand box "
              f"{np.round(region['workspace'][0], 3).tolist()} .. "
              f"{np.round(region['workspace'][1], 3).tolist()} m")
    progress = None if args.quiet else Progress("train")
    cmap = train(robot, settings, progress=progress, **region)
    ev = evaluate(cmap, robot, count=args.holdout, seed=settings.seed + 1)
    cmap.meta["accuracy"] = accuracy_summary(ev)
    cmap.save(out)
    write_geometry_cache(robot, out)  # after the map: the first plan starts warm
    print(f"trained in {cmap.meta['train_seconds']:.1f} s; wrote {out}")
    print(f"held-out hand error over {ev['count']} postures (vs exact forward kinematics), "
          f"reach {ev['reach']:.3f} m:")
    for k in ("mean", "median", "p95", "max"):
        print(f"  {k:>6}: {ev[k] * 1000:8.2f} mm  {ev[k + '_pct']:6.2f} % of reach")
    lat = cmap.meta.get("lateral")
    if lat:
        print(f"lateral connections: {lat['edges']:,} (degree {lat['mean_degree']:.1f} on "
              f"average), {lat['components']} connected piece(s), {lat['isolated']} "
              "isolated element(s)")
        if lat["components"] > 1 or lat["isolated"]:
            print("  note: the navigation field spreads over the connections only: a piece "
                  "cut off is bridged when a plan needs it (more training postures give a "
                  "better-connected map)")
    if args.plots is not None:
        from ..figures import plot_errors, plot_map

        paths = [plot_map(cmap, robot, args.plots / "map.png"),
                 plot_errors(ev, robot, args.plots / "errors.png")]
        for p in paths:
            print(f"wrote {p}")
    return 0


def _region_goal(robot, start, target, scene) -> tuple:
    """An exact solution of ``target`` for the region of ``--region``: damped least squares
    from the start (:func:`cortical.inverse.refine`); with a ``scene``, the first
    collision-free one of that and REGION_RESTARTS seeded random restarts (default_rng(0);
    info["colliding"] when all that converge collide). Returns (posture, refine's info)."""
    import numpy as np

    from ..inverse import refine

    lo, hi = robot.limits_lower, robot.limits_upper
    goal, info = refine(robot, start, target, lo, hi)
    if scene is None or not len(scene):
        return goal, info
    geometry = robot.collision_geometry
    first = (goal, info) if info["converged"] else None
    if info["converged"] and not geometry.collides(goal, scene):
        return goal, info
    for q0 in np.random.default_rng(0).uniform(lo, hi, (REGION_RESTARTS, len(lo))):
        q, more = refine(robot, q0, target, lo, hi)
        if more["converged"]:
            if not geometry.collides(q, scene):
                return q, more
            first = first or (q, more)
    if first is None:
        return goal, info
    return first[0], {**first[1], "colliding": True}

