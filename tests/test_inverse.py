"""The refinement's damped least squares: the compiled attempt on the end-effector chain
against the Python attempt on Pinocchio, and the kernels' log3 against Pinocchio's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cortical import kernels
from cortical.inverse import nearest_turn, refine
from cortical.robot import Robot
from cortical.task import TargetSpec


def test_log3_is_pinocchios_at_every_angle(rng):
    """Random axes at angles spread over [0, pi), clustered near 0 and near pi (where
    acos-based formulas lose digits); the vector's norm is the angle and its direction the
    axis."""
    out = np.empty(3)
    angles = np.r_[rng.uniform(0.0, np.pi, 300), 10.0 ** rng.uniform(-12, -1, 100),
                   np.pi - 10.0 ** rng.uniform(-5, -1, 100), 2.5 + 1e-9, 2.5 - 1e-9]
    for theta in angles:
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        R = pin.exp3(theta * w)
        kernels.log3(R, out)
        np.testing.assert_allclose(out, pin.log3(R), atol=1e-9)
        np.testing.assert_allclose(out, theta * w, atol=1e-9)
    kernels.log3(np.eye(3), out)
    assert np.all(out == 0.0)
    kernels.log3(pin.exp3(np.array([0.0, 0.0, np.pi])), out)  # exactly pi: either sign
    np.testing.assert_allclose(np.abs(out), [0.0, 0.0, np.pi], atol=1e-9)


@pytest.mark.parametrize("name", ["panda", "ur5", "z1"])
def test_compiled_refine_is_the_python_refine(name, rng):
    """The same attempts, restarts and answers (to rounding) from random starts, for
    position and pose targets reachable in the box, and the answers reach the targets on
    exact Pinocchio forward kinematics."""
    robot = Robot.from_file(f"robots/{name}.yaml")
    assert robot.end_effector_chain is not None
    lo, hi = robot.limits_lower, robot.limits_upper
    converged = 0
    for k in range(12):
        M = robot.hand_pose(rng.uniform(lo, hi))
        target = TargetSpec(M.translation.copy(), M.rotation.copy() if k % 2 else None)
        q0 = rng.uniform(lo, hi)
        qc, ic = refine(robot, q0, target, lo, hi, restarts=3, seed=k)
        qp, ip = refine(robot, q0, target, lo, hi, restarts=3, seed=k, compiled=False)
        assert (ic["converged"], ic["restarts_used"], ic["iterations"]) == (
            ip["converged"], ip["restarts_used"], ip["iterations"])
        np.testing.assert_allclose(qc, qp, atol=1e-8)
        assert np.all(qc >= lo) and np.all(qc <= hi)
        if ic["converged"]:
            converged += 1
            H = robot.hand_pose(qc)
            assert np.linalg.norm(H.translation - target.position) < 1e-5
            if target.rotation is not None:
                assert np.linalg.norm(pin.log3(target.rotation @ H.rotation.T)) < 1e-5
    assert converged >= 10


def test_compiled_refine_keeps_the_best_attempt_of_an_unreachable_target(panda):
    """A target 3 m away: no attempt converges; both forms return the posture nearest to it
    of all attempts, the same one."""
    lo, hi = panda.limits_lower, panda.limits_upper
    target = TargetSpec(np.array([3.0, 0.0, 0.5]), None)
    qc, ic = refine(panda, (lo + hi) / 2, target, lo, hi, restarts=2, seed=1)
    qp, ip = refine(panda, (lo + hi) / 2, target, lo, hi, restarts=2, seed=1, compiled=False)
    assert not ic["converged"] and not ip["converged"]
    assert ic["restarts_used"] == 2
    np.testing.assert_allclose(qc, qp, atol=1e-8)
    assert ic["error"] == pytest.approx(ip["error"], abs=1e-9)
    assert 2.0 < ic["error"] < 2.3  # stretched towards it: 3 m less the Panda's reach


def test_nearest_turn_moves_free_joints_by_whole_turns_inside_the_box():
    lo = np.array([-2 * np.pi, -2 * np.pi, -1.0, -2 * np.pi])
    hi = -lo
    periodic = np.array([True, True, True, False])
    q = np.array([5.88, -4.03, 0.9, 5.0])
    out = nearest_turn(q, np.array([0.0, 2.25, 0.0, 0.0]), lo, hi, periodic)
    np.testing.assert_allclose(out, [5.88 - 2 * np.pi, -4.03 + 2 * np.pi, 0.9, 5.0])
    # the nearest turn leaves the box: the next one inside it, or none
    out = nearest_turn(np.array([-6.0, 6.0, 0.5, 0.0]), np.array([6.2, -6.2, 0.0, 0.0]),
                       lo, hi, periodic)
    np.testing.assert_allclose(out, [-6.0 + 2 * np.pi, 6.0 - 2 * np.pi, 0.5, 0.0])
    batch = nearest_turn(np.tile(q, (3, 1)), np.zeros(4), lo, hi, periodic)
    assert batch.shape == (3, 4) and np.allclose(batch[0], batch[2])


def test_a_restart_answer_comes_back_a_whole_turn_nearer_the_start():
    """The xArm7 (joints of +-2 pi): a restart whose answer sits a full turn away on a joint
    is moved back, the same hand pose (exact FK), within the box."""
    robot = Robot.from_file("robots/xarm7.yaml")
    assert robot.periodic.all()
    lo, hi = robot.limits_lower, robot.limits_upper
    start = np.zeros(7)
    goal = np.array([0.3, 0.2, -0.4, 0.9, 0.1, 0.6, -0.5])
    M = robot.hand_pose(goal)
    far = goal.copy()
    far[2] += 2 * np.pi
    far[6] += 2 * np.pi
    assert np.all(far <= hi) and np.allclose(robot.hand_pose(far).homogeneous, M.homogeneous)
    target = TargetSpec(M.translation.copy(), M.rotation.copy())
    # 2 iterations from the start cannot converge; the seed is a solution already
    q, info = refine(robot, start, target, lo, hi, iterations=2, seeds=far[None])
    assert info["converged"] and info["restarts_used"] == 1
    np.testing.assert_allclose(q, goal, atol=1e-9)
    np.testing.assert_allclose(robot.hand_pose(q).homogeneous, M.homogeneous, atol=1e-9)


def test_goal_postures_sit_the_nearest_turn_from_the_start():
    """The xArm7's goal postures (navigation): their freely turning joints within half a turn
    of the start where the box allows; goals that had turns taken off also come after them,
    whole turns away; every goal on the target (exact FK) and clear."""
    from cortical.clearance import sphere_cover
    from cortical.navigation import _Checker, goal_postures
    from cortical.scene import Scene, parse_obstacles
    from cortical.training import train

    robot = Robot.from_file("robots/xarm7.yaml")
    cmap = train(robot, robot.map_settings.model_copy(update={
        "elements": 300, "postures": 3000, "epochs": 1, "batch": 256, "neighbours": 8}))
    geometry = robot.collision_geometry
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.1, 0.1, 0.1],
                                    "position": [-0.6, -0.6, 0.9]}]))
    checker = _Checker(sphere_cover(geometry), scene, 0.01)
    lo, hi = robot.limits_lower, robot.limits_upper
    start = np.zeros(7)
    M = robot.hand_pose(np.array([0.4, 0.3, -0.5, 1.2, 0.2, 0.8, -0.3]))
    target = TargetSpec(M.translation.copy(), None)
    goals = goal_postures(robot, cmap, target, geometry, scene, checker, lo, hi, count=6,
                          seed=3, start=start)
    assert len(goals) >= 3
    first = goals[:6]
    for g in goals:
        assert np.linalg.norm(robot.hand_position(g) - target.position) < 1e-4
        assert checker.clear(g, 0.0)[0]
    wide = (hi - lo) >= 2 * np.pi  # joints 1, 3, 5, 7: a turn inside the box is always there
    assert wide.sum() == 4
    assert np.all(np.abs(first - start)[:, wide] <= np.pi + 1e-9)
    for g in goals[6:]:  # twins whole turns from one of the first
        k = (g - first) / (2 * np.pi)
        assert np.any(np.all(np.abs(k - np.round(k)) < 1e-9, axis=1))
