"""``cortical`` entry point: one subcommand per verb, each in its own module of this package.

Every verb module defines ``add_parser(subparsers)`` (registers its arguments and sets
``func``) and a ``run(args) -> int``. Exit statuses:

    0    success
    1    the task was run but not achieved (target not reached, collision)
    2    bad input: one line per problem on stderr (bad arguments, files, robots, maps,
         outputs that cannot be written)
    3    internal error (a bug in the toolkit): one line on stderr; ``--debug`` shows the
         traceback
    130  interrupted (Ctrl-C); 143 terminated (SIGTERM). Files are written atomically, so
         no partial output is left behind.
    141  the reader of stdout went away (``cortical ... | head``); nothing more is printed

``--debug`` shows tracebacks instead of the one-line messages.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading

from ..errors import CorticalError

VERBS = ("train", "plan", "export", "check", "replay", "bench", "demo")

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED, EXIT_BROKEN_PIPE, EXIT_TERMINATED = 130, 141, 143


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C."""


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (the usage itself is under ``--help``)."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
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
    for verb_parser in sub.choices.values():  # also accept 'cortical VERB --debug ...'
        verb_parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                                 help="show tracebacks on errors")
    return parser


MAX_PROBLEMS = 10


def problem_lines(exc: CorticalError) -> list[str]:
    """One line per problem of an error (a file with several problems lists them, up to
    ``MAX_PROBLEMS`` lines)."""
    problems = getattr(exc, "problems", None) or [exc]
    lines = [str(p) for p in problems[:MAX_PROBLEMS]]
    if len(problems) > MAX_PROBLEMS:
        lines.append(f"... and {len(problems) - MAX_PROBLEMS} more problems")
    return lines


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """While running a verb, SIGTERM stops it like Ctrl-C (atomic writes clean up)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise _Terminated()

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except (ValueError, OSError):  # signals unavailable here
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error (already printed, one line)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    prefix = f"cortical {args.verb}"
    try:
        with _sigterm_as_interrupt():
            return int(args.func(args) or 0)
    except CorticalError as exc:
        if args.debug:
            raise
        for line in problem_lines(exc):
            print(f"{prefix}: error: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:
        if args.debug:
            raise
        if sys.stderr.isatty():
            print(file=sys.stderr)  # end a progress line
        what = "terminated" if isinstance(exc, _Terminated) else "interrupted"
        print(f"{prefix}: {what}; no partial output was written", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(exc, _Terminated) else EXIT_INTERRUPTED
    except BrokenPipeError:  # 'cortical ... | head': the reader left; stop quietly
        with contextlib.suppress(OSError, ValueError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except OSError as exc:  # the environment: permissions, disk full, a vanished file
        if args.debug:
            raise
        name = f" '{exc.filename}'" if exc.filename else ""
        print(f"{prefix}: error: cannot access{name}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug: say so in one line, the traceback is one flag away
        if args.debug:
            raise
        text = " ".join(str(exc).split())[:200]
        print(f"{prefix}: internal error: {type(exc).__name__}: {text} (this is a bug; "
              "rerun with --debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
