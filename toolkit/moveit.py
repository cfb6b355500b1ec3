"""MoveIt files: a PlanningScene YAML to obstacles, a MotionPlanRequest YAML to start and goal.

:func:`read_scene` reads a ``moveit_msgs/PlanningScene`` as YAML (what MoveIt's
``rosbag``/``rostopic echo`` and MotionBenchMaker write) and gives a :class:`PlanningScene`:
the world's collision objects as :class:`cortical.scene.Obstacle` in the robot's base frame,
and the robot link pairs its allowed collision matrix (ACM) allows, to be ignored in
self-collision. :func:`read_request` reads a ``moveit_msgs/MotionPlanRequest`` for a known
:class:`cortical.robot.Robot` and gives a :class:`MotionRequest`: the start posture in the
robot's motor-joint order, a joint-space goal or a pose goal with its tolerances, and the
time budget.

What the toolkit honours, and how (anything else the files hold is an error naming the file
and the key, never dropped):

* collision objects (``operation`` ADD, the only one that makes sense in a full scene): each
  primitive is one obstacle. ``box`` ``dimensions`` = [x, y, z] full edge lengths [m];
  ``sphere`` [radius]; ``cylinder`` [height, radius], axis along the local z. The object's
  ``pose`` (default identity) is composed with each of its ``primitive_poses`` (MoveIt's
  semantics since Noetic: the primitive poses are relative to the object's pose); without
  ``primitive_poses`` an object of one primitive sits at its ``pose``. Orientations are
  quaternions [x, y, z, w]; an all-zero quaternion is identity, as in MoveIt. Every pose is in
  the frame of the object's ``header.frame_id``: empty, the planning frame ``world`` (the robot
  base: the virtual joint must be the identity), the robot's base link, or a frame of
  ``fixed_frame_transforms`` (then composed with it).
* ``cone`` primitives, ``meshes`` (inline triangles; give the mesh as a file in the task's
  ``obstacles`` instead), ``planes`` (unbounded: give a large box in the task's ``obstacles``),
  an ``octomap``, attached objects, a moving virtual joint, link padding or scaling: errors.
* the ACM: pairs of robot links it allows are returned (:attr:`PlanningScene.allowed_pairs`);
  a robot link allowed to touch a world object cannot be honoured (the obstacle field and the
  checks have no per-object exceptions) and is an error. Pairs of world objects are irrelevant
  (objects are never checked against each other).
* ``robot_state`` is recorded (:attr:`PlanningScene.robot_state`) but not the start: MoveIt
  plans from the request's ``start_state``.
* in a request: ``start_state.joint_state`` (every motor joint; locked joints are checked
  against the robot file's values within :data:`LOCKED_TOLERANCE`), one entry in
  ``goal_constraints`` with either ``joint_constraints`` for every motor joint or one position
  and at most one orientation constraint on the robot's end-effector frame (a sphere or box
  region), ``allowed_planning_time`` [s] as the time budget, velocity and acceleration scaling
  (0 means 1, as in MoveIt) as the fraction of the limits the timing plans for. ``group_name``,
  ``planner_id``, ``pipeline_id``, ``num_planning_attempts`` and ``workspace_parameters`` are
  recorded. ``path_constraints``, ``trajectory_constraints``, visibility constraints and more
  than one goal are errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .errors import SpecError, UnknownKeyError, UnknownNameError
from .files import key_line, load_yaml, sha256_text
from .rotations import quaternion_to_matrix
from .scene import QUATERNION_TOLERANCE, Obstacle

__all__ = [
    "PlanningScene",
    "MotionRequest",
    "PoseGoal",
    "read_scene",
    "read_request",
    "LOCKED_TOLERANCE",
    "PRIMITIVE_TYPES",
]

LOCKED_TOLERANCE = 1e-6  # [rad or m]: a locked joint's start value against the robot file's
PRIMITIVE_TYPES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}  # shape_msgs/SolidPrimitive
_IDENTITY = np.eye(4)
_PLANNING_FRAMES = ("", "world", "/world")
_OPERATIONS = {0: "add", 1: "remove", 2: "append", 3: "move"}  # moveit_msgs/CollisionObject


# ---------------------------------------------------------------------------- results
@dataclass(frozen=True)
class PlanningScene:
    """A MoveIt planning scene, in the toolkit's terms.

    Attributes:
        file: the scene file.
        name: the scene's ``name``; robot_model_name: its ``robot_model_name`` (recorded).
        obstacles: one :class:`cortical.scene.Obstacle` per primitive, in the base frame.
        ids: per obstacle, the collision object's ``id`` (``id[k]`` for the k-th primitive
            of an object of several).
        allowed_pairs: robot link pairs (frozensets of two names) the ACM allows to touch.
        robot_state: {joint: position} of ``robot_state.joint_state`` (recorded, not used).
        sha256: hex SHA-256 of the file's text (a task's fingerprint includes it).
    """

    file: Path
    name: str
    robot_model_name: str
    obstacles: tuple[Obstacle, ...]
    ids: tuple[str, ...]
    allowed_pairs: frozenset = frozenset()
    robot_state: dict = field(default_factory=dict)
    sha256: str = ""


@dataclass(frozen=True)
class PoseGoal:
    """A pose goal of the end effector: position (3,) [m] in the base frame, rotation (3, 3)
    or None, position tolerance [m] (the region's radius, or a box's smallest half edge) and
    orientation tolerance [rad] (the smallest of the three axis tolerances) or None."""

    link: str
    position: np.ndarray
    rotation: np.ndarray | None
    position_tolerance: float | None
    orientation_tolerance: float | None


@dataclass(frozen=True)
class MotionRequest:
    """A MoveIt motion plan request for one robot.

    Attributes:
        file: the request file.
        start: (N,) start posture in the robot's motor-joint order [rad], or None (no
            ``start_state.joint_state``).
        goal_joints: (N,) joint goal [rad], or None; goal_tolerance: (N,) the smaller of each
            joint constraint's ``tolerance_above`` / ``tolerance_below`` [rad], or None.
        goal_pose: a :class:`PoseGoal`, or None. At most one of goal_joints / goal_pose.
        time_budget: ``allowed_planning_time`` [s], or None.
        velocity_scaling, acceleration_scaling: fractions of the limits in (0, 1] (0 in the
            file means 1, as in MoveIt).
        group_name, planner_id, pipeline_id, num_planning_attempts: recorded.
        workspace: ((3,), (3,)) ``workspace_parameters`` min and max corners [m], or None.
        sha256: hex SHA-256 of the file's text (a task's fingerprint includes it).
    """

    file: Path
    start: np.ndarray | None
    goal_joints: np.ndarray | None
    goal_tolerance: np.ndarray | None
    goal_pose: PoseGoal | None
    time_budget: float | None
    velocity_scaling: float = 1.0
    acceleration_scaling: float = 1.0
    group_name: str = ""
    planner_id: str = ""
    pipeline_id: str = ""
    num_planning_attempts: int = 1
    workspace: tuple | None = None
    sha256: str = ""


# ---------------------------------------------------------------------------- reading
def _dotted(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


class _Reader:
    """Checks values of one YAML file; every error names the file, the line and the key."""

    def __init__(self, file: Path, lines: dict):
        self.file = file
        self.lines = lines

    def error(self, path: tuple, message: str, **kw) -> SpecError:
        return SpecError(message, key=_dotted(path) or None, file=self.file,
                         line=key_line(self.lines, path), **kw)

    def mapping(self, value, path: tuple, allowed: tuple[str, ...], *, empty_ok=True) -> dict:
        if value is None and empty_ok:
            return {}
        if not isinstance(value, dict):
            raise self.error(path, f"expected a mapping, got {type(value).__name__}",
                             expected="mapping", got=value)
        for k in value:
            if not isinstance(k, str) or k not in allowed:
                raise UnknownKeyError(_dotted((*path, k)), allowed, file=self.file,
                                      line=key_line(self.lines, (*path, k)))
        return value

    def items(self, value, path: tuple) -> list:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.error(path, f"expected a list, got {type(value).__name__}",
                             expected="list", got=value)
        return value

    def number(self, value, path: tuple, *, positive=False, nonnegative=False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                not math.isfinite(value):
            raise self.error(path, f"expected a finite number, got {value!r}",
                             expected="number", got=value)
        if positive and value <= 0:
            raise self.error(path, f"expected a positive number, got {value!r}",
                             expected="> 0", got=value)
        if nonnegative and value < 0:
            raise self.error(path, f"expected a number >= 0, got {value!r}",
                             expected=">= 0", got=value)
        return float(value)

    def vector(self, value, n: int, path: tuple, **kw) -> np.ndarray:
        if not isinstance(value, list) or len(value) != n:
            got = len(value) if isinstance(value, list) else type(value).__name__
            raise self.error(path, f"expected a list of {n} numbers, got {got}", expected=n,
                             got=value)
        return np.array([self.number(v, (*path, i), **kw) for i, v in enumerate(value)])

    def text(self, value, path: tuple) -> str:
        if value is None:
            return ""
        if not isinstance(value, str):
            raise self.error(path, f"expected a name (text), got {value!r}", got=value)
        return value

    def names(self, value, path: tuple) -> list[str]:
        return [self.text(v, (*path, i)) for i, v in enumerate(self.items(value, path))]

    def empty(self, value, path: tuple, why: str) -> None:
        """Raise unless ``value`` is absent or empty: the toolkit cannot honour it."""
        if value not in (None, [], {}, ""):
            raise self.error(path, f"cannot be honoured: {why}", got=value)

    def pose(self, value, path: tuple) -> np.ndarray:
        """(4, 4) from a geometry_msgs/Pose {position, orientation [x, y, z, w]}."""
        return self.placement(value, path, "position", "orientation")

    def transform(self, value, path: tuple) -> np.ndarray:
        """(4, 4) from a geometry_msgs/Transform {translation, rotation [x, y, z, w]}."""
        return self.placement(value, path, "translation", "rotation")

    def placement(self, value, path: tuple, move: str, turn: str) -> np.ndarray:
        """(4, 4) from a mapping of a point ``move`` and a quaternion ``turn`` (both optional:
        zero, identity)."""
        raw = self.mapping(value, path, (move, turn))
        T = np.eye(4)
        if move in raw:
            T[:3, 3] = self.point(raw[move], (*path, move))
        if turn in raw:
            T[:3, :3] = self.quaternion(raw[turn], (*path, turn))
        return T

    def point(self, value, path: tuple) -> np.ndarray:
        """(3,) from [x, y, z] or {x, y, z} (as rostopic echo writes it; absent = 0)."""
        if isinstance(value, dict):
            raw = self.mapping(value, path, ("x", "y", "z"))
            value = [raw.get(k, 0.0) for k in "xyz"]
        return self.vector(value, 3, path)

    def quaternion(self, value, path: tuple) -> np.ndarray:
        if isinstance(value, dict):  # {x, y, z, w}, as rostopic echo writes it
            raw = self.mapping(value, path, ("x", "y", "z", "w"))
            value = [raw.get(k, 0.0) for k in ("x", "y", "z", "w")]
        q = self.vector(value, 4, path)
        nq = float(np.linalg.norm(q))
        if nq == 0.0:  # MoveIt: "empty quaternion found in pose message", identity
            return np.eye(3)
        if abs(nq - 1.0) > QUATERNION_TOLERANCE:
            raise self.error(path, f"expected a unit quaternion [x, y, z, w] (norm 1 within "
                             f"{QUATERNION_TOLERANCE:g}), got norm {nq:.6g}", got=value)
        return quaternion_to_matrix(q / nq)


def _read(path) -> tuple[dict, _Reader, str]:
    """The file's mapping, its reader and the SHA-256 of its text."""
    path = Path(path)
    data, lines = load_yaml(path, kind="MoveIt file")
    return data, _Reader(path.resolve() if path.exists() else path, lines), sha256_text(
        path.read_bytes())


