"""The desktop window: a GLFW window with an OpenGL context and MuJoCo's renderer on it.

`DesktopWindow` opens the window (or raises `DisplayUnavailable` with one sentence), makes
its context current, creates the `mujoco.MjrContext`, and turns GLFW's callbacks into plain
`WindowInput` values (button, cursor, scroll, key) queued with their times, which the frame
loop reads after `poll()`. Nothing here knows about the engine.
"""

from __future__ import annotations

import ctypes
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType, TracebackType
from typing import Literal

import mujoco
import numpy as np

from squidgets3d.errors import SquidgetsError


class DisplayUnavailable(SquidgetsError):
    """There is no display to open a window on (or GLFW cannot open one there)."""


class WindowNotOpen(SquidgetsError):
    """A per-frame call on a `DesktopWindow` that is not open."""


NO_DISPLAY_MESSAGE = (
    "no display: the desktop window needs an X11 or Wayland display (DISPLAY is not set); "
    "run it on a desktop, over ssh -X, or under Xvfb (xvfb-run), or replay recordings "
    "headless with `squidgets3d replay FILE`"
)

Button = Literal["left", "right", "middle"]


@dataclass(frozen=True)
class MouseButton:
    time: float
    button: Button
    pressed: bool
    ctrl: bool
    shift: bool


@dataclass(frozen=True)
class CursorMove:
    time: float
    x: float  # window coordinates [screen px], from the left
    y: float  # from the top


@dataclass(frozen=True)
class Scroll:
    time: float
    steps: float  # positive: wheel away from the user


@dataclass(frozen=True)
class KeyPress:
    time: float
    name: str  # "a".."z", "0".."9", "tab", "escape", "backspace", "home", "f1"
    ctrl: bool
    shift: bool


WindowInput = MouseButton | CursorMove | Scroll | KeyPress


def _key_names(glfw: object) -> dict[int, str]:
    names: dict[int, str] = {}
    for code in range(ord("A"), ord("Z") + 1):
        names[getattr(glfw, f"KEY_{chr(code)}")] = chr(code).lower()
    for digit in range(10):
        names[getattr(glfw, f"KEY_{digit}")] = str(digit)
    for name in ("TAB", "ESCAPE", "BACKSPACE", "HOME", "F1", "DELETE", "SPACE"):
        names[getattr(glfw, f"KEY_{name}")] = name.lower()
    return names


