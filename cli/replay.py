"""``cortical replay TRAJECTORY [--html OUT.html] [--open] [--robot ROBOT.yaml]``.

Shows a trajectory in meshcat: with ``--html`` one self-contained page (no server, no
network), else a live meshcat server on localhost whose URL is printed; it serves until
Ctrl-C. The helpers that ``cortical plan --replay`` and ``--plots DIR`` call live in
:mod:`cortical.replay` and :mod:`cortical.figures` and are re-exported here, imported on first
use (so that registering the verb does not import meshcat or matplotlib).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import OutputError

if TYPE_CHECKING:
    from ..figures import write_plan_plots
    from ..replay import replay_after_plan

__all__ = ["add_parser", "run", "replay_after_plan", "write_plan_plots"]

_REEXPORTED = {"write_plan_plots": "cortical.figures", "replay_after_plan": "cortical.replay"}


def __getattr__(name: str):
    """The re-exported helpers, imported on first access (PEP 562)."""
    if name in _REEXPORTED:
        import importlib

        return getattr(importlib.import_module(_REEXPORTED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "replay",
        help="watch a trajectory in meshcat (live in the browser, or one offline HTML file)",
        description="Show a trajectory's robot, obstacles, target, hand path and virtual target "
        "path in meshcat, animated at its recorded times (play, scrub and loop in the viewer's "
        "Animations panel). Without --html a live server on localhost serves it until Ctrl-C.",
    )
    p.add_argument("trajectory", type=Path, help="trajectory file (.npz, .json or .csv)")
    p.add_argument("--html", type=Path, metavar="OUT.html",
                   help="write one self-contained HTML file instead of serving")
    p.add_argument("--open", action="store_true",
                   help="open the page (or the live viewer) in the default browser")
    p.add_argument("--robot", type=Path, metavar="ROBOT.yaml",
                   help="robot file, for trajectories whose metadata does not name one "
                   "(CSV files made by other tools)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from ..errors import TrajectoryError
    from ..replay import export_html, robot_for, serve
    from ..scene import obstacles_of
    from ..trajectory import Trajectory

    trajectory = Trajectory.load(args.trajectory)
    try:
        robot = robot_for(trajectory, robot_file=args.robot)
    except TrajectoryError as exc:  # about the trajectory: name it, and the robot file used
        if exc.file is not None:
            raise
        source = args.robot or trajectory.meta.get("robot_file")
        used = f" (robot file {source})" if source else ""
        raise TrajectoryError(exc.message + used, file=args.trajectory) from None
    obstacles = obstacles_of(trajectory)  # parsed once, here
    if args.html is not None:
        if args.html.suffix.lower() not in (".html", ".htm"):
            raise OutputError("expected an .html file name", file=args.html)
        out = export_html(trajectory, args.html, robot, obstacles=obstacles)
        print(f"wrote {out}")
        if args.open:
            import webbrowser

            webbrowser.open(out.resolve().as_uri(), new=2)
        return 0
    serve(trajectory, robot, open_browser=args.open, obstacles=obstacles)
    return 0
