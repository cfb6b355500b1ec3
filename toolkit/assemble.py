"""A task file turned into a planner, and the plan it makes (:func:`plan_task`).

:func:`task_planner` reads what a task names (robot, map checked against it), builds its
weighted fields (:func:`build_fields`, eq. 8), the navigation (:func:`navigation_settings`)
when the virtual target follows it, the collision validator of the refinement's motions and
the start check, and returns the :class:`cortical.planner.Planner` with its start posture and
the record's metadata; :func:`plan_task` plans with it.
"""

from __future__ import annotations

from dataclasses import asdict, is_dataclass, replace
from pathlib import Path

import numpy as np

from .check import check_trajectory
from .clearance import cover_for_map, sphere_cover
from .descent import PlannerSettings, joint_box
from .errors import RobotError, SpecError
from .fields import (
    Field,
    JointLimitField,
    ParallelismField,
    PostureField,
    RepulsionField,
    TargetField,
)
from .geometry import geometry_cache_file
from .map import CorticalMap
from .navigation import NavigationSettings, navigator_for
from .obstacles import ObstacleField, SelfCollisionField, SphereObstacleField
from .planner import Planner
from .record import PlanResult
from .robot import Robot
from .scene import Scene
from .task import ObstacleFieldFile, SelfCollisionFile, Task, load_task, no_map_message
from .timing import TimingSettings
from .trajectory import Trajectory

__all__ = ["settings_from_task", "build_fields", "uses_navigation", "navigation_settings",
           "check_start_clear", "plan_task", "task_planner", "with_task_meta",
           "final_check"]


def settings_from_task(task: Task) -> PlannerSettings:
    return PlannerSettings(
        dt=task.dt, duration=task.duration, hold=task.hold, gain=task.gain,
        max_step=task.max_step, profile=task.profile, hand=task.hand, gradient=task.gradient,
        refine=task.refine, tolerance=task.tolerance,
        orientation_tolerance=task.orientation_tolerance, restarts=task.restarts, seed=task.seed,
        timing=TimingSettings(rate=task.rate, mode=task.timing.mode, jerk=task.timing.jerk,
                              scale=task.timing.scale, solver=task.timing.solver),
    )


def build_fields(robot, cmap: CorticalMap | None, task: Task) -> list[Field]:
    """The weighted fields of a task (eq. 8), in the order target, parallelism, joint limits,
    repulsion, obstacles. Fields with weight 0 are left out."""
    f = task.fields
    fields: list[Field] = [TargetField(f.target.weight, f.target.orientation_weight)]
    if f.parallelism is not None:
        fields.append(ParallelismField(f.parallelism.weight))
    if f.joint_limits is not None:
        lo, hi = joint_box(robot, cmap)
        m = f.joint_limits.margin
        for t in task.targets:  # a joint goal inside the band: the band ends at the goal
            if t.joints is not None and len(t.joints) == len(lo):
                q = np.asarray(t.joints, float)
                lo = np.minimum(lo, q - m)
                hi = np.maximum(hi, q + m)
        fields.append(JointLimitField(lo, hi, f.joint_limits.weight, m))
    if f.repulsion is not None:
        posture = robot.posture(f.repulsion.posture, key="fields.repulsion.posture",
                                file=task.file)
        fields.append(RepulsionField(posture, f.repulsion.weight, f.repulsion.width))
    if task.obstacles:
        o = f.obstacles or ObstacleFieldFile()
        if f.obstacles is None and uses_navigation(task, cmap):
            # the route keeps the navigation's clearance: the field guards only that
            o = ObstacleFieldFile(margin=max(navigation_settings(task).clearance, 1e-3))
        scene = Scene(task.obstacles)
        if o.evaluate == "spheres":
            fields.append(SphereObstacleField(_cover(robot, cmap), scene, o.weight, o.margin))
        else:
            fields.append(ObstacleField(robot.collision_geometry, scene, weight=o.weight,
                                        margin=o.margin, cache_dir=_cache_dir(task),
                                        lazy=o.lazy, order=o.order, variance=o.variance,
                                        evaluate=o.evaluate))

    sc = f.self_collision or SelfCollisionFile()  # on by default; weight 0 switches it off
    if sc.weight != 0.0 and robot.collision_geometry.self_pairs:
        fields.append(SelfCollisionField(_cover(robot, cmap), sc.weight, sc.margin))
    if uses_navigation(task, cmap):
        fields.append(PostureField(task.navigation.weight))
    return [fl for fl in fields if fl.weight != 0.0]


