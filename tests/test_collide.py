"""The compiled collision core (cortical.collide) against the numpy sphere functions, the
navigation's checker and python-fcl."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import test_clearance
import trimesh
from test_clearance import random_obstacles  # seeded primitives of every kind

from cortical.clearance import scene_clearance, self_clearance, sphere_cover, sphere_distances
from cortical.collide import (
    CLEAR,
    SCENE,
    SELF,
    Checker,
    CollisionCore,
    coarse_to_fine,
    motion_fractions,
)
from cortical.navigation import _Checker, segment_postures
from cortical.scene import Scene, parse_obstacles

NAMES = ("panda", "ur5")
bodies = test_clearance.bodies  # the module-scoped fixture: name -> (robot, geometry, cover)


def numpy_verdicts(cover, scene, mu, need):
    """The sphere verdicts from the numpy functions: SCENE, else SELF, else CLEAR."""
    c = cover.centers(mu)
    sc = scene_clearance(c, cover.scene_radius, scene)
    return np.where(sc < need, SCENE, np.where(self_clearance(c, cover) <= 0, SELF, CLEAR))


# ---------------------------------------------------------------------------- numpy agreement
@pytest.mark.parametrize("name", NAMES)
def test_least_clearances_and_verdicts_equal_the_numpy_functions(bodies, name):
    """Least scene clearance (cover.scene_radius: the static base left out) and self gap to
    1e-9 m, and the verdicts at four clearances identical, over scenes of every primitive
    kind, some reaching below the base plane."""
    robot, _, cover = bodies[name]
    rng = np.random.default_rng(101)
    seen = np.zeros(3, int)
    for _ in range(6):
        scene = Scene(parse_obstacles(random_obstacles(rng, 12, low=-0.2)))
        core = CollisionCore(cover, scene)
        mu = robot.sample(300, rng)
        c = cover.centers(mu)
        got = core.least(mu)
        assert np.max(np.abs(got.scene - scene_clearance(c, cover.scene_radius, scene))) < 1e-9
        assert np.max(np.abs(got.self - self_clearance(c, cover))) < 1e-9
        for need in (0.0, 0.005, 0.02, 0.1):
            v = core.verdicts(mu, need)
            assert np.array_equal(v, numpy_verdicts(cover, scene, mu, need))
            seen += np.bincount(v, minlength=3)
    assert np.all(seen > 50)  # every verdict occurs


def test_without_obstacles_or_self_pairs(bodies):
    robot, _, cover = bodies["panda"]
    mu = robot.sample(50, np.random.default_rng(102))
    core = CollisionCore(cover, Scene(()))
    got = core.least(mu)
    assert np.all(np.isinf(got.scene))
    assert np.array_equal(got.self, self_clearance(cover.centers(mu), cover))
    assert set(np.unique(core.verdicts(mu, 0.05))) <= {CLEAR, SELF}


def test_static_base_is_left_out_of_the_scene(bodies):
    """A plate through the base (touching the static base object at every posture) blocks
    nothing by itself, as with cover.scene_radius and geometry.scene_distance."""
    robot, geom, cover = bodies["panda"]
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.4, 0.4, 0.02],
                                    "position": [0.0, 0.0, 0.0]}]))
    assert geom.static_contacts(scene)
    mu = robot.sample(200, np.random.default_rng(103))
    got = CollisionCore(cover, scene).least(mu).scene
    want = scene_clearance(cover.centers(mu), cover.scene_radius, scene)
    assert np.max(np.abs(got - want)) < 1e-9
    assert np.mean(got > 0) > 0.5
    assert np.all(scene_clearance(cover.centers(mu), cover.radius, scene) < 0)


# ---------------------------------------------------------------------------- python-fcl
@pytest.mark.parametrize("name", NAMES)
def test_no_posture_called_clear_is_in_contact(bodies, name):
    """Thousands of random postures among 30 primitives: every one the spheres call clear (and
    every one the checker calls clear) is free for python-fcl; the checker's answer at
    clearance 0 is python-fcl's wherever fcl is not at a touching tie."""
    robot, geom, cover = bodies[name]
    rng = np.random.default_rng(104)
    scene = Scene(parse_obstacles(random_obstacles(rng, 30, low=0.05)))
    checker = Checker(cover, scene, 0.0)
    mu = robot.sample(2500, rng)
    v = checker.core.verdicts(mu, 0.0)
    ok = checker.clear(mu)
    fcl_free = np.array([not geom.collides(m, scene) for m in mu])
    assert not np.any((v == CLEAR) & ~fcl_free)
    assert not np.any(ok & ~fcl_free)
    assert np.sum(~ok & fcl_free) <= 2
    assert 300 < np.sum(v == CLEAR) < len(mu) - 300 and np.sum(~fcl_free) > 300


