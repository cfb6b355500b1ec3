"""The obstacle field: samples from FCL distances, pruning, cache, exact gradient (issue 4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cortical.fields import Context, sampled_gradient
from cortical.geometry import RobotGeometry
from cortical.obstacles import ObstacleField, repulsion
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles
from cortical.spec import MapSettings
from cortical.training import train

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
MARGIN = 0.2


@pytest.fixture(scope="module")
def setup():
    robot = Robot.from_file(ROBOTS / "planar2.yaml")
    geom = RobotGeometry(robot)
    cmap = train(robot, MapSettings(elements=200, postures=2000, epochs=5, seed=0))
    # a sphere in the plane of the arm, inside its workspace
    scene = Scene(parse_obstacles([{"type": "sphere", "radius": 0.15,
                                    "position": [0.9, 0.9, 0.0]}]))
    return robot, geom, cmap, scene


def _ctx(mu):
    return Context(t=0.0, mu=mu, virtual_target=np.zeros(3), start=mu)


def test_repulsion_zero_beyond_margin_and_c1():
    d = np.array([-0.1, 0.0, 0.02, 0.05, 0.07, 1.0])
    v, s = repulsion(d, 0.05)
    assert np.all(v[3:] == 0) and np.all(s[3:] == 0)
    assert np.all(np.diff(v[:4]) < 0)              # grows as the distance shrinks
    assert v[1] == pytest.approx(0.5) and s[1] == pytest.approx(-1 / 0.05)
    assert np.isfinite(v[0]) and v[0] > v[1]        # finite and growing in penetration
    h = 1e-7
    vp, _ = repulsion(0.03 + h, 0.05)
    vm, _ = repulsion(0.03 - h, 0.05)
    assert (vp - vm) / (2 * h) == pytest.approx(repulsion(0.03, 0.05)[1], rel=1e-5)


def test_samples_match_brute_force_distances(setup):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN).prepare(cmap)
    brute = np.array([geom.scene_distance(m, scene).distance for m in cmap.motor])
    expected = repulsion(brute, MARGIN)[0]
    assert np.allclose(field.values, expected, atol=1e-9)
    far = brute >= MARGIN
    assert far.any() and (~far).any()
    assert np.all(field.values[far] == 0.0)         # zero beyond the margin
    assert np.all(field.values[~far] > 0.0)
    # pruning skipped the queries of elements the bounds put beyond the margin
    assert field.stats["near"] < cmap.size
    assert field.stats["queries"] <= field.stats["near"]


@pytest.mark.parametrize("order", [0, 1])
def test_field_zero_beyond_margin_on_the_map(setup, order):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN, order=order, variance=None).prepare(cmap)
    mu = np.array([-0.4, 0.3])  # arm stretched along x, far from the sphere
    assert geom.scene_distance(mu, scene).distance > MARGIN + 0.3
    code = cmap.population_code(mu)
    v, g = field.map_value_and_gradient(cmap, mu, code, _ctx(mu))
    assert v < 1e-9 and np.linalg.norm(g) < 1e-6
    ve, ge = field.exact(robot, mu, _ctx(mu))
    assert ve == 0.0 and not ge.any()


def test_exact_gradient_matches_finite_differences_and_points_away(setup):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN)
    rng = np.random.default_rng(4)
    checked = 0
    for mu in robot.sample(200, rng):
        d = geom.scene_distance(mu, scene).distance
        if not 0.01 < d < MARGIN - 0.01:
            continue
        v, g = field.exact(robot, mu, _ctx(mu))
        h = 1e-6
        fd = np.array([(field.exact(robot, mu + e, None)[0] - field.exact(robot, mu - e, None)[0])
                       / (2 * h) for e in np.eye(2) * h])
        assert np.allclose(g, fd, atol=1e-4 * max(1.0, np.abs(fd).max()))
        step = -1e-3 * g / np.linalg.norm(g)       # descending the field ...
        assert geom.scene_distance(mu + step, scene).distance > d  # ... moves away
        checked += 1
    assert checked >= 5


@pytest.mark.parametrize("order,variance", [(0, None), (1, None), (0, "auto"), (1, "auto")])
def test_map_gradient_points_away_from_the_obstacle(setup, order, variance):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN, order=order, variance=variance).prepare(cmap)
    rng = np.random.default_rng(5)
    checked = agree = 0
    for mu in robot.sample(400, rng):
        d = geom.scene_distance(mu, scene).distance
        if not 0.0 < d < MARGIN - 0.05:
            continue
        code = cmap.population_code(mu)
        _, g = field.map_value_and_gradient(cmap, mu, code, None)
        if order == 0 and variance is None:  # the paper's eq. 4 / 7 exactly
            _, g0 = sampled_gradient(field.samples(cmap, code.index[0], None), cmap, mu, code)
            assert np.allclose(g, g0)
        _, ge = field.exact(robot, mu, None)
        if np.linalg.norm(g) < 1e-9:
            continue
        checked += 1
        agree += float(g @ ge) > 0   # the map's descent direction increases the distance
    assert checked >= 10
    assert agree / checked >= 0.8, agree / checked


def test_cache_is_written_atomically_and_reused(setup, tmp_path):
    robot, geom, cmap, scene = setup
    first = ObstacleField(geom, scene, margin=MARGIN, cache_dir=tmp_path).prepare(cmap)
    files = list(tmp_path.glob("obstacles-*.npz"))
    assert len(files) == 1 and not first.stats["cached"]
    assert not list(tmp_path.glob(".*.tmp"))
    second = ObstacleField(geom, scene, margin=MARGIN, cache_dir=tmp_path).prepare(cmap)
    assert second.stats["cached"] and np.array_equal(second.values, first.values)
    # another margin or another scene is another key
    ObstacleField(geom, scene, margin=0.1, cache_dir=tmp_path).prepare(cmap)
    moved = Scene(parse_obstacles([{"type": "sphere", "radius": 0.15,
                                    "position": [0.9, 1.0, 0.0]}]))
    ObstacleField(geom, moved, margin=MARGIN, cache_dir=tmp_path).prepare(cmap)
    assert len(list(tmp_path.glob("obstacles-*.npz"))) == 3
    # a damaged cache file is recomputed, not trusted
    files[0].write_bytes(b"garbage")
    third = ObstacleField(geom, scene, margin=MARGIN, cache_dir=tmp_path).prepare(cmap)
    assert not third.stats["cached"] and np.array_equal(third.values, first.values)


def test_lazy_mode_computes_only_what_is_asked(setup):
    robot, geom, cmap, scene = setup
    full = ObstacleField(geom, scene, margin=MARGIN).prepare(cmap)
    lazy = ObstacleField(geom, scene, margin=MARGIN, lazy=True).prepare(cmap)
    idx = np.array([[3, 7, 11], [7, 50, 199]])
    assert np.array_equal(lazy.samples(cmap, idx, None), full.values[idx])
    assert lazy.stats["computed"] == 5
    assert np.isnan(lazy.values).sum() == cmap.size - 5


def test_bad_margin_is_a_spec_error(setup):
    from cortical.errors import SpecError

    robot, geom, cmap, scene = setup
    with pytest.raises(SpecError, match="margin"):
        ObstacleField(geom, scene, margin=0.0)


@pytest.mark.parametrize("order,variance", [(0, None), (1, None), (1, "auto"), (0, 0.02)])
def test_map_gradient_matches_finite_differences_of_the_map_field(setup, order, variance):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN, order=order, variance=variance,
                          neighbours=cmap.size).prepare(cmap)
    rng = np.random.default_rng(6)

    def value(m):
        return field.map_value_and_gradient(cmap, m, cmap.population_code(m), None)[0]

    checked = 0
    for mu in robot.sample(60, rng):
        v, g = field.map_value_and_gradient(cmap, mu, cmap.population_code(mu), None)
        if v < 1e-4:
            continue
        h = 1e-6
        fd = np.array([(value(mu + e) - value(mu - e)) / (2 * h) for e in np.eye(2) * h])
        assert np.allclose(g, fd, rtol=1e-4, atol=1e-6 * max(1.0, np.abs(fd).max()))
        checked += 1
    assert checked >= 5


def test_evaluate_exact_skips_the_build(setup):
    robot, geom, cmap, scene = setup
    field = ObstacleField(geom, scene, margin=MARGIN, evaluate="exact").prepare(cmap)
    assert field.stats["queries"] == 0 and field.stats["evaluate"] == "exact"
