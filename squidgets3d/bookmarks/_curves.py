"""Bookmarks and chain paths as squidget curves, so strokes select them like any other."""

from __future__ import annotations

import mujoco
import numpy as np

from squidgets3d.bookmarks._board import Board
from squidgets3d.bookmarks._interpolate import joint_dofs
from squidgets3d.curves import SquidgetCurve

BOOKMARK_PREFIX = "bookmark:"
CHAIN_PREFIX = "chain:"


def _world_curve(
    name: str, points: np.ndarray, model: mujoco.MjModel, joints: tuple[str, ...]
) -> SquidgetCurve:
    # bookmarks live on canvases placed in the world: every point is bound to the world body
    return SquidgetCurve(
        name=name,
        kind="bookmark",
        bodies=np.zeros(points.shape[0], dtype=np.intp),
        local_points=points,
        dofs=joint_dofs(model, joints),
        joint_names=joints,
    )


def board_curves(board: Board, model: mujoco.MjModel) -> list[SquidgetCurve]:
    """`bookmark:<name>` for every bookmark and `chain:<name>` for every chain path on the
    visible canvases, in board order (bookmarks first)."""
    shown = {c.name for c in board.visible_canvases()}
    out = [
        _world_curve(f"{BOOKMARK_PREFIX}{b.name}", np.asarray(b.points), model, b.joints)
        for b in board.bookmarks
        if b.canvas in shown
    ]
    for c in board.chains:
        if c.canvas in shown:
            joints = board.bookmark(c.bookmarks[0]).joints
            out.append(_world_curve(f"{CHAIN_PREFIX}{c.name}", board.path(c), model, joints))
    return out


def board_item(curve_name: str) -> tuple[str, str] | None:
    """("bookmark" | "chain", name) for a board curve's name, None for any other curve."""
    if curve_name.startswith(BOOKMARK_PREFIX):
        return "bookmark", curve_name[len(BOOKMARK_PREFIX) :]
    if curve_name.startswith(CHAIN_PREFIX):
        return "chain", curve_name[len(CHAIN_PREFIX) :]
    return None
