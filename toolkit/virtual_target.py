"""The virtual target x_v(t): what the hand (and, along a route, the posture) is asked to
follow over time (section 4 of the paper).

* :class:`VirtualTarget`: a straight line from the hand's start to the target, along a smooth
  profile (:func:`minimum_jerk` by default), the rotation along the geodesic;
* :class:`RouteTarget`: the navigation field's route (:mod:`cortical.navigation`), its
  postures followed by joint-space arc length, the hand at their forward kinematics.

Both give the target at many times at once (``track``), as the descent asks for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

__all__ = ["minimum_jerk", "VirtualTarget", "RouteTarget"]


def minimum_jerk(tau: np.ndarray | float) -> np.ndarray | float:
    """Minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on tau in [0, 1] (clipped)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


@dataclass(frozen=True)
class VirtualTarget:
    """x_v(t): from ``start`` [m] to ``goal`` [m] over ``duration`` [s], then holds.

    With rotations, the rotation moves along the geodesic R0 exp(s log(R0^T RT)).
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float
    profile: str = "minimum_jerk"
    start_rotation: np.ndarray | None = None
    goal_rotation: np.ndarray | None = None
    _log: np.ndarray | None = field(default=None, repr=False, compare=False)

    def progress(self, t: float) -> float:
        tau = min(max(t / self.duration, 0.0), 1.0)
        if self.profile != "minimum_jerk":
            return tau
        return tau**3 * (10 - 15 * tau + 6 * tau**2)  # minimum_jerk(tau), on a float

    def position(self, t: float) -> np.ndarray:
        return self.start + (self.goal - self.start) * self.progress(t)

    def track(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, None]:
        """The target at many times (T,) [s] at once: positions (T, 3) [m], rotations
        (T, 3, 3) (None without a goal rotation) and postures (None: it moves the hand only),
        what :meth:`position` and :meth:`rotation` give at each time (to rounding)."""
        tau = np.clip(np.asarray(times, float) / self.duration, 0.0, 1.0)
        s = minimum_jerk(tau) if self.profile == "minimum_jerk" else tau
        positions = self.start + (self.goal - self.start) * s[:, None]
        if self.goal_rotation is None:
            return positions, None, None
        if self.start_rotation is None:
            return positions, np.broadcast_to(self.goal_rotation, (len(s), 3, 3)), None
        from scipy.spatial.transform import Rotation

        steps = Rotation.from_rotvec(s[:, None] * self._turn()).as_matrix()
        return positions, self.start_rotation @ steps, None

    def _turn(self) -> np.ndarray:
        """log3(R0^T RT) (3,) [rad], computed once."""
        if self._log is None:
            object.__setattr__(self, "_log", pin.log3(self.start_rotation.T @ self.goal_rotation))
        return self._log

    def rotation(self, t: float) -> np.ndarray | None:
        if self.goal_rotation is None:
            return None
        if self.start_rotation is None:
            return self.goal_rotation
        return self.start_rotation @ pin.exp3(self._turn() * self.progress(t))


class RouteTarget:
    """The virtual target moving along a route: posture mu_v(t), hand x_v(t) = FK(mu_v(t)).

    The route's postures are followed by joint-space arc length with a minimum-jerk profile
    over ``duration`` [s]; after it the target holds at the goal.
    """

    def __init__(self, robot, postures: np.ndarray, duration: float, rotation=None):
        self.robot = robot
        self.postures = np.asarray(postures, float)
        seg = np.linalg.norm(np.diff(self.postures, axis=0), axis=1)
        self.arc = np.r_[0.0, np.cumsum(seg)]
        self.duration = float(duration)
        self._mj = minimum_jerk
        self.goal_rotation = rotation
        self.goal = robot.hand_position(self.postures[-1])

    def progress(self, t: float) -> float:
        return float(self._mj(min(max(t / self.duration, 0.0), 1.0)))

    def posture(self, t: float) -> np.ndarray:
        L = self.arc[-1]
        if L <= 0:
            return self.postures[-1].copy()
        s = self.progress(t) * L
        k = int(np.clip(np.searchsorted(self.arc, s, side="right") - 1, 0, len(self.arc) - 2))
        a = (s - self.arc[k]) / max(self.arc[k + 1] - self.arc[k], 1e-12)
        return self.postures[k] + a * (self.postures[k + 1] - self.postures[k])

    def position(self, t: float) -> np.ndarray:
        return self.robot.hand_position(self.posture(t))

    def rotation(self, t: float):
        if self.goal_rotation is None:
            return None
        return self.robot.hand_pose(self.posture(t)).rotation.copy()

    def track(self, times) -> tuple[np.ndarray, list | None, np.ndarray]:
        """The target at many times (T,) [s]: hand positions (T, 3) [m], hand rotations
        (T of (3, 3); None without a goal rotation) and postures (T, N) [rad]."""
        postures = np.array([self.posture(t) for t in times]).reshape(len(times), -1)
        if self.goal_rotation is None:
            return self.robot.hand_position(postures).reshape(len(times), 3), None, postures
        poses = [self.robot.hand_pose(m) for m in postures]  # one forward kinematics each
        positions = np.array([M.translation for M in poses]).reshape(len(times), 3)
        return positions, [M.rotation.copy() for M in poses], postures
