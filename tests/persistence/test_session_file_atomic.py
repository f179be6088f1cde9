"""Atomic saves: a crash at any moment leaves the old file or the new one, never a mix."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _session_fixtures import axe_session

import squidgets3d.atomic_write as atomic
from squidgets3d.persistence import (
    SessionFileError,
    read_session_file,
    session_bytes,
    write_session_file,
)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def test_failed_replace_keeps_the_old_file_and_leaves_no_temp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "autosave.json"
    old = axe_session(n_edits=2, n_undone=0)
    write_session_file(path, old)
    before = path.read_bytes()

    def crash(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", crash)
    with pytest.raises(SessionFileError, match=r"autosave\.json: cannot write: No space left"):
        write_session_file(path, axe_session(n_edits=5, n_undone=1))
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["autosave.json"]
    assert read_session_file(path).same_as(old)


def test_interrupt_during_write_leaves_no_temp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "s.json"

    def interrupted(fd: int) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_session_file(path, axe_session(n_edits=1, n_undone=0))
    assert list(tmp_path.iterdir()) == []


def test_new_file_and_overwrite(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    a, b = axe_session(n_edits=1, n_undone=0), axe_session(n_edits=4, n_undone=2)
    write_session_file(path, a)
    write_session_file(path, b)
    assert path.read_bytes() == session_bytes(b)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    with pytest.raises(SessionFileError, match="cannot write"):
        write_session_file(tmp_path / "missing_dir" / "s.json", a)


WRITER = """
import sys
sys.path.insert(0, {here!r})
from _session_fixtures import axe_session
from squidgets3d.persistence import write_session_file
path = sys.argv[1]
sessions = [axe_session(n_edits=2, n_undone=0), axe_session(n_edits=7, n_undone=3, n_marks=6)]
write_session_file(path, sessions[0])
print("ready", flush=True)
i = 0
while True:
    i += 1
    write_session_file(path, sessions[i % 2])
"""


@pytest.mark.slow
def test_kill_9_while_writing_in_a_loop_always_leaves_a_readable_file(tmp_path: Path) -> None:
    path = tmp_path / "autosave.json"
    expected = [
        axe_session(n_edits=2, n_undone=0),
        axe_session(n_edits=7, n_undone=3, n_marks=6),
    ]
    script = WRITER.format(here=str(HERE))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for round_ in range(6):
        child = subprocess.Popen(
            [sys.executable, "-c", script, str(path)],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert child.stdout is not None and child.stdout.readline().strip() == "ready"
            for _ in range(5 + round_):  # read while the child keeps replacing the file
                back = read_session_file(path)
                assert any(back.same_as(e) for e in expected)
            time.sleep(0.01 * round_)
        finally:
            child.send_signal(signal.SIGKILL)
            child.wait()
        assert child.returncode == -signal.SIGKILL
        back = read_session_file(path)
        assert any(back.same_as(e) for e in expected)
        # a temporary file of the killed writer may remain; it is never the session file
        for p in tmp_path.iterdir():
            assert p.name == "autosave.json" or (
                p.name.startswith(".autosave.json.") and p.name.endswith(".tmp")
            )
            if p.name != "autosave.json":
                p.unlink()
