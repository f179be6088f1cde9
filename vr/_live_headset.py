"""The headset half of a live session: one OpenXR session that renders and reads input.

`LiveHeadsetView` is a `HeadsetView` whose instance also enables
`XR_KHR_convert_timespec_time` (input times), that draws a `FrameContent` (overlays and a
status panel) into every eye, and that reports interaction profile changes. `SharedInput` is
an `OpenXRInput` that owns no instance or session: it creates its actions and spaces on the
view's session, and leaves the session's events to the view (only the main thread pumps
them). The main thread runs frames; an `InputLoop` thread polls, records and feeds the engine.
"""

from __future__ import annotations

import ctypes
import logging
import threading
import time
from collections.abc import Callable

import mujoco
import numpy as np
import xr

from scenes import Scene
from squidgets3d.overlays import (
    Backdrop,
    FrameContent,
    Label,
    StrokeShadow,
    add_backdrop,
    add_label,
    add_overlay,
    menu_drawing,
    snapshot,
)
from squidgets3d.rendering import Overlay
from vr._xr_session import describe, quietly
from vr.bindings import Bindings
from vr.controls import MenuView
from vr.coordinates import StagePlacement
from vr.errors import RuntimeLost, VRError
from vr.headset import HeadsetView
from vr.live import InputLoop, LiveFeed, LiveSummary, bound_haptic_sources, render_qpos
from vr.openxr_input import OpenXRInput

logger = logging.getLogger(__name__)


