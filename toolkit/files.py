"""Safe file output and YAML input.

Every file the toolkit writes goes through :func:`atomic_output`: the content is written to a
temporary file in the destination folder, flushed to disk, and renamed over the destination
(``os.replace`` is atomic on POSIX). An interrupted write (an exception, Ctrl-C) leaves the
old file untouched and removes the temporary one. A process killed outright (SIGKILL, power
loss) cannot clean up: the old file is still intact, and a hidden ``.<name>.<random>.tmp``
may be left next to it. Nothing reads such files, and every later write uses a fresh unique
temporary name, so a leftover never confuses the toolkit; it can be deleted at any time.

Test hook: when the environment variable ``CORTICAL_TEST_PAUSE_BEFORE_RENAME`` holds a number
of seconds, :func:`atomic_output` prints one line to stderr naming the temporary file and
sleeps that long after the temporary file is complete and before the rename, so a test can
kill the process in the middle of a write (``tests/test_safety.py``). It has no other effect.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import yaml

from .errors import OutputError, SpecError

__all__ = ["atomic_output", "check_output_path", "load_yaml", "sha256_text", "key_line",
           "missing_file_hint", "PAUSE_ENV"]

PAUSE_ENV = "CORTICAL_TEST_PAUSE_BEFORE_RENAME"


def check_output_path(path: str | Path) -> Path:
    """Raise OutputError unless ``path``'s folder exists and is writable, and ``path`` is a
    new or regular file. Returns the path to write: a symbolic link's target (so that writing
    through a link updates the file it points to and keeps the link)."""
    path = Path(path)
    if path.is_symlink():
        path = path.resolve()
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"output folder '{folder}' does not exist", file=path)
    if not os.access(folder, os.W_OK):
        raise OutputError(f"output folder '{folder}' is not writable", file=path)
    if path.is_dir():
        raise OutputError("output path is a folder, expected a file name", file=path)
    if path.exists() and not path.is_file():
        raise OutputError("output path exists and is not a regular file (a device, pipe or "
                          "socket); it would be replaced", file=path)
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
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write in folder '{folder}': {exc.strerror or exc}",
                          file=path) from None
    try:
        # mkstemp creates 0600 files; give the output the mode a plain open() would (or keep
        # the mode of the file it replaces)
        try:
            perm = os.stat(path).st_mode & 0o777
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            perm = 0o666 & ~umask
        os.chmod(tmp, perm)
        try:
            f = os.fdopen(fd, mode)
        except BaseException:
            os.close(fd)
            raise
        with f:
            try:
                yield f
            except OSError as exc:
                if exc.filename is not None:  # about another file the caller was reading
                    raise
                raise OutputError(f"cannot write the file: {exc.strerror or exc}",
                                  file=path) from None
            try:
                f.flush()
                os.fsync(f.fileno())
            except OSError as exc:
                raise OutputError(f"cannot write the file: {exc.strerror or exc}",
                                  file=path) from None
        _test_pause(tmp, path)
        try:
            os.replace(tmp, path)
        except OSError as exc:
            raise OutputError(f"cannot rename the new file into place: {exc.strerror or exc}",
                              file=path) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _test_pause(tmp: str, path: Path) -> None:
    """The test hook of the module docstring (``CORTICAL_TEST_PAUSE_BEFORE_RENAME``)."""
    value = os.environ.get(PAUSE_ENV)
    if not value:
        return
    try:
        seconds = float(value)
    except ValueError:
        raise OutputError(f"environment variable {PAUSE_ENV} must be a number of seconds",
                          value=value) from None
    print(f"cortical: test hook: wrote {tmp}, pausing {seconds:g} s before renaming it to "
          f"{path}", file=sys.stderr, flush=True)
    time.sleep(seconds)


def missing_file_hint(path: str | Path, pattern: str | None = None, limit: int = 12) -> str:
    """For a file that does not exist: '; <folder> holds a.yaml, b.yaml (did you mean
    'b.yaml'?)', the files of its folder with the same suffix, or '' (no such folder/files)."""
    from .errors import closest

    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    pattern = pattern or (f"*{path.suffix}" if path.suffix else "*")
    try:
        names = sorted(p.name for p in folder.glob(pattern) if p.is_file()
                       and not p.name.startswith("."))
    except (OSError, ValueError):
        return ""
    if not names:
        return f"; folder '{folder}' does not exist" if not folder.is_dir() else ""
    guess = closest(path.name, names)
    shown = ", ".join(names[:limit]) + (", ..." if len(names) > limit else "")
    return f"; {folder} holds {shown}" + (f" (did you mean '{guess}'?)" if guess else "")


