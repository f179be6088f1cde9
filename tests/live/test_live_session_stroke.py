"""The live session end to end: Monado's remote driver -> OpenXR -> `squidgets3d vr` -> the
engine -> its own recording, which replays to the same result; and a runtime killed mid-session.

Each test starts its own monado-service and runs `squidgets3d vr --headless-input` through
Monado's loader (`live_session_cli.py`); every scripted step waits until the live session has
recorded it.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from live_session_cli import (
    HOLD,
    axe_handle_stroke,
    axe_head_stroke,
    draw_stroke,
    near,
    put_head,
    recorded_lines,
    remote_controller,
    start_vr,
)

import scenes
from squidgets3d.engine import Session
from vr import read_recording
from vr.monado import MonadoInstall, MonadoService, run_python_in_runtime
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live


def axe_head(qpos: list[float] | np.ndarray) -> np.ndarray:
    scene = scenes.load("axe_chopper")
    scene.data.qpos[:] = qpos
    import mujoco

    mujoco.mj_kinematics(scene.model, scene.data)
    return scene.data.site("axe_head_centre").xpos.copy()


def replay(path: Path) -> tuple[Session, list]:
    recording = read_recording(path)
    session = Session(scenes.load(recording.header.scene))
    return session, session.feed_all(recording.events)


def test_live_stroke_moves_the_axe_and_its_recording_replays(
    monado: MonadoService, tmp_path: Path
) -> None:
    # Over the axe head's silhouette as the scripted eye sees it (`abstraction_curves` here),
    # 6 cm higher: "the axe head, there". The live session's curves come from the head pose
    # it read through OpenXR, so it must pick the very curve computed here, and move it up.
    offset = np.array([0.0, 0.0, 0.06])
    stroke, silhouette_name = axe_head_stroke(offset=offset)
    vr = start_vr(monado, tmp_path, "--headless-input")
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live()
        draw_stroke(remote, vr, stroke)
    code, _out, err, summary = vr.finish()
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    assert summary["profile"] == "/interaction_profiles/valve/index_controller"
    edits = [r for r in summary["records"] if r["kind"] == "one_stroke"]
    assert len(edits) == 1, summary["records"]
    assert edits[0]["curve"] == silhouette_name, (edits[0], silhouette_name)

    start = scenes.load("axe_chopper").data.site("axe_head_centre").xpos.copy()
    moved = axe_head(summary["final_qpos"])
    target = start + offset
    assert np.linalg.norm(moved - target) < 0.5 * np.linalg.norm(start - target), (start, moved)
    assert moved[2] - start[2] > 0.03, "the axe head rose toward the stroke"

    lines = recorded_lines(vr.recording)
    assert lines[0]["profile"] == summary["profile"]
    assert len(lines) - 1 == summary["events"]
    session, records = replay(vr.recording)
    replayed = [r for r in records if r.kind == "one_stroke"]
    assert [r.curve for r in replayed] == [silhouette_name]
    assert np.array_equal(session.qpos, np.asarray(summary["final_qpos"])), np.max(
        np.abs(session.qpos - np.asarray(summary["final_qpos"]))
    )
    print(
        f"live stroke: {len(stroke)} points over {silhouette_name} + 6 cm up -> selected "
        f"{edits[0]['curve']}; {summary['events']} events; axe head moved "
        f"{np.round(moved - start, 4)} m; replay: same curve, qpos bit-identical"
    )


@pytest.mark.parametrize("mode", [("--headless-input",), ("--eye-size", "64")])
def test_runtime_killed_mid_session_ends_cleanly_with_the_recording_intact(
    monado: MonadoService, tmp_path: Path, mode: tuple[str, ...]
) -> None:
    vr = start_vr(monado, tmp_path, *mode)
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live()
        stroke = axe_handle_stroke()
        remote.send_controller("right", remote_controller(stroke[0], trigger=0.9))
        vr.wait_recorded("the trigger press", lambda e: e.get("trigger", 0.0) > 0.8)
        monado.kill()  # SIGKILL mid-stroke, as a crash would
    code, _out, err, summary = vr.wait(timeout=60.0)
    assert code == 3, (code, err)
    assert "Traceback" not in err
    assert "complete up to that moment" in err
    raw = vr.recording.read_bytes()
    assert raw.endswith(b"\n"), "the last line is complete"
    recording = read_recording(vr.recording)
    assert not recording.truncated
    assert len(recording.events) == summary["events"] > 3
    assert any(getattr(e, "trigger", 0.0) > 0.8 for e in recording.events)
    print(f"killed mid-stroke: exit {code}, {len(recording.events)} events read back intact")


@pytest.mark.parametrize("mode", [("--headless-input",), ("--frames", "5")])
def test_vr_without_a_runtime_gives_one_clear_message(
    monado_install: MonadoInstall, tmp_path: Path, mode: tuple[str, ...]
) -> None:
    empty = tmp_path / "no-runtime"
    empty.mkdir()
    recording = tmp_path / "never.jsonl"
    done = run_python_in_runtime(
        ["-m", "squidgets3d", "vr", "--record", str(recording), *mode],
        install=monado_install,
        extra_env={
            "XDG_CONFIG_HOME": str(empty),
            "XDG_CONFIG_DIRS": str(empty),
            "XDG_RUNTIME_DIR": str(empty),
        },
        timeout=120.0,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("squidgets3d")]
    assert len(lines) == 1, done.stderr
    assert "No OpenXR runtime" in lines[0] and "squidgets3d replay" in lines[0], lines[0]
    assert not recording.exists(), "nothing recorded without a runtime"


def test_tracking_lost_mid_stroke_is_handled_by_the_engine(
    monado: MonadoService, tmp_path: Path
) -> None:
    stroke = axe_handle_stroke(offset=(0.0, 0.0, 0.06))
    vr = start_vr(monado, tmp_path, "--headless-input")
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live()
        half = len(stroke) // 2
        remote.send_controller("right", remote_controller(stroke[0]))
        for point in stroke[:half]:
            remote.send_controller("right", remote_controller(point, trigger=0.9))
            time.sleep(HOLD)
        vr.wait_recorded(
            "the first half", lambda e: near(e, stroke[half - 1]) and e["trigger"] > 0.8
        )
        lost = remote_controller(stroke[half - 1], trigger=0.9)
        remote.send_controller("right", replace(lost, active=False))  # tracking lost, held
        vr.wait_recorded("tracking lost", lambda e: e.get("hand") == "right" and not e["valid"])
        time.sleep(0.5)  # longer than the engine's 0.25 s: it ends the stroke
        remote.send_controller("right", remote_controller(stroke[-1], trigger=0.0))
        vr.wait_recorded("tracked again", lambda e: near(e, stroke[-1]) and e["valid"])
    code, _out, err, summary = vr.finish()
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    session, records = replay(vr.recording)
    assert [(r.kind, r.curve) for r in records] == [
        (r["kind"], r["curve"]) for r in summary["records"]
    ]
    strokes = [r.stroke for r in records if r.stroke is not None]
    assert len(strokes) == 1, strokes
    # Monado reports a lost (inactive) controller's trigger as 0 too, so the engine may see
    # the release first; either way the stroke ends at the last tracked point, and nothing
    # drawn while untracked enters it.
    assert strokes[0].end in ("tracking_lost", "released"), strokes[0].end
    np.testing.assert_allclose(strokes[0].points[-1], stroke[half - 1], atol=1e-3)
    events = read_recording(vr.recording).events
    untracked = [e for e in events if not getattr(e, "tracking_valid", True)]
    assert untracked, "the recording holds the untracked samples"
    assert np.array_equal(session.qpos, np.asarray(summary["final_qpos"]))