def _is_identity(T: np.ndarray) -> bool:
    return bool(np.allclose(T, _IDENTITY, atol=1e-9))


_HEADER_KEYS = ("frame_id", "stamp", "seq")
_STATE_KEYS = ("joint_state", "multi_dof_joint_state", "attached_collision_objects", "is_diff")
_JOINT_STATE_KEYS = ("header", "name", "position", "velocity", "effort")
_MULTI_DOF_KEYS = ("header", "joint_names", "transforms", "twist", "wrench")


def _joint_state(r: _Reader, value, path: tuple) -> dict[str, float]:
    """{joint: position} of a moveit_msgs/RobotState; its virtual joint must be fixed at the
    identity (the toolkit's robot base does not move)."""
    raw = r.mapping(value, path, _STATE_KEYS)
    r.empty(raw.get("attached_collision_objects"), (*path, "attached_collision_objects"),
            "objects attached to the robot are not modelled (add them to the robot's URDF)")
    multi = r.mapping(raw.get("multi_dof_joint_state"), (*path, "multi_dof_joint_state"),
                      _MULTI_DOF_KEYS)
    mpath = (*path, "multi_dof_joint_state")
    for i, tf in enumerate(r.items(multi.get("transforms"), (*mpath, "transforms"))):
        if not _is_identity(r.transform(tf, (*mpath, "transforms", i))):
            raise r.error((*mpath, "transforms", i), "cannot be honoured: the robot's base is "
                          "fixed at the planning frame's origin (the virtual joint must be "
                          "the identity)", got=tf)
    js = r.mapping(raw.get("joint_state"), (*path, "joint_state"), _JOINT_STATE_KEYS)
    jpath = (*path, "joint_state")
    names = r.names(js.get("name"), (*jpath, "name"))
    positions = r.items(js.get("position"), (*jpath, "position"))
    if len(positions) != len(names):
        raise r.error((*jpath, "position"), f"expected {len(names)} positions (one per name), "
                      f"got {len(positions)}", expected=len(names), got=positions)
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise r.error((*jpath, "name"), f"joint '{twice}' is listed twice", got=names)
    return {n: r.number(p, (*jpath, "position", i))
            for i, (n, p) in enumerate(zip(names, positions, strict=True))}


