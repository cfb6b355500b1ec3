"""URDF files and the paths they name: a robot file's ``urdf`` value (a path, or
``example-robot-data:<path>`` into the installed example-robot-data), the package folders of
its meshes, a ``<mesh filename>`` (``package://``, ``file://``, absolute or relative) resolved
as Pinocchio resolves it, and a ``.xacro`` file expanded to URDF text.

A ``package://NAME/rest`` resolves, in this order, through the robot file's ``packages:``
(``{NAME: folder}``), the package folders ``D`` (``D/NAME/rest``) and the folders of
``ROS_PACKAGE_PATH`` (``D/NAME/rest``, or ``D/rest`` when ``D`` is itself named ``NAME``).
xacro's ``$(find NAME)`` resolves to the same package folder.

:mod:`cortical.robot` (the robot's model) and :mod:`cortical.geometry` (its collision shapes)
both read URDFs through this module, which imports neither.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import os
from collections.abc import Iterator, Mapping
from functools import lru_cache
from pathlib import Path

from .errors import RobotError

__all__ = ["ERD_PREFIX", "example_robot_data_root", "resolve_urdf", "resolve_mesh",
           "default_package_dirs", "ros_package_path", "package_folder", "package_candidates",
           "package_hint", "is_xacro", "expand_xacro"]

ERD_PREFIX = "example-robot-data:"


@lru_cache(maxsize=1)
def example_robot_data_root() -> Path:
    """Folder ``.../share/example-robot-data/robots`` of the installed example-robot-data.

    example-robot-data 6 ships data only (no Python loader); its files are found through the
    installed distribution's file list (read once per process: a robot file with an SRDF
    asks twice): the first entry of its RECORD under ``.../example-robot-data/robots/``
    (a text scan; building the 1,000 paths of ``dist.files`` costs 60 ms), else any entry.
    """
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise RobotError("example-robot-data is not installed "
                         "(pip install example-robot-data)") from None
    marker = "example-robot-data/robots/"
    for line in (dist.read_text("RECORD") or "").splitlines():
        name = line.split(",", 1)[0]
        if marker in name:
            root = Path(dist.locate_file(name[: name.index(marker) + len(marker) - 1]))
            if root.is_dir():
                return root
            break
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            i = parts.index("robots")
            root = Path(dist.locate_file(Path(*parts[: i + 1])))
            if root.is_dir():
                return root
    raise RobotError("example-robot-data is installed but its robots folder was not found")


def resolve_urdf(value: str, base: Path | None = None, *, file=None,
                 packages: Mapping[str, Path] | None = None) -> tuple[Path, list[Path]]:
    """Resolve a robot file's ``urdf`` value to a path and the package folders for meshes.

    Args:
        value: a path (relative to ``base`` or absolute), ``example-robot-data:<path>`` or
            ``package://NAME/path`` (through ``packages`` and ``ROS_PACKAGE_PATH``).
        base: folder of the robot file.
        packages: the robot file's ``packages``, {name: folder}.
    Returns:
        (urdf path, package_dirs) where package_dirs resolve ``package://`` mesh URIs.
    """
    if value.startswith(ERD_PREFIX):
        root = example_robot_data_root()
        path = root / value[len(ERD_PREFIX):]
        package_dirs = [root.parent.parent, root.parent, root]
    elif value.startswith("package://"):
        found, tried = resolve_mesh(value, base or Path("."), [], packages)
        if found is None:
            raise RobotError(f"URDF file not found: {value} (looked for "
                             f"{', '.join(str(t) for t in tried[:4]) or 'no folder'})"
                             f"{package_hint(value)}", file=file, key="urdf")
        path = found
        package_dirs = default_package_dirs(path)
    else:
        path = Path(value)
        if not path.is_absolute() and base is not None:
            path = base / path
        package_dirs = default_package_dirs(path)
    if path.is_dir():
        raise RobotError(f"{path} is a folder, expected a URDF file", file=file, key="urdf")
    if not path.is_file():
        raise RobotError(f"URDF file not found: {path}", file=file, key="urdf")
    return path, package_dirs


def default_package_dirs(urdf: Path) -> list[Path]:
    """Package folders of a URDF outside example-robot-data: its folder, the folder above,
    and example-robot-data's ``share`` folder when installed."""
    dirs = [urdf.parent, urdf.parent.parent]
    try:
        dirs.append(example_robot_data_root().parent.parent)
    except RobotError:
        pass
    return dirs


def ros_package_path() -> list[Path]:
    """The folders of the ``ROS_PACKAGE_PATH`` environment variable, in order."""
    return [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]


def package_candidates(name: str, package_dirs: list[Path],
                       packages: Mapping[str, Path] | None = None) -> list[Path]:
    """The folders where the ROS package ``name`` is looked for, in order: the robot file's
    ``packages[name]``, ``D/name`` for each package folder D, then for each folder D of
    ``ROS_PACKAGE_PATH`` ``D/name`` and D itself when it is named ``name``."""
    if packages and name in packages:
        return [Path(packages[name])]
    out = [Path(d) / name for d in package_dirs]
    for d in ros_package_path():
        out.append(d / name)
        if d.name == name:
            out.append(d)
    return out


