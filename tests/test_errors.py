"""One test per row of the error table (docs/errors.md, "What can go wrong").

Each test feeds the CLI (in-process, ``main(argv)``) one kind of bad input and checks the
exit status, that stderr holds exactly one line per problem, of the documented shape, with no
traceback; most also check the library's exception type and the data it carries.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cortical.cli.main import main
from cortical.errors import (
    CorticalError,
    LimitError,
    MapError,
    MapMismatchError,
    OutputError,
    RobotError,
    SpecError,
    TrajectoryError,
    UnknownKeyError,
    UnknownNameError,
)
from cortical.map import CorticalMap
from cortical.robot import Robot
from cortical.task import load_task

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"
TINY = ["--elements", "30", "--postures", "300", "--epochs", "1", "--holdout", "50", "--quiet"]


@pytest.fixture(scope="module")
def ws(tmp_path_factory):
    """robots/ and tasks/ copied into a temporary folder, with a tiny planar2 map."""
    tmp = tmp_path_factory.mktemp("errors")
    shutil.copytree(ROOT / "robots", tmp / "robots")
    shutil.copytree(ROOT / "tasks", tmp / "tasks")
    (tmp / "maps").mkdir()
    assert main(["train", str(tmp / "robots/planar2.yaml"), "-o", str(tmp / "maps/planar2.npz"),
                 *TINY]) == 0
    return tmp


def run(capsys, argv, status=2, lines=1):
    """Run the CLI; check the exit status and that stderr is ``lines`` one-line messages."""
    capsys.readouterr()
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == status, (out, err)
    err_lines = err.strip().splitlines()
    if lines is not None:
        assert len(err_lines) == lines, err
    assert "Traceback" not in err
    return err_lines, out


def task_file(ws, name, body):
    p = ws / "tasks" / name
    p.write_text(textwrap.dedent(body))
    return p


REACH = """\
robot: ../robots/planar2.yaml
map: ../maps/planar2.npz
start: home
target: {position: [0.2, 1.6, 0.0]}
duration: 2.0
dt: 0.01
"""


def with_line(text, key, line):
    """``text`` with the line of top-level ``key`` replaced by ``line`` (appended if absent)."""
    rows = [r for r in text.splitlines() if not r.startswith(key + ":")]
    return "\n".join(rows + [line]) + "\n"


# ---------------------------------------------------------------------------- YAML and keys
def test_yaml_syntax_error_names_file_and_line(ws, capsys):
    p = task_file(ws, "syntax.yaml", REACH + "fields: {target: [unclosed\n")
    (err,), _ = run(capsys, ["plan", p])
    assert err.startswith(f"cortical plan: error: {p}:") and "YAML syntax error" in err
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert e.value.line in (7, 8) and e.value.file == str(p)


def test_file_not_utf8(ws, capsys):
    p = ws / "tasks" / "latin1.yaml"
    p.write_bytes(REACH.encode() + "# caf\xe9\n".encode("latin-1"))
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:7: task file is not UTF-8 text" in err


def test_control_and_nul_characters(ws, capsys):
    p = task_file(ws, "bell.yaml", REACH + "# ring \x07\n")
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:7: YAML syntax error: special characters are not allowed" in err
    p = task_file(ws, "nul.yaml", REACH.replace("../robots/planar2.yaml", '"../robots\\0x"'))
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:1: robot: text holds a NUL character" in err


def test_duplicate_key(ws, capsys):
    p = task_file(ws, "dup.yaml", REACH + "dt: 0.02\n")
    (err,), _ = run(capsys, ["plan", p])
    assert err == f"cortical plan: error: {p}:7: duplicate key 'dt'"


def test_unknown_key_lists_allowed_and_closest(ws, capsys):
    p = task_file(ws, "unknown.yaml", REACH + "fields:\n  target: {wieght: 1}\n")
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:8: fields.target.wieght: unknown key (did you mean 'weight'?); allowed: " \
        "orientation_weight, weight" in err
    with pytest.raises(UnknownKeyError) as e:
        load_task(p)
    assert e.value.suggestion == "weight" and e.value.value == "fields.target.wieght"


def test_key_that_is_not_a_name(ws, capsys):
    p = task_file(ws, "boolkey.yaml", REACH + "yes: 1\n")
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:7: key 'yes' is not a name (it reads as bool)" in err


def test_wrong_type_names_key_expected_and_got(ws, capsys):
    p = task_file(ws, "type.yaml", with_line(REACH, "duration", "duration: two"))
    (err,), _ = run(capsys, ["plan", p])
    assert "duration: expected a number; got 'two'" in err
    p = task_file(ws, "type2.yaml", with_line(REACH, "start", "start: 5"))
    (err,), _ = run(capsys, ["plan", p])
    assert "start: expected a name (text) or a list; got 5" in err
    with pytest.raises(SpecError) as e:
        load_task(p)
    assert e.value.key == "start" and e.value.got == 5 and e.value.value == 5


def test_wrong_vector_length(ws, capsys, tmp_path):
    p = task_file(ws, "len.yaml", REACH.replace("[0.2, 1.6, 0.0]", "[0.2, 1.6]"))
    (err,), _ = run(capsys, ["plan", p])
    assert "target: 'position' needs 3 numbers [m], got 2" in err
    robot = tmp_path / "r.yaml"
    robot.write_text((ROOT / "robots/planar2.yaml").read_text()
                     .replace("urdf/planar2.urdf", str(ROOT / "robots/urdf/planar2.urdf"))
                     .replace("rate: [0.3, 0.05]", "rate: [0.3]"))
    (err,), _ = run(capsys, ["train", robot, "-o", tmp_path / "m.npz"])
    assert f"{robot}:" in err and "map.rate: expected 2 values, got 1; got [0.3]" in err
    p = task_file(ws, "len2.yaml", with_line(REACH, "start", "start: [0.1, 0.2, 0.3]"))
    (err,), _ = run(capsys, ["plan", p])
    assert "start: expected 2 joint values, got 3" in err


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_nan_or_infinity(ws, capsys, value):
    p = task_file(ws, "nan.yaml", with_line(REACH, "duration", f"duration: {value}"))
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:6: duration: expected a finite number, got" in err


@pytest.mark.parametrize("line,key,got", [("restarts: true", "restarts", "true"),
                                           ("seed: yes", "seed", "true"),
                                           ("navigation: {repairs: no}", "navigation.repairs",
                                            "false")])
def test_booleans_are_not_read_as_numbers(ws, capsys, line, key, got):
    """YAML's true/yes are booleans: an integer key refuses them instead of reading 1."""
    p = task_file(ws, "bool.yaml", REACH + line + "\n")
    (err,), _ = run(capsys, ["plan", p])
    assert f"{key}: expected a number, got {got}" in err


