"""Sphere-cover clearance (cortical.clearance) against the exact FCL geometry."""

from __future__ import annotations

import gc
import math
import weakref
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import trimesh

from cortical.clearance import (
    ElementClearance,
    _Shape,
    _shape_cover,
    _soa_distance,
    box_distance,
    capsule_distance,
    cylinder_distance,
    obstacle_distance,
    scene_clearance,
    self_clearance,
    sphere_cover,
    sphere_distance,
    sphere_distances,
)
from cortical.clearance import (
    _directions as directions,
)
from cortical.geometry import RobotGeometry, _hull
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
NAMES = ("panda", "ur5", "xarm7")


@pytest.fixture(scope="module")
def bodies():
    """name -> (robot, geometry, cover), built once for the module."""
    out = {}
    for name in NAMES:
        robot = Robot.from_file(ROBOTS / f"{name}.yaml")
        geom = robot.collision_geometry
        out[name] = (robot, geom, sphere_cover(geom))
    return out


def random_obstacles(rng, count: int, kinds=("box", "sphere", "cylinder", "capsule"),
                     reach: float = 0.8, low: float = 0.0) -> list[dict]:
    """Seeded obstacles of the given kinds around the arm (base frame) [m]."""
    out = []
    for i in range(count):
        kind = kinds[i % len(kinds)]
        rad, ang = rng.uniform(0.25, reach), rng.uniform(-math.pi, math.pi)
        d = {"type": kind, "position": [rad * math.cos(ang), rad * math.sin(ang),
                                        float(rng.uniform(low, 0.9))],
             "rpy": rng.uniform(-math.pi, math.pi, 3).tolist()}
        if kind == "box":
            d["size"] = rng.uniform(0.04, 0.3, 3).tolist()
        elif kind == "sphere":
            d["radius"] = float(rng.uniform(0.03, 0.12))
        else:
            d["radius"] = float(rng.uniform(0.02, 0.08))
            d["length"] = float(rng.uniform(0.05, 0.4))
        out.append(d)
    return out


def object_points(geom: RobotGeometry, surface: int = 400):
    """Per collision object: (joint id, points (n, 3) in the joint frame) -- the hull vertices
    of a mesh (as geometry.py reads them) plus points sampled on the hull's surface, or points
    on a primitive's boundary."""
    robot = geom.robot
    full = pin.buildGeomFromUrdf(robot.full_model, str(robot.urdf_path),
                                 pin.GeometryType.COLLISION,
                                 package_dirs=[str(p) for p in robot.package_dirs])
    if robot.locked_joint_ids:
        _, full = pin.buildReducedModel(robot.full_model, full, robot.locked_joint_ids,
                                        robot.reference_configuration)
    out = []
    for g, obj in enumerate(full.geometryObjects):
        kind = type(obj.geometry).__name__
        if kind == "Box":
            h = np.asarray(obj.geometry.halfSide)
            mesh = trimesh.creation.box(extents=2 * h)
            pts = np.vstack([mesh.vertices, mesh.sample(surface, seed=g)])
        elif kind in ("Sphere", "Cylinder", "Capsule"):
            pytest.fail(f"no sampler for {kind}")  # the three robots have none
        else:
            v, faces = _hull(obj.meshPath, tuple(float(x) for x in obj.meshScale),
                             str(robot.source or robot.urdf_path))
            hull = trimesh.Trimesh(v, faces)
            pts = np.vstack([v, hull.sample(surface, seed=g)])
        out.append((int(obj.parentJoint), pts @ geom._rot[g].T + geom._trans[g]))
    return out


# ---------------------------------------------------------------------------- the cover
@pytest.mark.parametrize("name", NAMES)
def test_cover_contains_every_hull_vertex_and_surface_point(bodies, name):
    robot, geom, cover = bodies[name]
    assert len(np.unique(cover.obj)) == len(geom.objects)
    for g, (joint, pts) in enumerate(object_points(geom)):
        sel = cover.obj == g
        assert np.all(cover.joint[sel] == joint)
        d = np.linalg.norm(pts[:, None, :] - cover.local[sel][None], axis=2) - cover.radius[sel]
        worst = float(np.max(np.min(d, axis=1)))
        assert worst <= 0.0, f"{geom.names[g]}: a point is {worst:.2e} m outside its spheres"


