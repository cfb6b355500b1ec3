"""``cortical plan TASK.yaml [-o OUT]``: plan a task by gradient descent on the map.

``cortical plan TASK.yaml TASK2.yaml ... | FOLDER [-o DIR]``: plan several tasks (the YAML files
of a folder, sorted) with their descents in lockstep (:func:`cortical.batch.plan_many`, the same
plans as one at a time); one trajectory per task, ``DIR/<task name>.<format>``."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import CorticalError, MapError, SpecError, TrajectoryError
from ..files import check_output_path
from ..trajectory import FORMATS
from .common import Progress, print_warnings, use_geometry_cache, write_geometry_cache


def add_parser(sub) -> None:
    p = sub.add_parser("plan", help="plan a task (fields + virtual target + descent)",
                       description="Plan a task file: gradient descent in the weighted fields "
                       "sampled on the map, following a virtual target; writes the trajectory "
                       "(.csv, .json or .npz), checks it for collisions and prints a summary.")
    p.add_argument("task", type=Path, nargs="+",
                   help="task file (tasks/<name>.yaml); several, or a folder of task files, "
                   "are planned together")
    p.add_argument("-o", "--output", type=Path,
                   help="trajectory file, format from the suffix (default out/<task>.npz); "
                   "with several tasks a folder (default out/)")
    p.add_argument("--format", choices=sorted(f.lstrip(".") for f in FORMATS), default=None,
                   help="trajectory format with several tasks (default npz); one task's is "
                   "its -o file's suffix")
    p.add_argument("--train", action="store_true",
                   help="train the task's map first when its file does not exist")
    p.add_argument("--hand", choices=("map", "sensed", "exact"), help="override the task's hand")
    p.add_argument("--gradient", choices=("exact", "paper"), help="override the gradient form")
    p.add_argument("--refine", dest="refine", action="store_true", default=None,
                   help="refine with damped least squares at the end")
    p.add_argument("--no-refine", dest="refine", action="store_false")
    p.add_argument("--plots", type=Path, metavar="DIR",
                   help="write the stick figure (Fig. 4) and the field snapshots (Fig. 3)")
    p.add_argument("--replay", action="store_true", help="open the meshcat replay afterwards")
    p.set_defaults(func=run)


def load_or_train_map(task, robot, train_missing: bool):
    """The task's map, trained (and saved) first when missing and ``train_missing``."""
    from ..accuracy import accuracy_summary, evaluate
    from ..map import CorticalMap
    from ..training import train

    if task.map_file is None or task.map_file.is_file():
        return None if task.map_file is None else CorticalMap.load(task.map_file, robot=robot)
    if not train_missing:
        raise MapError(
            f"map file not found; make it with 'cortical train {task.robot_file} -o "
            f"{task.map_file}' or rerun with --train", file=task.map_file)
    print(f"map {task.map_file} not found: training it ({robot.map_settings.elements} elements)")
    task.map_file.parent.mkdir(parents=True, exist_ok=True)
    cmap = train(robot, progress=Progress("train"))
    ev = evaluate(cmap, robot, seed=robot.map_settings.seed + 1)
    cmap.meta["accuracy"] = accuracy_summary(ev)
    cmap.save(task.map_file)
    write_geometry_cache(robot, task.map_file)
    print(f"wrote {task.map_file}: median hand error {ev['median'] * 1000:.1f} mm "
          f"({ev['median_pct']:.2f} % of reach)")
    return cmap


