"""Robots as ROS ships them: the robot file's ``packages:``, ``ROS_PACKAGE_PATH``, xacro files
expanded offline (``$(find NAME)`` through the same package folders), and visual meshes that
only the replay needs (tests/fixtures/ros/)."""

from __future__ import annotations

import shutil
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cortical.cli.main import main
from cortical.errors import RobotError
from cortical.robot import Robot

FIXTURES = Path(__file__).resolve().parent / "fixtures"
ROS = FIXTURES / "ros"
XACRO_ARM = ROS / "xacro_arm.yaml"

try:
    import xacro  # noqa: F401
    HAVE_XACRO = True
except ImportError:
    HAVE_XACRO = False
needs_xacro = pytest.mark.skipif(not HAVE_XACRO, reason="pip install xacro (the [ros] extra)")


def _workspace(tmp_path: Path, folder: str = "my_arm") -> Path:
    """A copy of the fixture's workspace, the package in ``src/<folder>``."""
    ws = tmp_path / "ws"
    shutil.copytree(ROS / "src" / "my_arm", ws / "src" / folder)
    return ws


@needs_xacro
def test_xacro_robot_with_packages_key_loads():
    """The xacro's macro, its $(find) include, its argument (xacro_args) and its package://
    visual meshes all resolve through the robot file's packages: key."""
    robot = Robot.from_file(XACRO_ARM)
    assert robot.joint_names == ("link1_joint", "link2_joint")
    np.testing.assert_allclose(robot.velocity_limit, [1.5, 1.5])  # xacro_args: {velocity: 1.5}
    np.testing.assert_allclose(robot.hand_position(np.zeros(2)), [0.7, 0.0, 0.1], atol=1e-12)
    assert robot.warnings == []
    mesh = ROS / "src" / "my_arm" / "meshes" / "link.stl"
    assert f'filename="{mesh}"' in robot.geometry_urdf_text("visual")
    assert list(robot.collision_geometry.links) == ["link1", "link2"]


@needs_xacro
def test_xacro_find_without_the_package_names_it(tmp_path):
    """Without packages: the $(find arm_description) of the include is an error naming the
    package, the xacro file, where it was looked for, and the key to set."""
    ws = _workspace(tmp_path)
    robot_file = ws / "arm.yaml"
    robot_file.write_text("urdf: src/my_arm/urdf/arm.urdf.xacro\njoints: [link1_joint]\n"
                          "end_effector: hand\n")
    with pytest.raises(RobotError) as exc:
        Robot.from_file(robot_file)
    text = str(exc.value)
    assert text.startswith(f"{ws / 'src/my_arm/urdf/arm.urdf.xacro'}: $(find arm_description): "
                           "package 'arm_description' not found (looked for ")
    assert str(ws / "src" / "my_arm" / "urdf" / "arm_description") in text
    assert "packages: {arm_description: FOLDER}" in text and "ROS_PACKAGE_PATH" in text
    assert "\n" not in text


@needs_xacro
def test_ros_package_path_finds_the_package(tmp_path, monkeypatch):
    """A package folder named as the package, found through ROS_PACKAGE_PATH (its parent, or
    the package folder itself) with no packages: key."""
    ws = _workspace(tmp_path, folder="arm_description")
    robot_file = tmp_path / "arm.yaml"
    robot_file.write_text(f"urdf: {ws}/src/arm_description/urdf/arm.urdf.xacro\n"
                          "joints: [link1_joint, link2_joint]\nend_effector: hand\n")
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    with pytest.raises(RobotError, match="package 'arm_description' not found"):
        Robot.from_file(robot_file)
    for entry in (ws / "src", ws / "src" / "arm_description"):
        monkeypatch.setenv("ROS_PACKAGE_PATH", f"/nonexistent:{entry}")
        robot = Robot.from_file(robot_file)
        np.testing.assert_allclose(robot.velocity_limit, [2.0, 2.0])  # the xacro's default
        assert robot.warnings == []


