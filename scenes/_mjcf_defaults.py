"""What a foreign MJCF model itself says about posing it: a rest pose and default constraints.

Rules (documented in docs/scenes.md, "Foreign MJCF"):
- rest pose: the model's `qpos0` with every limited hinge and slide clipped into its range
  and, for a character on a free joint above (or in) a floor, lowered (raised) along the
  floor's normal until its lowest colliding geom touches the floor;
- `joint_limits`: every limited hinge and slide joint, when there is one;
- `grips`: the MJCF equality constraints active at load (`eq_active0`), one `equality`
  constraint over all of them;
- `planted_feet`: the character's bodies whose colliding geoms lie within
  `FLOOR_CONTACT_TOLERANCE` of a floor (a named plane geom of the world body) at the rest
  pose, planted on it; `balance` (static balance over them, 2 cm margin) when their contact
  points span a support polygon.
"""

from __future__ import annotations

import logging

import mujoco
import numpy as np

from scenes._definition import ConstraintSpec

logger = logging.getLogger(__name__)

FLOOR_CONTACT_TOLERANCE = 0.005  # [m] a geom this close to the floor rests on it
_PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)
_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
_SCALAR = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
_FAR = 100.0  # [m] distance cap for mj_geomDistance


def floor_geoms(model: mujoco.MjModel) -> list[int]:
    """Named plane geoms attached to the world body that collide with something."""
    out = []
    for g in range(model.ngeom):
        if int(model.geom_type[g]) != _PLANE or int(model.geom_bodyid[g]) != 0:
            continue
        if not mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g):
            logger.info("geom %d: an unnamed floor plane cannot be planted on; skipped", g)
            continue
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        out.append(g)
    return out


def _colliding_geoms(model: mujoco.MjModel, bodies: np.ndarray, plane: int) -> list[int]:
    """Geoms of `bodies` that MuJoCo's contype/conaffinity filter lets touch `plane`."""
    out = []
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) not in bodies:
            continue
        a = int(model.geom_contype[g]) & int(model.geom_conaffinity[plane])
        b = int(model.geom_contype[plane]) & int(model.geom_conaffinity[g])
        if a or b:
            out.append(g)
    return out


def _distances(
    model: mujoco.MjModel, data: mujoco.MjData, geoms: list[int], plane: int
) -> np.ndarray:
    fromto = np.zeros(6)
    return np.array([mujoco.mj_geomDistance(model, data, g, plane, _FAR, fromto) for g in geoms])


def rest_pose(model: mujoco.MjModel, root: int) -> tuple[np.ndarray, list[str]]:
    """(qpos (nq,), notes): `qpos0` made a valid resting pose, and what was changed."""
    q = model.qpos0.copy()
    notes: list[str] = []
    clipped = []
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in _SCALAR and model.jnt_limited[j]:
            adr = int(model.jnt_qposadr[j])
            lo, hi = model.jnt_range[j]
            if not lo <= q[adr] <= hi:
                clipped.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"{j}")
                q[adr] = float(np.clip(q[adr], lo, hi))
    if clipped:
        notes.append(f"joints clipped into their ranges: {', '.join(clipped)}")
    jnt = int(model.body_jntadr[root])
    floors = floor_geoms(model)
    if jnt < 0 or int(model.jnt_type[jnt]) != _FREE or not floors:
        return q, notes
    bodies = np.flatnonzero(model.body_rootid == root)
    moved = [jnt, *_carried_free_joints(model, root)]
    data = mujoco.MjData(model)
    total = 0.0
    floor = -1
    for _ in range(4):  # distances of curved geoms converge in one or two passes
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        best: tuple[float, int] | None = None
        for plane in floors:
            geoms = _colliding_geoms(model, bodies, plane)
            if geoms:
                gap = float(np.min(_distances(model, data, geoms, plane)))
                if best is None or abs(gap) < abs(best[0]):
                    best = (gap, plane)
        if best is None or abs(best[0]) <= 1e-9 or abs(best[0]) >= _FAR:
            break
        gap, floor = best
        normal = data.geom_xmat[floor].reshape(3, 3)[:, 2]
        for joint in moved:
            adr = int(model.jnt_qposadr[joint])
            q[adr : adr + 3] -= gap * normal
        total += gap
    if floor >= 0 and abs(total) > 1e-9:
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, floor)
        notes.append(f"{'lowered' if total > 0 else 'raised'} by {abs(total):.4f} m onto {name!r}")
    return q, notes


