"""The toolkit's exception hierarchy.

Every error a user can cause derives from :class:`CorticalError` and carries the data that
explains it (file, key, expected, got). ``str(err)`` is one line, ready for the CLI, which
prints it and exits with status 2 (bad input). A task that was run but not achieved is not
an exception: the planner returns a result whose status says so (CLI exit status 1).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "CorticalError",
    "SpecError",
    "UnknownKeyError",
    "RobotError",
    "UnknownNameError",
    "MapError",
    "MapMismatchError",
    "TrajectoryError",
    "OutputError",
    "LimitError",
    "NoPathError",
    "closest",
]


def closest(name: str, allowed: Iterable[str]) -> str | None:
    """Closest match of ``name`` among ``allowed`` (difflib ratio >= 0.6), or None."""
    matches = difflib.get_close_matches(str(name), [str(a) for a in allowed], n=1)
    return matches[0] if matches else None


class CorticalError(Exception):
    """Base of every error the toolkit raises on bad input.

    Attributes:
        file: the file at fault (robot YAML, task YAML, map, URDF...), or None.
        key: the offending key as a dotted path (``fields.target.weight``), or None.
        line: 1-based line in ``file`` when known.
        value: the offending value (what the file or the caller gave), or None.
        message: what is wrong and what was expected.

    ``str(err)`` is always one line (``file:line: key: message``): line breaks in a message
    (e.g. from a parser's diagnostic) are folded into spaces.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        key: str | None = None,
        line: int | None = None,
        value: object = None,
    ) -> None:
        self.message = " ".join(str(message).split())
        self.file = None if file is None else str(file)
        self.key = None if key is None else str(key)
        self.line = line
        self.value = value
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.file:
            where = self.file + (f":{self.line}" if self.line else "") + ": "
        key = f"{self.key}: " if self.key else ""
        return " ".join(f"{where}{key}{self.message}".split())


class SpecError(CorticalError):
    """A robot or task file is malformed: syntax, type, length, value.

    Attributes (besides CorticalError's): expected, got.
    """

    def __init__(self, message: str, *, expected: object = None, got: object = None, **kw):
        self.expected = expected
        self.got = got
        kw.setdefault("value", got)
        super().__init__(message, **kw)


class UnknownKeyError(SpecError):
    """A key that the file format does not define. Lists the allowed keys and the closest."""

    def __init__(self, key: str, allowed: Iterable[str], **kw):
        self.allowed = sorted(str(a) for a in allowed)
        self.suggestion = closest(str(key).rsplit(".", 1)[-1], self.allowed)
        hint = f" (did you mean '{self.suggestion}'?)" if self.suggestion else ""
        listing = f"; allowed: {', '.join(self.allowed)}" if self.allowed else ""
        super().__init__(
            f"unknown key{hint}{listing}",
            key=key,
            expected=self.allowed,
            got=key,
            **kw,
        )


class RobotError(CorticalError):
    """The robot cannot be built: URDF missing or unparsable, missing mesh, bad limits."""


class UnknownNameError(RobotError):
    """A joint, frame, link or posture name the robot does not have. Lists the valid names."""

    def __init__(self, kind: str, name: str, valid: Iterable[str], **kw):
        self.kind = kind
        self.name = name
        self.valid = list(valid)
        guess = closest(name, self.valid)
        hint = f" (did you mean '{guess}'?)" if guess else ""
        kw.setdefault("value", name)
        valid = ", ".join(self.valid) if self.valid else f"(the robot has no {kind}s)"
        super().__init__(f"unknown {kind} '{name}'{hint}; valid: {valid}", **kw)


class MapError(CorticalError):
    """A map file is missing, truncated, lacks arrays or has arrays of the wrong shape."""


class MapMismatchError(MapError):
    """A map was trained for another robot: names which part of the fingerprint differs."""

    def __init__(self, differences: dict[str, tuple[object, object]], **kw):
        self.differences = differences
        parts = "; ".join(f"{k}: map has {_brief(a)}, robot has {_brief(b)}"
                          for k, (a, b) in differences.items())
        kw.setdefault("value", differences)
        super().__init__(f"map was trained for another robot ({parts})", **kw)


def _brief(value: object) -> str:
    """repr of a fingerprint entry; hashes shortened to 12 hex digits."""
    if isinstance(value, str) and len(value) == 64 and all(c in "0123456789abcdef" for c in value):
        return repr(value[:12] + "...")
    return repr(value)


class TrajectoryError(CorticalError):
    """A trajectory file cannot be read: unknown format, bad header, wrong columns."""


class NoPathError(CorticalError):
    """The navigation's free graph holds no path from the start to a goal posture (the plan
    exits 1; raised by :mod:`cortical.navigation`)."""


class OutputError(CorticalError):
    """An output cannot be written: folder missing or not writable."""


class LimitError(SpecError):
    """A posture outside the robot's joint limits.

    Attributes (besides SpecError's): joint (the first joint out of its limits), value [rad],
    lower, upper [rad] (its limits), and ``joints``, every joint that is out.
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float, *,
                 joints: Iterable[str] = (), what: str = "posture", **kw):
        self.joint = joint
        self.lower = float(lower)
        self.upper = float(upper)
        self.joints = list(joints) or [joint]
        others = [j for j in self.joints if j != joint]
        more = f" (also out: {', '.join(others)})" if others else ""
        kw.setdefault("got", value)
        super().__init__(
            f"{what} is outside the joint limits: {joint} = {float(value):.6g}, limits "
            f"[{self.lower:.6g}, {self.upper:.6g}]{more}",
            expected=(self.lower, self.upper), **kw,
        )
        self.value = float(value)
