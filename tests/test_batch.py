"""Batched plans (cortical.batch): descents in lockstep give the one-at-a-time plans."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cortical.assemble import plan_task
from cortical.batch import plan_many, run_lockstep
from cortical.bench import problems
from cortical.cli.main import main
from cortical.fields import JointLimitField, TargetField
from cortical.planner import Planner, PlannerSettings
from cortical.task import TargetSpec, load_task
from cortical.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]


def _planners(robot, cmap, probs, runs=True, **settings):
    out = []
    for p in probs:
        fields = [TargetField(1.0, 0.05 if p.rotation is not None else 0.0),
                  JointLimitField(robot.lower, robot.upper, 1.0, 0.1)]
        out.append(Planner(robot, cmap, fields, PlannerSettings(**settings)))
        out[-1].segment_runs = runs
    return out


@pytest.mark.parametrize("runs", [True, False])
def test_lockstep_plans_equal_one_at_a_time(panda, panda_map, runs):
    """With compiled runs (each descent's targets in one kernel call each) and with a kernel
    call per step (then step_many runs the steps of all descents in one call)."""
    probs = problems(panda, 4, seed=3, kind="position") + problems(panda, 3, seed=4, kind="pose")
    targets = [[TargetSpec(p.position, p.rotation)] for p in probs]
    starts = [p.start for p in probs]
    seq = [pl.plan(s, t) for pl, s, t in zip(_planners(panda, panda_map, probs, runs), starts,
                                             targets, strict=True)]
    batch_planners = _planners(panda, panda_map, probs, runs)
    assert all(pl._compiled is not None and pl._runs == runs for pl in batch_planners)
    bat = run_lockstep(batch_planners, starts, targets)
    for a, b in zip(seq, bat, strict=True):
        assert np.array_equal(a.planned.postures, b.planned.postures)
        assert np.array_equal(a.trajectory.postures, b.trajectory.postures)
        assert a.status == b.status and b.summary["batched"] == len(probs)
    assert sum(r.reached for r in bat) >= 5  # they are real plans, most reach


def test_lockstep_mixes_compiled_and_numpy_planners(panda, panda_map):
    probs = problems(panda, 3, seed=5, kind="position")
    targets = [[TargetSpec(p.position, None)] for p in probs]
    starts = [p.start for p in probs]
    kinds = [{"compiled": True}, {"compiled": False}, {"hand": "exact", "refine": False}]

    def build():
        return [_planners(panda, panda_map, [p], **k)[0] for p, k in zip(probs, kinds,
                                                                          strict=True)]

    seq = [pl.plan(s, t) for pl, s, t in zip(build(), starts, targets, strict=True)]
    bat = run_lockstep(build(), starts, targets)
    for a, b in zip(seq, bat, strict=True):
        assert np.array_equal(a.planned.postures, b.planned.postures)


def test_a_plan_does_not_depend_on_the_plan_before(panda, panda_map):
    """The local activation starts afresh in every plan: planning B after A gives B."""
    a, b = problems(panda, 2, seed=6, kind="position")
    pa, pb = _planners(panda, panda_map, [a, b])
    alone = _planners(panda, panda_map, [b])[0].plan(b.start, [TargetSpec(b.position, None)])
    pa.plan(a.start, [TargetSpec(a.position, None)])
    after = pb.plan(b.start, [TargetSpec(b.position, None)])
    assert np.array_equal(alone.planned.postures, after.planned.postures)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("batch")
    shutil.copytree(ROOT / "robots", tmp / "robots")
    (tmp / "tasks").mkdir()
    for name in ("planar2_reach", "planar2_out_of_reach"):
        shutil.copy(ROOT / "tasks" / f"{name}.yaml", tmp / "tasks" / f"{name}.yaml")
    (tmp / "maps").mkdir()
    assert main(["train", str(tmp / "robots/planar2.yaml"), "-o", str(tmp / "maps/planar2.npz"),
                 "--quiet"]) == 0
    return tmp


def test_plan_many_equals_plan_task(workspace):
    tasks = [load_task(workspace / "tasks" / f"{n}.yaml")
             for n in ("planar2_reach", "planar2_out_of_reach")]
    many = plan_many(tasks)
    for task, res in zip(tasks, many, strict=True):
        one = plan_task(task)
        assert np.array_equal(one.trajectory.postures, res.trajectory.postures)
        assert one.status == res.status
        assert res.trajectory.meta["task_file"] == str(task.file)


def test_cli_plans_a_folder_one_trajectory_per_task(workspace, capsys):
    out = workspace / "out_folder"
    code = main(["plan", str(workspace / "tasks"), "-o", str(out), "--format", "csv"])
    text = capsys.readouterr().out
    assert code == 1, text  # one of the two is out of reach
    assert "1/2 reached" in text
    reach = Trajectory.load(out / "planar2_reach.csv")
    far = Trajectory.load(out / "planar2_out_of_reach.csv")
    assert reach.meta["status"] == "reached" and far.meta["status"] == "not_reached"
    single = workspace / "single.csv"
    assert main(["plan", str(workspace / "tasks/planar2_reach.yaml"), "-o", str(single)]) == 0
    assert np.array_equal(Trajectory.load(single).postures, reach.postures)


def test_cli_several_tasks_want_a_folder(workspace, capsys):
    tasks = [str(workspace / "tasks" / f"{n}.yaml") for n in ("planar2_reach",
                                                              "planar2_out_of_reach")]
    assert main(["plan", *tasks, "-o", str(workspace / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "-o" in err and "folder" in err and "Traceback" not in err
    assert main(["plan", *tasks, "--plots", str(workspace / "p")]) == 2
    assert "--plots" in capsys.readouterr().err
    empty = workspace / "empty"
    empty.mkdir()
    assert main(["plan", str(empty)]) == 2
    assert "no task files" in capsys.readouterr().err
