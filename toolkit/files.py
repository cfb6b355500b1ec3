"""Safe file output and YAML input.

Every file the toolkit writes goes through :func:`atomic_output`: the content is written to a
temporary file in the destination folder, flushed to disk, and renamed over the destination
(``os.replace`` is atomic on POSIX). An interrupted write leaves the old file untouched and
removes the temporary one.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import yaml

from .errors import OutputError, SpecError

__all__ = ["atomic_output", "check_output_path", "load_yaml", "sha256_text", "key_line"]


def check_output_path(path: str | Path) -> Path:
    """Raise OutputError unless ``path``'s folder exists and is writable."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"output folder '{folder}' does not exist", file=path)
    if not os.access(folder, os.W_OK):
        raise OutputError(f"output folder '{folder}' is not writable", file=path)
    if path.is_dir():
        raise OutputError("output path is a folder, expected a file name", file=path)
    return path


@contextlib.contextmanager
def atomic_output(path: str | Path, mode: str = "wb") -> Iterator[object]:
    """Open a temporary file next to ``path``; on success rename it to ``path``.

    Usage::

        with atomic_output("map.npz") as f:
            np.savez(f, ...)

    On any exception (KeyboardInterrupt included) the temporary file is removed and the
    destination is left as it was.
    """
    path = check_output_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def sha256_text(text: str | bytes) -> str:
    """Hex SHA-256 of a text (utf-8) or bytes."""
    data = text.encode() if isinstance(text, str) else text
    return hashlib.sha256(data).hexdigest()


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that records the line of every mapping key in ``self.key_lines``."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode, deep: bool = False):
    mapping = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in mapping:
            raise SpecError(
                f"duplicate key '{key}'", file=loader.name, line=key_node.start_mark.line + 1
            )
        mapping[key] = loader.construct_object(value_node, deep=deep)
        loader.key_lines.setdefault(id(mapping), {})[key] = key_node.start_mark.line + 1
    return mapping


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_yaml(path: str | Path, kind: str = "file") -> tuple[dict, dict[tuple, int]]:
    """Read a YAML mapping; return it with the line of each key path.

    Returns:
        data: the mapping.
        lines: {("fields", "target", "weight"): 12, ...} 1-based lines of keys.

    Raises SpecError (file and line) on a missing file, a syntax error or a non-mapping top.
    """
    path = Path(path)
    if not path.is_file():
        raise SpecError(f"{kind} not found", file=path)
    text = path.read_text()
    loader = _LineLoader(text)
    loader.name = str(path)
    loader.key_lines = {}
    try:
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or exc.context or "syntax error"
        raise SpecError(f"YAML syntax error: {problem}", file=path, line=line) from None
    except yaml.YAMLError as exc:
        raise SpecError(f"YAML error: {exc}", file=path) from None
    finally:
        loader.dispose()
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SpecError(
            f"expected a mapping of keys at the top, got {type(data).__name__}", file=path, line=1
        )
    lines: dict[tuple, int] = {}

    def walk(obj, prefix):
        if isinstance(obj, dict):
            for k, v in obj.items():
                ln = loader.key_lines.get(id(obj), {}).get(k)
                if ln is not None:
                    lines[prefix + (k,)] = ln
                walk(v, prefix + (k,))
        elif isinstance(obj, list):
            for i, v in enumerate(obj):
                walk(v, prefix + (i,))

    walk(data, ())
    return data, lines


def key_line(lines: dict[tuple, int], loc: tuple) -> int | None:
    """Line of the deepest known prefix of ``loc``."""
    loc = tuple(loc)
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return None
