"""The robot's collision geometry and its python-fcl distances to a scene and to itself.

Where the geometry comes from:
    Pinocchio builds the URDF's ``<collision>`` elements (the box / sphere / cylinder
    primitives, and the meshes' objects) and ``buildReducedModel`` re-attaches them to the
    same reduced model the :class:`cortical.robot.Robot` moves, so locked joints (the Panda's
    fingers) keep their geometry as rigidly attached objects. Pinocchio never reads a mesh:
    each ``<mesh>`` is given to it as a stand-in sphere whose radius encodes which mesh it is
    (:func:`_stand_in_geometry`; names, frames, joints, placements and order are Pinocchio's
    own, tested against its full build), and the mesh file, resolved as Pinocchio resolves it
    (``package://`` through the robot's package folders), is read only for its hull, by
    trimesh or from the cache. (Pinocchio's mesh loading was most of the set-up of a
    mesh-heavy robot: 1.2 s for the Z1, 1.4 s for the Kinova, 4.6 s for the SO-101.) When a
    mesh does not resolve, Pinocchio's full build runs and names the problem. Using Pinocchio
    rather than a second URDF parser (yourdfpy) means one kinematic model for the map, the
    planner and the collision checks: the placements are ``oMi[parent joint] * placement`` of
    exactly the frames the Jacobians are taken on.

How meshes become python-fcl objects:
    each mesh is read with trimesh (at its URDF scale) and replaced by its convex hull, an
    ``fcl.Convex``. The hull (i) contains the mesh, so a clearance measured on it is a
    conservative (never larger) clearance of the true link; (ii) gives a signed distance
    (penetration depth through libccd's EPA), which the field needs to keep pushing a link out
    of an obstacle, whereas a triangle BVH reports only "in contact"; (iii) is about 40 times
    faster than a BVH query (GJK on about 150 vertices: ~2.6 us per pair for a separated pair,
    against ~110 us for the BVH). The Panda's collision meshes (example-robot-data) are convex
    already (hull vertex count = mesh vertex count), so nothing is lost there.

Distances:
    a separated pair is measured with an unsigned request (GJK, fast); only a pair in
    collision is measured again with ``enable_signed_distance`` (EPA), which gives the
    (negative) penetration depth. Pairs are pruned with bounding spheres of the link geometry
    against cheap obstacle bounds (:meth:`cortical.scene.Scene.lower_bound`): a pair whose
    lower bound exceeds the best distance so far (or the caller's cutoff) is never queried.

Self-collision:
    pairs on the same link, on links joined by one URDF joint (adjacent), on links whose
    relative placement is fixed in the reduced model (same parent joint: they cannot come
    into contact by moving), and the SRDF's ``disable_collisions`` pairs are ignored.

The cache (``RobotGeometry(robot, cache=PATH)``, :func:`geometry_cache_file` beside a map):
    reading the meshes and taking their hulls (trimesh, most of the set-up time) is done once
    per robot; the hulls' arrays, and the resting distance of every self pair
    (:meth:`RobotGeometry.resting_distance`), are kept in an ``.npz`` written atomically. It
    is used only when its key matches: the robot's fingerprint, its joint box, every collision
    object's name, type, mesh file, scale and the SHA-256 of the mesh file's bytes, and the
    versions of Pinocchio, python-fcl and trimesh. Anything else (another key, a damaged or
    unreadable file, arrays of the wrong shape) rebuilds the geometry from the meshes and
    rewrites the file. The python-fcl objects are always built anew from the arrays, so a
    cached geometry measures the same distances as a fresh one, bit for bit.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import fcl
import numpy as np
import pinocchio as pin

from .errors import OutputError, RobotError
from .scene import Scene, load_mesh
from .urdf import resolve_mesh

__all__ = ["DistanceResult", "GEOMETRY_CACHE_VERSION", "RESTING_SAMPLES", "RobotGeometry",
           "geometry_cache_file", "pair_distance", "read_srdf_disabled", "urdf_adjacent_links"]

GEOMETRY_CACHE_VERSION = 2  # 2: the key names mesh objects "mesh" (the stand-in geometry)
RESTING_SAMPLES = 64  # seeded postures per pair for a resting distance (the self field's)

_UNSIGNED = fcl.DistanceRequest(enable_nearest_points=True)
_SIGNED = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)


@dataclass(frozen=True, eq=False)
class DistanceResult:
    """The closest pair of a distance query.

    Attributes:
        distance: signed distance [m] (negative: penetration depth) of the closest pair; for a
            pair with a triangle-BVH mesh in contact, 0. When a cutoff was given and no pair is
            closer than it, a lower bound >= cutoff (and ``link`` is None); inf when there is
            nothing to measure.
        link: robot link of the pair, or None.
        other: the other side: an obstacle label ('obstacles[2] (box)') or a link name.
        obstacle: obstacle index, or None (self-distance, nothing found).
        geometry: index of the robot's collision object, or None.
        point_robot: (3,) witness point on the robot [m], base frame, or None.
        point_other: (3,) witness point on the other side [m], base frame, or None.
    """

    distance: float
    link: str | None = None
    other: str | None = None
    obstacle: int | None = None
    geometry: int | None = None
    point_robot: np.ndarray | None = None
    point_other: np.ndarray | None = None

    def to_dict(self) -> dict:
        return {"distance": float(self.distance), "link": self.link, "other": self.other}


def pair_distance(a: fcl.CollisionObject, b: fcl.CollisionObject, signed: bool = True
                  ) -> tuple[float, np.ndarray, np.ndarray]:
    """Distance of two placed python-fcl objects and the witness points (base frame).

    Returns (d [m], point on a (3,), point on b (3,)). A separated pair: GJK distance. A pair in
    contact: the EPA signed distance (< 0) when ``signed``, else 0 with both points at a contact.
    """
    res = fcl.DistanceResult()
    d = fcl.distance(a, b, _UNSIGNED, res)
    if d >= 0:
        return float(d), np.array(res.nearest_points[0]), np.array(res.nearest_points[1])
    if signed:
        res = fcl.DistanceResult()
        d = fcl.distance(a, b, _SIGNED, res)
        return min(float(d), 0.0), np.array(res.nearest_points[0]), np.array(res.nearest_points[1])
    creq = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
    cres = fcl.CollisionResult()
    fcl.collide(a, b, creq, cres)
    p = np.array(cres.contacts[0].pos) if cres.contacts else np.array(a.getTranslation())
    return 0.0, p, p.copy()


def read_srdf_disabled(path: Path | None) -> set[frozenset[str]]:
    """Link pairs of the SRDF's ``<disable_collisions link1= link2=>`` elements."""
    if path is None:
        return set()
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise RobotError(f"cannot read SRDF: {exc}", file=path) from None
    out = set()
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if a and b:
            out.add(frozenset((a, b)))
    return out


