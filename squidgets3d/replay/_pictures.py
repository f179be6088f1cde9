"""Before/after pictures of an edit: the scene, the stroke (orange) and the matched curve."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from scenes import Scene
from squidgets3d.bookmarks import Board, board_overlays
from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine import EditRecord
from squidgets3d.rendering import (
    COLOURS,
    CameraSpec,
    Overlay,
    contact_sheet,
    default_camera,
    render_image,
    save_png,
)

PICTURE_SIZE = (640, 480)  # (width, height) [px] of each of the two panels


def edit_pictures(
    scene: Scene,
    record: EditRecord,
    curve: SquidgetCurve | None,
    folder: Path,
    stem: str,
    *,
    size: tuple[int, int] = PICTURE_SIZE,
    board: Board | None = None,
) -> tuple[str, str]:
    """Render `record`'s pose before and after into `folder/stem_before.png` and
    `_after.png`; returns the two file names (relative to `folder`).

    `scene` is a scene of the same model used only for drawing (its pose is overwritten).
    Both pictures use one camera, so the change is visible: it looks at the middle of the
    curve (before and after) and the stroke, from the default framing's azimuth and
    elevation, at a distance that shows all of them (at least 1.6 m).
    For a bookmark or chain (it stays on its canvas) the close-up frames the character too.
    Each picture has two panels: the whole character (one framing for before and after,
    so the change of the pose reads at a glance) and that close-up.
    The curve is drawn at each pose in its kind's colour (after: with its former place
    in a paler tone); the stroke (world points, fixed) in `COLOURS["stroke"]`; with a
    `board`, its visible canvases, bookmarks and chains too (the selected one highlighted).
    """
    shown = [] if record.stroke is None else [np.asarray(record.stroke.points)]
    scene.set_qpos(record.qpos_before)
    whole = default_camera(scene)
    former = None if curve is None else curve.world_points(scene.data)
    for q in (record.qpos_before, record.qpos_after):
        scene.set_qpos(q)
        if curve is not None:
            shown.append(curve.world_points(scene.data))
        if curve is not None and curve.kind == "bookmark":
            # a bookmark or chain stays on its canvas while the character moves: frame both
            shown.append(scene.data.xpos[scene.character_bodies()])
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
        overlays = [] if board is None else board_overlays(board, highlight=record.curve)
        if (
            curve is not None
            and former is not None
            and when == "after"
            and curve.kind != "bookmark"
        ):
            kind = np.array(COLOURS.get(curve.kind, COLOURS["selected"]), dtype=float)
            pale = tuple(int(v) for v in 0.45 * kind + 0.55 * 255.0)
            overlays.append(Overlay(former, rgb=pale, width=0.006, closed=curve.closed))  # type: ignore[arg-type]
        if curve is not None:
            overlays.append(
                Overlay(
                    curve.world_points(scene.data),
                    rgb=COLOURS.get(curve.kind, COLOURS["selected"]),
                    width=0.008,
                    layer=1,  # over the (wider) stroke: both stay visible
                    closed=curve.closed,
                )
            )
        if record.stroke is not None:
            pts = np.asarray(record.stroke.points)
            overlays.append(Overlay(pts, rgb=COLOURS["stroke"], width=0.014, dots=pts.shape[0] < 3))
        name = f"{stem}_{when}.png"
        panels = [
            render_image(scene, camera=c, size=size, overlays=overlays) for c in (whole, camera)
        ]
        save_png(np.hstack(panels), folder / name)
        names.append(name)
    return names[0], names[1]


SHEET_SIZE = (400, 300)  # (width, height) [px] of each pose on a chain's contact sheet


def chain_sheet(
    scene: Scene,
    board: Board,
    chain: str,
    sequence: list[tuple[str, np.ndarray, float]],
    folder: Path,
) -> str:
    """`chain_<name>.png`: the chain's timed poses tiled left to right, top to bottom, one
    camera for all (the default framing at the first pose), with the board drawn and each
    tile labelled with its parameter and time. Returns the file name."""
    scene.set_qpos(sequence[0][1])
    camera = default_camera(scene)
    the_chain = board.chain(chain)
    marks = board.bookmark_parameters(chain)
    images, labels = [], []
    for _, q, t in sequence:
        p = t / sequence[-1][2] if sequence[-1][2] > 0 else 0.0
        p = min(max(p, 0.0), 1.0)
        scene.set_qpos(q)
        at = next((i for i, m in enumerate(marks) if abs(m - p) < 1e-9), None)
        mark = f" = {the_chain.bookmarks[at]}" if at is not None else ""
        shown = board.with_chain(replace(the_chain, parameter=p))  # the ring where this pose is
        images.append(
            render_image(scene, camera=camera, size=SHEET_SIZE, overlays=board_overlays(shown))
        )
        labels.append(f"p={p:.3f} t={t:.2f}s{mark}")
    name = f"chain_{chain}.png"
    save_png(contact_sheet(images, labels, columns=3), folder / name)
    return name