# ---------------------------------------------------------------------------- the scene
_SCENE_KEYS = ("name", "robot_state", "robot_model_name", "fixed_frame_transforms",
               "allowed_collision_matrix", "link_padding", "link_scale", "object_colors",
               "world", "is_diff")
_OBJECT_KEYS = ("header", "id", "pose", "type", "primitives", "primitive_poses", "meshes",
                "mesh_poses", "planes", "plane_poses", "subframe_names", "subframe_poses",
                "operation")
_ACM_KEYS = ("entry_names", "entry_values", "default_entry_names", "default_entry_values")


def _frames(r: _Reader, data: dict, base_frame: str | None) -> dict[str, np.ndarray]:
    """Planning-frame placements (4, 4) of the frames object headers may name."""
    frames = {f: np.eye(4) for f in _PLANNING_FRAMES}
    if base_frame:
        frames[base_frame] = np.eye(4)
    for i, raw in enumerate(r.items(data.get("fixed_frame_transforms"),
                                    ("fixed_frame_transforms",))):
        path = ("fixed_frame_transforms", i)
        raw = r.mapping(raw, path, ("header", "child_frame_id", "transform"), empty_ok=False)
        header = r.mapping(raw.get("header"), (*path, "header"), _HEADER_KEYS)
        parent = r.text(header.get("frame_id"), (*path, "header", "frame_id"))
        if parent not in frames:
            raise r.error((*path, "header", "frame_id"), f"unknown frame '{parent}'; known: "
                          f"{', '.join(repr(f) for f in frames)}", got=parent)
        child = r.text(raw.get("child_frame_id"), (*path, "child_frame_id"))
        T = frames[parent] @ r.transform(raw.get("transform"), (*path, "transform"))
        if child in _PLANNING_FRAMES or child == base_frame:
            if not _is_identity(T):
                raise r.error((*path, "transform"), f"cannot be honoured: '{child}' is the "
                              "robot's base frame, which must be the planning frame",
                              got=raw.get("transform"))
            continue
        frames[child] = T
    return frames


