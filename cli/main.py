"""``cortical`` entry point: one subcommand per verb, each in its own module of this package.

Every verb module defines ``add_parser(subparsers)`` (registers its arguments and sets
``func``) and a ``run(args) -> int``. Exit statuses: 0 success, 1 the task was run but not
achieved (target not reached, collision), 2 bad input (one line per problem on stderr),
130 interrupted. ``--debug`` shows tracebacks.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import CorticalError

VERBS = ("train", "plan", "export", "check", "replay", "bench", "demo")

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cortical",
        description="Self-organized forward models of URDF manipulators, and planning by "
        "gradient descent in potential fields sampled on them.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="VERB")
    for verb in VERBS:
        try:
            module = importlib.import_module(f"cortical.cli.{verb}")
        except ModuleNotFoundError as exc:
            if exc.name == f"cortical.cli.{verb}":
                continue  # verb not implemented in this build
            raise
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CorticalError as exc:
        if args.debug:
            raise
        print(f"cortical {args.verb}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        if args.debug:
            raise
        print(f"cortical {args.verb}: interrupted; no partial output was written", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
