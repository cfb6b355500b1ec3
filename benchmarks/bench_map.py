"""Map training and forward queries next to exact Pinocchio forward kinematics (one run).

(1) Training rules side by side, same postures and seed: eq. 2 one posture at a time (the
paper's), mini-batches over all elements, mini-batches with k-nearest updates; training time
and held-out accuracy (planar2 with the paper's settings, planar3, a small Panda map).
(2) Forward-query time per posture of the map (batched, and K = 1 with its Jacobian) as a
ratio to Pinocchio's forward kinematics (and with Jacobians) measured in the same process.
(3) The Panda robot file's map (M = 20,000): training time and its honest accuracy over the
whole joint range, and over a narrow box around 'ready'.

    OMP_NUM_THREADS=1 python benchmarks/bench_map.py            # ~6 min
    OMP_NUM_THREADS=1 python benchmarks/bench_map.py --quick    # skips (3)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cortical.accuracy import evaluate  # noqa: E402
from cortical.bench import exact_cost, smooth_path, step_cost  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.training import train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# the paper's rule and values: no per-joint weights, running averages (or the body's values at
# the prototypes for first-order maps), the final training variance, no error-driven placement
FAITHFUL = {"metric": "none", "fit": None, "select_variance": False, "refine": 0.0}


def rules(robot, base):
    yield "eq. 2, one posture at a time", base.model_copy(update={"batch": 1,
                                                                  "neighbours": None})
    yield "mini-batch 64, all elements", base.model_copy(update={"batch": 64,
                                                                 "neighbours": None})
    yield "mini-batch 64, k = 16 nearest", base.model_copy(update={"batch": 64,
                                                                   "neighbours": 16})


def part_rules():
    print("(1) training rules side by side (held-out median hand error, 2000 postures)")
    print("the same maps evaluated with the full softmax (eq. 1) and with k = 16 nearest")
    print(f"{'robot':<9}{'rule':<34}{'M':>6}{'train s':>9}{'full mm':>9}{'k=16 mm':>9}"
          f"{'% reach':>9}")
    cases = [("planar2", {}), ("planar3", {"elements": 300, "postures": 6000, "epochs": 5}),
             ("panda", {"elements": 1000, "postures": 10000, "epochs": 2, "order": 1,
                        "init": "postures"})]
    for name, upd in cases:
        robot = Robot.from_file(ROOT / "robots" / f"{name}.yaml")
        base = robot.map_settings.model_copy(update={**FAITHFUL, **upd})
        if name == "panda":  # the joint box around 'ready' the robot file's range would give
            ready = robot.postures["ready"]
            kw = {"lower": ready - 0.5, "upper": ready + 0.5}
        else:
            kw = {}
        for label, s in rules(robot, base):
            t0 = time.perf_counter()
            cmap = train(robot, s, **kw)
            sec = time.perf_counter() - t0
            full = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, cmap.jacobian,
                               {**cmap.meta, "neighbours": None})
            knn = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, cmap.jacobian,
                              {**cmap.meta, "neighbours": 16})
            ev = evaluate(full, robot, 2000, seed=5)
            ek = evaluate(knn, robot, 2000, seed=5)
            print(f"{name:<9}{label:<34}{s.elements:>6}{sec:9.2f}{ev['median'] * 1e3:9.2f}"
                  f"{ek['median'] * 1e3:9.2f}{ek['median_pct']:9.2f}", flush=True)


def part_queries():
    print("\n(2) forward queries against Pinocchio in the same process")
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    s = robot.map_settings.model_copy(update={"elements": 5000, "postures": 20000,
                                              "epochs": 1, "batch": 2048})
    cmap = train(robot, s, metric="pose")
    path = smooth_path(robot, 1000, seed=4)
    ex = exact_cost(robot, path)
    st = step_cost(cmap, path)
    mu = robot.sample(4096, np.random.default_rng(0))
    cmap.forward(mu[:10])
    t0 = time.perf_counter()
    cmap.forward(mu)
    batched = (time.perf_counter() - t0) / len(mu)
    t0 = time.perf_counter()
    robot.observe(mu)
    observe = (time.perf_counter() - t0) / len(mu)
    print(f"  Pinocchio forwardKinematics + frames         {ex['fk'] * 1e6:8.2f} us  (1.0)")
    print(f"  Pinocchio computeJointJacobians + frame J    {ex['fk_jac'] * 1e6:8.2f} us  "
          f"({ex['fk_jac'] / ex['fk']:.1f})")
    print(f"  Robot.observe (FK + sensors, Python loop)    {observe * 1e6:8.2f} us  "
          f"({observe / ex['fk']:.1f})")
    print(f"  map forward, batch of 4096 (k = 32)          {batched * 1e6:8.2f} us  "
          f"({batched / ex['fk']:.1f})")
    print(f"  map step, K = 1 (code + forward + Jacobian)  {st['seconds'] * 1e6:8.2f} us  "
          f"({st['seconds'] / ex['fk']:.1f}; {st['seconds'] / ex['fk_jac']:.1f} x FK + J)")


def part_panda():
    print("\n(3) the Panda robot file's map, M = 20,000 (one core)")
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    ready = robot.postures["ready"]
    variants = [("faithful (eq. 2, body values and Jacobians)", {}),
                ("+ pose metric, lstsq, held-out variance, refine 0.3",
                 {"metric": "pose", "fit": "lstsq", "select_variance": True, "refine": 0.3}),
                ("box ready +- 0.3 rad, pose metric, lstsq, held-out",
                 {"metric": "pose", "fit": "lstsq", "select_variance": True,
                  "lower": ready - 0.3, "upper": ready + 0.3})]
    for label, opts in variants:
        t0 = time.perf_counter()
        cmap = train(robot, robot.map_settings.model_copy(update=FAITHFUL), **opts)
        sec = time.perf_counter() - t0
        ev = evaluate(cmap, robot, 3000, seed=11)
        print(f"  {label:<54} {sec:6.1f} s  median {ev['median'] * 1e3:7.2f} mm  p95 "
              f"{ev['p95'] * 1e3:7.2f} mm ({ev['median_pct']:.2f} % of reach)", flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="skip the 20,000-element maps")
    args = p.parse_args(argv)
    part_rules()
    part_queries()
    if not args.quick:
        part_panda()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
