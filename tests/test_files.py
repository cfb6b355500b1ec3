"""atomic_output: outputs get ordinary permissions, replacing keeps the old file's mode."""

from __future__ import annotations

import os
import stat

from cortical.files import atomic_output


def test_new_file_gets_umask_mode(tmp_path):
    p = tmp_path / "new.txt"
    old = os.umask(0o022)
    try:
        with atomic_output(p, "w") as f:
            f.write("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o644
    assert p.read_text() == "x"


def test_replacing_keeps_mode(tmp_path):
    p = tmp_path / "old.txt"
    p.write_text("old")
    os.chmod(p, 0o640)
    with atomic_output(p, "w") as f:
        f.write("new")
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o640
    assert p.read_text() == "new"