class LiveHeadsetView(HeadsetView):
    """A `HeadsetView` drawing `content()` (taken once per frame) over the scene."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        placement: StagePlacement,
        content: Callable[[], FrameContent],
        *,
        max_eye_size: int,
        shadows: bool = False,
        graphics: str = "auto",
    ) -> None:
        super().__init__(model, data, placement, max_eye_size=max_eye_size, graphics=graphics)
        self.content = content
        self.shadows = shadows
        self._frame_content: FrameContent | None = None

    def _instance_extensions(self) -> list[str]:
        return [xr.KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME]  # input times (SharedInput)

    def frame(self) -> bool:
        self._frame_content = self.content()
        render_qpos(self.model, self.data, self._frame_content.qpos)
        return super().frame()

    def _decorate_scene(self, scene: mujoco.MjvScene) -> None:
        content = self._frame_content
        if content is not None:
            for overlay in content.overlays:
                add_overlay(scene, overlay)
            for backdrop in content.backdrops:
                add_backdrop(scene, backdrop)
            for label in content.labels:
                add_label(scene, label)
        # Shadows, reflections and the skybox cost 10x the frame time in software GL and
        # are far beyond a 90 Hz budget at headset resolutions: off unless asked for.
        for flag in (
            mujoco.mjtRndFlag.mjRND_SHADOW,
            mujoco.mjtRndFlag.mjRND_REFLECTION,
            mujoco.mjtRndFlag.mjRND_SKYBOX,
        ):
            scene.flags[flag] = int(self.shadows)

    def _draw_eye_overlay(self, viewport: mujoco.MjrRect) -> None:
        content = self._frame_content
        if content is not None and self._mjr is not None:  # the status panel, lower left
            mujoco.mjr_overlay(
                mujoco.mjtFont.mjFONT_NORMAL,
                mujoco.mjtGridPos.mjGRID_BOTTOMLEFT,
                viewport,
                content.status[0],
                content.status[1],
                self._mjr,
            )

    @property
    def last_content(self) -> FrameContent | None:
        """What the last frame drew."""
        return self._frame_content


class SharedInput(OpenXRInput):
    """Controller and head input on the session of a `LiveHeadsetView` (which pumps events)."""

    def __init__(
        self, view: LiveHeadsetView, placement: StagePlacement, bindings: Bindings
    ) -> None:
        super().__init__(placement, bindings=bindings)
        self.view = view

    def open(self) -> SharedInput:
        self._instance = self.view.instance
        self._session = self.view.session
        self._status = self.view._status  # one life cycle, pumped by the view
        name = xr.get_instance_properties(self._instance).runtime_name
        self.runtime_name = name.decode() if isinstance(name, bytes) else str(name)
        pointer = xr.get_instance_proc_addr(self._instance, "xrConvertTimespecTimeToTimeKHR")
        self._convert_time = ctypes.cast(pointer, xr.PFN_xrConvertTimespecTimeToTimeKHR)
        self._create_actions()
        self._create_spaces()
        self.view.on_profile_changed = self._read_interaction_profiles
        return self

    def _process_events(self) -> None:
        if self._status.state in (xr.SessionState.STOPPING, xr.SessionState.EXITING):
            raise RuntimeLost("the OpenXR runtime stopped the session")

    def close(self) -> None:
        """Destroy the actions and spaces only: the view owns the session and instance."""
        for space in self._spaces:
            quietly(xr.destroy_space, space)
        for action in self._actions.values():
            quietly(xr.destroy_action, action)
        if self._action_set is not None:
            quietly(xr.destroy_action_set, self._action_set)
        self._spaces.clear()
        self._actions.clear()
        self._action_set = None
        self._session = None
        self._instance = None
        self._convert_time = None


def menu_content(
    view: MenuView, status: tuple[str, str]
) -> tuple[tuple[Overlay, ...], tuple[Label, ...], tuple[Backdrop, ...], tuple[str, str]]:
    """The menu's overlays and labels (when open) and the status panel with a "menu" line
    (open: the highlighted row; scrub mode: the chain and its parameter)."""
    note = ""
    if view.scrubbing is not None:
        note = f"scrubbing {view.scrubbing} {view.scrub_parameter:.2f}"
    if not view.open or view.panel is None:
        if not note:
            return (), (), (), status
        return (), (), (), (status[0] + "\nmenu", status[1] + "\n" + note)
    panel = view.panel
    overlays, labels, backdrop = menu_drawing(
        panel.top,
        panel.right,
        panel.down,
        width=panel.width,
        row_height=panel.row_height,
        labels=[item.label for item in view.items],
        enabled=[item.pickable or item.info for item in view.items],  # info rows: plain
        highlighted=view.highlighted,
        ray=view.ray,
    )
    pointed = (
        view.items[view.highlighted].label
        if view.highlighted is not None and view.highlighted < len(view.items)
        else "open (point and pull the trigger)"
    )
    return overlays, labels, (backdrop,), (status[0] + "\nmenu", status[1] + "\n" + pointed)


def run_with_headset(
    scene: Scene,
    feed: LiveFeed,
    summary: LiveSummary,
    placement: StagePlacement,
    meta: dict[str, object],
    stop: threading.Event,
    *,
    frames: int | None,
    rate_hz: float,
    max_eye_size: int,
    show_curves: bool,
    on_ready: Callable[[], None] | None,
    shadows: bool = False,
    graphics: str = "auto",
) -> None:
    """Frames on this thread, input on another, until stopped, `frames` done or lost."""
    model = scene.model
    render_data = mujoco.MjData(model)
    shadow = StrokeShadow(feed.session.hands)
    feed.record_listeners.append(shadow.feed)
    note = [""]
    with feed.lock:
        published = [snapshot(feed.session, None, show_curves=show_curves)]

    def publish() -> None:  # on the engine thread, between two events: nothing else edits
        published[0] = snapshot(feed.session, None, show_curves=show_curves, frame_note=note[0])

    feed.publish = publish

    def content() -> FrameContent:
        # Never waits for the engine: the frame draws the engine's latest published state
        # (a solve or new curves for a new eye only delay it) and the strokes being drawn,
        # which come from the input thread and are always current.
        engine = published[0]
        overlays, labels, backdrops, status = menu_content(feed.controls.view(), engine.status)
        return FrameContent(
            engine.qpos,
            engine.overlays + shadow.overlays() + overlays,
            status,
            labels,
            backdrops,
        )

    view = LiveHeadsetView(
        model,
        render_data,
        placement,
        content,
        max_eye_size=max_eye_size,
        shadows=shadows,
        graphics=graphics,
    )
    with view:
        reader = SharedInput(view, placement, feed.controls.bindings)
        reader.open()
        summary.runtime = meta["runtime"] = feed.device = reader.runtime_name
        summary.graphics = meta["graphics"] = view.graphics or ""
        loop = InputLoop(reader, feed, rate_hz=rate_hz, meta=meta, stop=stop)
        worker = threading.Thread(target=loop.run, name="squidgets3d-live-input", daemon=True)
        started = False
        try:
            deadline = time.monotonic() + view.focus_timeout
            while not stop.is_set() and (frames is None or summary.frames < frames):
                if not started and reader.session_state == xr.SessionState.FOCUSED:
                    worker.start()
                    started = True
                    if on_ready is not None:
                        on_ready()
                if not started and time.monotonic() > deadline:
                    raise VRError(
                        f"the OpenXR session reached {reader.session_state.name} but not "
                        f"FOCUSED within {view.focus_timeout:.0f} s: no controller input"
                    )
                if started and not worker.is_alive():
                    break  # input ended: runtime lost or an error
                begin = time.perf_counter()
                try:
                    rendered = view.frame()
                except RuntimeLost as exc:
                    summary.lost_reason = str(exc)
                    break
                summary.frames += 1
                summary.rendered += int(rendered)
                summary.frame_times.append(time.perf_counter() - begin)
                shown = view.last_content
                summary.overlays_per_frame.append(0 if shown is None else len(shown.overlays))
                summary.labels_per_frame.append(0 if shown is None else len(shown.labels))
                if summary.frames % 10 == 0:
                    times = summary.frame_times[-30:]
                    note[0] = f"{1000 * float(np.median(times)):.0f} ms"
        finally:
            stop.set()
            if started:
                worker.join(timeout=10.0)
            else:
                loop.run()  # stop is set: records nothing, but writes the recording's header
            if started and not worker.is_alive() and summary.lost_reason is None:
                loop.finish_haptics()
            summary.haptic_sources = bound_haptic_sources(reader)
            reader.close()
        summary.polls, summary.profile = loop.polls, loop.profile
        summary.poll_times = loop.poll_times
        summary.lost_reason = summary.lost_reason or loop.lost_reason
        if loop.error is not None:
            if summary.lost_reason is None:
                raise loop.error
            logger.debug("input after the runtime was lost: %s", describe(loop.error))
