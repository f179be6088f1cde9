"""Recording format v1: round trip, writer behaviour, every reader error path, truncation."""

from __future__ import annotations

import json
import logging
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from test_recording_strategies import (
    ACTION_LINE,
    CONTROLLER_LINE,
    FIXED_START,
    HEAD_LINE,
    HEADER_LINE,
    event_sequences,
    headers,
    write_file,
)

import vr
from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from vr import (
    Recording,
    RecordingHeader,
    RecordingStream,
    RecordingWriter,
    iter_recording,
    read_recording,
    write_recording,
)
from vr.errors import RecordingError, RecordingVersionError

HEADER = RecordingHeader(scene="axe_chopper", start_time=FIXED_START)


def sample(t: float, hand: str = "right", **kw: object) -> ControllerSample:
    return ControllerSample(time=t, hand=hand, pose=Pose([0.1, 0.2, 1.3]), **kw)  # type: ignore[arg-type]


def test_public_names_are_exported() -> None:
    for name in (
        "FORMAT_NAME",
        "FORMAT_VERSION",
        "Recording",
        "RecordingHeader",
        "RecordingStream",
        "RecordingWriter",
        "iter_recording",
        "read_recording",
        "write_recording",
    ):
        assert hasattr(vr, name), name
    assert vr.FORMAT_VERSION == 1
    assert vr.FORMAT_NAME == "squidgets3d-recording"


# ---------------------------------------------------------------- round trip


@settings(max_examples=60, deadline=None)
@given(header=headers, events=event_sequences())
def test_round_trip_is_exact(header: RecordingHeader, events: list) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        first, second = Path(tmp, "a.jsonl"), Path(tmp, "b.jsonl")
        write_recording(first, Recording(header, tuple(events)))
        back = read_recording(first)
        assert back == Recording(header, tuple(events))
        assert not back.truncated
        for a, b in zip(back.events, events, strict=True):
            if not isinstance(a, ActionEvent):
                assert a.pose.orientation.tobytes() == b.pose.orientation.tobytes()
                assert a.pose.position.tobytes() == b.pose.position.tobytes()
        # Bytes too: writing what was read gives the very same file.
        write_recording(second, back)
        assert first.read_bytes() == second.read_bytes()
        assert tuple(iter_recording(first)) == back.events


def test_round_trip_of_awkward_floats(tmp_path: Path) -> None:
    awkward = [0.1, 1 / 3, 5e-324, -0.0, 1e-300, 999.9999999999999, 2.0**-1074]
    events = [
        ControllerSample(
            time=0.1 + i * 1e-9,
            hand="left",
            pose=Pose([x, -x, 1 / 7]),
            trigger=min(abs(x), 1.0),
            thumbstick=(min(abs(x), 1.0), -min(abs(x), 1.0)),
        )
        for i, x in enumerate(awkward)
    ]
    path = tmp_path / "f.jsonl"
    write_recording(path, Recording(HEADER, tuple(events)))
    back = read_recording(path).events
    for a, b in zip(back, events, strict=True):
        assert a.pose.position.tobytes() == b.pose.position.tobytes()
        assert (a.time, a.trigger, a.thumbstick) == (b.time, b.trigger, b.thumbstick)
    assert str(back[3].pose.position[0]) == "-0.0"


def test_unit_quaternions_are_kept_bit_for_bit(tmp_path: Path) -> None:
    # q / |q| is not idempotent in floating point; Pose keeps a unit quaternion as given.
    rng = np.random.default_rng(7)
    events = []
    for i in range(2000):
        q = rng.normal(size=4)
        q = q / np.linalg.norm(q)
        pose = Pose([0, 0, 0], q)
        assert pose.orientation.tobytes() == q.tobytes()
        events.append(HeadSample(time=i, pose=pose))
    path = tmp_path / "q.jsonl"
    write_recording(path, Recording(HEADER, tuple(events)))
    assert read_recording(path).events == tuple(events)


