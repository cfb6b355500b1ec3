"""Time parameterization of a planned path to velocity, acceleration and jerk limits.

The planner's descent gives a geometric path (postures in order) with its own timing (the
virtual target's schedule, ``dt`` per step). A controller needs the same path at its control
rate within the joint limits. :func:`parameterize` does this in three steps:

1. **Path.** Repeated postures are dropped (the descent's settling steps) and the rest are
   joined by a piecewise cubic in the joint-space arc length s [rad], through every kept
   posture: the cubic spline (C2, :class:`toppra.SplineInterpolator`'s), except where the
   spline would leave the joint position box (:attr:`Limits.lower`, :attr:`Limits.upper`:
   a spline through a joint that ramps to its limit and stays there overshoots it between
   the postures). There the pieces take shape-preserving slopes (PCHIP's, which make a piece
   monotone, so within its end postures) and the path is C1, with grid points on both sides
   of each jump of the second derivative for step 2 (:func:`_slopes`). The path never
   leaves the box (the postures' own range where they are outside it), and neither does the
   timed motion: s(t) stays in [0, length] and the moving average of step 3 stays within
   the range of what it averages; the first and last postures are kept exactly.
2. **Time-optimal under velocity and acceleration limits** (TOPP-RA, Pham & Pham 2018): the
   fastest s(t) whose joint velocities and accelerations stay within the limits at every grid
   point, starting and ending at rest. Between grid points s(t) has constant acceleration.
   ``solver="compiled"`` (the default) runs :func:`cortical.topp.topp`, whose per-joint box
   constraints make each step's LPs closed-form (a millisecond a plan); ``solver="toppra"``
   the PyPI ``toppra`` package, the reference (the same constraints and grid: the same
   duration to 1e-7).
3. **Jerk.** TOPP-RA's acceleration switches at once (bang-bang), so its jerk is unbounded.
   The sampled motion is filtered with a moving average of width w = 2 max_j(a_j / j_j) (the
   trajectory padded at rest at both ends): an average keeps every bound on velocity and
   acceleration, and a box of width w bounds the jerk by 2 a_max / w <= j_max. The filter acts
   on every joint alike, so the postures stay on the path to within the path's curvature times
   w^2 / 24 (micro-radians at 1 kHz), and the motion grows by w (4 ms on the Panda: a few
   tenths of a percent of a plan).

The result is checked with the same finite differences as :func:`kinematic_report`; the
constraints hold at grid points only, so a sample between them can exceed a limit by a few
percent. The compiled solver then tightens the limits at the grid points next to the samples
over a limit, by their ratio, and runs again (:attr:`Timed.passes`, :attr:`Timed.tightened`):
the rest of the motion keeps the limits. With ``toppra`` the whole motion is slowed
uniformly (t -> c t scales velocity by 1/c, acceleration by 1/c^2, jerk by 1/c^3) and
parameterized again (:attr:`Timed.slowdown`).

:func:`kinematic_report` measures any trajectory (the toolkit's own or a CSV from another
tool) against the limits: per joint the peak velocity, acceleration and jerk (finite
differences of the positions at the sample times), the ratio to the limit, and when.
"""

from __future__ import annotations

import functools
import logging
import math
import sys
import types
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import TrajectoryError
from .trajectory import Trajectory

if TYPE_CHECKING:
    from .topp import Curve, Stages

__all__ = [
    "Limits",
    "TimingSettings",
    "Timed",
    "KinematicReport",
    "parameterize",
    "retime",
    "kinematic_report",
    "finite_differences",
    "path_length",
    "TIMING_MODES",
    "SOLVERS",
]

TIMING_MODES = ("limits", "planned")
SOLVERS = ("compiled", "toppra")
_KINDS = ("velocity", "acceleration", "jerk")
_KINK_SIDE = 1e-4  # [rad] of s: the grid point just before a jump of the path's q''
_GRID_STEP = 0.002  # [rad] of s between the grid points of TOPP-RA
# TOPP-RA holds the limits at its grid points; the trajectory sampled between them exceeds the
# acceleration limit by up to ~3 % and the velocity limit by up to ~2e-5 (measured on Panda
# plans), which cost a second TOPP-RA run in most plans: it runs with these fractions of them
_VELOCITY_MARGIN, _ACCELERATION_MARGIN = 0.999, 0.97
# the compiled solver runs closer to the limits: a second pass costs it half a millisecond, and it
# tightens them only at the grid points next to a sample over a limit
_COMPILED_MARGINS = (0.999, 0.999)
# ... except next to a jump of the path's q'' (within _KINK_REACH [rad] of s), where the samples
# between the grid points exceed the acceleration limit by up to 1.6 % (on the benchmark's
# paths to a position limit): there the acceleration starts at toppra's margin
_KINK_REACH, _KINK_MARGIN = 0.01, _ACCELERATION_MARGIN
_UNITS = {"velocity": "rad/s", "acceleration": "rad/s^2", "jerk": "rad/s^3"}
# the compiled solver's passes: after each, the limits of the grid points next to a sample over
# a limit are tightened by its ratio (times this) and the path is parameterized again
_PASSES, _TIGHTEN = 8, 1.002


