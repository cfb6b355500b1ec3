"""Clearance of all 20,000 Panda map elements on the sphere cover, against per-element FCL.

Prints, from one run (one core: OMP_NUM_THREADS=1 is set before numpy loads):
  * the sphere cover (spheres, self pairs, support excess per object) and its build time;
  * placing the cover at every element (forward kinematics of the M prototypes, once per map);
  * ElementClearance.scene per scene (10 seeded primitive obstacles: boxes, cylinders, spheres,
    capsules in the workspace), several scenes, wall and CPU time, elements per second;
  * per-element FCL (RobotGeometry.scene_distance, the field's exact distance) on a seeded
    subsample, extrapolated to M, and the ratio -- with no cutoff and with the same cutoff;
  * the self clearance of all elements (once per map) against FCL self_distance, likewise;
  * how much lower the sphere clearance is than FCL's on the subsample.

    python benchmarks/bench_clearance.py [--map maps/panda.npz] [--subset 300] [--scenes 5]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from cortical.clearance import ElementClearance, sphere_cover  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene, parse_obstacles  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def workspace_obstacles(rng: np.random.Generator, count: int = 10) -> list[dict]:
    """Seeded primitive obstacles in the Panda's workspace (base frame) [m]."""
    kinds = ("box", "cylinder", "sphere", "capsule")
    out = []
    for i in range(count):
        kind = kinds[i % 4]
        rad, ang = rng.uniform(0.3, 0.8), rng.uniform(-math.pi, math.pi)
        d = {"type": kind,
             "position": [rad * math.cos(ang), rad * math.sin(ang), float(rng.uniform(0.05, 1.0))],
             "rpy": rng.uniform(-math.pi, math.pi, 3).tolist()}
        if kind == "box":
            d["size"] = rng.uniform(0.05, 0.25, 3).tolist()
        elif kind == "sphere":
            d["radius"] = float(rng.uniform(0.03, 0.12))
        else:
            d["radius"] = float(rng.uniform(0.02, 0.08))
            d["length"] = float(rng.uniform(0.1, 0.4))
        out.append(d)
    return out


