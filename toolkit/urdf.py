"""URDF files and the paths they name: a robot file's ``urdf`` value (a path, or
``example-robot-data:<path>`` into the installed example-robot-data), the package folders of
its meshes, and a ``<mesh filename>`` (``package://``, ``file://``, absolute or relative)
resolved as Pinocchio resolves it.

:mod:`cortical.robot` (the robot's model) and :mod:`cortical.geometry` (its collision shapes)
both read URDFs through this module, which imports neither.
"""

from __future__ import annotations

import importlib.metadata
import os
from functools import lru_cache
from pathlib import Path

from .errors import RobotError

__all__ = ["ERD_PREFIX", "example_robot_data_root", "resolve_urdf", "resolve_mesh",
           "default_package_dirs"]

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


def resolve_urdf(value: str, base: Path | None = None, *, file=None) -> tuple[Path, list[Path]]:
    """Resolve a robot file's ``urdf`` value to a path and the package folders for meshes.

    Args:
        value: a path (relative to ``base`` or absolute) or ``example-robot-data:<path>``.
        base: folder of the robot file.
    Returns:
        (urdf path, package_dirs) where package_dirs resolve ``package://`` mesh URIs.
    """
    if value.startswith(ERD_PREFIX):
        root = example_robot_data_root()
        path = root / value[len(ERD_PREFIX):]
        package_dirs = [root.parent.parent, root.parent, root]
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


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: list[Path]) -> tuple[Path | None,
                                                                                list[Path]]:
    """Resolve a URDF ``<mesh filename>`` as Pinocchio does.

    ``package://pkg/rest`` resolves to ``D/pkg/rest`` for each package folder D (the robot's
    ``package_dirs``, then the folders of ``ROS_PACKAGE_PATH``); ``file://path`` and absolute
    paths are taken as they are; a relative path is relative to the URDF's folder (or to a
    package folder).

    Returns (the existing file or None, the candidate paths that were tried).
    """
    extra = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    if filename.startswith("package://"):
        rest = filename[len("package://"):].lstrip("/")  # pinocchio accepts package:///
        candidates = [Path(d) / rest for d in [*package_dirs, *extra]]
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
