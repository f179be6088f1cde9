"""Streaming, crash-safe writing of format v1 recordings."""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from squidgets3d.errors import RecordingError
from squidgets3d.events import InputEvent
from squidgets3d.recording import _fields as F
from squidgets3d.recording._codec import check_fields, dump_line, encode_event
from squidgets3d.recording._model import OrderCheck, Recording, RecordingHeader, stream_of

logger = logging.getLogger(__name__)

DEFAULT_FSYNC_INTERVAL = 0.2
"""Longest time [s] between `os.fsync` calls while events keep coming."""


class RecordingWriter:
    """Writes a recording line by line, so that a crash loses at most the last partial line.

    The header is written when the writer is created. Every event line is checked with the
    reader's own rules (so whatever is written can be read back), written in one piece and
    flushed to the operating system at once: a killed process loses nothing written before.
    `os.fsync` runs at most every `fsync_interval` seconds while writing (and on close), which
    bounds what a power loss can take. Use it as a context manager::

        with RecordingWriter("take1.jsonl", RecordingHeader(scene="axe_chopper")) as rec:
            rec.write(sample)

    Args:
        path: file to create; an existing file is refused unless `overwrite` is True.
        header: the recording's header.
        overwrite: replace an existing file.
        fsync_interval: seconds between fsyncs while writing (0 syncs every line).

    Raises:
        RecordingError: the file exists (and `overwrite` is False) or cannot be created.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        header: RecordingHeader,
        *,
        overwrite: bool = False,
        fsync_interval: float = DEFAULT_FSYNC_INTERVAL,
    ) -> None:
        if not isinstance(header, RecordingHeader):
            raise RecordingError(f"header: expected a RecordingHeader, got {type(header).__name__}")
        if not F.is_number(fsync_interval) or not fsync_interval >= 0:
            raise RecordingError(f"fsync_interval: expected seconds >= 0, got {fsync_interval!r}")
        self.path = Path(path)
        self.header = header
        self._fsync_interval = float(fsync_interval)
        self._order = OrderCheck()
        self._lines = 0
        try:
            self._file: BinaryIO = open(self.path, "wb" if overwrite else "xb")
        except FileExistsError:
            raise RecordingError(
                f"{self.path}: already exists; pass overwrite=True to replace it"
            ) from None
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot create: {exc.strerror or exc}") from exc
        self._write(dump_line(header.to_json()))
        self._sync()

    @property
    def closed(self) -> bool:
        """True once `close` has run."""
        return self._file.closed

    @property
    def events_written(self) -> int:
        """Number of event lines written so far (the header not counted)."""
        return self._lines - 1

    def write(self, event: InputEvent) -> None:
        """Append one event: checked, written as one line, flushed, fsynced now and then.

        Raises:
            RecordingError: the writer is closed, or the event breaks a rule of the format
                (names the line it would have been, the field and what is valid); nothing
                is written then.
        """
        if self._file.closed:
            raise RecordingError(f"{self.path}: the writer is closed")
        where = f"{self.path}:{self._lines + 1}"
        try:
            obj = encode_event(event)
            check_fields(obj)
            self._order.check(obj["t"], stream_of(event), f"line {self._lines + 1}")
        except F.FieldError as exc:
            field = f" field {exc.field!r}:" if exc.field else ""
            raise RecordingError(f"{where}: cannot record:{field} {exc.message}") from None
        self._write(dump_line(obj))
        if time.monotonic() - self._last_sync >= self._fsync_interval:
            self._sync()

    def write_all(self, events: Iterable[InputEvent]) -> None:
        """`write` each of `events` in order."""
        for event in events:
            self.write(event)

    def close(self) -> None:
        """Flush, fsync and close the file (idempotent)."""
        if self._file.closed:
            return
        try:
            self._sync()
        finally:
            self._file.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        # The file is kept on error: what was recorded before it is still a valid recording.
        self.close()

    def _write(self, line: bytes) -> None:
        try:
            self._file.write(line)
            self._file.flush()
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot write: {exc.strerror or exc}") from exc
        self._lines += 1

    def _sync(self) -> None:
        try:
            self._file.flush()
            os.fsync(self._file.fileno())
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot sync: {exc.strerror or exc}") from exc
        self._last_sync = time.monotonic()


def write_recording(
    path: str | os.PathLike[str], recording: Recording, *, overwrite: bool = False
) -> None:
    """Write a whole `recording` to `path` (a `RecordingWriter` over its events)."""
    with RecordingWriter(path, recording.header, overwrite=overwrite) as writer:
        writer.write_all(recording.events)
