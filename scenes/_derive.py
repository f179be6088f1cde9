"""A squidget definition derived from any MJCF's kinematic tree (no scene-specific code).

Rule (documented in docs/scenes.md): the character is the largest tree under the world
(most bodies). Its free joint, if any, is the group `root`. The tree is cut at branch points
into chains: the chain from the root to the first branch is `spine`; every chain that ends
in a leaf is a limb, named after its first body (`right_thigh`, `left_upper_arm`, ...);
chains between two branch points join `spine`.

Rig curves cover whole limbs: a limb's curve runs through the anchor of the first joint of
each of its jointed bodies (shoulder, elbow; hip, knee, ankle) and ends at the far end of
its last body's geoms (the hand, the foot), moving that limb. The `spine` curve runs
through the trunk from its lowest body to its highest (pelvis to chest, at the rest pose)
and on to the head: through a limb that leaves the top of the trunk pointing up (a neck
and head), else to the highest geom of the top trunk body; it moves `spine` (and that
limb). Default constraints come from `scenes._mjcf_defaults`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import mujoco
import numpy as np

from scenes._definition import (
    AttributeGroup,
    ConstraintSpec,
    CurvePointSpec,
    RigCurveSpec,
    SquidgetDefinition,
)
from scenes._mjcf_defaults import default_constraints, rest_pose, resting_bodies

_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
_BODY = mujoco.mjtObj.mjOBJ_BODY
SPACING = 0.03  # [m] largest gap between neighbouring points of a derived rig curve


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, idx: int) -> str:
    return mujoco.mj_id2name(model, kind, idx) or f"{kind.name[6:].lower()}{idx}"


def character_root(model: mujoco.MjModel) -> int:
    """Body id of the root of the largest kinematic tree hanging from the world."""
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    sizes = {r: int(np.sum(model.body_rootid == r)) for r in roots}
    return max(roots, key=lambda r: (sizes[r], -r))


def derive_definition(
    model: mujoco.MjModel,
    description: str = "",
    qpos: np.ndarray | None = None,
    constraints: Sequence[ConstraintSpec] | None = None,
) -> SquidgetDefinition:
    """The definition of `model` by the rule above, its curves laid out at `qpos` (nq,)
    (default: the rest pose `scenes._mjcf_defaults.rest_pose`); `constraints` replaces the
    derived default constraints."""
    root = character_root(model)
    if qpos is None:
        qpos, _ = rest_pose(model, root)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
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
    trunk: list[int] = [root]
    limbs: list[tuple[str, list[int], list[int]]] = []  # name, bodies (with parent), joints
    stack = [(c, [root]) for c in children[root]]
    # Walk from the root: bodies with one child continue a chain; a branch starts new ones.
    body = root
    while len(children[body]) == 1:
        body = children[body][0]
        spine.extend(joints_of(body))
        trunk.append(body)
    stack = [(c, [body]) for c in children[body]]
    while stack:
        start, prefix = stack.pop(0)
        chain = [start]
        while len(children[chain[-1]]) == 1:
            chain.append(children[chain[-1]][0])
        joints = [j for b in chain for j in joints_of(b)]
        if children[chain[-1]]:  # ends in a branch point: part of the trunk
            spine.extend(joints)
            trunk.extend(chain)
            stack.extend((c, [chain[-1]]) for c in children[chain[-1]])
        elif joints:
            limbs.append((_name(model, mujoco.mjtObj.mjOBJ_BODY, start), prefix + chain, joints))
    if spine:
        groups["spine"] = _group(model, "spine", spine)
    curves = []
    limb_points: dict[str, list[CurvePointSpec]] = {}
    for name, bodies, joints in limbs:
        groups[name] = _group(model, name, joints)
        points = _limb_points(model, data, bodies[1:], bodies[0])
        limb_points[name] = points
        curves.append(RigCurveSpec(name=name, points=tuple(points), attributes=(name,)))
    resting = {b for _, names in resting_bodies(model, qpos, root) for b in names}
    standing = [n for n, bodies, _ in limbs if resting & {_name(model, _BODY, b) for b in bodies}]
    spine_curve = _spine_curve(model, data, trunk, limbs, limb_points, "spine" in groups)
    if spine_curve is not None:
        extra = (["root"] if "root" in groups else []) + standing
        curves.insert(
            0, RigCurveSpec("spine", spine_curve.points, (*extra, *spine_curve.attributes))
        )
    curves = [
        RigCurveSpec(c.name, _densify(model, data, c.points), c.attributes, c.closed)
        for c in curves
    ]
    return SquidgetDefinition(
        description=description,
        character_root=_name(model, mujoco.mjtObj.mjOBJ_BODY, root),
        default_keyframe=None,
        attribute_groups=groups,
        default_constraints=default_constraints(model, qpos, root)
        if constraints is None
        else tuple(constraints),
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


_MIN_STEP = 1e-3  # [m] curve points closer than this to the previous one are dropped
_UP = 0.7  # cosine to world +z above which a limb leaving the trunk's top is the head


def _anchor(model: mujoco.MjModel, body: int) -> tuple[float, float, float] | None:
    """The first non-free joint's anchor in the body frame, or None for a jointless body."""
    adr, num = int(model.body_jntadr[body]), int(model.body_jntnum[body])
    for j in range(adr, adr + num) if num else ():
        if model.jnt_type[j] != _FREE:
            p = model.jnt_pos[j]
            return (float(p[0]), float(p[1]), float(p[2]))
    return None


