"""The live session with the headset view: frames rendered per eye on Monado's null compositor
(EGL surfaceless), with the curves, the stroke being drawn and the status panel drawn in,
while input runs on its own thread."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from live_session_cli import (
    HOLD,
    axe_handle_stroke,
    headset_report,
    put_head,
    remote_controller,
    start_vr,
)

from vr import read_recording
from vr.monado import MonadoService
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live

FRAMES = 60  # 3 s at the null compositor's 20 Hz: the stroke starts well before the end


def test_live_headset_loop_renders_frames_with_overlays(
    monado: MonadoService, tmp_path: Path
) -> None:
    vr = start_vr(monado, tmp_path, "--frames", str(FRAMES), "--eye-size", "96")
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live(timeout=120.0)
        stroke = axe_handle_stroke(offset=(0.0, 0.0, 0.1))
        for point in stroke:  # a stroke in progress (never released) while frames are drawn
            remote.send_controller("right", remote_controller(point, trigger=0.9))
            time.sleep(0.2 * HOLD)
        code, _out, err, summary = vr.wait(timeout=300.0)  # ends itself after FRAMES frames
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    assert summary["frames"] == FRAMES
    assert summary["graphics"] == "egl"  # auto with no X display
    assert summary["rendered"] >= 20, summary["rendered"]
    overlays = summary["overlays_per_frame"]
    assert len(overlays) == FRAMES and min(overlays) > 0, overlays
    assert max(overlays) > min(overlays), "the stroke being drawn (and its live match) showed up"
    assert summary["frame_time_p50"] > 0 and summary["frame_time_p95"] >= summary["frame_time_p50"]
    recording = read_recording(vr.recording)
    assert recording.header.meta["headset_view"] is True
    assert recording.header.meta["graphics"] == "egl"
    assert any(getattr(e, "trigger", 0.0) > 0.8 for e in recording.events)
    print(f"headset: {headset_report(summary)}")
