"""Collision geometry and python-fcl distances against analytic values (issue 4)."""

from __future__ import annotations

import math
from pathlib import Path

import fcl
import numpy as np
import pytest

from cortical.errors import SpecError, UnknownKeyError
from cortical.geometry import RobotGeometry, pair_distance
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles, quaternion_to_matrix, rpy_to_matrix

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


@pytest.fixture(scope="module")
def planar2():
    robot = Robot.from_file(ROBOTS / "planar2.yaml")
    return robot, RobotGeometry(robot)


def _sphere(c, r):
    return fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(np.asarray(c, float)))


def _point_box_distance(p, center, R, half):
    """Analytic distance from a point outside a box (centre, rotation, half sizes)."""
    local = R.T @ (p - center)
    return float(np.linalg.norm(np.maximum(np.abs(local) - half, 0.0)))


def test_sphere_sphere_matches_analytic_distance_signed():
    rng = np.random.default_rng(0)
    for _ in range(50):
        c1, c2 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        r1, r2 = rng.uniform(0.05, 0.4, 2)
        d, p1, p2 = pair_distance(_sphere(c1, r1), _sphere(c2, r2))
        expected = np.linalg.norm(c1 - c2) - r1 - r2
        assert d == pytest.approx(expected, abs=1e-6)
        if expected > 0:  # witness points on the spheres' surfaces
            assert np.linalg.norm(p1 - c1) == pytest.approx(r1, abs=1e-6)
            assert np.linalg.norm(p2 - c2) == pytest.approx(r2, abs=1e-6)


def test_sphere_box_matches_analytic_distance_with_rotation():
    rng = np.random.default_rng(1)
    for _ in range(50):
        size = rng.uniform(0.1, 0.6, 3)
        rpy = rng.uniform(-math.pi, math.pi, 3)
        pos = rng.uniform(-0.5, 0.5, 3)
        scene = Scene(parse_obstacles([{"type": "box", "size": size.tolist(),
                                        "position": pos.tolist(), "rpy": rpy.tolist()}]))
        c = pos + rng.normal(size=3) * 0.6
        r = 0.05
        R = rpy_to_matrix(rpy)
        if np.all(np.abs(R.T @ (c - pos)) < size / 2):
            continue  # centre inside: not the analytic case below
        expected = _point_box_distance(c, pos, R, size / 2) - r
        d, _, _ = pair_distance(_sphere(c, r), scene.objects[0])
        if expected > 1e-3:
            assert d == pytest.approx(expected, abs=1e-6)
        # the pruning bound never exceeds the true distance
        assert scene.lower_bound(c[None])[0, 0] - r <= d + 1e-9


def test_sphere_box_penetration_is_signed():
    box = Scene(parse_obstacles([{"type": "box", "size": [1, 1, 1]}])).objects[0]
    d, _, _ = pair_distance(_sphere([0.6, 0, 0], 0.2), box)
    assert d == pytest.approx(-0.1, abs=1e-6)


def test_lower_bound_is_a_lower_bound_for_every_type(tmp_path):
    import trimesh

    trimesh.creation.icosphere(radius=0.2).export(tmp_path / "ball.stl")
    raw = [
        {"type": "box", "size": [0.3, 0.2, 0.1], "position": [0.5, 0, 0], "rpy": [0.3, 0.2, 1]},
        {"type": "sphere", "radius": 0.1, "position": [0, 0.5, 0]},
        {"type": "cylinder", "radius": 0.1, "length": 0.4, "position": [0, 0, 0.5],
         "quaternion": [0.3145, 0.1048, 0.0, 0.9435]},
        {"type": "capsule", "radius": 0.05, "length": 0.3, "position": [-0.5, 0, 0]},
        {"type": "mesh", "file": "ball.stl", "position": [0, -0.5, 0], "convex": True},
    ]
    scene = Scene(parse_obstacles(raw, file=tmp_path / "task.yaml"))
    rng = np.random.default_rng(2)
    for _ in range(40):
        c = rng.uniform(-1, 1, 3)
        lb = scene.lower_bound(c[None])[0]
        for o, obj in enumerate(scene.objects):
            d, _, _ = pair_distance(_sphere(c, 1e-3), obj)
            assert lb[o] - 1e-3 <= d + 1e-6


