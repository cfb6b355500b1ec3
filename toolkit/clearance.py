"""Clearance of every map element from a scene and from the robot itself, on a sphere cover.

The robot's collision geometry (:class:`cortical.geometry.RobotGeometry`: convex hulls of the
meshes and the URDF's box / sphere / cylinder / capsule primitives) is covered by spheres
attached to the joints. A sphere's signed distance to a convex obstacle is one point distance
minus a radius, so the clearance of all M map postures against a scene is a few array passes
instead of M * links * obstacles GJK queries.

The cover (:func:`sphere_cover`), per collision object K, in the object's frame:
    * sphere: the sphere itself (exact).
    * capsule of radius r and half length h: the two end balls B(+-h z, r) and n balls centred
      at the middles of n equal pieces of the axis, of radius sqrt(r^2 + (h/n)^2); or, when it
      is tighter, one ball B(0, r + h).
    * box, cylinder and mesh: a convex polytope K = conv(V) with edges E -- the mesh's convex
      hull (exactly the ``fcl.Convex`` geometry.py builds, from its ``hulls``), the box's 8
      corners, or for a cylinder the prism over the regular 48-gon *circumscribed* about its
      circle (which contains the cylinder) -- cut into n slabs s_i <= u.x <= s_i+1 along an
      axis u (one of the principal axes of V). Each slab gets the minimal enclosing ball
      (computed by SLSQP; its radius is then set to the largest distance from its centre to
      the points below, so only tightness depends on the solver) of the points
          V_i = {v in V : s_i <= u.v <= s_i+1}  U  {e meets u.x = s_i or s_i+1 : e in E}.

    Proof that the balls contain K: a vertex of the polytope K_i = K n slab_i is the meet of
    three of its active facet planes. Two slab planes are parallel, so at most one is active
    and the others are facets of K: the point is either a vertex of K inside the slab or lies
    on an edge of K and on a slab plane, i.e. it belongs to V_i (triangulation diagonals only
    add points of K_i). So K_i = conv(V_i); a ball holds every point of V_i and, being convex,
    their hull K_i; and K = U_i K_i. For the capsule: the capsule is the cylinder of radius r
    over [-h, h] plus the two end balls; the cylinder piece of half thickness h/n is inside
    the ball at its middle of radius sqrt(r^2 + (h/n)^2). The cylinder's prism contains it
    because the circumscribed polygon contains the circle. Radii get 1e-9 m added for the
    rounding of the frame changes; the float32 paths add ``FLOAT32_GUARD`` more.

    Where to cut: the looseness of a ball B(c, r) over the object K is its support excess
    e = max_d (c.d + r - h_K(d)) over 400 directions d (h_K the support function of the true
    shape; a half-space obstacle coming from -d is nearer to the ball than to K by exactly
    this), and a cover's excess is the largest of its balls'. For each principal axis of V
    whose extent is at least half the largest, a dynamic program over a grid of cuts (12 steps
    on the principal axis, 8 on the others) gives for every n <= ``max_spheres`` the n slabs
    of least excess (boxes: n equal slabs along the longest edge). The smallest n whose best
    axis reaches e <= ``tolerance`` is taken, else the smallest within 5 % (+ 0.5 mm) of the
    best e. Centres are then carried into the parent joint frame with the object's placement.
    Spheres are poor at flat faces and at flat or square cross-sections: on the Panda, UR5 and
    xarm7 links the excess levels off at 20-35 mm whatever the number of slabs (the base
    plates: 45-65 mm); the mean over directions is about a third of that.

What the clearance bounds:
    with S the union of an object's balls and K the object (K in S), if K is separated from an
    obstacle O, dist(K, O) >= dist(S, O) = min_i (phi_O(c_i) - r_i), phi_O the exact signed
    distance function of a convex O (for a triangle-mesh obstacle, FCL's sphere distance): the
    sphere clearance is a lower bound of FCL's distance.
    If K touches O, some point of K n O lies in a ball, so the sphere clearance is <= 0. In
    penetration the sphere value is *not* a bound of the (negative) penetration depth: a small
    ball deep in a big obstacle reports its own depth, the link as a whole may be deeper. The
    same holds for the robot against itself (:func:`self_clearance`).

Distances (:func:`sphere_distances`): per obstacle type, exact point signed distance functions
in the obstacle's frame (box, sphere, cylinder, capsule), minus the radius; mesh obstacles
through python-fcl (an ``fcl.Sphere`` against the scene's object), only for spheres whose cheap
bound (:meth:`cortical.scene.Scene.lower_bound`) is below the cutoff.

All elements at once (:class:`ElementClearance`): the joint placements of all M prototypes
come from a vectorized forward kinematics (revolute and prismatic joints, checked against
Pinocchio), the sphere centres are kept once, float32, stored by coordinate (3, P, M).
Spheres are grouped (the spheres of one collision object; objects on one joint merged while
that hardly grows their ball) and each group has a bounding ball (C, R) with
delta = min_i (|c_i - C| - r_i). Since phi_O is 1-Lipschitz, for every element and obstacle
    phi_O(C) - R  <=  min_i (phi_O(c_i) - r_i)  <=  phi_O(C) + delta,
so the smallest upper bound of an element, capped at the cutoff, limits which (group,
obstacle) pairs can hold its minimum; only those pairs are refined sphere by sphere. The result
is exactly min(sphere clearance, cutoff) (up to float32 rounding, covered by the guard):
values >= cutoff mean "at least cutoff". Self clearance is done the same way over the object
pairs of ``geometry.self_pairs`` (object bounding balls), without a cutoff.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field

import fcl
import numpy as np
import pinocchio as pin

from .errors import RobotError
from .geometry import RobotGeometry, pair_distance
from .scene import Obstacle, Scene

__all__ = [
    "FLOAT32_GUARD",
    "ElementClearance",
    "SphereCover",
    "box_distance",
    "capsule_distance",
    "cylinder_distance",
    "min_ball",
    "obstacle_distance",
    "scene_clearance",
    "self_clearance",
    "slab_balls",
    "sphere_cover",
    "sphere_distance",
    "sphere_distances",
    "support_excess",
]

FLOAT32_GUARD = 4e-6
"""[m] added to the radii in the float32 paths: covers the rounding of float32 centres (about
1e-7 m at 1 m from the base) and of the distance arithmetic."""

_RADIUS_PAD = 1e-9  # [m] rounding of the float64 frame changes
_PRISM_SIDES = 48   # cylinder -> circumscribed 48-gon prism (radius * 1.0021)
_GRID = (12, 8)    # cut grids of the slab dynamic program: principal axis, others


# ============================================================================ enclosing balls
def _min_ball_solve(p: np.ndarray) -> np.ndarray:
    """Centre (3,) of the minimal ball of points p (n, 3) by SLSQP: min |c|^2 + t subject to
    t >= |p|^2 - 2 p.c (the squared radius is |c|^2 + t), on centred, scaled points."""
    from scipy.optimize import minimize

    lo, hi = p.min(0), p.max(0)
    c0 = 0.5 * (lo + hi)
    scale = float(np.max(hi - lo))
    if scale <= 0:
        return c0
    q = (p - c0) / scale
    b = np.einsum("ij,ij->i", q, q)
    A = np.hstack([2.0 * q, np.ones((len(q), 1))])
    res = minimize(lambda x: x[:3] @ x[:3] + x[3], np.r_[0.0, 0.0, 0.0, b.max()],
                   jac=lambda x: np.r_[2.0 * x[:3], 1.0], method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda x: A @ x - b,
                                 "jac": lambda x: A}],
                   options={"ftol": 1e-14, "maxiter": 200})
    c = c0 + scale * res.x[:3]
    return c if np.all(np.isfinite(c)) else c0


def min_ball(points: np.ndarray) -> tuple[np.ndarray, float]:
    """A (nearly) minimal ball containing points (n, 3) [m]: centre (3,) and radius [m].

    The centre is the minimal ball of a core set (the farthest points, grown by the points
    left outside until none is), by SLSQP; the radius is then the exact largest distance from
    that centre to *all* points, so the ball contains them whatever the solver's accuracy.
    """
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) == 1:
        return p[0].copy(), 0.0
    box_c = 0.5 * (p.min(0) + p.max(0))
    d = np.linalg.norm(p - box_c, axis=1)
    core = np.argsort(d)[-24:]
    c = box_c
    for _ in range(20):
        c = _min_ball_solve(p[core])
        d = np.linalg.norm(p - c, axis=1)
        r_core = float(np.max(d[core]))
        out = np.nonzero(d > r_core * (1 + 1e-9) + 1e-12)[0]
        if not len(out):
            break
        core = np.union1d(core, out[np.argsort(d[out])[-24:]])
    if np.max(d) > np.max(np.linalg.norm(p - box_c, axis=1)):
        c = box_c
    return c, float(np.max(np.linalg.norm(p - c, axis=1)))


def _ball_of_balls(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, float]:
    """A ball containing balls (n, 3), (n,) [m]: centre (3,), radius [m] (exact containment:
    radius = max |c_i - C| + r_i for the centre of the minimal ball of their extreme points)."""
    ext = (centers[:, None, :] + radii[:, None, None] * np.vstack([np.eye(3), -np.eye(3)])
           ).reshape(-1, 3)
    c, _ = min_ball(np.vstack([ext, centers]))
    return c, float(np.max(np.linalg.norm(centers - c, axis=1) + radii))


def _directions(n: int = 400) -> np.ndarray:
    """(n, 3) unit vectors spread evenly on the sphere (Fibonacci lattice)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = math.pi * (1.0 + math.sqrt(5.0)) * i
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)


