"""What a task file gets without asking: the navigation virtual target among obstacles, the
obstacle field on the sphere cover and the self-collision field, and the plan summary that
names every collision.

Maps are small (3000 elements) and trained once per module; the Panda scene is
tasks/panda_pillars.yaml's, the UR5 reaches were found by a seeded search (see UR5_REACHES).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from conftest import ROBOTS, TASKS

from cortical.assemble import build_fields, plan_task
from cortical.check import check_trajectory
from cortical.cli.main import main
from cortical.robot import Robot
from cortical.scene import Scene
from cortical.task import load_task
from cortical.training import train
from cortical.trajectory import Trajectory

ELEMENTS = 3000
DENSE = {"max_link_step": 0.01, "max_joint_step": 0.01}


def _small_map(robot, folder, name):
    cmap = train(robot, robot.map_settings.model_copy(
        update={"elements": ELEMENTS, "postures": 10 * ELEMENTS}))
    path = folder / f"{name}.npz"
    cmap.save(path)
    return cmap, path


@pytest.fixture(scope="module")
def panda_small(panda, tmp_path_factory):
    return _small_map(panda, tmp_path_factory.mktemp("panda_map"), "panda")


@pytest.fixture(scope="module")
def ur5():
    return Robot.from_file(ROBOTS / "ur5.yaml")


@pytest.fixture(scope="module")
def ur5_small(ur5, tmp_path_factory):
    return _small_map(ur5, tmp_path_factory.mktemp("ur5_map"), "ur5")


def _write_task(path, doc):
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _pillars_doc(map_path, **changes):
    """tasks/panda_pillars.yaml's start, target, timing and obstacles, naming the small map:
    only the keys robot, map, start, target, duration, dt, obstacles."""
    src = yaml.safe_load((TASKS / "panda_pillars.yaml").read_text())
    doc = {"robot": str(ROBOTS / "panda.yaml"), "map": str(map_path)}
    doc.update({k: src[k] for k in ("start", "target", "duration", "dt", "obstacles")})
    doc.update(changes)
    return doc


def _check(robot, task, traj):
    return check_trajectory(robot.collision_geometry, Scene(task.obstacles), traj, **DENSE)


# ---------------------------------------------------------------------------- Panda pillars
@pytest.fixture(scope="module")
def pillars(panda, panda_small, tmp_path_factory):
    cmap, path = panda_small
    folder = tmp_path_factory.mktemp("pillars")
    task = load_task(_write_task(folder / "pillars.yaml", _pillars_doc(path)))
    return task, plan_task(task, robot=panda, cmap=cmap)


def test_pillars_with_the_defaults_is_clean_and_reached(panda, pillars):
    task, result = pillars
    assert set(task.raw) == {"robot", "map", "start", "target", "duration", "dt", "obstacles"}
    report = _check(panda, task, result.trajectory)
    assert report.ok, report.summary()
    assert report.min_clearance > 0 and report.min_self_clearance > 0
    # within the README's 1 mm (the small map is enough: the sensed hand and the refinement
    # close the loop on the exact body)
    assert result.summary["final_error"] < 1e-3
    assert result.reached and result.status == "reached"
    assert result.summary["virtual_target"] == "navigation"
    names = [f["name"] for f in result.trajectory.meta["fields"]]
    assert {"target", "obstacles", "self_collision", "posture"} <= set(names)


def test_pillars_without_the_defaults_collides(panda, panda_small, pillars, tmp_path):
    """The same task with the straight virtual target and no obstacle field runs into the
    pillars: the defaults are what avoid them."""
    cmap, path = panda_small
    task = load_task(_write_task(tmp_path / "bare.yaml", _pillars_doc(
        path, virtual_target="straight", fields={"obstacles": {"weight": 0}})))
    result = plan_task(task, robot=panda, cmap=cmap)
    assert result.summary["virtual_target"] == "straight"
    assert "obstacles" not in [f["name"] for f in result.trajectory.meta["fields"]]
    report = _check(panda, task, result.trajectory)
    assert not report.ok and report.collisions and report.min_clearance < 0
    assert any("obstacles[" in other for _, _, other in report.collisions)
    assert result.summary["final_error"] < 1e-3  # it reached, through the pillars


def test_pillars_through_the_cli(panda_small, tmp_path, capsys):
    _, path = panda_small
    task = _write_task(tmp_path / "pillars.yaml", _pillars_doc(path))
    out = tmp_path / "pillars.npz"
    assert main(["plan", str(task), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    lines = text.splitlines()
    assert lines[0].startswith("reached: final hand error")
    assert any(re.match(r"\s+navigation\s+route over \d+ map elements, \d+ grown, \d+ bridge",
                        li) for li in lines), text
    assert re.search(r"^fallbacks: ", text, re.M), text
    assert any(re.match(r"\s+collision check\s+clean;", li) for li in lines), text
    saved = Trajectory.load(out)
    assert saved.meta["status"] == "reached"
    assert saved.meta["collision"]["ok"]
    assert saved.meta["summary"]["virtual_target"] == "navigation"


# ---------------------------------------------------------------------------- which fields
def test_self_collision_weight_zero_removes_the_field(panda, panda_small, tmp_path):
    cmap, path = panda_small
    default = load_task(_write_task(tmp_path / "a.yaml", _pillars_doc(path)))
    names = [f.name for f in build_fields(panda, cmap, default)]
    assert names.count("self_collision") == 1 and "obstacles" in names
    off = load_task(_write_task(tmp_path / "b.yaml", _pillars_doc(
        path, fields={"self_collision": {"weight": 0}})))
    fields = build_fields(panda, cmap, off)
    assert "self_collision" not in [f.name for f in fields]
    assert all(f.weight != 0 for f in fields)
    assert [f.name for f in fields] == [n for n in names if n != "self_collision"]


def test_task_without_obstacles_has_no_obstacle_field_and_a_straight_target(
        panda, panda_small, tmp_path):
    cmap, path = panda_small
    doc = _pillars_doc(path)
    del doc["obstacles"]
    task = load_task(_write_task(tmp_path / "free.yaml", doc))
    names = [f.name for f in build_fields(panda, cmap, task)]
    assert "obstacles" not in names and "posture" not in names
    assert "self_collision" in names  # on by default, obstacles or not
    result = plan_task(task, robot=panda, cmap=cmap)
    assert result.summary["virtual_target"] == "straight"
    assert "navigation" not in result.summary and not result.routes


# ---------------------------------------------------------------------------- UR5 self-collision
# UR5 reaches without obstacles (start posture [rad], target position [m]), found by a seeded
# search on this module's 3000-element map: 60 trials, start and target posture uniform in the
# robot file's joint box (numpy default_rng(0)), each kept when python-fcl finds the start free
# of self-collision, the target the hand position at the other posture; plans with
# fields: {self_collision: {weight: 0}} self-collided in 10 of them (with the smooth descent;
# 21 with the explicit one). Values rounded.
UR5_REACHES = {
    # trial 5: forearm / wrist 3 at t = 0.74 s of the descent (planned time), -42 mm, without
    # the field; with it, reached and 8 mm clear
    "descent": ([-0.6, -2.518, -2.292, 0.505, -1.265, 1.081], [-0.0193, -0.5905, 0.5571]),
    # trial 7: forearm / wrist 2, -45 mm, without the field; with it the straight descent
    # stops short and the refinement that would collide is rejected; the navigation reaches
    "refinement": ([-0.536, -0.834, 1.182, 2.715, -2.419, 1.439], [-0.1085, 0.0227, 0.1799]),
}


def _ur5_doc(map_path, case, **changes):
    start, target = UR5_REACHES[case]
    doc = {"robot": str(ROBOTS / "ur5.yaml"), "map": str(map_path), "start": start,
           "target": {"position": target}, "duration": 2.0, "dt": 0.01}
    doc.update(changes)
    return doc


def _ur5_plan(ur5, ur5_small, folder, case, **changes):
    cmap, path = ur5_small
    task = load_task(_write_task(folder / f"{case}.yaml", _ur5_doc(path, case, **changes)))
    result = plan_task(task, robot=ur5, cmap=cmap)
    return task, result, _check(ur5, task, result.trajectory)


def _descent_end(result) -> float:
    """Planned time [s] of the last descent step (what follows is the refinement's motion)."""
    return float(result.planned.times[result.summary["steps"]])


def _planned_time(result, t: float) -> float:
    """The planned time [s] of the executed trajectory's time t (its point of the path)."""
    tr = result.trajectory
    return float(np.interp(t, tr.times, tr.planned_times))


@pytest.fixture(scope="module")
def ur5_off(ur5, ur5_small, tmp_path_factory):
    """The 'descent' reach with the self-collision field off."""
    return _ur5_plan(ur5, ur5_small, tmp_path_factory.mktemp("ur5_off"), "descent",
                     fields={"self_collision": {"weight": 0}})


def test_ur5_reach_self_collides_without_the_field(ur5, ur5_off):
    task, result, report = ur5_off
    assert ur5.collision_geometry.self_distance(np.asarray(task.start)).distance > 0
    assert "self_collision" not in [f["name"] for f in result.trajectory.meta["fields"]]
    assert report.self_collisions and report.min_self_clearance < 0
    assert not report.collisions  # no obstacles: it is the arm against itself
    first = min(t for t, _, _ in report.self_collisions)
    assert _planned_time(result, first) < _descent_end(result)  # the descent runs into the arm


@pytest.mark.parametrize("case", sorted(UR5_REACHES))
def test_ur5_defaults_avoid_self_collision(ur5, ur5_small, tmp_path, case):
    """With the task file's defaults (straight virtual target, self-collision field on) the
    whole trajectory, the final refinement's motion included, is free of self-collision; the
    'descent' reach is reached, the 'refinement' one is reached or honestly reported short
    (navigation reaches both: test_ur5_navigation_avoids_self_collision)."""
    (tmp_path / "off").mkdir()
    _, off, off_report = _ur5_plan(ur5, ur5_small, tmp_path / "off", case,
                                   fields={"self_collision": {"weight": 0}})
    # without the field the reach collides, or (its refinement's motion rejected because it
    # would collide) does not reach
    assert off_report.self_collisions or not off.reached
    task, result, report = _ur5_plan(ur5, ur5_small, tmp_path, case)
    assert result.summary["virtual_target"] == "straight"
    assert "self_collision" in [f["name"] for f in result.trajectory.meta["fields"]]
    if case == "descent":
        assert result.reached and result.summary["final_error"] < 1e-3
    else:  # the straight descent stops short; a refinement that would collide is rejected
        assert result.reached or "collides" in result.summary["refine"]["rejected"]
    descent = result.planned
    n = result.summary["steps"]
    descent = Trajectory(descent.times[:n + 1], descent.postures[:n + 1], descent.joint_names)
    assert not _check(ur5, task, descent).self_collisions  # the field keeps the descent free
    assert not report.self_collisions, (
        f"self-collisions {report.self_collisions} (descent ends at "
        f"t = {_descent_end(result):.2f} s; refinement {result.summary.get('refine')})")
    assert report.ok and report.min_self_clearance > 0


@pytest.mark.parametrize("case", sorted(UR5_REACHES))
def test_ur5_navigation_avoids_self_collision(ur5, ur5_small, tmp_path, case):
    """virtual_target: navigation without obstacles: the route runs over free elements, which
    are free of self-collision, and the descent that follows it gets most of the way."""
    task, result, report = _ur5_plan(ur5, ur5_small, tmp_path, case,
                                     virtual_target="navigation")
    assert result.summary["virtual_target"] == "navigation"
    assert result.reached and result.summary["final_error"] < 1e-3
    assert report.ok and not report.self_collisions and report.min_self_clearance > 0
    end = result.planned.postures[result.summary["steps"]]
    target = task.targets[0].position
    start = np.asarray(task.start)
    # the descent alone closes most of the distance (the refinement only finishes)
    assert np.linalg.norm(ur5.hand_position(end) - target) < \
        0.3 * np.linalg.norm(ur5.hand_position(start) - target)


# ---------------------------------------------------------------------------- the summary
def test_cli_summary_names_self_collisions_and_the_true_clearance(ur5, ur5_small, ur5_off,
                                                                   tmp_path, capsys):
    _, path = ur5_small
    _, _, report = ur5_off
    task = _write_task(tmp_path / "off.yaml", _ur5_doc(
        path, "descent", fields={"self_collision": {"weight": 0}}))
    out = tmp_path / "off.npz"
    assert main(["plan", str(task), "-o", str(out)]) == 1  # colliding
    text = capsys.readouterr().out
    found = re.findall(r"self-collision from t = (\d+\.\d{3}) s: (\S+) / (\S+)", text)
    assert found, text
    expected = [(f"{t:.3f}", a, b) for t, a, b in report.self_collisions[:5]]
    assert found[:len(expected)] == expected
    m = re.search(r"to itself (-\d+\.\d) mm", text)
    assert m, text
    assert float(m.group(1)) == pytest.approx(1000 * report.min_self_clearance, abs=0.051)
    assert float(m.group(1)) < 0
    assert "COLLIDING" in text and "status: colliding" in text
    saved = Trajectory.load(out)
    assert saved.meta["status"] == "colliding"
    assert saved.meta["collision"]["self_collisions"]
