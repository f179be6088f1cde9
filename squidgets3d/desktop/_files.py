"""What a desktop session writes besides its recording: MJCF keyframes and its state file."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from scenes import Scene
from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.desktop._lift import ViewFrame
from squidgets3d.rendering import CameraSpec


def write_keyframes(
    scene: Scene, poses: Sequence[tuple[str, np.ndarray]], stem: Path, *, comment: str
) -> tuple[Path, Path]:
    """Write the poses (name, qpos (nq,)) as `<stem>_keyframes.xml` (the `<key>`s alone) and
    `<stem>_scene.xml` (the scene with them, for MuJoCo's viewer), each atomically; returns
    both paths."""
    from squidgets3d.replay import keyframes_xml, write_scene_with_keyframes

    keys = stem.with_name(stem.name + "_keyframes.xml")
    atomic_write_text(keys, keyframes_xml(scene.model, list(poses), comment=comment))
    scene_file = stem.with_name(stem.name + "_scene.xml")
    write_scene_with_keyframes(scene, list(poses), scene_file, comment=comment)
    return keys, scene_file


def camera_json(spec: CameraSpec) -> dict[str, object]:
    """A free camera as JSON: look-at [m], distance [m], azimuth, elevation [deg]."""
    return {
        "lookat": list(spec.lookat),
        "distance": spec.distance,
        "azimuth": spec.azimuth,
        "elevation": spec.elevation,
    }


def view_json(view: ViewFrame) -> dict[str, object]:
    """A `ViewFrame` as JSON (its constructor's arguments)."""
    return {
        "eye": view.eye.tolist(),
        "forward": view.forward.tolist(),
        "up": view.up.tolist(),
        "near": view.near,
        "bottom": view.bottom,
        "top": view.top,
        "aspect": view.aspect,
        "center": view.center,
    }


def write_json_atomically(path: Path, value: object) -> None:
    """Replace `path` by `value` as JSON atomically (`squidgets3d.atomic_write`): a reader
    never sees half a file."""
    atomic_write_text(path, json.dumps(value))
