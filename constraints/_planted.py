"""Planted contacts: chosen bodies (feet) stay where they were on their support surface.

A planted body keeps its pose of the reference configuration: 3 position rows (body origin,
world frame) and 3 rotation rows (the world rotation vector `log(R R_ref^T)`), so its contact
points neither slide, lift off nor sink into the surface. The contact points themselves (the
corners or vertices of the body's collision geoms lying on the surface at the reference) are
what the violation measures and what static balance builds its support polygon from.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import mujoco
import numpy as np

from constraints._base import EqualityConstraint
from constraints._kernels import planted_residuals
from constraints._rows import EqualityRows
from constraints._workspace import Workspace
from constraints.errors import ConstraintValueError

logger = logging.getLogger(__name__)

_BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
_MESH = int(mujoco.mjtGeom.mjGEOM_MESH)
_PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)
CONTACT_TOLERANCE = 0.005  # [m] a geom point this close to the surface is a contact point


def body_id(model: mujoco.MjModel, name: str, where: str) -> int:
    i: int = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if i < 0:
        raise ConstraintValueError(f"{where}: unknown body {name!r}")
    return i


def plane_geom(model: mujoco.MjModel, name: str, where: str) -> int:
    g: int = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
    if g < 0:
        raise ConstraintValueError(f"{where}: unknown surface geom {name!r}")
    if int(model.geom_type[g]) != _PLANE:
        raise ConstraintValueError(f"{where}: surface {name!r} must be a plane geom")
    return g


def geom_points_in_body(model: mujoco.MjModel, body: int) -> np.ndarray:
    """(n, 3) [m] candidate contact points of a body's colliding geoms, in the body frame."""
    points = []
    for g in range(
        int(model.body_geomadr[body]), int(model.body_geomadr[body] + model.body_geomnum[body])
    ):
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        flat = np.zeros(9)
        mujoco.mju_quat2Mat(flat, model.geom_quat[g])
        rot = flat.reshape(3, 3)
        if int(model.geom_type[g]) == _BOX:
            size = model.geom_size[g]
            signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            local = signs * size
        elif int(model.geom_type[g]) == _MESH:
            mesh = int(model.geom_dataid[g])
            adr, num = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
            local = model.mesh_vert[adr : adr + num].astype(float)
        else:
            local = np.zeros((1, 3))
        points.append(local @ rot.T + model.geom_pos[g])
    return np.concatenate(points) if points else np.zeros((0, 3))


def surface_height(data: mujoco.MjData, plane: int, points: np.ndarray) -> np.ndarray:
    """Signed heights (n,) [m] of world points above a plane geom (its local +z)."""
    normal = data.geom_xmat[plane].reshape(3, 3)[:, 2]
    heights: np.ndarray = (points - data.geom_xpos[plane]) @ normal
    return heights


def contact_points(
    model: mujoco.MjModel, data: mujoco.MjData, body: int, plane: int
) -> tuple[np.ndarray, np.ndarray]:
    """(local (n, 3), world (n, 3)) points of `body` within CONTACT_TOLERANCE of the plane."""
    local = geom_points_in_body(model, body)
    world = data.xpos[body] + local @ data.xmat[body].reshape(3, 3).T
    on = np.abs(surface_height(data, plane, world)) <= CONTACT_TOLERANCE
    return local[on], world[on]


class PlantedContact(EqualityConstraint):
    """Bodies fixed at their reference pose on a plane: 6 rows per body [m, rad]."""

    unit = "m"
    tolerance = 1e-4

    def __init__(
        self,
        model: mujoco.MjModel,
        reference: mujoco.MjData,
        name: str,
        bodies: Sequence[str],
        surface: str,
    ) -> None:
        self.name = name
        self.body_ids = np.array([body_id(model, b, name) for b in bodies], dtype=int)
        self.body_names = tuple(bodies)
        self.surface = plane_geom(model, surface, name)
        self.ref_pos = reference.xpos[self.body_ids].copy()
        self.ref_rot = reference.xmat[self.body_ids].reshape(-1, 3, 3).copy()
        self.local_points: list[np.ndarray] = []
        self.ref_points: list[np.ndarray] = []
        for b, bname in zip(self.body_ids, bodies, strict=True):
            local, world = contact_points(model, reference, int(b), self.surface)
            if local.shape[0] == 0:
                logger.info("%s: body %r does not touch its surface at the reference", name, bname)
                local = geom_points_in_body(model, int(b))
                world = reference.xpos[b] + local @ reference.xmat[b].reshape(3, 3).T
            self.local_points.append(local)
            self.ref_points.append(world)

    def support_points(self) -> np.ndarray:
        """(n, 3) [m] world contact points at the reference, the ones touching the surface."""
        pts = [p for p in self.ref_points if p.shape[0]]
        return np.concatenate(pts) if pts else np.zeros((0, 3))

    def _residual(self, ws: Workspace) -> tuple[np.ndarray, np.ndarray]:
        """Residual (6b,) and each body's inverse left Jacobian (b, 3, 3), in one kernel."""
        d = ws.data
        n = self.body_ids.shape[0]
        residual, jinv = np.empty(6 * n), np.empty((n, 3, 3))
        planted_residuals(d.xpos, d.xmat, self.body_ids, self.ref_pos, self.ref_rot, residual, jinv)
        return residual, jinv

    def compute_error(self, ws: Workspace) -> np.ndarray:
        return self._residual(ws)[0]

    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        return self.compute_equality(ws).jacobian

    def compute_equality(self, ws: Workspace) -> EqualityRows:
        m, d = ws.model, ws.data
        residual, jinv = self._residual(ws)
        rows = np.empty((residual.shape[0], m.nv))
        jacr = np.empty((3, m.nv))
        for i, b in enumerate(self.body_ids.tolist()):
            mujoco.mj_jacBody(m, d, rows[6 * i : 6 * i + 3], jacr, b)
            np.matmul(jinv[i], jacr, out=rows[6 * i + 3 : 6 * i + 6])
        return EqualityRows(residual, rows)

    def slips(self, data: mujoco.MjData) -> dict[str, float]:
        """Largest displacement [m] of each body's contact points from the reference."""
        out = {}
        for i, b in enumerate(self.body_ids):
            world = data.xpos[b] + self.local_points[i] @ data.xmat[b].reshape(3, 3).T
            out[self.body_names[i]] = float(
                np.max(np.linalg.norm(world - self.ref_points[i], axis=1))
            )
        return out

    def compute_violation(self, ws: Workspace) -> float:
        slips = self.slips(ws.data)
        return max(slips.values()) if slips else 0.0
