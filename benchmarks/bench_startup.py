"""Start-up: the wall time of ``cortical plan`` next to the imports it needs.

Prints the best of ``--runs`` (default 5) fresh processes each, run in rounds of one of each
(so that a change in the machine's load hits all four alike):

* ``python -c "import cortical"``: the package alone (it imports nothing heavy);
* the imports a plan needs: the toolkit modules that a (warm) ``cortical plan`` run of the
  task leaves in ``sys.modules``, imported in the same order in one ``python -c`` (with the
  packages they import), and toppra as the timing imports it
  (``cortical.timing._import_toppra``: without matplotlib); the modules the plan imported
  beyond those (inside functions) are counted in the output;
* ``cortical plan TASK -o <tmp>.csv`` with a cold geometry cache (the cache file beside the
  map deleted before each run: meshes read, hulls and resting distances computed, the cache
  written) and with a warm one;

and the differences (plan minus each import line) in seconds and as ratios. ``--robots``
adds, per robot file, the collision geometry's set-up in this process: Pinocchio's full build
(``buildGeomFromUrdf``, every mesh read; the baseline), the toolkit's geometry without a
cache (stand-ins, hulls by trimesh) and with it (no mesh read), each in a fresh process,
best of 3. It also lists
which of the packages a plan does not need (matplotlib, meshcat, trimesh, ...) it imported
all the same (none, when start-up is right). Times are of whole processes, like ``time``:
wall (``time.perf_counter`` around the process) and CPU (its user + system time, which the
machine's other load disturbs less).

    .venv/bin/python benchmarks/bench_startup.py
    .venv/bin/python benchmarks/bench_startup.py --task tasks/panda_shelf.yaml --runs 3
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
UNNEEDED = ("matplotlib", "meshcat", "trimesh", "yourdfpy", "IPython", "tornado", "zmq", "PIL",
            "pandas", "umsgpack")  # a plan imports none of these

_LIST_MODULES = """
import json, sys
from cortical.cli.main import main
code = main(["plan", sys.argv[1], "-o", sys.argv[2]])
print(json.dumps({"code": code, "modules": list(sys.modules)}))
"""


def cortical_command() -> list[str]:
    """The ``cortical`` console script of this interpreter's environment."""
    script = Path(sys.executable).with_name("cortical")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "cortical.cli"]


def run_once(cmd: list[str], before=None) -> tuple[float, float]:
    """(wall, CPU) time [s] of one process (stdout and stderr discarded; exit status 0 or 1);
    ``before()`` runs first, outside the timing. CPU: the process's user + system time."""
    if before is not None:
        before()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode not in (0, 1):  # 1: a plan that did not reach its target
        raise subprocess.CalledProcessError(proc.returncode, cmd)
    return elapsed, usage.ru_utime + usage.ru_stime


def best_of(commands: list[tuple[list[str], object]], runs: int) -> list[tuple[float, float]]:
    """The best (wall, CPU) time of each (command, before) over ``runs`` rounds; each round
    runs every command once, in turn, so that a change in the machine's load hits all alike."""
    times = [[] for _ in commands]
    for _ in range(runs):
        for k, (cmd, before) in enumerate(commands):
            times[k].append(run_once(cmd, before))
    return [(min(w for w, _ in t), min(c for _, c in t)) for t in times]


def import_script(modules: list[str]) -> str:
    """A ``python -c`` program importing the toolkit's modules among ``modules``, in order
    (they import the third-party packages at their top), and toppra the timing's way when a
    plan imported it (inside a function)."""
    lines = [f"import {m}" for m in modules if m == "cortical" or m.startswith("cortical.")]
    if "toppra" in modules:  # (a toolkit without _import_toppra imports toppra plainly)
        lines.append("import cortical.timing\n"
                     "getattr(cortical.timing, '_import_toppra', lambda: __import__('toppra'))()")
    return "\n".join(lines)


_GEOMETRY = """
import sys, time
import pinocchio as pin
from cortical.geometry import RobotGeometry
from cortical.robot import Robot
robot = Robot.from_file(sys.argv[1])
t0 = time.perf_counter()
if sys.argv[2] == "full":
    pin.buildGeomFromUrdf(robot.full_model, str(robot.urdf_path), pin.GeometryType.COLLISION,
                          package_dirs=[str(p) for p in robot.package_dirs])
else:
    g = RobotGeometry(robot, cache=sys.argv[3] if sys.argv[2] == "cache" else None)
print(time.perf_counter() - t0)
"""


