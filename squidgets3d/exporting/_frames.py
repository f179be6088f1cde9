"""Image sequences and videos of poses played over time (a replay's keyframes, a chain).

`pose_frames(model, keys, fps)` plays timed keys (`squidgets3d.replay.play_keyframes`) at a
frame rate; `write_frames` renders them headless to `frame_00000.png`, ...; `write_video`
encodes them to mp4 through imageio-ffmpeg (`pip install squidgets3d[video]`) when it is
installed, and says what to install otherwise.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.errors import InputError
from squidgets3d.rendering import CameraSpec, default_camera, render_image, save_png

Key = tuple[str, float, np.ndarray]


def pose_frames(model: mujoco.MjModel, keys: Sequence[Key], fps: float) -> np.ndarray:
    """(n, nq) poses: the keys (name, time [s], qpos) played from the first key's time to
    the last's at `fps` frames per second (both ends included)."""
    from squidgets3d.replay import play_keyframes

    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps: expected frames per second > 0, got {fps!r}")
    if not keys:
        raise InputError("frames: expected at least one key")
    start, end = float(keys[0][1]), float(keys[-1][1])
    count = max(1, round((end - start) * fps) + 1)
    return play_keyframes(model, keys, start + np.arange(count) / fps)


def _images(
    scene: Scene, poses: np.ndarray, camera: str | CameraSpec | None, size: tuple[int, int]
) -> list[np.ndarray]:
    view = camera if camera is not None else default_camera(scene)  # fixed for the sequence
    saved = scene.qpos
    out = []
    try:
        for q in poses:
            scene.set_qpos(q)
            out.append(render_image(scene, camera=view, size=size))
    finally:
        scene.set_qpos(saved)
    return out


def write_frames(
    scene: Scene,
    poses: np.ndarray,
    folder: str | os.PathLike[str],
    *,
    camera: str | CameraSpec | None = None,
    size: tuple[int, int] = (640, 480),
) -> list[Path]:
    """Render each pose (n, nq) to `folder/frame_NNNNN.png`; the scene's pose is kept."""
    out = Path(folder)
    return [
        save_png(image, out / f"frame_{i:05d}.png")
        for i, image in enumerate(_images(scene, np.asarray(poses), camera, size))
    ]


def write_video(
    scene: Scene,
    poses: np.ndarray,
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    camera: str | CameraSpec | None = None,
    size: tuple[int, int] = (640, 480),
) -> Path:
    """Encode the poses (n, nq) rendered headless as an H.264 mp4 at `fps`."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError(
            "mp4 export needs imageio-ffmpeg: pip install 'squidgets3d[video]' "
            "(or write an image sequence with --frames DIR)"
        ) from None
    if size[0] % 2 or size[1] % 2:
        raise InputError(f"mp4 export: width and height must be even, got {size[0]}x{size[1]}")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.stem}.partial{out.suffix or '.mp4'}")  # then renamed
    writer = imageio_ffmpeg.write_frames(
        str(partial), size, fps=fps, codec="libx264", pix_fmt_out="yuv420p", macro_block_size=1
    )
    writer.send(None)
    try:
        for image in _images(scene, np.asarray(poses), camera, size):
            writer.send(np.ascontiguousarray(image))
    finally:
        writer.close()
    os.replace(partial, out)  # a finished file or none: never a truncated one
    return out
