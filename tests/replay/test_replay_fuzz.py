"""Fuzzing replay (issue 6, "Bad input"): bundled recordings mutated at random (lines
dropped, duplicated, swapped or inserted, values changed, the file cut) through
`squidgets3d.replay.replay` and the CLI.

Each mutation gives the reader's `RecordingError` (or, for a changed scene or keyframe, the
documented `SceneError`), a one-line message and exit 2 from the CLI, or a completed report
in which the events the engine refused are listed and every record made before the first
changed event is the original's, bit for bit. Never a traceback. Examples are few: each
replay that runs to the end costs about a second on the shared machine.
"""

from __future__ import annotations

import contextlib
import io
import json
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import event as note
from hypothesis import strategies as st

import scenes
from scenes.errors import SceneError
from squidgets3d.cli import main
from squidgets3d.engine import EditRecord, Session
from squidgets3d.errors import InputError
from squidgets3d.recording import read_recording
from squidgets3d.replay import replay
from vr.errors import RecordingError

RECORDINGS = Path(__file__).resolve().parents[2] / "scenes" / "axe_chopper" / "recordings"
# the shortest bundled recordings: a click, a stroke that selects nothing, a lost tracking
NAMES = ("click_select", "nothing_selected", "tracking_lost")
REPLAY_FUZZ = settings(
    max_examples=10,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
RAW_VALUES = (
    "NaN",
    "Infinity",
    "-Infinity",
    "1e400",
    "-1",
    "0",
    "1e7",
    "123456789012345678901234567890",
    '"x"',
    '""',
    "null",
    "true",
    "[]",
    "{}",
    "[0.1, 0.2]",
    "[0.0, 0.0, 1e9]",
    '"left"',
    '"middle"',
    '"toggle_constraint"',
    '"nope"',
)
BAD_ACTION = '{{"t":{t!r},"type":"action","action":"toggle_constraint","arg":"no_such_lock"}}'


def _path(name: str) -> Path:
    path = RECORDINGS / f"{name}.jsonl"
    if not path.is_file():
        pytest.skip(f"{path} is not there (partial checkout)")
    return path


@cache
def original(name: str) -> tuple[list[str], tuple[EditRecord, ...], tuple[int, ...]]:
    """The recording's lines, its records, and how many records exist after each event
    (fed the way `replay` feeds them)."""
    path = _path(name)
    rec = read_recording(path)
    scene = scenes.load(rec.header.scene)
    keyframe = rec.header.meta.get("keyframe")
    if isinstance(keyframe, str):
        scene.reset(keyframe)
    session = Session(scene)
    counts = []
    for event in rec.events:
        try:
            session.feed(event)
        except InputError:
            pass
        counts.append(len(session.records))
    lines = path.read_text(encoding="utf-8").splitlines()
    return lines, tuple(session.records), tuple(counts)


def _change(line: str, key: str, raw: str) -> str:
    """`line` with field `key` set to the raw JSON token `raw` (added if missing)."""
    obj = json.loads(line)
    marker = "__fuzz_value__"
    obj[key] = marker
    return json.dumps(obj, separators=(",", ":")).replace(f'"{marker}"', raw)


@st.composite
def mutations(draw: st.DrawFn) -> tuple[str, bytes, int]:
    """(recording name, mutated file bytes, index of the first event that may differ)."""
    name = draw(st.sampled_from(NAMES))
    lines = list(original(name)[0])
    kind = draw(st.sampled_from(["drop", "duplicate", "swap", "change", "insert", "cut"]))
    i = draw(st.integers(0, len(lines) - 1))
    if kind == "drop":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i, lines[i])
    elif kind == "swap":
        i = min(i, len(lines) - 2)
        lines[i], lines[i + 1] = lines[i + 1], lines[i]
    elif kind == "change":
        keys = sorted(json.loads(lines[i]))
        key = draw(st.sampled_from([*keys, "extra"]))
        lines[i] = _change(lines[i], key, draw(st.sampled_from(RAW_VALUES)))
    elif kind == "insert":  # valid for the reader, refused by the engine
        i = max(i, 1)
        t = json.loads(lines[i])["t"]
        lines.insert(i + 1, BAD_ACTION.format(t=t))
        i += 1
    data = ("\n".join(lines) + "\n").encode("utf-8")
    if kind == "cut":
        start = len(("\n".join(lines[:i]) + "\n").encode("utf-8")) if i else 0
        cut = draw(st.integers(0, len(lines[i].encode("utf-8")) - 1))
        data = data[: start + cut]
    return name, data, max(i - 1, 0)


