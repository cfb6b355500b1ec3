"""The solver bench: problem set, baselines, metrics, table and the ``cortical bench`` verb."""

from __future__ import annotations

import dataclasses
import json

import numpy as np

import cortical.bench as bench
from cortical.bench import (
    CHAIN_DLS,
    DESCENT,
    FAIR,
    LANGUAGE,
    MAP_MODES,
    PYTHON_DLS,
    SOLVERS,
    PeerRun,
    Problem,
    _result,
    chain_dls_solve,
    dls_solve,
    format_table,
    joint_line,
    map_solve,
    pink_solve,
    problems,
    restart_budget,
    restart_postures,
    run_bench,
    summarize_results,
    with_restarts,
)
from cortical.cli.main import main

RANDOM_ONLY = "map + refinement (random restarts only)"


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
    run = dls_solve(panda, p)
    r = _result(panda, "dls", p, run.path, run.seconds)
    assert run.converged and r.success_1mm and r.within_limits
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
    run = pink_solve(panda, p)
    r = _result(panda, "pink", p, run.path, run.seconds)
    assert r.within_limits and r.position_error < 1e-2


def test_map_planner_with_refinement(panda, panda_map):
    p = problems(panda, 1, seed=1)[0]
    run = map_solve(panda, panda_map, p, "map + refinement")
    r = _result(panda, "map + refinement", p, run.path, run.seconds, run.restarts_used, run.hand)
    assert r.success_1mm and run.seconds > 0
    assert np.allclose(run.hand[-1], panda.hand_position(run.path[-1]))


def test_table_lists_every_solver_and_ratio(panda, panda_map):
    res = run_bench(panda, panda_map, ["position"], 2, 0, ["map open loop", "pinocchio DLS"])
    rows = summarize_results(res)
    assert [r["solver"] for r in rows] == ["map open loop", "pinocchio DLS"]
    text = format_table(rows)
    assert "| pinocchio DLS |" in text and "/2 |" in text
    assert "| 1.00 |" in text  # the reference's own ratio
    assert "time / pinocchio DLS |" in text  # the only fair reference that ran


