"""The map file's format: a trained :class:`cortical.map.CorticalMap` on disk.

A map file is a NumPy ``.npz`` archive (``numpy.savez``, no pickles; written atomically: a
temporary file, then a rename) holding these arrays:

=============  ==========  ===============================================================
array          shape       meaning
=============  ==========  ===============================================================
``motor``      (M, N)      motor prototypes mu_i [rad], real numbers, finite
``sensory``    (M, S)      sensory prototypes beta_i (hand position first [m]), finite
``variance``   ()          sigma^2 of eq. 1 [rad^2], positive
``meta``       ()          a JSON object (UTF-8 text), see below
``jacobian``   (M, S, N)   optional: local Jacobians of a first-order map
=============  ==========  ===============================================================

and, optionally, the arrays named in :data:`OPTIONAL_ARRAYS` (the map's ``extra``).

``meta`` keys (written by :func:`cortical.training.train`; the ones the toolkit reads are
type-checked on load, others are kept as they are):

* ``format``: the file format version (:data:`FORMAT_VERSION`).
* ``robot``: the robot's name; ``fingerprint``: a mapping (URDF text hash, joints, locked
  joints, end effector, sensors: :attr:`cortical.robot.Robot.fingerprint`) that
  ``load(path, robot=...)`` compares.
* ``joint_names`` (N names), ``sensor_names`` (names of the sensed quantities).
* ``range``: ``{lower: [N numbers], upper: [N numbers]}``, the joint box trained on [rad];
  ``region``: a mapping, ``{workspace: [[x, y, z], [x, y, z]]}`` for a regional map [m].
* ``settings`` (the robot file's ``map:`` block as trained), ``seed``, ``order`` (0 or 1).
* ``neighbours``: k of the k-nearest activation (a positive integer), or null.
* ``metric``: N per-joint weights of eq. 1's norm, absent for the paper's norm.
* ``variant``: the training choices (fit, refine, placement, ...); ``eq2_seconds``,
  ``train_seconds``; ``accuracy`` (:func:`cortical.accuracy.accuracy_summary`) when the CLI
  evaluated the map.

Optional extra arrays: :func:`save` stores ``cmap.extra`` and its ``extra`` argument (a
``dict[str, np.ndarray]``) alongside the arrays above, under their own names; :func:`read`
reads every array of :data:`OPTIONAL_ARRAYS` that the file holds into ``cmap.extra`` (absent
ones are simply missing from that dict; arrays of other names are ignored, as older readers
do). Each must hold finite real numbers (dtype float, int or unsigned int). Their meaning,
shape and consistency with the map are for the module that writes them to check; add a
new one by adding its name and description to :data:`OPTIONAL_ARRAYS`.

Import order: :mod:`cortical.map` imports this module (``CorticalMap.save``, ``load`` and
``check_robot`` are :func:`save`, :func:`read` and :func:`check_robot`), which imports no map:
it reads the arrays into the class it is given. :mod:`cortical.mapfile` is the map file's
public face (:func:`cortical.mapfile.load` reads a :class:`cortical.map.CorticalMap`).
"""

from __future__ import annotations

import json
import zipfile
import zlib
from pathlib import Path

import numpy as np

from .errors import MapError, MapMismatchError
from .files import atomic_output

__all__ = ["save", "read", "check_robot", "FORMAT_VERSION", "REQUIRED_ARRAYS",
           "OPTIONAL_ARRAYS"]

FORMAT_VERSION = 1
REQUIRED_ARRAYS = ("motor", "sensory", "variance", "meta")
_RESERVED = frozenset(REQUIRED_ARRAYS) | {"jacobian"}

# name -> description of the optional extra arrays a map file may hold (``cmap.extra``)
OPTIONAL_ARRAYS: dict[str, str] = {
    "lateral": "(E, 2) int: the lateral connections, edges between element indices",
    "lateral_age": "(E,): the age of each lateral connection",
    "self_clearance": "(M,) [m]: each element's clearance from self-collision",
    "cover_joint": "(P,) int: the sphere cover's parent joint of each sphere",
    "cover_local": "(P, 3) [m]: each sphere's centre in its joint frame",
    "cover_radius": "(P,) [m]: each sphere's radius",
    "cover_obj": "(P,) int: the collision object each sphere covers",
    "cover_self_pairs": "(Q, 2) int: sphere pairs checked for self-collision",
    "cover_excess": "(G,) [m]: each object's support excess (looseness)",
}


