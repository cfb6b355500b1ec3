"""Replay of a trajectory in meshcat: a live viewer, or one self-contained HTML file.

The scene holds the robot's visual meshes (Pinocchio's ``MeshcatVisualizer`` loads them from
the URDF), the task's obstacles and targets, the hand's path (blue line), the virtual target's
path (orange line) and a marker on each, and a meshcat animation keyed at the trajectory's
recorded times [s], so that the browser's "Animations" panel plays, scrubs and loops it.

Pinocchio's visualizer has no animation support of its own (its ``play`` sleeps between
``display`` calls), so the keyframes are written here with ``meshcat.animation.Animation``:
each visual's placement ``oMg`` at each recorded posture becomes a position/quaternion key.

Static export: meshcat's ``Visualizer.static_html()`` asks a running ZMQ server for its scene
and inlines the viewer bundle (``meshcat/viewer/dist/main.min.js``, shipped in the Python
package, so the page needs no network). This module does the same without a server: a
:class:`SceneRecorder` window keeps the scene tree in memory with the server's rules (last
transform wins, ``delete`` drops a subtree), and :meth:`SceneRecorder.html` inlines the bundle
and the msgpack commands. Two deliberate differences from meshcat's own page: the commands are
decoded synchronously (meshcat's page issues one ``fetch`` per command, which run out of
order), and the animation is stored at a path walked after the objects it targets (meshcat's
server stores it at the root, so a page or a browser that connects late receives it before
the objects it animates). The live server gets the same ordering for the same reason.
"""

from __future__ import annotations

import base64
import math
import time
import warnings
import webbrowser
from pathlib import Path

import numpy as np
import pinocchio as pin
import umsgpack

