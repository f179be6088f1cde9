"""`Scene`: a compiled MuJoCo model and its data, with named, validated access for posing."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from scenes._definition import AttributeGroup, SquidgetDefinition
from scenes.errors import SceneValueError

_FREE, _BALL = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)


@dataclass(frozen=True)
class JointInfo:
    name: str
    id: int
    type: str  # "free" | "ball" | "slide" | "hinge"
    qpos: slice  # where its values live in qpos
    dofs: slice  # where its velocities live in qvel
    range: tuple[float, float] | None  # hinge/slide limits [rad or m]; None if unlimited


class Scene:
    """One scene: `model`, `data`, its squidget `definition`, and posing helpers.

    `data` holds the current pose. Methods that change it run forward kinematics, so
    positions read from `data` after them are current.
    """

    def __init__(
        self,
        name: str,
        model: mujoco.MjModel,
        definition: SquidgetDefinition,
        source: Path | None = None,
        rest_qpos: npt.ArrayLike | None = None,
    ) -> None:
        self.name = name
        self.model = model
        self.data = mujoco.MjData(model)
        self.definition = definition
        self.source = source
        self.sidecar: Path | None = None  # the sidecar file `load_mjcf` applied, if any
        self.joints: tuple[JointInfo, ...] = tuple(self._joint_info(j) for j in range(model.njnt))
        self._joint_by_name = {j.name: j for j in self.joints}
        self.character_root = int(model.body(definition.character_root).id)
        self.rest_qpos: np.ndarray | None = None
        if rest_qpos is not None:
            rest = np.array(rest_qpos, dtype=float)
            if rest.shape != (model.nq,) or not np.all(np.isfinite(rest)):
                raise SceneValueError(f"rest_qpos: expected finite ({model.nq},), got {rest.shape}")
            self.rest_qpos = rest
        self.reset()

    # -- names ------------------------------------------------------------------------
    def _joint_info(self, j: int) -> JointInfo:
        m = self.model
        jtype = int(m.jnt_type[j])
        nq, nv = {_FREE: (7, 6), _BALL: (4, 3)}.get(jtype, (1, 1))
        qadr, dadr = int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j])
        limited = bool(m.jnt_limited[j]) and nq == 1
        return JointInfo(
            name=mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}",
            id=j,
            type={_FREE: "free", _BALL: "ball", 2: "slide", 3: "hinge"}[jtype],
            qpos=slice(qadr, qadr + nq),
            dofs=slice(dadr, dadr + nv),
            range=(float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1])) if limited else None,
        )

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def keyframe_names(self) -> tuple[str, ...]:
        m = self.model
        return tuple(
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k) or f"key{k}" for k in range(m.nkey)
        )

    def joint(self, name: str) -> JointInfo:
        try:
            return self._joint_by_name[name]
        except KeyError:
            raise SceneValueError(
                f"scene {self.name!r}: unknown joint {name!r}; known: {', '.join(self.joint_names)}"
            ) from None

    def attribute_group(self, name: str) -> AttributeGroup:
        groups = self.definition.attribute_groups
        if name not in groups:
            raise SceneValueError(
                f"scene {self.name!r}: unknown attribute group {name!r}; known: {', '.join(groups)}"
            )
        return groups[name]

    def dofs(self, attributes: Sequence[str]) -> np.ndarray:
        """Dof indices (sorted) for attribute-group and/or joint names."""
        dofs: set[int] = set()
        for name in attributes:
            if name in self.definition.attribute_groups:
                dofs.update(self.definition.attribute_groups[name].dofs)
            else:
                s = self.joint(name).dofs
                dofs.update(range(s.start, s.stop))
        return np.array(sorted(dofs), dtype=int)

    def id(self, kind: str, name: str) -> int:
        """Id of a named body, geom, site, joint, equality, ... with a clear error."""
        obj = getattr(mujoco.mjtObj, f"mjOBJ_{kind.upper()}", None)
        if obj is None:
            raise SceneValueError(f"unknown object kind {kind!r}")
        idx: int = mujoco.mj_name2id(self.model, obj, name)
        if idx < 0:
            count = {"body": "nbody", "geom": "ngeom", "site": "nsite", "equality": "neq"}.get(kind)
            known = ""
            if count:
                names = [
                    mujoco.mj_id2name(self.model, obj, i) for i in range(getattr(self.model, count))
                ]
                known = "; known: " + ", ".join(n for n in names if n)
            raise SceneValueError(f"scene {self.name!r}: unknown {kind} {name!r}{known}")
        return idx

    # -- pose -------------------------------------------------------------------------
    @property
    def qpos(self) -> np.ndarray:
        """A copy of the current joint values (nq,)."""
        qpos: np.ndarray = self.data.qpos.copy()
        return qpos

    def set_qpos(self, qpos: npt.ArrayLike, *, check_limits: bool = False) -> None:
        """Set the pose; quaternions are normalised. Raises on wrong shape or non-finite values."""
        q = np.asarray(qpos, dtype=float)
        if q.shape != (self.model.nq,):
            raise SceneValueError(f"qpos: expected shape ({self.model.nq},), got {q.shape}")
        if not np.all(np.isfinite(q)):
            bad = [self._qpos_owner(int(i)) for i in np.flatnonzero(~np.isfinite(q))]
            raise SceneValueError(f"qpos: non-finite values for joints {sorted(set(bad))}")
        q = q.copy()
        for j in self.joints:
            if j.type in ("free", "ball"):
                quat = q[j.qpos][-4:]
                norm = np.linalg.norm(quat)
                if norm < 1e-9:
                    raise SceneValueError(f"qpos: zero quaternion for joint {j.name!r}")
                q[j.qpos.stop - 4 : j.qpos.stop] = quat / norm
            elif check_limits and j.range is not None:
                value = q[j.qpos.start]
                if not j.range[0] - 1e-9 <= value <= j.range[1] + 1e-9:
                    raise SceneValueError(
                        f"qpos: joint {j.name!r} = {value:.4g} outside its range "
                        f"[{j.range[0]:.4g}, {j.range[1]:.4g}]"
                    )
        self.data.qpos[:] = q
        self.data.qvel[:] = 0.0
        self.forward()

    def _qpos_owner(self, index: int) -> str:
        for j in self.joints:
            if j.qpos.start <= index < j.qpos.stop:
                return j.name
        return f"qpos[{index}]"

    def reset(self, keyframe: str | None = None) -> None:
        """Reset to a named keyframe, or the definition's default, else the scene's rest pose
        (`rest_qpos`, as `load_mjcf` derives it), else the model's qpos0."""
        mujoco.mj_resetData(self.model, self.data)
        name = keyframe if keyframe is not None else self.definition.default_keyframe
        if name is None and self.rest_qpos is not None:
            self.data.qpos[:] = self.rest_qpos
        elif name is not None:
            if name not in self.keyframe_names:
                known = ", ".join(self.keyframe_names) or "none"
                raise SceneValueError(
                    f"scene {self.name!r}: unknown keyframe {name!r}; known: {known}"
                )
            mujoco.mj_resetDataKeyframe(self.model, self.data, self.keyframe_names.index(name))
        self.forward()

    def keyframe_qpos(self, name: str) -> np.ndarray:
        if name not in self.keyframe_names:
            known = ", ".join(self.keyframe_names) or "none"
            raise SceneValueError(f"scene {self.name!r}: unknown keyframe {name!r}; known: {known}")
        qpos: np.ndarray = self.model.key_qpos[self.keyframe_names.index(name)].copy()
        return qpos

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    # -- summaries --------------------------------------------------------------------
    def character_bodies(self) -> np.ndarray:
        """Ids of the bodies of the character's kinematic tree."""
        return np.flatnonzero(self.model.body_rootid == self.character_root)

    def character_mass(self) -> float:
        return float(self.model.body_mass[self.character_bodies()].sum())

    def summary(self) -> str:
        m = self.model
        return (
            f"{self.name}: {m.nv} DoF ({m.njnt} joints), {m.nbody - 1} bodies, "
            f"{m.ngeom} geoms, {m.neq} equality constraints, {m.nu} actuators, "
            f"keyframes: {', '.join(self.keyframe_names) or 'none'}"
        )

    def __repr__(self) -> str:
        return f"Scene({self.name!r}, nq={self.model.nq}, nv={self.model.nv})"
