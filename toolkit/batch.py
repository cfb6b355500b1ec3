"""Batched plans: many descents in lockstep (:func:`plan_many`).

Each task gets its own :class:`cortical.planner.Planner` (as
:func:`cortical.assemble.plan_task` builds it); their descents
(:meth:`cortical.descent.GradientDescent.descent`, generators that yield each step they need)
advance together, one step at a time. A descent whose fields all have a
compiled form runs each target's steps in one kernel call
(:meth:`cortical.step.CompiledStep.run_segment`) and yields none: it is over at its first
advance. Of the others, the steps of all planners with the compiled step on the same map are
run by one kernel call (:func:`cortical.step.step_many`); the rest step one by one. The
refinement tail and the record follow per plan. The arithmetic is the one of one-at-a-time
plans, so the trajectories are the same (tested); only the time fields of the summaries
differ: a batched descent's ``descent_seconds`` is the batch's wall time divided by the number
of plans.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from .assemble import final_check, task_planner, with_task_meta
from .planner import Planner
from .record import PlanResult
from .step import step_many

__all__ = ["plan_many", "run_lockstep"]


def run_lockstep(planners: Sequence[Planner], starts: Sequence[np.ndarray],
                 targets: Sequence[Sequence], progress: Callable[[int, int], None] | None = None
                 ) -> list[PlanResult]:
    """Plan ``planners[i]`` from ``starts[i]`` through ``targets[i]``, all descents in
    lockstep; returns one :class:`cortical.record.PlanResult` per planner, in order."""
    n = len(planners)
    t0 = time.perf_counter()
    runs = [p.descent(s, t) for p, s, t in zip(planners, starts, targets, strict=True)]
    pending = {}
    descents = [None] * n
    for i, run in enumerate(runs):
        try:
            pending[i] = next(run)
        except StopIteration as stop:
            descents[i] = stop.value
    while pending:
        groups: dict[int, list[int]] = {}
        results = {}
        for i, (mu, ctx) in pending.items():
            p = planners[i]
            if p._compiled is None:
                results[i] = p.step(mu, ctx)
            else:
                p.prepare_step(mu, ctx)
                groups.setdefault(id(p.cmap), []).append(i)
        for members in groups.values():
            step_many([planners[i]._compiled for i in members])
            for i in members:
                results[i] = planners[i].stepped()
        for i, res in results.items():
            try:
                pending[i] = runs[i].send(res)
            except StopIteration as stop:
                descents[i] = stop.value
                del pending[i]
                if progress is not None:
                    progress(n - len(pending), n)
    shared = (time.perf_counter() - t0) / max(n, 1)
    out = []
    for p, d, t in zip(planners, descents, targets, strict=True):
        d.seconds = d.cpu_seconds = shared
        p.refine_tail(d, t[-1])
        out.append(p.record(d, t, batched=n))
    return out


def plan_many(tasks: Sequence, robot=None, cmap=None, progress=None, robots: dict | None = None,
              **overrides) -> list[PlanResult]:
    """Plan many tasks (:class:`cortical.task.Task`) with their descents in lockstep.

    Robots and maps are loaded once per file (``robot`` and ``cmap``, when given, serve every
    task; ``robots``, a dict robot file -> Robot, is filled with the robots loaded, for the
    caller's checks). ``overrides`` replace PlannerSettings fields as in
    :func:`cortical.assemble.plan_task`, whose results these equal. Returns one result per
    task, in order."""
    from .map import CorticalMap
    from .robot import Robot
    from .warm import WarmPlanner

    robots = {} if robots is None else robots
    maps: dict = {}
    warms: dict = {}
    planners, starts, metas = [], [], []
    for task in tasks:
        r = robot
        if r is None:
            key = str(task.robot_file)
            if key not in robots:
                robots[key] = Robot.from_file(task.robot_file)
                if task.map_file is not None and task.map_file.is_file():
                    from .geometry import geometry_cache_file

                    robots[key].geometry_cache = geometry_cache_file(task.map_file)
            r = robots[key]
        m = cmap
        hand = overrides.get("hand", task.hand)
        if m is None and task.map_file is not None and (hand != "exact"
                                                       or task.map_file.is_file()):
            key = (str(task.map_file), id(r))
            if key not in maps:
                maps[key] = CorticalMap.load(task.map_file, robot=r)
            m = maps[key]
        warm = None
        if m is not None:  # the map's search graph and the cover, once per map
            wkey = (id(r), id(m))
            if wkey not in warms:
                warms[wkey] = WarmPlanner(r, m)
            warm = warms[wkey]
        planner, start, meta = task_planner(task, r, m, graph=None if warm is None
                                            else warm.graph, **overrides)
        planners.append(planner)
        starts.append(start)
        metas.append(meta)
    results = run_lockstep(planners, starts, [t.targets for t in tasks], progress)
    return [final_check(p.robot, task, with_task_meta(res, meta))
            for p, task, res, meta in zip(planners, tasks, results, metas, strict=True)]
