"""Joint velocity, acceleration and jerk limits: the robot file, the time parameterization, the
exported files and the checks."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROBOTS, TASKS

from cortical.assemble import plan_task
from cortical.cli.main import main
from cortical.errors import SpecError
from cortical.planner import Planner, PlannerSettings
from cortical.robot import Robot
from cortical.task import TargetSpec, load_task
from cortical.timing import (
    Limits,
    TimingSettings,
    finite_differences,
    kinematic_report,
    parameterize,
    path_length,
)
from cortical.trajectory import Trajectory, meta_path

KINDS = ("velocity", "acceleration", "jerk")


# ---------------------------------------------------------------------------- robot files
def test_panda_ships_frankas_published_limits(panda):
    assert panda.velocity_limit.tolist() == [2.175] * 4 + [2.61] * 3
    assert panda.acceleration_limit.tolist() == [15, 7.5, 10, 12.5, 15, 20, 20]
    assert panda.jerk_limit.tolist() == [7500, 3750, 5000, 6250, 7500, 10000, 10000]
    assert panda.motion_limits["given"] == ["velocity", "acceleration", "jerk"]


def test_velocity_defaults_to_the_urdf_and_the_rest_to_documented_defaults(planar3):
    from cortical.spec import DEFAULT_ACCELERATION, DEFAULT_JERK

    urdf = planar3.model.velocityLimit[planar3._v_index]
    assert np.array_equal(planar3.velocity_limit, urdf) and np.all(urdf > 0)
    assert np.all(planar3.acceleration_limit == DEFAULT_ACCELERATION)
    assert np.all(planar3.jerk_limit == DEFAULT_JERK)
    assert planar3.motion_limits["given"] == []


def _robot_file(tmp_path, limits) -> Path:
    doc = yaml.safe_load((ROBOTS / "planar2.yaml").read_text())
    doc["urdf"] = str((ROBOTS / doc["urdf"]).resolve())
    doc["limits"] = limits
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_limits_keys_one_number_a_list_and_errors(tmp_path):
    r = Robot.from_file(_robot_file(tmp_path, {"velocity": 1.5, "acceleration": [3, 4]}))
    assert r.velocity_limit.tolist() == [1.5, 1.5]
    assert r.acceleration_limit.tolist() == [3, 4]
    with pytest.raises(SpecError) as e:
        Robot.from_file(_robot_file(tmp_path, {"jerk": [1, 2, 3]}))
    assert e.value.key == "limits.jerk" and "2 numbers" in str(e.value)
    with pytest.raises(SpecError) as e:
        Robot.from_file(_robot_file(tmp_path, {"acceleration": -1}))
    assert "limits.acceleration" in str(e.value)
    with pytest.raises(SpecError) as e:
        Robot.from_file(_robot_file(tmp_path, {"snap": 1}))
    assert "snap" in str(e.value)


# ---------------------------------------------------------------------------- parameterization
def _wavy_path(n_joints=3, seed=0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 1, 300)[:, None]
    a, f = rng.uniform(0.3, 1.0, n_joints), rng.uniform(0.5, 2.0, n_joints)
    return a * np.sin(np.pi * f * s) + 0.5 * s


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_timed_path_is_within_every_limit_from_rest_to_rest_on_the_path(planar3, seed):
    limits = Limits.of(planar3)
    path = _wavy_path(seed=seed)
    timed = parameterize(path, limits, TimingSettings(rate=500.0))
    assert np.allclose(np.diff(timed.times), 1 / 500.0)
    assert np.allclose(timed.positions[0], path[0]) and np.allclose(timed.positions[-1], path[-1])
    assert np.allclose(timed.velocities[[0, -1]], 0.0)
    traj = Trajectory(timed.times, timed.positions, planar3.joint_names)
    report = kinematic_report(traj, limits)
    assert report.ok, report.summary()
    assert max(report.max_ratio(k) for k in KINDS) > 0.9  # it uses the limits, not a crawl
    # on the path: every timed posture is within 2 mrad of the polyline of the input
    dense = np.concatenate([path[:-1] + u * np.diff(path, axis=0)
                            for u in np.linspace(0, 1, 20)[:, None, None]])
    gap = np.min(np.linalg.norm(timed.positions[:, None] - dense[None], axis=2), axis=1)
    assert gap.max() < 2e-3
    assert np.all(np.diff(timed.s) >= -1e-12) and timed.s[-1] == pytest.approx(
        path_length(path)[-1], rel=1e-6)


def test_compiled_timing_that_does_not_converge_falls_back_to_the_uniform_slowdown(
        planar3, monkeypatch):
    """The compiled solver's local tightening may leave a sample over a limit after its
    passes (an MBM path did, by 1.018x): the timing then takes the reference's uniform slowdown,
    says so (``solver``), and stays within every limit."""
    import cortical.timing as timing
    from cortical.errors import TrajectoryError

    limits = Limits.of(planar3)
    path = _wavy_path(seed=1)
    assert parameterize(path, limits, TimingSettings(rate=500.0)).solver == "compiled"

    def fails(*args, **kwargs):
        raise TrajectoryError("the timed path still exceeds a limit")

    monkeypatch.setattr(timing, "_parameterize_compiled", fails)
    timed = parameterize(path, limits, TimingSettings(rate=500.0))
    assert timed.solver == "toppra"
    report = kinematic_report(Trajectory(timed.times, timed.positions, planar3.joint_names),
                              limits)
    assert report.ok, report.summary()


def test_jerk_limit_comes_from_the_moving_average(planar3):
    """TOPP-RA alone switches the acceleration at once; the filter bounds the jerk."""
    limits = Limits.of(planar3)
    path = _wavy_path(seed=3)
    plain = parameterize(path, limits, TimingSettings(jerk=False))
    smooth = parameterize(path, limits, TimingSettings(jerk=True))
    jerk = {name: kinematic_report(Trajectory(t.times, t.positions, planar3.joint_names),
                                   limits).max_ratio("jerk") for name, t in
            (("plain", plain), ("smooth", smooth))}
    assert jerk["plain"] > 2.0 and jerk["smooth"] <= 1.0 + 1e-6
    assert smooth.duration >= plain.duration


def test_scale_plans_for_a_fraction_of_the_limits(planar3):
    limits = Limits.of(planar3)
    timed = parameterize(_wavy_path(seed=4), limits, TimingSettings(scale=0.5))
    rep = kinematic_report(Trajectory(timed.times, timed.positions, planar3.joint_names), limits)
    assert all(rep.max_ratio(k) <= 0.5 + 1e-6 for k in KINDS)


# ---------------------------------------------------------------------------- the position box
def _min_jerk(tau):
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def _limit_path(robot, kind: str, joint: int, upper: bool, seed: int = 0) -> np.ndarray:
    """A path of the kind the descent makes next to a limit (301 postures from 'ready', each
    clipped to the URDF box as the descent clips its steps). "ramp": a min-jerk reach whose
    ``joint`` aims 0.4 rad past a limit, so it arrives there moving, stays on it for the last
    third and ends on it; "middle": ``joint`` swings a quarter past a limit and back, so it
    sits on the limit in the middle of the path."""
    lo, hi = robot.limits_lower, robot.limits_upper
    rng = np.random.default_rng(seed)
    q0 = robot.posture("ready")
    goal = q0 + 0.6 * (rng.uniform(lo + 0.3, hi - 0.3) - q0)
    tau = np.linspace(0.0, 1.0, 301)
    q = q0 + (goal - q0) * _min_jerk(tau)[:, None]
    limit = hi[joint] if upper else lo[joint]
    if kind == "ramp":
        target = limit + (0.4 if upper else -0.4)
        q[:, joint] = q0[joint] + (target - q0[joint]) * _min_jerk(tau)
    else:
        q[:, joint] = q0[joint] + 1.25 * (limit - q0[joint]) * np.sin(np.pi * tau)
    return np.clip(q, lo, hi)


LIMIT_CASES = [("ramp", 6, True), ("ramp", 1, True), ("ramp", 5, False), ("middle", 1, True),
               ("middle", 6, False)]


def _outside(q, lower, upper) -> float:
    """How far postures (T, N) get outside [lower, upper] [rad] (negative: inside)."""
    return float(np.max(np.maximum(lower - q, q - upper)))


@pytest.mark.parametrize("kind,joint,upper", LIMIT_CASES)
def test_timed_path_stays_in_the_position_box_next_to_a_limit(panda, kind, joint, upper):
    """The cubic spline through such a path overshoots the limit between the postures (by up
    to 1.8 mrad on the benchmark's plans); the timed path stays in the box, ends exactly on
    the path's last posture, within the motion limits."""
    limits = Limits.of(panda)
    lo, hi = panda.limits_lower, panda.limits_upper
    path = _limit_path(panda, kind, joint, upper)
    on = np.flatnonzero(path[:, joint] == (hi[joint] if upper else lo[joint]))
    assert len(on) > 50 and (on[-1] == len(path) - 1) == (kind == "ramp")
    # the case is hard: the plain spline (no position box given) leaves the box
    plain = parameterize(path, Limits(limits.joint_names, limits.velocity, limits.acceleration,
                                      limits.jerk))
    assert _outside(plain.positions, lo, hi) > 1e-4
    timed = parameterize(path, limits)
    assert _outside(timed.positions, lo, hi) <= 1e-12
    assert np.array_equal(timed.positions[0], path[0])
    assert np.array_equal(timed.positions[-1], path[-1])  # the plan's result, exactly
    assert np.allclose(timed.velocities[[0, -1]], 0.0)
    report = kinematic_report(Trajectory(timed.times, timed.positions, panda.joint_names),
                              limits)
    assert report.ok, report.summary()
    assert report.max_ratio("acceleration") > 0.9  # still at the limits, not a crawl
    assert timed.duration < 1.05 * plain.duration
    # the path itself is in the box (not the final rounding guard), and so is the sampled,
    # averaged motion before it
    from cortical.timing import _once, _path_class, _slopes, _thin

    pts, s = _thin(path, 0.01)
    slopes, keep_lo, keep_hi, kinks = _slopes(s, pts, lo, hi)
    assert np.array_equal(keep_lo, lo) and np.array_equal(keep_hi, hi)
    curve = _path_class()(s, pts, slopes, s[kinks])
    assert _outside(curve(np.linspace(0.0, s[-1], 200_001)), lo, hi) <= 1e-12
    inf = np.full(panda.nq, np.inf)
    raw = _once(curve, float(s[-1]), limits, 1000.0, True, (-inf, inf))
    assert _outside(raw.positions, lo, hi) <= 1e-12
    # away from the limit the path is the spline (C2): only the pieces next to it change
    from scipy.interpolate import CubicSpline

    same = np.all(slopes == CubicSpline(s, pts)(s, 1), axis=1)
    assert 0.5 < same.mean() < 1.0


def test_position_limits_come_from_the_robot_and_are_kept_when_scaled(panda):
    limits = Limits.of(panda)
    assert np.array_equal(limits.lower, panda.limits_lower)
    assert np.array_equal(limits.upper, panda.limits_upper)
    half = limits.scaled(0.5)
    assert np.array_equal(half.lower, limits.lower) and np.array_equal(half.upper, limits.upper)
    assert np.array_equal(half.velocity, 0.5 * limits.velocity)
    plain = Limits(limits.joint_names, limits.velocity, limits.acceleration, limits.jerk)
    assert plain.lower is None and "lower" not in plain.to_dict()
    with pytest.raises(ValueError, match="both"):
        Limits(limits.joint_names, limits.velocity, limits.acceleration, limits.jerk,
               lower=limits.lower)
    with pytest.raises(ValueError, match="lower <= upper"):
        Limits(limits.joint_names, limits.velocity, limits.acceleration, limits.jerk,
               limits.upper, limits.lower)


def test_postures_outside_the_box_widen_it_for_them_only(planar3):
    """A foreign path (another planner's) a little outside the box: the timed path goes no
    further out than its postures do, and stays in the box on the other joints."""
    limits = Limits.of(planar3)
    path = _wavy_path(seed=1)
    lo = limits.lower.copy()
    hi = np.maximum(limits.upper, path.max(0) + 0.5)
    hi[0] = path[:, 0].max() - 0.01  # joint 0: the path is 10 mrad past its upper limit
    boxed = Limits(limits.joint_names, limits.velocity, limits.acceleration, limits.jerk, lo,
                   hi)
    timed = parameterize(path, boxed)
    assert timed.positions[:, 0].max() <= path[:, 0].max() + 1e-12
    assert _outside(timed.positions[:, 1:], lo[1:], hi[1:]) <= 1e-12
    assert kinematic_report(Trajectory(timed.times, timed.positions, planar3.joint_names),
                            limits).ok


def test_finite_differences_of_a_cubic():
    t = np.linspace(0, 2, 201)
    q = (t**3)[:, None]
    d = finite_differences(t, q)
    tv, v = d["velocity"]
    assert np.allclose(v[:, 0], 3 * tv**2, atol=1e-3)
    assert np.allclose(d["jerk"][1], 6.0, atol=1e-6)
    same = finite_differences(np.array([0.0, 1.0, 1.0]), np.array([[0.0], [1.0], [2.0]]))
    assert np.isinf(same["velocity"][1]).any()


# ---------------------------------------------------------------------------- files
def _timed_traj(planar3):
    timed = parameterize(_wavy_path(seed=5), Limits.of(planar3), TimingSettings(rate=200.0))
    n = len(timed.times)
    return Trajectory(timed.times, timed.positions, planar3.joint_names,
                      planar3.hand_position(timed.positions), np.zeros((n, 3)), np.zeros(n),
                      {"status": "reached", "seed": 7}, velocities=timed.velocities,
                      accelerations=timed.accelerations, planned_times=2 * timed.times)


def test_csv_reads_with_pandas_numpy_and_csv_defaults(planar3, tmp_path):
    pd = pytest.importorskip("pandas")
    traj = _timed_traj(planar3)
    path = traj.save(tmp_path / "t.csv")
    joints = list(planar3.joint_names)
    header = ["t", *joints, "hand_x", "hand_y", "hand_z", *[f"vel_{j}" for j in joints],
              *[f"acc_{j}" for j in joints], "planned_t"]
    frame = pd.read_csv(path)
    assert list(frame.columns) == header and len(frame) == len(traj)
    assert np.allclose(frame[[f"vel_{j}" for j in joints]].to_numpy(), traj.velocities)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (len(traj), len(header))
    rows = list(csv.reader(path.open()))
    assert rows[0] == header and all(len(r) == len(header) for r in rows)
    assert "#" not in path.read_text()
    meta = json.loads(meta_path(path).read_text())
    assert meta["seed"] == 7
    back = Trajectory.load(path)
    assert back.meta == traj.meta and np.array_equal(back.accelerations, traj.accelerations)
    assert np.array_equal(back.planned_times, traj.planned_times)


def test_csv_of_earlier_versions_with_a_comment_line_still_reads(tmp_path):
    p = tmp_path / "old.csv"
    p.write_text('t,joint1,joint2\n0,0.1,0.2\n1,0.2,0.3\n# cortical: {"seed": 3}\n')
    tr = Trajectory.load(p)
    assert tr.meta == {"seed": 3} and tr.velocities is None


def test_json_is_a_joint_trajectory(planar3, tmp_path):
    traj = _timed_traj(planar3)
    path = traj.save(tmp_path / "t.json")
    doc = json.loads(path.read_text())
    assert doc["joint_names"] == list(planar3.joint_names)
    assert len(doc["points"]) == len(traj)
    for k in (0, len(traj) // 2, len(traj) - 1):
        p = doc["points"][k]
        assert p["positions"] == traj.postures[k].tolist()
        assert p["velocities"] == traj.velocities[k].tolist()
        assert p["accelerations"] == traj.accelerations[k].tolist()
        d = p["time_from_start"]
        assert 0 <= d["nanosec"] < 10**9
        assert d["sec"] + 1e-9 * d["nanosec"] == pytest.approx(traj.times[k], abs=1e-9)
    back = Trajectory.load(path)
    assert np.array_equal(back.velocities, traj.velocities) and back.meta == traj.meta
    doc.pop("cortical")  # a foreign JointTrajectory: the times come from time_from_start
    path.write_text(json.dumps(doc))
    foreign = Trajectory.load(path)
    assert np.allclose(foreign.times, traj.times, atol=1e-9) and foreign.hand is None


# ---------------------------------------------------------------------------- check
def test_check_flags_a_too_fast_csv_and_names_joint_kind_and_time(tmp_path, capsys):
    task = TASKS / "planar2_reach.yaml"
    t = np.linspace(0, 1, 101)
    fast = tmp_path / "fast.csv"
    q1 = 1.2 * np.sin(2 * np.pi * t)  # peak 7.5 rad/s, the URDF allows 2
    fast.write_text("t,joint1,joint2\n" + "".join(f"{a},{b},0.5\n" for a, b in zip(t, q1,
                                                                                   strict=True)))
    assert main(["check", str(task), str(fast)]) == 1
    out = capsys.readouterr().out
    assert "EXCEEDS LIMITS" in out and "OVER LIMIT: joint1 velocity" in out
    assert "OVER LIMIT: joint2" not in out
    slow = tmp_path / "slow.csv"
    q = 0.1 * np.sin(2 * np.pi * t / 10)
    slow.write_text("t,joint1,joint2\n" + "".join(f"{10 * a},{b},0.5\n" for a, b in zip(
        t, q, strict=True)))
    assert main(["check", str(task), str(slow), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kinematics"]["ok"] and doc["kinematics"]["velocity"]["max_ratio"] < 1


# ---------------------------------------------------------------------------- the planner
@pytest.fixture(scope="module")
def shipped_maps(planar2_map, planar3_map, panda_map):
    return {"planar2": planar2_map, "planar3": planar3_map, "panda": panda_map}


def test_every_shipped_task_exports_a_trajectory_within_the_limits(shipped_maps, tmp_path,
                                                                    capsys):
    robots = {}
    for path in sorted(TASKS.glob("*.yaml")):
        if path.name.startswith("_"):
            continue
        task = load_task(path)
        name = task.robot_file.stem
        robot = robots.setdefault(name, Robot.from_file(task.robot_file))
        res = plan_task(task, robot=robot, cmap=shipped_maps[name])
        out = res.trajectory.save(tmp_path / f"{path.stem}.csv")
        back = Trajectory.load(out)
        assert back.velocities is not None and back.accelerations is not None
        rep = kinematic_report(back, Limits.of(robot))
        assert rep.ok, f"{path.name}: {rep.violations()}"
        assert np.all(back.postures >= robot.limits_lower), path.name
        assert np.all(back.postures <= robot.limits_upper), path.name
        assert res.summary["within_motion_limits"]
        assert np.allclose(np.diff(back.times), 1 / task.rate)
        if path.name == "panda_shelf.yaml":  # the check verb says the same of the file
            assert main(["check", str(path), str(out), "--json", "--no-self"]) in (0, 1)
            assert json.loads(capsys.readouterr().out)["kinematics"]["ok"], path.name


def test_a_trajectory_over_a_limit_is_not_reported_reached(planar2, planar2_map):
    start = planar2.posture("home")
    target = planar2.hand_position(start + np.array([0.8, -0.6]))
    fast = PlannerSettings(duration=0.3, hold=0.3, max_step=0.5,
                           timing=TimingSettings(mode="planned"))
    from cortical.fields import TargetField

    res = Planner(planar2, planar2_map, [TargetField()], fast).plan(start, [TargetSpec(target)])
    assert res.summary["final_error"] <= fast.tolerance  # the hand got there ...
    assert not res.reached and res.status == "exceeds_limits"  # ... too fast
    assert "exceeds the" in res.summary["message"]
    timed = Planner(planar2, planar2_map, [TargetField()],
                    PlannerSettings(duration=0.3, hold=0.3, max_step=0.5)).plan(
        start, [TargetSpec(target)])
    assert timed.reached and timed.summary["within_motion_limits"]
    assert timed.summary["duration"] > 0.3  # slower than asked: the limits rule


def test_planned_timing_is_kept_per_sample(planar3, planar3_map):
    task = load_task(TASKS / "planar3_reach.yaml")
    res = plan_task(task, robot=planar3, cmap=planar3_map)
    tr, planned = res.trajectory, res.planned
    assert len(planned) == res.summary["steps"] + 1
    assert np.all(np.diff(tr.planned_times) >= 0)
    assert tr.planned_times[0] == 0 and tr.planned_times[-1] <= planned.times[-1] + 1e-9
    # where the executed motion is at planned time tp, the descent was there at tp
    k = len(tr) // 2
    j = np.searchsorted(planned.times, tr.planned_times[k])
    near = planned.postures[max(j - 1, 0): j + 1]
    assert np.min(np.linalg.norm(near - tr.postures[k], axis=1)) < 0.02


# ---------------------------------------------------------------------------- smooth descent
def _zigzags(postures):
    d = np.diff(postures, axis=0)
    n = np.linalg.norm(d, axis=1)
    c = np.sum(d[1:] * d[:-1], axis=1) / np.maximum(n[1:] * n[:-1], 1e-12)
    return int(np.sum((c < 0.5) & (n[1:] > 1e-3) & (n[:-1] > 1e-3)))


def test_descent_does_not_go_back_and_forth_on_open_reaches(panda, panda_map):
    """Random reaches of the Panda with no obstacle: the smooth step keeps the hand near the
    line's length with no zig-zag; the explicit step on the same reaches does zig-zag."""
    task = load_task(TASKS / "panda_reach.yaml")
    rng = np.random.default_rng(0)
    goals = [panda.hand_position(rng.uniform(panda.lower, panda.upper)) for _ in range(11)]
    ratios, zig_smooth, zig_explicit = [], 0, 0
    for k in (1, 3, 5, 6, 9, 10):
        t = task.replace(targets=(TargetSpec(goals[k]),))
        res = plan_task(t, robot=panda, cmap=panda_map)
        ratios.append(res.summary["path_ratio"])
        zig_smooth += _zigzags(res.planned.postures)
        old = plan_task(t, robot=panda, cmap=panda_map, smooth=False)
        zig_explicit += _zigzags(old.planned.postures)
    assert max(ratios) < 1.15, ratios
    assert zig_smooth <= 2 and zig_explicit > 10 * max(zig_smooth, 1)


def test_refinement_is_blended_into_the_descent_not_appended(planar3, planar3_map):
    task = load_task(TASKS / "planar3_reach.yaml")
    res = plan_task(task, robot=planar3, cmap=planar3_map, hold=0.0)
    info = res.summary["refine"]
    assert info and info.get("blended"), info  # no hold: the refinement has work to do
    planned = res.planned
    assert len(planned) == res.summary["steps"] + 1  # no extra segment
    assert res.summary["final_error"] < 1e-4
    steps = np.abs(np.diff(planned.postures, axis=0)).max(1)
    assert steps.max() <= task.max_step + 1e-9
    old = plan_task(task, robot=planar3, cmap=planar3_map, hold=0.0, smooth=False)
    assert len(old.planned) > old.summary["steps"] + 1  # the old way: a segment appended


def test_replay_plays_the_parameterized_timing(planar3, planar3_map, tmp_path):
    from test_replay import commands

    from cortical.replay import export_html

    res = plan_task(load_task(TASKS / "planar3_reach.yaml"), robot=planar3, cmap=planar3_map)
    traj = res.trajectory
    assert traj.duration < 0.5 * res.planned.duration  # the limits allow a faster motion
    html = export_html(traj, tmp_path / "r.html", planar3)
    anim = [c for c in commands(html.read_text()) if c["type"] == "set_animation"][0]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    keys = {t["name"]: t for t in clips["/meshcat/cortical/markers/hand"]["tracks"]}
    times = np.array([k["time"] for k in keys[".position"]["keys"]])
    assert times[-1] == pytest.approx(traj.duration)
    assert np.all(np.isin(np.round(times, 9), np.round(traj.times, 9)))


def test_export_gives_a_foreign_csv_velocities_and_accelerations(tmp_path, capsys):
    src = tmp_path / "other.csv"
    t = np.linspace(0.0, 1.0, 51)
    src.write_text("t,joint1,joint2\n" + "".join(f"{a},{a * a},{1 - a}\n" for a in t))
    out = tmp_path / "other.json"
    assert main(["export", str(src), str(out)]) == 0
    assert "central differences" in capsys.readouterr().out
    back = Trajectory.load(out)
    np.testing.assert_allclose(back.velocities[1:-1, 0], 2 * t[1:-1], atol=1e-9)
    np.testing.assert_allclose(back.velocities[:, 1], -1.0, atol=1e-9)
    np.testing.assert_allclose(back.accelerations[2:-2, 0], 2.0, atol=1e-6)


def test_the_demos_embedded_panda_has_the_shipped_limits(panda, tmp_path):
    from cortical.cli.demo import DEMO_ROBOT

    path = tmp_path / "panda.yaml"
    path.write_text(DEMO_ROBOT.format(elements=10, postures=10))
    demo = Robot.from_file(path)
    for k in KINDS:
        assert np.array_equal(getattr(demo, f"{k}_limit"), getattr(panda, f"{k}_limit")), k


def test_plan_plots_add_the_timing_figure(planar3, planar3_map, tmp_path):
    from cortical.figures import write_plan_plots

    res = plan_task(load_task(TASKS / "planar3_reach.yaml"), robot=planar3, cmap=planar3_map)
    written = write_plan_plots(planar3, planar3_map, res.trajectory, [], tmp_path)
    assert [w.name for w in written] == ["sticks.png", "timing.png"]
    assert written[1].stat().st_size > 20_000


def test_timed_path_passes_the_waypoints_it_is_asked_to_keep(panda):
    """A path down to a waypoint and back up (a pick), sampled finely as the descent does:
    the thinning (postures 0.01 rad apart) would cut the corner; with the waypoint's index
    kept, the timed motion passes it to within the jerk filter's micro-radians, within the
    motion limits."""
    limits = Limits.of(panda)
    ready = panda.posture("ready")
    corner = ready + np.array([0.0, 0.3, 0.0, -0.2, 0.0, 0.4, 0.0])
    away = ready + np.array([0.35, 0.1, 0.0, 0.05, 0.0, 0.1, 0.0])
    s = np.linspace(0.0, 1.0, 203)[:, None]
    path = np.vstack([ready + s * (corner - ready), corner + s[1:] * (away - corner)])
    k = 202  # the corner
    cut = parameterize(path, limits)
    kept = parameterize(path, limits, keep=[k])
    miss = np.min(np.linalg.norm(cut.positions - corner, axis=1))
    hit = np.min(np.linalg.norm(kept.positions - corner, axis=1))
    assert miss > 1e-3 and hit < 1e-4, (miss, hit)
    report = kinematic_report(Trajectory(kept.times, kept.positions, panda.joint_names),
                              limits)
    assert report.ok, report.summary()


# ---------------------------------------------------------------------------- compiled solver
def _sines_path(robot, seed: int, still=()) -> np.ndarray:
    """400 postures from 'ready', every joint a sum of three random sines (all 7 joints
    moving at once, with turns); the joints ``still`` never move."""
    rng = np.random.default_rng(seed)
    q0 = robot.posture("ready")
    t = np.linspace(0.0, 1.0, 400)[:, None, None]
    amp, freq = rng.uniform(0.05, 0.3, (1, 3, 7)), rng.uniform(0.3, 2.0, (1, 3, 7))
    phase = rng.uniform(0, 2 * np.pi, (1, 3, 7))
    q = q0 + np.sum(amp * (np.sin(2 * np.pi * freq * t + phase) - np.sin(phase)), axis=1)
    q[:, list(still)] = q0[list(still)]
    return np.clip(q, robot.limits_lower, robot.limits_upper)


def _corner_path(robot) -> tuple[np.ndarray, list[int]]:
    """Down to a corner and away from it (a pick), the corner kept: (postures, keep)."""
    ready = robot.posture("ready")
    corner = ready + np.array([0.0, 0.3, 0.0, -0.2, 0.0, 0.4, 0.0])
    away = ready + np.array([0.35, 0.1, 0.0, 0.05, 0.0, 0.1, 0.0])
    s = np.linspace(0.0, 1.0, 203)[:, None]
    return np.vstack([ready + s * (corner - ready), corner + s[1:] * (away - corner)]), [202]


SPLINE_CASES = ["random0", "random1", "random2", "corner", "still", "ramp_limit",
                "middle_limit"]


def _spline_case(robot, name: str) -> tuple[np.ndarray, list[int]]:
    if name.startswith("random"):
        return _sines_path(robot, int(name[-1])), []
    if name == "corner":
        return _corner_path(robot)
    if name == "still":  # joints 2 and 4 never move: q' = q'' = 0 for them all along
        return _sines_path(robot, 3, still=(2, 4)), []
    kind = name.split("_")[0]
    return _limit_path(robot, kind, 1, True), []


@pytest.mark.parametrize("name", SPLINE_CASES)
def test_compiled_topp_matches_toppra_on_the_same_spline(panda, name):
    """The compiled TOPP-RA and the toppra package on the same path, grid and limits: the
    same duration (within 2 %) and the same path velocity at every grid point."""
    from cortical import topp
    from cortical.timing import _grid, _path_class, _slopes, _stages, _thin, _toppra

    limits = Limits.of(panda)
    path, keep = _spline_case(panda, name)
    pts, s = _thin(path, 0.01, keep)
    slopes, _, _, kinks = _slopes(s, pts, limits.lower, limits.upper)
    length = float(s[-1])
    grid = _grid(length, s[kinks])
    ones = np.ones(len(grid))
    x, k = topp.topp(_stages(topp.hermite_curve(s, pts, slopes), grid, limits, ones, ones))
    ref_grid, ref_sd, _ = _toppra(_path_class()(s, pts, slopes, s[kinks]), length, limits)
    assert np.array_equal(ref_grid, grid)
    sd = np.sqrt(x)

    def duration(v):
        return float(np.sum(2 * np.diff(grid) / np.maximum(v[1:] + v[:-1], 1e-12)))

    assert duration(sd) == pytest.approx(duration(ref_sd), rel=0.02)
    assert np.max(np.abs(sd - ref_sd)) < 1e-3 * np.max(ref_sd)
    assert sd[0] == 0.0 and sd[-1] == 0.0 and np.all(k[:, 0] == 0.0)
    assert np.all(x <= k[:, 1] + 1e-12)


@pytest.mark.parametrize("name", SPLINE_CASES)
def test_compiled_timing_is_within_the_limits_from_rest_to_rest(panda, name):
    limits = Limits.of(panda)
    path, keep = _spline_case(panda, name)
    timed = parameterize(path, limits, keep=keep)
    assert np.array_equal(timed.positions[0], path[0])
    assert np.array_equal(timed.positions[-1], path[-1])
    assert np.all(timed.velocities[[0, -1]] == 0.0) and np.all(timed.accelerations[[0, -1]] == 0)
    # at rest: the first and last steps move no more than the acceleration limit allows
    dt = timed.times[1]
    for step in (timed.positions[1] - timed.positions[0],
                 timed.positions[-1] - timed.positions[-2]):
        assert np.all(np.abs(step) <= limits.acceleration * dt**2 + 1e-12)
    assert np.allclose(np.diff(timed.times), 1e-3)
    report = kinematic_report(Trajectory(timed.times, timed.positions, panda.joint_names),
                              limits)
    assert report.ok, report.summary()
    assert max(report.max_ratio(k) for k in KINDS[:2]) > 0.99  # at the limits
    assert _outside(timed.positions, limits.lower, limits.upper) <= 1e-12
    ref = parameterize(path, limits, TimingSettings(solver="toppra"), keep=keep)
    assert ref.duration * 0.95 <= timed.duration <= ref.duration + 1e-3


def test_compiled_timing_tightens_the_limits_where_they_are_exceeded_only(panda):
    """On the corner the samples between the grid points exceed a limit: toppra's reference
    slows the whole motion down, the compiled solver tightens the limits at a few grid points
    next to the samples over them, and the motion is faster."""
    limits = Limits.of(panda)
    path, keep = _corner_path(panda)
    ref = parameterize(path, limits, TimingSettings(solver="toppra"), keep=keep)
    timed = parameterize(path, limits, keep=keep)
    from cortical.timing import _grid

    grid = _grid(path_length(path)[-1], ())
    assert ref.slowdown > 1.02 and timed.slowdown == 1.0
    assert timed.passes >= 2 and 0 < timed.tightened < 0.05 * len(grid)
    assert timed.duration < 0.98 * ref.duration
    assert kinematic_report(Trajectory(timed.times, timed.positions, panda.joint_names),
                            limits).ok


@pytest.mark.parametrize("name", ["random0", "corner", "ramp_limit"])
def test_the_jerk_bound_costs_a_few_percent_of_the_duration(panda, name):
    limits = Limits.of(panda)
    path, keep = _spline_case(panda, name)
    plain = parameterize(path, limits, TimingSettings(jerk=False), keep=keep)
    smooth = parameterize(path, limits, keep=keep)
    rep = {n: kinematic_report(Trajectory(t.times, t.positions, panda.joint_names), limits)
           for n, t in (("plain", plain), ("smooth", smooth))}
    assert rep["plain"].max_ratio("jerk") > 1.2 and rep["smooth"].ok  # the bound is needed
    assert plain.duration <= smooth.duration <= 1.03 * plain.duration


def test_compiled_kernels_match_the_plain_numpy_and_scipy(panda):
    from cortical import topp
    from cortical.timing import _box, _path_class, _sample, _slopes, _thin

    limits = Limits.of(panda)
    path = _sines_path(panda, 5)
    pts, s = _thin(path, 0.01)
    slopes, _, _, kinks = _slopes(s, pts, limits.lower, limits.upper)
    plain = _path_class()(s, pts, slopes, s[kinks])
    curve = topp.hermite_curve(s, pts, slopes)
    at = np.r_[np.linspace(0.0, s[-1], 5001), s]
    at.sort()
    out = [np.empty((len(at), 7)) for _ in range(3)]
    topp.curve_at(curve, at, *out)
    for order in range(3):
        np.testing.assert_allclose(out[order], plain(at, order), rtol=0, atol=1e-9)
    # the sampling of a solution, the moving average and the finite differences
    grid = np.linspace(0.0, s[-1], 400)
    x = np.sin(np.pi * grid / s[-1]) ** 2 * 4.0
    mine, ref = topp.sample_motion(grid, x, 1000.0), _sample(plain, grid, np.sqrt(x), 1000.0)
    for a, b in zip(mine, ref[1:], strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    q = plain(mine[0])
    first, last = q[0], q[-1]
    np.testing.assert_allclose(topp.moving_average(q, 7, first, last), _box(q, 7, first, last),
                               rtol=0, atol=1e-10)
    times = np.arange(len(q)) / 1000.0
    ratios = topp.peak_ratios(q, 1000.0, limits.velocity, limits.acceleration, limits.jerk)
    for kind, r in zip(KINDS, ratios, strict=True):
        fd = np.max(np.abs(finite_differences(times, q)[kind][1]) / getattr(limits, kind), 1)
        np.testing.assert_allclose(r, fd, rtol=1e-6, atol=1e-9)


def test_the_solver_is_one_of_the_two(planar3):
    with pytest.raises(ValueError, match="solver"):
        TimingSettings(solver="fast")
    a = parameterize(_wavy_path(seed=6), Limits.of(planar3), TimingSettings(solver="toppra"))
    b = parameterize(_wavy_path(seed=6), Limits.of(planar3))
    assert a.passes == 1 and b.slowdown == 1.0
    assert b.duration == pytest.approx(a.duration, rel=0.05)


@pytest.mark.parametrize("kind,joint,upper", LIMIT_CASES)
def test_compiled_motion_stays_in_the_position_box_before_the_rounding_guard(panda, kind,
                                                                              joint, upper):
    """The compiled solver's sampled, averaged motion is in the box by itself (as toppra's
    is, in the test above): the final clip takes off rounding only."""
    from cortical import topp
    from cortical.timing import _grid, _once_compiled, _slopes, _stages, _thin

    limits = Limits.of(panda)
    lo, hi = panda.limits_lower, panda.limits_upper
    path = _limit_path(panda, kind, joint, upper)
    pts, s = _thin(path, 0.01)
    slopes, _, _, kinks = _slopes(s, pts, lo, hi)
    curve = topp.hermite_curve(s, pts, slopes)
    grid = _grid(float(s[-1]), s[kinks])
    ones = np.ones(len(grid))
    inf = np.full(panda.nq, np.inf)
    raw, s_raw = _once_compiled(curve, grid, _stages(curve, grid, limits, ones, ones), 1000.0,
                                4, pts[0], pts[-1], (-inf, inf))
    assert _outside(raw.positions, lo, hi) <= 1e-12
    assert np.all(np.diff(s_raw) >= 0) and s_raw[-1] == s[-1]


@pytest.mark.parametrize("name", ["random1", "corner", "still", "middle_limit"])
def test_newtons_controllable_set_is_the_pairwise_eliminations(panda, name):
    """Every step of the backward pass: Newton's greatest controllable x against the full
    Fourier-Motzkin elimination over all pairs of bands."""
    from cortical import topp
    from cortical.timing import _grid, _slopes, _stages, _thin

    limits = Limits.of(panda)
    path, keep = _spline_case(panda, name)
    pts, s = _thin(path, 0.01, keep)
    slopes, _, _, kinks = _slopes(s, pts, limits.lower, limits.upper)
    grid = _grid(float(s[-1]), s[kinks])
    ones = np.ones(len(grid))
    st = _stages(topp.hermite_curve(s, pts, slopes), grid, limits, ones, ones)
    _, k = topp.topp(st)
    bands = np.empty((4, 15))
    fast, full = [], []
    for i in range(len(grid) - 1):
        topp._stage_bands(st, i, 0.0, k[i + 1, 1], bands)
        fast.append(topp._x_max_newton(bands, st.xmax[i]))
        full.append(topp._x_max(bands, st.xmax[i]))
    np.testing.assert_allclose(fast, full, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(fast, k[:-1, 1], rtol=0, atol=0)