with warnings.catch_warnings():  # meshcat 0.3.2 imports a module pyzmq deprecated
    warnings.filterwarnings("ignore", "zmq.eventloop.ioloop is deprecated", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    from meshcat.animation import Animation

from .errors import OutputError, SpecError, TrajectoryError
from .files import atomic_output
from .robot import Robot
from .scene import Obstacle, load_mesh, obstacles_of
from .trajectory import Trajectory

__all__ = [
    "SceneRecorder",
    "recording_visualizer",
    "build_viewer",
    "export_html",
    "serve",
    "robot_for",
    "scene_points",
    "replay_after_plan",
    "screenshot",
    "CHROMIUM",
    "CHROMIUM_FLAGS",
    "MAX_KEYFRAMES",
    "VIEWER_BUNDLE",
]

VIEWER_BUNDLE = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
MAX_KEYFRAMES = 1500  # keyframes per track; longer motions are subsampled (times kept)
ANIMATION_PATH = "/zz_replay_animation"  # walked after /meshcat, see module docstring

HAND_COLOR = 0x1F77B4
VIRTUAL_COLOR = 0xFF7F0E
TARGET_COLOR = 0x2CA02C
OBSTACLE_COLOR = 0xD62728


# ---------------------------------------------------------------------------- scene recorder
class SceneRecorder:
    """A meshcat window that records commands in memory instead of sending them to a server.

    Pass it as ``meshcat.Visualizer(window=SceneRecorder())`` (see :func:`recording_visualizer`).
    It keeps, per path, the last object, its properties and the last transform (the rules of
    ``meshcat.servers.zmqserver``) and the last animation, and turns them into a page with
    :meth:`html`.
    """

    web_url = None

    def __init__(self) -> None:
        self._nodes: dict[tuple[str, ...], dict] = {}
        self._animation: bytes | None = None

    def _node(self, path: tuple[str, ...]) -> dict:
        if path not in self._nodes:
            for i in range(1, len(path)):  # parents first, like the server's tree
                self._nodes.setdefault(path[:i], {"object": None, "properties": [],
                                                  "transform": None})
            self._nodes[path] = {"object": None, "properties": [], "transform": None}
        return self._nodes[path]

    def send(self, command) -> None:
        """Record one meshcat command (anything with ``lower()`` giving type and path)."""
        data = command.lower()
        kind = data["type"]
        packed = umsgpack.packb(data)
        path = tuple(p for p in str(data.get("path", "")).split("/") if p)
        if kind == "set_animation":
            self._animation = packed
        elif kind == "set_object":
            node = self._node(path)
            node["object"], node["properties"] = packed, []
        elif kind == "set_transform":
            self._node(path)["transform"] = packed
        elif kind == "set_property":
            self._node(path)["properties"].append(packed)
        elif kind == "delete":
            for p in [p for p in self._nodes if p[: len(path)] == path]:
                del self._nodes[p]
            if not path:
                self._animation = None
        else:
            raise TrajectoryError(f"meshcat command '{kind}' cannot be recorded")

    def commands(self) -> list[bytes]:
        """The msgpack commands that rebuild the scene, objects before the animation."""
        out: list[bytes] = []
        for node in self._nodes.values():
            if node["object"] is not None:
                out.append(node["object"])
            out.extend(node["properties"])
            if node["transform"] is not None:
                out.append(node["transform"])
        if self._animation is not None:
            out.append(self._animation)
        return out

    @property
    def has_animation(self) -> bool:
        return self._animation is not None

    def html(self, title: str = "cortical replay") -> str:
        """A self-contained page: meshcat's viewer bundle and the scene, no network needed."""
        if not VIEWER_BUNDLE.is_file():
            raise TrajectoryError(f"meshcat viewer bundle not found: {VIEWER_BUNDLE}")
        bundle = VIEWER_BUNDLE.read_text(encoding="utf-8").replace("</script", "<\\/script")
        cmds = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in self.commands())
        title = title.replace("&", "&amp;").replace("<", "&lt;")
        return _PAGE.format(title=title, bundle=bundle, commands=cmds)

    # the parts of ViewerWindow that Visualizer or Pinocchio may call
    def get_scene(self) -> str:
        return self.html()

    def get_image(self):
        raise TrajectoryError("a recorded scene has no browser to capture an image from")

    def open(self):
        raise TrajectoryError("a recorded scene cannot be opened; export it to HTML")


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{bundle}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = [
{commands}
];
for (var i = 0; i < commands.length; i++) {{
  var bin = atob(commands[i]);
  var bytes = new Uint8Array(bin.length);
  for (var j = 0; j < bin.length; j++) bytes[j] = bin.charCodeAt(j);
  viewer.handle_command_bytearray(bytes);
}}
</script>
</body>
</html>
"""


def recording_visualizer() -> meshcat.Visualizer:
    """A meshcat Visualizer whose commands go to an in-memory :class:`SceneRecorder`."""
    return meshcat.Visualizer(window=SceneRecorder())


class _AnimationCommand:
    """``set_animation`` stored at :data:`ANIMATION_PATH` (the viewer ignores its path)."""

    def __init__(self, animation: Animation, play: bool, repetitions: float):
        self.animation, self.play, self.repetitions = animation, play, repetitions

    def lower(self) -> dict:
        return {"type": "set_animation", "path": ANIMATION_PATH,
                "animations": self.animation.lower(),
                "options": {"play": self.play, "repetitions": self.repetitions}}


# ---------------------------------------------------------------------------- inputs
def robot_for(trajectory: Trajectory, robot: Robot | None = None,
              robot_file: str | Path | None = None) -> Robot:
    """The robot of a trajectory: ``robot``, else ``robot_file``, else ``meta['robot_file']``.

    Raises TrajectoryError when none is given, or when the robot's joints are not the
    trajectory's.
    """
    if robot is None:
        source = robot_file or trajectory.meta.get("robot_file")
        if not source:
            raise TrajectoryError("the trajectory does not name its robot (no 'robot_file' in "
                                  "its metadata); give the robot file with --robot ROBOT.yaml")
        robot = Robot.from_file(source)
    if tuple(trajectory.joint_names) != tuple(robot.joint_names):
        raise TrajectoryError(f"trajectory joints {list(trajectory.joint_names)} are not the "
                              f"robot's {list(robot.joint_names)}")
    return robot


def _vector(value, n: int, key: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise SpecError(f"expected {n} numbers", key=key, expected=n, got=value) from None
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise SpecError(f"expected {n} finite numbers", key=key, expected=n, got=value)
    return arr


def _obstacle_geometry(ob: Obstacle, index: int):
    """meshcat geometry and its intrinsic transform (4, 4) (meshcat's cylinders are along y)."""
    along_z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
    if ob.type == "box":
        return mg.Box([float(v) for v in ob.size]), np.eye(4)
    if ob.type == "sphere":
        return mg.Sphere(ob.radius), np.eye(4)
    if ob.type == "cylinder":
        return mg.Cylinder(ob.length, ob.radius), along_z
    if ob.type == "capsule":
        return _capsule(ob.length, ob.radius), np.eye(4)
    m = load_mesh(ob.file, ob.scale, key=f"obstacles[{index}].file")
    return mg.TriangularMeshGeometry(np.asarray(m.vertices), np.asarray(m.faces)), np.eye(4)


def _capsule(length: float, radius: float) -> mg.TriangularMeshGeometry:
    """A capsule along z, length [m] between the centres of its end spheres."""
    import trimesh

    m = trimesh.creation.capsule(height=length, radius=radius, count=[24, 24])
    return mg.TriangularMeshGeometry(np.asarray(m.vertices), np.asarray(m.faces))


# ---------------------------------------------------------------------------- robot geometry
def _visual_model(robot: Robot) -> pin.GeometryModel:
    try:
        return pin.buildGeomFromUrdfString(robot.full_model, robot.geometry_urdf_text("visual"),
                                           pin.GeometryType.VISUAL,
                                           package_dirs=[str(p) for p in robot.package_dirs])
    except (RuntimeError, ValueError) as exc:
        from .errors import RobotError

        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "error"
        raise RobotError(f"cannot load the visual geometry: {first}",
                         file=robot.urdf_path) from None


def scene_points(robot: Robot, postures: np.ndarray) -> np.ndarray:
    """Origins of every joint frame over postures (K, N) [rad] -> (K * njoints, 3) [m]."""
    model = robot.full_model
    data = model.createData()
    out = []
    for mu in np.atleast_2d(postures):
        pin.forwardKinematics(model, data, robot.full_configuration(mu))
        out.extend(np.array(M.translation) for M in data.oMi)
    return np.array(out)


def _keyframe_indices(count: int, limit: int = MAX_KEYFRAMES) -> np.ndarray:
    if count <= limit:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, limit).round().astype(int))


