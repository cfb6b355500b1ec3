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
        message: what is wrong and what was expected.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        key: str | None = None,
        line: int | None = None,
    ) -> None:
        self.message = message
        self.file = None if file is None else str(file)
        self.key = key
        self.line = line
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.file:
            where = self.file + (f":{self.line}" if self.line else "") + ": "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{key}{self.message}"


class SpecError(CorticalError):
    """A robot or task file is malformed: syntax, type, length, value.

    Attributes (besides CorticalError's): expected, got.
    """

    def __init__(self, message: str, *, expected: object = None, got: object = None, **kw):
        self.expected = expected
        self.got = got
        super().__init__(message, **kw)


class UnknownKeyError(SpecError):
    """A key that the file format does not define. Lists the allowed keys and the closest."""

    def __init__(self, key: str, allowed: Iterable[str], **kw):
        self.allowed = sorted(allowed)
        self.suggestion = closest(key.rsplit(".", 1)[-1], self.allowed)
        hint = f" (did you mean '{self.suggestion}'?)" if self.suggestion else ""
        super().__init__(
            f"unknown key{hint}; allowed: {', '.join(self.allowed)}",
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
        super().__init__(
            f"unknown {kind} '{name}'{hint}; valid: {', '.join(self.valid)}", **kw
        )


class MapError(CorticalError):
    """A map file is missing, truncated, lacks arrays or has arrays of the wrong shape."""


class MapMismatchError(MapError):
    """A map was trained for another robot: names which part of the fingerprint differs."""

    def __init__(self, differences: dict[str, tuple[object, object]], **kw):
        self.differences = differences
        parts = "; ".join(f"{k}: map has {a!r}, robot has {b!r}" for k, (a, b) in differences.items())
        super().__init__(f"map was trained for another robot ({parts})", **kw)


class TrajectoryError(CorticalError):
    """A trajectory file cannot be read: unknown format, bad header, wrong columns."""


class OutputError(CorticalError):
    """An output cannot be written: folder missing or not writable."""
