"""Every library module imports, declares ``__all__``, and exports only names that exist;
the CLI registers every documented verb."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

import cortical
from cortical.cli.main import VERBS, build_parser

MODULES = sorted(m.name for m in pkgutil.iter_modules(cortical.__path__) if m.name != "cli")


def test_the_library_has_the_papers_modules():
    for name in ("robot", "map", "fields", "planner", "task", "inverse", "geometry", "scene",
                 "obstacles", "check", "trajectory", "replay", "figures", "bench", "spec",
                 "errors", "files", "rotations"):
        assert name in MODULES


@pytest.mark.parametrize("module", MODULES)
def test_all_names_exist(module):
    mod = importlib.import_module(f"cortical.{module}")
    assert hasattr(mod, "__all__"), f"cortical.{module} has no __all__"
    for name in mod.__all__:
        assert hasattr(mod, name), f"cortical.{module}.{name}"


def test_every_verb_is_registered():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "verb")
    assert set(sub.choices) == set(VERBS)
