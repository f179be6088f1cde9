"""Which feature points the eye sees: one ray from the eye to each point, nearest hit or none.

A point on a silhouette or crease lies exactly on its own surface, so it is tested slightly
off it: moved by its geom's margin (chord error of the tessellation + 1 mm) along its offset
direction (outward, perpendicular to the view ray for a silhouette). It is visible when the
ray from the eye reaches that test point before hitting anything.

Two ray casters, measured against each other in `benchmarks/bench_curves.py`:
`mujoco` (`mj_multiRay` against the model's exact geoms: the default, and faster since
nothing is rebuilt) and `open3d` (a `RaycastingScene` over the tessellated geoms, its BVH
rebuilt for every pose).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import mujoco
import numpy as np

from squidgets3d.curves._surfaces import Surfaces, build_surfaces

RayCaster = Literal["mujoco", "open3d"]
RAY_CASTERS: tuple[str, ...] = ("mujoco", "open3d")
_HIT_TOLERANCE = 1e-4  # [m] a hit this close before the test point still counts as reaching it


def test_points(points: np.ndarray, offsets: np.ndarray, margins: np.ndarray) -> np.ndarray:
    """(n, 3) [m, world] points moved off their surface: `points + margins * offsets`."""
    moved: np.ndarray = points + margins[:, None] * offsets
    return moved


def visible_mujoco(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    eye: np.ndarray,
    targets: np.ndarray,
    groups: Sequence[int],
) -> np.ndarray:
    """(n,) bool: nothing of the geoms in `groups` (static ones too) lies between eye and target."""
    n = int(targets.shape[0])
    if n == 0:
        return np.zeros(0, dtype=bool)
    vec = np.ascontiguousarray(targets - eye[None, :]).reshape(-1)
    geomgroup = np.zeros(6, dtype=np.uint8)
    geomgroup[[g for g in groups if 0 <= g < 6]] = 1
    geomid = np.empty(n, dtype=np.int32)
    dist = np.empty(n)
    mujoco.mj_multiRay(
        model, data, eye, vec, geomgroup, 1, -1, geomid, dist, None, n, mujoco.mjMAXVAL
    )
    length = np.linalg.norm(vec.reshape(n, 3), axis=1)
    seen: np.ndarray = (dist < 0.0) | (dist * length >= length - _HIT_TOLERANCE)
    return seen


class Open3dOccluders:
    """The tessellated visible geoms of a model (static ones and planes too) for open3d rays."""

    def __init__(self, model: mujoco.MjModel, groups: Sequence[int], crease_angle: float) -> None:
        import open3d as o3d  # imported here: mujoco's ray caster is the default

        self._o3d = o3d
        self.model = model
        self.surfaces: Surfaces = build_surfaces(model, groups, crease_angle, occluders=True)
        # open3d's stubs list no uint32 array overload; the call is the documented one
        self._faces = o3d.core.Tensor(self.surfaces.faces.astype(np.uint32))  # type: ignore[call-overload]

    def visible(self, data: mujoco.MjData, eye: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(n,) bool, as `visible_mujoco`, against the tessellation in the current pose."""
        o3d = self._o3d
        s = self.surfaces
        rot = data.xmat[s.vertex_body].reshape(-1, 3, 3)
        world = data.xpos[s.vertex_body] + np.einsum("vij,vj->vi", rot, s.vertices)
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(world.astype(np.float32)), self._faces)
        vec = targets - eye[None, :]
        rays = np.hstack([np.broadcast_to(eye, vec.shape), vec]).astype(np.float32)
        t_hit = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        length = np.linalg.norm(vec, axis=1)
        seen: np.ndarray = ~np.isfinite(t_hit) | (t_hit * length >= length - 10 * _HIT_TOLERANCE)
        return seen