def support_excess(centers: np.ndarray, radii: np.ndarray, h_true: np.ndarray,
                   directions: np.ndarray) -> np.ndarray:
    """Per ball, max over directions d of c.d + r - h_K(d) [m].

    Args:
        centers: (S, 3) ball centres [m]; radii: (S,) [m].
        h_true: (D,) support function h_K(d) of the covered shape along ``directions`` (D, 3).
    Returns:
        (S,) [m]; its maximum is the support excess of the union of the balls over K (how much
        nearer than K the cover reaches towards a half-space obstacle).
    """
    return np.max(centers @ directions.T + radii[:, None] - h_true[None, :], axis=1)


# ============================================================================ shapes
@dataclass(frozen=True)
class _Shape:
    """A collision object's geometry in its own frame.

    kind 'sphere' (radius), 'capsule' (radius, half), or 'polytope' (vertices (V, 3), edges
    (E, 2)); ``truth`` the true shape, for its support function (a cylinder's polytope is the
    circumscribed prism, its truth the cylinder).
    """

    kind: str
    radius: float = 0.0
    half: float = 0.0
    vertices: np.ndarray | None = None
    edges: np.ndarray | None = None
    truth: tuple = ()  # ('box', half (3,)) | ('cylinder', r, h) | ('hull', V) | ('sphere', r)...

    def support(self, d: np.ndarray) -> np.ndarray:
        """Support function of the true shape along unit directions d (D, 3) -> (D,) [m]."""
        kind = self.truth[0]
        if kind == "sphere":
            return np.full(len(d), self.truth[1])
        if kind == "capsule":
            return self.truth[2] * np.abs(d[:, 2]) + self.truth[1]
        if kind == "cylinder":
            return self.truth[2] * np.abs(d[:, 2]) + self.truth[1] * np.hypot(d[:, 0], d[:, 1])
        if kind == "box":
            return np.abs(d) @ self.truth[1]
        return np.max(self.truth[1] @ d.T, axis=0)


def _box_polytope(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    v = signs * half
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if np.count_nonzero(signs[a] != signs[b]) == 1]
    return v, np.array(edges, int)


def _prism_polytope(r: float, h: float, sides: int = _PRISM_SIDES) -> tuple[np.ndarray,
                                                                             np.ndarray]:
    """The prism over the regular polygon circumscribed about the circle of radius r."""
    a = 2.0 * math.pi * np.arange(sides) / sides
    R = r / math.cos(math.pi / sides)
    ring = np.stack([R * np.cos(a), R * np.sin(a)], axis=1)
    v = np.vstack([np.c_[ring, np.full(sides, -h)], np.c_[ring, np.full(sides, h)]])
    i = np.arange(sides)
    edges = np.vstack([np.c_[i, (i + 1) % sides], np.c_[i + sides, (i + 1) % sides + sides],
                       np.c_[i, i + sides]])
    return v, edges


def _hull_edges(faces: np.ndarray) -> np.ndarray:
    e = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


def _object_shapes(geometry: RobotGeometry) -> list[_Shape]:
    """The shapes of every collision object of ``geometry`` (same order), in object frames:
    the meshes' hulls (``geometry.hulls``, read from its cache or by the same memoized
    ``_hull``) and the primitives of its Pinocchio objects (``geometry.geometry_objects``)."""
    robot = geometry.robot
    file = robot.source or robot.urdf_path
    shapes = []
    for g, obj in enumerate(geometry.geometry_objects):
        geo = obj.geometry
        kind = type(geo).__name__
        if g in geometry.hulls:  # a mesh (its Pinocchio object is a stand-in sphere)
            v, faces = geometry.hulls[g]
            shapes.append(_Shape("polytope", vertices=v, edges=_hull_edges(faces),
                                 truth=("hull", v)))
        elif kind == "Sphere":
            r = float(geo.radius)
            shapes.append(_Shape("sphere", radius=r, truth=("sphere", r)))
        elif kind == "Capsule":
            r, h = float(geo.radius), float(geo.halfLength)
            shapes.append(_Shape("capsule", radius=r, half=h, truth=("capsule", r, h)))
        elif kind == "Box":
            half = np.asarray(geo.halfSide, float)
            v, e = _box_polytope(half)
            shapes.append(_Shape("polytope", vertices=v, edges=e, truth=("box", half)))
        elif kind == "Cylinder":
            r, h = float(geo.radius), float(geo.halfLength)
            v, e = _prism_polytope(r, h)
            shapes.append(_Shape("polytope", vertices=v, edges=e, truth=("cylinder", r, h)))
        else:
            raise RobotError(f"collision geometry '{obj.name}' of type {kind} is not supported",
                             file=file)
    return shapes


# ============================================================================ covers
def _plane_points(v: np.ndarray, edges: np.ndarray, proj: np.ndarray, s: float) -> np.ndarray:
    """Points where the edges (E, 2) of a polytope (vertices v (V, 3), v.u = proj) cross the
    plane u.x = s, (k, 3) [m]."""
    a, b = proj[edges[:, 0]] - s, proj[edges[:, 1]] - s
    cross = a * b < 0
    if not np.any(cross):
        return np.zeros((0, 3))
    e = edges[cross]
    t = (a[cross] / (a[cross] - b[cross]))[:, None]
    return v[e[:, 0]] + t * (v[e[:, 1]] - v[e[:, 0]])


