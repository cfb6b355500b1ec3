"""Dense collision checks of trajectories, and the ``cortical check`` verb (issue 4)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from cortical.check import check_trajectory, densify, thin
from cortical.cli.main import main
from cortical.errors import TrajectoryError
from cortical.geometry import RobotGeometry
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles
from cortical.trajectory import Trajectory

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
SPHERE = [{"type": "sphere", "radius": 0.05, "position": [0.5, 0.0, 0.0]}]


@pytest.fixture(scope="module")
def planar2():
    robot = Robot.from_file(ROBOTS / "planar2.yaml")
    return robot, RobotGeometry(robot)


def _sweep(robot):
    """Two samples whose link 1 clears the sphere at both ends but sweeps through it."""
    return Trajectory(np.array([0.0, 1.0]), np.array([[-0.5, 0.2], [0.5, 0.2]]),
                      robot.joint_names)


def test_planted_collision_between_two_samples_is_found(planar2):
    robot, geom = planar2
    scene = Scene(parse_obstacles(SPHERE))
    traj = _sweep(robot)
    for mu in traj.postures:  # both samples are clear
        assert geom.scene_distance(mu, scene).distance > 0.1
        assert geom.collides(mu, scene) == []
    report = check_trajectory(geom, scene, traj, max_link_step=0.01)
    assert not report.ok
    assert report.collisions and report.collisions[0][1:] == ("link1", "obstacles[0] (sphere)")
    t_hit = report.collisions[0][0]
    assert 0.0 < t_hit < 0.5          # enters before the middle of the sweep
    assert report.min_clearance == pytest.approx(-0.09, abs=2e-3)  # box half-width + radius
    assert 0.4 < report.min_clearance_time < 0.6
    assert report.checked_postures > 100
    d = report.to_dict()
    assert d["status"] == "colliding" and d["collisions"][0][1] == "link1"
    # without densification the two samples alone would miss it
    coarse = check_trajectory(geom, scene, traj, max_link_step=100.0, max_joint_step=100.0)
    assert coarse.ok and coarse.checked_postures == 2


def test_finely_sampled_trajectories_are_thinned_but_still_caught(planar2):
    """At 1 kHz most samples are within the check's bound of the last checked one."""
    robot, geom = planar2
    t = np.linspace(0.0, 1.0, 1001)
    q = np.c_[-0.5 + t, np.full_like(t, 0.2)]
    keep = thin(geom, q, 0.01, 0.01)
    assert keep[0] == 0 and keep[-1] == 1000 and 20 < len(keep) < 300
    for a, b in zip(keep[:-1], keep[1:], strict=True):  # no skipped sample moved too far
        assert np.abs(q[a:b + 1] - q[a]).max() <= 0.01 + 1e-12
        assert max(geom.motion_bound(d) for d in q[a:b + 1] - q[a]) <= 0.01 + 1e-12
    scene = Scene(parse_obstacles(SPHERE))
    report = check_trajectory(geom, scene, Trajectory(t, q, robot.joint_names))
    assert not report.ok and report.checked_postures < 300
    assert report.collisions[0][1:] == ("link1", "obstacles[0] (sphere)")


def test_densify_bounds_the_motion_of_every_link_point(planar2):
    robot, geom = planar2
    rng = np.random.default_rng(0)
    postures = robot.sample(6, rng)
    times, dense = densify(geom, np.arange(6.0), postures, 0.02)
    # corners of both link boxes, moved by exact forward kinematics
    corners = np.array([[x, y, 0.0] for x in (0.0, 1.0) for y in (-0.04, 0.04)])

    def points(mu):
        q1, q2 = mu
        out = []
        for c in corners:
            R1 = np.array([[math.cos(q1), -math.sin(q1)], [math.sin(q1), math.cos(q1)]])
            R12 = np.array([[math.cos(q1 + q2), -math.sin(q1 + q2)],
                            [math.sin(q1 + q2), math.cos(q1 + q2)]])
            out.append(R1 @ c[:2])                         # link 1
            out.append(R1 @ [1.0, 0.0] + R12 @ c[:2])      # link 2
        return np.array(out)

    steps = [np.max(np.linalg.norm(points(b) - points(a), axis=1))
             for a, b in zip(dense[:-1], dense[1:], strict=True)]
    assert max(steps) <= 0.02 + 1e-12
    assert np.all(np.diff(times) >= 0) and times[-1] == 5.0


