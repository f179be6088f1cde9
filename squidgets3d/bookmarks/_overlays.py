"""How the board is drawn: canvas outlines, bookmarks and chain paths (paper's bookmark colour)."""

from __future__ import annotations

import numpy as np

from squidgets3d.bookmarks._board import Board
from squidgets3d.rendering import COLOURS, Overlay

CANVAS_RGB = (150, 150, 160)  # a quiet grey frame: the canvas is a place, not a curve


def board_overlays(board: Board, *, highlight: str | None = None) -> list[Overlay]:
    """Overlays for every visible canvas: its frame, its bookmarks in the paper's bookmark
    colour, and chain paths (dots at the bookmarks they pass, a ring where the chain's
    parameter is). `highlight`: a board curve name ("bookmark:..." or "chain:...") drawn
    in the selection colour."""
    out: list[Overlay] = []
    shown = {c.name for c in board.visible_canvases()}
    for canvas in board.visible_canvases():
        out.append(Overlay(canvas.corners(), rgb=CANVAS_RGB, width=0.004, closed=True))
    for b in board.bookmarks:
        if b.canvas in shown:
            rgb = COLOURS["selected"] if highlight == f"bookmark:{b.name}" else COLOURS["bookmark"]
            pts = np.asarray(b.points)
            out.append(Overlay(pts, rgb=rgb, width=0.008, dots=pts.shape[0] < 3, layer=1))
    for c in board.chains:
        if c.canvas not in shown:
            continue
        path = board.path(c)
        rgb = COLOURS["selected"] if highlight == f"chain:{c.name}" else COLOURS["bookmark"]
        out.append(Overlay(path, rgb=rgb, width=0.004, dots=True, layer=1))
        point = board.chain_point(c)
        start = board.bookmark(point.first).midpoint
        end = board.bookmark(point.second).midpoint
        at = start + point.weight * (end - start)
        out.append(Overlay(at[None, :], rgb=COLOURS["stroke"], width=0.02, dots=True, layer=2))
    return out
