"""Live-test client: run the headset frame loop on a tiny scene, write what happened to JSON.

    python headset_client.py OUT.json FRAMES

Renders FRAMES frames through `vr.headset.HeadsetView` (EGL surfaceless, OpenGL binding) and
records counts, frame times and, from the last frame, where the red box shows in each eye.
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


def main() -> int:
    out, frames = Path(sys.argv[1]), int(sys.argv[2])
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    try:
        with HeadsetView(model, data, max_eye_size=160, keep_images=True) as view:
            stats = view.run(frames)
            images = view.last_images
    except VRError as exc:
        print(f"squidgets3d: {exc}", file=sys.stderr)
        return 2
    out.write_text(
        json.dumps(
            {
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