def _primitive_type(value):
    """'box', 'sphere', 'cylinder' or 'cone' from a SolidPrimitive type (name or number), else
    the value as it is."""
    if isinstance(value, int) and not isinstance(value, bool):
        return PRIMITIVE_TYPES.get(value, value)
    return value.lower() if isinstance(value, str) else value


def _primitive(r: _Reader, raw, path: tuple, T: np.ndarray) -> Obstacle:
    raw = r.mapping(raw, path, ("type", "dimensions"), empty_ok=False)
    kind = _primitive_type(raw.get("type"))
    if kind not in PRIMITIVE_TYPES.values():
        raise r.error((*path, "type"), f"unknown primitive type {raw.get('type')!r}; valid: "
                      "box, sphere, cylinder (cone is not supported)",
                      expected=["box", "sphere", "cylinder"], got=raw.get("type"))
    if kind == "cone":
        raise r.error((*path, "type"), "cannot be honoured: cone primitives are not supported "
                      "(the obstacle field's sphere kernels have no cone); give a cylinder "
                      "around it in the task's obstacles", got="cone")
    n = {"box": 3, "sphere": 1, "cylinder": 2}[kind]
    dims = r.vector(raw.get("dimensions"), n, (*path, "dimensions"), positive=True)
    rotation = T[:3, :3].copy()
    position = T[:3, 3].copy()
    rotation.setflags(write=False)
    position.setflags(write=False)
    orientation = ("quaternion", tuple(float(v) for v in _matrix_to_quaternion(rotation)))
    kw: dict = {"size": dims} if kind == "box" else (
        {"radius": float(dims[0])} if kind == "sphere" else
        {"radius": float(dims[1]), "length": float(dims[0])})
    return Obstacle(type=kind, position=position, rotation=rotation, orientation=orientation,
                    **kw)


