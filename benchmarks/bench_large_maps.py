"""Large Panda maps: step cost against M, training time, accuracy variants, regional maps.

Every time is next to exact Pinocchio measured in the same process (ratios), best of a few
repeats, on one core. Writes docs/img/bench_step_time.png and
docs/img/bench_error_vs_elements.png (and a JSON of the numbers with --json).

    OMP_NUM_THREADS=1 python benchmarks/bench_large_maps.py            # everything (~20 min)
    OMP_NUM_THREADS=1 python benchmarks/bench_large_maps.py --part steps
    OMP_NUM_THREADS=1 python benchmarks/bench_large_maps.py --part accuracy --sizes 5000 20000
    python benchmarks/bench_large_maps.py --plot-from a.json b.json   # merge two runs' plots

Parts:
  steps     per-step cost for M = 1k ... 100k (maps with the 'pose' metric, Taylor values),
            the plain numpy step, Pinocchio FK and FK + Jacobian; memory of the 100k map.
  train     training time and held-out accuracy of 20k and 50k maps (recommended variant).
  accuracy  median hand error over the whole joint range against M for each variant.
  region    regional maps: a joint box around 'ready', the postures that put the hand in a
            workspace box.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from cortical.accuracy import evaluate  # noqa: E402
from cortical.bench import (  # noqa: E402
    exact_cost,
    plain_cost,
    plot_error_vs_elements,
    plot_step_time,
    smooth_path,
    step_cost,
)
from cortical.files import atomic_output  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.training import train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"

# name -> training options (keyword arguments of cortical.training.train)
VARIANTS = {
    "faithful (eq. 2 + Taylor)": {},
    "no last joint (metric=position)": {"metric": "position"},
    "+ least squares, variance on held-out": {"metric": "position", "fit": "lstsq",
                                              "select_variance": True},
    "+ error-driven placement (refine=0.3)": {"metric": "position", "fit": "lstsq",
                                              "select_variance": True, "refine": 0.3},
    "pose metric, lstsq, held-out, refine=0.3": {"metric": "pose", "fit": "lstsq",
                                                 "select_variance": True, "refine": 0.3},
}
RECOMMENDED = "pose metric, lstsq, held-out, refine=0.3"


def settings(robot, M, **extra):
    upd = {"elements": M, "postures": max(200_000, 4 * M), "epochs": 2, "batch": 4096,
           "neighbours": 32, "order": 1, "init": "postures"}
    upd.update(extra)
    return robot.map_settings.model_copy(update=upd)


def part_steps(robot, sizes, out):
    path = smooth_path(robot, 2000, seed=3)
    exact = exact_cost(robot, path)
    rows = []
    print(f"\nstep cost along a 2000-step smooth path (25-step chunks, best of 9), one core; "
          f"Pinocchio in the "
          f"same process: FK {exact['fk'] * 1e6:.1f} us, FK + Jacobian "
          f"{exact['fk_jac'] * 1e6:.1f} us, observe_jacobian "
          f"{exact['observe_jacobian'] * 1e6:.1f} us")
    print(f"{'M':>8} {'step us':>8} {'plain us':>9} {'requery':>8} {'step/FK+J':>10} "
          f"{'step/FK':>8} {'MB':>7}")
    for M in sizes:
        cmap = train(robot, settings(robot, M, epochs=1, postures=max(20_000, 2 * M)),
                     metric="pose")
        st = step_cost(cmap, path)
        plain = plain_cost(cmap, path[:500])
        mb = sum(cmap.nbytes().values()) / 2**20
        row = {"M": M, "step": st["seconds"], "plain": plain, "requery": st["requery_fraction"],
               "fk": exact["fk"], "fk_jac": exact["fk_jac"], "MB": mb, "bytes": cmap.nbytes()}
        rows.append(row)
        print(f"{M:>8} {st['seconds'] * 1e6:8.1f} {plain * 1e6:9.1f} "
              f"{st['requery_fraction']:8.3f} {st['seconds'] / exact['fk_jac']:10.2f} "
              f"{st['seconds'] / exact['fk']:8.2f} {mb:7.1f}", flush=True)
    print("memory of the largest map by array [MB]: " + ", ".join(
        f"{k} {v / 2**20:.1f}" for k, v in rows[-1]["bytes"].items()))
    plot_step_time(rows, IMG / "bench_step_time.png")
    print(f"wrote {IMG / 'bench_step_time.png'}")
    out["steps"] = {"rows": rows, "exact": exact}


def part_train(robot, sizes, out):
    rows = []
    print(f"\ntraining ({RECOMMENDED}), one core:")
    for M in sizes:
        t0 = time.perf_counter()
        cmap = train(robot, settings(robot, M), **VARIANTS[RECOMMENDED])
        sec = time.perf_counter() - t0
        ev = evaluate(cmap, robot, 3000, seed=11)
        row = {"M": M, "seconds": sec, "eq2_seconds": cmap.meta["eq2_seconds"],
               "median": ev["median"], "p95": ev["p95"],
               "orientation_median": ev.get("orientation_median"), "variance": cmap.variance}
        rows.append(row)
        print(f"  M={M}: {sec:.1f} s (eq. 2: {cmap.meta['eq2_seconds']:.1f} s), median "
              f"{ev['median'] * 1e3:.1f} mm, p95 {ev['p95'] * 1e3:.1f} mm, rotation residual "
              f"{ev.get('orientation_median', float('nan')):.3f}, sigma^2 {cmap.variance:.4g}",
              flush=True)
    out["train"] = rows


def part_accuracy(robot, sizes, out, variants):
    res = {}
    print("\nmedian hand error over the whole joint range (3000 held-out postures):")
    for name in variants:
        opts = VARIANTS[name]
        res[name] = []
        for M in sizes:
            t0 = time.perf_counter()
            cmap = train(robot, settings(robot, M), **opts)
            sec = time.perf_counter() - t0
            ev = evaluate(cmap, robot, 3000, seed=11)
            res[name].append((M, ev["median"]))
            print(f"  {name:<44} M={M:>6}: median {ev['median'] * 1e3:6.1f} mm, p95 "
                  f"{ev['p95'] * 1e3:6.1f} mm, rotation {ev.get('orientation_median', 0):.3f}, "
                  f"sigma^2 {cmap.variance:.4g}, {sec:.0f} s", flush=True)
    plot_error_vs_elements(res, IMG / "bench_error_vs_elements.png")
    print(f"wrote {IMG / 'bench_error_vs_elements.png'}")
    out["accuracy"] = res


def part_region(robot, out, M=20_000):
    ready = robot.postures["ready"]
    x0 = robot.hand_position(ready)
    lsq = {"fit": "lstsq", "select_variance": True}
    cases = {
        "joint box ready +- 0.3 rad (pose metric)": {"lower": ready - 0.3,
                                                     "upper": ready + 0.3, "metric": "pose"},
        "joint box ready +- 0.5 rad (pose metric)": {"lower": ready - 0.5,
                                                     "upper": ready + 0.5, "metric": "pose"},
        "hand in a 20 cm cube at ready, joints ready +- 0.5 rad (position metric, refine)": {
            "lower": ready - 0.5, "upper": ready + 0.5, "metric": "position", "refine": 0.3,
            "workspace": [(x0 - 0.1).tolist(), (x0 + 0.1).tolist()]},
    }
    rows = []
    print(f"\nregional maps, M = {M}, lstsq fit, variance on held-out:")
    for name, region in cases.items():
        t0 = time.perf_counter()
        cmap = train(robot, settings(robot, M, postures=10 * M), **lsq, **region)
        sec = time.perf_counter() - t0
        ev = evaluate(cmap, robot, 2000, seed=11)
        rows.append({"region": name, "M": M, "seconds": sec, "median": ev["median"],
                     "p95": ev["p95"], "orientation_median": ev.get("orientation_median")})
        print(f"  {name:<80}: median {ev['median'] * 1e3:.3f} mm, p95 {ev['p95'] * 1e3:.3f} mm,"
              f" rotation {ev.get('orientation_median', 0):.4f}, {sec:.0f} s", flush=True)
    out["region"] = rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--part", choices=("steps", "train", "accuracy", "region", "all"),
                   default="all")
    p.add_argument("--sizes", type=int, nargs="+")
    p.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    p.add_argument("--json", type=Path, help="write the numbers here")
    p.add_argument("--plot-from", type=Path, nargs="+", metavar="JSON",
                   help="only redraw the accuracy plot from the 'accuracy' of these JSON files")
    args = p.parse_args(argv)
    if args.plot_from:
        merged = {}
        for f in args.plot_from:
            merged.update(json.loads(f.read_text()).get("accuracy", {}))
        merged = {k: merged[k] for k in VARIANTS if k in merged}
        print(f"wrote {plot_error_vs_elements(merged, IMG / 'bench_error_vs_elements.png')}")
        return 0
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    out = {}
    if args.part in ("steps", "all"):
        part_steps(robot, args.sizes or [1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000], out)
    if args.part in ("train", "all"):
        part_train(robot, args.sizes or [20_000, 50_000], out)
    if args.part in ("accuracy", "all"):
        part_accuracy(robot, args.sizes or [5000, 10_000, 20_000, 50_000], out, args.variants)
    if args.part in ("region", "all"):
        part_region(robot, out)
    if args.json:
        with atomic_output(args.json, "w") as f:
            json.dump(out, f, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