@pytest.mark.parametrize("name", NAMES)
def test_checker_equals_the_navigation_checker(bodies, name):
    """collide.Checker has navigation._Checker's interface and gives its answers, with and
    without the exact decision, at the default and at other clearances."""
    robot, _, cover = bodies[name]
    for meth in ("clear", "segment_free", "_scene_exact", "__init__"):
        assert (inspect.signature(getattr(Checker, meth)).parameters.keys()
                == inspect.signature(getattr(_Checker, meth)).parameters.keys())
    rng = np.random.default_rng(105)
    scene = Scene(parse_obstacles(random_obstacles(rng, 10, low=0.1)))
    new, old = Checker(cover, scene, 0.02), _Checker(cover, scene, 0.02)
    mu = robot.sample(150, rng)
    differ = 0
    for kw in ({}, {"exact": False}, {"clearance": 0.0}, {"clearance": 0.06}):
        a, b = new.clear(mu, **kw), old.clear(mu, **kw)
        assert np.array_equal(a, b)
        need = kw.get("clearance", 0.02)
        differ += int(np.sum(a != new.core.decide(mu, need, exact=False).clear))
    assert differ > 0  # the exact decision changed some answers
    assert new.postures_checked == old.postures_checked == 4 * len(mu)
    assert new.exact_checked == old.exact_checked > 0


# ---------------------------------------------------------------------------- motions
def test_coarse_to_fine_visits_every_posture_once():
    for n in (1, 2, 3, 7, 8, 33):
        order = coarse_to_fine(n)
        assert sorted(order.tolist()) == list(range(n + 1))
        assert order[0] == 0 and order[1] == n
        if n > 1:
            assert order[2] == n // 2
    s = motion_fractions(np.zeros(3), np.array([0.5, -1.0, 0.2]), 0.1)
    dense = segment_postures(np.zeros(3), np.array([0.5, -1.0, 0.2]), 0.1)
    assert np.array_equal(s[:, None] * np.array([0.5, -1.0, 0.2]), dense)


@pytest.mark.parametrize("name", NAMES)
def test_motion_equals_the_dense_posture_answer(bodies, name):
    """A motion is free iff every dense posture of navigation.segment_postures is clear (the
    navigation checker's answer), and a blocked motion's contact is one of its blocked dense
    postures; navigation's segment_free agrees."""
    robot, _, cover = bodies[name]
    rng = np.random.default_rng(106)
    scene = Scene(parse_obstacles(random_obstacles(rng, 10, low=0.1)))
    new, old = Checker(cover, scene, 0.01), _Checker(cover, scene, 0.01)
    step = 0.05
    outcomes = []
    pool = robot.sample(300, rng)
    for a in pool[new.clear(pool)][:40]:
        b = np.clip(a + rng.uniform(-0.6, 0.6, len(a)), robot.lower, robot.upper)
        dense = segment_postures(a, b, step)
        want = old.clear(dense)
        m = new.core.motion(a, b, step, 0.01)
        assert m.postures == len(dense)
        assert m.free == bool(want.all()) == new.segment_free(a, b, step)
        assert old.segment_free(a, b, step) == m.free
        if not m.free:
            assert not want[m.contact] and m.contact in m.uncleared
            assert m.checked <= len(dense)
        outcomes.append(m.free)
    assert 5 <= sum(outcomes) <= len(outcomes) - 5


