"""MJCF equality constraints (welds, connects, ...): MuJoCo's own `efc` rows.

The grips of the axe chopper are a weld (left hand) and a connect (right hand) between a
hand site and a handle site. Their residuals and Jacobians are the `efc_pos` / `efc_J` rows
`mj_makeConstraint` produces for them; nothing is re-derived here.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from constraints._base import EqualityConstraint
from constraints._rows import EqualityRows
from constraints._workspace import Workspace
from constraints.errors import ConstraintValueError

_POSITION_ROWS = {int(mujoco.mjtEq.mjEQ_CONNECT): 3, int(mujoco.mjtEq.mjEQ_WELD): 3}
_OBJ_SITE = int(mujoco.mjtObj.mjOBJ_SITE)


def equality_ids(model: mujoco.MjModel, names: Sequence[str], where: str) -> np.ndarray:
    ids = []
    for name in names:
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name)
        if i < 0:
            known = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, k) for k in range(model.neq)
            ]
            raise ConstraintValueError(
                f"{where}: unknown equality {name!r}; known: {', '.join(n for n in known if n)}"
            )
        ids.append(i)
    return np.array(sorted(ids), dtype=int)


def equality_bodies(model: mujoco.MjModel, eq: int) -> tuple[int, int]:
    """The two bodies an equality constraint ties (sites resolved to their bodies)."""
    a, b = int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq])
    if int(model.eq_objtype[eq]) == _OBJ_SITE:
        return int(model.site_bodyid[a]), int(model.site_bodyid[b])
    if int(model.eq_type[eq]) in _POSITION_ROWS:
        return a, b
    return -1, -1  # joint / tendon couplings: no bodies


def carried_free_dofs(
    model: mujoco.MjModel, eq_ids: Sequence[int], character_root: int
) -> list[int]:
    """Dofs of free-floating bodies (not the character) that equalities attach to it.

    These must move with the character when it moves (the axe follows the hands), so a
    solve adds them to its free dofs.
    """
    dofs: set[int] = set()
    for eq in eq_ids:
        for body in equality_bodies(model, int(eq)):
            if body <= 0:
                continue
            root = int(model.body_rootid[body])
            if root == character_root:
                continue
            for j in range(
                int(model.body_jntadr[root]), int(model.body_jntadr[root] + model.body_jntnum[root])
            ):
                if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE):
                    adr = int(model.jnt_dofadr[j])
                    dofs.update(range(adr, adr + 6))
    return sorted(dofs)


class MjcfEquality(EqualityConstraint):
    """Keep the named MJCF equality constraints satisfied (all rows: position and rotation).

    The violation is the largest position drift [m] of any of them (a weld's rotation rows
    are kept by the solve too; `plausibility` reports their angle).
    """

    unit = "m"
    tolerance = 1e-4

    def __init__(self, model: mujoco.MjModel, name: str, equalities: Sequence[str]) -> None:
        self.name = name
        self.eq_ids = equality_ids(model, equalities, name)
        self.names = tuple(
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, int(i)) or f"eq{i}"
            for i in self.eq_ids
        )
        self._mine = np.zeros(max(int(model.neq), 1), dtype=bool)
        self._mine[self.eq_ids] = True
        self._row_cache: dict[bytes, np.ndarray] = {}
        self._position_cache: dict[bytes, list[np.ndarray]] = {}
        self.position_rows = {
            int(i): _POSITION_ROWS.get(int(model.eq_type[i]), 0) for i in self.eq_ids
        }

    def _rows(self, ws: Workspace) -> np.ndarray:
        """Indices of this constraint's rows among the workspace's `efc` rows (MuJoCo puts
        the `ne` equality rows first)."""
        key = ws.data.efc_id[: ws.data.ne].tobytes()  # which equality each row belongs to
        rows = self._row_cache.get(key)
        if rows is None:
            if len(self._row_cache) > 64:
                self._row_cache.clear()
            rows = self._row_cache[key] = np.flatnonzero(self._mine[ws.data.efc_id[: ws.data.ne]])
        return rows

    def compute_error(self, ws: Workspace) -> np.ndarray:
        error: np.ndarray = ws.data.efc_pos[self._rows(ws)]
        return error

    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        jacobian: np.ndarray = ws.efc_J[self._rows(ws)]
        return jacobian

    def compute_equality(self, ws: Workspace) -> EqualityRows:
        rows = self._rows(ws)
        return EqualityRows(ws.data.efc_pos[rows], ws.efc_J[rows])

    def _position_rows(self, ws: Workspace) -> list[np.ndarray]:
        """Per equality of this constraint, its position rows among the `efc` rows (all
        its rows if it has no rotation part); cached like `_rows`, by the row layout."""
        d = ws.data
        ids = d.efc_id[: d.ne]  # MuJoCo puts the equality rows first
        key = ids.tobytes()
        per = self._position_cache.get(key)
        if per is None:
            if len(self._position_cache) > 64:
                self._position_cache.clear()
            per = []
            for eq in self.eq_ids:
                rows = np.flatnonzero(ids == eq)
                npos = self.position_rows[int(eq)]
                per.append(rows[:npos] if npos else rows)
            self._position_cache[key] = per
        return per

    def drifts(self, ws: Workspace) -> dict[str, float]:
        """Position drift [m] of each equality, by name."""
        pos = ws.data.efc_pos
        return {
            name: float(np.linalg.norm(pos[rows]))
            for name, rows in zip(self.names, self._position_rows(ws), strict=True)
        }

    def compute_violation(self, ws: Workspace) -> float:
        pos = ws.data.efc_pos
        return max(
            (float(np.linalg.norm(pos[rows])) for rows in self._position_rows(ws)), default=0.0
        )
