"""The map as an inverse model: candidate postures for a sensory goal.

Section 2 of the paper: a forward model learned first, the inverse obtained from it. Here the
simplest inverse lookup: the elements whose sensory prototypes beta_i lie nearest to the goal
(hand position, and rotation when given) propose their motor prototypes mu_i as starting
postures. The planner's refinement uses them as restarts when the descent ends in a posture
from which damped least squares cannot reach the goal (typically a joint limit between the
current and the goal branch of the inverse kinematics).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.spatial import cKDTree

if TYPE_CHECKING:
    from .task import TargetSpec

__all__ = ["candidate_postures", "nearest_turn", "refine", "ROTATION_SCALE"]

ROTATION_SCALE = 0.3  # [m] per unit of rotation-matrix (Frobenius) distance

def _tree(cmap, with_rotation: bool) -> cKDTree:
    """The KD-tree of the map's sensory prototypes (positions, with the scaled rotation
    columns ``with_rotation``), kept on the map (``cmap._cache["inverse_trees"]``)."""
    cache = cmap._cache.setdefault("inverse_trees", {})
    if with_rotation not in cache:
        pts = cmap.sensory[:, :3]
        if with_rotation:
            pts = np.c_[pts, ROTATION_SCALE * cmap.sensory[:, 3:12]]
        cache[with_rotation] = cKDTree(pts)
    return cache[with_rotation]


def candidate_postures(cmap, position, rotation=None, k: int = 8) -> np.ndarray:
    """Motor prototypes (k, N) [rad] of the k elements nearest to the goal in sensory space.

    Args:
        cmap: a CorticalMap; rotation goals need its ``orientation`` sensor (columns 3:12).
        position: (3,) goal hand position [m].
        rotation: (3, 3) goal hand rotation, or None.
        k: number of candidates.
    """
    with_rot = rotation is not None and cmap.sensory.shape[1] >= 12
    goal = np.asarray(position, float)
    if with_rot:
        goal = np.r_[goal, ROTATION_SCALE * np.asarray(rotation, float).reshape(-1)]
    k = min(k, cmap.size)
    _, idx = _tree(cmap, with_rot).query(goal, k=k)
    return cmap.motor[np.atleast_1d(idx)].copy()


def nearest_turn(q: np.ndarray, reference: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 periodic: np.ndarray) -> np.ndarray:
    """q (..., N) [rad] with each ``periodic`` joint (N,) bool moved by whole turns (2 pi k)
    to the value nearest to ``reference`` (N,) that stays in [lower, upper]: the same body
    placement (a joint with a range wider than a turn, such as the xArm's +-2 pi, otherwise
    lets a goal posture sit a full turn away from the start, and the arm swing round to
    it)."""
    q = np.array(q, float)
    ref = np.broadcast_to(np.asarray(reference, float), q.shape)
    two_pi = 2.0 * np.pi
    k0 = np.round((ref - q) / two_pi)
    best = q.copy()  # q itself is in the box
    for dk in (-1.0, 0.0, 1.0):  # the nearest turn, or its neighbours when it leaves the box
        cand = q + two_pi * (k0 + dk)
        better = ((cand >= lower - 1e-12) & (cand <= upper + 1e-12)
                  & (np.abs(cand - ref) < np.abs(best - ref)))
        best = np.where(better, cand, best)
    return np.where(np.asarray(periodic, bool), best, q)


def refine(robot, mu: np.ndarray, target: TargetSpec, lower: np.ndarray, upper: np.ndarray, *,
           tolerance: float = 1e-5, rotation_tolerance: float = 1e-5, damping: float = 1e-3,
           iterations: int = 200, max_step: float = 0.5,
           seeds: np.ndarray | Callable[[], np.ndarray] | None = None, restarts: int = 0,
           seed: int = 0, compiled: bool = True) -> tuple[np.ndarray, dict]:
    """Damped least squares on the exact model, from mu (N,), staying in the joint box.

    dq = J^T (J J^T + (damping^2 + |e|^2 / 2) I)^-1 e, with e the hand position error [m]
    (and the rotation error log3(R_T R^T) [rad] when the target has an orientation); the
    damping grows with the error (Levenberg-Marquardt style) so far-away goals take safe
    steps, and each step is capped at ``max_step`` [rad] and clipped to the box.

    When it does not converge, it restarts from ``seeds`` ((K, N) postures, e.g. the map's
    :func:`cortical.inverse.candidate_postures`; or a callable that returns them, called only
    then), then from ``restarts`` postures drawn with ``default_rng(seed)`` in the box, and
    keeps the first that converges (else the closest posture of all its attempts); a
    restart's answer has its freely turning joints moved by whole turns to the values nearest
    to mu (:func:`nearest_turn`).

    With ``compiled`` (the default) each attempt runs in one kernel call
    (:func:`cortical.kernels.dls_solve`) on the end-effector's compiled chain
    (:attr:`cortical.robot.Robot.end_effector_chain`, Pinocchio's frame to 1e-12) when the
    robot has one; else (or with ``compiled=False``) in Python on Pinocchio's
    ``computeFrameJacobian``. Both are the same iteration; their postures agree to rounding.

    Returns (posture (N,), info dict: iterations, converged, restarts_used, error; and
    ``restart``, when the posture returned is a restart's: ``"map"`` (one of ``seeds``) or
    ``"random"`` (a random posture: :attr:`cortical.fallbacks.Fallback.RANDOM_RESTART`)).
    """
    chain = robot.end_effector_chain if compiled else None
    if chain is not None:
        solve = _compiled_attempt(chain, target, lower, upper, tolerance, rotation_tolerance,
                                  damping, iterations, max_step)
    else:
        def solve(q0):
            return _python_attempt(robot, q0, target, lower, upper, tolerance,
                                   rotation_tolerance, damping, iterations, max_step)

    q, its, ok, score = solve(mu)
    info = {"iterations": its, "converged": ok, "restarts_used": 0}
    starts = []
    if not ok and seeds is not None:
        starts = list(np.atleast_2d(seeds() if callable(seeds) else seeds))
    from_map = len(starts)  # starts[:from_map]: the map's candidates; then random postures
    if not ok and restarts:
        rng = np.random.default_rng(seed)
        starts += list(rng.uniform(lower, upper, size=(restarts, len(lower))))
    for r, q0 in enumerate(starts):
        q2, its2, ok2, score2 = solve(q0)
        info["iterations"] += its2
        info["restarts_used"] = r + 1
        if ok2 or score2 < score:  # converged, or (none yet) the best of all attempts
            q, score = q2, score2
            info["restart"] = "map" if r < from_map else "random"
        if ok2:
            ok = True
            break
    info["converged"] = ok
    if info["restarts_used"]:  # a restart's answer, the whole turns nearest to mu
        q = nearest_turn(q, mu, lower, upper, robot.periodic)
    M = robot.hand_pose(q)
    info["error"] = float(np.linalg.norm(target.position - M.translation))
    return q, info


def _python_attempt(robot, q0, target, lower, upper, tolerance, rotation_tolerance, damping,
                    iterations, max_step) -> tuple[np.ndarray, int, bool, float]:
    """One attempt of :func:`refine` in Python on Pinocchio's frame Jacobian: (posture, its
    iterations, converged, score: position error + 0.1 rotation error)."""
    q = np.clip(np.asarray(q0, float).copy(), lower, upper)
    best = (np.inf, q.copy())
    for it in range(iterations):
        M, J = robot.hand_jacobian(q)
        e = target.position - M.translation
        if target.rotation is not None:
            e = np.r_[e, pin.log3(target.rotation @ M.rotation.T)]
            Jt = J
        else:
            Jt = J[:3]
        pos_err = float(np.linalg.norm(e[:3]))
        rot_err = float(np.linalg.norm(e[3:])) if len(e) > 3 else 0.0
        score = pos_err + 0.1 * rot_err
        if score < best[0]:
            best = (score, q.copy())
        if pos_err < tolerance and rot_err < rotation_tolerance:
            return q, it, True, score
        A = Jt @ Jt.T + (damping**2 + 0.5 * float(e @ e)) * np.eye(len(e))
        dq = Jt.T @ np.linalg.solve(A, e)
        peak = np.max(np.abs(dq))
        if peak > max_step:
            dq *= max_step / peak
        q = np.clip(q + dq, lower, upper)
    return best[1], iterations, False, best[0]


def _compiled_attempt(chain, target, lower, upper, tolerance, rotation_tolerance, damping,
                      iterations, max_step) -> Callable:
    """One attempt of :func:`refine` as a function q0 -> (posture, its iterations, converged,
    score), on the compiled chain (:func:`cortical.kernels.dls_solve`)."""
    from .kernels import dls_solve, entry

    # fresh writeable copies: the kernel's argument types (so its compiled form) are the same
    # for every caller
    goal = np.array(target.position, float)
    rot = (np.full((3, 3), np.nan) if target.rotation is None
           else np.array(target.rotation, float, order="C"))
    lower, upper = np.array(lower, float), np.array(upper, float)

    fn = []  # the kernel's compiled form, resolved at the first attempt (the same types)

    def attempt(q0):
        q0 = np.array(q0, float)  # a fresh, writeable, contiguous copy: one type for all
        out = np.empty(len(q0))
        args = (q0, *chain.arrays, chain.joint, chain.rotation, chain.translation, goal, rot,
                lower, upper, float(tolerance), float(rotation_tolerance), float(damping),
                int(iterations), float(max_step), out)
        if not fn:
            fn.append(entry(dls_solve, args))
        its, ok, score = fn[0](*args)
        return out, int(its), bool(ok), float(score)

    return attempt