def package_folder(name: str, package_dirs: list[Path],
                   packages: Mapping[str, Path] | None = None) -> Path | None:
    """The folder of the ROS package ``name`` (the first of :func:`package_candidates` that
    exists), or None."""
    return next((c for c in package_candidates(name, package_dirs, packages) if c.is_dir()),
                None)


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: list[Path],
                 packages: Mapping[str, Path] | None = None) -> tuple[Path | None, list[Path]]:
    """Resolve a URDF ``<mesh filename>`` as Pinocchio does.

    ``package://NAME/rest`` resolves to ``F/rest`` for each folder F of
    :func:`package_candidates` (the robot file's ``packages``, the package folders, then the
    folders of ``ROS_PACKAGE_PATH``); ``file://path`` and absolute paths are taken as they
    are; a relative path is relative to the URDF's folder (or to a package folder).

    Returns (the existing file or None, the candidate paths that were tried).
    """
    if filename.startswith("package://"):
        rest = filename[len("package://"):].lstrip("/")  # pinocchio accepts package:///
        name, _, inner = rest.partition("/")
        candidates = [f / inner for f in package_candidates(name, package_dirs, packages)]
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://"):])]
    elif Path(filename).is_absolute():
        candidates = [Path(filename)]
    else:
        candidates = [urdf_dir / filename] + [Path(d) / filename for d in package_dirs]
    for c in candidates:
        if c.is_file():
            return c, candidates
    return None, candidates


def package_hint(filename: str) -> str:
    """What to do about a ``package://NAME/...`` that does not resolve ("" for another
    filename): name NAME's folder in the robot file or put its parent on ROS_PACKAGE_PATH."""
    if not filename.startswith("package://"):
        return ""
    name = filename[len("package://"):].lstrip("/").partition("/")[0]
    return (f"; package '{name}': give its folder in the robot file's 'packages: {{{name}: "
            "FOLDER}' or add its parent folder to ROS_PACKAGE_PATH")


def is_xacro(path: Path) -> bool:
    """Whether ``path`` names a xacro file (``.xacro``, ``.urdf.xacro``)."""
    return Path(path).suffix.lower() == ".xacro"


class _PackageNotFound(Exception):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.name = name


@contextlib.contextmanager
def _find_through(resolve) -> Iterator[None]:
    """Let xacro's ``$(find NAME)`` (and ``${find('NAME')}``) call ``resolve(NAME)`` while the
    block runs. pip's xacro resolves them with ``ament_index_python``, which a machine
    without ROS 2 lacks; the toolkit's package folders answer instead. Restored after."""
    from xacro import substitution_args as sa

    saved = sa._eval_find, sa._eval_dict.get("find")
    sa._eval_find = resolve
    sa._eval_dict["find"] = resolve
    try:
        yield
    finally:
        sa._eval_find = saved[0]
        sa._eval_dict["find"] = saved[1]


def expand_xacro(path: Path, package_dirs: list[Path],
                 packages: Mapping[str, Path] | None = None,
                 args: Mapping[str, str] | None = None, *, file=None) -> str:
    """The URDF text of the xacro file ``path``, expanded with the ``xacro`` package.

    Args:
        path: the ``.xacro`` file.
        package_dirs, packages: where ``$(find NAME)`` looks (see :func:`package_folder`).
        args: xacro arguments (``$(arg NAME)``), the robot file's ``xacro_args``.
        file: the robot file, named by errors about its keys.
    Raises:
        RobotError: xacro is not installed (how to install it), a ``$(find NAME)`` whose
            package is not found (the package, the xacro file and the folders searched), or
            an error of xacro itself (its message).
    """
    try:
        import xacro
    except ImportError:
        raise RobotError("a .xacro file needs the xacro package to expand it: pip install "
                         "xacro (or pip install 'cortical[ros]'), or give the expanded URDF",
                         file=file or path, key="urdf" if file else None) from None

    missing: list[str] = []  # xacro wraps what find raises in its own exception

    def find(name: str) -> str:
        folder = package_folder(name, package_dirs, packages)
        if folder is None:
            missing.append(name)
            raise _PackageNotFound(name)
        return str(folder)

    try:
        with _find_through(find):
            doc = xacro.process_file(str(path), mappings=dict(args or {}))
    except Exception as exc:  # xacro raises its own, expat's, and name/key errors
        if missing:
            name = missing[0]
            where = ", ".join(str(c) for c in package_candidates(name, package_dirs,
                                                                 packages)[:4])
            raise RobotError(f"$(find {name}): package '{name}' not found (looked for "
                             f"{where}){package_hint('package://' + name + '/')}",
                             file=path) from None
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise RobotError(f"xacro cannot expand it: {text[:300]}", file=path) from None
    return doc.toprettyxml(indent="  ")
