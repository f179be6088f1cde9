"""The recording's value objects: the header, a whole recording, and the ordering rules."""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

from squidgets3d.errors import RecordingError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, InputEvent
from squidgets3d.recording import _fields as F

FORMAT_NAME: Final = "squidgets3d-recording"
FORMAT_VERSION: Final = 1
UNITS: Final = {"length": "m", "time": "s"}
FRAME: Final = "mujoco_world_z_up"
QUAT_ORDER: Final = "wxyz"
NON_OPENXR_PROFILES: Final = ("synthetic", "desktop")
"""Profiles of input that does not come from an OpenXR runtime."""

HEADER_FIELDS: Final = (
    "format",
    "version",
    "scene",
    "units",
    "frame",
    "quat_order",
    "device",
    "profile",
    "start_time",
    "meta",
)


def utc_now() -> str:
    """The current time as ISO 8601 UTC with milliseconds, e.g. "2026-12-12T15:58:28.123Z"."""
    now = _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")
    return now.replace("+00:00", "Z")


def check_profile(value: Any) -> str:
    """An OpenXR interaction profile path, or one of `NON_OPENXR_PROFILES`."""
    if isinstance(value, str) and (
        value in NON_OPENXR_PROFILES
        or (value.startswith("/interaction_profiles/") and len(value) > 22)
    ):
        return F.text(value, "profile")
    raise F.FieldError(
        "profile",
        'expected an OpenXR interaction profile path ("/interaction_profiles/...") or one of '
        + ", ".join(json.dumps(p) for p in NON_OPENXR_PROFILES)
        + f", got {F.show(value)}",
    )


def check_start_time(value: Any) -> str:
    """An ISO 8601 date and time in UTC ("...Z" or "...+00:00")."""
    what = 'an ISO 8601 UTC date and time such as "2026-12-12T15:58:28.123Z"'
    if not isinstance(value, str):
        raise F.FieldError("start_time", f"expected {what}, got {F.show(value)}")
    try:
        parsed = _dt.datetime.fromisoformat(value)
    except ValueError as exc:
        raise F.FieldError("start_time", f"expected {what}, got {F.show(value)}") from exc
    if parsed.utcoffset() != _dt.timedelta(0):
        raise F.FieldError("start_time", f"expected {what} (offset zero), got {F.show(value)}")
    return value


@dataclass(frozen=True)
class RecordingHeader:
    """The first line of a recording: what the events mean and where they came from.

    The fixed parts of format v1 (format name, version, units m and s, the MuJoCo world
    frame with z up, quaternion order w-x-y-z) are module constants, not fields.

    Attributes:
        scene: registered scene name the recording was made on, e.g. "axe_chopper".
        profile: the OpenXR interaction profile path of the controllers, e.g.
            "/interaction_profiles/valve/index_controller", or "synthetic" / "desktop".
        device: free description of the device or generator, e.g. "Valve Index".
        start_time: ISO 8601 UTC wall-clock time of t = 0; informational only.
        meta: free JSON object (stage placement, generator seed, ...), deep-frozen.
    """

    scene: str
    profile: str = "synthetic"
    device: str = "synthetic"
    start_time: str = field(default_factory=utc_now)
    meta: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        try:
            F.text(self.scene, "scene")
            check_profile(self.profile)
            F.text(self.device, "device")
            check_start_time(self.start_time)
            if not isinstance(self.meta, Mapping):
                raise F.FieldError("meta", f"expected a JSON object, got {F.show(self.meta)}")
            object.__setattr__(self, "meta", F.meta_value(self.meta, "meta"))
        except F.FieldError as exc:
            raise RecordingError(f"header field {exc.field!r}: {exc.message}") from None

    def to_json(self) -> dict[str, Any]:
        """The header line as a JSON object (fixed fields included)."""
        line: dict[str, Any] = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "scene": self.scene,
            "units": dict(UNITS),
            "frame": FRAME,
            "quat_order": QUAT_ORDER,
            "device": self.device,
            "profile": self.profile,
            "start_time": self.start_time,
        }
        if self.meta:
            line["meta"] = F.thaw(self.meta)
        return line


