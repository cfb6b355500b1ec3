"""Benchmarks: the map's cost and accuracy against exact Pinocchio, and ``cortical bench``.

Two parts:

* Large maps (:func:`smooth_path`, :func:`step_cost`, :func:`exact_cost`,
  :func:`plot_error_vs_elements`, :func:`plot_step_time`): the per-step cost of the descent on
  a map (one population code and one forward model with its Jacobian, K = 1) as the number
  of elements M grows, always next to the cost of the exact body (Pinocchio's forward
  kinematics and Jacobians) measured in the same process, as a ratio.
* The solver bench (:func:`problems`, :func:`run_bench`, :func:`format_table`): one seeded
  problem set (Panda, fixed start, reachable targets: forward kinematics of random postures
  within the joint limits) through the map planner in each mode, the exact body, the
  toolkit's own damped least squares without the map (compiled, :data:`CHAIN_DLS`, and in
  Python, :data:`PYTHON_DLS`), Pinocchio's damped-least-squares example loop and pink, with
  one table of success, time and path metrics, each row labelled with its language and clock
  (:data:`LANGUAGE`). The peers get the refinement's restart budget (:func:`with_restarts`:
  the same random postures, used the same way) and the same success rule; single-start DLS is
  kept as a row of its own. The time ratios are against the fastest of those fair references
  (:data:`FAIR`) per target kind, and :func:`compare` states the headline and the rows where
  the planner loses.

Timings of the large-map part are wall-clock on one core (set ``OMP_NUM_THREADS=1`` before
numpy is imported for a single-threaded BLAS), the best of a few repeats of short chunks,
because a shared machine adds noise that only ever slows a run down. The solver bench
measures each problem's CPU time of the process (``time.process_time``), which a loaded
machine does not inflate: for the map planner the plan (descent and refinement), not the
record (the trajectory's timing and statistics), which the peers do not compute (:data:`TIMED`).
Each problem runs through every solver before the next one (a shared machine's speed drifts
over minutes; solver after solver, one row would get the fast minutes and another the slow).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .files import atomic_output
from .map import CorticalMap

__all__ = [
    "smooth_path",
    "step_cost",
    "plain_step",
    "plain_cost",
    "exact_cost",
    "plot_error_vs_elements",
    "plot_step_time",
    "Problem",
    "problems",
    "SolverResult",
    "PeerRun",
    "MapRun",
    "SOLVERS",
    "MAP_MODES",
    "PEERS",
    "DESCENT",
    "REFERENCE",
    "RESTARTS",
    "TIMED",
    "CLOCK",
    "CLOCK_LABEL",
    "CHAIN_DLS",
    "PYTHON_DLS",
    "FAIR",
    "LANGUAGE",
    "Comparison",
    "compare",
    "python_dls_solve",
    "dls_solve",
    "chain_dls_solve",
    "pink_solve",
    "restart_postures",
    "joint_line",
    "with_restarts",
    "restart_budget",
    "map_solve",
    "run_bench",
    "summarize_results",
    "format_table",
    "provenance",
    "json_ready",
]


# ---------------------------------------------------------------------------- results files
def json_ready(value):
    """``value`` for ``json.dump``: NaN and inf as None (JSON has neither), numpy scalars as
    Python numbers, tuples as lists, dicts and lists converted throughout."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    if isinstance(value, np.generic):
        return json_ready(value.item())
    return value


def provenance(seed: int | None = None, columns: dict | None = None) -> dict:
    """What a results file records about its run: ``seed``; ``commit`` (``git rev-parse HEAD``
    of the source tree, None outside a git checkout) and ``dirty`` (uncommitted changes);
    ``machine`` (``os.cpu_count()``, ``platform.platform()``, the processor, Python, the
    ``OMP_NUM_THREADS`` setting); ``date`` (UTC, ISO 8601); ``columns``: per column (or row)
    its clock and budget, e.g. ``{"seconds": {"clock": "wall", "budget": "10 s cap"}}``."""
    import datetime
    import os
    import platform
    import subprocess

    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(Path(__file__).resolve().parent), *args],
                              check=True, capture_output=True, text=True,
                              timeout=10).stdout.strip()

    commit = dirty = None
    try:
        commit = git("rev-parse", "HEAD")
        top = git("rev-parse", "--show-toplevel")
        dirty = bool(git("-C", top, "status", "--porcelain", "--untracked-files=no", "--", ".",
                         ":(exclude)benchmarks/results"))  # results files are not the code
    except (OSError, subprocess.SubprocessError):
        pass
    return {"seed": seed, "commit": commit, "dirty": dirty,
            "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                        "processor": platform.processor() or platform.machine(),
                        "python": platform.python_version(),
                        "omp_num_threads": os.environ.get("OMP_NUM_THREADS")},
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "columns": columns or {}}


