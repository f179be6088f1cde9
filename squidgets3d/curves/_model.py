"""`SquidgetCurve`: a polyline pasted onto bodies, with the attribute set that may move it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import mujoco
import numpy as np

from squidgets3d.errors import InputError

CurveKind = Literal["abstraction", "rig", "bookmark"]
CURVE_KINDS: tuple[str, ...] = get_args(CurveKind)


@dataclass(frozen=True, eq=False)
class SquidgetCurve:
    """A squidget curve: point i is `local_points[i]` [m] in the frame of body `bodies[i]`.

    Its world shape is a function of the joint values (forward kinematics): the paper's
    render function C = f(A). `dofs` is the attribute set A: the dof (qvel) indices a
    manipulation of this curve may change, `joint_names` the joints they belong to, and
    `attributes` the same set by the scene's names: its attribute groups the joints cover
    whole, then any other joint by name (empty where no scene names it: bookmark curves).
    """

    name: str
    kind: CurveKind
    bodies: np.ndarray  # (k,) int body ids
    local_points: np.ndarray  # (k, 3) [m], each in its body's frame
    dofs: np.ndarray  # (a,) int, sorted, unique
    joint_names: tuple[str, ...]
    closed: bool = False
    attributes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in CURVE_KINDS:
            raise InputError(
                f"curve {self.name!r}: unknown kind {self.kind!r}; known: {CURVE_KINDS}"
            )
        bodies = np.asarray(self.bodies, dtype=np.intp).reshape(-1)
        local = np.asarray(self.local_points, dtype=float)
        if local.ndim != 2 or local.shape[1] != 3 or local.shape[0] != bodies.shape[0]:
            raise InputError(
                f"curve {self.name!r}: local_points must be ({bodies.shape[0]}, 3), "
                f"got {local.shape}"
            )
        if bodies.size == 0:
            raise InputError(f"curve {self.name!r}: has no points")
        if not np.all(np.isfinite(local)):
            raise InputError(f"curve {self.name!r}: local_points must be finite")
        dofs = np.asarray(self.dofs, dtype=np.intp).reshape(-1)
        if dofs.size > 1 and np.any(dofs[1:] <= dofs[:-1]):
            dofs = np.unique(dofs)
        if len(self.joint_names) and len(self.joint_names) > dofs.size:
            raise InputError(
                f"curve {self.name!r}: {len(self.joint_names)} joint names for {dofs.size} dofs"
            )
        frozen = []
        for arr in (bodies, local, dofs):
            if arr.flags.writeable:  # never freeze (or alias) an array the caller still owns
                arr = arr.copy()
                arr.setflags(write=False)
            frozen.append(arr)
        object.__setattr__(self, "bodies", frozen[0])
        object.__setattr__(self, "local_points", frozen[1])
        object.__setattr__(self, "dofs", frozen[2])
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        object.__setattr__(self, "attributes", tuple(self.attributes))

    def __len__(self) -> int:
        return int(self.bodies.shape[0])

    def world_points(self, data: mujoco.MjData) -> np.ndarray:
        """(k, 3) [m] current world positions (needs `mj_kinematics` to have run on `data`)."""
        rot = data.xmat[self.bodies].reshape(-1, 3, 3)
        points: np.ndarray = data.xpos[self.bodies] + np.einsum(
            "kij,kj->ki", rot, self.local_points
        )
        return points
