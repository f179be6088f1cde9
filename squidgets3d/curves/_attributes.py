"""The attribute rule: which joints a manipulation of an abstraction curve may change.

For each body a curve lies on, walk up the kinematic tree from that body and collect the
joints met, as long as they belong to the same attribute group as the first joint met; stop
at the first joint of another group (or the world). A curve's attribute set is the union
over its bodies. So a forearm outline may move the elbow, forearm twist and shoulder (group
`right_arm`) but neither the spine nor the hips, a curve over forearm and hand also the
wrist, and a curve of the head the neck. Joints in no group count as one group of their own.

A scene overrides the rule per body with a mapping `body name -> attribute names` (group or
joint names), e.g. `{"axe": ["axe", "right_arm", "left_arm"]}`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.errors import InputError


def group_of_joints(scene: Scene) -> dict[int, str | None]:
    """Joint id -> the (first) attribute group that contains it, or None."""
    out: dict[int, str | None] = {j: None for j in range(scene.model.njnt)}
    for group in scene.definition.attribute_groups.values():
        for name in group.joints:
            jid = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if jid >= 0 and out[jid] is None:
                out[jid] = group.name
    return out


def chain_joints(model: mujoco.MjModel, body: int, groups: Mapping[int, str | None]) -> list[int]:
    """Joint ids on the chain from `body` up to the nearest attribute-group boundary."""
    joints: list[int] = []
    home: str | None = None
    started = False
    b = body
    while b > 0:
        adr, num = int(model.body_jntadr[b]), int(model.body_jntnum[b])
        for j in range(adr, adr + num):
            if not started:
                home, started = groups[j], True
            elif groups[j] != home:
                return joints
            joints.append(j)
        b = int(model.body_parentid[b])
    return joints


def body_attribute_sets(
    scene: Scene, overrides: Mapping[str, Sequence[str]] | None = None
) -> dict[int, tuple[int, ...]]:
    """Body id -> joint ids a curve on that body may move (the rule, then `overrides`)."""
    model = scene.model
    groups = group_of_joints(scene)
    out = {b: tuple(sorted(chain_joints(model, b, groups))) for b in range(model.nbody)}
    for body_name, attributes in (overrides or {}).items():
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body_name)
        if bid < 0:
            names = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(model.nbody)
            ]
            raise InputError(
                f"attributes: unknown body {body_name!r}; known: {', '.join(n for n in names if n)}"
            )
        out[bid] = tuple(sorted(attribute_joints(scene, attributes)))
    return out


def attribute_joints(scene: Scene, attributes: Sequence[str]) -> set[int]:
    """Joint ids of attribute-group and/or joint names, with a clear error for unknown ones."""
    joints: set[int] = set()
    groups = scene.definition.attribute_groups
    for name in attributes:
        names = groups[name].joints if name in groups else (name,)
        for joint in names:
            jid = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            if jid < 0:
                raise InputError(
                    f"attributes: unknown group or joint {name!r}; groups: {', '.join(groups)}; "
                    f"joints: {', '.join(scene.joint_names)}"
                )
            joints.add(jid)
    return joints


def dofs_and_names(
    model: mujoco.MjModel, joints: Sequence[int]
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Dof (qvel) indices, sorted, and joint names in model order for joint ids."""
    dofs: list[int] = []
    names: list[str] = []
    for j in sorted(set(int(j) for j in joints)):
        adr = int(model.jnt_dofadr[j])
        width = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(
            int(model.jnt_type[j]), 1
        )
        dofs.extend(range(adr, adr + width))
        names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}")
    return np.array(sorted(dofs), dtype=np.intp), tuple(names)


def attribute_names(scene: Scene, joint_names: Sequence[str]) -> tuple[str, ...]:
    """The scene's names for a set of joints: each attribute group all of whose joints are
    in the set (in the definition's order), then the joints no such group covers."""
    wanted = set(joint_names)
    out: list[str] = []
    covered: set[str] = set()
    for group in scene.definition.attribute_groups.values():
        if group.joints and set(group.joints) <= wanted:
            out.append(group.name)
            covered |= set(group.joints)
    out.extend(name for name in joint_names if name not in covered)
    return tuple(out)
