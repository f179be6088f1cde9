"""Mouse and keyboard to input events: what the window sends the engine (and the recording).

The mouse is one controller, the right hand: a left-button stroke is the trigger held (a
stroke), ctrl + left-drag is the squeeze held (select-drag's drag), each sample's position
is the lifted 3D point (`squidgets3d.desktop._lift`) and its orientation the camera's. The
camera is the head. Keys map to commands (`KEYS`, one table, which the help overlay lists):
engine commands become `ActionEvent`s (recorded), view commands stay in the window.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from squidgets3d.events import WORKFLOWS, ActionEvent, ControllerSample, Hand, HeadSample, Pose

# Commands the engine carries out (each becomes an ActionEvent), then the window's own.
EngineCommand = Literal[
    "one_stroke",
    "select_manipulate",
    "select_drag",
    "cycle_workflow",
    "undo",
    "redo",
    "next_candidate",
    "deselect",
    "new_canvas",
    "toggle_canvases",
    "next_keyframe",
]
WindowCommand = Literal[
    "toggle_abstraction",
    "toggle_rig",
    "toggle_board",
    "save_keyframe",
    "export",
    "reset_camera",
    "help",
    "quit",
]
Command = EngineCommand | WindowCommand
HAND: Hand = "right"  # the mouse is the right controller


@dataclass(frozen=True)
class Key:
    """One key binding: the key's name ("z", "tab", "f1"), modifiers, command, help text."""

    name: str
    command: Command
    help: str
    ctrl: bool = False
    shift: bool = False

    @property
    def label(self) -> str:
        name = self.name.upper() if len(self.name) == 1 else self.name.capitalize()
        return ("Ctrl+" if self.ctrl else "") + ("Shift+" if self.shift else "") + name


KEYS: tuple[Key, ...] = (
    Key("1", "one_stroke", "workflow: one stroke (default)"),
    Key("2", "select_manipulate", "workflow: select, manipulate"),
    Key("3", "select_drag", "workflow: select, Ctrl+drag"),
    Key("tab", "cycle_workflow", "next workflow"),
    Key("z", "undo", "undo", ctrl=True),
    Key("backspace", "undo", "undo"),
    Key("y", "redo", "redo", ctrl=True),
    Key("z", "redo", "redo", ctrl=True, shift=True),
    Key("n", "next_candidate", "next candidate"),
    Key("escape", "deselect", "deselect"),
    Key("k", "new_canvas", "new bookmark canvas"),
    Key("v", "toggle_canvases", "canvases on / off"),
    Key("p", "next_keyframe", "next scene keyframe"),
    Key("a", "toggle_abstraction", "abstraction curves on / off"),
    Key("r", "toggle_rig", "rig curves on / off"),
    Key("b", "toggle_board", "bookmarks on / off"),
    Key("s", "save_keyframe", "save pose (MJCF keyframe)"),
    Key("e", "export", "export session, keyframes"),
    Key("home", "reset_camera", "reset camera"),
    Key("h", "help", "help"),
    Key("f1", "help", "help"),
    Key("q", "quit", "quit"),
)
MOUSE_HELP: tuple[tuple[str, str], ...] = (
    ("left drag", "draw (a click selects)"),
    ("Ctrl+left drag", "drag the selection"),
    ("right drag", "rotate (Shift: level)"),
    ("middle drag", "pan (or Shift+right)"),
    ("scroll", "zoom"),
)
ENGINE_COMMANDS: frozenset[str] = frozenset(get_args(EngineCommand))


def command_for_key(name: str, *, ctrl: bool = False, shift: bool = False) -> Command | None:
    """The command bound to key `name` with these modifiers (an exact match first, then the
    binding without shift), None for an unbound key."""
    for want_shift in (shift, False):
        for key in KEYS:
            if key.name == name and key.ctrl == ctrl and key.shift == want_shift:
                return key.command
    return None