def _tube(points: np.ndarray, radius: float, sides: int = 8) -> mg.TriangularMeshGeometry:
    """A tube of ``radius`` [m] along a polyline (T, 3) [m] (WebGL draws lines 1 px wide)."""
    pts = np.asarray(points, float)
    keep = np.ones(len(pts), bool)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6 * max(radius, 1e-9)
    pts = pts[keep]
    if len(pts) < 2:
        pts = np.vstack([pts[:1], pts[:1] + [0.0, 0.0, 1e-4]])
    tangent = np.gradient(pts, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    ring_v = []
    ref = np.array([0.0, 0.0, 1.0])
    u = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    for p, t in zip(pts, tangent, strict=True):
        a = ref if abs(t @ ref) < 0.9 else np.array([1.0, 0.0, 0.0])
        n = np.cross(t, a)
        n /= np.linalg.norm(n)
        b = np.cross(t, n)
        ring_v.append(p + radius * (np.cos(u)[:, None] * n + np.sin(u)[:, None] * b))
    vertices = np.vstack(ring_v)
    faces = []
    for k in range(len(pts) - 1):
        for j in range(sides):
            a0, a1 = k * sides + j, k * sides + (j + 1) % sides
            b0, b1 = a0 + sides, a1 + sides
            faces += [[a0, a1, b1], [a0, b1, b0]]
    return mg.TriangularMeshGeometry(vertices, np.array(faces, dtype=np.int32))


def _floor(vis: meshcat.Visualizer, center: np.ndarray, radius: float, z: float) -> None:
    """A grid sized to the scene (meshcat's 20 m grid crosses the camera's near plane, which
    some software renderers then drop), and meshcat's own grid hidden."""
    step = _nice_step(radius / 4)
    half = step * math.ceil(0.9 * radius / step)
    cx, cy = (np.round(center[:2] / step) * step).tolist()
    ticks = np.arange(-half, half + step / 2, step)
    segs = []
    for v in ticks:
        segs += [[cx + v, cy - half, z], [cx + v, cy + half, z],
                 [cx - half, cy + v, z], [cx + half, cy + v, z]]
    pts = np.ascontiguousarray(np.array(segs, float).T, dtype=np.float32)
    vis.set_object(mg.LineSegments(mg.PointsGeometry(pts),
                                   mg.LineBasicMaterial(color=0x9AA0A6)))
    vis["/Grid"].set_property("visible", False)


def _nice_step(x: float) -> float:
    p = 10.0 ** math.floor(math.log10(x))
    return next(m * p for m in (5, 2, 1) if m * p <= x)


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _scene_frame(points: np.ndarray) -> tuple[np.ndarray, float, bool]:
    """Centre (3,) [m], radius [m] of the bounding box of points (K, 3), and whether it is
    flat (a planar arm)."""
    lo, hi = points.min(0), points.max(0)
    center = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.3)
    return center, radius, bool((hi[2] - lo[2]) < 0.1 * radius)


