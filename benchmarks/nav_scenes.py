"""Seeded obstacle scenes modelled on real work cells, as cortical task dicts.

Every generator draws one scene from ``numpy.random.default_rng(seed)``: the obstacles, the
target and the start posture. A scene is laid out in a *cell frame* (x forward from the robot,
z up) with the Panda's dimensions, then (i) scaled to the robot's workspace (lengths by
``Profile.scale``, heights about the robot's shoulder, see :class:`Profile`) and (ii) turned
about the base z axis by a random azimuth (+-0.5 rad). All values are in the robot's base
frame, [m] and [rad].

Families (``FAMILIES``):

    table     a table with 3-5 objects (boxes, cylinders) on it; the target lies between two
              objects, below their tops; the hand starts beside the table at object height
    pillars   2-4 vertical cylinders standing on the straight hand path from one side to
              the other
    overhang  a horizontal board on two posts right above the target; the hand starts above
              the board (reach under a shelf-like overhang)
    shelf     a shelf unit (2-3 levels, optional divider: compartments with boards above,
              below, on the sides and at the back), target inside a compartment, the hand in
              front of another compartment
    bin       an open box (floor and four walls) on a table; the target inside, below the rim
              (the hand must come from above); the hand starts beside the bin, below the rim
    window    a wall between start and target with a rectangular opening (a hatch, 0.35-0.55 m
              wide, 0.28-0.38 m tall); the target behind the opening, the hand close to the
              wall's face, beside, above or below the opening
    sphere    one large sphere (and sometimes a second one) on the straight hand path

A scene is *valid* (:func:`make_scene` returns a ``Candidate`` with ``reason`` None) when

* a collision-free IK solution of the target exists (DLS from 40 seeded random restarts,
  :func:`ompl_peer.ik_solutions`, >= 5 mm from the obstacles, no self-collision);
* the start posture (DLS from the robot's home posture plus +-0.15 rad noise, towards the
  family's start hand point) is collision-free, >= 2 cm from every obstacle, and its hand is
  >= 25 cm from the target;
* the straight joint-space motion from the start to an IK goal (DLS from the start when that
  solution is free, else the restarts' one) collides (checked densely, ``check_trajectory``
  at 1 cm / 0.01 rad).

Otherwise ``reason`` names the first failed test. The planner tests (OMPL finds a path, the
toolkit's straight descent fails) are made by ``build_nav_suite.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from ompl_peer import ik_solutions, ik_solve

from cortical.check import check_trajectory
from cortical.scene import Scene, parse_obstacles
from cortical.trajectory import Trajectory

__all__ = ["FAMILIES", "PROFILES", "Profile", "Candidate", "make_scene", "task_yaml"]

ROOT = Path(__file__).resolve().parents[1]
PANDA_SHOULDER = 0.333  # height of the Panda's shoulder (joint 2) above its base [m]


@dataclass(frozen=True)
class Profile:
    """How a robot's workspace differs from the Panda's.

    Attributes:
        name: robot name (robots/<name>.yaml, maps/<name>.npz).
        home: the posture starts are drawn near.
        scale: length factor (the robot's reach over the Panda's, 1.18 m).
        shoulder: the working height [m] the Panda's shoulder height (0.333 m) maps to: a
            cell height z becomes shoulder + scale (z - 0.333) (the UR5's is set above its
            shoulder joint, 0.089 m, so that low reaches stay within its arm's reach).
        forward: added to every forward (cell x) distance after scaling [m].
        gap: extra room under boards above a target (overhang), in cell units [m], for a
            bulkier wrist than the Panda's.
    """

    name: str
    home: str
    scale: float
    shoulder: float
    forward: float = 0.0
    gap: float = 0.0

    @property
    def robot_file(self) -> Path:
        return ROOT / "robots" / f"{self.name}.yaml"

    @property
    def map_file(self) -> Path:
        return ROOT / "maps" / f"{self.name}.npz"


PROFILES = {
    "panda": Profile("panda", "ready", 1.0, 0.333),
    "ur5": Profile("ur5", "home", 0.874, 0.2, 0.02, 0.06),
    "xarm7": Profile("xarm7", "home", 0.876, 0.267),
}


def _r(x, nd: int = 4):
    """Round numbers (or nested lists) for the task file: 0.1 mm / 0.1 mrad."""
    if isinstance(x, list | tuple | np.ndarray):
        return [_r(v, nd) for v in x]
    return round(float(x), nd)


class Cell:
    """The cell frame of one scene: Panda-scale layout -> the robot's base frame.

    A cell point (x, y, z) maps to Rz(azimuth) (scale x + forward, scale y,
    shoulder + scale (z - 0.333)); sizes scale by ``scale``; obstacle yaw adds the azimuth.
    """

    def __init__(self, profile: Profile, azimuth: float) -> None:
        self.p = profile
        self.azimuth = azimuth
        c, s = math.cos(azimuth), math.sin(azimuth)
        self.R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self.obstacles: list[dict] = []

    def point(self, x, y, z) -> np.ndarray:
        """Base-frame point [m] of a cell point [m] (Panda scale)."""
        p = self.p
        local = np.array([p.scale * x + p.forward, p.scale * y,
                          p.shoulder + p.scale * (z - PANDA_SHOULDER)])
        return self.R @ local

    def size(self, v):
        return [self.p.scale * float(a) for a in np.atleast_1d(v)]

    def _pose(self, ob: dict, center, rpy) -> dict:
        ob["position"] = _r(self.point(*center))
        r, p, y = (0.0, 0.0, 0.0) if rpy is None else rpy
        ob["rpy"] = _r([r, p, y + self.azimuth])
        self.obstacles.append(ob)
        return ob

    def box(self, center, size, rpy=None) -> dict:
        """A box: cell centre (3,), full edge lengths (3,) [m]; ``rpy`` in the cell frame."""
        return self._pose({"type": "box", "size": _r(self.size(size))}, center, rpy)

    def cylinder(self, center, radius, length, rpy=None) -> dict:
        """A cylinder (axis along its z; vertical without ``rpy``)."""
        return self._pose({"type": "cylinder", "radius": _r(self.p.scale * radius),
                           "length": _r(self.p.scale * length)}, center, rpy)

    def sphere(self, center, radius) -> dict:
        ob = {"type": "sphere", "radius": _r(self.p.scale * radius),
              "position": _r(self.point(*center))}
        self.obstacles.append(ob)
        return ob


# ---------------------------------------------------------------------------- families
# each family fills the cell and returns (target, start hand point) in cell coordinates [m]
def _table(rng, cell: Cell):
    xt = rng.uniform(0.48, 0.62)       # table centre, forward
    top = rng.uniform(0.05, 0.2)       # table top height
    depth, width, thick = rng.uniform(0.4, 0.55), rng.uniform(0.7, 0.95), 0.03
    cell.box((xt, 0.0, top - thick / 2), (depth, width, thick))
    leg = top - thick + 0.3                      # four legs down to 0.3 m below the base
    for sx in (-1, 1):
        for sy in (-1, 1):
            cell.box((xt + sx * (depth / 2 - 0.03), sy * (width / 2 - 0.03),
                      top - thick - leg / 2), (0.04, 0.04, leg))
    # the target between two objects, below their tops
    gap = rng.uniform(0.16, 0.22)
    tx, ty = xt + rng.uniform(-0.08, 0.08), rng.uniform(-0.15, 0.15)
    tz = top + rng.uniform(0.12, 0.16)
    objects = []
    for side in (-1, 1):
        w = rng.uniform(0.05, 0.1)
        h = rng.uniform(tz - top + 0.03, tz - top + 0.14)
        cy = ty + side * (gap / 2 + w / 2)
        if rng.random() < 0.5:
            cell.box((tx + rng.uniform(-0.02, 0.02), cy, top + h / 2),
                     (rng.uniform(0.06, 0.14), w, h), (0, 0, rng.uniform(-0.3, 0.3)))
        else:
            cell.cylinder((tx, cy, top + h / 2), w / 2, h)
        objects.append((tx, cy))
    side = rng.choice([-1, 1])
    start = (rng.uniform(0.3, 0.4), side * rng.uniform(0.42, 0.52), top + rng.uniform(0.1, 0.2))
    # 1-3 more objects, one of them on the way from the start side
    for k in range(int(rng.integers(1, 4))):
        if k == 0:
            s = rng.uniform(0.35, 0.65)
            ox = start[0] + s * (tx - start[0])
            oy = start[1] + s * (ty - start[1])
        else:
            ox = xt + rng.uniform(-depth / 2 + 0.06, depth / 2 - 0.06)
            oy = rng.uniform(-width / 2 + 0.06, width / 2 - 0.06)
        if math.hypot(ox - tx, oy - ty) < gap / 2 + 0.08:
            continue
        h = rng.uniform(0.1, 0.25)
        if rng.random() < 0.5:
            cell.box((ox, oy, top + h / 2), rng.uniform(0.05, 0.12, 2).tolist() + [h],
                     (0, 0, rng.uniform(-0.5, 0.5)))
        else:
            cell.cylinder((ox, oy, top + h / 2), rng.uniform(0.025, 0.05), h)
    return (tx, ty, tz), start


def _pillars(rng, cell: Cell):
    side = rng.choice([-1, 1])
    y0, y1 = rng.uniform(0.3, 0.45), rng.uniform(0.3, 0.45)
    z0, z1 = rng.uniform(0.25, 0.55), rng.uniform(0.25, 0.55)
    x0, x1 = rng.uniform(0.35, 0.55), rng.uniform(0.35, 0.6)
    start, target = (x0, side * y0, z0), (x1, -side * y1, z1)
    n = int(rng.integers(2, 5))
    fr = np.sort(rng.uniform(0.25, 0.75, n))
    height = rng.uniform(0.9, 1.1)
    for s in fr:
        x = x0 + s * (x1 - x0) + rng.normal(0, 0.02)
        y = side * y0 + s * (-side * y1 - side * y0) + rng.normal(0, 0.02)
        cell.cylinder((x, y, height / 2 - 0.05), rng.uniform(0.025, 0.05), height)
    return target, start


def _overhang(rng, cell: Cell):
    tx, ty, tz = rng.uniform(0.5, 0.66), rng.uniform(-0.2, 0.2), rng.uniform(0.12, 0.3)
    zb = tz + rng.uniform(0.1, 0.15) + cell.p.gap   # underside of the board
    thick = rng.uniform(0.02, 0.03)
    front, back = tx - rng.uniform(0.12, 0.2), tx + rng.uniform(0.15, 0.28)
    width = rng.uniform(0.5, 0.9)
    cy = ty + rng.uniform(-0.1, 0.1)
    cell.box(((front + back) / 2, cy, zb + thick / 2), (back - front, width, thick))
    for sy in (-1, 1):                          # two posts at the back corners
        cell.cylinder((back - 0.03, cy + sy * (width / 2 - 0.03), (zb - 0.1) / 2),
                      0.025, zb + 0.1)
    start = (tx + rng.uniform(-0.12, 0.05), ty + rng.uniform(-0.25, 0.25),
             zb + rng.uniform(0.2, 0.35))
    return (tx, ty, tz), start


def _shelf(rng, cell: Cell):
    front = rng.uniform(0.5, 0.6)
    depth, width = rng.uniform(0.3, 0.38), rng.uniform(0.6, 0.9)
    cy = rng.uniform(-0.1, 0.1)
    thick = 0.02
    levels = int(rng.integers(2, 4))
    h = rng.uniform(0.26, 0.34)                 # compartment height
    z_floor = rng.uniform(0.05, 0.3) if levels == 2 else rng.uniform(0.0, 0.1)
    boards = [z_floor + k * (h + thick) for k in range(levels + 1)]
    xc = front + depth / 2
    for zb in boards:
        cell.box((xc, cy, zb), (depth, width, thick))
    top, bottom = boards[-1], boards[0]
    mid = (top + bottom) / 2
    height = top - bottom + thick
    cell.box((front + depth - thick / 2, cy, mid), (thick, width, height))          # back
    for sy in (-1, 1):
        cell.box((xc, cy + sy * (width / 2 - thick / 2), mid), (depth, thick, height))  # sides
    divider = width > 0.75 and rng.random() < 0.6
    if divider:
        cell.box((xc, cy, mid), (depth, thick, height))
    # the target in one compartment, the start in front of another one
    k = int(rng.integers(0, levels))
    other = int(rng.choice([j for j in range(levels) if j != k]))
    half = width / 2 - thick
    if divider:
        ys = [cy - half / 2, cy + half / 2]
        ty = ys[int(rng.integers(0, 2))] + rng.uniform(-0.05, 0.05)
    else:
        ty = cy + rng.uniform(-half + 0.15, half - 0.15)
    tx = front + rng.uniform(0.1, 0.18)
    tz = boards[k] + thick / 2 + rng.uniform(0.1, 0.14)
    sy = cy + rng.uniform(-half, half)
    sz = boards[other] + thick / 2 + rng.uniform(0.08, 0.2)
    start = (front - rng.uniform(0.1, 0.2), sy, sz)
    return (tx, ty, tz), start


def _bin(rng, cell: Cell):
    bx, by = rng.uniform(0.45, 0.6), rng.uniform(-0.2, 0.2)
    lx, ly = rng.uniform(0.3, 0.42), rng.uniform(0.32, 0.48)    # inner size
    floor = rng.uniform(0.0, 0.12)
    wall = rng.uniform(0.17, 0.25)
    t = rng.uniform(0.01, 0.02)
    cell.box((bx, by, floor - 0.03), (lx + 0.3, ly + 0.3, 0.04))  # the table it stands on
    cell.box((bx, by, floor + t / 2 - 0.01), (lx + 2 * t, ly + 2 * t, t))  # bin floor
    zc = floor + wall / 2
    for sx in (-1, 1):
        cell.box((bx + sx * (lx / 2 + t / 2), by, zc), (t, ly + 2 * t, wall))
    for sy in (-1, 1):
        cell.box((bx, by + sy * (ly / 2 + t / 2), zc), (lx, t, wall))
    tx = bx + rng.uniform(-lx / 2 + 0.1, lx / 2 - 0.1)
    ty = by + rng.uniform(-ly / 2 + 0.1, ly / 2 - 0.1)
    tz = floor + rng.uniform(0.12, min(0.16, wall - 0.01))
    side = rng.choice([-1, 1])
    start = (bx + rng.uniform(-0.15, 0.05), by + side * (ly / 2 + rng.uniform(0.2, 0.3)),
             floor + wall - rng.uniform(-0.02, 0.08))
    return (tx, ty, tz), start


def _window(rng, cell: Cell):
    xw = rng.uniform(0.46, 0.56)                 # wall's face towards the robot
    t = rng.uniform(0.02, 0.03)
    w, h = rng.uniform(0.35, 0.55), rng.uniform(0.28, 0.38)   # opening (a hatch)
    oy, oz = rng.uniform(-0.12, 0.12), rng.uniform(0.35, 0.55)
    wall_w, z_lo, z_hi = 1.4, -0.1, 1.0
    xc = xw + t / 2
    y_l, y_r = oy - w / 2, oy + w / 2
    cell.box((xc, (-wall_w / 2 + y_l) / 2, (z_lo + z_hi) / 2), (t, y_l + wall_w / 2, z_hi - z_lo))
    cell.box((xc, (wall_w / 2 + y_r) / 2, (z_lo + z_hi) / 2), (t, wall_w / 2 - y_r, z_hi - z_lo))
    z_b, z_t = oz - h / 2, oz + h / 2
    cell.box((xc, oy, (z_lo + z_b) / 2), (t, w, z_b - z_lo))
    cell.box((xc, oy, (z_t + z_hi) / 2), (t, w, z_hi - z_t))
    target = (xw + t + rng.uniform(0.08, 0.16), oy + rng.uniform(-0.05, 0.05),
              oz + rng.uniform(-0.04, 0.04))
    # the hand starts in front of the wall, off the opening, so that the straight line
    # meets the wall: beside the opening, or above / below it
    xs = xw - rng.uniform(0.12, 0.2)
    e = rng.uniform(0.18, 0.28)
    if rng.random() < 0.4:
        start = (xs, oy + rng.choice([-1, 1]) * (w / 2 + e), oz + rng.uniform(-0.1, 0.1))
    else:
        below = oz - h / 2 - e
        sz = below if below > 0.12 and rng.random() < 0.5 else oz + h / 2 + e
        start = (xs, oy + rng.uniform(-0.1, 0.1), sz)
    return target, start


def _sphere(rng, cell: Cell):
    r = rng.uniform(0.08, 0.14)
    c = np.array([rng.uniform(0.42, 0.58), rng.uniform(-0.15, 0.15), rng.uniform(0.25, 0.5)])
    u = rng.normal(size=3)
    u[2] *= 0.4
    u /= np.linalg.norm(u)
    a, b = rng.uniform(r + 0.08, r + 0.2), rng.uniform(r + 0.08, r + 0.2)
    start, target = c - a * u, c + b * u
    cell.sphere(c + rng.normal(0, 0.015, 3), r)
    if rng.random() < 0.4:
        off = np.cross(u, [0.0, 0.0, 1.0])
        off /= max(np.linalg.norm(off), 1e-9)
        r2 = rng.uniform(0.05, 0.08)
        cell.sphere(c + rng.choice([-1, 1]) * (r + r2 + rng.uniform(0.06, 0.1)) * off, r2)
    return tuple(target), tuple(start)


FAMILIES = {
    "table": _table,
    "pillars": _pillars,
    "overhang": _overhang,
    "shelf": _shelf,
    "bin": _bin,
    "window": _window,
    "sphere": _sphere,
}


# ---------------------------------------------------------------------------- one scene
@dataclass
class Candidate:
    """One generated scene.

    Attributes:
        robot, family, seed: what generated it.
        task: the task dict (robot, map, start, target, duration, dt, obstacles), with robot
            and map paths relative to ``benchmarks/scenes/<robot>/``.
        reason: None when the scene is valid, else why it was rejected.
        goal: (N,) the collision-free IK goal posture found [rad], or None.
        info: start-target distance [m], straight-motion collision, and the like.
    """

    robot: str
    family: str
    seed: int
    task: dict | None
    reason: str | None
    goal: np.ndarray | None = None
    info: dict = field(default_factory=dict)


def _start_posture(robot, geometry, scene, home, point, rng, tries: int = 6):
    """A free posture with the hand near ``point`` (3,) [m]: DLS from home + noise."""
    lo, hi = robot.limits_lower, robot.limits_upper
    for _ in range(tries):
        q0 = np.clip(home + rng.uniform(-0.15, 0.15, len(home)), lo, hi)
        q, _ = ik_solve(robot, point, q0, lo, hi, tolerance=0.01, iterations=80)
        q = np.array(_r(q, 5))
        if float(np.linalg.norm(robot.hand_position(q) - point)) > 0.03:
            continue
        if geometry.collides(q, scene):
            continue
        if len(scene) and geometry.scene_distance(q, scene, cutoff=0.02).distance < 0.02:
            continue
        return q
    return None


def make_scene(robot, family: str, seed: int, profile: Profile | None = None) -> Candidate:
    """Draw one scene of ``family`` with ``default_rng(seed)`` for ``robot`` (a cortical
    Robot), and test it (see the module docstring)."""
    profile = profile or PROFILES[robot.name]
    geometry = robot.collision_geometry
    rng = np.random.default_rng(seed)
    cell = Cell(profile, float(rng.uniform(-0.5, 0.5)))
    target_c, start_c = FAMILIES[family](rng, cell)
    target = np.array(_r(cell.point(*target_c)))
    start_point = cell.point(*start_c)
    obstacles = cell.obstacles
    scene = Scene(parse_obstacles(obstacles))
    cand = Candidate(robot.name, family, seed, None, None)
    goals = ik_solutions(robot, geometry, scene, target, None, count=1, restarts=40,
                         seed=seed, min_clearance=0.005)
    if not goals:
        cand.reason = "target_unreachable"
        return cand
    home = robot.postures[profile.home]
    start = _start_posture(robot, geometry, scene, home, start_point, rng)
    if start is None:
        cand.reason = "start_blocked"
        return cand
    x0 = robot.hand_position(start)
    cand.info["distance"] = float(np.linalg.norm(x0 - target))
    if cand.info["distance"] < 0.25:
        cand.reason = "too_close"
        return cand
    # the goal nearest the start (DLS from the start, when free), else the restarts' one
    near = ik_solutions(robot, geometry, scene, target, start, count=1, restarts=0, seed=seed)
    goal = near[0] if near else goals[0]
    cand.goal = goal
    line = np.linspace(start, goal, 2)
    report = check_trajectory(geometry, scene, Trajectory(np.array([0.0, 1.0]), line,
                                                          robot.joint_names),
                              max_link_step=0.01, max_joint_step=0.01)
    if report.ok:
        cand.reason = "straight_free"
        return cand
    cand.info["straight_collision"] = (report.collisions + report.self_collisions)[0][1:]
    rel = "../../.."
    cand.task = {
        "robot": f"{rel}/robots/{profile.name}.yaml",
        "map": f"{rel}/maps/{profile.name}.npz",
        "start": _r(start, 5),
        "target": {"position": _r(target)},
        "duration": 3.0,
        "dt": 0.01,
        "obstacles": obstacles,
    }
    return cand


def task_yaml(task: dict, header: list[str]) -> str:
    """A task dict as YAML text: comment ``header`` lines, then one key per line and one
    obstacle per line (flow style)."""
    import yaml

    def flow(v) -> str:
        return yaml.safe_dump(v, default_flow_style=True, sort_keys=False, width=10_000).strip()

    lines = [f"# {h}" for h in header]
    lines.append(f"robot: {task['robot']}")
    lines.append(f"map: {task['map']}")
    lines.append(f"start: {flow(task['start'])}")
    lines.append(f"target: {flow(task['target'])}")
    lines.append(f"duration: {task['duration']}")
    lines.append(f"dt: {task['dt']}")
    lines.append("obstacles:")
    for ob in task["obstacles"]:
        lines.append(f"  - {flow(ob)}")
    return "\n".join(lines) + "\n"