def urdf_adjacent_links(urdf_text: str) -> set[frozenset[str]]:
    """Parent-child link pairs of every URDF joint."""
    root = ET.fromstring(urdf_text)
    out = set()
    for j in root.iter("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            out.add(frozenset((p.get("link"), c.get("link"))))
    return out


@functools.lru_cache(maxsize=256)
def _hull(path: str, scale: tuple, file: str) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of a mesh file at a scale: vertices (V, 3) [m], faces (F, 3); memoized."""
    hull = load_mesh(Path(path), np.asarray(scale), file=file).convex_hull
    return np.asarray(hull.vertices, float), np.asarray(hull.faces, np.int64)


_PRIMITIVES = ("Box", "Sphere", "Cylinder", "Capsule")


def _mesh_file(obj) -> str | None:
    """The mesh file of a collision object whose geometry becomes a hull, else None."""
    if type(obj.geometry).__name__ in _PRIMITIVES:
        return None
    return obj.meshPath if obj.meshPath and Path(obj.meshPath).is_file() else None


def _coal_to_fcl(obj, file, hull: tuple[np.ndarray, np.ndarray] | None = None):
    """Pinocchio (coal) collision geometry -> (fcl geometry, sphere centre (3,), radius) [m].

    ``hull``: a mesh's convex hull (vertices (V, 3), faces (F, 3)) when already known (the
    cache), else it is read from the mesh file."""
    g = obj.geometry
    kind = type(g).__name__
    if hull is not None:  # a mesh (in the stand-in geometry its object is a sphere)
        v, faces = hull
        c = 0.5 * (v.min(0) + v.max(0))
        geom = fcl.Convex(v, len(faces), np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
        return geom, c, float(np.max(np.linalg.norm(v - c, axis=1)))
    if kind == "Box":
        h = np.asarray(g.halfSide, float)
        return fcl.Box(*(2 * h)), np.zeros(3), float(np.linalg.norm(h))
    if kind == "Sphere":
        return fcl.Sphere(float(g.radius)), np.zeros(3), float(g.radius)
    if kind == "Cylinder":
        r, h = float(g.radius), float(g.halfLength)
        return fcl.Cylinder(r, 2 * h), np.zeros(3), math.hypot(r, h)
    if kind == "Capsule":
        r, h = float(g.radius), float(g.halfLength)
        return fcl.Capsule(r, 2 * h), np.zeros(3), r + h
    if _mesh_file(obj) is not None:
        return _coal_to_fcl(obj, file, _hull(obj.meshPath, tuple(float(x) for x in obj.meshScale),
                                             str(file)))
    raise RobotError(f"collision geometry '{obj.name}' of type {kind} is not supported "
                     "(box, sphere, cylinder, capsule, mesh)", file=file)


def geometry_cache_file(map_file: str | Path) -> Path:
    """The collision-geometry cache beside a map file: ``maps/panda.npz`` ->
    ``maps/panda.geometry.npz``."""
    map_file = Path(map_file)
    return map_file.with_name(f"{map_file.stem}.geometry.npz")


def _file_sha256(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def _package_version(name: str) -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "none"


def _cache_key(robot, objects: list, mesh_of: dict) -> str:
    """Hex SHA-256 of everything a cached geometry depends on (see the module docstring);
    ``mesh_of``: {object index: (mesh file, scale (3,))} of the mesh objects."""
    parts = []
    for g, obj in enumerate(objects):
        mesh, scale = mesh_of.get(g, (None, None))
        parts.append([obj.name, "mesh" if mesh else type(obj.geometry).__name__, mesh,
                      [float(x).hex() for x in scale] if mesh else None,
                      _file_sha256(mesh) if mesh else None])
    doc = {"version": GEOMETRY_CACHE_VERSION, "robot": robot.fingerprint,
           "box": [[float(x).hex() for x in robot.lower], [float(x).hex() for x in robot.upper]],
           "objects": parts,
           "packages": {"pinocchio": pin.__version__, "python-fcl": fcl.__version__,
                        "trimesh": _package_version("trimesh")}}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _read_cache(path: Path, key: str, meshes: list[int], G: int) -> dict | None:
    """The cached hulls {object: (vertices, faces)} and resting distances {(g, h, samples): m}
    of a cache file, or None when it is missing, damaged, or made for something else."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"][()]))
            if meta.get("key") != key or meta.get("version") != GEOMETRY_CACHE_VERSION:
                return None
            objs = np.asarray(z["hull_objects"])
            nv, nf = np.asarray(z["hull_vertex_counts"]), np.asarray(z["hull_face_counts"])
            verts = np.asarray(z["hull_vertices"], float)
            faces = np.asarray(z["hull_faces"])
            pairs = np.asarray(z["resting_pairs"])
            dist = np.asarray(z["resting"], float)
            samples = int(z["resting_samples"][()])
    except Exception:  # a damaged cache is rebuilt, never trusted
        return None
    if (objs.tolist() != list(meshes) or nv.shape != objs.shape or nf.shape != objs.shape
            or verts.shape != (int(nv.sum()), 3) or faces.shape != (int(nf.sum()), 3)
            or np.any(nv < 1) or np.any(nf < 1) or not np.all(np.isfinite(verts))
            or faces.dtype.kind not in "iu" or pairs.dtype.kind not in "iu"
            or pairs.shape != (len(dist), 2) or dist.ndim != 1 or not np.all(np.isfinite(dist))
            or (pairs.size and (pairs.min() < 0 or pairs.max() >= G)) or samples < 1):
        return None
    hulls = {}
    v0 = f0 = 0
    for g, a, b in zip(objs.tolist(), nv.tolist(), nf.tolist(), strict=True):
        f = faces[f0: f0 + b].astype(np.int64)
        if f.min() < 0 or f.max() >= a:
            return None
        hulls[g] = (verts[v0: v0 + a].copy(), f)
        v0, f0 = v0 + a, f0 + b
    resting = {(int(g), int(h), samples): float(d)
               for (g, h), d in zip(pairs.tolist(), dist.tolist(), strict=True)}
    return {"hulls": hulls, "resting": resting}