def test_rpy_and_quaternion_conventions():
    # 90 deg about z: rpy [0, 0, pi/2] == quaternion [x, y, z, w] = [0, 0, sin 45, cos 45]
    Rq = quaternion_to_matrix([0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
    Rr = rpy_to_matrix([0, 0, math.pi / 2])
    assert np.allclose(Rq, Rr)
    assert np.allclose(Rr @ [1, 0, 0], [0, 1, 0])
    # fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll)
    r, p, y = 0.3, -0.4, 1.1
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    assert np.allclose(rpy_to_matrix([r, p, y]), Rz @ Ry @ Rx)


def test_parse_errors_name_file_and_key(tmp_path):
    task = tmp_path / "t.yaml"
    with pytest.raises(UnknownKeyError) as e:
        parse_obstacles([{"type": "sphere", "radius": 0.1}, {"type": "sphere", "radiu": 0.1}],
                        file=task)
    assert e.value.key == "obstacles[1].radiu" and "radius" in e.value.allowed
    assert str(task) in str(e.value) and "did you mean 'radius'" in str(e.value)
    with pytest.raises(SpecError, match=r"obstacles\[0\].type.*unknown obstacle type"):
        parse_obstacles([{"type": "cube", "size": [1, 1, 1]}], file=task)
    with pytest.raises(SpecError, match=r"obstacles\[0\].radius.*positive"):
        parse_obstacles([{"type": "sphere", "radius": -1}], file=task)
    with pytest.raises(SpecError, match=r"obstacles\[0\].size.*3 numbers"):
        parse_obstacles([{"type": "box", "size": [1, 1]}], file=task)
    with pytest.raises(SpecError, match=r"obstacles\[0\].length.*missing"):
        parse_obstacles([{"type": "capsule", "radius": 0.1}], file=task)
    with pytest.raises(SpecError, match="mesh file not found"):
        parse_obstacles([{"type": "mesh", "file": "nothere.stl"}], file=task)
    with pytest.raises(SpecError, match="either 'rpy' or 'quaternion'"):
        parse_obstacles([{"type": "sphere", "radius": 0.1, "rpy": [0, 0, 0],
                          "quaternion": [0, 0, 0, 1]}], file=task)


def test_mesh_obstacle_relative_path_and_fingerprint(tmp_path):
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box(extents=[0.4, 0.4, 0.4]).export(tmp_path / "meshes" / "cube.stl")
    obs = parse_obstacles([{"type": "mesh", "file": "meshes/cube.stl", "position": [1, 0, 0]}],
                          file=tmp_path / "task.yaml")
    assert obs[0].to_dict()["file"] == str((tmp_path / "meshes" / "cube.stl").resolve())
    scene = Scene(obs)
    d, _, _ = pair_distance(_sphere([0.5, 0, 0], 0.1), scene.objects[0])
    assert d == pytest.approx(0.2, abs=1e-6)  # BVH of the triangle mesh
    box = Scene(parse_obstacles([{"type": "box", "size": [0.4, 0.4, 0.4], "position": [1, 0, 0]}]))
    assert box.fingerprint != scene.fingerprint
    same = Scene(parse_obstacles([{"type": "box", "size": [0.4, 0.4, 0.4],
                                   "position": [1.0, 0.0, 0.0], "rpy": [0, 0, 0]}]))
    assert same.fingerprint == box.fingerprint


def test_planar_link_distance_matches_analytic(planar2):
    robot, geom = planar2
    # link1 is a 1.0 x 0.08 x 0.08 box from the base along the arm; a sphere beside it
    scene = Scene(parse_obstacles([{"type": "sphere", "radius": 0.1, "position": [0.5, 0.4, 0]}]))
    for q1 in (-0.3, 0.0, 0.2):
        mu = np.array([q1, -2.0])  # link2 folded down, away from the sphere
        R = rpy_to_matrix([0, 0, q1])
        expected = _point_box_distance(np.array([0.5, 0.4, 0]), R @ [0.5, 0, 0], R,
                                       np.array([0.5, 0.04, 0.04])) - 0.1
        res = geom.scene_distance(mu, scene)
        assert res.link == "link1"
        assert res.distance == pytest.approx(expected, abs=1e-6)
        assert res.obstacle == 0


def test_cutoff_prunes_but_keeps_the_nearest(planar2):
    robot, geom = planar2
    scene = Scene(parse_obstacles([{"type": "sphere", "radius": 0.1, "position": [0.5, 0.4, 0]},
                                   {"type": "box", "size": [0.2, 0.2, 0.2],
                                    "position": [5, 5, 0]}]))
    mu = np.array([0.0, -2.0])
    full = geom.scene_distance(mu, scene)
    near = geom.scene_distance(mu, scene, cutoff=0.5)
    assert near.distance == pytest.approx(full.distance)
    far = geom.scene_distance(mu, scene, cutoff=0.1)  # nearest is 0.26 away: nothing within
    assert far.link is None and far.distance >= 0.1


def test_distance_gradient_matches_finite_differences(planar2):
    robot, geom = planar2
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.3, 0.3, 0.3],
                                    "position": [1.2, 0.9, 0]}]))
    rng = np.random.default_rng(3)
    for mu in robot.sample(10, rng):
        res = geom.scene_distance(mu, scene)
        g = geom.distance_gradient(mu, res)
        h = 1e-6
        fd = np.array([(geom.scene_distance(mu + e, scene).distance
                        - geom.scene_distance(mu - e, scene).distance) / (2 * h)
                       for e in np.eye(2) * h])
        assert np.allclose(g, fd, atol=1e-4)


def test_motion_bound_covers_the_tip(planar2):
    robot, geom = planar2
    # rotating joint 1 by a small angle moves the far corner of link2 by ~ 2.0 * angle
    assert geom.motion_bound(np.array([0.01, 0.0])) >= 0.01 * math.hypot(2.0, 0.04)
    assert geom.motion_bound(np.array([0.0, 0.01])) >= 0.01 * math.hypot(1.0, 0.04)


def test_panda_geometry_fingers_srdf_and_ready_posture():
    robot = Robot.from_file(ROBOTS / "panda.yaml")
    geom = RobotGeometry(robot)
    assert {"panda_leftfinger", "panda_rightfinger", "panda_hand"} <= set(geom.links)
    pairs = {frozenset((geom.links[g], geom.links[h])) for g, h in geom.self_pairs}
    assert frozenset(("panda_hand", "panda_link5")) not in pairs      # SRDF disable_collisions
    assert frozenset(("panda_link6", "panda_link7")) not in pairs     # adjacent
    assert frozenset(("panda_link1", "panda_link7")) in pairs
    ready = robot.postures["ready"]
    assert geom.collides(ready) == []
    assert geom.self_distance(ready).distance > 0.05
    # a folded posture whose link 1 and hand overlap
    folded = np.array([-0.29, 1.04, -1.56, -2.92, -0.55, 0.73, -2.37])
    assert ("panda_link1", "panda_link7") in geom.collides(folded)
    assert geom.self_distance(folded).distance < 0
