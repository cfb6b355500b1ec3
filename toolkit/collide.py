"""The compiled collision core: clear / blocked for postures and motions in a few microseconds.

A :class:`CollisionCore` is built once per robot cover (:class:`cortical.clearance.SphereCover`)
and scene (:class:`cortical.scene.Scene`). Its numba kernels place the cover's spheres with the
cover's compiled chain (:func:`cortical.kernels.cover_centers`) and measure, per posture:

* **scene**: the signed distance of every sphere of a moving object to every obstacle minus
  the sphere's radius -- for the primitives (box, sphere, cylinder, capsule) the exact point
  distances of :func:`cortical.kernels.primitive_distance`, the numbers of
  :func:`cortical.clearance.sphere_distances` to the last bit; the spheres on the universe
  joint (the static base, :attr:`cortical.geometry.RobotGeometry.static`) are left out, as
  ``cover.scene_radius`` leaves them out. Mesh obstacles are measured on their triangles (the
  exact point-triangle distance, grouped in leaves of a two-level ball tree); a convex mesh
  (``convex: true``, a solid for python-fcl) is also signed inside, by the largest of its face
  plane distances. A sphere's value is thus a lower bound of the distance of what it covers.
* **self**: the gaps |c_a - c_b| - r_a - r_b of ``cover.self_pairs``
  (:func:`cortical.clearance.self_clearance`).

Pruning keeps it cheap without changing a verdict: each collision object's spheres have a
bounding ball (C, R) (``cover.object_balls``) and each obstacle a bounding ball (C_o, R_o); a
signed distance function is 1-Lipschitz and an obstacle's is at least that of its ball, so
|C - C_o| - R - R_o bounds every sphere value of the pair from below, and a pair whose bound
is at least the clearance asked (+ 1e-9 m) is skipped. A posture stops at its first sphere
below the clearance.

Guarantees: the cover encloses the links (:mod:`cortical.clearance`), so a posture the spheres
call clear is clear for python-fcl (a proof, up to the 1e-9 m of the radii's padding). Where
the spheres cannot clear a posture, :class:`Checker` (and ``exact=True``) lets python-fcl
decide: the scene pairs whose sphere bound is below the clearance (+ 1e-6 m), each object
placed from the compiled chain, blocked when a distance is below the clearance - 1e-9 m; and
:func:`cortical.check.self_touching` where the self spheres overlap -- the decisions of the
navigation's checker (``navigation._Checker``), so the answers are the same.

Motions (:meth:`CollisionCore.motion`): the straight joint motion a -> b at the dense postures
of ``navigation.segment_postures`` (no joint moving more than ``step``), visited coarse to fine
(the ends, the middle, the quarters, ...: breadth-first bisection), stopping at the first
posture found blocked.

Shapes: K postures, N joints, P spheres, G collision objects, O obstacles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from . import kernels
from .check import self_touching
from .clearance import SphereCover
from .errors import RobotError
from .geometry import pair_distance
from .scene import Scene, load_mesh

__all__ = ["CLEAR", "SCENE", "SELF", "Checker", "Clearances", "CollisionCore", "Decision",
           "Motion", "coarse_to_fine", "motion_fractions"]

CLEAR, SCENE, SELF = 0, 1, 2
"""Sphere verdicts of a posture: clear; some sphere below the clearance from the scene (the
self pairs not looked at); clear of the scene but some self pair of spheres overlapping."""

_PAD = 1e-9   # [m] a pruning bound must pass the threshold by this much (rounding)
_TIE = 1e-9   # [m] python-fcl: a clearance this close to the one asked counts as that one
_NEAR = 1e-6  # [m] python-fcl measures the scene pairs whose sphere bound is below need + this
_KINDS = {"box": 0, "sphere": 1, "cylinder": 2, "capsule": 3}
_MESH, _CONVEX = 4, 5
_LEAF = 16    # triangles per leaf of a mesh's ball tree


# ============================================================================ arrays
class _Chain(NamedTuple):
    """The chain arrays of :func:`cortical.kernels.cover_centers` (``geometry.chain``)."""

    parent: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    prismatic: np.ndarray
    axis: np.ndarray
    column: np.ndarray
    neutral: np.ndarray


class _Body(NamedTuple):
    """The cover, its spheres sorted by collision object.

    joint, local, radius: (P,) joint id, (P, 3) centre in its frame [m], radius [m];
    first: (G + 1,) start of each object's spheres; moving: (G,) bool, not on the universe
    joint; ball_joint, ball_local, ball_radius: (G,), (G, 3), (G,) the object's bounding ball
    of its spheres [m]; pair_a, pair_b: (Q,) the self pairs (sphere indices), grouped by object
    pair; pair_first: (U + 1,) start of each object pair's sphere pairs; pair_obj: (U, 2).
    """

    joint: np.ndarray
    local: np.ndarray
    radius: np.ndarray
    first: np.ndarray
    moving: np.ndarray
    ball_joint: np.ndarray
    ball_local: np.ndarray
    ball_radius: np.ndarray
    pair_a: np.ndarray
    pair_b: np.ndarray
    pair_first: np.ndarray
    pair_obj: np.ndarray


class _Obstacles(NamedTuple):
    """The scene, per obstacle o: kind (O,) 0-3 the primitives of ``_KINDS``, 4 a triangle
    mesh, 5 a convex mesh; shape (O, 3) half sizes or (radius, half length, 0) [m]; rotation
    (O, 3, 3), position (O, 3); center, bound: (O, 3), (O,) a ball containing it [m]
    (center_t: (3, O) the centres by coordinate).
    Meshes: leaf_first (O + 1,) their leaves; leaf (L, 4) a leaf's ball (centre, radius);
    tri_first (L + 1,) its triangles in tri (T, 3, 3) [m] (base frame); plane_first (O + 1,)
    a convex mesh's face planes (n, n.x) in plane (F, 4)."""

    kind: np.ndarray
    shape: np.ndarray
    rotation: np.ndarray
    position: np.ndarray
    center: np.ndarray
    center_t: np.ndarray
    bound: np.ndarray
    leaf_first: np.ndarray
    leaf: np.ndarray
    tri_first: np.ndarray
    tri: np.ndarray
    plane_first: np.ndarray
    plane: np.ndarray