def test_clean_trajectory_reports_analytic_clearance(planar2):
    robot, geom = planar2
    scene = Scene(parse_obstacles([{"type": "sphere", "radius": 0.1, "position": [0.5, 0.5, 0]}]))
    traj = Trajectory(np.array([0.0, 1.0]), np.array([[-0.2, -2.0], [0.0, -2.0]]),
                      robot.joint_names)
    report = check_trajectory(geom, scene, traj)
    assert report.ok and report.collisions == [] and report.self_collisions == []
    # closest at q1 = 0: the sphere is 0.5 - 0.04 above link 1's top face
    assert report.min_clearance == pytest.approx(0.5 - 0.04 - 0.1, abs=1e-6)
    assert report.min_clearance_time == pytest.approx(1.0)


def test_joint_names_are_mapped_and_mismatches_rejected(planar2):
    robot, geom = planar2
    scene = Scene(parse_obstacles(SPHERE))
    traj = _sweep(robot)
    swapped = Trajectory(traj.times, traj.postures[:, ::-1], tuple(reversed(robot.joint_names)))
    assert check_trajectory(geom, scene, swapped).to_dict() | {"seconds": 0} == \
        check_trajectory(geom, scene, traj).to_dict() | {"seconds": 0}
    wrong = Trajectory(traj.times, traj.postures, ("joint1", "elbow"))
    with pytest.raises(TrajectoryError, match=r"missing \['joint2'\], unexpected \['elbow'\]"):
        check_trajectory(geom, scene, wrong)


def test_panda_self_collision_is_reported():
    robot = Robot.from_file(ROBOTS / "panda.yaml")
    geom = RobotGeometry(robot)
    ready = robot.postures["ready"]
    folded = np.array([-0.29, 1.04, -1.56, -2.92, -0.55, 0.73, -2.37])
    traj = Trajectory(np.array([0.0, 1.0]), np.array([ready, folded]), robot.joint_names)
    report = check_trajectory(geom, None, traj, max_link_step=0.05)
    assert not report.ok and report.collisions == []
    assert any({a, b} == {"panda_link1", "panda_link7"} for _, a, b in report.self_collisions)
    assert report.min_self_clearance < 0 and math.isinf(report.min_clearance)


def _task(tmp_path, obstacles):
    doc = {"robot": str(ROBOTS / "planar2.yaml"), "start": "home", "hand": "exact",
           "target": {"position": [1.0, 1.0, 0.0]}, "duration": 1.0, "dt": 0.01,
           "obstacles": obstacles}
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_cli_check_exit_codes_on_a_foreign_csv(tmp_path, planar2, capsys):
    robot, _ = planar2
    csv = tmp_path / "other_tool.csv"
    csv.write_text("t,joint2,joint1\n0.0,0.2,-0.5\n1.0,0.2,0.5\n")  # columns in another order
    assert main(["check", str(_task(tmp_path, SPHERE)), str(csv)]) == 1
    out = capsys.readouterr().out
    assert "colliding" in out and "COLLISION at t = " in out and "link1" in out
    far = [{"type": "sphere", "radius": 0.05, "position": [-1.5, -1.5, 0.0]}]
    assert main(["check", str(_task(tmp_path, far)), str(csv)]) == 0
    assert "clear" in capsys.readouterr().out
    bad = tmp_path / "bad.csv"
    bad.write_text("t,shoulder,elbow\n0.0,0.1,0.2\n")
    assert main(["check", str(_task(tmp_path, far)), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "missing" in err and str(bad) in err


def test_cli_plan_writes_a_colliding_trajectory_marked_and_exits_1(tmp_path, capsys):
    # link 1 sweeps through the sphere on its way from 'home' (q1 = 0) to q1 ~ 1
    sphere = [{"type": "sphere", "radius": 0.05, "position": [0.35, 0.2, 0.0]}]
    doc = {"robot": str(ROBOTS / "planar2.yaml"), "start": [0.0, 1.5707963], "hand": "exact",
           "target": {"position": [-0.45, 1.3, 0.0]}, "duration": 1.0, "dt": 0.01,
           "obstacles": sphere,
           "fields": {"obstacles": {"weight": 0.0}}}  # no obstacle field: it collides
    task = tmp_path / "sweep.yaml"
    task.write_text(yaml.safe_dump(doc))
    out = tmp_path / "sweep.json"
    assert main(["plan", str(task), "-o", str(out)]) == 1
    traj = Trajectory.load(out)
    assert traj.meta["status"] == "colliding"
    assert traj.meta["collision"]["ok"] is False
    assert traj.meta["collision"]["collisions"][0][1] == "link1"
    assert main(["check", str(task), str(out)]) == 1
    capsys.readouterr()