@pytest.mark.parametrize("name", NAMES)
def test_cover_is_not_loose(bodies, name):
    """Support excess of each object's spheres (over 400 directions) stays near what spheres
    can do on these links: measured 19 / 28 / 30 mm mean, 64 / 61 / 36 mm max."""
    _, geom, cover = bodies[name]
    assert cover.excess.shape == (len(geom.objects),)
    assert np.all(cover.excess > 0)
    assert float(np.mean(cover.excess)) < 0.035
    assert float(np.max(cover.excess)) < 0.07
    assert np.all(np.bincount(cover.obj) <= 8)


def test_cover_self_pairs_are_all_sphere_pairs_of_the_object_pairs(bodies):
    _, geom, cover = bodies["panda"]
    want = {(int(p), int(q)) for g, h in geom.self_pairs
            for p in np.nonzero(cover.obj == g)[0] for q in np.nonzero(cover.obj == h)[0]}
    got = {(int(p), int(q)) for p, q in cover.self_pairs}
    assert got == want and len(cover.self_pairs) == len(want)


def test_cover_is_memoized_per_geometry_and_settings(bodies):
    _, geom, cover = bodies["panda"]
    assert sphere_cover(geom) is cover
    other = sphere_cover(geom, max_spheres=2)
    assert other is not cover and np.all(np.bincount(other.obj) <= 2)
    robot = Robot.from_file(ROBOTS / "planar3.yaml")
    g3 = RobotGeometry(robot)
    assert np.all(np.bincount(sphere_cover(g3, max_spheres=3).obj) <= 3)
    assert (3, 0.005) in g3._cache["covers"]  # the memo is the geometry's own
    alive = weakref.ref(g3)
    del g3, robot
    gc.collect()
    assert alive() is None  # the memo does not keep it alive


@pytest.mark.parametrize("kind", ["box", "cylinder", "capsule", "sphere"])
def test_primitive_covers_contain_the_primitive(kind):
    """Primitive objects (as Pinocchio gives them) are covered, boundary points included."""
    D = directions()
    if kind == "box":
        from cortical.clearance import _box_polytope

        half = np.array([0.3, 0.05, 0.02])
        v, e = _box_polytope(half)
        shape = _Shape("polytope", vertices=v, edges=e, truth=("box", half))
        mesh = trimesh.creation.box(extents=2 * half)
    elif kind == "cylinder":
        from cortical.clearance import _prism_polytope

        r, h = 0.04, 0.15
        v, e = _prism_polytope(r, h)
        shape = _Shape("polytope", vertices=v, edges=e, truth=("cylinder", r, h))
        mesh = trimesh.creation.cylinder(radius=r, height=2 * h, sections=720)
    elif kind == "capsule":
        r, h = 0.05, 0.2
        shape = _Shape("capsule", radius=r, half=h, truth=("capsule", r, h))
        mesh = trimesh.creation.capsule(height=2 * h, radius=r, count=[64, 64])
    else:
        shape = _Shape("sphere", radius=0.07, truth=("sphere", 0.07))
        mesh = trimesh.creation.icosphere(subdivisions=4, radius=0.07)
    c, rad = _shape_cover(shape, 8, 0.005, D)
    assert 1 <= len(rad) <= 8
    pts = np.vstack([mesh.vertices, mesh.sample(3000, seed=1)])
    d = np.min(np.linalg.norm(pts[:, None] - c[None], axis=2) - rad, axis=1)
    assert float(d.max()) <= 1e-12
    if kind != "sphere":  # more than the bounding sphere, less than spheres can't avoid
        bound = float(np.max(np.linalg.norm(mesh.vertices, axis=1)))
        assert rad.max() < bound


