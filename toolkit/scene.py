"""Obstacles of a task and the python-fcl scene built from them (section 5 of the paper).

A task's ``obstacles:`` list holds one mapping per obstacle, in the robot's base frame:

    type: box        size: [sx, sy, sz]            full edge lengths [m]
    type: sphere     radius: r                     [m]
    type: cylinder   radius: r, length: l          axis along the obstacle's z, l = full height [m]
    type: capsule    radius: r, length: l          axis along z, l = distance between the two
                                                   hemisphere centres (FCL's convention) [m]
    type: mesh       file: path (relative to the task file), scale: s or [sx, sy, sz] (default 1),
                     convex: false (default: exact triangle BVH; true: its convex hull)

and on every one ``position: [x, y, z]`` [m] (default [0, 0, 0]) plus at most one of
``rpy: [roll, pitch, yaw]`` [rad] (fixed axes as in URDF: R = Rz(yaw) Ry(pitch) Rx(roll)) or
``quaternion: [x, y, z, w]`` (scalar last, normalized on reading). No orientation = identity.

:func:`parse_obstacles` validates such a list once and gives :class:`Obstacle` objects, each
with its placement (:attr:`Obstacle.transform`); everything downstream (the scene, the
pictures of :mod:`cortical.figures`, the replay of :mod:`cortical.replay`) takes those objects.
A trajectory records its task's obstacles as mappings in ``meta["obstacles"]``
(:meth:`Obstacle.to_dict`, absolute mesh paths); :func:`obstacles_of` parses them back.

:class:`Scene` holds the python-fcl collision objects and, for pruning, a cheap lower bound on
the distance from any point to each obstacle (:meth:`Scene.lower_bound`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import fcl
import numpy as np

from .errors import RobotError, SpecError, UnknownKeyError
from .files import sha256_text
from .rotations import quaternion_to_matrix, rpy_to_matrix

__all__ = [
    "OBSTACLE_TYPES",
    "Obstacle",
    "Scene",
    "parse_obstacles",
    "as_obstacle",
    "obstacles_of",
    "obstacle_transform",
    "rpy_to_matrix",
    "quaternion_to_matrix",
    "trimesh_to_fcl",
]

# type -> (required shape keys, optional shape keys)
OBSTACLE_TYPES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "box": (("size",), ()),
    "sphere": (("radius",), ()),
    "cylinder": (("radius", "length"), ()),
    "capsule": (("radius", "length"), ()),
    "mesh": (("file",), ("scale", "convex")),
}
_POSE_KEYS = ("position", "rpy", "quaternion")
# a quaternion's norm may differ from 1 by this much (values rounded to 3 decimals are within
# 2e-3); it is normalized
QUATERNION_TOLERANCE = 1e-2


# ---------------------------------------------------------------------------- obstacles
@dataclass(frozen=True, eq=False)
class Obstacle:
    """One obstacle in the robot's base frame.

    Attributes:
        type: 'box', 'sphere', 'cylinder', 'capsule' or 'mesh'.
        size: (3,) full edge lengths of a box [m], else None.
        radius: sphere/cylinder/capsule radius [m], else None.
        length: cylinder height or capsule segment length [m], else None.
        file: absolute path of a mesh file, else None.
        scale: (3,) mesh scale [-], else None.
        convex: mesh only: use the convex hull (signed distance) instead of the triangle BVH.
        position: (3,) centre [m].
        rotation: (3, 3) orientation, obstacle frame -> base frame.
        orientation: ('rpy', (3,)) or ('quaternion', (4,)) as given, for :meth:`to_dict`.
        transform: (4, 4) homogeneous placement, obstacle frame -> base frame (a property,
            from ``rotation`` and ``position``).
    """

    type: str
    position: np.ndarray
    rotation: np.ndarray
    size: np.ndarray | None = None
    radius: float | None = None
    length: float | None = None
    file: Path | None = None
    scale: np.ndarray | None = None
    convex: bool = False
    orientation: tuple = ("rpy", (0.0, 0.0, 0.0))

    @property
    def transform(self) -> np.ndarray:
        """(4, 4) homogeneous placement, obstacle frame -> base frame: [[R, p], [0, 1]]."""
        return _homogeneous(self.rotation, self.position)

    def to_dict(self) -> dict:
        """The normalized mapping (absolute mesh path), the input of the scene fingerprint."""
        d: dict = {"type": self.type}
        if self.size is not None:
            d["size"] = [float(v) for v in self.size]
        if self.radius is not None:
            d["radius"] = float(self.radius)
        if self.length is not None:
            d["length"] = float(self.length)
        if self.file is not None:
            d["file"] = str(self.file)
            d["scale"] = [float(v) for v in self.scale]
            d["convex"] = bool(self.convex)
        d["position"] = [float(v) for v in self.position]
        d[self.orientation[0]] = [float(v) for v in self.orientation[1]]
        return d

    def __repr__(self) -> str:
        return f"Obstacle({json.dumps(self.to_dict())})"


def _homogeneous(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = position
    return T


def _number(value, key, file, *, positive=True) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SpecError(f"expected a finite number, got {value!r}", key=key, file=file,
                        expected="number", got=value)
    if positive and value <= 0:
        raise SpecError(f"expected a positive number, got {value!r}", key=key, file=file,
                        expected="> 0", got=value)
    return float(value)


def _vector(value, n, key, file, *, positive=False) -> np.ndarray:
    if not isinstance(value, list | tuple) or len(value) != n:
        got = len(value) if isinstance(value, list | tuple) else type(value).__name__
        raise SpecError(f"expected a list of {n} numbers, got {got} (it must hold {n} finite "
                        "numbers)", key=key, file=file,
                        expected=n, got=value)
    return np.array([_number(v, key, file, positive=positive) for v in value])


def _parse_pose(raw: dict, where: str, file) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Position (3,) [m], rotation (3, 3) and orientation as given, from a mapping's
    ``position`` and ``rpy`` or ``quaternion`` (other keys are not looked at)."""
    if "rpy" in raw and "quaternion" in raw:
        raise SpecError("give either 'rpy' or 'quaternion', not both", key=f"{where}.quaternion",
                        file=file)
    position = _vector(raw.get("position", [0.0, 0.0, 0.0]), 3, f"{where}.position", file)
    if "quaternion" in raw:
        q = _vector(raw["quaternion"], 4, f"{where}.quaternion", file)
        nq = float(np.linalg.norm(q))
        if abs(nq - 1.0) > QUATERNION_TOLERANCE:
            raise SpecError(f"expected a unit quaternion [x, y, z, w] (norm 1 within "
                            f"{QUATERNION_TOLERANCE:g}; it is then normalized), got norm "
                            f"{nq:.6g}", key=f"{where}.quaternion", file=file,
                            got=raw["quaternion"])
        q = q / nq
        return position, quaternion_to_matrix(q), ("quaternion", tuple(q))
    rpy = _vector(raw.get("rpy", [0.0, 0.0, 0.0]), 3, f"{where}.rpy", file)
    return position, rpy_to_matrix(rpy), ("rpy", tuple(rpy))


