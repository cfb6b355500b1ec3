"""OMPL RRTConnect with an IK goal: the sampling-based peer of the navigation benchmarks.

Set up the way a user of OMPL's Python bindings (``pip install ompl``, OMPL 2.x) would:

* the state space: ``RealVectorStateSpace(N)`` over the robot's URDF joint limits
  (``robot.limits_lower`` / ``robot.limits_upper``) [rad];
* the state validity checker (``checker``, :class:`StateChecker`), the same yes/no answer either
  way (the task's obstacles and self-collision on the toolkit's exact convex link geometry):

  - ``"core"`` (the default): the toolkit's compiled collision core
    (:class:`cortical.collide.Checker` at clearance 0): a conservative sphere cover decides
    where it can, python-fcl on the exact geometry where the spheres cannot clear a posture --
    the checker the toolkit's own navigation plans with, a few microseconds a posture;
  - ``"fcl"``: ``geometry.collides(q, scene)`` is empty (python-fcl on every posture, the
    peer as a first Python user of python-fcl would write it);
* motion validation (``motion``) at ``joint_step`` (0.01 rad):

  - ``"discrete"``: OMPL's discrete motion validator calling the state checker, at a
    resolution of ``joint_step`` in the Euclidean joint-space norm
    (``setLongestValidSegmentFraction(joint_step / extent)``), so no joint moves more than
    ``joint_step`` between two checked states (a Euclidean step: up to sqrt(N) times as many
    states as the largest-joint rule needs);
  - ``"core"`` (the default with the core checker): a custom ``ob.MotionValidator``
    (:func:`core_motion_validator`) calling ``core.motion``: the same dense postures, every
    ``joint_step`` in the Euclidean norm (:meth:`StateChecker.motion`), visited coarse to
    fine, stopping at the first one blocked;
* the goal: collision-free inverse-kinematics solutions of the target position, found by
  damped least squares (DLS) from the start posture, then from seeded random restarts in the
  robot's joint box (:func:`ik_solutions`); up to ``goals`` (4) distinct ones, given to OMPL
  as goal states (``GoalStates``; one: ``setStartAndGoalStates``);
* RRTConnect with OMPL's default range, a time limit (5 s: what is left of it after the IK
  goal search), then ``simplifySolution`` (bounded in time, and by what is left of the limit)
  and ``interpolate()`` (states at the validity-checking resolution).

Times: ``PeerResult`` holds wall time (``time.perf_counter``) and CPU time of the process
(``time.process_time``) of the IK goal search and of the planning (set-up of the checker and
of OMPL, solve, simplification, interpolation).

The success rule used by the benchmarks (:func:`evaluate`, the robometrics rule): the path
passes the toolkit's dense check (``check_trajectory`` at <= 1 cm link steps and <= 0.01 rad
joint steps, obstacles and self-collision), the final hand is within 1 cm of the target and
every posture is within the joint limits.

    python benchmarks/ompl_peer.py benchmarks/scenes/panda/000_table.yaml   # one task file
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cortical.check import check_trajectory
from cortical.collide import CLEAR
from cortical.trajectory import Trajectory

__all__ = ["CHECKERS", "MOTIONS", "PeerResult", "StateChecker", "core_motion_validator",
           "ik_solve", "ik_solutions", "plan_rrtconnect", "plan_rrtconnect_joints", "evaluate",
           "path_trajectory", "joint_path_length", "hand_path_length"]

SUCCESS_RADIUS = 0.01  # final hand error of a success [m]
CHECKERS = ("core", "fcl")  # state validity: the compiled collision core, python-fcl
MOTIONS = ("core", "discrete")  # motion validation: core.motion, OMPL's discrete validator
MIN_SOLVE = 1e-3  # [s] the least solve time given when a time cap is almost used up


# ---------------------------------------------------------------------------- validity
class StateChecker:
    """Posture validity in one scene, the same yes/no either way (obstacles and self-collision
    on the toolkit's exact convex link geometry; touching counts as a collision).

    Args:
        geometry, scene: the robot's RobotGeometry and the Scene.
        kind: ``"core"``: :class:`cortical.collide.Checker` at clearance 0 on ``cover`` (default
            ``cortical.clearance.sphere_cover(geometry)``): the spheres where they clear the
            posture, python-fcl where they cannot; ``"fcl"``: ``geometry.collides``.

    Attributes:
        calls: postures checked by :meth:`valid`; motions: motions checked by :meth:`motion`;
        checker: the core's Checker, or None for ``"fcl"``.
    """

    def __init__(self, geometry, scene, kind: str = "core", cover=None) -> None:
        if kind not in CHECKERS:
            raise ValueError(f"checker: expected one of {CHECKERS}, got {kind!r}")
        self.geometry, self.scene, self.kind = geometry, scene, kind
        self.calls = self.motions = 0
        self.checker = None
        if kind == "core":
            from cortical.clearance import sphere_cover
            from cortical.collide import Checker

            self.checker = Checker(sphere_cover(geometry) if cover is None else cover, scene,
                                   0.0)

    def valid(self, q: np.ndarray) -> bool:
        """Whether posture q (N,) [rad] is clear of the scene and of the robot itself (core:
        the sphere verdict alone when it is CLEAR -- ``decide``'s first step, without its
        bookkeeping --, else ``Checker.clear``)."""
        self.calls += 1
        if self.checker is None:
            return not self.geometry.collides(q, self.scene)
        if self.checker.core.verdicts(q)[0] == CLEAR:
            return True
        return bool(self.checker.clear(q)[0])

    def motion(self, a: np.ndarray, b: np.ndarray, step: float) -> bool:
        """Whether the straight joint motion a -> b (N,) [rad] is clear at its dense postures,
        ``step`` [rad] apart in the Euclidean joint-space norm -- as many as OMPL's discrete
        validator checks at that resolution, so no joint moves more than ``step`` between two
        (core only: :meth:`cortical.collide.CollisionCore.motion`, coarse to fine, the first
        contact stops it)."""
        if self.checker is None:
            raise ValueError("motion validation by the core needs the 'core' checker")
        self.motions += 1
        d = np.asarray(b, float) - np.asarray(a, float)
        norm = float(np.linalg.norm(d))
        if norm == 0.0:
            return self.valid(b)
        return self.checker.segment_free(a, b, step * float(np.max(np.abs(d))) / norm, 0.0)


def core_motion_validator(si, n: int, checker: StateChecker, step: float):
    """An OMPL ``ob.MotionValidator`` on :meth:`StateChecker.motion` at ``step`` [rad] for the
    space information ``si`` of an N-joint ``RealVectorStateSpace``."""
    from ompl import base as ob

    class CoreMotionValidator(ob.MotionValidator):
        def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
            a = np.array([s1[i] for i in range(n)])
            b = np.array([s2[i] for i in range(n)])
            return checker.motion(a, b, step)

    return CoreMotionValidator(si)


# ---------------------------------------------------------------------------- inverse kinematics
def ik_solve(robot, target: np.ndarray, q0: np.ndarray, lower: np.ndarray, upper: np.ndarray, *,
             tolerance: float = 1e-4, iterations: int = 150, damping: float = 0.05,
             max_step: float = 0.3) -> tuple[np.ndarray, bool]:
    """Damped least squares on the hand position from posture q0 (N,) [rad].

    dq = J^T (J J^T + lambda^2 I)^-1 e with e = target - hand [m], J the hand's 3xN position
    Jacobian (``robot.hand_jacobian``), lambda = ``damping`` [m]; each step capped at
    ``max_step`` [rad] (largest joint) and clipped to [lower, upper].

    Returns:
        (posture (N,) [rad], converged: hand within ``tolerance`` [m] of the target).
    """
    q = np.clip(np.asarray(q0, float).copy(), lower, upper)
    target = np.asarray(target, float)
    eye = np.eye(3)
    for _ in range(iterations):
        M, J = robot.hand_jacobian(q)
        e = target - M.translation
        if float(np.linalg.norm(e)) < tolerance:
            return q, True
        Jp = J[:3]
        dq = Jp.T @ np.linalg.solve(Jp @ Jp.T + damping**2 * eye, e)
        peak = float(np.max(np.abs(dq)))
        if peak > max_step:
            dq *= max_step / peak
        q = np.clip(q + dq, lower, upper)
    err = float(np.linalg.norm(target - robot.hand_position(q)))
    return q, err < tolerance


def ik_solutions(robot, geometry, scene, target: np.ndarray, start: np.ndarray | None, *,
                 count: int = 1, restarts: int = 60, seed: int = 0, min_clearance: float = 0.0,
                 lower: np.ndarray | None = None, upper: np.ndarray | None = None,
                 checker: StateChecker | None = None) -> list[np.ndarray]:
    """Up to ``count`` collision-free IK solutions of a hand position target (3,) [m].

    DLS (:func:`ik_solve`) from ``start`` first (the solution nearest the start, when it is
    free), then from ``restarts`` postures drawn uniformly in [lower, upper] (default: the
    robot's joint box ``robot.lower`` / ``robot.upper``, clipped to the URDF limits) with
    ``numpy.random.default_rng(seed)``. A solution counts when it is within the URDF limits,
    free (``checker.valid``; default ``geometry.collides(q, scene)`` is empty: obstacles and
    self-collision) and, when
    ``min_clearance`` > 0 [m], its distance to the obstacles is at least that. Solutions closer
    than 0.05 rad (largest joint) to an earlier one are skipped.
    """
    lim_lo, lim_hi = robot.limits_lower, robot.limits_upper
    lo = np.maximum(robot.lower if lower is None else lower, lim_lo)
    hi = np.minimum(robot.upper if upper is None else upper, lim_hi)
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    seeds = [] if start is None else [np.asarray(start, float)]
    tries = 0
    while len(out) < count and tries <= restarts:
        q0 = seeds.pop(0) if seeds else rng.uniform(lo, hi)
        tries += 1
        q, ok = ik_solve(robot, target, q0, lim_lo, lim_hi)
        if not ok or not (checker.valid(q) if checker is not None
                          else not geometry.collides(q, scene)):
            continue
        if min_clearance > 0 and len(scene) and \
                geometry.scene_distance(q, scene, cutoff=min_clearance).distance < min_clearance:
            continue
        if any(np.max(np.abs(q - p)) < 0.05 for p in out):
            continue
        out.append(q)
    return out


# ---------------------------------------------------------------------------- OMPL
@dataclass
class PeerResult:
    """One OMPL RRTConnect + IK-goal plan.

    Attributes:
        solved: OMPL reported an exact solution.
        postures: (K, N) joint path [rad] after simplification and interpolation, or None.
        goal: (N,) the IK goal posture [rad], or None (no collision-free IK solution).
        ik_seconds: wall time to find the IK goal [s].
        plan_seconds: wall time of the checker's and OMPL's set-up, solve, simplification and
            interpolation [s].
        status: 'exact', 'no_ik', 'start_invalid' or OMPL's status string.
        validity_checks: state validity checker calls.
        motion_checks: motions checked by the core's motion validator (0 with OMPL's).
        ik_cpu_seconds, plan_cpu_seconds: the same as CPU time of the process [s].
        checker, motion: the state checker and the motion validation used (:data:`CHECKERS`,
            :data:`MOTIONS`).
    """

    solved: bool
    postures: np.ndarray | None
    goal: np.ndarray | None
    ik_seconds: float
    plan_seconds: float
    status: str
    validity_checks: int = 0
    info: dict = field(default_factory=dict)
    motion_checks: int = 0
    ik_cpu_seconds: float = 0.0
    plan_cpu_seconds: float = 0.0
    checker: str = "core"
    motion: str = "core"

    @property
    def total_seconds(self) -> float:
        """IK plus planning, wall time [s]: the peer's planning time in the benchmark tables."""
        return self.ik_seconds + self.plan_seconds

    @property
    def total_cpu_seconds(self) -> float:
        """IK plus planning, CPU time of the process [s]."""
        return self.ik_cpu_seconds + self.plan_cpu_seconds


_SEEDED = False


def _seed_ompl(seed: int) -> None:
    """Seed OMPL's global random generator (an OMPL seed must be > 0).

    OMPL warns when the seed is changed after random numbers were drawn; the warning is
    harmless here (every planner and sampler built afterwards draws its own seed from the
    seeded generator), so OMPL's log is silenced first.
    """
    from ompl import util as ou

    global _SEEDED
    if not _SEEDED:
        ou.setLogLevel(ou.LOG_NONE)
        _SEEDED = True
    ou.RNG.setSeed(int(seed) % (2**31 - 2) + 1)


def plan_rrtconnect(robot, geometry, scene, start: np.ndarray, target: np.ndarray, *,
                    time_limit: float = 5.0, simplify_time: float = 1.0,
                    joint_step: float = 0.01, seed: int = 0, goals: int = 4,
                    ik_restarts: int = 200, planner_range: float = 0.0,
                    goal_clearance: float = 0.0, checker: str = "core",
                    motion: str | None = None, cover=None) -> PeerResult:
    """Plan from ``start`` (N,) [rad] to a hand position ``target`` (3,) [m] with OMPL.

    Args:
        robot, geometry, scene: the toolkit's Robot, its RobotGeometry and the Scene.
        time_limit: the time cap of the whole plan [s] (wall): the IK goal search, then
            RRTConnect with what is left of it (at least 1 ms).
        simplify_time: time limit of ``simplifySolution`` [s] (at most what is left of the cap;
            none when less than 1 ms is left. OMPL checks the limit between its passes, so a
            pass begun may end past the cap: that plan counts as over the cap).
        joint_step: motion-validation resolution in joint space [rad] (Euclidean norm, hence
            also the largest single-joint step; the same postures for both validators).
        seed: seeds the IK restarts and OMPL's random generator.
        goals: number of distinct IK goal states given to OMPL (GoalStates when > 1).
        ik_restarts: random DLS restarts of the IK goal search.
        planner_range: RRTConnect's range [rad] (0: OMPL's default, 0.2 x the space's extent).
        goal_clearance: least obstacle distance of an IK goal [m] (0: any free one).
        checker: the state validity checker, ``"core"`` or ``"fcl"`` (:class:`StateChecker`),
            for the IK goals, the start and OMPL.
        motion: the motion validation, ``"core"`` or ``"discrete"`` (default: ``"core"`` with
            the core checker, ``"discrete"`` with python-fcl).
        cover: the sphere cover of the core checker (default ``sphere_cover(geometry)``).
    """
    start = np.asarray(start, float)
    t0, c0 = time.perf_counter(), time.process_time()
    states = StateChecker(geometry, scene, checker, cover)
    solutions = ik_solutions(robot, geometry, scene, target, start, count=goals,
                             restarts=ik_restarts, seed=seed, min_clearance=goal_clearance,
                             checker=states)
    ik_seconds, ik_cpu = time.perf_counter() - t0, time.process_time() - c0
    if not solutions:
        return PeerResult(False, None, None, ik_seconds, 0.0, "no_ik", states.calls,
                          ik_cpu_seconds=ik_cpu, checker=checker, motion=_motion(checker, motion))
    return _rrtconnect(robot, states, start, solutions, (ik_seconds, ik_cpu),
                       time_limit=time_limit - ik_seconds, simplify_time=simplify_time,
                       joint_step=joint_step, seed=seed, planner_range=planner_range,
                       motion=_motion(checker, motion))


def plan_rrtconnect_joints(robot, geometry, scene, start: np.ndarray, goal: np.ndarray, *,
                           time_limit: float = 5.0, simplify_time: float = 1.0,
                           joint_step: float = 0.01, seed: int = 0,
                           planner_range: float = 0.0, checker: str = "core",
                           motion: str | None = None, cover=None) -> PeerResult:
    """Plan from ``start`` (N,) [rad] to the joint goal ``goal`` (N,) [rad] with OMPL
    RRTConnect (``setStartAndGoalStates``), set up as :func:`plan_rrtconnect` (no IK:
    ``ik_seconds`` is 0; the checker's set-up counts in ``plan_seconds``). Status
    'goal_invalid' when the goal collides or is outside the limits, 'start_invalid' when the
    start collides."""
    goal = np.asarray(goal, float)
    t0, c0 = time.perf_counter(), time.process_time()
    states = StateChecker(geometry, scene, checker, cover)
    setup = (time.perf_counter() - t0, time.process_time() - c0)
    if not robot.within_limits(goal) or not states.valid(goal):
        return PeerResult(False, None, goal, 0.0, time.perf_counter() - t0, "goal_invalid",
                          states.calls, plan_cpu_seconds=time.process_time() - c0,
                          checker=checker, motion=_motion(checker, motion))
    return _rrtconnect(robot, states, np.asarray(start, float), [goal], (0.0, 0.0),
                       time_limit=time_limit, simplify_time=simplify_time,
                       joint_step=joint_step, seed=seed, planner_range=planner_range,
                       motion=_motion(checker, motion), setup=setup)


def _motion(checker: str, motion: str | None) -> str:
    """The motion validation of ``checker`` (``motion``, default core with the core)."""
    motion = motion or ("core" if checker == "core" else "discrete")
    if motion not in MOTIONS:
        raise ValueError(f"motion: expected one of {MOTIONS}, got {motion!r}")
    if motion == "core" and checker != "core":
        raise ValueError("motion='core' needs checker='core'")
    return motion


def _rrtconnect(robot, states: StateChecker, start: np.ndarray, solutions: list[np.ndarray],
                ik: tuple[float, float], *, time_limit: float, simplify_time: float,
                joint_step: float, seed: int, planner_range: float, motion: str,
                setup: tuple[float, float] = (0.0, 0.0)) -> PeerResult:
    """OMPL RRTConnect from ``start`` to the goal states ``solutions`` (see
    :func:`plan_rrtconnect` for the settings); ``ik``: the IK search's (wall, CPU) seconds;
    ``setup``: (wall, CPU) seconds already spent on the checker, counted in the plan's;
    ``time_limit``: what is left of the cap for the rest [s] (wall)."""
    from ompl import base as ob
    from ompl import geometric as og

    n = robot.nq
    t1, c1 = time.perf_counter() - setup[0], time.process_time() - setup[1]

    def result(solved, postures, goal_q, status, info=None) -> PeerResult:
        return PeerResult(solved, postures, goal_q, ik[0], time.perf_counter() - t1, status,
                          states.calls, info or {}, states.motions, ik[1],
                          time.process_time() - c1, states.kind, motion)

    if not states.valid(start):
        return result(False, None, solutions[0], "start_invalid")
    deadline = t1 + time_limit
    _seed_ompl(seed)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(robot.limits_lower[i]))
        bounds.setHigh(i, float(robot.limits_upper[i]))
    space.setBounds(bounds)
    space.setLongestValidSegmentFraction(joint_step / space.getMaximumExtent())
    ss = og.SimpleSetup(space)

    def valid(state) -> bool:
        return states.valid(np.array([state[i] for i in range(n)]))

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    if motion == "core":
        validator = core_motion_validator(si, n, states, joint_step)
        si.setMotionValidator(validator)

    def state_of(q):
        s = space.allocState()
        for i in range(n):
            s[i] = float(q[i])
        return s

    s0 = state_of(start)
    if len(solutions) == 1:
        ss.setStartAndGoalStates(s0, state_of(solutions[0]))
    else:
        ss.setStartState(s0)
        goal = ob.GoalStates(si)
        for q in solutions:
            goal.addState(state_of(q))
        ss.setGoal(goal)
    planner = og.RRTConnect(si)
    if planner_range > 0:
        planner.setRange(planner_range)
    ss.setPlanner(planner)
    status = ss.solve(max(deadline - time.perf_counter(), MIN_SOLVE))
    solved = bool(status) and ss.haveExactSolutionPath()
    postures = None
    info = {"solve_seconds": ss.getLastPlanComputationTime()}
    if solved:
        left = min(simplify_time, deadline - time.perf_counter())
        info["simplified"] = left > MIN_SOLVE  # none when the cap is used up: the path as found
        if info["simplified"]:
            ss.simplifySolution(left)
            info["simplify_seconds"] = ss.getLastSimplificationTime()
        path = ss.getSolutionPath()
        path.interpolate()
        states_ = path.getStates()
        postures = np.array([[s[i] for i in range(n)] for s in states_])
    goal_q = solutions[0]
    if postures is not None:  # the goal state the path ends in
        goal_q = min(solutions, key=lambda q: float(np.linalg.norm(q - postures[-1])))
    text = "exact" if solved else str(status).strip().lower().replace(" ", "_")
    return result(solved, postures, goal_q, text, info)


