"""YAML files to frozen, validated configuration.

The file formats are pydantic models with ``extra="forbid"`` and ``frozen=True``; this module
turns pydantic's validation errors into the toolkit's one-line errors that name the file, the
line, the key path, what was expected and what was found (see :func:`validate`).

The robot file format (``robots/<name>.yaml``) is defined here; the task file format lives in
:mod:`cortical.task`.
"""

from __future__ import annotations

import math
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
from pydantic import BaseModel, ConfigDict, Field

from .errors import SpecError, UnknownKeyError
from .files import key_line, load_yaml

__all__ = [
    "Strict",
    "MapSettings",
    "MotionLimits",
    "RobotFile",
    "validate",
    "load_robot_file",
    "FiniteFloat",
    "PositiveFloat",
]


def _finite(v: float) -> float:
    if not math.isfinite(v):
        raise ValueError(f"expected a finite number, got {v}")
    return v


def _not_bool(v):
    """YAML's ``yes``/``true`` are booleans; pydantic would silently read them as 1."""
    if isinstance(v, bool):
        raise ValueError(f"expected a number, got {str(v).lower()}")
    return v


FiniteFloat = Annotated[float, pydantic.BeforeValidator(_not_bool),
                        pydantic.AfterValidator(_finite)]
PositiveFloat = Annotated[float, pydantic.BeforeValidator(_not_bool),
                          pydantic.AfterValidator(_finite), Field(gt=0)]
Int = Annotated[int, pydantic.BeforeValidator(_not_bool)]


