"""Static balance: the centre of mass's ground projection stays inside the support polygon.

The support polygon is the convex hull (in the ground plane, world x-y) of the contact
points of the planted bodies at the reference configuration; with the feet planted it does
not move during a solve. The centre of mass is that of the character plus every body the
equalities make it carry (the axe). Margins [m]: signed distance of the projection to each
hull edge, minus the safety `margin`, >= 0 inside.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from constraints._base import InequalityConstraint
from constraints._workspace import Workspace

logger = logging.getLogger(__name__)


def support_halfplanes(points_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of (n, 2) points as `A x <= b`: A (e, 2) outward unit normals, b (e,) [m]."""
    pts = np.asarray(points_xy, dtype=float)
    if pts.shape[0] < 3:
        return np.zeros((0, 2)), np.zeros(0)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        return np.zeros((0, 2)), np.zeros(0)
    a = hull.equations[:, :2]
    b = -hull.equations[:, 2]
    return a.copy(), b.copy()


def polygon_margin(a: np.ndarray, b: np.ndarray, point_xy: np.ndarray) -> float:
    """Signed distance [m] of a point inside (>0) or outside (<0) the polygon `A x <= b`."""
    if a.shape[0] == 0:
        return -np.inf
    return float(np.min(b - a @ point_xy))


class StaticBalance(InequalityConstraint):
    """COM ground projection at least `margin` [m] inside the support polygon."""

    unit = "m"
    tolerance = 1e-4

    def __init__(
        self,
        model: mujoco.MjModel,
        name: str,
        support_points: np.ndarray,
        root_body: int,
        carried_bodies: Sequence[int] = (),
        margin: float = 0.02,
    ) -> None:
        self.name = name
        self.margin = float(margin)
        self.a, self.b = support_halfplanes(np.asarray(support_points)[:, :2])
        if self.a.shape[0] == 0:
            logger.warning("%s: fewer than 3 support points; balance is not constrained", name)
        self.root = int(root_body)
        self.carried = np.array(sorted(set(int(b) for b in carried_bodies)), dtype=int)
        self.root_mass = float(model.body_subtreemass[self.root])
        self.carried_mass = model.body_mass[self.carried].astype(float)
        self.total_mass = self.root_mass + float(self.carried_mass.sum())
        # (workspace, its generation, margins, their Jacobian or None) at the last pose
        self._memo: tuple[Workspace, int, np.ndarray, np.ndarray | None] | None = None

    def com(self, data: mujoco.MjData) -> np.ndarray:
        """(3,) [m] world centre of mass of the character and what it carries."""
        acc = self.root_mass * data.subtree_com[self.root]
        if self.carried.size:
            acc = acc + self.carried_mass @ data.xipos[self.carried]
        com: np.ndarray = acc / self.total_mass
        return com

    def com_jacobian(self, ws: Workspace) -> np.ndarray:
        m, d = ws.model, ws.data
        jac = np.zeros((3, m.nv))
        mujoco.mj_jacSubtreeCom(m, d, jac, self.root)
        jac *= self.root_mass
        tmp = np.zeros((3, m.nv))
        for body, mass in zip(self.carried, self.carried_mass, strict=True):
            mujoco.mj_jacBodyCom(m, d, tmp, None, int(body))
            jac += mass * tmp
        return jac / self.total_mass

    def balance_margin(self, data: mujoco.MjData) -> float:
        """Signed distance [m] of the COM projection to the polygon edge (without `margin`)."""
        return polygon_margin(self.a, self.b, self.com(data)[:2])

    def _at(self, ws: Workspace) -> tuple[Workspace, int, np.ndarray, np.ndarray | None]:
        """The memo of the workspace's pose (its `generation`), the margins measured: the
        solve asks for the margins and then their rows at one pose."""
        memo = self._memo
        if memo is None or memo[0] is not ws or memo[1] != ws.generation:
            margin: np.ndarray = self.b - self.margin - self.a @ self.com(ws.data)[:2]
            margin.setflags(write=False)
            memo = self._memo = (ws, ws.generation, margin, None)
        return memo

    def compute_margin(self, ws: Workspace) -> np.ndarray:
        return self._at(ws)[2]

    def compute_margin_jacobian(self, ws: Workspace) -> np.ndarray:
        memo = self._at(ws)
        jacobian = memo[3]
        if jacobian is None:
            jacobian = -self.a @ self.com_jacobian(ws)[:2]
            jacobian.setflags(write=False)
            self._memo = (*memo[:3], jacobian)
        return jacobian