def _body(cover: SphereCover) -> _Body:
    """The cover's arrays for the kernels (spheres sorted by object, stable)."""
    G = len(cover.geometry.objects)
    order = np.argsort(cover.obj, kind="stable")
    where = np.empty(len(order), np.int64)
    where[order] = np.arange(len(order))
    obj = cover.obj[order]
    first = np.searchsorted(obj, np.arange(G + 1)).astype(np.int64)
    ball_local, ball_radius = cover.object_balls()
    pairs = where[np.asarray(cover.self_pairs, np.int64).reshape(-1, 2)]
    pobj = obj[pairs] if len(pairs) else np.zeros((0, 2), np.int64)
    key = pobj[:, 0] * G + pobj[:, 1]
    porder = np.argsort(key, kind="stable")
    pairs, key = pairs[porder], key[porder]
    starts = np.flatnonzero(np.r_[True, np.diff(key) != 0]) if len(key) else np.zeros(0, int)
    return _Body(
        joint=np.ascontiguousarray(cover.joint[order], np.int64),
        local=np.ascontiguousarray(cover.local[order], float),
        radius=np.ascontiguousarray(cover.radius[order], float),
        first=first,
        moving=np.asarray(cover.geometry.joints, np.int64) != 0,
        ball_joint=np.ascontiguousarray(cover.geometry.joints, np.int64),
        ball_local=np.ascontiguousarray(ball_local, float),
        ball_radius=np.ascontiguousarray(ball_radius, float),
        pair_a=np.ascontiguousarray(pairs[:, 0], np.int64),
        pair_b=np.ascontiguousarray(pairs[:, 1], np.int64),
        pair_first=np.r_[starts, len(key)].astype(np.int64),
        pair_obj=np.ascontiguousarray(pobj[porder][starts], np.int64).reshape(-1, 2))