def check_report(name: str, result: Any, first_changed: int) -> None:
    report = result.report
    json.dumps(report, allow_nan=False)  # valid JSON, no NaN
    assert report["summary"]["records"] == len(report["edits"]) == len(result.records)
    assert np.all(np.isfinite(result.final_qpos))
    for err in report["input_errors"]:
        assert isinstance(err["error"], str) and err["error"]
    _, records, counts = original(name)
    kept = counts[first_changed - 1] if first_changed > 0 else 0
    assert len(result.records) >= kept
    for a, b in zip(records[:kept], result.records[:kept], strict=True):
        assert a.same_as(b)


def test_the_originals_replay_as_the_fuzz_expects() -> None:
    """The per-event counts come from the same path `replay` takes."""
    for name in NAMES:
        _, records, counts = original(name)
        result = replay(_path(name), pictures=False)
        assert len(result.records) == len(records) == counts[-1]
        assert all(a.same_as(b) for a, b in zip(records, result.records, strict=True))


@REPLAY_FUZZ
@given(mutation=mutations())
def test_mutated_recordings_replay_or_fail_clearly(mutation: tuple[str, bytes, int]) -> None:
    name, data, first_changed = mutation
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "mutated.jsonl")
        path.write_bytes(data)
        try:
            result = replay(path, pictures=False)
        except RecordingError as exc:
            note("RecordingError")
            message = str(exc)
            assert message.startswith(str(path)) and "\n" not in message, message
            return
        except SceneError as exc:  # documented: the header names an unknown scene/keyframe
            note("SceneError")
            assert "\n" not in str(exc)
            return
    note(f"replayed, {len(result.report['input_errors'])} input errors")
    check_report(name, result, first_changed)


def test_an_inserted_bad_action_is_skipped_and_listed() -> None:
    """A toggle_constraint of an unknown lock in the middle: skipped, listed, and the replay
    gives the original's records."""
    lines, records, _ = original("tracking_lost")
    t = json.loads(lines[5])["t"]
    mutated = [*lines[:6], BAD_ACTION.format(t=t), *lines[6:]]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "bad_action.jsonl")
        path.write_text("\n".join(mutated) + "\n", encoding="utf-8")
        result = replay(path, pictures=False)
    (err,) = result.report["input_errors"]
    assert err["event"] == 6 and "unknown constraint 'no_such_lock'" in err["error"]
    assert all(a.same_as(b) for a, b in zip(records, result.records, strict=True))


@settings(
    max_examples=4,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(mutation=mutations())
def test_cli_on_mutated_recordings_is_one_line_or_a_summary(
    mutation: tuple[str, bytes, int],
) -> None:
    _, data, _ = mutation
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "mutated.jsonl")
        path.write_bytes(data)
        out = Path(tmp, "out")
        stdout, stderr = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            code = main(["replay", str(path), "--out", str(out), "--no-pictures"])
        err = stderr.getvalue().strip().splitlines()
        if code == 0:
            assert "replayed mutated.jsonl" in stdout.getvalue()
            text = (out / "report.json").read_text(encoding="utf-8")
            json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in report.json"))
        else:
            assert code == 2, (code, err)
            assert len(err) == 1 and err[0].startswith("squidgets3d replay: error:"), err