def _carried_free_joints(model: mujoco.MjModel, root: int) -> list[int]:
    """Free joints of other trees that active equalities tie to the character (a held
    prop moves with it)."""
    site = int(mujoco.mjtObj.mjOBJ_SITE)
    body_kinds = (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD))
    out: set[int] = set()
    for e in range(model.neq):
        if not model.eq_active0[e] or int(model.eq_type[e]) not in body_kinds:
            continue
        pair = [int(model.eq_obj1id[e]), int(model.eq_obj2id[e])]
        if int(model.eq_objtype[e]) == site:
            pair = [int(model.site_bodyid[x]) for x in pair]
        roots = {int(model.body_rootid[b]) for b in pair if b > 0}
        if root not in roots:
            continue
        for other in roots - {root}:
            j = int(model.body_jntadr[other])
            if j >= 0 and int(model.jnt_type[j]) == _FREE:
                out.add(j)
    return sorted(out)


def resting_bodies(
    model: mujoco.MjModel, qpos: np.ndarray, root: int
) -> list[tuple[str, list[str]]]:
    """(floor geom name, body names) of the character's bodies resting on each floor."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    bodies = np.flatnonzero(model.body_rootid == root)
    out = []
    for plane in floor_geoms(model):
        geoms = _colliding_geoms(model, bodies, plane)
        if not geoms:
            continue
        near = _distances(model, data, geoms, plane) <= FLOOR_CONTACT_TOLERANCE
        names = sorted({int(model.geom_bodyid[g]) for g, on in zip(geoms, near, strict=True) if on})
        if names:
            floor = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, plane) or ""
            out.append(
                (floor, [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in names])
            )
    return out


def default_constraints(
    model: mujoco.MjModel, qpos: np.ndarray, root: int
) -> tuple[ConstraintSpec, ...]:
    """The constraints the model itself declares or implies, at the rest pose `qpos`."""
    specs: list[ConstraintSpec] = []
    if any(int(model.jnt_type[j]) in _SCALAR and model.jnt_limited[j] for j in range(model.njnt)):
        specs.append(ConstraintSpec("joint_limits", "joint_limits"))
    equalities = [
        name
        for e in range(model.neq)
        if model.eq_active0[e]
        and (name := mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e))
    ]
    unnamed = sum(1 for e in range(model.neq) if not model.equality(e).name)
    if unnamed:
        logger.info("%d unnamed equality constraints are not kept by the solve", unnamed)
    if equalities:
        specs.append(ConstraintSpec("grips", "equality", {"equalities": equalities}))
    resting = resting_bodies(model, qpos, root)
    for i, (floor, bodies) in enumerate(resting[:1]):  # one floor: the nearest
        name = "planted_feet" if i == 0 else f"planted_on_{floor}"
        specs.append(ConstraintSpec(name, "planted_contact", {"bodies": bodies, "surface": floor}))
        if _spans_polygon(model, qpos, bodies, floor):
            specs.append(
                ConstraintSpec("balance", "static_balance", {"support": name, "margin": 0.02})
            )
    return tuple(specs)


def _spans_polygon(model: mujoco.MjModel, qpos: np.ndarray, bodies: list[str], floor: str) -> bool:
    """Whether the planted bodies' box corners and mesh vertices on the floor (the contact
    points `constraints.PlantedContact` uses) span an area: balance needs a polygon."""
    from scipy.spatial import ConvexHull, QhullError

    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    plane = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, floor)
    normal, origin = data.geom_xmat[plane].reshape(3, 3)[:, 2], data.geom_xpos[plane]
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    points = []
    for name in bodies:
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        first = int(model.body_geomadr[b])
        for g in range(first, first + int(model.body_geomnum[b])):
            if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_BOX):
                local = corners * model.geom_size[g]
            elif int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_MESH):
                mesh = int(model.geom_dataid[g])
                adr, num = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
                local = model.mesh_vert[adr : adr + num].astype(float)
            else:
                continue
            world = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
            on = np.abs((world - origin) @ normal) <= FLOOR_CONTACT_TOLERANCE
            points.extend(world[on, :2])
    if len(points) < 3:
        return False
    try:
        return bool(ConvexHull(np.array(points)).volume > 1e-4)  # [m^2]
    except QhullError:
        return False
