"""MoveIt files: MotionBenchMaker scenes and requests read into obstacles, start and goal; task
keys ``scene`` / ``request`` and joint-space targets; every error names the file and the key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from cortical.errors import CorticalError, LimitError, UnknownKeyError, UnknownNameError
from cortical.moveit import read_request, read_scene
from cortical.robot import Robot
from cortical.scene import Scene
from cortical.task import load_task

ROOT = Path(__file__).resolve().parents[1]
MBM = ROOT / "tests" / "fixtures" / "mbm"


@pytest.fixture(scope="module")
def mbm_panda():
    return Robot.from_file(ROOT / "robots" / "panda_mbm.yaml")


def rz(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def dump(tmp_path, name, data):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def fixture(name):
    return yaml.safe_load((MBM / name).read_text())


def one_line_error(exc, file, key):
    msg = str(exc)
    assert "\n" not in msg and str(file) in msg and key in msg, msg
    return msg


# ---------------------------------------------------------------------------- real files
def test_table_pick_scene_obstacles_in_the_base_frame():
    scene = read_scene(MBM / "table_pick_scene0001.yaml")
    assert len(scene.obstacles) == 12 and scene.ids[0] == "Can1"
    assert scene.robot_model_name == "panda"
    can = scene.obstacles[0]  # cylinder dimensions [height 0.12, radius 0.03]
    assert can.type == "cylinder" and can.length == 0.12 and can.radius == 0.03
    assert np.allclose(can.position, [0.308907161037877, 0.8398608492910964, 0.2984669621486253])
    # the quaternion [0, 0, sin(a/2), cos(a/2)] is a turn by a about z
    angle = 2 * math.atan2(0.4966790222940755, 0.8679342998251661)
    assert np.allclose(can.rotation, rz(angle), atol=1e-12)
    top = scene.obstacles[scene.ids.index("table_top")]
    assert top.type == "box" and np.allclose(top.size, [1.2, 2, 0.04])
    Scene(scene.obstacles)  # python-fcl accepts every one


def test_acm_gives_the_allowed_link_pairs():
    scene = read_scene(MBM / "box_scene0001.yaml")
    assert frozenset(("panda_hand", "panda_leftfinger")) in scene.allowed_pairs
    assert frozenset(("panda_link0", "panda_link5")) not in scene.allowed_pairs
    assert len(scene.allowed_pairs) == 34
    assert scene.robot_state["panda_finger_joint1"] == 0.0  # recorded, not the start


def test_request_start_and_joint_goal(mbm_panda):
    req = read_request(MBM / "cage_request0001.yaml", mbm_panda)
    assert np.allclose(req.start, [0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    assert req.goal_joints.shape == (7,) and req.goal_joints[4] == 2.8973
    assert req.time_budget == 60 and req.planner_id == "BKPIECEGood"
    assert req.group_name == "panda_arm" and req.num_planning_attempts == 2
    assert req.velocity_scaling == 1.0 and req.acceleration_scaling == 1.0  # 0 means 1
    assert np.allclose(req.workspace[0], [-1, -1, -1])


def test_request_joint_order_follows_the_robot(tmp_path, mbm_panda):
    data = fixture("cage_request0001.yaml")
    data["goal_constraints"][0]["joint_constraints"].reverse()
    js = data["start_state"]["joint_state"]
    js["name"], js["position"] = js["name"][::-1], js["position"][::-1]
    req = read_request(dump(tmp_path, "r.yaml", data), mbm_panda)
    ref = read_request(MBM / "cage_request0001.yaml", mbm_panda)
    assert np.array_equal(req.goal_joints, ref.goal_joints)
    assert np.array_equal(req.start, ref.start)


def task_file(tmp_path, body, scene="box_scene0001.yaml", request="box_request0001.yaml",
              robot="panda_mbm.yaml"):
    text = (f"robot: {ROOT / 'robots' / robot}\nhand: exact\nduration: 3.0\ndt: 0.01\n"
            + (f"scene: {MBM / scene}\n" if scene else "")
            + (f"request: {MBM / request}\n" if request else "") + body)
    p = tmp_path / "task.yaml"
    p.write_text(text)
    return p


def test_task_from_scene_and_request(tmp_path, mbm_panda):
    task = load_task(task_file(tmp_path, ""), robot=mbm_panda)
    req = read_request(MBM / "box_request0001.yaml", mbm_panda)
    assert np.allclose(task.start, req.start) and task.time_budget == 60
    (target,) = task.targets
    assert np.array_equal(target.joints, req.goal_joints)
    pose = mbm_panda.hand_pose(req.goal_joints)  # the hand pose of the goal posture
    assert np.allclose(target.position, pose.translation)
    assert np.allclose(target.rotation, pose.rotation)
    assert len(task.obstacles) == len(read_scene(MBM / "box_scene0001.yaml").obstacles)


def test_task_keys_override_and_add(tmp_path, mbm_panda):
    body = ("start: ready\ntarget: {posture: ready}\n"
            "obstacles:\n  - {type: sphere, radius: 0.1, position: [2, 0, 0]}\n")
    task = load_task(task_file(tmp_path, body), robot=mbm_panda)
    assert task.start == "ready"
    assert np.array_equal(task.targets[0].joints, mbm_panda.postures["ready"])
    assert len(task.obstacles) == 8 and task.obstacles[-1].type == "sphere"


def test_joint_targets_list_dict_and_waypoints(tmp_path, mbm_panda):
    q = [0.1, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7]
    names = mbm_panda.joint_names
    body = ("start: ready\nwaypoints:\n"
            f"  - {{joints: {q}}}\n"
            f"  - {{joints: {{{', '.join(f'{n}: {v}' for n, v in zip(names, q, strict=True))}}}}}\n"
            "  - {position: [0.4, 0.0, 0.4]}\n")
    task = load_task(task_file(tmp_path, body, scene=None, request=None), robot=mbm_panda)
    a, b, c = task.targets
    assert np.array_equal(a.joints, q) and np.array_equal(b.joints, q) and c.joints is None
    assert np.allclose(a.position, mbm_panda.hand_position(np.array(q)))


def test_object_pose_composed_with_primitive_pose(tmp_path):
    s = math.sqrt(0.5)
    data = {"world": {"collision_objects": [
        {"id": "shelf", "header": {"frame_id": "table"},
         "pose": {"position": [1.0, 0.0, 0.0], "orientation": [0, 0, s, s]},
         "primitives": [{"type": "box", "dimensions": [0.1, 0.2, 0.3]},
                        {"type": "sphere", "dimensions": [0.05]}],
         "primitive_poses": [{"position": [0.5, 0.0, 0.0], "orientation": [0, 0, 0, 1]},
                             {"position": [0.0, 0.0, 0.2], "orientation": [0, 0, s, s]}]}]},
        "fixed_frame_transforms": [{"child_frame_id": "table", "header": {"frame_id": "world"},
                                    "transform": {"translation": [0, 0, 0.7],
                                                  "rotation": [0, 0, 0, 1]}}]}
    scene = read_scene(dump(tmp_path, "s.yaml", data))
    box, ball = scene.obstacles
    assert scene.ids == ("shelf[0]", "shelf[1]")
    # table at z 0.7; object 1 m along x, turned 90 deg; box 0.5 m along the object's x = +y
    assert np.allclose(box.position, [1.0, 0.5, 0.7]) and np.allclose(box.rotation, rz(np.pi / 2))
    assert np.allclose(ball.position, [1.0, 0.0, 0.9]) and np.allclose(ball.rotation, rz(np.pi))
    assert np.allclose(box.size, [0.1, 0.2, 0.3]) and ball.radius == 0.05


# ---------------------------------------------------------------------------- error paths
def scene_with(tmp_path, change):
    data = fixture("table_pick_scene0001.yaml")
    change(data)
    return dump(tmp_path, "scene.yaml", data)


def request_with(tmp_path, change):
    data = fixture("table_pick_request0001.yaml")
    change(data)
    return dump(tmp_path, "request.yaml", data)


def obj(data, i=0):
    return data["world"]["collision_objects"][i]


@pytest.mark.parametrize("change, key, kind", [
    (lambda d: d.update(octomapp=1), "octomapp", UnknownKeyError),
    (lambda d: obj(d).update(colour="red"), "world.collision_objects[0].colour",
     UnknownKeyError),
    (lambda d: obj(d)["primitives"][0].update(type="cone", dimensions=[0.1, 0.05]),
     "world.collision_objects[0].primitives[0].type", None),
    (lambda d: obj(d)["primitives"][0].update(type="torus"),
     "world.collision_objects[0].primitives[0].type", None),
    (lambda d: obj(d)["primitives"][0].update(dimensions=[0.1]),
     "world.collision_objects[0].primitives[0].dimensions", None),
    (lambda d: obj(d).update(meshes=[{"vertices": [], "triangles": []}], mesh_poses=[{}]),
     "world.collision_objects[0].meshes", None),
    (lambda d: obj(d).update(planes=[{"coef": [0, 0, 1, 0]}], plane_poses=[{}]),
     "world.collision_objects[0].planes", None),
    (lambda d: obj(d).update(operation=1), "world.collision_objects[0].operation", None),
    (lambda d: obj(d)["primitive_poses"][0].update(orientation=[0, 0, 0.5, 0.5]),
     "world.collision_objects[0].primitive_poses[0].orientation", None),
    (lambda d: obj(d).update(header={"frame_id": "kitchen"}),
     "world.collision_objects[0].header.frame_id", None),
    (lambda d: d["allowed_collision_matrix"].update(
        entry_names=[*d["allowed_collision_matrix"]["entry_names"], "Can1"],
        entry_values=[r + [i == 0] for i, r in enumerate(
            d["allowed_collision_matrix"]["entry_values"])] + [[True] + [False] * 11]),
     "allowed_collision_matrix.entry_values[0][11]", None),
    (lambda d: d["robot_state"]["multi_dof_joint_state"]["transforms"][0].update(
        translation=[1, 0, 0]), "robot_state.multi_dof_joint_state.transforms[0]", None),
    (lambda d: d["world"].update(octomap={"octomap": {"id": "x"}}), "world.octomap", None),
])
def test_scene_errors_name_file_and_key(tmp_path, change, key, kind):
    p = scene_with(tmp_path, change)
    with pytest.raises(kind or CorticalError) as e:
        read_scene(p)
    one_line_error(e.value, p, key)
    assert e.value.line is not None


@pytest.mark.parametrize("change, key, kind", [
    (lambda d: d.update(plannerid="RRT"), "plannerid", UnknownKeyError),
    (lambda d: d["start_state"]["joint_state"]["name"].__setitem__(0, "elbow"),
     "start_state.joint_state.name[0]", UnknownNameError),
    (lambda d: d["start_state"]["joint_state"]["position"].pop(),
     "start_state.joint_state.position", None),
    (lambda d: d["goal_constraints"][0]["joint_constraints"].pop(0),
     "goal_constraints[0].joint_constraints", None),
    (lambda d: d["goal_constraints"][0]["joint_constraints"][0].update(joint_name="wrist"),
     "goal_constraints[0].joint_constraints[0].joint_name", UnknownNameError),
    (lambda d: d.update(path_constraints={"joint_constraints": [{"joint_name": "a"}]}),
     "path_constraints", None),
    (lambda d: d.update(goal_constraints=d["goal_constraints"] * 2), "goal_constraints", None),
    (lambda d: d.update(max_velocity_scaling_factor=1.5), "max_velocity_scaling_factor", None),
    (lambda d: d.update(allowed_planning_time=-1), "allowed_planning_time", None),
])
def test_request_errors_name_file_and_key(tmp_path, mbm_panda, change, key, kind):
    p = request_with(tmp_path, change)
    with pytest.raises(kind or CorticalError) as e:
        read_request(p, mbm_panda)
    one_line_error(e.value, p, key)


def test_locked_finger_mismatch_names_the_joint(panda):
    # robots/panda.yaml locks the fingers at 0.02; the MBM start states hold them at 0.065
    p = MBM / "table_pick_request0001.yaml"
    with pytest.raises(CorticalError) as e:
        read_request(p, panda)
    msg = one_line_error(e.value, p, "start_state.joint_state.name[7]")
    assert "panda_finger_joint1" in msg and "0.065" in msg and "0.02" in msg


def test_pose_goal_of_a_request(tmp_path, mbm_panda):
    def pose_goal(d):
        d["goal_constraints"] = [{
            "position_constraints": [{
                "link_name": "panda_hand", "header": {"frame_id": "panda_link0"},
                "constraint_region": {"primitives": [{"type": "sphere", "dimensions": [0.002]}],
                                      "primitive_poses": [{"position": [0.4, 0.1, 0.5],
                                                           "orientation": [0, 0, 0, 1]}]}}],
            "orientation_constraints": [{
                "link_name": "panda_hand", "orientation": [1, 0, 0, 0],
                "absolute_x_axis_tolerance": 0.02, "absolute_y_axis_tolerance": 0.03,
                "absolute_z_axis_tolerance": 0.05}]}]

    p = request_with(tmp_path, pose_goal)
    req = read_request(p, mbm_panda, base_frame="panda_link0")
    assert req.goal_joints is None and np.allclose(req.goal_pose.position, [0.4, 0.1, 0.5])
    assert np.allclose(req.goal_pose.rotation, np.diag([1.0, -1, -1]))
    assert req.goal_pose.position_tolerance == 0.002
    assert req.goal_pose.orientation_tolerance == 0.02
    task = load_task(task_file(tmp_path, "", request=p), robot=mbm_panda)
    assert task.tolerance == 0.002 and task.orientation_tolerance == 0.02
    assert task.targets[0].joints is None

    def other_link(d):
        pose_goal(d)
        d["goal_constraints"][0]["position_constraints"][0]["link_name"] = "panda_link8"

    p = request_with(tmp_path, other_link)
    with pytest.raises(CorticalError) as e:
        read_request(p, mbm_panda)
    one_line_error(e.value, p, "goal_constraints[0].position_constraints[0].link_name")


@pytest.mark.parametrize("body, key, kind", [
    ("start: ready\ntarget: {joints: [0, 0, 0]}\n", "target.joints", None),
    ("start: ready\ntarget: {joints: {panda_joint1: 0, elbow: 1}}\n", "target.joints.elbow",
     UnknownNameError),
    ("start: ready\ntarget: {joints: [0, 0, 0, 0, 0, 0, 0]}\n", "target.joints", LimitError),
    ("start: ready\nwaypoints:\n  - {posture: readyy}\n", "waypoints.0.posture",
     UnknownNameError),
    ("start: ready\ntarget: {joints: [0, 0, 0, -1, 0, 1, 0], position: [0, 0, 1]}\n",
     "target", None),
    ("target: {posture: ready}\n", "start", None),
])
def test_task_joint_target_errors(tmp_path, mbm_panda, body, key, kind):
    p = task_file(tmp_path, body, scene=None, request=None)
    with pytest.raises(kind or CorticalError) as e:
        load_task(p, robot=mbm_panda)
    one_line_error(e.value, p, key)


def test_scene_pairs_the_robot_file_checks_are_an_error(tmp_path, panda):
    p = task_file(tmp_path, "start: ready\ntarget: {posture: ready}\n", request=None,
                  robot="panda.yaml")
    with pytest.raises(CorticalError) as e:
        load_task(p, robot=panda)
    msg = one_line_error(e.value, MBM / "box_scene0001.yaml", "allowed_collision_matrix")
    assert "panda_link2, panda_link6" in msg and "disable_collisions" in msg


def test_request_goal_outside_the_limits(tmp_path, mbm_panda):
    p = request_with(tmp_path, lambda d: d["goal_constraints"][0]["joint_constraints"][3]
                     .update(position=0.5))  # panda_joint4's upper limit is -0.0698
    t = task_file(tmp_path, "", request=p)
    with pytest.raises(LimitError) as e:
        load_task(t, robot=mbm_panda)
    msg = one_line_error(e.value, p, "goal_constraints[0].joint_constraints")
    assert "panda_joint4" in msg


def test_task_time_budget_overrides_the_request(tmp_path, mbm_panda):
    assert load_task(task_file(tmp_path, "time_budget: 2.5\n"), robot=mbm_panda).time_budget == 2.5
    plain = task_file(tmp_path, "start: ready\ntarget: {posture: ready}\n", scene=None,
                      request=None)
    assert load_task(plain, robot=mbm_panda).time_budget is None


def test_rostopic_mappings_and_the_empty_quaternion(tmp_path):
    data = {"world": {"collision_objects": [
        {"id": "ball", "primitives": [{"type": 2, "dimensions": [0.1]}],  # SolidPrimitive.SPHERE
         "pose": {"position": {"x": 1.0, "y": 2.0, "z": 3.0},
                  "orientation": {"x": 0, "y": 0, "z": 0, "w": 0}}}]}}
    (ball,) = read_scene(dump(tmp_path, "s.yaml", data)).obstacles
    assert ball.type == "sphere" and np.allclose(ball.position, [1, 2, 3])
    assert np.array_equal(ball.rotation, np.eye(3))  # MoveIt: an empty quaternion is identity


def test_acm_link_the_robot_lacks(tmp_path, mbm_panda):
    def rename(d):
        d["allowed_collision_matrix"]["entry_names"][0] = "gripper"

    p = scene_with(tmp_path, rename)
    t = task_file(tmp_path, "", scene=p)
    with pytest.raises(UnknownNameError) as e:
        load_task(t, robot=mbm_panda)
    msg = one_line_error(e.value, p, "allowed_collision_matrix.entry_names")
    assert "gripper" in msg and "panda_hand" in msg


def test_fingerprint_follows_the_moveit_files(tmp_path, mbm_panda):
    p = request_with(tmp_path, lambda d: None)
    t = task_file(tmp_path, "", request=p)
    before = load_task(t, robot=mbm_panda).fingerprint
    p.write_text(p.read_text().replace("allowed_planning_time: 60", "allowed_planning_time: 5"))
    after = load_task(t, robot=mbm_panda)
    assert after.time_budget == 5 and after.fingerprint != before
