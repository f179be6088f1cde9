"""Atomic file replacement: after a crash at any moment the file is the old one or the new one.

Every file the project writes goes through here (session files, `report.json`,
`timings.json`, keyframe and scene XML, `vr --summary`, `curves --json`, PNGs); recordings
alone are appended line by line instead (each complete line survives a crash).

The new bytes go to a temporary file in the same directory (same file system, so the rename
is atomic), are flushed and `os.fsync`ed, then `os.replace` swaps it in, and the directory
is fsynced so the rename itself survives a power loss. A temporary file left by a process
killed mid-write is named `.<name>.<pid>.<random>.tmp` and is never read.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path


def temp_name(path: Path) -> Path:
    """A fresh temporary file name beside `path`."""
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Replace (or create) `path` with `data` atomically and durably.

    The file gets the usual permissions of a new file (0o666 less the umask). On any error
    the temporary file is removed and `path` is untouched. Raises `OSError`.
    """
    target = Path(path)
    tmp = temp_name(target)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_directory(target.parent)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Replace (or create) `path` with `text` encoded as UTF-8, atomically (see
    `atomic_write_bytes`). Raises `OSError`, or `UnicodeEncodeError` for a lone surrogate
    (before anything is written)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _fsync_directory(directory: Path) -> None:
    flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0)
    try:
        dfd = os.open(directory if str(directory) else ".", flags)
    except OSError:  # e.g. Windows cannot open directories; the rename is done regardless
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)