def test_negative_seed_is_refused(ws, capsys):
    p = task_file(ws, "negseed.yaml", REACH + "seed: -1\n")
    (err,), _ = run(capsys, ["plan", p])
    assert "seed: expected a number greater than or equal to 0; got -1" in err


@pytest.mark.parametrize("key,value", [("duration", "0"), ("duration", "-1"), ("dt", "0"),
                                       ("dt", "-0.01")])
def test_non_positive_duration_or_time_step(ws, capsys, key, value):
    p = task_file(ws, "nonpos.yaml", with_line(REACH, key, f"{key}: {value}"))
    (err,), _ = run(capsys, ["plan", p])
    assert f"{key}: expected a number greater than 0; got {value}" in err


def test_time_step_not_smaller_than_duration(ws, capsys):
    p = task_file(ws, "dtbig.yaml", with_line(REACH, "dt", "dt: 5"))
    (err,), _ = run(capsys, ["plan", p])
    assert "dt: 'dt' (5.0 s) must be smaller than 'duration' (2.0 s)" in err


def test_several_problems_one_line_each(ws, capsys):
    text = with_line(with_line(REACH, "duration", "duration: -1"), "dt", "dt: .nan")
    p = task_file(ws, "many.yaml", text + "colour: red\n")
    errs, _ = run(capsys, ["plan", p], lines=3)
    assert "colour: unknown key" in errs[0]
    assert any("duration:" in e for e in errs) and any("dt:" in e for e in errs)


def test_missing_required_key(ws, capsys):
    p = task_file(ws, "nodur.yaml", "\n".join(r for r in REACH.splitlines()
                                              if not r.startswith("duration")) + "\n")
    (err,), _ = run(capsys, ["plan", p])
    assert "duration: required key is missing" in err


# ---------------------------------------------------------------------------- robot
def robot_file(tmp_path, **changes):
    """planar2.yaml with top-level keys replaced (text), URDF path made absolute."""
    text = (ROOT / "robots/planar2.yaml").read_text().replace(
        "urdf/planar2.urdf", str(ROOT / "robots/urdf/planar2.urdf"))
    for key, line in changes.items():
        text = with_line(text, key, line)
    p = tmp_path / "robot.yaml"
    p.write_text(text)
    return p


