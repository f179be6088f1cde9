"""Select-drag driven live: a stroke selects the axe, the grip (squeeze) drags it, and the
recording the live session wrote replays to the same pose."""

from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np
import pytest
from live_session_cli import (
    HOLD,
    axe_handle_stroke,
    draw_stroke,
    near,
    put_head,
    remote_controller,
    start_vr,
)

import scenes
from squidgets3d.engine import Session
from vr import read_recording
from vr.monado import MonadoService
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live

LIFT = np.array([0.0, 0.0, 0.08])  # [m] the drag raises the controller this much


def axe_head(qpos: np.ndarray) -> np.ndarray:
    scene = scenes.load("axe_chopper")
    scene.data.qpos[:] = qpos
    mujoco.mj_kinematics(scene.model, scene.data)
    return scene.data.site("axe_head_centre").xpos.copy()


def test_live_select_drag_with_the_grip_button(monado: MonadoService, tmp_path: Path) -> None:
    stroke = axe_handle_stroke(offset=(0.0, 0.0, 0.0))  # over the axe: selects it
    vr = start_vr(monado, tmp_path, "--headless-input", "--workflow", "select_drag")
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live()
        draw_stroke(remote, vr, stroke)
        hold = stroke[-1]
        remote.send_controller("right", remote_controller(hold, squeeze=0.9))
        vr.wait_recorded(
            "the squeeze", lambda e: e.get("squeeze", 0.0) > 0.8 and near(e, hold), timeout=60
        )
        path = hold + np.linspace(0.0, 1.0, 16)[1:, None] * LIFT
        for point in path:
            remote.send_controller("right", remote_controller(point, squeeze=0.9))
            time.sleep(HOLD)
        vr.wait_recorded(
            "the drag's end point", lambda e: e.get("squeeze", 0.0) > 0.8 and near(e, path[-1])
        )
        remote.send_controller("right", remote_controller(path[-1], squeeze=0.0))
        vr.wait_recorded("the squeeze release", lambda e: near(e, path[-1]) and e["squeeze"] < 0.1)
    code, _out, err, summary = vr.finish()
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    kinds = [(r["kind"], r["curve"]) for r in summary["records"]]
    assert kinds[0][0] == "select" and "axe" in kinds[0][1], kinds
    drags = [r for r in summary["records"] if r["kind"] == "drag"]
    assert len(drags) == 1 and drags[0]["workflow"] == "select_drag", kinds
    assert summary["drag_updates"] >= 5, summary["drag_updates"]

    start = scenes.load("axe_chopper").data.site("axe_head_centre").xpos.copy()
    moved = axe_head(np.asarray(summary["final_qpos"]))
    rise = moved[2] - start[2]
    assert rise > 0.5 * LIFT[2], (start, moved)

    recording = read_recording(vr.recording)
    session = Session(scenes.load("axe_chopper"))
    replayed = session.feed_all(recording.events)
    assert [(r.kind, r.curve) for r in replayed] == kinds
    assert np.array_equal(session.qpos, np.asarray(summary["final_qpos"]))
    print(
        f"live drag: {summary['drag_updates']} drag updates, axe head rose {rise:.4f} m for a "
        f"{LIFT[2]} m lift, sample-to-edit p50 {1000 * summary['drag_latency_p50']:.1f} ms, "
        f"p95 {1000 * summary['drag_latency_p95']:.1f} ms; replay identical"
    )
