"""The solver bench: problem set, baselines, metrics, table and the ``cortical bench`` verb."""

from __future__ import annotations

import json

import numpy as np

from cortical.bench import (
    Problem,
    _result,
    dls_solve,
    format_table,
    map_solve,
    pink_solve,
    problems,
    run_bench,
    summarize_results,
)
from cortical.cli.main import main


def test_problems_are_seeded_and_reachable(panda):
    a = problems(panda, 5, seed=3, kind="pose")
    b = problems(panda, 5, seed=3, kind="pose")
    for p, q in zip(a, b, strict=True):
        assert np.array_equal(p.position, q.position)
        assert panda.within_limits(p.posture)
        M = panda.hand_pose(p.posture)
        assert np.allclose(M.translation, p.position)
        assert np.allclose(M.rotation, p.rotation)
        assert np.array_equal(p.start, panda.postures["ready"])
    assert problems(panda, 2, seed=3)[0].rotation is None
    assert not np.array_equal(problems(panda, 1, seed=4)[0].position, a[0].position)


def test_dls_reaches_a_position_target_within_limits(panda):
    p = problems(panda, 1, seed=1)[0]
    path, sec = dls_solve(panda, p)
    r = _result(panda, "dls", p, path, sec)
    assert r.success_1mm and r.within_limits
    assert r.hand_ratio >= 0.999  # a path is never shorter than the straight line


def test_limit_violation_is_a_failure(panda):
    p = problems(panda, 1, seed=1)[0]
    bad = np.vstack([p.start, p.posture])
    ok = _result(panda, "x", p, bad, 0.0)
    assert ok.success_1mm
    outside = bad.copy()
    outside[0, 3] = panda.limits_upper[3] + 0.1  # one posture of the path beyond a limit
    r = _result(panda, "x", p, outside, 0.0)
    assert not r.within_limits and not r.success_1mm and not r.success_1cm


def test_pose_success_needs_orientation(panda):
    p = problems(panda, 1, seed=2, kind="pose")[0]
    twisted = p.posture.copy()
    twisted[6] += 0.05  # the last joint turns the hand in place
    r = _result(panda, "x", p, np.vstack([p.start, twisted]), 0.0)
    assert r.position_error < 1e-3 and r.orientation_error > 0.01
    assert not r.success_1mm and r.success_1cm


def test_pink_reaches_a_position_target(panda):
    p = problems(panda, 1, seed=1)[0]
    path, sec = pink_solve(panda, p)
    r = _result(panda, "pink", p, path, sec)
    assert r.within_limits and r.position_error < 1e-2


def test_map_planner_with_refinement(panda, panda_map):
    p = problems(panda, 1, seed=1)[0]
    path, sec, hand, used = map_solve(panda, panda_map, p, "map + refinement")
    r = _result(panda, "map + refinement", p, path, sec, used, hand)
    assert r.success_1mm and sec > 0
    assert np.allclose(hand[-1], panda.hand_position(path[-1]))


def test_table_lists_every_solver_and_ratio(panda, panda_map):
    res = run_bench(panda, panda_map, ["position"], 2, 0, ["map open loop", "pinocchio DLS"])
    rows = summarize_results(res)
    assert [r["solver"] for r in rows] == ["map open loop", "pinocchio DLS"]
    text = format_table(rows)
    assert "| pinocchio DLS |" in text and "/2 |" in text
    assert "| 1.0 |" in text  # the reference's own ratio


def test_bench_verb(tmp_path, panda_map, capsys):
    m = panda_map.save(tmp_path / "panda.npz")
    out = tmp_path / "bench.json"
    md = tmp_path / "bench.md"
    code = main(["bench", "--map", str(m), "--count", "2", "--kinds", "position",
                 "--solvers", "pinocchio DLS", "map + refinement", "--json", str(out),
                 "--markdown", str(md), "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "**position targets** (2 problems)" in text
    data = json.loads(out.read_text())
    assert len(data["results"]) == 4 and {r["solver"] for r in data["rows"]} == {
        "pinocchio DLS", "map + refinement"}
    assert "map + refinement" in md.read_text()


def test_bench_verb_rejects_bad_count(capsys):
    assert main(["bench", "--count", "0", "--solvers", "pinocchio DLS"]) == 2
    assert "--count" in capsys.readouterr().err


def test_problem_kind():
    p = Problem(0, np.zeros(7), np.zeros(3), np.eye(3), np.zeros(7))
    assert p.kind == "pose"


def test_bench_default_robot_needs_no_source_tree(panda):
    """``cortical bench`` without --robot uses the embedded Panda (a wheel has no robots/):
    the same joints, limits, end effector and map settings as robots/panda.yaml."""
    from cortical.cli.bench import default_robot

    robot = default_robot()
    assert robot.joint_names == panda.joint_names
    assert np.array_equal(robot.limits_lower, panda.limits_lower)
    assert np.array_equal(robot.limits_upper, panda.limits_upper)
    assert robot.map_settings == panda.map_settings
    q = panda.postures["ready"]
    assert np.allclose(robot.hand_position(q), panda.hand_position(q))
