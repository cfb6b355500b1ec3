"""Replay: the recorded meshcat scene, the offline HTML, the CLI, the live server, and a real
headless browser rendering a Panda replay."""

from __future__ import annotations

import base64
import io
import re
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from cortical.cli.main import main
from cortical.errors import OutputError, SpecError, TrajectoryError
from cortical.replay import (
    CHROMIUM,
    build_viewer,
    export_html,
    recording_visualizer,
    robot_for,
    screenshot,
    serve,
)
from cortical.robot import Robot
from cortical.scene import obstacle_transform
from cortical.trajectory import Trajectory

ROOT = Path(__file__).resolve().parent.parent
OBSTACLES = [
    {"type": "box", "size": [0.1, 0.3, 0.2], "position": [0.5, -0.3, 0.3], "rpy": [0, 0, 0.3]},
    {"type": "sphere", "radius": 0.08, "position": [0.3, 0.4, 0.6]},
    {"type": "cylinder", "radius": 0.05, "length": 0.4, "position": [-0.3, 0.3, 0.2]},
    {"type": "capsule", "radius": 0.04, "length": 0.3, "position": [-0.3, -0.3, 0.3],
     "quaternion": [0.0, 0.7071068, 0.0, 0.7071068]},
]


def _motion(robot: Robot, a, b, T: int, duration: float, obstacles=()) -> Trajectory:
    s = np.linspace(0.0, 1.0, T)
    s = 3 * s**2 - 2 * s**3
    q = a + s[:, None] * (b - a)
    hand = robot.hand_position(q)
    vt = hand[0] + s[:, None] * (hand[-1] - hand[0])
    meta = {"robot_file": str(robot.source), "targets": [hand[-1].tolist()],
            "obstacles": list(obstacles), "status": "reached", "summary": {}}
    return Trajectory(np.linspace(0.0, duration, T), q, robot.joint_names, hand, vt, None, meta)


@pytest.fixture(scope="module")
def panda_traj(panda):
    a = panda.posture("ready")
    b = a + np.array([1.2, 0.5, 0.3, 0.8, 0.0, -0.4, 0.3])
    return _motion(panda, a, b, 40, 2.5, OBSTACLES)


# robots: the session fixtures planar2 and panda of conftest.py
@pytest.fixture(scope="module")
def planar_traj(planar2):
    return _motion(planar2, np.array([0.0, 1.5]), np.array([1.2, 0.6]), 25, 1.0)


@pytest.fixture(scope="module")
def panda_html(panda, panda_traj, tmp_path_factory):
    """The animated export and the first-, last-posture and robot-less exports."""
    folder = tmp_path_factory.mktemp("replay")
    return {
        "anim": export_html(panda_traj, folder / "anim.html", panda),
        "first": export_html(panda_traj, folder / "first.html", panda, frame=0),
        "last": export_html(panda_traj, folder / "last.html", panda, frame=-1),
        "empty": export_html(panda_traj, folder / "empty.html", panda, frame=0,
                             include_robot=False),
    }


def commands(html: str) -> list[dict]:
    """Decode the msgpack commands embedded in an exported page."""
    block = re.search(r"var commands = \[(.*?)\];", html, re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in re.findall(r'"([A-Za-z0-9+/=]+)"',
                                                                       block)]


def _visual_placements(robot: Robot, mu) -> dict[str, np.ndarray]:
    geom = pin.buildGeomFromUrdf(robot.full_model, str(robot.urdf_path), pin.GeometryType.VISUAL,
                                 package_dirs=[str(p) for p in robot.package_dirs])
    data, gdata = robot.full_model.createData(), geom.createData()
    pin.forwardKinematics(robot.full_model, data, robot.full_configuration(mu))
    pin.updateGeometryPlacements(robot.full_model, data, geom, gdata)
    return {g.name: gdata.oMg[i].homogeneous for i, g in enumerate(geom.geometryObjects)}


# ---------------------------------------------------------------------------- offline HTML
def test_html_is_self_contained(panda_html):
    html = panda_html["anim"].read_text()
    assert "MeshCat.Viewer" in html
    # no external resource: no script/link/img tag with a src or href at all, no fetch of
    # anything but data: URLs
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)\s*=", html, re.I)
    assert "ws://" not in html.split("var commands")[1]
    assert len(html) > 1_000_000  # viewer bundle and meshes are inlined


