"""The bundled recording files: regenerated to within float tolerance on any machine,
deterministic replay, and input that looks like a person in VR (90 Hz, trigger ramps, hand
speed, eye height)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from bundled_replay import RECORDINGS, ROOT, run

from squidgets3d.events import ControllerSample, HeadSample
from squidgets3d.midair_strokes import midair_strokes_dir
from squidgets3d.recording import read_recording

FILES = sorted(RECORDINGS.glob("*.jsonl"))


def test_at_least_ten_recordings_each_small() -> None:
    assert len(FILES) >= 10
    assert (RECORDINGS / "demo_chop.jsonl") in FILES
    long_takes = {"bookmark_chop.jsonl": 1_600_000}  # a 26 s story: pose, bookmark x3, chain
    for path in FILES:
        assert path.stat().st_size < long_takes.get(path.name, 700_000), path.name


# The generator's numpy arithmetic may round differently on another CPU (SIMD paths, libm):
# seen as 1 ulp (2.2e-16) on AMD EPYC. Numbers are compared within this absolute tolerance;
# every field the file has holds metres, seconds, unit quaternion components or trigger
# values in [0, 1], so one bound serves them all [m | s | 1].
REGENERATION_TOLERANCE = 1e-9


def assert_json_close(made: Any, kept: Any, where: str) -> None:
    """Equal structure and strings; numbers within REGENERATION_TOLERANCE."""
    if isinstance(kept, bool) or kept is None or isinstance(kept, str):
        assert made == kept, f"{where}: {made!r} != {kept!r}"
    elif isinstance(kept, int | float):
        assert isinstance(made, int | float) and not isinstance(made, bool), where
        assert math.isclose(made, kept, rel_tol=0.0, abs_tol=REGENERATION_TOLERANCE), (
            f"{where}: {made!r} != {kept!r}"
        )
    elif isinstance(kept, list):
        assert isinstance(made, list) and len(made) == len(kept), f"{where}: lengths differ"
        for i, (a, b) in enumerate(zip(made, kept, strict=True)):
            assert_json_close(a, b, f"{where}[{i}]")
    else:
        assert isinstance(kept, dict) and isinstance(made, dict), where
        assert made.keys() == kept.keys(), f"{where}: keys {sorted(made)} != {sorted(kept)}"
        for key in kept:
            assert_json_close(made[key], kept[key], f"{where}.{key}")


def test_assert_json_close_catches_what_matters() -> None:
    assert_json_close({"t": 0.1 + 2e-16, "k": "a"}, {"t": 0.1, "k": "a"}, "ok")
    for made, kept in (
        ({"t": 0.1 + 2e-9}, {"t": 0.1}),
        ({"k": "b"}, {"k": "a"}),
        ({"t": [1.0, 2.0]}, {"t": [1.0]}),
        ({"t": True}, {"t": 1}),
        ({"u": 1.0}, {"t": 1.0}),
    ):
        with pytest.raises(AssertionError):
            assert_json_close(made, kept, "bad")


def test_regenerating_reproduces_every_file_within_tolerance(tmp_path: Path) -> None:
    try:
        midair_strokes_dir()
    except Exception as exc:  # the CHI 2017 data lives beside the clone
        pytest.skip(str(exc))
    subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "make_recordings.py"), "--out", str(tmp_path)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    made = sorted(p.name for p in tmp_path.glob("*.jsonl"))
    assert made == [p.name for p in FILES]
    for path in FILES:
        made_lines = (tmp_path / path.name).read_text(encoding="utf-8").splitlines()
        kept_lines = path.read_text(encoding="utf-8").splitlines()
        assert len(made_lines) == len(kept_lines), path.name
        for number, (a, b) in enumerate(zip(made_lines, kept_lines, strict=True), start=1):
            assert_json_close(json.loads(a), json.loads(b), f"{path.name}:{number}")


def test_two_replays_give_identical_records() -> None:
    first = run(RECORDINGS / "select_drag_line_of_action.jsonl")
    second = run(RECORDINGS / "select_drag_line_of_action.jsonl")
    assert len(first.records) == len(second.records) > 0
    for a, b in zip(first.records, second.records, strict=True):
        # reprs hold every float in its shortest exact form: equal reprs, equal bits
        assert repr((a.kind, a.curve, a.energy, a.alternates, a.solve)) == repr(
            (b.kind, b.curve, b.energy, b.alternates, b.solve)
        )
        assert a.stroke == b.stroke
        assert np.array_equal(a.qpos_after, b.qpos_after)
    assert np.array_equal(first.scene.data.qpos, second.scene.data.qpos)


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_input_looks_like_a_person_in_vr(path: Path) -> None:
    rec = read_recording(path)
    header = rec.header
    assert (header.scene, header.device, header.profile) == (
        "axe_chopper",
        "synthetic",
        "synthetic",
    )
    assert {"seed", "generator", "description", "expect"} <= set(header.meta)
    right = [e for e in rec.events if isinstance(e, ControllerSample) and e.hand == "right"]
    head = [e for e in rec.events if isinstance(e, HeadSample)]
    times = np.array([e.time for e in right])
    assert np.median(np.diff(times)) == pytest.approx(1 / 90, rel=1e-6)
    trigger = np.array([e.trigger for e in right])
    assert np.max(np.abs(np.diff(trigger))) < 0.5  # ramps, not steps
    assert 0.1 < np.max(trigger) <= 1.0
    eye = np.array([e.pose.position for e in head])
    assert 1.5 < eye[0, 2] < 1.8 and np.all((eye[:, 2] > 1.5) & (eye[:, 2] < 1.8))
    pos = np.array([e.pose.position for e in right])
    drawing = trigger[1:] > 0.6
    speed = np.linalg.norm(np.diff(pos, axis=0), axis=1) / np.diff(times)
    moving = speed[drawing][speed[drawing] > 0]
    if "click" not in header.meta["expect"]:  # a click holds still
        assert 0.15 < np.median(moving) < 1.0  # hand speed while drawing [m/s]
    assert np.any(speed[drawing] == 0)  # duplicate tracker samples
