"""Shared fixtures: robots from the repo's robot files, small maps trained once per session."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from cortical.robot import Robot
from cortical.task import load_task
from cortical.training import train

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
TASKS = ROOT / "tasks"


@pytest.fixture(scope="session")
def planar2():
    return Robot.from_file(ROBOTS / "planar2.yaml")


@pytest.fixture(scope="session")
def planar3():
    return Robot.from_file(ROBOTS / "planar3.yaml")


@pytest.fixture(scope="session")
def panda():
    return Robot.from_file(ROBOTS / "panda.yaml")


@pytest.fixture(scope="session")
def planar2_map(planar2):
    """The paper's planar2 map (M=200, eq. 2 one posture at a time)."""
    return train(planar2)


@pytest.fixture(scope="session")
def planar2_map1(planar2):
    """First-order planar2 map."""
    return train(planar2, planar2.map_settings.model_copy(update={"order": 1}))


@pytest.fixture(scope="session")
def planar3_map(planar3):
    """Small first-order planar3 map (300 elements)."""
    s = planar3.map_settings.model_copy(update={"elements": 300, "postures": 6000, "epochs": 5})
    return train(planar3, s)


@pytest.fixture(scope="session")
def panda_map(panda):
    """Small first-order Panda map over a box around 'ready' (fast to train)."""
    s = panda.map_settings.model_copy(update={"elements": 2000, "postures": 20000, "epochs": 2,
                                              "batch": 1024, "neighbours": 16})
    return train(panda, s)


@pytest.fixture()
def rng():
    return np.random.default_rng(1234)


@pytest.fixture(scope="session")
def planar3_nav(planar3, tmp_path_factory):
    """A 900-element planar3 map (the robot file's settings) saved where a task can name it:
    (map, its file)."""
    folder = tmp_path_factory.mktemp("nav")
    cmap = train(planar3)
    path = folder / "planar3.npz"
    cmap.save(path)
    return cmap, path


def wall_task(tmp_path, map_path, **changes):
    """tasks/planar3_wall.yaml on the map file ``map_path``, its keys replaced by
    ``changes``, written to ``tmp_path`` and loaded."""
    doc = yaml.safe_load((TASKS / "planar3_wall.yaml").read_text())
    doc["robot"] = str(ROBOTS / "planar3.yaml")
    doc["map"] = str(map_path)
    doc.update(changes)
    path = tmp_path / "wall.yaml"
    path.write_text(yaml.safe_dump(doc))
    return load_task(path)