def print_summary(result, out: Path) -> None:
    s = result.summary
    print(f"{'reached' if s['reached'] else 'NOT reached'}: final hand error "
          f"{s['final_error'] * 1000:.3f} mm (tolerance {s['tolerance'] * 1000:.3g} mm, exact FK)")
    if "orientation_error" in s:
        print(f"  orientation error   {math.degrees(s['orientation_error']):.3f} deg")
    if not s["reached"]:  # why: the refinements' records and the fallbacks, next to the miss
        for line in miss_lines(s, result.status):
            print(line)
    missed = None
    for i, w in enumerate(s.get("waypoint_errors") or ()):
        rot = (f", {math.degrees(w['orientation']):.3f} deg" if "orientation" in w else "")
        word = "passed" if w["reached"] else (
            "MISSED" if missed is None else f"not passed (after waypoint {missed})")
        if not w["reached"] and missed is None:
            missed = i + 1
        print(f"  waypoint {i + 1:<10} {word}: closest {w['position'] * 1000:.3f} mm{rot} at "
              f"t = {w['time']:.2f} s")
    print(f"  hand path           {s['path_length']:.4f} m, {s['path_ratio']:.3f} x the "
          "straight line")
    print(f"  sideways deviation  {s['deviation'] * 1000:.2f} mm")
    print(f"  orientation drift   {math.degrees(s['orientation_drift']):.2f} deg")
    print(f"  joint-limit margin  {s['limit_margin']:.4f} rad")
    per_step = (f"{s['step_seconds'] * 1e6:.0f} us a step without the navigation's searches"
                if s["steps"] else "no steps")
    print(f"  steps               {s['steps']} descent steps, {s['plan_seconds'] * 1000:.1f} ms "
          f"({per_step}), hand: {s['hand_mode']}, "
          f"gradient: {s['gradient']}")
    timing = s.get("timing")
    if timing:
        how = ("the descent's own timing" if timing["mode"] == "planned" else
               "timed to the joint limits" + (", jerk-limited" if timing["jerk"] else ""))
        print(f"  duration            {s['duration']:.3f} s at {timing['rate']:g} Hz ({how}); "
              f"planned {s['planned_duration']:.3f} s")
        own = s.get("planned_peaks")
        if own:
            print("  planned timing      peaks at " + ", ".join(
                f"{own[k]:.2f}x the {k}" for k in ("velocity", "acceleration", "jerk"))
                + " limits (the descent's own steps)")
    kin = s.get("kinematics")
    if kin:
        print(f"  joint limits        {'within' if kin['ok'] else 'EXCEEDED'}: peak / limit")
        print(f"    {'joint':<20} {'velocity':>16} {'acceleration':>16} {'jerk':>16}")
        for j, name in enumerate(kin["joints"]):
            cells = []
            for k in ("velocity", "acceleration", "jerk"):
                r, tk = kin[k]["ratio"][j], kin[k]["time"][j]
                cells.append("inf" if r is None else f"{r:.2f}x @ {tk:.2f} s")
            print(f"    {name:<20} " + " ".join(f"{c:>16}" for c in cells))
    for nav in s.get("navigation") or ():
        print(f"  navigation          {route_nodes(nav)}, "
              f"{nav['length']:.2f} rad after shortcuts, {nav['goals']} goal postures"
              + (f" (+{nav['turned_goals']} whole turns away)" if nav.get("turned_goals")
                 else "") + ", "
              + (f"{nav['elements_asked']} elements asked (lazy search), "
                 if nav.get("search") == "lazy" and nav.get("elements_asked") is not None
                 else f"{100 * nav['free_fraction']:.0f} % of the elements free, ")
              + f"{nav['repairs']} repairs, {nav['grown']} elements added, "
              f"{nav['seconds'] * 1000:.0f} ms")
        bridge = nav.get("bridge")
        if bridge:  # the map's free graph did not join start and goal: a sampled bridge did
            print(f"    the free graph did not join start and goal: a random-tree bridge of "
                  f"{bridge['nodes']} postures {'joined' if bridge['joined'] else 'did not join'}"
                  " them (its postures are on the graph path)")
        if nav.get("uncleared_goals"):
            print(f"    the goal postures could not be cleared: {nav['uncleared_goals']} "
                  "converged ones kept as they are")
        if nav.get("lateral") == "computed on load":
            print("  note: the map file has no lateral connections; they were computed on "
                  "load (retrain the map to store them)")
    refs = [s.get("refine") or {}] + list((s.get("refine") or {}).get("waypoints") or ())
    for r in refs:
        if r.get("route_followed") is True:
            why = r.get("route_followed_because") or (
                "the descent along the navigation's route ended off the target and the "
                "refinement could not finish")
            print(f"  route followed      {why}: the motion follows the route's postures "
                  "(collision-checked)")
    if s.get("message"):
        print(f"  {s['message']}")
    static = result.trajectory.meta.get("static_contacts")
    if static:
        print(f"  note: {', '.join(static)} in contact: left out of every collision query "
              "(the robot's base, which no posture moves)")
    col = result.trajectory.meta.get("collision")
    if col:
        def mm(v):
            return "n/a" if v is None else f"{v * 1000:.1f} mm"

        where = ""
        if col.get("min_clearance") is not None:
            where = (f" ({col.get('min_clearance_link')} / {col.get('min_clearance_other')} at "
                     f"t = {col.get('min_clearance_time'):.2f} s)")
        print(f"  collision check     {'clean' if col.get('ok') else 'COLLIDING'}; minimum "
              f"clearance to obstacles {mm(col.get('min_clearance'))}{where}, to itself "
              f"{'>= ' if col.get('min_self_clearance_bound') else ''}"
              f"{mm(col.get('min_self_clearance'))}")
        for kind, items in (("collision", col.get("collisions")),
                            ("self-collision", col.get("self_collisions"))):
            for c in (items or [])[:5]:
                print(f"    {kind} from t = {c[0]:.3f} s: {c[1]} / {c[2]}")
            if items and len(items) > 5:
                print(f"    ... and {len(items) - 5} more {kind} pairs")
    if s["reached"]:
        print(fallbacks_line(s.get("fallbacks") or ()))
    print(f"status: {result.status}; wrote {out}")