def test_motion_finds_a_contact_early(bodies):
    """A wall across the middle of a long motion: found within the first few postures visited
    (the ends, then the middle), where a forward scan would visit half of them."""
    robot, geom, cover = bodies["panda"]
    a = np.array([-1.2, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
    b = a.copy()
    b[0] = 1.2
    geom.place(0.5 * (a + b))
    hand = geom.t[-1]
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.05, 0.5, 1.2],
                                    "position": [float(hand[0]), 0.0, 0.6]}]))
    core = CollisionCore(cover, scene)
    m = core.motion(a, b, 0.02, 0.0)
    assert not m.free and m.postures > 100
    assert m.checked <= 4
    assert core.verdicts(np.vstack([a, b]), 0.0).tolist() == [CLEAR, CLEAR]


# ---------------------------------------------------------------------------- meshes
def test_mesh_obstacles_are_conservative(bodies, tmp_path):
    """A non-convex triangle mesh (an open shelf: three boxes, triangle BVH) and a convex one:
    the core's mesh values agree with python-fcl's sphere-mesh distances (sphere_distances)
    where those are separated, never exceed them, and no posture the spheres clear touches
    the mesh for python-fcl."""
    robot, geom, cover = bodies["panda"]
    parts = [trimesh.creation.box(extents=e, transform=trimesh.transformations.
                                  translation_matrix(p))
             for e, p in (([0.3, 0.02, 0.5], [0, -0.15, 0]), ([0.3, 0.02, 0.5], [0, 0.15, 0]),
                          ([0.3, 0.3, 0.02], [0, 0, 0.1]))]
    trimesh.util.concatenate(parts).export(tmp_path / "shelf.stl")
    trimesh.creation.icosphere(subdivisions=2, radius=0.12).export(tmp_path / "ball.stl")
    scene = Scene(parse_obstacles([
        {"type": "mesh", "file": str(tmp_path / "shelf.stl"), "position": [0.45, 0.1, 0.35],
         "rpy": [0.2, 0.0, 0.5]},
        {"type": "mesh", "file": str(tmp_path / "ball.stl"), "convex": True,
         "position": [-0.3, 0.4, 0.5]}]))
    core = CollisionCore(cover, scene)
    rng = np.random.default_rng(107)
    mu = robot.sample(600, rng)
    got = core.least(mu).scene
    d = sphere_distances(cover.centers(mu), cover.scene_radius, scene)   # python-fcl (K, P, O)
    ref = d.reshape(len(mu), -1).min(axis=1)
    assert np.all(got <= ref + 1e-6)
    sep = ref > 1e-4
    diff = np.abs(got[sep] - ref[sep])   # python-fcl's GJK stops within ~3e-5 m at times
    assert np.max(diff) < 1e-4 and np.median(diff) < 1e-9
    touching = np.array([bool(geom.collides(m, scene, self_collision=False)) for m in mu])
    assert not np.any(touching & (got >= 0.0))
    assert touching.sum() > 20 and (got >= 0).sum() > 100
    # the exact decision: python-fcl's scene distance sign
    exact = core.scene_exact(mu[:150], 0.0)
    want = np.array([geom.scene_distance(m, scene).distance >= -1e-9 for m in mu[:150]])
    assert np.array_equal(exact, want)


def test_the_navigation_finds_the_same_route_with_either_checker(planar3, monkeypatch):
    """navigation.navigate with collide.Checker in place of its _Checker (the one-line switch)
    returns the same route, through the lazy repairs of a wall across the straight way."""
    from cortical import navigation
    from cortical.lateral import lateral_of
    from cortical.task import TargetSpec
    from cortical.training import train

    cmap = train(planar3)
    geometry = planar3.collision_geometry
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.1, 1.2, 0.3],
                                    "position": [0.6, 2.1, 0.0]}]))
    args = (planar3, cmap, lateral_of(cmap)[0], sphere_cover(geometry), geometry, scene,
            planar3.postures["home"], TargetSpec(np.array([0.2, 2.0, 0.0])), planar3.lower,
            planar3.upper)
    old = navigation.navigate(*args, navigation.NavigationSettings(seed=3))
    monkeypatch.setattr(navigation, "_Checker", Checker)
    new = navigation.navigate(*args, navigation.NavigationSettings(seed=3))
    assert old.info["repairs"] > 0
    assert new.info["repairs"] == old.info["repairs"]
    assert np.array_equal(new.postures, old.postures)