def test_unknown_robot_file(ws, capsys):
    p = task_file(ws, "norobot.yaml", REACH.replace("planar2.yaml", "planar9.yaml"))
    (err,), _ = run(capsys, ["plan", p])
    assert f"{p}:1: robot: robot file not found: " in err and "planar9.yaml" in err
    (err,), _ = run(capsys, ["train", ws / "robots/planar9.yaml"])
    assert f"{ws / 'robots/planar9.yaml'}: robot or task file not found; {ws / 'robots'} holds " \
        in err and "planar2.yaml, planar3.yaml" in err and "(did you mean 'planar" in err


def test_unknown_joint_lists_valid_names(tmp_path, capsys):
    p = robot_file(tmp_path, joints="joints: [joint1, jiont2]")
    (err,), _ = run(capsys, ["train", p, "-o", tmp_path / "m.npz"])
    assert f"{p}: joints: unknown joint 'jiont2' (did you mean 'joint2'?); valid: joint1, " \
        "joint2" in err
    with pytest.raises(UnknownNameError) as e:
        Robot.from_file(p)
    assert e.value.valid == ["joint1", "joint2"] and e.value.value == "jiont2"


def test_unknown_frame_lists_valid_names(tmp_path, capsys):
    p = robot_file(tmp_path, end_effector="end_effector: hnd")
    (err,), _ = run(capsys, ["train", p, "-o", tmp_path / "m.npz"])
    assert "end_effector: unknown frame 'hnd' (did you mean 'hand'?); valid: " in err
    assert "link1" in err


def test_unknown_posture_name(ws, capsys):
    p = task_file(ws, "posture.yaml", REACH.replace("start: home", "start: hme"))
    (err,), _ = run(capsys, ["plan", p])
    assert "start: unknown posture 'hme' (did you mean 'home'?); valid: home" in err


def test_urdf_not_found(tmp_path, capsys):
    p = robot_file(tmp_path, urdf="urdf: missing.urdf")
    (err,), _ = run(capsys, ["train", p, "-o", tmp_path / "m.npz"])
    assert f"{p}: urdf: URDF file not found: {tmp_path / 'missing.urdf'}" in err


def test_srdf_not_found(tmp_path, capsys):
    p = robot_file(tmp_path, srdf="srdf: nothere.srdf")
    (err,), _ = run(capsys, ["train", p, "-o", tmp_path / "m.npz"])
    assert f"{p}: srdf: SRDF file not found: {tmp_path / 'nothere.srdf'}" in err


def test_urdf_not_xml(capsys, tmp_path):
    (err,), _ = run(capsys, ["train", FIXTURES / "bad_xml.yaml", "-o", tmp_path / "m.npz"])
    assert f"{FIXTURES / 'bad_xml.urdf'}:10: URDF is not valid XML: mismatched tag" in err


def test_urdf_does_not_parse(capfd):
    capfd.readouterr()
    with pytest.raises(RobotError) as e:
        Robot.from_file(FIXTURES / "no_limits.yaml")
    assert str(e.value) == f"{FIXTURES / 'no_limits.urdf'}: URDF does not parse: Joint " \
        "[joint1] is of type REVOLUTE but it does not specify limits"
    assert capfd.readouterr().err == ""  # urdfdom's own diagnostic is captured, not shown


def test_urdf_does_not_parse_cli(capsys, tmp_path):
    (err,), _ = run(capsys, ["train", FIXTURES / "no_limits.yaml", "-o", tmp_path / "m.npz"])
    assert f"{FIXTURES / 'no_limits.urdf'}: URDF does not parse: Joint [joint1]" in err


def test_missing_mesh(capsys, tmp_path):
    (err,), _ = run(capsys, ["train", FIXTURES / "missing_mesh.yaml", "-o", tmp_path / "m.npz"])
    assert f"{FIXTURES / 'missing_mesh.urdf'}:7: link 'link1': collision mesh not found: " \
        "package://nowhere_description/meshes/gone.stl (looked for " in err
    with pytest.raises(RobotError) as e:
        Robot.from_file(FIXTURES / "missing_mesh.yaml")
    assert e.value.value == "package://nowhere_description/meshes/gone.stl"


