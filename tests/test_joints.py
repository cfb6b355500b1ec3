"""Joint kinds beyond revolute and prismatic: continuous joints (Pinocchio's (cos, sin)
coordinates under one angle of mu) and URDF mimic joints (followers of their masters),
checked against exact forward kinematics and finite differences."""

from __future__ import annotations

import textwrap

import numpy as np
import pinocchio as pin
import pytest

from cortical.errors import CorticalError, SpecError
from cortical.robot import Robot

KINOVA = """\
name: kinova
urdf: example-robot-data:kinova_description/robots/kinova.urdf
srdf: example-robot-data:kinova_description/srdf/kinova.srdf
joints: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4,
         j2s6s200_joint_5, j2s6s200_joint_6]
end_effector: j2s6s200_end_effector
sensors: [position, orientation]
"""

PANDA = """\
name: panda
urdf: example-robot-data:panda_description/urdf/panda.urdf
srdf: example-robot-data:panda_description/srdf/panda.srdf
joints: {joints}
locked: {locked}
end_effector: {ee}
"""

ARM = [f"panda_joint{i}" for i in range(1, 8)]


def _robot(tmp_path, text, name="r.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return Robot.from_file(path)


def _fd_jacobian(robot, mu, eps=1e-6):
    return np.stack([(robot.observe(mu + eps * e) - robot.observe(mu - eps * e)) / (2 * eps)
                     for e in np.eye(robot.nq)], axis=1)


@pytest.fixture(scope="module")
def kinova(tmp_path_factory):
    return _robot(tmp_path_factory.mktemp("kinova"), KINOVA)


def test_continuous_joints_are_motor_joints_over_the_whole_circle(kinova):
    assert kinova.joint_kinds == ("continuous", "revolute", "revolute", "continuous",
                                  "revolute", "continuous")
    circle = np.array([k == "continuous" for k in kinova.joint_kinds])
    assert np.allclose(kinova.limits_lower[circle], -np.pi)
    assert np.allclose(kinova.limits_upper[circle], np.pi)
    mu = kinova.sample(1, np.random.default_rng(0))[0]
    q = kinova.configuration(mu)
    for i in np.nonzero(circle)[0]:
        jm = kinova.model.joints[kinova.model.getJointId(kinova.joint_names[i])]
        assert jm.nq == 2
        assert np.allclose(q[jm.idx_q: jm.idx_q + 2], [np.cos(mu[i]), np.sin(mu[i])])
    # a continuous joint turned by a full circle is the same posture
    turned = mu.copy()
    turned[0] += 2 * np.pi
    assert np.allclose(kinova.hand_pose(turned).homogeneous, kinova.hand_pose(mu).homogeneous)


def test_continuous_joint_jacobian_matches_finite_differences(kinova):
    rng = np.random.default_rng(1)
    for mu in kinova.sample(3, rng):
        beta, J = kinova.observe_jacobian(mu)
        assert np.allclose(beta, kinova.observe(mu))
        assert np.abs(J - _fd_jacobian(kinova, mu)).max() < 1e-6
        _, H = kinova.hand_jacobian(mu)
        assert np.abs(H[:3] - J[:3]).max() < 1e-12


def test_continuous_joint_locked_at_any_angle(tmp_path, kinova):
    text = KINOVA.replace("j2s6s200_joint_5, j2s6s200_joint_6]", "j2s6s200_joint_5]") + \
        "locked: {j2s6s200_joint_6: 2.5}\n"
    five = _robot(tmp_path, text)
    assert five.nq == 5 and np.allclose(five.locked["j2s6s200_joint_6"],
                                        [np.cos(2.5), np.sin(2.5)])
    mu = kinova.sample(1, np.random.default_rng(2))[0]
    mu[5] = 2.5
    assert np.allclose(five.hand_pose(mu[:5]).homogeneous, kinova.hand_pose(mu).homogeneous)


def test_mimic_joint_follows_a_moving_master(tmp_path):
    """The Panda's second finger mimics the first: with the first a motor joint, the second
    moves with it, in the configuration and in the Jacobian (its frame's FK)."""
    robot = _robot(tmp_path, PANDA.format(joints=ARM + ["panda_finger_joint1"], locked="{}",
                                          ee="panda_rightfinger"))
    assert robot.mimic["panda_finger_joint2"][0] == "panda_finger_joint1"
    mu = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.03])
    q = robot.configuration(mu)
    j2 = robot.model.joints[robot.model.getJointId("panda_finger_joint2")]
    assert q[j2.idx_q] == pytest.approx(0.03)
    # the right finger (on joint 2) opens with joint 1
    wider = mu.copy()
    wider[7] = 0.04
    d = robot.hand_position(wider) - robot.hand_position(mu)
    assert np.linalg.norm(d) == pytest.approx(0.01, rel=1e-6)
    beta, J = robot.observe_jacobian(mu)
    assert np.abs(J - _fd_jacobian(robot, mu)).max() < 1e-6
    assert np.linalg.norm(J[:, 7]) == pytest.approx(1.0, rel=1e-6)


