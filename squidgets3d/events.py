"""Input events: what live OpenXR input, recordings and scripts feed to the interaction engine.

All poses here are in the scene's world frame (MuJoCo's: metres, z up) with quaternions
(w, x, y, z); conversion from OpenXR happens once, at the `vr/` edge. Events are immutable
value objects validated on construction, so a bad sample is rejected where it enters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, get_args

import mujoco
import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError

Hand = Literal["left", "right"]
HANDS: tuple[Hand, ...] = get_args(Hand)

# Digital buttons a controller sample may report as pressed.
Button = Literal["a", "b", "menu", "system", "thumbstick"]
BUTTONS: tuple[Button, ...] = get_args(Button)

# Discrete actions the engine understands (mapped from buttons, or explicit in a recording).
Action = Literal[
    "set_workflow",  # argument: one_stroke | select_manipulate | select_drag
    "undo",
    "redo",
    "next_candidate",  # replace the selection by the next-best match
    "deselect",
    "toggle_constraint",  # argument: constraint name
    "new_canvas",  # a bookmark canvas for the selected curve's attributes, beside it
    "toggle_canvas",  # argument: canvas name (show or hide it)
    "delete_bookmark",  # argument: bookmark name
    "delete_chain",  # argument: chain name
    "set_keyframe",  # argument: a keyframe of the scene (the pose becomes it; undoable)
    "bookmark_pose",  # argument: canvas name (a bookmark of the pose now, glyph placed on it)
    "chain_bookmarks",  # argument: bookmark names joined by commas (>= 2, one canvas, in order)
    "scrub_chain",  # argument: "<chain name>=<parameter in [0, 1]>"
    "new_canvas_at",  # argument: left | right (a canvas at that hand's last aim position)
    "save",  # write the session file to Session.save_path
    "export_keyframes",  # write the keyframes file beside the session file
]
ACTIONS: tuple[Action, ...] = get_args(Action)
# Actions whose argument is a required non-empty string; every other action takes none.
ACTIONS_WITH_ARGUMENT: tuple[str, ...] = (
    "set_workflow",
    "toggle_constraint",
    "toggle_canvas",
    "delete_bookmark",
    "delete_chain",
    "set_keyframe",
    "bookmark_pose",
    "chain_bookmarks",
    "scrub_chain",
    "new_canvas_at",
)
# The separators of the composite arguments (`chain_argument`, `scrub_argument`).
CHAIN_SEPARATOR = ","
SCRUB_SEPARATOR = "="

Workflow = Literal["one_stroke", "select_manipulate", "select_drag"]
WORKFLOWS: tuple[Workflow, ...] = get_args(Workflow)

_QUAT_NORM_TOL = 1e-3
_MAX_COORDINATE = 1000.0  # [m] nothing a person reaches is farther from the scene's origin


def _vector(
    value: npt.ArrayLike, size: int, what: str, bound: float = _MAX_COORDINATE
) -> np.ndarray:
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting: numpy cannot make an array of it
        raise InputError(f"{what}: expected {size} numbers, got {value!r}") from None
    if raw.dtype.kind not in "iuf" or raw.ndim != 1:
        raise InputError(f"{what}: expected {size} numbers, got {value!r}")
    arr = raw.astype(float)
    if arr.shape != (size,):
        raise InputError(f"{what}: expected {size} numbers, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: values must be finite, got {arr.tolist()}")
    if np.any(np.abs(arr) > bound):
        raise InputError(f"{what}: values must be within +-{bound:g}, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _number(value: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{what}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{what}: must be finite, got {value}")
    return value


def _time(value: float, what: str) -> float:
    value = _number(value, what)
    if value < 0.0:
        raise InputError(f"{what}: seconds since the session began must be >= 0, got {value}")
    return value


def _flag(value: object, what: str) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise InputError(f"{what}: expected true or false, got {value!r}")
    return bool(value)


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
        if abs(norm - 1.0) > 8 * np.finfo(float).eps:  # unit already: keep it bit for bit
            quat = quat / norm
            quat.setflags(write=False)
        object.__setattr__(self, "orientation", quat)

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) the orientation as a rotation matrix (local axes to world axes)."""
        flat = np.empty(9)
        mujoco.mju_quat2Mat(flat, self.orientation)
        return flat.reshape(3, 3)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pose):
            return NotImplemented
        return bool(
            np.array_equal(self.position, other.position)
            and np.array_equal(self.orientation, other.orientation)
        )

    def __hash__(self) -> int:
        # via floats, so that 0.0 and -0.0 (equal) hash alike
        return hash((tuple(self.position.tolist()), tuple(self.orientation.tolist())))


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
        if self.grip_pose is not None and not isinstance(self.grip_pose, Pose):
            kind = type(self.grip_pose).__name__
            raise InputError(f"controller.grip_pose: expected a Pose or None, got {kind}")
        for name in ("trigger", "squeeze"):
            value = _number(getattr(self, name), f"controller.{name}")
            if not 0.0 <= value <= 1.0:
                raise InputError(f"controller.{name}: must be in [0, 1], got {value}")
            object.__setattr__(self, name, value)
        if isinstance(self.buttons, str | bytes) or not isinstance(
            self.buttons, frozenset | set | list | tuple
        ):
            raise InputError(f"controller.buttons: expected a set of names, got {self.buttons!r}")
        if not all(isinstance(b, str) for b in self.buttons):
            raise InputError(f"controller.buttons: expected names, got {list(self.buttons)!r}")
        buttons = frozenset(self.buttons)
        unknown = sorted(buttons.difference(BUTTONS))
        if unknown:
            raise InputError(f"controller.buttons: unknown {unknown}; known: {list(BUTTONS)}")
        object.__setattr__(self, "buttons", buttons)
        stick = _vector(self.thumbstick, 2, "controller.thumbstick", bound=1.0)
        object.__setattr__(self, "thumbstick", (float(stick[0]), float(stick[1])))
        valid = _flag(self.tracking_valid, "controller.tracking_valid")
        object.__setattr__(self, "tracking_valid", valid)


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
        object.__setattr__(
            self, "tracking_valid", _flag(self.tracking_valid, "head.tracking_valid")
        )


