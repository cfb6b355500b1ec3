"""The compiled collision core (cortical.collide) against the numpy sphere path and python-fcl.

Prints, from one run in one process (one core: OMP_NUM_THREADS=1 is set before numpy loads),
and writes as JSON (``--out``, default benchmarks/results/collide.json, with the seed):

  * us per posture, Panda in a MotionBenchMaker-like cell of 30 primitives (a table, a
    shelf's boards and sides, posts, boxes and cans on the table, a wall): the core's sphere
    verdicts on a batch of 10,000 postures and in per-posture calls (``CollisionCore.verdicts``
    and ``Checker.clear``); the numpy path of the navigation's checker
    (``cover.centers`` + ``sphere_distances`` + ``self_clearance``, batch, and
    ``navigation._Checker.clear(exact=False)`` per posture); python-fcl
    (``geometry.collides``); with the ratios;
  * motion checks per second (``CollisionCore.motion`` and ``navigation._Checker.segment_free``
    on the same motions between clear postures, joint step 0.01 rad);
  * per robot (panda, ur5, xarm7, z1, kinova), how conservative the cover is on random
    postures in a random primitive scene scaled to the robot's reach: the fraction of
    postures the spheres call blocked while python-fcl calls them clear, at clearance 0 and
    10 mm (scene alone, and scene + self), the mean / max overstatement of the scene
    clearance (python-fcl's distance minus the spheres', separated postures) and the cover's
    support excess (``cover.excess``, mean / max over objects).

    python benchmarks/bench_collide.py [--seed 0] [--postures 10000] [--fcl 400]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from bench_clearance import workspace_obstacles  # noqa: E402

from cortical.clearance import self_clearance, sphere_cover, sphere_distances  # noqa: E402
from cortical.collide import CLEAR, SCENE, Checker, CollisionCore  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.navigation import _Checker  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene, parse_obstacles  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ("panda", "ur5", "xarm7", "z1", "kinova")


def cell_obstacles(rng: np.random.Generator) -> list[dict]:
    """A seeded MotionBenchMaker-like cell around the Panda, 30 primitives (base frame) [m]:
    a table the arm stands on, a shelf in front (3 boards, 2 sides, a back), 4 posts, 12 boxes
    and 4 cans on the table, a wall behind, a lamp (sphere) above and a cable duct (capsule)
    along the wall."""
    out = [{"type": "box", "size": [1.6, 1.2, 0.04], "position": [0.3, 0.0, -0.02]}]
    x0, y0 = float(rng.uniform(0.55, 0.7)), float(rng.uniform(-0.15, 0.15))
    for z in (0.25, 0.55, 0.85):
        out.append({"type": "box", "size": [0.3, 0.8, 0.02], "position": [x0, y0, z]})
    for s in (-1, 1):
        out.append({"type": "box", "size": [0.3, 0.02, 0.9], "position": [x0, y0 + s * 0.4,
                                                                        0.45]})
    out.append({"type": "box", "size": [0.02, 0.8, 0.9], "position": [x0 + 0.15, y0, 0.45]})
    for s, t in ((-1, -1), (-1, 1), (1, -1), (1, 1)):
        out.append({"type": "cylinder", "radius": 0.03, "length": 1.2,
                    "position": [0.3 + 0.6 * s, 0.55 * t, 0.6]})
    for _ in range(12):
        rad, ang = rng.uniform(0.35, 0.75), rng.uniform(-math.pi, math.pi)
        size = rng.uniform(0.04, 0.14, 3)
        out.append({"type": "box", "size": size.tolist(), "rpy": [0.0, 0.0,
                                                                  float(rng.uniform(0, 3))],
                    "position": [rad * math.cos(ang), rad * math.sin(ang), 0.5 * size[2]]})
    for _ in range(4):
        rad, ang = rng.uniform(0.35, 0.75), rng.uniform(-math.pi, math.pi)
        out.append({"type": "cylinder", "radius": float(rng.uniform(0.03, 0.05)),
                    "length": 0.12, "position": [rad * math.cos(ang), rad * math.sin(ang),
                                                 0.06]})
    out.append({"type": "box", "size": [0.02, 1.2, 1.2], "position": [-0.5, 0.0, 0.6]})
    out.append({"type": "sphere", "radius": 0.1, "position": [0.1, -0.3, 1.35]})
    out.append({"type": "capsule", "radius": 0.04, "length": 1.0, "rpy": [math.pi / 2, 0, 0],
                "position": [-0.42, 0.0, 1.1]})
    return out


PANDA_REACH = 1.27  # [m] the largest distance of a Panda sphere centre from the base


def random_obstacles(rng: np.random.Generator, count: int, reach: float) -> list[dict]:
    """bench_clearance's seeded workspace primitives (every kind, placed for the Panda),
    scaled to a robot of reach ``reach`` [m]."""
    f = reach / PANDA_REACH
    out = workspace_obstacles(rng, count)
    for d in out:
        for key in ("position", "size"):
            if key in d:
                d[key] = [f * v for v in d[key]]
        for key in ("radius", "length"):
            if key in d:
                d[key] *= f
    return out


def per_call(fn, items, repeat: int = 1) -> float:
    """Mean wall seconds of fn(item) over the items (best of ``repeat`` passes)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for x in items:
            fn(x)
        best = min(best, (time.perf_counter() - t0) / len(items))
    return best