# ---------------------------------------------------------------------------- point distances
def _convex_signed_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Brute force: distance to the nearest triangle, negative inside (convex mesh)."""
    tri = mesh.triangles
    P = np.repeat(points, len(tri), axis=0)
    T = np.tile(tri, (len(points), 1, 1))
    closest = trimesh.triangles.closest_point(T, P)
    d = np.linalg.norm(closest - P, axis=1).reshape(len(points), len(tri)).min(axis=1)
    normals = mesh.face_normals
    inside = np.all(np.einsum("pfk,fk->pf", points[:, None, :] - tri[None, :, 0, :],
                              normals) < 0, axis=1)
    return np.where(inside, -d, d)


@pytest.mark.parametrize("kind", ["box", "sphere", "cylinder", "capsule"])
def test_point_distances_match_brute_force(kind):
    rng = np.random.default_rng(7)
    pts = rng.uniform(-1.0, 1.0, (200, 3))
    if kind == "box":
        pts *= [0.3, 0.15, 0.08]
        half = np.array([0.2, 0.1, 0.05])
        mesh, tol = trimesh.creation.box(extents=2 * half), 1e-9
        got = box_distance(pts, half)
    elif kind == "sphere":
        mesh, tol = trimesh.creation.icosphere(subdivisions=4, radius=0.15), 2e-4
        pts *= 0.22
        got = sphere_distance(pts, 0.15)
    elif kind == "cylinder":
        mesh, tol = trimesh.creation.cylinder(radius=0.12, height=0.3, sections=256), 2e-5
        pts *= [0.18, 0.18, 0.22]
        got = cylinder_distance(pts, 0.12, 0.15)
    else:
        mesh, tol = trimesh.creation.capsule(height=0.3, radius=0.08, count=[64, 64]), 2e-4
        pts *= [0.12, 0.12, 0.3]
        got = capsule_distance(pts, 0.08, 0.15)
    want = _convex_signed_distance(mesh, pts)
    assert np.sum(want < 0) > 20 and np.sum(want > 0) > 20  # both signs are exercised
    assert np.max(np.abs(got - want)) < tol


def test_obstacle_distance_places_the_obstacle_and_float32_path_agrees():
    rng = np.random.default_rng(8)
    raw = random_obstacles(rng, 8)
    scene = Scene(parse_obstacles(raw))
    pts = rng.uniform(-1, 1, (400, 3))
    for ob in scene.obstacles:
        local = (pts - ob.position) @ ob.rotation
        if ob.type == "box":
            want = box_distance(local, ob.size / 2)
        elif ob.type == "sphere":
            want = sphere_distance(local, ob.radius)
        elif ob.type == "cylinder":
            want = cylinder_distance(local, ob.radius, ob.length / 2)
        else:
            want = capsule_distance(local, ob.radius, ob.length / 2)
        assert np.allclose(obstacle_distance(pts, ob), want, atol=1e-12)
        got32 = _soa_distance(pts.T.astype(np.float32), ob)
        assert got32.dtype == np.float32 and np.max(np.abs(got32 - want)) < 2e-6
    # against FCL for small spheres (separated and penetrating)
    from cortical.clearance import _mesh_sphere_distances

    d = sphere_distances(pts[:, None, :], np.array([0.01]), scene)[:, 0, :]
    for o in range(len(scene)):
        near = np.abs(d[:, o]) > 1e-3
        fcl_d = _mesh_sphere_distances(pts[near], np.full(near.sum(), 0.01), scene, o)
        sep = fcl_d > 0
        assert np.allclose(d[near, o][sep], fcl_d[sep], atol=1e-5)


# ---------------------------------------------------------------------------- bounds vs FCL
@pytest.mark.parametrize("name", NAMES)
def test_scene_clearance_is_a_lower_bound_of_fcl_and_close_to_it(bodies, name):
    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(11)
    gaps, touching = [], 0
    for _ in range(12):
        scene = Scene(parse_obstacles(random_obstacles(rng, 4)))
        mu = robot.sample(12, rng)
        sc = scene_clearance(cover.centers(mu), cover.scene_radius, scene)  # no base: as
        for k, m in enumerate(mu):                                            # python-fcl's
            d = geom.scene_distance(m, scene).distance
            if d >= 0:
                assert sc[k] <= d + 1e-6
                gaps.append(d - sc[k])
            else:
                touching += 1
                assert sc[k] <= 0.0
    gaps = np.array(gaps)
    assert touching > 5 and len(gaps) > 80
    # measured mean gap 17 / 13 / 16 mm (panda / ur5 / xarm7), 90th percentile <= 32 mm
    assert float(np.mean(gaps)) < 0.025
    assert float(np.percentile(gaps, 90)) < 0.045


@pytest.mark.parametrize("name", NAMES)
def test_self_clearance_is_a_lower_bound_of_fcl(bodies, name):
    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(12)
    mu = robot.sample(120, rng)
    sc = self_clearance(cover.centers(mu), cover)
    gaps = []
    for k, m in enumerate(mu):
        d = geom.self_distance(m).distance
        if d >= 0:
            assert sc[k] <= d + 1e-6
            gaps.append(d - sc[k])
        else:
            assert sc[k] <= 0.0
    assert len(gaps) > 60 and float(np.mean(gaps)) < 0.04


def test_fcl_collisions_have_nonpositive_clearance(bodies):
    """Obstacles put on the links (FCL: in collision) give every posture clearance <= 0, in
    the dense functions and in ElementClearance."""
    robot, geom, cover = bodies["panda"]
    rng = np.random.default_rng(13)
    mu = robot.sample(30, rng)
    checked = 0
    for k, m in enumerate(mu):
        geom.place(m)
        g = int(rng.integers(len(geom.objects)))
        p = geom.t[g] + geom.R[g] @ geom._centers_obj[g]   # inside the object's hull box
        scene = Scene(parse_obstacles([{"type": "box", "size": [0.02, 0.02, 0.02],
                                        "position": p.tolist()}]))
        if not geom.collides(m, scene, self_collision=False):
            continue
        checked += 1
        assert scene_clearance(cover.centers(m), cover.radius, scene)[0] <= 0.0
        assert ElementClearance(cover, mu[k:k + 1]).scene(scene)[0] <= 0.0
    assert checked >= 15
    mus = robot.sample(300, np.random.default_rng(14))
    colliding = [k for k, m in enumerate(mus) if geom.collides(m)]
    assert len(colliding) >= 3
    ec = ElementClearance(cover, mus)
    assert np.all(ec.self()[colliding] <= 0.0)


# ---------------------------------------------------------------------------- derivatives
@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_centers_jacobian_matches_central_differences(bodies, name):
    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(15)
    h = 1e-6
    for m in robot.sample(3, rng):
        c, J = cover.centers_jacobian(m)
        assert np.allclose(c, cover.centers(m)[0], atol=1e-12)
        fd = np.empty_like(J)
        for j in range(len(m)):
            e = np.zeros(len(m))
            e[j] = h
            fd[:, :, j] = (cover.centers(m + e)[0] - cover.centers(m - e)[0]) / (2 * h)
        assert np.max(np.abs(J - fd)) < 1e-7
        assert np.max(np.abs(J)) > 0.1


@pytest.mark.parametrize("name", ["panda", "ur5", "xarm7"])
def test_the_compiled_centers_jacobian_is_pinocchios(bodies, name):
    """The cover's compiled chain Jacobian (kernels.cover_centers_jacobian) against the one
    from Pinocchio's joint Jacobians, at random postures."""
    robot, geom, cover = bodies[name]
    assert cover._kin is not None
    for m in robot.sample(5, np.random.default_rng(18)):
        c, J = cover._compiled_jacobian(m)
        cp, Jp = cover._pinocchio_jacobian(m)
        assert np.max(np.abs(c - cp)) < 1e-12
        assert np.max(np.abs(J - Jp)) < 1e-12