def chain_argument(argument: str) -> tuple[str, ...]:
    """The bookmark names of a `chain_bookmarks` argument ("bookmark_1,bookmark_2": at
    least 2 distinct non-empty names joined by commas, spaces around a name ignored), in
    order. InputError naming the action, the argument and what is valid."""
    names = tuple(n.strip() for n in str(argument).split(CHAIN_SEPARATOR))
    if len(names) < 2 or not all(names) or len(set(names)) != len(names):
        raise InputError(
            f"action 'chain_bookmarks': argument {argument!r} must be at least 2 distinct "
            f"bookmark names joined by commas, e.g. 'bookmark_1,bookmark_2'"
        )
    return names


def scrub_argument(argument: str) -> tuple[str, float]:
    """(chain name, parameter) of a `scrub_chain` argument ("chain_1=0.25": a non-empty
    name, "=", a decimal in [0, 1]). InputError naming the action, the argument and what is
    valid."""
    name, sep, number = str(argument).rpartition(SCRUB_SEPARATOR)
    usage = "'<chain name>=<parameter>' with the parameter a decimal in [0, 1], e.g. 'chain_1=0.5'"
    if not sep or not name.strip():
        raise InputError(f"action 'scrub_chain': argument {argument!r} must be {usage}")
    try:
        parameter = float(number)
    except ValueError:
        raise InputError(
            f"action 'scrub_chain': parameter {number!r} of {argument!r} is not a number; "
            f"the argument must be {usage}"
        ) from None
    if not (math.isfinite(parameter) and 0.0 <= parameter <= 1.0):
        raise InputError(
            f"action 'scrub_chain': parameter {number!r} of {argument!r} must be in [0, 1]"
        )
    return name.strip(), parameter


@dataclass(frozen=True)
class ActionEvent:
    """An explicit action: a mode switch or command (see `ACTIONS`). The argument is
    checked here as far as it can be without a session: a workflow or hand from its list,
    the composite forms of `chain_bookmarks` (`chain_argument`) and `scrub_chain`
    (`scrub_argument`); names of canvases, bookmarks, chains, constraints and keyframes
    are checked when the session applies the action."""

    time: float
    action: Action
    argument: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _time(self.time, "action.time"))
        if self.action not in ACTIONS:
            raise InputError(f"action.action: unknown {self.action!r}; known: {list(ACTIONS)}")
        needs_argument = self.action in ACTIONS_WITH_ARGUMENT
        if needs_argument and not (isinstance(self.argument, str) and self.argument):
            raise InputError(
                f"action {self.action!r} needs a name as argument, got {self.argument!r}"
            )
        if not needs_argument and self.argument is not None:
            raise InputError(f"action {self.action!r} takes no argument, got {self.argument!r}")
        if self.action == "set_workflow" and self.argument not in WORKFLOWS:
            known = list(WORKFLOWS)
            raise InputError(
                f"action 'set_workflow': unknown workflow {self.argument!r}; known: {known}"
            )
        if self.action == "new_canvas_at" and self.argument not in HANDS:
            raise InputError(
                f"action 'new_canvas_at': unknown hand {self.argument!r}; known: {list(HANDS)}"
            )
        if self.action == "chain_bookmarks":
            chain_argument(str(self.argument))
        if self.action == "scrub_chain":
            scrub_argument(str(self.argument))


InputEvent = ControllerSample | HeadSample | ActionEvent
