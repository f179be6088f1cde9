"""What is under the cursor: MuJoCo's own ray cast (`mjv_select`) and the camera it casts from.

`view_frame(scene, aspect)` reads the camera MuJoCo just set up in an `MjvScene` (after
`mjv_updateScene`) as a `ViewFrame`; `surface_hit` asks `mujoco.mjv_select` for the first
geom under a viewport point and keeps the hit only when it lies on the character (a body
that moves: `moving_bodies`), never on the floor or a fixed prop behind it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from squidgets3d.desktop._lift import ViewFrame


def moving_bodies(model: mujoco.MjModel) -> np.ndarray:
    """(nbody,) bool: bodies that are not welded to the world (the character, carried props)."""
    moving: np.ndarray = np.asarray(model.body_weldid) != 0
    return moving


def view_frame(scene: mujoco.MjvScene, aspect: float) -> ViewFrame:
    """The camera of `scene` (both eyes averaged, as `mjv_select` does) for a viewport of
    width / height `aspect`."""
    cam = mujoco.mjv_averageCamera(scene.camera[0], scene.camera[1])
    return ViewFrame(
        eye=np.array(cam.pos, dtype=float),
        forward=np.array(cam.forward, dtype=float),
        up=np.array(cam.up, dtype=float),
        near=float(cam.frustum_near),
        bottom=float(cam.frustum_bottom),
        top=float(cam.frustum_top),
        aspect=float(aspect),
        center=float(cam.frustum_center),
    )


def surface_hit(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    option: mujoco.MjvOption,
    scene: mujoco.MjvScene,
    aspect: float,
    relx: float,
    rely: float,
    accept: np.ndarray,
) -> np.ndarray | None:
    """(3,) [m] the first surface point under viewport point (relx, rely) (fractions from the
    left and from the bottom) when it is on a body with `accept[body]`, else None."""
    point = np.zeros(3)
    geom, flex, skin = (np.full(1, -1, dtype=np.int32) for _ in range(3))
    body = mujoco.mjv_select(
        model, data, option, float(aspect), float(relx), float(rely), scene, point, geom, flex, skin
    )
    if body < 0 or not accept[body]:
        return None
    return point