def test_the_documented_example_reads(tmp_path: Path) -> None:
    doc = Path(__file__).parents[2] / "docs" / "recording-format.md"
    example = doc.read_text().split("## Example")[1].split("```")[1].strip()
    path = write_file(tmp_path, *example.splitlines())
    rec = read_recording(path)
    assert rec.header.profile == "/interaction_profiles/valve/index_controller"
    assert [type(e).__name__ for e in rec.events] == [
        "HeadSample",
        "ActionEvent",
        "ControllerSample",
        "ControllerSample",
        "ControllerSample",
        "ActionEvent",
    ]


def test_example_file_layout(tmp_path: Path) -> None:
    path = tmp_path / "rec.jsonl"
    header = RecordingHeader(
        scene="axe_chopper",
        profile="/interaction_profiles/valve/index_controller",
        device="Valve Index",
        start_time=FIXED_START,
        meta={"seed": 3},
    )
    with RecordingWriter(path, header) as writer:
        writer.write(sample(0.5, trigger=0.25))
        writer.write(HeadSample(time=0.5, pose=Pose([0.0, 0.0, 1.6])))
        writer.write(ActionEvent(time=0.5, action="undo"))
        assert writer.events_written == 3
    lines = path.read_text().splitlines()
    assert json.loads(lines[0])["meta"] == {"seed": 3}
    assert lines[1:] == [CONTROLLER_LINE, HEAD_LINE, ACTION_LINE]


# ---------------------------------------------------------------- writer


def test_writer_refuses_to_overwrite_unless_asked(tmp_path: Path) -> None:
    path = write_file(tmp_path, "precious")
    with pytest.raises(RecordingError, match=r"already exists; pass overwrite=True"):
        RecordingWriter(path, HEADER)
    assert path.read_text() == "precious\n"
    with RecordingWriter(path, HEADER, overwrite=True) as writer:
        writer.write(sample(0.0))
    assert len(read_recording(path).events) == 1


def test_writer_cannot_create_in_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match=r"cannot create"):
        RecordingWriter(tmp_path / "nope" / "r.jsonl", HEADER)


def test_writer_flushes_every_line(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    with RecordingWriter(path, HEADER, fsync_interval=3600) as writer:
        assert path.read_text().count("\n") == 1
        for i in range(3):
            writer.write(sample(float(i)))
            assert path.read_text().count("\n") == i + 2


def test_writer_fsyncs_at_most_every_interval(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from types import SimpleNamespace

    from squidgets3d.recording import _writer

    now = [0.0]

    def clock() -> float:  # 50 ms pass between any two readings of the clock
        now[0] += 0.05
        return now[0]

    synced: list[float] = []
    real_fsync = os.fsync
    monkeypatch.setattr(_writer, "time", SimpleNamespace(monotonic=clock))
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(now[0]), real_fsync(fd)))
    with RecordingWriter(tmp_path / "a.jsonl", HEADER) as writer:
        for i in range(100):
            writer.write(sample(i * 1e-3))
        while_writing = list(synced)
    gaps = np.diff(while_writing)
    assert len(while_writing) > 10 and np.all(gaps >= 0.2 - 1e-9), gaps
    synced.clear()
    with RecordingWriter(tmp_path / "b.jsonl", HEADER, fsync_interval=0) as writer:
        for i in range(5):
            writer.write(sample(float(i)))
    assert len(synced) == 1 + 5 + 1  # header, every line, close


