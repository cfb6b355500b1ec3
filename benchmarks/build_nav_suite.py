"""Build the navigation suite: seeded hard obstacle scenes kept only when they discriminate.

For each robot and family (``nav_scenes.FAMILIES``) candidates are drawn with the seeds
``seed + 1000 * family index + i`` (i = 0, 1, ...) until ``--per-family`` are kept (or
``--max-candidates`` were tried). A candidate is kept when

1. it is a valid scene (``nav_scenes.make_scene``: collision-free IK goal, free start posture
   away from the target, the straight joint motion start -> goal collides);
2. today's straight descent fails on it: the toolkit planner with ``virtual_target: straight``
   and the shipped scenes' obstacle field (``fields: {obstacles: {weight: 0.3, margin: 0.05,
   evaluate: exact}}``), run as a task file (``load_task`` + ``plan_task``), does NOT end
   within 1 cm of the target with a clean dense check;
3. OMPL RRTConnect with an IK goal (``ompl_peer.plan_rrtconnect``, seeded with the scene seed)
   finds a path that passes the dense check (``ompl_peer.evaluate``) within ``--ompl-time``
   (10 s: a feasibility certificate; narrow passages such as the windows often need more
   than the 5 s the bench gives OMPL).

Kept scenes are written as task files ``benchmarks/scenes/<robot>/NNN_<family>.yaml`` (robot,
map, start, target, duration, dt, obstacles; a comment header names the family and the seed);
earlier ``NNN_*.yaml`` files of that robot are removed first. Every candidate's outcome is
cached in ``out/nav_suite/<robot>.jsonl``, keyed by family, seed and a hash of the
generator's and the peer's code (docstrings and comments left out) and these settings; the
straight descent's result also by a hash of the toolkit's code. A second run only evaluates
what is new: after a change of the toolkit only the straight descents run again, OMPL only
on candidates it has not seen (``--fresh`` ignores the cache). Two worker processes by
default (``--jobs``).

    python benchmarks/build_nav_suite.py                        # panda 9, ur5 2, xarm7 2 / family
    python benchmarks/build_nav_suite.py --robot ur5 --per-family 3
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import ast  # noqa: E402
import collections  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import multiprocessing  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import nav_scenes  # noqa: E402
import yaml  # noqa: E402
from ompl_peer import evaluate, path_trajectory, plan_rrtconnect  # noqa: E402

ROOT = HERE.parent
SCENES = HERE / "scenes"
CACHE = ROOT / "out" / "nav_suite"
STRAIGHT = {"virtual_target": "straight",
            "fields": {"obstacles": {"weight": 0.3, "margin": 0.05, "evaluate": "exact"}}}
PER_FAMILY = {"panda": 9, "ur5": 2, "xarm7": 2}  # 63, 14, 14 scenes
OMPL_TIME = 10.0  # the feasibility certificate's budget [s] (the bench gives OMPL 5 s)

_worker: dict = {}


def _loaded(name: str):
    """(robot, map) of a robot, loaded once per worker process."""
    if name not in _worker:
        from cortical.map import CorticalMap
        from cortical.robot import Robot

        profile = nav_scenes.PROFILES[name]
        robot = Robot.from_file(profile.robot_file)
        _worker[name] = (robot, CorticalMap.load(profile.map_file, robot=robot))
    return _worker[name]


def straight_descent(task: dict, robot, cmap) -> dict:
    """Plan ``task`` (a scene's task dict) with the straight virtual target and the shipped
    obstacle field, through a temporary task file; the :func:`ompl_peer.evaluate` dict plus
    plan_seconds [s]."""
    from cortical.assemble import plan_task
    from cortical.scene import Scene
    from cortical.task import load_task

    profile = nav_scenes.PROFILES[robot.name]
    doc = {**task, "robot": str(profile.robot_file), "map": str(profile.map_file), **STRAIGHT}
    with tempfile.TemporaryDirectory(prefix="nav_suite_") as tmp:
        path = Path(tmp) / "task.yaml"
        path.write_text(yaml.safe_dump(doc, sort_keys=False))
        t = load_task(path)
        result = plan_task(t, robot=robot, cmap=cmap)
    ev = evaluate(robot, robot.collision_geometry, Scene(t.obstacles), result.trajectory,
                  t.targets[-1].position)
    ev["plan_seconds"] = float(result.summary.get("plan_seconds", float("nan")))
    return ev


def evaluate_candidate(job: tuple) -> dict:
    """One candidate: the scene tests, the straight descent and OMPL.

    Args:
        job: (robot name, family, seed, OMPL time limit [s], toolkit key, earlier record or
            None). The earlier record's straight descent is reused when its ``toolkit`` key
            is the current one, its OMPL result always (both are keyed by the generator).
    Returns:
        a JSON-ready record with ``kept`` and ``reason``.
    """
    import numpy as np

    from cortical.scene import Scene, parse_obstacles

    name, family, seed, ompl_time, toolkit, old = job
    old = old or {}
    robot, cmap = _loaded(name)
    t0 = time.perf_counter()
    cand = nav_scenes.make_scene(robot, family, seed)
    rec = {"robot": name, "family": family, "seed": seed, "kept": False,
           "reason": cand.reason, "info": cand.info, "task": cand.task, "toolkit": toolkit}
    if cand.reason is None:
        st = old.get("straight") if old.get("toolkit") == toolkit else None
        st = st or straight_descent(cand.task, robot, cmap)
        rec["straight"] = st
        if st["success"]:
            rec["reason"] = "straight_descent_succeeds"
        else:
            ompl = old.get("ompl")
            if ompl is None:
                scene = Scene(parse_obstacles(cand.task["obstacles"]))
                target = np.asarray(cand.task["target"]["position"])
                r = plan_rrtconnect(robot, robot.collision_geometry, scene,
                                    np.asarray(cand.task["start"]), target,
                                    time_limit=ompl_time, seed=seed)
                traj = None if r.postures is None else path_trajectory(r.postures,
                                                                       robot.joint_names)
                ev = evaluate(robot, robot.collision_geometry, scene, traj, target)
                ompl = {**ev, "status": r.status, "ik_seconds": r.ik_seconds,
                        "plan_seconds": r.plan_seconds, "seconds": r.total_seconds}
            rec["ompl"] = ompl
            if not ompl["success"]:
                rec["reason"] = ("ompl_" + ompl["status"] if ompl["status"] != "exact" else
                                 "ompl_dense_check" if not ompl["clear"] else
                                 "ompl_not_reached")
            else:
                rec["kept"] = True
    rec["seconds"] = time.perf_counter() - t0
    return rec


def code_hash(path: Path) -> str:
    """SHA-256 of a Python file's syntax tree without docstrings (comments and docstrings
    do not change a result, so editing them keeps the cache)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return hashlib.sha256(ast.dump(tree).encode()).hexdigest()


