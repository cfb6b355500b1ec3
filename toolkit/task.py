"""Task files (``tasks/<name>.yaml``) to a frozen :class:`Task`.

A task names the robot, the map, the start posture, one target or a sequence of waypoints,
the timing of the virtual target, the weighted fields of eq. 8, the obstacles, and how the
planner senses the hand. Every key is documented in the README ("Task files"); unknown keys
are errors that name the key, the allowed ones and the closest match.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from .errors import SpecError
from .files import key_line, load_yaml, missing_file_hint, sha256_text
from .rotations import quaternion_to_matrix, rpy_to_matrix
from .spec import FiniteFloat, Int, PositiveFloat, Strict, check_vector, validate

__all__ = ["Task", "TargetSpec", "load_task", "TaskFile", "HAND_MODES", "GRADIENT_FORMS",
           "rotation_from", "rpy_to_matrix"]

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
            from .scene import QUATERNION_TOLERANCE

            nq = float(np.linalg.norm(self.quaternion))
            if abs(nq - 1.0) > QUATERNION_TOLERANCE:
                raise ValueError(f"'quaternion' must be a unit quaternion (norm 1 within "
                                 f"{QUATERNION_TOLERANCE:g}; it is then normalized), got norm "
                                 f"{nq:.6g}")
        return self


class TargetFile(Strict):
    position: list[FiniteFloat] | None = None
    orientation: OrientationSpec | None = None
    joints: list[FiniteFloat] | None = None

    @model_validator(mode="after")
    def _three(self):
        if (self.position is None) == (self.joints is None):
            raise ValueError("give exactly one of 'position' [m] or 'joints' [rad]")
        if self.joints is not None:
            if self.orientation is not None:
                raise ValueError("'orientation' goes with 'position', not with 'joints'")
            return self
        if len(self.position) != 3:
            raise ValueError(f"'position' needs 3 numbers [m], got {len(self.position)}")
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


class TimingFile(Strict):
    """How the planned path is timed (``timing:`` in a task file); see
    :class:`cortical.timing.TimingSettings`."""

    mode: Literal["limits", "planned"] = "limits"
    jerk: bool = True
    scale: PositiveFloat = Field(1.0, le=1.0)


class TaskFile(Strict):
    """The task file format (see the README for each key)."""

    robot: str
    map: str | None = None
    start: str | list[FiniteFloat]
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
    fields: FieldsFile = Field(default_factory=FieldsFile)
    obstacles: list[dict] = Field(default_factory=list)
    virtual_target: Literal["auto", "navigation", "straight"] = "auto"
    navigation: NavigationFile = Field(default_factory=NavigationFile)
    rate: PositiveFloat = Field(1000.0, description="control rate of the trajectory [Hz]")
    timing: TimingFile = Field(default_factory=TimingFile)
    seed: Int = Field(0, ge=0)

    @model_validator(mode="after")
    def _targets(self):
        if (self.target is None) == (self.waypoints is None):
            raise ValueError("give exactly one of 'target' or 'waypoints'")
        if self.waypoints is not None and not self.waypoints:
            raise ValueError("'waypoints' must hold at least one target")
        return self


@dataclass(frozen=True)
class TargetSpec:
    """One target: position (3,) [m] in the base frame, optional rotation (3, 3)."""

    position: np.ndarray
    rotation: np.ndarray | None = None
    joints: np.ndarray | None = None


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

    @property
    def fingerprint(self) -> str:
        """SHA-256 of the task's content (keys sorted), recorded in trajectories."""
        return sha256_text(json.dumps(self.raw, sort_keys=True, default=str))

    def replace(self, **changes) -> Task:
        from dataclasses import replace as _replace

        return _replace(self, **changes)


def rotation_from(spec: OrientationSpec) -> np.ndarray:
    """Rotation matrix (3, 3) of an orientation spec (rpy or quaternion [x, y, z, w])."""
    if spec.rpy is not None:
        return rpy_to_matrix(spec.rpy)
    return quaternion_to_matrix(spec.quaternion)


def _target(t: TargetFile) -> TargetSpec:
    if t.joints is not None:  # the hand's pose at the posture: filled in where the robot is
        return TargetSpec(np.full(3, np.nan), None, np.asarray(t.joints, float))
    rot = rotation_from(t.orientation) if t.orientation is not None else None
    return TargetSpec(np.asarray(t.position, float), rot)


def load_task(path: str | Path) -> Task:
    """Read and validate a task file. Raises SpecError naming the file, line and key."""
    path = Path(path)
    data, lines = load_yaml(path, kind="task file")
    if "urdf" in data and "robot" not in data:
        raise SpecError("this is a robot file; a task file names a 'robot', a 'start' and a "
                        "'target' (see the README, 'Task files')", file=path)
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
        raise SpecError(f"a map is required with hand: {spec.hand} (or use hand: exact)",
                        key="map", file=path, line=None)
    if isinstance(spec.start, list):
        start = tuple(check_vector(spec.start, len(spec.start), key="start", file=path,
                                   line=key_line(lines, ("start",))))
    else:
        start = spec.start
    targets = (_target(spec.target),) if spec.target else tuple(_target(w) for w in spec.waypoints)
    obstacles = ()
    if spec.obstacles:
        from .scene import parse_obstacles

        obstacles = parse_obstacles(spec.obstacles, file=path, base_dir=base, key="obstacles")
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
        refine=spec.refine, tolerance=spec.tolerance,
        orientation_tolerance=spec.orientation_tolerance, restarts=spec.restarts,
        fields=spec.fields, obstacles=obstacles, seed=spec.seed, raw=data,
        virtual_target=spec.virtual_target, navigation=spec.navigation, rate=spec.rate,
        timing=spec.timing,
    )
