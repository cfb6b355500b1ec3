"""The planner's result record and its file formats (``.csv``, ``.json``, ``.npz``).

Every format holds per sample the time, the joint positions and, when known, the joint
velocities and accelerations, the hand position, the virtual target, the potential and the
planned time (the descent's own clock at that point of the path, see :mod:`cortical.timing`).

CSV (read by ``pandas.read_csv``, ``numpy.loadtxt(..., delimiter=",", skiprows=1)`` and
Python's ``csv`` with their defaults: one header line, then numbers only, no comments):
``t,<joints>[,hand_x,hand_y,hand_z][,vel_<joint>...][,acc_<joint>...][,planned_t]``, times
[s], positions [rad], hand [m] in the base frame, velocities [rad/s], accelerations
[rad/s^2]. The columns up to the hand's are those of earlier versions; new ones are appended
after them. The metadata (task and map fingerprints, seed, status, summary, limits) goes to a
sidecar file ``<name>.csv.meta.json`` written next to it (CSV files of earlier versions carry it
in a last ``# cortical: {json}`` line, still read). A CSV made by another tool needs only
``t`` and the joint columns.

JSON: shaped like ROS ``trajectory_msgs/JointTrajectory`` (ROS 2 field names):
``{"header": {"frame_id": ""}, "joint_names": [...], "points": [{"positions", "velocities",
"accelerations", "time_from_start": {"sec", "nanosec"}}, ...], "cortical": {...}}``; the
``cortical`` key holds what the message has no field for (``times`` [s] as floats, ``hand``,
``virtual_target``, ``potential``, ``planned_times``, ``meta``); drop it before handing the
rest to a strict ROS message converter. Files of the earlier layout (``times``, ``postures``
at the top) are still read.

NPZ: arrays ``times`` (T,), ``postures`` (T, N), ``joint_names`` (N,), and when present
``velocities``, ``accelerations`` (T, N), ``hand``, ``virtual_target`` (T, 3), ``potential``,
``planned_times`` (T,), and ``meta`` (a JSON string with the task and map fingerprints, the
seed, the status and the summary).

Reading checks what every format needs: times that strictly increase (an error names the row),
CSV rows with one value per header column and each column named once, JointTrajectory
``time_from_start`` with whole ``sec`` >= 0 and ``nanosec`` in 0..999999999.
"""

from __future__ import annotations

import csv
import io
import json
import math
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import OutputError, TrajectoryError
from .files import atomic_output, check_output_path

__all__ = ["Trajectory", "FORMATS", "meta_path", "META_SUFFIX"]

FORMATS = (".csv", ".json", ".npz")


META_SUFFIX = ".meta.json"  # the CSV's sidecar: <name>.csv.meta.json
_FOLDER = f"is a folder, expected a trajectory file ({', '.join(FORMATS)})"
_ARRAYS = ("hand", "virtual_target", "potential", "velocities", "accelerations",
           "planned_times")


def meta_path(csv_path: str | Path) -> Path:
    """The metadata sidecar of a CSV trajectory file: ``<name>.csv`` -> ``<name>.csv.meta.json``."""
    p = Path(csv_path)
    return p.with_name(p.name + META_SUFFIX)


