"""Client of Monado's "remote" driver: script the HMD and both controllers over TCP.

The remote driver (Monado 25.0.0) emulates an HMD and two Valve Index controllers whose whole
state is set by fixed 376-byte little-endian records, no framing, no acknowledgement. On
connect the service sends two records (its reset state, then its latest state; both with the
magic left zeroed); every record the client sends replaces the whole state. Poses are in
OpenXR STAGE space: quaternion (x, y, z, w), position [m], y up. Conversion to the scene's
world frame happens elsewhere (`vr.coordinates`); this module speaks the wire format only.

Layout, as `struct` codes: `<Q` magic `b"mndrmt3\\0"`, then the head (two views of
`4f` fov + `7f` pose + `I` padding, then the centre pose `7f` and `4?` valid + padding), then
the left and the right controller, each: pose `7f`, linear and angular velocity `3f 3f`,
hand curl `5f`, trigger, squeeze value, squeeze force, thumbstick `2f`, trackpad force,
trackpad `2f`, then 16 bools (13 used, 3 padding).
"""

from __future__ import annotations

import socket
import struct
from dataclasses import dataclass, field, replace
from types import TracebackType
from typing import Any

import numpy as np
import numpy.typing as npt

from vr.errors import RemoteDriverError

MAGIC = b"mndrmt3\0"
# Records the service sends leave the magic zeroed (its state struct never sets it).
_NO_MAGIC = bytes(8)
_POSE = "7f"
_VIEW = "4f" + _POSE + "I"
_HEAD = _VIEW + _VIEW + _POSE + "4?"
_CONTROLLER = _POSE + "3f3f5f" + "fff" + "2f" + "f" + "2f" + "16?"
RECORD_FORMAT = "<8s" + _HEAD + _CONTROLLER + _CONTROLLER
RECORD = struct.Struct(RECORD_FORMAT)
RECORD_SIZE = 376
if RECORD.size != RECORD_SIZE:  # pragma: no cover - the wire format is fixed
    raise RuntimeError(f"remote record layout is {RECORD.size} bytes, not {RECORD_SIZE}")

_HEAD_VALUES = 2 * 12 + 7 + 4
_CONTROLLER_VALUES = 7 + 3 + 3 + 5 + 3 + 2 + 1 + 2 + 16
_BUTTON_NAMES = (
    "hand_tracking_active",
    "active",
    "system_click",
    "system_touch",
    "a_click",
    "a_touch",
    "b_click",
    "b_touch",
    "trigger_click",
    "trigger_touch",
    "thumbstick_click",
    "thumbstick_touch",
    "trackpad_touch",
)


def _floats(value: npt.ArrayLike, size: int, what: str) -> tuple[float, ...]:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise RemoteDriverError(f"{what}: expected {size} finite numbers, got {value!r}")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class RemotePose:
    """A pose in OpenXR STAGE space: orientation (x, y, z, w), position (3,) [m]."""

    orientation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "orientation_xyzw", _floats(self.orientation_xyzw, 4, "orientation")
        )
        object.__setattr__(self, "position", _floats(self.position, 3, "position"))

    def values(self) -> tuple[float, ...]:
        """The seven floats in wire order."""
        return (*self.orientation_xyzw, *self.position)


@dataclass(frozen=True)
class RemoteView:
    """One eye: field of view angles (left, right, up, down) [rad] and pose."""

    fov: tuple[float, float, float, float] = (-0.8, 0.8, 0.8, -0.8)
    pose: RemotePose = field(default_factory=RemotePose)


@dataclass(frozen=True)
class RemoteHead:
    """The HMD: two views, the centre pose, and whether it is tracked."""

    left_view: RemoteView = field(default_factory=RemoteView)
    right_view: RemoteView = field(default_factory=RemoteView)
    center: RemotePose = field(default_factory=lambda: RemotePose(position=(0.0, 1.6, 0.0)))
    active: bool = True