def test_writer_rejects_what_the_format_cannot_hold(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    with RecordingWriter(path, HEADER) as writer:
        writer.write(sample(1.0))
        with pytest.raises(RecordingError) as info:
            writer.write(sample(0.5, hand="left"))
        assert str(info.value) == (
            f"{path}:3: cannot record: field 't': events must be in time order "
            "(t non-decreasing down the file); got 0.5 after 1.0 (line 2)"
        )
        with pytest.raises(RecordingError, match=r":3: cannot record: field 't': right controller"):
            writer.write(sample(1.0))
        # Events the format cannot hold are refused where they are made (squidgets3d.events).
        with pytest.raises(InputError, match=r"pose.position: values must be within"):
            HeadSample(time=2.0, pose=Pose([1e300, 0, 0]))
        with pytest.raises(InputError, match=r"action 'undo' takes no argument"):
            ActionEvent(time=2.0, action="undo", argument="twice")
        with pytest.raises(InputError, match=r"controller.grip_pose: expected a Pose or None"):
            sample(2.0, grip_pose=(0.0, 0.0, 1.0))
        with pytest.raises(RecordingError, match=r"cannot record a str"):
            writer.write("undo")  # type: ignore[arg-type]
        writer.write(sample(1.5))  # a refused event leaves no trace and breaks nothing
    assert [e.time for e in read_recording(path).events] == [1.0, 1.5]
    with pytest.raises(RecordingError, match=r"the writer is closed"):
        writer.write(sample(2.0))


def test_writer_keeps_the_file_when_the_body_raises(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    with pytest.raises(KeyError), RecordingWriter(path, HEADER) as writer:
        writer.write(sample(0.0))
        raise KeyError("boom")
    assert writer.closed
    assert len(read_recording(path).events) == 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"scene": ""}, "header field 'scene': expected a non-empty string, got \"\""),
        ({"profile": "index"}, "header field 'profile': expected an OpenXR interaction profile"),
        ({"device": 3}, "header field 'device': expected a non-empty string, got 3"),
        ({"start_time": "yesterday"}, "header field 'start_time': expected an ISO 8601 UTC"),
        ({"start_time": "2026-12-12T15:58:28+02:00"}, "(offset zero)"),
        ({"meta": [1]}, "header field 'meta': expected a JSON object, got [1]"),
        ({"meta": {"x": float("nan")}}, "meta.x: numbers must be finite, got NaN"),
        ({"meta": {"x": object()}}, "meta.x: expected a JSON value, got a object"),
        ({"meta": {"x": 2**64}}, "meta.x: integer out of the 64-bit range"),
    ],
)
def test_header_is_validated(kwargs: dict, message: str) -> None:
    args = {"scene": "axe_chopper", **kwargs}
    with pytest.raises(RecordingError) as info:
        RecordingHeader(**args)
    assert message in str(info.value)


def test_header_meta_is_frozen() -> None:
    header = RecordingHeader(scene="s", meta={"stage": {"offset": [1.0, 2.0]}})
    with pytest.raises(TypeError):
        header.meta["x"] = 1  # type: ignore[index]
    assert header.meta["stage"]["offset"] == (1.0, 2.0)
    assert hash(header) == hash(RecordingHeader(scene="s", start_time=header.start_time))


def test_recording_checks_its_events() -> None:
    with pytest.raises(RecordingError, match=r"event 1: field 't': head samples must"):
        Recording(HEADER, (HeadSample(1.0, Pose([0, 0, 0])), HeadSample(1.0, Pose([0, 0, 0]))))
    with pytest.raises(RecordingError, match=r"event 0: expected ControllerSample"):
        Recording(HEADER, ("x",))  # type: ignore[arg-type]
    rec = Recording(HEADER, [sample(0.0), sample(0.0, hand="left"), sample(1.0)])  # type: ignore[arg-type]
    assert isinstance(rec.events, tuple)
    assert len(rec.stream("controller/right")) == 2


# ---------------------------------------------------------------- reader errors


def _line(**changes: object) -> str:
    obj = json.loads(CONTROLLER_LINE)
    for key, value in changes.items():
        if value is _DELETE:
            del obj[key]
        else:
            obj[key] = value
    return json.dumps(obj)


_DELETE = object()

CONTROLLER_KNOWN = (
    "buttons, grip_pos, grip_quat, hand, pos, quat, squeeze, stick, t, trigger, type, valid"
)