def _parse_one(raw, i: int, key: str, file, base_dir: Path | None) -> Obstacle:
    where = f"{key}[{i}]"
    if not isinstance(raw, dict):
        raise SpecError(f"expected a mapping with a 'type', got {type(raw).__name__}",
                        key=where, file=file, expected="mapping", got=raw)
    if "type" not in raw:
        raise SpecError(f"required key 'type' is missing; one of {', '.join(OBSTACLE_TYPES)}",
                        key=f"{where}.type", file=file, expected=list(OBSTACLE_TYPES))
    kind = raw["type"]
    if not isinstance(kind, str) or kind not in OBSTACLE_TYPES:
        raise SpecError(f"unknown obstacle type {kind!r}; valid: {', '.join(OBSTACLE_TYPES)}",
                        key=f"{where}.type", file=file, expected=list(OBSTACLE_TYPES), got=kind)
    required, optional = OBSTACLE_TYPES[kind]
    allowed = ("type", *required, *optional, *_POSE_KEYS)
    for k in raw:
        if not isinstance(k, str) or k not in allowed:
            raise UnknownKeyError(f"{where}.{k}", allowed, file=file)
    for k in required:
        if k not in raw:
            raise SpecError(f"missing '{k}', required for a {kind}", key=f"{where}.{k}",
                            file=file, expected="a value")
    position, rotation, orientation = _parse_pose(raw, where, file)
    kw: dict = {}
    if kind == "box":
        kw["size"] = _vector(raw["size"], 3, f"{where}.size", file, positive=True)
    if "radius" in required:
        kw["radius"] = _number(raw["radius"], f"{where}.radius", file)
    if "length" in required:
        kw["length"] = _number(raw["length"], f"{where}.length", file)
    if kind == "mesh":
        name = raw["file"]
        if not isinstance(name, str) or not name:
            raise SpecError("expected a file path", key=f"{where}.file", file=file, got=name)
        path = Path(name)
        if not path.is_absolute():
            path = (base_dir or Path(".")) / path
        path = path.resolve()
        if not path.is_file():
            raise SpecError(f"mesh file not found: {path}", key=f"{where}.file", file=file,
                            expected="an existing mesh file", got=name)
        load_mesh(path, None, file=file, key=f"{where}.file")  # unreadable: named here
        kw["file"] = path
        scale = raw.get("scale", 1.0)
        if isinstance(scale, list | tuple):
            kw["scale"] = _vector(scale, 3, f"{where}.scale", file, positive=True)
        else:
            kw["scale"] = np.full(3, _number(scale, f"{where}.scale", file))
        convex = raw.get("convex", False)
        if not isinstance(convex, bool):
            raise SpecError(f"expected true or false, got {convex!r}", key=f"{where}.convex",
                            file=file, got=convex)
        kw["convex"] = convex
    position.setflags(write=False)
    rotation.setflags(write=False)
    return Obstacle(type=kind, position=position, rotation=rotation, orientation=orientation, **kw)


