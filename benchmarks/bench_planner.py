"""The solver bench, as a script: ``cortical bench`` with the README's settings.

Trains (once) the 50,000-element full-range Panda map with the recommended variant into
maps/panda_bench.npz, then runs 500 position and 500 pose problems through every solver:
the map planner's rows (open loop, the descent alone, refinement with the map's candidates
and random restarts, refinement with random restarts only, the exact body) and the peers
with the refinement's restart budget (Pinocchio DLS and pink, the same random postures), and
single-start DLS. ``--restarts R`` sets the budget (default 8).

    OMP_NUM_THREADS=1 python benchmarks/bench_planner.py            # ~20 min
    OMP_NUM_THREADS=1 python benchmarks/bench_planner.py --count 100
    OMP_NUM_THREADS=1 python benchmarks/bench_planner.py --count 50 --kinds position

Any other argument is passed to ``cortical bench``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from cortical.cli.main import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

if __name__ == "__main__":
    args = sys.argv[1:]
    if "--map" not in args:
        (ROOT / "maps").mkdir(exist_ok=True)
        args = ["--map", str(ROOT / "maps" / "panda_bench.npz"), "--elements", "50000", *args]
    raise SystemExit(main(["bench", *args]))