def _world(data: mujoco.MjData, body: int, local: tuple[float, float, float]) -> np.ndarray:
    point: np.ndarray = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.asarray(local)
    return point


def _geom_ends(model: mujoco.MjModel, body: int) -> list[tuple[float, float, float]]:
    """Candidate end points (body frame) of a body's geoms: centres, and both axis ends of
    capsules and cylinders."""
    out = []
    first = int(model.body_geomadr[body])
    for g in range(first, first + int(model.body_geomnum[body])):
        if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_PLANE):
            continue
        centre = model.geom_pos[g].astype(float)
        out.append(centre)
        if int(model.geom_type[g]) in (
            int(mujoco.mjtGeom.mjGEOM_CAPSULE),
            int(mujoco.mjtGeom.mjGEOM_CYLINDER),
        ):
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, model.geom_quat[g])
            axis = rot.reshape(3, 3)[:, 2] * float(model.geom_size[g, 1])
            out += [centre + axis, centre - axis]
    return [(float(p[0]), float(p[1]), float(p[2])) for p in out]


def _append(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    points: list[CurvePointSpec],
    body: int,
    local: tuple[float, float, float],
) -> None:
    if points:
        last = points[-1]
        prev = _world(data, model.body(last.body).id, last.pos)
        if np.linalg.norm(_world(data, body, local) - prev) < _MIN_STEP:
            return
    points.append(CurvePointSpec(_name(model, mujoco.mjtObj.mjOBJ_BODY, body), local))


def _far_end(
    model: mujoco.MjModel, data: mujoco.MjData, body: int, start: np.ndarray
) -> tuple[float, float, float]:
    """The point of `body`'s geoms (or its origin) farthest from `start` (world)."""
    candidates = _geom_ends(model, body) or [(0.0, 0.0, 0.0)]
    dist = [np.linalg.norm(_world(data, body, c) - start) for c in candidates]
    return candidates[int(np.argmax(dist))]