@dataclass(frozen=True)
class Trajectory:
    """A planned (or imported) motion.

    Attributes:
        times: (T,) [s], non-decreasing (a file that is read must have them strictly
            increasing: :meth:`load`).
        postures: (T, N) motor vectors [rad] in ``joint_names`` order.
        joint_names: (N,) joint names, as in the URDF.
        hand: (T, 3) hand position [m] (exact forward kinematics), or None.
        virtual_target: (T, 3) virtual target x_v(t) [m], or None.
        potential: (T,) total potential along the motion, or None.
        meta: dict: task/map fingerprints, seed, status, summary, collision report.
        velocities: (T, N) joint velocities [rad/s], or None.
        accelerations: (T, N) joint accelerations [rad/s^2], or None.
        planned_times: (T,) the descent's own time [s] at each sample's point of the path
            (the planned timing; ``times`` is the executed one), or None.
    """

    times: np.ndarray
    postures: np.ndarray
    joint_names: tuple[str, ...]
    hand: np.ndarray | None = None
    virtual_target: np.ndarray | None = None
    potential: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    planned_times: np.ndarray | None = None

    def __post_init__(self):
        t = np.asarray(self.times, float)
        q = np.asarray(self.postures, float)
        if t.ndim != 1 or q.ndim != 2 or len(t) != len(q):
            raise TrajectoryError(f"times (T,) and postures (T, N) disagree: {t.shape} vs "
                                  f"{q.shape}")
        if q.shape[1] != len(self.joint_names):
            raise TrajectoryError(f"postures have {q.shape[1]} columns for "
                                  f"{len(self.joint_names)} joint names")
        twice = _repeated(str(j) for j in self.joint_names)
        if twice is not None:
            raise TrajectoryError(f"duplicate joint name {twice}; each joint must appear once")
        if len(t) == 0:
            raise TrajectoryError("trajectory has no samples")
        if not isinstance(self.meta, dict):
            raise TrajectoryError(f"trajectory metadata must be a mapping, got "
                                  f"{type(self.meta).__name__}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise TrajectoryError("trajectory holds NaN or infinite values")
        if np.any(np.diff(t) < 0):
            raise TrajectoryError("times must not decrease")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "postures", q)
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        for name in ("hand", "virtual_target"):
            v = getattr(self, name)
            if v is not None:
                v = np.asarray(v, float)
                if v.shape != (len(t), 3):
                    raise TrajectoryError(f"{name} must be ({len(t)}, 3), got {v.shape}")
                object.__setattr__(self, name, v)
        for name in ("velocities", "accelerations"):
            v = getattr(self, name)
            if v is not None:
                v = np.asarray(v, float)
                if v.shape != q.shape:
                    raise TrajectoryError(f"{name} must be {q.shape} like the postures, got "
                                          f"{v.shape}")
                if not np.all(np.isfinite(v)):
                    raise TrajectoryError(f"{name} hold NaN or infinite values")
                object.__setattr__(self, name, v)
        for name in ("potential", "planned_times"):
            v = getattr(self, name)
            if v is not None:
                v = np.asarray(v, float).reshape(-1)
                if v.shape != t.shape:
                    raise TrajectoryError(f"{name} must be ({len(t)},), got {v.shape}")
                object.__setattr__(self, name, v)

    def __len__(self) -> int:
        return len(self.times)

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.times[-1] - self.times[0])

    def with_meta(self, **updates) -> Trajectory:
        return replace(self, meta={**self.meta, **updates})

    # ------------------------------------------------------------------ writing
    def save(self, path: str | Path) -> Path:
        """Write atomically; the format follows the suffix (.csv, .json, .npz). A CSV also
        writes its metadata sidecar (:func:`meta_path`)."""
        path = Path(path)
        if path.is_dir():
            raise OutputError(f"output path {_FOLDER}", file=path)
        suffix = path.suffix.lower()
        if suffix not in FORMATS:
            raise TrajectoryError(f"unknown trajectory format '{suffix}'; expected one of "
                                  f"{', '.join(FORMATS)}", file=path)
        check_output_path(path)  # a folder that cannot be written: named by the file asked for
        meta_text = json.dumps(self.meta, sort_keys=True, default=_jsonable)
        if suffix == ".npz":
            arrays = {"times": self.times, "postures": self.postures,
                      "joint_names": np.array(self.joint_names), "meta": np.array(meta_text)}
            for name in _ARRAYS:
                if getattr(self, name) is not None:
                    arrays[name] = getattr(self, name)
            with atomic_output(path) as f:
                np.savez(f, **arrays)
        elif suffix == ".json":
            with atomic_output(path, "w") as f:
                json.dump(self.joint_trajectory(), f, default=_jsonable)
        else:
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            header, cols = ["t", *self.joint_names], [self.times[:, None], self.postures]
            if self.hand is not None:
                header += ["hand_x", "hand_y", "hand_z"]
                cols.append(self.hand)
            for prefix, v in (("vel_", self.velocities), ("acc_", self.accelerations)):
                if v is not None:
                    header += [prefix + j for j in self.joint_names]
                    cols.append(v)
            if self.planned_times is not None:
                header.append("planned_t")
                cols.append(self.planned_times[:, None])
            w.writerow(header)
            for row in np.hstack(cols).astype(float).tolist():  # Python floats: repr as is
                w.writerow([repr(v) for v in row])
            side = meta_path(path)
            try:
                with atomic_output(side, "w") as f:
                    f.write(meta_text + "\n")
            except OutputError as exc:  # about the sidecar: name the file the caller asked for
                raise OutputError(f"cannot write its metadata sidecar '{side.name}': "
                                  f"{exc.message}", file=path) from None
            with atomic_output(path, "w") as f:
                f.write(buf.getvalue())
        return path

    def joint_trajectory(self) -> dict:
        """The trajectory as a ROS ``trajectory_msgs/JointTrajectory``-shaped mapping, with
        the rest under the ``cortical`` key (see the module docstring)."""
        points = []
        for k, t in enumerate(self.times):
            sec = int(math.floor(t))
            nsec = int(round((t - sec) * 1e9))
            if nsec >= 1_000_000_000:
                sec, nsec = sec + 1, nsec - 1_000_000_000
            p = {"positions": self.postures[k].tolist(),
                 "velocities": [] if self.velocities is None else self.velocities[k].tolist(),
                 "accelerations": ([] if self.accelerations is None
                                   else self.accelerations[k].tolist()),
                 "effort": [],
                 "time_from_start": {"sec": sec, "nanosec": nsec}}
            points.append(p)
        extra = {"times": self.times.tolist(), "meta": self.meta}
        for name in ("hand", "virtual_target", "potential", "planned_times"):
            v = getattr(self, name)
            extra[name] = None if v is None else v.tolist()
        return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
                "joint_names": list(self.joint_names), "points": points, "cortical": extra}

    # ------------------------------------------------------------------ reading
    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory file (.csv, .json or .npz); raise TrajectoryError if malformed."""
        path = Path(path)
        if path.is_dir():
            raise TrajectoryError(_FOLDER, file=path)
        if not path.is_file():
            raise TrajectoryError("trajectory file not found", file=path)
        suffix = path.suffix.lower()
        try:
            if suffix == ".npz":
                return cls._load_npz(path)
            if suffix == ".json":
                return cls._load_json(path)
            if suffix == ".csv":
                return cls._load_csv(path)
        except TrajectoryError as exc:
            if exc.file is None:
                raise TrajectoryError(exc.message, file=path) from None
            raise
        # zipfile raises EOFError and NotImplementedError for damaged archives
        except (ValueError, KeyError, TypeError, OSError, EOFError, zipfile.BadZipFile,
                NotImplementedError, csv.Error) as exc:
            raise TrajectoryError(f"cannot read trajectory ({type(exc).__name__}: {exc})",
                                  file=path) from None
        raise TrajectoryError(f"unknown trajectory format '{suffix}'; expected one of "
                              f"{', '.join(FORMATS)}", file=path)

    @classmethod
    def _load_npz(cls, path):
        try:
            z = np.load(path, allow_pickle=False)
        except zipfile.BadZipFile as exc:
            raise TrajectoryError(f"damaged trajectory file ({exc})", file=path) from None
        with z:
            for k in ("times", "postures", "joint_names"):
                if k not in z.files:
                    raise TrajectoryError(f"trajectory file lacks array '{k}'", file=path)
            extra = {k: z[k] for k in _ARRAYS if k in z.files}
            meta = json.loads(str(z["meta"])) if "meta" in z.files else {}
            times = z["times"]
            _strictly_increasing(times, path, lambda i: f"row {i + 1}, times[{i}]")
            return cls(times, z["postures"], tuple(str(n) for n in z["joint_names"]),
                       meta=meta, **extra)

    @classmethod
    def _load_json(cls, path):
        doc = json.loads(Path(path).read_text())
        if not isinstance(doc, dict):
            raise TrajectoryError("expected a JSON object", file=path)
        if "points" in doc:
            return cls._from_joint_trajectory(doc, path)
        for k in ("times", "postures", "joint_names"):
            if k not in doc:
                raise TrajectoryError(f"trajectory file lacks key '{k}' (or 'joint_names' and "
                                      "'points' of a JointTrajectory)", file=path)
        times = np.asarray(doc["times"], float)
        _strictly_increasing(times, path, lambda i: f"row {i + 1}, times[{i}]")
        return cls(times, np.asarray(doc["postures"], float),
                   tuple(doc["joint_names"]), _opt(doc.get("hand")),
                   _opt(doc.get("virtual_target")), _opt(doc.get("potential")),
                   doc.get("meta") or {})

    @classmethod
    def _from_joint_trajectory(cls, doc, path):
        if "joint_names" not in doc:
            raise TrajectoryError("JointTrajectory lacks 'joint_names'", file=path)
        points = doc["points"]
        if not isinstance(points, list) or not points:
            raise TrajectoryError("JointTrajectory has no points", file=path)
        extra = doc.get("cortical") or {}
        if not isinstance(extra, dict):
            raise TrajectoryError(f"expected a JSON object, got {type(extra).__name__}",
                                  key="cortical", file=path)
        n = len(doc["joint_names"]) if isinstance(doc["joint_names"], list) else None
        times = []
        for i, p in enumerate(points):
            if not isinstance(p, dict):
                raise TrajectoryError(f"expected a JSON object, got {type(p).__name__}",
                                      key=f"points[{i}]", file=path)
            d = p.get("time_from_start")
            if not isinstance(d, dict):
                raise TrajectoryError(f"point {i} lacks 'time_from_start'", file=path)
            times.append(_duration(d, f"points[{i}].time_from_start", path))
            if "positions" not in p:
                raise TrajectoryError(f"point {i} lacks 'positions'", file=path)
            if n is not None and (not isinstance(p["positions"], list)
                                  or len(p["positions"]) != n):
                got = (len(p["positions"]) if isinstance(p["positions"], list)
                       else type(p["positions"]).__name__)
                raise TrajectoryError(f"expected {n} values (one per joint name), got {got}",
                                      key=f"points[{i}].positions", file=path)
        label = "points"
        if extra.get("times") is not None and len(extra["times"]) == len(points):
            times, label = extra["times"], "cortical.times"  # the exact floats
        times = np.asarray(times, float)
        _strictly_increasing(times, path, lambda i: f"row {i + 1}, {label}[{i}]")
        q = np.asarray([p["positions"] for p in points], float)
        arrays = {}
        for key, name in (("velocities", "velocities"), ("accelerations", "accelerations")):
            rows = [p.get(key) or [] for p in points]
            if all(len(r) == q.shape[1] for r in rows):
                arrays[name] = np.asarray(rows, float)
        for name in ("hand", "virtual_target", "potential", "planned_times"):
            if extra.get(name) is not None:
                arrays[name] = np.asarray(extra[name], float)
        return cls(times, q, tuple(doc["joint_names"]), meta=extra.get("meta") or {}, **arrays)

    @classmethod
    def _load_csv(cls, path):
        text = Path(path).read_text()
        meta = {}
        rows, lines = [], []  # the header and data lines, and their 1-based line numbers
        for number, line in enumerate(text.splitlines(), 1):
            if line.startswith("# cortical:"):
                meta = json.loads(line[len("# cortical:"):])
            elif line.strip() and not line.startswith("#"):
                rows.append(line)
                lines.append(number)
        side = meta_path(path)
        if side.is_file():
            try:
                meta = json.loads(side.read_text())
            except ValueError as exc:
                raise TrajectoryError(f"metadata sidecar is not JSON ({exc})",
                                      file=side) from None
        if not rows:
            raise TrajectoryError("empty CSV file", file=path)
        reader = list(csv.reader(rows))
        header = [h.strip() for h in reader[0]]
        if not header or header[0] != "t":
            raise TrajectoryError(f"CSV header must start with 't', got {header[:1]}", file=path)
        for k, h in enumerate(header):
            if not h:
                raise TrajectoryError(f"line {lines[0]}: column {k + 1} of the header has no "
                                      "name", file=path)
            if h in header[:k]:
                raise TrajectoryError(f"line {lines[0]}: duplicate column {h} (columns "
                                      f"{header.index(h) + 1} and {k + 1}); each column must "
                                      "appear once", file=path)
        special = {"hand_x", "hand_y", "hand_z", "planned_t"}
        joints = [h for h in header[1:] if h not in special
                  and not h.startswith(("vel_", "acc_"))]
        if not joints:
            raise TrajectoryError("CSV has no joint columns", file=path)
        if len(reader) == 1:
            raise TrajectoryError(f"no samples: the CSV has its header (line {lines[0]}) but no "
                                  "data rows", file=path)
        data = np.empty((len(reader) - 1, len(header)))
        for i, (r, number) in enumerate(zip(reader[1:], lines[1:], strict=True)):
            if len(r) != len(header):
                raise TrajectoryError(f"line {number}: expected {len(header)} values (one per "
                                      f"header column), got {len(r)}", file=path)
            for k, v in enumerate(r):
                try:
                    data[i, k] = float(v)
                except ValueError:
                    raise TrajectoryError(f"line {number}: CSV holds a non-number in column "
                                          f"{header[k]}: {v.strip()!r}, expected a number",
                                          file=path) from None
        _strictly_increasing(data[:, 0], path, lambda i: f"row {i + 1}, line {lines[i + 1]}")
        col = {h: i for i, h in enumerate(header)}
        arrays = {}
        hand_cols = [c for c in ("hand_x", "hand_y", "hand_z") if c in col]
        if len(hand_cols) == 3:
            arrays["hand"] = data[:, [col[c] for c in hand_cols]]
        for prefix, name in (("vel_", "velocities"), ("acc_", "accelerations")):
            if all(prefix + j in col for j in joints):
                arrays[name] = data[:, [col[prefix + j] for j in joints]]
        if "planned_t" in col:
            arrays["planned_times"] = data[:, col["planned_t"]]
        return cls(data[:, 0], data[:, [col[j] for j in joints]], tuple(joints), meta=meta,
                   **arrays)


def _strictly_increasing(times, path, where) -> None:
    """Raise TrajectoryError unless the times read from ``path`` strictly increase; ``where(i)``
    names sample i (0-based) in the file (``row 3, line 4``). NaN and infinite times are left
    to the constructor's check, shapes too."""
    t = np.asarray(times, float)
    if t.ndim != 1:
        return
    with np.errstate(invalid="ignore"):
        bad = np.flatnonzero(np.diff(t) <= 0)  # NaN compares False: not reported here
    if len(bad):
        i = int(bad[0]) + 1
        a, b = float(t[i - 1]), float(t[i])
        what = (f"t = {b!r} s repeats the previous row's time" if a == b else
                f"t = {b!r} s comes after t = {a!r} s; times must not decrease")
        raise TrajectoryError(f"times must strictly increase ({where(i)}: {what})", file=path)