def _write_cache(path: Path, key: str, robot, hulls: dict, resting: dict, samples: int) -> None:
    """Write the cache file atomically (``cortical.files.atomic_output``)."""
    from .files import atomic_output

    objs = sorted(hulls)
    keys = sorted(k for k in resting if k[2] == samples)
    meta = {"version": GEOMETRY_CACHE_VERSION, "key": key, "robot": robot.name,
            "fingerprint": robot.fingerprint}
    empty3 = np.zeros((0, 3))
    with atomic_output(path) as f:
        np.savez(f, meta=np.array(json.dumps(meta)),
                 hull_objects=np.array(objs, np.int64),
                 hull_vertex_counts=np.array([len(hulls[g][0]) for g in objs], np.int64),
                 hull_face_counts=np.array([len(hulls[g][1]) for g in objs], np.int64),
                 hull_vertices=np.concatenate([hulls[g][0] for g in objs]) if objs else empty3,
                 hull_faces=(np.concatenate([hulls[g][1] for g in objs]).astype(np.int64)
                             if objs else empty3.astype(np.int64)),
                 resting_pairs=np.array([k[:2] for k in keys], np.int64).reshape(-1, 2),
                 resting=np.array([resting[k] for k in keys], float),
                 resting_samples=np.array(samples))


