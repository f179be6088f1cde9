"""`squidgets3d desktop` under Xvfb, driven with real X events (xdotool): a stroke drawn with
the mouse over the axe head's silhouette moves the axe, and the window's recording replays
to the same curve and joint values; orbit, next candidate, undo, frames and GL errors."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from window_driver import DesktopProcess, to_pixels, view_of

import scenes
from squidgets3d.curves import abstraction_curves, rig_curves
from squidgets3d.desktop import DesktopWindow, WindowNotOpen, moving_bodies, surface_hit
from squidgets3d.engine import Session, rig_body_attributes
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from vr import read_recording

AXE_HEAD = "axe_head_centre"
RISE = np.array([0.0, 0.0, 0.06])  # [m] the stroke is the axe head's outline, this much higher
# The camera the window starts with: from the left front, where nothing of the character is
# above the axe head on the screen (from the default view the hands are, and the stroke's
# samples would lie on them).
EYE, LOOK_AT = "0.45,-1.6,1.5", "0.6,0.0,0.9"


def axe_head(qpos: object) -> np.ndarray:
    scene = scenes.load("axe_chopper")
    scene.data.qpos[:] = np.asarray(qpos, dtype=float)
    mujoco.mj_kinematics(scene.model, scene.data)
    return scene.data.site(AXE_HEAD).xpos.copy()


def axe_head_silhouette(eye: np.ndarray, n: int = 30) -> tuple[np.ndarray, str]:
    """World points (n, 3) along the axe head's silhouette seen from `eye` (the axe
    silhouette nearest the head centre, its part within 15 cm of it), and its name."""
    scene = scenes.load("axe_chopper")
    centre = scene.data.site(AXE_HEAD).xpos.copy()
    curves = [
        c
        for c in abstraction_curves(scene, eye, attributes=rig_body_attributes(scene))
        if c.name.startswith("silhouette:axe")
    ]

    def spread(curve: object) -> float:
        pts = curve.world_points(scene.data)  # type: ignore[attr-defined]
        return float(np.mean(np.linalg.norm(pts - centre, axis=1)))

    best = min(curves, key=spread)
    world = best.world_points(scene.data)
    world = world[np.linalg.norm(world - centre, axis=1) < 0.15]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(world, axis=0), axis=1))])
    s = np.linspace(0.0, arc[-1], n)
    return np.stack([np.interp(s, arc, world[:, i]) for i in range(3)], axis=1), best.name


def ambiguous_click(state: dict) -> np.ndarray:
    """(1, 3) [m] a point on a rig curve where a click, lifted as the window lifts it (the
    surface under that pixel, seen with the window's camera), selects a curve with an
    alternate: found by clicking rig-curve points in a session of our own."""
    scene = scenes.load("axe_chopper")
    model, data = scene.model, scene.data
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = state["camera"]["lookat"]
    camera.distance = state["camera"]["distance"]
    camera.azimuth, camera.elevation = state["camera"]["azimuth"], state["camera"]["elevation"]
    option, mjv = mujoco.MjvOption(), mujoco.MjvScene(model, maxgeom=2000)
    mujoco.mjv_updateScene(model, data, option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, mjv)
    view = view_of(state)
    session = Session(scene)
    session.feed(HeadSample(0.0, Pose(view.eye)))
    t = 0.1
    for curve in rig_curves(scene):
        points = curve.world_points(data)
        for fraction in (0.2, 0.4, 0.5, 0.6, 0.8):
            point = points[int(fraction * (len(points) - 1))]
            relx, rely = view.project(point[None, :])[0]
            hit = surface_hit(model, data, option, mjv, view.aspect, relx, rely,
                              moving_bodies(model))  # fmt: skip
            if hit is None:
                continue
            session.feed(ControllerSample(t, "right", Pose(hit), trigger=1.0))
            records = session.feed(ControllerSample(t + 0.05, "right", Pose(hit)))
            session.feed(ActionEvent(t + 0.1, "deselect"))
            t += 0.2
            if records and records[0].kind == "select" and records[0].alternates:
                return point[None, :]
    raise AssertionError("no rig-curve point gives a click with alternates from this view")


def before_eye(camera: dict) -> list[float]:
    """The eye [m] of a free camera given as the state file's `camera`."""
    from squidgets3d.rendering import CameraSpec

    spec = CameraSpec(tuple(camera["lookat"]), camera["distance"], camera["azimuth"],
                      camera["elevation"])  # fmt: skip
    return spec.eye.tolist()


def test_mouse_stroke_moves_the_axe_and_the_recording_replays(
    xdisplay: str, tmp_path: Path
) -> None:
    window = DesktopProcess(xdisplay, tmp_path, "--eye", EYE, "--look-at", LOOK_AT)
    try:
        state = window.wait_ready()
        start_qpos = np.array(state["qpos"])
        outline, name = axe_head_silhouette(np.array(state["view"]["eye"]))
        window.drag(1, to_pixels(state, outline + RISE))
        state = window.wait(lambda s: s["records"] >= 1, "the one-stroke edit")
        assert state["last_record"] == {"kind": "one_stroke", "curve": name}, state
        assert state["selected"] == name  # kept selected for "next candidate"
        edited = np.array(state["qpos"])
        start, moved = axe_head(start_qpos), axe_head(edited)
        assert moved[2] - start[2] > 0.03, ("the axe head rose toward the stroke", start, moved)
        target = start + RISE
        assert np.linalg.norm(moved - target) < 0.5 * np.linalg.norm(start - target)

        # undo: back to the pose before the stroke
        window.key("ctrl+z")
        state = window.wait(lambda s: s["records"] >= 2, "the undo")
        assert state["last_record"] == {"kind": "undo", "curve": None}
        assert np.array_equal(np.array(state["qpos"]), start_qpos)

        # a click where the match is ambiguous selects one curve, "next candidate" another
        window.drag(1, to_pixels(state, ambiguous_click(state)))
        state = window.wait(lambda s: s["records"] >= 3, "the click's selection")
        assert state["last_record"]["kind"] == "select", state["last_record"]
        picked = state["last_record"]["curve"]
        assert state["selected"] == picked
        assert state["alternates"], "the click keeps alternates"
        window.key("n")
        state = window.wait(lambda s: s["records"] >= 4, "the next candidate")
        assert state["last_record"]["kind"] == "select", state["last_record"]
        assert state["last_record"]["curve"] not in (None, picked)
        assert state["selected"] == state["last_record"]["curve"]
        assert np.array_equal(np.array(state["qpos"]), start_qpos)  # selecting moves nothing

        # orbit: right-drag turns the camera about its look-at point
        before = state["camera"]
        window.drag(3, [(900, 400), (940, 390), (980, 380), (1020, 370)])
        state = window.wait(lambda s: s["camera"]["azimuth"] != before["azimuth"], "the orbit")
        assert state["camera"]["elevation"] != before["elevation"]
        assert state["camera"]["lookat"] == before["lookat"]
        assert state["view"]["eye"] != before_eye(before)
    finally:
        code, _out, err, summary = window.finish()
    assert code == 0, err
    assert "Traceback" not in err
    assert summary["frames"] >= 30
    assert summary["gl_errors"] == [], summary["gl_errors"]
    kinds = [r["kind"] for r in summary["records"]]
    assert kinds == ["one_stroke", "undo", "select", "select"], kinds

    recording = read_recording(window.recording)
    assert recording.header.profile == "desktop"
    assert recording.header.device == "desktop mouse"
    assert len(recording.events) == summary["events"]
    session = Session(scenes.load(recording.header.scene))
    replayed = session.feed_all(recording.events)
    assert [(r.kind, r.curve) for r in replayed] == [
        (r["kind"], r["curve"]) for r in summary["records"]
    ]
    assert replayed[0].curve == name
    assert np.allclose(replayed[0].qpos_after, edited, rtol=0, atol=1e-9)
    assert replayed[3].curve == state["selected"]
    assert np.allclose(session.qpos, np.asarray(summary["final_qpos"]), rtol=0, atol=1e-9)


def test_without_a_display_one_clear_line(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    record = tmp_path / "never.jsonl"
    done = subprocess.run(
        [sys.executable, "-m", "squidgets3d", "desktop", "--record", str(record)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("squidgets3d desktop: error: no display"), lines[0]
    assert "Traceback" not in done.stderr
    assert not record.exists()


def test_replay_watch_plays_a_recording_in_the_window(xdisplay: str) -> None:
    path = (
        Path(scenes.__file__).parent
        / "axe_chopper"
        / "recordings"
        / "one_stroke_axe_onto_log.jsonl"
    )
    recording = read_recording(path)
    session = Session(scenes.load(recording.header.scene))
    expected = [r for r in session.feed_all(recording.events) if r.curve]
    env = dict(os.environ, DISPLAY=xdisplay)
    env.pop("MUJOCO_GL", None)
    env.pop("PYOPENGL_PLATFORM", None)
    done = subprocess.run(
        [sys.executable, "-m", "squidgets3d", "replay", str(path), "--watch", "--speed", "4",
         "--exit-at-end"],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    n = len(recording.events)
    assert f": {n}/{n} events" in done.stdout, done.stdout
    assert f"last curve {expected[-1].curve} ({expected[-1].kind})" in done.stdout, done.stdout


def test_select_drag_with_ctrl_and_the_left_button(xdisplay: str, tmp_path: Path) -> None:
    window = DesktopProcess(
        xdisplay, tmp_path, "--eye", EYE, "--look-at", LOOK_AT, "--workflow", "select_drag"
    )
    try:
        state = window.wait_ready()
        start_qpos = np.array(state["qpos"])
        outline, name = axe_head_silhouette(np.array(state["view"]["eye"]))
        window.drag(1, to_pixels(state, outline))  # over the outline itself: select it
        state = window.wait(lambda s: s["records"] >= 1, "the selection")
        assert state["last_record"] == {"kind": "select", "curve": name}, state["last_record"]
        # Ctrl + left drag from the axe head 8 cm straight up, on the view plane through it
        head = axe_head(start_qpos)
        path = head + np.linspace(0.0, 0.08, 15)[:, None] * np.array([0.0, 0.0, 1.0])
        window.drag(1, to_pixels(state, path), ctrl=True)
        state = window.wait(lambda s: s["records"] >= 2, "the drag")
        assert state["last_record"] == {"kind": "drag", "curve": name}, state["last_record"]
        moved = axe_head(state["qpos"])
        assert moved[2] - head[2] > 0.03, ("the axe head rose with the drag", head, moved)
        # K: a bookmark canvas for the selected curve (an engine action, recorded)
        window.key("k")
        state = window.wait(lambda s: s["records"] >= 3, "the canvas")
        assert state["last_record"]["kind"] == "canvas", state["last_record"]
        # S saves the pose as an MJCF keyframe, E exports the session and the poses
        window.key("s")
        keys = tmp_path / "desktop_keyframes.xml"
        window.wait(lambda s: keys.exists(), "the keyframe file")
        window.key("e")
        session_file = tmp_path / "desktop.session.json"
        window.wait(lambda s: "desktop_now" in keys.read_text(), "the export")
        assert session_file.exists()
    finally:
        code, _out, err, summary = window.finish()
    assert code == 0, err
    recording = read_recording(window.recording)
    session = Session(scenes.load(recording.header.scene))
    replayed = session.feed_all(recording.events)
    assert [r.kind for r in replayed] == ["select", "drag", "canvas"]
    assert [r.curve for r in replayed[:2]] == [name, name]
    from squidgets3d.replay import read_keyframes

    saved = read_keyframes(tmp_path / "desktop_keyframes.xml", session.model)
    assert [key[0] for key in saved] == ["desktop_1", "desktop_now"]
    assert np.allclose(saved[0][2], session.qpos, rtol=0, atol=1e-9)
    assert np.allclose(session.qpos, np.asarray(summary["final_qpos"]), rtol=0, atol=1e-9)


_OPEN_CLOSE_POLL = """
import scenes
from squidgets3d.desktop import DesktopWindow, WindowNotOpen

window = DesktopWindow(scenes.load("axe_chopper").model, width=320, height=240).open()
window.poll()  # open: the call works
window.close()
for call in (window.poll, window.swap, window.request_close, window.framebuffer):
    try:
        call()
    except WindowNotOpen as exc:
        print(f"{call.__name__}: {exc}")
"""


def test_a_window_not_open_says_so(xdisplay: str) -> None:
    """Per-frame calls before `open` and after `close` raise `WindowNotOpen` (they raised
    AttributeError on None: mypy's union-attr, silenced by ignores before issue 16). The
    window opens in a process of its own, as the app's tests run it: GLFW in this one could
    meet the GL state earlier tests left."""
    never = DesktopWindow(scenes.load("axe_chopper").model, width=320, height=240)
    with pytest.raises(WindowNotOpen, match="not open"):
        never.poll()
    done = subprocess.run(
        [sys.executable, "-c", _OPEN_CLOSE_POLL],
        env={**os.environ, "DISPLAY": xdisplay},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    said = "the desktop window is not open: open() it first (a closed one stays closed)"
    assert done.stdout.splitlines() == [
        f"{name}: {said}" for name in ("poll", "swap", "request_close", "framebuffer")
    ], done.stderr
