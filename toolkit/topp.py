"""Compiled kernels of the timing: the path's cubic pieces, time-optimal path
parameterization under per-joint velocity and acceleration limits, the sampling at the control
rate, the jerk-bounding moving average and the limit check.

Numba functions (``cache=True``, compiled on first use and cached on disk, as in
:mod:`cortical.kernels`), each a pure function on arrays:

* :func:`hermite_curve` (numpy) and :func:`curve_at`: the path q(s) as cubic pieces, and q,
  q', q'' at sorted path positions.
* :func:`topp`: TOPP-RA (Pham & Pham 2018) on a grid s_0..s_n with x = sdot^2 and u = sddot
  constant on each stage (x_{i+1} = x_i + 2 ds_i u_i). The constraints of stage i are those of
  ``toppra``'s default discretization (interpolation): |q'_i u + q''_i x| <= a at s_i, the same
  at s_{i+1} with x_{i+1} written in (u, x), and x <= (v / |q'_i|)^2. Every constraint is a
  band alpha u + beta x in [lo, hi], so the step's two LPs (the least and greatest x of the
  controllable set K_i given K_{i+1}) are closed-form: from rest to rest (u, x) = (0, 0) meets
  every band, so the least is 0, and eliminating u (Fourier-Motzkin) leaves one bound on x per
  pair of bands, of which the greatest x is the least; Newton's method on the gap between the
  bands' bounds on u finds it in 1 to 3 steps of 2N + 1 bands each (:func:`_x_max_newton`,
  checked against the elimination over all pairs, :func:`_x_max`). The forward pass takes the
  greatest u that keeps x_{i+1} in K_{i+1}. Its solution is toppra's (the same grid and
  limits) to 1e-7 in duration.
* :func:`sample_motion`: the constant-acceleration s(t) of a solution sampled at a rate.
* :func:`moving_average`: the jerk bound's box filter, padded at both ends.
* :func:`peak_ratios` and :func:`spread_ratios`: per sample the largest ratio of the finite
  difference velocity, acceleration and jerk to the limits, and the worst of them at each grid
  point (where the limits are tightened for the next pass).

Shapes: G grid points, K postures (knots), N joints, T samples. Units: s [rad] of joint-space
arc length, t [s], q [rad]. All float64.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["Curve", "Stages", "hermite_curve", "curve_at", "topp", "sample_motion",
           "moving_average", "peak_ratios", "spread_ratios"]

X_CAP = 1e8  # [rad^2/s^2 of s]: sdot^2 where no joint moves along the path (q' = 0)


class Curve(NamedTuple):
    """A piecewise cubic path q(s).

    Attributes:
        knots: (K,) s at the postures [rad], increasing.
        coef: (K-1, 4, N) per piece the coefficients of 1, t, t^2, t^3 (t = s - knots[k]).
    """

    knots: np.ndarray
    coef: np.ndarray


class Stages(NamedTuple):
    """The constraints of TOPP on a grid.

    Attributes:
        grid: (G,) s of the grid points [rad], increasing, from 0.
        d1, d2: (G, N) q'(s) [1] and q''(s) [1/rad] at the grid points.
        xmax: (G,) the velocity limit as a bound on x = sdot^2 [rad^2/s^2].
        amax: (G, N) the acceleration limit at each grid point [rad/s^2].
    """

    grid: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    xmax: np.ndarray
    amax: np.ndarray


def hermite_curve(s: np.ndarray, pts: np.ndarray, slopes: np.ndarray) -> Curve:
    """The cubic Hermite pieces through postures pts (K, N) at s (K,) with slopes dq/ds
    (K, N) (scipy's :class:`CubicHermiteSpline` of the same data)."""
    s = np.ascontiguousarray(s, float)
    y, d = np.asarray(pts, float), np.asarray(slopes, float)
    h = np.diff(s)[:, None]
    secant = np.diff(y, axis=0) / h
    coef = np.empty((len(s) - 1, 4, y.shape[1]))
    coef[:, 0] = y[:-1]
    coef[:, 1] = d[:-1]
    coef[:, 2] = (3 * secant - 2 * d[:-1] - d[1:]) / h
    coef[:, 3] = (d[:-1] + d[1:] - 2 * secant) / (h * h)
    return Curve(s, coef)


@njit(cache=True)
def curve_at(curve, s, q, d1, d2):
    """q(s), q'(s), q''(s) of ``curve`` at s (T,) into q, d1, d2 (T, N) each (the end
    pieces continued outside [knots[0], knots[-1]])."""
    knots, coef = curve.knots, curve.coef
    last = len(knots) - 2
    n = coef.shape[2]
    for k in range(len(s)):
        x = s[k]
        p = np.searchsorted(knots, x, side="right") - 1
        p = min(max(p, 0), last)
        t = x - knots[p]
        for j in range(n):
            c0, c1, c2, c3 = coef[p, 0, j], coef[p, 1, j], coef[p, 2, j], coef[p, 3, j]
            q[k, j] = c0 + t * (c1 + t * (c2 + t * c3))
            d1[k, j] = c1 + t * (2 * c2 + 3 * t * c3)
            d2[k, j] = 2 * c2 + 6 * t * c3


@njit(cache=True)
def _stage_bands(st, i, k_lo, k_hi, bands):
    """The bands alpha u + beta x in [lo, hi] of stage i (the rows of ``bands`` (4, 2N + 1):
    alpha >= 0, beta, lo, hi; a column per band): the acceleration of each joint at s_i and
    at s_{i+1}, and x_{i+1} in [k_lo, k_hi]."""
    n = st.d1.shape[1]
    ds = st.grid[i + 1] - st.grid[i]
    for j in range(n):
        for side in range(2):
            g = i + side
            alpha = st.d1[g, j] + (2 * ds * st.d2[g, j] if side else 0.0)
            beta, a = st.d2[g, j], st.amax[g, j]
            r = 2 * j + side
            sign = 1.0 if alpha >= 0 else -1.0  # the band [-a, a] is its own negative
            bands[0, r], bands[1, r], bands[2, r], bands[3, r] = sign * alpha, sign * beta, -a, a
    r = 2 * n
    bands[0, r], bands[1, r], bands[2, r], bands[3, r] = 2 * ds, 1.0, k_lo, k_hi


@njit(cache=True)
def _x_max(bands, xmax):
    """The greatest x in [0, xmax] for which some u meets every band (Fourier-Motzkin: band
    k's lower bound on u below band p's upper bound, for every pair k, p). Each band holds
    (u, x) = (0, 0), so every pair's bound holds at x = 0 and only those with x on the left
    (g > 0 below) bound the set, from above: the set is [0, the returned x]."""
    hi = xmax
    alpha, beta, lo, up = bands[0], bands[1], bands[2], bands[3]
    m = len(alpha)
    for k in range(m):
        ak, bk, lk = alpha[k], beta[k], lo[k]
        for p in range(m):
            # ak u >= lk - bk x and ap u <= hp - bp x: (ak bp - ap bk) x <= ak hp - ap lk
            g = ak * beta[p] - alpha[p] * bk
            rhs = ak * up[p] - alpha[p] * lk
            hi = min(hi, rhs / g if g > 0.0 else np.inf)
    return max(hi, 0.0)


@njit(cache=True)
def _gap(bands, x):
    """At x: the least upper bound on u of the bands with alpha > 0 minus their greatest lower
    bound (u exists iff >= 0), and the bands of that lower and that upper bound."""
    alpha, beta, lo, up = bands[0], bands[1], bands[2], bands[3]
    low, high, k, p = -np.inf, np.inf, -1, -1
    for c in range(len(alpha)):
        a = alpha[c]
        if a > 0.0:
            bx = beta[c] * x
            lc, uc = (lo[c] - bx) / a, (up[c] - bx) / a
            if lc > low:
                low, k = lc, c
            if uc < high:
                high, p = uc, c
    return high - low, high, k, p


@njit(cache=True)
def _x_max_newton(bands, xmax):
    """:func:`_x_max` by Newton's method on gap(x) (:func:`_gap`), a concave piecewise linear
    function, non-negative at 0 (every band holds (0, 0)): from the right its secant through
    the active lower and upper band lies above it, so each step's root is still at least the
    greatest feasible x and the steps stop there after a few pieces (the full pairwise
    elimination when they stall). The bands with alpha = 0 bound x alone."""
    alpha, beta, lo, up = bands[0], bands[1], bands[2], bands[3]
    x = xmax
    for c in range(len(alpha)):
        if alpha[c] == 0.0:
            if beta[c] > 0.0:
                x = min(x, up[c] / beta[c])
            elif beta[c] < 0.0:
                x = min(x, lo[c] / beta[c])
    x = max(x, 0.0)
    for _ in range(32):
        gap, high, k, p = _gap(bands, x)
        if gap >= -1e-12 * (1.0 + abs(high)):
            return x
        g = alpha[k] * beta[p] - alpha[p] * beta[k]
        step = (alpha[k] * up[p] - alpha[p] * lo[k]) / g if g > 0.0 else -1.0
        if not (0.0 <= step < x):
            break
        x = step
    return _x_max(bands, xmax)


@njit(cache=True)
def _u_max(bands, x):
    """The greatest u that meets every band at x (the least upper bound of the bands with
    alpha > 0)."""
    u = np.inf
    for k in range(bands.shape[1]):
        a = bands[0, k]
        if a > 0.0:
            u = min(u, (bands[3, k] - bands[1, k] * x) / a)
    return u


@njit(cache=True)
def topp(st):
    """TOPP-RA from rest to rest on the grid of ``st`` (:class:`Stages`).

    Returns:
        x: (G,) sdot^2 at the grid points [rad^2/s^2] (not all finite with input that is
            not).
        k: (G, 2) the controllable sets [lo, hi] of x (the backward pass). From rest to
            rest they all hold x = 0 (u = 0 meets every band there): lo = 0.
    """
    g_count, n = st.d1.shape
    bands = np.empty((4, 2 * n + 1))
    k = np.zeros((g_count, 2))
    x = np.full(g_count, np.nan)
    for i in range(g_count - 2, -1, -1):
        _stage_bands(st, i, 0.0, k[i + 1, 1], bands)
        k[i, 1] = _x_max_newton(bands, st.xmax[i])
    if not np.isfinite(k[0, 1]):
        return x, k
    x[0] = 0.0
    for i in range(g_count - 1):
        _stage_bands(st, i, k[i + 1, 0], k[i + 1, 1], bands)
        u = _u_max(bands, x[i])
        ds = st.grid[i + 1] - st.grid[i]
        x[i + 1] = min(max(x[i] + 2 * ds * u, k[i + 1, 0]), k[i + 1, 1])
    return x, k


@njit(cache=True)
def sample_motion(grid, x, rate):
    """The motion s(t) of a TOPP solution (constant acceleration between grid points) at
    ``rate`` [Hz] from t = 0 until it stops.

    Args:
        grid: (G,) [rad]; x: (G,) sdot^2 at the grid points [rad^2/s^2].
    Returns:
        s, sdot, sddot: (T,) each [rad, rad/s, rad/s^2], T - 1 = ceil(duration x rate);
        the last sample at rest at grid[-1].
    """
    g_count = len(grid)
    sd = np.sqrt(np.maximum(x, 0.0))
    tg = np.zeros(g_count)
    for i in range(g_count - 1):
        tg[i + 1] = tg[i] + 2 * (grid[i + 1] - grid[i]) / max(sd[i] + sd[i + 1], 1e-12)
    count = int(np.ceil(tg[-1] * rate - 1e-9)) + 1
    s, v, a = np.empty(count), np.empty(count), np.empty(count)
    i = 0
    for k in range(count):
        t = min(k / rate, tg[-1])
        while i < g_count - 2 and tg[i + 1] <= t:
            i += 1
        ds = grid[i + 1] - grid[i]
        acc = (x[i + 1] - x[i]) / (2 * ds)
        u = t - tg[i]
        s[k] = min(grid[i] + sd[i] * u + 0.5 * acc * u * u, grid[-1])
        v[k] = max(sd[i] + acc * u, 0.0)
        a[k] = acc if k / rate <= tg[-1] else 0.0
    s[-1], v[-1], a[-1] = grid[-1], 0.0, 0.0
    return s, v, a


@njit(cache=True)
def moving_average(x, n, pad_start, pad_end):
    """Moving average of width n along axis 0 of x (T, M), padded with n - 1 copies of
    pad_start (M,) before and pad_end (M,) after: (T + n - 1, M)."""
    t_count, m = x.shape
    out = np.empty((t_count + n - 1, m))
    for j in range(m):
        acc = 0.0
        for k in range(t_count + n - 1):
            # out[k] averages padded samples k .. k + n - 1, i.e. x[k - n + 1 .. k]
            new = x[k, j] if k < t_count else pad_end[j]
            old_k = k - n
            old = pad_start[j] if old_k < 0 else (x[old_k, j] if old_k < t_count
                                                    else pad_end[j])
            if k == 0:
                acc = (n - 1) * pad_start[j] + new
            else:
                acc += new - old
            out[k, j] = acc / n
    return out


@njit(cache=True)
def peak_ratios(q, rate, velocity, acceleration, jerk):
    """Per sample the largest |finite difference| / limit over the joints of positions q
    (T, N) sampled at ``rate`` [Hz]: velocity (T-1,), acceleration (T-2,), jerk (T-3,)
    (the divided differences of :func:`cortical.timing.finite_differences`; limits (N,))."""
    t_count, n = q.shape
    rv = np.zeros(max(t_count - 1, 0))
    ra = np.zeros(max(t_count - 2, 0))
    rj = np.zeros(max(t_count - 3, 0))
    for j in range(n):
        for k in range(t_count - 1):
            v1 = (q[k + 1, j] - q[k, j]) * rate
            rv[k] = max(rv[k], abs(v1) / velocity[j])
            if k + 2 < t_count:
                v2 = (q[k + 2, j] - q[k + 1, j]) * rate
                a1 = (v2 - v1) * rate
                ra[k] = max(ra[k], abs(a1) / acceleration[j])
                if k + 3 < t_count:
                    v3 = (q[k + 3, j] - q[k + 2, j]) * rate
                    a2 = (v3 - v2) * rate
                    rj[k] = max(rj[k], abs((a2 - a1) * rate) / jerk[j])
    return rv, ra, rj


@njit(cache=True)
def spread_ratios(grid, s_raw, ratios, order, width):
    """The worst ratio over 1 of the samples near each grid point: (G,) (1 where none).

    ``ratios`` (T', ) are per filtered sample k (:func:`peak_ratios` of order 1, 2 or 3), which
    uses the unfiltered samples k - width + 1 .. k + order (``width``: the moving average's,
    1 without it) at path positions s_raw (T,); every grid point of a stage those samples
    touch, and its neighbours, takes the sample's ratio."""
    g_count = len(grid)
    out = np.ones(g_count)
    last = len(s_raw) - 1
    for k in range(len(ratios)):
        r = ratios[k]
        if r <= 1.0:
            continue
        lo = s_raw[min(max(k - width, 0), last)]
        hi = s_raw[min(k + order + 1, last)]
        i0 = max(np.searchsorted(grid, lo, side="right") - 2, 0)
        i1 = min(np.searchsorted(grid, hi, side="left") + 1, g_count - 1)
        for i in range(i0, i1 + 1):
            out[i] = max(out[i], r)
    return out