def _matrix_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Rotation (3, 3) -> unit quaternion [x, y, z, w] with w >= 0."""
    q = pin.Quaternion(np.asarray(R, float)).coeffs()  # x, y, z, w
    q = np.asarray(q, float) / np.linalg.norm(q)
    return -q if q[3] < 0 else q


def _objects(r: _Reader, world: dict, frames: dict
             ) -> tuple[list[Obstacle], list[str], set[str]]:
    obstacles, ids, object_ids = [], [], set()
    for i, raw in enumerate(r.items(world.get("collision_objects"), ("world",
                                                                       "collision_objects"))):
        path = ("world", "collision_objects", i)
        raw = r.mapping(raw, path, _OBJECT_KEYS, empty_ok=False)
        oid = r.text(raw.get("id"), (*path, "id"))
        object_ids.add(oid)
        op = raw.get("operation", 0)
        op = _OPERATIONS.get(op, op) if isinstance(op, int) and not isinstance(op, bool) else op
        if not (isinstance(op, str) and op.lower() == "add"):
            raise r.error((*path, "operation"), f"cannot be honoured: only ADD (0) builds a "
                          f"scene from a file, got {raw.get('operation')!r}",
                          expected="ADD", got=raw.get("operation"))
        header = r.mapping(raw.get("header"), (*path, "header"), _HEADER_KEYS)
        frame = r.text(header.get("frame_id"), (*path, "header", "frame_id"))
        if frame not in frames:
            raise r.error((*path, "header", "frame_id"), f"unknown frame '{frame}'; known: "
                          f"{', '.join(repr(f) for f in frames)} (fixed_frame_transforms "
                          "adds frames)", got=frame)
        T_object = frames[frame] @ (r.pose(raw["pose"], (*path, "pose")) if "pose" in raw
                                    else np.eye(4))
        if raw.get("meshes") or raw.get("mesh_poses"):
            raise r.error((*path, "meshes"), "cannot be honoured: inline meshes are not read; "
                          "save the mesh to a file and give it in the task's obstacles "
                          "(type: mesh)", got="meshes")
        if raw.get("planes") or raw.get("plane_poses"):
            raise r.error((*path, "planes"), "cannot be honoured: planes are unbounded (the "
                          "obstacle field needs bounded shapes); give a large thin box in the "
                          "task's obstacles instead", got="planes")
        names = r.items(raw.get("subframe_names"), (*path, "subframe_names"))
        poses = r.items(raw.get("subframe_poses"), (*path, "subframe_poses"))
        if len(names) != len(poses):  # subframes name points, they add no geometry
            raise r.error((*path, "subframe_poses"), f"expected {len(names)} poses, one per "
                          f"subframe name, got {len(poses)}", got=poses)
        r.mapping(raw.get("type"), (*path, "type"), ("key", "db"))  # recognition type
        prims = r.items(raw.get("primitives"), (*path, "primitives"))
        if "primitive_poses" in raw:
            prim_poses = r.items(raw["primitive_poses"], (*path, "primitive_poses"))
            if len(prim_poses) != len(prims):
                raise r.error((*path, "primitive_poses"), f"expected {len(prims)} poses, one "
                              f"per primitive, got {len(prim_poses)}", expected=len(prims),
                              got=prim_poses)
            locals_ = [r.pose(p, (*path, "primitive_poses", k)) for k, p in
                       enumerate(prim_poses)]
        elif len(prims) <= 1:
            locals_ = [np.eye(4)] * len(prims)  # one primitive: at the object's pose
        else:
            raise r.error((*path, "primitive_poses"), f"required for an object of "
                          f"{len(prims)} primitives", expected=len(prims))
        for k, (prim, T_local) in enumerate(zip(prims, locals_, strict=True)):
            obstacles.append(_primitive(r, prim, (*path, "primitives", k), T_object @ T_local))
            ids.append(oid if len(prims) == 1 else f"{oid}[{k}]")
    return obstacles, ids, object_ids


def _allowed_pairs(r: _Reader, data: dict, object_ids: set[str]) -> frozenset:
    acm = r.mapping(data.get("allowed_collision_matrix"), ("allowed_collision_matrix",),
                    _ACM_KEYS)
    root = ("allowed_collision_matrix",)
    names = r.names(acm.get("entry_names"), (*root, "entry_names"))
    rows = r.items(acm.get("entry_values"), (*root, "entry_values"))
    if len(rows) != len(names):
        raise r.error((*root, "entry_values"), f"expected {len(names)} rows (one per entry "
                      f"name), got {len(rows)}", expected=len(names), got=len(rows))
    pairs = set()
    for i, row in enumerate(rows):
        rpath = (*root, "entry_values", i)
        if isinstance(row, dict):  # rostopic echo: {enabled: [...]}
            row = r.mapping(row, rpath, ("enabled",)).get("enabled")
            rpath = (*rpath, "enabled")
        row = r.items(row, rpath)
        if len(row) != len(names):
            raise r.error(rpath, f"expected {len(names)} values, got {len(row)}",
                          expected=len(names), got=row)
        for j, v in enumerate(row):
            if not isinstance(v, bool):
                raise r.error((*rpath, j), f"expected true or false, got {v!r}", got=v)
            if not v or i == j:
                continue
            a, b = names[i], names[j]
            if (a in object_ids) and (b in object_ids):
                continue  # world objects are never checked against each other
            if (a in object_ids) != (b in object_ids):
                link, obj = (b, a) if a in object_ids else (a, b)
                raise r.error((*rpath, j), f"cannot be honoured: it allows link '{link}' to "
                              f"touch world object '{obj}' (the obstacle field and the checks "
                              "have no per-object exceptions)", got=v)
            pairs.add(frozenset((a, b)))
    dnames = r.names(acm.get("default_entry_names"), (*root, "default_entry_names"))
    dvalues = r.items(acm.get("default_entry_values"), (*root, "default_entry_values"))
    if len(dvalues) != len(dnames):
        raise r.error((*root, "default_entry_values"), f"expected {len(dnames)} values, got "
                      f"{len(dvalues)}", got=dvalues)
    for j, v in enumerate(dvalues):
        if v is not False:
            raise r.error((*root, "default_entry_values", j), f"cannot be honoured: a default "
                          f"entry allows '{dnames[j]}' to touch everything, world objects "
                          "included; list its pairs in entry_names / entry_values", got=v)
    return frozenset(pairs)


def read_scene(path: str | Path, *, base_frame: str | None = None) -> PlanningScene:
    """Read a MoveIt PlanningScene YAML file.

    Args:
        path: the scene file.
        base_frame: the robot's base link (URDF root), accepted as a frame in headers besides
            the planning frame ('' or 'world').
    Raises:
        SpecError / UnknownKeyError naming the file, the line and the key.
    """
    data, r, digest = _read(path)
    r.mapping(data, (), _SCENE_KEYS)
    name = r.text(data.get("name"), ("name",))
    model = r.text(data.get("robot_model_name"), ("robot_model_name",))
    robot_state = _joint_state(r, data.get("robot_state"), ("robot_state",))
    for i, lp in enumerate(r.items(data.get("link_padding"), ("link_padding",))):
        lp = r.mapping(lp, ("link_padding", i), ("link_name", "padding"), empty_ok=False)
        if r.number(lp.get("padding", 0.0), ("link_padding", i, "padding")) != 0.0:
            raise r.error(("link_padding", i, "padding"), "cannot be honoured: link padding is "
                          "not modelled (the obstacle field's margin plays that part)",
                          got=lp.get("padding"))
    for i, ls in enumerate(r.items(data.get("link_scale"), ("link_scale",))):
        ls = r.mapping(ls, ("link_scale", i), ("link_name", "scale"), empty_ok=False)
        if r.number(ls.get("scale", 1.0), ("link_scale", i, "scale")) != 1.0:
            raise r.error(("link_scale", i, "scale"), "cannot be honoured: link scaling is not "
                          "modelled", got=ls.get("scale"))
    r.items(data.get("object_colors"), ("object_colors",))  # colours: nothing to plan with
    frames = _frames(r, data, base_frame)
    world = r.mapping(data.get("world"), ("world",), ("collision_objects", "octomap"))
    r.empty(world.get("octomap"), ("world", "octomap"), "octomaps are not modelled")
    obstacles, ids, object_ids = _objects(r, world, frames)
    pairs = _allowed_pairs(r, data, object_ids)
    return PlanningScene(file=r.file, name=name, robot_model_name=model,
                         obstacles=tuple(obstacles), ids=tuple(ids), allowed_pairs=pairs,
                         robot_state=robot_state, sha256=digest)


# ---------------------------------------------------------------------------- the request
_REQUEST_KEYS = ("workspace_parameters", "start_state", "goal_constraints", "path_constraints",
                 "trajectory_constraints", "reference_trajectories", "pipeline_id",
                 "planner_id", "group_name", "num_planning_attempts", "allowed_planning_time",
                 "max_velocity_scaling_factor", "max_acceleration_scaling_factor",
                 "cartesian_speed_end_effector_link", "max_cartesian_speed")
_CONSTRAINTS_KEYS = ("name", "joint_constraints", "position_constraints",
                     "orientation_constraints", "visibility_constraints")
_JOINT_CONSTRAINT_KEYS = ("joint_name", "position", "tolerance_above", "tolerance_below",
                          "weight")
_POSITION_KEYS = ("header", "link_name", "target_point_offset", "constraint_region", "weight")
_ORIENTATION_KEYS = ("header", "orientation", "link_name", "absolute_x_axis_tolerance",
                     "absolute_y_axis_tolerance", "absolute_z_axis_tolerance",
                     "parameterization", "weight")


def _motor_vector(r: _Reader, robot, values: dict[str, float], paths: dict[str, tuple],
                  path: tuple, what: str) -> np.ndarray:
    """(N,) motor posture from {joint: value} (``paths``: the key path of each value): every
    motor joint given, locked joints at the robot file's values, no other joint."""
    motor = robot.joint_names
    for name, v in values.items():
        if name in motor:
            continue
        if name in robot.locked:
            locked = robot.locked[name][0]
            if abs(v - locked) > LOCKED_TOLERANCE:
                raise r.error(paths[name], f"{what}: locked joint '{name}' is at {v:.6g}, the "
                              f"robot file locks it at {locked:.6g} (they must agree within "
                              f"{LOCKED_TOLERANCE:g})", expected=locked, got=v)
            continue
        raise UnknownNameError("joint", name, [*motor, *robot.locked], file=r.file,
                               key=_dotted(paths[name]), line=key_line(r.lines, paths[name]))
    missing = [j for j in motor if j not in values]
    if missing:
        raise r.error(path, f"{what}: missing motor joints {', '.join(missing)} (every "
                      f"one of the robot's {len(motor)} is needed)", expected=list(motor))
    return np.array([values[j] for j in motor])