@dataclass(frozen=True)
class Limits:
    """Joint limits, (N,) each, in the robot's joint order.

    Attributes:
        joint_names: (N,) names.
        velocity [rad/s], acceleration [rad/s^2], jerk [rad/s^3]: positive, (N,).
        lower, upper: (N,) the position box [rad] (the URDF limits with the robot file's
            ``position_limits``), or None (no position limits): the timed path stays in it
            (:func:`parameterize`).
    """

    joint_names: tuple[str, ...]
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None

    def __post_init__(self):
        n = len(self.joint_names)
        for k in _KINDS:
            v = np.asarray(getattr(self, k), float).reshape(-1)
            if v.shape != (n,) or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"{k} limits must be {n} positive numbers, got {v}")
            object.__setattr__(self, k, v)
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        if (self.lower is None) != (self.upper is None):
            raise ValueError("give both lower and upper position limits, or neither")
        if self.lower is not None:
            lo = np.asarray(self.lower, float).reshape(-1)
            hi = np.asarray(self.upper, float).reshape(-1)
            if lo.shape != (n,) or hi.shape != (n,) or np.any(np.isnan(lo)) or np.any(
                    np.isnan(hi)) or np.any(lo > hi):
                raise ValueError(f"position limits must be {n} pairs lower <= upper, got "
                                 f"{lo}, {hi}")
            object.__setattr__(self, "lower", lo)
            object.__setattr__(self, "upper", hi)

    @classmethod
    def of(cls, robot) -> Limits:
        """The limits of a :class:`cortical.robot.Robot` (its robot file's ``limits``, and
        its position limits ``limits_lower``, ``limits_upper``)."""
        return cls(robot.joint_names, robot.velocity_limit, robot.acceleration_limit,
                   robot.jerk_limit, robot.limits_lower, robot.limits_upper)

    def scaled(self, velocity: float = 1.0, acceleration: float | None = None,
               jerk: float | None = None) -> Limits:
        """Each limit times a factor (default: the velocity factor for all three); the
        position box is kept."""
        a = velocity if acceleration is None else acceleration
        j = velocity if jerk is None else jerk
        return Limits(self.joint_names, self.velocity * velocity, self.acceleration * a,
                      self.jerk * j, self.lower, self.upper)

    def to_dict(self) -> dict:
        out = {"joints": list(self.joint_names), "velocity": self.velocity.tolist(),
               "acceleration": self.acceleration.tolist(), "jerk": self.jerk.tolist()}
        if self.lower is not None:
            out["lower"], out["upper"] = self.lower.tolist(), self.upper.tolist()
        return out


@dataclass(frozen=True)
class TimingSettings:
    """How the planned path is timed (the task file's ``rate`` and ``timing`` keys).

    Attributes:
        rate: control rate of the output [Hz]; samples are 1/rate apart.
        mode: "limits" (parameterize to the robot's limits) or "planned" (keep the descent's
            own timing, resampled at ``rate``; it may exceed the limits).
        jerk: also limit the jerk (mode "limits"); False: velocity and acceleration only.
        scale: fraction of every limit to plan for, in (0, 1].
        solver: "compiled" (:mod:`cortical.topp`'s TOPP-RA, limits tightened locally where a
            sample exceeds them) or "toppra" (the ``toppra`` package, the whole motion slowed
            uniformly when a sample exceeds them: the reference).
    """

    rate: float = 1000.0
    mode: str = "limits"
    jerk: bool = True
    scale: float = 1.0
    solver: str = "compiled"

    def __post_init__(self):
        # task files are validated when they load (cortical.task): a bad value here is a
        # programming error, not bad input
        if not (math.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"rate must be a positive control rate [Hz], got {self.rate!r}")
        if self.mode not in TIMING_MODES:
            raise ValueError(f"mode must be one of {TIMING_MODES}, got {self.mode!r}")
        if self.solver not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, got {self.solver!r}")
        if not (0 < self.scale <= 1):
            raise ValueError(f"scale must be a fraction of the limits in (0, 1], got "
                             f"{self.scale!r}")


