"""Input events: what live OpenXR input, recordings and scripts feed to the interaction engine.

All poses here are in the scene's world frame (MuJoCo's: metres, z up) with quaternions
(w, x, y, z); conversion from OpenXR happens once, at the `vr/` edge. Events are immutable
value objects validated on construction, so a bad sample is rejected where it enters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError

Hand = Literal["left", "right"]
HANDS: tuple[str, ...] = get_args(Hand)

# Digital buttons a controller sample may report as pressed.
Button = Literal["a", "b", "menu", "system", "thumbstick"]
BUTTONS: tuple[str, ...] = get_args(Button)

# Discrete actions the engine understands (mapped from buttons, or explicit in a recording).
Action = Literal[
    "set_workflow",  # argument: one_stroke | select_manipulate | select_drag
    "undo",
    "redo",
    "next_candidate",  # replace the selection by the next-best match
    "deselect",
    "toggle_constraint",  # argument: constraint name
]
ACTIONS: tuple[str, ...] = get_args(Action)

_QUAT_NORM_TOL = 1e-3


def _vector(value: npt.ArrayLike, size: int, what: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what}: expected {size} numbers, got {value!r}") from exc
    if arr.shape != (size,):
        raise InputError(f"{what}: expected {size} numbers, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: values must be finite, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _time(value: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{what}: expected a number of seconds, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{what}: must be finite, got {value}")
    return value


@dataclass(frozen=True, eq=False)
class Pose:
    """A rigid pose in the world frame: position (3,) [m], orientation (4,) (w, x, y, z)."""

    position: np.ndarray
    orientation: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector(self.position, 3, "pose.position"))
        quat = _vector(self.orientation, 4, "pose.orientation")
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > _QUAT_NORM_TOL:
            raise InputError(
                f"pose.orientation: expected a unit quaternion (w, x, y, z), got norm {norm:.6g}"
            )
        quat = quat / norm
        quat.setflags(write=False)
        object.__setattr__(self, "orientation", quat)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pose):
            return NotImplemented
        return bool(
            np.array_equal(self.position, other.position)
            and np.array_equal(self.orientation, other.orientation)
        )

    def __hash__(self) -> int:
        return hash((self.position.tobytes(), self.orientation.tobytes()))


@dataclass(frozen=True)
class ControllerSample:
    """One tracked controller sample at device rate.

    `pose` is the aim pose (the drawing tip), `grip_pose` where the hand holds the
    controller. `trigger` and `squeeze` are analogue values in [0, 1]. When
    `tracking_valid` is False the poses are whatever the runtime last reported and must not
    be drawn with; the engine drops such samples from strokes.
    """

    time: float
    hand: Hand
    pose: Pose
    trigger: float = 0.0
    squeeze: float = 0.0
    buttons: frozenset[str] = frozenset()
    thumbstick: tuple[float, float] = (0.0, 0.0)
    tracking_valid: bool = True
    grip_pose: Pose | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _time(self.time, "controller.time"))
        if self.hand not in HANDS:
            raise InputError(f"controller.hand: unknown hand {self.hand!r}; known: {HANDS}")
        if not isinstance(self.pose, Pose):
            raise InputError(f"controller.pose: expected a Pose, got {type(self.pose).__name__}")
        for name in ("trigger", "squeeze"):
            value = _time(getattr(self, name), f"controller.{name}")
            if not 0.0 <= value <= 1.0:
                raise InputError(f"controller.{name}: must be in [0, 1], got {value}")
            object.__setattr__(self, name, value)
        buttons = frozenset(self.buttons)
        unknown = sorted(buttons.difference(BUTTONS))
        if unknown:
            raise InputError(f"controller.buttons: unknown {unknown}; known: {list(BUTTONS)}")
        object.__setattr__(self, "buttons", buttons)
        stick = _vector(self.thumbstick, 2, "controller.thumbstick")
        object.__setattr__(self, "thumbstick", (float(stick[0]), float(stick[1])))
        if not isinstance(self.tracking_valid, bool | np.bool_):
            raise InputError("controller.tracking_valid: expected true or false")
        object.__setattr__(self, "tracking_valid", bool(self.tracking_valid))


@dataclass(frozen=True)
class HeadSample:
    """The viewer's head (eye centre) pose; `tracking_valid` as for controllers."""

    time: float
    pose: Pose
    tracking_valid: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _time(self.time, "head.time"))
        if not isinstance(self.pose, Pose):
            raise InputError(f"head.pose: expected a Pose, got {type(self.pose).__name__}")
        object.__setattr__(self, "tracking_valid", bool(self.tracking_valid))


@dataclass(frozen=True)
class ActionEvent:
    """An explicit action: a mode switch or command (see `ACTIONS`)."""

    time: float
    action: Action
    argument: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _time(self.time, "action.time"))
        if self.action not in ACTIONS:
            raise InputError(f"action.action: unknown {self.action!r}; known: {list(ACTIONS)}")
        if self.action in ("set_workflow", "toggle_constraint") and not self.argument:
            raise InputError(f"action {self.action!r} needs an argument")
        if self.argument is not None and not isinstance(self.argument, str):
            raise InputError(f"action.argument: expected a string, got {self.argument!r}")


InputEvent = ControllerSample | HeadSample | ActionEvent