def _region(r: _Reader, raw, path: tuple, frame: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre (3,) [m] and tolerance [m] of a position constraint's region."""
    raw = r.mapping(raw, path, ("primitives", "primitive_poses", "meshes", "mesh_poses"),
                    empty_ok=False)
    if raw.get("meshes") or raw.get("mesh_poses"):
        raise r.error((*path, "meshes"), "cannot be honoured: mesh regions are not supported "
                      "(give a sphere or a box)", got="meshes")
    prims = r.items(raw.get("primitives"), (*path, "primitives"))
    poses = r.items(raw.get("primitive_poses"), (*path, "primitive_poses"))
    if len(prims) != 1 or len(poses) != 1:
        raise r.error((*path, "primitives"), f"expected one primitive and one pose, got "
                      f"{len(prims)} and {len(poses)}", expected=1, got=len(prims))
    prim = r.mapping(prims[0], (*path, "primitives", 0), ("type", "dimensions"),
                     empty_ok=False)
    kind = _primitive_type(prim.get("type"))
    dpath = (*path, "primitives", 0, "dimensions")
    if kind == "sphere":
        tol = float(r.vector(prim.get("dimensions"), 1, dpath, positive=True)[0])
    elif kind == "box":
        tol = 0.5 * float(np.min(r.vector(prim.get("dimensions"), 3, dpath, positive=True)))
    else:
        raise r.error((*path, "primitives", 0, "type"), f"cannot be honoured: a {kind!r} "
                      "region (give a sphere or a box)", expected=["sphere", "box"], got=kind)
    T = frame @ r.pose(poses[0], (*path, "primitive_poses", 0))
    return T[:3, 3].copy(), tol


def _pose_goal(r: _Reader, robot, c: dict, path: tuple, frames: dict) -> PoseGoal:
    positions = r.items(c.get("position_constraints"), (*path, "position_constraints"))
    orients = r.items(c.get("orientation_constraints"), (*path, "orientation_constraints"))
    if len(positions) != 1:
        raise r.error((*path, "position_constraints"), f"expected one position constraint "
                      f"(with at most one orientation constraint), got {len(positions)}",
                      expected=1, got=len(positions))
    if len(orients) > 1:
        raise r.error((*path, "orientation_constraints"), f"expected at most one, got "
                      f"{len(orients)}", expected=1, got=len(orients))

    def link_and_frame(raw, p):
        link = r.text(raw.get("link_name"), (*p, "link_name"))
        if link != robot.end_effector:
            raise r.error((*p, "link_name"), f"cannot be honoured: the constraint is on "
                          f"'{link}', the robot senses '{robot.end_effector}' (its "
                          "end_effector)", expected=robot.end_effector, got=link)
        header = r.mapping(raw.get("header"), (*p, "header"), _HEADER_KEYS)
        frame = r.text(header.get("frame_id"), (*p, "header", "frame_id"))
        if frame not in frames:
            raise r.error((*p, "header", "frame_id"), f"unknown frame '{frame}'; known: "
                          f"{', '.join(repr(f) for f in frames)}", got=frame)
        return frames[frame]

    p0 = (*path, "position_constraints", 0)
    pc = r.mapping(positions[0], p0, _POSITION_KEYS, empty_ok=False)
    frame = link_and_frame(pc, p0)
    if "target_point_offset" in pc:
        if np.any(r.point(pc["target_point_offset"], (*p0, "target_point_offset")) != 0):
            raise r.error((*p0, "target_point_offset"), "cannot be honoured: the target is the "
                          "end-effector frame's origin (put the offset into the robot file's "
                          "end_effector frame)", got=pc["target_point_offset"])
    position, tol = _region(r, pc.get("constraint_region"), (*p0, "constraint_region"), frame)
    rotation, otol = None, None
    if orients:
        o0 = (*path, "orientation_constraints", 0)
        oc = r.mapping(orients[0], o0, _ORIENTATION_KEYS, empty_ok=False)
        oframe = link_and_frame(oc, o0)
        if oc.get("parameterization", 0) not in (0, "XYZ_EULER_ANGLES"):
            raise r.error((*o0, "parameterization"), "cannot be honoured: only the default "
                          "(0, XYZ Euler angles) parameterization", got=oc["parameterization"])
        rotation = oframe[:3, :3] @ r.quaternion(oc.get("orientation"), (*o0, "orientation"))
        tols = [r.number(oc.get(f"absolute_{a}_axis_tolerance", 0.0),
                         (*o0, f"absolute_{a}_axis_tolerance"), nonnegative=True)
                for a in "xyz"]
        otol = min(tols) if min(tols) > 0 else None
    return PoseGoal(robot.end_effector, position, rotation, tol, otol)


def read_request(path: str | Path, robot, *, base_frame: str | None = None) -> MotionRequest:
    """Read a MoveIt MotionPlanRequest YAML file for ``robot`` (:class:`cortical.robot.Robot`).

    Args:
        path: the request file.
        robot: the robot; its motor joints give the order of the start and goal postures,
            its locked joints the values a start state must agree with.
        base_frame: the robot's base link, accepted in headers besides '' and 'world'.
    Raises:
        SpecError / UnknownKeyError / UnknownNameError naming the file, the line and the key;
        a LimitError is for the caller (the task) to raise, see :func:`cortical.task.load_task`.
    """
    data, r, digest = _read(path)
    r.mapping(data, (), _REQUEST_KEYS)
    for key, why in (("path_constraints", "path constraints are not modelled"),
                     ("trajectory_constraints", "trajectory constraints are not modelled"),
                     ("reference_trajectories", "reference trajectories are not modelled")):
        value = data.get(key)
        if isinstance(value, dict):
            value = {k: v for k, v in value.items() if v not in (None, [], "")}
            value = {k: v for k, v in value.items() if k != "name"}
        r.empty(value, (key,), why)
    for key in ("cartesian_speed_end_effector_link", "max_cartesian_speed"):
        if data.get(key) not in (None, "", 0, 0.0):
            raise r.error((key,), "cannot be honoured: the timing has no Cartesian speed "
                          "limit", got=data[key])
    frames = {f: np.eye(4) for f in _PLANNING_FRAMES}
    if base_frame:
        frames[base_frame] = np.eye(4)
    start = None
    if data.get("start_state") is not None:
        values = _joint_state(r, data["start_state"], ("start_state",))
        if values:
            paths = {n: ("start_state", "joint_state", "name", i)
                     for i, n in enumerate(values)}
            start = _motor_vector(r, robot, values, paths, ("start_state", "joint_state", "name"),
                                  "start state")
    goals = r.items(data.get("goal_constraints"), ("goal_constraints",))
    if len(goals) > 1:
        raise r.error(("goal_constraints",), f"cannot be honoured: {len(goals)} alternative "
                      "goals (give one)", expected=1, got=len(goals))
    goal_joints = goal_tol = goal_pose = None
    if goals:
        path = ("goal_constraints", 0)
        c = r.mapping(goals[0], path, _CONSTRAINTS_KEYS, empty_ok=False)
        r.empty(c.get("visibility_constraints"), (*path, "visibility_constraints"),
                "visibility constraints are not modelled")
        joints = r.items(c.get("joint_constraints"), (*path, "joint_constraints"))
        has_pose = bool(c.get("position_constraints") or c.get("orientation_constraints"))
        if joints and has_pose:
            raise r.error((*path, "position_constraints"), "cannot be honoured: a goal of "
                          "joint and pose constraints together (give one of them)")
        if joints:
            values, tols, paths = {}, {}, {}
            for i, jc in enumerate(joints):
                jp = (*path, "joint_constraints", i)
                jc = r.mapping(jc, jp, _JOINT_CONSTRAINT_KEYS, empty_ok=False)
                name = r.text(jc.get("joint_name"), (*jp, "joint_name"))
                if name in values:
                    raise r.error((*jp, "joint_name"), f"joint '{name}' is constrained twice",
                                  got=name)
                if "position" not in jc:
                    raise r.error((*jp, "position"), "required key is missing",
                                  expected="a value")
                values[name] = r.number(jc["position"], (*jp, "position"))
                paths[name] = (*jp, "joint_name")
                above = r.number(jc.get("tolerance_above", 0.0), (*jp, "tolerance_above"),
                                 nonnegative=True)
                below = r.number(jc.get("tolerance_below", 0.0), (*jp, "tolerance_below"),
                                 nonnegative=True)
                tols[name] = min(above, below)
            goal_joints = _motor_vector(r, robot, values, paths, (*path, "joint_constraints"),
                                        "joint goal")
            t = np.array([tols[j] for j in robot.joint_names])
            goal_tol = t if np.any(t > 0) else None
        elif has_pose:
            goal_pose = _pose_goal(r, robot, c, path, frames)
    budget = None
    if data.get("allowed_planning_time") is not None:
        budget = r.number(data["allowed_planning_time"], ("allowed_planning_time",),
                          positive=True)

    def scaling(key):
        v = r.number(data.get(key, 0.0), (key,), nonnegative=True)
        if v > 1:
            raise r.error((key,), f"expected a fraction in [0, 1] (0 means 1), got {v!r}",
                          expected="[0, 1]", got=v)
        return 1.0 if v == 0 else v

    attempts = data.get("num_planning_attempts", 1)
    if isinstance(attempts, bool) or not isinstance(attempts, int) or attempts < 0:
        raise r.error(("num_planning_attempts",), f"expected an integer >= 0, got "
                      f"{attempts!r}", got=attempts)
    workspace = None
    if data.get("workspace_parameters") is not None:
        wp = ("workspace_parameters",)
        w = r.mapping(data["workspace_parameters"], wp, ("header", "min_corner", "max_corner"))
        header = r.mapping(w.get("header"), (*wp, "header"), _HEADER_KEYS)
        r.text(header.get("frame_id"), (*wp, "header", "frame_id"))

        workspace = tuple(r.point(w.get(key, [0.0, 0.0, 0.0]), (*wp, key))
                          for key in ("min_corner", "max_corner"))
    return MotionRequest(
        file=r.file, start=start, goal_joints=goal_joints, goal_tolerance=goal_tol,
        goal_pose=goal_pose, time_budget=budget,
        velocity_scaling=scaling("max_velocity_scaling_factor"),
        acceleration_scaling=scaling("max_acceleration_scaling_factor"),
        group_name=r.text(data.get("group_name"), ("group_name",)),
        planner_id=r.text(data.get("planner_id"), ("planner_id",)),
        pipeline_id=r.text(data.get("pipeline_id"), ("pipeline_id",)),
        num_planning_attempts=max(int(attempts), 1), workspace=workspace, sha256=digest)
