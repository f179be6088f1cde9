"""Non-penetration: chosen geoms stay out of obstacles (the axe out of the log and ground).

One inequality row per (geom, obstacle) pair closer than an activation distance: the
signed distance from MuJoCo's collision code (`mj_geomDistance`) minus a clearance, and
its Jacobian from the witness points (`mj_jac`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from constraints._base import InequalityConstraint
from constraints._kernels import near_pairs
from constraints._rows import Constraint
from constraints._workspace import Workspace
from constraints.errors import ConstraintValueError

_PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)
_Witness = tuple[int, float, np.ndarray]  # (pair, signed distance [m], fromto (6,) [m])
# (workspace, its generation, distances, witnesses, rows or None): the last pose measured
_Memo = tuple[Workspace, int, np.ndarray, list[_Witness], np.ndarray | None]


def geom_ids(model: mujoco.MjModel, names: Sequence[str], where: str) -> list[int]:
    out = []
    for name in names:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        if g < 0:
            raise ConstraintValueError(f"{where}: unknown geom {name!r}")
        out.append(g)
    return out


class NonPenetration(InequalityConstraint):
    """Margins `distance - clearance` (one per close pair) [m] between `geoms` and `obstacles`.

    Each (geom, obstacle) pair whose bounding spheres come within `activation` is measured
    with `mj_geomDistance` (signed distance and witness points); the row's Jacobian is the
    normal component of the witness points' relative velocity. (MuJoCo's contacts with an
    activation margin were tried first: for mesh-cylinder pairs they can report a positive
    distance while the mesh is inside the cylinder, so the exact distance query is used.)
    The violation is the deepest penetration [m] (distance below zero), not the clearance.
    """

    unit = "m"
    tolerance = 1e-4

    def __init__(
        self,
        model: mujoco.MjModel,
        name: str,
        geoms: Sequence[str],
        obstacles: Sequence[str],
        clearance: float = 1e-4,
        activation: float = 0.05,
    ) -> None:
        self.name = name
        self.geoms = geom_ids(model, geoms, name)
        self.obstacles = geom_ids(model, obstacles, name)
        if not self.geoms or not self.obstacles:
            raise ConstraintValueError(f"{name}: needs at least one geom and one obstacle")
        self.clearance = float(clearance)
        self.activation = float(activation)
        self.pairs = tuple((g, o) for g in self.geoms for o in self.obstacles)
        self._plane = {o: int(model.geom_type[o]) == _PLANE for o in self.obstacles}
        self._rbound = model.geom_rbound.copy()
        # the pairs as arrays, for the near test of all of them in one kernel
        self._pair_geoms = np.array([g for g, _ in self.pairs], dtype=np.int64)
        self._pair_obstacles = np.array([o for _, o in self.pairs], dtype=np.int64)
        self._pair_plane = np.array([self._plane[o] for _, o in self.pairs], dtype=np.bool_)
        self._pair_near = np.zeros(len(self.pairs), dtype=np.bool_)
        self._fromto = np.zeros(6)
        self._jac = np.zeros((3, int(model.nv)))
        self._memo: _Memo | None = None

    def _measure(self, ws: Workspace, with_jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """(distances (n,), rows (n, nv) or None) of the pairs within `activation`; kept
        for the workspace's pose (its `generation`): the solve asks for the margins and
        then the rows at one pose, and the check for the distances at its last one."""
        memo = self._memo
        if memo is None or memo[0] is not ws or memo[1] != ws.generation:
            memo = self._memo = (ws, ws.generation, *self._distances(ws), None)
        if with_jacobian and memo[4] is None:
            memo = self._memo = (*memo[:4], self._rows(ws, memo[3]))
        return memo[2], memo[4]

    def _distances(self, ws: Workspace) -> tuple[np.ndarray, list[_Witness]]:
        """Signed distances of the near pairs and (pair, distance, witness points (6,)) of each."""
        m, d = ws.model, ws.data
        dists, witnesses = [], []
        near = self._pair_near
        near_pairs(
            d.geom_xpos,
            d.geom_xmat,
            self._pair_geoms,
            self._pair_obstacles,
            self._pair_plane,
            self._rbound,
            self.activation,
            near,
        )
        fromto = self._fromto
        for p in np.flatnonzero(near).tolist():
            g, o = self.pairs[p]
            dist = mujoco.mj_geomDistance(m, d, g, o, self.activation, fromto)
            if dist >= self.activation:
                continue
            dists.append(dist)
            witnesses.append((p, dist, fromto.copy()))
        out = np.array(dists, dtype=float)
        out.setflags(write=False)
        return out, witnesses

    def _rows(self, ws: Workspace, witnesses: list[_Witness]) -> np.ndarray:
        """The margins' Jacobian rows (n, nv): the normal component of the witness points'
        relative velocity."""
        m, d = ws.model, ws.data
        jac = self._jac
        rows = []
        for p, dist, fromto in witnesses:
            g, o = self.pairs[p]
            p_g, p_o = fromto[:3], fromto[3:]
            sep = p_o - p_g
            length = math.sqrt(float(sep @ sep))
            if length < 1e-9:  # touching: fall back to the centres' direction
                sep = d.geom_xpos[o] - d.geom_xpos[g]
                length = math.sqrt(float(sep @ sep))
            normal = sep / length if dist >= 0.0 else -sep / length
            mujoco.mj_jac(m, d, jac, None, p_o, int(m.geom_bodyid[o]))
            row = normal @ jac
            mujoco.mj_jac(m, d, jac, None, p_g, int(m.geom_bodyid[g]))
            row -= normal @ jac
            rows.append(row)
        out = np.array(rows) if rows else np.zeros((0, int(m.nv)))
        out.setflags(write=False)
        return out

    def distances(self, ws: Workspace) -> np.ndarray:
        """Signed distances (n,) [m] of the pairs within `activation` (negative: inside)."""
        return self._measure(ws, with_jacobian=False)[0]

    def compute_margin(self, ws: Workspace) -> np.ndarray:
        margin: np.ndarray = self.distances(ws) - self.clearance
        return margin

    def compute_margin_jacobian(self, ws: Workspace) -> np.ndarray:
        rows = self._measure(ws, with_jacobian=True)[1]
        assert rows is not None
        return rows

    def compute_qp_inequalities(self, ws: Workspace) -> Constraint:
        dist, jac = self._measure(ws, with_jacobian=True)
        assert jac is not None
        return Constraint(-jac, dist - self.clearance)

    def compute_violation(self, ws: Workspace) -> float:
        dist = self.distances(ws)
        return float(max(0.0, -float(dist.min()))) if dist.size else 0.0
