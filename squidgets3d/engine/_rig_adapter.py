"""Temporary adapter: rig curves from the scene definition (until `curves.rig_curves` lands).

Delete once `squidgets3d.curves.rig_curves(scene)` exists; the Session prefers it.
"""

from __future__ import annotations

import mujoco

from squidgets3d.curves import SquidgetCurve


def scene_rig_curves(scene: object) -> list[SquidgetCurve]:
    """One `SquidgetCurve` (kind "rig") per `scene.definition.rig_curves` entry, in order."""
    try:
        from squidgets3d.curves import rig_curves  # type: ignore[attr-defined]
    except ImportError:
        rig_curves = None
    if rig_curves is not None:
        return list(rig_curves(scene))
    model = scene.model  # type: ignore[attr-defined]
    definition = scene.definition  # type: ignore[attr-defined]
    curves = []
    for spec in definition.rig_curves:
        bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, p.body) for p in spec.points]
        dofs = definition.resolve_dofs(model, spec.attributes)
        joints = sorted({model.joint(int(model.dof_jntid[d])).name for d in dofs})
        curves.append(
            SquidgetCurve(
                name=spec.name,
                kind="rig",
                bodies=bodies,
                local_points=[p.pos for p in spec.points],
                dofs=list(dofs),
                joint_names=tuple(joints),
                closed=spec.closed,
            )
        )
    return curves
