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
    framing_camera,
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
    Each picture has two panels, each from one camera for before and after (`edit_cameras`),
    so the change of the pose reads at a glance and nothing is cut off in either: the scene
    (the character and its props, the stroke, the curve and the board) from the model's
    default view and from its side.
    The curve is drawn at each pose in its kind's colour (after: with its former place
    in a paler tone); the stroke (world points, fixed) in `COLOURS["stroke"]`; with a
    `board`, its visible canvases, bookmarks and chains too (the selected one highlighted).
    """
    whole, close = edit_cameras(scene, record, curve, size=size, board=board)
    scene.set_qpos(record.qpos_before)
    former = None if curve is None else curve.world_points(scene.data)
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
            r, g, b = (int(v) for v in 0.45 * kind + 0.55 * 255.0)
            overlays.append(Overlay(former, rgb=(r, g, b), width=0.006, closed=curve.closed))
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
            render_image(scene, camera=c, size=size, overlays=overlays) for c in (whole, close)
        ]
        save_png(np.hstack(panels), folder / name)
        names.append(name)
    return names[0], names[1]


SIDE_TURN = -90.0  # [deg] the second panel looks from the default view's azimuth plus this


def edit_cameras(
    scene: Scene,
    record: EditRecord,
    curve: SquidgetCurve | None,
    *,
    size: tuple[int, int] = PICTURE_SIZE,
    board: Board | None = None,
) -> tuple[CameraSpec, CameraSpec]:
    """The two cameras of an edit's pictures, each fixed for before and after: the model's
    default view and one from its side (azimuth `SIDE_TURN` further, where depth shows),
    each `framing_camera` over both poses of every geom of the character and its props
    (their MuJoCo bounding boxes), the stroke, the curve and the board's overlays: each
    panel shows all of them whole at both poses. `scene`'s pose is overwritten.
    """
    poses = (record.qpos_before, record.qpos_after)
    shown = [] if record.stroke is None else [np.asarray(record.stroke.points)]
    if curve is not None:
        for q in poses:
            scene.set_qpos(q)
            shown.append(curve.world_points(scene.data))
    if board is not None:
        shown += [o.points for o in board_overlays(board)]
    front = framing_camera(scene, poses, size=size, extra_points=shown)
    side = framing_camera(
        scene, poses, size=size, extra_points=shown, azimuth=front.azimuth + SIDE_TURN
    )
    return front, side


SHEET_SIZE = (400, 300)  # (width, height) [px] of each pose on a chain's contact sheet


def chain_sheet(
    scene: Scene,
    board: Board,
    chain: str,
    sequence: list[tuple[str, np.ndarray, float]],
    folder: Path,
) -> str:
    """`chain_<name>.png`: the chain's timed poses tiled left to right, top to bottom, one
    camera for all (`framing_camera` over every pose and the board: nothing is cut off in
    any tile), with the board drawn and each tile labelled with its parameter and time.
    Returns the file name."""
    drawn = [o.points for o in board_overlays(board)]
    camera = framing_camera(scene, [q for _, q, _ in sequence], size=SHEET_SIZE, extra_points=drawn)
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