def parse_obstacles(raw, *, file=None, base_dir=None, key: str = "obstacles"
                    ) -> tuple[Obstacle, ...]:
    """Obstacles from a task file's ``obstacles:`` list (None or [] -> no obstacles).

    Args:
        raw: the YAML value, a list of mappings (see the module docstring for the keys).
        file: the task file, named in errors.
        base_dir: folder mesh paths are relative to (default: the task file's folder).
        key: the key path of the list, for errors (``obstacles[2].radius``).
    Raises:
        SpecError / UnknownKeyError naming the file and the key.
    """
    if raw is None:
        return ()
    if not isinstance(raw, list | tuple):
        raise SpecError(f"expected a list of obstacles, got {type(raw).__name__}", key=key,
                        file=file, expected="list", got=raw)
    if base_dir is None and file is not None:
        base_dir = Path(file).parent
    base_dir = Path(base_dir) if base_dir is not None else None
    return tuple(_parse_one(r, i, key, file, base_dir) for i, r in enumerate(raw))


def as_obstacle(value, index: int = 0, *, file=None, base_dir=None,
                key: str = "obstacles") -> Obstacle:
    """An :class:`Obstacle` as it is, or one obstacle mapping parsed as
    :func:`parse_obstacles` does (errors name ``obstacles[index]``)."""
    if isinstance(value, Obstacle):
        return value
    if base_dir is None and file is not None:
        base_dir = Path(file).parent
    return _parse_one(value, index, key, file, None if base_dir is None else Path(base_dir))


def obstacles_of(trajectory, *, base_dir=None) -> tuple[Obstacle, ...]:
    """The obstacles a trajectory records in ``meta["obstacles"]`` (mappings, as
    :meth:`Obstacle.to_dict` writes them), parsed once; relative mesh paths are relative to
    ``base_dir`` (default: the working folder). Raises SpecError naming ``obstacles[i]``."""
    return parse_obstacles(trajectory.meta.get("obstacles"), base_dir=base_dir or Path("."))


def obstacle_transform(obstacle, index: int = 0) -> np.ndarray:
    """Placement (4, 4) in the base frame of an :class:`Obstacle` (its :attr:`~Obstacle.transform`)
    or of a mapping's pose keys alone: ``position`` [m] and ``rpy`` [rad] (R = Rz(y) Ry(p)
    Rx(r), as URDF) or ``quaternion`` [x, y, z, w] (normalized)."""
    if isinstance(obstacle, Obstacle):
        return obstacle.transform
    if not isinstance(obstacle, dict):
        raise SpecError("an obstacle must be a mapping", key=f"obstacles[{index}]", got=obstacle)
    position, rotation, _ = _parse_pose(obstacle, f"obstacles[{index}]", None)
    return _homogeneous(rotation, position)


# ---------------------------------------------------------------------------- fcl objects
def trimesh_to_fcl(mesh, convex: bool):
    """A trimesh mesh -> python-fcl geometry: ``fcl.Convex`` of its hull, or a triangle BVH."""
    if convex:
        hull = mesh.convex_hull
        faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).astype(np.int64).ravel()
        return fcl.Convex(np.asarray(hull.vertices, float), len(hull.faces), faces)
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh.vertices), len(mesh.faces))
    bvh.addSubModel(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64))
    bvh.endModel()
    return bvh


def load_mesh(path: Path, scale: np.ndarray | None = None, *, file=None, key=None):
    """Read a mesh file with trimesh (one mesh, scenes concatenated), scaled."""
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise RobotError(f"cannot read mesh {path}: {exc}", file=file, key=key) from None
    if len(getattr(mesh, "vertices", ())) == 0 or len(getattr(mesh, "faces", ())) == 0:
        raise RobotError(f"mesh {path} has no triangles", file=file, key=key)
    if scale is not None:
        mesh = mesh.copy()
        mesh.apply_scale(np.asarray(scale, float))
    return mesh