def geometry_setup(robot_files: list[str], runs: int = 3) -> None:
    """Print per robot the collision geometry's set-up [s] in a fresh process (best of
    ``runs``): Pinocchio's full build (every mesh read; the baseline),
    :class:`cortical.geometry.RobotGeometry` without a cache and with a warm one, and the
    ratio of the baseline to the cached set-up."""
    from cortical.geometry import RobotGeometry
    from cortical.robot import Robot

    def best(*args):
        return min(float(subprocess.run([sys.executable, "-c", _GEOMETRY, *args], cwd=ROOT,
                                        check=True, capture_output=True,
                                        text=True).stdout.split()[-1]) for _ in range(runs))

    print(f"\ncollision geometry set-up, a fresh process each, best of {runs} [s]")
    print(f"  {'robot':<12} {'meshes':>6} {'Pinocchio full':>15} {'no cache':>9} "
          f"{'cached':>8} {'full / cached':>14}")
    with tempfile.TemporaryDirectory() as tmp:
        for name in robot_files:
            path = str(ROOT / name if not Path(name).is_absolute() else name)
            robot = Robot.from_file(path)
            cache = Path(tmp) / f"{robot.name}.geometry.npz"
            meshes = len(RobotGeometry(robot, cache=cache).hulls)  # the cache written
            full, bare, cached = (best(path, "full"), best(path, "none"),
                                  best(path, "cache", str(cache)))
            print(f"  {Path(name).stem:<12} {meshes:>6} {full:15.3f} {bare:9.3f} "
                  f"{cached:8.3f} {full / cached:13.1f}x", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", type=Path, default=Path("tasks/panda_reach.yaml"))
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--robots", nargs="*", metavar="ROBOT.yaml",
                        help="also time the collision geometry's set-up of these robot files")
    parser.add_argument("--only-robots", action="store_true",
                        help="only the geometry set-up (no processes)")
    args = parser.parse_args(argv)
    if args.only_robots:
        geometry_setup(args.robots or [])
        return 0

    from cortical.task import load_task

    try:
        from cortical.geometry import geometry_cache_file
    except ImportError:  # a toolkit from before the cache: nothing to delete
        def geometry_cache_file(map_file):
            return Path(map_file).with_name(f"{Path(map_file).stem}.geometry.npz")

    task = load_task(ROOT / args.task if not args.task.is_absolute() else args.task)
    if task.map_file is None or not task.map_file.is_file():
        print(f"{args.task}: map {task.map_file} missing; make it with 'cortical train "
              f"{task.robot_file} -o {task.map_file}'", file=sys.stderr)
        return 2
    cache = geometry_cache_file(task.map_file)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan.csv"
        plan = [*cortical_command(), "plan", str(args.task), "-o", str(out)]
        run_once(plan)  # the cache written, as before a warm run
        listed = subprocess.run([sys.executable, "-c", _LIST_MODULES, str(args.task), str(out)],
                                cwd=ROOT, check=True, capture_output=True, text=True)
        modules = json.loads(listed.stdout.strip().splitlines()[-1])["modules"]
        unneeded = sorted({h for h in UNNEEDED for m in modules
                           if m == h or m.startswith(h + ".")})
        script = import_script(modules)
        probe = subprocess.run([sys.executable, "-c", script + "\nimport json, sys\n"
                                "print(json.dumps(list(sys.modules)))"], cwd=ROOT, check=True,
                               capture_output=True, text=True)
        beyond = sorted(set(modules) - set(json.loads(probe.stdout.strip().splitlines()[-1])))

        def drop_cache():
            cache.unlink(missing_ok=True)

        names = ["python -c 'import cortical'",
                 f"the imports a plan needs ({len(modules)} modules)",
                 "cortical plan, cold geometry cache", "cortical plan, warm geometry cache"]
        times = best_of([([sys.executable, "-c", "import cortical"], None),
                         ([sys.executable, "-c", script], None), (plan, drop_cache),
                         (plan, None)], args.runs)
    (bare, bare_cpu), (needed, needed_cpu), (cold, cold_cpu), (warm, warm_cpu) = times
    print(f"{args.task}, best of {args.runs} processes each "
          f"(PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r})")
    print(f"  {'':<48} {'wall s':>8} {'CPU s':>8}")
    for name, (w, c) in zip(names, times, strict=True):
        print(f"  {name:<48} {w:8.3f} {c:8.3f}")
    for label, base, base_cpu in (("import cortical", bare, bare_cpu),
                                  ("the imports a plan needs", needed, needed_cpu)):
        for what, t, t_cpu in (("cold", cold, cold_cpu), ("warm", warm, warm_cpu)):
            print(f"  plan ({what}) - {label:<31} {t - base:+8.3f} {t_cpu - base_cpu:+8.3f}"
                  f"   ratio {t / base:5.2f}x wall")
    print(f"  of {', '.join(UNNEEDED)} a plan imports: {', '.join(unneeded) or 'none'}")
    tops = sorted({m.split(".")[0] for m in beyond})
    print(f"  modules a plan imports beyond the import line: {len(beyond)} "
          f"({', '.join(tops[:12])}{', ...' if len(tops) > 12 else ''})")
    print(f"  cache file: {cache} ({cache.stat().st_size / 1024:.0f} KiB)"
          if cache.is_file() else f"  cache file: {cache} (not written)")
    if args.robots:
        geometry_setup(args.robots)
    return 0


if __name__ == "__main__":
    sys.exit(main())