def _set_camera(vis: meshcat.Visualizer, center: np.ndarray, radius: float, flat: bool) -> None:
    """Aim the default camera at the scene, seen from the front-right and above (planar
    arms: from above their plane)."""
    direction = np.array([0.25, -0.75, 1.4]) if flat else np.array([1.3, 0.9, 0.75])
    offset = direction / np.linalg.norm(direction) * radius / math.tan(math.radians(30)) * 0.95
    # meshcat 0.3's orbit controls always aim at the world origin and cannot be retargeted:
    # move the scene (and the axes triad) so that its centre is there instead
    vis.set_transform(_translation(-center))
    vis["/Axes"].set_transform(_translation(-center))
    # the camera sits under a node rotated +90 deg about x (three.js is y-up): (x, y, z) world
    # is (x, z, -y) there
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])])


# ---------------------------------------------------------------------------- the viewer
def build_viewer(
    trajectory: Trajectory,
    robot: Robot | None = None,
    viewer: meshcat.Visualizer | None = None,
    *,
    frame: int | None = None,
    include_robot: bool = True,
    loop: bool = True,
    obstacles: tuple[Obstacle, ...] | None = None,
) -> meshcat.Visualizer:
    """Draw a trajectory's scene in a meshcat viewer and animate it at the recorded times.

    Args:
        trajectory: the motion; ``meta`` may name ``robot_file``, ``targets`` and ``obstacles``.
        robot: its robot (default: built from ``meta['robot_file']``).
        viewer: a meshcat Visualizer (live); default an in-memory :func:`recording_visualizer`.
        frame: show only the posture at this index (negative counts from the end), without
            animation; None animates the whole motion.
        include_robot: False leaves out the robot's meshes (an otherwise identical scene).
        loop: repeat the animation forever (else play it once).
        obstacles: the scene's :class:`cortical.scene.Obstacle` objects; None parses the
            trajectory's ``meta['obstacles']`` (:func:`cortical.scene.obstacles_of`).
    Returns:
        the Visualizer. Everything is drawn under ``viewer["cortical"]`` (replaced on each
        call); ``viewer`` itself is translated so that the scene's centre is at the origin,
        where meshcat's camera aims.
    """
    robot = robot_for(trajectory, robot)
    obstacles = obstacles_of(trajectory) if obstacles is None else tuple(obstacles)
    vis = viewer if viewer is not None else recording_visualizer()
    T = len(trajectory)
    if frame is not None and not -T <= frame < T:
        raise TrajectoryError(f"frame {frame} is out of range for {T} samples")
    root = vis["cortical"]
    root.delete()
    hand = trajectory.hand if trajectory.hand is not None else \
        robot.hand_position(trajectory.postures)
    points = [scene_points(robot, trajectory.postures[_keyframe_indices(T, 50)]), hand]

    # obstacles and targets
    for i, ob in enumerate(obstacles):
        geometry, intrinsic = _obstacle_geometry(ob, i)
        node = root["obstacles"][f"obstacle_{i}"]
        material = mg.MeshLambertMaterial(color=OBSTACLE_COLOR, opacity=0.6, transparent=True)
        node["shape"].set_object(geometry, material)
        node["shape"].set_transform(intrinsic)
        placement = ob.transform
        node.set_transform(placement)
        points.append(placement[None, :3, 3])
    for i, tgt in enumerate(trajectory.meta.get("targets") or []):
        p = _vector(tgt, 3, f"targets[{i}]")
        node = root["targets"][f"target_{i}"]
        node.set_object(mg.Sphere(0.025 * max(robot.reach, 0.5)),
                        mg.MeshLambertMaterial(color=TARGET_COLOR))
        node.set_transform(_translation(p))
        points.append(p[None])

    # paths and moving markers
    marker = 0.012 * max(robot.reach, 0.5)
    paths = [("hand", hand, HAND_COLOR)]
    if trajectory.virtual_target is not None:
        paths.append(("virtual_target", trajectory.virtual_target, VIRTUAL_COLOR))
    center, radius, flat = _scene_frame(np.vstack(points))
    for name, path, color in paths:
        root["paths"][name].set_object(_tube(path, 0.006 * radius),
                                       mg.MeshLambertMaterial(color=color))
        root["markers"][name].set_object(mg.Sphere(marker), mg.MeshLambertMaterial(color=color))
    lowest = float(np.vstack(points)[:, 2].min())
    _floor(root["floor"], center, radius, min(lowest, 0.0) - (0.05 * radius if flat else 0.0))
    _set_camera(vis, center, radius, flat)

    # the robot
    viz = None
    if include_robot:
        from pinocchio.visualize import MeshcatVisualizer

        visual = _visual_model(robot)
        viz = MeshcatVisualizer(robot.full_model, None, visual)
        viz.initViewer(viewer=root)
        viz.loadViewerModel(rootNodeName="robot")

    def place(at, k: int) -> None:
        """Place every moving node at sample k; ``at`` is the viewer or an animation frame."""
        if viz is not None:
            q = robot.full_configuration(trajectory.postures[k])
            pin.forwardKinematics(viz.model, viz.data, q)
            pin.updateGeometryPlacements(viz.model, viz.data, viz.visual_model, viz.visual_data)
            for gid, go in enumerate(viz.visual_model.geometryObjects):
                name = viz.getViewerNodeName(go, pin.GeometryType.VISUAL)
                M = viz.visual_data.oMg[gid].homogeneous
                if at is vis:  # static placement: keep the mesh scale in the matrix
                    M = M @ np.diag([*go.meshScale, 1.0])
                at["cortical"][name].set_transform(M)
        for name, path, _ in paths:
            at["cortical"]["markers"][name].set_transform(_translation(path[k]))

    if frame is not None:
        place(vis, frame % T)
        return vis
    place(vis, 0)
    if T > 1:
        anim = Animation(default_framerate=1)  # fps 1: keyframe "frames" are times [s]
        t0 = trajectory.times[0]
        for k in _keyframe_indices(T):
            with anim.at_frame(vis, float(trajectory.times[k] - t0)) as f:
                place(f, int(k))
        vis.window.send(_AnimationCommand(anim, play=True,
                                          repetitions=math.inf if loop else 1))
    return vis