def _check_extra(extra: dict, file) -> dict[str, np.ndarray]:
    """The extra arrays as arrays; raises MapError for an unknown name, a non-numeric dtype
    or non-finite values."""
    out = {}
    for name, arr in extra.items():
        if name in _RESERVED or name not in OPTIONAL_ARRAYS:
            raise MapError(f"'{name}' is not an optional map array (known: "
                           f"{sorted(OPTIONAL_ARRAYS)})", file=file)
        arr = np.asarray(arr)
        if arr.dtype.kind not in "fiu":
            raise MapError(f"array '{name}' must hold real numbers, got dtype {arr.dtype}",
                           file=file)
        if not np.all(np.isfinite(arr)):
            raise MapError(f"array '{name}' holds NaN or infinite values", file=file)
        out[name] = arr
    return out


def save(cmap, path: str | Path,
         extra: dict[str, np.ndarray] | None = None) -> Path:
    """Write ``cmap`` to the map file ``path`` (``.npz``) atomically: a temporary file, then a
    rename. ``extra`` (names of :data:`OPTIONAL_ARRAYS`) is stored with ``cmap.extra``,
    overriding arrays of the same name."""
    path = Path(path)
    meta = dict(cmap.meta)
    if cmap.metric is not None:
        meta["metric"] = cmap.metric.tolist()
    if cmap.neighbours is not None:
        meta["neighbours"] = cmap.neighbours
    arrays = {
        "motor": cmap.motor,
        "sensory": cmap.sensory,
        "variance": np.array(cmap.variance),
        "meta": np.array(json.dumps(meta, sort_keys=True)),
    }
    if cmap.jacobian is not None:
        arrays["jacobian"] = cmap.jacobian
    arrays.update(_check_extra({**cmap.extra, **(extra or {})}, path))
    with atomic_output(path) as f:
        np.savez(f, **arrays)
    return path


