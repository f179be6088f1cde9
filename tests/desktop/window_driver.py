"""Drives `squidgets3d desktop` in a subprocess on an Xvfb display with real X events."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from squidgets3d.desktop import ViewFrame

STARTUP_TIMEOUT = 180.0  # [s] the matcher's kernels compile on a fresh machine
STEP_TIMEOUT = 120.0  # [s] an edit on a loaded 2-core machine


class DesktopProcess:
    """`squidgets3d desktop` running on `display`, with its state file and recording."""

    def __init__(self, display: str, folder: Path, *args: str) -> None:
        self.display = display
        self.recording = folder / "desktop.jsonl"
        self.state_file = folder / "state.json"
        self.summary_file = folder / "summary.json"
        env = dict(os.environ, DISPLAY=display)
        env.pop("MUJOCO_GL", None)
        env.pop("PYOPENGL_PLATFORM", None)
        self.process = subprocess.Popen(
            [
                sys.executable, "-m", "squidgets3d", "desktop", "--record", str(self.recording),
                "--state-file", str(self.state_file), "--summary", str(self.summary_file),
                "--no-vsync", "--size", "1280x720", *args,
            ],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        self.window_id = ""

    def state(self) -> dict[str, Any]:
        try:
            return json.loads(self.state_file.read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return {}

    def wait(
        self, condition: Callable[[dict[str, Any]], bool], what: str, timeout: float = STEP_TIMEOUT
    ) -> dict[str, Any]:
        """The first state (re-read as the window rewrites it) that meets `condition`."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                _out, err = self.process.communicate()
                raise AssertionError(f"the window exited ({self.process.returncode}): {err}")
            state = self.state()
            if state and condition(state):
                return state
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; last state {self.state()}")

    def wait_ready(self) -> dict[str, Any]:
        state = self.wait(lambda s: s.get("frames", 0) >= 3, "the first frames", STARTUP_TIMEOUT)
        self.window_id = str(state["x11_window"])
        return state

    def xdotool(self, *args: str) -> str:
        out = subprocess.run(
            ["xdotool", *args],
            env=dict(os.environ, DISPLAY=self.display),
            capture_output=True,
            text=True,
            timeout=60,
        )
        if out.returncode != 0:
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
            window = "running" if self.process.poll() is None else "exited"
            err = "" if window == "running" else self.process.communicate()[1]
            raise AssertionError(f"xdotool {args[:3]} failed ({out.stderr}); window {window} {err}")
        return out.stdout

    def drag(
        self, button: int, pixels: Sequence[tuple[float, float]], *, ctrl: bool = False
    ) -> None:
        """Press `button` at the first window pixel, move through the rest, release (one
        xdotool run, 15 ms between moves)."""
        w = self.window_id
        moves: list[str] = []
        for x, y in pixels[1:]:
            moves += ["mousemove", "--window", w, str(round(x)), str(round(y)), "sleep", "0.015"]
        x0, y0 = pixels[0]
        keys_down = ["keydown", "ctrl"] if ctrl else []
        keys_up = ["keyup", "ctrl"] if ctrl else []
        self.xdotool(
            "mousemove", "--window", w, str(round(x0)), str(round(y0)), "sleep", "0.05",
            *keys_down, "mousedown", str(button), "sleep", "0.05", *moves,
            "mouseup", str(button), *keys_up,
        )  # fmt: skip

    def key(self, *names: str) -> None:
        self.xdotool("key", "--window", self.window_id, *names)

    def finish(self, timeout: float = STEP_TIMEOUT) -> tuple[int, str, str, dict[str, Any]]:
        """Quit with Q; (exit code, stdout, stderr, summary)."""
        if self.process.poll() is None:
            try:
                self.key("q")
            except AssertionError:
                self.process.send_signal(signal.SIGTERM)
        try:
            out, err = self.process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            out, err = self.process.communicate()
        summary = json.loads(self.summary_file.read_text()) if self.summary_file.exists() else {}
        return self.process.returncode, out, err, summary

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate()


def view_of(state: dict[str, Any]) -> ViewFrame:
    v = state["view"]
    return ViewFrame(
        eye=np.array(v["eye"]), forward=np.array(v["forward"]), up=np.array(v["up"]),
        near=v["near"], bottom=v["bottom"], top=v["top"], aspect=v["aspect"], center=v["center"],
    )  # fmt: skip


def to_pixels(state: dict[str, Any], points: np.ndarray) -> list[tuple[float, float]]:
    """Window pixels (x from the left, y from the top) of world points (n, 3)."""
    rel = view_of(state).project(points)
    w, h = state["window"]
    return [(float(rx * w), float((1.0 - ry) * h)) for rx, ry in rel]
