"""benchmarks/bench_mbm.py: the independent mesh check against the toolkit's collision model,
and the resampling of paths it checks."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from cortical.moveit import read_request, read_scene
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles

ROOT = Path(__file__).resolve().parents[1]
MBM = ROOT / "tests" / "fixtures" / "mbm"
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_mbm import CHECK_STEP, MeshCheck, resample  # noqa: E402


@pytest.fixture(scope="module")
def mbm_panda():
    return Robot.from_file(ROOT / "robots" / "panda_mbm.yaml")


def test_resample_keeps_the_ends_and_the_step():
    path = np.array([[0.0, 0.0], [0.5, -0.2], [0.5, 0.3]])
    dense = resample(path, CHECK_STEP)
    assert np.array_equal(dense[0], path[0]) and np.allclose(dense[-1], path[-1])
    assert np.max(np.abs(np.diff(dense, axis=0))) <= CHECK_STEP + 1e-12


def test_mesh_check_agrees_with_the_toolkit(mbm_panda):
    geometry = mbm_panda.collision_geometry
    pairs = {frozenset((geometry.links[a], geometry.links[b])) for a, b in geometry.self_pairs}
    scene = Scene(read_scene(MBM / "table_pick_scene0001.yaml").obstacles)
    req = read_request(MBM / "table_pick_request0001.yaml", mbm_panda)
    mesh = MeshCheck(mbm_panda, scene, pairs)
    for q in (req.start, req.goal_joints):
        assert mesh.collides(q) == [] and geometry.collides(q, scene) == []
    # a ball around the hand: both models see it
    hand = mbm_panda.hand_position(req.start)
    ball = Scene(parse_obstacles([{"type": "sphere", "radius": 0.05,
                                   "position": [float(v) for v in hand]}]))
    mesh = MeshCheck(mbm_panda, ball, pairs)
    assert ("panda_hand", "obstacles[0] (sphere)") in mesh.collides(req.start)
    assert geometry.collides(req.start, ball)
