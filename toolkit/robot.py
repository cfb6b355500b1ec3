"""The robot's body: URDF, Pinocchio reduced model, joint range and sensors.

A :class:`Robot` is built from a robot file (``robots/<name>.yaml``, see :mod:`cortical.spec`)
or directly from a URDF. Its motor vector ``mu`` holds the positions of ``joints`` in the
order the robot file gives [rad, or m for prismatic joints]; every other joint is locked with
Pinocchio's reduced model. Its forward kinematics is the self-supervision signal of the map:
random postures ``mu`` -> observables ``beta`` (:meth:`Robot.observe`).

Sensors (the columns of ``beta``):
    ``position``              hand position in the base frame, 3 columns [m] (always first)
    ``orientation``           hand rotation matrix, 9 columns, row-major [-]
    ``position:<frame>``      another frame's position, 3 columns [m]
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from .errors import LimitError, RobotError, SpecError, UnknownNameError
from .files import sha256_text
from .spec import (
    DEFAULT_ACCELERATION,
    DEFAULT_JERK,
    DEFAULT_VELOCITY,
    IMPLAUSIBLE_VELOCITY,
    MapSettings,
    MotionLimits,
    RangeAround,
    RobotFile,
    load_robot_file,
)
from .urdf import (
    ERD_PREFIX,
    default_package_dirs,
    example_robot_data_root,
    expand_xacro,
    is_xacro,
    package_hint,
    resolve_mesh,
    resolve_urdf,
)

__all__ = ["Robot", "SENSOR_KINDS"]

SENSOR_KINDS = ("position", "orientation", "position:<frame>")
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])  # of a homogeneous transform


@contextlib.contextmanager
def _captured_stderr():
    """Capture what C++ libraries (urdfdom) print on file descriptor 2; yields a list that
    receives the captured lines when the block ends. Nothing is shown to the user."""
    lines: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all
        yield lines
        return
    with tempfile.TemporaryFile() as tmp:
        try:
            os.dup2(tmp.fileno(), 2)
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines += tmp.read().decode(errors="replace").splitlines()


def _joint_kinds(root: ET.Element) -> dict[str, str]:
    """URDF joint name -> its type ('revolute', 'continuous', 'prismatic', ...)."""
    return {j.get("name"): j.get("type") for j in root.findall("joint")}


def _mimic_joints(root: ET.Element, movable: list[str]) -> dict[str, tuple[str, float, float]]:
    """URDF ``<mimic joint= multiplier= offset=>``: follower -> (master, multiplier, offset);
    q_follower = multiplier * q_master + offset."""
    out = {}
    for j in root.findall("joint"):  # not the <joint> references inside <transmission>
        m = j.find("mimic")
        if m is not None and j.get("name") in movable and m.get("joint") in movable:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                  float(m.get("offset", 0.0)))
    return out


def _reducible(full: pin.Model, lock_ids: list[int]) -> pin.Model:
    """A copy of ``full`` that ``pin.buildReducedModel`` can lock ``lock_ids`` in: a locked
    joint named like another frame (SO-100's joint and link 'gripper') becomes a fixed frame of
    the same name and Pinocchio refuses the ambiguity ('Several frames match the filter'), so
    such a joint is renamed '<name>_joint' in the copy (frame order unchanged)."""
    model = full.copy()
    taken = {f.name for f in model.frames} | set(model.names)
    for jid in lock_ids:
        name = model.names[jid]
        if sum(f.name == name for f in model.frames) < 2:
            continue
        new = name + "_joint"
        while new in taken:
            new += "_"
        taken.add(new)
        model.names[jid] = new
        for i, f in enumerate(model.frames):
            if f.name == name and f.type == pin.FrameType.JOINT:
                f.name = new
                model.frames[i] = f
    return model


def _one_angle(jm) -> bool:
    """A joint with one degree of freedom: revolute or prismatic (nq 1), or continuous
    (Pinocchio's unbounded revolute: nq 2 = (cos, sin), nv 1)."""
    return jm.nv == 1 and jm.nq in (1, 2)


def _set_angle(model: pin.Model, q: np.ndarray, joint: str, value: float) -> None:
    """Put one joint of ``model`` at ``value`` [rad or m] in configuration q (in place)."""
    jm = model.joints[model.getJointId(joint)]
    if jm.nq == 2:
        q[jm.idx_q], q[jm.idx_q + 1] = math.cos(value), math.sin(value)
    else:
        q[jm.idx_q] = value


@dataclass(frozen=True)
class _MotorLayout:
    """Where the motor vector mu (N,) goes in one Pinocchio model's q and v."""

    q_index: np.ndarray      # (N,) first q coordinate of each motor joint
    v_index: np.ndarray      # (N,) its v coordinate
    continuous: np.ndarray   # (N,) bool: (cos, sin) at q_index, q_index + 1
    mimic_q: np.ndarray      # (F,) q coordinate of each follower present in the model
    mimic_col: np.ndarray    # (F,) the master's index in mu
    mimic_mult: np.ndarray   # (F,)
    mimic_offset: np.ndarray  # (F,)
    v_map: np.ndarray        # (model.nv, N): v = v_map @ dmu

    @classmethod
    def of(cls, model: pin.Model, joints, mimic: dict) -> _MotorLayout:
        jms = [model.joints[model.getJointId(j)] for j in joints]
        v_map = np.zeros((model.nv, len(joints)))
        for i, jm in enumerate(jms):
            v_map[jm.idx_v, i] = 1.0
        mq, mc, mm, mo = [], [], [], []
        for f, (master, mult, offset) in mimic.items():
            if master in joints and model.existJointName(f):
                jm = model.joints[model.getJointId(f)]
                col = list(joints).index(master)
                mq.append(jm.idx_q), mc.append(col), mm.append(mult), mo.append(offset)
                v_map[jm.idx_v, col] += mult
        return cls(np.array([jm.idx_q for jm in jms], int), np.array([jm.idx_v for jm in jms], int),
                   np.array([jm.nq == 2 for jm in jms], bool), np.array(mq, int),
                   np.array(mc, int), np.array(mm, float), np.array(mo, float), v_map)

    @property
    def simple(self) -> bool:
        """No continuous joint and no follower: q holds mu at q_index, v at v_index."""
        return not self.continuous.any() and not len(self.mimic_q)

    def configuration(self, q: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """q with the motor joints at mu (N,) and the followers at their masters' values."""
        mu = np.asarray(mu, float)
        if self.simple:
            q[self.q_index] = mu
            return q
        c = self.continuous
        q[self.q_index[~c]] = mu[~c]
        if c.any():
            q[self.q_index[c]] = np.cos(mu[c])
            q[self.q_index[c] + 1] = np.sin(mu[c])
        if len(self.mimic_q):
            q[self.mimic_q] = self.mimic_mult * mu[self.mimic_col] + self.mimic_offset
        return q


def _urdfdom_reason(lines: list[str]) -> str | None:
    """The first 'Error: ...' line urdfdom printed, without its source location."""
    for ln in lines:
        text = ln.strip()
        if text.startswith("Error:"):
            return text[len("Error:"):].strip()
    return None


@dataclass(frozen=True)
class _SensorLayout:
    kinds: tuple[str, ...]          # "position", "orientation", or a frame name for extra positions
    names: tuple[str, ...]          # column names
    frames: tuple[int, ...]         # frame id per sensor


class Robot:
    """A manipulator: reduced Pinocchio model, motor range, sensors, named postures.

    Attributes:
        name: robot name.
        joint_names: (N,) names of the motor joints, mu's order.
        joint_kinds: (N,) their URDF types ('revolute', 'continuous', 'prismatic').
        mimic: URDF mimic joints, follower -> (master, multiplier, offset).
        disabled_collisions: link pairs (frozensets) the robot file's ``disable_collisions``
            removes from the self-collision pairs.
        lower, upper: (N,) the joint box the map covers [rad].
        limits_lower, limits_upper: (N,) the URDF limits [rad].
        velocity_limit: (N,) [rad/s] (robot file ``limits.velocity``, default the URDF's);
        acceleration_limit: (N,) [rad/s^2]; jerk_limit: (N,) [rad/s^3] (robot file
        ``limits``, defaults in :mod:`cortical.spec`).
        sensor_names: (S,) names of beta's columns; hand position first.
        end_effector: name of the hand frame.
        postures: named postures, each (N,) [rad].
        map_settings: training settings of the robot file.
        geometry_cache: the file that caches :attr:`collision_geometry` (set it before first
            use, e.g. to ``cortical.geometry.geometry_cache_file(map_file)``); None: no cache.
    """

    def __init__(
        self,
        urdf: str | Path,
        joints: list[str],
        end_effector: str,
        *,
        sensors: list[str] | None = None,
        locked: dict[str, float] | None = None,
        joint_range: dict | RangeAround | None = None,
        postures: dict[str, list[float]] | None = None,
        map_settings: MapSettings | None = None,
        motion_limits: MotionLimits | None = None,
        position_limits: dict[str, tuple[float, float]] | None = None,
        disable_collisions: list[tuple[str, str]] | None = None,
        name: str | None = None,
        srdf: str | Path | None = None,
        package_dirs: list[Path] | None = None,
        packages: dict[str, Path] | None = None,
        xacro_args: dict[str, str] | None = None,
        source: Path | None = None,
    ) -> None:
        self.source = source
        src = source
        self.urdf_path = Path(urdf)
        self.package_dirs = [Path(p) for p in (package_dirs or
                                               default_package_dirs(self.urdf_path))]
        self.packages = {k: Path(v) for k, v in (packages or {}).items()}
        self.srdf_path = Path(srdf) if srdf else None
        self.warnings: list[str] = []  # one line each, for the CLI to print
        if is_xacro(self.urdf_path):
            self.urdf_text = expand_xacro(self.urdf_path, self.package_dirs, self.packages,
                                          xacro_args, file=src)
        else:
            try:
                self.urdf_text = self.urdf_path.read_text(encoding="utf-8")
            except OSError as exc:
                raise RobotError(f"cannot read URDF: {exc.strerror}",
                                 file=self.urdf_path) from None
            except UnicodeDecodeError:
                raise RobotError("URDF is not UTF-8 text", file=self.urdf_path) from None
        xml_root = self._parse_xml()
        with _captured_stderr() as said:
            try:
                self.full_model = pin.buildModelFromXML(self.urdf_text)
                failure = None
            except (RuntimeError, ValueError) as exc:
                failure = str(exc).strip() or "parse error"
        if failure is not None:
            reason = _urdfdom_reason(said) or failure.splitlines()[0]
            raise RobotError(f"URDF does not parse: {reason}", file=self.urdf_path) from None
        self.check_meshes(xml_root)
        self.name = name or self.full_model.name
        full = self.full_model
        movable = [full.names[j] for j in range(1, full.njoints)]
        if len(set(joints)) != len(joints):
            raise SpecError("joint listed twice", key="joints", file=src, got=joints)
        kinds = _joint_kinds(xml_root)
        self.mimic = _mimic_joints(xml_root, movable)
        unknown = [j for j in joints if j not in movable]
        if unknown:
            raise UnknownNameError("joint", unknown[0], movable, file=src, key="joints")
        bad = [f"'{j}' ({kinds.get(j, full.joints[full.getJointId(j)].shortname())})"
               for j in joints if not _one_angle(full.joints[full.getJointId(j)])]
        if bad:
            raise RobotError(f"joints {', '.join(bad)} cannot be motor joints: only revolute, "
                             "continuous and prismatic joints (one coordinate) can",
                             file=src, key="joints")
        followers = [j for j in joints if j in self.mimic]
        if followers:
            raise RobotError(
                "joints " + ", ".join(f"'{j}' (mimics '{self.mimic[j][0]}')" for j in followers)
                + " follow their masters (URDF <mimic>); list the masters instead",
                file=src, key="joints")
        self.joint_names = tuple(joints)
        self.joint_kinds = tuple(kinds.get(j, "revolute") for j in joints)
        self.locked = {}
        locked = dict(locked or {})
        unknown = [j for j in locked if j not in movable]
        if unknown:
            raise UnknownNameError("joint", unknown[0], movable, file=src, key="locked")
        both = [j for j in locked if j in joints]
        if both:
            raise SpecError(f"joints {both} are both motor joints and locked", key="locked",
                            file=src)
        def follows(j):
            master, mult, offset = self.mimic[j]
            if master in joints:
                return None
            return mult * float(locked.get(master, 0.0)) + offset

        clash = [j for j in locked if j in self.mimic and (
            follows(j) is None or abs(float(locked[j]) - follows(j)) > 1e-9)]
        if clash:
            raise SpecError(
                "joints " + ", ".join(
                    f"'{j}' (mimics '{self.mimic[j][0]}'" + (
                        ", a motor joint)" if follows(j) is None else
                        f", which puts it at {follows(j):.6g}, not {float(locked[j]):.6g})")
                    for j in clash)
                + " follow their masters (URDF <mimic>); lock the masters only",
                key="locked", file=src)
        bad = [j for j in locked if not _one_angle(full.joints[full.getJointId(j)])]
        if bad:
            raise RobotError(f"locked joints {bad} have more than one coordinate (floating, "
                             "planar or spherical): they cannot be locked at one value",
                             file=src, key="locked")
        q_ref = pin.neutral(full)
        for j, v in locked.items():
            _set_angle(full, q_ref, j, float(v))
        # mimic joints whose master is locked are locked where the master puts them; those
        # whose master moves stay in the model and follow it (see configuration())
        values = {j: float(v) for j, v in locked.items()}
        for j, (master, mult, offset) in self.mimic.items():
            if master not in joints:
                values[j] = mult * values.get(master, 0.0) + offset
                _set_angle(full, q_ref, j, values[j])
        lock_ids = [full.getJointId(j) for j in movable
                    if j not in joints and not (j in self.mimic and self.mimic[j][0] in joints)]
        for jid in lock_ids:
            jn = full.names[jid]
            idx = full.joints[jid].idx_q
            self.locked[jn] = [float(x) for x in q_ref[idx: idx + full.joints[jid].nq]]
        self.locked_joint_ids = lock_ids
        self.reference_configuration = q_ref
        self.reducible_model = _reducible(full, lock_ids)
        self.model = (pin.buildReducedModel(self.reducible_model, lock_ids, q_ref) if lock_ids
                      else full.copy())
        self.data = self.model.createData()
        self._hand_data = self.model.createData()  # hand_frame's
        self._hand_views = None  # its oMf[hand] (rotation, translation): views on _hand_data
        self._layout = _MotorLayout.of(self.model, joints, self.mimic)
        self._full_layout = _MotorLayout.of(full, joints, self.mimic)
        self._q_index = self._layout.q_index
        self._v_index = self._layout.v_index
        self._neutral = pin.neutral(self.model)
        self._simple = self._layout.simple
        n = len(joints)
        self._q_is_mu = bool(self._simple and self.model.nq == n
                             and np.array_equal(self._q_index, np.arange(n)))
        self._v_is_mu = bool(self._simple and self.model.nv == n
                             and np.array_equal(self._v_index, np.arange(n)))
        frames = [f.name for f in self.model.frames]
        if not self.model.existFrame(end_effector):
            raise UnknownNameError("frame", end_effector, _unique(frames), file=src,
                                   key="end_effector")
        self.end_effector = end_effector
        self.frame_id = frame_id(self.model, end_effector)
        self._sensors = self._sensor_layout(list(sensors or ["position"]), frames, src)
        self.sensors = tuple(sensors or ["position"])
        kinds = self._sensors.kinds
        # the common sensors, the hand's position (and then its rotation) on one frame
        self._hand_sensors = (self._sensors.frames[0]
                              if kinds in (("position",), ("position", "orientation"))
                              and len(set(self._sensors.frames)) == 1 else None)
        self.limits_lower = self.model.lowerPositionLimit[self._q_index].copy()
        self.limits_upper = self.model.upperPositionLimit[self._q_index].copy()
        circle = self._layout.continuous
        # a continuous joint has no limits: the whole circle once, [-pi, pi] (``range`` may set
        # another interval)
        self.limits_lower[circle], self.limits_upper[circle] = -np.pi, np.pi
        links = [f.name for f in full.frames if f.type == pin.FrameType.BODY]
        unknown = sorted({x for pair in (disable_collisions or []) for x in pair} - set(links))
        if unknown:
            raise UnknownNameError("link", unknown[0], links, file=src, key="disable_collisions")
        self.disabled_collisions = {frozenset(p) for p in (disable_collisions or [])}
        for j, (a, b) in (position_limits or {}).items():
            if j not in self.joint_names:
                raise UnknownNameError("joint", j, self.joint_names, file=src,
                                       key="position_limits")
            if not a < b:
                raise SpecError(f"expected lower < upper, got [{a}, {b}]",
                                key=f"position_limits.{j}", file=src, got=[a, b])
            i = self.joint_names.index(j)
            self.limits_lower[i], self.limits_upper[i] = a, b
        self.postures = {}
        for pname, value in (postures or {}).items():
            if len(value) != len(joints):
                raise SpecError(f"expected {len(joints)} joint values, got {len(value)}",
                                key=f"postures.{pname}", file=src, expected=len(joints), got=value)
            self.postures[pname] = np.asarray(value, dtype=float)
        self.lower, self.upper = self._joint_box(joint_range, src)
        self.map_settings = map_settings or MapSettings()
        self.velocity_limit, self.acceleration_limit, self.jerk_limit, self.limits_source = (
            self._motion_limits(motion_limits or MotionLimits(), src))
        self.geometry_cache: Path | None = None

    # ------------------------------------------------------------------ construction
    def _parse_xml(self) -> ET.Element:
        """The URDF as XML; RobotError with the line of an XML syntax error."""
        try:
            root = ET.fromstring(self.urdf_text)
        except ET.ParseError as exc:
            line = exc.position[0] if exc.position else None
            reason = str(exc).split(":", 1)[0]
            raise RobotError(f"URDF is not valid XML: {reason}", file=self.urdf_path,
                             line=line) from None
        if root.tag != "robot":
            raise RobotError(f"URDF must have a <robot> element at the top, got <{root.tag}>",
                             file=self.urdf_path, line=1)
        return root

    def check_meshes(self, xml_root: ET.Element | None = None) -> None:
        """Check that every ``<mesh filename>`` of the URDF's links resolves to a file (see
        :func:`cortical.urdf.resolve_mesh`).

        A missing collision mesh is a RobotError naming the URDF, its line, the link, the
        missing path, where it was looked for (and, for a ``package://``, the package and the
        robot-file key to set). A missing visual mesh is only needed by the replay: it adds a
        line to :attr:`warnings`, and the replay draws the link's collision geometry instead
        (:meth:`geometry_urdf_text`)."""
        root = xml_root if xml_root is not None else self._parse_xml()
        self.missing_visuals: set[str] = set()
        for link in root.iter("link"):
            for part in ("collision", "visual"):
                for mesh in link.findall(f"{part}/geometry/mesh"):
                    filename = mesh.get("filename")
                    if not filename:
                        raise RobotError(f"link '{link.get('name')}': {part} <mesh> has no "
                                         "filename", file=self.urdf_path,
                                         line=self._line_of("<mesh"))
                    found, tried = resolve_mesh(filename, self.urdf_path.parent,
                                                self.package_dirs, self.packages)
                    if found is not None:
                        continue
                    where = ", ".join(str(t) for t in tried[:4]) or "no folder"
                    line = self._line_of(filename)
                    if part == "visual":
                        self.missing_visuals.add(link.get("name"))
                        self.warnings.append(
                            f"warning: {self.urdf_path}:{line}: link '{link.get('name')}': "
                            f"visual mesh not found: {filename} (looked for {where}); "
                            "training and planning do not need it, the replay draws the "
                            "link's collision geometry instead")
                        continue
                    raise RobotError(
                        f"link '{link.get('name')}': {part} mesh not found: {filename} "
                        f"(looked for {where}){package_hint(filename)}", file=self.urdf_path,
                        line=line, value=filename)

    def geometry_urdf_text(self, kind: str = "collision") -> str:
        """The URDF text Pinocchio builds the ``kind`` ('collision' or 'visual') geometry from:
        every mesh filename replaced by the file it resolves to (the robot file's
        ``packages``, the package folders and ``ROS_PACKAGE_PATH``, see
        :func:`cortical.urdf.resolve_mesh`), and for 'visual' the ``<visual>`` of a link whose
        visual mesh is missing replaced by copies of its ``<collision>``."""
        root = ET.fromstring(self.urdf_text)
        for link in root.iter("link"):
            if kind == "visual" and link.get("name") in self.missing_visuals:
                for v in link.findall("visual"):
                    link.remove(v)
                for c in link.findall("collision"):
                    copy = ET.fromstring(ET.tostring(c))
                    copy.tag = "visual"
                    link.append(copy)
            for mesh in link.findall(f"{kind}/geometry/mesh"):
                found, _ = resolve_mesh(mesh.get("filename", ""), self.urdf_path.parent,
                                        self.package_dirs, self.packages)
                if found is not None:
                    mesh.set("filename", os.path.abspath(found))
        return ET.tostring(root, encoding="unicode")

    def _line_of(self, text: str) -> int | None:
        pos = self.urdf_text.find(text)
        return None if pos < 0 else self.urdf_text.count("\n", 0, pos) + 1

    @classmethod
    def from_file(cls, path: str | Path) -> Robot:
        """Build a robot from a robot YAML file (``robots/<name>.yaml``)."""
        spec, path = load_robot_file(path)
        return cls.from_spec(spec, path)

    @classmethod
    def from_spec(cls, spec: RobotFile, path: Path) -> Robot:
        base = path.parent
        packages = {}
        for name, folder in spec.packages.items():
            f = Path(folder) if Path(folder).is_absolute() else base / folder
            if not f.is_dir():
                raise RobotError(f"package folder not found: {f}", file=path,
                                 key=f"packages.{name}", value=folder)
            packages[name] = f.resolve()
        urdf, package_dirs = resolve_urdf(spec.urdf, base, file=path, packages=packages)
        srdf = None
        if spec.srdf:
            if spec.srdf.startswith(ERD_PREFIX):
                srdf = example_robot_data_root() / spec.srdf[len(ERD_PREFIX):]
            else:
                srdf = Path(spec.srdf) if Path(spec.srdf).is_absolute() else base / spec.srdf
            if not Path(srdf).is_file():
                raise RobotError(f"SRDF file not found: {srdf}", file=path, key="srdf")
        return cls(
            urdf, list(spec.joints), spec.end_effector, sensors=list(spec.sensors),
            locked=dict(spec.locked), joint_range=spec.range, postures=dict(spec.postures),
            map_settings=spec.map, motion_limits=spec.limits,
            position_limits=dict(spec.position_limits),
            disable_collisions=[tuple(p) for p in spec.disable_collisions],
            name=spec.name or path.stem, srdf=srdf,
            package_dirs=package_dirs, packages=packages,
            xacro_args={k: (str(v).lower() if isinstance(v, bool) else str(v))
                        for k, v in spec.xacro_args.items()}, source=path,
        )

    def _motion_limits(self, limits: MotionLimits, src):
        """(velocity, acceleration, jerk) limits, each (N,), and where they come from."""
        n = len(self.joint_names)
        out = []
        for key, default in (("velocity", None), ("acceleration", DEFAULT_ACCELERATION),
                             ("jerk", DEFAULT_JERK)):
            value = getattr(limits, key)
            if value is None:
                if default is None:  # the URDF's <limit velocity>, 0 when missing
                    urdf = self.model.velocityLimit[self._v_index].astype(float)
                    value = np.where(urdf > 0, urdf, DEFAULT_VELOCITY)
                    self._warn_velocity(value, src)
                else:
                    value = np.full(n, default)
            elif isinstance(value, list):
                if len(value) != n:
                    raise SpecError(f"expected one number or {n} numbers (one per joint, in "
                                    f"'joints' order), got {len(value)}", key=f"limits.{key}",
                                    file=src, expected=n, got=value)
                value = np.asarray(value, float)
            else:
                value = np.full(n, float(value))
            out.append(value)
        given = [k for k in ("velocity", "acceleration", "jerk") if getattr(limits, k) is not None]
        source = limits.source or ("robot file: " + ", ".join(given) if given else None)
        return (*out, {"given": given, "source": source})

    def _warn_velocity(self, urdf: np.ndarray, src) -> None:
        """A line in :attr:`warnings` naming the revolute joints whose URDF velocity limit,
        taken because the robot file gives no ``limits.velocity``, is implausible for an arm
        joint (>= :data:`cortical.spec.IMPLAUSIBLE_VELOCITY`), and the key to set."""
        fast = [(j, v) for j, v, kind in zip(self.joint_names, urdf, self.joint_kinds,
                                             strict=True)
                if kind != "prismatic" and v >= IMPLAUSIBLE_VELOCITY]
        if not fast:
            return
        named = ", ".join(f"'{j}' {v:g} rad/s" for j, v in fast)
        where = src or self.urdf_path
        self.warnings.append(
            f"warning: {where}: limits.velocity: not given, so the URDF's <limit velocity> is "
            f"taken, and for joint{'s' if len(fast) > 1 else ''} {named} that is more than an "
            f"arm joint moves (>= {IMPLAUSIBLE_VELOCITY:g} rad/s); set limits.velocity in the "
            "robot file (one number [rad/s], or one per joint in 'joints' order) from the "
            "robot's datasheet")

    @property
    def motion_limits(self) -> dict:
        """The velocity [rad/s], acceleration [rad/s^2] and jerk [rad/s^3] limits, (N,) each,
        by joint name, JSON-ready (recorded in trajectories)."""
        return {"joints": list(self.joint_names), "velocity": self.velocity_limit.tolist(),
                "acceleration": self.acceleration_limit.tolist(),
                "jerk": self.jerk_limit.tolist(), **self.limits_source}

    def _sensor_layout(self, sensors: list[str], frames: list[str], src) -> _SensorLayout:
        if sensors[0] != "position":
            raise SpecError("the first sensor must be 'position' (the hand position)",
                            key="sensors", file=src, expected="position", got=sensors[0])
        kinds, names, fids = [], [], []
        for s in sensors:
            if s == "position":
                kinds.append("position")
                names += ["x", "y", "z"]
                fids.append(self.frame_id)
            elif s == "orientation":
                kinds.append("orientation")
                names += [f"R{i}{j}" for i in range(1, 4) for j in range(1, 4)]
                fids.append(self.frame_id)
            elif s.startswith("position:"):
                fr = s.split(":", 1)[1]
                if not self.model.existFrame(fr):
                    raise UnknownNameError("frame", fr, _unique(frames), file=src, key="sensors")
                kinds.append(fr)
                names += [f"{fr}.x", f"{fr}.y", f"{fr}.z"]
                fids.append(frame_id(self.model, fr))
            else:
                raise SpecError(f"unknown sensor '{s}'; valid: {', '.join(SENSOR_KINDS)}",
                                key="sensors", file=src, expected=SENSOR_KINDS, got=s)
        if len(set(sensors)) != len(sensors):
            raise SpecError("sensor listed twice", key="sensors", file=src, got=sensors)
        return _SensorLayout(tuple(kinds), tuple(names), tuple(fids))

    def _joint_box(self, joint_range, src) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.limits_lower.copy(), self.limits_upper.copy()
        if isinstance(joint_range, RangeAround):
            center = self.posture(joint_range.around, key="range.around", file=src)
            hw = joint_range.half_width
            hw = np.full(self.nq, hw) if isinstance(hw, float | int) else np.asarray(hw, float)
            if hw.shape != (self.nq,):
                raise SpecError(f"expected one number or {self.nq}, got {hw.size}",
                                key="range.half_width", file=src)
            lo = np.maximum(lo, center - hw)
            hi = np.minimum(hi, center + hw)
        elif joint_range:
            for j, (a, b) in joint_range.items():
                if j not in self.joint_names:
                    raise UnknownNameError("joint", j, self.joint_names, file=src, key="range")
                if not a < b:
                    raise SpecError(f"expected lower < upper, got [{a}, {b}]", key=f"range.{j}",
                                    file=src)
                i = self.joint_names.index(j)
                lo[i], hi[i] = a, b
        if joint_range and not isinstance(joint_range, RangeAround):
            for j, (a, b) in joint_range.items():
                i = self.joint_names.index(j)
                la, ua = self.limits_lower[i], self.limits_upper[i]
                if a < la - 1e-9 or b > ua + 1e-9:
                    raise SpecError(f"range [{a:.6g}, {b:.6g}] exceeds the URDF limits "
                                    f"[{la:.6g}, {ua:.6g}] of {j}", key=f"range.{j}", file=src,
                                    expected=(float(la), float(ua)), got=[a, b])
        empty = [j for j, a, b in zip(self.joint_names, lo, hi, strict=True) if not a < b]
        if empty:
            raise SpecError(f"the joint range is empty for {empty} (the URDF gives them equal "
                            "limits, the box around the posture lies outside them, or a half "
                            "width is not positive); position_limits: {joint: [lower, upper]} "
                            "replaces the URDF's limits", key="range", file=src, got=empty)
        bad = [j for j, a, b in zip(self.joint_names, lo, hi, strict=True)
               if not (math.isfinite(a) and math.isfinite(b)) or b - a > 100]
        if bad:
            raise SpecError(f"joints {bad} have no finite limits in the URDF; give them "
                            "position_limits: {joint: [lower, upper]} (or a range)",
                            key="range", file=src)
        return lo, hi

    # ------------------------------------------------------------------ properties
    @property
    def nq(self) -> int:
        """N, the number of motor joints."""
        return len(self.joint_names)

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return self._sensors.names

    @property
    def ns(self) -> int:
        """S, the number of observables."""
        return len(self._sensors.names)

    def sensor_slice(self, kind: str) -> slice:
        """Columns of beta that hold sensor ``kind`` ('position', 'orientation', or a frame)."""
        start = 0
        for k in self._sensors.kinds:
            width = 9 if k == "orientation" else 3
            if k == kind:
                return slice(start, start + width)
            start += width
        raise UnknownNameError("sensor", kind, self._sensors.kinds)

    @property
    def has_orientation(self) -> bool:
        return "orientation" in self._sensors.kinds

    @cached_property
    def reach(self) -> float:
        """Arm's reach [m]: largest distance from the base origin to the hand over 2000 seeded
        postures in the joint box (the scale of the map's error in % of reach)."""
        rng = np.random.default_rng(12345)
        mu = rng.uniform(self.lower, self.upper, size=(2000, self.nq))
        return float(np.max(np.linalg.norm(self.hand_position(mu), axis=1)))

    @cached_property
    def collision_geometry(self):
        """The robot's collision geometry (:class:`cortical.geometry.RobotGeometry`), built
        on first use (from :attr:`geometry_cache` when it matches) and shared by the obstacle
        field, the planner and the checks."""
        from .geometry import RobotGeometry

        return RobotGeometry(self, cache=self.geometry_cache)

    @cached_property
    def fingerprint(self) -> dict:
        """Identity of the body a map was trained on (URDF text hash, joints, locked, frame,
        sensors). Two robots with equal fingerprints give the same observables."""
        return {
            "urdf_sha256": sha256_text(self.urdf_text),
            "joints": list(self.joint_names),
            "locked": {k: v for k, v in sorted(self.locked.items())},
            "end_effector": self.end_effector,
            "sensors": list(self.sensors),
        }

    def posture(self, value, *, key: str = "posture", file=None) -> np.ndarray:
        """A posture (N,) [rad] from a name in ``postures`` or a list of N numbers.

        Errors name ``key`` and ``file``, the file the value comes from (a task file's
        ``start``; None: no file is named).
        """
        if isinstance(value, str):
            if value not in self.postures:
                raise UnknownNameError("posture", value, list(self.postures), file=file,
                                       key=key)
            return self.postures[value].copy()
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise SpecError(f"expected a posture name or {self.nq} joint values", key=key,
                            file=file, expected=self.nq, got=value) from None
        if arr.shape != (self.nq,):
            raise SpecError(f"expected {self.nq} joint values, got {arr.size}", key=key,
                            file=file, expected=self.nq, got=value)
        if not np.all(np.isfinite(arr)):
            raise SpecError("expected finite joint values", key=key, file=file, got=value)
        return arr

    def check_limits(self, mu, *, key: str = "start", file=None, what: str = "posture",
                     tol: float = 1e-9) -> np.ndarray:
        """Raise LimitError (naming the joint, its value and its URDF limits) unless posture
        ``mu`` (N,) [rad] is within the joint limits; return it as an array."""
        arr = self.posture(mu, key=key, file=file)
        out = [i for i in range(self.nq)
               if not self.limits_lower[i] - tol <= arr[i] <= self.limits_upper[i] + tol]
        if out:
            i = out[0]
            raise LimitError(self.joint_names[i], arr[i], self.limits_lower[i],
                             self.limits_upper[i], joints=[self.joint_names[j] for j in out],
                             what=what, key=key, file=file)
        return arr

    def sample(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """Uniform random postures in the joint box, (count, N) [rad]."""
        return rng.uniform(self.lower, self.upper, size=(count, self.nq))

    # ------------------------------------------------------------------ kinematics
    def configuration(self, mu: np.ndarray) -> np.ndarray:
        """Reduced-model configuration q (model.nq,) from a motor vector mu (N,): angles of
        continuous joints as (cos, sin), mimic joints at multiplier * master + offset."""
        return self._layout.configuration(self._neutral.copy(), mu)

    def full_configuration(self, mu: np.ndarray) -> np.ndarray:
        """Full-model configuration (locked joints at their values) from mu (N,)."""
        return self._full_layout.configuration(self.reference_configuration.copy(), mu)

    def motor_columns(self, J: np.ndarray) -> np.ndarray:
        """A Jacobian over the model's velocity (..., model.nv) -> over mu (..., N): a motor
        joint's column, plus multiplier times the columns of the joints that mimic it."""
        if self._simple:
            return J[..., self._v_index]
        return J @ self._layout.v_map

    def _q(self, mu: np.ndarray) -> np.ndarray:
        """The model's configuration for mu (N,): mu itself when they coincide."""
        return np.ascontiguousarray(mu, float) if self._q_is_mu else self.configuration(mu)

    def _fk(self, mu: np.ndarray) -> None:
        pin.forwardKinematics(self.model, self.data, self._q(mu))
        pin.updateFramePlacements(self.model, self.data)

    def _hand_fk(self, mu: np.ndarray) -> pin.SE3:
        """The joints' kinematics and the hand frame's placement only (in ``data``); returns
        that placement (a reference into ``data``)."""
        pin.forwardKinematics(self.model, self.data, self._q(mu))
        return pin.updateFramePlacement(self.model, self.data, self.frame_id)

    def hand_pose(self, mu: np.ndarray) -> pin.SE3:
        """Placement of the hand frame in the base frame at posture mu (N,)."""
        return pin.SE3(self._hand_fk(mu))

    def hand_position(self, mu: np.ndarray) -> np.ndarray:
        """Hand positions, mu (K, N) [rad] -> (K, 3) [m] (or (N,) -> (3,))."""
        mu = np.asarray(mu, float)
        if mu.ndim == 1:
            return self._hand_fk(mu).translation.copy()
        mu2 = mu.reshape(-1, self.nq)
        out = np.empty((len(mu2), 3))
        for k, m in enumerate(mu2):
            out[k] = self._hand_fk(m).translation
        return out

    def observe(self, mu: np.ndarray) -> np.ndarray:
        """Observables beta of postures, mu (K, N) [rad] -> (K, S), columns ``sensor_names``."""
        mu = np.asarray(mu, float)
        one = mu.ndim == 1
        mu2 = mu.reshape(-1, self.nq)
        out = np.empty((len(mu2), self.ns))
        for k, m in enumerate(mu2):
            self._fk(m)
            out[k] = self._read_sensors()
        return out[0] if one else out

    def _read_sensors(self) -> np.ndarray:
        vals = []
        for kind, fid in zip(self._sensors.kinds, self._sensors.frames, strict=True):
            M = self.data.oMf[fid]
            vals.append(M.rotation.reshape(-1) if kind == "orientation" else M.translation)
        return np.concatenate(vals)

    @property
    def senses_hand_frame(self) -> bool:
        """Whether the sensors are the hand's position (and rotation) on one frame, so the
        observables and their Jacobian follow from :meth:`hand_frame` alone."""
        return self._hand_sensors is not None

    @property
    def hand_sensor_frame(self) -> int | None:
        """The frame id of the sensed hand (:attr:`senses_hand_frame`), else None."""
        return self._hand_sensors

    @cached_property
    def hand_chain(self):
        """The sensed hand frame on the compiled joint chain
        (:class:`cortical.chain.HandChain`, checked against :meth:`hand_frame`), or None when
        it does not apply; built on first use."""
        from .chain import hand_chain

        return hand_chain(self)

    @cached_property
    def periodic(self) -> np.ndarray:
        """(N,) bool: the motor joints a full turn (2 pi) leaves the body where it was:
        revolute and continuous joints that no mimic joint follows (a follower at multiplier
        m would turn by m 2 pi). :func:`cortical.inverse.nearest_turn` uses it."""
        followed = set(self._full_layout.mimic_col.tolist()) | set(
            self._layout.mimic_col.tolist())
        return np.array([k in ("revolute", "continuous") and i not in followed
                         for i, k in enumerate(self.joint_kinds)], bool)

    @cached_property
    def end_effector_chain(self):
        """The end-effector frame on the compiled joint chain
        (:func:`cortical.chain.end_effector_chain`, checked against :meth:`hand_jacobian`),
        which the refinement's damped least squares runs on; None when it does not apply. When
        the sensors are on that frame, it is :attr:`hand_chain` (the same frame, built once)."""
        if self.senses_hand_frame and self.hand_sensor_frame == self.frame_id:
            return self.hand_chain
        from .chain import end_effector_chain

        return end_effector_chain(self)

    def hand_frame(self, mu: np.ndarray, out: tuple[np.ndarray, np.ndarray] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The sensed hand frame at posture mu (N,) [rad], for :meth:`senses_hand_frame`
        sensors: its Jacobian (6, N) (linear; angular, world-aligned) and its placement (4, 4)
        (homogeneous, base frame). One Pinocchio call (``computeFrameJacobian``: the
        kinematics of the frame's chain only) on the robot's own second data, so ``data`` is
        left as it was. ``out``: (6, N) and (4, 4) arrays to write them into (the descent's
        buffers), returned."""
        fid = self._hand_sensors
        J = pin.computeFrameJacobian(self.model, self._hand_data, self._q(mu), fid,
                                     pin.LOCAL_WORLD_ALIGNED)
        if not self._v_is_mu:
            J = self.motor_columns(J)
        if out is None:
            return J, self._hand_data.oMf[fid].homogeneous
        if self._hand_views is None:  # the frame's rotation and translation, as live views
            M = self._hand_data.oMf[fid]
            self._hand_views = (M, M.rotation, M.translation)
        J6, H = out
        J6[:] = J
        H[:3, :3] = self._hand_views[1]
        H[:3, 3] = self._hand_views[2]
        H[3] = _LAST_ROW
        return out

    def observe_jacobian(self, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Observables and their exact Jacobian at one posture.

        Returns:
            beta: (S,); jac: (S, N), d beta / d mu.
        """
        mu = np.asarray(mu, float)
        if self._hand_sensors is not None:  # the hand's position (and rotation): one frame
            from .kernels import hand_observables

            J6, H = self.hand_frame(mu)
            return hand_observables(J6, H, self.ns == 12)
        q = self.configuration(mu)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        beta = self._read_sensors()
        rows = []
        for kind, fid in zip(self._sensors.kinds, self._sensors.frames, strict=True):
            J = pin.getFrameJacobian(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED)
            J = self.motor_columns(J)
            if kind == "orientation":
                from .kernels import rotation_jacobian

                # dR/dmu_j = [w_j]x R, w_j the world angular velocity column
                rows.append(rotation_jacobian(np.ascontiguousarray(J[3:]),
                                              self.data.oMf[fid].rotation))
            else:
                rows.append(J[:3])
        return beta, np.vstack(rows)

    def hand_jacobian(self, mu: np.ndarray) -> tuple[pin.SE3, np.ndarray]:
        """Hand placement and its 6xN Jacobian (linear; angular) in the base-aligned frame."""
        J = pin.computeFrameJacobian(self.model, self.data, self._q(mu), self.frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)  # the hand's chain only
        return pin.SE3(self.data.oMf[self.frame_id]), self.motor_columns(J)

    def within_limits(self, mu: np.ndarray, tol: float = 1e-9) -> bool:
        mu = np.asarray(mu, float)
        return bool(np.all(mu >= self.limits_lower - tol) and np.all(mu <= self.limits_upper + tol))

    def __repr__(self) -> str:
        return (f"Robot({self.name!r}, joints={list(self.joint_names)}, "
                f"end_effector={self.end_effector!r}, sensors={list(self.sensors)})")


# Levi-Civita: [w]x = sum_k w_k * _SKEW[:, :, k]
_SKEW = np.zeros((3, 3, 3))
_SKEW[2, 1, 0], _SKEW[1, 2, 0] = 1, -1
_SKEW[0, 2, 1], _SKEW[2, 0, 1] = 1, -1
_SKEW[1, 0, 2], _SKEW[0, 1, 2] = 1, -1


def _unique(names):
    return list(dict.fromkeys(names))


_FRAME_PREFERENCE = (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT, pin.FrameType.OP_FRAME,
                     pin.FrameType.JOINT, pin.FrameType.SENSOR)


def frame_id(model: pin.Model, name: str) -> int:
    """Index of the frame ``name``; when a URDF gives a link and a joint the same name, the
    link's (BODY) frame, then a fixed joint's, an operational frame's, a joint's."""
    matches = [i for i, f in enumerate(model.frames) if f.name == name]
    if len(matches) == 1:
        return matches[0]
    for kind in _FRAME_PREFERENCE:
        for i in matches:
            if model.frames[i].type == kind:
                return i
    return matches[0]
