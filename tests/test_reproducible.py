"""Reproducible: the same seed gives the same map arrays and the same trajectory, bit for bit.

Map files are not byte-identical across runs, and are not meant to be: the ``.npz`` is a zip
whose entries carry their write time, and the map's ``meta`` records ``train_seconds``; a
trajectory's summary records its planning times. Everything else (every array, every other
metadata entry) is compared exactly here.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cortical.assemble import plan_task
from cortical.cli.main import main
from cortical.map import CorticalMap
from cortical.task import load_task
from cortical.training import train
from cortical.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
TIMING = {"seconds"}  # plus every key ending in "_seconds" (train, eq2, plan, step...)


def same_bits(a, b) -> bool:
    """Equal dtype, shape and bytes (NaN == NaN, -0.0 != 0.0)."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def untimed(obj):
    """``obj`` (nested dicts/lists) without timing entries."""
    if isinstance(obj, dict):
        return {k: untimed(v) for k, v in obj.items()
                if k not in TIMING and not str(k).endswith("_seconds")}
    if isinstance(obj, list | tuple):
        return [untimed(v) for v in obj]
    return obj


def assert_same_map(a: CorticalMap, b: CorticalMap) -> None:
    for name in ("motor", "sensory", "jacobian"):
        assert same_bits(getattr(a, name), getattr(b, name)), name
    assert a.variance == b.variance
    assert untimed(a.meta) == untimed(b.meta)


def small(robot, **changes):
    return robot.map_settings.model_copy(update={"elements": 60, "postures": 600, "epochs": 2,
                                                 **changes})


def test_same_seed_same_map(planar2):
    s = small(planar2, seed=5)
    a, b = train(planar2, s), train(planar2, s)
    assert_same_map(a, b)
    assert a.meta["seed"] == 5 and a.meta["settings"]["seed"] == 5
    c = train(planar2, small(planar2, seed=6))
    assert not np.array_equal(a.motor, c.motor)


@pytest.mark.parametrize("changes", [{"batch": 16}, {"batch": 16, "neighbours": 8},
                                     {"order": 1, "init": "postures"}])
def test_same_seed_same_map_every_training_path(planar3, changes):
    s = small(planar3, seed=3, **changes)
    assert_same_map(train(planar3, s), train(planar3, s))


@pytest.fixture(scope="module")
def reach_task(tmp_path_factory, planar2):
    """tasks/planar2_reach.yaml copied into a temporary folder, its map trained there."""
    tmp = tmp_path_factory.mktemp("repro")
    train(planar2, small(planar2, seed=2)).save(tmp / "planar2.npz")
    text = (ROOT / "tasks/planar2_reach.yaml").read_text()
    text = text.replace("../robots/planar2.yaml", str(ROOT / "robots/planar2.yaml"))
    text = text.replace("../maps/planar2.npz", "planar2.npz") + "seed: 11\n"
    path = tmp / "reach.yaml"
    path.write_text(text)
    return path


def assert_same_trajectory(a: Trajectory, b: Trajectory) -> None:
    for name in ("times", "postures", "hand", "virtual_target", "potential"):
        assert same_bits(getattr(a, name), getattr(b, name)), name
    assert a.joint_names == b.joint_names
    assert untimed(a.meta) == untimed(b.meta)


def test_same_task_same_trajectory(reach_task, planar2):
    runs = [plan_task(load_task(reach_task)) for _ in range(2)]
    a, b = (r.trajectory for r in runs)
    assert_same_trajectory(a, b)
    assert a.meta["seed"] == 11 and a.meta["map_seed"] == 2
    assert runs[0].summary["final_error"] == runs[1].summary["final_error"]


def test_seed_recorded_in_trajectory_files(reach_task, tmp_path):
    traj = plan_task(load_task(reach_task)).trajectory
    for suffix in (".npz", ".csv", ".json"):
        back = Trajectory.load(traj.save(tmp_path / f"t{suffix}"))
        assert back.meta["seed"] == 11 and back.meta["map_seed"] == 2
        assert same_bits(back.postures, traj.postures)


def test_cli_twice_same_arrays(tmp_path, capsys):
    shutil.copytree(ROOT / "robots", tmp_path / "robots")
    args = ["--elements", "40", "--postures", "400", "--epochs", "2", "--seed", "9",
            "--holdout", "100", "--quiet"]
    robot = tmp_path / "robots/planar2.yaml"
    for name in ("a", "b"):
        assert main(["train", str(robot), "-o", str(tmp_path / f"{name}.npz"), *args]) == 0
    a, b = (CorticalMap.load(tmp_path / f"{n}.npz") for n in ("a", "b"))
    assert_same_map(a, b)
    assert a.meta["seed"] == 9 and a.meta["accuracy"] == b.meta["accuracy"]
    task = tmp_path / "t.yaml"
    task.write_text(f"robot: {robot}\nmap: a.npz\nstart: home\n"
                    "target: {position: [0.2, 1.6, 0.0]}\nduration: 1.0\ndt: 0.01\n")
    for name in ("a", "b"):
        assert main(["plan", str(task), "-o", str(tmp_path / f"{name}.csv")]) in (0, 1)
    ta, tb = (Trajectory.load(tmp_path / f"{n}.csv") for n in ("a", "b"))
    assert_same_trajectory(ta, tb)


def test_two_processes_same_results(tmp_path):
    """Across processes too (different PYTHONHASHSEED, so no set or dict order can leak in):
    ``cortical train`` then ``cortical plan``, twice, give the same arrays bit for bit."""
    import os
    import subprocess
    import sys

    robot = ROOT / "robots/planar2.yaml"
    results = []
    for run, hash_seed in (("a", "1"), ("b", "2")):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        folder = tmp_path / run
        folder.mkdir()
        subprocess.run([sys.executable, "-m", "cortical.cli", "train", str(robot), "-o",
                        str(folder / "m.npz"), "--elements", "40", "--postures", "400",
                        "--epochs", "2", "--seed", "4", "--holdout", "50", "--quiet"],
                       check=True, env=env, capture_output=True)
        task = folder / "t.yaml"
        task.write_text(f"robot: {robot}\nmap: m.npz\nstart: home\nseed: 5\n"
                        "target: {position: [0.2, 1.6, 0.0]}\nduration: 1.0\ndt: 0.01\n")
        done = subprocess.run([sys.executable, "-m", "cortical.cli", "plan", str(task), "-o",
                               str(folder / "t.npz")], env=env, capture_output=True)
        assert done.returncode in (0, 1), done.stderr
        results.append((CorticalMap.load(folder / "m.npz"), Trajectory.load(folder / "t.npz")))
    (ma, ta), (mb, tb) = results
    assert_same_map(ma, mb)
    # the two runs' files live in different folders
    assert_same_trajectory(ta.with_meta(task_file=None, map_file=None),
                           tb.with_meta(task_file=None, map_file=None))
    assert ma.meta["seed"] == 4 and ta.meta["seed"] == 5 and ta.meta["map_seed"] == 4
