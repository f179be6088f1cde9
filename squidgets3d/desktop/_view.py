"""One desktop frame drawn: the scene by MuJoCo, the overlays, the status line, the help.

`SceneView` owns the `MjvScene` and `MjvOption` the window renders with; `draw` takes the
session (pose in its `MjData`), the camera and the frame's content (`squidgets3d.overlays`)
and renders it into the window's viewport with `mjr_render` and `mjr_overlay`.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import numpy.typing as npt

from squidgets3d.desktop._lift import ViewFrame
from squidgets3d.desktop._pick import view_frame
from squidgets3d.overlays import CURVE_WIDTH, FrameContent, add_overlay
from squidgets3d.rendering import Overlay

MAX_GEOMS = 20000
HINT = ("H", "help")
PULL = 0.15  # [m] highlights are drawn this much nearer the eye, along their own rays


def pulled_toward(overlay: Overlay, eye: npt.ArrayLike, distance: float = PULL) -> Overlay:
    """The overlay with every point moved `distance` [m] towards `eye` along the line to it
    (at most half-way): it covers exactly the same pixels, in front of the body it lies on
    or runs through (a rig curve runs inside its limb, a stroke's samples lie on the skin)."""
    e = np.asarray(eye, dtype=float)
    offset = e - overlay.points
    length = np.linalg.norm(offset, axis=1, keepdims=True)
    step = np.minimum(distance / np.maximum(length, 1e-9), 0.5)
    return dataclasses.replace(overlay, points=overlay.points + offset * step)


def highlights_in_front(content: FrameContent, eye: npt.ArrayLike) -> FrameContent:
    """`content` with its wide overlays (live match, selection, alternates, strokes) pulled
    towards the eye (`pulled_toward`); the plain curves stay where they are."""
    overlays = tuple(
        pulled_toward(o, eye) if o.width > CURVE_WIDTH else o for o in content.overlays
    )
    return dataclasses.replace(content, overlays=overlays)


class SceneView:
    """Renders frames of one model; `shadows` turns on shadows, reflections and the skybox
    (about 7x the frame time in software GL)."""

    def __init__(self, model: mujoco.MjModel, *, shadows: bool = False) -> None:
        self.model = model
        self.option = mujoco.MjvOption()
        self.scene = mujoco.MjvScene(model, maxgeom=MAX_GEOMS)
        for flag in (
            mujoco.mjtRndFlag.mjRND_SHADOW,
            mujoco.mjtRndFlag.mjRND_REFLECTION,
            mujoco.mjtRndFlag.mjRND_SKYBOX,
        ):
            self.scene.flags[flag] = int(shadows)
        self.overlays = 0  # overlays drawn in the last frame

    def update(self, data: mujoco.MjData, camera: mujoco.MjvCamera) -> None:
        """The scene's geoms for `data`'s pose seen from `camera` (no overlays yet)."""
        mujoco.mjv_updateScene(
            self.model, data, self.option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene
        )

    def frame(self, viewport: mujoco.MjrRect) -> ViewFrame:
        """The camera of the last `update` as a `ViewFrame` for `viewport`."""
        return view_frame(self.scene, max(1, viewport.width) / max(1, viewport.height))

    def draw(
        self,
        context: mujoco.MjrContext,
        viewport: mujoco.MjrRect,
        content: FrameContent,
        *,
        help_text: tuple[tuple[str, str], tuple[str, str]] | None = None,
        banner: str = "",
    ) -> None:
        """Render the updated scene with `content`'s overlays and status, and the help
        (`help_lines()`: mouse, keys) when given."""
        for overlay in content.overlays:
            add_overlay(self.scene, overlay)
        self.overlays = len(content.overlays)
        mujoco.mjr_render(viewport, self.scene, context)
        font = mujoco.mjtFont.mjFONT_NORMAL
        mujoco.mjr_overlay(
            font,
            mujoco.mjtGridPos.mjGRID_BOTTOMLEFT,
            viewport,
            content.status[0],
            content.status[1],
            context,
        )
        if help_text is not None:  # two panels: one overlay holds a few hundred characters
            (mouse_keys, mouse_help), (keys, keys_help) = help_text
            mujoco.mjr_overlay(
                font, mujoco.mjtGridPos.mjGRID_TOPLEFT, viewport, mouse_keys, mouse_help, context
            )
            mujoco.mjr_overlay(
                font, mujoco.mjtGridPos.mjGRID_TOPRIGHT, viewport, keys, keys_help, context
            )
        else:
            mujoco.mjr_overlay(
                font, mujoco.mjtGridPos.mjGRID_TOPRIGHT, viewport, HINT[0], HINT[1], context
            )
        if banner:
            mujoco.mjr_overlay(
                font, mujoco.mjtGridPos.mjGRID_BOTTOMRIGHT, viewport, banner, "", context
            )