def speed(args, rng: np.random.Generator) -> dict:
    robot = Robot.from_file(ROOT / "robots" / "panda.yaml")
    geom = robot.collision_geometry
    cover = sphere_cover(geom)
    scene = Scene(parse_obstacles(cell_obstacles(rng)))
    core = CollisionCore(cover, scene)
    checker = Checker(cover, scene, 0.0)
    old = _Checker(cover, scene, 0.0)
    mu = robot.sample(args.postures, rng)
    core.verdicts(mu[:2])                                  # compile / load the kernels
    checker.clear(mu[0])
    t = per_call(lambda m: core.verdicts(m), [mu], repeat=3)
    batch = t / len(mu)
    few = mu[:args.calls]
    single = per_call(lambda m: core.verdicts(m), few, repeat=2)
    single_checker = per_call(lambda m: checker.clear(m, exact=False), few, repeat=2)
    v = core.verdicts(mu)

    def numpy_batch(m):
        c = cover.centers(m)
        sc = sphere_distances(c, cover.scene_radius, scene).reshape(len(m), -1).min(axis=1)
        return sc, self_clearance(c, cover)

    numpy_batch(mu[:2])
    t = per_call(numpy_batch, [mu])
    np_batch = t / len(mu)
    np_single = per_call(lambda m: old.clear(m, exact=False), few[:1000], repeat=1)
    sc, selfc = numpy_batch(mu)
    np_v = np.where(sc < 0.0, SCENE, np.where(selfc <= 0, 2, CLEAR))
    fcl_mu = mu[:args.fcl]
    fcl = per_call(lambda m: geom.collides(m, scene), fcl_mu)
    fcl_free = np.array([not geom.collides(m, scene) for m in fcl_mu])
    # motions between clear postures, the navigation's joint step
    free = mu[v == CLEAR]
    a = free[: args.motions]
    b = np.clip(a + rng.uniform(-0.3, 0.3, a.shape), robot.lower, robot.upper)
    pairs = list(zip(a, b, strict=True))
    core.motion(a[0], b[0], 0.01)
    t_core = per_call(lambda p: core.motion(p[0], p[1], 0.01), pairs)
    t_old = per_call(lambda p: old.segment_free(p[0], p[1], 0.01), pairs[:100])
    found = [core.motion(p[0], p[1], 0.01) for p in pairs]
    same = sum(m.free == old.segment_free(p[0], p[1], 0.01)
               for m, p in zip(found[:100], pairs[:100], strict=True))
    # the motions the spheres clear at every dense posture (no python-fcl at all)
    plain = [p for m, p in zip(found, pairs, strict=True) if m.free and not len(m.uncleared)]
    t_plain = per_call(lambda p: core.motion(p[0], p[1], 0.01), plain) if plain else math.nan
    t_plain_old = (per_call(lambda p: old.segment_free(p[0], p[1], 0.01), plain[:100])
                   if plain else math.nan)
    dense = float(np.mean([max(1, math.ceil(np.max(np.abs(q - p)) / 0.01)) + 1
                           for p, q in pairs]))
    return {
        "robot": "panda", "obstacles": len(scene), "postures": len(mu),
        "us_per_posture": {
            "core_batch": 1e6 * batch, "core_call": 1e6 * single,
            "checker_call": 1e6 * single_checker, "numpy_batch": 1e6 * np_batch,
            "numpy_call": 1e6 * np_single, "fcl_call": 1e6 * fcl},
        "ratio": {"numpy_batch / core_batch": np_batch / batch,
                  "numpy_call / core_call": np_single / single,
                  "fcl / core_batch": fcl / batch, "fcl / core_call": fcl / single},
        "verdicts": {"clear": int(np.sum(v == CLEAR)), "scene": int(np.sum(v == SCENE)),
                     "self": int(np.sum(v == 2)), "equal_to_numpy": int(np.sum(v == np_v))},
        "fcl_checked": len(fcl_mu),
        "core_clear_but_fcl_contact": int(np.sum((v[:len(fcl_mu)] == CLEAR) & ~fcl_free)),
        "motions": {"count": len(pairs), "mean_dense_postures": dense,
                    "free": int(sum(m.free for m in found)),
                    "core_per_second": 1.0 / t_core, "navigation_per_second": 1.0 / t_old,
                    "ratio": t_old / t_core, "same_answer": int(same),
                    "compared": min(100, len(pairs)),
                    "sphere_clear": len(plain),
                    "sphere_clear_core_per_second": 1.0 / t_plain,
                    "sphere_clear_navigation_per_second": 1.0 / t_plain_old,
                    "sphere_clear_ratio": t_plain_old / t_plain},
    }


