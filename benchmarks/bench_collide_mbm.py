"""The collision core's verdicts against python-fcl in the MotionBenchMaker scenes.

The core (:class:`cortical.collide.CollisionCore`) calls a posture clear only when the
robot's sphere cover clears it: the cover encloses every link, so such a posture must be free
for python-fcl on the exact geometry too. This benchmark checks it where it matters: in every
MBM Panda scene (the 700 scenes of ``/work/shared/benchmarks/mbm``, unpacked by
``bench_mbm.py`` into ``out/mbm``), ``--per-scene`` uniform random postures in the joint box
(seeded per scene), the core's sphere verdicts at clearance 0 (no python-fcl), and for every
posture it calls clear, python-fcl's contacts (``RobotGeometry.collides``: obstacles and self,
the robot file's pairs). It prints, and writes as JSON (``--out``, default
``benchmarks/results/collide_mbm.json``, with the seed):

* postures checked, called clear by the core, and of those found in contact by python-fcl
  (must be 0);
* the share of the postures the spheres block that python-fcl finds free (the cover's
  conservativeness, these postures cost a python-fcl call in the planner);
* us per posture of the core (batch) and of python-fcl (CPU, one process).

    python benchmarks/bench_collide_mbm.py [--per-scene 150] [--seed 0] [--fcl-blocked 5]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_mbm import ARCHIVE, FAMILIES, ROBOT_FILE, ensure_map, unpack  # noqa: E402

from cortical.bench import provenance  # noqa: E402
from cortical.clearance import cover_for_map  # noqa: E402
from cortical.collide import CLEAR, CollisionCore  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.geometry import geometry_cache_file  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.moveit import read_scene  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene  # noqa: E402

ROOT = HERE.parent


def run(args) -> dict:
    """The counts and timings over every scene (see the module)."""
    cache = Path(args.cache)
    problems = unpack(Path(args.archive), cache)
    map_file = cache / "panda_mbm.npz"
    ensure_map(map_file, Path(args.robot))
    robot = Robot.from_file(args.robot)
    robot.geometry_cache = geometry_cache_file(map_file)
    cmap = CorticalMap.load(map_file, robot=robot)
    geometry = robot.collision_geometry
    cover = cover_for_map(geometry, cmap)
    lower, upper = robot.limits_lower, robot.limits_upper
    out = {"postures": 0, "core_clear": 0, "core_clear_in_contact": 0, "core_blocked": 0,
           "blocked_sampled": 0, "blocked_free_for_fcl": 0, "scenes": 0,
           "core_seconds": 0.0, "fcl_seconds": 0.0, "fcl_postures": 0, "contacts": []}
    for family in FAMILIES:
        for path in sorted((problems / f"{family}_panda").glob("scene*.yaml")):
            k = out["scenes"]
            rng = np.random.default_rng(args.seed + k)
            scene = Scene(read_scene(path).obstacles)
            core = CollisionCore(cover, scene)
            mu = rng.uniform(lower, upper, size=(args.per_scene, len(lower)))
            c0 = time.process_time()
            clear = core.verdicts(mu, 0.0) == CLEAR
            out["core_seconds"] += time.process_time() - c0
            out["postures"] += len(mu)
            out["core_clear"] += int(clear.sum())
            out["core_blocked"] += int((~clear).sum())
            c0 = time.process_time()
            for q in mu[clear]:
                hits = geometry.collides(q, scene)
                if hits:
                    out["core_clear_in_contact"] += 1
                    out["contacts"].append({"scene": f"{family}/{path.name}",
                                            "posture": q.tolist(), "pairs": hits[:3]})
            blocked = np.flatnonzero(~clear)[: args.fcl_blocked]
            for i in blocked:
                out["blocked_free_for_fcl"] += not geometry.collides(mu[i], scene)
            out["blocked_sampled"] += len(blocked)
            out["fcl_seconds"] += time.process_time() - c0
            out["fcl_postures"] += int(clear.sum()) + len(blocked)
            out["scenes"] += 1
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per-scene", type=int, default=150, help="random postures per scene")
    p.add_argument("--fcl-blocked", type=int, default=5,
                   help="postures the spheres block, per scene, that python-fcl also decides")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--archive", default=str(ARCHIVE))
    p.add_argument("--cache", default=str(ROOT / "out" / "mbm"))
    p.add_argument("--robot", default=str(ROBOT_FILE))
    p.add_argument("--out", default=str(HERE / "results" / "collide_mbm.json"))
    args = p.parse_args(argv)
    doc = {"benchmark": "collision core vs python-fcl, MBM scenes",
           "command": " ".join(sys.argv), **provenance(seed=args.seed)}
    t0 = time.perf_counter()
    res = run(args)
    doc.update(res, wall_seconds=time.perf_counter() - t0, per_scene=args.per_scene)
    n, cc = res["postures"], res["core_clear"]
    core_us = 1e6 * res["core_seconds"] / max(n, 1)
    fcl_us = 1e6 * res["fcl_seconds"] / max(res["fcl_postures"], 1)
    doc.update(core_us_per_posture=core_us, fcl_us_per_posture=fcl_us)
    print(f"{res['scenes']} MBM scenes, {n:,} random postures (seed {args.seed}):")
    print(f"  the core calls {cc:,} clear ({100 * cc / max(n, 1):.1f} %); python-fcl finds "
          f"{res['core_clear_in_contact']} of them in contact (must be 0)")
    bs, bf = res["blocked_sampled"], res["blocked_free_for_fcl"]
    print(f"  of {bs:,} postures the spheres block (sampled), python-fcl finds {bf:,} free "
          f"({100 * bf / max(bs, 1):.1f} %: the cover's conservativeness)")
    print(f"  CPU per posture: core {core_us:.2f} us (batch), python-fcl {fcl_us:.0f} us "
          f"({fcl_us / max(core_us, 1e-9):.0f}x)")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(out, "w") as f:
        json.dump(doc, f, indent=1)
    print(f"wrote {out}")
    return 0 if res["core_clear_in_contact"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
