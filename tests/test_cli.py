"""The command line, called in-process: exit statuses, outputs, one-line errors."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cortical.cli.main import main
from cortical.map import CorticalMap
from cortical.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """A copy of robots/ and tasks/ with a freshly trained planar2 map in maps/."""
    tmp = tmp_path_factory.mktemp("ws")
    shutil.copytree(ROOT / "robots", tmp / "robots")
    shutil.copytree(ROOT / "tasks", tmp / "tasks")
    (tmp / "maps").mkdir()
    assert main(["train", str(tmp / "robots/planar2.yaml"), "-o", str(tmp / "maps/planar2.npz"),
                 "--quiet"]) == 0
    return tmp


def test_train_writes_loadable_map_and_reports_accuracy(workspace, capsys):
    out = workspace / "maps" / "p2b.npz"
    assert main(["train", str(workspace / "robots/planar2.yaml"), "-o", str(out), "--quiet",
                 "--elements", "50", "--epochs", "2"]) == 0
    text = capsys.readouterr().out
    assert "median" in text and "% of reach" in text
    cmap = CorticalMap.load(out)
    assert cmap.size == 50 and cmap.meta["seed"] == 0
    assert cmap.meta["settings"]["epochs"] == 2


def test_plan_reaches_and_writes_csv(workspace, capsys):
    out = workspace / "reach.csv"
    code = main(["plan", str(workspace / "tasks/planar2_reach.yaml"), "-o", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "reached" in text and "final hand error" in text
    tr = Trajectory.load(out)
    assert tr.joint_names == ("joint1", "joint2")
    assert np.linalg.norm(tr.hand[-1] - [0.2, 1.6, 0.0]) < 1e-3


def test_plan_out_of_reach_exits_1(workspace, capsys):
    out = workspace / "far.npz"
    assert main(["plan", str(workspace / "tasks/planar2_out_of_reach.yaml"), "-o", str(out)]) == 1
    assert "NOT reached" in capsys.readouterr().out
    assert Trajectory.load(out).meta["status"] == "not_reached"


def test_export_round_trip(workspace):
    src = workspace / "reach.npz"
    assert main(["plan", str(workspace / "tasks/planar2_reach.yaml"), "-o", str(src)]) == 0
    for suffix in (".csv", ".json"):
        dst = workspace / f"reach_export{suffix}"
        assert main(["export", str(src), str(dst)]) == 0
        a, b = Trajectory.load(src), Trajectory.load(dst)
        assert np.array_equal(a.postures, b.postures)


def test_missing_map_says_how_to_make_it(workspace, capsys):
    task = workspace / "tasks" / "nomap.yaml"
    task.write_text((workspace / "tasks/planar2_reach.yaml").read_text()
                    .replace("planar2.npz", "missing.npz"))
    assert main(["plan", str(task), "-o", str(workspace / "x.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cortical train" in err[0] and "--train" in err[0]
    assert main(["plan", str(task), "-o", str(workspace / "x.npz"), "--train"]) == 0
    assert (workspace / "maps" / "missing.npz").is_file()


def test_bad_input_is_one_line_exit_2(workspace, capsys):
    task = workspace / "tasks" / "bad.yaml"
    task.write_text((workspace / "tasks/planar2_reach.yaml").read_text() + "colour: red\n")
    assert main(["plan", str(task)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "colour" in err[0] and "allowed" in err[0]
    assert "Traceback" not in err[0]


def test_map_for_another_robot(workspace, capsys):
    task = workspace / "tasks" / "wrongmap.yaml"
    task.write_text((workspace / "tasks/planar3_reach.yaml").read_text()
                    .replace("planar3.npz", "planar2.npz"))
    assert main(["plan", str(task), "-o", str(workspace / "y.npz")]) == 2
    err = capsys.readouterr().err
    assert "another robot" in err and "urdf_sha256" in err


def test_output_folder_missing(workspace, capsys):
    assert main(["plan", str(workspace / "tasks/planar2_reach.yaml"), "-o",
                 str(workspace / "nope" / "t.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_hand_exact_override_needs_no_map(workspace, capsys):
    """``--hand exact`` (and plan_task(hand="exact")) plans on the exact body: a task whose map
    file does not exist plans, it does not fail with 'map file not found'."""
    from cortical.assemble import plan_task
    from cortical.task import load_task

    task = workspace / "tasks" / "nomap_exact.yaml"
    task.write_text((workspace / "tasks/planar2_reach.yaml").read_text()
                    .replace("planar2.npz", "never_trained.npz"))
    out = workspace / "exact.npz"
    assert main(["plan", str(task), "-o", str(out), "--hand", "exact"]) == 0
    assert "reached" in capsys.readouterr().out
    result = plan_task(load_task(task), hand="exact")
    assert result.reached and result.trajectory.meta["map_file"].endswith("never_trained.npz")
    assert not (workspace / "maps" / "never_trained.npz").exists()


def test_a_miss_prints_its_cause(workspace, capsys):
    """Under "NOT reached": the refinement's record (did not converge, its iterations and
    restarts, how far its posture is) and the fallbacks line next to it, not only in the
    .meta.json; a rejected refinement says its motion collides."""
    from types import SimpleNamespace

    from cortical.cli.plan import print_summary

    out = workspace / "far_cause.npz"
    assert main(["plan", str(workspace / "tasks/planar2_out_of_reach.yaml"), "-o", str(out)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("NOT reached: final hand error ")
    rec = Trajectory.load(out).meta["summary"]["refine"]
    assert rec["converged"] is False
    assert lines[1].startswith(f"  refinement          did not converge ({rec['iterations']} "
                               f"iterations, {rec['restarts_used']} restarts used")
    assert lines[1].endswith(f"its posture {rec['error'] * 1000:.3f} mm off the target)")
    used = Trajectory.load(out).meta["summary"]["fallbacks"]
    assert lines[2] == "  fallbacks: " + (", ".join(u.replace("_", " ") for u in used) or "none")
    assert sum(line.startswith("fallbacks:") for line in lines) == 0  # not twice
    summary = dict(Trajectory.load(out).meta["summary"])
    summary["refine"] = {"converged": True, "iterations": 12, "restarts_used": 3,
                         "restart": "random", "error": 2e-7,
                         "rejected": "the refinement's motion collides",
                         "waypoints": [{"converged": False, "iterations": 100,
                                        "restarts_used": 8, "error": 0.2047}]}
    summary["fallbacks"] = ["random_restart"]
    fake = SimpleNamespace(summary=summary, status="not_reached",
                           trajectory=SimpleNamespace(meta={}))
    print_summary(fake, Path("x.npz"))
    lines = capsys.readouterr().out.splitlines()
    assert lines[1:4] == [
        "  refinement at waypoint 1: did not converge (100 iterations, 8 restarts used, its "
        "posture 204.700 mm off the target)",
        "  refinement          rejected: its motion collides (converged, 12 iterations, 3 "
        "restarts used (its posture from a random one), its posture 0.000 mm off the target)",
        "  fallbacks: random restart"]
