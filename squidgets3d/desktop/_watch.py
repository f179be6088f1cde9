"""`replay --watch`: a recording played back in the desktop window at its recorded speed.

The recording's events are fed, in order, to a `Session` on the recording's scene when the
wall clock reaches their time (a slow edit delays the events after it, never reorders them),
and each frame draws what the session shows, as the desktop session drew it. The camera
follows the recorded head (the desktop's camera, or the headset) until the viewer moves
it (right drag, scroll; Home follows again). Space pauses, Q or closing the window ends.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from squidgets3d.desktop._camera import CameraController
from squidgets3d.desktop._files import write_json_atomically
from squidgets3d.desktop._input import EventClock
from squidgets3d.desktop._view import SceneView, highlights_in_front
from squidgets3d.desktop._window import CursorMove, DesktopWindow, KeyPress, MouseButton, Scroll
from squidgets3d.engine import EditRecord, Session
from squidgets3d.events import HeadSample
from squidgets3d.overlays import StrokeShadow, snapshot
from squidgets3d.recording import read_recording
from squidgets3d.rendering import CameraSpec, camera_looking_from, default_camera
from squidgets3d.replay import recording_scene


@dataclass
class WatchSummary:
    """What a watched playback did."""

    recording: Path
    events: int = 0
    fed: int = 0
    frames: int = 0
    frame_times: list[float] = field(default_factory=list)
    records: list[EditRecord] = field(default_factory=list)
    final_qpos: np.ndarray | None = None
    finished: bool = False


def watch_recording(
    path: str | os.PathLike[str],
    *,
    size: tuple[int, int] = (1280, 720),
    speed: float = 1.0,
    frames: int | None = None,
    exit_at_end: bool = False,
    state_file: Path | None = None,
    vsync: bool = True,
    mjcf: str | os.PathLike[str] | None = None,
    sidecar: str | os.PathLike[str] | None = None,
) -> WatchSummary:
    """Play the recording at `path` in a window at `speed` x its recorded speed; returns when
    the window is closed, Q is pressed, `frames` frames ran or (with `exit_at_end`) the
    last event has been fed. The scene is the one `replay` uses: `mjcf` (with `sidecar`),
    else the header meta's `mjcf` (what `vr --mjcf` and `desktop --mjcf` record), else the
    registered scene the header names. Raises `DisplayUnavailable` without a display."""
    rec = read_recording(path)  # validated completely before a window opens
    scene = recording_scene(rec, mjcf, sidecar)
    keyframe = rec.header.meta.get("keyframe")
    if isinstance(keyframe, str):
        scene.reset(keyframe)
    session = Session(scene)
    events = list(rec.events)
    summary = WatchSummary(recording=Path(path), events=len(events))
    home = default_camera(scene)
    with DesktopWindow(scene.model, width=size[0], height=size[1], title="squidgets3d replay",
                       vsync=vsync) as window:  # fmt: skip
        camera = CameraController(scene.model, home)
        view = SceneView(scene.model)
        shadow = StrokeShadow(session.hands)
        clock = EventClock()
        follow, paused, paused_at, offset = True, False, 0.0, 0.0
        drag: Literal["rotate", "pan"] | None = None
        cursor = (0.0, 0.0)
        stop = False
        while not stop and not window.should_close:
            if frames is not None and summary.frames >= frames:
                break
            start = time.perf_counter()
            for raw in window.poll():
                if isinstance(raw, KeyPress):
                    if raw.name == "q":
                        stop = True
                    elif raw.name == "space":
                        paused = not paused
                        if paused:
                            paused_at = clock.now()
                        else:
                            offset += clock.now() - paused_at
                    elif raw.name == "home":
                        follow = True
                        camera.reset()
                elif isinstance(raw, MouseButton) and raw.button != "left":
                    drag = ("pan" if raw.button == "middle" or raw.shift else "rotate") if (
                        raw.pressed
                    ) else None  # fmt: skip
                elif isinstance(raw, CursorMove):
                    if drag is not None:
                        height = max(1, window.window_size()[1])
                        camera.move(
                            drag, (raw.x - cursor[0]) / height, (raw.y - cursor[1]) / height
                        )
                        follow = False
                    cursor = (raw.x, raw.y)
                elif isinstance(raw, Scroll):
                    camera.zoom(raw.steps)
                    follow = False
            now = (paused_at if paused else clock.now()) - offset
            while summary.fed < len(events) and events[summary.fed].time <= now * speed:
                event = events[summary.fed]
                shadow.feed(event)
                summary.records.extend(session.feed(event))
                summary.fed += 1
                if follow and isinstance(event, HeadSample) and event.tracking_valid:
                    camera.set(_camera_from_head(event, camera.spec.distance))
            summary.finished = summary.fed == len(events)
            viewport = window.framebuffer()
            view.update(session.data, camera.camera)
            content = snapshot(session, shadow, frame_note=_progress(summary, now))
            assert window.context is not None
            banner = "paused" if paused else ("end" if summary.finished else "")
            eye = view.frame(viewport).eye
            view.draw(window.context, viewport, highlights_in_front(content, eye), banner=banner)
            window.check_gl()
            window.swap()
            summary.frames += 1
            summary.frame_times.append(time.perf_counter() - start)
            if state_file is not None:
                _write_state(state_file, summary, session)
            if exit_at_end and summary.finished:
                break
    summary.final_qpos = session.qpos
    return summary


def _camera_from_head(event: HeadSample, distance: float) -> CameraSpec:
    """A free camera at the head, looking along its forward axis (local +y)."""
    w, x, y, z = event.pose.orientation
    forward = np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])
    eye = np.asarray(event.pose.position)
    return camera_looking_from(eye, eye + forward * distance)


def _progress(summary: WatchSummary, now: float) -> str:
    return f"t {now:.1f} s, event {summary.fed}/{summary.events}"


def _write_state(path: Path, summary: WatchSummary, session: Session) -> None:
    last = summary.records[-1] if summary.records else None
    state = {
        "frames": summary.frames,
        "fed": summary.fed,
        "events": summary.events,
        "finished": summary.finished,
        "selected": session.feedback.selected,
        "last_record": None if last is None else {"kind": last.kind, "curve": last.curve},
        "qpos": session.data.qpos.tolist(),
    }
    write_json_atomically(path, state)
