"""Speed of the timing (issue 24 part 5): the compiled TOPP-RA against the ``toppra`` package.

In one process, on Panda paths like the planner's (a few hundred postures, ``robots/panda.yaml``
limits), :func:`cortical.timing.parameterize` at 1 kHz with ``solver="compiled"`` (the
default: :mod:`cortical.topp`) and ``solver="toppra"`` (the reference, what the toolkit ran
before). Per path: milliseconds per plan (the best of ``--repeats`` runs each, the two
solvers one after the other: the least disturbed by other processes), the ratio,
the durations side by side, the duration without the jerk bound (what the bound costs), the
passes of the compiled solver and the peak ratios to the limits (finite differences of the
positions) of both.

Paths (``--count`` of each kind, seeded):

* **reach**: a min-jerk reach from ``ready`` through a random via posture, then the descent's
  settling (100 postures closing in on the goal geometrically);
* **wander**: every joint a sum of three random sines (7 joints moving at once, turns);
* **limit**: a reach whose one joint ramps to its position limit and stays there (the pieces
  next to it take the shape-preserving slopes: the path is C1 there, with kinks);
* **corner**: down to a waypoint and away from it, the waypoint kept (a sharp corner);
* **still**: a reach with two joints that never move.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_timing_speed.py             # ~10 s
    .venv/bin/python benchmarks/bench_timing_speed.py --count 3 --repeats 3
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cortical.files import atomic_output  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.timing import Limits, TimingSettings, kinematic_report, parameterize  # noqa: E402
from cortical.trajectory import Trajectory  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KINDS = ("velocity", "acceleration", "jerk")
PATHS = ("reach", "wander", "limit", "corner", "still")


def _min_jerk(tau):
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def _reach(robot, rng, steps=300, settle=100):
    lo, hi = robot.limits_lower, robot.limits_upper
    q0 = robot.posture("ready")
    goal = q0 + 0.7 * (rng.uniform(lo + 0.3, hi - 0.3) - q0)
    via = 0.5 * (q0 + goal) + rng.normal(0.0, 0.2, len(q0))
    m = _min_jerk(np.linspace(0.0, 1.0, steps))[:, None]
    q = (1 - m) ** 2 * q0 + 2 * m * (1 - m) * via + m**2 * goal
    tail = goal + (q[-1] - goal) * 0.9 ** np.arange(1, settle + 1)[:, None] + rng.normal(
        0.0, 1e-5, (settle, len(q0)))
    return np.clip(np.vstack([q, tail]), lo, hi), ()


def _wander(robot, rng, steps=400):
    lo, hi = robot.limits_lower, robot.limits_upper
    q0 = robot.posture("ready")
    t = np.linspace(0.0, 1.0, steps)[:, None, None]
    amp = rng.uniform(0.05, 0.3, (1, 3, len(q0)))
    freq = rng.uniform(0.3, 2.0, (1, 3, len(q0)))
    phase = rng.uniform(0, 2 * np.pi, (1, 3, len(q0)))
    q = q0 + np.sum(amp * (np.sin(2 * np.pi * freq * t + phase) - np.sin(phase)), axis=1)
    return np.clip(q, lo, hi), ()


def _limit(robot, rng, steps=301):
    lo, hi = robot.limits_lower, robot.limits_upper
    q0 = robot.posture("ready")
    goal = q0 + 0.6 * (rng.uniform(lo + 0.3, hi - 0.3) - q0)
    tau = np.linspace(0.0, 1.0, steps)
    q = q0 + (goal - q0) * _min_jerk(tau)[:, None]
    j = int(rng.integers(len(q0)))
    upper = bool(rng.integers(2))
    target = (hi[j] + 0.4) if upper else (lo[j] - 0.4)
    q[:, j] = q0[j] + (target - q0[j]) * _min_jerk(tau)
    return np.clip(q, lo, hi), ()


def _corner(robot, rng, steps=200):
    q0 = robot.posture("ready")
    corner = q0 + rng.uniform(-0.4, 0.4, len(q0))
    away = q0 + rng.uniform(-0.4, 0.4, len(q0))
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    q = np.vstack([q0 + s * (corner - q0), corner + s[1:] * (away - corner)])
    return np.clip(q, robot.limits_lower, robot.limits_upper), (steps,)


def _still(robot, rng):
    q, keep = _reach(robot, rng)
    for j in rng.choice(q.shape[1], 2, replace=False):
        q[:, j] = q[0, j]
    return q, keep


MAKERS = {"reach": _reach, "wander": _wander, "limit": _limit, "corner": _corner,
          "still": _still}


def make_paths(robot, count: int, seed: int) -> list[tuple[str, np.ndarray, tuple]]:
    """``count`` seeded paths of each kind: (kind, postures (P, 7), indices to keep)."""
    rng = np.random.default_rng(seed)
    return [(kind, *MAKERS[kind](robot, rng)) for kind in PATHS for _ in range(count)]


def best_ms(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best


def run_path(robot, limits, kind, q, keep, repeats: int) -> dict:
    row = {"kind": kind, "postures": len(q)}
    for solver in ("compiled", "toppra"):
        ts = TimingSettings(solver=solver)
        timed = parameterize(q, limits, ts, keep=keep)
        row[f"{solver}_ms"] = best_ms(lambda ts=ts: parameterize(q, limits, ts, keep=keep),
                                      repeats)
        rep = kinematic_report(Trajectory(timed.times, timed.positions, robot.joint_names),
                               limits)
        row[f"{solver}_duration"] = timed.duration
        row[f"{solver}_ok"] = rep.ok
        row[f"{solver}_peaks"] = {k: rep.max_ratio(k) for k in KINDS}
        row[f"{solver}_passes" if solver == "compiled" else "toppra_slowdown"] = (
            timed.passes if solver == "compiled" else timed.slowdown)
        plain = parameterize(q, limits, TimingSettings(solver=solver, jerk=False), keep=keep)
        row[f"{solver}_duration_no_jerk"] = plain.duration
    row["ratio"] = row["toppra_ms"] / row["compiled_ms"]
    return row


def summary(rows: list[dict]) -> str:
    head = ("| paths | compiled [ms/plan] | toppra [ms/plan] | speed-up | duration compiled "
            "[s] | duration toppra [s] | compiled / toppra | jerk bound costs | compiled "
            "passes (mean) | within limits (compiled, toppra) |\n"
            "|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    groups = [(k, [r for r in rows if r["kind"] == k]) for k in PATHS] + [("all", rows)]
    for name, rs in groups:
        if not rs:
            continue
        med = lambda key, rs=rs: float(np.median([r[key] for r in rs]))  # noqa: E731
        dur = [r["compiled_duration"] / r["toppra_duration"] for r in rs]
        jerk = [r["compiled_duration"] / r["compiled_duration_no_jerk"] - 1 for r in rs]
        ok = (sum(r["compiled_ok"] for r in rs), sum(r["toppra_ok"] for r in rs))
        cells = [f"{name} ({len(rs)})", f"{med('compiled_ms'):.2f}", f"{med('toppra_ms'):.1f}",
                 f"{med('ratio'):.1f}x", f"{med('compiled_duration'):.3f}",
                 f"{med('toppra_duration'):.3f}",
                 f"{np.median(dur):.4f} [{min(dur):.4f}, {max(dur):.4f}]",
                 f"{100 * np.median(jerk):.2f} % (max {100 * max(jerk):.2f} %)",
                 f"{np.mean([r['compiled_passes'] for r in rs]):.2f}",
                 f"{ok[0]}/{len(rs)}, {ok[1]}/{len(rs)}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10, help="paths of each kind")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" /
                    "timing_speed.json")
    args = ap.parse_args(argv)
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    limits = Limits.of(robot)
    paths = make_paths(robot, args.count, args.seed)
    t0 = time.perf_counter()
    parameterize(paths[0][1], limits)  # the kernels load from numba's cache (or compile)
    first_call = time.perf_counter() - t0
    parameterize(paths[0][1], limits, TimingSettings(solver="toppra"))
    rows = []
    for kind, q, keep in paths:
        rows.append(run_path(robot, limits, kind, q, keep, args.repeats))
        r = rows[-1]
        print(f"{kind:>7}: compiled {r['compiled_ms']:6.2f} ms, toppra {r['toppra_ms']:6.1f} "
              f"ms ({r['ratio']:5.1f}x); duration {r['compiled_duration']:.3f} s vs "
              f"{r['toppra_duration']:.3f} s, without the jerk bound "
              f"{r['compiled_duration_no_jerk']:.3f} s; passes {r['compiled_passes']}",
              flush=True)
    text = summary(rows)
    print(f"first call (kernels loaded or compiled): {first_call:.2f} s")
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(args.out, "w") as f:
        json.dump({"seed": args.seed, "count": args.count, "repeats": args.repeats,
                   "rate": 1000.0, "robot": "robots/panda.yaml", "first_call_s": first_call,
                   "rows": rows, "table": text}, f, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