# (line 2 of a file, message after "<path>:2: ")
EVENT_ERRORS = [
    (_line(trigger="high"), "field 'trigger': expected a number in [0, 1], got \"high\""),
    (_line(trigger=1.5), "field 'trigger': expected a number in [0, 1], got 1.5"),
    (_line(squeeze=True), "field 'squeeze': expected a number in [0, 1], got true"),
    (_line(t=-1), "field 't': expected a number of seconds in [0, 1e6], got -1"),
    (_line(t="0.5"), "field 't': expected a number of seconds in [0, 1e6], got \"0.5\""),
    (
        _line(t=10**30),
        "field 't': expected a number of seconds in [0, 1e6], got 1000000000000000000000000000000",
    ),
    (
        CONTROLLER_LINE.replace('"t":0.5', '"t":1e400'),
        "field 't': expected a number of seconds in [0, 1e6], got Infinity",
    ),
    (CONTROLLER_LINE.replace('"t":0.5', '"t":NaN'), "NaN is not a valid number here; recordings"),
    (
        CONTROLLER_LINE.replace("0.25", "Infinity"),
        "Infinity is not a valid number here; recordings hold finite numbers only",
    ),
    (CONTROLLER_LINE.replace("0.25", "-Infinity"), "-Infinity is not a valid number here"),
    (CONTROLLER_LINE.replace("0.25", "1" * 5000), "invalid JSON value: Exceeds the limit"),
    (
        _line(pos=[1e300, 0, 0]),
        "field 'pos': expected [x, y, z]: 3 numbers in metres within [-1000, 1000], "
        "got [1e+300, 0, 0]",
    ),
    (_line(pos=[0, 0]), "field 'pos': expected [x, y, z]: 3 numbers in metres"),
    (_line(pos=[0, "0", 0]), "field 'pos': expected [x, y, z]: 3 numbers in metres"),
    (_line(pos=[0, False, 0]), "field 'pos': expected [x, y, z]: 3 numbers in metres"),
    (_line(pos={"x": 0}), "field 'pos': expected [x, y, z]"),
    (
        _line(quat=[0.5, 0, 0, 0]),
        "field 'quat': expected [w, x, y, z], a unit quaternion (norm within 0.001 of 1), "
        "got norm 0.5",
    ),
    (_line(quat=[0, 0, 0, 0]), "field 'quat': expected [w, x, y, z], a unit quaternion"),
    (_line(quat=[1, 0, 0]), "field 'quat': expected [w, x, y, z]: 4 numbers"),
    (_line(hand="middle"), 'field \'hand\': expected one of "left", "right", got "middle"'),
    (_line(hand=["left"]), 'field \'hand\': expected one of "left", "right", got ["left"]'),
    (_line(valid="yes"), "field 'valid': expected true or false, got \"yes\""),
    (_line(valid=1), "field 'valid': expected true or false, got 1"),
    (_line(buttons=["x"]), 'field \'buttons\': unknown button "x"; known: "a", "b", "menu"'),
    (_line(buttons="ab"), "field 'buttons': expected a list of button names"),
    (_line(buttons=["a", "a"]), 'field \'buttons\': a button is listed twice in ["a", "a"]'),
    (_line(stick=[0, 1.5]), "field 'stick': expected [x, y]: 2 numbers in [-1, 1], got [0, 1.5]"),
    (
        _line(grip_pos=[0, 0, 0]),
        "field 'grip_quat': missing; grip_pos and grip_quat come together or not at all",
    ),
    (_line(trigger=_DELETE), "field 'trigger': missing; a controller event needs t, type, hand"),
    (
        _line(colour="red"),
        f"field 'colour': unknown field for a controller event; known: {CONTROLLER_KNOWN}",
    ),
    (
        _line(type="gaze"),
        "field 'type': unknown event type \"gaze\"; known: action, controller, head",
    ),
    (_line(type=_DELETE), "field 'type': unknown event type null; known: action, controller"),
    (
        CONTROLLER_LINE.replace('"hand":"right"', '"hand":"right","hand":"left"'),
        "field 'hand': given twice in one line",
    ),
    (
        HEAD_LINE.replace('"valid":true', '"valid":true,"hand":"left"'),
        "field 'hand': unknown field for a head event; known: pos, quat, t, type, valid",
    ),
    (
        ACTION_LINE.replace("undo", "explode"),
        'field \'action\': expected one of "set_workflow", "undo"',
    ),
    (
        ACTION_LINE.replace("undo", "set_workflow"),
        "field 'arg': action \"set_workflow\" needs a string argument, got null",
    ),
    (
        ACTION_LINE.replace("null", '"twice"'),
        'field \'arg\': action "undo" takes no argument (null), got "twice"',
    ),
    (
        ACTION_LINE.replace("undo", "toggle_constraint").replace("null", '"\\ud800"'),
        "field 'arg': string is not valid Unicode (lone surrogate)",
    ),
    (ACTION_LINE.replace(',"arg":null', ""), "field 'arg': missing; a action event needs t, type"),
    ("[1, 2]", "expected a JSON object, got [1, 2]"),
    ('"controller"', 'expected a JSON object, got "controller"'),
    ("", "empty line; every line must be one JSON object"),
    ("   ", "empty line; every line must be one JSON object"),
    ('{"t": 0.5, "type": "controller",', "invalid JSON: Expecting property name enclosed"),
    ("[" * 100_000, "JSON nested too deeply"),
]


