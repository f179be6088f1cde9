"""Bookmark values into poses: restoring stored joint values, and blending two poses.

Blending is MuJoCo's own geodesic on the configuration space: `mj_differentiatePos` gives
the joint velocity that takes pose a to pose b in unit time and `mj_integratePos` follows a
share `w` of it. Hinges and slides therefore interpolate linearly, ball joints and the
rotation of free joints by quaternion slerp (the shorter way round), and the translation of
free joints linearly. Only the named joints blend; every other value is taken from `base`.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError


def _joint_ids(model: mujoco.MjModel, joints: Sequence[str]) -> list[int]:
    ids = []
    for name in joints:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise InputError(f"unknown joint {name!r} in this scene")
        ids.append(j)
    return ids


def _qpos_width(model: mujoco.MjModel, j: int) -> int:
    return {0: 7, 1: 4, 2: 1, 3: 1}[int(model.jnt_type[j])]


def _vector(model: mujoco.MjModel, q: npt.ArrayLike, what: str) -> np.ndarray:
    arr = np.asarray(q, dtype=float).reshape(-1)
    if arr.shape != (model.nq,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: expected {model.nq} finite joint values, got {arr.shape}")
    return arr


def with_values(
    model: mujoco.MjModel, base: npt.ArrayLike, source: npt.ArrayLike, joints: Sequence[str]
) -> np.ndarray:
    """(nq,) `base` with the values of `joints` copied bit for bit from `source`."""
    out = _vector(model, base, "base pose").copy()
    src = _vector(model, source, "stored pose")
    for j in _joint_ids(model, joints):
        adr = int(model.jnt_qposadr[j])
        out[adr : adr + _qpos_width(model, j)] = src[adr : adr + _qpos_width(model, j)]
    return out


def joint_dofs(model: mujoco.MjModel, joints: Sequence[str]) -> np.ndarray:
    """(a,) sorted dof (qvel) indices of `joints`."""
    dofs: list[int] = []
    for j in _joint_ids(model, joints):
        adr = int(model.jnt_dofadr[j])
        width = {0: 6, 1: 3, 2: 1, 3: 1}[int(model.jnt_type[j])]
        dofs.extend(range(adr, adr + width))
    return np.array(sorted(set(dofs)), dtype=int)


def blend(
    model: mujoco.MjModel,
    base: npt.ArrayLike,
    first: npt.ArrayLike,
    second: npt.ArrayLike,
    weight: float,
    joints: Sequence[str],
) -> np.ndarray:
    """(nq,) `base` with `joints` at the blend of `first` (weight 0) and `second` (1).

    The ends are exact: weight 0 gives `with_values(base, first)` and 1 gives
    `with_values(base, second)` bit for bit.
    """
    w = float(weight)
    if not 0.0 <= w <= 1.0:
        raise InputError(f"blend weight: expected a number in [0, 1], got {weight!r}")
    a = with_values(model, base, first, joints)
    if w == 0.0:
        return a
    b = with_values(model, base, second, joints)
    if w == 1.0:
        return b
    velocity = np.zeros(model.nv)
    mujoco.mj_differentiatePos(model, velocity, 1.0, a, b)
    out = a.copy()
    mujoco.mj_integratePos(model, out, velocity * w, 1.0)
    # mj_integratePos renormalises every quaternion it passes, named or not: take only the
    # named joints from it, so the others keep `base` bit for bit.
    return with_values(model, a, out, joints)