def settings_key(args) -> str:
    """Hash of what decides a candidate's scene and OMPL outcome: the generator and the
    peer's code, the straight-descent and OMPL settings."""
    h = hashlib.sha256()
    for f in ("nav_scenes.py", "ompl_peer.py"):
        h.update(code_hash(HERE / f).encode())
    h.update(json.dumps([STRAIGHT, args.ompl_time]).encode())
    return h.hexdigest()[:16]


def toolkit_key() -> str:
    """Hash of the toolkit's source (the package imported as ``cortical``): the straight
    descents run again when it changes."""
    import cortical

    h = hashlib.sha256()
    for f in sorted(Path(cortical.__file__).parent.glob("*.py")):
        h.update(f.name.encode())
        h.update(code_hash(f).encode())
    return h.hexdigest()[:16]


def _read_cache(path: Path, key: str) -> dict:
    """The latest record per (family, seed) made with settings ``key``."""
    out = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if rec.get("key") == key:
                out[(rec["family"], rec["seed"])] = rec
    return out


def build_robot(name: str, per_family: int, args, pool) -> dict:
    """Run the candidates of one robot; write its kept scenes; return the counts."""
    families = list(nav_scenes.FAMILIES) if args.families is None else args.families
    key = settings_key(args)
    tkey = toolkit_key()
    cache_file = CACHE / f"{name}.jsonl"
    cache = {} if args.fresh else _read_cache(cache_file, key)
    CACHE.mkdir(parents=True, exist_ok=True)
    kept: dict[str, list] = {f: [] for f in families}
    tried = collections.Counter()
    reasons: dict[str, collections.Counter] = {f: collections.Counter() for f in families}
    nxt = {f: 0 for f in families}
    done = {f: False for f in families}
    t0 = time.perf_counter()
    with cache_file.open("a") as log:
        while not all(done.values()):
            # the next batch: per open family as many seeds as kept scenes are missing
            jobs = []
            for f in families:
                if done[f]:
                    continue
                need = per_family - len(kept[f])
                for _ in range(max(1, min(need, args.jobs))):
                    if nxt[f] >= args.max_candidates:
                        break
                    fi = list(nav_scenes.FAMILIES).index(f)
                    jobs.append((name, f, args.seed + 1000 * fi + nxt[f]))
                    nxt[f] += 1
            if not jobs:
                break
            todo = [j for j in jobs if cache.get((j[1], j[2]), {}).get("toolkit") != tkey]
            runs = pool.map(evaluate_candidate,
                            [(*j, args.ompl_time, tkey, cache.get((j[1], j[2])))
                             for j in todo], chunksize=1) if todo else []
            fresh = dict(zip(todo, runs, strict=True))
            for job in jobs:  # in seed order: the result does not depend on --jobs
                f = job[1]
                if job in fresh:
                    rec = {**fresh[job], "key": key}
                    log.write(json.dumps(rec, default=float) + "\n")
                    log.flush()
                    cache[(f, job[2])] = rec
                    src = ""
                else:
                    rec = cache[(f, job[2])]
                    src = " (cached)"
                if done[f]:
                    continue
                tried[f] += 1
                if rec["kept"]:
                    kept[f].append(rec)
                    what = (f"kept: straight descent {_why(rec['straight'])}; OMPL "
                            f"{rec['ompl']['seconds']:.2f} s")
                else:
                    reasons[f][rec["reason"]] += 1
                    what = f"rejected: {rec['reason']}"
                print(f"  {name:6s} {f:9s} seed {job[2]:6d} {rec['seconds']:5.1f} s  {what}{src}"
                      f"   [{sum(len(v) for v in kept.values())} kept, "
                      f"{time.perf_counter() - t0:.0f} s]", flush=True)
                if len(kept[f]) >= per_family or tried[f] >= args.max_candidates:
                    done[f] = True
    if args.families is None:
        write_scenes(name, kept, families)
    else:
        print(f"{name}: not writing task files (--families builds a part of the suite)")
    return {"tried": dict(tried), "kept": {f: len(v) for f, v in kept.items()},
            "reasons": {f: dict(c) for f, c in reasons.items()},
            "ompl_seconds": [r["ompl"]["seconds"] for v in kept.values() for r in v]}