def _cover(robot, cmap: CorticalMap | None):
    """The sphere cover of the robot's links (:mod:`cortical.clearance`), placed at the map's
    prototypes when there is a map."""
    geometry = robot.collision_geometry
    return sphere_cover(geometry) if cmap is None else cover_for_map(geometry, cmap)


def uses_navigation(task: Task, cmap: CorticalMap | None) -> bool:
    """Whether the task's virtual target follows the navigation field (``virtual_target``:
    ``navigation``, or ``auto`` with obstacles) rather than a straight line; it needs a map."""
    if cmap is None or task.virtual_target == "straight":
        return False
    return task.virtual_target == "navigation" or bool(task.obstacles)


def navigation_settings(task: Task) -> NavigationSettings:
    """The navigation's settings of a task: the keys its ``navigation:`` block gives (the
    others keep :class:`cortical.navigation.NavigationSettings`' defaults), the goal postures
    keeping the joint-limit field's margin, the task's time budget its own."""
    limits = task.fields.joint_limits
    given = task.navigation.model_dump(exclude_none=True, exclude={"weight"})
    return NavigationSettings(**given, budget=task.time_budget,
                              limit_margin=limits.margin if limits is not None else 0.0)


def _cache_dir(task: Task) -> Path | None:
    if task.map_file is None:
        return None
    return task.map_file.parent


def _plain(value):
    """A settings value for the JSON record (dataclasses as mappings)."""
    return asdict(value) if is_dataclass(value) else value


def _collision_validator(robot, task: Task):
    """A check that a motion segment (times (K,), postures (K, N)) is collision-free against
    the task's obstacles and the robot itself, used to reject a refinement that would cut
    through them. A segment that starts in self-collision is only asked not to add new
    colliding pairs (the descent may have been unable to leave one). None when the robot has
    no collision geometry and the task no obstacles."""
    try:
        geometry = robot.collision_geometry
    except RobotError:
        if task.obstacles:
            raise
        return None
    scene = Scene(task.obstacles)

    def ok(times: np.ndarray, postures: np.ndarray) -> bool:
        seg = Trajectory(times, postures, robot.joint_names)
        report = check_trajectory(geometry, scene, seg, clearance=False)
        if report.collisions:
            return False
        before = {(a, b) for a, b in geometry.collides(postures[0], None)}
        return all((a, b) in before for _, a, b in report.self_collisions)

    return ok


def check_start_clear(robot, start: np.ndarray, task: Task) -> None:
    """Raise SpecError (key ``start``) naming every colliding pair when the start posture
    already collides with an obstacle or with the robot itself: no plan from there can be
    collision-free. Parts that touch by design go in the robot file's ``disable_collisions``."""
    hits = robot.collision_geometry.collides(start, Scene(task.obstacles))
    if not hits:
        return
    own = {f.name for f in robot.full_model.frames}
    pairs = ", ".join(f"{a} - {b}" for a, b in hits)
    selfs = [(a, b) for a, b in hits if b in own]
    hint = ""
    if selfs:
        listed = ", ".join(f"[{a}, {b}]" for a, b in selfs)
        hint = (f"; if these parts touch by design, list them in the robot file "
                f"({robot.source or robot.urdf_path}): disable_collisions: [{listed}] (or in an "
                "SRDF's <disable_collisions>)")
    raise SpecError(f"the start posture already collides: {pairs}{hint}", key="start",
                    file=task.file)


def plan_task(task: Task | str | Path, robot=None, cmap: CorticalMap | None = None, *,
              graph=None, **overrides) -> PlanResult:
    """Plan a task end to end: load robot and map (checked against the robot), build the
    fields, run the planner. ``task``: a :class:`cortical.task.Task`, or the path of a task
    file (:func:`cortical.task.load_task`). ``overrides`` replace PlannerSettings fields;
    ``graph``: the map's search graph when the caller keeps it
    (:class:`cortical.warm.WarmPlanner`)."""
    if isinstance(task, (str, Path)):
        task = load_task(task)
    planner, start, meta = task_planner(task, robot, cmap, graph=graph, **overrides)
    result = final_check(planner.robot, task,
                         with_task_meta(planner.plan(start, task.targets), meta))
    if result.status == "colliding" and result.routes and len(task.targets) == 1:
        # the descent along a route checked clear cut into an obstacle: the route itself
        again = planner.follow_route_after(task.targets)
        if again is not None:
            result = final_check(planner.robot, task, with_task_meta(again, meta))
    return result