@dataclass(frozen=True)
class RemoteController:
    """One controller's full state as the remote driver holds it.

    `trigger`, `squeeze` in [0, 1]; `thumbstick` and `trackpad` in [-1, 1]^2. A controller
    is tracked only while `active` is set.
    """

    pose: RemotePose = field(default_factory=RemotePose)
    linear_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    hand_curl: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    trigger: float = 0.0
    squeeze: float = 0.0
    squeeze_force: float = 0.0
    thumbstick: tuple[float, float] = (0.0, 0.0)
    trackpad_force: float = 0.0
    trackpad: tuple[float, float] = (0.0, 0.0)
    hand_tracking_active: bool = False
    active: bool = True
    system_click: bool = False
    system_touch: bool = False
    a_click: bool = False
    a_touch: bool = False
    b_click: bool = False
    b_touch: bool = False
    trigger_click: bool = False
    trigger_touch: bool = False
    thumbstick_click: bool = False
    thumbstick_touch: bool = False
    trackpad_touch: bool = False

    def __post_init__(self) -> None:
        for name, size in (
            ("linear_velocity", 3),
            ("angular_velocity", 3),
            ("hand_curl", 5),
            ("thumbstick", 2),
            ("trackpad", 2),
        ):
            object.__setattr__(self, name, _floats(getattr(self, name), size, name))
        for name in ("trigger", "squeeze", "squeeze_force", "trackpad_force"):
            (value,) = _floats(getattr(self, name), 1, name)
            object.__setattr__(self, name, value)
        for name in _BUTTON_NAMES:
            object.__setattr__(self, name, bool(getattr(self, name)))


@dataclass(frozen=True)
class RemoteState:
    """The whole state the remote driver holds: head, left and right controllers."""

    head: RemoteHead = field(default_factory=RemoteHead)
    left: RemoteController = field(default_factory=RemoteController)
    right: RemoteController = field(default_factory=RemoteController)

    def with_hand(self, hand: str, controller: RemoteController) -> RemoteState:
        """A copy with the `hand` ("left" or "right") controller replaced."""
        if hand not in ("left", "right"):
            raise RemoteDriverError(f"unknown hand {hand!r}; known: left, right")
        return replace(self, left=controller) if hand == "left" else replace(self, right=controller)


def _pack_view(view: RemoteView) -> tuple[object, ...]:
    return (*_floats(view.fov, 4, "fov"), *view.pose.values(), 0)


def _pack_controller(c: RemoteController) -> tuple[object, ...]:
    return (
        *c.pose.values(),
        *c.linear_velocity,
        *c.angular_velocity,
        *c.hand_curl,
        c.trigger,
        c.squeeze,
        c.squeeze_force,
        *c.thumbstick,
        c.trackpad_force,
        *c.trackpad,
        *(getattr(c, name) for name in _BUTTON_NAMES),
        False,
        False,
        False,
    )


def pack_state(state: RemoteState) -> bytes:
    """The 376-byte wire record for `state`."""
    head = state.head
    values = (
        MAGIC,
        *_pack_view(head.left_view),
        *_pack_view(head.right_view),
        *head.center.values(),
        head.active,
        False,
        False,
        False,
        *_pack_controller(state.left),
        *_pack_controller(state.right),
    )
    return RECORD.pack(*values)


def _unpack_pose(v: tuple[Any, ...]) -> RemotePose:  # `RECORD.unpack`'s values
    return RemotePose(orientation_xyzw=v[0:4], position=v[4:7])


def _unpack_view(v: tuple[Any, ...]) -> RemoteView:  # `RECORD.unpack`'s values
    return RemoteView(fov=v[0:4], pose=_unpack_pose(v[4:11]))