def _why(st: dict) -> str:
    if not st["clear"]:
        c = st["collision"]
        return f"collides ({c[1]} - {c[2]})" if c else "collides"
    if not st["reached"]:
        return f"misses by {1000 * st['final_error']:.0f} mm"
    return "fails"


def write_scenes(name: str, kept: dict, families) -> None:
    """Replace benchmarks/scenes/<name>/NNN_*.yaml by the kept scenes, grouped by family."""
    folder = SCENES / name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("[0-9][0-9][0-9]_*.yaml"):
        old.unlink()
    i = 0
    for f in families:
        for rec in sorted(kept[f], key=lambda r: r["seed"]):
            st, o = rec["straight"], rec["ompl"]
            header = [
                f"navigation suite: {name}, family '{f}', seed {rec['seed']} "
                "(benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)",
                f"start hand {100 * rec['info']['distance']:.0f} cm from the target; the "
                f"straight joint motion to an IK goal collides "
                f"({' - '.join(rec['info']['straight_collision'])})",
                f"straight descent (obstacle field 0.3 / 5 cm, exact): {_why(st)}; "
                f"OMPL RRTConnect + IK goal: clear, {o['seconds']:.2f} s",
            ]
            text = nav_scenes.task_yaml(rec["task"], header)
            (folder / f"{i:03d}_{f}.yaml").write_text(text)
            i += 1
    print(f"wrote {i} task files to {folder.relative_to(ROOT)}/")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", action="append", choices=list(nav_scenes.PROFILES),
                   help="robot (repeatable; default: panda, ur5, xarm7)")
    p.add_argument("--per-family", type=int, default=None,
                   help="kept scenes per family (default: panda 9, ur5 2, xarm7 2)")
    p.add_argument("--families", type=lambda s: s.split(","), default=None,
                   help="comma-separated families (default: all; with a subset no task file "
                   "is written: for tuning a family)")
    p.add_argument("--max-candidates", type=int, default=80, help="per family and robot")
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument("--jobs", type=int, default=2, help="worker processes")
    p.add_argument("--ompl-time", type=float, default=OMPL_TIME,
                   help="RRTConnect time limit of the feasibility test [s]")
    p.add_argument("--fresh", action="store_true", help="ignore the candidate cache")
    args = p.parse_args(argv)
    robots = args.robot or ["panda", "ur5", "xarm7"]
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("fork")
    summary = {}
    with ctx.Pool(args.jobs) as pool:
        for name in robots:
            n = args.per_family or PER_FAMILY[name]
            print(f"{name}: {n} scenes per family", flush=True)
            summary[name] = build_robot(name, n, args, pool)
    print()
    for name, s in summary.items():
        print(f"{name}: candidates / kept per family, and why the others were rejected")
        for f in s["tried"]:
            why = ", ".join(f"{k} {v}" for k, v in sorted(s["reasons"][f].items()))
            print(f"  {f:9s} {s['tried'][f]:3d} / {s['kept'][f]:2d}   {why}")
        t = sorted(s["ompl_seconds"])
        total = sum(s["kept"].values())
        med = t[len(t) // 2] if t else float("nan")
        print(f"  total     {sum(s['tried'].values()):3d} / {total:2d}   OMPL on the kept: "
              f"median {med:.2f} s, max {max(t, default=float('nan')):.2f} s")
    print(f"build time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
