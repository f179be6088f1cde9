"""The desktop's engine thread: the session takes events while the window keeps drawing.

The frame thread hands each event to `EngineThread.submit` and goes on drawing; the engine
thread feeds the events to the `Session` in order, writes each one it accepted to the
recording, and after a step that changed something (and whenever its queue runs dry)
publishes an `EngineView`: a copy of what the window draws and reads (pose, feedback, the
curves' points, the overlays, the status). The window reads only the latest view, never the
session, so a one-stroke edit (matching and its trial solves, ~0.05-0.1 s on the axe) or new
abstraction curves for a new eye never hold up a frame: the edit appears on a later frame.
"""

from __future__ import annotations

import dataclasses
import logging
import queue
import threading
import time
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from squidgets3d.desktop._summary import DesktopSummary
from squidgets3d.engine import EditRecord, Feedback, Session
from squidgets3d.errors import InputError
from squidgets3d.events import InputEvent
from squidgets3d.overlays import DRAWN_POINTS, FrameContent, snapshot
from squidgets3d.recording import RecordingWriter

logger = logging.getLogger(__name__)

_T = TypeVar("_T")

# The engine republishes at most this often while events keep coming (a drag, a stroke);
# after an edit and when its queue runs dry it publishes at once.
PUBLISH_INTERVAL = 1.0 / 60.0  # [s]


@dataclass(frozen=True, eq=False)
class EngineView:
    """What the window may read of the engine, copied on the engine thread after a step.

    qpos (nq,): the pose; feedback: the session's; curves: world points (n_i, 3) of every
    selectable curve, in `session.curves` order, with their `names`; content: the engine's
    overlays and status (curve kinds `kinds`, `points_per_curve`); canvases: board canvas
    names; records: how many records the session has; last: its last record; refused: the
    message of the last event the session refused ("" if none yet) and refusals how many
    it refused; idle: nothing was queued when it was made.
    """

    qpos: np.ndarray
    feedback: Feedback
    names: tuple[str, ...]
    curves: tuple[np.ndarray, ...]
    content: FrameContent
    canvases: tuple[str, ...]
    records: int
    last: EditRecord | None
    refused: str
    refusals: int
    idle: bool
    kinds: frozenset[str] | None
    points_per_curve: int

    def curve_points(self, name: str | None) -> list[np.ndarray]:
        """The points of the curve called `name` ([] if there is none)."""
        return [p for n, p in zip(self.names, self.curves, strict=True) if n == name]


@dataclass(frozen=True)
class _Event:
    event: InputEvent
    released_at: float | None  # perf_counter time of the button release this event ends


@dataclass(frozen=True)
class _Call:
    run: Callable[[Session], None]  # the work, then its `done` with the result


@dataclass(frozen=True)
class _Redraw:
    kinds: frozenset[str] | None
    points_per_curve: int


