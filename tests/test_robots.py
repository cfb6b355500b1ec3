"""Every shipped robot file loads, trains a small map, and plans to a reachable target."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cortical.accuracy import evaluate
from cortical.fields import JointLimitField, TargetField
from cortical.planner import Planner, PlannerSettings
from cortical.robot import Robot
from cortical.task import TargetSpec
from cortical.training import train

ROBOTS = sorted((Path(__file__).resolve().parents[1] / "robots").glob("*.yaml"))


@pytest.mark.parametrize("path", ROBOTS, ids=[p.stem for p in ROBOTS])
def test_robot_file_trains_and_plans(path):
    robot = Robot.from_file(path)
    assert robot.nq >= 2 and robot.sensor_names[:3] == ("x", "y", "z")
    for name, posture in robot.postures.items():
        assert robot.within_limits(posture), name
    small = robot.map_settings.model_copy(update={
        "elements": 150, "postures": 3000, "epochs": 1, "batch": 256, "neighbours": 16,
        "fit_postures": 600, "holdout": 200})
    cmap = train(robot, small)
    ev = evaluate(cmap, robot, count=200)
    assert np.isfinite(ev["median"]) and ev["median"] < robot.reach
    rng = np.random.default_rng(3)
    start = next(iter(robot.postures.values())) if robot.postures else \
        0.5 * (robot.lower + robot.upper)
    goal = robot.hand_position(robot.sample(1, rng)[0])
    fields = [TargetField(1.0), JointLimitField(robot.lower, robot.upper, 1.0)]
    res = Planner(robot, cmap, fields, PlannerSettings(duration=1.0, hold=0.5)).plan(
        start, [TargetSpec(goal)])
    assert res.summary["final_error"] < 1e-3
    assert res.summary["within_limits"]