@pytest.mark.parametrize(("line", "message"), EVENT_ERRORS, ids=[m[:40] for _, m in EVENT_ERRORS])
def test_bad_event_line_names_file_line_and_field(tmp_path: Path, line: str, message: str) -> None:
    path = write_file(tmp_path, HEADER_LINE, line, ACTION_LINE)
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    text = str(info.value)
    assert text.startswith(f"{path}:2: "), text
    assert message in text, text
    with pytest.raises(RecordingError):
        list(iter_recording(path))


def test_invalid_utf8_mid_file(tmp_path: Path) -> None:
    path = tmp_path / "rec.jsonl"
    path.write_bytes(HEADER_LINE.encode() + b"\n" + b'{"t": \xff}\n')
    with pytest.raises(RecordingError, match=r"rec\.jsonl:2: not valid UTF-8 at byte 7"):
        read_recording(path)


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        (
            [_line(t=1.0), _line(t=0.5, hand="left")],
            "rec.jsonl:3: field 't': events must be in time order (t non-decreasing down the "
            "file); got 0.5 after 1.0 (line 2)",
        ),
        (
            [_line(t=1.0), _line(t=1.0)],
            "rec.jsonl:3: field 't': right controller samples must have strictly increasing t; "
            "got 1.0 again",
        ),
        (
            [HEAD_LINE, HEAD_LINE],
            "rec.jsonl:3: field 't': head samples must have strictly increasing t; got 0.5 again",
        ),
        (
            [ACTION_LINE, ACTION_LINE, HEAD_LINE.replace("0.5", "0.25", 1)],
            "rec.jsonl:4: field 't': events must be in time order",
        ),
    ],
)
def test_time_order_rules(tmp_path: Path, lines: list[str], message: str) -> None:
    path = write_file(tmp_path, HEADER_LINE, *lines)
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == f"{tmp_path}/{message}" or str(info.value).startswith(
        f"{tmp_path}/{message}"
    )


def test_ties_across_streams_are_fine(tmp_path: Path) -> None:
    path = write_file(
        tmp_path,
        HEADER_LINE,
        CONTROLLER_LINE,
        _line(hand="left"),
        HEAD_LINE,
        ACTION_LINE,
        ACTION_LINE,
    )
    assert len(read_recording(path).events) == 5


def _header(**changes: object) -> str:
    obj = json.loads(HEADER_LINE)
    for key, value in changes.items():
        if value is _DELETE:
            del obj[key]
        else:
            obj[key] = value
    return json.dumps(obj)


def _nested(depth: int) -> list:
    value: list = [0]
    for _ in range(depth):
        value = [value]
    return value


