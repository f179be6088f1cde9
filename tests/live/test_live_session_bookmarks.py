"""Bookmarks live: ticks drawn on the axe scene's "poses" canvas through Monado's remote
driver -> OpenXR -> `squidgets3d vr` become bookmarks, a stroke across them a chain, and the
session autosaved beside the recording holds them; the recording replays to the same board.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from live_session_cli import draw_stroke, put_head, start_vr

import scenes
from squidgets3d.bookmarks import Canvas
from squidgets3d.engine import Session
from squidgets3d.persistence import read_session_file
from vr import read_recording
from vr.monado import MonadoService
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live


def on_canvas(uv: list[list[float]], n: int) -> np.ndarray:
    """`n` points along the polyline `uv` [m] in the poses canvas's plane, 1 cm in front."""
    canvas = Canvas.from_spec(scenes.load("axe_chopper").definition.canvases[0])
    corners = np.asarray(uv, dtype=float)
    t = np.linspace(0.0, len(corners) - 1.0, n)
    i = np.minimum(t.astype(int), len(corners) - 2)
    pts = corners[i] + (t - i)[:, None] * (corners[i + 1] - corners[i])
    return canvas.from_plane(pts) + 0.01 * canvas.normal


def test_live_ticks_become_bookmarks_chained_and_autosaved(
    monado: MonadoService, tmp_path: Path
) -> None:
    ticks = [on_canvas([[u - 0.02, -0.03], [u + 0.03, 0.04]], 12) for u in (-0.12, 0.08)]
    across = on_canvas([[-0.2, 0.0], [0.2, 0.0]], 30)
    vr = start_vr(monado, tmp_path, "--headless-input")
    with RemoteDriverClient(monado.port) as remote:
        put_head(remote)
        vr.wait_live()
        for stroke in (*ticks, across):
            draw_stroke(remote, vr, stroke)
    code, out, err, summary = vr.finish()
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    kinds = [(r["kind"], r["curve"]) for r in summary["records"]]
    assert kinds == [
        ("bookmark", "bookmark:bookmark_1"),
        ("bookmark", "bookmark:bookmark_2"),
        ("chain", "chain:chain_1"),
    ], kinds
    saved_path = vr.recording.with_name(vr.recording.stem + ".session.json")
    assert saved_path.is_file() and str(saved_path) in out
    saved = read_session_file(saved_path)
    assert [b.name for b in saved.state.board.bookmarks] == ["bookmark_1", "bookmark_2"]
    assert saved.state.board.chain("chain_1").bookmarks == ("bookmark_1", "bookmark_2")
    assert len(saved.done) == 3
    # the recording replays to the very board and pose that was autosaved
    recording = read_recording(vr.recording)
    session = Session(scenes.load(recording.header.scene))
    session.feed_all(recording.events)
    assert session.state.same_as(saved.state)
    print(
        f"live bookmarks: {len(ticks)} ticks and a chain through OpenXR; autosaved "
        f"{saved_path.name} ({saved_path.stat().st_size} bytes) equals the replayed state"
    )