class EngineThread:
    """Feeds `session` on its own thread (see the module docstring).

    Args:
        session: the engine; only this thread touches it until `close`.
        writer: the recording; each event the session accepted is written, in order, before
            the next is fed (an event that fails with anything but `InputError` is written
            too, so the recording holds what led to the failure; a refused one is not, so
            the recording replays to the same session).
        summary: the desktop's; events, records and release-to-edit latencies are added.
    """

    def __init__(
        self,
        session: Session,
        writer: RecordingWriter,
        summary: DesktopSummary,
        *,
        kinds: Collection[str] | None = None,
        points_per_curve: int = DRAWN_POINTS,
    ) -> None:
        self.session = session
        self.writer = writer
        self.summary = summary
        self.error: BaseException | None = None
        self._kinds = None if kinds is None else frozenset(kinds)
        self._points = points_per_curve
        self._refused = ""
        self._refusals = 0
        self._queue: queue.SimpleQueue[_Event | _Call | _Redraw | None] = queue.SimpleQueue()
        self._pending = 0  # jobs submitted and not yet done (read by `idle`)
        self._lock = threading.Lock()
        self._published = -np.inf
        self._view_key: tuple[object, ...] | None = None
        self.view = self._make_view(idle=True)
        self._thread: threading.Thread | None = threading.Thread(
            target=self._run, name="squidgets3d-desktop-engine", daemon=True
        )
        self._thread.start()

    # ---------------------------------------------------------------- frame thread
    def submit(self, event: InputEvent, *, released_at: float | None = None) -> None:
        """Queue `event` for the session (raises what the engine thread raised, if it
        failed: the session stopped at that event)."""
        self._raise()
        self._put(_Event(event, released_at))

    def call(self, work: Callable[[Session], _T], done: Callable[[_T], None] | None = None) -> None:
        """Run `work(session)` on the engine thread after what is queued; `done(result)`
        there too (e.g. saving the session file)."""
        self._raise()

        def run(session: Session) -> None:
            result = work(session)
            if done is not None:
                done(result)

        self._put(_Call(run))

    def redraw(self, kinds: Collection[str] | None, points_per_curve: int) -> None:
        """Publish a view with these curve kinds and points per curve."""
        self._put(_Redraw(None if kinds is None else frozenset(kinds), points_per_curve))

    @property
    def idle(self) -> bool:
        """Nothing queued or in progress."""
        return self._pending == 0

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Wait until the queue is done (True) or `timeout` [s] passed (False)."""
        end = None if timeout is None else time.perf_counter() + timeout
        while not self.idle:
            if self.error is not None or (end is not None and time.perf_counter() > end):
                break
            time.sleep(0.001)
        self._raise()
        return self.idle

    def close(self) -> None:
        """Feed what is queued, then stop the thread (raises what it raised)."""
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join()
            self._thread = None
        self._raise()

    def _put(self, job: _Event | _Call | _Redraw) -> None:
        with self._lock:
            self._pending += 1
        self._queue.put(job)

    def _raise(self) -> None:
        if self.error is not None:
            raise self.error

    # ---------------------------------------------------------------- engine thread
    def _run(self) -> None:
        while True:
            job = self._queue.get()
            if job is None:
                return
            try:
                if self.error is None:  # after a failure: drain, change nothing
                    changed = self._step(job)
                    now = time.perf_counter()
                    last = self._pending == 1  # this job is the last one queued
                    if changed or last or now - self._published >= PUBLISH_INTERVAL:
                        self._published = now
                        self.view = self._make_view(idle=last)
            except BaseException as exc:  # the frame thread raises it on its next call
                self.error = exc
                logger.debug("the desktop engine failed on %r", job, exc_info=True)
            finally:
                with self._lock:
                    self._pending -= 1

    def _step(self, job: _Event | _Call | _Redraw) -> bool:
        """Do one job; whether what the window shows changed beyond the curves' live state."""
        if isinstance(job, _Redraw):
            self._kinds, self._points = job.kinds, job.points_per_curve
            return True
        if isinstance(job, _Call):
            job.run(self.session)
            return True
        try:
            records = self.session.feed(job.event)
        except InputError as exc:
            self._refused = f"refused: {exc}"
            self._refusals += 1
            return True
        except BaseException:
            self._write(job.event)
            raise
        self._write(job.event)
        if records:
            self.summary.records.extend(records)
            if job.released_at is not None:
                self.summary.edit_latencies.append(time.perf_counter() - job.released_at)
            for record in records:
                logger.info("edit: %s %s", record.kind, record.curve)
        return bool(records)

    def _write(self, event: InputEvent) -> None:
        self.writer.write(event)
        self.summary.events += 1

    def _make_view(self, *, idle: bool) -> EngineView:
        """A view of the session now; the last one again (with `idle` updated) when nothing
        it shows has changed: while drawing, the queue runs dry after nearly every sample,
        and the curves' points and overlays cost milliseconds to rebuild."""
        session = self.session
        key = (
            len(session.records),
            session.feedback,
            session.data.qpos.tobytes(),
            id(session.board),
            id(session.curves),
            self._kinds,
            self._points,
            self._refusals,
        )
        if key == self._view_key:
            return dataclasses.replace(self.view, idle=idle)
        self._view_key = key
        curves = session.curves
        return EngineView(
            qpos=session.data.qpos.copy(),
            feedback=session.feedback,
            names=tuple(c.name for c in curves),
            curves=tuple(c.world_points(session.data) for c in curves),
            content=snapshot(session, None, kinds=self._kinds, points_per_curve=self._points),
            canvases=tuple(c.name for c in session.board.canvases),
            records=len(session.records),
            last=session.records[-1] if session.records else None,
            refused=self._refused,
            refusals=self._refusals,
            idle=idle,
            kinds=self._kinds,
            points_per_curve=self._points,
        )


def status_now(view: EngineView, frame_note: str = "") -> tuple[str, str]:
    """The status panel of `view` with this frame's note appended."""
    labels, values = view.content.status
    if frame_note:
        return labels + "\n" + "frame", values + "\n" + frame_note
    return labels, values
