"""Headless rendering and the foundation CLI commands, run as a user would."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import scenes
from squidgets3d.cli import main
from squidgets3d.rendering import COLOURS, Overlay, render_image

SKY_AND_GROUND = 0.5  # the character and props cover well under half of a framed picture


def _character_share(image: np.ndarray, scene: scenes.Scene) -> float:
    """Share of pixels that differ from a render with the character hidden."""
    m = scene.model
    saved = m.geom_rgba.copy()
    moving = m.body_weldid[m.geom_bodyid] != 0
    m.geom_rgba[moving, 3] = 0.0
    try:
        empty = render_image(scene, size=(image.shape[1], image.shape[0]))
    finally:
        m.geom_rgba[:] = saved
    return float(np.mean(np.any(np.abs(image.astype(int) - empty.astype(int)) > 24, axis=-1)))


@pytest.mark.parametrize("key", ["stance", "raise", "strike"])
def test_render_shows_the_character(key: str) -> None:
    scene = scenes.load("axe_chopper")
    scene.reset(key)
    image = render_image(scene, size=(320, 240))
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    share = _character_share(image, scene)
    assert 0.03 < share < SKY_AND_GROUND, share


def test_overlay_is_drawn_in_its_colour() -> None:
    scene = scenes.load("axe_chopper")
    line = np.array([[0.3, -0.6, 1.0], [0.3, 0.6, 1.0]])
    image = render_image(scene, size=(320, 240), overlays=[Overlay(line, COLOURS["stroke"], 0.03)])
    plain = render_image(scene, size=(320, 240))
    changed = np.any(image != plain, axis=-1)
    assert changed.mean() > 0.002
    mean = image[changed].mean(0)
    assert mean[0] > mean[2] + 60  # orange: much more red than blue


def test_cli_render_writes_png_of_the_requested_size(tmp_path: Path) -> None:
    out = tmp_path / "raise.png"
    assert main(["render", "--scene", "axe_chopper", "--keyframe", "raise", "--camera", "front",
                 "--size", "400x300", "--out", str(out)]) == 0  # fmt: skip
    assert Image.open(out).size == (400, 300)


def test_cli_errors_are_one_line(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "squidgets3d", "render", "--keyframe", "swing"]
    command += ["--out", str(tmp_path / "x.png")]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "unknown keyframe 'swing'; known: stance, raise, strike" in result.stderr
    assert "Traceback" not in result.stderr


def test_cli_scenes_lists_every_scene(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in scenes.available():
        assert name in out
    assert "47 DoF" in out


def test_cli_demo_writes_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The demo replays a recording (here a one-stroke edit over the axe handle, written by
    the test; by default the bundled one) and says where the pictures and report are."""
    import json

    from squidgets3d.curves import rig_curves
    from squidgets3d.events import ControllerSample, Pose
    from squidgets3d.recording import Recording, RecordingHeader
    from vr import write_recording

    scene = scenes.load("axe_chopper")
    handle = next(c for c in rig_curves(scene) if c.name == "rig:axe_handle")
    ends = handle.world_points(scene.data) + np.array([0.0, 0.0, 0.03])
    points = np.vstack([np.linspace(ends[i], ends[i + 1], 12) for i in range(len(ends) - 1)])
    events = [
        ControllerSample(time=0.01 * (i + 1), hand="right", pose=Pose(p), trigger=1.0)
        for i, p in enumerate(points)
    ]
    events.append(
        ControllerSample(time=0.01 * (len(points) + 1), hand="right", pose=Pose(points[-1]))
    )
    recording = tmp_path / "demo.jsonl"
    header = RecordingHeader(scene="axe_chopper")
    write_recording(recording, Recording(header=header, events=tuple(events)))
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--recording", str(recording)]) == 0
    printed = capsys.readouterr().out
    assert f"pictures: {out / 'edits.png'}" in printed and str(out / "report.json") in printed
    assert (out / "edits.png").stat().st_size > 10_000
    (edit,) = json.loads((out / "report.json").read_text())["edits"]
    assert edit["kind"] == "one_stroke" and edit["curve"] == "rig:axe_handle"
    assert (out / edit["pictures"]["after"]).stat().st_size > 10_000