def export_html(
    trajectory: Trajectory,
    path: str | Path,
    robot: Robot | None = None,
    *,
    frame: int | None = None,
    include_robot: bool = True,
    obstacles: tuple[Obstacle, ...] | None = None,
) -> Path:
    """Write the replay as one self-contained HTML file (no server, no network).

    ``frame``, ``include_robot`` and ``obstacles`` as in :func:`build_viewer`. Written
    atomically.
    """
    path = Path(path)
    vis = build_viewer(trajectory, robot, frame=frame, include_robot=include_robot,
                       obstacles=obstacles)
    task = trajectory.meta.get("task_file")
    name = Path(task).stem if task else trajectory.meta.get("robot", "trajectory")
    text = vis.window.html(title=f"cortical replay: {name}")
    with atomic_output(path, "w") as f:
        f.write(text)
    return path


def serve(
    trajectory: Trajectory,
    robot: Robot | None = None,
    open_browser: bool = False,
    *,
    stop=None,
    out=None,
    obstacles: tuple[Obstacle, ...] | None = None,
) -> str:
    """Serve the replay with a live meshcat server on localhost until Ctrl-C.

    Prints the URL to ``out`` (default stdout). ``stop``, a ``threading.Event``, also ends
    it (for callers that run it in a thread). ``obstacles`` as in :func:`build_viewer`.
    Returns the URL once the server is stopped.
    """
    import sys

    out = out or sys.stdout
    robot = robot_for(trajectory, robot)
    # check everything before starting a server
    recorder = build_viewer(trajectory, robot, obstacles=obstacles)
    vis = meshcat.Visualizer()
    for packed in recorder.window.commands():
        vis.window.send(_Packed(packed))
    url = vis.url()
    print(f"replay served at {url} (Ctrl-C to stop)", file=out, flush=True)
    if open_browser:
        webbrowser.open(url, new=2)
    import signal
    import threading

    previous = None
    if threading.current_thread() is threading.main_thread():
        # `kill PID` ends the serving as Ctrl-C does, stopping the server process too
        def _terminate(signum, frame):
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        while stop is None or not stop.is_set():
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        proc = getattr(vis.window, "server_proc", None)
        if proc is not None:
            proc.kill()
            proc.wait()
    return url


