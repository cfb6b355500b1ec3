"""Task files: defaults, validation errors that name file, line, key and the allowed keys."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from cortical.errors import SpecError, UnknownKeyError
from cortical.task import load_task, rpy_to_matrix

ROOT = Path(__file__).resolve().parents[1]

MINIMAL = """\
robot: {root}/robots/planar2.yaml
map: {root}/maps/planar2.npz
start: home
target: {position: [0.2, 1.6, 0.0]}
duration: 2.0
dt: 0.01
"""


def write(tmp_path, text, name="task.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).replace("{root}", str(ROOT)))
    return p


def test_minimal_task_defaults(tmp_path):
    task = load_task(write(tmp_path, MINIMAL))
    assert task.hand == "sensed" and task.refine and task.tolerance == 1e-3
    assert task.gradient == "exact" and task.profile == "minimum_jerk"
    assert len(task.targets) == 1 and np.allclose(task.targets[0].position, [0.2, 1.6, 0])
    assert task.fields.target.weight == 1.0
    assert task.robot_file.is_file()


def test_shipped_tasks_load():
    for path in sorted((ROOT / "tasks").glob("*.yaml")):
        task = load_task(path)
        assert task.duration > 0


def test_unknown_key_names_allowed_and_closest(tmp_path):
    p = write(tmp_path, MINIMAL + "durration: 3\n")
    with pytest.raises(UnknownKeyError) as e:
        load_task(p)
    msg = str(e.value)
    assert "durration" in msg and "duration" in msg and "did you mean" in msg
    assert e.value.line == 7 and str(p) in msg


def test_nested_unknown_key(tmp_path):
    p = write(tmp_path, MINIMAL + "fields:\n  target: {wieght: 1}\n")
    with pytest.raises(UnknownKeyError) as e:
        load_task(p)
    assert e.value.key == "fields.target.wieght"
    assert "weight" in e.value.allowed


@pytest.mark.parametrize("line,needle", [
    ("duration: -1", "duration"),
    ("duration: .nan", "duration"),
    ("dt: 0", "dt"),
    ("hand: telepathy", "hand"),
])
def test_bad_values(tmp_path, line, needle):
    key = line.split(":")[0]
    text = "\n".join(ln for ln in MINIMAL.splitlines() if not ln.startswith(key + ":"))
    p = write(tmp_path, text + "\n" + line + "\n")
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert e.value.key == needle


def test_wrong_vector_length(tmp_path):
    p = write(tmp_path, MINIMAL.replace("[0.2, 1.6, 0.0]", "[0.2, 1.6]"))
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert "target" in e.value.key and "3" in str(e.value)


def test_yaml_syntax_error_has_line(tmp_path):
    p = write(tmp_path, MINIMAL + "fields: [unclosed\n")
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert "syntax" in str(e.value) and e.value.line is not None


def test_missing_robot_file(tmp_path):
    p = write(tmp_path, MINIMAL.replace("robots/planar2.yaml", "robots/nope.yaml"))
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert e.value.key == "robot" and "not found" in str(e.value)


def test_target_and_waypoints_exclusive(tmp_path):
    p = write(tmp_path, MINIMAL + "waypoints: [{position: [0, 1, 0]}]\n")
    with pytest.raises(SpecError, match="exactly one of 'target' or 'waypoints'"):
        load_task(p)


def test_rpy_convention():
    R = rpy_to_matrix([0.1, -0.2, 0.3])
    import pinocchio as pin

    assert np.allclose(R, pin.rpy.rpyToMatrix(0.1, -0.2, 0.3))


@pytest.mark.parametrize("where, text", [
    ("target", "target: {position: [0, 1, 0], orientation: {quaternion: [0, 0, 0, 7]}}\n"),
    ("obstacles[0]", "target: {position: [0, 1, 0]}\nobstacles:\n"
     "  - {type: sphere, radius: 0.1, position: [1, 1, 0], quaternion: [0, 0, 0.5, 0.5]}\n"),
])
def test_non_unit_quaternion_rejected(tmp_path, where, text):
    """A quaternion far from unit norm is a mistake, not a rotation: the error names the key
    and the norm; one within 1e-2 (rounded values) is normalized."""
    base = MINIMAL.replace("target: {position: [0.2, 1.6, 0.0]}\n", "")
    with pytest.raises(SpecError, match=r"quaternion.*norm (7|0\.707107)"):
        load_task(write(tmp_path, base + text))
    ok = text.replace("[0, 0, 0, 7]", "[0, 0, 0.7071, 0.7071]").replace(
        "[0, 0, 0.5, 0.5]", "[0, 0, 0.7071, 0.7071]")
    load_task(write(tmp_path, base + ok))
