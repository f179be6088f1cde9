"""A squidget definition derived from any MJCF's kinematic tree (no scene-specific code).

Rule (documented in docs/scenes.md): the character is the largest tree under the world
(most bodies). Its free joint, if any, is the group `root`. The tree is cut at branch points
into chains: the chain from the root to the first branch is `spine`; every chain that ends
in a leaf is a limb, named after its first body (`right_thigh`, `left_upper_arm`, ...);
chains between two branch points join `spine`. Each limb gets a rig curve through its body
origins (starting at its parent's joint), each moving that limb.
"""

from __future__ import annotations

import mujoco
import numpy as np

from scenes._definition import (
    AttributeGroup,
    CurvePointSpec,
    RigCurveSpec,
    SquidgetDefinition,
)

_FREE = int(mujoco.mjtJoint.mjJNT_FREE)


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, idx: int) -> str:
    return mujoco.mj_id2name(model, kind, idx) or f"{kind.name[6:].lower()}{idx}"


def character_root(model: mujoco.MjModel) -> int:
    """Body id of the root of the largest kinematic tree hanging from the world."""
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    sizes = {r: int(np.sum(model.body_rootid == r)) for r in roots}
    return max(roots, key=lambda r: (sizes[r], -r))


def derive_definition(model: mujoco.MjModel, description: str = "") -> SquidgetDefinition:
    root = character_root(model)
    children: dict[int, list[int]] = {b: [] for b in range(model.nbody)}
    for b in range(1, model.nbody):
        children[int(model.body_parentid[b])].append(b)

    def joints_of(body: int) -> list[int]:
        adr, num = model.body_jntadr[body], model.body_jntnum[body]
        return [j for j in range(adr, adr + num) if model.jnt_type[j] != _FREE] if num else []

    groups: dict[str, AttributeGroup] = {}
    root_joints = [j for j in range(model.njnt) if model.jnt_bodyid[j] == root]
    free = [j for j in root_joints if model.jnt_type[j] == _FREE]
    if free:
        groups["root"] = _group(model, "root", free)

    spine: list[int] = list(joints_of(root))
    limbs: list[tuple[str, list[int], list[int]]] = []  # name, bodies (with parent), joints
    stack = [(c, [root]) for c in children[root]]
    # Walk from the root: bodies with one child continue a chain; a branch starts new ones.
    body = root
    while len(children[body]) == 1:
        body = children[body][0]
        spine.extend(joints_of(body))
    stack = [(c, [body]) for c in children[body]]
    while stack:
        start, prefix = stack.pop(0)
        chain = [start]
        while len(children[chain[-1]]) == 1:
            chain.append(children[chain[-1]][0])
        joints = [j for b in chain for j in joints_of(b)]
        if children[chain[-1]]:  # ends in a branch point: part of the trunk
            spine.extend(joints)
            stack.extend((c, [chain[-1]]) for c in children[chain[-1]])
        elif joints:
            limbs.append((_name(model, mujoco.mjtObj.mjOBJ_BODY, start), prefix + chain, joints))
    if spine:
        groups["spine"] = _group(model, "spine", spine)
    curves = []
    for name, bodies, joints in limbs:
        groups[name] = _group(model, name, joints)
        points = tuple(
            CurvePointSpec(_name(model, mujoco.mjtObj.mjOBJ_BODY, b), (0.0, 0.0, 0.0))
            for b in bodies
        )
        curves.append(RigCurveSpec(name=name, points=points, attributes=(name,)))
    return SquidgetDefinition(
        description=description,
        character_root=_name(model, mujoco.mjtObj.mjOBJ_BODY, root),
        default_keyframe=None,
        attribute_groups=groups,
        default_constraints=(),
        rig_curves=tuple(curves),
        canvases=(),
    )


def _group(model: mujoco.MjModel, name: str, joints: list[int]) -> AttributeGroup:
    dofs: list[int] = []
    for j in joints:
        adr = int(model.jnt_dofadr[j])
        width = {0: 6, 1: 3}.get(int(model.jnt_type[j]), 1)
        dofs.extend(range(adr, adr + width))
    names = tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints)
    return AttributeGroup(name, names, tuple(sorted(dofs)))