def test_meshes_that_exist_load(panda):
    """Relative mesh paths (next to the URDF) and example-robot-data's package:// URIs."""
    robot = Robot.from_file(FIXTURES / "one_link_mesh.yaml")
    assert robot.joint_names == ("joint1",)
    panda.check_meshes()  # package://example-robot-data/robots/... resolves
    from cortical.urdf import resolve_mesh

    uri = "package:///example-robot-data/robots/panda_description/meshes/visual/link0.dae"
    found, _ = resolve_mesh(uri, panda.urdf_path.parent, panda.package_dirs)  # talos' form
    assert found is not None and found.is_file()
    found, tried = resolve_mesh("meshes/none.stl", FIXTURES, [])
    assert found is None and tried == [FIXTURES / "meshes/none.stl"]


def test_range_outside_urdf_limits(tmp_path, capsys):
    p = tmp_path / "robot.yaml"
    p.write_text(f"urdf: {ROOT / 'robots/urdf/planar2.urdf'}\njoints: [joint1, joint2]\n"
                 "end_effector: hand\nrange: {joint1: [-4.0, 1.0]}\n")
    (err,), _ = run(capsys, ["train", p, "-o", tmp_path / "m.npz"])
    assert "range.joint1: range [-4, 1] exceeds the URDF limits [-3.14159, 3.14159] of joint1" \
        in err


# ---------------------------------------------------------------------------- maps
def test_map_for_another_robot_names_the_difference(ws, capsys):
    p = task_file(ws, "othermap.yaml", (ws / "tasks/planar3_reach.yaml").read_text()
                  .replace("planar3.npz", "planar2.npz"))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert f"{ws / 'maps/planar2.npz'}: map was trained for another robot (urdf_sha256: map " \
        "has '" in err and "joints: map has ['joint1', 'joint2'], robot has ['joint1', " \
        "'joint2', 'joint3']" in err
    with pytest.raises(MapMismatchError) as e:
        CorticalMap.load(ws / "maps/planar2.npz", robot=Robot.from_file(ws / "robots/planar3.yaml"))
    assert set(e.value.differences) >= {"urdf_sha256", "joints"}



def test_a_task_without_a_map_is_an_error_never_another_map(ws, capsys):
    """A task without map: (hand sensed or map) is one line naming the task file and the map
    key, also when --hand overrides a hand: exact task; a map handed to plan_task must be of
    the task's robot (the issue's UR5e planned on another robot's map, silently)."""
    from cortical.assemble import plan_task
    from cortical.errors import SpecError

    body = (ws / "tasks/planar2_reach.yaml").read_text()
    lines = [line for line in body.splitlines() if not line.startswith("map:")]
    p = task_file(ws, "nomap.yaml", "\n".join(lines) + "\n")
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    robot_file = ws / "robots/planar2.yaml"
    assert err == (f"cortical plan: error: {p}: map: the task names no map, and hand: sensed "
                   f"plans on a map of its robot; add 'map: FILE.npz' (made by 'cortical train "
                   f"{robot_file} -o FILE.npz', or by 'cortical plan --train' once named), or use "
                   "hand: exact")
    exact = task_file(ws, "nomap_exact.yaml", "\n".join(lines) + "\nhand: exact\n")
    (err,), _ = run(capsys, ["plan", exact, "-o", ws / "o.npz", "--hand", "map"])
    assert err.startswith(f"cortical plan: error: {exact}: map: the task names no map, and "
                          "hand: map plans on a map of its robot;")
    run(capsys, ["plan", exact, "-o", ws / "nomap_exact.npz"], status=0, lines=0)
    assert main(["train", str(ws / "robots/planar3.yaml"), "-o", str(ws / "maps/p3.npz"),
                 *TINY]) == 0
    other = CorticalMap.load(ws / "maps/p3.npz")
    with pytest.raises(MapMismatchError):
        plan_task(load_task(exact), cmap=other, hand="sensed")
    with pytest.raises(SpecError, match="the task names no map"):
        plan_task(load_task(exact), hand="sensed")