def test_animation_keys_are_the_recorded_times_and_postures(panda, panda_traj, panda_html):
    cmds = commands(panda_html["anim"].read_text())
    kinds = [c["type"] for c in cmds]
    assert kinds.count("set_animation") == 1
    assert kinds[-1] == "set_animation"  # after every object it animates
    anim = cmds[-1]
    assert anim["options"]["play"] is True and anim["options"]["repetitions"] == float("inf")
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    final = _visual_placements(panda, panda_traj.postures[-1])
    assert len(final) >= 8
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    for name, M in final.items():
        path = f"/meshcat/cortical/robot/visuals/{name}"
        assert path in objects, path
        clip = clips[path]
        assert clip["fps"] == 1  # key times are seconds
        tracks = {t["name"]: t for t in clip["tracks"]}
        times = [k["time"] for k in tracks[".position"]["keys"]]
        np.testing.assert_allclose(times, panda_traj.times - panda_traj.times[0])
        np.testing.assert_allclose(tracks[".position"]["keys"][-1]["value"], M[:3, 3],
                                   atol=1e-9)
    # hand and virtual target markers move too
    hand = clips["/meshcat/cortical/markers/hand"]
    pos = {t["name"]: t for t in hand["tracks"]}[".position"]["keys"]
    np.testing.assert_allclose(pos[-1]["value"], panda_traj.hand[-1], atol=1e-12)
    assert "/meshcat/cortical/markers/virtual_target" in clips


def test_single_frame_exports(panda, panda_traj, panda_html):
    first, last = (commands(panda_html[k].read_text()) for k in ("first", "last"))
    assert not any(c["type"] == "set_animation" for c in first + last)
    name = "/meshcat/cortical/robot/visuals/panda_link7_0"

    def placement(cmds):
        return np.array([c["matrix"] for c in cmds if c["type"] == "set_transform"
                         and c["path"] == name][-1]).reshape(4, 4).T

    np.testing.assert_allclose(placement(first)[:3, 3],
                               _visual_placements(panda, panda_traj.postures[0])[
                                   "panda_link7_0"][:3, 3], atol=1e-6)
    assert np.linalg.norm(placement(first)[:3, 3] - placement(last)[:3, 3]) > 0.1
    empty = commands(panda_html["empty"].read_text())
    assert not any("/robot/" in c.get("path", "") for c in empty)
    assert sum(c["type"] == "set_object" and "/obstacles/" in c["path"] for c in empty) == 4
    assert sum(c["type"] == "set_object" and "/targets/" in c["path"] for c in empty) == 1
    with pytest.raises(TrajectoryError, match="out of range"):
        build_viewer(panda_traj, panda, frame=len(panda_traj))


def test_recorder_keeps_the_servers_rules():
    import meshcat.geometry as mg

    vis = recording_visualizer()
    vis["a/b"].set_object(mg.Sphere(0.1))
    vis["a/b"].set_transform(np.eye(4))
    vis["a/b"].set_transform(np.diag([1.0, 1.0, 1.0, 1.0]) + np.eye(4, k=3) * 0)
    vis["a/c"].set_object(mg.Box([1, 1, 1]))
    vis["a/c"].delete()
    cmds = [umsgpack.unpackb(c) for c in vis.window.commands()]
    assert [(c["type"], c["path"]) for c in cmds] == [("set_object", "/meshcat/a/b"),
                                                      ("set_transform", "/meshcat/a/b")]


# ---------------------------------------------------------------------------- inputs
def test_robot_comes_from_the_trajectory_or_is_asked_for(planar2, planar_traj, tmp_path):
    assert robot_for(planar_traj).joint_names == planar2.joint_names
    bare = Trajectory(planar_traj.times, planar_traj.postures, planar_traj.joint_names)
    with pytest.raises(TrajectoryError, match="--robot"):
        robot_for(bare)
    assert robot_for(bare, robot_file=ROOT / "robots/planar2.yaml").name == "planar2"
    with pytest.raises(TrajectoryError, match="not the robot's"):
        robot_for(bare, robot_file=ROOT / "robots/planar3.yaml")


def test_obstacle_placements_and_errors(planar_traj, tmp_path):
    yaw = obstacle_transform({"type": "box", "position": [1, 2, 3], "rpy": [0, 0, np.pi / 2]})
    quat = obstacle_transform({"type": "box", "position": [1, 2, 3],
                               "quaternion": [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]})
    np.testing.assert_allclose(yaw, quat, atol=1e-12)
    np.testing.assert_allclose(yaw[:3, 0], [0, 1, 0], atol=1e-12)  # x turned onto y
    np.testing.assert_allclose(yaw[:3, 3], [1, 2, 3])
    rpy = obstacle_transform({"rpy": [0.1, 0.2, 0.3]})
    np.testing.assert_allclose(rpy[:3, :3], pin.utils.rpyToMatrix(0.1, 0.2, 0.3))
    for bad, match in [({"type": "cone", "radius": 1}, "unknown obstacle type"),
                       ({"type": "sphere"}, "missing 'radius'"),
                       ({"type": "box", "size": [1, 2]}, "3 finite numbers"),
                       ({"type": "mesh", "file": str(tmp_path / "no.stl")}, "not found")]:
        with pytest.raises(SpecError, match=match):
            build_viewer(planar_traj.with_meta(obstacles=[bad]))
    import trimesh

    mesh = tmp_path / "cube.stl"
    trimesh.creation.box([0.2, 0.2, 0.2]).export(mesh)
    vis = build_viewer(planar_traj.with_meta(obstacles=[
        {"type": "mesh", "file": str(mesh), "scale": 2.0, "position": [1, 1, 0]}]))
    obj = [umsgpack.unpackb(c) for c in vis.window.commands()]
    shape = [c for c in obj if c["path"].endswith("obstacle_0/shape") and c["type"] ==
             "set_object"][0]
    assert shape["object"]["geometries"][0]["type"] == "BufferGeometry"