HEADER_ERRORS = [
    (
        _header(format="something-else"),
        "field 'format': not a squidgets3d recording: expected \"squidgets3d-recording\", "
        'got "something-else"',
    ),
    (CONTROLLER_LINE, "field 'format': not a squidgets3d recording"),
    (_header(version="1"), "field 'version': expected a format version (integer >= 1), got \"1\""),
    (_header(version=0), "field 'version': expected a format version (integer >= 1), got 0"),
    (_header(version=1.0), "field 'version': expected a format version (integer >= 1), got 1.0"),
    (_header(colour="red"), "field 'colour': unknown header field; known: format, version"),
    (_header(scene=_DELETE), "field 'scene': missing; a header needs format, version, scene"),
    (_header(scene=""), "field 'scene': expected a non-empty string, got \"\""),
    (
        _header(units={"length": "mm", "time": "s"}),
        'field \'units\': expected {"length": "m", "time": "s"}, got {"length": "mm"',
    ),
    (_header(frame="openxr_y_up"), "field 'frame': expected \"mujoco_world_z_up\", got"),
    (_header(quat_order="xyzw"), 'field \'quat_order\': expected "wxyz", got "xyzw"'),
    (_header(profile="/interaction_profiles/"), "field 'profile': expected an OpenXR"),
    (_header(start_time="2026-12-12T15:58:28"), "field 'start_time': expected an ISO 8601 UTC"),
    (_header(meta=[1]), "field 'meta': expected a JSON object, got [1]"),
    (
        HEADER_LINE[:-1] + ', "meta": {"a": 1e400}}',
        "field 'meta': meta.a: numbers must be finite, got Infinity",
    ),
    (_header(meta={"a": 2**70}), "field 'meta': meta.a: integer out of the 64-bit range"),
    (_header(meta={"a": _nested(40)}), "field 'meta': nested deeper than 32 levels"),
    (HEADER_LINE.replace('"wxyz"', "NaN"), "NaN is not a valid number here"),
]


@pytest.mark.parametrize(("line", "message"), HEADER_ERRORS, ids=[m[:40] for _, m in HEADER_ERRORS])
def test_bad_header_names_file_line_and_field(tmp_path: Path, line: str, message: str) -> None:
    path = write_file(tmp_path, line, ACTION_LINE)
    with pytest.raises(RecordingError) as info:
        iter_recording(path)
    text = str(info.value)
    assert text.startswith(f"{path}:1: "), text
    assert message in text, text


def test_newer_version_is_refused_clearly(tmp_path: Path) -> None:
    # A newer version may have other fields: it is refused on its version alone.
    path = write_file(tmp_path, _header(version=2, hologram=True), '{"anything": "new"}')
    with pytest.raises(RecordingVersionError) as info:
        read_recording(path)
    assert str(info.value) == (
        f"{path}:1: field 'version': recording format version 2 is newer than this squidgets3d "
        "reads (up to 1); upgrade squidgets3d to read it"
    )
    assert isinstance(info.value, RecordingError)


def test_empty_missing_and_truncated_header(tmp_path: Path) -> None:
    empty = write_file(tmp_path, end="", name="empty.jsonl")
    with pytest.raises(RecordingError, match=r"empty\.jsonl: empty file; expected a header line"):
        read_recording(empty)
    with pytest.raises(RecordingError, match=r"missing\.jsonl: cannot open: No such file"):
        read_recording(tmp_path / "missing.jsonl")
    cut = write_file(tmp_path, HEADER_LINE[:40], end="", name="cut.jsonl")
    with pytest.raises(RecordingError, match=r"cut\.jsonl:1: truncated header line \(invalid"):
        read_recording(cut)


# ---------------------------------------------------------------- truncated last line


