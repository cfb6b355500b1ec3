"""The compiled bridge (cortical.bridge.connect): planar3 through the gap between two walls and
a Panda into a shelf; every dense posture of its path clear for python-fcl, the same path for
the same seed, no path to a goal enclosed in joint space."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.bridge import Funnel, connect
from cortical.clearance import sphere_cover
from cortical.collide import CollisionCore
from cortical.navigation import segment_postures
from cortical.scene import Scene, parse_obstacles

# planar3 (unit links): the hand starts right of two walls at x = 0.6 (y in [0.25, 0.85] and
# [1.5, 2.7]); the goal puts it left of them, at (0.04, 1.77)
WALLS = [{"type": "box", "size": [0.1, 1.2, 0.3], "position": [0.6, 2.1, 0.0]},
         {"type": "box", "size": [0.1, 0.6, 0.3], "position": [0.6, 0.55, 0.0]}]
PLANAR_GOAL = np.array([0.072, 1.795, 0.432])


def _dense(path: np.ndarray) -> np.ndarray:
    return np.vstack([segment_postures(a, b, 0.01)
                      for a, b in zip(path[:-1], path[1:], strict=True)])


def _clear(geometry, scene, path) -> bool:
    return not any(geometry.collides(q, scene) for q in _dense(path))


@pytest.fixture(scope="module")
def planar(planar3):
    geometry = planar3.collision_geometry
    cover = sphere_cover(geometry)
    return planar3, geometry, cover, Scene(parse_obstacles(WALLS))


def test_planar3_gets_between_the_walls_on_a_path_python_fcl_finds_clear(planar):
    robot, geometry, cover, scene = planar
    core = CollisionCore(cover, scene)
    start = robot.postures["home"]
    assert not geometry.collides(PLANAR_GOAL, scene)
    # the straight motion crosses a wall
    assert not core.motion(start, PLANAR_GOAL, 0.01, 0.01).free
    path, info = connect(core, [start], [PLANAR_GOAL], robot.lower, robot.upper,
                         clearance=0.01, seed=0)
    assert info.joined and info.exact_clear and info.rounds > 1
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], PLANAR_GOAL)
    assert np.all(path >= robot.lower) and np.all(path <= robot.upper)
    assert _clear(geometry, scene, path)
    # the clearance asked holds on every dense posture (python-fcl)
    assert all(core.decide(_dense(path), 0.01).clear)


def test_the_same_seed_gives_the_same_path(planar):
    robot, _, cover, scene = planar
    core = CollisionCore(cover, scene)
    args = (core, [robot.postures["home"]], [PLANAR_GOAL], robot.lower, robot.upper)
    a, ia = connect(*args, clearance=0.01, seed=5)
    b, ib = connect(*args, clearance=0.01, seed=5)
    np.testing.assert_array_equal(a, b)
    assert (ia.rounds, ia.nodes, ia.extensions) == (ib.rounds, ib.nodes, ib.extensions)
    c, _ = connect(*args, clearance=0.01, seed=6)
    assert c is not None


def test_several_starts_and_goals_join_one_of_each(planar):
    robot, geometry, cover, scene = planar
    core = CollisionCore(cover, scene)
    starts = np.array([robot.postures["home"], [0.2, 1.0, 1.0]])
    goals = np.array([PLANAR_GOAL, PLANAR_GOAL + [0.05, 0.0, 0.0]])
    path, info = connect(core, starts, goals, robot.lower, robot.upper, seed=1)
    np.testing.assert_array_equal(path[0], starts[info.start])
    np.testing.assert_array_equal(path[-1], goals[info.goal])
    assert _clear(geometry, scene, path)


def test_no_path_to_a_goal_enclosed_in_joint_space(planar):
    """A post 0.3 m out at 45 degrees stops the first link between joint 1 at 0 (the start)
    and at 1.2 (the goal): no path, whatever the other joints do."""
    robot, geometry, cover, _ = planar
    post = Scene(parse_obstacles([{"type": "box", "size": [0.06, 0.06, 0.3],
                                   "position": [0.3, 0.3, 0.0]}]))
    start = robot.postures["home"]
    goal = np.array([1.2, 0.6, 0.6])
    assert not geometry.collides(start, post) and not geometry.collides(goal, post)
    path, info = connect(CollisionCore(cover, post), [start], [goal], robot.lower, robot.upper,
                         clearance=0.0, rounds=600, seed=0)
    assert path is None and not info.joined and info.rounds == 600
    assert info.sphere_blocked > 0


def test_a_clearance_must_be_a_number_or_a_funnel(planar):
    robot, _, cover, scene = planar
    core = CollisionCore(cover, scene)
    with pytest.raises(TypeError, match="funnel"):
        connect(core, [robot.postures["home"]], [PLANAR_GOAL], robot.lower, robot.upper,
                clearance=lambda q: 0.01)
    f = Funnel(0.02, PLANAR_GOAL[None], np.array([0.005]), 0.5)
    np.testing.assert_allclose(f(np.vstack([PLANAR_GOAL, PLANAR_GOAL + 1.0])), [0.005, 0.02])


# the Panda: a shelf built around the hand of a goal posture (a board below, one above, a back)
PANDA_GOAL = np.array([0.0, 0.5, 0.0, -1.6, 0.0, 2.1, 0.785398])


def _shelf(robot, top: float) -> Scene:
    p = robot.hand_position(PANDA_GOAL)
    boards = [{"type": "box", "size": [0.3, 0.8, 0.02], "position": [p[0] + 0.05, 0.0, p[2] + dz]}
              for dz in (-0.15, top)]
    back = {"type": "box", "size": [0.02, 0.8, 0.5], "position": [p[0] + 0.2, 0.0, p[2]]}
    return Scene(parse_obstacles([*boards, back]))


@pytest.fixture(scope="module")
def shelf(panda):
    geometry = panda.collision_geometry
    return panda, geometry, sphere_cover(geometry)


def test_panda_reaches_into_the_shelf(shelf):
    robot, geometry, cover = shelf
    scene = _shelf(robot, 0.25)
    core = CollisionCore(cover, scene)
    start = robot.postures["ready"]
    assert not geometry.collides(start, scene) and not geometry.collides(PANDA_GOAL, scene)
    assert not core.motion(start, PANDA_GOAL, 0.01, 0.01).free
    funnel = Funnel(0.01, PANDA_GOAL[None], np.array([0.005]), 0.5)
    path, info = connect(core, [start], [PANDA_GOAL], robot.lower, robot.upper,
                         clearance=funnel, seed=0)
    assert info.joined and info.exact_clear and info.escaped == (None, None)
    np.testing.assert_array_equal(path[-1], PANDA_GOAL)
    assert _clear(geometry, scene, path)
    again, _ = connect(core, [start], [PANDA_GOAL], robot.lower, robot.upper,
                       clearance=funnel, seed=0)
    np.testing.assert_array_equal(path, again)


@pytest.mark.parametrize("seed", [0, 1])
def test_panda_leaves_a_goal_whose_spheres_are_in_the_board(shelf, seed):
    """The board 0.2 m above the hand: the goal's spheres sink 7 mm into it, python-fcl finds
    the links 1.3 mm clear. python-fcl decides the first steps out (the escape tree)."""
    robot, geometry, cover = shelf
    scene = _shelf(robot, 0.2)
    core = CollisionCore(cover, scene)
    assert core.least(PANDA_GOAL).scene[0] < 0 < geometry.scene_distance(PANDA_GOAL, scene).distance
    funnel = Funnel(0.01, PANDA_GOAL[None], np.array([0.001]), 0.5)
    path, info = connect(core, [robot.postures["ready"]], [PANDA_GOAL], robot.lower,
                         robot.upper, clearance=funnel, seed=seed)
    assert info.joined and info.escape_motions > 0 and info.exact_postures > 0
    np.testing.assert_array_equal(path[-1], PANDA_GOAL)
    assert _clear(geometry, scene, path)


def test_the_kernels_equal_the_plain_functions(planar):
    """The compiled step check equals the spheres' verdicts (CollisionCore.verdicts) of the
    dense postures after the first, each at its own clearance (an overlap of self spheres
    blocks in the kernel); the compiled funnel equals Funnel's numpy one."""
    from cortical.bridge import _core, _dense, _free, _need

    robot, _, cover, scene = planar
    core = CollisionCore(cover, scene)
    funnel = Funnel(0.01, PLANAR_GOAL[None], np.array([0.002]), 0.5)
    kc, dense = _core(core), _dense(0.2, 0.01)
    rng = np.random.default_rng(0)
    a = rng.uniform(robot.lower, robot.upper, size=(300, 3))
    a[:100] = PLANAR_GOAL + rng.uniform(-0.3, 0.3, size=(100, 3))   # in the funnel
    b = a + rng.uniform(-0.2, 0.2, size=a.shape)
    free = 0
    for x, y in zip(a, b, strict=True):
        n = max(1, int(np.ceil(np.max(np.abs(y - x)) / 0.01)))
        v, _ = _free(x, y, dense.fractions[n, : n + 1], dense.order[n, : n + 1], funnel, kc)
        mu = segment_postures(x, y, 0.01)[1:]
        verdicts = np.array([core.verdicts(q, c)[0] for q, c in zip(mu, funnel(mu),
                                                                      strict=True)])
        assert (v == 0) == (verdicts == 0).all()
        assert v == 0 or v in verdicts
        free += v == 0
        assert _need(x, funnel) == pytest.approx(funnel(x)[0], abs=1e-15)
    assert 0 < free < len(a)


def test_spheres_alone_never_ask_python_fcl(planar):
    robot, geometry, cover, scene = planar
    core = CollisionCore(cover, scene)
    path, info = connect(core, [robot.postures["home"]], [PLANAR_GOAL], robot.lower,
                         robot.upper, seed=0, exact_steps=0)
    assert info.exact_motions == 0 and info.escape_motions == 0
    assert path is None or _clear(geometry, scene, path)