def help_lines() -> tuple[tuple[str, str], tuple[str, str]]:
    """The help overlay: (mouse, keys), each (left column, right column) with one line per
    binding; keys bound to the same command share a line ("Ctrl+Z, Backspace  undo")."""
    mouse = ("\n".join(r[0] for r in MOUSE_HELP), "\n".join(r[1] for r in MOUSE_HELP))
    labels: dict[str, list[str]] = {}
    meaning: dict[str, str] = {}
    for key in KEYS:
        labels.setdefault(key.command, []).append(key.label)
        meaning.setdefault(key.command, key.help)
    keys = (
        "\n".join(", ".join(v) for v in labels.values()),
        "\n".join(meaning[c] for c in labels),
    )
    return mouse, keys


def action_events(
    command: Command,
    time_s: float,
    *,
    workflow: str,
    canvases: Sequence[str] = (),
    keyframes: Sequence[str] = (),
    keyframe_index: int = 0,
) -> list[ActionEvent]:
    """The engine actions of an engine command at `time_s` [s] (empty for view commands).
    `workflow` is the session's now, `canvases` the board's canvas names, `keyframes` the
    scene's, `keyframe_index` which one `next_keyframe` sets."""
    if command in ("one_stroke", "select_manipulate", "select_drag"):
        return [ActionEvent(time_s, "set_workflow", command)]
    if command == "cycle_workflow":
        nxt = WORKFLOWS[(WORKFLOWS.index(workflow) + 1) % len(WORKFLOWS)]
        return [ActionEvent(time_s, "set_workflow", nxt)]
    if command in ("undo", "redo", "next_candidate", "deselect", "new_canvas"):
        return [ActionEvent(time_s, command)]
    if command == "toggle_canvases":
        return [ActionEvent(time_s, "toggle_canvas", name) for name in canvases]
    if command == "next_keyframe" and keyframes:
        name = keyframes[keyframe_index % len(keyframes)]
        return [ActionEvent(time_s, "set_keyframe", name)]
    return []


class EventClock:
    """Seconds since the session began, strictly increasing per stream (the engine and the
    recording refuse a controller or head sample that does not come after the last one)."""

    def __init__(self, source: Callable[[], float] = time.perf_counter) -> None:
        self._source = source
        self._start = source()
        self._last: dict[str, float] = {}

    def now(self) -> float:
        """Seconds since the clock started."""
        return max(0.0, self._source() - self._start)

    def since_start(self, reading: float) -> float:
        """A reading of the clock's source (e.g. a callback's `time.perf_counter()`) as
        seconds since the clock started."""
        return max(0.0, reading - self._start)

    def stamp(self, stream: str, at: float | None = None) -> float:
        """A time for the next event of `stream` ("right", "head", "action"): `at` (default
        now), moved just past the stream's previous one when needed (actions may share)."""
        t = self.now() if at is None else max(0.0, float(at))
        last = self._last.get(stream)
        if last is not None and stream != "action" and t <= last:
            t = float(np.nextafter(last, np.inf)) if t == last else last + 1e-6
        elif last is not None and t < last:
            t = last
        self._last[stream] = t
        return t


@dataclass
class MouseHand:
    """The mouse as the right controller: press, move and release to `ControllerSample`s.

    mode "stroke" holds the trigger (1.0), "drag" the squeeze; a release sends the same
    position with both at 0."""

    mode: Literal["stroke", "drag"] | None = None
    last: Pose | None = None

    @property
    def held(self) -> bool:
        return self.mode is not None

    def _sample(self, t: float, pose: Pose, on: bool) -> ControllerSample:
        trigger = 1.0 if on and self.mode == "stroke" else 0.0
        squeeze = 1.0 if on and self.mode == "drag" else 0.0
        return ControllerSample(t, HAND, pose, trigger=trigger, squeeze=squeeze)

    def press(self, t: float, pose: Pose, mode: Literal["stroke", "drag"]) -> ControllerSample:
        self.mode, self.last = mode, pose
        return self._sample(t, pose, True)

    def move(self, t: float, pose: Pose) -> ControllerSample | None:
        if self.mode is None:
            return None
        self.last = pose
        return self._sample(t, pose, True)

    def release(self, t: float) -> ControllerSample | None:
        if self.mode is None or self.last is None:
            return None
        sample = self._sample(t, self.last, False)
        self.mode = None
        return sample


def head_sample(t: float, pose: Pose) -> HeadSample:
    """The camera as the head at `t` [s]."""
    return HeadSample(t, pose)
