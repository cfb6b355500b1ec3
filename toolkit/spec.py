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
from pydantic import BaseModel, ConfigDict, Field, field_validator

from .errors import SpecError, UnknownKeyError
from .files import key_line, load_yaml

__all__ = [
    "Strict",
    "MapSettings",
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


FiniteFloat = Annotated[float, pydantic.AfterValidator(_finite)]
PositiveFloat = Annotated[float, pydantic.AfterValidator(_finite), Field(gt=0)]


class Strict(BaseModel):
    """Base of every file format: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class MapSettings(Strict):
    """Training settings of a cortical map (the ``map:`` block of a robot file).

    Defaults are the paper's planar2 experiment (section 3): M=200 elements, 4000 postures
    presented 10 times, learning rates 0.3 -> 0.05, softmax variance 0.2 -> 0.004 [rad^2].
    """

    elements: int = Field(200, ge=1, description="M, number of processing elements")
    postures: int = Field(4000, ge=1, description="training postures drawn per epoch set")
    epochs: int = Field(10, ge=1, description="presentations of the training set")
    rate: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.3, 0.05), description="learning rates eta_1 = eta_2, start -> end (eq. 2)"
    )
    variance: tuple[PositiveFloat, PositiveFloat] = Field(
        (0.2, 0.004), description="softmax variance sigma^2 start -> end [rad^2]"
    )
    schedule: Literal["geometric", "linear"] = "geometric"
    order: Literal[0, 1] = Field(0, description="0: eq. 3; 1: elements carry Jacobians")
    batch: int = Field(1, ge=1, description="postures per update; 1 is the paper's rule")
    neighbours: int | None = Field(
        None, ge=1, description="k nearest elements used by activation; None = all (eq. 1)"
    )
    init: Literal["random", "postures"] = Field(
        "random", description="initial motor prototypes: uniform in range, or training postures"
    )
    seed: int = 0

    @field_validator("rate", "variance")
    @classmethod
    def _check_pair(cls, v):
        return v


Vector = list[FiniteFloat]


class RangeAround(Strict):
    """A joint box around a posture: [p - half_width, p + half_width], clipped to limits."""

    around: str | Vector
    half_width: PositiveFloat | Vector


class RobotFile(Strict):
    """The robot file format ``robots/<name>.yaml``."""

    name: str | None = None
    urdf: str = Field(description="path relative to this file, absolute, or example-robot-data:<path>")
    srdf: str | None = None
    joints: list[str] = Field(min_length=1)
    locked: dict[str, FiniteFloat] = Field(default_factory=dict)
    end_effector: str
    sensors: list[str] = Field(default_factory=lambda: ["position"], min_length=1)
    range: dict[str, tuple[FiniteFloat, FiniteFloat]] | RangeAround | None = None
    postures: dict[str, Vector] = Field(default_factory=dict)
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


def _clean_loc(loc: tuple) -> tuple:
    """Drop pydantic's union-branch labels (e.g. 'RangeAround', 'dict[...]') from a loc."""
    return tuple(p for p in loc if isinstance(p, int) or ("[" not in p and not p[:1].isupper()))


def validate(model: type[BaseModel], data: dict, *, file: str | Path | None = None,
             lines: dict | None = None, prefix: tuple = ()) -> BaseModel:
    """Validate ``data`` against ``model``; raise SpecError/UnknownKeyError on the first problem.

    The error names the file, the line of the offending key, its dotted path, what was
    expected and what was found.
    """
    lines = lines or {}
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        errors = exc.errors(include_url=False)
        # Prefer unknown-key errors (most useful), then the first one.
        errors.sort(key=lambda e: e["type"] != "extra_forbidden")
        err = errors[0]
        loc = _clean_loc(tuple(err["loc"]))
        full = prefix + loc
        dotted = ".".join(str(p) for p in full) or None
        line = key_line(lines, full)
        if err["type"] == "extra_forbidden":
            parent = _model_at(model, loc[:-1])
            allowed = list(parent.model_fields) if parent else []
            raise UnknownKeyError(dotted, allowed, file=file, line=line) from None
        got = err.get("input")
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "missing":
            raise SpecError("required key is missing", key=dotted, file=file, line=line,
                            expected="a value", got=None) from None
        got_text = repr(got)
        if len(got_text) > 60:
            got_text = got_text[:57] + "..."
        raise SpecError(f"{msg}; got {got_text}", key=dotted, file=file, line=line,
                        expected=msg, got=got) from None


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
