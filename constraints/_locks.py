"""Axis locks: a joint locked; a body point's translation held to a line or a plane; a
body's rotation held about world axes (e.g. the pelvis kept level: no roll, no pitch).

All three are equalities against the reference configuration they were built at.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from constraints._base import EqualityConstraint
from constraints._planted import body_id
from constraints._so3 import left_jacobian_inverse, orthonormal_complement, rotation_log
from constraints._workspace import Workspace
from constraints.errors import ConstraintValueError

_FREE, _BALL = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)
_AXIS_NAMES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _quat_to_mat(quat: np.ndarray) -> np.ndarray:
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, quat / np.linalg.norm(quat))
    return out.reshape(3, 3)


def _unit(v: npt.ArrayLike, where: str) -> np.ndarray:
    if isinstance(v, str):
        if v not in _AXIS_NAMES:
            raise ConstraintValueError(f"{where}: unknown axis {v!r}; known: x, y, z")
        return np.array(_AXIS_NAMES[v])
    arr = np.asarray(v, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) < 1e-9:
        raise ConstraintValueError(f"{where}: expected a non-zero 3-vector, got {v!r}")
    unit: np.ndarray = arr / np.linalg.norm(arr)
    return unit


class JointLock(EqualityConstraint):
    """Named joints keep their reference values. Rows [rad or m]: one per dof.

    Hinge/slide: `q - q_ref`. Ball/free: translation `p - p_ref` (world) and the local
    rotation vector `log(R_ref^T R)`, with its exact Jacobian.
    """

    unit = "rad"
    tolerance = 1e-9

    def __init__(
        self, model: mujoco.MjModel, reference_qpos: np.ndarray, name: str, joints: Sequence[str]
    ) -> None:
        self.name = name
        self.joints: list[tuple[int, int, int, int]] = []  # (type, qposadr, dofadr, width)
        for joint in joints:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            if j < 0:
                raise ConstraintValueError(f"{name}: unknown joint {joint!r}")
            jtype = int(model.jnt_type[j])
            width = {_FREE: 6, _BALL: 3}.get(jtype, 1)
            self.joints.append((jtype, int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), width))
        if not self.joints:
            raise ConstraintValueError(f"{name}: no joints to lock")
        self.reference = np.array(reference_qpos, dtype=float)
        self.nv = int(model.nv)

    def _rotation_part(self, q: np.ndarray, adr: int) -> np.ndarray:
        rel = _quat_to_mat(self.reference[adr : adr + 4]).T @ _quat_to_mat(q[adr : adr + 4])
        return rotation_log(rel)

    def compute_error(self, ws: Workspace) -> np.ndarray:
        q = ws.data.qpos
        rows: list[np.ndarray] = []
        for jtype, qadr, _, _ in self.joints:
            if jtype == _FREE:
                rows.append(q[qadr : qadr + 3] - self.reference[qadr : qadr + 3])
                rows.append(self._rotation_part(q, qadr + 3))
            elif jtype == _BALL:
                rows.append(self._rotation_part(q, qadr))
            else:
                rows.append(np.array([q[qadr] - self.reference[qadr]]))
        return np.concatenate(rows)

    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        q = ws.data.qpos
        blocks = []
        for jtype, qadr, dadr, width in self.joints:
            block = np.zeros((width, self.nv))
            if jtype in (_FREE, _BALL):
                off = 3 if jtype == _FREE else 0
                if jtype == _FREE:
                    block[:3, dadr : dadr + 3] = np.eye(3)
                phi = self._rotation_part(q, qadr + off)
                # local perturbation: d phi = Jr^-1 w_local, Jr^-1(phi) = Jl^-1(phi)^T
                block[off:, dadr + off : dadr + off + 3] = left_jacobian_inverse(phi).T
            else:
                block[0, dadr] = 1.0
            blocks.append(block)
        return np.concatenate(blocks)


class TranslationLock(EqualityConstraint):
    """A point of a body stays on a line (`axis`), on a plane (`normal`) or put (neither).

    Rows [m]: the displacement from the reference position, projected on the directions
    the point may not move in (2 for a line, 1 for a plane, 3 for a fixed point).
    """

    unit = "m"
    tolerance = 1e-4

    def __init__(
        self,
        model: mujoco.MjModel,
        reference: mujoco.MjData,
        name: str,
        body: str,
        point: npt.ArrayLike = (0.0, 0.0, 0.0),
        axis: npt.ArrayLike | None = None,
        normal: npt.ArrayLike | None = None,
    ) -> None:
        self.name = name
        self.body = body_id(model, body, name)
        self.local_point = np.asarray(point, dtype=float).reshape(3)
        if axis is not None and normal is not None:
            raise ConstraintValueError(f"{name}: give an axis (line) or a normal (plane), not both")
        if axis is not None:
            self.directions = orthonormal_complement(_unit(axis, f"{name}.axis"))
        elif normal is not None:
            self.directions = _unit(normal, f"{name}.normal")[None, :]
        else:
            self.directions = np.eye(3)
        self.ref_point = self._world_point(reference)

    def _world_point(self, data: mujoco.MjData) -> np.ndarray:
        point: np.ndarray = (
            data.xpos[self.body] + data.xmat[self.body].reshape(3, 3) @ self.local_point
        )
        return point

    def compute_error(self, ws: Workspace) -> np.ndarray:
        error: np.ndarray = self.directions @ (self._world_point(ws.data) - self.ref_point)
        return error

    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        jacobian: np.ndarray = self.directions @ ws.point_jacobian(
            self.body, self._world_point(ws.data)
        )
        return jacobian


class RotationLock(EqualityConstraint):
    """A body does not rotate about the given world axes (e.g. x and y: it stays level).

    Rows [rad]: components of the world rotation vector `log(R R_ref^T)` along the axes.
    """

    unit = "rad"
    tolerance = 1e-6

    def __init__(
        self,
        model: mujoco.MjModel,
        reference: mujoco.MjData,
        name: str,
        body: str,
        axes: Sequence[npt.ArrayLike | str] = ("x", "y"),
    ) -> None:
        self.name = name
        self.body = body_id(model, body, name)
        if len(axes) == 0:
            raise ConstraintValueError(f"{name}: no axes to lock")
        self.axes = np.stack([_unit(a, f"{name}.axes") for a in axes])
        self.ref_rot = reference.xmat[self.body].reshape(3, 3).copy()

    def _phi(self, ws: Workspace) -> np.ndarray:
        return rotation_log(ws.data.xmat[self.body].reshape(3, 3) @ self.ref_rot.T)

    def compute_error(self, ws: Workspace) -> np.ndarray:
        error: np.ndarray = self.axes @ self._phi(ws)
        return error

    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        jacobian: np.ndarray = (
            self.axes @ left_jacobian_inverse(self._phi(ws)) @ ws.rotation_jacobian(self.body)
        )
        return jacobian