@pytest.mark.parametrize("cut", [1, 10, len(CONTROLLER_LINE) // 2, len(CONTROLLER_LINE) - 1])
def test_truncated_last_line_is_dropped_with_a_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture, cut: int
) -> None:
    path = write_file(tmp_path, HEADER_LINE, ACTION_LINE, CONTROLLER_LINE[:cut], end="")
    with caplog.at_level(logging.WARNING, logger="squidgets3d.recording"):
        rec = read_recording(path)
    assert rec.truncated and rec.dropped_bytes == cut
    assert [type(e) for e in rec.events] == [ActionEvent]
    (record,) = caplog.records
    assert record.getMessage().startswith(f"{path}:3: dropped a truncated last line ({cut} bytes")
    assert "the recording ends at line 2" in record.getMessage()


def test_truncated_inside_a_multibyte_character(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    line = ACTION_LINE.replace("undo", "toggle_constraint").replace("null", '"größe"')
    path = tmp_path / "rec.jsonl"
    raw = line.encode()
    path.write_bytes(f"{HEADER_LINE}\n{line}\n".encode() + raw[: raw.index(b"\xc3") + 1])
    with caplog.at_level(logging.WARNING, logger="squidgets3d.recording"):
        rec = read_recording(path)
    assert rec.truncated and len(rec.events) == 1 and rec.events[0].argument == "größe"
    assert "not valid UTF-8" in caplog.records[0].getMessage()


def test_last_line_without_newline_but_complete_is_kept(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    path = write_file(tmp_path, HEADER_LINE, ACTION_LINE, CONTROLLER_LINE, end="")
    with caplog.at_level(logging.WARNING):
        rec = read_recording(path)
    assert not rec.truncated and rec.dropped_bytes == 0
    assert len(rec.events) == 2 and not caplog.records


@pytest.mark.parametrize("cut", [1, 10, len(CONTROLLER_LINE) - 1])
def test_invalid_but_complete_last_line_is_an_error_naming_the_line(
    tmp_path: Path, cut: int
) -> None:
    path = write_file(tmp_path, HEADER_LINE, ACTION_LINE, CONTROLLER_LINE[:cut])  # newline-ended
    with pytest.raises(RecordingError, match=r"rec\.jsonl:3: .*the line is complete"):
        read_recording(path)


def test_bad_but_complete_json_on_the_last_line_is_an_error(tmp_path: Path) -> None:
    path = write_file(tmp_path, HEADER_LINE, _line(trigger=2), end="")
    with pytest.raises(RecordingError, match=r":2: field 'trigger'"):
        read_recording(path)


def test_invalid_json_in_a_middle_line_is_not_truncation(tmp_path: Path) -> None:
    path = write_file(tmp_path, HEADER_LINE, CONTROLLER_LINE[:20], ACTION_LINE)
    with pytest.raises(RecordingError, match=r":2: invalid JSON: Unterminated string"):
        read_recording(path)


# ---------------------------------------------------------------- streaming, size


def test_stream_gives_header_first_and_closes(tmp_path: Path) -> None:
    path = write_file(tmp_path, HEADER_LINE, ACTION_LINE, _line(trigger="x"))
    stream = iter_recording(path)
    assert isinstance(stream, RecordingStream)
    assert stream.header == RecordingHeader(scene="axe_chopper", start_time=FIXED_START)
    assert isinstance(next(stream), ActionEvent)
    with pytest.raises(RecordingError, match=r":3: field 'trigger'"):
        next(stream)
    with pytest.raises(StopIteration):
        next(stream)
    with iter_recording(path) as early:
        pass
    assert list(early) == []


def test_hundred_thousand_samples(tmp_path: Path) -> None:
    template = CONTROLLER_LINE.replace('"t":0.5', '"t":%r').replace("0.25", "%r")
    lines = [template % (i / 90, (i % 100) / 100) for i in range(100_000)]
    path = write_file(tmp_path, HEADER_LINE, *lines)
    rec = read_recording(path)
    assert len(rec.events) == 100_000
    assert rec.events[-1].time == 99_999 / 90
    assert rec.events[-1].trigger == 0.99


def test_recording_modules_do_not_import_openxr() -> None:
    import subprocess
    import sys

    code = "import sys, vr, squidgets3d.recording; assert 'xr' not in sys.modules, 'xr imported'"
    subprocess.run([sys.executable, "-c", code], check=True)