def _unreadable_mesh(robot) -> tuple[str, Path, str] | None:
    """The first collision mesh of the URDF that does not read as triangles (trimesh):
    (link, path, why), or None."""
    import trimesh

    root = robot._parse_xml()
    for link in root.iter("link"):
        for mesh in link.findall("collision/geometry/mesh"):
            found, _ = resolve_mesh(mesh.get("filename", ""), robot.urdf_path.parent,
                                    robot.package_dirs, robot.packages)
            if found is None:
                continue
            try:
                m = trimesh.load(found, force="mesh")
                ok = len(getattr(m, "faces", ())) > 0
                why = "no triangles"
            except Exception as exc:  # noqa: BLE001 - any reader failure is the answer
                ok, why = False, " ".join(str(exc).split())[:120] or type(exc).__name__
            if not ok:
                return link.get("name"), found, why
    return None


STAND_IN = 1000.0  # a stand-in sphere's radius is STAND_IN + its mesh's index [m]: no link's


def _stand_in_geometry(robot) -> tuple[pin.GeometryModel, list[tuple[str, tuple]]] | None:
    """The URDF's collision objects as Pinocchio builds them (names, frames, joints,
    placements, order), with every ``<mesh>`` replaced by a stand-in sphere of radius
    STAND_IN + i, so no mesh is read (Pinocchio's mesh loading is most of a mesh-heavy robot's
    set-up: 1.2 s for the Z1, 4.6 s for the SO-101, against the hulls' few ms from the cache).
    Returns (the geometry model, [(mesh file, scale)] by index i), or None when a mesh file
    does not resolve (:func:`cortical.urdf.resolve_mesh`; the full build then names it)."""
    root = ET.fromstring(robot.urdf_text)
    meshes: list[tuple[str, tuple]] = []
    for link in root.iter("link"):
        for geometry in link.findall("collision/geometry"):
            mesh = geometry.find("mesh")
            if mesh is None:
                continue
            found, _ = resolve_mesh(mesh.get("filename", ""), robot.urdf_path.parent,
                                    robot.package_dirs, robot.packages)
            try:
                scale = tuple(float(x) for x in (mesh.get("scale") or "1 1 1").split())
            except ValueError:
                return None
            if found is None or len(scale) != 3:
                return None
            geometry.remove(mesh)
            ET.SubElement(geometry, "sphere", radius=repr(STAND_IN + len(meshes)))
            meshes.append((str(found), scale))
    try:
        geom = pin.buildGeomFromUrdfString(robot.full_model, ET.tostring(root, "unicode"),
                                           pin.GeometryType.COLLISION)
    except (RuntimeError, ValueError):
        return None
    return geom, meshes


def _stand_ins(objects: list, meshes: list[tuple[str, tuple]]) -> dict | None:
    """{object index: (mesh file, scale)} of the stand-in spheres among ``objects`` (each
    mesh once), or None when they do not match ``meshes``."""
    out = {}
    for g, obj in enumerate(objects):
        if type(obj.geometry).__name__ == "Sphere" and obj.geometry.radius >= STAND_IN - 0.5:
            out[g] = meshes[int(round(obj.geometry.radius - STAND_IN))]
    return out if sorted(out.values()) == sorted(meshes) and len(out) == len(meshes) else None


