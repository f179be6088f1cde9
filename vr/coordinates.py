"""The one conversion between OpenXR's stage space and the scene's world frame.

OpenXR stage space: metres, y up, x right, -z forward (the way the user faces at
calibration), quaternions (x, y, z, w). Scene world (MuJoCo): metres, z up, quaternions
(w, x, y, z).

With the default `StagePlacement` (stage origin at the world origin, yaw 0, scale 1) the axes
map as: OpenXR +x -> world +x, OpenXR +y (up) -> world +z, OpenXR -z (forward) -> world +y.
This is the rotation `R0` = 90 degrees about x. The placement then turns the stage about the
world z axis by `yaw`, scales it by `scale` and moves its origin to (x, y, z).

Orientations are converted as frames, not just re-expressed: a body's local axes follow the
same axis map, so a controller held upright and pointing forward (identity in OpenXR) is the
identity in the world too, and its pointing direction is its local +y in the world frame
(OpenXR's local -z). In formulas, with `M = Rz(yaw) @ R0`:

    p_world = scale * M @ p_openxr + (x, y, z)
    R_world = M @ R_openxr @ R0^T

`openxr_pose_to_world` is the only function that turns OpenXR data into world data;
`world_pose_to_openxr` is its inverse (used to script the runtime in tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from squidgets3d.events import Pose
from vr.errors import VRError

_HALF_SQRT2 = math.sqrt(0.5)
# R0 as a quaternion (w, x, y, z): +90 degrees about x (maps y -> z, z -> -y).
_Q_R0 = np.array([_HALF_SQRT2, _HALF_SQRT2, 0.0, 0.0])
_R0 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


class PlacementError(VRError, ValueError):
    """A stage placement that is not finite or has a non-positive scale."""


@dataclass(frozen=True)
class StagePlacement:
    """Where the user's OpenXR stage sits in the scene.

    `x, y, z` [m]: the world position of the stage origin (the floor point the user
    calibrated as centre). `yaw` [rad]: rotation of the stage about world +z (0: the user's
    forward is world +y). `scale`: world metres per stage metre (1: life size).
    """

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0
    scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "z", "yaw", "scale"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise PlacementError(f"stage.{name}: expected a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise PlacementError(f"stage.{name}: must be finite, got {value}")
            object.__setattr__(self, name, float(value))
        if self.scale <= 0.0:
            raise PlacementError(f"stage.scale: must be > 0, got {self.scale}")

    @classmethod
    def parse(cls, text: str) -> StagePlacement:
        """Parse the CLI form "x,y,z,yaw": metres and degrees (for example "0,-1.5,0,90")."""
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 4:
            raise PlacementError(
                f"--stage: expected x,y,z,yaw (metres, metres, metres, degrees), got {text!r}"
            )
        try:
            x, y, z, yaw_deg = (float(p) for p in parts)
        except ValueError as exc:
            raise PlacementError(f"--stage: expected four numbers, got {text!r}") from exc
        return cls(x=x, y=y, z=z, yaw=math.radians(yaw_deg))

    @property
    def translation(self) -> np.ndarray:
        """(3,) [m] world position of the stage origin."""
        return np.array([self.x, self.y, self.z])

    def rotation_quaternion(self) -> np.ndarray:
        """(4,) (w, x, y, z): the rotation M = Rz(yaw) @ R0 from stage axes to world axes."""
        half = 0.5 * self.yaw
        q_yaw = np.array([math.cos(half), 0.0, 0.0, math.sin(half)])
        return _quat_multiply(q_yaw, _Q_R0)

    def rotation_matrix(self) -> np.ndarray:
        """(3, 3): M = Rz(yaw) @ R0, stage axes to world axes."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        matrix: np.ndarray = rz @ _R0
        return matrix


def _quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (w, x, y, z) quaternions (MuJoCo's)."""
    out = np.empty(4)
    mujoco.mju_mulQuat(out, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return out


def _conjugate(q: np.ndarray) -> np.ndarray:
    out = np.empty(4)
    mujoco.mju_negQuat(out, np.asarray(q, dtype=float))
    return out


def _canonical(q: np.ndarray) -> np.ndarray:
    """Unit quaternion whose first clearly non-zero component (w, then x, y, z) is positive:
    q and -q are the same rotation. (The sign of a w within rounding of 0 would flip between
    two conversions of the same rotation.)"""
    unit: np.ndarray = q / np.linalg.norm(q)
    for component in unit:
        if abs(component) > 1e-9:
            return -unit if component < 0.0 else unit
    return unit


def _as_vector(value: npt.ArrayLike, size: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise VRError(f"{what}: expected {size} finite numbers, got {np.asarray(value).tolist()}")
    return arr


def openxr_pose_to_world(
    position: npt.ArrayLike,
    orientation_xyzw: npt.ArrayLike,
    placement: StagePlacement | None = None,
) -> Pose:
    """Convert an OpenXR stage-space pose to a world-frame `Pose`.

    position: (3,) [m] in OpenXR stage space (y up). orientation_xyzw: (4,) OpenXR
    quaternion (x, y, z, w), normalised here. placement: the stage in the scene (default:
    origin, yaw 0, scale 1). Returns the pose in the world frame (z up, (w, x, y, z)).
    """
    placement = placement if placement is not None else StagePlacement()
    p = _as_vector(position, 3, "openxr position")
    qx, qy, qz, qw = _as_vector(orientation_xyzw, 4, "openxr orientation")
    q_xr = np.array([qw, qx, qy, qz])
    norm = float(np.linalg.norm(q_xr))
    if norm < 1e-6:
        raise VRError("openxr orientation: zero quaternion (orientation not valid?)")
    q_m = placement.rotation_quaternion()
    q_world = _quat_multiply(_quat_multiply(q_m, q_xr / norm), _conjugate(_Q_R0))
    p_world = placement.scale * (placement.rotation_matrix() @ p) + placement.translation
    return Pose(position=p_world, orientation=_canonical(q_world))


def world_pose_to_openxr(
    pose: Pose, placement: StagePlacement | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of `openxr_pose_to_world`.

    Returns (position (3,) [m] in OpenXR stage space, orientation (4,) (x, y, z, w)).
    """
    placement = placement if placement is not None else StagePlacement()
    m = placement.rotation_matrix()
    p_xr = m.T @ ((pose.position - placement.translation) / placement.scale)
    q_m = placement.rotation_quaternion()
    q_xr = _canonical(_quat_multiply(_quat_multiply(_conjugate(q_m), pose.orientation), _Q_R0))
    return p_xr, np.array([q_xr[1], q_xr[2], q_xr[3], q_xr[0]])