# ---------------------------------------------------------------------------- evaluation
def path_trajectory(postures: np.ndarray, joint_names, speed: float = 1.0) -> Trajectory:
    """A joint path (K, N) [rad] as a Trajectory, timed at a constant joint-space speed
    ``speed`` [rad/s] (Euclidean norm); the timing only labels the samples."""
    postures = np.atleast_2d(np.asarray(postures, float))
    steps = np.linalg.norm(np.diff(postures, axis=0), axis=1)
    times = np.r_[0.0, np.cumsum(steps)] / speed
    return Trajectory(times, postures, tuple(joint_names))


def joint_path_length(postures: np.ndarray) -> float:
    """Joint-space path length [rad]: sum of the Euclidean norms of the steps."""
    return float(np.linalg.norm(np.diff(postures, axis=0), axis=1).sum())


def hand_path_length(robot, postures: np.ndarray) -> float:
    """Hand path length [m] along the postures (K, N) (exact forward kinematics)."""
    hand = robot.hand_position(np.atleast_2d(postures))
    return float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum())


def evaluate(robot, geometry, scene, trajectory: Trajectory | None, target: np.ndarray, *,
             radius: float = SUCCESS_RADIUS) -> dict:
    """The benchmark's success rule on any trajectory (toolkit's or a peer's).

    Success = the dense check is clean (``check_trajectory`` with max_link_step = 0.01 m and
    max_joint_step = 0.01 rad: no obstacle contact, no self-collision), the final hand is
    within ``radius`` [m] of the target (exact FK), every posture within the URDF limits.

    Returns a JSON-ready dict: success, clear, reached, within_limits, final_error [m],
    min_clearance [m] (None without obstacles or trajectory), joint_path [rad], hand_path [m],
    first collision (time [s], link, other) or None, check_seconds [s].
    """
    if trajectory is None:
        return {"success": False, "clear": False, "reached": False, "within_limits": False,
                "final_error": None, "min_clearance": None, "joint_path": None,
                "hand_path": None, "collision": None, "check_seconds": 0.0}
    from cortical.check import align_postures

    report = check_trajectory(geometry, scene, trajectory, max_link_step=0.01,
                              max_joint_step=0.01)
    q = align_postures(trajectory, robot.joint_names)
    final_error = float(np.linalg.norm(robot.hand_position(q[-1]) - np.asarray(target, float)))
    within = bool(np.all(q >= robot.limits_lower - 1e-9) and np.all(q <= robot.limits_upper
                                                                     + 1e-9))
    hits = sorted(report.collisions + report.self_collisions)
    clearance = report.min_clearance if math.isfinite(report.min_clearance) else None
    return {
        "success": bool(report.ok and final_error <= radius and within),
        "clear": bool(report.ok), "reached": bool(final_error <= radius),
        "within_limits": within, "final_error": final_error, "min_clearance": clearance,
        "joint_path": joint_path_length(q), "hand_path": hand_path_length(robot, q),
        "collision": [float(hits[0][0]), hits[0][1], hits[0][2]] if hits else None,
        "check_seconds": report.seconds,
    }