def sha256_text(text: str | bytes) -> str:
    """Hex SHA-256 of a text (utf-8) or bytes."""
    data = text.encode() if isinstance(text, str) else text
    return hashlib.sha256(data).hexdigest()


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that records the line of every mapping key in ``self.key_lines``."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode, deep: bool = False):
    mapping = {}
    loader.flatten_mapping(node)  # merge keys ('<<: *anchor')
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str):
            shown = key_node.value if isinstance(key_node, yaml.ScalarNode) else key
            raise SpecError(
                f"key {shown!r} is not a name (it reads as {type(key).__name__}); "
                "write keys as plain names, quoted if needed",
                file=loader.name, line=key_node.start_mark.line + 1, got=shown,
            )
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
        what = "is a folder, expected a file" if path.is_dir() else "not found"
        hint = "" if path.is_dir() else missing_file_hint(path)
        raise SpecError(f"{kind} {what}{hint}", file=path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        line = exc.object[: exc.start].count(b"\n") + 1
        raise SpecError(f"{kind} is not UTF-8 text (byte {exc.object[exc.start]:#04x})",
                        file=path, line=line) from None
    except OSError as exc:
        raise SpecError(f"cannot read {kind}: {exc.strerror or exc}", file=path) from None
    loader = None
    try:
        loader = _LineLoader(text)  # the reader rejects unprintable characters right here
        loader.name = str(path)
        loader.key_lines = {}
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or exc.context or "syntax error"
        raise SpecError(f"YAML syntax error: {problem}", file=path, line=line) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, max(exc.position, 0)) + 1
        raise SpecError(f"YAML syntax error: {exc.reason} (character {exc.character!r})",
                        file=path, line=line) from None
    except yaml.YAMLError as exc:
        raise SpecError(f"YAML error: {exc}", file=path) from None
    except RecursionError:
        raise SpecError("YAML nesting is too deep", file=path) from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SpecError(
            f"expected a mapping of keys at the top, got {type(data).__name__}", file=path, line=1
        )
    lines: dict[tuple, int] = {}
    seen: set[int] = set()

    def walk(obj, prefix):
        if isinstance(obj, dict | list):
            if id(obj) in seen:  # an alias (*anchor): walked once, also guards cycles
                return
            seen.add(id(obj))
        if isinstance(obj, dict):
            for k, v in obj.items():
                ln = loader.key_lines.get(id(obj), {}).get(k)
                if ln is not None:
                    lines[prefix + (k,)] = ln
                walk(v, prefix + (k,))
        elif isinstance(obj, list):
            for i, v in enumerate(obj):
                walk(v, prefix + (i,))
        elif isinstance(obj, str) and "\x00" in obj:  # no file name or key may hold one
            raise SpecError("text holds a NUL character (\\0)", file=path,
                            key=".".join(str(p) for p in prefix) or None,
                            line=key_line(lines, prefix), got=obj)

    try:
        walk(data, ())
    except RecursionError:
        raise SpecError("YAML nesting is too deep", file=path) from None
    return data, lines


def key_line(lines: dict[tuple, int], loc: tuple) -> int | None:
    """Line of the deepest known prefix of ``loc``."""
    loc = tuple(loc)
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return None