def _limb_points(
    model: mujoco.MjModel, data: mujoco.MjData, bodies: list[int], parent: int
) -> list[CurvePointSpec]:
    """A limb's curve: its joints' anchors, then the far end of its last body."""
    points: list[CurvePointSpec] = []
    for body in bodies:
        anchor = _anchor(model, body)
        if anchor is not None:
            _append(model, data, points, body, anchor)
    if not points:
        _append(model, data, points, parent, (0.0, 0.0, 0.0))
    last = points[-1]
    start = _world(data, model.body(last.body).id, last.pos)
    _append(model, data, points, bodies[-1], _far_end(model, data, bodies[-1], start))
    if len(points) < 2:  # a limb whose geoms end at its joint: start at its parent
        points.insert(
            0, CurvePointSpec(_name(model, mujoco.mjtObj.mjOBJ_BODY, parent), (0.0, 0.0, 0.0))
        )
    return points


def _spine_curve(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    trunk: list[int],
    limbs: list[tuple[str, list[int], list[int]]],
    limb_points: dict[str, list[CurvePointSpec]],
    has_spine: bool,
) -> RigCurveSpec | None:
    """Lowest trunk body to the highest, then on to the head (see the module docstring)."""
    if not trunk or not limbs:  # a single chain (a lamp) has no spine to draw
        return None
    low = min(trunk, key=lambda b: (float(data.xpos[b, 2]), b))
    high = max(trunk, key=lambda b: (float(data.xpos[b, 2]), -b))
    up, down = [high], [low]  # ancestors of each, up to their common one
    while up[-1] != 0:
        up.append(int(model.body_parentid[up[-1]]))
    while down[-1] not in up:
        down.append(int(model.body_parentid[down[-1]]))
    path = down + list(reversed(up[: up.index(down[-1])]))
    points: list[CurvePointSpec] = []
    for body in path:
        _append(model, data, points, body, _anchor(model, body) or (0.0, 0.0, 0.0))
    attributes = ["spine"] if has_spine else []
    top = _world(data, model.body(points[-1].body).id, points[-1].pos)
    head = None
    for name, bodies, _ in limbs:
        if bodies[0] != high:
            continue
        end = limb_points[name][-1]
        direction = _world(data, model.body(end.body).id, end.pos) - top
        norm = float(np.linalg.norm(direction))
        if norm > 0 and direction[2] / norm > _UP:
            head = name
    if head is not None:
        for p in limb_points[head]:
            _append(model, data, points, model.body(p.body).id, p.pos)
        attributes.append(head)
    else:
        ends = _geom_ends(model, high)
        if ends:
            best = max(ends, key=lambda c: float(_world(data, high, c)[2]))
            if float(_world(data, high, best)[2]) > float(top[2]) + 0.01:
                _append(model, data, points, high, best)
    if len(points) < 2 or not attributes:
        return None
    return RigCurveSpec(name="spine", points=tuple(points), attributes=tuple(attributes))


def _is_ancestor(model: mujoco.MjModel, a: int, b: int) -> bool:
    while b > 0 and b != a:
        b = int(model.body_parentid[b])
    return b == a


def _densify(
    model: mujoco.MjModel, data: mujoco.MjData, points: tuple[CurvePointSpec, ...]
) -> tuple[CurvePointSpec, ...]:
    """Points at most SPACING apart (at the pose in `data`): between two points, on the
    body both lie fixed in (the one of the two that is the other's ancestor), so a
    segment moves as the bone it draws."""
    out = [points[0]]
    for a, b in itertools.pairwise(points):
        ia, ib = model.body(a.body).id, model.body(b.body).id
        pa, pb = _world(data, ia, a.pos), _world(data, ib, b.pos)
        n = int(np.ceil(np.linalg.norm(pb - pa) / SPACING))
        holder = ib if _is_ancestor(model, ib, ia) else ia
        rot, origin = data.xmat[holder].reshape(3, 3), data.xpos[holder]
        for t in np.arange(1, n) / max(n, 1):
            local = rot.T @ (pa + t * (pb - pa) - origin)
            out.append(
                CurvePointSpec(
                    _name(model, _BODY, holder),
                    (float(local[0]), float(local[1]), float(local[2])),
                )
            )
        out.append(b)
    return tuple(out)