class Strict(BaseModel):
    """Base of every file format: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class MapSettings(Strict):
    """Training settings of a cortical map (the ``map:`` block of a robot file).

    Defaults are the paper's planar2 experiment (section 3): M=200 elements, 4000 postures
    presented 10 times, learning rates 0.3 -> 0.05, softmax variance 0.2 -> 0.004 [rad^2].
    """

    elements: Int = Field(200, ge=2, description="M, number of processing elements")
    postures: Int = Field(4000, ge=1, description="training postures drawn per epoch set")
    epochs: Int = Field(10, ge=1, description="presentations of the training set")
    rate: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.3, 0.05), description="learning rates eta_1 = eta_2, start -> end (eq. 2)"
    )
    variance: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.2, 0.004), description="softmax variance sigma^2 start -> end [rad^2]"
    )
    schedule: Literal["geometric", "linear"] = "geometric"
    order: Literal[0, 1] = Field(0, description="0: eq. 3; 1: elements carry Jacobians")
    batch: Int = Field(1, ge=1, description="postures per update; 1 is the paper's rule")
    neighbours: Int | None = Field(
        None, ge=1, description="k nearest elements used by activation; None = all (eq. 1)"
    )
    init: Literal["random", "postures"] = Field(
        "random", description="initial motor prototypes: uniform in range, or training postures"
    )
    seed: Int = Field(0, ge=0, description="seed of numpy.random.default_rng for training")
    # Accuracy variants for large maps (see cortical.training.TRAIN_OPTIONS and docs/bench.md).
    metric: Literal["none", "position", "pose"] | list[FiniteFloat] = Field(
        "none", description="per-joint weights of eq. 1's norm ('none' is the paper's)")
    fit: Literal["average", "taylor", "lstsq"] | None = Field(
        None, description="sensory values; None: taylor for first-order maps, else average")
    refine: FiniteFloat = Field(
        0.0, ge=0, lt=1, description="fraction of elements placed where the error is largest")
    select_variance: bool | list[PositiveFloat] = Field(
        False, description="choose sigma^2 on held-out postures (True, or candidates)")
    fit_postures: Int | None = Field(None, ge=1, description="fresh postures for the fit")
    holdout: Int = Field(2000, ge=1, description="held-out postures for select_variance")
    iterations: Int = Field(60, ge=1, description="iterations of the least-squares fit")
    workspace: tuple[list[FiniteFloat], list[FiniteFloat]] | None = Field(
        None, description="hand box [[x, y, z], [x, y, z]] [m]: train on postures inside it")


Vector = list[FiniteFloat]

# Conservative defaults where a robot file gives no acceleration or jerk limit (the URDF has
# no field for them): below every published value of the shipped robots (the Panda's smallest
# are 7.5 rad/s^2 and 3750 rad/s^3).
DEFAULT_ACCELERATION = 5.0  # [rad/s^2]
DEFAULT_JERK = 500.0  # [rad/s^3]
DEFAULT_VELOCITY = 1.0  # [rad/s], only for a joint whose URDF <limit velocity> is missing or 0
# A URDF <limit velocity> at or above this, taken for a revolute joint when the robot file gives
# no limits.velocity, is a warning: no arm joint moves so fast (the fastest published, the UR's
# wrists and the xArm's, are near pi rad/s; the iiwa's URDF says 10, its datasheet 1.5-3.1)
IMPLAUSIBLE_VELOCITY = 10.0  # [rad/s]


class MotionLimits(Strict):
    """Velocity, acceleration and jerk limits of the motor joints (``limits:`` in a robot file).

    Each is one number for every joint or a list in ``joints`` order. ``velocity`` defaults to
    the URDF's ``<limit velocity>`` [rad/s]; ``acceleration`` [rad/s^2] and ``jerk`` [rad/s^3]
    have no URDF field and default to :data:`DEFAULT_ACCELERATION` and :data:`DEFAULT_JERK`.
    ``source`` says where the values come from (a datasheet, a URL), for the record.
    """

    velocity: PositiveFloat | list[PositiveFloat] | None = None
    acceleration: PositiveFloat | list[PositiveFloat] | None = None
    jerk: PositiveFloat | list[PositiveFloat] | None = None
    source: str | None = None


class RangeAround(Strict):
    """A joint box around a posture: [p - half_width, p + half_width], clipped to limits."""

    around: str | Vector
    half_width: PositiveFloat | Vector


def _range_kind(v) -> str:
    """Which form of ``range`` a value is: a box around a posture, or per-joint bounds."""
    if isinstance(v, RangeAround) or (isinstance(v, dict) and ("around" in v or "half_width" in v)):
        return "<around>"
    return "<per-joint>"


class RobotFile(Strict):
    """The robot file format ``robots/<name>.yaml``."""

    name: str | None = None
    urdf: str = Field(
        description="path relative to this file, absolute, or example-robot-data:<path>")
    srdf: str | None = None
    packages: dict[str, str] = Field(
        default_factory=dict, description="{ROS package name: folder} for package://NAME/... "
        "and xacro's $(find NAME); folders relative to this file")
    xacro_args: dict[str, str | bool | FiniteFloat] = Field(
        default_factory=dict, description="arguments of a .xacro urdf ($(arg NAME))")
    joints: list[str] = Field(min_length=1)
    locked: dict[str, FiniteFloat] = Field(default_factory=dict)
    end_effector: str
    sensors: list[str] = Field(default_factory=lambda: ["position"], min_length=1)
    range: Annotated[
        Annotated[RangeAround, pydantic.Tag("<around>")]
        | Annotated[dict[str, tuple[FiniteFloat, FiniteFloat]], pydantic.Tag("<per-joint>")],
        pydantic.Discriminator(_range_kind),
    ] | None = Field(None, description="{joint: [lower, upper]} or {around, half_width}")
    postures: dict[str, Vector] = Field(default_factory=dict)
    disable_collisions: list[tuple[str, str]] = Field(
        default_factory=list, description="[[link, link], ...] never checked against each "
        "other (parts that touch by design), added to the SRDF's <disable_collisions>")
    position_limits: dict[str, tuple[FiniteFloat, FiniteFloat]] = Field(
        default_factory=dict, description="{joint: [lower, upper]} replacing the URDF's limits")
    limits: MotionLimits = Field(default_factory=MotionLimits)
    map: MapSettings = Field(default_factory=MapSettings)


def _model_at(model: type[BaseModel] | None, loc: tuple) -> type[BaseModel] | None:
    """The pydantic model class at ``loc`` inside ``model`` (None if not a model)."""
    for part in loc:
        if model is None or not (isinstance(model, type) and issubclass(model, BaseModel)):
            return None
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        model = _unwrap_model(field.annotation)
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


def _unwrap_model(annotation: Any):
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _unwrap_model(arg)
        if found is not None:
            return found
    return None


_TYPE_WORDS = {
    "string_type": "a name (text)", "list_type": "a list", "tuple_type": "a list",
    "dict_type": "a mapping", "model_type": "a mapping", "model_attributes_type": "a mapping",
    "float_type": "a number", "float_parsing": "a number", "int_type": "an integer",
    "int_parsing": "an integer", "int_from_float": "an integer", "bool_type": "true or false",
    "bool_parsing": "true or false", "none_required": "null",
}


def _data_path(data, loc: tuple, kind: str) -> tuple[tuple, list[tuple[tuple, object]]]:
    """The key path of a pydantic error loc in the data, and the union branches it crossed.

    Parts of ``loc`` that do not index into the data are pydantic's union-branch labels
    (``'str'``, ``'list[...]'``, ``'RangeAround'``, discriminator tags) and are dropped, except
    the last part of a missing / unknown key. Returns (path, unions), unions a list of
    (path where the union sits, branch label), outermost first.
    """
    path: list = []
    unions: list[tuple[tuple, object]] = []
    cur = data
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(cur, dict) and not isinstance(part, int) and part in cur:
            path.append(part)
            cur = cur[part]
        elif isinstance(cur, list | tuple) and isinstance(part, int) and 0 <= part < len(cur):
            path.append(part)
            cur = cur[part]
        elif last and kind in ("missing", "extra_forbidden", "invalid_key"):
            path.append(part)
        else:
            unions.append((tuple(path), part))
    return tuple(path), unions


def _select(errs: list[tuple[dict, list]]) -> list[list[dict]]:
    """Groups of pydantic errors to report, one group per problem.

    Of the branches of a union keep the one whose errors got deepest into the data (the branch
    the user meant); when no branch got past the value itself and all are type mismatches,
    report one problem naming every type the union accepts.
    """
    out: dict[tuple, list] = {}
    by_union: dict[tuple, dict[object, list]] = {}
    for err, unions in errs:
        if unions:
            base, label = unions[0]
            by_union.setdefault(base, {}).setdefault(label, []).append((err, unions[1:]))
        else:
            out.setdefault((err["_path"], err["type"]), []).append(err)
    groups = list(out.values())
    for base, branches in by_union.items():
        flat = [e for bs in branches.values() for e, _ in bs]
        if len(branches) > 1 and all(e["_path"] == base and e["type"] in _TYPE_WORDS for e in flat):
            groups.append([bs[0][0] for bs in branches.values()])
            continue
        best = max(branches.values(),
                   key=lambda bs: (max(len(e["_path"]) for e, _ in bs), -len(bs)))
        groups += _select(best)
    return groups


def _describe(err: dict, group: list[dict], data, path: tuple) -> tuple[str, object, object]:
    """One-line message, expected, got for the error ``err`` (``group``: same path)."""
    kind = err["type"]
    got = err.get("input")
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    words = [_TYPE_WORDS.get(e["type"]) for e in group]
    if all(words) and len(group) > 1:
        expected = " or ".join(dict.fromkeys(words))
        return f"expected {expected}", expected, got
    if kind in _TYPE_WORDS:
        return f"expected {_TYPE_WORDS[kind]}", _TYPE_WORDS[kind], got
    if kind in ("too_long", "too_short"):
        ctx = err.get("ctx") or {}
        bound = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        n = ctx.get("actual_length", len(got) if isinstance(got, list | tuple | dict) else "?")
        word = "at most" if kind == "too_long" else "at least"
        return f"expected {word} {bound} value{'' if bound == 1 else 's'}, got {n}", bound, got
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        msg = "expected a number " + msg[len("Input should be "):]
    elif msg.startswith("Input should be "):
        msg = "expected " + msg[len("Input should be "):]
    return msg, msg, got


def validate(model: type[BaseModel], data: dict, *, file: str | Path | None = None,
             lines: dict | None = None, prefix: tuple = ()) -> BaseModel:
    """Validate ``data`` against ``model``; raise SpecError/UnknownKeyError on a problem.

    The error names the file, the line of the offending key, its dotted path, what was
    expected and what was found. When the data has several problems, the first (in file
    order) is raised and ``err.problems`` lists them all, one SpecError each.
    """
    lines = lines or {}
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        raw = exc.errors(include_url=False)
    except RecursionError:
        raise SpecError("the data refers to itself (a YAML alias cycle)", file=file) from None
    tagged = []
    for err in raw:
        path, unions = _data_path(data, tuple(err["loc"]), err["type"])
        err["_path"] = path
        tagged.append((err, unions))
    chosen = _select(tagged)
    # A tuple with too few values: pydantic reports each absent index; keep the last one.
    short: dict[tuple, list] = {}
    for group in chosen:
        path = group[0]["_path"]
        if group[0]["type"] == "missing" and path and isinstance(path[-1], int):
            if path[:-1] not in short or path[-1] > short[path[:-1]][0]["_path"][-1]:
                short[path[:-1]] = group
    chosen = [g for g in chosen if not (g[0]["type"] == "missing" and g[0]["_path"]
                                        and isinstance(g[0]["_path"][-1], int))]
    chosen += list(short.values())
    problems = [_make_error(model, group[0], group, data, file, lines, prefix)
                for group in chosen]
    # Unknown keys first (the most useful), then file order.
    problems.sort(key=lambda e: (not isinstance(e, UnknownKeyError), e.line or 10**9))
    first = problems[0]
    first.problems = problems
    raise first from None


def _make_error(model, err, same, data, file, lines, prefix) -> SpecError:
    path = err["_path"]
    full = prefix + path
    dotted = ".".join(str(p) for p in full) or None
    line = key_line(lines, full)
    kind = err["type"]
    if kind == "extra_forbidden":
        parent = _model_at(model, path[:-1])
        allowed = list(parent.model_fields) if parent else []
        return UnknownKeyError(dotted, allowed, file=file, line=line)
    if kind == "invalid_key":
        return SpecError("keys must be names (text)", key=dotted, file=file, line=line,
                         got=path[-1] if path else None)
    if kind == "missing":
        if path and isinstance(path[-1], int):  # a tuple with too few values
            parent = ".".join(str(p) for p in full[:-1]) or None
            value = _at(data, path[:-1])
            n = len(value) if isinstance(value, list | tuple) else "?"
            want = path[-1] + 1
            return SpecError(f"expected {want} value{'' if want == 1 else 's'}, got {n}; got "
                             f"{_short(value)}",
                             key=parent, file=file, line=key_line(lines, full[:-1]),
                             expected=want, got=value)
        return SpecError("required key is missing", key=dotted, file=file, line=line,
                         expected="a value", got=None)
    msg, expected, got = _describe(err, same, data, path)
    if kind != "value_error" or " got " not in msg:
        msg = f"{msg}; got {_short(got)}"
    return SpecError(msg, key=dotted, file=file, line=line, expected=expected, got=got)


def _at(data, path):
    for p in path:
        data = data[p]
    return data


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def load_robot_file(path: str | Path) -> tuple[RobotFile, Path]:
    """Read and validate a robot YAML file; return it with its resolved path."""
    path = Path(path).resolve() if Path(path).exists() else Path(path)
    data, lines = load_yaml(path, kind="robot file")
    spec = validate(RobotFile, data, file=path, lines=lines)
    return spec, path


def check_vector(value, length: int, *, key: str, file=None, line=None) -> list[float]:
    """Raise SpecError unless ``value`` is a list of ``length`` finite numbers."""
    if not isinstance(value, list | tuple) or len(value) != length:
        got = len(value) if isinstance(value, list | tuple) else type(value).__name__
        raise SpecError(f"expected a list of {length} numbers, got {got}", key=key, file=file,
                        line=line, expected=length, got=value)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise SpecError(f"expected finite numbers, got {v!r}", key=key, file=file,
                            line=line, expected="finite number", got=v)
        out.append(float(v))
    return out