@dataclass(frozen=True, eq=False)
class _Bound:
    """Cheap lower bound of the distance from points to an obstacle (pruning).

    kind 'box': half sizes; 'segment': half length along z and radius; 'sphere': radius
    (around ``center`` for meshes).
    """

    kind: str
    rotation: np.ndarray
    center: np.ndarray
    half: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0


def _bound_of(ob: Obstacle, mesh=None) -> _Bound:
    if ob.type == "box":
        return _Bound("box", ob.rotation, ob.position, 0.5 * ob.size)
    if ob.type == "sphere":
        return _Bound("sphere", ob.rotation, ob.position, radius=ob.radius)
    if ob.type in ("cylinder", "capsule"):
        # a cylinder lies inside the capsule of equal radius and length: still a lower bound
        return _Bound("segment", ob.rotation, ob.position, np.array([0, 0, 0.5 * ob.length]),
                      ob.radius)
    v = np.asarray(mesh.vertices)
    c = 0.5 * (v.min(0) + v.max(0))
    r = float(np.max(np.linalg.norm(v - c, axis=1)))
    return _Bound("sphere", ob.rotation, ob.position + ob.rotation @ c, radius=r)


def bound_distance(bound: _Bound, points: np.ndarray) -> np.ndarray:
    """Lower bound of the distance [m] from points (..., 3) [m] to the obstacle, (...)."""
    local = (points - bound.center) @ bound.rotation  # R^T (p - c)
    if bound.kind == "box":
        out = np.maximum(np.abs(local) - bound.half, 0.0)
        inside = np.max(np.abs(local) - bound.half, axis=-1)
        return np.where(inside < 0, inside, np.linalg.norm(out, axis=-1))
    if bound.kind == "segment":
        z = np.clip(local[..., 2], -bound.half[2], bound.half[2])
        q = local.copy()
        q[..., 2] -= z
        return np.linalg.norm(q, axis=-1) - bound.radius
    return np.linalg.norm(local, axis=-1) - bound.radius


class Scene:
    """The obstacles as python-fcl collision objects, with pruning bounds and a fingerprint.

    Attributes:
        obstacles: tuple of :class:`Obstacle`.
        objects: python-fcl ``CollisionObject`` per obstacle, placed in the base frame.
        signed: per obstacle, whether its geometry gives signed distances (all but BVH meshes).
        fingerprint: sha256 of the normalized obstacles JSON (the cache key of the field).
    """

    def __init__(self, obstacles) -> None:
        self.obstacles = tuple(obstacles)
        # what is built from these obstacles once: their arrays for the compiled distances
        # ("primitives", cortical.clearance._primitives)
        self._cache: dict = {}
        self.objects = []
        self.signed = []
        self._bounds = []
        for index, ob in enumerate(self.obstacles):
            mesh = None
            if ob.type == "box":
                geom = fcl.Box(*ob.size)
            elif ob.type == "sphere":
                geom = fcl.Sphere(ob.radius)
            elif ob.type == "cylinder":
                geom = fcl.Cylinder(ob.radius, ob.length)
            elif ob.type == "capsule":
                geom = fcl.Capsule(ob.radius, ob.length)
            else:
                mesh = load_mesh(ob.file, ob.scale, key=f"obstacles[{index}].file")
                geom = trimesh_to_fcl(mesh, ob.convex)
            tf = fcl.Transform(np.asarray(ob.rotation), np.asarray(ob.position))
            self.objects.append(fcl.CollisionObject(geom, tf))
            self.signed.append(ob.type != "mesh" or ob.convex)
            self._bounds.append(_bound_of(ob, mesh))
        doc = json.dumps([ob.to_dict() for ob in self.obstacles], sort_keys=True)
        self.fingerprint = sha256_text(doc)

    def __len__(self) -> int:
        return len(self.obstacles)

    def label(self, i: int) -> str:
        """Name of obstacle i in reports: 'obstacles[i] (box)'."""
        return f"obstacles[{i}] ({self.obstacles[i].type})"

    def lower_bound(self, points: np.ndarray) -> np.ndarray:
        """Lower bounds of the distance from points (..., 3) [m] to each obstacle, (..., O) [m]."""
        points = np.asarray(points, float)
        if not self._bounds:
            return np.full(points.shape[:-1] + (0,), np.inf)
        return np.stack([bound_distance(b, points) for b in self._bounds], axis=-1)

    def __repr__(self) -> str:
        return f"Scene({len(self)} obstacles, fingerprint={self.fingerprint[:12]})"
