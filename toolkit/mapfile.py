"""The map file of a :class:`cortical.map.CorticalMap`: save, load, the robot check.

The format (the arrays, the ``meta`` keys, the optional extra arrays) is
:mod:`cortical.mapformat`'s; this module reads it into a :class:`cortical.map.CorticalMap`
(:func:`load`). It imports :mod:`cortical.map`, which imports only the format.
"""

from __future__ import annotations

from pathlib import Path

from .map import CorticalMap
from .mapformat import FORMAT_VERSION, OPTIONAL_ARRAYS, REQUIRED_ARRAYS, check_robot, read, save

__all__ = ["save", "load", "check_robot", "FORMAT_VERSION", "REQUIRED_ARRAYS",
           "OPTIONAL_ARRAYS"]


def load(path: str | Path, robot=None, *, cls: type[CorticalMap] = CorticalMap) -> CorticalMap:
    """Read a map file (:func:`cortical.mapformat.read`); with ``robot``, check that it was
    trained for that robot.

    Raises MapError for a missing, truncated or malformed file, and MapMismatchError
    (naming the differing fingerprint entries) for a map of another robot.
    """
    return read(path, cls, robot)
