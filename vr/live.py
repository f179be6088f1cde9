"""The live VR session: OpenXR input into the interaction engine, recorded, shown in the headset.

`run_live(scene, ...)` opens the OpenXR runtime, then, until it is told to stop, the frame
budget is used up or the runtime goes away:

- polls both controllers and the head (`vr.openxr_input`), rebases their times so that the
  first poll is t = 0, passes controller samples through `vr.controls.LiveControls` (buttons
  become actions; the in-headset menu's picks become actions and mask the trigger press;
  scrub mode), writes every resulting event to a `RecordingWriter` and feeds the very same
  event object to `squidgets3d.engine.Session.feed`: replaying the recording runs exactly
  what the live session ran;
- asks the runtime for haptic pulses (`vr.haptics`) on the drawing hand when a stroke
  selects a curve and when it selects nothing or an action is refused;
- with the headset view (default), renders the scene once per eye on the main thread with the
  overlays drawn in (`squidgets3d.overlays`): input runs on its own thread, so a slow frame never
  lowers the input rate and a slow solve never drops a frame. One lock guards the engine;
  each frame copies the pose and the overlays under it and renders from its own `MjData`;
- `headless=True` reads input only (`XR_MND_headless`, no graphics binding).

The recording is written from the first event on and closed on every way out (stop, lost
runtime, error): it is complete up to the moment the session ended. Its header's profile is
the runtime's interaction profile (the right hand's, else the left's), which the runtime
reports shortly after the session is focused: events are held back (at most
`profile_timeout` seconds) until it is known.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import logging
import math
import queue
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import xr

from scenes import Scene
from squidgets3d.engine import EditRecord, Session, warm_up
from squidgets3d.errors import InputError
from squidgets3d.events import WORKFLOWS, ActionEvent, ControllerSample, HeadSample, InputEvent
from squidgets3d.recording import RecordingHeader, RecordingWriter
from vr.bindings import DEFAULT_BINDINGS, Bindings
from vr.controls import LiveControls
from vr.coordinates import StagePlacement
from vr.errors import RecordingError, RuntimeLost, VRError
from vr.haptics import FiredPulse, HapticQueue, feedback_for
from vr.menu import menu_context
from vr.openxr_input import OpenXRInput

logger = logging.getLogger(__name__)

DEFAULT_SESSION_DIR = Path("out") / "sessions"
UNKNOWN_PROFILE = "/interaction_profiles/unknown"
"""Header profile when the runtime never reported one (no controller connected)."""

Event = ControllerSample | HeadSample


def default_recording_path(scene_name: str, folder: Path = DEFAULT_SESSION_DIR) -> Path:
    """`out/sessions/<scene>-<UTC date>T<time>.jsonl`, a fresh name for a live session."""
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S.%fZ")
    return folder / f"{scene_name}-{stamp}.jsonl"


def percentiles(values: Sequence[float], qs: Sequence[float] = (50, 95, 99)) -> list[float]:
    """The `qs` percentiles of `values`; nan each when there are none."""
    if not values:
        return [math.nan for _ in qs]
    return [float(v) for v in np.percentile(np.asarray(values, dtype=float), qs)]


@dataclass
class LiveSummary:
    """What a live session did.

    frame_times [s]: wall time of every headset frame; drag_latencies [s]: from the start of
    the poll that read a controller sample to the engine having applied it, for samples that
    updated a drag; lost_reason: set when the runtime went away.
    """

    recording: Path
    profile: str = UNKNOWN_PROFILE
    runtime: str = ""
    graphics: str = ""  # the headset view's OpenGL binding ("egl", "glx"); "" headless
    polls: int = 0
    events: int = 0
    records: list[EditRecord] = field(default_factory=list)
    frames: int = 0
    rendered: int = 0
    frame_times: list[float] = field(default_factory=list)
    overlays_per_frame: list[int] = field(default_factory=list)
    labels_per_frame: list[int] = field(default_factory=list)  # texts drawn (the menu's rows)
    drag_latencies: list[float] = field(default_factory=list)
    feed_times: list[float] = field(default_factory=list)
    poll_times: list[float] = field(default_factory=list)
    final_qpos: np.ndarray | None = None
    lost_reason: str | None = None
    error: str | None = None
    menu_picks: list[str] = field(default_factory=list)  # the rows picked, by key
    refused: list[str] = field(default_factory=list)  # actions the engine refused, and why
    haptics: list[FiredPulse] = field(default_factory=list)
    haptic_sources: list[str] = field(default_factory=list)  # the runtime's binding of it

    def to_json(self) -> dict[str, object]:
        """A JSON-ready summary (records as kind/curve/time; times in seconds)."""
        f50, f95, f99 = percentiles(self.frame_times)
        d50, d95, d99 = percentiles(self.drag_latencies)
        e50, e95, _ = percentiles(self.feed_times)
        o50, o95, o99 = percentiles(self.poll_times)
        return {
            "recording": str(self.recording),
            "profile": self.profile,
            "runtime": self.runtime,
            "graphics": self.graphics,
            "polls": self.polls,
            "events": self.events,
            "records": [
                {
                    "time": r.time,
                    "kind": r.kind,
                    "workflow": r.workflow,
                    "curve": r.curve,
                    "violations": [] if r.solve is None else [list(v) for v in r.solve.violations],
                }
                for r in self.records
            ],
            "frames": self.frames,
            "rendered": self.rendered,
            "frame_time_p50": f50,
            "frame_time_p95": f95,
            "frame_time_p99": f99,
            "overlays_per_frame": self.overlays_per_frame,
            "labels_per_frame": self.labels_per_frame,
            "drag_updates": len(self.drag_latencies),
            "drag_latency_p50": d50,
            "drag_latency_p95": d95,
            "drag_latency_p99": d99,
            "feed_time_p50": e50,
            "feed_time_p95": e95,
            "feed_time_max": max(self.feed_times, default=math.nan),
            "poll_time_p50": o50,
            "poll_time_p95": o95,
            "poll_time_p99": o99,
            "final_qpos": None if self.final_qpos is None else self.final_qpos.tolist(),
            "lost_reason": self.lost_reason,
            "error": self.error,
            "menu_picks": list(self.menu_picks),
            "refused": list(self.refused),
            "haptics": [
                {
                    "time": h.time,
                    "feedback": h.feedback,
                    "hand": h.hand,
                    "duration": h.pulse.duration,
                    "amplitude": h.pulse.amplitude,
                    "result": h.result,
                }
                for h in self.haptics
            ],
            "haptic_sources": list(self.haptic_sources),
        }


class LiveFeed:
    """Rebases, records and feeds live samples; the one path from OpenXR to the engine.

    `open(profile, meta)` creates the recording and starts the engine thread;
    `handle(samples, polled_at)` (the input thread) rebases each sample, writes it and queues
    the same object for the engine thread, which feeds it to the session under `lock`, in
    order. Polling never waits for the engine: a slow step (a solve, new abstraction curves
    for a new eye) delays edits, never the samples read. `close()` feeds what is queued, then
    stops the engine thread and closes the recording.
    """

    def __init__(
        self,
        session: Session,
        scene_name: str,
        recording: Path,
        *,
        device: str = "OpenXR",
        workflow: str | None = None,
        bindings: Bindings = DEFAULT_BINDINGS,
    ) -> None:
        if workflow is not None and workflow not in WORKFLOWS:
            raise InputError(f"unknown workflow {workflow!r}; known: {', '.join(WORKFLOWS)}")
        self.workflow = workflow
        self.session = session
        self.scene_name = scene_name
        self.recording = recording
        self.device = device
        self.lock = threading.Lock()
        self.writer: RecordingWriter | None = None
        self.t0: float | None = None
        self.events = 0
        self.drag_latencies: list[float] = []
        self.feed_times: list[float] = []
        self.records: list[EditRecord] = []
        self.listeners: list[Callable[[InputEvent], None]] = []  # engine thread, after feed
        self.record_listeners: list[Callable[[InputEvent], None]] = []  # input thread
        # Called on the engine thread after an edit, when the queue runs dry, and at most
        # every `publish_interval` seconds otherwise (the headset's frame snapshot).
        self.publish: Callable[[], None] | None = None
        self.publish_interval = 1.0 / 60.0
        self._published = -math.inf
        self.error: BaseException | None = None
        # buttons, the in-headset menu and scrub mode (input thread); haptic requests
        # (engine thread -> input thread)
        self.controls = LiveControls(bindings)
        self.haptics = HapticQueue(bindings.drawing_hand)
        self.refused: list[str] = []
        self.controls.update_context(menu_context(session))
        self._queue: queue.SimpleQueue[tuple[InputEvent, float] | None] = queue.SimpleQueue()
        self._engine: threading.Thread | None = None
        self._unapplied = 0  # events queued and not yet fed
        self._idle = threading.Condition()

    def open(self, profile: str, meta: dict[str, object]) -> None:
        self.recording.parent.mkdir(parents=True, exist_ok=True)
        header = RecordingHeader(
            scene=self.scene_name, profile=profile, device=self.device, meta=meta
        )
        self.writer = RecordingWriter(self.recording, header)
        logger.info("recording the live session to %s", self.recording)
        self._engine = threading.Thread(
            target=self._run_engine, name="squidgets3d-live-engine", daemon=True
        )
        self._engine.start()

    def handle(self, samples: Sequence[Event], polled_at: float) -> None:
        """Record one poll's samples and queue them for the engine (raises what the engine
        thread raised, if it failed)."""
        if self.writer is None:
            raise VRError("LiveFeed.handle before open()")
        if self.error is not None:
            raise self.error
        for raw in samples:
            if self.t0 is None:
                self.t0 = raw.time
                if self.workflow is not None:
                    self._record(ActionEvent(0.0, "set_workflow", self.workflow), polled_at)
            event = dataclasses.replace(raw, time=raw.time - self.t0)
            if isinstance(event, ControllerSample):
                for routed in self.controls.route(event):
                    self._record(routed, polled_at)
            else:
                self._record(event, polled_at)

    def _record(self, event: InputEvent, polled_at: float) -> None:
        assert self.writer is not None
        self.writer.write(event)
        self.events += 1
        for listener in self.record_listeners:
            listener(event)
        with self._idle:
            self._unapplied += 1
        self._queue.put((event, polled_at))

    def _run_engine(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self.error is not None:
                with self._idle:
                    self._unapplied -= 1
                    self._idle.notify_all()
                continue  # drain: the session stopped at the event that failed
            event, polled_at = item
            try:
                edited = self._apply(event, polled_at)
                now = time.perf_counter()
                if self.publish is not None and (
                    edited or self._queue.empty() or now - self._published >= self.publish_interval
                ):
                    self._published = now
                    self.publish()
            except BaseException as exc:
                self.error = exc
                logger.debug("the engine failed on %r", event, exc_info=True)
            finally:
                with self._idle:
                    self._unapplied -= 1
                    self._idle.notify_all()

    def wait_idle(self, timeout: float) -> bool:
        """Wait (at most `timeout` [s]) until the engine has fed every queued event; True
        when it has (the last edits' haptic pulses are then requested)."""
        with self._idle:
            return self._idle.wait_for(
                lambda: self._unapplied <= 0 or self.error is not None, timeout
            )

    def _apply(self, event: InputEvent, polled_at: float) -> bool:
        with self.lock:
            start = time.perf_counter()
            try:
                records = self.session.feed(event)
            except InputError as exc:
                if not isinstance(event, ActionEvent):
                    raise
                # an action the engine refuses leaves it unchanged (replay skips it alike)
                records = []
                self.refused.append(f"{event.action} {event.argument or ''}: {exc}".strip())
                logger.info("refused: %s", self.refused[-1])
                self.haptics.request("refused", time.monotonic(), event.time)
            done = time.perf_counter()
            dragging = self.session.feedback.dragging
            if records or isinstance(event, ActionEvent):  # (set_workflow records nothing)
                self.controls.update_context(menu_context(self.session))
            for listener in self.listeners:
                listener(event)
        for record in records:
            wanted = feedback_for(record)
            if wanted is not None:
                self.haptics.request(wanted, time.monotonic(), record.time)
        self.feed_times.append(done - start)
        if dragging and isinstance(event, ControllerSample) and event.squeeze > 0.4:
            self.drag_latencies.append(done - polled_at)
        self.records.extend(records)
        for record in records:
            logger.info("edit: %s %s", record.kind, record.curve)
        return bool(records)

    def close(self) -> None:
        """Feed everything queued, stop the engine thread, close the recording."""
        if self._engine is not None:
            self._queue.put(None)
            self._engine.join()
            self._engine = None
        if self.writer is not None:
            self.writer.close()


def _profile(reader: OpenXRInput) -> str | None:
    for hand in ("right", "left"):
        name = reader.interaction_profiles.get(hand)
        if name and name.startswith("/interaction_profiles/"):
            return name
    return None


class InputLoop:
    """Polls `reader` at `rate_hz`, holds events back until the profile is known, then feeds
    them through `feed`; stops on `stop`, after `max_polls`, or when the runtime is lost."""

    def __init__(
        self,
        reader: OpenXRInput,
        feed: LiveFeed,
        *,
        rate_hz: float,
        meta: dict[str, object],
        stop: threading.Event,
        max_polls: int | None = None,
        profile_timeout: float = 3.0,
    ) -> None:
        self.reader = reader
        self.feed = feed
        self.period = 1.0 / rate_hz
        self.meta = meta
        self.stop = stop
        self.max_polls = max_polls
        self.profile_timeout = profile_timeout
        self.polls = 0
        self.poll_times: list[float] = []  # [s] OpenXR sync + locate + states, per poll
        self.profile = UNKNOWN_PROFILE
        self.lost_reason: str | None = None
        self.error: BaseException | None = None

    def _fire_haptics(self) -> None:
        """Ask the runtime for the pulses that are due (never waits: a pattern's later
        pulses fire at a later poll)."""
        queue_ = self.feed.haptics
        for feedback, pulse in queue_.due(time.monotonic()):
            try:
                result = self.reader.vibrate(
                    queue_.hand, pulse.duration, pulse.amplitude, pulse.frequency
                )
            except VRError as exc:  # RuntimeLost too: the next poll ends the loop
                result = str(exc)
            t = self.reader.last_time - self.feed.t0 if self.feed.t0 is not None else 0.0
            queue_.log(FiredPulse(t, feedback, queue_.hand, pulse, result))

    def finish_haptics(self, timeout: float = 2.0) -> None:
        """After the loop: let the engine catch up (at most `timeout` [s]), then fire the
        pulses its last edits asked for (a pattern's later pulses too), so that the feedback
        of the last stroke still reaches the hand."""
        if self.lost_reason is not None or self.feed.writer is None:
            return
        deadline = time.monotonic() + timeout
        self.feed.wait_idle(timeout)
        while time.monotonic() < deadline:
            self._fire_haptics()
            if not self.feed.haptics.pending():
                return
            time.sleep(0.005)

    def run(self) -> None:
        """The loop; never raises (an error is kept in `error`, a loss in `lost_reason`)."""
        held: list[tuple[list[Event], float]] = []
        started = time.monotonic()
        next_poll = started
        try:
            while not self.stop.is_set() and (
                self.max_polls is None or self.polls < self.max_polls
            ):
                polled_at = time.perf_counter()
                try:
                    samples = self.reader.poll()
                except RuntimeLost as exc:
                    self.lost_reason = str(exc)
                    logger.warning("live input ended: %s", exc)
                    break
                self.polls += 1
                self.poll_times.append(time.perf_counter() - polled_at)
                self._fire_haptics()
                if self.feed.writer is None:
                    held.append((samples, polled_at))
                    profile = _profile(self.reader)
                    if profile is not None or time.monotonic() - started > self.profile_timeout:
                        self.profile = profile or UNKNOWN_PROFILE
                        meta = dict(self.meta, profiles=dict(self.reader.interaction_profiles))
                        self.feed.open(self.profile, meta)
                        for batch, at in held:
                            self.feed.handle(batch, at)
                        held.clear()
                else:
                    self.feed.handle(samples, polled_at)
                next_poll += self.period
                delay = next_poll - time.monotonic()
                if delay > 0:
                    self.stop.wait(delay)
                else:
                    next_poll = time.monotonic()
        except BaseException as exc:  # kept for the caller's thread; the recording stays valid
            self.error = exc
            logger.debug("live input loop failed", exc_info=True)
        finally:
            if self.feed.writer is None:  # stopped before the profile came: still a recording
                meta = dict(self.meta, profiles=dict(self.reader.interaction_profiles))
                self.profile = _profile(self.reader) or UNKNOWN_PROFILE
                try:
                    self.feed.open(self.profile, meta)
                    for batch, at in held:
                        self.feed.handle(batch, at)
                except BaseException as exc:
                    self.error = self.error or exc


def run_live(
    scene: Scene,
    scene_name: str,
    *,
    recording: Path | None = None,
    placement: StagePlacement | None = None,
    headless: bool = False,
    frames: int | None = None,
    rate_hz: float = 250.0,
    max_eye_size: int = 512,
    show_curves: bool = True,
    shadows: bool = False,
    graphics: str = "auto",
    stop: threading.Event | None = None,
    session: Session | None = None,
    workflow: str | None = None,
    on_ready: Callable[[], None] | None = None,
    extra_meta: Mapping[str, object] | None = None,
    bindings: Bindings = DEFAULT_BINDINGS,
) -> LiveSummary:
    """Run one live session on `scene` (a loaded `scenes.Scene`) until stopped.

    recording: where to write it (default `default_recording_path`). frames: headset frames
    to run (headless: input polls), None = until `stop` is set or the runtime goes away.
    rate_hz: input polls per second. max_eye_size [px]: cap of the per-eye image size.
    workflow: start in this workflow (recorded as a `set_workflow` action at t = 0).
    shadows: render shadows, reflections and the skybox in the headset (off: frame budget).
    graphics: the headset view's OpenGL binding, "egl", "glx" or "auto" (`vr.headset`).
    extra_meta: more entries for the recording header's `meta` (the `mjcf` and `sidecar`
    files of a foreign scene, so `replay` loads it again).
    bindings: the controller bindings (`vr.bindings.load_bindings`; default: the shipped
    table): suggested to the runtime, and the buttons' actions.
    Raises `RuntimeUnavailable` when there is no runtime (before anything is recorded).
    """
    placement = placement if placement is not None else StagePlacement()
    recording = recording if recording is not None else default_recording_path(scene_name)
    if Path(recording).exists():  # refused before the runtime is opened
        raise RecordingError(f"{recording}: already exists; choose another --record file")
    stop = stop if stop is not None else threading.Event()
    session = session if session is not None else Session(scene)
    # the matcher's and the solve's kernels compile now, not when the first stroke ends
    # (seconds, once a machine)
    logger.info("matcher and solve ready in %.2f s", warm_up())
    feed = LiveFeed(session, scene_name, Path(recording), workflow=workflow, bindings=bindings)
    summary = LiveSummary(recording=Path(recording))
    meta: dict[str, object] = {
        "source": "squidgets3d vr",
        "stage": {
            "x": placement.x,
            "y": placement.y,
            "z": placement.z,
            "yaw_deg": math.degrees(placement.yaw),
            "scale": placement.scale,
        },
        "headset_view": not headless,
        "drawing_hand": bindings.drawing_hand,
        **(extra_meta or {}),
    }
    try:
        if headless:
            _run_headless(feed, summary, placement, meta, stop, frames, rate_hz, on_ready)
        else:
            from vr._live_headset import run_with_headset

            run_with_headset(
                scene,
                feed,
                summary,
                placement,
                meta,
                stop,
                frames=frames,
                rate_hz=rate_hz,
                max_eye_size=max_eye_size,
                show_curves=show_curves,
                on_ready=on_ready,
                shadows=shadows,
                graphics=graphics,
            )
    finally:
        feed.close()
        summary.events = feed.events
        summary.records = list(feed.records)
        summary.drag_latencies = list(feed.drag_latencies)
        summary.feed_times = list(feed.feed_times)
        summary.menu_picks = [item.key for item in feed.controls.picked]
        summary.refused = list(feed.refused)
        summary.haptics = list(feed.haptics.fired)
        with feed.lock:
            summary.final_qpos = np.array(session.data.qpos)
    if feed.error is not None:  # the engine failed: the recording holds what led to it
        raise feed.error
    return summary


def _run_headless(
    feed: LiveFeed,
    summary: LiveSummary,
    placement: StagePlacement,
    meta: dict[str, object],
    stop: threading.Event,
    frames: int | None,
    rate_hz: float,
    on_ready: Callable[[], None] | None,
) -> None:
    with OpenXRInput(placement, bindings=feed.controls.bindings) as reader:
        summary.runtime = feed.device = reader.runtime_name
        meta["runtime"] = reader.runtime_name
        loop = InputLoop(reader, feed, rate_hz=rate_hz, meta=meta, stop=stop, max_polls=frames)
        if on_ready is not None:
            on_ready()
        loop.run()
        loop.finish_haptics()
        summary.haptic_sources = bound_haptic_sources(reader)
        summary.polls, summary.profile = loop.polls, loop.profile
        summary.poll_times = loop.poll_times
        summary.lost_reason = loop.lost_reason or reader.lost_reason
        if loop.error is not None:
            raise loop.error


def bound_haptic_sources(reader: OpenXRInput) -> list[str]:
    """What the runtime bound the haptic action to ([] when it cannot say, or is gone)."""
    if reader.lost_reason is not None:
        return []
    try:
        return reader.haptic_sources()
    except (VRError, xr.exception.XrException) as exc:
        logger.info("the runtime did not report the haptic binding: %s", exc)
        return []


def render_qpos(model: mujoco.MjModel, data: mujoco.MjData, qpos: np.ndarray) -> None:
    """Put `qpos` into a render-only `data` and compute what drawing it needs."""
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