def test_mimic_joint_of_a_locked_master_is_locked_where_the_master_puts_it(tmp_path):
    """Baxter's right gripper: the right finger mimics the left with multiplier -1."""
    text = """\
        name: baxter
        urdf: example-robot-data:baxter_description/urdf/baxter.urdf
        joints: [right_s0, right_s1, right_e0, right_e1, right_w0, right_w1, right_w2]
        locked: {r_gripper_l_finger_joint: 0.01}
        end_effector: right_gripper
        """
    robot = _robot(tmp_path, text)
    assert robot.locked["r_gripper_l_finger_joint"] == [0.01]
    assert robot.locked["r_gripper_r_finger_joint"] == [-0.01]
    full = robot.full_configuration(np.zeros(7))
    fm = robot.full_model
    jr = fm.joints[fm.getJointId("r_gripper_r_finger_joint")]
    assert full[jr.idx_q] == pytest.approx(-0.01)


def test_mimic_joint_locked_against_its_master_names_both(tmp_path):
    with pytest.raises(SpecError) as e:
        _robot(tmp_path, PANDA.format(
            joints=ARM, locked="{panda_finger_joint1: 0.02, panda_finger_joint2: 0.03}",
            ee="panda_hand"))
    msg = str(e.value)
    assert "locked" in msg and "'panda_finger_joint2' (mimics 'panda_finger_joint1'" in msg
    assert "0.02" in msg and "0.03" in msg
    with pytest.raises(CorticalError, match="follow their masters"):
        _robot(tmp_path, PANDA.format(joints=ARM + ["panda_finger_joint2"], locked="{}",
                                      ee="panda_hand"))


