"""``cortical export IN OUT``: convert a trajectory between .csv, .json and .npz."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="convert a trajectory between .csv, .json and .npz",
                       description="Convert a trajectory file; formats follow the suffixes.")
    p.add_argument("input", type=Path, help="trajectory file (.csv, .json or .npz)")
    p.add_argument("output", type=Path, help="file to write (.csv, .json or .npz)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..trajectory import Trajectory

    traj = Trajectory.load(args.input)
    traj.save(args.output)
    print(f"wrote {args.output} ({len(traj)} samples, {len(traj.joint_names)} joints)")
    return 0
