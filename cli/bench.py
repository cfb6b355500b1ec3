"""``cortical bench [--map MAP.npz] [--count 500] [--restarts 8]``: the map planner against
peer solvers with the same restart budget.

One seeded problem set (Panda from 'ready', targets = forward kinematics of random postures
within the joint limits) through the map planner in each mode, the exact body, the
refinement's damped least squares without the map (compiled and in Python), Pinocchio's
damped-least-squares example loop (with the refinement's random restarts, and single-start)
and pink (with the same restarts), in one process; prints one Markdown table per target kind,
every row labelled by language and clock, with the time ratios against the fastest fair
reference (same restarts, same success rule), the headline and the rows where the planner
loses. Peer libraries: ``pip install .[bench]``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from .common import Progress

MAP_OPTIONS = {"metric": "pose", "fit": "lstsq", "select_variance": True, "refine": 0.3}


def add_parser(sub) -> None:
    from ..bench import RESTARTS, SOLVERS

    p = sub.add_parser("bench", help="run the planner and peer IK solvers on one problem set",
                       description="Run the same seeded reaching problems through the map "
                       "planner (open loop, the descent alone, with refinement from the map's "
                       "candidates and random postures or from random postures only), the "
                       "exact body, the refinement's own damped least squares without the map "
                       "(compiled and in Python), Pinocchio's damped-least-squares example "
                       "loop (with the refinement's random restarts, and from one start) and "
                       "pink (with the same restarts); print one table of language, clock, "
                       "restart budget, success within 1 mm / 1 cm, time per problem (CPU "
                       "time of this process: the map planner's plan, descent and refinement, "
                       "not the trajectory's timing; the peers' solves) against the fastest "
                       "fair reference, joint and hand path lengths and limit violations, "
                       "with the headline and the rows where the planner loses.")
    p.add_argument("--robot", type=Path, default=None,
                   help="robot file (default: the Panda of robots/panda.yaml, embedded, so "
                   "no source tree is needed)")
    p.add_argument("--map", type=Path, help="map file; trained with the robot file's settings "
                   f"and {MAP_OPTIONS} and written there when it does not exist "
                   "(default: a map trained in memory)")
    p.add_argument("--elements", type=int, help="override map.elements when training")
    p.add_argument("--count", type=int, default=500, help="problems per target kind")
    p.add_argument("--seed", type=int, default=0, help="seed of the problem set")
    p.add_argument("--restarts", type=int, default=RESTARTS,
                   help="restart budget when the first attempt does not converge: the "
                   "refinement's map candidates and random postures (this many of each), the "
                   "random-restarts-only row's and the peers' random postures (the same draws)"
                   f" (default {RESTARTS})")
    p.add_argument("--kinds", nargs="+", choices=("position", "pose"),
                   default=["position", "pose"])
    p.add_argument("--solvers", nargs="+", choices=SOLVERS, default=list(SOLVERS),
                   metavar="SOLVER", help=f"subset of: {', '.join(SOLVERS)}")
    p.add_argument("--json", type=Path, help="write every per-problem result here, with the "
                   "seed, commit, machine and clocks (benchmarks/tables.py renders it; the "
                   "docs' file: benchmarks/results/bench.json)")
    p.add_argument("--markdown", type=Path, help="write the table here as well")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def default_robot():
    """The Panda with robots/panda.yaml's settings (20,000 elements), from the text embedded in
    ``cortical demo``: a wheel install has no robots/ folder."""
    import tempfile

    from ..files import atomic_output
    from ..robot import Robot
    from .demo import DEMO_ROBOT

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "panda.yaml"
        with atomic_output(path, "w") as f:
            f.write(DEMO_ROBOT.format(elements=20000, postures=200000))
        return Robot.from_file(path)


def _map(args, robot):
    from ..accuracy import accuracy_summary, evaluate
    from ..map import CorticalMap
    from ..training import train
    from .train import settings_from_args

    if args.map is not None and args.map.is_file():
        return CorticalMap.load(args.map, robot=robot)
    s = settings_from_args(robot, args)
    print(f"training a map of {robot.name} (M={s.elements}, {MAP_OPTIONS}) ...", flush=True)
    cmap = train(robot, s, **MAP_OPTIONS)
    ev = evaluate(cmap, robot, 2000, seed=s.seed + 1)
    cmap.meta["accuracy"] = accuracy_summary(ev)
    print(f"trained in {cmap.meta['train_seconds']:.1f} s; held-out median hand error "
          f"{ev['median'] * 1e3:.1f} mm", flush=True)
    if args.map is not None:
        cmap.save(args.map)
        print(f"wrote {args.map}")
    return cmap


def _command(args: argparse.Namespace) -> str:
    """The ``cortical bench`` command line of these settings (for the results file)."""
    from ..bench import SOLVERS
    parts = ["cortical bench", f"--count {args.count}", f"--seed {args.seed}",
             f"--restarts {args.restarts}", "--kinds " + " ".join(args.kinds)]
    if args.map is not None:
        parts.append(f"--map {args.map}")
    if args.robot is not None:
        parts.append(f"--robot {args.robot}")
    if args.elements is not None:
        parts.append(f"--elements {args.elements}")
    if list(args.solvers) != list(SOLVERS):
        parts.append("--solvers " + " ".join(f"'{s}'" for s in args.solvers))
    return " ".join(parts)


def run(args: argparse.Namespace) -> int:
    from ..bench import (
        CLOCK_LABEL,
        TIMED,
        compare,
        format_table,
        provenance,
        run_bench,
        summarize_results,
    )
    from ..errors import SpecError
    from ..files import atomic_output, check_output_path
    from ..planner import PlannerSettings
    from ..robot import Robot

    if args.count < 1:
        raise SpecError("expected a positive number", key="--count", got=args.count)
    if args.restarts < 0:
        raise SpecError("expected 0 or more", key="--restarts", got=args.restarts)
    for out in (args.json, args.markdown, args.map):
        if out is not None:
            check_output_path(out)
    if "pink" in args.solvers:
        try:
            import pink  # noqa: F401
            import qpsolvers

            if "daqp" not in qpsolvers.available_solvers:
                raise ImportError("daqp")
        except ImportError as exc:
            raise SpecError(f"pink needs the bench extra (pip install .[bench]): {exc}",
                            key="--solvers") from None
    robot = default_robot() if args.robot is None else Robot.from_file(args.robot)
    if "ready" not in robot.postures:
        raise SpecError("the bench starts every problem from the posture 'ready': add it to "
                        "the robot file's postures", file=robot.source, key="postures")
    cmap = _map(args, robot)
    progress = None
    if not args.quiet:
        bars: dict[str, Progress] = {}

        def progress(label, done, total):
            bars.setdefault(label, Progress(label))(done, total)

    restart_seed = PlannerSettings().seed
    run = provenance(args.seed)  # the code checked out when the run starts
    results = run_bench(robot, cmap, args.kinds, args.count, args.seed, args.solvers, progress,
                        restarts=args.restarts, restart_seed=restart_seed)
    rows = summarize_results(results)
    threads = os.environ.get("OMP_NUM_THREADS", "unset")
    head = (f"cortical bench: {robot.name}, {args.count} problems per kind, seed {args.seed}, "
            f"map M={cmap.size} ({cmap.meta.get('variant', {}).get('fit', '?')} fit, metric "
            f"{cmap.meta.get('variant', {}).get('metric', 'none')}); restarts {args.restarts} "
            f"(random postures: default_rng({restart_seed}) in the planner's joint box, the "
            f"same for the refinement and the peers; only when the first attempt fails); "
            f"time ratios against the fastest fair reference (the same restarts and success "
            f"rule); times are CPU time of one process (OMP_NUM_THREADS={threads}), {TIMED}\n")
    table = format_table(rows)
    print(head)
    print(table)
    if args.markdown is not None:
        with atomic_output(args.markdown, "w") as f:
            f.write(head + "\n" + table)
    if args.json is not None:
        with atomic_output(args.json, "w") as f:
            kinds = {k: vars(compare(rows, k)) for k in args.kinds}
            columns = {"median_s, p95_s": {"clock": CLOCK_LABEL, "budget": f"restarts "
                                           f"{args.restarts}, per problem"}}
            json.dump({"benchmark": "bench", **run, "columns": columns,
                       "command": _command(args),
                       "head": head.strip(), "count": args.count,
                       "restarts": args.restarts, "restart_seed": restart_seed,
                       "kinds": kinds, "timed": TIMED, "rows": rows, "results": [
                {k: v for k, v in vars(r).items() if k != "extra"} | r.extra | {
                    "success_1mm": r.success_1mm, "success_1cm": r.success_1cm}
                for r in results]}, f, indent=1, default=float)
    return 0
