"""The desktop camera: a MuJoCo free camera moved like MuJoCo's own viewer moves it.

Right-drag rotates (with shift: about the vertical only), middle-drag or shift+right-drag
pans, the scroll wheel zooms, `reset` returns to the scene's framing (`default_camera`).
Motions go through `mujoco.mjv_moveCamera` with the cursor's motion as fractions of the
window height, as the viewer does. `head_pose` turns a camera frame into the head pose the
engine gets (`HeadSample`), so the matcher weighs depth error from this eye as in VR.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np
import numpy.typing as npt

from squidgets3d.events import Pose
from squidgets3d.rendering import CameraSpec

CameraMotion = Literal["rotate", "rotate_horizontal", "pan", "pan_horizontal", "zoom"]

_ACTIONS: dict[str, int] = {
    "rotate": int(mujoco.mjtMouse.mjMOUSE_ROTATE_V),
    "rotate_horizontal": int(mujoco.mjtMouse.mjMOUSE_ROTATE_H),
    "pan": int(mujoco.mjtMouse.mjMOUSE_MOVE_V),
    "pan_horizontal": int(mujoco.mjtMouse.mjMOUSE_MOVE_H),
    "zoom": int(mujoco.mjtMouse.mjMOUSE_ZOOM),
}
# mjv_moveCamera motion per wheel step; wheel away from the user moves the camera back, as in
# MuJoCo's `simulate` (its platform UI adapter and `mjMOUSE_ZOOM` handling)
ZOOM_PER_SCROLL = 0.02


def camera_spec(camera: mujoco.MjvCamera) -> CameraSpec:
    """The free camera's look-at [m], distance [m], azimuth and elevation [deg]."""
    x, y, z = (float(v) for v in camera.lookat)
    return CameraSpec(
        (x, y, z),
        float(camera.distance),
        float(camera.azimuth),
        float(camera.elevation),
    )


def head_pose(eye: npt.ArrayLike, forward: npt.ArrayLike, up: npt.ArrayLike) -> Pose:
    """The head pose of a camera at `eye` [m] looking along `forward` with `up`: the
    engine's convention (docs/vr.md) is local +y forward, +z up, +x right."""
    f = np.asarray(forward, dtype=float)
    f = f / np.linalg.norm(f)
    u = np.asarray(up, dtype=float)
    u = u - f * float(f @ u)
    u = u / np.linalg.norm(u)
    r = np.cross(f, u)
    rotation = np.column_stack([r, f, u])  # columns: local x, y, z in the world
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.ravel())
    if quat[0] < 0:
        quat = -quat
    return Pose(np.asarray(eye, dtype=float), quat)


class CameraController:
    """Owns the window's `mujoco.MjvCamera` (free) and moves it; `changes` counts motions."""

    def __init__(self, model: mujoco.MjModel, home: CameraSpec) -> None:
        self.model = model
        self.home = home
        self.camera = mujoco.MjvCamera()
        self.changes = 0
        self.reset()

    def set(self, spec: CameraSpec) -> None:
        """Put the camera at `spec`."""
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = spec.lookat
        self.camera.distance = spec.distance
        self.camera.azimuth = spec.azimuth
        self.camera.elevation = spec.elevation
        self.changes += 1

    def reset(self) -> None:
        """Back to the home view."""
        self.set(self.home)

    @property
    def spec(self) -> CameraSpec:
        return camera_spec(self.camera)

    def move(self, motion: CameraMotion, dx: float, dy: float) -> None:
        """Apply a cursor motion of (dx, dy) fractions of the window height (y down).
        "rotate_horizontal" keeps the elevation (MuJoCo's free camera would tilt as well)."""
        if motion == "rotate_horizontal":
            dy = 0.0
        mujoco.mjv_moveCamera(self.model, _ACTIONS[motion], float(dx), float(dy), self.camera)
        self.changes += 1

    def zoom(self, steps: float) -> None:
        """Scroll by `steps` wheel steps (positive, the wheel turned away from the user: the
        camera backs away from the look-at point, as in MuJoCo's viewer)."""
        self.move("zoom", 0.0, -ZOOM_PER_SCROLL * float(steps))