def refine_line(r: dict) -> str:
    """What a refinement did, from its record (a summary's ``refine``, see
    :class:`cortical.records.RefineRecord`): ``rejected: its motion collides (converged, 12
    iterations, 0 restarts used, its posture 0.001 mm off the target)`` or ``did not converge
    (100 iterations, 8 restarts used, its posture 204.700 mm off the target)``."""
    facts = []
    if r.get("iterations") is not None:
        facts.append(f"{r['iterations']} iterations")
    if r.get("restarts_used") is not None:
        facts.append(f"{r['restarts_used']} restarts used"
                     + (" (its posture from a random one)" if r.get("restart") == "random"
                        else " (its posture from a map candidate)" if r.get("restart") == "map"
                        else ""))
    if r.get("joint_error") is not None:
        facts.append(f"its posture {r['joint_error']:.3g} rad off the joint goal")
    elif r.get("error") is not None:
        facts.append(f"its posture {r['error'] * 1000:.3f} mm off the target")
    converged = r.get("converged")
    if r.get("rejected"):
        verdict = "rejected: its motion collides"
        facts.insert(0, "converged" if converged else "did not converge")
    elif converged is False:
        verdict = "did not converge"
    elif r.get("blended"):
        verdict = f"converged, blended into the last {r['blended']} samples"
    else:
        verdict = "converged"
    line = verdict + (f" ({', '.join(facts)})" if facts else "")
    followed = r.get("route_followed")
    if followed is True:
        line += "; the route's postures followed instead"
    elif followed:
        line += "; following the navigation's route was rejected: its motion collides"
    return line


def miss_lines(s, status: str) -> list[str]:
    """The lines that say why a plan missed (``cortical plan`` prints them under "NOT
    reached"): each refinement's record (:func:`refine_line`; the waypoints' first), what
    stopped the plan when no refinement ran, and the fallbacks line."""
    out = []
    rec = s.get("refine") or {}
    for i, w in enumerate(rec.get("waypoints") or ()):
        out.append(f"  refinement at waypoint {i + 1}: {refine_line(w)}")
    if rec and any(k != "waypoints" for k in rec):
        out.append(f"  refinement          {refine_line(rec)}")
    elif status == "no_path":
        out.append("  refinement          not run: no collision-free way was found (below)")
    elif status == "not_reached":
        out.append("  refinement          not run (the task's refine: false, or --no-refine): "
                   "the descent's own end")
    out.append("  " + fallbacks_line(s.get("fallbacks") or ()))
    return out


def route_nodes(nav: dict) -> str:
    """A route's inner nodes by source (``route over 7 map elements, 3 grown, 0 bridge``),
    from a summary's navigation entry; the older records' element count without them."""
    r = nav.get("route")
    if r is None:
        return f"{nav['path_elements']} elements on the graph path"
    return f"route over {r['map']} map elements, {r['grown']} grown, {r['bridge']} bridge"


def fallbacks_line(names) -> str:
    """``fallbacks: bridge, route followed`` (or ``fallbacks: none``) from a summary's
    ``fallbacks``."""
    from ..fallbacks import label

    return "fallbacks: " + (", ".join(label(n) for n in names) if names else "none")


def task_files(paths: list[Path]) -> list[Path]:
    """The task files named, a folder standing for its *.yaml files (sorted); a missing path
    or an empty folder is an error naming it."""

    files = []
    for p in paths:
        if p.is_dir():
            found = sorted([*p.glob("*.yaml"), *p.glob("*.yml")])
            if not found:
                raise SpecError("the folder holds no task files (*.yaml)", file=p)
            files += found
        elif p.is_file():
            files.append(p)
        else:
            raise SpecError("task file not found", file=p)
    stems = [f.stem for f in files]
    twice = sorted({s for s in stems if stems.count(s) > 1})
    if twice and len(files) > 1:
        raise SpecError(f"two task files are named {twice[0]}: their trajectories would "
                        "overwrite each other; rename one", file=files[stems.index(twice[0])])
    return files


def run(args: argparse.Namespace) -> int:
    files = task_files(list(args.task))
    if len(files) == 1 and not args.task[0].is_dir():
        args.task = files[0]
        return run_one(args)
    return run_many(args, files)