def timed(fn, *args, repeat: int = 1, **kw):
    """(result of the last call, mean wall seconds, mean CPU seconds) of fn(*args, **kw)."""
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(repeat):
        out = fn(*args, **kw)
    return out, (time.perf_counter() - w0) / repeat, (time.process_time() - c0) / repeat


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", type=Path, default=ROOT / "maps" / "panda.npz")
    p.add_argument("--subset", type=int, default=300, help="elements measured with FCL")
    p.add_argument("--scenes", type=int, default=5, help="seeded scenes of 10 obstacles")
    p.add_argument("--cutoff", type=float, default=0.3, help="clearance cutoff [m]")
    args = p.parse_args(argv)
    print(f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}  numpy {np.__version__}")

    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    cmap = CorticalMap.load(args.map, robot=robot)
    motor = cmap.motor
    M = len(motor)
    geom = robot.collision_geometry
    cover, t_cover, _ = timed(sphere_cover, geom)
    per_obj = np.bincount(cover.obj)
    print(f"\nrobot {robot.name}: {len(geom.objects)} collision objects, {len(geom.self_pairs)} "
          f"self pairs; map {args.map.name}: M = {M}")
    print(f"sphere cover: {cover.size} spheres ({per_obj.min()}..{per_obj.max()} per object), "
          f"{len(cover.self_pairs)} sphere self pairs, built in {t_cover:.2f} s")
    print(f"  support excess per object [mm]: mean {1e3 * cover.excess.mean():.1f}, "
          f"median {1e3 * np.median(cover.excess):.1f}, max {1e3 * cover.excess.max():.1f} "
          f"({geom.names[int(np.argmax(cover.excess))]})")

    ec, t_first, _ = timed(ElementClearance, cover, motor)
    ec, t_place, c_place = timed(ElementClearance, cover, motor)
    print(f"\nplacing the cover at all {M} elements (once per map): {t_place * 1e3:.0f} ms wall, "
          f"{c_place * 1e3:.0f} ms CPU ({ec.groups} pruning groups; the first map of a cover "
          f"also builds them: {t_first * 1e3:.0f} ms)")

    rng = np.random.default_rng(2024)
    scenes = [Scene(parse_obstacles(workspace_obstacles(rng))) for _ in range(args.scenes)]
    ec.scene(scenes[0], cutoff=args.cutoff)  # warm-up
    walls, cpus, exact_walls, near, touch = [], [], [], [], []
    for sc in scenes:
        c, w, cpu = timed(ec.scene, sc, repeat=3, cutoff=args.cutoff)
        walls.append(w)
        cpus.append(cpu)
        near.append(float(np.mean(c < args.cutoff)))
        touch.append(float(np.mean(c <= 0)))
        exact_walls.append(timed(ec.scene, sc, repeat=2, cutoff=math.inf)[1])
    t_scene = float(np.median(walls))
    print(f"\nElementClearance.scene, 10 primitive obstacles, cutoff {args.cutoff} m, "
          f"{len(scenes)} scenes:")
    print(f"  per scene: {t_scene * 1e3:.1f} ms wall (median; {min(walls) * 1e3:.1f}.."
          f"{max(walls) * 1e3:.1f}), {np.median(cpus) * 1e3:.1f} ms CPU  ->  "
          f"{M / t_scene:,.0f} elements/s")
    print(f"  elements below the cutoff: {100 * np.mean(near):.0f} %, sphere clearance <= 0: "
          f"{100 * np.mean(touch):.0f} %;  no cutoff (exact sphere clearance): "
          f"{np.median(exact_walls) * 1e3:.1f} ms per scene")

    sub = np.random.default_rng(7).choice(M, size=min(args.subset, M), replace=False)
    sc0 = scenes[0]
    clear_inf = ec.scene(sc0, cutoff=math.inf)
    geom.place(motor[sub[0]])
    fcl_d, t_fcl, _ = timed(lambda: [geom.scene_distance(m, sc0).distance for m in motor[sub]])
    _, t_fcl_cut, _ = timed(lambda: [geom.scene_distance(m, sc0, cutoff=args.cutoff)
                                     for m in motor[sub]])
    per_el, per_el_cut = t_fcl / len(sub), t_fcl_cut / len(sub)
    print(f"\nper-element FCL (RobotGeometry.scene_distance) on {len(sub)} elements, scene 0:")
    print(f"  no cutoff: {per_el * 1e6:.0f} us per element -> {per_el * M:.2f} s for {M} "
          f"(extrapolated); sphere cover {per_el * M / np.median(exact_walls):.0f}x faster")
    print(f"  cutoff {args.cutoff} m: {per_el_cut * 1e6:.0f} us per element -> "
          f"{per_el_cut * M:.2f} s; sphere cover {per_el_cut * M / t_scene:.0f}x faster")

    fcl_d = np.array(fcl_d)
    sep = fcl_d >= 0
    gap = fcl_d[sep] - clear_inf[sub][sep]
    print(f"  sphere clearance vs FCL on the subsample: {sep.sum()} separated, "
          f"{(~sep).sum()} touching (sphere <= 0 for all of them: "
          f"{bool(np.all(clear_inf[sub][~sep] <= 0))}); lower by {1e3 * gap.mean():.1f} mm "
          f"on average (median {1e3 * np.median(gap):.1f}, 90 % {1e3 * np.percentile(gap, 90):.1f}"
          f", max {1e3 * gap.max():.1f}), never higher: {bool(np.all(gap >= -1e-6))}")

    s_self, t_self, c_self = timed(ec.self)
    fcl_self, t_fself, _ = timed(lambda: [geom.self_distance(m).distance for m in motor[sub]])
    per_self = t_fself / len(sub)
    fcl_self = np.array(fcl_self)
    print(f"\nself clearance of all {M} elements (once per map): {t_self * 1e3:.0f} ms wall, "
          f"{c_self * 1e3:.0f} ms CPU; FCL self_distance {per_self * 1e6:.0f} us per element -> "
          f"{per_self * M:.2f} s ({per_self * M / t_self:.0f}x)")
    print(f"  elements with sphere self clearance < 0: {100 * np.mean(s_self < 0):.1f} %; "
          f"FCL self-distance < 0 on the subsample: {100 * np.mean(fcl_self < 0):.1f} % "
          f"(sphere < 0 there: {100 * np.mean(s_self[sub] < 0):.1f} %)")


if __name__ == "__main__":
    main()
