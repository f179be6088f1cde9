"""Before/after pictures of an edit: the scene, the stroke (orange) and the matched curve."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine import EditRecord
from squidgets3d.rendering import (
    COLOURS,
    CameraSpec,
    Overlay,
    default_camera,
    render_image,
    save_png,
)

PICTURE_SIZE = (800, 600)  # (width, height) [px]


def edit_pictures(
    scene: Scene,
    record: EditRecord,
    curve: SquidgetCurve | None,
    folder: Path,
    stem: str,
    *,
    size: tuple[int, int] = PICTURE_SIZE,
) -> tuple[str, str]:
    """Render `record`'s pose before and after into `folder/stem_before.png` and
    `_after.png`; returns the two file names (relative to `folder`).

    `scene` is a scene of the same model used only for drawing (its pose is overwritten).
    Both pictures use one camera, so the change is visible: it looks at the middle of the
    curve (before and after) and the stroke, from the default framing's azimuth and
    elevation, at a distance that shows all of them (at least 1.6 m).
    The curve is drawn at each pose in its kind's colour; the stroke (world
    points, fixed) in `COLOURS["stroke"]`.
    """
    shown = [] if record.stroke is None else [np.asarray(record.stroke.points)]
    for q in (record.qpos_before, record.qpos_after):
        scene.set_qpos(q)
        if curve is not None:
            shown.append(curve.world_points(scene.data))
    camera = default_camera(scene)
    if shown:
        pts = np.vstack(shown)
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        radius = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) / 2
        camera = CameraSpec(
            tuple(float(v) for v in centre),  # type: ignore[arg-type]
            max(1.6, 4.0 * radius),
            camera.azimuth,
            camera.elevation,
        )
    names = []
    for when, q in (("before", record.qpos_before), ("after", record.qpos_after)):
        scene.set_qpos(q)
        overlays = []
        if curve is not None:
            overlays.append(
                Overlay(
                    curve.world_points(scene.data),
                    rgb=COLOURS.get(curve.kind, COLOURS["selected"]),
                    width=0.008,
                    closed=curve.closed,
                )
            )
        if record.stroke is not None:
            pts = np.asarray(record.stroke.points)
            overlays.append(Overlay(pts, rgb=COLOURS["stroke"], width=0.006, dots=pts.shape[0] < 3))
        name = f"{stem}_{when}.png"
        save_png(render_image(scene, camera=camera, size=size, overlays=overlays), folder / name)
        names.append(name)
    return names[0], names[1]