def _npz(**arrays) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _damaged(good: Path):
    """name -> (bytes of a damaged copy of ``good``, expected message fragment)."""
    raw = good.read_bytes()
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    flipped = bytearray(raw)
    flipped[300:340] = bytes(40)
    return {
        "truncated": (raw[: len(raw) // 2], "damaged map file"),
        "truncated_tail": (raw[:-7], "damaged map file"),
        "empty": (b"", "damaged map file"),
        "corrupted": (bytes(flipped), "damaged map file"),
        "missing_arrays": (_npz(**{k: v for k, v in arrays.items() if k != "sensory"}),
                           "map file lacks arrays ['sensory']"),
        "wrong_shape": (_npz(**{**arrays, "sensory": arrays["sensory"][:5]}),
                        "array 'sensory' must be (30, S), got shape (5, 3)"),
        "wrong_ndim": (_npz(**{**arrays, "motor": arrays["motor"][:, 0]}),
                       "array 'motor' must be (M, N), got shape (30,)"),
        "variance_not_scalar": (_npz(**{**arrays, "variance": np.ones(2)}),
                                "array 'variance' must be a scalar"),
        "nan": (_npz(**{**arrays, "motor": arrays["motor"] * np.nan}),
                "array 'motor' holds NaN or infinite values"),
        "meta_not_json": (_npz(**{**arrays, "meta": np.array("{")}),
                          "array 'meta' is not valid JSON"),
        "zip_version": (_zip_version(raw), "damaged map file"),
        "text": (b"robot: ../robots/planar2.yaml\n", "not a map file (expected an .npz"),
        "lateral_out_of_range": (_npz(**{**arrays, "lateral": np.array([[0, 1], [2, 30]])}),
                                 "array 'lateral' must be (E, 2) integer pairs i < j of "
                                 "elements 0..29"),
        "motor_columns": (_npz(**{**arrays, "motor": arrays["motor"][:, :1]}),
                          "array 'motor' has 1 columns but meta lists 2 joints"),
    }


def _zip_version(raw: bytes) -> bytes:
    """The zip with an impossible 'version needed to extract' in its central directory
    (zipfile raises NotImplementedError for it)."""
    data = bytearray(raw)
    at = data.index(b"PK\x01\x02")
    data[at + 6: at + 8] = (0xFF).to_bytes(2, "little")
    return bytes(data)


@pytest.mark.parametrize("case", [
    "truncated", "truncated_tail", "empty", "corrupted", "missing_arrays", "wrong_shape",
    "wrong_ndim", "variance_not_scalar", "nan", "meta_not_json", "zip_version", "text",
    "lateral_out_of_range", "motor_columns",
])
def test_damaged_map(ws, capsys, case):
    data, needle = _damaged(ws / "maps/planar2.npz")[case]
    bad = ws / "maps" / f"damaged_{case}.npz"
    bad.write_bytes(data)
    p = task_file(ws, f"damaged_{case}.yaml", REACH.replace("planar2.npz", bad.name))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert f"cortical plan: error: {bad}: " in err and needle in err
    with pytest.raises(MapError):
        CorticalMap.load(bad)


def test_missing_map_says_how_to_make_it(ws, capsys):
    p = task_file(ws, "nomap.yaml", REACH.replace("planar2.npz", "absent.npz"))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert "map file not found; make it with 'cortical train" in err and "--train" in err


# ---------------------------------------------------------------------------- planning
def test_start_outside_joint_limits(ws, capsys):
    p = task_file(ws, "outside.yaml", with_line(REACH, "start", "start: [4.0, 0.5]"))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert f"{p}: start: " in err and "outside the joint limits" in err and "joint1" in err
    with pytest.raises(SpecError) as e:
        from cortical.assemble import plan_task

        plan_task(load_task(p))
    assert e.value.key == "start"


def test_check_limits_carries_joint_value_and_bounds(planar2):
    with pytest.raises(LimitError) as e:
        planar2.check_limits([0.0, 4.0], key="start", file="t.yaml")
    err = e.value
    assert (err.joint, err.value, err.lower, err.upper) == ("joint2", 4.0, -3.14159, 3.14159)
    assert str(err) == ("t.yaml: start: posture is outside the joint limits: joint2 = 4, "
                        "limits [-3.14159, 3.14159]")
    assert np.array_equal(planar2.check_limits([0.0, 1.0]), [0.0, 1.0])


def test_task_not_achieved_exits_1(ws, capsys):
    _, out = run(capsys, ["plan", ws / "tasks/planar2_out_of_reach.yaml", "-o", ws / "far.npz"],
                 status=1, lines=None)
    assert "NOT reached" in out


# ---------------------------------------------------------------------------- outputs
def test_output_folder_does_not_exist(ws, capsys):
    (err,), _ = run(capsys, ["plan", ws / "tasks/planar2_reach.yaml", "-o",
                             ws / "nope" / "t.csv"])
    assert f"{ws / 'nope' / 't.csv'}: output folder '{ws / 'nope'}' does not exist" in err
    (err,), _ = run(capsys, ["train", ws / "robots/planar2.yaml", "-o", ws / "nope/m.npz"])
    assert "does not exist" in err


def test_output_folder_not_writable(ws, capsys, monkeypatch, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p) == locked
                        else real(p, mode, **kw))
    (err,), _ = run(capsys, ["train", ws / "robots/planar2.yaml", "-o", locked / "m.npz", *TINY])
    assert f"output folder '{locked}' is not writable" in err


def test_output_folder_refuses_files(ws, capsys):
    """Writing where the OS refuses (here /proc, even for root) is one line, exit 2."""
    from cortical.files import atomic_output

    target = Path("/proc/cortical-test.npz")
    with pytest.raises(OutputError) as e, atomic_output(target) as f:
        f.write(b"x")
    assert "cannot write in folder '/proc'" in str(e.value)


def test_output_is_a_folder(ws, capsys):
    (err,), _ = run(capsys, ["plan", ws / "tasks/planar2_reach.yaml", "-o", ws / "maps"])
    assert "output path is a folder" in err


def test_trajectory_file_damaged(ws, capsys):
    from cortical.trajectory import Trajectory

    rng = np.random.default_rng(0)
    good = Trajectory(np.linspace(0, 1, 4), rng.normal(size=(4, 2)), ("joint1", "joint2"))
    raw = bytearray(good.save(ws / "good.npz").read_bytes())
    raw[200:204] = b"\xff\xff\xff\xff"  # inside the first array: a CRC mismatch on reading
    bad = ws / "damaged.npz"
    bad.write_bytes(bytes(raw))
    (err,), _ = run(capsys, ["export", bad, ws / "t.csv"])
    assert f"{bad}: " in err and "Bad CRC-32" in err


def test_trajectory_format_unknown(ws, capsys):
    src = ws / "t.npz"
    assert main(["plan", str(ws / "tasks/planar2_reach.yaml"), "-o", str(src)]) in (0, 1)
    (err,), _ = run(capsys, ["export", src, ws / "t.xlsx"])
    assert "unknown trajectory format '.xlsx'" in err
    (err,), _ = run(capsys, ["export", ws / "absent.csv", ws / "t.json"])
    assert "trajectory file not found" in err
    bad = ws / "bad.csv"
    bad.write_text("t,joint1\n0.0,abc\n")
    (err,), _ = run(capsys, ["export", bad, ws / "t.json"])
    assert "CSV holds a non-number" in err
    with pytest.raises(TrajectoryError):
        from cortical.trajectory import Trajectory

        Trajectory.load(bad)


# ---------------------------------------------------------------------------- command line
def test_bad_option_is_one_line(ws, capsys):
    (err,), _ = run(capsys, ["train", ws / "robots/planar2.yaml", "--elements", "many"])
    assert err == "cortical train: error: argument --elements: invalid int value: 'many' " \
        "(see 'cortical train --help')"
    (err,), _ = run(capsys, ["train", ws / "robots/planar2.yaml", "-o", ws / "m.npz",
                             "--elements", "0"])
    assert "--elements: expected a number greater than or equal to 2; got 0" in err
    (err,), _ = run(capsys, ["train", ws / "robots/planar2.yaml", "-o", ws / "m.npz",
                             "--holdout", "0"])
    assert "--holdout: expected a number of postures >= 1" in err
    (err,), _ = run(capsys, ["frobnicate"])
    assert "invalid choice: 'frobnicate'" in err


def test_internal_error_is_one_line_exit_3(capsys, monkeypatch):
    import cortical.cli.export as export

    def boom(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(export, "run", boom)  # add_parser binds run when main() builds it
    (err,), _ = run(capsys, ["export", "a.csv", "b.csv"], status=3)
    assert err.startswith("cortical export: internal error: ZeroDivisionError: division by zero")
    assert "--debug" in err


def test_debug_shows_the_exception(ws):
    with pytest.raises(SpecError):
        main(["--debug", "plan", str(ws / "tasks/absent.yaml")])
    with pytest.raises(SpecError):
        main(["plan", str(ws / "tasks/absent.yaml"), "--debug"])


@pytest.mark.parametrize("verb", ["check", "replay"])
def test_other_verbs_one_line(ws, capsys, verb):
    """The verbs of the other issues follow the same rules."""
    args = {"check": ["check", ws / "tasks/planar2_reach.yaml", ws / "absent.csv"],
            "replay": ["replay", ws / "absent.npz", "--html", ws / "r.html"]}[verb]
    (err,), _ = run(capsys, args)
    assert f"cortical {verb}: error: " in err and "not found" in err


def test_demo_bad_output_folder_one_line(ws, capsys):
    blocker = ws / "a_file"
    blocker.write_text("not a folder")
    (err,), _ = run(capsys, ["demo", "--out", blocker / "demo"])
    assert err.startswith("cortical demo: error: ") and str(blocker) in err


def test_every_error_is_one_line():
    """Messages with line breaks (parser diagnostics) are folded into one line."""
    err = RobotError("URDF does not parse:\n  bad thing\n  at line 3", file="a.urdf")
    assert str(err) == "a.urdf: URDF does not parse: bad thing at line 3"
    assert isinstance(err, CorticalError)


def test_map_json_meta_round_trip(ws):
    cmap = CorticalMap.load(ws / "maps/planar2.npz")
    assert json.loads(json.dumps(cmap.meta))["seed"] == 0


@pytest.mark.parametrize("case", ["npy_not_npz", "fingerprint_not_mapping",
                                  "joint_names_not_list", "range_wrong_length",
                                  "range_not_mapping", "neighbours_negative",
                                  pytest.param("complex_arrays", marks=pytest.mark.filterwarnings(
                                      "ignore::numpy.exceptions.ComplexWarning"))])
def test_damaged_map_metadata(ws, case):
    """Damaged metadata or a file that is not an .npz: a MapError when loading, not a crash
    when loading or later when planning."""
    good = ws / "maps/planar2.npz"
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    bad_meta = {
        "fingerprint_not_mapping": {**meta, "fingerprint": "x"},
        "joint_names_not_list": {**meta, "joint_names": 3},
        "range_wrong_length": {**meta, "range": {"lower": [0.0], "upper": [1.0, 2.0, 3.0]}},
        "range_not_mapping": {**meta, "range": "x"},
        "neighbours_negative": {**meta, "neighbours": -3},
    }
    bad = ws / "maps" / f"meta_{case}.npz"
    if case == "npy_not_npz":
        buf = io.BytesIO()
        np.save(buf, arrays["motor"])
        bad.write_bytes(buf.getvalue())
    elif case == "complex_arrays":
        bad.write_bytes(_npz(**{**arrays, "motor": arrays["motor"] + 1j}))
    else:
        bad.write_bytes(_npz(**{**arrays, "meta": np.array(json.dumps(bad_meta[case]))}))
    with pytest.raises(MapError):
        CorticalMap.load(bad, robot=Robot.from_file(ws / "robots/planar2.yaml"))


def test_obstacle_type_not_a_name(ws, capsys):
    p = task_file(ws, "obstype.yaml", REACH + "obstacles:\n  - {type: [box], size: [1, 1, 1]}\n")
    (err,), _ = run(capsys, ["plan", p])
    assert "obstacles[0].type: unknown obstacle type" in err


def test_unreadable_mesh_obstacle_names_task_and_key(ws, capsys):
    """A mesh obstacle that exists but does not read (no triangles, an unknown format):
    the task file and obstacles[i].file, when the task is read."""
    (ws / "empty.stl").write_text("solid nothing\nendsolid nothing\n")
    (ws / "mesh.json").write_text("{}")
    for name, needle in (("empty.stl", "has no triangles"), ("mesh.json", "cannot read mesh")):
        obstacles = ("obstacles:\n  - {type: box, size: [0.1, 0.1, 0.1], position: [1, 1, 0]}\n"
                     f"  - {{type: mesh, file: ../{name}}}\n")
        p = task_file(ws, f"obsmesh_{name}.yaml", REACH + obstacles)
        (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
        assert f"{p}: obstacles[1].file: " in err and needle in err


@pytest.mark.parametrize("module", ["errors", "files", "spec", "robot", "cli.main"])
def test_public_names_exist(module):
    """``__all__`` of the modules of this issue names only what exists."""
    import importlib

    mod = importlib.import_module(f"cortical.{module}")
    for name in getattr(mod, "__all__", []):
        assert hasattr(mod, name), f"cortical.{module}.{name}"


def test_posture_errors_name_the_task_file(ws, capsys):
    p = task_file(ws, "posture2.yaml", REACH.replace("start: home", "start: hme"))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert err.startswith(f"cortical plan: error: {p}: start: unknown posture 'hme'")
    p = task_file(ws, "outside2.yaml", with_line(REACH, "start", "start: [4.0, 0.5]"))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert err == (f"cortical plan: error: {p}: start: start posture is outside the joint "
                   "limits: joint1 = 4, limits [-3.14159, 3.14159]")


def test_options_that_would_be_ignored_or_misread(ws, capsys):
    """Options that do nothing or contradict each other are errors naming the option, before
    any work: a map name without .npz, --half-width without --region, --format against -o's
    suffix, --plots naming a file; bench's --elements as train's."""
    robot, task = ws / "robots/planar2.yaml", ws / "tasks/planar2_reach.yaml"
    (err,), _ = run(capsys, ["train", robot, "-o", ws / "m1.txt"])
    assert "-o: expected a map file name ending in .npz" in err
    assert not (ws / "m1.txt").exists()
    (err,), _ = run(capsys, ["train", task, "--half-width", "0.5", "-o", ws / "hw.npz"])
    assert "--half-width: applies to the region of --region only" in err
    (err,), _ = run(capsys, ["plan", task, "-o", ws / "o.csv", "--format", "json"])
    assert "--format: conflicts with -o" in err and not (ws / "o.csv").exists()
    (ws / "afile").write_text("x")
    (err,), _ = run(capsys, ["plan", task, "-o", ws / "o.csv", "--plots", ws / "afile"])
    assert "--plots folder" in err and "is not a folder" in err
    (err,), _ = run(capsys, ["bench", "--map", ws / "none.npz", "--elements", "0", "--count",
                             "1", "--quiet"])
    assert "--elements: expected a number greater than or equal to 2; got 0" in err
    assert not (ws / "none.npz").exists()


def test_every_bad_task_of_a_folder_is_reported(ws, capsys):
    """A folder of tasks with two bad files: one line each, nothing planned."""
    folder = ws / "mixed"
    folder.mkdir()
    good = (ws / "tasks/planar2_reach.yaml").read_text()
    (folder / "a.yaml").write_text(good)
    (folder / "b.yaml").write_text(good.replace("target:", "targte:"))
    (folder / "c.yaml").write_text(good + "dt: -1\n")
    err, _ = run(capsys, ["plan", folder, "-o", ws / "mixout"], lines=None)
    assert len(err) == 2, err
    assert "b.yaml" in err[0] and "c.yaml" in err[1]
    assert not (ws / "mixout" / "a.npz").exists()


def test_folders_and_oversized_plans_are_named(ws, capsys, tmp_path):
    """A folder where a map or a URDF is expected, and a plan too large to hold (dt, rate):
    errors naming the key, before any work."""
    p = task_file(ws, "map_folder.yaml", REACH.replace("planar2.npz", ""))
    (err,), _ = run(capsys, ["plan", p, "-o", ws / "o.npz"])
    assert "map: " in err and "is a folder, expected a map file (.npz)" in err
    robot = tmp_path / "r.yaml"
    robot.write_text((ws / "robots/planar2.yaml").read_text().replace(
        "urdf: urdf/planar2.urdf", f"urdf: {tmp_path}"))
    (err,), _ = run(capsys, ["train", robot, "-o", tmp_path / "m.npz"])
    assert "urdf: " in err and "is a folder, expected a URDF file" in err
    tiny = task_file(ws, "tiny_dt.yaml", REACH.replace("dt: 0.01", "dt: 1.0e-9"))
    (err,), _ = run(capsys, ["plan", tiny, "-o", ws / "o.npz"])
    assert "dt: the plan would take up to 3e+09 descent steps" in err  # (2 s + 1 s) / 1e-9
    fast = task_file(ws, "fast_rate.yaml", REACH + "rate: 1.0e9\n")
    (err,), _ = run(capsys, ["plan", fast, "-o", ws / "o.npz"])
    assert "rate: the trajectory would hold up to" in err
    assert not (ws / "o.npz").exists()


def test_unreadable_collision_mesh_names_link_and_file(tmp_path):
    """A collision mesh that exists but holds no triangles: the error names the link and the
    mesh file (Pinocchio's own message is a source location)."""
    shutil.copy(FIXTURES / "one_link_mesh.yaml", tmp_path)
    shutil.copy(FIXTURES / "one_link_mesh.urdf", tmp_path)
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes/cube.stl").write_text("solid nothing\nendsolid nothing\n")
    robot = Robot.from_file(tmp_path / "one_link_mesh.yaml")
    with pytest.raises(RobotError, match=r"link 'link1': cannot read collision mesh .*cube\.stl"):
        robot.collision_geometry  # noqa: B018
