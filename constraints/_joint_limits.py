"""Joint limits: every limited hinge/slide joint stays inside its range."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from constraints._base import InequalityConstraint
from constraints._workspace import Workspace
from constraints.errors import ConstraintValueError

_SCALAR = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


class JointLimits(InequalityConstraint):
    """Margins `q - lo` and `hi - q` (2n,) [rad or m] of the limited scalar joints.

    Ball-joint cone limits are not modelled (the scenes have none). `joints=None` takes every
    limited hinge and slide joint of the model.
    """

    unit = "rad"
    tolerance = 1e-9

    def __init__(
        self, model: mujoco.MjModel, name: str = "joint_limits", joints: Sequence[str] | None = None
    ) -> None:
        self.name = name
        if joints is None:
            ids = [
                j
                for j in range(model.njnt)
                if int(model.jnt_type[j]) in _SCALAR and bool(model.jnt_limited[j])
            ]
        else:
            ids = []
            for joint in joints:
                j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
                if j < 0 or int(model.jnt_type[j]) not in _SCALAR or not model.jnt_limited[j]:
                    raise ConstraintValueError(
                        f"{name}: {joint!r} is not a limited hinge or slide joint of the model"
                    )
                ids.append(j)
        self.joint_ids = np.array(ids, dtype=int)
        self.qpos_index = model.jnt_qposadr[self.joint_ids].astype(int)
        self.dof_index = model.jnt_dofadr[self.joint_ids].astype(int)
        self.lower = model.jnt_range[self.joint_ids, 0].copy()
        self.upper = model.jnt_range[self.joint_ids, 1].copy()
        n, nv = len(ids), int(model.nv)
        jac = np.zeros((2 * n, nv))
        jac[np.arange(n), self.dof_index] = 1.0
        jac[n + np.arange(n), self.dof_index] = -1.0
        self._jacobian = jac
        jac.setflags(write=False)

    def compute_margin(self, ws: Workspace) -> np.ndarray:
        q = ws.data.qpos[self.qpos_index]
        return np.concatenate([q - self.lower, self.upper - q])

    def compute_margin_jacobian(self, ws: Workspace) -> np.ndarray:
        return self._jacobian

    def clip(self, qpos: np.ndarray) -> None:
        """Clip the limited joints of `qpos` (nq,) into their ranges, in place."""
        idx = self.qpos_index
        qpos[idx] = np.clip(qpos[idx], self.lower, self.upper)