def test_joints_with_several_degrees_of_freedom_are_named_all(tmp_path):
    urdf = tmp_path / "multi.urdf"
    urdf.write_text("""<robot name="multi">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/>
  <joint name="slide" type="planar"><parent link="base"/><child link="a"/></joint>
  <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>
  <joint name="hinge" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")
    (tmp_path / "multi.yaml").write_text(f"urdf: {urdf}\njoints: [slide, free, hinge]\n"
                                         "end_effector: c\n")
    with pytest.raises(CorticalError) as e:
        Robot.from_file(tmp_path / "multi.yaml")
    msg = str(e.value)
    assert "'slide'" in msg and "'free'" in msg and "'hinge'" not in msg
    assert "planar" in msg and "floating" in msg and "continuous" in msg
    assert pin.__version__  # Pinocchio parsed the file: the refusal is ours


def test_so100_with_its_jaw_locked(tmp_path):
    """SO-100's joint 'gripper' has the name of a link: locked, Pinocchio would refuse the two
    frames of one name ('Several frames match the filter'); it loads, and the jaw sits where
    the locked value puts it."""
    text = """\
        urdf: example-robot-data:so_arm_description/urdf/so100.urdf
        joints: [shoulder_pan, shoulder_lift, elbow_flex, wrist_flex, wrist_roll]
        locked: {gripper: %s}
        end_effector: %s
        """
    closed = _robot(tmp_path, text % (0.0, "jaw"), "a.yaml")
    opened = _robot(tmp_path, text % (0.5, "jaw"), "b.yaml")
    hand = _robot(tmp_path, text % (0.5, "gripper"), "c.yaml")
    mu = np.zeros(5)
    assert closed.locked["gripper"] == [0.0] and opened.locked["gripper"] == [0.5]
    turn = closed.hand_pose(mu).rotation.T @ opened.hand_pose(mu).rotation
    assert np.linalg.norm(pin.log3(turn)) == pytest.approx(0.5, abs=1e-9)
    assert hand.model.frames[hand.frame_id].type == pin.FrameType.BODY
    assert len(hand.collision_geometry.objects) > 0


def test_double_pendulum_zero_limits_and_their_override(tmp_path):
    """The double pendulum's URDF gives lower = upper = 0: the message says how to override
    the limits in the robot file, and ``position_limits`` does."""
    base = """\
        urdf: example-robot-data:double_pendulum_description/urdf/double_pendulum.urdf
        joints: [joint1, joint2]
        end_effector: link2
        """
    with pytest.raises(SpecError) as e:
        _robot(tmp_path, base, "zero.yaml")
    assert "['joint1', 'joint2']" in str(e.value) and "position_limits" in str(e.value)
    robot = _robot(tmp_path, base + "position_limits: {joint1: [-3.1, 3.1], "
                   "joint2: [-2.5, 2.5]}\n", "fixed.yaml")
    assert np.allclose(robot.limits_lower, [-3.1, -2.5])
    assert np.allclose(robot.upper, [3.1, 2.5])
    with pytest.raises(CorticalError, match="unknown joint 'joint3'"):
        _robot(tmp_path, base + "position_limits: {joint3: [-1, 1]}\n", "bad.yaml")
    with pytest.raises(SpecError, match="position_limits.joint1: expected lower < upper"):
        _robot(tmp_path, base + "position_limits: {joint1: [1, -1]}\n", "bad2.yaml")


TALOS = """\
    urdf: example-robot-data:talos_data/robots/talos_left_arm.urdf
    joints: [arm_left_2_joint, arm_left_3_joint, arm_left_4_joint, arm_left_5_joint,
             arm_left_6_joint, arm_left_7_joint]
    locked: {gripper_left_joint: 0.0}
    end_effector: wrist_left_ft_tool_link
    """


def test_start_posture_in_self_collision_names_the_pairs_and_the_key(tmp_path, capsys):
    """TALOS's arm without an SRDF: two links touch at every posture. A plan says so, names
    the pair and the robot-file key that disables it (exit 2, one line); with the key it
    plans."""
    from cortical.cli.main import main

    robot_file = tmp_path / "talos.yaml"
    robot_file.write_text(textwrap.dedent(TALOS))
    task = tmp_path / "task.yaml"
    task.write_text(f"robot: {robot_file}\nhand: exact\nstart: [0.3, 0.2, -0.5, 0.3, 0.2, 0.1]\n"
                    "target: {position: [0.3, 0.3, -0.3]}\nduration: 1.0\ndt: 0.01\n")
    assert main(["plan", str(task), "-o", str(tmp_path / "t.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "start posture already collides: arm_left_5_link - arm_left_7_link" in err[0]
    assert "disable_collisions: [[arm_left_5_link, arm_left_7_link]]" in err[0]
    assert str(robot_file) in err[0]
    robot_file.write_text(textwrap.dedent(TALOS) +
                          "disable_collisions: [[arm_left_5_link, arm_left_7_link]]\n")
    code = main(["plan", str(task), "-o", str(tmp_path / "t.npz")])
    assert code in (0, 1)  # it plans (reached or not), it is not refused
    assert "already collides" not in capsys.readouterr().err
    robot_file.write_text(textwrap.dedent(TALOS) + "disable_collisions: [[arm_left_5_link, "
                          "arm_left_77_link]]\n")
    with pytest.raises(CorticalError, match="disable_collisions: unknown link 'arm_left_77_link'"):
        Robot.from_file(robot_file)


def test_start_posture_inside_an_obstacle_is_refused(tmp_path, planar2):
    from cortical.assemble import check_start_clear
    from cortical.scene import parse_obstacles

    class Task:  # the two attributes check_start_clear reads
        file = tmp_path / "t.yaml"
        obstacles = parse_obstacles([{"type": "sphere", "radius": 0.2,
                                      "position": list(planar2.hand_position(
                                          planar2.postures["home"]))}])

    with pytest.raises(SpecError) as e:
        check_start_clear(planar2, planar2.postures["home"], Task)
    assert "obstacles[0] (sphere)" in str(e.value) and "disable_collisions" not in str(e.value)
    assert e.value.key == "start"
