"""The compiled inner loop: the descent step without per-step Python overhead.

Numba functions (``cache=True``: compiled on first use, then cached on disk next to this
module, or in numba's user-wide cache when the install is read-only, so a second process only
loads them). Nothing is compiled at install. Each is the array form of a piece of the paper:

* :func:`walk_nearest`: the local activation. The k elements nearest to a posture are found
  from the previous step's active elements by walking the map's lateral connections (a
  best-first search over the graph, kept to the ``ef`` best elements seen): the active bubble
  moves with the posture, as in the paper's local computation on the field.
* :func:`population_code`: eq. 1 over those elements (softmax of -|z - z_i|^2 / 2 sigma^2,
  logits shifted by their maximum and floored at -80) and mu_bar = sum_i mu_i U_i.
* :func:`forward_jacobian`: the forward model (eq. 3, zero or first order) and its exact
  derivative through dU_i/dmu = U_i w^2 (mu_i - mu_bar) / sigma^2.
* :func:`descent_step`: the weighted fields of eq. 8 that have a compiled form (target with
  orientation, parallelism, joint limits, repulsion, the posture field, static sampled fields
  such as the obstacle clearance) summed with the terms of the other fields (computed in
  Python and passed in), and the semi-implicit Euler step of eq. 5 with its step cap, box and
  gain control.
* :func:`descent_run`: a target's whole descent (:func:`planner_step` at every step, the
  virtual target and the posture field's posture given per step, the hand sensed on the joint
  chain by :func:`chain_frame`, the hold's stopping rules), so no Python runs between steps.
* :func:`cover_centers` and :func:`pair_gaps`: the robot's sphere cover at one posture (the
  chain's forward kinematics, the sphere centres, the gaps of its self pairs), the cheap part
  of the self-collision field at every step; :func:`cover_centers_many` and
  :func:`grouped_gaps` the same at many postures (the exact collision check's culling);
  :func:`place_in_chain` and :func:`chain_point_jacobian` the placements and point Jacobians
  of the objects python-fcl measures; :func:`thin_samples` the check's thinning of a
  trajectory.

Python calls a kernel through :func:`entry`, its compiled form for the argument types
resolved once (numba's dispatcher would type-check the 45 arguments of a step at every call),
and the kernels write their results into the caller's buffers: boxing new arrays on the way
back costs more than the arithmetic of a step.

Shapes: M elements, N joints, S observables, k active elements. All float64.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["walk_nearest", "local_activation", "population_code", "forward_jacobian", "field_terms",
           "descent_step", "planner_step", "planner_step_many", "descent_run", "map_step",
           "code_forward", "rotation_jacobian", "hand_into", "hand_observables",
           "cover_centers", "cover_centers_many", "chain_point_jacobian", "chain_frame",
           "grouped_gaps", "pair_gaps", "log3", "dls_solve", "place_in_chain",
           "primitive_distance", "primitive_distances", "thin_samples",
           "entry", "LOGIT_FLOOR"]

LOGIT_FLOOR = -80.0
# a walk's bubble is trusted out to its BUBBLE_TRUST k-th nearest element (_keep_bubble): on
# the 50,000-element Panda map the warm hits at 3k are as often the KD-tree's k nearest as at
# 2k (99.92 % / 99.82 % of 120 position / pose descents' walked steps, against 99.93 % /
# 99.82 %) with 38 % fewer walks; at 4k position descents fall to 98.6 %
BUBBLE_TRUST = 3
# a new walk is made ahead of the posture, at z + WALK_LEAD (z - z0) (z0 the last walk's
# point: the way the posture went since), so the bubble it leaves is crossed by the path
# instead of left from its middle: on a 2,000-step smooth Panda path 5.1 % new walks instead
# of 7.5 % at 50,000 elements (6.6 % against 9.5 % at 200,000), the walk's k nearest the
# KD-tree's at 100.00 % of the steps (99.90 %); 0.3, 0.4, 0.6 and 0.7 gave 5.9, 5.4, 4.9 and
# 4.7 % (99.80 % at 200,000 from 0.6), 1.0 10.8 % (the hit at z then fails too often)
WALK_LEAD = 0.5


@njit(cache=True)
def _push(hd, hi, n, d, item, sign):
    """Push (d, item) on the binary heap (hd, hi) of n entries: a min-heap of d with sign 1,
    a max-heap with sign -1. Returns the new size."""
    a = n
    key = sign * d
    while a > 0:
        parent = (a - 1) // 2
        if sign * hd[parent] <= key:
            break
        hd[a] = hd[parent]
        hi[a] = hi[parent]
        a = parent
    hd[a] = d
    hi[a] = item
    return n + 1


@njit(cache=True)
def _pop(hd, hi, n, sign):
    """Remove the top of the heap (hd, hi) of n entries; returns the new size."""
    n -= 1
    d, item = hd[n], hi[n]
    key = sign * d
    a = 0
    while True:
        c = 2 * a + 1
        if c >= n:
            break
        if c + 1 < n and sign * hd[c + 1] < sign * hd[c]:
            c += 1
        if sign * hd[c] >= key:
            break
        hd[a] = hd[c]
        hi[a] = hi[c]
        a = c
    if n > 0:
        hd[a] = d
        hi[a] = item
    return n


@njit(cache=True)
def _dist2(z, scaled, e):
    d = 0.0
    for j in range(z.shape[0]):
        t = scaled[e, j] - z[j]
        d += t * t
    return d


@njit(cache=True)
def walk_nearest(z, scaled, indptr, indices, seeds, k, ef, mark, stamp):
    """The k elements nearest to z found by walking the lateral connections from ``seeds``.

    A best-first search over the graph (the search of a navigable small-world graph): a
    min-heap of elements to expand and a max-heap of the ``ef`` nearest seen; the walk stops
    when the nearest unexpanded element is farther than the ef-th nearest seen.

    Args:
        z: (N,) posture in the map's weighted coordinates (w * mu).
        scaled: (M, N) weighted motor prototypes.
        indptr, indices: the lateral connections as a CSR adjacency (int64).
        seeds: (s,) int64 elements to start from (the previous step's active elements).
        k: number of elements wanted (0: all the ef kept); ef: elements kept during the walk
            (>= k).
        mark: (M,) int64 scratch, ``mark[i] == stamp`` when i was visited in this call.
        stamp: this call's stamp (a value not yet in ``mark``).
    Returns:
        (idx (k,) int64, d2 (k,) squared distances, both ascending, visited count). Exact when
        the k nearest are connected to the seeds through elements nearer than the ef-th.
    """
    cap = 4 * ef + seeds.shape[0] + 64
    cd = np.empty(cap)
    ci = np.empty(cap, np.int64)
    rd = np.empty(ef + 1)
    ri = np.empty(ef + 1, np.int64)
    nc = 0
    nr = 0
    visited = 0
    for s in seeds:
        if mark[s] == stamp:
            continue
        mark[s] = stamp
        d = _dist2(z, scaled, s)
        visited += 1
        if nc < cap:
            nc = _push(cd, ci, nc, d, s, 1.0)
        nr = _push(rd, ri, nr, d, s, -1.0)
        if nr > ef:
            nr = _pop(rd, ri, nr, -1.0)
    while nc > 0:
        dc, c = cd[0], ci[0]
        nc = _pop(cd, ci, nc, 1.0)
        if nr >= ef and dc > rd[0]:
            break
        for p in range(indptr[c], indptr[c + 1]):
            e = indices[p]
            if mark[e] == stamp:
                continue
            mark[e] = stamp
            d = _dist2(z, scaled, e)
            visited += 1
            if nr < ef or d < rd[0]:
                if nc < cap:
                    nc = _push(cd, ci, nc, d, e, 1.0)
                nr = _push(rd, ri, nr, d, e, -1.0)
                if nr > ef:
                    nr = _pop(rd, ri, nr, -1.0)
    # the kept elements ascending: pop the max-heap from the back
    od = np.empty(nr)
    oi = np.empty(nr, np.int64)
    for a in range(nr - 1, -1, -1):
        od[a], oi[a] = rd[0], ri[0]
        nr = _pop(rd, ri, nr, -1.0)
    if k <= 0:  # all the kept elements (the bubble of the local activation)
        return oi, od, visited
    m = min(k, od.shape[0])
    return oi[:m].copy(), od[:m].copy(), visited


@njit(cache=True)
def population_code(idx, d2, motor, variance):
    """Eq. 1 on the active elements: U (k,) from squared distances d2 (k,), and mu_bar (N,)."""
    k = idx.shape[0]
    N = motor.shape[1]
    dmin = d2[0]
    for j in range(1, k):
        if d2[j] < dmin:
            dmin = d2[j]
    U = np.empty(k)
    total = 0.0
    half = 0.5 / variance
    for j in range(k):
        lg = (dmin - d2[j]) * half
        if lg < LOGIT_FLOOR:
            lg = LOGIT_FLOOR
        U[j] = math.exp(lg)
        total += U[j]
    mbar = np.zeros(N)
    for j in range(k):
        U[j] /= total
        row = idx[j]
        for n in range(N):
            mbar[n] += U[j] * motor[row, n]
    return U, mbar


@njit(cache=True)
def forward_jacobian(mu, idx, U, mbar, motor, affine, sensory, first_order, gscale):
    """The map's forward model beta_hat (S,) and its derivative (S, N) at mu (N,).

    First order: each element's affine model A_i = [beta_i - J_i mu_i | J_i] (S, N + 1),
    stored by columns (row i of ``affine`` (M, (N + 1) S) is A_i^T row-major:
    :attr:`cortical.map.CorticalMap.affine`, so every inner loop runs over the S observables,
    contiguous), beta_hat = sum_i U_i A_i [1, mu] and d beta_hat / d mu = sum_i U_i J_i +
    sum_i (A_i [1, mu]) (U_i w^2 (mu_i - mu_bar) / sigma^2)^T; zero order: ``sensory``
    (M, S) in place of the affine models. ``gscale`` (N,) = w^2 / sigma^2.
    """
    k = idx.shape[0]
    N = mu.shape[0]
    S = sensory.shape[1]
    W = N + 1
    beta = np.zeros(S)
    JT = np.zeros((N, S))
    UA = np.zeros(W * S)
    local = np.empty(S)
    v = np.empty(N)
    for j in range(k):
        row = idx[j]
        u = U[j]
        for n in range(N):
            v[n] = u * (motor[row, n] - mbar[n]) * gscale[n]
        if first_order:
            a = affine[row]
            for s in range(S):
                local[s] = a[s]
                UA[s] += u * a[s]
            for n in range(N):
                m = mu[n]
                base = (n + 1) * S
                for s in range(S):
                    x = a[base + s]
                    local[s] += x * m
                    UA[base + s] += u * x
        else:
            for s in range(S):
                local[s] = sensory[row, s]
        for s in range(S):
            beta[s] += u * local[s]
        for n in range(N):
            vn = v[n]
            for s in range(S):
                JT[n, s] += local[s] * vn
    J = np.empty((S, N))
    for s in range(S):
        for n in range(N):
            J[s, n] = JT[n, s] + UA[(n + 1) * S + s] if first_order else JT[n, s]
    return beta, J


@njit(cache=True)
def _barrier(s, margin):
    """b(s) = 1/2 ((margin - s)/margin)^2 for s < margin else 0, and db/ds."""
    if s >= margin:
        return 0.0, 0.0
    over = (margin - s) / margin
    return 0.5 * over * over, -over / margin


@njit(cache=True)
def _sampled(e, U, idx, motor, center, gscale, value_grad):
    """Add sum_i e_i U_i and its gradient gscale (sum_i e_i U_i mu_i - sum(eU) center) into
    value_grad ((N + 1,): value first); e (k,) the samples at the active elements."""
    N = center.shape[0]
    total = 0.0
    for j in range(U.shape[0]):
        eu = e[j] * U[j]
        total += eu
        row = idx[j]
        for n in range(N):
            value_grad[1 + n] += gscale[n] * eu * motor[row, n]
    value_grad[0] += total
    for n in range(N):
        value_grad[1 + n] -= gscale[n] * total * center[n]


@njit(cache=True)
def field_terms(mu, idx, U, center, motor, gscale, beta, J_dir, J_curv, curv_ok,
                weights, target, rotation, start_rotation, lower_f, upper_f, margin, repulse,
                posture, static_e, flags):
    """Value, gradient (N,) and Gauss-Newton curvature (N, N) of the compiled fields.

    Args:
        mu: (N,) posture; idx, U: active elements and their activation; center: mu_bar
            (eq. 7) or mu (eq. 6); motor: (M, N); gscale: (N,) w^2 / sigma^2.
        beta: (S,) observables the target and parallelism fields use (sensed or the map's);
        J_dir: (S, N) their derivative giving the direction of descent (the map's);
        J_curv: (S, N) the derivative for the curvature (exact when sensed), used when
            ``curv_ok``.
        weights: (6,) target, orientation (relative), parallelism, joint limits, repulsion,
            posture; 0 = absent.
        target: (3,) virtual target [m]; rotation: (9,) target rotation (row-major), used
            when flags[0]; start_rotation: (9,) initial hand rotation (3-D parallelism) or
            (1,) the initial sum of joint angles (planar parallelism, flags[1] = 1).
        lower_f, upper_f: (N,) the joint-limit field's limits; margin: its band [rad].
        repulse: (N + 1,) the repulsion posture and its width (last entry).
        posture: (N,) the virtual posture, used when flags[2].
        static_e: (M,) weighted samples of the static sampled fields (summed), or (0,).
        flags: (5,) int64: rotation target, planar parallelism, virtual posture, joint limits
            evaluated on the posture (1) or sampled (0), curvature wanted.
    Returns:
        (value, grad (N,), H (N, N)).
    """
    N = mu.shape[0]
    k = idx.shape[0]
    vg = np.zeros(N + 1)
    H = np.zeros((N, N))
    w_t, w_o, w_p, w_l, w_r, w_q = (weights[0], weights[1], weights[2], weights[3],
                                    weights[4], weights[5])
    use_rot = flags[0] == 1 and w_o > 0
    want_h = flags[4] == 1
    # target: 1/2 |r|^2, r = [x - x_v, sqrt(w_o) (R - R_T)], gradient J_dir^T r
    if w_t != 0.0:
        nrow = 12 if use_rot else 3
        sw = math.sqrt(w_o) if use_rot else 0.0
        val = 0.0
        for s in range(nrow):
            if s < 3:
                r = beta[s] - target[s]
                sc = 1.0
            else:
                r = sw * (beta[s] - rotation[s - 3])
                sc = sw
            val += r * r
            for n in range(N):
                vg[1 + n] += w_t * sc * J_dir[s, n] * r
            if want_h and curv_ok:
                for a in range(N):
                    ja = w_t * sc * sc * J_curv[s, a]
                    for b in range(N):
                        H[a, b] += ja * J_curv[s, b]
        vg[0] += w_t * 0.5 * val
    # parallelism
    if w_p != 0.0:
        if flags[1] == 1:
            d = -start_rotation[0]
            for n in range(N):
                d += mu[n]
            vg[0] += w_p * 0.5 * d * d
            for n in range(N):
                vg[1 + n] += w_p * d
            if want_h:
                for a in range(N):
                    for b in range(N):
                        H[a, b] += w_p
        else:
            val = 0.0
            for s in range(3, 12):
                r = beta[s] - start_rotation[s - 3]
                val += r * r
                for n in range(N):
                    vg[1 + n] += w_p * J_dir[s, n] * r
                if want_h and curv_ok:
                    for a in range(N):
                        ja = w_p * J_curv[s, a]
                        for b in range(N):
                            H[a, b] += ja * J_curv[s, b]
            vg[0] += w_p * 0.5 * val
    # joint limits: on the posture, or sampled on the active elements
    if w_l != 0.0:
        if flags[3] == 1:
            for n in range(N):
                bl, dl = _barrier(mu[n] - lower_f[n], margin)
                bu, du = _barrier(upper_f[n] - mu[n], margin)
                vg[0] += w_l * (bl + bu)
                vg[1 + n] += w_l * (dl - du)
        else:
            e = np.empty(k)
            for j in range(k):
                row = idx[j]
                acc = 0.0
                for n in range(N):
                    bl, _ = _barrier(motor[row, n] - lower_f[n], margin)
                    bu, _ = _barrier(upper_f[n] - motor[row, n], margin)
                    acc += bl + bu
                e[j] = w_l * acc
            _sampled(e, U, idx, motor, center, gscale, vg)
        if want_h:
            for n in range(N):
                if mu[n] - lower_f[n] < margin or upper_f[n] - mu[n] < margin:
                    H[n, n] += w_l / (margin * margin)
    # repulsion from a configuration, sampled
    if w_r != 0.0:
        width2 = repulse[N] * repulse[N]
        e = np.empty(k)
        for j in range(k):
            row = idx[j]
            acc = 0.0
            for n in range(N):
                t = motor[row, n] - repulse[n]
                acc += t * t
            e[j] = w_r * math.exp(-acc / (2.0 * width2))
        _sampled(e, U, idx, motor, center, gscale, vg)
    # posture field, on the posture
    if w_q != 0.0 and flags[2] == 1:
        val = 0.0
        for n in range(N):
            d = mu[n] - posture[n]
            val += d * d
            vg[1 + n] += w_q * d
            if want_h:
                H[n, n] += w_q
        vg[0] += w_q * 0.5 * val
    # static sampled fields (obstacle clearance sampled once per scene)
    if static_e.shape[0] > 0:
        e = np.empty(k)
        for j in range(k):
            e[j] = static_e[idx[j]]
        _sampled(e, U, idx, motor, center, gscale, vg)
    return vg[0], vg[1:].copy(), H


@njit(cache=True)
def _solve(A, b):
    """x with A x = b, Gaussian elimination with partial pivoting (A (N, N) is overwritten;
    N is the number of joints, a few)."""
    N = b.shape[0]
    x = b.copy()
    for c in range(N):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, N):
            if abs(A[r, c]) > best:
                best = abs(A[r, c])
                p = r
        if p != c:
            for m in range(N):
                t = A[c, m]
                A[c, m] = A[p, m]
                A[p, m] = t
            t = x[c]
            x[c] = x[p]
            x[p] = t
        piv = A[c, c]
        for r in range(c + 1, N):
            f = A[r, c] / piv
            if f != 0.0:
                for m in range(c, N):
                    A[r, m] -= f * A[c, m]
                x[r] -= f * x[c]
    for c in range(N - 1, -1, -1):
        acc = x[c]
        for m in range(c + 1, N):
            acc -= A[c, m] * x[m]
        x[c] = acc / A[c, c]
    return x


@njit(cache=True)
def descent_step(mu, grad, H, gain_dt, max_step, lower, upper, smooth, previous,
                 has_previous, damping):
    """One step of eq. 5: dmu = -(I / (gain dt damping) + H)^-1 grad (semi-implicit; the
    explicit -gain dt damping grad without H), capped at ``max_step`` [rad] per joint,
    clipped to the box [lower, upper]. With ``smooth``, a step that turns back on the
    previous one halves the damping (floor 1e-3), else it recovers by 10 % (cap 1).
    Returns (new mu, applied step, new damping)."""
    N = mu.shape[0]
    kk = gain_dt * damping
    has_h = False
    for a in range(N):
        for b in range(N):
            if H[a, b] != 0.0:
                has_h = True
    if has_h:
        A = H.copy()
        for n in range(N):
            A[n, n] += 1.0 / kk
        dmu = -_solve(A, grad)
    else:
        dmu = -kk * grad
    peak = 0.0
    for n in range(N):
        if abs(dmu[n]) > peak:
            peak = abs(dmu[n])
    if peak > max_step:
        dmu *= max_step / peak
    new = np.empty(N)
    applied = np.empty(N)
    dot = 0.0
    for n in range(N):
        v = mu[n] + dmu[n]
        if v < lower[n]:
            v = lower[n]
        elif v > upper[n]:
            v = upper[n]
        new[n] = v
        applied[n] = v - mu[n]
        dot += applied[n] * previous[n]
    if smooth:
        if has_previous and dot < 0.0:
            damping = max(damping * 0.5, 1e-3)
        else:
            damping = min(damping * 1.1, 1.0)
    return new, applied, damping


@njit(cache=True)
def local_activation(z, walk_scaled, order, rank, indptr, indices, k, ef, mark, stamp, active,
                     d2, bubble):
    """The local activation: the k nearest elements of z (weighted coordinates) from the last
    walk's ``bubble`` when it provably holds them (:func:`_warm_hit`), else by a new
    :func:`walk_nearest` from the bubble (or the last step's ``active``), which refreshes the
    bubble. The new walk is made ahead, at z + WALK_LEAD (z - z0) (z0 the bubble's point), and
    its bubble serves z when it provably holds z's k nearest; else a walk at z itself (with
    the stamp -stamp - 1, unused by any other walk). Writes ``active`` (k,) and ``d2`` (k,)
    (ascending). Returns (visited, ok); ok is False when the walk found fewer than k elements
    (then ``active`` and ``d2`` are not written)."""
    if _warm_hit(z, bubble, k, active, d2):
        return 0, True
    N = z.shape[0]
    visited = 0
    if bubble[0] == 1.0:
        ahead = np.empty(N)
        for n in range(N):
            ahead[n] = z[n] + WALK_LEAD * (z[n] - bubble[2 + n])
        seeds = _seeds(bubble, active, rank, N)
        w, dd, visited = walk_nearest(ahead, walk_scaled, indptr, indices, seeds, 0, ef, mark,
                                      stamp)
        if w.shape[0] >= k:
            _keep_bubble(ahead, walk_scaled, order, w, dd, bubble, k)
            if _warm_hit(z, bubble, k, active, d2):
                return visited, True
        stamp = -stamp - 1
    seeds = _seeds(bubble, active, rank, N)
    w, dd, seen = walk_nearest(z, walk_scaled, indptr, indices, seeds, 0, ef, mark, stamp)
    visited += seen
    if w.shape[0] < k:
        return visited, False
    for j in range(k):
        active[j] = order[w[j]]
        d2[j] = dd[j]
    _keep_bubble(z, walk_scaled, order, w, dd, bubble, k)
    return visited, True


@njit(cache=True)
def map_step(mu, metric, walk_scaled, order, rank, motor, affine, sensory, first_order, gscale,
             variance, indptr, indices, k, ef, mark, stamp, active, d2, bubble, out_code,
             out_map):
    """The map's part of one descent step, as the planner's step runs it: the local
    activation from the last step's ``active`` (k,) elements (the bubble of the last walk, or
    a new walk over the walk-ordered graph, :attr:`cortical.map.CorticalMap.walk_graph`), then
    :func:`population_code` and :func:`forward_jacobian`. ``active`` and ``d2`` are updated in
    place, and the outputs as :func:`planner_step` writes them: out_code (k + N,) U then
    mu_bar, out_map (S + S N,) beta_hat then d beta_hat / d mu row-major. Returns (visited,
    ok); ok is False when the walk found fewer than k elements (then nothing is updated)."""
    N = mu.shape[0]
    z = np.empty(N)
    for n in range(N):
        z[n] = mu[n] * metric[n]
    visited, ok = local_activation(z, walk_scaled, order, rank, indptr, indices, k, ef, mark,
                                   stamp, active, d2, bubble)
    if not ok:
        return visited, False
    U, mbar = population_code(active, d2, motor, variance)
    beta, J = forward_jacobian(mu, active, U, mbar, motor, affine, sensory, first_order,
                               gscale)
    _write_code_map(U, mbar, beta, J, out_code, out_map)
    return visited, True


@njit(cache=True)
def _write_code_map(U, mbar, beta, J, out_code, out_map):
    k, N, S = U.shape[0], mbar.shape[0], beta.shape[0]
    for j in range(k):
        out_code[j] = U[j]
    for n in range(N):
        out_code[k + n] = mbar[n]
    for s in range(S):
        out_map[s] = beta[s]
        for n in range(N):
            out_map[S + s * N + n] = J[s, n]


@njit(cache=True)
def code_forward(mu, idx, d2, motor, affine, sensory, first_order, gscale, variance):
    """:func:`population_code` and :func:`forward_jacobian` on given elements (the KD-tree's).
    Returns (U, mu_bar, beta_hat, d beta_hat / d mu)."""
    U, mbar = population_code(idx, d2, motor, variance)
    beta, J = forward_jacobian(mu, idx, U, mbar, motor, affine, sensory, first_order, gscale)
    return U, mbar, beta, J


# the per-descent float buffers of planner_step, in their order in its one buffer (``buf``):
# name and shape in terms of N joints, S observables, k nearest, E bubble entries (2 + N +
# ef (N + 1)), W field weights, R repulsion parameters
STEP_BUFFERS = (
    ("mu", ("N",)), ("state", (5,)), ("config", (6,)), ("d2", ("k",)), ("bubble", ("E",)),
    ("beta_s", ("S",)), ("J_s", ("S", "N")), ("J6", (6, "N")), ("placement", (4, 4)),
    ("weights", ("W",)), ("target", (3,)), ("rotation", (9,)), ("start_rotation", (9,)),
    ("lower_f", ("N",)), ("upper_f", ("N",)), ("repulse", ("R",)), ("posture", ("N",)),
    ("extra_grad", ("N",)), ("extra_h", ("N", "N")), ("lower", ("N",)), ("upper", ("N",)),
    ("previous", ("N",)), ("out_mu", ("N",)), ("out_applied", ("N",)),
    ("out_code", ("k+N",)), ("out_map", ("S+SN",)), ("out", (4,)))
# their indices, by name (constants to the compiled code; tests/test_kernels.py checks them
# against STEP_BUFFERS)
(_MU, _STATE, _CONFIG, _D2, _BUBBLE, _BETA_S, _J_S, _J6, _PLACEMENT, _WEIGHTS, _TARGET,
 _ROTATION, _START_ROTATION, _LOWER_F, _UPPER_F, _REPULSE, _POSTURE, _EXTRA_GRAD, _EXTRA_H,
 _LOWER, _UPPER, _PREVIOUS, _OUT_MU, _OUT_APPLIED, _OUT_CODE, _OUT_MAP,
 _OUT) = range(len(STEP_BUFFERS))


@njit(cache=True)
def _part(buf, layout, i):
    """Part i of the step's buffer (``buf[layout[i]:layout[i + 1]]``; i one of the names
    of :data:`STEP_BUFFERS`' parts, ``_MU`` ...)."""
    return buf[layout[i]:layout[i + 1]]


@njit(cache=True)
def planner_step(metric, walk_scaled, order, rank, motor, affine, sensory, first_order, gscale,
                 variance, indptr, indices, k, ef, mark, buf, layout, active, flags, static_e):
    """One whole descent step on the map, in one call (the planner's compiled path).

    The map part (the local activation): with ``walk``, the k nearest elements from the last
    walk's ``bubble`` when it provably holds them (:func:`_warm_hit`), else by a new
    :func:`walk_nearest` from ``active`` (k,), which refreshes the bubble; ``active`` is
    overwritten with the new active elements and ``d2`` (k,) with their squared distances
    (ascending). The walk runs over the walk-ordered graph (walk_scaled, order, rank, indptr,
    indices: :attr:`cortical.map.CorticalMap.walk_graph`); without ``walk``, ``active`` and
    ``d2`` are given (a KD-tree query). Then eq. 1 (:func:`population_code`), the forward
    model and its derivative (:func:`forward_jacobian`), the compiled fields
    (:func:`field_terms`) with the observables and curvature Jacobian sensed (``sensed``:
    beta_s (S,), J_s (S, N), or computed here from the hand frame's Jacobian J6 (6, N) and
    placement (4, 4), :func:`hand_into`, when ``config[5]``) or the map's, plus the other
    fields' gradient ``extra_grad`` (N,) and curvature ``extra_h`` (N, N), and the step
    (:func:`descent_step`).

    The per-descent float arrays are parts of one buffer ``buf`` (float64), in the order and
    shapes of :data:`STEP_BUFFERS` (part i is ``buf[layout[i]:layout[i + 1]]``, 2-D parts
    row-major), so a descent calls the kernel with a few argument objects, the same at every
    step (each array argument costs its unboxing, ~80 ns). Among them: mu (N,) the posture;
    ``start_rotation`` (9,): the initial hand rotation, or for planar parallelism (flags[1])
    the initial sum of joint angles first; ``state`` (5,) = walk (0/1), the walk's stamp, gain
    dt, damping, has_previous (0/1), per step; ``config`` (6,) = sensed (0/1), paper (0/1),
    the joint-limit field's margin [rad], max_step [rad], smooth (0/1), hand frame (0/1), per
    plan. ``active`` (k,) and ``flags`` (5,) are int64, ``static_e`` (M,) the static sampled
    field (or empty).

    Outputs (parts of ``buf``, written in place): out_mu, out_applied (N,); out_code
    (k + N,): U then mu_bar; out_map (S + S N,): beta_hat then d beta_hat / d mu row-major;
    out (4,): value (without the extra fields'), new damping, visited elements, 1.0 when the
    walk found k elements.
    """
    N = metric.shape[0]
    S = sensory.shape[1]
    mu = _part(buf, layout, _MU)
    state = _part(buf, layout, _STATE)
    config = _part(buf, layout, _CONFIG)
    _step_one(mu, metric, walk_scaled, order, rank, motor, affine, sensory, first_order, gscale,
              variance, indptr, indices, state[0] != 0.0, k, ef, mark, np.int64(state[1]),
              active, _part(buf, layout, _D2), _part(buf, layout, _BUBBLE), config[0] != 0.0,
              _part(buf, layout, _BETA_S), _part(buf, layout, _J_S).reshape((S, N)),
              config[5] != 0.0, _part(buf, layout, _J6).reshape((6, N)),
              _part(buf, layout, _PLACEMENT).reshape((4, 4)), config[1] != 0.0,
              _part(buf, layout, _WEIGHTS), _part(buf, layout, _TARGET),
              _part(buf, layout, _ROTATION), _part(buf, layout, _START_ROTATION),
              _part(buf, layout, _LOWER_F), _part(buf, layout, _UPPER_F), config[2],
              _part(buf, layout, _REPULSE), _part(buf, layout, _POSTURE), static_e, flags,
              _part(buf, layout, _EXTRA_GRAD), _part(buf, layout, _EXTRA_H).reshape((N, N)),
              state[2], config[3], _part(buf, layout, _LOWER), _part(buf, layout, _UPPER),
              config[4] != 0.0, _part(buf, layout, _PREVIOUS), state[4] != 0.0, state[3],
              _part(buf, layout, _OUT_MU), _part(buf, layout, _OUT_APPLIED),
              _part(buf, layout, _OUT_CODE), _part(buf, layout, _OUT_MAP),
              _part(buf, layout, _OUT))


# ---------------------------------------------------------------- the descent run's arguments
class MapArrays(NamedTuple):
    """The map's arguments of :func:`planner_step` (the first fifteen, in its order): the
    metric (N,), the walk-ordered graph (walk_scaled (M, N), order (M,), rank (M,)), motor
    (M, N) [rad], the affine models, sensory (M, S), first_order, gscale, variance, the graph's
    CSR (indptr, indices), k nearest, ef the walk's width, the walk marks (M,)."""

    metric: np.ndarray
    walk_scaled: np.ndarray
    order: np.ndarray
    rank: np.ndarray
    motor: np.ndarray
    affine: np.ndarray
    sensory: np.ndarray
    first_order: bool
    gscale: np.ndarray
    variance: float
    indptr: np.ndarray
    indices: np.ndarray
    k: int
    ef: int
    mark: np.ndarray


class StepArrays(NamedTuple):
    """The descent's own arguments of :func:`planner_step` (after the map's): its float
    buffer ``buf`` and ``layout`` (:data:`STEP_BUFFERS`), ``active`` (k,) and ``flags`` (5,)
    int64, the static sampled field ``static_e`` (M,) (or empty)."""

    buf: np.ndarray
    layout: np.ndarray
    active: np.ndarray
    flags: np.ndarray
    static_e: np.ndarray


class StepViews(NamedTuple):
    """The parts of the step's buffer (:data:`STEP_BUFFERS`) the descent run reads and writes,
    as views of it: mu (N,), state (5,), config (6,), J6 (6, N), placement (4, 4), target
    (3,), rotation (9,), posture (N,), extra_grad (N,), extra_h (N * N,), previous (N,),
    out_mu (N,), out_applied (N,), out (4,)."""

    mu: np.ndarray
    state: np.ndarray
    config: np.ndarray
    J6: np.ndarray
    placement: np.ndarray
    target: np.ndarray
    rotation: np.ndarray
    posture: np.ndarray
    extra_grad: np.ndarray
    extra_h: np.ndarray
    previous: np.ndarray
    out_mu: np.ndarray
    out_applied: np.ndarray
    out: np.ndarray


class HandChain(NamedTuple):
    """The hand chain the run senses the hand on (:func:`chain_frame`): parent ... neutral
    (:func:`cortical.chain.chain_arrays`), the hand frame on joint ``hand_joint`` at
    (hand_rotation (3, 3), hand_translation (3,)); R (J, 3, 3), t (J, 3) scratch."""

    parent: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    prismatic: np.ndarray
    axis: np.ndarray
    column: np.ndarray
    neutral: np.ndarray
    hand_joint: int
    hand_rotation: np.ndarray
    hand_translation: np.ndarray
    R: np.ndarray
    t: np.ndarray


class RunSegment(NamedTuple):
    """One target's descent: per step i the virtual target targets[i] (3,) [m], its rotation
    rotations[i] (9,) when has_rotation[i], the posture field's posture postures[i] (N,) when
    has_posture[i]; n_move steps of motion, then the hold; the walk when ``walks``, its
    stamps from ``stamp``; dt [s]; the stopping rules: ``settle`` [rad], ``on_target`` with the
    goal (3,) [m], goal_rotation (3, 3) (NaN: none), ``tolerance`` [m],
    ``orientation_tolerance`` [rad] and ``stall`` [steps]."""

    targets: np.ndarray
    rotations: np.ndarray
    has_rotation: np.ndarray
    postures: np.ndarray
    has_posture: np.ndarray
    n_move: int
    walks: bool
    stamp: int
    dt: float
    settle: float
    on_target: bool
    goal: np.ndarray
    goal_rotation: np.ndarray
    tolerance: float
    orientation_tolerance: float
    stall: int


class RunOutputs(NamedTuple):
    """What the run writes: errors (n - n_move,) the hold's target errors (kept across calls),
    out_mu (n, N), out_value (n,), out_time (n,) per step, stats (3,) int64."""

    errors: np.ndarray
    out_mu: np.ndarray
    out_value: np.ndarray
    out_time: np.ndarray
    stats: np.ndarray


class QuietGates(NamedTuple):
    """The quiet rules the run checks (:meth:`cortical.fields.Field.quiet_gate`), on the
    sphere cover (its chain cover_parent ... cover_neutral, spheres on joints sphere_joint (P,)
    at sphere_local (P, 3) with radii sphere_radius (P,)): with ``check_self`` every self pair
    ``pairs`` (Q, 2) of spheres at least ``reach`` [m] apart; with ``check_scene`` every sphere
    at least ``scene_reach`` [m] from every primitive obstacle (kinds, shape,
    obstacle_rotation, obstacle_position as :func:`primitive_distances` takes them).
    Scratch: cover_R, cover_t, centers (1, P, 3), gaps (Q,), distances (1, P, O)."""

    check_self: bool
    check_scene: bool
    cover_parent: np.ndarray
    cover_rotation: np.ndarray
    cover_translation: np.ndarray
    cover_prismatic: np.ndarray
    cover_axis: np.ndarray
    cover_column: np.ndarray
    cover_neutral: np.ndarray
    sphere_joint: np.ndarray
    sphere_local: np.ndarray
    sphere_radius: np.ndarray
    pairs: np.ndarray
    reach: float
    kinds: np.ndarray
    shape: np.ndarray
    obstacle_rotation: np.ndarray
    obstacle_position: np.ndarray
    scene_reach: float
    cover_R: np.ndarray
    cover_t: np.ndarray
    centers: np.ndarray
    gaps: np.ndarray
    distances: np.ndarray


@njit(cache=True)
def _quiet(mu, g):
    """Whether the quiet rules ``g`` (:class:`QuietGates`) hold at mu (N,)."""
    if g.check_self or g.check_scene:
        cover_centers(mu, g.cover_parent, g.cover_rotation, g.cover_translation,
                      g.cover_prismatic, g.cover_axis, g.cover_column, g.cover_neutral,
                      g.sphere_joint, g.sphere_local, g.cover_R, g.cover_t, g.centers[0])
    if g.check_self:
        pair_gaps(g.centers[0], g.sphere_radius, g.pairs, g.gaps)
        for q in range(g.gaps.shape[0]):
            if g.gaps[q] < g.reach:
                return False
    if g.check_scene:
        primitive_distances(g.centers, g.sphere_radius, g.kinds, g.shape, g.obstacle_rotation,
                            g.obstacle_position, g.distances)
        for p in range(g.distances.shape[1]):
            if g.sphere_joint[p] == 0:  # the base: no posture moves it (scene_radius)
                continue
            for o in range(g.distances.shape[2]):
                if g.distances[0, p, o] < g.scene_reach:
                    return False
    return True


@njit(cache=True)
def _sense(mu, c, J6, H):
    """The hand frame at mu on the chain ``c`` (:class:`HandChain`) into J6 (6, N), H (4, 4)."""
    chain_frame(mu, c.parent, c.rotation, c.translation, c.prismatic, c.axis, c.column,
                c.neutral, c.hand_joint, c.hand_rotation, c.hand_translation, c.R, c.t, J6, H)


@njit(cache=True)
def descent_run(m, st, v, chain, seg, gates, res, first, walk_first, time0, extra_at,
                extra_value):
    """Steps first ... of one target's descent
    (:meth:`cortical.descent.GradientDescent.descent`) in one call: :func:`planner_step` at
    every step, with the virtual target, the hand sensed on the chain and the stopping rules of
    the descent, so no Python runs between steps.

    ``m`` (:class:`MapArrays`) and ``st`` (:class:`StepArrays`) are :func:`planner_step`'s
    arguments (``st.buf`` holds the posture, gain, damping and previous step the descent
    starts from, and the plan's configuration; ``state`` and the target parts are written here
    per step), ``v`` (:class:`StepViews`) the parts of that buffer the run reads and writes.
    The hand chain ``chain`` (:class:`HandChain`) senses the hand (:func:`chain_frame`, when
    ``config[5]``, the hand frame) and measures the target error (``seg.on_target``). Per step
    i (0-based; n = seg.targets.shape[0] steps in all) the segment ``seg``
    (:class:`RunSegment`) gives the virtual target, its rotation and the posture field's
    posture; the walk's stamp is ``seg.stamp + i``; the walk runs when ``seg.walks`` (the first
    step: when ``walk_first``, else the given ``active`` and ``d2``).

    After step i: time time0 + dt (i + 1 - first) accumulated as the descent does [s], the new
    posture, potential and time written into res.out_mu[i] (N,), res.out_value[i],
    res.out_time[i] (``res``: :class:`RunOutputs`). Past the move (i + 1 > n_move) the descent
    stops when the largest joint step is below ``settle`` [rad] or, with ``on_target``, when
    the hand's error in units of the tolerances (position [m] / ``tolerance``, angle to
    ``goal_rotation`` / orientation_tolerance when that is given (its [0, 0] finite)) is <= 1
    or has fallen by less than 1 over the last ``stall`` steps (res.errors holds the hold's
    errors, kept across calls).

    Fields evaluated in Python with a quiet rule (:meth:`cortical.fields.Field.quiet_gate`)
    add nothing while the rules ``gates`` (:class:`QuietGates`) hold. The run checks them
    before each step and stops where one fails; the caller then puts the fields' terms in the
    buffer's extra_grad and extra_h and calls again from that step with ``extra_at`` = the step
    and ``extra_value`` their value (other steps: -1; their extra terms are zeroed).

    Returns (next, status): status 0 when the descent of this target is over after ``next``
    steps; 1 when the walk at step ``next`` found fewer than k elements (nothing of that step
    is written: the caller puts the KD-tree's elements in ``active`` and ``d2`` and calls again
    from there with ``walk_first`` off); 2 when the quiet rule fails at step ``next`` (nothing
    of it is written). ``res.stats`` (3,) int64 += walked steps, new walks, elements the walks
    visited."""
    N = m.metric.shape[0]
    n = seg.targets.shape[0]
    mu, state, out, flags = v.mu, v.state, v.out, st.flags
    J6, H = v.J6, v.placement
    frame = v.config[5] != 0.0
    smooth = v.config[4] != 0.0
    goal, goal_rotation = seg.goal, seg.goal_rotation
    with_angle = math.isfinite(goal_rotation[0, 0])
    sensed_here = False  # J6, H hold the hand at mu (the last step's error check)
    clock = time0
    for i in range(first, n):
        added = 0.0
        if i == extra_at:
            added = extra_value
        else:
            if not _quiet(mu, gates):
                return i, 2
            for a in range(v.extra_grad.shape[0]):
                v.extra_grad[a] = 0.0
            for a in range(v.extra_h.shape[0]):
                v.extra_h[a] = 0.0
        if frame and not sensed_here:
            _sense(mu, chain, J6, H)
        walked = seg.walks and (i > first or walk_first)
        state[0] = 1.0 if walked else 0.0
        state[1] = float(seg.stamp + i)
        for a in range(3):
            v.target[a] = seg.targets[i, a]
        flags[0] = seg.has_rotation[i]
        if seg.has_rotation[i]:
            for a in range(9):
                v.rotation[a] = seg.rotations[i, a]
        flags[2] = seg.has_posture[i]
        if seg.has_posture[i]:
            for a in range(N):
                v.posture[a] = seg.postures[i, a]
        planner_step(m.metric, m.walk_scaled, m.order, m.rank, m.motor, m.affine, m.sensory,
                     m.first_order, m.gscale, m.variance, m.indptr, m.indices, m.k, m.ef,
                     m.mark, st.buf, st.layout, st.active, flags, st.static_e)
        if out[3] != 1.0:
            return i, 1
        if walked:
            res.stats[0] += 1
            if out[2] > 0:
                res.stats[1] += 1
                res.stats[2] += np.int64(out[2])
        state[3] = out[1]
        peak = 0.0
        for a in range(N):
            if smooth:
                v.previous[a] = v.out_applied[a]
            peak = max(peak, abs(v.out_applied[a]))
            mu[a] = v.out_mu[a]
            res.out_mu[i, a] = v.out_mu[a]
        if smooth:
            state[4] = 1.0
        clock += seg.dt
        res.out_time[i] = clock
        res.out_value[i] = out[0] + added
        sensed_here = False
        if i + 1 > seg.n_move:
            if peak < seg.settle:
                return i + 1, 0
            if seg.on_target:
                _sense(mu, chain, J6, H)
                sensed_here = True
                d2 = 0.0
                for a in range(3):
                    d2 += (H[a, 3] - goal[a]) ** 2
                err = math.sqrt(d2) / seg.tolerance
                if with_angle:
                    # the angle of R^T R_goal, as |log3| (atan2: accurate near 0 and pi)
                    tr = 0.0
                    for a in range(3):
                        tr += (H[0, a] * goal_rotation[0, a] + H[1, a] * goal_rotation[1, a]
                               + H[2, a] * goal_rotation[2, a])
                    # E = R^T G: E[b, c] = sum_a R[a, b] G[a, c]
                    e21 = e12 = e02 = e20 = e10 = e01 = 0.0
                    for a in range(3):
                        e21 += H[a, 2] * goal_rotation[a, 1]
                        e12 += H[a, 1] * goal_rotation[a, 2]
                        e02 += H[a, 0] * goal_rotation[a, 2]
                        e20 += H[a, 2] * goal_rotation[a, 0]
                        e10 += H[a, 1] * goal_rotation[a, 0]
                        e01 += H[a, 0] * goal_rotation[a, 1]
                    v0, v1, v2 = 0.5 * (e21 - e12), 0.5 * (e02 - e20), 0.5 * (e10 - e01)
                    angle = math.atan2(math.sqrt(v0 * v0 + v1 * v1 + v2 * v2), 0.5 * (tr - 1.0))
                    err = max(err, angle / seg.orientation_tolerance)
                e = i - seg.n_move
                res.errors[e] = err
                if err <= 1.0 or (e >= seg.stall and err > res.errors[e - seg.stall] - 1.0):
                    return i + 1, 0
    return n, 0


@njit(cache=True)
def planner_step_many(metric, walk_scaled, order, rank, motor, affine, sensory, first_order,
                      gscale, variance, indptr, indices, k, ef, mark, statics, static_index,
                      buf, layout, active, flags, rows):
    """:func:`planner_step` for many descents on one map, in lockstep: ``buf`` (B, F),
    ``active`` (B, k) and ``flags`` (B, 5) hold one descent per row (``layout`` the same for
    all), ``static_index`` (B,) picks the row of ``statics`` (G, M) of each, -1 for none; the
    descents of ``rows`` (int64) take their step, in place. The same arithmetic as one call of
    :func:`planner_step` per row."""
    empty = np.zeros(0)
    for b in rows:
        st = statics[static_index[b]] if static_index[b] >= 0 else empty
        planner_step(metric, walk_scaled, order, rank, motor, affine, sensory, first_order,
                     gscale, variance, indptr, indices, k, ef, mark, buf[b], layout, active[b],
                     flags[b], st)


@njit(cache=True)
def _warm_hit(z, bubble, k, active, d2):
    """The k nearest from the last walk's bubble, when provably the k nearest it holds.

    ``bubble`` (2 + N + ef (N + 1),): valid flag, radius R, the point z0 of the walk, then per
    kept element its index and weighted prototype. The walk kept the ef elements nearest to
    z0 it found, ascending; R is the distance of the BUBBLE_TRUST k-th. At z (|z - z0| =
    delta) the k nearest of them are the k nearest of the walk's view when their largest
    distance is at most R - delta. Fills active, d2 (ascending) and returns True then.

    Only the first BUBBLE_TRUST k kept elements are scanned: every later one is at least R
    from z0, so at least R - delta from z, never nearer than the k-th when the test passes
    (the triangle inequality), so the answer is the one of scanning them all."""
    if bubble[0] != 1.0:
        return False
    N = z.shape[0]
    R = bubble[1]
    delta = 0.0
    for n in range(N):
        t = z[n] - bubble[2 + n]
        delta += t * t
    delta = math.sqrt(delta)
    ef = (bubble.shape[0] - 2 - N) // (N + 1)
    bd = np.empty(k)
    bi = np.empty(k, np.int64)
    m = 0
    for e in range(min(ef, BUBBLE_TRUST * k)):
        base = 2 + N + e * (N + 1)
        item = int(bubble[base])
        if item < 0:
            break
        d = 0.0
        for n in range(N):
            t = bubble[base + 1 + n] - z[n]
            d += t * t
        if m == k and d >= bd[k - 1]:
            continue
        a = m if m < k else k - 1
        while a > 0 and bd[a - 1] > d:
            bd[a] = bd[a - 1]
            bi[a] = bi[a - 1]
            a -= 1
        bd[a] = d
        bi[a] = item
        if m < k:
            m += 1
    if m < k or math.sqrt(bd[k - 1]) + delta > R:
        return False
    for j in range(k):
        active[j] = bi[j]
        d2[j] = bd[j]
    return True


@njit(cache=True)
def _seeds(bubble, active, rank, N):
    """Walk positions to start a walk from: every element the last walk kept (its bubble,
    when valid: the ef nearest it found, a wider front than the k active), else the k active
    elements."""
    if bubble[0] == 1.0:
        ef = (bubble.shape[0] - 2 - N) // (N + 1)
        n = 0
        for e in range(ef):
            if bubble[2 + N + e * (N + 1)] < 0:
                break
            n += 1
        seeds = np.empty(n, np.int64)
        for e in range(n):
            seeds[e] = rank[np.int64(bubble[2 + N + e * (N + 1)])]
        return seeds
    seeds = np.empty(active.shape[0], np.int64)
    for j in range(active.shape[0]):
        seeds[j] = rank[active[j]]
    return seeds


@njit(cache=True)
def _keep_bubble(z, walk_scaled, order, w, dd, bubble, k):
    """Store a walk's kept elements (walk positions w, ascending squared distances dd) as the
    bubble of :func:`_warm_hit`. Its radius R is the distance of the BUBBLE_TRUST k-th kept
    element, not the last: a walk finds the elements near its point reliably and the far edge
    of what it kept less so, and a warm hit trusts every element within R to be in the
    bubble."""
    N = z.shape[0]
    ef = (bubble.shape[0] - 2 - N) // (N + 1)
    n_kept = w.shape[0]
    bubble[0] = 1.0
    bubble[1] = math.sqrt(dd[min(n_kept, BUBBLE_TRUST * k) - 1])
    for n in range(N):
        bubble[2 + n] = z[n]
    for e in range(ef):
        base = 2 + N + e * (N + 1)
        if e < n_kept:
            bubble[base] = order[w[e]]
            for n in range(N):
                bubble[base + 1 + n] = walk_scaled[w[e], n]
        else:
            bubble[base] = -1.0


@njit(cache=True)
def _step_one(mu, metric, walk_scaled, order, rank, motor, affine, sensory, first_order, gscale,
              variance, indptr, indices, walk, k, ef, mark, stamp, active, d2, bubble, sensed,
              beta_s, J_s, frame, J6, placement, paper, weights, target, rotation, start_rotation,
              lower_f, upper_f, margin, repulse, posture, static_e, flags, extra_grad, extra_h,
              gain_dt, max_step, lower, upper, smooth, previous, has_previous, damping, out_mu,
              out_applied, out_code, out_map, out):
    N = mu.shape[0]
    if sensed and frame:
        hand_into(J6, placement, beta_s, J_s)
    z = np.empty(N)
    for n in range(N):
        z[n] = mu[n] * metric[n]
    visited = 0
    if walk:
        visited, ok = local_activation(z, walk_scaled, order, rank, indptr, indices, k, ef,
                                       mark, stamp, active, d2, bubble)
        if not ok:
            out[0] = 0.0
            out[1] = damping
            out[2] = visited
            out[3] = 0.0
            return
    U, mbar = population_code(active, d2, motor, variance)
    beta, J = forward_jacobian(mu, active, U, mbar, motor, affine, sensory, first_order,
                               gscale)
    _write_code_map(U, mbar, beta, J, out_code, out_map)
    obs = beta_s if sensed else beta
    Jc = J_s if sensed else J
    center = mu if paper else mbar
    value, grad, H = field_terms(mu, active, U, center, motor, gscale, obs, J, Jc,
                                 sensed or first_order, weights, target, rotation,
                                 start_rotation, lower_f, upper_f, margin, repulse, posture,
                                 static_e, flags)
    for n in range(N):
        grad[n] += extra_grad[n]
        for m in range(N):
            H[n, m] += extra_h[n, m]
    new, applied, damping = descent_step(mu, grad, H, gain_dt, max_step, lower, upper,
                                         smooth, previous, has_previous, damping)
    for n in range(N):
        out_mu[n] = new[n]
        out_applied[n] = applied[n]
    out[0] = value
    out[1] = damping
    out[2] = visited
    out[3] = 1.0


@njit(cache=True)
def rotation_jacobian(W, R):
    """d vec(R) / d mu (9, N), row-major vec, from the world angular Jacobian W (3, N) and the
    rotation R (3, 3): dR/dmu_j = [w_j]x R."""
    out = np.empty((9, W.shape[1]))
    _rotation_rows(W, R, out)
    return out


@njit(cache=True)
def _rotation_rows(W, R, out):
    """:func:`rotation_jacobian` written into out (9, N)."""
    for j in range(W.shape[1]):
        w0, w1, w2 = W[0, j], W[1, j], W[2, j]
        for c in range(3):
            r0, r1, r2 = R[0, c], R[1, c], R[2, c]
            out[c, j] = w1 * r2 - w2 * r1
            out[3 + c, j] = w2 * r0 - w0 * r2
            out[6 + c, j] = w0 * r1 - w1 * r0


@njit(cache=True)
def hand_into(J6, H, beta, J):
    """The hand's observables beta = [x, vec(R)] ((3,) or (12,), by beta's size) and their
    Jacobian J (S, N), written in place, from its world-aligned frame Jacobian J6 (6, N)
    (linear; angular) and placement H (4, 4) (rotation R = H[:3, :3], position x = H[:3, 3]):
    dx/dmu = J6[:3], dR/dmu_j = [w_j]x R (rows of vec(R), row-major)."""
    N = J6.shape[1]
    for a in range(3):
        beta[a] = H[a, 3]
        for j in range(N):
            J[a, j] = J6[a, j]
    if beta.shape[0] == 12:
        for a in range(3):
            for c in range(3):
                beta[3 + 3 * a + c] = H[a, c]
        _rotation_rows(J6[3:], H[:3, :3], J[3:])


@njit(cache=True)
def hand_observables(J6, H, with_rotation):
    """:func:`hand_into` into new arrays: (beta (3,) or (12,), J (S, N))."""
    S = 12 if with_rotation else 3
    beta = np.empty(S)
    J = np.empty((S, J6.shape[1]))
    hand_into(J6, H, beta, J)
    return beta, J


# ---------------------------------------------------------------------------- sphere cover
@njit(cache=True, inline="always")
def _compose(Rp, tp, rotation, translation, R, t):
    """A placement (Rp (3, 3), tp (3,)) composed with a fixed one (rotation, translation)
    given in its frame, written into R (3, 3), t (3,): R = Rp rotation, t = tp + Rp
    translation."""
    for a in range(3):
        s = tp[a]
        for b in range(3):
            s += Rp[a, b] * translation[b]
            v = 0.0
            for c in range(3):
                v += Rp[a, c] * rotation[c, b]
            R[a, b] = v
        t[a] = s


@njit(cache=True)
def cover_centers(mu, parent, rotation, translation, prismatic, axis, column, neutral, joint,
                  local, R, t, out):
    """The forward kinematics of a chain of one-coordinate revolute and prismatic joints and
    the sphere cover's centres at one posture (:class:`cortical.clearance.SphereCover`),
    written in place.

    mu (N,) [rad]; per joint j of the model (J joints, 0 the universe): parent (J,) int, its
    placement in the parent's frame rotation (J, 3, 3) and translation (J, 3) [m], prismatic
    (J,) bool, unit axis (J, 3), column (J,) int (the coordinate in mu, or -1: the joint rests
    at neutral[j]); per sphere p: joint (P,) int and local (P, 3) [m] in that joint's frame.
    Writes the joint placements R (J, 3, 3), t (J, 3) [m] (oMi[j] = oMi[parent] *
    placement[j] * motion(q_j), Rodrigues' formula, as Pinocchio's forward kinematics) and
    the centres out (P, 3) [m]."""
    J = parent.shape[0]
    for a in range(3):
        for b in range(3):
            R[0, a, b] = 1.0 if a == b else 0.0
        t[0, a] = 0.0
    for j in range(1, J):
        p = parent[j]
        q = mu[column[j]] if column[j] >= 0 else neutral[j]
        # R[j] = R[p] rotation[j] first (the parent's placement composed with the joint's),
        # then times the joint's motion, row by row (no scratch matrix: an allocation per
        # posture costs as much as two joints)
        _compose(R[p], t[p], rotation[j], translation[j], R[j], t[j])
        x, y, z = axis[j, 0], axis[j, 1], axis[j, 2]
        if prismatic[j]:
            for a in range(3):
                t[j, a] += (R[j, a, 0] * x + R[j, a, 1] * y + R[j, a, 2] * z) * q
            continue
        c, s = math.cos(q), math.sin(q)
        k = 1.0 - c
        m00, m01, m02 = c + x * x * k, x * y * k - z * s, x * z * k + y * s
        m10, m11, m12 = y * x * k + z * s, c + y * y * k, y * z * k - x * s
        m20, m21, m22 = z * x * k - y * s, z * y * k + x * s, c + z * z * k
        for a in range(3):
            r0, r1, r2 = R[j, a, 0], R[j, a, 1], R[j, a, 2]
            R[j, a, 0] = r0 * m00 + r1 * m10 + r2 * m20
            R[j, a, 1] = r0 * m01 + r1 * m11 + r2 * m21
            R[j, a, 2] = r0 * m02 + r1 * m12 + r2 * m22
    for i in range(joint.shape[0]):
        j = joint[i]
        for a in range(3):
            out[i, a] = (t[j, a] + R[j, a, 0] * local[i, 0] + R[j, a, 1] * local[i, 1]
                         + R[j, a, 2] * local[i, 2])


@njit(cache=True)
def cover_centers_many(mu, parent, rotation, translation, prismatic, axis, column, neutral,
                       joint, local, R, t, out):
    """:func:`cover_centers` at K postures mu (K, N): R (K, J, 3, 3), t (K, J, 3), out
    (K, P, 3)."""
    for k in range(mu.shape[0]):
        cover_centers(mu[k], parent, rotation, translation, prismatic, axis, column, neutral,
                      joint, local, R[k], t[k], out[k])


@njit(cache=True)
def grouped_gaps(centers, radius, pairs, group, out):
    """Per posture and group, the smallest gap of the group's sphere pairs: centres (K, P, 3)
    [m], radii (P,), pairs (Q, 2) int, group (Q,) int (the column of out each pair counts
    for); writes out (K, C) [m] (+inf for a group without pairs)."""
    for k in range(centers.shape[0]):
        for g in range(out.shape[1]):
            out[k, g] = np.inf
        for q in range(pairs.shape[0]):
            a, b = pairs[q, 0], pairs[q, 1]
            dx = centers[k, a, 0] - centers[k, b, 0]
            dy = centers[k, a, 1] - centers[k, b, 1]
            dz = centers[k, a, 2] - centers[k, b, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz) - radius[a] - radius[b]
            if d < out[k, group[q]]:
                out[k, group[q]] = d


@njit(cache=True)
def chain_point_jacobian(R, t, parent, prismatic, axis, column, joint, point, J):
    """d p / d mu of a point rigidly attached to joint ``joint``'s frame, from the joint
    placements R (J, 3, 3), t (J, 3) [m] of :func:`cover_centers` and its chain arrays: per
    ancestor joint k with a motor column, the world axis z_k = R_k axis_k and z_k x (p - t_k)
    (revolute) or z_k (prismatic) added into J (3, N) [m/rad], which is zeroed first."""
    for a in range(3):
        for j in range(J.shape[1]):
            J[a, j] = 0.0
    k = joint
    while k > 0:
        col = column[k]
        if col >= 0:
            z0 = R[k, 0, 0] * axis[k, 0] + R[k, 0, 1] * axis[k, 1] + R[k, 0, 2] * axis[k, 2]
            z1 = R[k, 1, 0] * axis[k, 0] + R[k, 1, 1] * axis[k, 1] + R[k, 1, 2] * axis[k, 2]
            z2 = R[k, 2, 0] * axis[k, 0] + R[k, 2, 1] * axis[k, 1] + R[k, 2, 2] * axis[k, 2]
            if prismatic[k]:
                J[0, col] += z0
                J[1, col] += z1
                J[2, col] += z2
            else:
                r0, r1, r2 = point[0] - t[k, 0], point[1] - t[k, 1], point[2] - t[k, 2]
                J[0, col] += z1 * r2 - z2 * r1
                J[1, col] += z2 * r0 - z0 * r2
                J[2, col] += z0 * r1 - z1 * r0
        k = parent[k]


@njit(cache=True)
def cover_centers_jacobian(mu, parent, rotation, translation, prismatic, axis, column, neutral,
                           joint, local, R, t, out, jac):
    """:func:`cover_centers` at one posture mu (N,) [rad] and the centres' Jacobian
    jac (P, 3, N) [m/rad] (:func:`chain_point_jacobian` of each centre on its joint)."""
    cover_centers(mu, parent, rotation, translation, prismatic, axis, column, neutral, joint,
                  local, R, t, out)
    for p in range(joint.shape[0]):
        chain_point_jacobian(R, t, parent, prismatic, axis, column, joint[p], out[p], jac[p])


@njit(cache=True)
def chain_frame(mu, parent, rotation, translation, prismatic, axis, column, neutral, joint,
                frame_rotation, frame_translation, R, t, J6, H):
    """A frame's Jacobian and placement on the chain, as Pinocchio's
    ``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)`` and ``oMf`` give them: the chain's
    forward kinematics at mu (N,) [rad] (:func:`cover_centers`, into R (J, 3, 3), t (J, 3)),
    the frame attached to joint ``joint`` at (frame_rotation (3, 3), frame_translation (3,))
    in its frame; writes H (4, 4) (homogeneous placement [m]) and J6 (6, N): the linear rows
    of :func:`chain_point_jacobian` at the frame's origin [m/rad], the angular rows the world
    axes of its revolute ancestors."""
    cover_centers(mu, parent, rotation, translation, prismatic, axis, column, neutral,
                  np.zeros(0, np.int64), np.zeros((0, 3)), R, t, np.zeros((0, 3)))
    Rf = np.empty((3, 3))
    tf = np.empty(3)
    _compose(R[joint], t[joint], frame_rotation, frame_translation, Rf, tf)
    for a in range(3):
        for b in range(3):
            H[a, b] = Rf[a, b]
        H[a, 3] = tf[a]
        H[3, a] = 0.0
    H[3, 3] = 1.0
    chain_point_jacobian(R, t, parent, prismatic, axis, column, joint, tf, J6[:3])
    for a in range(3, 6):
        for j in range(J6.shape[1]):
            J6[a, j] = 0.0
    k = joint
    while k > 0:
        col = column[k]
        if col >= 0 and not prismatic[k]:
            for a in range(3):
                J6[3 + a, col] += (R[k, a, 0] * axis[k, 0] + R[k, a, 1] * axis[k, 1]
                                   + R[k, a, 2] * axis[k, 2])
        k = parent[k]


@njit(cache=True)
def log3(Rm, out):
    """The rotation vector of Rm (3, 3) (log3, Pinocchio's ``pin.log3``): out (3,) = theta a
    [rad], the angle theta in [0, pi] from atan2(|v|, (tr - 1) / 2), v the vee of the
    antisymmetric part (sin theta a), accurate at every angle: v theta / |v| below 2.5 rad,
    beyond it the axis from the symmetric part (R + R^T) / 2 - cos theta I = (1 - cos theta)
    a a^T (its largest column), signed along v."""
    v0 = 0.5 * (Rm[2, 1] - Rm[1, 2])
    v1 = 0.5 * (Rm[0, 2] - Rm[2, 0])
    v2 = 0.5 * (Rm[1, 0] - Rm[0, 1])
    s = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    c = 0.5 * (Rm[0, 0] + Rm[1, 1] + Rm[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if theta < 2.5:
        f = theta / s if s > 1e-300 else 1.0
        out[0], out[1], out[2] = f * v0, f * v1, f * v2
        return
    b = 0
    for a in range(1, 3):
        if Rm[a, a] > Rm[b, b]:
            b = a
    col = np.empty(3)
    for a in range(3):
        col[a] = 0.5 * (Rm[a, b] + Rm[b, a])
    col[b] -= c
    norm = math.sqrt(col[0] * col[0] + col[1] * col[1] + col[2] * col[2])
    sign = 1.0 if col[0] * v0 + col[1] * v1 + col[2] * v2 >= 0.0 else -1.0
    for a in range(3):
        out[a] = sign * theta * col[a] / norm


@njit(cache=True)
def dls_solve(q0, parent, rotation, translation, prismatic, axis, column, neutral, joint,
              frame_rotation, frame_translation, goal, goal_rotation, lower, upper, tolerance,
              rotation_tolerance, damping, iterations, max_step, out):
    """Damped least squares on the exact body (the chain), from q0 (N,) [rad] in the joint box
    [lower, upper]: :func:`cortical.inverse.refine`'s attempt, compiled.

    The hand frame (on joint ``joint`` at (frame_rotation, frame_translation),
    :func:`chain_frame`) is driven to ``goal`` (3,) [m], and to ``goal_rotation`` (3, 3) when
    its [0, 0] is finite: e = (goal - x, log3(R_goal R^T)), and per iteration
    dq = J^T (J J^T + (damping^2 + |e|^2 / 2) I)^-1 e (the position rows of J alone without a
    rotation), capped at ``max_step`` [rad] in its largest joint, q clipped to the box.
    Stops when the position error is below ``tolerance`` [m] and the rotation error below
    ``rotation_tolerance`` [rad]. Writes into out (N,) the converged posture, else the best
    one seen (least position error + 0.1 rotation error); returns (iterations, converged,
    that score)."""
    N = q0.shape[0]
    J = parent.shape[0]
    with_rot = math.isfinite(goal_rotation[0, 0])
    m = 6 if with_rot else 3
    R = np.empty((J, 3, 3))
    t = np.empty((J, 3))
    J6 = np.zeros((6, N))
    H = np.zeros((4, 4))
    E = np.empty((3, 3))
    w = np.empty(3)
    e = np.zeros(m)
    A = np.empty((m, m))
    q = np.empty(N)
    best = np.empty(N)
    for n in range(N):
        q[n] = min(max(q0[n], lower[n]), upper[n])
        best[n] = q[n]
    best_score = np.inf
    for it in range(iterations):
        chain_frame(q, parent, rotation, translation, prismatic, axis, column, neutral, joint,
                    frame_rotation, frame_translation, R, t, J6, H)
        pos2 = 0.0
        for a in range(3):
            e[a] = goal[a] - H[a, 3]
            pos2 += e[a] * e[a]
        rot2 = 0.0
        if with_rot:
            for a in range(3):  # E = R_goal R^T
                for b in range(3):
                    E[a, b] = (goal_rotation[a, 0] * H[b, 0] + goal_rotation[a, 1] * H[b, 1]
                               + goal_rotation[a, 2] * H[b, 2])
            log3(E, w)
            for a in range(3):
                e[3 + a] = w[a]
                rot2 += w[a] * w[a]
        pos_err = math.sqrt(pos2)
        rot_err = math.sqrt(rot2)
        score = pos_err + 0.1 * rot_err
        if score < best_score:
            best_score = score
            for n in range(N):
                best[n] = q[n]
        if pos_err < tolerance and rot_err < rotation_tolerance:
            for n in range(N):
                out[n] = q[n]
            return it, True, score
        lam = damping * damping + 0.5 * (pos2 + rot2)
        for a in range(m):
            for b in range(m):
                acc = 0.0
                for n in range(N):
                    acc += J6[a, n] * J6[b, n]
                A[a, b] = acc + (lam if a == b else 0.0)
        x = _solve(A, e)
        peak = 0.0
        dq = np.empty(N)
        for n in range(N):
            acc = 0.0
            for a in range(m):
                acc += J6[a, n] * x[a]
            dq[n] = acc
            peak = max(peak, abs(acc))
        f = max_step / peak if peak > max_step else 1.0
        for n in range(N):
            q[n] = min(max(q[n] + f * dq[n], lower[n]), upper[n])
    for n in range(N):
        out[n] = best[n]
    return iterations, False, best_score


@njit(cache=True)
def place_in_chain(R, t, joints, rotation, translation, objects, Ro, to):
    """Placements of the objects ``objects`` (n,) int, each rigidly attached to joint
    joints[g] at (rotation[g] (3, 3), translation[g] (3,)) in its frame, from the joint
    placements R (J, 3, 3), t (J, 3) [m]: written into Ro[g] (3, 3) and to[g] (3,) [m]."""
    for i in range(objects.shape[0]):
        g = objects[i]
        _compose(R[joints[g]], t[joints[g]], rotation[g], translation[g], Ro[g], to[g])


@njit(cache=True, inline="always")
def primitive_distance(kind, shape, rotation, position, o, x0, x1, x2):
    """Exact signed distance [m] from the point (x0, x1, x2) (base frame) [m] to primitive
    obstacle o of the arrays of :func:`primitive_distances`: kind 0 box, 1 sphere, 2 cylinder,
    3 capsule; shape (O, 3) the box's half sizes or (radius, half length, 0) [m], rotation
    (O, 3, 3) (obstacle frame -> base), position (O, 3). Inlined (whole arrays and an index:
    slicing the rows at every call costs ten times the arithmetic)."""
    d0 = x0 - position[o, 0]
    d1 = x1 - position[o, 1]
    d2 = x2 - position[o, 2]
    x = d0 * rotation[o, 0, 0] + d1 * rotation[o, 1, 0] + d2 * rotation[o, 2, 0]
    y = d0 * rotation[o, 0, 1] + d1 * rotation[o, 1, 1] + d2 * rotation[o, 2, 1]
    z = d0 * rotation[o, 0, 2] + d1 * rotation[o, 1, 2] + d2 * rotation[o, 2, 2]
    if kind == 0:
        qx, qy, qz = abs(x) - shape[o, 0], abs(y) - shape[o, 1], abs(z) - shape[o, 2]
        ax, ay, az = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return math.sqrt(ax * ax + ay * ay + az * az) + min(max(qx, max(qy, qz)), 0.0)
    if kind == 1:
        return math.sqrt(x * x + y * y + z * z) - shape[o, 0]
    if kind == 2:
        a = math.sqrt(x * x + y * y) - shape[o, 0]
        b = abs(z) - shape[o, 1]
        a0, b0 = max(a, 0.0), max(b, 0.0)
        return math.sqrt(a0 * a0 + b0 * b0) + min(max(a, b), 0.0)
    h = shape[o, 1]
    w = z - min(max(z, -h), h)
    return math.sqrt(x * x + y * y + w * w) - shape[o, 0]


@njit(cache=True)
def primitive_distances(centers, radius, kinds, shape, rotation, position, out):
    """Signed distance from each sphere's surface to each primitive obstacle:
    centres (K, P, 3) [m], radii (P,); per obstacle o: kinds[o] 0 box, 1 sphere, 2 cylinder,
    3 capsule (-1: not written), shape[o] (3,) the box's half sizes or (radius, half length,
    0) [m], its rotation (3, 3) (obstacle frame -> base) and position (3,). Writes out
    (K, P, O) [m] for the primitives: the exact point distances of
    :func:`cortical.clearance.obstacle_distance` at the centres (:func:`primitive_distance`)
    minus the radii."""
    for o in range(kinds.shape[0]):
        kind = kinds[o]
        if kind < 0:
            continue
        for k in range(centers.shape[0]):
            for p in range(centers.shape[1]):
                d = primitive_distance(kind, shape, rotation, position, o,
                                       centers[k, p, 0], centers[k, p, 1], centers[k, p, 2])
                out[k, p, o] = d - radius[p]


@njit(cache=True)
def thin_samples(link, steps, max_link, max_joint, keep):
    """The greedy thinning of :func:`cortical.check.thin`: link (T-1, G) [m] and steps
    (T-1, N) [rad] the motion bounds of each step; writes the kept sample indices into keep
    (T,) int and returns how many (0 and T - 1 included)."""
    G, N = link.shape[1], steps.shape[1]
    acc_link = np.zeros(G)
    acc_joint = np.zeros(N)
    keep[0] = 0
    n = 1
    for k in range(link.shape[0]):
        worst_link = 0.0
        for g in range(G):
            acc_link[g] += link[k, g]
            worst_link = max(worst_link, acc_link[g])
        worst_joint = 0.0
        for j in range(N):
            acc_joint[j] += steps[k, j]
            worst_joint = max(worst_joint, acc_joint[j])
        if worst_link > max_link or worst_joint > max_joint:
            if keep[n - 1] != k:
                keep[n] = k  # the sample before this step
                n += 1
            for g in range(G):
                acc_link[g] = link[k, g]
            for j in range(N):
                acc_joint[j] = steps[k, j]
    if keep[n - 1] != link.shape[0]:
        keep[n] = link.shape[0]
        n += 1
    return n


@njit(cache=True)
def pair_gaps(centers, radius, pairs, out):
    """Gaps |c_a - c_b| - r_a - r_b [m] of the sphere pairs (Q, 2) int, centres (P, 3) [m] and
    radii (P,) [m], written into out (Q,)."""
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        dx = centers[a, 0] - centers[b, 0]
        dy = centers[a, 1] - centers[b, 1]
        dz = centers[a, 2] - centers[b, 2]
        out[k] = math.sqrt(dx * dx + dy * dy + dz * dz) - radius[a] - radius[b]


def entry(kernel, args: tuple):
    """``kernel``'s compiled form for the types of ``args``, to call without numba's per-call
    type dispatch (which costs about 0.1 us per argument: a third of a 40-argument step).

    Only for calls with arguments of exactly these types (dtype, dimensions, layout), such as
    the same buffers at every step. Loads the compiled form from the cache (or compiles it)
    on first use for these types; without numba's dispatcher (``NUMBA_DISABLE_JIT``) returns
    ``kernel`` itself."""
    key = (kernel, *(_kind(a) for a in args))
    found = _ENTRIES.get(key)
    if found is None:
        try:
            found = kernel.compile(tuple(kernel.typeof_pyval(a) for a in args))
        except AttributeError:
            found = kernel
        _ENTRIES[key] = found
    return found


_ENTRIES: dict = {}


def _kind(a):
    """What numba's type of an argument depends on, cheaply (numba's own typeof takes ~10 us
    per argument from Python)."""
    if isinstance(a, np.ndarray):
        f = a.flags
        return (a.dtype.str, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned)
    return type(a)