class RobotGeometry:
    """Collision geometry of a :class:`cortical.robot.Robot`, placed at postures mu.

    Attributes:
        robot: the robot.
        names: (G,) collision object names ('panda_link3_0').
        links: (G,) link name of each object.
        objects: (G,) python-fcl CollisionObjects (placed by :meth:`place`).
        joints: (G,) parent joint id of each object in ``robot.model``.
        static: (G,) bool, the objects on the universe joint (the base and what is locked to
            it): no posture moves them, so the scene queries (:meth:`scene_distance`,
            :meth:`collides` with a scene, the sphere cover's :attr:`scene_radius`) leave them
            out, and a robot standing on its table is not in collision at every posture
            (:meth:`static_contacts` lists such contacts, which a plan reports).
        centers: (G, 3) bounding-sphere centres in the parent joint frame [m].
        radii: (G,) bounding-sphere radii [m].
        self_pairs: list of (g, h) object pairs checked for self-collision.
        reach: (G, N) for each object and motor joint, a bound on the distance from the
            joint's axis to any point of the object [m] (1 for prismatic joints): a motion
            dmu moves no point of object g by more than sum_j reach[g, j] |dmu_j|.
        hulls: {object index: (vertices (V, 3) [m], faces (F, 3))}, the convex hull of each
            mesh object, in its object frame.
        cache_file: the cache file (None: no cache); cache_status: what happened to it,
            "loaded", "written", "not written: <why>", or None without a cache.
    """

    def __init__(self, robot, cache: str | Path | None = None) -> None:
        """Args:
            robot: the :class:`cortical.robot.Robot`.
            cache: a cache file (:func:`geometry_cache_file`); read when it matches this
                robot, else (re)written. None: build from the meshes, write nothing.
        """
        self.robot = robot
        # what is built from this geometry once and kept while it lives: its sphere covers
        # ("covers": settings -> (arrays, weakref to the last SphereCover), see
        # cortical.clearance.sphere_cover)
        self._cache: dict = {}
        file = robot.source or robot.urdf_path
        # the stand-in geometry (no mesh read: the hulls come from the cache or trimesh), else
        # Pinocchio's full build (a mesh that does not resolve, or stand-ins that did not
        # come through the build)
        stand_in = _stand_in_geometry(robot)
        mesh_of = None
        for full_geom, stand_meshes in [t for t in (stand_in, (None, None)) if t is not None]:
            if stand_meshes is None:
                full_geom = self._full_geometry(robot, file)
            if robot.locked_joint_ids:
                model, geom = pin.buildReducedModel(robot.reducible_model, full_geom,
                                                    robot.locked_joint_ids,
                                                    robot.reference_configuration)
            else:
                model, geom = robot.full_model.copy(), full_geom
            if model.nq != robot.model.nq or model.njoints != robot.model.njoints:
                raise RobotError("collision model and robot model disagree", file=file)
            objects = list(geom.geometryObjects)
            if stand_meshes is None:
                mesh_of = {g: (obj.meshPath, tuple(float(x) for x in obj.meshScale))
                           for g, obj in enumerate(objects) if _mesh_file(obj) is not None}
            else:
                mesh_of = _stand_ins(objects, stand_meshes)
            if mesh_of is not None:
                break
        self.model = model
        self.data = model.createData()
        self._build(robot, file, objects, mesh_of, cache)

    @staticmethod
    def _full_geometry(robot, file) -> pin.GeometryModel:
        """Pinocchio's collision geometry of the URDF, meshes read (errors named by link)."""
        try:
            full_geom = pin.buildGeomFromUrdfString(
                robot.full_model, robot.geometry_urdf_text("collision"),
                pin.GeometryType.COLLISION, package_dirs=[str(p) for p in robot.package_dirs])
        except (RuntimeError, ValueError) as exc:
            bad = _unreadable_mesh(robot)
            if bad is not None:
                link, path, why = bad
                raise RobotError(f"link '{link}': cannot read collision mesh {path} ({why})",
                                 file=file) from None
            text = " ".join(str(exc).split()) or "error"
            raise RobotError(f"cannot build collision geometry: {text[:300]}",
                             file=file) from None
        return full_geom

    def _build(self, robot, file, objects: list, mesh_of: dict, cache) -> None:
        """The python-fcl objects and bounds of the collision ``objects`` (mesh objects:
        ``mesh_of`` {index: (file, scale)}, their hulls from the cache or the files)."""
        model = self.model
        meshes = sorted(mesh_of)
        self.geometry_objects = objects
        self.cache_file = None if cache is None else Path(cache)
        self.cache_status: str | None = None
        cached, key = None, None
        if self.cache_file is not None:
            key = _cache_key(robot, objects, mesh_of)
            cached = _read_cache(self.cache_file, key, meshes, len(objects))
        self.hulls: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._resting: dict[tuple[int, int, int], float] = dict(cached["resting"]) if cached \
            else {}
        self.names, self.links, self.objects, joints, placements = [], [], [], [], []
        centers, centers_obj, radii = [], [], []
        for index, obj in enumerate(objects):
            if index in mesh_of:
                self.hulls[index] = cached["hulls"][index] if cached else self._read_hull(
                    robot, file, *mesh_of[index])
            g, c, r = _coal_to_fcl(obj, file, self.hulls.get(index))
            self.names.append(obj.name)
            self.links.append(model.frames[obj.parentFrame].name)
            self.objects.append(fcl.CollisionObject(g, fcl.Transform()))
            joints.append(int(obj.parentJoint))
            placements.append(pin.SE3(obj.placement))
            M = obj.placement
            centers.append(M.rotation @ c + M.translation)
            centers_obj.append(c)
            radii.append(r)
        if not self.objects:
            raise RobotError("the URDF has no <collision> elements", file=file)
        self.joints = np.array(joints, int)
        # objects no motor joint moves (the base, and what is locked to it): their distance to
        # the scene is the same at every posture, so scene queries leave them out
        self.static = self.joints == 0
        self._rot = np.array([p.rotation for p in placements])      # (G, 3, 3) joint -> object
        self._trans = np.array([p.translation for p in placements])  # (G, 3)
        self.centers = np.array(centers)
        self._centers_obj = np.array([c for c in centers_obj])
        self.radii = np.array(radii)
        self._v_index = np.array([model.joints[model.getJointId(j)].idx_v
                                  for j in robot.joint_names])
        self._motor_joint = np.array([model.getJointId(j) for j in robot.joint_names])
        self.self_pairs = self._self_pairs(robot)
        self.reach = self._reach()
        self._mu = None
        if cached is not None:
            self.cache_status = "loaded"
        elif self.cache_file is not None:
            self._resting.update(self._resting_distances(self.self_pairs, RESTING_SAMPLES))
            for obj in self.objects:  # back where a fresh geometry starts
                obj.setTransform(fcl.Transform())
            self._mu = None
            try:
                _write_cache(self.cache_file, key, robot, self.hulls, self._resting,
                             RESTING_SAMPLES)
                self.cache_status = "written"
            except (OutputError, OSError) as exc:  # a read-only folder: just no cache
                self.cache_status = f"not written: {exc}"
        self.R = np.zeros((len(self.objects), 3, 3))
        self.t = np.zeros((len(self.objects), 3))

    # ------------------------------------------------------------------ set-up
    @staticmethod
    def _read_hull(robot, file, path: str, scale: tuple) -> tuple[np.ndarray, np.ndarray]:
        """A mesh's convex hull (:func:`_hull`); an unreadable mesh is named by its link."""
        try:
            return _hull(path, tuple(float(x) for x in scale), str(file))
        except RobotError:
            bad = _unreadable_mesh(robot)
            if bad is not None:
                link, found, why = bad
                raise RobotError(f"link '{link}': cannot read collision mesh {found} ({why})",
                                 file=file) from None
            raise

    def _self_pairs(self, robot) -> list[tuple[int, int]]:
        disabled = (read_srdf_disabled(robot.srdf_path) | urdf_adjacent_links(robot.urdf_text)
                    | getattr(robot, "disabled_collisions", set()))
        pairs = []
        G = len(self.objects)
        for g in range(G):
            for h in range(g + 1, G):
                a, b = self.links[g], self.links[h]
                if a == b or frozenset((a, b)) in disabled or self.joints[g] == self.joints[h]:
                    continue
                pairs.append((g, h))
        return pairs

    def _reach(self) -> np.ndarray:
        m = self.model
        G, N = len(self.objects), len(self._motor_joint)
        out = np.zeros((G, N))
        for g in range(G):
            jg = int(self.joints[g])
            chain = []  # joints from jg up to the root
            j = jg
            while j > 0:
                chain.append(j)
                j = m.parents[j]
            for n, a in enumerate(int(x) for x in self._motor_joint):
                if a not in chain:
                    continue
                if m.joints[a].shortname().replace("JointModel", "").startswith("P"):
                    out[g, n] = 1.0  # prismatic: every point moves by |dq|
                    continue
                # distance from joint a's origin to any point of g, bounded along the chain
                below = chain[: chain.index(a)]  # joints strictly between a (excl.) and jg (incl.)
                arm = sum(float(np.linalg.norm(m.jointPlacements[k].translation)) for k in below)
                out[g, n] = arm + float(np.linalg.norm(self.centers[g])) + self.radii[g]
        return out

    @functools.cached_property
    def chain(self) -> tuple | None:
        """The joint chain of ``model`` as the compiled kernels take it
        (:func:`cortical.chain.chain_arrays`; None when they do not model a joint), built and
        checked against Pinocchio once per geometry."""
        from .chain import chain_arrays

        return chain_arrays(self.model, self.robot)

    def resting_distance(self, g: int, h: int, samples: int = RESTING_SAMPLES) -> float:
        """The median python-fcl distance [m] of objects g and h over ``samples`` postures
        drawn uniformly in the joint box (numpy default_rng(0)): how close the two parts sit
        at a typical posture. Memoized per geometry; with a cache file, every self pair's at
        ``RESTING_SAMPLES`` comes from it. Places the geometry (as any query does)."""
        key = (int(g), int(h), int(samples))
        if key not in self._resting:
            self._resting.update(self._resting_distances([key[:2]], key[2]))
        return self._resting[key]

    def _resting_distances(self, pairs, samples: int) -> dict:
        """{(g, h, samples): resting distance [m]} of object pairs, one placement per posture."""
        robot = self.robot
        mu = np.random.default_rng(0).uniform(robot.lower, robot.upper, (samples, robot.nq))
        d = np.empty((len(pairs), samples))
        for k, m in enumerate(mu):
            self.place(m)
            for p, (g, h) in enumerate(pairs):
                d[p, k] = pair_distance(self.objects[g], self.objects[h], True)[0]
        return {(int(g), int(h), int(samples)): float(np.median(d[p]))
                for p, (g, h) in enumerate(pairs)}

    # ------------------------------------------------------------------ placement
    def placements(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Object placements at mu (N,) [rad]: rotations (G, 3, 3), translations (G, 3) [m]."""
        q = self.robot.configuration(np.asarray(mu, float))
        pin.forwardKinematics(self.model, self.data, q)
        Rj = np.array([self.data.oMi[j].rotation for j in range(self.model.njoints)])
        tj = np.array([self.data.oMi[j].translation for j in range(self.model.njoints)])
        R = Rj[self.joints] @ self._rot
        t = np.einsum("gab,gb->ga", Rj[self.joints], self._trans) + tj[self.joints]
        return R, t

    def sphere_centers(self, mu: np.ndarray) -> np.ndarray:
        """Bounding-sphere centres of every object at postures mu (K, N) -> (K, G, 3) [m]."""
        mu = np.atleast_2d(np.asarray(mu, float))
        out = np.empty((len(mu), len(self.objects), 3))
        nj = self.model.njoints
        for k, m in enumerate(mu):
            pin.forwardKinematics(self.model, self.data, self.robot.configuration(m))
            oMi = self.data.oMi
            Rj = np.array([oMi[j].rotation for j in range(nj)])
            tj = np.array([oMi[j].translation for j in range(nj)])
            out[k] = np.einsum("gab,gb->ga", Rj[self.joints], self.centers) + tj[self.joints]
        return out

    def place(self, mu: np.ndarray) -> RobotGeometry:
        """Move every collision object to posture mu (N,) [rad] (no-op if already there)."""
        mu = np.asarray(mu, float)
        if self._mu is not None and np.array_equal(mu, self._mu):
            return self
        self.R, self.t = self.placements(mu)
        for obj, R, t in zip(self.objects, self.R, self.t, strict=True):
            obj.setTransform(fcl.Transform(R, t))
        self._mu = mu.copy()
        return self

    def object_placements(self, R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Placements of every collision object given joint placements R (K, J, 3, 3),
        t (K, J, 3) [m] (a batched forward kinematics such as
        :meth:`cortical.clearance.SphereCover.poses_and_centers`): rotations (K, G, 3, 3),
        translations (K, G, 3) [m]."""
        Rj = R[:, self.joints]
        return (np.einsum("kgab,gbc->kgac", Rj, self._rot),
                np.einsum("kgab,gb->kga", Rj, self._trans) + t[:, self.joints])

    def place_objects(self, R: np.ndarray, t: np.ndarray, objects) -> None:
        """Move only the collision objects ``objects`` (indices) to their placements R (G, 3,
        3), t (G, 3) [m] at one posture (:meth:`object_placements`); the next :meth:`place`
        places every object anew."""
        for g in objects:
            self.objects[g].setTransform(fcl.Transform(R[g], t[g]))
        self._mu = None

    # ------------------------------------------------------------------ queries
    def scene_distance(self, mu: np.ndarray, scene: Scene, cutoff: float = math.inf
                       ) -> DistanceResult:
        """Smallest robot-obstacle distance at posture mu (N,) [rad].

        Args:
            cutoff: pairs whose lower bound is beyond it are not queried [m]; if none is
                closer, the result holds a lower bound >= cutoff and no link.
        """
        if len(scene) == 0:
            return DistanceResult(math.inf)
        self.place(mu)
        lb = scene.lower_bound(self._centers_world()) - self.radii[:, None]  # (G, O)
        lb[self.static] = np.inf  # no posture moves them (see ``static``)
        order = np.argsort(lb, axis=None)
        low = float(lb.min())
        best = DistanceResult(low if math.isinf(cutoff) else max(low, cutoff))
        best_d = cutoff
        O = len(scene)
        for flat in order:
            g, o = divmod(int(flat), O)
            if lb[g, o] >= best_d:
                break
            d, pr, po = pair_distance(self.objects[g], scene.objects[o], scene.signed[o])
            if d < best_d:
                best_d = d
                best = DistanceResult(d, self.links[g], scene.label(o), o, g, pr, po)
        return best

    def self_distance(self, mu: np.ndarray, cutoff: float = math.inf) -> DistanceResult:
        """Smallest distance between the object pairs of ``self_pairs`` at posture mu (N,)."""
        if not self.self_pairs:
            return DistanceResult(math.inf)
        self.place(mu)
        c = self._centers_world()
        pairs = np.array(self.self_pairs)
        lb = (np.linalg.norm(c[pairs[:, 0]] - c[pairs[:, 1]], axis=1)
              - self.radii[pairs[:, 0]] - self.radii[pairs[:, 1]])
        best_d = cutoff
        best = DistanceResult(max(float(lb.min()), cutoff) if not math.isinf(cutoff)
                              else float(lb.min()))
        for p in np.argsort(lb):
            if lb[p] >= best_d:
                break
            g, h = self.self_pairs[p]
            d, pg, ph = pair_distance(self.objects[g], self.objects[h], True)
            if d < best_d:
                best_d = d
                best = DistanceResult(d, self.links[g], self.links[h], None, g, pg, ph)
        return best

    def collides(self, mu: np.ndarray, scene: Scene | None = None, *, self_collision: bool = True
                 ) -> list[tuple[str, str]]:
        """Colliding (link, other) pairs at posture mu (N,): obstacles, then self-collisions.

        A pair touching (distance <= 0) is in collision. Each (link, other) appears once.
        """
        self.place(mu)
        c = self._centers_world()
        req = fcl.CollisionRequest()
        # the moving objects against the scene (no posture moves the static ones)
        out = self._scene_contacts(c, scene, ~self.static) if scene is not None else []
        if self_collision:
            for g, h in self.self_pairs:
                if np.linalg.norm(c[g] - c[h]) > self.radii[g] + self.radii[h]:
                    continue
                if fcl.collide(self.objects[g], self.objects[h], req, fcl.CollisionResult()):
                    pair = (self.links[g], self.links[h])
                    if pair not in out:
                        out.append(pair)
        return out

    def static_contacts(self, scene: Scene) -> list[tuple[str, str]]:
        """(link, obstacle) pairs in contact between the :attr:`static` objects and the scene
        (the same at every posture; the scene queries leave them out)."""
        if scene is None or not len(scene) or not self.static.any():
            return []
        self.place(0.5 * (self.robot.lower + self.robot.upper))  # any posture: they stay
        return self._scene_contacts(self._centers_world(), scene, self.static)

    def _scene_contacts(self, c: np.ndarray, scene: Scene, objects: np.ndarray
                        ) -> list[tuple[str, str]]:
        """(link, obstacle) pairs in contact among the placed ``objects`` ((G,) bool) and
        the scene, each once; c (G, 3): the placed bounding-sphere centres [m]."""
        out: list[tuple[str, str]] = []
        if not len(scene):
            return out
        lb = scene.lower_bound(c) - self.radii[:, None]
        lb[~objects] = np.inf
        req = fcl.CollisionRequest()
        for g, o in zip(*np.nonzero(lb <= 0.0), strict=True):
            if fcl.collide(self.objects[g], scene.objects[o], req, fcl.CollisionResult()):
                pair = (self.links[g], scene.label(int(o)))
                if pair not in out:
                    out.append(pair)
        return out

    def _centers_world(self) -> np.ndarray:
        """(G, 3) bounding-sphere centres at the placed posture [m]."""
        return np.einsum("gab,gb->ga", self.R, self._centers_obj) + self.t

    # ------------------------------------------------------------------ derivatives
    def point_jacobian(self, mu: np.ndarray, geometry: int, point: np.ndarray) -> np.ndarray:
        """d p / d mu (3, N) of a point rigidly attached to object ``geometry``, at posture mu.

        Args:
            point: (3,) the point's position at mu [m], base frame.
        """
        q = self.robot.configuration(np.asarray(mu, float))
        pin.computeJointJacobians(self.model, self.data, q)
        j = int(self.joints[geometry])
        J = pin.getJointJacobian(self.model, self.data, j, pin.LOCAL_WORLD_ALIGNED)
        r = np.asarray(point, float) - self.data.oMi[j].translation
        # v_p = v_o + w x r = v_o - r x w = v_o - [r]x w
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        Jp = J[:3] - skew @ J[3:]
        return self.robot.motor_columns(Jp)

    def distance_gradient(self, mu: np.ndarray, result: DistanceResult, eps: float = 1e-6
                          ) -> np.ndarray | None:
        """d distance / d mu (N,) of a robot-obstacle result, from its witness points.

        With n = (p_robot - p_obstacle) / d (the unit normal that moves the robot away; valid
        for d > 0 and, with signed distance, d < 0), d d / d mu = n^T J_p(mu). Returns None when
        |d| < eps (the normal is undefined there; callers fall back to finite differences).
        """
        if result.geometry is None or abs(result.distance) < eps:
            return None
        diff = result.point_robot - result.point_other
        nrm = float(np.linalg.norm(diff))
        if nrm < eps:
            return None
        n = diff / nrm * (1.0 if result.distance > 0 else -1.0)
        return n @ self.point_jacobian(mu, result.geometry, result.point_robot)

    def motion_bound(self, dmu: np.ndarray) -> float:
        """Largest displacement [m] of any robot point along the straight joint motion dmu (N,)."""
        return float(np.max(self.reach @ np.abs(np.asarray(dmu, float))))

    def __repr__(self) -> str:
        return (f"RobotGeometry({self.robot.name!r}, {len(self.objects)} objects on "
                f"{len(set(self.links))} links, {len(self.self_pairs)} self pairs)")
