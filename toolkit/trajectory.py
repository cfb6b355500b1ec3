"""The planner's result record and its file formats (``.csv``, ``.json``, ``.npz``).

CSV: the first line is the header ``t,<joint names as in the URDF>,hand_x,hand_y,hand_z``
(times [s], joint positions [rad], hand position [m] in the base frame); the last line is a
comment ``# cortical: {json}`` holding the metadata (read with ``comments="#"`` in numpy or
``comment="#"`` in pandas). A CSV made by another tool needs only ``t`` and the joint columns.

JSON: ``{"times", "joint_names", "postures", "hand", "virtual_target", "potential", "meta"}``.

NPZ: arrays ``times`` (T,), ``postures`` (T, N), ``hand`` (T, 3), ``virtual_target`` (T, 3),
``potential`` (T,), ``joint_names`` (N,) and ``meta`` (a JSON string with the task and map
fingerprints, the seed, the status and the summary).
"""

from __future__ import annotations

import csv
import io
import json
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import TrajectoryError
from .files import atomic_output

__all__ = ["Trajectory", "FORMATS"]

FORMATS = (".csv", ".json", ".npz")


@dataclass(frozen=True)
class Trajectory:
    """A planned (or imported) motion.

    Attributes:
        times: (T,) [s], increasing.
        postures: (T, N) motor vectors [rad] in ``joint_names`` order.
        joint_names: (N,) joint names, as in the URDF.
        hand: (T, 3) hand position [m] (exact forward kinematics), or None.
        virtual_target: (T, 3) virtual target x_v(t) [m], or None.
        potential: (T,) total potential along the motion, or None.
        meta: dict: task/map fingerprints, seed, status, summary, collision report.
    """

    times: np.ndarray
    postures: np.ndarray
    joint_names: tuple[str, ...]
    hand: np.ndarray | None = None
    virtual_target: np.ndarray | None = None
    potential: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.times, float)
        q = np.asarray(self.postures, float)
        if t.ndim != 1 or q.ndim != 2 or len(t) != len(q):
            raise TrajectoryError(f"times (T,) and postures (T, N) disagree: {t.shape} vs "
                                  f"{q.shape}")
        if q.shape[1] != len(self.joint_names):
            raise TrajectoryError(f"postures have {q.shape[1]} columns for "
                                  f"{len(self.joint_names)} joint names")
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
        if self.potential is not None:
            object.__setattr__(self, "potential", np.asarray(self.potential, float).reshape(-1))

    def __len__(self) -> int:
        return len(self.times)

    def with_meta(self, **updates) -> Trajectory:
        return replace(self, meta={**self.meta, **updates})

    # ------------------------------------------------------------------ writing
    def save(self, path: str | Path) -> Path:
        """Write atomically; the format follows the suffix (.csv, .json, .npz)."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in FORMATS:
            raise TrajectoryError(f"unknown trajectory format '{suffix}'; expected one of "
                                  f"{', '.join(FORMATS)}", file=path)
        if suffix == ".npz":
            arrays = {"times": self.times, "postures": self.postures,
                      "joint_names": np.array(self.joint_names),
                      "meta": np.array(json.dumps(self.meta, sort_keys=True, default=_jsonable))}
            for name in ("hand", "virtual_target", "potential"):
                if getattr(self, name) is not None:
                    arrays[name] = getattr(self, name)
            with atomic_output(path) as f:
                np.savez(f, **arrays)
        elif suffix == ".json":
            doc = {"times": self.times.tolist(), "joint_names": list(self.joint_names),
                   "postures": self.postures.tolist(), "meta": self.meta}
            for name in ("hand", "virtual_target", "potential"):
                v = getattr(self, name)
                doc[name] = None if v is None else v.tolist()
            with atomic_output(path, "w") as f:
                json.dump(doc, f, default=_jsonable)
        else:
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            header = ["t", *self.joint_names]
            cols = [self.times[:, None], self.postures]
            if self.hand is not None:
                header += ["hand_x", "hand_y", "hand_z"]
                cols.append(self.hand)
            w.writerow(header)
            for row in np.hstack(cols):
                w.writerow([repr(float(v)) for v in row])
            meta = json.dumps(self.meta, sort_keys=True, default=_jsonable)
            buf.write("# cortical: " + meta + "\n")
            with atomic_output(path, "w") as f:
                f.write(buf.getvalue())
        return path

    # ------------------------------------------------------------------ reading
    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory file (.csv, .json or .npz); raise TrajectoryError if malformed."""
        path = Path(path)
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
        except (ValueError, KeyError, TypeError, OSError, EOFError, zipfile.BadZipFile,
                NotImplementedError) as exc:  # zipfile raises these two for damaged archives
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
            get = lambda k: z[k] if k in z.files else None  # noqa: E731
            meta = json.loads(str(z["meta"])) if "meta" in z.files else {}
            return cls(z["times"], z["postures"], tuple(str(n) for n in z["joint_names"]),
                       get("hand"), get("virtual_target"), get("potential"), meta)

    @classmethod
    def _load_json(cls, path):
        doc = json.loads(Path(path).read_text())
        if not isinstance(doc, dict):
            raise TrajectoryError("expected a JSON object", file=path)
        for k in ("times", "postures", "joint_names"):
            if k not in doc:
                raise TrajectoryError(f"trajectory file lacks key '{k}'", file=path)
        return cls(np.asarray(doc["times"], float), np.asarray(doc["postures"], float),
                   tuple(doc["joint_names"]), _opt(doc.get("hand")),
                   _opt(doc.get("virtual_target")), _opt(doc.get("potential")),
                   doc.get("meta") or {})

    @classmethod
    def _load_csv(cls, path):
        text = Path(path).read_text()
        meta = {}
        rows = []
        for line in text.splitlines():
            if line.startswith("# cortical:"):
                meta = json.loads(line[len("# cortical:"):])
            elif line.strip() and not line.startswith("#"):
                rows.append(line)
        if not rows:
            raise TrajectoryError("empty CSV file", file=path)
        reader = list(csv.reader(rows))
        header = [h.strip() for h in reader[0]]
        if not header or header[0] != "t":
            raise TrajectoryError(f"CSV header must start with 't', got {header[:1]}", file=path)
        hand_cols = [c for c in ("hand_x", "hand_y", "hand_z") if c in header]
        joints = [h for h in header[1:] if h not in hand_cols]
        if not joints:
            raise TrajectoryError("CSV has no joint columns", file=path)
        try:
            data = np.array([[float(v) for v in r] for r in reader[1:]], dtype=float)
        except ValueError as exc:
            raise TrajectoryError(f"CSV holds a non-number ({exc})", file=path) from None
        if data.ndim != 2 or data.shape[1] != len(header):
            raise TrajectoryError(f"CSV rows must have {len(header)} values", file=path)
        col = {h: i for i, h in enumerate(header)}
        hand = data[:, [col[c] for c in hand_cols]] if len(hand_cols) == 3 else None
        return cls(data[:, 0], data[:, [col[j] for j in joints]], tuple(joints), hand,
                   None, None, meta)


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
