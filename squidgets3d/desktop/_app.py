"""The desktop session: the frame loop that turns the window's input into engine events.

`DesktopApp` owns a `Session` (the engine's defaults, as in live VR), a `RecordingWriter`
(format v1, crash-safe: each event is written as the engine takes it, line by line), the
window, the camera and the stroke lifter. Each frame: read the window's input, turn it into events
(mouse samples lifted to 3D, the camera as the head, keys as actions), write each event and
feed the very same object to `Session.feed`, then draw. Replaying the recording
(`squidgets3d replay FILE`) therefore runs exactly what the window ran. The engine runs on
its own thread (`_engine.EngineThread`): the frame thread queues each event and draws the
engine's latest published view (pose, curves, overlays, status), so a one-stroke edit
(matching and the trial solves, ~0.05-0.1 s on the axe) or new curves for a new eye never
hold up a frame; the edit appears on a later one. Picking and stroke lifting read the
view's pose through the window's own `MjData`, never the session's.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.desktop._camera import CameraController, CameraMotion, head_pose
from squidgets3d.desktop._engine import EngineThread, EngineView, status_now
from squidgets3d.desktop._files import (
    camera_json,
    view_json,
    write_json_atomically,
    write_keyframes,
)
from squidgets3d.desktop._input import (
    ENGINE_COMMANDS,
    Command,
    EventClock,
    MouseHand,
    action_events,
    command_for_key,
    head_sample,
    help_lines,
)
from squidgets3d.desktop._lift import StrokeLifter, ViewFrame, nearest_to_ray, on_view_plane
from squidgets3d.desktop._pick import moving_bodies, surface_hit
from squidgets3d.desktop._summary import DesktopSummary
from squidgets3d.desktop._view import SceneView, highlights_in_front
from squidgets3d.desktop._window import (
    CursorMove,
    DesktopWindow,
    KeyPress,
    MouseButton,
    Scroll,
    WindowInput,
)
from squidgets3d.engine import Session, warm_up
from squidgets3d.events import ControllerSample, InputEvent, Pose
from squidgets3d.overlays import DRAWN_POINTS, FrameContent, StrokeShadow
from squidgets3d.recording import RecordingHeader, RecordingWriter
from squidgets3d.rendering import CameraSpec, default_camera

logger = logging.getLogger(__name__)

DEVICE = "desktop mouse"
PROFILE = "desktop"
CURVE_KINDS = ("abstraction", "rig", "bookmark")
STATE_EVERY = 10  # frames between state-file writes when only the frame count changed


class DesktopApp:
    """One interactive desktop session on `scene` (see the module docstring).

    Args:
        scene: the loaded scene (its pose is edited in place by the session).
        scene_name: what the recording's header names (a registered scene's name).
        recording: the recording to write (refused if it exists).
        window: an unopened `DesktopWindow` (opened by `run`).
        session: the engine (default: `Session(scene)`, autosaving next to the recording).
        camera: the starting view (default: `default_camera(scene)`, the engine's default eye).
        meta: extra header metadata.
        state_file: a JSON file rewritten (atomically) as the session changes: camera, view
            frame, selection, records, pose, frames; for scripts and tests.
    """

    def __init__(
        self,
        scene: Scene,
        scene_name: str,
        recording: Path,
        window: DesktopWindow,
        *,
        session: Session | None = None,
        camera: CameraSpec | None = None,
        meta: dict[str, object] | None = None,
        state_file: Path | None = None,
    ) -> None:
        self.scene = scene
        self.session = session if session is not None else Session(scene)
        self.window = window
        self.home = camera if camera is not None else default_camera(scene)
        self.camera = CameraController(scene.model, self.home)
        self.view = SceneView(scene.model)
        self.lifter = StrokeLifter()
        self.hand = MouseHand()
        self.shadow = StrokeShadow(self.session.hands)
        self.clock = EventClock()
        self.accept = moving_bodies(scene.model)
        self.kinds: set[str] = set(CURVE_KINDS)
        self.points_per_curve = DRAWN_POINTS
        self.show_help = False
        self.message = ""
        self.keyframe_index = 0
        self.saved_poses: list[tuple[str, np.ndarray]] = []
        self.state_file = state_file
        self.summary = DesktopSummary(recording=Path(recording))
        self.summary.session_file = self.session.autosave
        # the window's own copy of the pose it draws (picking, lifting, the scene's geoms)
        self.data = mujoco.MjData(scene.model)
        self._drawn_qpos: np.ndarray | None = None
        self._refusals = 0
        self._camera_drag: CameraMotion | None = None
        self._cursor = (0.0, 0.0)
        self._head_changes = -1
        self._drag_anchor: np.ndarray | None = None
        self._frame_view: ViewFrame | None = None
        self._stop = False
        self._state_written: dict[str, object] = {}
        self._redrawn: tuple[frozenset[str], int] = (frozenset(self.kinds), self.points_per_curve)
        header_meta: dict[str, object] = {
            "source": "squidgets3d desktop",
            "window": list(window.size),
            "camera": camera_json(self.home),
            **(meta or {}),
        }
        Path(recording).parent.mkdir(parents=True, exist_ok=True)
        self.writer = RecordingWriter(
            recording,
            RecordingHeader(scene=scene_name, profile=PROFILE, device=DEVICE, meta=header_meta),
        )
        # the kernels compile now, not when the first stroke ends (seconds, once a machine)
        logger.info("matcher and solve ready in %.2f s", warm_up())
        self.engine = EngineThread(
            self.session,
            self.writer,
            self.summary,
            kinds=self.kinds,
            points_per_curve=self.points_per_curve,
        )
        self._sync_pose()

    # ------------------------------------------------------------------ events
    def emit(self, event: InputEvent, *, released_at: float | None = None) -> None:
        """Queue `event` for the session; the engine thread feeds it and writes the same
        object to the recording.

        An event the engine refuses (`InputError`: it changed nothing, e.g. a bookmark
        canvas with nothing selected) is shown on the status line and not recorded, so the
        recording replays to the same session; anything else is recorded before it is
        raised (on the frame thread's next call), so the recording holds what led to a
        failure. `released_at`: the perf_counter time of the button release this event
        ends (its edit's latency is measured from it)."""
        self.engine.submit(event, released_at=released_at)
        self.shadow.feed(event)  # the stroke is drawn at once, before the engine takes it

    @property
    def shown(self) -> EngineView:
        """The engine's latest published view: what this frame draws and reads."""
        return self.engine.view

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Wait until the engine has taken every queued event (True), or `timeout` [s]."""
        done = self.engine.wait_idle(timeout)
        self._sync_pose()
        return done

    def _sync_pose(self) -> None:
        """Bring the window's `data` to the shown pose (kinematics only when it changed)."""
        qpos = self.shown.qpos
        if self._drawn_qpos is None or not np.array_equal(qpos, self._drawn_qpos):
            self.data.qpos[:] = qpos
            mujoco.mj_kinematics(self.scene.model, self.data)
            self._drawn_qpos = qpos

    def stop(self) -> None:
        """End the loop after this frame (signal handlers call this)."""
        self._stop = True

    def _rel(self, x: float, y: float) -> tuple[float, float]:
        w, h = self.window.window_size()
        return x / max(1, w), 1.0 - y / max(1, h)

    def _pose_at(self, x: float, y: float) -> Pose:
        """The lifted 3D sample under window point (x, y), oriented like the camera."""
        view = self._current_view()
        relx, rely = self._rel(x, y)
        aspect = view.aspect
        if self._drag_anchor is not None:  # a drag (from its press on): the grab plane
            origin, direction = view.ray(relx, rely)
            point = on_view_plane(origin, direction, view.forward, self._drag_anchor)
        else:
            hit = surface_hit(
                self.scene.model,
                self.data,
                self.view.option,
                self.view.scene,
                aspect,
                relx,
                rely,
                self.accept,
            )
            point = self.lifter.lift(
                view,
                relx,
                rely,
                hit=hit,
                curves=self._curves_world(),
                fallback=np.asarray(self.camera.spec.lookat),
            )
        return Pose(point, head_pose(view.eye, view.forward, view.up).orientation)

    def _curves_world(self, selected_only: bool = False) -> list[np.ndarray]:
        """World points (n_i, 3) of the selectable curves (or of the selected one), as shown."""
        shown = self.shown
        if selected_only:
            return shown.curve_points(shown.feedback.selected)
        return list(shown.curves)

    def _current_view(self) -> ViewFrame:
        if self._frame_view is None:
            self.view.update(self.data, self.camera.camera)
            self._frame_view = self.view.frame(self.window.framebuffer())
        return self._frame_view

    def handle(self, raw: WindowInput) -> None:
        """One input from the window: a stroke sample, a camera motion or a key."""
        if isinstance(raw, CursorMove):
            px, py = self._cursor
            self._cursor = (raw.x, raw.y)
            if self._camera_drag is not None:
                height = max(1, self.window.window_size()[1])
                self.camera.move(
                    self._camera_drag,
                    (raw.x - px) / height,
                    (raw.y - py) / height,
                )
                self._frame_view = None
            elif self.hand.held:
                t = self.clock.stamp("right", self.clock.since_start(raw.time))
                sample = self.hand.move(t, self._pose_at(raw.x, raw.y))
                if sample is not None:
                    self.emit(sample)
        elif isinstance(raw, MouseButton):
            self._button(raw)
        elif isinstance(raw, Scroll):
            if not self.hand.held:
                self.camera.zoom(raw.steps)
                self._frame_view = None
        elif isinstance(raw, KeyPress):
            command = command_for_key(raw.name, ctrl=raw.ctrl, shift=raw.shift)
            if command is not None:
                self.command(command, self.clock.since_start(raw.time))

    def _button(self, raw: MouseButton) -> None:
        t_rel = self.clock.since_start(raw.time)
        if raw.button == "left":
            if raw.pressed and not self.hand.held and self._camera_drag is None:
                mode: Literal["stroke", "drag"] = "drag" if raw.ctrl else "stroke"
                self.lifter.begin()
                self._drag_anchor = None
                if mode == "drag":
                    self._drag_anchor = self._grab_point(*self._cursor)
                t = self.clock.stamp("right", t_rel)
                self.emit(self.hand.press(t, self._pose_at(*self._cursor), mode))
            elif not raw.pressed and self.hand.held:
                t = self.clock.stamp("right", t_rel)
                sample = self.hand.release(t)
                self._drag_anchor = None
                if sample is not None:
                    self.emit(sample, released_at=raw.time)
            return
        if raw.pressed and self._camera_drag is None and not self.hand.held:
            if raw.button == "middle" or (raw.shift and raw.button == "right"):
                self._camera_drag = "pan"
            else:
                self._camera_drag = "rotate_horizontal" if raw.shift else "rotate"
        elif not raw.pressed:
            self._camera_drag = None

    def _grab_point(self, x: float, y: float) -> np.ndarray:
        """Where a drag takes hold: the surface under the cursor, else the selected curve's
        point nearest to the ray, else the look-at point; the drag moves on the view plane
        through it."""
        view = self._current_view()
        relx, rely = self._rel(x, y)
        hit = surface_hit(
            self.scene.model,
            self.data,
            self.view.option,
            self.view.scene,
            view.aspect,
            relx,
            rely,
            self.accept,
        )
        if hit is not None:
            return hit
        origin, direction = view.ray(relx, rely)
        selected = self._curves_world(selected_only=True)
        near = nearest_to_ray(origin, direction, selected[0]) if selected else None
        return near if near is not None else np.asarray(self.camera.spec.lookat, dtype=float)

    def command(self, command: Command, at: float) -> None:
        """A key's command: engine commands become recorded actions; the rest is the view."""
        shown = self.shown
        if command in ENGINE_COMMANDS:
            if self.hand.held:
                return  # no mode switch mid-stroke
            names = list(shown.canvases)
            keyframes = list(self.scene.keyframe_names)
            events = action_events(
                command,
                self.clock.stamp("action", at),
                workflow=shown.feedback.workflow,
                canvases=names,
                keyframes=keyframes,
                keyframe_index=self.keyframe_index,
            )
            if command == "next_keyframe":
                self.keyframe_index += 1
            for event in events:
                self.emit(event)
            self.message = command.replace("_", " ")
            return
        if command in ("toggle_abstraction", "toggle_rig", "toggle_board"):
            kind = {"toggle_abstraction": "abstraction", "toggle_rig": "rig"}.get(
                command, "bookmark"
            )
            self.kinds ^= {kind}
            self.message = f"{kind} curves {'shown' if kind in self.kinds else 'hidden'}"
            self._redraw()
        elif command == "reset_camera":
            self.camera.reset()
            self._frame_view = None
        elif command == "help":
            self.show_help = not self.show_help
        elif command == "save_keyframe":
            self.saved_poses.append((f"desktop_{len(self.saved_poses) + 1}", shown.qpos.copy()))
            path = self._write_keyframes()
            self.message = f"keyframe saved: {path.name}"
        elif command == "export":
            self.message = "exporting..."
            self.engine.call(lambda _session: self.export(), self._exported)
        elif command == "quit":
            self._stop = True

    def _stem(self) -> Path:
        rec = self.summary.recording
        return rec.with_name(rec.name.removesuffix(".jsonl"))

    def _exported(self, paths: list[Path]) -> None:
        names = ", ".join(p.name for p in paths)
        self.message = f"exported: {names}"

    def _write_keyframes(self) -> Path:
        poses = list(self.saved_poses) or [("desktop_now", self.shown.qpos.copy())]
        comment = f"poses saved in the desktop session {self.summary.recording.name}"
        paths = write_keyframes(self.scene, poses, self._stem(), comment=comment)
        for path in paths:
            if path not in self.summary.exported:
                self.summary.exported.append(path)
        return paths[0]

    def export(self) -> list[Path]:
        """Write the session file and the kept poses (and the pose now) as MJCF keyframes.
        Call it on the engine thread (the `export` key queues it there) or when the engine
        is idle: it reads the session."""
        session_file = self.session.autosave or self._stem().with_name(
            self._stem().name + ".session.json"
        )
        session = self.session
        session.save(session_file)  # atomically (docs/session-format.md)
        self.summary.session_file = session_file
        now = ("desktop_now", self.session.qpos)
        kept = self.saved_poses
        self.saved_poses = [*kept, now]
        try:
            keys = self._write_keyframes()
        finally:
            self.saved_poses = kept
        return [session_file, keys]

    # ------------------------------------------------------------------ frames
    def _head(self) -> None:
        """The camera as the head: one sample whenever it has moved and is at rest (not
        while a camera drag or a stroke is in progress: the curves follow the eye then)."""
        if self.camera.changes == self._head_changes or self._camera_drag or self.hand.held:
            return
        view = self._current_view()
        self._head_changes = self.camera.changes
        t = self.clock.stamp("head")
        self.emit(head_sample(t, head_pose(view.eye, view.forward, view.up)))

    def _redraw(self) -> None:
        """Ask the engine for a view with the curve kinds and points per curve set now."""
        wanted = (frozenset(self.kinds), self.points_per_curve)
        if wanted != self._redrawn:
            self._redrawn = wanted
            self.engine.redraw(self.kinds, self.points_per_curve)

    def content(self) -> FrameContent:
        """This frame's overlays and status: the engine's latest view (curves, board, live
        match, selection, status), the stroke being drawn and the frame note."""
        engine = self.shown.content
        note = ""
        if self.summary.frame_times:
            note = f"{1000 * float(np.median(self.summary.frame_times[-30:])):.1f} ms"
        if not self.engine.idle:
            note = (note + ", " if note else "") + "engine busy"
        return FrameContent(
            engine.qpos, engine.overlays + self.shadow.overlays(), status_now(self.shown, note)
        )

    def frame(self) -> None:
        """Read input, queue events for the engine, draw one frame of its latest view."""
        start = time.perf_counter()
        self._frame_view = None
        self._redraw()  # the benchmark sets kinds and points directly
        self._sync_pose()
        shown = self.shown
        if shown.refusals != self._refusals:
            self._refusals, self.message = shown.refusals, shown.refused
        for raw in self.window.poll():
            self.handle(raw)
        self._head()
        viewport = self.window.framebuffer()
        if viewport.width < 1 or viewport.height < 1:  # minimised: nothing to draw
            time.sleep(0.02)
            return
        self.view.update(self.data, self.camera.camera)
        self._frame_view = self.view.frame(viewport)
        assert self.window.context is not None
        self.view.draw(
            self.window.context,
            viewport,
            highlights_in_front(self.content(), self._frame_view.eye),
            help_text=help_lines() if self.show_help else None,
            banner=self.message,
        )
        self.window.check_gl()
        self.window.swap()
        self.summary.frames += 1
        self.summary.frame_times.append(time.perf_counter() - start)
        self._write_state()

    def run(self, frames: int | None = None) -> DesktopSummary:
        """Frames until the window closes, `q`, `stop()` or `frames` frames; then close."""
        try:
            self.emit(head_sample(self.clock.stamp("head", 0.0), self._home_head()))
            self._head_changes = self.camera.changes
            while not self._stop and not self.window.should_close:
                if frames is not None and self.summary.frames >= frames:
                    break
                self.frame()
        finally:
            self.close()
        return self.summary

    def _home_head(self) -> Pose:
        view = self._current_view()
        return head_pose(view.eye, view.forward, view.up)

    def close(self) -> None:
        """End a stroke in progress, let the engine take everything queued, close the
        recording (raises what the engine raised)."""
        try:
            if self.hand.held:  # a stroke in progress ends where it is
                sample = self.hand.release(self.clock.stamp("right"))
                if isinstance(sample, ControllerSample):
                    self.emit(sample)
            self.engine.close()
        finally:
            self.writer.close()
            self.session.close()  # the autosave journal compacted into the session file
            self.summary.gl_errors = list(self.window.gl_errors)
            self.summary.final_qpos = self.session.qpos
            self._sync_pose()
            self._write_state(force=True)

    # ------------------------------------------------------------------ state file
    def state(self) -> dict[str, object]:
        """What the window shows now, as JSON (the `state_file`)."""
        shown = self.shown
        feedback = shown.feedback
        view = self._frame_view
        last = shown.last
        return {
            "frames": self.summary.frames,
            "events": self.summary.events,
            "window": list(self.window.window_size()) if self.window.context else None,
            "x11_window": self.window.x11_id,
            "camera": camera_json(self.camera.spec),
            "view": None if view is None else view_json(view),
            "workflow": feedback.workflow,
            "selected": feedback.selected,
            "alternates": list(feedback.alternates),
            "live_curve": feedback.live_curve,
            "records": shown.records,
            "last_record": None if last is None else {"kind": last.kind, "curve": last.curve},
            "qpos": shown.qpos.tolist(),
            "engine_idle": shown.idle and self.engine.idle,
            "gl_errors": len(self.window.gl_errors),
            "kinds": sorted(self.kinds),
            "help": self.show_help,
            "closed": self.writer.closed,
        }

    def _write_state(self, force: bool = False) -> None:
        """Rewrite the state file when what it says has changed (the frame count alone: every
        `STATE_EVERY` frames; each write is an fsync)."""
        if self.state_file is None:
            return
        state = self.state()
        same = {k: v for k, v in state.items() if k != "frames"} == {
            k: v for k, v in self._state_written.items() if k != "frames"
        }
        if force or not same or self.summary.frames % STATE_EVERY == 0:
            self._state_written = state
            write_json_atomically(self.state_file, state)
