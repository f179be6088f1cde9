"""Rig curves: the scene definition's authored control curves as `SquidgetCurve`s."""

from __future__ import annotations

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.curves._attributes import attribute_joints, dofs_and_names
from squidgets3d.curves._model import SquidgetCurve


def rig_curves(scene: Scene) -> tuple[SquidgetCurve, ...]:
    """The scene's rig curves, named `rig:<name>`, in definition order.

    Each point is the definition's site or body point, bound to its body (sites are bound to
    their body at the site's position); the attribute set is the definition's groups and
    joints. Points are the authored ones, not resampled: each segment between two of them
    is a bone of the rig drawing.
    """
    model = scene.model
    curves = []
    for spec in scene.definition.rig_curves:
        bodies = np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, p.body) for p in spec.points],
            dtype=np.intp,
        )
        local = np.array([p.pos for p in spec.points], dtype=float)
        dofs, names = dofs_and_names(model, sorted(attribute_joints(scene, spec.attributes)))
        curves.append(
            SquidgetCurve(
                name=f"rig:{spec.name}",
                kind="rig",
                bodies=bodies,
                local_points=local,
                dofs=dofs,
                joint_names=names,
                closed=spec.closed,
                attributes=tuple(spec.attributes),
            )
        )
    return tuple(curves)
