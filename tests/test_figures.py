"""Figures: stick geometry against exact kinematics, field snapshots, and valid PNG files."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from cortical.accuracy import evaluate
from cortical.errors import MapError, OutputError, SpecError, TrajectoryError
from cortical.figures import (
    DPI,
    is_planar,
    obstacle_outline,
    plot_errors,
    plot_field,
    plot_map,
    plot_series,
    plot_sticks,
    stick_points,
    target_field_snapshots,
    write_plan_plots,
)
from cortical.map import CorticalMap
from cortical.trajectory import Trajectory

# robots: the session fixtures planar2, planar3 and panda of conftest.py


def sampled_map(robot, M: int, seed: int = 0) -> CorticalMap:
    """A map whose prototypes are exact samples (quick to build, good enough to draw)."""
    motor = robot.sample(M, np.random.default_rng(seed))
    return CorticalMap(motor, robot.observe(motor), 0.01)


def motion(robot, a, b, T=30, duration=2.0, obstacles=()) -> Trajectory:
    s = np.linspace(0, 1, T)
    q = robot.posture(a) + s[:, None] * (robot.posture(b) - robot.posture(a))
    hand = robot.hand_position(q)
    vt = hand[0] + s[:, None] * (hand[-1] - hand[0])
    return Trajectory(np.linspace(0, duration, T), q, robot.joint_names, hand, vt, None,
                      {"targets": [hand[-1].tolist()], "obstacles": list(obstacles)})


def png_size(path: Path) -> tuple[int, int]:
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def png_pixels(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"), dtype=float)


# ---------------------------------------------------------------------------- geometry
def test_stick_points_follow_the_links(planar3, panda):
    pts = stick_points(planar3, np.zeros(3))
    np.testing.assert_allclose(pts, [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], atol=1e-12)
    mu = np.array([np.pi / 2, -np.pi / 2, 0.3])
    pts = stick_points(planar3, mu)
    np.testing.assert_allclose(pts[1], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(pts[2], [1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(pts[-1], planar3.hand_position(mu), atol=1e-12)
    mu = panda.posture("ready")
    pts = stick_points(panda, mu)
    np.testing.assert_allclose(pts[0], 0)
    np.testing.assert_allclose(pts[-1], panda.hand_position(mu), atol=1e-12)
    many = stick_points(panda, np.stack([mu, mu]))
    assert many.shape == (2, *pts.shape)


def test_planarity(planar2, planar3, panda):
    assert is_planar(planar2) and is_planar(planar3)
    assert not is_planar(panda)


def test_obstacle_outline_is_the_rotated_footprint():
    box = {"type": "box", "size": [2.0, 1.0, 0.5], "position": [1, 2, 0], "rpy": [0, 0, np.pi / 2]}
    xy = obstacle_outline(box, 0, (0, 1))
    np.testing.assert_allclose(xy.min(0), [0.5, 1.0], atol=1e-9)
    np.testing.assert_allclose(xy.max(0), [1.5, 3.0], atol=1e-9)
    cyl = {"type": "cylinder", "radius": 0.5, "length": 2.0, "position": [0, 0, 1]}
    xz = obstacle_outline(cyl, 0, (0, 2))
    np.testing.assert_allclose(xz.min(0), [-0.5, 0.0], atol=1e-2)
    np.testing.assert_allclose(xz.max(0), [0.5, 2.0], atol=1e-2)
    with pytest.raises(SpecError, match="unknown obstacle type"):
        obstacle_outline({"type": "torus"}, 3, (0, 1))


def test_target_field_snapshots(planar3):
    cmap = sampled_map(planar3, 100)
    traj = motion(planar3, "home", [0.6, 1.6, 0.4], T=21)
    snaps = target_field_snapshots(cmap, traj)
    assert [t for t, _, _ in snaps] == [0.0, 1.0, 2.0]
    for t, eps, xv in snaps:
        k = int(np.argmin(np.abs(traj.times - t)))
        np.testing.assert_allclose(xv, traj.virtual_target[k])
        np.testing.assert_allclose(eps, 0.5 * np.sum((cmap.sensory[:, :3] - xv) ** 2, 1))
    bare = Trajectory(traj.times, traj.postures, traj.joint_names)
    with pytest.raises(TrajectoryError, match="virtual target"):
        target_field_snapshots(cmap, bare)


# ---------------------------------------------------------------------------- PNG files
def test_map_and_error_figures(planar2, panda, tmp_path):
    cmap = sampled_map(planar2, 120)
    p = plot_map(cmap, planar2, tmp_path / "map.png")
    w, h = png_size(p)
    assert (w, h) == (round(7.6 * DPI), round(6.0 * DPI))
    assert png_pixels(p).std() > 5  # something was drawn
    noisy = CorticalMap(cmap.motor + 0.05, cmap.sensory, 0.02)
    ev = evaluate(noisy, planar2, count=200)
    p = plot_errors(ev, planar2, tmp_path / "errors.png")
    assert png_size(p) == (round(6.4 * DPI), round(5.4 * DPI))
    with pytest.raises(MapError, match="both be"):
        plot_errors({"exact": ev["exact"], "estimate": ev["estimate"][:5]}, planar2,
                    tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()
    # a 3-D arm gets two projections: a wider picture
    pmap = sampled_map(panda, 150)
    p = plot_map(pmap, panda, tmp_path / "panda_map.png")
    assert png_size(p)[0] == round(2 * 6.4 * DPI)
    assert not list(tmp_path.glob(".*.tmp"))


def test_sticks_figure(planar3, panda, tmp_path):
    traj = motion(planar3, "home", [0.3, 1.9, 0.1],
                  obstacles=[{"type": "sphere", "radius": 0.2, "position": [1.5, 1.5, 0]}])
    p = plot_sticks(planar3, traj, tmp_path / "sticks.png")
    assert png_size(p) == (round(6.4 * DPI), round(5.4 * DPI))
    few = plot_sticks(planar3, traj, tmp_path / "few.png", every=29)
    many = plot_sticks(planar3, traj, tmp_path / "many.png", every=1)
    # more stick figures ink more pixels
    assert (png_pixels(many) < 200).sum() > (png_pixels(few) < 200).sum()
    # imported trajectories without hand or virtual target still plot (hand from FK)
    bare = Trajectory(traj.times, traj.postures, traj.joint_names)
    plot_sticks(planar3, bare, tmp_path / "bare.png")
    with pytest.raises(SpecError, match="every"):
        plot_sticks(planar3, traj, tmp_path / "x.png", every=0)
    ptraj = motion(panda, "ready", panda.posture("ready") + 0.3)
    p = plot_sticks(panda, ptraj, tmp_path / "panda.png")
    assert png_size(p)[0] == round(2 * 6.4 * DPI)
    with pytest.raises(TrajectoryError, match="not the robot's"):
        plot_sticks(panda, traj, tmp_path / "x.png")


def test_field_figure(planar3, tmp_path):
    cmap = sampled_map(planar3, 200)
    traj = motion(planar3, "home", [0.3, 1.9, 0.1])
    p = plot_field(cmap, target_field_snapshots(cmap, traj), tmp_path / "field.png", traj)
    w, h = png_size(p)
    assert w == round(3 * 4.6 * DPI) and h == round(4.6 * DPI)
    with pytest.raises(MapError, match="samples"):
        plot_field(cmap, [(0.0, np.zeros(7), np.zeros(3))], tmp_path / "x.png")
    with pytest.raises(SpecError):
        plot_field(cmap, [], tmp_path / "x.png")


def test_series_figure(tmp_path):
    p = plot_series([100, 200, 400], {"mean error [mm]": [3, 2, 1], "p95 [mm]": [6, 4, np.nan]},
                    tmp_path / "s.png", "M [elements]", "error [mm]", logx=True, logy=True,
                    title="error against M")
    assert png_size(p) == (round(6.4 * DPI), round(4.4 * DPI))
    with pytest.raises(SpecError, match="2 values for 3"):
        plot_series([1, 2, 3], {"a": [1, 2]}, tmp_path / "s2.png", "x", "y")


def test_plan_plots(planar3, panda, tmp_path):
    cmap = sampled_map(planar3, 150)
    traj = motion(planar3, "home", [0.3, 1.9, 0.1])
    written = write_plan_plots(planar3, cmap, traj, None, tmp_path)
    assert [w.name for w in written] == ["sticks.png", "field.png"]
    assert all(png_size(w)[0] > 400 for w in written)
    ptraj = motion(panda, "ready", panda.posture("ready") + 0.3)
    (tmp_path / "panda").mkdir()
    assert [w.name for w in write_plan_plots(panda, None, ptraj, None, tmp_path / "panda")] \
        == ["sticks.png"]
    with pytest.raises(OutputError, match="does not exist"):
        write_plan_plots(planar3, cmap, traj, None, tmp_path / "missing")