def header_from_json(obj: dict[str, Any]) -> RecordingHeader:
    """Validate a decoded header line; raises `FieldError` (version is checked first)."""
    if obj.get("format") != FORMAT_NAME:
        raise F.FieldError(
            "format",
            f"not a squidgets3d recording: expected {json.dumps(FORMAT_NAME)}, "
            f"got {F.show(obj.get('format'))}",
        )
    version = obj.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise F.FieldError(
            "version", f"expected a format version (integer >= 1), got {F.show(version)}"
        )
    if version > FORMAT_VERSION:
        raise F.FieldError(
            "version",
            f"recording format version {version} is newer than this squidgets3d reads "
            f"(up to {FORMAT_VERSION}); upgrade squidgets3d to read it",
        )
    unknown = sorted(set(obj).difference(HEADER_FIELDS))
    if unknown:
        raise F.FieldError(unknown[0], f"unknown header field; known: {', '.join(HEADER_FIELDS)}")
    missing = [k for k in HEADER_FIELDS if k != "meta" and k not in obj]
    if missing:
        raise F.FieldError(missing[0], f"missing; a header needs {', '.join(HEADER_FIELDS[:-1])}")
    fixed = {"units": UNITS, "frame": FRAME, "quat_order": QUAT_ORDER}
    for name, expected in fixed.items():
        if obj[name] != expected:
            raise F.FieldError(name, f"expected {F.show(expected)}, got {F.show(obj[name])}")
    if "meta" in obj and not isinstance(obj["meta"], dict):
        raise F.FieldError("meta", f"expected a JSON object, got {F.show(obj['meta'])}")
    scene = F.text(obj["scene"], "scene")
    device = F.text(obj["device"], "device")
    profile = check_profile(obj["profile"])
    start = check_start_time(obj["start_time"])
    meta = F.meta_value(obj.get("meta", {}), "meta")
    return RecordingHeader(scene=scene, profile=profile, device=device, start_time=start, meta=meta)


def stream_of(event: InputEvent) -> str:
    """The stream an event belongs to: "controller/left", "controller/right", "head", "action"."""
    if isinstance(event, ControllerSample):
        return f"controller/{event.hand}"
    if isinstance(event, HeadSample):
        return "head"
    return "action"


class OrderCheck:
    """Enforces the ordering rules of format v1 on a sequence of events.

    1. File order is time order: every event's `t` is >= the previous event's `t`.
    2. Samples of one stream (each controller hand, the head) have strictly increasing `t`.
    Actions may share a time with any event, including other actions.
    """

    def __init__(self) -> None:
        self.last_time = -math.inf
        self.last_where = ""
        self._stream_last: dict[str, float] = {}

    def check(self, time: float, stream: str, where: str = "") -> None:
        """Accept the event at `time` on `stream`, or raise `FieldError` on field 't'.

        `where` names the event's position (e.g. "line 12") for the next message.
        """
        if time < self.last_time:
            before = f" ({self.last_where})" if self.last_where else ""
            raise F.FieldError(
                "t",
                f"events must be in time order (t non-decreasing down the file); got {time!r} "
                f"after {self.last_time!r}{before}",
            )
        if stream != "action":
            prev = self._stream_last.get(stream)
            if prev is not None and time <= prev:
                what = f"{stream.split('/')[1]} controller" if "/" in stream else "head"
                raise F.FieldError(
                    "t", f"{what} samples must have strictly increasing t; got {time!r} again"
                )
            self._stream_last[stream] = time
        self.last_time = time
        self.last_where = where


@dataclass(frozen=True)
class Recording:
    """A whole recording: its header and its events in file (= time) order.

    `truncated` is True when the reader dropped a truncated last line (a crash mid-write);
    `dropped_bytes` is that line's length in bytes (0 when nothing was dropped).
    """

    header: RecordingHeader
    events: tuple[InputEvent, ...]
    truncated: bool = False
    dropped_bytes: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.header, RecordingHeader):
            raise RecordingError(
                f"header: expected a RecordingHeader, got {type(self.header).__name__}"
            )
        if isinstance(self.dropped_bytes, bool) or not isinstance(self.dropped_bytes, int):
            raise RecordingError(f"dropped_bytes: expected an int, got {self.dropped_bytes!r}")
        if self.dropped_bytes < 0 or (self.dropped_bytes > 0) != bool(self.truncated):
            raise RecordingError(
                f"dropped_bytes: expected > 0 exactly when truncated, got {self.dropped_bytes} "
                f"with truncated={self.truncated!r}"
            )
        events = tuple(self.events)
        order = OrderCheck()
        for i, event in enumerate(events):
            if not isinstance(event, ControllerSample | HeadSample | ActionEvent):
                raise RecordingError(
                    f"event {i}: expected ControllerSample, HeadSample or ActionEvent, "
                    f"got {type(event).__name__}"
                )
            try:
                order.check(event.time, stream_of(event), f"event {i}")
            except F.FieldError as exc:
                raise RecordingError(f"event {i}: field {exc.field!r}: {exc.message}") from None
        object.__setattr__(self, "events", events)

    def stream(self, name: str) -> tuple[InputEvent, ...]:
        """The events of one stream ("controller/left", "controller/right", "head", "action")."""
        return tuple(e for e in self.events if stream_of(e) == name)