def test_bench_verb(tmp_path, panda_map, capsys):
    m = panda_map.save(tmp_path / "panda.npz")
    out = tmp_path / "bench.json"
    md = tmp_path / "bench.md"
    code = main(["bench", "--map", str(m), "--count", "2", "--kinds", "position",
                 "--solvers", "pinocchio DLS", "map + refinement", "--restarts", "3",
                 "--json", str(out), "--markdown", str(md), "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "**position targets** (2 problems)" in text
    assert "restarts 3 " in text.splitlines()[0] and "plan_cpu_seconds" in text.splitlines()[0]
    data = json.loads(out.read_text())
    assert data["restarts"] == 3 and data["restart_seed"] == 0
    assert len(data["results"]) == 4 and {r["solver"] for r in data["rows"]} == {
        "pinocchio DLS", "map + refinement"}
    assert {r["budget"] for r in data["rows"]} == {"3 random", "3 map + 3 random"}
    assert "| map + refinement | " in md.read_text() and "| 3 map + 3 random |" in md.read_text()
    assert data["benchmark"] == "bench" and data["seed"] == 0 and "machine" in data
    assert data["kinds"]["position"]["reference"] == "pinocchio DLS"
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import tables

    text = tables.render(out)
    assert "results of `cortical bench --count 2 --seed 0 --restarts 3 --kinds position" in text
    assert "**position targets** (2 problems)" in text and "Headline: map + refinement" in text


def test_bench_verb_rejects_negative_restarts(capsys):
    assert main(["bench", "--restarts", "-1", "--solvers", "pinocchio DLS"]) == 2
    assert "--restarts" in capsys.readouterr().err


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


# ---- equal budget: the peers restart from the refinement's own draws
class _RecordingRng:
    """numpy.random.default_rng that records every uniform draw (the refinement's restarts)."""

    draws: list = []

    def __init__(self, seed=None):
        self._rng = _REAL_RNG(seed)

    def uniform(self, *args, **kwargs):
        out = self._rng.uniform(*args, **kwargs)
        _RecordingRng.draws.append(np.array(out))
        return out

    def __getattr__(self, name):
        return getattr(self._rng, name)


_REAL_RNG = np.random.default_rng


def test_peer_restarts_are_the_refinements_draws(panda, panda_map, monkeypatch):
    """The random postures the refinement restarts from (recorded as it draws them, inside
    the planner) are the ones the equal-budget DLS restarts from, in the same order. (The
    refinement draws them only when its first attempt fails: here the target is out of
    reach.)"""
    p = problems(panda, 1, seed=1, kind="pose")[0]
    far = dataclasses.replace(p, position=np.array([2.0, 0.0, 0.5]))
    monkeypatch.setattr(np.random, "default_rng", _RecordingRng)
    _RecordingRng.draws = []
    map_solve(panda, panda_map, far, RANDOM_ONLY, restarts=5)
    refine_draws = [d for d in _RecordingRng.draws if d.shape == (5, panda.nq)]
    monkeypatch.setattr(np.random, "default_rng", _REAL_RNG)
    assert len(refine_draws) == 1
    assert np.array_equal(restart_postures(panda, panda_map, 5, 0), refine_draws[0])

    starts = []

    def never(robot, problem, start=None):  # a solver that never converges (nor moves)
        q0 = problem.start if start is None else start
        starts.append(q0)
        return PeerRun(np.vstack([q0, q0]), 1e-3, False)

    monkeypatch.setattr(bench, "dls_solve", never)
    res = run_bench(panda, panda_map, ["pose"], 1, 1, ["pinocchio DLS"], restarts=5)
    assert len(starts) == 6  # the first attempt and exactly the 5 restarts
    assert np.array_equal(starts[0], p.start)
    assert np.array_equal(np.array(starts[1:]), refine_draws[0])
    assert res[0].restarts == 5 and res[0].budget == "5 random"
    assert np.isclose(res[0].seconds, 6e-3)  # every attempt's time counts
    # failing every restart keeps the first attempt (here: the start), as the refinement does
    assert np.isclose(res[0].position_error,
                      np.linalg.norm(panda.hand_position(p.start) - p.position))


def test_restarts_stop_at_the_first_that_converges(panda, panda_map):
    p = problems(panda, 1, seed=1)[0]
    starts = restart_postures(panda, panda_map, 4, 0)
    calls = []

    def third(robot, problem, start=None):  # converges from the second restart on
        calls.append(start)
        ok = len(calls) >= 3
        q = problem.posture if ok else start if start is not None else problem.start
        return PeerRun(np.vstack([q, q]), 1e-3, ok)

    path, sec, used = with_restarts(third, panda, p, starts)
    assert used == 2 and len(calls) == 3 and np.isclose(sec, 3e-3)
    assert np.array_equal(calls[2], starts[1])
    # the restart's solution is reached from the problem's start, by a straight joint motion
    assert np.array_equal(path[0], p.start) and np.allclose(path[-1], p.posture)
    assert np.max(np.abs(np.diff(path, axis=0))) <= 0.05 + 1e-12
    assert np.allclose(joint_line(p.start, p.posture), path)


def test_dls_fails_single_start_and_solves_with_the_restart_budget(panda, panda_map):
    """A pose problem single-start DLS misses (pressed against a joint limit): the fifth of
    the refinement's random postures solves it, so a budget of 4 is not enough and 8 is."""
    p = problems(panda, 16, seed=0, kind="pose")[15]
    single = dls_solve(panda, p)
    assert not single.converged
    assert not _result(panda, "1", p, single.path, single.seconds).success_1mm
    res = run_bench(panda, panda_map, ["pose"], 16, 0, ["pinocchio DLS (1 start)"],
                    restarts=8)[15:]
    assert not res[0].success_1mm and res[0].restarts == 0 and res[0].budget == "none"
    for restarts, used, ok in ((4, 4, False), (8, 5, True)):
        path, sec, n = with_restarts(dls_solve, panda, p,
                                     restart_postures(panda, panda_map, restarts, 0))
        r = _result(panda, "dls", p, path, sec, n)
        assert (n, r.success_1mm) == (used, ok)


def test_rows_and_budgets(panda, panda_map):
    assert list(MAP_MODES) == ["map open loop", DESCENT, "map + refinement", RANDOM_ONLY,
                               "exact body"]
    assert "no refinement" in DESCENT and not MAP_MODES[DESCENT]["refine"]
    assert [restart_budget(s, 8) for s in SOLVERS] == [
        "none", "none", "8 map + 8 random", "8 random", "none", "8 random", "none", "8 random",
        "8 random", "8 random"]
    assert restart_budget("map + refinement", 0) == "none"
    solvers = [s for s in SOLVERS if s != "pink"]
    res = run_bench(panda, panda_map, ["position"], 1, 1, solvers, restarts=2)
    rows = summarize_results(res)
    assert [r["solver"] for r in rows] == solvers
    text = format_table(rows)
    budgets = {DESCENT: "none", "map + refinement": "2 map + 2 random",
               RANDOM_ONLY: "2 random", "pinocchio DLS": "2 random",
               "pinocchio DLS (1 start)": "none", "exact body": "none", CHAIN_DLS: "2 random",
               PYTHON_DLS: "2 random"}
    for solver, budget in budgets.items():  # every row says its language and its clock
        assert f"| {solver} | {LANGUAGE[solver]} | CPU (process_time) | {budget} |" in text
    fastest = min((r for r in rows if r["solver"] in FAIR), key=lambda r: r["median_s"])
    assert f"time / {fastest['solver']} |" in text
    assert "Headline: map + refinement: median" in text
    dls = next(r for r in rows if r["solver"] == "pinocchio DLS")
    assert f"| {1e3 * dls['median_s']:.2f} |" in text


def test_random_restarts_only_row_passes_candidates_false(panda, panda_map, monkeypatch):
    """The random-restarts-only row is the planner setting candidates=False (the map's
    candidate postures are never looked up); its time is the plan's CPU time. (The
    refinement restarts only when its first attempt fails: here the target is out of
    reach.)"""
    import cortical.inverse
    import cortical.planner

    seen = []

    class Recording(cortical.planner.Planner):
        def plan(self, *args, **kwargs):
            res = super().plan(*args, **kwargs)
            seen.append((self.settings, res.summary))
            return res

    looked_up = []
    real = cortical.inverse.candidate_postures
    monkeypatch.setattr(cortical.planner, "Planner", Recording)
    monkeypatch.setattr(cortical.inverse, "candidate_postures",
                        lambda *a, **k: looked_up.append(1) or real(*a, **k))
    p = dataclasses.replace(problems(panda, 1, seed=1)[0], position=np.array([2.0, 0.0, 0.5]))
    run = map_solve(panda, panda_map, p, RANDOM_ONLY, restarts=3, seed=0)
    s, summary = seen[-1]
    assert s.candidates is False and s.refine and s.restarts == 3 and s.seed == 0
    assert looked_up == []
    assert run.seconds == summary["plan_cpu_seconds"]
    map_solve(panda, panda_map, p, "map + refinement", restarts=3)
    assert seen[-1][0].candidates is True and looked_up == [1]
    # a refinement whose first attempt converges looks nothing up
    near = problems(panda, 1, seed=1)[0]
    run = map_solve(panda, panda_map, near, "map + refinement", restarts=3)
    assert seen[-1][1]["refine"]["restarts_used"] == 0 and seen[-1][1]["refine"]["converged"]
    assert looked_up == [1]


def test_chain_dls_peer_is_the_refinement_without_the_map(panda):
    """The compiled-DLS peer is one attempt of the refinement's solver from the problem's
    start: its answer reaches the target on exact Pinocchio FK, equals refine's with no
    restarts, and its path is the straight joint motion from the start to that answer."""
    from cortical.inverse import refine
    from cortical.task import TargetSpec

    for p in problems(panda, 4, 3, "pose"):
        run = chain_dls_solve(panda, p)
        q, info = refine(panda, p.start, TargetSpec(p.position, p.rotation),
                         panda.limits_lower, panda.limits_upper)
        assert run.converged == info["converged"]
        np.testing.assert_allclose(run.path[-1], q, atol=1e-12)
        np.testing.assert_allclose(run.path[0], p.start)
        assert np.max(np.abs(np.diff(run.path, axis=0))) <= 0.05 + 1e-12
        if run.converged:
            M = panda.hand_pose(run.path[-1])
            assert np.linalg.norm(M.translation - p.position) < 1e-5


# ---- the OMPL peer's validity checkers (benchmarks/ompl_peer.py)
def _ompl_peer():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import ompl_peer

    return ompl_peer


def _table_scene():
    from pathlib import Path

    from cortical.scene import Scene, parse_obstacles

    task = Path(__file__).resolve().parents[1] / "benchmarks" / "scenes" / "panda" / \
        "003_table.yaml"
    import yaml

    return Scene(parse_obstacles(yaml.safe_load(task.read_text())["obstacles"]))


def test_ompl_core_checker_agrees_with_python_fcl(panda):
    """The OMPL peer's two state checkers give the same yes/no on 300 random postures of a
    table scene (obstacles and self-collision), some free and some not; the core's motion
    answer is python-fcl's on the dense postures 0.01 rad apart (Euclidean, OMPL's)."""
    peer = _ompl_peer()
    geometry, scene = panda.collision_geometry, _table_scene()
    core = peer.StateChecker(geometry, scene, "core")
    fcl = peer.StateChecker(geometry, scene, "fcl")
    rng = np.random.default_rng(7)
    mu = rng.uniform(panda.limits_lower, panda.limits_upper, size=(300, panda.nq))
    a = np.array([core.valid(q) for q in mu])
    b = np.array([fcl.valid(q) for q in mu])
    assert np.array_equal(a, b)
    assert 30 < a.sum() < 270 and core.calls == fcl.calls == 300
    for q0, q1 in zip(mu[:10], mu[10:20], strict=True):
        n = int(np.ceil(np.linalg.norm(q1 - q0) / 0.01))  # OMPL's resolution: Euclidean
        dense = q0 + np.linspace(0, 1, n + 1)[:, None] * (q1 - q0)
        assert core.motion(q0, q1, 0.01) == all(fcl.valid(q) for q in dense)


def test_ompl_peer_plans_clear_paths_with_either_checker(panda):
    """OMPL RRTConnect on the core checker and its motion validator, and on python-fcl with
    OMPL's discrete validator: both paths pass the benchmark's dense check (python-fcl)."""
    peer = _ompl_peer()
    geometry, scene = panda.collision_geometry, _table_scene()
    start = np.array([-0.57578, 0.63857, -0.57643, -1.86412, -0.03584, 2.28904, 0.833])
    target = np.array([0.5926, -0.1423, 0.2221])
    for checker, motion in (("core", "core"), ("core", "discrete"), ("fcl", "discrete")):
        r = peer.plan_rrtconnect(panda, geometry, scene, start, target, time_limit=20.0,
                                 checker=checker, motion=motion)
        assert r.solved and (r.checker, r.motion) == (checker, motion)
        assert (r.motion_checks > 0) == (motion == "core")
        assert r.plan_cpu_seconds > 0 and r.total_seconds >= r.plan_seconds
        traj = peer.path_trajectory(r.postures, panda.joint_names)
        ev = peer.evaluate(panda, geometry, scene, traj, target)
        assert ev["success"], (checker, motion, ev)


# ---- the fair references: the refinement's DLS compiled and in Python, the fastest as reference
def test_python_dls_is_the_compiled_one_in_python(panda):
    """The Python DLS row is the compiled row's iteration without numba: the same answers."""
    from cortical.bench import python_dls_solve

    for p in problems(panda, 3, 5, "pose"):
        a, b = chain_dls_solve(panda, p), python_dls_solve(panda, p)
        assert a.converged == b.converged
        np.testing.assert_allclose(a.path[-1], b.path[-1], atol=1e-8)


def _row(solver, median_ms, ok, kind="position", count=10):
    return {"kind": kind, "solver": solver, "language": LANGUAGE[solver],
            "clock": "CPU (process_time)", "budget": "8 random", "count": count, "ok_1mm": ok,
            "ok_1cm": ok, "median_s": median_ms / 1e3, "p95_s": 2 * median_ms / 1e3,
            "joint_path": 2.0, "hand_ratio": 1.0, "violations": 0, "record_violations": 0,
            "restarted": 0, "restarts": 0}


def test_compare_takes_the_fastest_fair_reference_and_states_the_losses():
    from cortical.bench import compare

    rows = [_row("map + refinement", 4.0, 10), _row(CHAIN_DLS, 0.2, 10),
            _row(PYTHON_DLS, 1.0, 9), _row("pinocchio DLS", 5.0, 10),
            _row("pinocchio DLS (1 start)", 0.1, 8)]  # one start: not a fair reference
    c = compare(rows, "position")
    assert c.reference == CHAIN_DLS and np.isclose(c.ratios["map + refinement"], 20.0)
    assert "20.00x the fastest fair reference" in c.headline
    assert len(c.losses) == 2 and c.losses[0].startswith(f"{CHAIN_DLS} is 20.0x faster")
    assert "Python DLS (the refinement's, no map) is 4.0x faster" in c.losses[1]
    text = format_table(rows)
    assert f"time / {CHAIN_DLS} |" in text and "Where we lose: " in text
    # a planner that wins everywhere states no loss
    assert compare([_row("map + refinement", 1.0, 10), _row("pinocchio DLS", 5.0, 10)],
                   "position").losses == ()


# ---- results files and the tables generated from them (benchmarks/tables.py)
def _benchmarks():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import bench_mbm
    import bench_navigation
    import tables

    return bench_mbm, bench_navigation, tables


def _plan(success, seconds, **extra):
    return {"success": success, "seconds": seconds, "cpu_seconds": 0.9 * seconds,
            "over_cap": False, "clear": success, "reached": True, "mesh_clear": success,
            **extra}


def test_tables_render_the_mbm_results(tmp_path):
    from cortical.bench import json_ready, provenance

    bench_mbm, _, tables = _benchmarks()
    rows = []
    for k, fam in enumerate(("box", "box", "cage")):
        rows.append({"family": fam, "problem": k, "invalid": {}, "mesh_invalid": {},
                     "check_us": {"core_us": 5.0, "fcl_us": 200.0, "free": 0.5},
                     "toolkit": _plan(True, 0.2, fallbacks=[]),
                     "ompl": _plan(True, 0.1, validity_checks=100, motion="core"),
                     "ompl-fcl": _plan(k != 2, 4.0, validity_checks=1000, motion="discrete")})
    planners = ["toolkit", "ompl", "ompl-fcl"]
    doc = {"benchmark": "mbm", "title": "MBM test", "mode": "joint goal", "time_cap": 5.0,
           **provenance(3, {"seconds": {"clock": "wall", "budget": "5 s cap"}}),
           "command": "python benchmarks/bench_mbm.py --limit 1", "planners": planners,
           "ompl_rows": {"ompl": {"checker": "core", "motion": "core"},
                         "ompl-fcl": {"checker": "fcl", "motion": "discrete"}},
           "summary": bench_mbm.summarize(rows, planners)}
    path = tmp_path / "mbm.json"
    path.write_text(json.dumps(json_ready(doc)))
    out = tmp_path / "tables.md"
    assert tables.main([str(path), "-o", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("*Generated by `python benchmarks/tables.py")
    assert "results of `python benchmarks/bench_mbm.py --limit 1`" in text and "seed 3" in text
    assert "| OMPL RRTConnect (`ompl-fcl`) | python-fcl | OMPL discrete | 2/3 | 4.000 |" in text
    assert "| toolkit (WarmPlanner) (`toolkit`) |" in text and "| 2.00 |" in text  # 0.2 / 0.1
    assert "| cage | 1 | 0 | 1/1 | 1/1 | 0/1 |" in text
    assert "collision core 5.0 us, python-fcl 200.0 us (40x)" in text
    assert "Clocks: `seconds`: wall, 5 s cap." in text


def test_tables_render_the_navigation_results(tmp_path):
    from cortical.bench import json_ready, provenance

    _, nav, tables = _benchmarks()
    ev = {"joint_path": 3.0, "hand_path": 1.0, "min_clearance": 0.01}
    rows = [{"robot": "panda", "scene": f"00{k}_table.yaml", "family": "table",
             "toolkit": _plan(True, 0.5, **ev), "ompl": _plan(k == 0, 1.0, **ev)}
            for k in range(2)]
    doc = {"benchmark": "navigation", **provenance(0, {}), "time_cap": 5.0,
           "planners": ["toolkit", "ompl"], "reference": "ompl",
           "ompl_rows": {"ompl": {"checker": "core", "motion": "core"}},
           "results": {"panda": {"summary": nav.summarize(rows, ["toolkit", "ompl"]),
                                 "rows": rows}}}
    path = tmp_path / "navigation.json"
    path.write_text(json.dumps(json_ready(doc)))
    text = tables.render(path)
    assert "| panda (2) | toolkit (task file as it is) | 2/2 | 0.500 |" in text
    assert "(`ompl`: core checker, core motions) | 1/2 | 1.000 |" in text
    assert "| 0.50 |" in text and "| panda | table | 2 | 2 | 1 |" in text


def test_tables_update_rewrites_only_the_generated_blocks(tmp_path):
    """``tables.py --update`` fills each generated block from its results file (named relative
    to the repository), keeps the text around it, gives the same file when run twice, and
    refuses a block without its end marker."""
    import pytest

    from cortical.bench import json_ready, provenance

    _, nav, tables = _benchmarks()
    rows = [{"robot": "ur5", "scene": "000_bin.yaml", "family": "bin",
             "toolkit": _plan(True, 0.5, joint_path=1.0, hand_path=1.0, min_clearance=0.02)}]
    doc = {"benchmark": "navigation", **provenance(0, {}), "time_cap": 5.0,
           "planners": ["toolkit"], "reference": "ompl", "ompl_rows": {},
           "results": {"ur5": {"summary": nav.summarize(rows, ["toolkit"]), "rows": rows}}}
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "nav.json").write_text(json.dumps(json_ready(doc)))
    md = tmp_path / "doc.md"
    md.write_text("# Title\n\nbefore\n<!-- generated: results/nav.json -->\nold table\n"
                  "<!-- end generated -->\nafter\n")
    assert tables.update(md, tmp_path) == 1
    text = md.read_text()
    assert text.startswith("# Title\n\nbefore\n<!-- generated: results/nav.json -->\n")
    assert "old table" not in text and text.endswith("<!-- end generated -->\nafter\n")
    assert "| ur5 (1) | toolkit (task file as it is) | 1/1 |" in text
    assert "`python benchmarks/tables.py results/nav.json`" in text
    tables.update(md, tmp_path)
    assert md.read_text() == text
    md.write_text("<!-- generated: results/nav.json -->\nno end\n")
    with pytest.raises(ValueError, match="without"):
        tables.update(md, tmp_path)
    assert md.read_text() == "<!-- generated: results/nav.json -->\nno end\n"