def run_many(args: argparse.Namespace, files: list[Path]) -> int:
    """Several tasks: all loaded and checked first (a bad file stops the batch before any
    planning), then planned in lockstep; one trajectory and one summary line per task."""
    from ..batch import plan_many
    from ..robot import Robot
    from ..task import load_task

    for flag in ("plots", "replay", "train"):
        if getattr(args, flag):
            raise SpecError(f"--{flag} plans one task; name a single task file", key=f"--{flag}")
    tasks, problems = [], []
    for f in files:  # every bad file reported, one line each
        try:
            tasks.append(load_task(f))
        except CorticalError as exc:
            problems += getattr(exc, "problems", None) or [exc]
    if problems:
        problems[0].problems = problems
        raise problems[0]
    fmt = args.format or "npz"
    out_dir = args.output or Path("out")
    if out_dir.suffix.lower() in FORMATS:
        raise SpecError("with several tasks, -o names a folder (each task's trajectory is "
                        f"<folder>/<task name>.{fmt})", key="-o", got=str(out_dir))
    out_dir.mkdir(parents=True, exist_ok=True)
    outs = [out_dir / f"{f.stem}.{fmt}" for f in files]
    for o in outs:
        check_output_path(o)
    for task in tasks:
        if task.map_file is not None and not task.map_file.is_file() and args.hand != "exact":
            raise MapError(f"map file not found; make it with 'cortical train {task.robot_file}"
                           f" -o {task.map_file}'", file=task.map_file)
    overrides = {k: getattr(args, k) for k in ("hand", "gradient", "refine")
                 if getattr(args, k) is not None}
    robots: dict = {}
    for task in tasks:  # each robot once, its warnings before the planning
        key = str(task.robot_file)
        if key not in robots:
            robots[key] = Robot.from_file(task.robot_file)
            if task.map_file is not None and task.map_file.is_file():
                use_geometry_cache(robots[key], task.map_file)
            print_warnings(robots[key])
    results = plan_many(tasks, progress=Progress("plan"), robots=robots, **overrides)
    ok_all = True
    for task, res, out in zip(tasks, results, outs, strict=True):
        traj = res.trajectory  # checked densely by plan_many
        traj.save(out)
        ok_all &= res.reached
        s = res.summary
        used = s.get("fallbacks")  # named when there are any
        print(f"{task.file.name}: {traj.meta['status']}, final hand error "
              f"{s['final_error'] * 1000:.3f} mm, {s['steps']} steps, duration "
              f"{s['duration']:.2f} s" + (f" ({fallbacks_line(used)})" if used else "")
              + f"; wrote {out}")
    n_ok = sum(r.reached for r in results)
    print(f"{n_ok}/{len(results)} reached ({len(results)} plans in lockstep)")
    return 0 if ok_all else 1


def run_one(args: argparse.Namespace) -> int:
    from ..assemble import plan_task
    from ..robot import Robot
    from ..task import load_task

    task = load_task(args.task)
    if args.format and args.output is not None and \
            args.output.suffix.lower().lstrip(".") != args.format:
        raise SpecError(f"conflicts with -o {args.output}: one task's format is the output "
                        "file's suffix (--format is for several tasks)", key="--format",
                        got=args.format)
    out = args.output or Path("out") / f"{args.task.stem}.{args.format or 'npz'}"
    if args.output is None:
        out.parent.mkdir(parents=True, exist_ok=True)
    check_output_path(out)
    if out.suffix.lower() not in FORMATS:  # before planning, not after
        raise TrajectoryError(f"unknown trajectory format '{out.suffix}'; expected one of "
                              f"{', '.join(FORMATS)}", file=out)
    if args.plots is not None:
        from .train import _make_folder

        _make_folder(args.plots, "--plots folder")
    robot = Robot.from_file(task.robot_file)
    print_warnings(robot)
    if task.map_file is not None and task.map_file.is_file():
        use_geometry_cache(robot, task.map_file)
    overrides = {k: getattr(args, k) for k in ("hand", "gradient", "refine")
                 if getattr(args, k) is not None}
    no_map = task.map_file is not None and not task.map_file.is_file()
    if overrides.get("hand") == "exact" and no_map:
        cmap = None
    else:
        cmap = load_or_train_map(task, robot, args.train)
    result = plan_task(task, robot=robot, cmap=cmap, **overrides)  # checked densely
    traj = result.trajectory
    traj.save(out)
    print_summary(result, out)
    if args.plots is not None:
        from ..figures import write_plan_plots

        for p in write_plan_plots(robot, cmap, traj, None, args.plots):
            print(f"wrote {p}")
    if args.replay:
        from ..replay import replay_after_plan

        replay_after_plan(traj, robot)
    return 0 if result.reached else 1
