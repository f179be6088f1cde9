"""Validating, streaming reading of format v1 recordings."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from typing import Any, BinaryIO

from squidgets3d.errors import RecordingError, RecordingVersionError
from squidgets3d.events import InputEvent
from squidgets3d.recording import _fields as F
from squidgets3d.recording._codec import Truncated, build_event, check_fields, parse_line
from squidgets3d.recording._model import OrderCheck, Recording, RecordingHeader, header_from_json

logger = logging.getLogger(__name__)


class RecordingStream(Iterator[InputEvent]):
    """Reads a recording one event at a time; the header is read and checked on creation.

    Iterating yields the events in file order, each built through the `squidgets3d.events`
    constructors after every field was checked. The first bad line raises `RecordingError`
    naming the file, the line (1-based; the header is line 1), the field, what was received
    and what is valid. A last line without a newline that is not valid JSON is what a crash
    mid-write leaves (a torn write): it is dropped with a logged warning, `truncated` becomes
    True and `dropped_bytes` says how many bytes it had. A complete line (one that ends with
    a newline) that is not valid JSON is an error naming the line, even the last one.
    The file is closed when iteration ends or fails; `close` (or `with`) closes it early.

    Raises:
        RecordingError: the file cannot be opened, or its header is missing or invalid.
        RecordingVersionError: the header's version is newer than this reader (a
            `RecordingError` too).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.truncated = False
        self.dropped_bytes = 0
        self._line = 0
        self._order = OrderCheck()
        try:
            self._file: BinaryIO = open(self.path, "rb")
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot open: {exc.strerror or exc}") from exc
        try:
            self.header: RecordingHeader = self._read_header()
        except BaseException:
            self._file.close()
            raise

    def __next__(self) -> InputEvent:
        if self._file.closed:
            raise StopIteration
        try:
            event = self._read_event()
        except BaseException:
            self._file.close()
            raise
        if event is None:
            self._file.close()
            raise StopIteration
        return event

    def close(self) -> None:
        """Close the file; iteration then ends."""
        self._file.close()

    def __enter__(self) -> RecordingStream:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _error(self, field: str | None, message: str) -> RecordingError:
        where = f"{self.path}:{self._line}:"
        return RecordingError(
            f"{where} field {field!r}: {message}" if field else f"{where} {message}"
        )

    def _next_object(self) -> dict[str, Any] | None:
        """The next line's JSON object; None at the end (or after a dropped truncated line)."""
        try:
            raw = self._file.readline()
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot read: {exc.strerror or exc}") from exc
        if not raw:
            return None
        self._line += 1
        complete = raw.endswith(b"\n")
        try:
            return parse_line(raw[:-1] if complete else raw)
        except Truncated as exc:
            if complete:
                raise self._error(
                    None,
                    f"{exc}; the line is complete (it ends with a newline), so this is damage, "
                    "not a crash mid-write (only a last line without a newline is dropped)",
                ) from None
            if self._line == 1:
                raise self._error(
                    None, f"truncated header line ({exc}); no usable header"
                ) from None
            logger.warning(
                "%s:%d: dropped a truncated last line (%d bytes without a newline, %s); "
                "the recording ends at line %d",
                self.path,
                self._line,
                len(raw),
                exc,
                self._line - 1,
            )
            self.truncated = True
            self.dropped_bytes = len(raw)
            return None
        except F.FieldError as exc:
            raise self._error(exc.field, exc.message) from None

    def _read_header(self) -> RecordingHeader:
        obj = self._next_object()
        if obj is None:
            raise RecordingError(f"{self.path}: empty file; expected a header line")
        try:
            return header_from_json(obj)
        except F.FieldError as exc:
            error = self._error(exc.field, exc.message)
            if exc.field == "version" and "newer" in exc.message:
                raise RecordingVersionError(str(error)) from None
            raise error from None
        except RecordingError as exc:
            raise self._error(None, str(exc)) from None

    def _read_event(self) -> InputEvent | None:
        obj = self._next_object()
        if obj is None:
            return None
        try:
            kind, fields = check_fields(obj)
            self._order.check(fields["t"], _stream(kind, fields), f"line {self._line}")
            return build_event(kind, fields)
        except F.FieldError as exc:
            raise self._error(exc.field, exc.message) from None


def _stream(kind: str, fields: dict[str, Any]) -> str:
    return f"controller/{fields['hand']}" if kind == "controller" else kind


def iter_recording(path: str | os.PathLike[str]) -> RecordingStream:
    """Open a recording for streaming: `.header` at once, then iterate over its events.

    See `RecordingStream` for the checks and the handling of a truncated last line.
    """
    return RecordingStream(path)


def read_recording(path: str | os.PathLike[str]) -> Recording:
    """Read and validate a whole recording (header and every event).

    Raises:
        RecordingError: naming the file, line and field of the first problem.
    """
    with RecordingStream(path) as stream:
        events = tuple(stream)
        return Recording(
            header=stream.header,
            events=events,
            truncated=stream.truncated,
            dropped_bytes=stream.dropped_bytes,
        )
