"""The robot's joint chain in compiled form: forward kinematics without Pinocchio's per-call
Python overhead, checked against Pinocchio.

:func:`chain_arrays` lays a Pinocchio model's joints out as the arrays of the chain kernels
(:func:`cortical.kernels.cover_centers`, :func:`cortical.kernels.chain_frame`); the sphere
cover places its spheres with them (:class:`cortical.clearance.SphereCover`) and the compiled
descent senses the hand with them (:func:`hand_chain`, :func:`cortical.kernels.descent_run`).
Pinocchio stays the robot's body: a chain is used only when it reproduces Pinocchio's
placements (and, for the hand, its frame Jacobian) to 1e-12 at two seeded random postures;
otherwise the callers keep Pinocchio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["HandChain", "chain_arrays", "end_effector_chain", "hand_chain"]

_TOL = 1e-12  # agreement with Pinocchio asked of a chain [m, rad]


def chain_arrays(model: pin.Model, robot) -> tuple | None:
    """The joint chain of ``model`` (a model of ``robot``: the same joints) as the arrays of
    :func:`cortical.kernels.cover_centers` (parent, placement rotation (J, 3, 3) and
    translation (J, 3), prismatic, unit axis (J, 3), motor column or -1, neutral value; row 0
    the universe), or None when a joint is neither revolute (bounded, or continuous: its angle
    is the motor value) nor prismatic with one degree of freedom (then Pinocchio's forward
    kinematics is used), or when the kernel disagrees with Pinocchio at two test postures."""
    J = model.njoints
    columns = {int(model.getJointId(n)): i for i, n in enumerate(robot.joint_names)}
    q0 = pin.neutral(model)
    axes = {"X": np.eye(3)[0], "Y": np.eye(3)[1], "Z": np.eye(3)[2]}
    parent = np.zeros(J, np.int64)
    rotation = np.tile(np.eye(3), (J, 1, 1))
    translation = np.zeros((J, 3))
    prismatic = np.zeros(J, np.bool_)
    axis = np.zeros((J, 3))
    column = np.full(J, -1, np.int64)
    neutral = np.zeros(J)
    local = None
    for j in range(1, J):
        jm = model.joints[j]
        name = jm.shortname().replace("JointModel", "")
        unbounded = name in ("RUBX", "RUBY", "RUBZ", "RevoluteUnboundedUnaligned")
        if jm.nv != 1 or jm.nq != (2 if unbounded else 1):
            return None
        if name in ("RX", "RY", "RZ", "PX", "PY", "PZ"):
            kind, ax = name[0], axes[name[1]]
        elif name in ("RUBX", "RUBY", "RUBZ"):  # continuous: (cos, sin) of the angle in mu
            kind, ax = "R", axes[name[3]]
        elif name in ("RevoluteUnaligned", "PrismaticUnaligned", "RevoluteUnboundedUnaligned"):
            # the axis in the joint frame: its motion subspace (local Jacobian column)
            if local is None:
                local = model.createData()
                pin.computeJointJacobians(model, local, q0)
            S = pin.getJointJacobian(model, local, j, pin.LOCAL)[:, jm.idx_v]
            kind = name[0]
            ax = np.array(S[3:] if kind == "R" else S[:3], float)
            ax = ax / np.linalg.norm(ax)
        else:
            return None
        M = model.jointPlacements[j]
        parent[j], rotation[j], translation[j] = model.parents[j], M.rotation, M.translation
        prismatic[j], axis[j], column[j] = kind == "P", ax, columns.get(j, -1)
        neutral[j] = (math.atan2(q0[jm.idx_q + 1], q0[jm.idx_q]) if unbounded
                      else float(q0[jm.idx_q]))
    arrays = (parent, rotation, translation, prismatic, axis, column, neutral)
    for a in arrays:
        a.setflags(write=False)
    from . import kernels

    data = model.createData()
    mu = _test_postures(robot)
    R, t = np.empty((2, J, 3, 3)), np.empty((2, J, 3))
    kernels.cover_centers_many(mu, *arrays, np.zeros(0, np.int64), np.zeros((0, 3)), R, t,
                               np.empty((2, 0, 3)))
    for k in range(2):
        pin.forwardKinematics(model, data, robot.configuration(mu[k]))
        for j in range(J):
            if (not np.allclose(R[k, j], data.oMi[j].rotation, atol=_TOL)
                    or not np.allclose(t[k, j], data.oMi[j].translation, atol=_TOL)):
                return None
    return arrays


def _test_postures(robot) -> np.ndarray:
    """(2, N) seeded random postures the chains are checked at."""
    return np.random.default_rng(0).uniform(-2.0, 2.0, (2, len(robot.joint_names)))


@dataclass(frozen=True)
class HandChain:
    """The sensed hand frame on the compiled chain (:func:`cortical.kernels.chain_frame`).

    Attributes:
        arrays: the chain (:func:`chain_arrays` of the robot's model).
        joint: the joint the hand frame is attached to; rotation (3, 3), translation (3,)
            [m]: the frame's placement in that joint's frame.
    """

    arrays: tuple
    joint: int
    rotation: np.ndarray
    translation: np.ndarray

    def frame(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The hand frame's Jacobian (6, N) (linear; angular, world-aligned) and placement
        (4, 4) at mu (N,) [rad], as :meth:`cortical.robot.Robot.hand_frame` gives them."""
        from . import kernels

        J = self.arrays[0].shape[0]
        J6, H = np.zeros((6, len(mu))), np.zeros((4, 4))
        kernels.chain_frame(np.asarray(mu, float), *self.arrays, self.joint, self.rotation,
                            self.translation, np.empty((J, 3, 3)), np.empty((J, 3)), J6, H)
        return J6, H


def hand_chain(robot) -> HandChain | None:
    """The chain of ``robot``'s sensed hand frame (its sensors are the hand's position, and
    rotation, on the end-effector frame: :attr:`cortical.robot.Robot.senses_hand_frame`), or
    None when the chain does not apply (a joint the kernels do not model, other sensors) or
    disagrees with :meth:`cortical.robot.Robot.hand_frame` at the test postures by more
    than 1e-12."""
    if not robot.senses_hand_frame or robot.hand_sensor_frame != robot.frame_id:
        return None
    return _frame_chain(robot, robot.hand_frame)


def end_effector_chain(robot) -> HandChain | None:
    """The chain of ``robot``'s end-effector frame (``robot.frame_id``, whatever its sensors),
    for the compiled refinement (:func:`cortical.kernels.dls_solve`); None when the chain does
    not apply or disagrees with :meth:`cortical.robot.Robot.hand_jacobian` at the test
    postures by more than 1e-12."""
    def reference(mu):
        M, J = robot.hand_jacobian(mu)
        return J, M.homogeneous

    return _frame_chain(robot, reference)


def _frame_chain(robot, reference) -> HandChain | None:
    """The chain of the frame ``robot.frame_id``, kept when its Jacobian (6, N) and placement
    (4, 4) agree with ``reference(mu)``'s to 1e-12 at the test postures."""
    arrays = chain_arrays(robot.model, robot)
    if arrays is None:
        return None
    f = robot.model.frames[robot.frame_id]
    chain = HandChain(arrays, int(f.parentJoint),
                      np.ascontiguousarray(f.placement.rotation, float),
                      np.ascontiguousarray(f.placement.translation, float))
    for a in (chain.rotation, chain.translation):
        a.setflags(write=False)
    for mu in _test_postures(robot):
        J6, H = chain.frame(mu)
        J6p, Hp = reference(mu)
        if not (np.allclose(J6, J6p, atol=_TOL) and np.allclose(H, Hp, atol=_TOL)):
            return None
    return chain