def conservativeness(name: str, args, rng: np.random.Generator) -> dict:
    robot = Robot.from_file(ROOT / "robots" / f"{name}.yaml")
    geom = robot.collision_geometry
    cover = sphere_cover(geom)
    reach = float(np.max(np.linalg.norm(cover.centers(robot.sample(200, rng)), axis=-1)))
    scene = Scene(parse_obstacles(random_obstacles(rng, args.obstacles, reach)))
    core = CollisionCore(cover, scene)
    mu = robot.sample(args.conservative, rng)
    least = core.least(mu)
    d_fcl = np.array([geom.scene_distance(m, scene).distance for m in mu])
    self_ok = np.array([geom.self_distance(m).distance > 0 for m in mu])
    row = {"robot": name, "reach_m": reach, "spheres": cover.size, "postures": len(mu),
           "obstacles": len(scene)}
    for need in (0.0, 0.01):
        fcl_scene = d_fcl >= need
        sph_scene = least.scene >= need
        sph_all = sph_scene & (least.self > 0)
        fcl_all = fcl_scene & self_ok
        tag = f"{1000 * need:.0f}mm"
        row[f"false_block_scene_{tag}"] = float(np.mean(~sph_scene & fcl_scene))
        row[f"false_block_{tag}"] = float(np.mean(~sph_all & fcl_all))
        row[f"fcl_clear_{tag}"] = float(np.mean(fcl_all))
        row[f"unsafe_{tag}"] = int(np.sum(sph_all & ~fcl_all))
    sep = d_fcl > 0
    over = d_fcl[sep] - least.scene[sep]
    row.update({"over_mean_mm": 1e3 * float(np.mean(over)), "over_max_mm": 1e3 * float(
        np.max(over)), "excess_mean_mm": 1e3 * float(np.mean(cover.excess)),
        "excess_max_mm": 1e3 * float(np.max(cover.excess))})
    return row


def table(res: dict) -> str:
    s = res["speed"]
    u, r, m = s["us_per_posture"], s["ratio"], s["motions"]
    lines = [
        f"Panda, {s['obstacles']} primitives, {s['postures']} postures [us per posture]",
        f"  core, batch          {u['core_batch']:8.2f}",
        f"  core, one per call   {u['core_call']:8.2f}   (collide.Checker.clear "
        f"{u['checker_call']:.2f})",
        f"  numpy, batch         {u['numpy_batch']:8.2f}   "
        f"({r['numpy_batch / core_batch']:.1f}x the core's batch)",
        f"  numpy, one per call  {u['numpy_call']:8.2f}   "
        f"({r['numpy_call / core_call']:.1f}x the core's call)",
        f"  python-fcl           {u['fcl_call']:8.2f}   ({r['fcl / core_batch']:.0f}x batch, "
        f"{r['fcl / core_call']:.0f}x call)",
        f"  verdicts equal to numpy {s['verdicts']['equal_to_numpy']}/{s['postures']}; "
        f"core clear but fcl contact {s['core_clear_but_fcl_contact']}/{s['fcl_checked']}",
        f"  motions ({m['mean_dense_postures']:.0f} dense postures, {m['free']}/{m['count']} "
        f"free): core {m['core_per_second']:.0f}/s, navigation "
        f"{m['navigation_per_second']:.0f}/s ({m['ratio']:.1f}x); same answer "
        f"{m['same_answer']}/{m['compared']}",
        f"  the {m['sphere_clear']} motions the spheres clear throughout: core "
        f"{m['sphere_clear_core_per_second']:.0f}/s, navigation "
        f"{m['sphere_clear_navigation_per_second']:.0f}/s ({m['sphere_clear_ratio']:.1f}x)",
        "",
        "spheres blocked, python-fcl clear [% of postures]; overstatement, excess [mm]",
        "robot    scene 0mm  all 0mm  scene 10mm  all 10mm   over mean/max  excess mean/max"]
    for row in res["conservativeness"]:
        lines.append(
            f"{row['robot']:8s} {100 * row['false_block_scene_0mm']:8.1f} "
            f"{100 * row['false_block_0mm']:8.1f} {100 * row['false_block_scene_10mm']:11.1f} "
            f"{100 * row['false_block_10mm']:9.1f}   {row['over_mean_mm']:6.1f} / "
            f"{row['over_max_mm']:5.1f}   {row['excess_mean_mm']:6.1f} / "
            f"{row['excess_max_mm']:5.1f}")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--postures", type=int, default=10000)
    p.add_argument("--calls", type=int, default=2000, help="per-posture calls timed")
    p.add_argument("--fcl", type=int, default=400, help="postures timed with python-fcl")
    p.add_argument("--motions", type=int, default=300)
    p.add_argument("--obstacles", type=int, default=10, help="per-robot random scene")
    p.add_argument("--conservative", type=int, default=2000, help="postures per robot")
    p.add_argument("--robot", action="append", choices=ROBOTS)
    p.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "collide.json")
    args = p.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    res = {"seed": args.seed, "speed": speed(args, rng),
           "conservativeness": [conservativeness(n, args, rng) for n in args.robot or ROBOTS]}
    res["seconds"] = time.perf_counter() - t0
    print(table(res))
    print(f"bench time {res['seconds']:.0f} s")
    with atomic_output(args.out, "w") as f:
        json.dump(res, f, indent=1, default=float)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
