"""Replay of small recordings written by the test itself (strokes along real rig curves).

Checks the report (per edit: workflow, kind, curve, energy, alternates, solve, plausibility),
that two replays give byte-identical report.json, that the keyframes load into MuJoCo with
the scene, the pictures, and the one-line error for a bad recording (exit 2).
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import pytest

import scenes
from squidgets3d.cli import main
from squidgets3d.curves import rig_curves
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from squidgets3d.recording import Recording, RecordingHeader
from squidgets3d.replay import replay
from squidgets3d.solve import solve_curve_fit
from vr import write_recording

EYE = np.array([2.0, -1.0, 1.6])
MM = 1e-3


def dense(points: np.ndarray, per_segment: int = 12) -> np.ndarray:
    parts = [
        np.linspace(points[i], points[i + 1], per_segment, endpoint=False)
        for i in range(len(points) - 1)
    ]
    return np.vstack([*parts, points[-1:]])


def stroke(points: np.ndarray, t0: float) -> list[object]:
    events: list[object] = [
        ControllerSample(time=t0 + 0.011 * i, hand="right", pose=Pose(p), trigger=1.0)
        for i, p in enumerate(points)
    ]
    end = t0 + 0.011 * len(points)
    events.append(ControllerSample(time=end, hand="right", pose=Pose(points[-1]), trigger=0.0))
    return events


@cache
def handle_target() -> np.ndarray:
    """rig:axe_handle at a plausible pose with the handle lifted 4 cm (made by the solve)."""
    scene = scenes.load("axe_chopper")
    handle = next(c for c in rig_curves(scene) if c.name == "rig:axe_handle")
    result = solve_curve_fit(
        scene, handle, handle.world_points(scene.data) + np.array([0.0, 0.0, 0.04])
    )
    scene.set_qpos(result.q)
    return handle.world_points(scene.data)


def write_small(path: Path) -> Path:
    """Head, a one-stroke edit of the axe handle, a stroke far away, an undo, a redo."""
    far = dense(np.array([[5.0, 5.0, 3.0], [5.3, 5.1, 3.2], [5.5, 5.6, 3.0]]))
    events = [
        HeadSample(time=0.0, pose=Pose(EYE)),
        *stroke(dense(handle_target()), 0.1),
        *stroke(far, 1.0),
        ActionEvent(time=2.0, action="undo"),
        ActionEvent(time=2.1, action="redo"),
        ActionEvent(time=2.2, action="toggle_constraint", argument="no_such_constraint"),
    ]
    header = RecordingHeader(scene="axe_chopper", start_time="2026-12-12T17:00:00.000Z")
    write_recording(path, Recording(header=header, events=tuple(events)), overwrite=True)
    return path


def test_replay_report_edits_and_determinism(tmp_path: Path) -> None:
    rec = write_small(tmp_path / "small.jsonl")
    a = replay(rec, out=tmp_path / "a", pictures=False)
    b = replay(rec, out=tmp_path / "b", pictures=False)
    text_a = (tmp_path / "a" / "report.json").read_bytes()
    assert text_a == (tmp_path / "b" / "report.json").read_bytes()
    assert b"2026" not in text_a and str(tmp_path).encode() not in text_a
    report = json.loads(text_a)
    assert report["recording"]["file"] == "small.jsonl"
    kinds = [e["kind"] for e in report["edits"]]
    assert kinds == ["one_stroke", "nothing_selected", "undo", "redo"]
    edit = report["edits"][0]
    assert edit["workflow"] == "one_stroke" and edit["curve"] == "rig:axe_handle"
    assert edit["curve_kind"] == "rig" and edit["energy"] > 0 and edit["alternates"]
    assert edit["solve"]["solver"] == "constrained" and edit["solve"]["converged"]
    assert edit["solve"]["fit_max"] < 1 * MM and edit["solve"]["violations"]["grips"] < 1 * MM
    assert edit["plausibility"]["plausible"]
    assert max(edit["plausibility"]["foot_slip"].values()) < 1 * MM
    assert report["input_errors"][0]["error"].startswith("unknown constraint")
    assert report["summary"]["edits"] == 1 and report["summary"]["plausible"] == 1
    timings = json.loads((tmp_path / "a" / "timings.json").read_text())
    assert timings["events"] == report["recording"]["events"] and timings["total_s"] > 0
    np.testing.assert_array_equal(a.final_qpos, b.final_qpos)


def test_keyframes_load_into_the_scene(tmp_path: Path) -> None:
    rec = write_small(tmp_path / "small.jsonl")
    result = replay(rec, out=tmp_path, pictures=False)
    scene = scenes.load("axe_chopper")
    spec = mujoco.MjSpec.from_file(str(scene.source))
    keys = ET.parse(tmp_path / "keyframes.xml").getroot().find("keyframe")
    assert keys is not None
    for key in keys:
        spec.add_key(
            name=key.get("name") + "_replayed",
            qpos=[float(v) for v in key.get("qpos").split()],
            ctrl=[float(v) for v in key.get("ctrl").split()],
        )
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("final_replayed").id)
    np.testing.assert_array_equal(data.qpos, result.final_qpos)
    assert model.key("edit_001_replayed").id >= 0


def test_cli_replay_pictures_and_summary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec = write_small(tmp_path / "small.jsonl")
    out = tmp_path / "out"
    assert main(["replay", str(rec), "--out", str(out), "--workflow", "one_stroke"]) == 0
    printed = capsys.readouterr().out
    assert "rig:axe_handle" in printed and "report.json" in printed
    for when in ("before", "after"):
        assert (out / f"edit_001_{when}.png").stat().st_size > 10_000
    report = json.loads((out / "report.json").read_text())
    assert report["edits"][0]["pictures"] == {
        "before": "edit_001_before.png",
        "after": "edit_001_after.png",
    }


def test_cli_replay_bad_recording_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.jsonl"
    rec = write_small(tmp_path / "small.jsonl").read_text().splitlines()
    rec[3] = rec[3].replace('"trigger":1.0', '"trigger":"high"')
    bad.write_text("\n".join(rec) + "\n")
    assert main(["replay", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.jsonl:4" in err[0] and "trigger" in err[0]
    assert main(["replay", str(tmp_path / "missing.jsonl")]) == 2


def test_bundled_demo_recording_replays_identically(tmp_path: Path) -> None:
    from squidgets3d.cli.demo_cmd import bundled_recording

    path = bundled_recording()
    if not path.is_file():
        pytest.skip(f"{path} is not there (partial checkout)")
    a = replay(path, out=tmp_path / "a", pictures=False)
    replay(path, out=tmp_path / "b", pictures=False)
    assert (tmp_path / "a" / "report.json").read_bytes() == (
        tmp_path / "b" / "report.json"
    ).read_bytes()
    edits = [e for e in a.report["edits"] if e["solve"] is not None]
    assert edits  # what is selected is the recording's own outcome test's business
    assert all(e["plausibility"]["plausible"] for e in edits)


def test_cli_replay_of_a_torn_recording_says_how_many_bytes_were_dropped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec = write_small(tmp_path / "small.jsonl")
    torn = b'{"t":99.0,"type":"contr'
    rec.write_bytes(rec.read_bytes() + torn)  # what a crash mid-write leaves
    out = tmp_path / "out"
    assert main(["replay", str(rec), "--out", str(out), "--no-pictures"]) == 0
    assert f"dropped a torn last line ({len(torn)} bytes" in capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())["recording"]
    assert report["truncated"] is True and report["dropped_bytes"] == len(torn)
    rec.write_bytes(rec.read_bytes() + b"\n")  # the same line, complete: damage, an error
    assert main(["replay", str(rec), "--out", str(out), "--no-pictures"]) == 2
    assert "the line is complete" in capsys.readouterr().err