def _leaves(tri: np.ndarray, leaf: int) -> list[np.ndarray]:
    """Triangle index sets of at most ``leaf`` triangles, by median splits of the centroids
    along their widest axis."""
    out, todo = [], [np.arange(len(tri))]
    cent = tri.mean(axis=1)
    while todo:
        idx = todo.pop()
        if len(idx) <= leaf:
            out.append(idx)
            continue
        c = cent[idx]
        a = int(np.argmax(np.ptp(c, axis=0)))
        s = idx[np.argsort(c[:, a], kind="stable")]
        todo += [s[: len(s) // 2], s[len(s) // 2:]]
    return out


def _enclosing(points: np.ndarray) -> tuple[np.ndarray, float]:
    """A ball containing points (n, 3) [m]: their box centre, the largest distance (+ 1e-9)."""
    c = 0.5 * (points.min(0) + points.max(0))
    return c, float(np.max(np.linalg.norm(points - c, axis=1))) + _PAD


def _obstacles(scene: Scene, leaf: int = _LEAF) -> _Obstacles:
    """The scene's arrays for the kernels; meshes read again (trimesh) for their triangles."""
    O = len(scene)
    kind = np.zeros(O, np.int64)
    shape = np.zeros((O, 3))
    center = np.zeros((O, 3))
    bound = np.zeros(O)
    leaf_first, tri_first, plane_first = [0], [0], [0]
    leaves, tris, planes = [], [], []
    for o, ob in enumerate(scene.obstacles):
        center[o] = ob.position
        if ob.type != "mesh":
            kind[o] = _KINDS[ob.type]
            if ob.type == "box":
                shape[o] = 0.5 * np.asarray(ob.size, float)
                bound[o] = float(np.linalg.norm(shape[o]))
            else:
                h = 0.5 * ob.length if ob.length is not None else 0.0
                shape[o] = (ob.radius, h, 0.0)
                bound[o] = (ob.radius + h if ob.type == "capsule" else
                            math.hypot(ob.radius, h))
            bound[o] += _PAD
        else:
            mesh = load_mesh(ob.file, ob.scale)
            if ob.convex:
                mesh = mesh.convex_hull
                kind[o] = _CONVEX
                n = np.asarray(mesh.face_normals, float) @ ob.rotation.T
                v0 = np.asarray(mesh.vertices, float)[mesh.faces[:, 0]] @ ob.rotation.T
                v0 += ob.position
                planes.append(np.c_[n, np.einsum("fa,fa->f", n, v0)])
            else:
                kind[o] = _MESH
            v = np.asarray(mesh.vertices, float) @ ob.rotation.T + ob.position
            tri = v[np.asarray(mesh.faces)]                                    # (F, 3, 3)
            center[o], bound[o] = _enclosing(v)
            for idx in _leaves(tri, leaf):
                c, r = _enclosing(tri[idx].reshape(-1, 3))
                leaves.append(np.r_[c, r])
                tris.append(tri[idx])
                tri_first.append(tri_first[-1] + len(idx))
        leaf_first.append(len(leaves))
        plane_first.append(sum(len(p) for p in planes))
    return _Obstacles(
        kind=kind, shape=shape,
        rotation=np.ascontiguousarray([ob.rotation for ob in scene.obstacles],
                                      float).reshape(O, 3, 3),
        position=np.ascontiguousarray([ob.position for ob in scene.obstacles],
                                      float).reshape(O, 3),
        center=center, center_t=np.ascontiguousarray(center.T), bound=bound,
        leaf_first=np.array(leaf_first, np.int64),
        leaf=np.array(leaves, float).reshape(-1, 4),
        tri_first=np.array(tri_first, np.int64),
        tri=np.ascontiguousarray(np.vstack(tris) if tris else np.zeros((0, 3, 3))),
        plane_first=np.array(plane_first, np.int64),
        plane=np.ascontiguousarray(np.vstack(planes) if planes else np.zeros((0, 4))))


# ============================================================================ kernels
@njit(cache=True, inline="always")
def _place(mu, chain, body, R, t, c, oc):
    """Sphere centres c (P, 3) and object ball centres oc (G, 3) [m] at posture mu (N,), the
    joint placements into R (J, 3, 3), t (J, 3)."""
    kernels.cover_centers(mu, chain.parent, chain.rotation, chain.translation,
                          chain.prismatic, chain.axis, chain.column, chain.neutral,
                          body.joint, body.local, R, t, c)
    for g in range(oc.shape[0]):
        j = body.ball_joint[g]
        x = body.ball_local[g]
        for a in range(3):
            oc[g, a] = t[j, a] + R[j, a, 0] * x[0] + R[j, a, 1] * x[1] + R[j, a, 2] * x[2]


@njit(cache=True, error_model="numpy")
def _segment_distance(ax, ay, az, bx, by, bz, px, py, pz):
    """Distance [m] from p to the segment ab."""
    ux, uy, uz = bx - ax, by - ay, bz - az
    wx, wy, wz = px - ax, py - ay, pz - az
    uu = ux * ux + uy * uy + uz * uz
    s = 0.0
    if uu > 0.0:
        s = min(max((wx * ux + wy * uy + wz * uz) / uu, 0.0), 1.0)
    dx, dy, dz = wx - s * ux, wy - s * uy, wz - s * uz
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
def _dots(abx, aby, abz, acx, acy, acz, wx, wy, wz):
    """(ab.w, ac.w, |w|^2) of 3-vectors given by components."""
    return (abx * wx + aby * wy + abz * wz, acx * wx + acy * wy + acz * wz,
            wx * wx + wy * wy + wz * wz)


@njit(cache=True, error_model="numpy")
def _triangle_distance(tri, i, px, py, pz):
    """Distance [m] from p to the triangle tri[i] (3, 3) (its vertices, rows): the closest point by
    its Voronoi regions (Ericson, Real-Time Collision Detection 5.1.5); degenerate triangles
    by their edges."""
    ax, ay, az = tri[i, 0, 0], tri[i, 0, 1], tri[i, 0, 2]
    bx, by, bz = tri[i, 1, 0], tri[i, 1, 1], tri[i, 1, 2]
    cx, cy, cz = tri[i, 2, 0], tri[i, 2, 1], tri[i, 2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    nx, ny, nz = aby * acz - abz * acy, abz * acx - abx * acz, abx * acy - aby * acx
    scale = (abx * abx + aby * aby + abz * abz) * (acx * acx + acy * acy + acz * acz)
    if nx * nx + ny * ny + nz * nz <= 1e-24 * scale or scale == 0.0:
        return min(_segment_distance(ax, ay, az, bx, by, bz, px, py, pz),
                   _segment_distance(bx, by, bz, cx, cy, cz, px, py, pz),
                   _segment_distance(cx, cy, cz, ax, ay, az, px, py, pz))
    d1, d2, a2 = _dots(abx, aby, abz, acx, acy, acz, px - ax, py - ay, pz - az)
    if d1 <= 0.0 and d2 <= 0.0:
        return math.sqrt(a2)
    d3, d4, b2 = _dots(abx, aby, abz, acx, acy, acz, px - bx, py - by, pz - bz)
    if d3 >= 0.0 and d4 <= d3:
        return math.sqrt(b2)
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return _segment_distance(ax, ay, az, bx, by, bz, px, py, pz)
    d5, d6, c2 = _dots(abx, aby, abz, acx, acy, acz, px - cx, py - cy, pz - cz)
    if d6 >= 0.0 and d5 <= d6:
        return math.sqrt(c2)
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return _segment_distance(ax, ay, az, cx, cy, cz, px, py, pz)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        return _segment_distance(bx, by, bz, cx, cy, cz, px, py, pz)
    # inside the face region: the distance to the plane
    return (abs(nx * (px - ax) + ny * (py - ay) + nz * (pz - az))
            / math.sqrt(nx * nx + ny * ny + nz * nz))


@njit(cache=True, error_model="numpy")
def _mesh_distance(convex, planes, p0, p1, leaf, l0, l1, tri_first, tri, x, y, z, cap):
    """Distance [m] from the point (x, y, z) to a mesh obstacle (a convex one signed: its
    largest face-plane distance inside) when it is below ``cap``; else some value >= cap.
    planes[p0:p1] (4,) its face planes (n, n.x), leaf[l0:l1] (4,) its leaves' balls, their
    triangles tri[tri_first[l]:tri_first[l + 1]] (the arrays of :class:`_Obstacles`, passed
    whole with indices: a call with the named tuple, or with slices, costs ten times the
    arithmetic of the primitives around it)."""
    if convex:
        pm = -np.inf
        for f in range(p0, p1):
            v = planes[f, 0] * x + planes[f, 1] * y + planes[f, 2] * z - planes[f, 3]
            if v > pm:
                pm = v
        if pm <= 0.0 or pm >= cap:
            return pm
    best = np.inf
    for lf in range(l0, l1):
        dx, dy, dz = x - leaf[lf, 0], y - leaf[lf, 1], z - leaf[lf, 2]
        if math.sqrt(dx * dx + dy * dy + dz * dz) - leaf[lf, 3] >= min(best, cap):
            continue
        for i in range(tri_first[lf], tri_first[lf + 1]):
            d = _triangle_distance(tri, i, x, y, z)
            if d < best:
                best = d
    return best


@njit(cache=True, error_model="numpy")
def _mesh_pair(c, oc, first, radius, ball_radius, kind, center, bound, plane, plane_first,
               leaf, leaf_first, tri_first, tri, g, o, cap):
    """Least sphere value of object g against mesh obstacle o when below ``cap`` (else some
    value >= cap) [m], from the arrays of :class:`_Body` and :class:`_Obstacles` (arrays, not
    the named tuples: with the triangle code or the tuples in the primitives' loop, that loop
    runs 15 times slower)."""
    dx, dy, dz = oc[g, 0] - center[o, 0], oc[g, 1] - center[o, 1], oc[g, 2] - center[o, 2]
    lb = math.sqrt(dx * dx + dy * dy + dz * dz) - bound[o] - ball_radius[g]
    if lb >= cap:
        return lb
    best = np.inf
    for p in range(first[g], first[g + 1]):
        r = radius[p]
        d = _mesh_distance(kind[o] == 5, plane, plane_first[o], plane_first[o + 1], leaf,
                           leaf_first[o], leaf_first[o + 1], tri_first, tri,
                           c[p, 0], c[p, 1], c[p, 2], min(best + _PAD, cap) + r) - r
        if d < best:
            best = d
    return best


@njit(cache=True)
def _mesh_least(c, oc, first, radius, moving, ball_radius, kind, center, bound, plane,
                plane_first, leaf, leaf_first, tri_first, tri, cap, floor):
    """:func:`_scene_least` over the mesh obstacles (:func:`_mesh_pair`)."""
    best = np.inf
    for g in range(moving.shape[0]):
        if not moving[g]:
            continue
        for o in range(kind.shape[0]):
            if kind[o] < 4:
                continue
            d = _mesh_pair(c, oc, first, radius, ball_radius, kind, center, bound, plane,
                           plane_first, leaf, leaf_first, tri_first, tri, g, o,
                           min(cap, best + _PAD))
            if d < best:
                best = d
                if best < floor:
                    return best
    return best


@njit(cache=True, inline="always")
def _pair_least(c, oc, body, obs, g, o, cap):
    """Least sphere value of object g against primitive obstacle o when below ``cap`` (else
    some value >= cap) [m]: the bounding balls first, then each sphere."""
    dx = oc[g, 0] - obs.center[o, 0]
    dy = oc[g, 1] - obs.center[o, 1]
    dz = oc[g, 2] - obs.center[o, 2]
    reach = cap + obs.bound[o] + body.ball_radius[g]
    if reach <= 0.0 or dx * dx + dy * dy + dz * dz >= reach * reach:
        return cap
    kind = obs.kind[o]
    best = np.inf
    for p in range(body.first[g], body.first[g + 1]):
        d = kernels.primitive_distance(kind, obs.shape, obs.rotation, obs.position, o,
                                       c[p, 0], c[p, 1], c[p, 2]) - body.radius[p]
        if d < best:
            best = d
    return best


@njit(cache=True, inline="always")
def _scene_least(c, oc, near, body, obs, cap, floor):
    """Least sphere clearance from the scene [m] of the placed spheres when below ``cap``
    (else some value >= cap); returns as soon as a value below ``floor`` is found. Per object,
    a branch-free pass over the obstacles' bounding balls at ``cap`` (into ``near`` (O,) bool;
    the compiler vectorizes it) picks the pairs to look at."""
    best = np.inf
    ox, oy, oz = obs.center_t[0], obs.center_t[1], obs.center_t[2]
    for g in range(body.moving.shape[0]):
        if not body.moving[g]:
            continue
        x, y, z, rg = oc[g, 0], oc[g, 1], oc[g, 2], cap + body.ball_radius[g]
        for o in range(near.shape[0]):
            dx, dy, dz = ox[o] - x, oy[o] - y, oz[o] - z
            rr = obs.bound[o] + rg
            near[o] = (rr > 0.0) & (dx * dx + dy * dy + dz * dz < rr * rr)
        for o in range(obs.kind.shape[0]):
            if obs.kind[o] >= 4 or not near[o]:
                continue
            d = _pair_least(c, oc, body, obs, g, o, min(cap, best + _PAD))
            if d < best:
                best = d
                if best < floor:
                    return best
    if obs.leaf.shape[0] > 0:
        d = _mesh_least(c, oc, body.first, body.radius, body.moving, body.ball_radius,
                        obs.kind, obs.center, obs.bound, obs.plane, obs.plane_first, obs.leaf,
                        obs.leaf_first, obs.tri_first, obs.tri, min(cap, best + _PAD), floor)
        if d < best:
            best = d
    return best


@njit(cache=True, inline="always")
def _self_least(c, oc, body, cap, floor):
    """Least gap of the self pairs [m] of the placed spheres when below ``cap`` (else some value
    >= cap); returns as soon as a gap <= ``floor`` is found."""
    best = np.inf
    for u in range(body.pair_obj.shape[0]):
        g, h = body.pair_obj[u, 0], body.pair_obj[u, 1]
        dx, dy, dz = oc[g, 0] - oc[h, 0], oc[g, 1] - oc[h, 1], oc[g, 2] - oc[h, 2]
        reach = min(cap, best + _PAD) + body.ball_radius[g] + body.ball_radius[h]
        if reach <= 0.0 or dx * dx + dy * dy + dz * dz >= reach * reach:
            continue
        for q in range(body.pair_first[u], body.pair_first[u + 1]):
            a, b = body.pair_a[q], body.pair_b[q]
            dx = c[a, 0] - c[b, 0]
            dy = c[a, 1] - c[b, 1]
            dz = c[a, 2] - c[b, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz) - body.radius[a] - body.radius[b]
            if d < best:
                best = d
                if best <= floor:
                    return best
    return best


@njit(cache=True, inline="always")
def _verdict(mu, chain, body, obs, need, R, t, c, oc, near):
    """CLEAR, SCENE or SELF (module constants) of posture mu (N,) at clearance ``need`` [m]."""
    _place(mu, chain, body, R, t, c, oc)
    if obs.kind.shape[0] > 0 and _scene_least(c, oc, near, body, obs, need + _PAD, need) < need:
        return 1
    if body.pair_obj.shape[0] > 0 and _self_least(c, oc, body, _PAD, 0.0) <= 0.0:
        return 2
    return 0


@njit(cache=True)
def _verdicts(mu, chain, body, obs, need, R, t, c, oc, near, out):
    """:func:`_verdict` of postures mu (K, N) into out (K,) int64."""
    for k in range(mu.shape[0]):
        out[k] = _verdict(mu[k], chain, body, obs, need, R, t, c, oc, near)


@njit(cache=True)
def _least(mu, chain, body, obs, R, t, c, oc, near, out):
    """Least sphere clearance from the scene and least self gap [m] of postures mu (K, N) into
    out (K, 2) (+inf without obstacles / self pairs)."""
    for k in range(mu.shape[0]):
        _place(mu[k], chain, body, R, t, c, oc)
        out[k, 0] = _scene_least(c, oc, near, body, obs, np.inf, -np.inf)
        out[k, 1] = _self_least(c, oc, body, np.inf, -np.inf)


@njit(cache=True)
def _self_gap(mu, chain, body, R, t, c, oc):
    """Whether the self spheres at posture mu (N,) are all apart (least gap > 0)."""
    _place(mu, chain, body, R, t, c, oc)
    return _self_least(c, oc, body, _PAD, 0.0) > 0.0


@njit(cache=True)
def _scene_bounds(mu, chain, body, obs, cap, R, t, c, oc, out):
    """Lower bounds (G, O) [m] of python-fcl's object-obstacle distances at posture mu (N,):
    the pair's least sphere value where it is below ``cap`` (else some value >= cap); +inf for
    the objects that do not move."""
    _place(mu, chain, body, R, t, c, oc)
    for g in range(out.shape[0]):
        for o in range(out.shape[1]):
            if not body.moving[g]:
                out[g, o] = np.inf
            elif obs.kind[o] < 4:
                out[g, o] = _pair_least(c, oc, body, obs, g, o, cap)
            else:
                out[g, o] = _mesh_pair(c, oc, body.first, body.radius, body.ball_radius,
                                       obs.kind, obs.center, obs.bound, obs.plane,
                                       obs.plane_first, obs.leaf, obs.leaf_first,
                                       obs.tri_first, obs.tri, g, o, cap)


@njit(cache=True)
def _scan(a, b, s, order, start, chain, body, obs, need, mu, R, t, c, oc, near):
    """The motion's postures a + s[i] (b - a) for i = order[start], order[start + 1], ...:
    returns (position in ``order`` of the first whose verdict is not CLEAR, that verdict), or
    (len(order), 0) when all are clear."""
    for m in range(start, order.shape[0]):
        f = s[order[m]]
        for j in range(a.shape[0]):
            mu[j] = a[j] + f * (b[j] - a[j])
        v = _verdict(mu, chain, body, obs, need, R, t, c, oc, near)
        if v != 0:
            return m, v
    return order.shape[0], 0


@njit(cache=True)
def coarse_to_fine(n):
    """The indices 0..n (n + 1,) int64 coarse to fine: 0, n, then breadth-first the middles of
    the intervals (n // 2, n // 4, 3 n // 4, ...), so a blocked stretch is met early."""
    out = np.empty(n + 1, np.int64)
    out[0] = 0
    m = 1
    if n > 0:
        out[1] = n
        m = 2
    lo = np.empty(n + 1, np.int64)
    hi = np.empty(n + 1, np.int64)
    head, tail = 0, 0
    if n > 1:
        lo[0], hi[0] = 0, n
        tail = 1
    while head < tail:
        x, y = lo[head], hi[head]
        head += 1
        mid = (x + y) // 2
        out[m] = mid
        m += 1
        if mid - x > 1:
            lo[tail], hi[tail] = x, mid
            tail += 1
        if y - mid > 1:
            lo[tail], hi[tail] = mid, y
            tail += 1
    return out


def motion_fractions(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """(n + 1,) fractions s of the dense postures a + s (b - a) of a motion, no joint moving
    more than ``step`` [rad] between two: ``navigation.segment_postures``'s, to the bit."""
    n = max(1, math.ceil(float(np.max(np.abs(np.asarray(b) - np.asarray(a)))) / step))
    return np.linspace(0.0, 1.0, n + 1)


# ============================================================================ results
class Clearances(NamedTuple):
    """Least sphere clearances [m] of K postures: ``scene`` (K,) from the obstacles (the value
    of :func:`cortical.clearance.scene_clearance` with ``cover.scene_radius``), ``self`` (K,)
    the least self-pair gap (:func:`cortical.clearance.self_clearance`); +inf when there is
    nothing to measure."""

    scene: np.ndarray
    self: np.ndarray


@dataclass(frozen=True)
class Decision:
    """Postures decided: ``clear`` (K,) bool; ``sphere`` (K,) int the sphere verdicts (CLEAR,
    SCENE, SELF); ``exact`` how many postures python-fcl decided against the scene; ``self_exact``
    how many against the robot itself."""

    clear: np.ndarray
    sphere: np.ndarray
    exact: int
    self_exact: int


@dataclass(frozen=True)
class Motion:
    """A motion a -> b checked at its n + 1 dense postures.

    free: whether every dense posture is clear. contact: the dense index of the posture found
    blocked, or -1. uncleared: (u,) dense indices the spheres could not clear, in the order
    met (each then decided by python-fcl with ``exact``; ``contact`` is one of them).
    checked: postures the spheres looked at (<= n + 1: the search stops at the first posture
    blocked by the scene). postures: n + 1. exact: postures python-fcl decided against the
    scene.
    """

    free: bool
    contact: int
    uncleared: np.ndarray
    checked: int
    postures: int
    exact: int


# ============================================================================ the core
class CollisionCore:
    """The compiled clearance of a robot's sphere cover against one scene and itself.

    Args:
        cover: the robot's :class:`cortical.clearance.SphereCover`; its joints must be
            revolute or prismatic (``geometry.chain``, the compiled chain), else RobotError.
        scene: the :class:`cortical.scene.Scene` (primitives and meshes).

    Buffers are kept per instance (one posture at a time); not for concurrent threads.
    """

    def __init__(self, cover: SphereCover, scene: Scene) -> None:
        geom = cover.geometry
        if geom.chain is None:
            raise RobotError(f"{geom.robot.name}: the collision core needs a chain of revolute "
                             "and prismatic joints (geometry.chain is None)")
        self.cover, self.scene = cover, scene
        self._chain = _Chain(*geom.chain)
        body = cover._cache.get("collide_body")  # the cover's own cache: 3 ms of SLSQP balls
        if body is None:
            body = cover._cache["collide_body"] = _body(cover)
        self._body = body
        self._obs = _obstacles(scene)
        J, P, G = geom.model.njoints, cover.size, len(geom.objects)
        self._R, self._t = np.empty((J, 3, 3)), np.empty((J, 3))
        self._c, self._oc = np.empty((P, 3)), np.empty((G, 3))
        self._near = np.zeros(len(scene), np.bool_)
        self._mu = np.empty(len(geom.robot.joint_names))
        self._bounds = np.empty((G, len(scene)))
        self._orders: dict[int, np.ndarray] = {}
        self._entries: dict = {}

    # ------------------------------------------------------------------ kernels
    def _call(self, kernel, *args):
        """``kernel(*args)`` through its compiled entry for these argument types."""
        fn = self._entries.get(kernel)
        if fn is None:
            fn = self._entries[kernel] = kernels.entry(kernel, args)
        return fn(*args)

    def _scratch(self, near: bool = False) -> tuple:
        """The kernels' buffers: R, t, c, oc (and ``near`` for those that take it)."""
        base = (self._R, self._t, self._c, self._oc)
        return (*base, self._near) if near else base

    def _postures(self, mu: np.ndarray) -> np.ndarray:
        mu = np.ascontiguousarray(np.atleast_2d(np.asarray(mu, float)))
        if mu.shape[1] != len(self._mu):
            raise ValueError(f"CollisionCore: postures of {len(self._mu)} joints expected, "
                             f"got shape {mu.shape}")
        return mu

    # ------------------------------------------------------------------ postures
    def verdicts(self, mu: np.ndarray, clearance: float = 0.0) -> np.ndarray:
        """(K,) int64 sphere verdicts (CLEAR, SCENE, SELF) of postures mu (K, N) [rad] at scene
        clearance ``clearance`` [m]: SCENE when some moving sphere is nearer than it to an
        obstacle, else SELF when some self pair of spheres overlaps (gap <= 0), else CLEAR."""
        mu = self._postures(mu)
        out = np.empty(len(mu), np.int64)
        self._call(_verdicts, mu, self._chain, self._body, self._obs, float(clearance),
                   *self._scratch(True), out)
        return out

    def least(self, mu: np.ndarray) -> Clearances:
        """Least sphere clearances of postures mu (K, N) [rad] (no early exit)."""
        mu = self._postures(mu)
        out = np.empty((len(mu), 2))
        self._call(_least, mu, self._chain, self._body, self._obs, *self._scratch(True), out)
        return Clearances(out[:, 0], out[:, 1])

    def scene_exact(self, mu: np.ndarray, clearance: float) -> np.ndarray:
        """(K,) bool: python-fcl's scene clearance of postures mu (K, N) is at least
        ``clearance`` [m] (to 1e-9 m), measuring only the (object, obstacle) pairs whose sphere
        bound is below it (+ 1e-6 m), the least bound first, stopping at a blocked one."""
        mu = self._postures(mu)
        need = float(clearance)
        geom, scene = self.cover.geometry, self.scene
        out = np.ones(len(mu), bool)
        for k in range(len(mu)):
            self._call(_scene_bounds, mu[k], self._chain, self._body, self._obs,
                       need + _NEAR, *self._scratch(), self._bounds)
            g_of, o_of = np.nonzero(self._bounds < need + _NEAR)
            for i in np.argsort(self._bounds[g_of, o_of], kind="stable"):
                g, o = int(g_of[i]), int(o_of[i])
                self.cover.place_objects(mu[k], (g,))
                d = pair_distance(geom.objects[g], scene.objects[o], scene.signed[o])[0]
                if d < need - _TIE:
                    out[k] = False
                    break
        return out

    def self_clear(self, mu: np.ndarray) -> bool:
        """Whether the self spheres of one posture mu (N,) [rad] are all apart."""
        return bool(self._call(_self_gap, self._postures(mu)[0], self._chain, self._body,
                               *self._scratch()))

    def decide(self, mu: np.ndarray, clearance: float = 0.0, *, exact: bool = True
               ) -> Decision:
        """Postures mu (K, N) [rad] clear of the scene by ``clearance`` [m] and of themselves.

        The spheres decide where they are clear; where the scene's are not, python-fcl
        decides (:meth:`scene_exact`) with ``exact``, else the posture is blocked; where the
        self spheres overlap, :func:`cortical.check.self_touching` decides (as the
        navigation's checker does with and without ``exact``)."""
        mu = self._postures(mu)
        v = self.verdicts(mu, clearance)
        ok = v == CLEAR
        if ok.all():
            return Decision(ok, v, 0, 0)
        n_exact = 0
        self_check = v == SELF
        if exact:
            scene = np.flatnonzero(v == SCENE)
            n_exact = len(scene)
            if n_exact:
                free = scene[self.scene_exact(mu[scene], clearance)]
                for k in free:
                    if self.self_clear(mu[k]):
                        ok[k] = True
                    else:
                        self_check[k] = True
        bad = np.flatnonzero(self_check)
        if len(bad):
            ok[bad] = ~self_touching(self.cover, mu[bad])
        return Decision(ok, v, n_exact, len(bad))

    # ------------------------------------------------------------------ motions
    def motion(self, a: np.ndarray, b: np.ndarray, step: float, clearance: float = 0.0, *,
               exact: bool = True) -> Motion:
        """The straight joint motion a -> b (N,) [rad] at its dense postures (no joint moving
        more than ``step`` [rad] between two, :func:`motion_fractions`): free iff every dense
        posture is clear by :meth:`decide`.

        The spheres check the postures coarse to fine (:func:`coarse_to_fine`). A posture
        whose spheres reach into the scene is decided at once (python-fcl with ``exact``,
        else blocked): a contact ends the search. The postures whose self spheres overlap are
        decided together at the end (one :func:`cortical.check.self_touching` call, the
        first touching one in the order met is the contact)."""
        a = np.ascontiguousarray(a, float)
        b = np.ascontiguousarray(b, float)
        s = motion_fractions(a, b, step)
        n = len(s) - 1
        order = self._orders.get(n)
        if order is None:
            order = self._orders[n] = coarse_to_fine(n)
        need = float(clearance)
        pos, uncleared, selfish, n_exact = 0, [], [], 0
        while True:
            pos, v = self._call(_scan, a, b, s, order, pos, self._chain, self._body, self._obs,
                                need, self._mu, *self._scratch(True))
            if pos >= len(order):
                break
            i = int(order[pos])
            uncleared.append(i)
            pos += 1
            if v == SELF:
                selfish.append(i)
                continue
            q = a + s[i] * (b - a)
            if exact:
                n_exact += 1
            if not exact or not self.scene_exact(q, need)[0]:
                return Motion(False, i, np.array(uncleared, np.int64), pos, n + 1, n_exact)
            if not self.self_clear(q):
                selfish.append(i)
        if selfish:
            touching = self_touching(self.cover, a + s[selfish][:, None] * (b - a))
            if touching.any():
                i = selfish[int(np.argmax(touching))]
                return Motion(False, i, np.array(uncleared, np.int64), len(order), n + 1,
                              n_exact)
        return Motion(True, -1, np.array(uncleared, np.int64), len(order), n + 1, n_exact)

    def __repr__(self) -> str:
        return (f"CollisionCore({self.cover.geometry.robot.name!r}, {self.cover.size} spheres, "
                f"{len(self.scene)} obstacles)")


class Checker:
    """The navigation's posture and motion checker (``navigation._Checker``'s interface and
    answers) on a :class:`CollisionCore`.

    Attributes:
        cover, scene, clearance: as given (clearance [m] the default one asked).
        core: the :class:`CollisionCore`.
        postures_checked: postures looked at (a motion counts those visited before it stops).
        exact_checked: postures python-fcl decided against the scene.
    """

    def __init__(self, cover: SphereCover, scene: Scene, clearance: float) -> None:
        self.cover, self.scene, self.clearance = cover, scene, clearance
        self.core = CollisionCore(cover, scene)
        self.postures_checked = 0
        self.exact_checked = 0

    def clear(self, mu: np.ndarray, clearance: float | None = None, *, exact: bool = True
              ) -> np.ndarray:
        """(K,) bool: postures mu (K, N) [rad] whose scene clearance is at least ``clearance``
        [m] (default: the checker's) and that do not collide with themselves; python-fcl
        decides where the spheres cannot clear the scene (``exact``), else those count as
        blocked; where the self spheres overlap python-fcl decides."""
        mu = np.atleast_2d(mu)
        self.postures_checked += len(mu)
        need = self.clearance if clearance is None else clearance
        d = self.core.decide(mu, need, exact=exact)
        self.exact_checked += d.exact
        return d.clear

    def _scene_exact(self, mu: np.ndarray, d, need: float) -> np.ndarray:
        """``navigation._Checker._scene_exact``'s interface (its sphere distances d unused):
        :meth:`CollisionCore.scene_exact`."""
        return self.core.scene_exact(mu, need)

    def segment_free(self, a: np.ndarray, b: np.ndarray, step: float,
                     clearance: float | None = None) -> bool:
        """Whether the straight joint motion a -> b is clear at joint steps <= ``step`` [rad]
        (:meth:`CollisionCore.motion`, python-fcl where the spheres cannot clear a posture)."""
        need = self.clearance if clearance is None else clearance
        m = self.core.motion(a, b, step, need)
        self.postures_checked += m.checked
        self.exact_checked += m.exact
        return m.free
