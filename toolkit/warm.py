"""Warm plans: one robot and one map kept between tasks.

A plan among obstacles builds, per process, what does not depend on the task: the robot's
collision geometry and sphere cover, the map and the search graph of its lateral connections
(:func:`cortical.navigation.map_graph`), and the compiled kernels (numba, loaded on their first
call). :class:`WarmPlanner` holds them for its robot and map, so the tasks planned through it
pay only for their own scene: ``cortical plan FOLDER``, the benchmarks and a Python loop use
it. The first plan of a process still loads the kernels; :attr:`WarmPlanner.plans` counts the
plans so that a record can say which was first.
"""

from __future__ import annotations

import time
from pathlib import Path

from .assemble import plan_task
from .clearance import cover_for_map
from .errors import MapError
from .map import CorticalMap
from .navigation import map_graph
from .record import PlanResult
from .robot import Robot
from .task import Task, load_task

__all__ = ["WarmPlanner"]


class WarmPlanner:
    """The planner of one robot and map, kept warm between tasks.

    Args:
        robot: the :class:`cortical.robot.Robot`.
        cmap: its :class:`cortical.map.CorticalMap` (checked against the robot when loaded),
            or None (``hand: exact`` tasks).

    Attributes:
        graph: the map's search graph (built once, here); cover: the robot's sphere cover.
        plans: plans made so far; setup_seconds: what building it took [s].
    """

    def __init__(self, robot: Robot, cmap: CorticalMap | None) -> None:
        t0 = time.perf_counter()
        self.robot, self.cmap = robot, cmap
        self.graph = map_graph(robot, cmap) if cmap is not None else None
        # the sphere cover, held: the memo of cortical.clearance keeps a cover only while
        # someone does, and the collision core's arrays are kept on it
        self.cover = cover_for_map(robot.collision_geometry, cmap) if cmap is not None \
            else None
        self.plans = 0
        self.setup_seconds = time.perf_counter() - t0

    @classmethod
    def for_task(cls, task: Task | str | Path) -> WarmPlanner:
        """The warm planner of a task's robot and map (the map file is read and checked
        against the robot)."""
        task = load_task(task) if not isinstance(task, Task) else task
        robot = Robot.from_file(task.robot_file)
        cmap = None
        if task.map_file is not None:
            if not task.map_file.is_file():
                raise MapError(f"map file not found: {task.map_file} (train it with cortical "
                               f"train {task.robot_file})", file=task.file, key="map")
            from .geometry import geometry_cache_file

            robot.geometry_cache = geometry_cache_file(task.map_file)
            cmap = CorticalMap.load(task.map_file, robot=robot)
        return cls(robot, cmap)

    def plan(self, task: Task | str | Path, **overrides) -> PlanResult:
        """Plan a task (a :class:`cortical.task.Task` or a task file's path) with this robot
        and map; ``overrides`` replace PlannerSettings fields."""
        task = load_task(task) if not isinstance(task, Task) else task
        mine = self.robot.source
        if mine is not None and Path(task.robot_file).resolve() != Path(mine).resolve():
            from .errors import SpecError

            raise SpecError(f"this warm planner holds the robot of {mine}, not {task.robot_file}"
                            ": plan it with a planner of its own (WarmPlanner.for_task)",
                            file=task.file, key="robot")
        result = plan_task(task, self.robot, self.cmap, graph=self.graph, **overrides)
        self.plans += 1
        return result
