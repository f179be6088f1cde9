"""Fuzzing the recording reader and writer: bad input gives RecordingError or the documented
handling (a truncated last line dropped), never another exception."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_recording_strategies import (
    ACTION_LINE,
    CONTROLLER_LINE,
    HEAD_LINE,
    HEADER_LINE,
    as_json,
    event_sequences,
    hostile_values,
)

from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from squidgets3d.recording._codec import (
    ACTION_FIELDS,
    CONTROLLER_FIELDS,
    CONTROLLER_OPTIONAL,
    HEAD_FIELDS,
)
from vr import Recording, RecordingHeader, iter_recording, read_recording, write_recording
from vr.errors import RecordingError

FUZZ = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
HEADER = RecordingHeader(scene="axe_chopper", start_time="2026-12-12T15:58:28Z")


def _check_order(events: tuple) -> None:
    last = -math.inf
    per_stream: dict[str, float] = {}
    for e in events:
        assert e.time >= last
        last = e.time
        key = e.hand if isinstance(e, ControllerSample) else type(e).__name__
        if not isinstance(e, ActionEvent):
            assert e.time > per_stream.get(key, -math.inf)
            per_stream[key] = e.time


def assert_handled(data: bytes) -> Recording | None:
    """Read `data` as a file: RecordingError, or a recording that obeys every rule and
    survives being written and read again."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "fuzz.jsonl")
        path.write_bytes(data)
        try:
            rec = read_recording(path)
        except RecordingError as exc:
            assert str(exc).startswith(str(path)), str(exc)
            try:
                with iter_recording(path) as stream:
                    for _ in stream:
                        pass
            except RecordingError:
                pass
            else:
                raise AssertionError("the stream accepted what read_recording refused")
            return None
        with iter_recording(path) as stream:
            assert tuple(stream) == rec.events
            assert stream.truncated == rec.truncated
        _check_order(rec.events)
        again = Path(tmp, "again.jsonl")
        write_recording(again, rec)
        back = read_recording(again)
        assert back.events == rec.events and back.header == rec.header
        return rec


@FUZZ
@given(data=st.binary(max_size=400))
def test_random_bytes(data: bytes) -> None:
    assert_handled(data)


@FUZZ
@given(data=st.binary(max_size=400))
def test_random_bytes_after_a_valid_header(data: bytes) -> None:
    assert_handled(HEADER_LINE.encode() + b"\n" + data)


@FUZZ
@given(text=st.text(max_size=200))
def test_random_text_lines_after_a_valid_header(text: str) -> None:
    assert_handled(f"{HEADER_LINE}\n{text}\n".encode("utf-8", "surrogatepass"))


_BASES = [CONTROLLER_LINE, HEAD_LINE, ACTION_LINE]
# Every field name the format knows (the codec's own lists), plus random text.
_KEYS = st.sampled_from(
    sorted({*CONTROLLER_FIELDS, *CONTROLLER_OPTIONAL, *HEAD_FIELDS, *ACTION_FIELDS})
) | st.text(max_size=8)


@st.composite
def mutated_lines(draw: st.DrawFn) -> str:
    obj: dict[str, Any] = json.loads(draw(st.sampled_from(_BASES)))
    for _ in range(draw(st.integers(1, 3))):
        key = draw(_KEYS)
        if key in obj and draw(st.booleans()):
            del obj[key]
        else:
            obj[key] = draw(hostile_values)
    return as_json(obj)


@FUZZ
@given(lines=st.lists(mutated_lines(), min_size=1, max_size=3), end=st.sampled_from(["\n", ""]))
def test_mutated_valid_lines(lines: list[str], end: str) -> None:
    data = "\n".join([HEADER_LINE, CONTROLLER_LINE, *lines]) + end
    rec = assert_handled(data.encode("utf-8", "surrogatepass"))
    if rec is not None:
        assert rec.events[0] == read_recording_text(HEADER_LINE, CONTROLLER_LINE)[0]


def read_recording_text(*lines: str) -> tuple:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "r.jsonl")
        path.write_text("\n".join(lines) + "\n")
        return read_recording(path).events


@st.composite
def mutated_headers(draw: st.DrawFn) -> str:
    obj: dict[str, Any] = json.loads(HEADER_LINE)
    key = draw(st.sampled_from(sorted(obj)) | st.just("meta") | st.text(max_size=6))
    if key in obj and draw(st.booleans()):
        del obj[key]
    else:
        obj[key] = draw(hostile_values)
    return as_json(obj)