class DesktopWindow:
    """A GLFW window with MuJoCo's renderer; use as a context manager.

    width, height: the window's size [screen px]; title; vsync: wait for the display's
    refresh on swap (off: frames as fast as they render, for measuring).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        width: int = 1280,
        height: int = 720,
        title: str = "squidgets3d",
        vsync: bool = True,
    ) -> None:
        self.model = model
        self.size = (int(width), int(height))
        self.title = title
        self.vsync = vsync
        self.inputs: list[WindowInput] = []
        self.context: mujoco.MjrContext | None = None
        self._window: object | None = None
        self._glfw: ModuleType | None = None  # glfw, while open
        self._gl_get_error: Callable[[], int] | None = None
        self.gl_errors: list[int] = []

    # ------------------------------------------------------------------ life cycle
    def open(self) -> DesktopWindow:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise DisplayUnavailable(NO_DISPLAY_MESSAGE)
        import glfw

        errors: list[str] = []
        glfw.ERROR_REPORTING = "ignore"
        glfw.set_error_callback(lambda code, text: errors.append(_text(text)))
        if not glfw.init():
            raise DisplayUnavailable(
                f"cannot open a window on display {os.environ.get('DISPLAY')!r}: "
                f"{'; '.join(errors) or 'GLFW could not initialise'}"
            )
        self._glfw = glfw
        # no multisampling: resolving it costs ~80 ms a frame in software GL (llvmpipe)
        glfw.window_hint(glfw.SAMPLES, 0)
        window = glfw.create_window(self.size[0], self.size[1], self.title, None, None)
        if not window:
            glfw.terminate()
            self._glfw = None
            raise DisplayUnavailable(
                "cannot create an OpenGL window: " + ("; ".join(errors) or "GLFW said no")
            )
        self._window = window
        glfw.make_context_current(window)
        glfw.swap_interval(1 if self.vsync else 0)
        self.context = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_100)
        address = glfw.get_proc_address("glGetError")
        if address:
            self._gl_get_error = ctypes.cast(address, ctypes.CFUNCTYPE(ctypes.c_uint))
        keys = _key_names(glfw)

        def button(_w: object, which: int, action: int, mods: int) -> None:
            names: dict[int, Button] = {
                glfw.MOUSE_BUTTON_LEFT: "left",
                glfw.MOUSE_BUTTON_RIGHT: "right",
                glfw.MOUSE_BUTTON_MIDDLE: "middle",
            }
            name = names.get(which)
            if name is not None and action in (glfw.PRESS, glfw.RELEASE):
                self.inputs.append(
                    MouseButton(
                        time.perf_counter(),
                        name,
                        action == glfw.PRESS,
                        bool(mods & glfw.MOD_CONTROL),
                        bool(mods & glfw.MOD_SHIFT),
                    )
                )

        def cursor(_w: object, x: float, y: float) -> None:
            self.inputs.append(CursorMove(time.perf_counter(), float(x), float(y)))

        def scroll(_w: object, _x: float, y: float) -> None:
            self.inputs.append(Scroll(time.perf_counter(), float(y)))

        def key(_w: object, code: int, _scan: int, action: int, mods: int) -> None:
            name = keys.get(code)
            if name is not None and action in (glfw.PRESS, glfw.REPEAT):
                self.inputs.append(
                    KeyPress(
                        time.perf_counter(),
                        name,
                        bool(mods & glfw.MOD_CONTROL),
                        bool(mods & glfw.MOD_SHIFT),
                    )
                )

        self._callbacks = (button, cursor, scroll, key)  # keep them alive
        glfw.set_mouse_button_callback(window, button)
        glfw.set_cursor_pos_callback(window, cursor)
        glfw.set_scroll_callback(window, scroll)
        glfw.set_key_callback(window, key)
        return self

    def close(self) -> None:
        glfw = self._glfw
        if glfw is None:
            return
        if self.context is not None:  # MuJoCo's GL objects, while the context is current
            self.context.free()
            self.context = None
        if self._window is not None:
            glfw.destroy_window(self._window)
            self._window = None
        glfw.terminate()
        self._glfw = None

    def __enter__(self) -> DesktopWindow:
        return self.open()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _open_glfw(self) -> ModuleType:
        """glfw, or a clear error when the window is not open (before `open`, after `close`)."""
        if self._glfw is None:
            raise WindowNotOpen(
                "the desktop window is not open: open() it first (a closed one stays closed)"
            )
        return self._glfw

    # ------------------------------------------------------------------ per frame
    def poll(self) -> list[WindowInput]:
        """Process the window system's events; return the inputs since the last poll."""
        self._open_glfw().poll_events()
        out, self.inputs = self.inputs, []
        return out

    @property
    def should_close(self) -> bool:
        return bool(self._open_glfw().window_should_close(self._window))

    def request_close(self) -> None:
        self._open_glfw().set_window_should_close(self._window, True)

    def framebuffer(self) -> mujoco.MjrRect:
        """The viewport: the whole framebuffer [pixels]."""
        w, h = self._open_glfw().get_framebuffer_size(self._window)
        return mujoco.MjrRect(0, 0, int(w), int(h))

    @property
    def x11_id(self) -> int | None:
        """The X11 window id (None on Wayland or before `open`), for tools such as xdotool."""
        if self._glfw is None or self._window is None:
            return None
        try:
            return int(self._glfw.get_x11_window(self._window))
        except Exception:  # not an X11 window
            return None

    def window_size(self) -> tuple[int, int]:
        w, h = self._open_glfw().get_window_size(self._window)
        return int(w), int(h)

    def swap(self) -> None:
        self._open_glfw().swap_buffers(self._window)

    def check_gl(self) -> int:
        """Read OpenGL's error flags (kept in `gl_errors`); returns how many were set."""
        if self._gl_get_error is None:
            return 0
        count = 0
        for _ in range(16):
            code = int(self._gl_get_error())
            if code == 0:
                break
            self.gl_errors.append(code)
            count += 1
        return count

    def read_pixels(self) -> np.ndarray:
        """(h, w, 3) uint8 the framebuffer now, top row first."""
        viewport = self.framebuffer()
        rgb = np.zeros((viewport.height, viewport.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, viewport, self.context)
        return np.flipud(rgb).copy()


def _text(value: object) -> str:
    return value.decode(errors="replace") if isinstance(value, bytes) else str(value)