def final_check(robot, task: Task, result: PlanResult) -> PlanResult:
    """The dense check of the executed trajectory against the task's obstacles and for
    self-collision on the exact geometry (:func:`cortical.check.check_trajectory`; the sphere
    cover chooses the pairs python-fcl measures): its report in the trajectory's
    ``meta.collision`` and as ``result.collision``; a colliding plan is not reached and its
    status is "colliding". A robot without collision geometry (and a task without obstacles)
    is not checked. The clearance to the obstacles is python-fcl's; the robot's to itself
    the sphere cover's lower bound of it (``min_self_clearance_bound``), contacts exact."""
    try:
        geometry = robot.collision_geometry
    except RobotError:
        if task.obstacles:
            raise
        return result
    report = check_trajectory(geometry, Scene(task.obstacles), result.trajectory,
                              clearance="obstacles")
    traj = result.trajectory.with_meta(collision=report.to_dict())
    status = result.status
    if not report.ok:
        status = "colliding"
        traj = traj.with_meta(status=status)
    return replace(result, trajectory=traj, reached=result.reached and report.ok,
                   status=status, collision=report)


def task_planner(task: Task, robot=None, cmap: CorticalMap | None = None, *, graph=None,
                 **overrides) -> tuple[Planner, np.ndarray, dict]:
    """What :func:`plan_task` plans with: the task's :class:`Planner` (robot, map checked
    against it, fields, navigation, validator), its start posture (N,) [rad], checked within
    the limits and clear of collisions, and the record's metadata."""
    if robot is None:
        robot = Robot.from_file(task.robot_file)
        if task.map_file is not None and task.map_file.is_file():
            robot.geometry_cache = geometry_cache_file(task.map_file)
    hand = overrides.get("hand", task.hand)
    if cmap is None and task.map_file is not None:
        if hand != "exact" or task.map_file.is_file():
            cmap = CorticalMap.load(task.map_file, robot=robot)
    elif cmap is not None:  # the caller's map: of this robot, or an error (never silently)
        cmap.check_robot(robot, file=task.map_file)
    elif hand != "exact":
        raise SpecError(no_map_message(hand, task.robot_file), key="map", file=task.file)
    settings = replace(settings_from_task(task), **overrides)
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start),
                          key="start", file=task.file)
    robot.check_limits(start, key="start", file=task.file, what="start posture")
    check_start_clear(robot, start, task)
    fields = build_fields(robot, cmap, task)
    navigator = None
    if uses_navigation(task, cmap) and settings.hand != "exact":
        navigator = navigator_for(robot, cmap, Scene(task.obstacles), navigation_settings(task),
                                  graph=graph)
    planner = Planner(robot, cmap, fields, settings, validator=_collision_validator(robot, task),
                      navigator=navigator)
    meta = {
        "robot_file": str(task.robot_file),
        "task_file": str(task.file) if task.file else None,
        "map_file": str(task.map_file) if task.map_file else None,
        "task_fingerprint": task.fingerprint,
        "robot_fingerprint": robot.fingerprint,
        "map_seed": None if cmap is None else cmap.meta.get("seed"),
        "seed": task.seed,
        "targets": [t.position.tolist() for t in task.targets],
        "obstacles": [o.to_dict() for o in task.obstacles],
        "settings": {k: _plain(getattr(settings, k)) for k in settings.__dataclass_fields__},
        "fields": [{"name": f.name, "weight": f.weight} for f in fields],
    }
    if task.obstacles:  # the base touching the scene (a robot on its table): left out
        contacts = robot.collision_geometry.static_contacts(Scene(task.obstacles))
        if contacts:
            meta["static_contacts"] = [f"{a} - {b}" for a, b in contacts]
    return planner, start, meta


def with_task_meta(result: PlanResult, meta: dict) -> PlanResult:
    """The result with the task's metadata on its trajectories."""
    traj = result.trajectory.with_meta(**meta)
    return replace(result, trajectory=traj, planned=result.planned.with_meta(**meta))