def _duration(d: dict, key: str, path) -> float:
    """Seconds of a ROS ``builtin_interfaces/Duration`` mapping (``sec``, ``nanosec``; ROS 1's
    ``secs``, ``nsecs``): whole numbers, sec >= 0 and nanosec in 0..999999999."""
    sec_key = "sec" if "sec" in d or "secs" not in d else "secs"
    nsec_key = "nanosec" if "nanosec" in d or "nsecs" not in d else "nsecs"
    sec, nsec = d.get(sec_key, 0), d.get(nsec_key, 0)
    for name, v in ((sec_key, sec), (nsec_key, nsec)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not float(v).is_integer():
            raise TrajectoryError(f"expected a whole number, got {v!r}", key=f"{key}.{name}",
                                  file=path)
    if sec < 0:
        raise TrajectoryError(f"negative seconds ({sec!r}): a time from the start must be "
                              f"{sec_key} >= 0", key=f"{key}.{sec_key}", file=path)
    if not 0 <= nsec <= 999_999_999:
        raise TrajectoryError(f"{nsec_key} must be in 0..999999999, got {nsec!r}",
                              key=f"{key}.{nsec_key}", file=path)
    return float(sec) + 1e-9 * float(nsec)


def _repeated(names) -> str | None:
    """The first name that occurs twice, or None."""
    seen = set()
    for n in names:
        if n in seen:
            return n
        seen.add(n)
    return None


def _opt(v):
    return None if v is None else np.asarray(v, float)


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o).__name__}")