def test_centers_agree_with_the_geometry_placements(bodies):
    robot, geom, cover = bodies["xarm7"]
    m = robot.sample(1, np.random.default_rng(16))[0]
    R, t = geom.placements(m)
    c = cover.centers(m)[0]
    for p in range(cover.size):
        g = cover.obj[p]
        obj_local = geom._rot[g].T @ (cover.local[p] - geom._trans[g])
        assert np.allclose(c[p], R[g] @ obj_local + t[g], atol=1e-12)


# ---------------------------------------------------------------------------- all elements
def test_element_clearance_equals_the_dense_clearance(bodies, tmp_path):
    robot, geom, cover = bodies["panda"]
    rng = np.random.default_rng(17)
    mu = robot.sample(400, rng)
    ec = ElementClearance(cover, mu)
    assert ec.centers.shape == (400, cover.size, 3)
    assert np.allclose(ec.centers, cover.centers(mu), atol=1e-6)
    trimesh.creation.icosphere(radius=0.1).export(tmp_path / "ball.stl")
    raw = random_obstacles(rng, 10, low=0.3) + [
        {"type": "mesh", "file": str(tmp_path / "ball.stl"), "position": [0.4, 0.2, 0.4]},
        {"type": "mesh", "file": str(tmp_path / "ball.stl"), "convex": True,
         "position": [0.3, -0.3, 0.5]}]
    dense_c = cover.centers(mu)
    for obstacles in (raw[:10], raw):
        scene = Scene(parse_obstacles(obstacles))
        dense = scene_clearance(dense_c, cover.scene_radius, scene)  # the base left out
        exact = ec.scene(scene, cutoff=math.inf)
        assert np.max(np.abs(exact - dense)) < 1e-5
        assert np.all(exact <= dense + 1e-9)  # the float32 guard keeps it a lower bound
        cut = float(np.quantile(dense, 0.6))
        clipped = ec.scene(scene, cutoff=cut)
        assert np.max(np.abs(clipped - np.minimum(dense, cut))) < 1e-5
        assert np.any(dense < 0) and np.sum(dense > cut + 1e-3) > 50
    assert np.all(np.isinf(ec.scene(Scene([]))))
    s = ec.self()
    assert ec.self() is s
    assert np.max(np.abs(s - self_clearance(dense_c, cover))) < 1e-5
    assert np.all(s <= self_clearance(dense_c, cover) + 1e-9)