class _Packed:
    """A command already packed by the recorder, re-sent to a live server."""

    def __init__(self, packed: bytes):
        self.data = umsgpack.unpackb(packed)

    def lower(self) -> dict:
        return self.data


# ---------------------------------------------------------------------------- for `cortical plan`
def replay_after_plan(trajectory: Trajectory, robot: Robot | None = None) -> str:
    """``cortical plan ... --replay``: serve the planned motion live until Ctrl-C."""
    return serve(trajectory, robot, open_browser=False)


# ---------------------------------------------------------------------------- screenshots
CHROMIUM = Path("/usr/bin/chromium")
# Headless, offline, throw-away profile. WebGL has no GPU here: Chromium falls back to its
# SwiftShader software renderer, which recent versions allow only with
# --enable-unsafe-swiftshader (Chromium 156 here renders without it, newer ones may not).
# --disable-dev-shm-usage: containers often have a tiny /dev/shm, which crashes renderers.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--disable-dev-shm-usage", "--hide-scrollbars",
    "--mute-audio",
)


def screenshot(
    html: str | Path,
    png: str | Path,
    *,
    width: int = 800,
    height: int = 600,
    budget_ms: int = 5000,
    chromium: str | Path | None = None,
    timeout: float = 120.0,
) -> Path:
    """Render an HTML file in headless Chromium and save a PNG screenshot of the viewport.

    Args:
        html: the page (a local file; exported replays need no network).
        png: output file, written atomically.
        width, height: viewport [px].
        budget_ms: virtual time [ms] Chromium lets the page run before the screenshot.
        chromium: the browser executable (default /usr/bin/chromium, Debian's package).
    Raises OutputError when the browser is missing or produces no image.
    """
    import shutil
    import subprocess
    import tempfile

    html, png = Path(html).resolve(), Path(png)
    exe = Path(chromium) if chromium else CHROMIUM
    if not exe.is_file():
        raise OutputError(f"headless browser not found at {exe}; install Debian's chromium "
                          "(apt-get install -y chromium, see .ci/chromium.sh)")
    if not html.is_file():
        raise OutputError("HTML file not found", file=html)
    with tempfile.TemporaryDirectory(prefix="cortical-chromium-") as tmp:
        shot = Path(tmp) / "shot.png"
        cmd = [str(exe), *CHROMIUM_FLAGS, f"--user-data-dir={tmp}/profile",
               f"--window-size={int(width)},{int(height)}",
               f"--virtual-time-budget={int(budget_ms)}", f"--screenshot={shot}",
               html.as_uri()]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise OutputError(f"chromium did not finish within {timeout:.0f} s", file=html) \
                from None
        if not shot.is_file() or shot.stat().st_size == 0:
            tail = (proc.stderr or "").strip().splitlines()[-3:]
            raise OutputError(f"chromium wrote no screenshot (exit {proc.returncode}): "
                              + " | ".join(tail), file=html)
        with atomic_output(png) as f, shot.open("rb") as src:
            shutil.copyfileobj(src, f)
    return png