def _unpack_controller(v: tuple[Any, ...]) -> RemoteController:  # `RECORD.unpack`'s values
    buttons = dict(zip(_BUTTON_NAMES, v[26:39], strict=True))
    return RemoteController(
        pose=_unpack_pose(v[0:7]),
        linear_velocity=v[7:10],
        angular_velocity=v[10:13],
        hand_curl=v[13:18],
        trigger=v[18],
        squeeze=v[19],
        squeeze_force=v[20],
        thumbstick=v[21:23],
        trackpad_force=v[23],
        trackpad=v[24:26],
        **buttons,
    )


def unpack_state(record: bytes) -> RemoteState:
    """Parse one 376-byte wire record; raises `RemoteDriverError` if malformed."""
    if len(record) != RECORD_SIZE:
        raise RemoteDriverError(f"remote record: expected {RECORD_SIZE} bytes, got {len(record)}")
    values = RECORD.unpack(record)
    if values[0] not in (MAGIC, _NO_MAGIC):
        raise RemoteDriverError(f"remote record: bad magic {values[0]!r}, expected {MAGIC!r}")
    head_values = values[1 : 1 + _HEAD_VALUES]
    left_start = 1 + _HEAD_VALUES
    right_start = left_start + _CONTROLLER_VALUES
    head = RemoteHead(
        left_view=_unpack_view(head_values[0:12]),
        right_view=_unpack_view(head_values[12:24]),
        center=_unpack_pose(head_values[24:31]),
        active=bool(head_values[31]),
    )
    return RemoteState(
        head=head,
        left=_unpack_controller(values[left_start:right_start]),
        right=_unpack_controller(values[right_start : right_start + _CONTROLLER_VALUES]),
    )


class RemoteDriverClient:
    """A TCP client of the remote driver, on 127.0.0.1 only (the driver listens everywhere).

    The driver serves one client at a time. `connect()` reads the two records the service
    sends first; `state` is then the service's latest state, and `send()` replaces it.
    Use as a context manager.
    """

    HOST = "127.0.0.1"

    def __init__(self, port: int, *, timeout: float = 5.0) -> None:
        if not 0 < port < 65536:
            raise RemoteDriverError(f"port must be in 1..65535, got {port}")
        self.port = port
        self.timeout = timeout
        self._sock: socket.socket | None = None
        self.reset_state: RemoteState | None = None
        self.state: RemoteState = RemoteState()

    def connect(self) -> RemoteDriverClient:
        """Connect and read the service's reset and latest state."""
        try:
            sock = socket.create_connection((self.HOST, self.port), timeout=self.timeout)
        except OSError as exc:
            raise RemoteDriverError(
                f"cannot connect to Monado's remote driver on {self.HOST}:{self.port}: {exc}"
            ) from exc
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock = sock
        self.reset_state = unpack_state(self._receive())
        self.state = unpack_state(self._receive())
        return self

    def _receive(self) -> bytes:
        if self._sock is None:
            raise RemoteDriverError("not connected: call connect() first")
        chunks = bytearray()
        try:
            while len(chunks) < RECORD_SIZE:
                chunk = self._sock.recv(RECORD_SIZE - len(chunks))
                if not chunk:
                    raise RemoteDriverError("the remote driver closed the connection")
                chunks.extend(chunk)
        except TimeoutError as exc:
            raise RemoteDriverError(
                f"no state record from the remote driver within {self.timeout} s"
            ) from exc
        return bytes(chunks)

    def send(self, state: RemoteState) -> None:
        """Replace the whole state held by the service."""
        if self._sock is None:
            raise RemoteDriverError("not connected: call connect() first")
        try:
            self._sock.sendall(pack_state(state))
        except OSError as exc:
            raise RemoteDriverError(f"sending to the remote driver failed: {exc}") from exc
        self.state = state

    def send_controller(self, hand: str, controller: RemoteController) -> None:
        """Replace one controller's state, keeping the rest of the last state sent."""
        self.send(self.state.with_hand(hand, controller))

    def close(self) -> None:
        """Close the connection (the service keeps the last state)."""
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def __enter__(self) -> RemoteDriverClient:
        return self.connect()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
