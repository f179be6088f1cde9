"""Live-test client: run the headset frame loop on a tiny scene, write what happened to JSON.

    python headset_client.py OUT.json FRAMES [GRAPHICS]

Renders FRAMES frames through `vr.headset.HeadsetView` (OpenGL binding GRAPHICS: egl, glx or
auto, the default) and records the binding used, counts, frame times and, from the last frame,
where the red box shows in each eye.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import mujoco
import numpy as np

from vr.errors import VRError
from vr.headset import HeadsetView

# A red box 1 m in front of the default head (world +y), 0.6 m below eye height.
SCENE = """
<mujoco>
  <visual><global offwidth="64" offheight="64"/></visual>
  <worldbody>
    <light pos="0 0 3"/>
    <geom type="plane" size="3 3 .1" rgba=".3 .3 .3 1"/>
    <body pos="0 1 1"><geom type="box" size=".1 .1 .1" rgba="1 0 0 1"/></body>
  </worldbody>
</mujoco>
"""


def red_centroid(image: np.ndarray) -> list[float] | None:
    """(column, row from the top) of the red pixels, as fractions of the image size."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    mask = (r > 100) & (g < 60) & (b < 60)
    if mask.sum() < 10:
        return None
    rows, cols = np.nonzero(mask[::-1])  # mjr_readPixels is bottom row first
    return [float(cols.mean() / image.shape[1]), float(rows.mean() / image.shape[0])]


def check_frames(result: dict, frames: int) -> str:
    """Assert what a run of this client wrote: `frames` frames, >= 20 rendered, both eyes,
    the red box 1 m ahead and 0.6 m below the eyes in each, centred horizontally (within the
    eye offset) and below the middle. Returns a one-line report."""
    assert result["frames"] == frames, result
    assert result["rendered"] >= 20, result
    assert len(result["eyes"]) == 2, result
    # xrGetOpenGLGraphicsRequirementsKHR was called before the session and the context meets
    # its minimum.
    (low, high), version = result["gl_supported"], result["gl_version"]
    assert tuple(version) >= tuple(low) and tuple(high) >= tuple(low) > (0, 0), result
    for centroid in result["red"]:
        assert centroid is not None, result
        column, row = centroid
        assert 0.3 < column < 0.7 and row > 0.5, result
    # (Monado's remote HMD reports both views at the head centre, so there is no parallax.)
    return (
        f"headset ({result['graphics']}, OpenGL {version[0]}.{version[1]}, runtime "
        f"{low[0]}.{low[1]}-{high[0]}.{high[1]}): {result['rendered']}/{result['frames']} frames "
        f"rendered, frame time p50 {result['p50'] * 1e3:.0f} ms, p95 {result['p95'] * 1e3:.0f} ms"
    )


def main() -> int:
    out, frames = Path(sys.argv[1]), int(sys.argv[2])
    graphics = sys.argv[3] if len(sys.argv) > 3 else "auto"
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    try:
        with HeadsetView(
            model, data, max_eye_size=160, keep_images=True, graphics=graphics
        ) as view:
            stats = view.run(frames)
            images = view.last_images
            chosen = view.graphics
            gl_version, gl_supported = view.opengl_version, view.opengl_supported
    except VRError as exc:
        print(f"squidgets3d: {exc}", file=sys.stderr)
        return 2
    out.write_text(
        json.dumps(
            {
                "graphics": chosen,
                "gl_version": gl_version,
                "gl_supported": gl_supported,
                "frames": stats.frames,
                "rendered": stats.rendered,
                "p50": stats.percentile(50),
                "p95": stats.percentile(95),
                "eyes": [list(image.shape) for image in images],
                "red": [red_centroid(image) for image in images],
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