def test_functions_without_obstacles_or_pairs(bodies):
    robot, _, cover = bodies["panda"]
    c = cover.centers(robot.sample(3, np.random.default_rng(0)))
    assert np.all(np.isinf(scene_clearance(c, cover.radius, Scene([]))))
    assert sphere_distances(c, cover.radius, Scene([])).shape == (3, cover.size, 0)
    robot2 = Robot.from_file(ROBOTS / "planar2.yaml")  # two links: no self pairs
    cov2 = sphere_cover(robot2.collision_geometry)
    assert len(cov2.self_pairs) == 0
    c2 = cov2.centers(robot2.sample(4, np.random.default_rng(0)))
    assert np.all(np.isinf(self_clearance(c2, cov2)))
    assert np.all(np.isinf(ElementClearance(cov2, robot2.sample(4, np.random.default_rng(1))
                                            ).self()))


# ---------------------------------------------------------------------------- compiled cover
@pytest.mark.parametrize("name", NAMES)
def test_compiled_centers_equal_pinocchio_placements(bodies, name):
    """The compiled chain (cortical.kernels.cover_centers) against Pinocchio's forward
    kinematics: joint placements and sphere centres at random postures, one and many."""
    robot, geom, cover = bodies[name]
    assert cover._kin is not None
    mu = robot.sample(6, np.random.default_rng(40))
    R, t, c = cover.poses_and_centers(mu)
    data = geom.model.createData()
    for k, m in enumerate(mu):
        pin.forwardKinematics(geom.model, data, robot.configuration(m))
        for j in range(geom.model.njoints):
            assert np.allclose(R[k, j], data.oMi[j].rotation, atol=1e-12)
            assert np.allclose(t[k, j], data.oMi[j].translation, atol=1e-12)
        one = cover.centers_at(m)
        assert np.allclose(one, c[k], atol=1e-12)
        assert np.allclose(one, cover.centers(m)[0], atol=1e-12)
        gaps = cover.self_gaps(one)
        sp = cover.self_pairs
        ref = (np.linalg.norm(one[sp[:, 0]] - one[sp[:, 1]], axis=1)
               - cover.radius[sp[:, 0]] - cover.radius[sp[:, 1]])
        assert np.allclose(gaps, ref, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_chain_places_objects_and_point_jacobians_as_pinocchio(bodies, name):
    """SphereCover.place_objects and point_jacobian (the compiled chain) against the
    geometry's Pinocchio placement and point Jacobian, and the Jacobian against central
    differences of the placed point."""
    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(43)
    for m in robot.sample(3, rng):
        R, t = geom.placements(m)
        cover.place_objects(m, range(len(geom.objects)))
        for g, obj in enumerate(geom.objects):
            assert np.allclose(obj.getRotation(), R[g], atol=1e-12)
            assert np.allclose(obj.getTranslation(), t[g], atol=1e-12)
        for g in rng.choice(len(geom.objects), 4, replace=False):
            local = rng.uniform(-0.05, 0.05, 3)
            p = R[g] @ local + t[g]
            J = cover.point_jacobian(m, int(g), p)
            assert np.allclose(J, geom.point_jacobian(m, int(g), p), atol=1e-12)
            h, fd = 1e-6, np.empty_like(J)
            for j in range(len(m)):
                e = np.zeros(len(m))
                e[j] = h
                (Rp, tp), (Rm, tm) = geom.placements(m + e), geom.placements(m - e)
                fd[:, j] = ((Rp[g] @ local + tp[g]) - (Rm[g] @ local + tm[g])) / (2 * h)
            assert np.max(np.abs(J - fd)) < 1e-7
    m = robot.sample(1, rng)[0]
    cover.place_objects(m, (0,))
    geom.place(m)  # every object placed anew after place_objects
    R, t = geom.placements(m)
    assert np.allclose(geom.objects[0].getTranslation(), t[0], atol=1e-12)


SLIDER = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="carriage">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/><origin xyz="0 0 0.1" rpy="0.3 0 0"/>
    <axis xyz="0.6 0 0.8"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="turn" type="continuous">
    <parent link="carriage"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 1 1"/>
  </joint>
  <link name="hand"/>
  <joint name="hand_joint" type="fixed">
    <parent link="arm"/><child link="hand"/><origin xyz="0.4 0 0"/>
  </joint>
</robot>
"""


def test_compiled_centers_with_prismatic_and_continuous_joints(tmp_path):
    """A prismatic joint on an unaligned axis and a continuous joint (Pinocchio's (cos, sin)
    coordinates): the compiled chain against Pinocchio's forward kinematics."""
    (tmp_path / "slider.urdf").write_text(SLIDER)
    (tmp_path / "slider.yaml").write_text("name: slider\nurdf: slider.urdf\n"
                                          "joints: [slide, turn]\nend_effector: hand\n")
    robot = Robot.from_file(tmp_path / "slider.yaml")
    cover = sphere_cover(robot.collision_geometry)
    assert cover._kin is not None and cover._kin[3].any()  # a prismatic joint in the chain
    mu = np.array([[0.4, 2.9], [-0.3, -2.0], [0.1, 0.7]])
    _, _, c = cover.poses_and_centers(mu)
    for k, m in enumerate(mu):
        ref = cover._joint_poses_pinocchio(m[None])
        placed = (np.einsum("pab,pb->pa", ref[0][0, cover.joint], cover.local)
                  + ref[1][0, cover.joint])
        assert np.allclose(cover.centers_at(m), placed, atol=1e-12)
        assert np.allclose(c[k], placed, atol=1e-12)
    assert np.ptp(c[:, cover.obj == 1, :], axis=0).max() > 0.1  # the carriage moved
    geom = robot.collision_geometry
    for m in mu:
        for g in range(len(geom.objects)):
            p = geom.placements(m)[1][g]
            assert np.allclose(cover.point_jacobian(m, g, p), geom.point_jacobian(m, g, p),
                               atol=1e-12)


# ---------------------------------------------------------------------------- culled checks
def _segments(robot, rng, count: int, samples: int = 80) -> list[np.ndarray]:
    """Straight joint-space segments between random postures, (samples, N) each."""
    out = []
    for _ in range(count):
        a, b = robot.sample(2, rng)
        out.append(a + np.linspace(0.0, 1.0, samples)[:, None] * (b - a))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_check_with_the_cover_equals_the_plain_check(bodies, name, tmp_path):
    """check_postures with the sphere cover choosing the pairs python-fcl measures gives the
    report of measuring every pair at every posture: the contacts (times and pairs), the
    smallest clearances with their time and pair. Random segments through a scene of
    primitives and meshes, most of them colliding with it or with the robot itself (the UR5
    has object pairs the cover leaves out)."""
    from cortical.check import check_postures

    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(42)
    trimesh.creation.icosphere(radius=0.08).export(tmp_path / "ball.stl")
    scene = Scene(parse_obstacles(random_obstacles(rng, 6, low=0.2) + [
        {"type": "mesh", "file": str(tmp_path / "ball.stl"), "position": [0.4, 0.2, 0.4]}]))
    hits = self_hits = clean = 0
    for P in _segments(robot, rng, 8):
        times = np.linspace(0.0, 2.0, len(P))
        for sc in (scene, None):
            plain = check_postures(geom, sc, times, P)
            culled = check_postures(geom, sc, times, P, cover=cover)
            assert culled.keys() == plain.keys()
            for key, value in plain.items():
                if isinstance(value, float):
                    assert culled[key] == pytest.approx(value, abs=1e-9), key
                else:
                    assert culled[key] == value, key
            hits += bool(plain["collisions"])
            self_hits += bool(plain["self_collisions"])
            clean += plain["ok"]
            quick = check_postures(geom, sc, times, P, cover=cover, clearance=False)
            for key in ("ok", "collisions", "self_collisions"):
                assert quick[key] == plain[key], key
            assert quick["min_clearance"] <= plain["min_clearance"] + 1e-9
            assert quick["min_self_clearance"] <= plain["min_self_clearance"] + 1e-9
    assert hits >= 3 and self_hits >= 1 and clean >= 1  # the cases this test is about


def test_check_trajectory_uses_the_known_cover(bodies):
    """check_trajectory takes the cover a planner built (known_cover) and reports the same as
    with none (cover=False)."""
    from cortical.check import check_trajectory
    from cortical.clearance import known_cover
    from cortical.trajectory import Trajectory

    robot, geom, cover = bodies["panda"]
    assert known_cover(geom) is cover
    assert known_cover(RobotGeometry(robot)) is None  # a new geometry: nothing built yet
    ready = robot.postures["ready"]
    folded = np.array([-0.29, 1.04, -1.56, -2.92, -0.55, 0.73, -2.37])
    traj = Trajectory(np.array([0.0, 1.0]), np.array([ready, folded]), robot.joint_names)
    fast, plain = check_trajectory(geom, None, traj), check_trajectory(geom, None, traj,
                                                                       cover=False)
    assert not fast.ok and fast.self_collisions == plain.self_collisions
    assert fast.min_self_clearance == pytest.approx(plain.min_self_clearance, abs=1e-9)
    assert fast.min_self_clearance_time == plain.min_self_clearance_time


@pytest.mark.parametrize("name", NAMES)
def test_self_touching_equals_the_exact_self_distance_sign(bodies, name):
    """check.self_touching (python-fcl only where the cover's bounds are <= 0) against the sign
    of the geometry's exact self distance, on random postures (many of them in contact)."""
    from cortical.check import self_touching

    robot, geom, cover = bodies[name]
    mu = robot.sample(150, np.random.default_rng(45))
    exact = np.array([geom.self_distance(m).distance <= 0 for m in mu])
    assert np.array_equal(self_touching(cover, mu), exact)
    assert 5 <= exact.sum() <= len(mu) - 5  # both answers occur


def test_compiled_primitive_distances_equal_the_numpy_functions():
    """sphere_distances' kernel (kernels.primitive_distances) against obstacle_distance per
    obstacle, for every primitive kind, rotated and placed, points inside and outside; float32
    centres keep the numpy path."""
    rng = np.random.default_rng(46)
    scene = Scene(parse_obstacles(random_obstacles(rng, 12, reach=0.5, low=-0.3)))
    at = np.array([ob.position for ob in scene.obstacles])
    c = at[rng.integers(0, len(at), (40, 30))] + rng.normal(0.0, 0.1, (40, 30, 3))
    r = rng.uniform(0.0, 0.1, 30)
    got = sphere_distances(c, r, scene)
    ref = np.stack([obstacle_distance(c, ob) - r for ob in scene.obstacles], axis=-1)
    assert np.max(np.abs(got - ref)) < 1e-12
    assert 0.002 < np.mean(ref < -r[None, :, None]) < 0.5  # centres inside obstacles too
    low = sphere_distances(c.astype(np.float32), r.astype(np.float32), scene)
    assert low.dtype == np.float32 and np.max(np.abs(low - ref)) < 1e-5


@pytest.mark.parametrize("name", ("panda", "ur5"))
def test_navigation_scene_confirmation_equals_the_exact_distance(bodies, name):
    """The navigation checker's exact scene confirmation (python-fcl only for the pairs whose
    sphere bound is below the clearance asked, objects placed from the compiled chain)
    against python-fcl's scene distance on Pinocchio's placement, at random postures near a
    scene of primitives; the answers differ at most within 1 nm of the clearance."""
    from cortical.navigation import _TIE, _Checker

    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(47)
    scene = Scene(parse_obstacles(random_obstacles(rng, 8, low=0.1)))
    checker = _Checker(cover, scene, 0.02)
    mu = robot.sample(120, rng)
    c = cover.centers(mu)
    blocked = 0
    for need in (0.0, 0.02, 0.05):
        got = checker._scene_exact(mu, sphere_distances(c, cover.radius, scene, cutoff=need),
                                   need)
        d = np.array([geom.scene_distance(m, scene).distance for m in mu])
        tie = np.abs(d - need) <= _TIE
        assert np.array_equal(got[~tie], d[~tie] >= need)
        blocked += int((~got).sum())
    assert 10 <= blocked <= 3 * len(mu) - 10  # both answers occur
