"""Bad trajectory input and outputs: one clear line naming the file, the row / column / key and
what was expected, exit 2 (``cortical check``, ``export``, ``replay``); and ``cortical check``
against the joint position limits (exit 1 when outside them)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from cortical.check import check_trajectory, densify, position_report
from cortical.cli.main import main
from cortical.errors import CorticalError, OutputError, SpecError, TrajectoryError
from cortical.geometry import RobotGeometry
from cortical.robot import Robot
from cortical.trajectory import Trajectory

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
JOINTS = ("joint1", "joint2")


@pytest.fixture(scope="module")
def planar2():
    return Robot.from_file(ROBOTS / "planar2.yaml")


@pytest.fixture()
def task(tmp_path):
    """A planar2 task without a map or obstacles (for ``cortical check``)."""
    doc = {"robot": str(ROBOTS / "planar2.yaml"), "start": "home", "hand": "exact",
           "target": {"position": [1.0, 1.0, 0.0]}, "duration": 1.0, "dt": 0.01,
           "obstacles": []}
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def good(n: int = 5) -> Trajectory:
    t = np.linspace(0.0, 1.0, n)
    return Trajectory(t, np.c_[0.1 * t, 1.0 + 0.1 * t], JOINTS)


def run(capsys, argv, status=2):
    """Run the CLI in-process; check the exit status; for status 2, that stderr is one line
    without a traceback. Returns (stderr, stdout)."""
    capsys.readouterr()
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == status, (out, err)
    assert "Traceback" not in err
    if status == 2:
        assert len(err.strip().splitlines()) == 1, err
    return err.strip(), out


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def joint_trajectory(points) -> dict:
    return {"joint_names": list(JOINTS),
            "points": [{"positions": [0.1, 0.2], "time_from_start": {"sec": s, "nanosec": ns}}
                       for s, ns in points]}


# ----------------------------------------------------------------- 5: --max-link-step inf
@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "0", "-1"])
def test_check_rejects_a_non_finite_or_non_positive_link_step(tmp_path, task, capsys, value):
    traj = good().save(tmp_path / "good.npz")
    err, _ = run(capsys, ["check", task, traj, f"--max-link-step={value}"])
    assert "--max-link-step: expected a positive finite distance [m]" in err


def test_library_rejects_an_infinite_link_step(planar2):
    geom = RobotGeometry(planar2)
    with pytest.raises(SpecError, match="positive finite max_link_step"):
        check_trajectory(geom, None, good(), max_link_step=math.inf)
    with pytest.raises(SpecError, match="positive finite max_link_step"):
        densify(geom, good().times, good().postures, math.inf)
    densify(geom, good().times, good().postures, 0.01)  # max_joint_step inf: no bound, fine


# ----------------------------------------------------------------- 6: position limits
def test_check_reports_joint_position_limits(tmp_path, task, capsys, planar2):
    far = write(tmp_path / "far.csv", "t,joint1,joint2\n0,100,1\n0.5,100,1\n1,100,1\n")
    _, out = run(capsys, ["check", task, far], status=1)
    assert "joint position limits: EXCEEDS LIMITS" in out
    hi = planar2.limits_upper[0]
    assert f"OVER LIMIT: joint1 position 100 outside [{-hi:.6g}, {hi:.6g}] at t = 0.000 s" in out
    assert "joint2 position" not in out
    # the worst sample and its time; the columns in another order
    late = write(tmp_path / "late.csv", "t,joint2,joint1\n0,1,0\n0.5,1,-3.5\n1,1,-3.3\n")
    _, out = run(capsys, ["check", task, late, "--json"], status=1)
    doc = json.loads(out)["positions"]
    assert doc["ok"] is False and doc["joints"] == list(JOINTS)
    assert doc["violations"] == [["joint1", -3.5, -hi, hi, 0.5]]
    assert doc["worst"][0] == -3.5 and doc["time"][0] == 0.5
    # within the limits (to 1e-9 rad): exit 0; --no-limits skips the check
    edge = write(tmp_path / "edge.csv", f"t,joint1,joint2\n0,{float(hi) - 1e-3!r},1\n"
                 f"1,{float(hi) + 5e-10!r},1\n")
    _, out = run(capsys, ["check", task, edge], status=0)
    assert "joint position limits: within limits" in out
    _, out = run(capsys, ["check", task, far, "--no-limits"], status=0)
    assert "position limits" not in out


def test_position_report(planar2):
    t = np.array([0.0, 1.0, 2.0])
    q = np.array([[0.0, 1.0], [4.0, 1.0], [3.5, -4.0]])
    rep = position_report(Trajectory(t, q, JOINTS), planar2)
    assert not rep.ok
    assert [(j, v, tt) for j, v, _, _, tt in rep.violations()] == [("joint1", 4.0, 1.0),
                                                                  ("joint2", -4.0, 2.0)]
    assert position_report(good(), planar2).ok
    with pytest.raises(TrajectoryError, match="missing"):
        position_report(Trajectory(t, q, ("a", "b")), planar2)


# ----------------------------------------------------------------- 7: equal times
def test_repeated_times_are_refused_in_every_format(tmp_path, task, capsys):
    csv = write(tmp_path / "dup.csv", "t,joint1,joint2\n0,0,1\n0,0.1,1.1\n")
    err, _ = run(capsys, ["check", task, csv])
    assert f"{csv}: times must strictly increase (row 2, line 3: t = 0.0 s repeats" in err
    err, _ = run(capsys, ["export", csv, tmp_path / "o.json"])
    assert "times must strictly increase (row 2, line 3" in err
    js = tmp_path / "dup.json"
    js.write_text(json.dumps(joint_trajectory([(0, 0), (1, 0), (1, 0)])))
    with pytest.raises(TrajectoryError, match=r"strictly increase \(row 3, points\[2\]"):
        Trajectory.load(js)
    old = tmp_path / "old.json"  # the earlier layout
    old.write_text(json.dumps({"times": [0, 0], "postures": [[0, 1], [0, 1]],
                               "joint_names": list(JOINTS)}))
    with pytest.raises(TrajectoryError, match=r"strictly increase \(row 2, times\[1\]"):
        Trajectory.load(old)
    npz = tmp_path / "dup.npz"
    np.savez(npz, times=np.array([0.0, 0.5, 0.5]), postures=np.zeros((3, 2)),
             joint_names=np.array(JOINTS))
    err, _ = run(capsys, ["export", npz, tmp_path / "o.csv"])
    assert f"{npz}: times must strictly increase (row 3, times[2]" in err
    dec = write(tmp_path / "dec.csv", "t,joint1,joint2\n0,0,1\n1,0,1\n0.5,0,1\n")
    with pytest.raises(TrajectoryError, match="row 3, line 4: t = 0.5 s comes after t = 1.0 s"):
        Trajectory.load(dec)


# ----------------------------------------------------------------- 10: duplicate columns
def test_duplicate_columns_and_joint_names(tmp_path, capsys):
    csv = write(tmp_path / "dupcol.csv", "t,joint1,joint1\n0,0,1\n0.1,0.1,1.1\n")
    err, _ = run(capsys, ["export", csv, tmp_path / "dc.json"])
    assert f"{csv}: line 1: duplicate column joint1 (columns 2 and 3)" in err
    assert not (tmp_path / "dc.json").exists()
    js = tmp_path / "dup.json"
    doc = joint_trajectory([(0, 0), (1, 0)])
    doc["joint_names"] = ["joint1", "joint1"]
    js.write_text(json.dumps(doc))
    with pytest.raises(TrajectoryError, match="duplicate joint name joint1"):
        Trajectory.load(js)


# ----------------------------------------------------------------- 11: bad time_from_start
@pytest.mark.parametrize("points,needle", [
    ([(-1, 0), (0, 5)], "points[0].time_from_start.sec: negative seconds"),
    ([(0, 0), (0, 5_000_000_000)], "points[1].time_from_start.nanosec: nanosec must be in "
                                   "0..999999999, got 5000000000"),
    ([(0, -1), (1, 0)], "points[0].time_from_start.nanosec: nanosec must be in 0..999999999"),
    ([(0, 0), (0.5, 0)], "points[1].time_from_start.sec: expected a whole number, got 0.5"),
])
def test_time_from_start_is_validated(tmp_path, capsys, points, needle):
    js = tmp_path / "t.json"
    js.write_text(json.dumps(joint_trajectory(points)))
    err, _ = run(capsys, ["export", js, tmp_path / "o.csv"])
    assert f"{js}: {needle}" in err


# ----------------------------------------------------------------- 21: folders
def test_folders_instead_of_trajectory_files(tmp_path, capsys):
    folder = tmp_path / "tr"
    folder.mkdir()
    src = good().save(tmp_path / "good.npz")
    err, _ = run(capsys, ["export", folder, tmp_path / "o.csv"])
    assert f"{folder}: is a folder, expected a trajectory file (.csv, .json, .npz)" in err
    err, _ = run(capsys, ["export", src, folder])
    assert f"{folder}: output path is a folder, expected a trajectory file (.csv, .json, .npz)" \
        in err
    with pytest.raises(OutputError, match="is a folder"):
        good().save(tmp_path)


# ----------------------------------------------------------------- 22: short rows, no rows
def test_short_row_and_header_only_csv(tmp_path, capsys):
    rows = "".join(f"{0.1 * k!r},0,1,2\n" for k in range(18))
    short = write(tmp_path / "short.csv", "t,joint1,joint2,planned_t\n" + rows + "1.9,0\n")
    err, _ = run(capsys, ["export", short, tmp_path / "o.json"])
    assert f"{short}: line 20: expected 4 values (one per header column), got 2" in err
    long = write(tmp_path / "long.csv", "t,joint1,joint2\n0,0,1\n1,0,1,7\n")
    with pytest.raises(TrajectoryError, match="line 3: expected 3 values"):
        Trajectory.load(long)
    only = write(tmp_path / "only.csv", "t,joint1,joint2\n")
    err, _ = run(capsys, ["export", only, tmp_path / "o.json"])
    assert f"{only}: no samples" in err
    word = write(tmp_path / "word.csv", "t,joint1,joint2\n0,0,1\n1,abc,1\n")
    with pytest.raises(TrajectoryError, match="line 3: CSV holds a non-number in column "
                                              "joint1: 'abc'"):
        Trajectory.load(word)


# ----------------------------------------------------------------- 25: replay names the file
def test_replay_errors_name_the_trajectory_and_robot_files(tmp_path, capsys):
    nometa = write(tmp_path / "nometa.csv", "t,joint1,joint2\n0,0,1\n1,0.1,1\n")
    err, _ = run(capsys, ["replay", nometa, "--html", tmp_path / "r.html"])
    assert f"{nometa}: the trajectory does not name its robot" in err
    bad = write(tmp_path / "badjoint.csv", "t,jointQ,joint2\n0,0,1\n1,0.1,1\n")
    robot = ROBOTS / "planar2.yaml"
    err, _ = run(capsys, ["replay", bad, "--robot", robot, "--html", tmp_path / "r.html"])
    assert err.startswith(f"cortical replay: error: {bad}: trajectory joints ['jointQ', "
                          "'joint2'] are not the robot's")
    assert f"(robot file {robot})" in err


# ----------------------------------------------------------------- 26: unwritable folder
def test_csv_output_errors_name_the_requested_file(tmp_path, capsys, monkeypatch):
    src = good().save(tmp_path / "good.npz")
    locked = tmp_path / "imm"
    locked.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p) == locked
                        else real(p, mode, **kw))
    err, _ = run(capsys, ["export", src, locked / "o.csv"])
    assert err == (f"cortical export: error: {locked / 'o.csv'}: output folder '{locked}' is "
                   "not writable")
    monkeypatch.undo()
    blocked = tmp_path / "o.csv.meta.json"  # the sidecar's name taken by a folder
    blocked.mkdir()
    with pytest.raises(CorticalError) as e:
        good().save(tmp_path / "o.csv")
    assert e.value.file == str(tmp_path / "o.csv")
    assert "cannot write its metadata sidecar 'o.csv.meta.json'" in str(e.value)