def slab_balls(vertices: np.ndarray, edges: np.ndarray, axis: np.ndarray, cuts: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Balls containing the slabs cuts[i] <= axis.x <= cuts[i+1] of the polytope conv(vertices).

    Args:
        vertices: (V, 3) [m]; edges: (E, 2) vertex index pairs containing every polytope edge.
        axis: (3,) unit vector; cuts: (n + 1,) increasing, cuts[0] <= min, cuts[-1] >= max of
            axis.v [m].
    Returns:
        centres (n, 3) [m], radii (n,) [m] (see the module docstring for the proof).
    """
    proj = vertices @ axis
    planes = [_plane_points(vertices, edges, proj, s) for s in cuts]
    balls = [min_ball(np.vstack([vertices[(proj >= cuts[i]) & (proj <= cuts[i + 1])],
                                 planes[i], planes[i + 1]]))
             for i in range(len(cuts) - 1)]
    return np.array([c for c, _ in balls]), np.array([r for _, r in balls])


def _choose(candidates: list[tuple[float, np.ndarray, np.ndarray]], tolerance: float
            ) -> tuple[np.ndarray, np.ndarray]:
    """From covers (excess [m], centres, radii) with increasing sphere counts: the first whose
    excess is <= tolerance, else the first within 5 % (+ 0.5 mm) of the best excess."""
    best = min(e for e, _, _ in candidates)
    for e, c, r in candidates:
        if e <= tolerance or e <= 1.05 * best + 5e-4:
            return c, r
    raise AssertionError("unreachable")


def _capsule_candidates(r: float, h: float, max_spheres: int, h_true: np.ndarray,
                        directions: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Covers of a capsule (radius r, half length h on z): one ball B(0, r + h), then for n = 1,
    2, ... the two end balls and n balls of radius sqrt(r^2 + (h/n)^2) on the axis."""
    out = []
    one_c, one_r = np.zeros((1, 3)), np.array([r + h])
    out.append((float(np.max(support_excess(one_c, one_r, h_true, directions))), one_c, one_r))
    for n in range(1, max_spheres - 1):
        z = -h + (2 * np.arange(n) + 1) * h / n
        c = np.vstack([np.c_[np.zeros((n, 2)), z], [[0.0, 0.0, -h], [0.0, 0.0, h]]])
        rad = np.r_[np.full(n, math.hypot(r, h / n)), r, r]
        out.append((float(np.max(support_excess(c, rad, h_true, directions))), c, rad))
    return out


def _dp_candidates(v: np.ndarray, edges: np.ndarray, u: np.ndarray, max_spheres: int,
                   h_true: np.ndarray, directions: np.ndarray, grid: int
                   ) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Slab covers of conv(v) along axis u with n = 1..max_spheres slabs whose cuts lie on a
    grid of ``grid`` equal steps, each the minimax-excess choice (a dynamic program over the
    grid: a ball's excess is measured against the whole shape, so the cover's excess is the
    largest of its balls')."""
    proj = v @ u
    cuts = np.linspace(proj.min(), proj.max(), grid + 1)
    cuts[0], cuts[-1] = proj.min(), proj.max()
    planes = [_plane_points(v, edges, proj, s) for s in cuts]
    excess = np.full((grid + 1, grid + 1), np.inf)
    balls: dict[tuple[int, int], tuple[np.ndarray, float]] = {}
    for a in range(grid):
        for b in range(a + 1, grid + 1):
            pts = np.vstack([v[(proj >= cuts[a]) & (proj <= cuts[b])], planes[a], planes[b]])
            c, r = min_ball(pts)
            balls[a, b] = (c, r)
            excess[a, b] = support_excess(c[None], np.array([r]), h_true, directions)[0]
    n_max = min(max_spheres, grid)
    best = np.full((n_max + 1, grid + 1), np.inf)
    arg = np.zeros((n_max + 1, grid + 1), int)
    best[0, 0] = 0.0
    out = []
    for n in range(1, n_max + 1):
        for b in range(1, grid + 1):
            vals = np.maximum(best[n - 1, :b], excess[:b, b])
            arg[n, b] = int(np.argmin(vals))
            best[n, b] = vals[arg[n, b]]
        segs, b = [], grid
        for k in range(n, 0, -1):
            segs.append((int(arg[k, b]), b))
            b = int(arg[k, b])
        out.append((float(best[n, grid]), np.array([balls[s][0] for s in segs[::-1]]),
                    np.array([balls[s][1] for s in segs[::-1]])))
    return out


def _uniform_candidates(v: np.ndarray, edges: np.ndarray, u: np.ndarray, max_spheres: int,
                        h_true: np.ndarray, directions: np.ndarray
                        ) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Covers of conv(v) by n = 1..max_spheres equal slabs along axis u."""
    proj = v @ u
    out = []
    for n in range(1, max_spheres + 1):
        cuts = np.linspace(proj.min(), proj.max(), n + 1)
        cuts[0], cuts[-1] = proj.min(), proj.max()
        c, r = slab_balls(v, edges, u, cuts)
        out.append((float(np.max(support_excess(c, r, h_true, directions))), c, r))
    return out


def _polytope_candidates(shape: _Shape, max_spheres: int, h_true: np.ndarray,
                         directions: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Slab covers of a polytope shape for n = 1..max_spheres, the best over the axes tried.

    Boxes: equal slabs along the longest edge. Others (hulls, prisms): the dynamic program
    over a ``_GRID[0]``-step grid along the principal axis, and over a ``_GRID[1]``-step grid
    along the other principal axes whose extent is at least half the largest.
    """
    v, edges = shape.vertices, shape.edges
    if shape.truth[0] == "box":
        u = np.eye(3)[int(np.argmax(shape.truth[1]))]
        return _uniform_candidates(v, edges, u, max_spheres, h_true, directions)
    _, _, axes = np.linalg.svd(v - v.mean(0), full_matrices=False)
    extent = np.array([np.ptp(v @ u) for u in axes])
    per_axis = [_dp_candidates(v, edges, u, max_spheres, h_true, directions,
                               _GRID[0] if i == 0 else _GRID[1])
                for i, u in enumerate(axes) if extent[i] >= 0.5 * extent.max()]
    n_max = max(len(c) for c in per_axis)
    return [min((c[n] for c in per_axis if n < len(c)), key=lambda x: x[0])
            for n in range(n_max)]


def _shape_cover(shape: _Shape, max_spheres: int, tolerance: float, directions: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Balls (S, 3), (S,) [m] in the object frame that contain the shape (module docstring)."""
    if shape.kind == "sphere":
        return np.zeros((1, 3)), np.array([shape.radius])
    h_true = shape.support(directions)
    if shape.kind == "capsule":
        cands = _capsule_candidates(shape.radius, shape.half, max_spheres, h_true, directions)
    else:
        cands = _polytope_candidates(shape, max_spheres, h_true, directions)
    return _choose(cands, tolerance)


@dataclass(frozen=True, eq=False)
class SphereCover:
    """Spheres that provably contain each collision object's geometry (the convex hull FCL uses).

    Attributes:
        geometry: the robot's collision geometry.
        joint: (P,) parent joint id of each sphere in ``geometry.model`` (the reduced model).
        local: (P, 3) centre in the parent joint frame [m].
        radius: (P,) [m].
        obj: (P,) index into ``geometry.objects`` of the object each sphere covers.
        self_pairs: (Q, 2) sphere index pairs checked for self-collision: every sphere pair of
            the objects g, h of each pair of ``geometry.self_pairs``, except the object pairs
            the cover cannot resolve (see :func:`_calibrated_self_pairs`).
        excess: (G,) support excess of each object's spheres over the object [m] (see the
            module docstring), for reports.
    """

    geometry: RobotGeometry
    joint: np.ndarray
    local: np.ndarray
    radius: np.ndarray
    obj: np.ndarray
    self_pairs: np.ndarray
    excess: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _data: object = field(default=None, init=False, repr=False)
    _kin: tuple | None = field(default=None, init=False, repr=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("joint", "local", "radius", "obj", "self_pairs", "excess"):
            getattr(self, name).setflags(write=False)
        object.__setattr__(self, "_data", self.geometry.model.createData())
        object.__setattr__(self, "_kin", self.geometry.chain)

    @property
    def size(self) -> int:
        """P, the number of spheres."""
        return len(self.radius)

    @property
    def scene_radius(self) -> np.ndarray:
        """(P,) the radii for distances to the scene [m]: -inf on the universe joint (the
        base, :attr:`cortical.geometry.RobotGeometry.static`: no posture moves it), so its
        spheres are infinitely far from every obstacle."""
        r = self._cache.get("scene_radius")
        if r is None:
            r = self._cache["scene_radius"] = np.where(self.joint == 0, -np.inf, self.radius)
            r.setflags(write=False)
        return r

    def joint_poses(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint placements at postures mu (K, N) [rad]: rotations (K, J, 3, 3), translations
        (K, J, 3) [m], J = ``geometry.model.njoints``.

        Compiled (:meth:`poses_and_centers`) when every joint is revolute or prismatic (the
        model's joint placements composed with the joint motions, checked against Pinocchio
        once); else Pinocchio's forward kinematics one posture at a time.
        """
        mu = np.atleast_2d(np.asarray(mu, float))
        if self._kin is not None:
            return self.poses_and_centers(mu)[:2]
        return self._joint_poses_pinocchio(mu)

    def _joint_poses_pinocchio(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        model, data, robot = self.geometry.model, self._data, self.geometry.robot
        H = np.empty((len(mu), model.njoints, 4, 4))
        for k, m in enumerate(mu):
            pin.forwardKinematics(model, data, robot.configuration(m))
            H[k] = [M.homogeneous for M in data.oMi]
        return H[:, :, :3, :3], H[:, :, :3, 3]

    def centers(self, mu: np.ndarray) -> np.ndarray:
        """World sphere centres at postures mu (K, N) or (N,) [rad] -> (K, P, 3) [m] (K = 1 for
        a single posture)."""
        if self._kin is not None:
            return self.poses_and_centers(mu)[2]
        R, t = self.joint_poses(mu)
        return _place(R, t, self.joint, self.local)

    def centers_at(self, mu: np.ndarray) -> np.ndarray:
        """World sphere centres at one posture mu (N,) [rad] -> (P, 3) [m], a new array: the
        compiled chain (:func:`cortical.kernels.cover_centers`, ~1 us) when every joint is
        revolute or prismatic, else :meth:`centers`."""
        if self._kin is None:
            R, t = self._joint_poses_pinocchio(np.asarray(mu, float)[None])
            return (np.einsum("pab,pb->pa", R[0, self.joint], self.local)
                    + t[0, self.joint])
        out = np.empty((self.size, 3))
        self._run_chain(mu, out)
        return out

    def _run_chain(self, mu: np.ndarray, out: np.ndarray | None = None) -> tuple:
        """The compiled chain at mu (N,): joint placements (R (J, 3, 3), t (J, 3)) in buffers
        that the next call overwrites, and the centres into ``out`` (P, 3) when given (else
        into a scratch buffer; the placements of the last posture are then reused)."""
        call = self._cache.get("chain")
        if call is None:
            call = self._cache["chain"] = self._compiled_chain()
        fn, buf, args, scratch = call
        if out is None:
            if self._cache.get("chain_valid") and buf.tobytes() == np.asarray(
                    mu, float).tobytes():
                return args[-2], args[-1]
            out = scratch
        buf[:] = mu
        fn(buf, *args, out)
        self._cache["chain_valid"] = True
        return args[-2], args[-1]

    def _compiled_chain(self) -> tuple:
        """(compiled :func:`cortical.kernels.cover_centers`, its posture buffer, its other
        arguments but the output, a scratch output), resolved once: the types never change."""
        from . import kernels

        J = self.geometry.model.njoints
        buf = np.zeros(len(self.geometry.robot.joint_names))
        args = (*self._kin, self.joint, self.local, np.empty((J, 3, 3)), np.empty((J, 3)))
        out = np.empty((self.size, 3))
        return kernels.entry(kernels.cover_centers, (buf, *args, out)), buf, args, out

    def place_objects(self, mu: np.ndarray, objects) -> None:
        """Place only the geometry's collision objects ``objects`` (indices) at posture mu
        (N,) [rad] for python-fcl, from the compiled chain (the geometry's own
        :meth:`cortical.geometry.RobotGeometry.place` places all of them with Pinocchio)."""
        geom = self.geometry
        if self._kin is None:
            geom.place(mu)
            return
        R, t = self._run_chain(mu)
        call = self._cache.get("place")
        if call is None:
            from . import kernels

            G = len(geom.objects)
            Ro, to = np.empty((G, 3, 3)), np.empty((G, 3))
            args = (R, t, np.ascontiguousarray(geom.joints, np.int64),
                    np.ascontiguousarray(geom._rot, float),
                    np.ascontiguousarray(geom._trans, float), np.zeros(1, np.int64), Ro, to)
            call = self._cache["place"] = (kernels.entry(kernels.place_in_chain, args), args)
        fn, args = call
        which = np.asarray(objects, np.int64)
        fn(*args[:5], which, *args[6:])
        geom.place_objects(args[6], args[7], which)

    def point_jacobian(self, mu: np.ndarray, g: int, point: np.ndarray) -> np.ndarray:
        """d p / d mu (3, N) [m/rad] of a point rigidly attached to collision object g, at
        posture mu (point (3,) its position there [m]): per joint k of the object's chain, its
        world axis z_k and z_k x (p - o_k) for a revolute joint, z_k for a prismatic one (the
        geometry's Pinocchio Jacobian without the compiled chain)."""
        geom = self.geometry
        if self._kin is None:
            return geom.point_jacobian(mu, g, point)
        R, t = self._run_chain(mu)
        fn = self._cache.get("point_jacobian")
        J = np.empty((3, len(mu)))
        parent, _, _, prismatic, axis, column, _ = self._kin
        args = (R, t, parent, prismatic, axis, column, int(geom.joints[g]),
                np.ascontiguousarray(point, float), J)
        if fn is None:
            from . import kernels

            fn = self._cache["point_jacobian"] = kernels.entry(kernels.chain_point_jacobian,
                                                               args)
        fn(*args)
        return J

    def poses_and_centers(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint placements and sphere centres at postures mu (K, N) [rad]: rotations (K, J, 3,
        3), translations (K, J, 3) [m], centres (K, P, 3) [m]; compiled
        (:func:`cortical.kernels.cover_centers_many`) when every joint is revolute or
        prismatic, else :meth:`joint_poses`."""
        mu = np.ascontiguousarray(np.atleast_2d(np.asarray(mu, float)))
        if self._kin is None:
            R, t = self._joint_poses_pinocchio(mu)
            return R, t, _place(R, t, self.joint, self.local)
        from . import kernels

        K, J = len(mu), self.geometry.model.njoints
        R, t, c = np.empty((K, J, 3, 3)), np.empty((K, J, 3)), np.empty((K, self.size, 3))
        kernels.cover_centers_many(mu, *self._kin, self.joint, self.local, R, t, c)
        return R, t, c

    def self_gaps(self, centers: np.ndarray) -> np.ndarray:
        """Gaps |c_p - c_q| - r_p - r_q [m] of the self pairs (Q,) at one posture's centres
        (P, 3) [m] (:func:`cortical.kernels.pair_gaps`)."""
        from . import kernels

        c = np.asarray(centers, float)
        if not (c.flags.writeable and c.flags.c_contiguous):  # the compiled form's type
            c = np.array(c)
        out = np.empty(len(self.self_pairs))
        args = (c, self.radius, self.self_pairs, out)
        fn = self._cache.get("self_gaps")
        if fn is None:
            fn = self._cache["self_gaps"] = kernels.entry(kernels.pair_gaps, args)
        fn(*args)
        return out

    def centers_jacobian(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres and their exact Jacobian at one posture mu (N,) [rad].

        Returns:
            centres (P, 3) [m]; jac (P, 3, N) d centre / d mu [m/rad]: for the sphere on joint
            j, J_v + J_w x (c - o_j) with the joint's LOCAL_WORLD_ALIGNED Jacobian.
        """
        mu = np.asarray(mu, float)
        last = self._cache.get("jacobian")
        if last is not None and np.array_equal(last[0], mu):
            return last[1], last[2]
        if self._kin is not None:  # the compiled chain (tested equal to Pinocchio's)
            c, jac = self._compiled_jacobian(mu)
        else:
            c, jac = self._pinocchio_jacobian(mu)
        c.setflags(write=False)
        jac.setflags(write=False)
        self._cache["jacobian"] = (mu.copy(), c, jac)
        return c, jac

    def _compiled_jacobian(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres (P, 3) and Jacobian (P, 3, N) by :func:`cortical.kernels.cover_centers_
        jacobian` on the cover's compiled chain."""
        from . import kernels

        J = self.geometry.model.njoints
        N = len(self.geometry.robot.joint_names)
        c, jac = np.empty((self.size, 3)), np.empty((self.size, 3, N))
        args = (np.ascontiguousarray(mu, float), *self._kin, self.joint, self.local,
                np.empty((J, 3, 3)), np.empty((J, 3)), c, jac)
        fn = self._cache.get("jacobian_kernel")
        if fn is None:
            fn = self._cache["jacobian_kernel"] = kernels.entry(kernels.cover_centers_jacobian,
                                                                args)
        fn(*args)
        return c, jac

    def _pinocchio_jacobian(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres (P, 3) and Jacobian (P, 3, N) from Pinocchio's joint Jacobians."""
        geom, data = self.geometry, self._data
        q = geom.robot.configuration(mu)
        pin.computeJointJacobians(geom.model, data, q)
        N = len(geom._v_index)
        groups = self._cache.get("joint_groups")
        if groups is None:
            groups = [(int(j), np.nonzero(self.joint == j)[0]) for j in np.unique(self.joint)]
            self._cache["joint_groups"] = groups
        c = np.empty((self.size, 3))
        jac = np.zeros((self.size, 3, N))
        for j, sel in groups:
            M = data.oMi[j]
            cj = self.local[sel] @ M.rotation.T + M.translation
            c[sel] = cj
            if j == 0:
                continue
            J = pin.getJointJacobian(geom.model, data, j, pin.LOCAL_WORLD_ALIGNED)
            J = geom.robot.motor_columns(J)                 # (6, N)
            r = cj - M.translation                          # (p, 3)
            # v = v_o + w x r = v_o - [r]x w
            skew = np.zeros((len(sel), 3, 3))
            skew[:, 0, 1], skew[:, 0, 2] = -r[:, 2], r[:, 1]
            skew[:, 1, 0], skew[:, 1, 2] = r[:, 2], -r[:, 0]
            skew[:, 2, 0], skew[:, 2, 1] = -r[:, 1], r[:, 0]
            jac[sel] = J[:3][None] - np.einsum("pab,bn->pan", skew, J[3:])
        return c, jac

    def object_balls(self) -> tuple[np.ndarray, np.ndarray]:
        """A bounding ball of each object's spheres in its joint frame: centres (G, 3), radii
        (G,) [m]."""
        G = len(self.geometry.objects)
        C, R = np.zeros((G, 3)), np.zeros(G)
        for g in range(G):
            sel = self.obj == g
            C[g], R[g] = _ball_of_balls(self.local[sel], self.radius[sel])
        return C, R

    def __repr__(self) -> str:
        return (f"SphereCover({self.geometry.robot.name!r}, {self.size} spheres on "
                f"{len(self.geometry.objects)} objects, {len(self.self_pairs)} self pairs)")


def _place(R: np.ndarray, t: np.ndarray, joint: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World points (K, P, 3) from joint placements R (K, J, 3, 3), t (K, J, 3) and points
    ``local`` (P, 3) in the frames of joints ``joint`` (P,)."""
    out = np.empty((R.shape[0], len(joint), 3), dtype=np.result_type(R, local))
    for j in np.unique(joint):
        sel = joint == j
        out[:, sel] = np.einsum("kab,pb->kpa", R[:, j], local[sel]) + t[:, j, None, :]
    return out


COVER_ARRAYS = ("joint", "local", "radius", "obj", "self_pairs", "excess")


def _covers(geometry: RobotGeometry) -> dict:
    """The geometry's memo of its covers, {settings: (arrays, weakref to the last
    SphereCover)}, kept on the geometry (``geometry._cache["covers"]``): it lives as long as
    the geometry, and the weak reference keeps a cover (which holds its geometry) from
    keeping the geometry alive through it."""
    return geometry._cache.setdefault("covers", {})


def cover_arrays(cover: SphereCover) -> dict[str, np.ndarray]:
    """The cover as map-file arrays (``cover_joint``, ...), so a map carries its robot's cover."""
    return {f"cover_{k}": np.asarray(getattr(cover, k)) for k in COVER_ARRAYS}


def cover_for_map(geometry: RobotGeometry, cmap) -> SphereCover:
    """The sphere cover stored in a map file (the map has been checked against the robot),
    else :func:`sphere_cover` built anew. The memo of :func:`sphere_cover` is seeded with it."""
    extra = getattr(cmap, "extra", {}) or {}
    if not all(f"cover_{k}" in extra for k in COVER_ARRAYS):
        return sphere_cover(geometry)
    per_geom = _covers(geometry)
    key = (8, 0.005)
    arrays, ref = per_geom.get(key, (None, None))
    cover = ref() if ref is not None else None
    if cover is not None:
        return cover
    arrays = {k: np.array(extra[f"cover_{k}"]) for k in COVER_ARRAYS}
    for k in ("joint", "obj", "self_pairs"):
        arrays[k] = arrays[k].astype(int)
    if (arrays["obj"].size and arrays["obj"].max() >= len(geometry.objects)) or \
            arrays["self_pairs"].reshape(-1, 2).shape[0] != len(arrays["self_pairs"]):
        return sphere_cover(geometry)
    arrays["self_pairs"] = arrays["self_pairs"].reshape(-1, 2)
    cover = SphereCover(geometry, **arrays)
    per_geom[key] = (arrays, weakref.ref(cover))
    return cover


def known_cover(geometry: RobotGeometry) -> SphereCover | None:
    """The cover :func:`sphere_cover` gives with its default settings, if it is known without
    building it (built before for this geometry, or read from a map file by
    :func:`cover_for_map`); else None."""
    arrays, ref = _covers(geometry).get((8, 0.005), (None, None))
    if arrays is None:
        return None
    return sphere_cover(geometry)


def sphere_cover(geometry: RobotGeometry, *, max_spheres: int = 8, tolerance: float = 0.005
                 ) -> SphereCover:
    """The sphere cover of a robot's collision geometry (kept on the geometry, per settings).

    Args:
        geometry: the robot's :class:`RobotGeometry` (``robot.collision_geometry``).
        max_spheres: most spheres per collision object (>= 1).
        tolerance: support excess [m] at which an object's cover is good enough (fewer
            spheres are preferred); see the module docstring.
    """
    if max_spheres < 1:
        raise ValueError(f"max_spheres must be >= 1, got {max_spheres}")
    key = (int(max_spheres), float(tolerance))
    per_geom = _covers(geometry)
    arrays, ref = per_geom.get(key, (None, None))
    cover = ref() if ref is not None else None
    if cover is not None:
        return cover
    if arrays is None:
        arrays = _build_cover(geometry, int(max_spheres), float(tolerance))
        arrays["self_pairs"] = _calibrated_self_pairs(SphereCover(geometry, **arrays))
    cover = SphereCover(geometry, **arrays)
    per_geom[key] = (arrays, weakref.ref(cover))
    return cover


def _build_cover(geometry: RobotGeometry, max_spheres: int, tolerance: float) -> dict:
    directions = _directions()
    joint, local, radius, obj, excess = [], [], [], [], []
    for g, shape in enumerate(_object_shapes(geometry)):
        c, r = _shape_cover(shape, max_spheres, tolerance, directions)
        excess.append(float(np.max(support_excess(c, r, shape.support(directions),
                                                  directions))))
        local.append(c @ geometry._rot[g].T + geometry._trans[g])
        radius.append(r + _RADIUS_PAD)
        joint.append(np.full(len(r), int(geometry.joints[g])))
        obj.append(np.full(len(r), g))
    obj_a = np.concatenate(obj)
    pairs = [np.stack(np.meshgrid(np.nonzero(obj_a == g)[0], np.nonzero(obj_a == h)[0],
                                  indexing="ij"), -1).reshape(-1, 2)
             for g, h in geometry.self_pairs]
    return {"joint": np.concatenate(joint), "local": np.vstack(local),
            "radius": np.concatenate(radius), "obj": obj_a,
            "self_pairs": (np.vstack(pairs) if pairs else np.zeros((0, 2), int)).astype(int),
            "excess": np.array(excess)}


SELF_SAMPLES = 200  # postures of the self-pair calibration (seeded)


def _calibrated_self_pairs(cover: SphereCover, samples: int = SELF_SAMPLES, seed: int = 0
                           ) -> np.ndarray:
    """The sphere self pairs, without the object pairs the cover cannot resolve.

    Some link pairs sit closer than the cover's looseness at every posture without ever
    touching (the UR5's base and upper arm are 12-15 mm apart throughout): their spheres
    overlap everywhere, so the sphere self clearance would call every posture colliding. An
    object pair is left out of the sphere self pairs when, over ``samples`` postures drawn
    uniformly in the robot's joint box (``default_rng(seed)``), its spheres overlap in at least
    half of them while python-fcl never finds the two objects touching. The exact python-fcl
    check of a trajectory still checks every pair.
    """
    from .geometry import pair_distance

    geometry = cover.geometry
    robot = geometry.robot
    if not geometry.self_pairs or len(cover.self_pairs) == 0:
        return cover.self_pairs
    mu = np.random.default_rng(seed).uniform(robot.lower, robot.upper,
                                             size=(samples, robot.nq))
    c = cover.centers(mu)                                            # (K, P, 3)
    sp_ = cover.self_pairs
    d = (np.linalg.norm(c[:, sp_[:, 0]] - c[:, sp_[:, 1]], axis=-1)
         - cover.radius[sp_[:, 0]] - cover.radius[sp_[:, 1]])       # (K, Q)
    obj_pair = cover.obj[sp_[:, 0]] * len(geometry.objects) + cover.obj[sp_[:, 1]]
    keep = np.ones(len(sp_), bool)
    for g, h in geometry.self_pairs:
        sel = obj_pair == g * len(geometry.objects) + h
        if not np.any(sel):
            continue
        overlap = d[:, sel].min(axis=1) < 0                           # (K,)
        if overlap.mean() < 0.5:
            continue
        touching = False
        for k in np.nonzero(overlap)[0]:
            geometry.place(mu[k])
            if pair_distance(geometry.objects[g], geometry.objects[h], False)[0] <= 0:
                touching = True
                break
        if not touching:
            keep[sel] = False
    return sp_[keep]


# ============================================================================ point distances
def box_distance(local: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact signed distance from points (..., 3) in a box's frame to the box of half sizes
    half (3,) [m] -> (...) [m] (negative inside)."""
    q = np.abs(local) - half
    out = np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1))
    return out + np.minimum(np.max(q, axis=-1), 0.0)


def sphere_distance(local: np.ndarray, radius: float) -> np.ndarray:
    """Signed distance from points (..., 3) relative to a sphere's centre to it [m]."""
    return np.sqrt(np.sum(local * local, axis=-1)) - radius


def cylinder_distance(local: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    """Exact signed distance from points (..., 3) in a cylinder's frame (axis z, |z| <= half
    length) to the cylinder [m] (the 2-D box distance in (rho, z))."""
    a = np.sqrt(local[..., 0] ** 2 + local[..., 1] ** 2) - radius
    b = np.abs(local[..., 2]) - half_length
    out = np.sqrt(np.maximum(a, 0.0) ** 2 + np.maximum(b, 0.0) ** 2)
    return out + np.minimum(np.maximum(a, b), 0.0)


def capsule_distance(local: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    """Signed distance from points (..., 3) in a capsule's frame (segment |z| <= half length
    on the z axis) to the capsule [m]: distance to the segment minus the radius."""
    q = local.copy()
    q[..., 2] -= np.clip(local[..., 2], -half_length, half_length)
    return np.sqrt(np.sum(q * q, axis=-1)) - radius


def obstacle_distance(points: np.ndarray, obstacle: Obstacle) -> np.ndarray:
    """Exact signed distance from points (..., 3) [m] (base frame) to a primitive obstacle,
    (...) [m]. Mesh obstacles are measured by :func:`sphere_distances` through python-fcl."""
    dtype = points.dtype if points.dtype in (np.float32, np.float64) else np.float64
    local = (points - obstacle.position.astype(dtype)) @ obstacle.rotation.astype(dtype)
    if obstacle.type == "box":
        return box_distance(local, (0.5 * obstacle.size).astype(dtype))
    if obstacle.type == "sphere":
        return sphere_distance(local, obstacle.radius)
    if obstacle.type == "cylinder":
        return cylinder_distance(local, obstacle.radius, 0.5 * obstacle.length)
    if obstacle.type == "capsule":
        return capsule_distance(local, obstacle.radius, 0.5 * obstacle.length)
    raise ValueError(f"no point distance function for obstacle type {obstacle.type!r}")


def _mesh_sphere_distances(centers: np.ndarray, radius: np.ndarray, scene: Scene, o: int
                           ) -> np.ndarray:
    """FCL distances of spheres (n, 3), (n,) [m] to mesh obstacle o, (n,) [m]."""
    other = scene.objects[o]
    out = np.empty(len(radius))
    for i, (c, r) in enumerate(zip(centers, radius, strict=True)):
        ball = fcl.CollisionObject(fcl.Sphere(float(r)),
                                   fcl.Transform(np.asarray(c, float)))
        out[i] = pair_distance(ball, other, scene.signed[o])[0]
    return out


_KINDS = {"box": 0, "sphere": 1, "cylinder": 2, "capsule": 3}


def _primitives(scene: Scene) -> tuple[np.ndarray, ...]:
    """The scene's obstacles as the arrays of :func:`cortical.kernels.primitive_distances`
    (kinds, shape, rotation, position; a mesh has kind -1), kept on the scene
    (``scene._cache["primitives"]``)."""
    found = scene._cache.get("primitives")
    if found is None:
        O = len(scene)
        kinds = np.full(O, -1, np.int64)
        shape = np.zeros((O, 3))
        for o, ob in enumerate(scene.obstacles):
            if ob.type == "mesh":
                continue
            kinds[o] = _KINDS[ob.type]
            shape[o] = (0.5 * np.asarray(ob.size, float) if ob.type == "box" else
                        (ob.radius, 0.5 * ob.length if ob.length is not None else 0.0, 0.0))
        rotation = np.ascontiguousarray([ob.rotation for ob in scene.obstacles], float)
        position = np.ascontiguousarray([ob.position for ob in scene.obstacles], float)
        found = scene._cache["primitives"] = (kinds, shape, rotation.reshape(O, 3, 3),
                                      position.reshape(O, 3))
    return found


def sphere_distances(centers: np.ndarray, radius: np.ndarray, scene: Scene, *,
                     cutoff: float = math.inf) -> np.ndarray:
    """Signed distance from each sphere's surface to each obstacle.

    Args:
        centers: (K, P, 3) sphere centres [m], base frame; radius: (P,) [m].
        cutoff: mesh obstacles only: spheres whose cheap bound is at least ``cutoff`` [m] get
            that bound instead of an FCL query.
    Returns:
        (K, P, O) [m]; a lower bound of the distance of the covered geometry when it is
        separated from the obstacle, <= 0 when it touches it (module docstring).
    """
    centers = np.asarray(centers)
    radius = np.asarray(radius)
    O = len(scene)
    out = np.empty(centers.shape[:-1] + (O,), dtype=np.result_type(centers, radius,
                                                                   np.float32))
    compiled = (out.dtype == np.float64 and centers.ndim == 3 and radius.ndim == 1
                and centers.shape[1] == len(radius))
    if compiled:  # the primitives in one kernel call (the numpy path's numbers, to rounding)
        from . import kernels

        kernels.primitive_distances(np.ascontiguousarray(centers, float),
                                    np.ascontiguousarray(radius, float), *_primitives(scene),
                                    out)
    lb = None
    for o, ob in enumerate(scene.obstacles):
        if ob.type != "mesh":
            if not compiled:
                out[..., o] = obstacle_distance(centers, ob) - radius
            continue
        if lb is None:
            lb = scene.lower_bound(centers) - radius[..., None]
        d = lb[..., o].copy()
        near = np.nonzero(d < cutoff)
        if len(near[0]):
            r = np.broadcast_to(radius, d.shape)[near]
            d[near] = _mesh_sphere_distances(centers[near], r, scene, o)
        out[..., o] = d
    return out


def scene_clearance(centers: np.ndarray, radius: np.ndarray, scene: Scene, *,
                    cutoff: float = math.inf) -> np.ndarray:
    """Least sphere distance to the scene per posture, centers (K, P, 3), radius (P,) [m] ->
    (K,) [m] (+inf with no obstacles; with a cutoff, see :func:`sphere_distances`)."""
    centers = np.asarray(centers)
    if len(scene) == 0:
        return np.full(centers.shape[0], np.inf)
    d = sphere_distances(centers, radius, scene, cutoff=cutoff)
    return d.reshape(d.shape[0], -1).min(axis=1)


def self_clearance(centers: np.ndarray, cover: SphereCover) -> np.ndarray:
    """min over ``cover.self_pairs`` of |c_p - c_q| - r_p - r_q per posture, centers (K, P, 3)
    [m] -> (K,) [m] (+inf without pairs)."""
    centers = np.asarray(centers)
    pairs = cover.self_pairs
    if len(pairs) == 0:
        return np.full(centers.shape[0], np.inf)
    from . import kernels

    out = np.empty((centers.shape[0], 1))
    kernels.grouped_gaps(np.ascontiguousarray(centers, float), cover.radius, pairs,
                         np.zeros(len(pairs), np.int64), out)
    return out[:, 0]


def confirm_self(cover: SphereCover, mu: np.ndarray, sphere: np.ndarray) -> np.ndarray:
    """Self clearance of postures mu (K, N) [rad] given their sphere values (K,) [m]: where the
    spheres overlap (<= 0) python-fcl decides (signed distance of the checked pairs, all of
    ``geometry.self_pairs``); elsewhere the sphere value stands. (K,) [m]."""
    out = np.array(sphere, float)
    geom = cover.geometry
    for k in np.nonzero(out <= 0)[0]:
        out[k] = geom.self_distance(mu[k]).distance
    return out


# ============================================================================ all elements
def _soa_distance(points: np.ndarray, obstacle: Obstacle) -> np.ndarray:
    """Signed distance from points stored by coordinate, (3, ...) [m], to a primitive obstacle
    -> (...) [m], in the points' dtype (the fast path of :class:`ElementClearance`)."""
    shape = points.shape[1:]
    dt = points.dtype
    p = points.reshape(3, -1) - obstacle.position.astype(dt)[:, None]
    x, y, z = np.einsum("ba,bn->an", obstacle.rotation.astype(dt), p)   # obstacle frame
    if obstacle.type == "box":
        hx, hy, hz = (0.5 * obstacle.size).astype(dt)
        qx, qy, qz = np.abs(x) - hx, np.abs(y) - hy, np.abs(z) - hz
        inside = np.minimum(np.maximum(np.maximum(qx, qy), qz), 0)
        np.maximum(qx, 0, out=qx)
        np.maximum(qy, 0, out=qy)
        np.maximum(qz, 0, out=qz)
        d = np.sqrt(qx * qx + qy * qy + qz * qz)
        d += inside
    elif obstacle.type == "sphere":
        d = np.sqrt(x * x + y * y + z * z) - dt.type(obstacle.radius)
    elif obstacle.type == "cylinder":
        a = np.sqrt(x * x + y * y) - dt.type(obstacle.radius)
        b = np.abs(z) - dt.type(0.5 * obstacle.length)
        inside = np.minimum(np.maximum(a, b), 0)
        np.maximum(a, 0, out=a)
        np.maximum(b, 0, out=b)
        d = np.sqrt(a * a + b * b)
        d += inside
    elif obstacle.type == "capsule":
        h = dt.type(0.5 * obstacle.length)
        z = z - np.clip(z, -h, h)
        d = np.sqrt(x * x + y * y + z * z) - dt.type(obstacle.radius)
    else:
        raise ValueError(f"no point distance function for obstacle type {obstacle.type!r}")
    return d.reshape(shape)


def _sphere_groups(cover: SphereCover) -> list[np.ndarray]:
    """Sphere index arrays of the pruning groups: the spheres of each collision object, with
    objects on one joint merged while the merged bounding ball is at most 1.2 times the
    larger of the two (the Panda's finger pads become one group)."""
    groups = []
    merged: dict[tuple, float] = {}  # radius of the ball of two groups, by their sphere sets

    def radius_of(s: np.ndarray) -> float:
        key = tuple(np.sort(s))
        if key not in merged:
            merged[key] = _ball_of_balls(cover.local[s], cover.radius[s])[1]
        return merged[key]

    for j in np.unique(cover.joint):
        objs = [np.nonzero(cover.obj == g)[0] for g in np.unique(cover.obj[cover.joint == j])]
        balls = [radius_of(s) for s in objs]
        while len(objs) > 1:
            best = None
            for a in range(len(objs)):
                for b in range(a + 1, len(objs)):
                    r = radius_of(np.r_[objs[a], objs[b]])
                    ratio = r / max(balls[a], balls[b])
                    if ratio <= 1.2 and (best is None or ratio < best[0]):
                        best = (ratio, a, b, r)
            if best is None:
                break
            _, a, b, r = best
            objs[a], balls[a] = np.r_[objs[a], objs[b]], r
            del objs[b], balls[b]
        groups += objs
    return groups


def _group_balls(cover: SphereCover, groups: list[np.ndarray]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per group: joint id, bounding-ball centre (3,) in the joint frame [m], radius R [m] and
    delta = min_i (|c_i - C| - r_i) [m] (so min_i d_i <= phi(C) + delta)."""
    joint, centre, radius, delta = [], [], [], []
    for s in groups:
        c, r = _ball_of_balls(cover.local[s], cover.radius[s])
        joint.append(int(cover.joint[s[0]]))
        centre.append(c)
        radius.append(r)
        delta.append(float(np.min(np.linalg.norm(cover.local[s] - c, axis=1)
                                  - cover.radius[s])))
    return np.array(joint), np.array(centre), np.array(radius), np.array(delta)


class ElementClearance:
    """Clearance of every element of a map (its motor prototype) on a sphere cover.

    The world sphere centres of all M prototypes are computed once, with those of the pruning
    groups' bounding balls (see the module docstring). Then :meth:`scene` costs a few float32
    passes over (groups, M) per obstacle plus the refined pairs; :meth:`self` is computed on
    first use and kept.

    Attributes:
        cover: the :class:`SphereCover`.
        size: M.
        seconds: time spent placing the spheres (forward kinematics of the M prototypes) [s].
    """

    def __init__(self, cover: SphereCover, motor: np.ndarray) -> None:
        t0 = time.perf_counter()
        motor = np.atleast_2d(np.asarray(motor, float))
        self.cover = cover
        self._motor = motor
        self._self_exact = None
        self.size = M = len(motor)
        R, t = cover.joint_poses(motor)
        self._c = _place_soa(R, t, cover.joint, cover.local)          # (3, P, M) float32
        self._flat = self._c.reshape(3, -1)                            # (3, P * M)
        self._r = (cover.scene_radius + FLOAT32_GUARD).astype(np.float32)   # (P,), scene
        self._r_self = (cover.radius + FLOAT32_GUARD).astype(np.float32)    # (P,), self
        if "groups" not in cover._cache:
            groups = _sphere_groups(cover)
            cover._cache["groups"] = (groups, _group_balls(cover, groups), cover.object_balls())
        self._groups, (gj, gc, gr, gd), (ob_c, ob_r) = cover._cache["groups"]
        self._gc = _place_soa(R, t, gj, gc)                            # (3, Gn, M)
        # the groups on the universe joint (the base) never near the scene (scene_radius)
        self._g_radius = np.where(gj == 0, -np.inf, gr + FLOAT32_GUARD).astype(
            np.float32)[:, None]
        self._g_delta = np.where(gj == 0, np.inf, gd - FLOAT32_GUARD).astype(
            np.float32)[:, None]  # (no upper bound from the base either)
        self._oc = _place_soa(R, t, cover.geometry.joints, ob_c)      # (3, G, M)
        self._o_radius = ob_r
        self._o_delta = np.array([float(np.min(np.linalg.norm(
            cover.local[cover.obj == g] - ob_c[g], axis=1) - cover.radius[cover.obj == g]))
            for g in range(len(ob_r))])
        self._self = None
        self._M = M
        self.seconds = time.perf_counter() - t0

    @property
    def centers(self) -> np.ndarray:
        """(M, P, 3) float32 world sphere centres of the elements [m] (a view)."""
        return self._c.transpose(2, 1, 0)

    @property
    def groups(self) -> int:
        """Number of pruning groups."""
        return len(self._groups)

    def _gather(self, spheres: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Centres (3, S, n) of spheres (S,) at elements k (n,)."""
        return self._flat[:, (spheres[:, None] * self._M + k[None, :]).ravel()].reshape(
            3, len(spheres), len(k))

    def scene(self, scene: Scene, cutoff: float = 0.3) -> np.ndarray:
        """(M,) clearance of every element against the scene [m]: the sphere clearance
        (:func:`scene_clearance`), clipped at ``cutoff`` -- a value >= cutoff means "at least
        cutoff". +inf with no obstacles; cutoff=inf gives the exact sphere clearance."""
        M, O, Gn = self.size, len(scene), len(self._groups)
        if O == 0:
            return np.full(M, np.inf)
        cutoff = float(cutoff)
        lb = np.empty((O, Gn, M), np.float32)
        best_ub = np.full(M, cutoff, np.float32)
        bounds = None
        for o, ob in enumerate(scene.obstacles):
            if ob.type == "mesh":
                if bounds is None:
                    bounds = scene.lower_bound(self._gc.transpose(1, 2, 0))   # (Gn, M, O)
                lb[o] = bounds[..., o] - self._g_radius
                continue
            phi = _soa_distance(self._gc, ob)                                 # (Gn, M)
            np.subtract(phi, self._g_radius, out=lb[o])
            phi += self._g_delta
            np.minimum(best_ub, phi.min(axis=0), out=best_ub)
        thr = best_ub + np.float32(1e-5)                   # float32 rounding of the bounds
        out = np.full(M, cutoff, np.float32)
        for o, ob in enumerate(scene.obstacles):
            g_of, k_of = np.nonzero(lb[o] <= thr)          # sorted by group
            if not len(k_of):
                continue
            ends = np.searchsorted(g_of, np.arange(Gn + 1))
            for g in range(Gn):
                k = k_of[ends[g]:ends[g + 1]]
                if not len(k):
                    continue
                s = self._groups[g]
                if ob.type == "mesh":
                    d = self._mesh_refine(scene, o, s, k, thr)
                else:
                    d = _soa_distance(self._gather(s, k), ob)                 # (S, n)
                    d -= self._r[s][:, None]
                    d = d.min(axis=0)
                out[k] = np.minimum(out[k], d)
        return out.astype(float)

    def _mesh_refine(self, scene: Scene, o: int, s: np.ndarray, k: np.ndarray,
                     thr: np.ndarray) -> np.ndarray:
        """Least distance of spheres s (S,) at elements k (n,) to mesh obstacle o, by FCL for
        the spheres whose bound is below thr[k] (else that bound), (n,) [m]."""
        pts = self._gather(s, k).transpose(1, 2, 0).astype(float)             # (S, n, 3)
        r = (self.cover.scene_radius[s] + FLOAT32_GUARD)[:, None]
        d = scene.lower_bound(pts)[..., o] - r
        near = np.nonzero(d <= thr[k][None, :])
        if len(near[0]):
            d[near] = _mesh_sphere_distances(pts[near], np.broadcast_to(r, d.shape)[near],
                                             scene, o)
        return d.min(axis=0).astype(np.float32)

    def self(self) -> np.ndarray:
        """(M,) self clearance of every element [m] (:func:`self_clearance`), exact; +inf
        without self pairs. Computed on first use and kept."""
        if self._self is not None:
            return self._self
        geom, cover = self.cover.geometry, self.cover
        out = np.full(self.size, np.inf)
        if len(cover.self_pairs):
            pairs = np.unique(cover.obj[cover.self_pairs], axis=0)   # object pairs checked
            a, b = self._oc[:, pairs[:, 0]], self._oc[:, pairs[:, 1]]         # (3, Q, M)
            dist = np.sqrt(np.sum((a - b) ** 2, axis=0))
            lb = dist - (self._o_radius[pairs[:, 0]] + self._o_radius[pairs[:, 1]]
                         + 2 * FLOAT32_GUARD)[:, None]
            ub = dist + (self._o_delta[pairs[:, 0]] + self._o_delta[pairs[:, 1]])[:, None]
            thr = ub.min(axis=0) + 1e-5
            spheres = [np.nonzero(cover.obj == g)[0] for g in range(len(geom.objects))]
            for q, (g, h) in enumerate(pairs):
                k = np.nonzero(lb[q] <= thr)[0]
                if not len(k):
                    continue
                sg, sh = spheres[g], spheres[h]
                A, B = self._gather(sg, k), self._gather(sh, k)               # (3, S, n)
                d = np.sqrt(np.sum((A[:, :, None] - B[:, None, :]) ** 2, axis=0))
                d -= (self._r_self[sg][:, None] + self._r_self[sh][None, :])[:, :, None]
                out[k] = np.minimum(out[k], d.min(axis=(0, 1)))
        out.setflags(write=False)
        self._self = out
        return out

    def self_exact(self) -> np.ndarray:
        """(M,) self clearance [m]: the sphere value where it is positive (a lower bound of the
        exact one), python-fcl's signed self distance where the spheres overlap. Computed on
        first use and kept; this is what a map file stores as ``self_clearance``."""
        if self._self_exact is None:
            out = np.array(self.self(), float)
            out[:] = confirm_self(self.cover, self._motor, out)
            out.setflags(write=False)
            self._self_exact = out
        return self._self_exact

    def __repr__(self) -> str:
        return (f"ElementClearance({self.size} elements, {self.cover.size} spheres, "
                f"{self.groups} groups)")


def _place_soa(R: np.ndarray, t: np.ndarray, joint: np.ndarray, local: np.ndarray
               ) -> np.ndarray:
    """Like :func:`_place`, stored by coordinate and point: (3, P, K) float32 [m]."""
    out = np.empty((3, len(joint), R.shape[0]), np.float32)
    for j in np.unique(joint):
        sel = np.nonzero(joint == j)[0]
        Rt = np.ascontiguousarray(R[:, j].transpose(1, 2, 0))      # (3, 3, K)
        tt = np.ascontiguousarray(t[:, j].T)                        # (3, K)
        X = local[sel]
        for a in range(3):
            acc = tt[a][None, :] + X[:, 0, None] * Rt[a, 0][None, :]
            acc += X[:, 1, None] * Rt[a, 1][None, :]
            acc += X[:, 2, None] * Rt[a, 2][None, :]
            out[a, sel] = acc
    return out