def main(argv=None) -> None:
    import argparse

    from cortical.robot import Robot
    from cortical.scene import Scene
    from cortical.task import load_task

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("task", help="a task file with one target")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--time-limit", type=float, default=5.0,
                   help="time cap of the plan, IK goal search included [s] (wall)")
    p.add_argument("--checker", choices=CHECKERS, default="core", help="state validity")
    p.add_argument("--motion", choices=MOTIONS, default=None,
                   help="motion validation (default: core with the core checker)")
    args = p.parse_args(argv)
    task = load_task(args.task)
    robot = Robot.from_file(task.robot_file)
    geometry = robot.collision_geometry
    scene = Scene(task.obstacles)
    start = robot.posture(task.start if isinstance(task.start, str) else list(task.start))
    target = task.targets[-1].position
    r = plan_rrtconnect(robot, geometry, scene, start, target, time_limit=args.time_limit,
                        seed=args.seed, checker=args.checker, motion=args.motion)
    traj = None if r.postures is None else path_trajectory(r.postures, robot.joint_names)
    ev = evaluate(robot, geometry, scene, traj, target)
    print(f"OMPL RRTConnect ({r.checker} checker, {r.motion} motions): {r.status}, IK "
          f"{r.ik_seconds:.3f} s, plan {r.plan_seconds:.3f} s (wall), {r.validity_checks} "
          f"validity checks, {r.motion_checks} motion checks")
    print({k: v for k, v in ev.items()})


if __name__ == "__main__":
    main()