def read(path: str | Path, cls: type, robot=None):
    """Read a map file into a ``cls`` (:class:`cortical.map.CorticalMap` or a subclass:
    ``cls(motor, sensory, variance, jacobian, meta, extra=extra)``); with ``robot``, check that
    it was trained for that robot.

    Raises MapError for a missing, truncated or malformed file, and MapMismatchError
    (naming the differing fingerprint entries) for a map of another robot.
    """
    path = Path(path)
    if path.is_dir():
        raise MapError("is a folder, expected a map file (.npz)", file=path)
    if not path.is_file():
        raise MapError("map file not found", file=path)
    with open(path, "rb") as f:
        head = f.read(4)
    if len(head) == 4 and head[:2] != b"PK" and head != b"\x93NUM":  # a zip (.npz), a .npy
        raise MapError("not a map file (expected an .npz archive of arrays, as "
                       "'cortical train' writes)", file=path)
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise MapError("not a map file (an .npy array, expected an .npz archive of "
                           "arrays)", file=path)
        with loaded as z:
            names = set(z.files)
            missing = set(REQUIRED_ARRAYS) - names
            if missing:
                raise MapError(f"map file lacks arrays {sorted(missing)}", file=path)
            motor, sensory = z["motor"], z["sensory"]
            variance = z["variance"]
            jacobian = z["jacobian"] if "jacobian" in names else None
            meta_text = str(z["meta"])
            extra = {name: z[name] for name in OPTIONAL_ARRAYS if name in names}
    except MapError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, NotImplementedError,
            zlib.error) as exc:
        raise MapError(f"damaged map file ({type(exc).__name__}: {exc})", file=path) from None
    if variance.shape != ():
        raise MapError(f"array 'variance' must be a scalar, got shape {variance.shape}",
                       file=path)
    try:
        meta = json.loads(meta_text)
    except json.JSONDecodeError:
        raise MapError("array 'meta' is not valid JSON", file=path) from None
    if not isinstance(meta, dict):
        raise MapError("array 'meta' must hold a JSON object", file=path)
    for name, arr in (("motor", motor), ("sensory", sensory), ("variance", variance),
                      ("jacobian", jacobian)):
        if arr is not None and arr.dtype.kind not in "fiu":
            raise MapError(f"array '{name}' must hold real numbers, got dtype {arr.dtype}",
                           file=path)
    names_j = meta.get("joint_names")
    if isinstance(names_j, list) and motor.ndim == 2 and len(names_j) != motor.shape[1]:
        raise MapError(f"array 'motor' has {motor.shape[1]} columns but meta lists "
                       f"{len(names_j)} joints", file=path)
    _check_meta(meta, motor.shape[1] if motor.ndim == 2 else None, path)
    extra = _check_extra(extra, path)
    lateral = extra.get("lateral")
    if lateral is not None and motor.ndim == 2:
        e = np.asarray(lateral)
        if e.ndim != 2 or e.shape[1] != 2 or (len(e) and e.dtype.kind not in "iu") or (len(e) and (
                e.min() < 0 or e.max() >= len(motor) or np.any(e[:, 0] >= e[:, 1]))):
            raise MapError(f"array 'lateral' must be (E, 2) integer pairs i < j of elements "
                           f"0..{len(motor) - 1}", file=path)
    try:
        cmap = cls(motor, sensory, float(variance), jacobian, meta, extra=extra)
    except MapError as exc:
        raise MapError(exc.message, file=path) from None
    except (TypeError, ValueError) as exc:
        raise MapError(f"malformed map file ({exc})", file=path) from None
    names_j = meta.get("joint_names")
    if names_j is not None and len(names_j) != cmap.motor.shape[1]:
        raise MapError(f"meta lists {len(names_j)} joints but 'motor' has "
                       f"{cmap.motor.shape[1]} columns", file=path)
    if robot is not None:
        check_robot(cmap, robot, file=path)
    return cmap


def check_robot(cmap, robot, file=None) -> None:
    """Raise MapMismatchError unless the map's fingerprint equals ``robot.fingerprint`` (and
    MapError unless its arrays have the robot's numbers of joints and sensors)."""
    mine = cmap.meta.get("fingerprint", {})
    theirs = robot.fingerprint
    diff = {k: (mine.get(k), theirs[k]) for k in theirs if mine.get(k) != theirs[k]}
    if diff:
        raise MapMismatchError(diff, file=file)
    if cmap.motor.shape[1] != robot.nq or cmap.sensory.shape[1] != robot.ns:
        raise MapError(f"map arrays are for {cmap.motor.shape[1]} joints and "
                       f"{cmap.sensory.shape[1]} sensors; robot has {robot.nq} and {robot.ns}",
                       file=file)


def _check_meta(meta: dict, N: int | None, path) -> None:
    """Raise MapError unless the meta entries the toolkit reads have the right types."""
    def bad(key, expected):
        raise MapError(f"meta '{key}' must be {expected}, got {meta[key]!r:.60}", file=path)

    if "fingerprint" in meta and not isinstance(meta["fingerprint"], dict):
        bad("fingerprint", "a mapping")
    for key in ("joint_names", "sensor_names"):
        v = meta.get(key)
        if v is not None and not (isinstance(v, list) and all(isinstance(x, str) for x in v)):
            bad(key, "a list of names")
    rng = meta.get("range")
    if rng is not None:
        ok = isinstance(rng, dict) and all(
            isinstance(rng.get(k), list) and (N is None or len(rng[k]) == N)
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in rng[k])
            for k in ("lower", "upper"))
        if not ok:
            bad("range", f"{{lower: [{N} numbers], upper: [{N} numbers]}}")
    k = meta.get("neighbours")
    if k is not None and (not isinstance(k, int) or isinstance(k, bool) or k < 1):
        bad("neighbours", "a positive integer or null")
    w = meta.get("metric")
    if w is not None and not (isinstance(w, list) and all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in w)):
        bad("metric", "a list of numbers")
    region = meta.get("region")
    if region is not None and not isinstance(region, dict):
        bad("region", "a mapping")