# ---------------------------------------------------------------------------- large maps
def smooth_path(robot, steps: int = 2000, seed: int = 0, *, segments: int = 10,
                lower=None, upper=None) -> np.ndarray:
    """A descent-like posture path (steps, N) [rad]: minimum-jerk moves between ``segments``
    random postures in the joint box, each joint moving at most a few hundredths of a radian
    per step (the planner's steps are capped at 0.05 rad)."""
    lo = robot.lower if lower is None else np.asarray(lower, float)
    hi = robot.upper if upper is None else np.asarray(upper, float)
    rng = np.random.default_rng(seed)
    inner_lo, inner_hi = lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo)
    way = rng.uniform(inner_lo, inner_hi, size=(segments + 1, robot.nq))
    per = max(2, steps // segments)
    tau = np.linspace(0, 1, per, endpoint=False)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    path = np.concatenate([a + s[:, None] * (b - a) for a, b in zip(way[:-1], way[1:],
                                                                    strict=True)])
    return path[:steps]


def _best_of(fn: Callable[[], None], repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _chunked(fn: Callable[[np.ndarray], None], path: np.ndarray, repeats: int,
             chunk: int = 25) -> float:
    """Seconds per posture of ``fn(chunk_of_path)``: the path is cut into chunks, each chunk
    timed ``repeats`` times, and the best time of each chunk summed. On a shared machine a
    run is only ever slowed down, so the best of short runs is the closest to the true cost."""
    total = 0.0
    for a in range(0, len(path), chunk):
        part = path[a: a + chunk]
        total += _best_of(lambda part=part: fn(part), repeats)
    return total / len(path)


def step_cost(cmap: CorticalMap, path: np.ndarray, repeats: int = 9) -> dict:
    """Per-step cost of the descent on the map along ``path`` (P, N): population code (warm-
    started k-nearest search) plus forward model and Jacobian, K = 1.

    Returns seconds per step (chunks of 25 steps, best of ``repeats`` each), and the
    fraction of steps that needed a fresh tree query (over one pass).
    """
    def run(part):
        for mu in part:
            code = cmap.population_code(mu)
            cmap.forward_jacobian(mu, code)

    cmap.population_code(path[0])  # build the tree and the affine cache outside the timing
    if cmap.first_order:
        _ = cmap.affine
    sec = _chunked(run, path, repeats)
    cmap._warm = None
    cmap._last = None
    n = 0
    for mu in path:
        before = cmap._warm
        cmap.population_code(mu)
        n += cmap._warm is not before
    return {"seconds": sec, "requery_fraction": n / len(path)}


def plain_step(cmap: CorticalMap, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The straightforward numpy step (the reference for the warm-started one): a fresh
    KD-tree query of the k nearest elements, then einsum products, no caches."""
    z = mu if cmap.metric is None else mu * cmap.metric
    d, idx = cmap.tree.query(z, k=cmap.neighbours or cmap.size)
    lg = -(d * d) / (2 * cmap.variance)
    U = np.exp(lg - lg.max())
    U /= U.sum()
    P = cmap.motor[idx]
    mbar = U @ P
    if cmap.jacobian is None:
        local = cmap.sensory[idx]
        J = np.zeros((cmap.sensory.shape[1], mu.size))
    else:
        Ji = cmap.jacobian[idx]
        local = cmap.sensory[idx] + np.einsum("jsn,jn->js", Ji, mu - P)
        J = np.einsum("j,jsn->sn", U, Ji)
    beta = U @ local
    dU = U[:, None] * (P - mbar) * (cmap.metric_sq / cmap.variance)
    return beta, J + local.T @ dU


def plain_cost(cmap: CorticalMap, path: np.ndarray, repeats: int = 9) -> float:
    """Seconds per step of :func:`plain_step` along ``path`` (chunks, best of ``repeats``)."""
    cmap.tree  # noqa: B018 (build outside the timing)
    return _chunked(lambda part: [plain_step(cmap, mu) for mu in part], path, repeats)


def exact_cost(robot, path: np.ndarray, repeats: int = 9) -> dict:
    """Per-call cost of the exact body in the same process [s] (chunks, best of ``repeats``):

    ``fk``: pin.forwardKinematics + updateFramePlacements (the hand placement);
    ``fk_jac``: pin.computeJointJacobians + updateFramePlacements + getFrameJacobian (what a
    closed-loop IK step or the sensed hand needs);
    ``observe_jacobian``: the toolkit's Robot.observe_jacobian (observables and their
    Jacobian, the orientation sensor included).
    """
    model, data, fid = robot.model, robot.data, robot.frame_id
    qs = np.array([robot.configuration(m) for m in path])

    def fk(part):
        for q in part:
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)

    def fk_jac(part):
        for q in part:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)

    def obs(part):
        for m in part:
            robot.observe_jacobian(m)

    return {"fk": _chunked(fk, qs, repeats), "fk_jac": _chunked(fk_jac, qs, repeats),
            "observe_jacobian": _chunked(obs, path, repeats)}


def _save_figure(fig, path: str | Path) -> Path:
    path = Path(path)
    with atomic_output(path) as f:
        fig.savefig(f, format="png", dpi=120)
    return path


def plot_error_vs_elements(results: dict[str, Sequence[tuple[int, float]]], path: str | Path,
                           *, title: str = "Panda, whole joint range: held-out hand error",
                           target: float | None = 0.020) -> Path:
    """Median hand error [m] against M for each variant: ``{variant: [(M, error), ...]}``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    for name, pts in results.items():
        pts = sorted(pts)
        ax.plot([p[0] for p in pts], [1000 * p[1] for p in pts], "o-", label=name)
    if target is not None:
        ax.axhline(1000 * target, color="0.5", ls="--", lw=1, label=f"{1000 * target:g} mm")
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import FormatStrFormatter, NullFormatter

    ax.set_xticks(sorted({p[0] for pts in results.values() for p in pts}))
    ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.set_xlabel("elements M")
    ax.set_ylabel("median hand error [mm]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save_figure(fig, path)


def plot_step_time(rows: Sequence[dict], path: str | Path) -> Path:
    """Per-step time [us] against M: warm-started step, plain numpy step, exact Pinocchio.

    rows: dicts with ``M``, ``step`` [s], ``plain`` [s], ``fk_jac`` [s].
    """
    from matplotlib.figure import Figure

    rows = sorted(rows, key=lambda r: r["M"])
    M = [r["M"] for r in rows]
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.subplots()
    ax.plot(M, [1e6 * r["step"] for r in rows], "o-", label="map step (warm-started k-nearest)")
    ax.plot(M, [1e6 * r["plain"] for r in rows], "s--", label="map step (plain numpy)")
    ax.plot(M, [1e6 * r["fk_jac"] for r in rows], "k:", label="Pinocchio FK + Jacobian")
    ax.set_xscale("log")
    ax.set_xlabel("elements M")
    ax.set_ylabel("time per descent step [us]")
    ax.set_ylim(bottom=0)
    ax.set_title("Panda: cost of one descent step (one core)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save_figure(fig, path)


# ---------------------------------------------------------------------------- the solver bench
CLOCK = time.process_time  # CPU time of this process [s]: one thread with OMP_NUM_THREADS=1

RESTARTS = 8  # the default restart budget: the planner setting ``restarts``
DESCENT = "map descent alone (sensed hand, no refinement)"
REFERENCE = "pinocchio DLS"  # Pinocchio's example loop with the refinement's restarts
TIMED = ("map rows: CPU time of the plan (descent + refinement with its restarts, the summary's "
         "plan_cpu_seconds), not of the record (TOPP-RA timing of the trajectory, summary "
         "statistics); peers: CPU time of their solves, every restart included")


@dataclass(frozen=True)
class Problem:
    """One reaching problem: from ``start`` (N,) [rad] to the hand placement of ``posture``.

    position: (3,) target hand position [m]; rotation: (3, 3) target hand rotation for a
    full-pose problem, else None.
    """

    index: int
    start: np.ndarray
    position: np.ndarray
    rotation: np.ndarray | None
    posture: np.ndarray

    @property
    def kind(self) -> str:
        return "position" if self.rotation is None else "pose"


def problems(robot, count: int = 500, seed: int = 0, kind: str = "position",
             start: str | Sequence[float] = "ready") -> list[Problem]:
    """A seeded problem set: fixed start, targets = forward kinematics of postures drawn
    uniformly within the URDF joint limits (``default_rng(seed)``), so every target is
    reachable. ``kind``: "position" or "pose" (position and orientation)."""
    if kind not in ("position", "pose"):
        from .errors import SpecError

        raise SpecError("expected 'position' or 'pose'", key="kind", got=kind)
    q0 = robot.posture(start if isinstance(start, str) else list(start), key="start")
    rng = np.random.default_rng(seed)
    mu = rng.uniform(robot.limits_lower, robot.limits_upper, size=(count, robot.nq))
    out = []
    for i, m in enumerate(mu):
        M = robot.hand_pose(m)
        rot = M.rotation.copy() if kind == "pose" else None
        out.append(Problem(i, q0.copy(), M.translation.copy(), rot, m))
    return out


@dataclass
class SolverResult:
    """What one solver did on one problem (errors from exact forward kinematics).

    seconds: CPU time [s] (:data:`TIMED` says of what); restarts: restarts used (0: the first
    attempt converged, or the solver has none); budget: the solver's restart budget, e.g.
    "8 map + 8 random", "8 random" or "none"."""

    solver: str
    problem: int
    kind: str
    seconds: float
    position_error: float
    orientation_error: float
    within_limits: bool
    joint_path: float
    hand_ratio: float
    restarts: int = 0
    budget: str = "none"
    extra: dict = field(default_factory=dict)

    @property
    def success_1mm(self) -> bool:
        rot_ok = self.kind == "position" or self.orientation_error <= 0.01
        return self.within_limits and self.position_error <= 1e-3 and rot_ok

    @property
    def success_1cm(self) -> bool:
        rot_ok = self.kind == "position" or self.orientation_error <= 0.1
        return self.within_limits and self.position_error <= 1e-2 and rot_ok


def _result(robot, solver: str, problem: Problem, path: np.ndarray, seconds: float,
            restarts: int = 0, hand: np.ndarray | None = None,
            budget: str = "none") -> SolverResult:
    path = np.atleast_2d(path)
    final = robot.hand_pose(path[-1])
    pos_err = float(np.linalg.norm(final.translation - problem.position))
    rot_err = 0.0
    if problem.rotation is not None:
        rot_err = float(np.linalg.norm(pin.log3(problem.rotation @ final.rotation.T)))
    tol = 1e-9
    within = bool(np.all(path >= robot.limits_lower - tol) and np.all(path <= robot.limits_upper
                                                                      + tol))
    joint_path = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    hand = robot.hand_position(path) if hand is None else hand
    straight = float(np.linalg.norm(problem.position - hand[0]))
    hand_len = float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum())
    ratio = hand_len / straight if straight > 1e-9 else float("nan")
    return SolverResult(solver, problem.index, problem.kind, seconds, pos_err, rot_err, within,
                        joint_path, ratio, restarts, budget)


class PeerRun(NamedTuple):
    """One run of a peer solver from one start posture.

    path: (P, N) its iterates [rad], the start first; seconds: CPU time [s]; converged: its
    own stopping test was met (else it ran out of iterations)."""

    path: np.ndarray
    seconds: float
    converged: bool


# ---- Pinocchio's damped least squares (the classic closed-loop IK of its examples)
def dls_solve(robot, problem: Problem, *, start: np.ndarray | None = None, eps: float = 1e-5,
              iterations: int = 1000, dt: float = 0.1, damp: float = 1e-12) -> PeerRun:
    """Pinocchio's example loop: v = -J^T (J J^T + damp I)^-1 e, q <- integrate(q, v dt).

    Position targets: e = x(q) - x_T with the hand's position Jacobian (world-aligned);
    pose targets: e = log6(oMf^-1 oMdes) with J = -Jlog6(iMd^-1) J_local (the example's
    6-D error). Added to the example: q is clipped to the URDF limits after each step (the
    example has no limits; a violation would count as a failure). Starts from ``start``
    (N,) [rad] (default: the problem's); converged when |e| < ``eps`` within ``iterations``.
    """
    model, data, fid = robot.model, robot.data, robot.frame_id
    lo, hi = robot.limits_lower, robot.limits_upper
    qi, vi = robot._q_index, robot._v_index
    q0 = problem.start if start is None else np.asarray(start, float)
    q = robot.configuration(q0)
    path = [q0.copy()]
    converged = False
    t0 = CLOCK()
    oMdes = None if problem.rotation is None else pin.SE3(problem.rotation, problem.position)
    for _ in range(iterations):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        oMf = data.oMf[fid]
        if oMdes is None:
            err = oMf.translation - problem.position
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3, vi]
        else:
            iMd = oMf.actInv(oMdes)
            err = pin.log6(iMd).vector
            J = -pin.Jlog6(iMd.inverse()) @ pin.getFrameJacobian(model, data, fid,
                                                                  pin.LOCAL)[:, vi]
        if np.linalg.norm(err) < eps:
            converged = True
            break
        v = -J.T @ np.linalg.solve(J @ J.T + damp * np.eye(len(err)), err)
        mu = np.clip(q[qi] + dt * v, lo, hi)
        q[qi] = mu
        path.append(mu)
    return PeerRun(np.asarray(path), CLOCK() - t0, converged)


# ---- the refinement's own solver, without the map
CHAIN_DLS = "compiled DLS (the refinement's, no map)"
PYTHON_DLS = "Python DLS (the refinement's, no map)"


def chain_dls_solve(robot, problem: Problem, *, start: np.ndarray | None = None,
                    compiled: bool = True) -> PeerRun:
    """One attempt of the refinement's damped least squares (:func:`cortical.inverse.refine`
    with no restarts: the compiled kernel on the end-effector chain, or with ``compiled=False``
    the same iteration in Python on Pinocchio; 200 iterations, 1e-5 m and 1e-5 rad) from
    ``start`` (default: the problem's), in the URDF limits: what the refinement does without
    the map's descent before it. The kernel keeps no iterates, so the path is the straight
    joint motion to its answer (:func:`joint_line`)."""
    from .inverse import refine
    from .task import TargetSpec

    q0 = problem.start if start is None else np.asarray(start, float)
    t0 = CLOCK()
    q, info = refine(robot, q0, TargetSpec(problem.position, problem.rotation),
                     robot.limits_lower, robot.limits_upper, compiled=compiled)
    return PeerRun(joint_line(q0, q), CLOCK() - t0, bool(info["converged"]))


def python_dls_solve(robot, problem: Problem, *, start: np.ndarray | None = None) -> PeerRun:
    """:func:`chain_dls_solve` in Python (``refine(..., compiled=False)``): the refinement's
    iteration as a good engineer would write it with Pinocchio, no numba."""
    return chain_dls_solve(robot, problem, start=start, compiled=False)


# ---- pink: differential IK with a frame task and a posture task, configuration limits on
def pink_solve(robot, problem: Problem, *, start: np.ndarray | None = None, dt: float = 0.05,
               iterations: int = 400, eps: float = 1e-5, solver: str = "daqp",
               posture_cost: float = 1e-5, lm_damping: float = 1e-3) -> PeerRun:
    """pink.solve_ik with a FrameTask on the hand (orientation cost 0 for position targets)
    and a PostureTask towards the problem's start (cost 1e-5: at 1e-3 it holds the hand a few
    mm off the target on a quarter of the problems), limits = pink's defaults (configuration
    and velocity limits of the URDF). Integrates from ``start`` (N,) [rad] (default: the
    problem's) until the error is below ``eps`` [m] (and [rad]: converged) or ``iterations``
    steps. Needs ``pip install .[bench]`` (pin-pink, qpsolvers with daqp)."""
    import pink
    from pink.tasks import FrameTask, PostureTask

    model, data = robot.model, robot.data
    qi = robot._q_index
    q0 = problem.start if start is None else np.asarray(start, float)
    converged = False
    t0 = CLOCK()
    config = pink.Configuration(model, data, robot.configuration(q0))
    frame = FrameTask(robot.end_effector, position_cost=1.0,
                      orientation_cost=0.0 if problem.rotation is None else 1.0,
                      lm_damping=lm_damping)
    rot = problem.rotation if problem.rotation is not None else np.eye(3)
    frame.set_target(pin.SE3(rot, problem.position))
    posture = PostureTask(cost=posture_cost)
    posture.set_target(robot.configuration(problem.start))
    tasks = [frame, posture]
    path = [q0.copy()]
    for _ in range(iterations):
        M = config.get_transform_frame_to_world(robot.end_effector)
        e = np.linalg.norm(M.translation - problem.position)
        if problem.rotation is not None:
            e = max(e, np.linalg.norm(pin.log3(problem.rotation @ M.rotation.T)))
        if e < eps:
            converged = True
            break
        v = pink.solve_ik(config, tasks, dt, solver=solver, safety_break=False)
        config.integrate_inplace(v, dt)
        path.append(config.q[qi].copy())
    return PeerRun(np.asarray(path), CLOCK() - t0, converged)


# ---- the refinement's restart budget, given to the peers
def restart_postures(robot, cmap, restarts: int, seed: int = 0) -> np.ndarray:
    """The random restarts of the planner's refinement, (restarts, N) [rad]: exactly its draws,
    ``default_rng(seed).uniform(lower, upper, size=(restarts, N))`` with (lower, upper) the
    planner's joint box (``cortical.descent.joint_box``: the map's range within the URDF limits;
    see :func:`cortical.inverse.refine`). ``seed`` is the planner setting ``seed``, the same for
    every plan, so every problem gets the same draws."""
    from .descent import joint_box

    lower, upper = joint_box(robot, cmap)
    if not restarts:
        return np.zeros((0, len(lower)))
    return np.random.default_rng(seed).uniform(lower, upper, size=(restarts, len(lower)))


def joint_line(start: np.ndarray, goal: np.ndarray, max_step: float = 0.05) -> np.ndarray:
    """The straight joint-space motion (K, N) [rad] from ``start`` to ``goal`` (both (N,)),
    each joint moving at most ``max_step`` [rad] between samples (the planner's step cap)."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    n = max(1, math.ceil(float(np.max(np.abs(goal - start))) / max_step))
    return start + np.linspace(0.0, 1.0, n + 1)[:, None] * (goal - start)


def with_restarts(solve: Callable[..., PeerRun], robot, problem: Problem,
                  starts: np.ndarray) -> tuple[np.ndarray, float, int]:
    """A peer solver under the refinement's restart rule (:func:`cortical.inverse.refine`):
    first from the problem's start; only when that does not converge, from each of ``starts``
    ((K, N) [rad]) in order, keeping the first that converges; when none does, the first
    attempt. A restart's solution is reached by the straight joint-space motion from the
    start (:func:`joint_line`: the peer's iterates from a random posture are not a motion from
    the start). Returns (path (P, N), CPU seconds of every attempt, restarts used)."""
    run = solve(robot, problem)
    path, seconds, used = run.path, run.seconds, 0
    if not run.converged:
        for r, q0 in enumerate(np.atleast_2d(starts)):
            again = solve(robot, problem, start=q0)
            seconds += again.seconds
            used = r + 1
            if again.converged:
                path = joint_line(problem.start, again.path[-1])
                break
    return path, seconds, used


# ---- the map planner
MAP_MODES = {
    "map open loop": {"hand": "map", "refine": False},
    DESCENT: {"hand": "sensed", "refine": False},
    "map + refinement": {"hand": "sensed", "refine": True},
    "map + refinement (random restarts only)": {"hand": "sensed", "refine": True,
                                                "candidates": False},
    "exact body": {"hand": "exact", "refine": False},
}
PEERS = ("pinocchio DLS", "pinocchio DLS (1 start)", "pink", CHAIN_DLS, PYTHON_DLS)
FAIR = (CHAIN_DLS, PYTHON_DLS, "pinocchio DLS", "pink")
"""The fair references: the refinement's restart budget (the same draws, the same rule) and
the same success rule; the time ratios are against the fastest of them."""
_MAP_LANGUAGE = "numba descent + Python (Pinocchio C++ sensed hand)"
LANGUAGE = {
    "map open loop": "numba descent + Python",
    DESCENT: _MAP_LANGUAGE,
    "map + refinement": _MAP_LANGUAGE + " + numba DLS",
    "map + refinement (random restarts only)": _MAP_LANGUAGE + " + numba DLS",
    "exact body": "numba descent + Python (Pinocchio C++ every step)",
    "pinocchio DLS": "Python loop on Pinocchio (C++), dt = 0.1 (its example)",
    "pinocchio DLS (1 start)": "Python loop on Pinocchio (C++), dt = 0.1 (its example)",
    "pink": "Python (pink) on Pinocchio (C++) + daqp (C)",
    CHAIN_DLS: "numba (compiled chain)",
    PYTHON_DLS: "Python loop on Pinocchio (C++)",
}
"""Each row's language: what runs its inner loop."""
CLOCK_LABEL = "CPU (process_time)"


class MapRun(NamedTuple):
    """One plan of :func:`map_solve`: path (P, N) [rad], the planned path (descent and
    refinement, before the trajectory's timing: like the peers' iterates, untimed); seconds:
    CPU time of the plan [s] (``plan_cpu_seconds``); hand (P, 3) [m] along the path;
    restarts_used by the refinement; record_within_limits: whether the timed trajectory (the
    record) also stays within the URDF limits."""

    path: np.ndarray
    seconds: float
    hand: np.ndarray
    restarts_used: int
    record_within_limits: bool = True


def map_solve(robot, cmap, problem: Problem, mode: str, *, orientation_weight: float = 0.05,
              restarts: int = RESTARTS, seed: int = 0, **overrides) -> MapRun:
    """The toolkit's planner (``cortical.planner.Planner``) in one of ``MAP_MODES``: target
    field (with orientation for pose problems) on the map, joint box = the map's range;
    ``restarts`` and ``seed`` are the planner settings of the refinement's restarts (unused
    without refinement). The time is the plan's (``summary["plan_cpu_seconds"]``: descent and
    refinement), not the record's (the trajectory's timing and statistics); the path is the
    planned one (:class:`MapRun`)."""
    from .fields import TargetField
    from .planner import Planner, PlannerSettings
    from .task import TargetSpec

    opts = dict(MAP_MODES[mode])
    opts.update(overrides)
    s = PlannerSettings(restarts=restarts if opts.get("refine") else 0, seed=seed, **opts)
    ow = orientation_weight if problem.rotation is not None else 0.0
    planner = Planner(robot, cmap, [TargetField(1.0, ow)], s)
    res = planner.plan(problem.start, [TargetSpec(problem.position, problem.rotation)])
    ref = res.summary.get("refine") or {}
    record = res.trajectory.postures
    tol = 1e-9
    record_ok = bool(np.all(record >= robot.limits_lower - tol)
                     and np.all(record <= robot.limits_upper + tol))
    return MapRun(res.planned.postures, float(res.summary["plan_cpu_seconds"]),
                  res.planned.hand, int(ref.get("restarts_used", 0)), record_ok)


SOLVERS = (*MAP_MODES, *PEERS)


def restart_budget(solver: str, restarts: int) -> str:
    """The restart budget of ``solver`` at ``restarts``: "R map + R random" (the map's candidate
    postures, then random postures), "R random" or "none"."""
    if not restarts or solver == "pinocchio DLS (1 start)":
        return "none"
    if solver in MAP_MODES:
        opts = MAP_MODES[solver]
        if not opts.get("refine"):
            return "none"
        if opts.get("candidates", True):
            return f"{restarts} map + {restarts} random"
    return f"{restarts} random"


def run_bench(robot, cmap, kinds: Sequence[str] = ("position", "pose"), count: int = 500,
              seed: int = 0, solvers: Sequence[str] = SOLVERS,
              progress: Callable[[str, int, int], None] | None = None, *,
              restarts: int = RESTARTS, restart_seed: int = 0) -> list[SolverResult]:
    """Run every solver on the same seeded problems (``seed``), in one process. ``restarts``:
    the budget of the refinement and of the equal-budget peers ("pinocchio DLS", "pink",
    :data:`CHAIN_DLS`),
    which restart from the refinement's own random draws (:func:`restart_postures` with
    ``restart_seed``, the planner setting ``seed``). Returns one :class:`SolverResult` per
    (solver, problem), grouped by kind and solver. Each problem runs through every solver
    before the next, so a change in the machine's load over the run hits all solvers alike."""
    out = []
    starts = restart_postures(robot, cmap, restarts, restart_seed)
    for kind in kinds:
        probs = problems(robot, count, seed, kind)
        per = {name: [] for name in solvers}
        for p in probs:
            for name in solvers:
                budget = restart_budget(name, restarts)
                if name == "pinocchio DLS (1 start)":
                    run = dls_solve(robot, p)
                    per[name].append(_result(robot, name, p, run.path, run.seconds,
                                             budget=budget))
                elif name in ("pinocchio DLS", "pink", CHAIN_DLS, PYTHON_DLS):
                    solve = {"pinocchio DLS": dls_solve, "pink": pink_solve,
                             CHAIN_DLS: chain_dls_solve, PYTHON_DLS: python_dls_solve}[name]
                    path, sec, used = with_restarts(solve, robot, p, starts)
                    per[name].append(_result(robot, name, p, path, sec, used, budget=budget))
                else:
                    run = map_solve(robot, cmap, p, name, restarts=restarts, seed=restart_seed)
                    r = _result(robot, name, p, run.path, run.seconds, run.restarts_used,
                                run.hand, budget)
                    r.extra["record_within_limits"] = run.record_within_limits
                    per[name].append(r)
            if progress is not None:
                progress(f"{kind} targets", p.index + 1, len(probs))
        for name in solvers:
            out.extend(per[name])
    return out


def summarize_results(results: Sequence[SolverResult]) -> list[dict]:
    """One row per (kind, solver): its restart budget, successes within 1 mm (pose: and 0.01
    rad) and 1 cm (pose: and 0.1 rad), median and p95 time per problem [s], problems that
    used restarts and the restarts used in all, median joint path [rad], median hand path /
    straight line, limit violations (of the map planner's planned path), and of the map
    planner's timed trajectories (``record_violations``)."""
    rows = []
    keys = list(dict.fromkeys((r.kind, r.solver) for r in results))
    for kind, solver in keys:
        rs = [r for r in results if r.kind == kind and r.solver == solver]
        t = np.array([r.seconds for r in rs])
        rows.append({
            "kind": kind, "solver": solver, "language": LANGUAGE.get(solver, "-"),
            "clock": CLOCK_LABEL, "budget": rs[0].budget, "count": len(rs),
            "ok_1mm": sum(r.success_1mm for r in rs), "ok_1cm": sum(r.success_1cm for r in rs),
            "median_s": float(np.median(t)), "p95_s": float(np.percentile(t, 95)),
            "joint_path": float(np.median([r.joint_path for r in rs])),
            "hand_ratio": float(np.nanmedian([r.hand_ratio for r in rs])),
            "violations": sum(not r.within_limits for r in rs),
            "record_violations": sum(r.extra.get("record_within_limits") is False for r in rs),
            "restarted": sum(r.restarts > 0 for r in rs),
            "restarts": sum(r.restarts for r in rs),
        })
    return rows


@dataclass(frozen=True)
class Comparison:
    """The time comparison of one target kind.

    reference: the fastest fair reference (:data:`FAIR`, by median time) that ran, or None;
    ratios: {solver: median time / the reference's}; headline: one sentence, the planner
    ("map + refinement", else the first map row) against it; losses: one sentence per fair
    reference faster than the planner or with more successes within 1 mm."""

    kind: str
    reference: str | None
    ratios: dict
    headline: str
    losses: tuple[str, ...]


def compare(rows: Sequence[dict], kind: str) -> Comparison:
    """:class:`Comparison` of the :func:`summarize_results` rows of ``kind``."""
    rk = [r for r in rows if r["kind"] == kind]
    fair = [r for r in rk if r["solver"] in FAIR]
    ref = min(fair, key=lambda r: r["median_s"]) if fair else None
    ratios = {r["solver"]: r["median_s"] / ref["median_s"] if ref else float("nan") for r in rk}
    plan = next((r for r in rk if r["solver"] == "map + refinement"),
                next((r for r in rk if r["solver"] in MAP_MODES), None))
    if plan is None or ref is None:
        return Comparison(kind, None if ref is None else ref["solver"], ratios,
                          "no map row or no fair reference ran: no headline", ())
    headline = (f"{plan['solver']}: median {1e3 * plan['median_s']:.2f} ms, "
                f"{ratios[plan['solver']]:.2f}x the fastest fair reference, {ref['solver']} "
                f"({1e3 * ref['median_s']:.2f} ms, {LANGUAGE.get(ref['solver'])}); "
                f"{plan['ok_1mm']}/{plan['count']} against {ref['ok_1mm']}/{ref['count']} "
                f"{'within 1 mm' if kind == 'position' else 'within 1 mm and 0.01 rad'}.")
    losses = []
    for r in fair:
        if r["median_s"] < plan["median_s"]:
            losses.append(f"{r['solver']} is {plan['median_s'] / r['median_s']:.1f}x faster "
                          f"({1e3 * r['median_s']:.2f} ms against {1e3 * plan['median_s']:.2f})")
        if r["ok_1mm"] > plan["ok_1mm"]:
            losses.append(f"{r['solver']} succeeds more often ({r['ok_1mm']} against "
                          f"{plan['ok_1mm']} of {plan['count']})")
    return Comparison(kind, ref["solver"], ratios, headline, tuple(losses))


def format_table(rows: Sequence[dict], reference: str | None = None) -> str:
    """A Markdown table of :func:`summarize_results` rows per kind: language and clock,
    restart budget, success counts, times with their ratio to ``reference`` (same kind; by
    default the fastest fair reference, :func:`compare`), problems restarted, path metrics;
    then the headline and the rows where the planner loses."""
    lines = []
    for kind in dict.fromkeys(r["kind"] for r in rows):
        rk = [r for r in rows if r["kind"] == kind]
        cmp = compare(rows, kind)
        ref_name = reference or cmp.reference
        ref = next((r for r in rk if r["solver"] == ref_name), None)
        what = "within 1 mm" if kind == "position" else "within 1 mm and 0.01 rad"
        what_cm = "within 1 cm" if kind == "position" else "within 1 cm and 0.1 rad"
        lines += [f"**{kind} targets** ({rk[0]['count']} problems)", "",
                  f"| solver | language | clock | restart budget | {what} | {what_cm} "
                  f"| median ms | p95 ms | time / {ref_name} | restarted | joint path rad "
                  "| hand path / line | limit violations |",
                  "|---|---|---|---|---|---|---:|---:|---:|---|---:|---:|---:|"]
        for r in rk:
            ratio = r["median_s"] / ref["median_s"] if ref else float("nan")
            lines.append(
                f"| {r['solver']} | {r.get('language', '-')} | {r.get('clock', '-')} "
                f"| {r['budget']} | {r['ok_1mm']}/{r['count']} | "
                f"{r['ok_1cm']}/{r['count']} | {1e3 * r['median_s']:.2f} | "
                f"{1e3 * r['p95_s']:.2f} | {ratio:.2f} | {r['restarted']}/{r['count']} | "
                f"{r['joint_path']:.2f} | {r['hand_ratio']:.2f} | {r['violations']} |")
        lines += ["", f"Headline: {cmp.headline}"]
        if cmp.losses:
            lines.append("Where we lose: " + "; ".join(cmp.losses) + ".")
        lines.append("")
    return "\n".join(lines)
