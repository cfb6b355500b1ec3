"""Nothing lost: atomic writes survive SIGKILL mid-write; Ctrl-C stops cleanly.

``cortical train`` runs in a subprocess. The kill is made deterministic with the test hook of
:mod:`cortical.files` (``CORTICAL_TEST_PAUSE_BEFORE_RENAME``): the new map is complete in its
temporary file and the process sleeps before the rename, announcing it on stderr; the test
kills it there.
"""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cortical.files import PAUSE_ENV, atomic_output
from cortical.map import CorticalMap

ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / "robots" / "planar2.yaml"
SMALL = ["--elements", "40", "--postures", "400", "--epochs", "1", "--holdout", "20", "--quiet"]


def cortical(*args, env=None):
    """Start ``python -m cortical.cli ARGS`` with unbuffered pipes."""
    full_env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    full_env.pop(PAUSE_ENV, None)
    full_env.update(env or {})
    return subprocess.Popen([sys.executable, "-m", "cortical.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=full_env, cwd=ROOT, preexec_fn=_default_sigint)


def _default_sigint() -> None:
    """Runners that start tests in the background ignore SIGINT, and a child inherits that;
    restore the default so that Python turns SIGINT into KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def wait_for(proc, stream: str, needle: str, timeout: float = 60.0) -> str:
    """Read ``proc``'s stdout or stderr until a line holds ``needle``; return that line."""
    pipe = getattr(proc, stream)
    sel = selectors.DefaultSelector()
    sel.register(pipe, selectors.EVENT_READ)
    end = time.monotonic() + timeout
    seen = []
    while time.monotonic() < end:
        if sel.select(timeout=0.5):
            line = pipe.readline()
            if not line:
                break
            seen.append(line)
            if needle in line:
                return line
    proc.kill()
    raise AssertionError(f"never saw {needle!r} on {stream}; got {seen!r}")


def leftovers(folder: Path, name: str) -> list[Path]:
    return sorted(folder.glob(f".{name}.*.tmp"))


@pytest.fixture()
def old_map(tmp_path, planar2):
    """A valid map file that the subprocess will try to overwrite, and its arrays."""
    from cortical.training import train

    cmap = train(planar2, planar2.map_settings.model_copy(
        update={"elements": 25, "postures": 200, "epochs": 1, "seed": 7}))
    path = tmp_path / "planar2.npz"
    cmap.save(path)
    return path, path.read_bytes()


def assert_intact(path: Path, raw: bytes) -> None:
    assert path.read_bytes() == raw
    cmap = CorticalMap.load(path)
    assert cmap.size == 25 and cmap.meta["seed"] == 7


def test_sigkill_while_writing_keeps_the_old_map(old_map):
    path, raw = old_map
    proc = cortical("train", ROBOT, "-o", path, *SMALL, env={PAUSE_ENV: "60"})
    try:
        line = wait_for(proc, "stderr", "test hook")
        assert str(path) in line
        tmp = leftovers(path.parent, path.name)
        assert len(tmp) == 1 and tmp[0].stat().st_size > 0  # the new map, complete, not renamed
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        proc.kill()
        proc.communicate()
    assert_intact(path, raw)
    # SIGKILL cannot be cleaned up after: the temporary file stays (documented), hidden...
    stale = leftovers(path.parent, path.name)
    assert stale == tmp
    # ... and it confuses nothing: the next write succeeds and leaves the stale file alone.
    done = cortical("train", ROBOT, "-o", path, *SMALL)
    out, err = done.communicate(timeout=120)
    assert done.returncode == 0, err
    new = CorticalMap.load(path)
    assert new.size == 40
    assert leftovers(path.parent, path.name) == stale


def test_ctrl_c_during_training_stops_cleanly(old_map):
    path, raw = old_map
    proc = cortical("train", ROBOT, "-o", path, "--elements", "200", "--postures", "4000",
                    "--epochs", "500", "--quiet")
    try:
        wait_for(proc, "stdout", "training a map")
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["cortical train: interrupted; no partial output was "
                                        "written"]
    assert "Traceback" not in err
    assert_intact(path, raw)
    assert leftovers(path.parent, path.name) == []


def test_ctrl_c_while_writing_removes_the_temporary_file(old_map):
    path, raw = old_map
    proc = cortical("train", ROBOT, "-o", path, *SMALL, env={PAUSE_ENV: "60"})
    try:
        wait_for(proc, "stderr", "test hook")
        assert len(leftovers(path.parent, path.name)) == 1
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130 and "interrupted" in err
    assert_intact(path, raw)
    assert leftovers(path.parent, path.name) == []


def test_sigterm_stops_like_ctrl_c(tmp_path):
    out = tmp_path / "new.npz"
    proc = cortical("train", ROBOT, "-o", out, *SMALL, env={PAUSE_ENV: "60"})
    try:
        wait_for(proc, "stderr", "test hook")
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 143 and "terminated; no partial output was written" in err
    assert not out.exists() and leftovers(tmp_path, out.name) == []


def test_atomic_output_exception_keeps_old_file(tmp_path):
    path = tmp_path / "f.txt"
    path.write_text("old")
    with pytest.raises(RuntimeError), atomic_output(path, "w") as f:
        f.write("half of the new cont")
        raise RuntimeError("disk on fire")
    assert path.read_text() == "old" and leftovers(tmp_path, "f.txt") == []
    with atomic_output(path, "w") as f:
        f.write("new")
    assert path.read_text() == "new"


def test_every_writer_goes_through_atomic_output():
    """No module of the toolkit writes a user's file directly (open(..., 'w'), savez(path),
    write_text, savefig(path)) except through cortical.files.atomic_output."""
    import re

    direct = re.compile(r"\.write_text\(|\.write_bytes\(|open\([^)]*['\"][wa]b?['\"]|"
                        r"np\.savez(_compressed)?\(\s*(path|out|file)|savefig\(\s*(path|out)")
    offenders = []
    for module in sorted((ROOT / "toolkit").glob("*.py")) + sorted((ROOT / "cli").glob("*.py")):
        for n, line in enumerate(module.read_text().splitlines(), 1):
            if direct.search(line) and "atomic" not in line:
                offenders.append(f"{module.relative_to(ROOT)}:{n}: {line.strip()}")
    assert offenders == []


def test_saved_map_equals_original(tmp_path, planar2):
    """Round trip of the file format itself: arrays bit for bit, meta equal."""
    from cortical.training import train

    cmap = train(planar2, planar2.map_settings.model_copy(
        update={"elements": 20, "postures": 100, "epochs": 1}))
    cmap.save(tmp_path / "m.npz")
    back = CorticalMap.load(tmp_path / "m.npz", robot=planar2)
    assert np.array_equal(back.motor, cmap.motor) and np.array_equal(back.sensory, cmap.sensory)
    assert back.variance == cmap.variance and back.meta == cmap.meta


def test_ctrl_c_while_plan_writes_leaves_no_trajectory(tmp_path):
    """The same for ``cortical plan``: interrupted while writing, no trajectory file at all."""
    task = tmp_path / "reach.yaml"
    task.write_text(f"robot: {ROBOT}\nhand: exact\nstart: home\n"
                    "target: {position: [0.2, 1.6, 0.0]}\nduration: 0.5\ndt: 0.01\n")
    out = tmp_path / "reach.csv"
    proc = cortical("plan", task, "-o", out, env={PAUSE_ENV: "60"})
    try:
        line = wait_for(proc, "stderr", "test hook")
        assert str(out) in line
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130 and "cortical plan: interrupted" in err
    assert not out.exists() and leftovers(tmp_path, out.name) == []


def test_reader_going_away_is_quiet(tmp_path):
    """``cortical plan ... | head -1``: stdout closes early; no traceback, status 141."""
    task = tmp_path / "reach.yaml"
    task.write_text(f"robot: {ROBOT}\nhand: exact\nstart: home\n"
                    "target: {position: [0.2, 1.6, 0.0]}\nduration: 0.5\ndt: 0.01\n")
    proc = cortical("plan", task, "-o", tmp_path / "t.csv")
    proc.stdout.close()  # before the summary is printed
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141 and err == ""
    assert (tmp_path / "t.csv").is_file()  # the result was written before the summary


def test_writing_through_a_link_keeps_the_link(tmp_path):
    (tmp_path / "v1.txt").write_text("old")
    (tmp_path / "current.txt").symlink_to("v1.txt")
    with atomic_output(tmp_path / "current.txt", "w") as f:
        f.write("new")
    assert (tmp_path / "current.txt").is_symlink() and (tmp_path / "v1.txt").read_text() == "new"


def test_special_files_are_never_replaced(tmp_path):
    from cortical.errors import OutputError

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="not a regular file"), atomic_output(fifo) as f:
        f.write(b"x")
    assert fifo.exists() and not fifo.is_file() and leftovers(tmp_path, "pipe") == []