@dataclass(frozen=True)
class Timed:
    """A timed path.

    Attributes:
        times: (T,) [s], 1/rate apart from 0.
        positions, velocities, accelerations: (T, N) [rad, rad/s, rad/s^2].
        s: (T,) the path parameter at each sample (joint-space arc length [rad] along the
            input postures, see :func:`path_length`).
        slowdown: the uniform slowdown applied after the first parameterization (1: none;
            solver "toppra" only).
        passes: parameterizations run (solver "compiled": after each one over a limit, the
            limits are tightened at the grid points next to the samples over it).
        tightened: grid points whose limits were tightened (solver "compiled").
        solver: the solver that timed it: "compiled", or "toppra" (asked for, or when the
            compiled passes left a sample over a limit: the reference's uniform slowdown).
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    s: np.ndarray
    slowdown: float = 1.0
    passes: int = 1
    tightened: int = 0
    solver: str = "compiled"

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def path_length(postures: np.ndarray) -> np.ndarray:
    """Cumulative joint-space arc length (P,) [rad] along postures (P, N), from 0."""
    q = np.asarray(postures, float)
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))]


def _thin(postures: np.ndarray, spacing: float, force=()) -> tuple[np.ndarray, np.ndarray]:
    """Postures at least ``spacing`` [rad] apart along the path (first and last kept, and
    those of ``force``, indices the path must pass exactly: waypoints), and their arc length
    parameter (K,)."""
    s = path_length(postures)
    forced = {int(i) for i in force if 0 < int(i) < len(s) - 1}
    keep = [0]
    for i in range(1, len(s)):
        if i in forced:
            gap = s[i] - s[keep[-1]]
            if gap < 0.5 * spacing and len(keep) > 1 and keep[-1] not in forced:
                keep[-1] = i  # replace the previous one rather than crowd the waypoint
            elif gap > 1e-12:
                keep.append(i)
        elif s[i] - s[keep[-1]] >= spacing:
            keep.append(i)
    if s[-1] - s[keep[-1]] > 1e-12:
        if s[-1] - s[keep[-1]] < 0.5 * spacing and len(keep) > 1:
            keep[-1] = len(s) - 1  # replace the previous one rather than crowd the end
        else:
            keep.append(len(s) - 1)
    keep = np.asarray(keep)
    return postures[keep], s[keep]


class _Deferred(types.ModuleType):
    """A stand-in for a module while another package imports it only to keep a name for it:
    every attribute raises AttributeError while the stand-in is in ``sys.modules`` (so the
    import statement binds the stand-in itself), and afterwards imports the real module and
    returns its attribute."""

    def __getattr__(self, name: str):
        if sys.modules.get(self.__name__) is self:
            raise AttributeError(name)
        import importlib

        return getattr(importlib.import_module(self.__name__), name)


def _import_toppra() -> types.ModuleType:
    """The ``toppra`` package, imported without matplotlib.

    toppra's ``algorithm`` and ``parametrizer`` modules import ``matplotlib.pyplot`` at load
    time for their plotting helpers (half a second, most of a plan's start-up), which the
    timing never calls. While toppra loads, ``matplotlib`` and ``matplotlib.pyplot`` (when
    not imported yet) are :class:`_Deferred` stand-ins; they leave ``sys.modules`` right
    after, so any later ``import matplotlib.pyplot`` gets the real module, and toppra's own
    plotting helpers import it on their first use.
    """
    if "toppra" in sys.modules:
        return sys.modules["toppra"]
    stand_ins = {}
    if "matplotlib.pyplot" not in sys.modules:
        for name in ("matplotlib", "matplotlib.pyplot"):
            if name not in sys.modules:
                stand_ins[name] = sys.modules[name] = _Deferred(name)
    try:
        import toppra
        import toppra.algorithm  # noqa: F401  (the modules that import pyplot)
        import toppra.parametrizer  # noqa: F401
    finally:
        for name, stand_in in stand_ins.items():
            if sys.modules.get(name) is stand_in:
                del sys.modules[name]
    return toppra


def _hermite_range(h, y0, y1, d0, d1) -> tuple[np.ndarray, np.ndarray]:
    """The least and the greatest value of each cubic Hermite piece: the piece of width h
    (K,) from y0 to y1 (K, N) with slopes d0, d1 (K, N) at its ends (its ends and the
    stationary points inside it)."""
    h = np.asarray(h, float)[:, None]
    m0, m1 = h * d0, h * d1  # p(u), u in [0, 1]: the Hermite basis with tangents m0, m1
    a = 6 * (y0 - y1) + 3 * (m0 + m1)  # p'(u) = a u^2 + b u + c
    b = 6 * (y1 - y0) - 4 * m0 - 2 * m1
    c = m0
    disc = b * b - 4 * a * c
    q = -0.5 * (b + np.copysign(np.sqrt(np.maximum(disc, 0.0)), b))
    lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
    with np.errstate(divide="ignore", invalid="ignore"):
        for u in (q / a, c / q):  # the two roots (c / q is the root when a = 0)
            ok = (disc >= 0) & np.isfinite(u) & (u > 0) & (u < 1)
            u = np.where(ok, u, 0.0)
            u2, u3 = u * u, u * u * u
            p = ((2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0
                 + (3 * u2 - 2 * u3) * y1 + (u3 - u2) * m1)
            lo = np.where(ok, np.minimum(lo, p), lo)
            hi = np.where(ok, np.maximum(hi, p), hi)
    return lo, hi


def _slopes(s: np.ndarray, pts: np.ndarray, lower: np.ndarray | None,
            upper: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The path's slopes dq/ds (K, N) at the kept postures pts (K, N), s (K,).

    The cubic spline's (not-a-knot, :class:`toppra.SplineInterpolator`'s), so the path is
    that C2 spline, except where a piece of it leaves the box [lower, upper] (N,) (next to a
    limit, a joint that ramps to it and stays overshoots it between the postures): there both
    ends of the piece take the shape-preserving slopes of :class:`scipy.interpolate.
    PchipInterpolator` (Fritsch-Butland: zero at a local extremum of the postures, a
    weighted harmonic mean of the neighbouring secants elsewhere, at most 3 times each),
    with which a piece is monotone, so within its end postures, and this is repeated for the
    neighbouring pieces whose slope changed until no piece leaves the box. The path stays
    C1 (C2 wherever the spline's slopes are kept) and through every posture.

    Returns the slopes; the box actually kept (N,) each: [lower, upper] widened to the
    postures themselves where they lie outside it (-inf, inf without a box); and the
    postures (K,) bool where q'' may jump (the ends of every piece not the spline's).
    """
    from scipy.interpolate import CubicSpline, PchipInterpolator

    d = CubicSpline(s, pts)(s, 1)
    if lower is None:
        inf = np.full(pts.shape[1], np.inf)
        return d, -inf, inf, np.zeros(len(s), bool)
    lo, hi = np.minimum(lower, pts.min(0)), np.maximum(upper, pts.max(0))
    shape = None  # PCHIP's slopes, made when a piece first leaves the box
    h = np.diff(s)
    use = np.zeros(pts.shape, bool)
    while True:  # each round adds a knot to ``use`` or stops: at most K rounds
        pmin, pmax = _hermite_range(h, pts[:-1], pts[1:], d[:-1], d[1:])
        out = (pmin < lo) | (pmax > hi)
        new = use.copy()
        new[:-1] |= out
        new[1:] |= out
        if np.array_equal(new, use):
            break  # what is left out of the box is rounding (both ends shape-preserving)
        use = new
        if shape is None:
            shape = PchipInterpolator(s, pts)(s, 1)
        d = np.where(use, shape, d)
    changed = np.any(use, axis=1)
    kinks = changed.copy()
    kinks[1:] |= changed[:-1]
    kinks[:-1] |= changed[1:]
    return d, lo, hi, kinks


@functools.cache
def _path_class():
    """The class of the timing's path, a :class:`toppra.interpolator.AbstractGeometricPath`
    (made once, when toppra is imported)."""
    base = _import_toppra().interpolator.AbstractGeometricPath

    class HermitePath(base):
        """A C1 piecewise cubic through postures pts (K, N) at s (K,) with slopes (K, N),
        and its first and second derivatives in s (what TOPP-RA evaluates)."""

        def __init__(self, s, pts, slopes, kinks=()):
            from scipy.interpolate import CubicHermiteSpline

            super().__init__()
            self._s, self._pts = np.asarray(s, float), np.asarray(pts, float)
            self.kinks = np.asarray(kinks, float)  # where q'' may jump (for the grid)
            q = CubicHermiteSpline(self._s, self._pts, slopes, extrapolate=True)
            self._orders = (q, q.derivative(1), q.derivative(2))

        def __call__(self, path_positions, order=0):
            if order not in (0, 1, 2):
                raise ValueError(f"Invalid order {order}")
            return self._orders[order](path_positions)

        @property
        def dof(self) -> int:
            return self._pts.shape[1]

        @property
        def path_interval(self):
            return np.array([self._s[0], self._s[-1]])

        @property
        def waypoints(self):
            return self._s, self._pts

    return HermitePath


def _grid(length: float, kinks) -> np.ndarray:
    """TOPP-RA's grid on [0, length]: evenly spaced (0.002 rad of s apart, 200 to 3000
    stages), and where the path's q'' jumps (``kinks``, (k,) [rad of s]) a point at the jump
    and one just before it, so that the constraints hold on both sides of it (they hold at
    grid points only). No stage is shorter than half the gap at a jump (TOPP-RA fails on
    stages of a few micro-radians)."""
    n = int(np.clip(length / _GRID_STEP, 200, 3000))
    grid = np.linspace(0.0, length, n + 1)
    kinks = np.asarray(kinks, float)
    if not len(kinks):
        return grid
    side = min(_KINK_SIDE, 0.5 * length / n)
    extra = np.unique(np.r_[kinks, kinks - side])
    extra = extra[(extra >= side) & (extra <= length - side)]
    if not len(extra):
        return grid
    j = np.searchsorted(extra, grid)
    left, right = extra[np.maximum(j - 1, 0)], extra[np.minimum(j, len(extra) - 1)]
    far = np.minimum(np.abs(grid - left), np.abs(right - grid)) >= 0.5 * side
    far[[0, -1]] = True
    # the grid points kept are 2 gaps apart and half a gap from every jump; of jumps closer
    # than half a gap (postures closer than 0.1 mrad) the first is kept
    keep = [extra[0]]
    for x in extra[1:]:
        if x - keep[-1] >= 0.5 * side:
            keep.append(x)
    return np.unique(np.r_[grid[far], keep])


def _toppra(path, length: float, limits: Limits):
    """TOPP-RA on ``path`` (s in [0, length]); returns (grid (G,), sd (G,), sdd (G-1,))."""
    toppra = _import_toppra()
    algo, constraint = toppra.algorithm, toppra.constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    vlim = np.c_[-limits.velocity, limits.velocity]
    alim = np.c_[-limits.acceleration, limits.acceleration]
    grid = _grid(length, getattr(path, "kinks", ()))
    inst = algo.TOPPRA([constraint.JointVelocityConstraint(vlim),
                        constraint.JointAccelerationConstraint(alim)], path, gridpoints=grid,
                       parametrizer="ParametrizeConstAccel")
    sdd, sd, _, _ = inst.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is None or not np.all(np.isfinite(sd)):
        raise TrajectoryError("TOPP-RA found no feasible timing for the path (the limits "
                              "admit no motion along it)")
    sd = np.maximum(np.asarray(sd, float), 0.0)
    return grid, sd, np.asarray(sdd, float)


def _sample(path, grid, sd, rate: float):
    """Sample the constant-acceleration s(t) of a TOPP-RA solution at ``rate``.

    Returns times (T,), s, sd, sdd (T,) each."""
    ds = np.diff(grid)
    dt = 2 * ds / np.maximum(sd[:-1] + sd[1:], 1e-12)
    tg = np.r_[0.0, np.cumsum(dt)]
    acc = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
    n = int(math.ceil(tg[-1] * rate - 1e-9))
    times = np.arange(n + 1) / rate
    tc = np.minimum(times, tg[-1])
    i = np.clip(np.searchsorted(tg, tc, side="right") - 1, 0, len(ds) - 1)
    u = tc - tg[i]
    s = np.minimum(grid[i] + sd[i] * u + 0.5 * acc[i] * u * u, grid[-1])
    v = np.maximum(sd[i] + acc[i] * u, 0.0)
    a = np.where(times <= tg[-1], acc[i], 0.0)
    s[-1], v[-1], a[-1] = grid[-1], 0.0, 0.0
    return times, s, v, a


def _box(x: np.ndarray, n: int, pad_start: np.ndarray, pad_end: np.ndarray) -> np.ndarray:
    """Moving average of width n along axis 0 of x (T, ...), padded with n - 1 copies of
    pad_start before and pad_end after: (T + n - 1, ...)."""
    if n <= 1:
        return x
    padded = np.concatenate([np.repeat(pad_start[None], n - 1, 0), x,
                             np.repeat(pad_end[None], n - 1, 0)])
    c = np.cumsum(np.concatenate([np.zeros((1, *x.shape[1:])), padded]), axis=0)
    return (c[n:] - c[:-n]) / n


def _once(path, length: float, limits: Limits, rate: float, jerk: bool,
          box: tuple[np.ndarray, np.ndarray]) -> Timed:
    grid, sd, _ = _toppra(path, length, limits)
    times, s, v, a = _sample(path, grid, sd, rate)
    s = np.clip(s, 0.0, length)
    first, last = path.waypoints[1][0], path.waypoints[1][-1]
    q = path(s)
    q[0], q[-1] = first, last  # exactly (the last is the plan's result)
    d1, d2 = path(s, 1), path(s, 2)
    qd = d1 * v[:, None]
    qdd = d2 * (v * v)[:, None] + d1 * a[:, None]
    if jerk:
        n = _jerk_width(limits, rate)
        q = _box(q, n, first, last)
        zero = np.zeros(q.shape[1])
        qd, qdd = _box(qd, n, zero, zero), _box(qdd, n, zero, zero)
        s = _box(s[:, None], n, s[:1], s[-1:])[:, 0]
        times = np.arange(len(q)) / rate
    # the path and an average of it stay in the box; this takes off the rounding only
    q = np.clip(q, box[0], box[1])
    q[0], q[-1] = first, last
    qd[0], qd[-1], qdd[0], qdd[-1] = 0.0, 0.0, 0.0, 0.0
    return Timed(times, q, qd, qdd, s)


def _topp_kernels() -> types.ModuleType:
    """:mod:`cortical.topp`, imported on first use: numba's import (0.2 s) is not needed to
    measure a trajectory (:func:`kinematic_report`, ``cortical check``)."""
    from . import topp

    return topp


def _jerk_width(limits: Limits, rate: float) -> int:
    """The jerk bound's moving average in samples: ceil(2 max_j(a_j / j_j) x rate)."""
    width = 2.0 * float(np.max(limits.acceleration / limits.jerk))
    return max(1, int(math.ceil(width * rate - 1e-9)))


def _stages(curve: Curve, grid: np.ndarray, limits: Limits, velocity: np.ndarray,
            acceleration: np.ndarray) -> Stages:
    """TOPP's constraints on ``grid`` (G,): the limits times per grid point factors
    ``velocity`` and ``acceleration`` (G,) each."""
    _topp = _topp_kernels()
    n = curve.coef.shape[2]
    q, d1, d2 = (np.empty((len(grid), n)) for _ in range(3))
    _topp.curve_at(curve, grid, q, d1, d2)
    with np.errstate(divide="ignore"):
        xmax = np.min((limits.velocity / np.abs(d1)) ** 2, axis=1) * velocity**2
    return _topp.Stages(grid, d1, d2, np.minimum(xmax, _topp.X_CAP),
                        limits.acceleration[None, :] * acceleration[:, None])


def _once_compiled(curve: Curve, grid: np.ndarray, st: Stages, rate: float,
                   width: int, first: np.ndarray, last: np.ndarray,
                   box: tuple[np.ndarray, np.ndarray]) -> tuple[Timed, np.ndarray]:
    """One compiled parameterization: TOPP on ``st``, sampled at ``rate``, filtered by the
    moving average of ``width`` samples (1: none). Returns the :class:`Timed` and the path
    position of each sample before the filter (T,)."""
    _topp = _topp_kernels()
    x, _ = _topp.topp(st)
    if not np.all(np.isfinite(x)):
        raise TrajectoryError("the compiled TOPP found no feasible timing for the path (the "
                              "limits admit no motion along it)")
    length = float(grid[-1])
    s_raw, v, a = _topp.sample_motion(grid, x, rate)
    s_raw = np.clip(s_raw, 0.0, length)
    n = len(first)
    out = np.empty((len(s_raw), 3 * n + 1))
    q, d1, d2 = out[:, :n], out[:, n:2 * n], np.empty((len(s_raw), n))
    _topp.curve_at(curve, s_raw, q, d1, d2)
    q[0], q[-1] = first, last  # exactly (the last is the plan's result)
    out[:, 2 * n:3 * n] = d2 * (v * v)[:, None] + d1 * a[:, None]
    d1 *= v[:, None]  # now the joint velocities
    out[:, 3 * n] = s_raw
    if width > 1:
        zero = np.zeros(n)
        out = _topp.moving_average(out, width, np.r_[first, zero, zero, 0.0],
                                   np.r_[last, zero, zero, length])
    q, qd, qdd, s = out[:, :n], out[:, n:2 * n], out[:, 2 * n:3 * n], out[:, 3 * n]
    # the path and an average of it stay in the box; this takes off the rounding only
    q = np.clip(q, box[0], box[1])
    q[0], q[-1] = first, last
    qd[[0, -1]], qdd[[0, -1]] = 0.0, 0.0
    times = np.arange(len(q)) / rate
    return Timed(times, q, qd, qdd, s), s_raw


def _parameterize_compiled(curve: Curve, kinks: np.ndarray, first: np.ndarray,
                           last: np.ndarray, base: Limits, rate: float, jerk: bool,
                           box: tuple[np.ndarray, np.ndarray]) -> Timed:
    """The compiled solver's passes: each over a limit at some samples tightens the limits at
    the grid points next to them by the ratio (not the whole motion) and runs again."""
    _topp = _topp_kernels()
    length = float(curve.knots[-1])
    grid = _grid(length, kinks)
    fv = np.full(len(grid), _COMPILED_MARGINS[0])
    fa = np.full(len(grid), _COMPILED_MARGINS[1])
    if len(kinks):
        i = np.searchsorted(kinks, grid)
        near = np.minimum(np.abs(grid - kinks[np.maximum(i - 1, 0)]),
                          np.abs(kinks[np.minimum(i, len(kinks) - 1)] - grid))
        fa[near <= _KINK_REACH] = _KINK_MARGIN
    start = fa.copy()
    width = _jerk_width(base, rate) if jerk else 1
    order = {"velocity": 1, "acceleration": 2, "jerk": 3}
    for passes in range(1, _PASSES + 1):
        st = _stages(curve, grid, base, fv, fa)
        timed, s_raw = _once_compiled(curve, grid, st, rate, width, first, last, box)
        ratios = dict(zip(_KINDS, _topp.peak_ratios(timed.positions, rate, base.velocity,
                                                    base.acceleration, base.jerk),
                          strict=True))
        if not jerk:
            ratios["jerk"] = np.zeros(0)
        worst = max(float(np.max(r, initial=0.0)) for r in ratios.values())
        if worst <= 1.0:
            tightened = int(np.sum((fv < _COMPILED_MARGINS[0]) | (fa < start)))
            return Timed(timed.times, timed.positions, timed.velocities, timed.accelerations,
                         timed.s, 1.0, passes, tightened)
        spread = {k: _topp.spread_ratios(grid, s_raw, r, order[k], width)
                  for k, r in ratios.items()}
        fv /= np.where(spread["velocity"] > 1, _TIGHTEN * spread["velocity"], 1.0)
        over = np.maximum(spread["acceleration"], spread["jerk"])
        fa /= np.where(over > 1, _TIGHTEN * over, 1.0)
    raise TrajectoryError(f"the timed path still exceeds a limit by {worst:.3f}x after "
                          f"{_PASSES} passes tightening the limits where it does")


def parameterize(postures: np.ndarray, limits: Limits, settings: TimingSettings | None = None,
                 *, spacing: float = 0.01, keep=()) -> Timed:
    """Time a path to the limits at the settings' rate, from rest to rest.

    Args:
        postures: (P, N) the path [rad], in the limits' joint order.
        limits: :class:`Limits`.
        settings: :class:`TimingSettings` (mode "limits"; ``scale``, ``jerk`` and ``solver``
            apply).
        spacing: the path runs through postures this far apart along the path [rad]
            (the first, the last, and the first after each ``spacing`` of arc length), so
            the descent's small steps and settling jitter do not become curvature the
            timing must slow down for; it stays within a few mrad of the postures.
        keep: indices of postures the path must pass exactly (the plan's waypoints: the
            thinning would otherwise cut their corner by up to a few mm at the hand).
    Returns:
        :class:`Timed`, its ``s`` the arc length along ``postures`` (:func:`path_length`).
        Its positions stay within the limits' position box when they have one (within the
        postures' own range where those are outside it), and start and end exactly at the
        first and the last posture.
    """
    settings = settings or TimingSettings()
    q = np.asarray(postures, float)
    if q.ndim != 2 or q.shape[1] != len(limits.joint_names):
        raise TrajectoryError(f"expected postures (P, {len(limits.joint_names)}), got {q.shape}")
    pts, s = _thin(q, spacing, keep)
    length = float(s[-1])
    zero = np.zeros((1, q.shape[1]))
    if len(pts) < 2 or length < 1e-9:
        return Timed(np.zeros(1), q[-1:].copy(), zero, zero.copy(), np.array([length]))
    if len(pts) == 2:  # a straight segment: a midpoint makes it a spline
        pts, s = np.vstack([pts[0], pts.mean(0), pts[1]]), np.r_[0.0, 0.5 * length, length]
    slopes, lo, hi, kinks = _slopes(s, pts, limits.lower, limits.upper)
    base = limits.scaled(settings.scale)
    if settings.solver == "compiled":
        _topp = _topp_kernels()
        try:
            return _parameterize_compiled(_topp.hermite_curve(s, pts, slopes), s[kinks],
                                          pts[0], pts[-1], base, settings.rate, settings.jerk,
                                          (lo, hi))
        except TrajectoryError:
            pass  # local tightening did not converge: the reference's uniform slowdown
    path = _path_class()(s, pts, slopes, s[kinks])
    slowdown = 1.0
    for _ in range(6):
        lim = base.scaled(_VELOCITY_MARGIN / slowdown, _ACCELERATION_MARGIN / slowdown**2,
                          1 / slowdown**3)
        timed = _once(path, length, lim, settings.rate, settings.jerk, (lo, hi))
        peaks = _peak_ratios(timed.times, timed.positions, base, settings.jerk)
        worst = max(peaks)
        if worst <= 1.0:
            break
        v, a, j = peaks
        slowdown *= 1.002 * max(v, math.sqrt(max(a, 0)), math.cbrt(max(j, 0)) if
                                settings.jerk else 0.0, 1.0)
    else:
        raise TrajectoryError(f"the timed path still exceeds a limit by {worst:.3f}x after "
                              "slowing it down")
    return Timed(timed.times, timed.positions, timed.velocities, timed.accelerations,
                 timed.s, slowdown, solver="toppra")


def _peak_ratios(times, q, limits: Limits, jerk: bool) -> tuple[float, float, float]:
    d = finite_differences(times, q)
    out = []
    for k in _KINDS:
        x = d[k][1]
        if k == "jerk" and not jerk:
            out.append(0.0)
            continue
        out.append(float(np.max(np.abs(x) / getattr(limits, k), initial=0.0)))
    return tuple(out)


def retime(postures: np.ndarray, times: np.ndarray, rate: float) -> tuple[np.ndarray, ...]:
    """Resample a motion at its own timing at ``rate`` [Hz] (linear in time, so within the
    range of the two postures around each sample: in any box they are in): times (T,),
    positions (T, N), velocities and accelerations (T, N) by finite differences."""
    t = np.asarray(times, float)
    q = np.asarray(postures, float)
    keep = np.r_[True, np.diff(t) > 0]
    t, q = t[keep], q[keep]
    n = int(math.floor((t[-1] - t[0]) * rate + 1e-9))
    ts = t[0] + np.arange(n + 1) / rate
    qs = np.stack([np.interp(ts, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    if len(ts) < 2:
        z = np.zeros_like(qs)
        return ts - t[0], qs, z, z.copy()
    v = np.gradient(qs, ts, axis=0)
    a = np.gradient(v, ts, axis=0)
    return ts - t[0], qs, v, a


def finite_differences(times: np.ndarray, postures: np.ndarray) -> dict:
    """Velocity, acceleration and jerk by divided differences of the positions.

    Args:
        times: (T,) [s], non-decreasing; postures: (T, N) [rad].
    Returns:
        {"velocity": (t (T-1,), values (T-1, N)), "acceleration": (t (T-2,), (T-2, N)),
        "jerk": (t (T-3,), (T-3, N))}, each at the midpoints of the samples it uses. A
        change of posture between two samples at the same time is an infinite velocity;
        repeated samples (same time, same posture) are merged.
    """
    t = np.asarray(times, float)
    q = np.asarray(postures, float)
    dt = np.diff(t)
    dq = np.diff(q, axis=0)
    same = dt <= 0
    if np.any(same & np.any(dq != 0, axis=1)):
        k = int(np.argmax(same & np.any(dq != 0, axis=1)))
        v = np.zeros((1, q.shape[1]))
        v[0, np.abs(dq[k]) > 0] = np.inf
        empty = (np.zeros(0), np.zeros((0, q.shape[1])))
        return {"velocity": (t[k:k + 1], v), "acceleration": empty, "jerk": empty}
    keep = np.r_[True, ~same]
    t, q = t[keep], q[keep]
    out = {}
    x, tx = q, t
    for k in _KINDS:
        if len(tx) < 2:
            out[k] = (np.zeros(0), np.zeros((0, q.shape[1])))
            tx = np.zeros(0)
            continue
        x = np.diff(x, axis=0) / np.diff(tx)[:, None]
        tx = 0.5 * (tx[1:] + tx[:-1])
        out[k] = (tx, x)
    return out


@dataclass(frozen=True)
class KinematicReport:
    """A trajectory's peak velocity, acceleration and jerk per joint against the limits.

    Attributes:
        joint_names: (N,) in the limits' order.
        peaks: {"velocity" | "acceleration" | "jerk": (N,) peak |value| [rad/s, rad/s^2,
            rad/s^3]}.
        times: the same keys: (N,) when each peak occurs [s].
        ratios: the same keys: (N,) peak / limit.
        limits: the :class:`Limits`.
        rate: the median sample rate [Hz] (None with fewer than two samples).
        tolerance: a peak counts as over its limit above (1 + tolerance) x the limit.
    """

    joint_names: tuple[str, ...]
    peaks: dict
    times: dict
    ratios: dict
    limits: Limits
    rate: float | None = None
    tolerance: float = 1e-6

    @property
    def ok(self) -> bool:
        """No peak above its limit (within ``tolerance``, relative)."""
        return all(float(np.max(self.ratios[k], initial=0.0)) <= 1 + self.tolerance
                   for k in _KINDS)

    def violations(self) -> list[tuple[str, str, float, float]]:
        """(kind, joint, ratio, time [s]) of every peak above its limit."""
        out = []
        for k in _KINDS:
            for j, name in enumerate(self.joint_names):
                r = float(self.ratios[k][j])
                if r > 1 + self.tolerance:
                    out.append((k, name, r, float(self.times[k][j])))
        return out

    def max_ratio(self, kind: str) -> float:
        return float(np.max(self.ratios[kind], initial=0.0))

    def to_dict(self) -> dict:
        """JSON-ready (stored in ``trajectory.meta['kinematics']``); inf as None."""
        def num(x):
            x = float(x)
            return x if math.isfinite(x) else None

        return {
            "ok": self.ok,
            "rate": self.rate,
            "joints": list(self.joint_names),
            **{k: {"peak": [num(x) for x in self.peaks[k]],
                   "ratio": [num(x) for x in self.ratios[k]],
                   "time": [num(x) for x in self.times[k]],
                   "limit": getattr(self.limits, k).tolist(),
                   "max_ratio": num(self.max_ratio(k))} for k in _KINDS},
            "violations": [[k, j, num(r), t] for k, j, r, t in self.violations()],
        }

    def summary(self) -> str:
        """A table for the terminal: per joint peak, ratio to the limit and when."""
        status = "within limits" if self.ok else "EXCEEDS LIMITS"
        rate = "" if self.rate is None else f", {self.rate:.0f} Hz samples"
        lines = [f"joint velocity, acceleration and jerk limits: {status} (peaks by finite "
                 f"differences of the positions{rate})",
                 f"  {'joint':<22}" + "".join(f"{k:>28}" for k in _KINDS)]
        for j, name in enumerate(self.joint_names):
            cells = []
            for k in _KINDS:
                p, r, t = self.peaks[k][j], self.ratios[k][j], self.times[k][j]
                mark = "!" if r > 1 + self.tolerance else " "
                cells.append(f"{p:>9.3g} {r:>6.2f}x{mark}@{t:>7.3f}s")
            lines.append(f"  {name:<22}" + "".join(f"{c:>28}" for c in cells))
        lines.append("  (peak [" + ", ".join(_UNITS[k] for k in _KINDS) + "], ratio to the "
                     "limit, time of the peak)")
        return "\n".join(lines)


def kinematic_report(trajectory: Trajectory, limits: Limits,
                     tolerance: float = 1e-6) -> KinematicReport:
    """Peaks of a trajectory's velocity, acceleration and jerk per joint against ``limits``.

    The trajectory's joints may come in any order (a CSV of another tool); they must be the
    limits' joints. Derivatives are divided differences of the positions at the recorded
    times (:func:`finite_differences`), what a position-controlled robot would be asked to do.
    """
    names = list(trajectory.joint_names)
    want = list(limits.joint_names)
    missing = [j for j in want if j not in names]
    extra = [j for j in names if j not in want]
    if missing or extra:
        raise TrajectoryError(f"trajectory joints do not match the robot's: missing {missing}, "
                              f"unexpected {extra}; expected {want}")
    q = trajectory.postures[:, [names.index(j) for j in want]]
    d = finite_differences(trajectory.times, q)
    peaks, times, ratios = {}, {}, {}
    for k in _KINDS:
        tx, x = d[k]
        if len(tx) == 0:
            peaks[k] = np.zeros(len(want))
            times[k] = np.full(len(want), float(trajectory.times[0]))
        else:
            ax = np.abs(x)
            i = np.argmax(ax, axis=0)
            peaks[k] = ax[i, np.arange(len(want))]
            times[k] = tx[i]
        ratios[k] = peaks[k] / getattr(limits, k)
    dt = np.diff(trajectory.times)
    dt = dt[dt > 0]
    rate = float(1.0 / np.median(dt)) if len(dt) else None
    return KinematicReport(tuple(want), peaks, times, ratios, limits, rate, tolerance)
