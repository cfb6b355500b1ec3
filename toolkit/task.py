"""Task files (``tasks/<name>.yaml``) to a frozen :class:`Task`.

A task names the robot, the map, the start posture, one target or a sequence of waypoints,
the timing of the virtual target, the weighted fields of eq. 8, the obstacles, and how the
planner senses the hand. Every key is documented in docs/files.md ("Task files"); unknown keys
are errors that name the key, the allowed ones and the closest match.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin
from pydantic import Field, model_validator

from .errors import SpecError, UnknownNameError
from .files import key_line, load_yaml, missing_file_hint, sha256_text
from .geometry import geometry_cache_file
from .moveit import MotionRequest, PlanningScene, read_request, read_scene
from .robot import Robot
from .rotations import quaternion_to_matrix, rpy_to_matrix
from .scene import QUATERNION_TOLERANCE, parse_obstacles
from .spec import FiniteFloat, Int, PositiveFloat, Strict, check_vector, validate

__all__ = ["Task", "TargetSpec", "load_task", "joint_target", "TaskFile", "TargetFile",
           "HAND_MODES", "GRADIENT_FORMS", "rotation_from", "rpy_to_matrix", "no_map_message"]

HAND_MODES = ("map", "sensed", "exact")
# bounds of one plan's size (memory: the descent keeps every step, the trajectory every sample)
MAX_STEPS = 1_000_000  # descent steps over all targets, (duration + hold) / dt each
MAX_SAMPLES = 20_000_000  # trajectory samples at the control rate
GRADIENT_FORMS = ("exact", "paper")


class OrientationSpec(Strict):
    """Hand orientation: ``rpy`` (fixed-axis roll, pitch, yaw [rad]; R = Rz Ry Rx, as URDF)
    or ``quaternion`` ([x, y, z, w])."""

    rpy: list[FiniteFloat] | None = None
    quaternion: list[FiniteFloat] | None = None

    @model_validator(mode="after")
    def _one(self):
        if (self.rpy is None) == (self.quaternion is None):
            raise ValueError("give exactly one of 'rpy' [r, p, y] or 'quaternion' [x, y, z, w]")
        if self.rpy is not None and len(self.rpy) != 3:
            raise ValueError(f"'rpy' needs 3 numbers, got {len(self.rpy)}")
        if self.quaternion is not None:
            if len(self.quaternion) != 4:
                raise ValueError(f"'quaternion' needs 4 numbers, got {len(self.quaternion)}")
            nq = float(np.linalg.norm(self.quaternion))
            if abs(nq - 1.0) > QUATERNION_TOLERANCE:
                raise ValueError(f"'quaternion' must be a unit quaternion (norm 1 within "
                                 f"{QUATERNION_TOLERANCE:g}; it is then normalized), got norm "
                                 f"{nq:.6g}")
        return self


class TargetFile(Strict):
    """One target: a hand ``position`` [m] (with an optional ``orientation``), or a joint-space
    goal: ``joints`` (N values [rad] in the robot file's ``joints`` order, or {joint: value})
    or ``posture`` (a name of the robot file's ``postures``)."""

    position: list[FiniteFloat] | None = None
    orientation: OrientationSpec | None = None
    joints: list[FiniteFloat] | dict[str, FiniteFloat] | None = None
    posture: str | None = None

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("position", "joints", "posture") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of 'position' [x, y, z], 'joints' (a list or "
                             "{joint: value}) or 'posture' (a name)"
                             + (f", got {' and '.join(given)}" if given else ""))
        if self.position is not None and len(self.position) != 3:
            raise ValueError(f"'position' needs 3 numbers [m], got {len(self.position)}")
        if self.orientation is not None and self.position is None:
            raise ValueError("'orientation' goes with 'position' (a joint goal sets the whole "
                             "posture)")
        return self


class TargetFieldFile(Strict):
    weight: FiniteFloat = 1.0
    orientation_weight: FiniteFloat = Field(0.0, ge=0)


class WeightFile(Strict):
    weight: FiniteFloat = 1.0


class JointLimitsFile(Strict):
    weight: FiniteFloat = 1.0
    margin: PositiveFloat = 0.1


class RepulsionFile(Strict):
    weight: FiniteFloat = 1.0
    posture: str | list[FiniteFloat]
    width: PositiveFloat = 0.3


class ObstacleFieldFile(Strict):
    weight: FiniteFloat = 0.3
    margin: PositiveFloat = 0.05
    evaluate: Literal["spheres", "map", "exact"] = "spheres"
    lazy: bool = True
    order: Literal[0, 1] = 1
    variance: PositiveFloat | Literal["auto"] | None = "auto"


class SelfCollisionFile(Strict):
    weight: FiniteFloat = 1.0
    margin: PositiveFloat = 0.03


class FieldsFile(Strict):
    target: TargetFieldFile = Field(default_factory=TargetFieldFile)
    parallelism: WeightFile | None = None
    joint_limits: JointLimitsFile | None = Field(default_factory=JointLimitsFile)
    repulsion: RepulsionFile | None = None
    obstacles: ObstacleFieldFile | None = None
    self_collision: SelfCollisionFile | None = None


class NavigationFile(Strict):
    """Tuning of the navigation field (``navigation:`` in a task file).

    The navigation's keys are the fields of :class:`cortical.navigation.NavigationSettings`,
    whose defaults are the one list of them: a key the file leaves out reads None here and
    gets its default there (:func:`cortical.assemble.navigation_settings`). ``weight`` is the
    posture field's along the route (:class:`cortical.fields.PostureField`)."""

    # None: left out, NavigationSettings' default (a null in the file is still an error)
    goals: Int = Field(None, ge=1)
    repairs: Int = Field(None, ge=0)
    grow: Int = Field(None, ge=0)
    clearance: FiniteFloat = None
    goal_clearance: FiniteFloat = None
    edge_step: PositiveFloat = None
    connect: Int = Field(None, ge=1)
    shortcuts: Int = Field(None, ge=0)
    bridge: Int = Field(None, ge=0)
    weight: PositiveFloat = 10.0
    seed: Int = Field(None, ge=0)
    search: Literal["lazy", "full"] = None
    funnel: FiniteFloat = Field(None, ge=0)
    greedy: FiniteFloat = Field(None, ge=1)


class TimingFile(Strict):
    """How the planned path is timed (``timing:`` in a task file); see
    :class:`cortical.timing.TimingSettings`."""

    mode: Literal["limits", "planned"] = "limits"
    jerk: bool = True
    scale: PositiveFloat = Field(1.0, le=1.0)
    solver: Literal["compiled", "toppra"] = "compiled"


class TaskFile(Strict):
    """The task file format (docs/files.md, "Task files", documents each key)."""

    robot: str
    map: str | None = None
    scene: str | None = Field(None, description="a MoveIt PlanningScene YAML (relative path)")
    request: str | None = Field(None, description="a MoveIt MotionPlanRequest YAML")
    start: str | list[FiniteFloat] | None = None
    target: TargetFile | None = None
    waypoints: list[TargetFile] | None = None
    duration: PositiveFloat
    dt: PositiveFloat
    hold: FiniteFloat = Field(1.0, ge=0, description="time after the virtual target arrives [s]")
    gain: PositiveFloat | None = None
    max_step: PositiveFloat = 0.05
    profile: Literal["minimum_jerk", "linear"] = "minimum_jerk"
    hand: Literal["map", "sensed", "exact"] = "sensed"
    gradient: Literal["exact", "paper"] = "exact"
    refine: bool = True
    tolerance: PositiveFloat = 0.001
    orientation_tolerance: PositiveFloat = 0.01
    restarts: Int = Field(8, ge=0)
    time_budget: PositiveFloat | None = Field(
        None, description="planning time budget [s]; default: the request's allowed_planning_time")
    fields: FieldsFile = Field(default_factory=FieldsFile)
    obstacles: list[dict] = Field(default_factory=list)
    virtual_target: Literal["auto", "navigation", "straight"] = "auto"
    navigation: NavigationFile = Field(default_factory=NavigationFile)
    rate: PositiveFloat = Field(1000.0, description="control rate of the trajectory [Hz]")
    timing: TimingFile = Field(default_factory=TimingFile)
    seed: Int = Field(0, ge=0)

    @model_validator(mode="after")
    def _targets(self):
        if self.target is not None and self.waypoints is not None:
            raise ValueError("give exactly one of 'target' or 'waypoints'")
        if self.request is None and self.target is None and self.waypoints is None:
            raise ValueError("give exactly one of 'target' or 'waypoints' (or a 'request' "
                             "with a goal)")
        if self.request is None and self.start is None:
            raise ValueError("'start' is required (a posture name or joint values), unless a "
                             "'request' gives the start state")
        if self.waypoints is not None and not self.waypoints:
            raise ValueError("'waypoints' must hold at least one target")
        return self


@dataclass(frozen=True)
class TargetSpec:
    """One target: position (3,) [m] in the base frame, optional rotation (3, 3).

    A joint-space goal (a task's ``target: {joints: ...}`` or ``{posture: NAME}``, a MoveIt
    request's joint constraints) also has ``joints`` (N,) [rad], in the robot's motor-joint
    order; ``position`` and ``rotation`` are then the hand pose of that posture (rotation when
    the robot senses the hand's orientation, else None), so that a consumer which only knows
    hand targets still plans towards it. ``joint_tolerance`` (N,) [rad] is the request's
    per-joint tolerance, None: the planner's own.
    """

    position: np.ndarray
    rotation: np.ndarray | None = None
    joints: np.ndarray | None = None
    joint_tolerance: np.ndarray | None = None


@dataclass(frozen=True)
class Task:
    """A validated task. Paths are absolute; see :class:`TaskFile` for the meaning of keys."""

    file: Path | None
    robot_file: Path
    map_file: Path | None
    start: str | tuple[float, ...]
    targets: tuple[TargetSpec, ...]
    duration: float
    dt: float
    hold: float
    gain: float | None
    max_step: float
    profile: str
    hand: str
    gradient: str
    refine: bool
    tolerance: float
    orientation_tolerance: float
    restarts: int
    fields: FieldsFile
    obstacles: tuple  # tuple[cortical.scene.Obstacle, ...]
    seed: int
    raw: dict
    virtual_target: str = "auto"
    navigation: NavigationFile = NavigationFile()
    rate: float = 1000.0
    timing: TimingFile = TimingFile()
    time_budget: float | None = None  # [s]: time_budget, else the request's allowed_planning_time
    scene: PlanningScene | None = None  # the task's ``scene`` file, read
    request: MotionRequest | None = None  # the task's ``request`` file, read

    @property
    def fingerprint(self) -> str:
        """SHA-256 of the task's content (keys sorted) and of its MoveIt files' texts, recorded
        in trajectories."""
        doc = dict(self.raw)
        for key, read in (("scene", self.scene), ("request", self.request)):
            if read is not None:
                doc[f"{key}_sha256"] = read.sha256
        return sha256_text(json.dumps(doc, sort_keys=True, default=str))

    def replace(self, **changes) -> Task:
        from dataclasses import replace as _replace

        return _replace(self, **changes)


def rotation_from(spec: OrientationSpec) -> np.ndarray:
    """Rotation matrix (3, 3) of an orientation spec (rpy or quaternion [x, y, z, w])."""
    if spec.rpy is not None:
        return rpy_to_matrix(spec.rpy)
    return quaternion_to_matrix(spec.quaternion)


def _target(t: TargetFile, where: tuple, path: Path, lines: dict, robot_of) -> TargetSpec:
    """The target of a task file's ``target`` or ``waypoints[i]`` (``where``: its key path);
    ``robot_of()`` gives the robot, built only for joint-space goals."""
    if t.position is not None:
        rot = rotation_from(t.orientation) if t.orientation is not None else None
        return TargetSpec(np.asarray(t.position, float), rot)
    robot = robot_of()
    if t.posture is not None:
        key = ".".join((*map(str, where), "posture"))
        joints = robot.posture(t.posture, key=key, file=path)
    else:
        key = ".".join((*map(str, where), "joints"))
        line = key_line(lines, (*where, "joints"))
        if isinstance(t.joints, dict):
            unknown = [j for j in t.joints if j not in robot.joint_names]
            if unknown:
                raise UnknownNameError("joint", unknown[0], robot.joint_names, file=path,
                                       key=f"{key}.{unknown[0]}",
                                       line=key_line(lines, (*where, "joints", unknown[0])))
            missing = [j for j in robot.joint_names if j not in t.joints]
            if missing:
                raise SpecError(f"missing motor joints {', '.join(missing)} (every one "
                                f"of the robot's {robot.nq} is needed)", key=key, file=path,
                                line=line, expected=list(robot.joint_names), got=t.joints)
            values = [t.joints[j] for j in robot.joint_names]
        else:
            values = list(t.joints)
        try:
            joints = robot.posture(values, key=key, file=path)
        except SpecError as exc:
            exc.line = line
            raise
    return joint_target(robot, joints, key=key, file=path,
                        line=key_line(lines, (*where, "joints" if t.joints else "posture")))


def joint_target(robot, joints, *, tolerance=None, key: str = "target", file=None,
                 line=None) -> TargetSpec:
    """A joint-space :class:`TargetSpec` for ``robot``: ``joints`` (N,) [rad] checked within
    the joint limits (LimitError naming ``key``), with the hand pose of that posture."""
    try:
        q = robot.check_limits(np.asarray(joints, float), key=key, file=file,
                               what="joint target")
    except SpecError as exc:
        exc.line = line
        raise
    pose = robot.hand_pose(q)
    rotation = np.array(pose.rotation) if robot.has_orientation else None
    return TargetSpec(np.array(pose.translation), rotation, q,
                      None if tolerance is None else np.asarray(tolerance, float))


def _self_pairs_checked(robot, pairs) -> list[tuple[str, str]]:
    """The link pairs of ``pairs`` that ``robot`` checks for self-collision (sorted)."""
    if not pairs:
        return []
    geometry = robot.collision_geometry
    checked = {frozenset((geometry.links[g], geometry.links[h])) for g, h in geometry.self_pairs}
    return sorted(tuple(sorted(p)) for p in pairs if p in checked)


def no_map_message(hand: str, robot_file: Path) -> str:
    """Why a task without ``map:`` is an error (unless ``hand: exact``): no other map, nor a
    default path, is ever taken in its place (a map of another robot plans nonsense)."""
    return (f"the task names no map, and hand: {hand} plans on a map of its robot; add "
            f"'map: FILE.npz' (made by 'cortical train {robot_file} -o FILE.npz', or by "
            "'cortical plan --train' once named), or use hand: exact")


def load_task(path: str | Path, robot=None) -> Task:
    """Read and validate a task file. Raises SpecError naming the file, line and key.

    ``robot`` (a :class:`cortical.robot.Robot` of the task's robot file) is used where the task
    needs it: joint-space targets, a MoveIt ``request`` or ``scene``; without it the robot is
    built from the robot file then.
    """
    path = Path(path)
    data, lines = load_yaml(path, kind="task file")
    if "urdf" in data and "robot" not in data:
        raise SpecError("this is a robot file; a task file names a 'robot', a 'start' and a "
                        "'target' (docs/files.md, 'Task files')", file=path)
    spec: TaskFile = validate(TaskFile, data, file=path, lines=lines)
    base = path.resolve().parent
    robot_file = (base / spec.robot).resolve()
    if not robot_file.is_file():
        raise SpecError(f"robot file not found: {robot_file}{missing_file_hint(robot_file)}",
                        key="robot", file=path,
                        line=key_line(lines, ("robot",)), expected="an existing robot YAML",
                        got=spec.robot)
    map_file = (base / spec.map).resolve() if spec.map else None
    if map_file is not None and map_file.is_dir():
        raise SpecError(f"{map_file} is a folder, expected a map file (.npz)", key="map",
                        file=path, line=key_line(lines, ("map",)))
    if map_file is None and spec.hand != "exact":
        raise SpecError(no_map_message(spec.hand, robot_file), key="map", file=path)
    robots = [robot]

    def robot_of():
        if robots[0] is None:
            robots[0] = Robot.from_file(robot_file)
            if map_file is not None and map_file.is_file():
                robots[0].geometry_cache = geometry_cache_file(map_file)
        return robots[0]

    def moveit_file(key):
        name = getattr(spec, key)
        if name is None:
            return None
        f = (base / name).resolve()
        if not f.is_file():
            raise SpecError(f"MoveIt file not found: {f}{missing_file_hint(f)}", key=key,
                            file=path, line=key_line(lines, (key,)),
                            expected="an existing YAML file", got=name)
        return f

    scene_file, request_file = moveit_file("scene"), moveit_file("request")
    scene = request = None
    if scene_file is not None:
        scene = read_scene(scene_file, base_frame=robot_of().model.frames[1].name)
        links = {f.name for f in robot_of().full_model.frames if f.type == pin.FrameType.BODY}
        unknown = sorted({name for pair in scene.allowed_pairs for name in pair} - links)
        if unknown:
            raise UnknownNameError("link", unknown[0], sorted(links), file=scene_file,
                                   key="allowed_collision_matrix.entry_names")
        checked = _self_pairs_checked(robot_of(), scene.allowed_pairs)
        if checked:
            listing = ", ".join(f"[{a}, {b}]" for a, b in checked)
            raise SpecError(f"allows {listing}, which {robot_file.name} checks for "
                            f"self-collision: add them to its disable_collisions (the map's "
                            "self-collision data is built from the robot file's pairs)",
                            key="allowed_collision_matrix", file=scene_file,
                            expected="pairs the robot file disables", got=checked)
    if request_file is not None:
        request = read_request(request_file, robot_of(),
                               base_frame=robot_of().model.frames[1].name)
    # the task's own start and targets override the request's
    if spec.start is not None:
        if isinstance(spec.start, list):
            start = tuple(check_vector(spec.start, len(spec.start), key="start", file=path,
                                       line=key_line(lines, ("start",))))
        else:
            start = spec.start
    elif request.start is not None:
        start = tuple(float(v) for v in request.start)
        robot_of().check_limits(request.start, key="start_state.joint_state",
                                file=request_file, what="start state")
    else:
        raise SpecError("neither the task ('start') nor the request (start_state) gives a "
                        "start posture", key="start", file=path, expected="a posture")
    if spec.target is not None:
        targets = (_target(spec.target, ("target",), path, lines, robot_of),)
    elif spec.waypoints is not None:
        targets = tuple(_target(w, ("waypoints", i), path, lines, robot_of)
                        for i, w in enumerate(spec.waypoints))
    elif request.goal_joints is not None:
        targets = (joint_target(robot_of(), request.goal_joints,
                                tolerance=request.goal_tolerance,
                                key="goal_constraints[0].joint_constraints", file=request_file),)
    elif request.goal_pose is not None:
        targets = (TargetSpec(request.goal_pose.position, request.goal_pose.rotation),)
    else:
        raise SpecError("neither the task ('target' or 'waypoints') nor the request "
                        "(goal_constraints) gives a goal", key="target", file=path,
                        expected="a target")
    tolerance, orientation_tolerance, timing = (spec.tolerance, spec.orientation_tolerance,
                                                spec.timing)
    if request is not None:
        goal = request.goal_pose
        if goal is not None and spec.target is None and spec.waypoints is None:
            if "tolerance" not in data and goal.position_tolerance is not None:
                tolerance = goal.position_tolerance
            if "orientation_tolerance" not in data and goal.orientation_tolerance is not None:
                orientation_tolerance = goal.orientation_tolerance
        if "scale" not in (data.get("timing") or {}):
            scale = min(request.velocity_scaling, request.acceleration_scaling)
            timing = timing.model_copy(update={"scale": scale})
    obstacles = scene.obstacles if scene is not None else ()
    if spec.obstacles:
        obstacles = obstacles + parse_obstacles(spec.obstacles, file=path, base_dir=base,
                                                key="obstacles")
    if not spec.dt < spec.duration:
        raise SpecError(f"'dt' ({spec.dt} s) must be smaller than 'duration' ({spec.duration} s)",
                        key="dt", file=path, line=key_line(lines, ("dt",)))
    steps = (spec.duration + spec.hold) / spec.dt * len(targets)
    if steps > MAX_STEPS:
        raise SpecError(f"the plan would take up to {steps:.3g} descent steps ((duration + "
                        f"hold) / dt per target); at most {MAX_STEPS:,}: a larger dt or a "
                        "shorter duration", key="dt",
                        file=path, line=key_line(lines, ("dt",)))
    samples = (spec.duration + spec.hold) * spec.rate * len(targets)
    if samples > MAX_SAMPLES:
        raise SpecError(f"the trajectory would hold up to {samples:.3g} samples ((duration + "
                        f"hold) x rate per target); at most {MAX_SAMPLES:,}: a lower rate",
                        key="rate", file=path,
                        line=key_line(lines, ("rate",)))
    return Task(
        file=path.resolve(), robot_file=robot_file, map_file=map_file, start=start,
        targets=targets, duration=spec.duration, dt=spec.dt, hold=spec.hold, gain=spec.gain,
        max_step=spec.max_step, profile=spec.profile, hand=spec.hand, gradient=spec.gradient,
        refine=spec.refine, tolerance=tolerance,
        orientation_tolerance=orientation_tolerance, restarts=spec.restarts,
        fields=spec.fields, obstacles=obstacles, seed=spec.seed, raw=data,
        virtual_target=spec.virtual_target, navigation=spec.navigation, rate=spec.rate,
        timing=timing, time_budget=spec.time_budget if spec.time_budget is not None else (
            None if request is None else request.time_budget),
        scene=scene, request=request,
    )
