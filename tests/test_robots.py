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


# Per-robot bounds for a 300-element map of the robot file's settings (seed 0): the held-out
# median hand error, and the median final error of five reaches with the sensed hand and no
# refinement, both in % of the robot's reach. Measured (2026-12-17): panda 9.0 / 3.3, planar2
# 4.0 / 1.4, planar3 0.5 / 0.2, ur5 7.1 / 2.1, xarm7 20.1 / 1.5, z1 3.7 / 0.4; a map whose
# sensory prototypes are shuffled is at 1.9x its bound or more.
BOUNDS = {"panda": (13, 6), "planar2": (6, 3), "planar3": (1, 1), "ur5": (11, 5),
          "xarm7": (30, 4), "z1": (6, 2),
          # ur3 6.2 / 0.7, ur10 6.5 / 1.4, kinova 8.9 / 0.0, baxter 8.6 / 0.5, so100 3.0 / 0.9,
          # so101 3.3 / 1.4, double pendulum 0.3 / 0.0, pr2 3.9 / 0.0, tiago 2.2 / 1.0,
          # talos arm 3.4 / 1.2
          "ur3": (10, 3), "ur10": (10, 4), "kinova": (14, 2), "baxter": (13, 2),
          "so100": (5, 2), "so101": (5, 3), "double_pendulum": (1, 1), "pr2": (6, 1),
          "tiago": (4, 3), "talos_arm": (6, 3), "romeo": (7, 3),  # romeo 4.0 / 0.7
          "panda_mbm": (13, 6)}  # the panda with its fingers open: the same hand kinematics


def test_every_shipped_robot_has_bounds():
    assert {p.stem for p in ROBOTS} == set(BOUNDS)


@pytest.mark.parametrize("path", ROBOTS, ids=[p.stem for p in ROBOTS])
def test_robot_file_trains_and_plans(path):
    from cortical.map import CorticalMap

    robot = Robot.from_file(path)
    assert robot.nq >= 2 and robot.sensor_names[:3] == ("x", "y", "z")
    for name, posture in robot.postures.items():
        assert robot.within_limits(posture), name
    small = robot.map_settings.model_copy(update={
        "elements": 300, "postures": 6000, "epochs": 1, "batch": 256, "neighbours": 16,
        "fit_postures": 6000, "holdout": 500})
    cmap = train(robot, small, self_clearance=False)  # the cover is tested elsewhere
    accuracy, reach = BOUNDS[path.stem]
    ev = evaluate(cmap, robot, count=200)
    assert 100 * ev["median"] / robot.reach < accuracy
    # the bound tells a broken map: shuffled sensory prototypes are far outside it
    perm = np.random.default_rng(0).permutation(cmap.size)
    broken = CorticalMap(cmap.motor, cmap.sensory[perm], cmap.variance, None, cmap.meta)
    assert 100 * evaluate(broken, robot, count=200)["median"] / robot.reach > 1.5 * accuracy
    start = next(iter(robot.postures.values())) if robot.postures else \
        0.5 * (robot.lower + robot.upper)
    fields = [TargetField(1.0), JointLimitField(robot.lower, robot.upper, 1.0)]
    errors = []
    for seed in range(3, 8):
        goal = robot.hand_position(robot.sample(1, np.random.default_rng(seed))[0])
        plain = PlannerSettings(duration=1.0, hold=0.5, refine=False, hand="sensed")
        res = Planner(robot, cmap, fields, plain).plan(start, [TargetSpec(goal)])
        assert res.summary["within_limits"]
        errors.append(res.summary["final_error"])
    assert 100 * np.median(errors) / robot.reach < reach
    res = Planner(robot, cmap, fields, PlannerSettings(duration=1.0, hold=0.5)).plan(
        start, [TargetSpec(goal)])
    assert res.summary["final_error"] < 1e-3 and res.summary["within_limits"]


@pytest.mark.parametrize("name", ["panda", "kinova", "planar2", "pr2"])
def test_hand_kinematics_is_the_full_models(name):
    """hand_position, hand_pose and hand_jacobian (the hand's chain only: one Pinocchio call)
    equal the full forward kinematics (every frame) and its frame Jacobian, on robots with
    plain, continuous and locked joints."""
    import pinocchio as pin

    robot = Robot.from_file(Path(__file__).resolve().parents[1] / "robots" / f"{name}.yaml")
    mus = robot.sample(5, np.random.default_rng(8))
    data = robot.model.createData()
    positions = robot.hand_position(mus)
    for mu, x in zip(mus, positions, strict=True):
        q = robot.configuration(mu)
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        ref = data.oMf[robot.frame_id]
        J = robot.motor_columns(pin.getFrameJacobian(robot.model, data, robot.frame_id,
                                                     pin.LOCAL_WORLD_ALIGNED))
        assert np.allclose(x, ref.translation, atol=1e-14)
        assert np.allclose(robot.hand_position(mu), ref.translation, atol=1e-14)
        assert np.allclose(robot.hand_pose(mu).homogeneous, ref.homogeneous, atol=1e-14)
        M, Jh = robot.hand_jacobian(mu)
        assert np.allclose(M.homogeneous, ref.homogeneous, atol=1e-14)
        assert np.allclose(Jh, J, atol=1e-13)