# ---------------------------------------------------------------------------- CLI and server
def test_cli_writes_html(planar2, planar_traj, tmp_path, capsys):
    from cortical.cli import replay as cli_replay

    assert cli_replay.write_plan_plots is not None and cli_replay.replay_after_plan is not None
    traj = planar_traj.save(tmp_path / "plan.npz")
    out = tmp_path / "replay.html"
    assert main(["replay", str(traj), "--html", str(out)]) == 0
    assert "MeshCat.Viewer" in out.read_text()
    # an imported CSV without metadata needs --robot
    csv = tmp_path / "other.csv"
    csv.write_text("t,joint1,joint2\n0,0,1.5\n0.5,0.5,1.2\n1,1,1\n")
    assert main(["replay", str(csv), "--html", str(tmp_path / "x.html")]) == 2
    assert "--robot" in capsys.readouterr().err
    assert main(["replay", str(csv), "--html", str(tmp_path / "x.html"), "--robot",
                 str(ROOT / "robots/planar2.yaml")]) == 0
    assert (tmp_path / "x.html").stat().st_size > 100_000
    assert main(["replay", str(traj), "--html", str(tmp_path / "missing" / "x.html")]) == 2
    assert not list(tmp_path.glob(".*.tmp"))


def test_live_server_serves_the_viewer(planar2, planar_traj):
    buf, stop = io.StringIO(), threading.Event()
    th = threading.Thread(target=serve, args=(planar_traj, planar2),
                          kwargs={"stop": stop, "out": buf}, daemon=True)
    th.start()
    try:
        deadline = time.monotonic() + 20
        while "http" not in buf.getvalue() and time.monotonic() < deadline:
            time.sleep(0.05)
        url = re.search(r"(http://\S+)", buf.getvalue()).group(1)
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=5) as r:  # localhost only
            assert r.status == 200 and b"main.min.js" in r.read()
    finally:
        stop.set()
        th.join(10)
    assert not th.is_alive()


# ---------------------------------------------------------------------------- real browser
def _pixels(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)


def _changed(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a - b).max(axis=-1) > 24).sum())


def test_headless_browser_renders_the_panda_replay(panda_html, tmp_path):
    if not CHROMIUM.is_file():
        pytest.fail(f"{CHROMIUM} is missing: the replay must be checked in a real browser; "
                    "install Debian's chromium (sh .ci/chromium.sh)")
    with ThreadPoolExecutor(max_workers=4) as pool:
        shots = dict(zip(panda_html, pool.map(
            lambda k: screenshot(panda_html[k], tmp_path / f"{k}.png", width=800, height=600),
            panda_html), strict=True))
    px = {k: _pixels(p) for k, p in shots.items()}
    assert all(p.shape == (600, 800, 3) for p in px.values())
    assert px["empty"].std() > 10  # the scene (background, floor, obstacles) was drawn
    total = 800 * 600
    # the robot is there: many pixels differ from the same scene without it
    assert _changed(px["anim"], px["empty"]) > 0.02 * total
    assert _changed(px["first"], px["empty"]) > 0.02 * total
    # and it moved: the first and last postures render differently
    assert _changed(px["first"], px["last"]) > 0.01 * total


def test_screenshot_reports_a_missing_browser(panda_html, tmp_path):
    with pytest.raises(OutputError, match="not found"):
        screenshot(panda_html["empty"], tmp_path / "x.png", chromium=tmp_path / "nochrome")


def test_headless_browser_plays_the_animation(planar2, tmp_path):
    """The exported animation runs on the page's clock: later screenshots show the arm
    further along (a 10 s sweep of joint1, keyed linearly in time)."""
    if not CHROMIUM.is_file():
        pytest.fail(f"{CHROMIUM} is missing; install Debian's chromium (sh .ci/chromium.sh)")
    times = np.linspace(0.0, 10.0, 51)
    q = np.stack([np.linspace(-0.4, 2.0, 51), np.full(51, 1.2)], axis=1)
    traj = Trajectory(times, q, planar2.joint_names, planar2.hand_position(q), None, None,
                      {"robot_file": str(planar2.source)})
    html = export_html(traj, tmp_path / "sweep.html", planar2)
    with ThreadPoolExecutor(max_workers=2) as pool:
        early, late = pool.map(
            lambda b: _pixels(screenshot(html, tmp_path / f"t{b}.png", width=640, height=480,
                                         budget_ms=b)), (200, 4000))
    assert _changed(early, late) > 0.004 * 640 * 480  # the arm is ~1 % of the picture