@FUZZ
@given(header=mutated_headers())
def test_mutated_headers(header: str) -> None:
    assert_handled(f"{header}\n{ACTION_LINE}\n".encode("utf-8", "surrogatepass"))


def _file_bytes(events: list) -> bytes:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "r.jsonl")
        write_recording(path, Recording(HEADER, tuple(events)))
        return path.read_bytes()


@FUZZ
@given(
    events=event_sequences(max_size=8),
    edits=st.lists(
        st.tuples(
            st.sampled_from(["delete", "insert", "replace", "cut"]),
            st.integers(0, 10**6),
            st.integers(0, 255),
        ),
        min_size=1,
        max_size=4,
    ),
)
def test_byte_mutations_of_a_valid_file(events: list, edits: list) -> None:
    data = bytearray(_file_bytes(events))
    for op, where, byte in edits:
        i = where % (len(data) + 1)
        if op == "delete":
            del data[i : i + 1]
        elif op == "insert":
            data[i:i] = bytes([byte])
        elif op == "replace" and i < len(data):
            data[i] = byte
        elif op == "cut":
            del data[i:]
    assert_handled(bytes(data))


@FUZZ
@given(events=event_sequences(max_size=8), cut=st.integers(0, 10**6))
def test_any_cut_of_a_valid_file_reads_to_its_last_complete_line(events: list, cut: int) -> None:
    data = _file_bytes(events)
    header_end = data.index(b"\n") + 1
    cut = header_end + cut % (len(data) - header_end + 1)
    rec = assert_handled(data[:cut])
    assert rec is not None
    complete = data[:cut].count(b"\n") - 1
    assert rec.events == tuple(events[: len(rec.events)])
    assert len(rec.events) in (complete, complete + 1)  # +1: cut just before a newline
    assert rec.truncated == (len(rec.events) == complete and not data[:cut].endswith(b"\n"))


@FUZZ
@given(
    events=event_sequences(max_size=10).filter(lambda e: len(e) >= 2),
    which=st.integers(0, 100),
    time=st.floats(allow_nan=True) | st.integers(-(10**30), 10**30),
)
def test_timestamps_changed_at_random(events: list, which: int, time: Any) -> None:
    lines = (
        _file_bytes(events).decode().split("\n")[:-1]
    )  # not splitlines: U+2028 may sit in a string
    i = 1 + which % len(events)
    obj = json.loads(lines[i])
    obj["t"] = time
    lines[i] = as_json(obj)
    rec = assert_handled(("\n".join(lines) + "\n").encode())
    if rec is None:
        return
    assert rec.events[i - 1].time == float(time)


@FUZZ
@given(events=event_sequences(max_size=10).filter(lambda e: len(e) >= 2), swap=st.integers(0, 100))
def test_swapped_lines(events: list, swap: int) -> None:
    lines = (
        _file_bytes(events).decode().split("\n")[:-1]
    )  # not splitlines: U+2028 may sit in a string
    i = 1 + swap % (len(lines) - 2)
    lines[i], lines[i + 1] = lines[i + 1], lines[i]
    assert_handled(("\n".join(lines) + "\n").encode())


# What squidgets3d.events accepts but format v1 cannot hold is refused by the writer, clearly.
wild_floats = st.floats(allow_nan=False, allow_infinity=False)


@FUZZ
@given(
    time=wild_floats,
    position=st.lists(wild_floats, min_size=3, max_size=3),
    stick=st.tuples(wild_floats, wild_floats),
    hand=st.sampled_from(["left", "right"]),
)
def test_writer_records_faithfully_or_refuses_clearly(
    time: float, position: list[float], stick: tuple[float, float], hand: str
) -> None:
    try:
        event = ControllerSample(time=time, hand=hand, pose=Pose(position), thumbstick=stick)  # type: ignore[arg-type]
    except InputError:
        return
    events = (event, HeadSample(time=time, pose=Pose(position)))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "w.jsonl")
        try:
            write_recording(path, Recording(HEADER, events))
        except RecordingError as exc:
            assert "cannot record: field " in str(exc)
            assert not (
                0 <= time <= 1e6
                and np.all(np.abs(position) <= 1e3)
                and max(abs(s) for s in stick) <= 1
            )
            return
        assert read_recording(path).events == events