def test_package_mesh_not_found_names_package_and_key(tmp_path):
    """A package:// collision mesh that resolves nowhere: one line naming the URDF, its line,
    the link, the package, where it was looked for and the robot-file key to set."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(textwrap.dedent("""\
        <robot name="arm">
          <link name="base"/>
          <link name="link1">
            <collision><geometry><mesh filename="package://kortex_description/meshes/a.stl"/>
            </geometry></collision>
          </link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
            <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>
        """))
    (tmp_path / "arm.yaml").write_text("urdf: arm.urdf\njoints: [j1]\nend_effector: link1\n")
    with pytest.raises(RobotError) as exc:
        Robot.from_file(tmp_path / "arm.yaml")
    text = str(exc.value)
    assert text.startswith(f"{urdf}:4: link 'link1': collision mesh not found: "
                           "package://kortex_description/meshes/a.stl (looked for "
                           f"{tmp_path / 'kortex_description/meshes/a.stl'}")
    assert text.endswith("package 'kortex_description': give its folder in the robot file's "
                         "'packages: {kortex_description: FOLDER}' or add its parent folder "
                         "to ROS_PACKAGE_PATH")


@needs_xacro
def test_packages_folder_missing(tmp_path, capsys):
    robot_file = tmp_path / "arm.yaml"
    robot_file.write_text(f"urdf: {ROS}/src/my_arm/urdf/arm.urdf.xacro\n"
                          "packages: {arm_description: nowhere}\n"
                          "joints: [link1_joint]\nend_effector: hand\n")
    assert main(["train", str(robot_file), "-o", str(tmp_path / "m.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"cortical train: error: {robot_file}: packages.arm_description: package "
                   f"folder not found: {tmp_path / 'nowhere'}"]


def test_xacro_not_installed_says_how(monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro raises ImportError
    with pytest.raises(RobotError) as exc:
        Robot.from_file(XACRO_ARM)
    assert str(exc.value) == (
        f"{XACRO_ARM}: urdf: a .xacro file needs the xacro package to expand it: pip install "
        "xacro (or pip install 'cortical[ros]'), or give the expanded URDF")


@needs_xacro
def test_xacro_error_is_one_line(tmp_path):
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                   '<xacro:nomacro/></robot>')
    with pytest.raises(RobotError) as exc:
        Robot(bad, ["j"], "hand")
    assert str(exc.value).startswith(f"{bad}: xacro cannot expand it: ")
    assert "\n" not in str(exc.value)


@needs_xacro
def test_xacro_robot_trains_and_plans(tmp_path, capsys):
    """The xacro robot through the CLI: trained, then planned to a reachable target."""
    m = tmp_path / "arm.npz"
    assert main(["train", str(XACRO_ARM), "-o", str(m), "--quiet", "--holdout", "50"]) == 0
    task = tmp_path / "reach.yaml"
    task.write_text(f"robot: {XACRO_ARM}\nmap: {m}\nstart: [0.3, 0.5]\n"
                    "target: {position: [0.35, 0.45, 0.1]}\nduration: 2.0\ndt: 0.01\n")
    code = main(["plan", str(task), "-o", str(tmp_path / "out.json")])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "reached: final hand error" in out


MISSING_VISUAL = FIXTURES / "missing_visual.yaml"


def test_missing_visual_mesh_is_a_warning(tmp_path, capsys):
    """A visual mesh that does not exist: the robot loads with one warning line naming the
    URDF, its line, the link and the mesh; training and planning go on; the replay draws the
    link's collision box in its place (and link2's own visual mesh)."""
    from cortical.replay import _visual_model

    robot = Robot.from_file(MISSING_VISUAL)
    urdf = FIXTURES / "missing_visual.urdf"
    assert len(robot.warnings) == 1
    assert robot.warnings[0].startswith(
        f"warning: {urdf}:7: link 'link1': visual mesh not found: meshes/no_such_visual.dae "
        f"(looked for {FIXTURES / 'meshes/no_such_visual.dae'}")
    assert robot.warnings[0].endswith("the replay draws the link's collision geometry instead")
    visual = _visual_model(robot)
    by_link = {robot.full_model.frames[o.parentFrame].name: o for o in visual.geometryObjects}
    assert sorted(by_link) == ["link1", "link2"]
    assert type(by_link["link1"].geometry).__name__ == "Box"
    np.testing.assert_allclose(by_link["link1"].placement.translation, [0.2, 0, 0])
    assert by_link["link2"].meshPath == str(FIXTURES / "meshes" / "cube.stl")

    m = tmp_path / "m.npz"
    assert main(["train", str(MISSING_VISUAL), "-o", str(m), "--quiet", "--holdout", "50"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == robot.warnings
    task = tmp_path / "reach.yaml"
    task.write_text(f"robot: {MISSING_VISUAL}\nmap: {m}\nstart: [0.3, 0.5]\n"
                    "target: {position: [0.35, 0.45, 0.0]}\nduration: 2.0\ndt: 0.01\n")
    assert main(["plan", str(task), "-o", str(tmp_path / "out.json")]) == 0
    assert capsys.readouterr().err.strip().splitlines() == robot.warnings


FAST_URDF = """\
<robot name="fast">
  <link name="base"/>
  <link name="link1"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/>
    </geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="{v1}"/></joint>
  <link name="link2"/>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="{v2}"/></joint>
