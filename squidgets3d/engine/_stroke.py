"""Strokes from controller samples: trigger-down ... trigger-up, with hysteresis.

A `StrokeBuilder` follows one hand. The trigger starts a stroke when it rises to `press`
and ends it when it falls to `release` (`release < press`, so a trigger resting near one
threshold does not chatter). Samples whose tracking is invalid are dropped; if tracking
stays lost for longer than `tracking_timeout` seconds the stroke ends cleanly at its last
valid sample, and the trigger must be released before a new stroke can begin.

Time handling (documented, tested): a sample older than the previous one of the same hand
raises `InputError` and leaves the builder unchanged, and so does a sample with the same
time as the previous one while a stroke is being drawn (stroke times are strictly increasing,
as in recordings); outside a stroke a repeated time is ignored for drawing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from squidgets3d.errors import InputError
from squidgets3d.events import HANDS, ControllerSample

EndReason = Literal["released", "tracking_lost"]

DEFAULT_PRESS = 0.6
DEFAULT_RELEASE = 0.4
DEFAULT_TRACKING_TIMEOUT = 0.25  # [s]
DEFAULT_CLICK_RADIUS = 0.02  # [m]


@dataclass(frozen=True, eq=False)
class Stroke:
    """A completed stroke of one hand, in the world frame.

    times: (n,) [s] strictly increasing; points: (n, 3) [m]; pressure: (n,) trigger values
    in [0, 1]. `click` is True when the stroke's extent (largest distance from its first
    point) is below the click radius: a degenerate stroke that selects by proximity.
    """

    hand: str
    times: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    pressure: np.ndarray = field(repr=False)
    click: bool
    end: EndReason = "released"

    def __post_init__(self) -> None:
        n = self.times.shape[0]
        if n < 1 or self.points.shape != (n, 3) or self.pressure.shape != (n,):
            raise InputError(
                f"stroke: times (n,), points (n, 3), pressure (n,) with n >= 1 expected, got "
                f"{self.times.shape}, {self.points.shape}, {self.pressure.shape}"
            )
        if n > 1 and not np.all(np.diff(self.times) > 0):
            raise InputError("stroke: times must be strictly increasing")
        for array in (self.times, self.points, self.pressure):
            array.setflags(write=False)

    def __len__(self) -> int:
        return int(self.times.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Stroke):
            return NotImplemented
        return (
            self.hand == other.hand
            and self.click == other.click
            and self.end == other.end
            and np.array_equal(self.times, other.times)
            and np.array_equal(self.points, other.points)
            and np.array_equal(self.pressure, other.pressure)
        )

    __hash__ = None  # type: ignore[assignment]


class StrokeBuilder:
    """Segments one hand's controller samples into strokes (see the module docstring)."""

    def __init__(
        self,
        hand: str,
        *,
        press: float = DEFAULT_PRESS,
        release: float = DEFAULT_RELEASE,
        tracking_timeout: float = DEFAULT_TRACKING_TIMEOUT,
        click_radius: float = DEFAULT_CLICK_RADIUS,
    ) -> None:
        if hand not in HANDS:
            raise InputError(f"unknown hand {hand!r}; known: {HANDS}")
        if not 0.0 < release < press <= 1.0:
            raise InputError(f"need 0 < release < press <= 1, got {release=} and {press=}")
        if not tracking_timeout > 0.0 or not click_radius >= 0.0:
            raise InputError(
                f"need tracking_timeout > 0 and click_radius >= 0, got {tracking_timeout} "
                f"and {click_radius}"
            )
        self.hand = hand
        self.press = float(press)
        self.release = float(release)
        self.tracking_timeout = float(tracking_timeout)
        self.click_radius = float(click_radius)
        self._last_time: float | None = None
        self._held = False  # trigger is down (hysteresis state)
        self._drawing = False  # a stroke is being collected
        self._lost_since: float | None = None
        self._times: list[float] = []
        self._points: list[np.ndarray] = []
        self._pressure: list[float] = []

    @property
    def drawing(self) -> bool:
        """Whether a stroke is in progress."""
        return self._drawing

    @property
    def trigger_held(self) -> bool:
        """Whether the trigger is down (after hysteresis), drawing or not."""
        return self._held

    def current_points(self) -> np.ndarray:
        """(k, 3) [m] the points of the stroke in progress so far (k may be 0)."""
        if not self._points:
            return np.zeros((0, 3))
        return np.array(self._points)

    def feed(self, sample: ControllerSample) -> Stroke | None:
        """Take one sample of this hand; return the stroke it completes, if any.

        Raises InputError for a sample of another hand, older than the previous one, or (while
        a stroke is drawn) at the same time as the previous one; the builder is then unchanged.
        """
        if not isinstance(sample, ControllerSample):
            raise InputError(f"expected a ControllerSample, got {type(sample).__name__}")
        if sample.hand != self.hand:
            raise InputError(f"sample of hand {sample.hand!r} fed to the {self.hand!r} builder")
        if self._last_time is not None and sample.time < self._last_time:
            raise InputError(
                f"{self.hand} controller: time went backwards from {self._last_time} to "
                f"{sample.time}; samples must come in time order"
            )
        repeated = self._last_time is not None and sample.time == self._last_time
        if repeated and self._drawing:
            raise InputError(
                f"{self.hand} controller: time {sample.time} repeated within a stroke; stroke "
                "samples must have strictly increasing times (as recordings require)"
            )
        self._last_time = sample.time
        if self._held:
            if sample.trigger <= self.release:
                self._held = False
                return self._finish("released")
        elif sample.trigger >= self.press:
            self._held = True
            self._drawing = True
            self._lost_since = None
        if not self._drawing or repeated:
            return None
        if not sample.tracking_valid:
            if self._lost_since is None:
                self._lost_since = sample.time
            if sample.time - self._lost_since > self.tracking_timeout:
                return self._finish("tracking_lost")
            return None
        self._lost_since = None
        self._times.append(sample.time)
        self._points.append(sample.pose.position)
        self._pressure.append(sample.trigger)
        return None

    def cancel(self) -> None:
        """Drop the stroke in progress (the trigger must be released before the next one)."""
        self._clear()

    def _clear(self) -> None:
        self._drawing = False
        self._lost_since = None
        self._times, self._points, self._pressure = [], [], []

    def _finish(self, reason: EndReason) -> Stroke | None:
        if not self._drawing:
            return None
        times, points, pressure = self._times, self._points, self._pressure
        self._clear()
        if not times:  # the trigger went down and up without one tracked sample
            return None
        pts = np.array(points, dtype=float)
        extent = float(np.max(np.linalg.norm(pts - pts[0], axis=1)))
        return Stroke(
            hand=self.hand,
            times=np.array(times, dtype=float),
            points=pts,
            pressure=np.array(pressure, dtype=float),
            click=extent < self.click_radius,
            end=reason,
        )
