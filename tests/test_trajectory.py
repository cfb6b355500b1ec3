"""Trajectory files: round trips between .csv, .json and .npz; foreign CSVs; bad files."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.errors import TrajectoryError
from cortical.trajectory import Trajectory


def sample():
    t = np.linspace(0, 1, 11)
    q = np.c_[np.sin(t), np.cos(t)]
    hand = np.c_[t, 2 * t, 0 * t]
    return Trajectory(t, q, ("joint1", "joint2"), hand, hand + 0.1, t**2,
                      meta={"seed": 3, "status": "reached"})


@pytest.mark.parametrize("suffix", [".csv", ".json", ".npz"])
def test_round_trip(tmp_path, suffix):
    tr = sample()
    path = tr.save(tmp_path / f"traj{suffix}")
    back = Trajectory.load(path)
    assert back.joint_names == tr.joint_names
    assert np.array_equal(back.times, tr.times) and np.array_equal(back.postures, tr.postures)
    assert np.array_equal(back.hand, tr.hand)
    assert back.meta["seed"] == 3
    if suffix != ".csv":
        assert np.array_equal(back.virtual_target, tr.virtual_target)


def test_csv_header(tmp_path):
    path = sample().save(tmp_path / "t.csv")
    assert path.read_text().splitlines()[0] == "t,joint1,joint2,hand_x,hand_y,hand_z"


def test_foreign_csv_only_joints(tmp_path):
    p = tmp_path / "other.csv"
    p.write_text("t,joint1,joint2\n0,0.1,0.2\n0.5,0.2,0.3\n")
    tr = Trajectory.load(p)
    assert tr.joint_names == ("joint1", "joint2") and tr.hand is None and len(tr) == 2


@pytest.mark.parametrize("text,needle", [
    ("time,a\n0,1\n", "must start with 't'"),
    ("t,a\n0,x\n", "non-number"),
    ("t,a\n1,0\n0,0\n", "must not decrease"),
    ("t,a\n0,nan\n", "NaN"),
])
def test_bad_csv(tmp_path, text, needle):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(TrajectoryError, match=needle):
        Trajectory.load(p)


def test_truncated_npz(tmp_path):
    path = sample().save(tmp_path / "t.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(TrajectoryError):
        Trajectory.load(path)


def test_unknown_suffix(tmp_path):
    with pytest.raises(TrajectoryError, match="unknown trajectory format"):
        sample().save(tmp_path / "t.txt")