</robot>
"""


def _fast_robot(tmp_path, v1, v2, limits=""):
    (tmp_path / "fast.urdf").write_text(FAST_URDF.format(v1=v1, v2=v2))
    robot_file = tmp_path / "fast.yaml"
    robot_file.write_text("urdf: fast.urdf\njoints: [j1, j2]\nend_effector: link2\n"
                          "map: {elements: 20, postures: 100, epochs: 1}\n" + limits)
    return robot_file


def test_implausible_urdf_velocity_is_a_warning(tmp_path, capsys):
    """The iiwa's URDF says 10 rad/s: taken without limits.velocity, it is one warning line
    naming the joint, the value and the key to set; train prints it. A plausible value, or
    limits.velocity given, says nothing."""
    robot_file = _fast_robot(tmp_path, 10, 3.1)
    robot = Robot.from_file(robot_file)
    np.testing.assert_allclose(robot.velocity_limit, [10, 3.1])  # still taken, as the URDF says
    assert robot.warnings == [
        f"warning: {robot_file}: limits.velocity: not given, so the URDF's <limit velocity> is "
        "taken, and for joint 'j1' 10 rad/s that is more than an arm joint moves (>= 10 rad/s); "
        "set limits.velocity in the robot file (one number [rad/s], or one per joint in "
        "'joints' order) from the robot's datasheet"]
    assert main(["train", str(robot_file), "-o", str(tmp_path / "m.npz"), "--quiet",
                 "--holdout", "20"]) == 0
    assert capsys.readouterr().err.strip().splitlines() == robot.warnings
    assert Robot.from_file(_fast_robot(tmp_path, 9.9, 3.1)).warnings == []
    given = Robot.from_file(_fast_robot(tmp_path, 10, 12, "limits: {velocity: 1.5}\n"))
    assert given.warnings == [] and list(given.velocity_limit) == [1.5, 1.5]
    both = Robot.from_file(_fast_robot(tmp_path, 10, 12))
    assert "for joints 'j1' 10 rad/s, 'j2' 12 rad/s that" in both.warnings[0]


@needs_xacro
def test_urdf_as_a_package_uri(tmp_path):
    """urdf: package://NAME/... through packages:; one that resolves nowhere names it."""
    robot_file = tmp_path / "arm.yaml"
    body = ("urdf: package://arm_description/urdf/arm.urdf.xacro\n"
            f"packages: {{arm_description: {ROS / 'src/my_arm'}}}\n"
            "joints: [link1_joint, link2_joint]\nend_effector: hand\n")
    robot_file.write_text(body)
    assert Robot.from_file(robot_file).urdf_path == ROS / "src/my_arm/urdf/arm.urdf.xacro"
    robot_file.write_text(body.replace("package://arm_description/", "package://other/"))
    with pytest.raises(RobotError) as exc:
        Robot.from_file(robot_file)
    assert str(exc.value).startswith(f"{robot_file}: urdf: URDF file not found: "
                                     "package://other/urdf/arm.urdf.xacro (looked for ")
    assert "package 'other': give its folder" in str(exc.value)
