"""Helpers shared by the verbs: progress lines on stderr, summary printing, the geometry
cache beside a map."""

from __future__ import annotations

import sys
import time


class Progress:
    """A one-line progress report on stderr: 'label: 42% (4200/10000) 3.1 s, ~4.2 s left'.

    Prints at most every 0.5 s; silent when stderr is not a terminal unless ``always``.
    """

    def __init__(self, label: str, always: bool = True) -> None:
        self.label = label
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.always = always or sys.stderr.isatty()
        self.tty = sys.stderr.isatty()

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter() - self.t0
        if not self.always or (now - self.last < 0.5 and done < total):
            return
        self.last = now
        left = now / done * (total - done) if done else 0.0
        line = (f"{self.label}: {100 * done / total:3.0f}% ({done}/{total}) {now:.1f} s, "
                f"~{left:.1f} s left")
        end = "\r" if self.tty and done < total else "\n"
        if not self.tty and done < total and now < 2.0:
            return
        print(line, file=sys.stderr, end=end, flush=True)


def print_warnings(robot) -> None:
    """The robot's warnings (:attr:`cortical.robot.Robot.warnings`: a visual mesh not found, a
    URDF velocity limit taken that no arm joint has), one line each on stderr."""
    for line in robot.warnings:
        print(line, file=sys.stderr, flush=True)


def fmt_mm(metres: float) -> str:
    return f"{metres * 1000:.2f} mm"


def use_geometry_cache(robot, map_file) -> None:
    """Let ``robot.collision_geometry`` come from (and go to) the cache file beside the map
    (:func:`cortical.geometry.geometry_cache_file`), when there is a map folder."""
    from pathlib import Path

    from ..geometry import geometry_cache_file

    if map_file is not None and Path(map_file).parent.is_dir():
        robot.geometry_cache = geometry_cache_file(map_file)


def write_geometry_cache(robot, map_file) -> None:
    """Write the geometry cache beside a map just written (nothing for a robot without
    collision geometry, or when the folder cannot be written)."""
    from ..errors import RobotError
    from ..geometry import RobotGeometry, geometry_cache_file

    try:
        RobotGeometry(robot, cache=geometry_cache_file(map_file))
    except RobotError:
        pass
