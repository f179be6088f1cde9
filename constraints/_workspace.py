"""`Workspace`: a private copy of a scene's model where constraints are linearised.

The copy differs from the scene's model only where the solve needs it to: joint limits and
friction loss are disabled in MuJoCo (joint limits are rows of our own), and contacts are
off unless collision pairs are given (then only those pairs collide, frictionless, with an
activation margin). Non-penetration measures distances with `mj_geomDistance` instead, so
the constraint builder passes no pairs. The scene's model and data are never modified.

Copying a model and allocating its data takes milliseconds, so workspaces are cached per
source model and collision configuration (`workspace_for`).
"""

from __future__ import annotations

import copy
import weakref
from collections.abc import Iterable

import mujoco
import numpy as np
import numpy.typing as npt

CollisionPairs = frozenset[tuple[int, int]]  # (moving geom, obstacle geom)

_CACHE: weakref.WeakKeyDictionary[mujoco.MjModel, dict[tuple[CollisionPairs, float], Workspace]]
_CACHE = weakref.WeakKeyDictionary()


class Workspace:
    """Private model + data; `update(qpos)` runs kinematics, COM, collision and constraints.

    After `update`: `data.xpos`/`xmat`/`subtree_com` are current, `data.contact` holds the
    declared pairs' contacts, and `efc_J` (nefc, nv) / `data.efc_pos` the constraint rows
    MuJoCo makes (equalities and contacts). `data` is changed by `update` only, and
    `generation` counts the updates (constraints reuse measurements of the same one).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        collision_pairs: Iterable[tuple[int, int]] = (),
        activation: float = 0.05,
    ) -> None:
        self.pairs: CollisionPairs = frozenset((int(a), int(b)) for a, b in collision_pairs)
        self.activation = float(activation)
        m = copy.copy(model)
        m.geom_condim[:] = 1
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT) | int(
            mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
        )
        m.geom_contype[:] = 0
        m.geom_conaffinity[:] = 0
        for moving, obstacle in self.pairs:
            m.geom_conaffinity[moving] = 1
            m.geom_contype[obstacle] = 1
            m.geom_margin[moving] = max(float(m.geom_margin[moving]), self.activation)
        if not self.pairs:
            m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.model = m
        self.data = mujoco.MjData(m)
        self.nv = int(m.nv)
        self._efc_J: np.ndarray | None = None
        # counts `update` calls: a constraint may keep what it measured at one pose (as
        # long as the generation stays) instead of measuring the same pose again
        self.generation = 0
        self._jac = np.zeros((3, self.nv))
        self._jacr = np.zeros((3, self.nv))

    # -- evaluation ---------------------------------------------------------------------
    def update(self, qpos: npt.ArrayLike) -> None:
        """Set `qpos` (nq,) and recompute everything the constraints read."""
        m, d = self.model, self.data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_collision(m, d)
        mujoco.mj_makeConstraint(m, d)
        self._efc_J = None
        self.generation += 1

    @property
    def qpos(self) -> np.ndarray:
        qpos: np.ndarray = self.data.qpos.copy()
        return qpos

    @property
    def efc_J(self) -> np.ndarray:
        """Dense constraint Jacobian (nefc, nv) of the last `update`."""
        if self._efc_J is None:
            m, d = self.model, self.data
            if mujoco.mj_isSparse(m):
                dense = np.zeros((d.nefc, m.nv))
                mujoco.mju_sparse2dense(
                    dense, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind
                )
                self._efc_J = dense
            else:
                self._efc_J = d.efc_J.reshape(d.nefc, m.nv)
        return self._efc_J

    # -- Jacobians ------------------------------------------------------------------------
    def point_jacobian(self, body: int, point: np.ndarray) -> np.ndarray:
        """(3, nv) translational Jacobian of a world point (3,) [m] fixed to `body`."""
        mujoco.mj_jac(self.model, self.data, self._jac, None, point, body)
        return self._jac.copy()

    def rotation_jacobian(self, body: int) -> np.ndarray:
        """(3, nv) world angular-velocity Jacobian of `body`."""
        mujoco.mj_jacBody(self.model, self.data, None, self._jacr, body)
        return self._jacr.copy()

    # -- configuration manifold -----------------------------------------------------------
    def integrate(self, qpos: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """qpos (nq,) moved by the tangent displacement dq (nv,), with `mj_integratePos`."""
        out = np.array(qpos, dtype=float)
        mujoco.mj_integratePos(self.model, out, np.asarray(dq, dtype=float), 1.0)
        return out

    def difference(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """Tangent displacement (nv,) taking q_from to q_to (`mj_differentiatePos`)."""
        out = np.zeros(self.nv)
        mujoco.mj_differentiatePos(self.model, out, 1.0, q_from, q_to)
        return out


def workspace_for(
    model: mujoco.MjModel, collision_pairs: Iterable[tuple[int, int]] = (), activation: float = 0.05
) -> Workspace:
    """The cached workspace of `model` with these collision pairs (created on first use).

    Not thread-safe: one workspace per configuration is shared by every solve in a process.
    """
    key = (frozenset((int(a), int(b)) for a, b in collision_pairs), float(activation))
    per_model = _CACHE.setdefault(model, {})
    ws = per_model.get(key)
    if ws is None:
        ws = Workspace(model, key[0], activation)
        per_model[key] = ws
    return ws
