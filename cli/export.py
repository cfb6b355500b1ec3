"""``cortical export IN OUT``: convert a trajectory between .csv, .json and .npz."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="convert a trajectory between .csv, .json and .npz",
                       description="Convert a trajectory file; formats follow the suffixes. "
                       "Every format carries positions, velocities and accelerations per "
                       "sample: a file without velocities or accelerations (a CSV of another "
                       "tool) gets them by central differences of the positions at its times.")
    p.add_argument("input", type=Path, help="trajectory file (.csv, .json or .npz)")
    p.add_argument("output", type=Path, help="file to write (.csv, .json or .npz)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from ..trajectory import Trajectory

    traj = Trajectory.load(args.input)
    note = ""
    t = traj.times
    if len(traj) > 2 and np.all(np.diff(t) > 0) and (traj.velocities is None
                                                       or traj.accelerations is None):
        v = traj.velocities if traj.velocities is not None else np.gradient(
            traj.postures, t, axis=0)
        a = traj.accelerations if traj.accelerations is not None else np.gradient(v, t, axis=0)
        traj = replace(traj, velocities=v, accelerations=a)
        note = ", velocities and accelerations by central differences"
    traj.save(args.output)
    print(f"wrote {args.output} ({len(traj)} samples, {len(traj.joint_names)} joints{note})")
    return 0
