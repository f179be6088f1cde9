"""Names of a compiled model's joints, bodies, sites, geoms, equalities and keyframes, checked.

A name from a file is checked as a string (`json_fields.string`: no NUL, valid Unicode)
before it reaches `mujoco.mj_name2id` (which a `null` would crash), and an unknown name is
refused with the closest names of that kind (difflib), so a typo in a file reads
"unknown joint 'rigt_knee'; did you mean 'right_knee'?".
"""

from __future__ import annotations

from typing import Any

import mujoco

from scenes import json_fields as fields

_KINDS: dict[mujoco.mjtObj, tuple[str, str]] = {  # kind: (word, name of the count in MjModel)
    mujoco.mjtObj.mjOBJ_JOINT: ("joint", "njnt"),
    mujoco.mjtObj.mjOBJ_BODY: ("body", "nbody"),
    mujoco.mjtObj.mjOBJ_SITE: ("site", "nsite"),
    mujoco.mjtObj.mjOBJ_GEOM: ("geom", "ngeom"),
    mujoco.mjtObj.mjOBJ_EQUALITY: ("equality", "neq"),
    mujoco.mjtObj.mjOBJ_KEY: ("keyframe", "nkey"),
}
_WIDTH = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}


def kind_word(kind: mujoco.mjtObj) -> str:
    """The word for `kind` in messages ("joint", "body", ...)."""
    return _KINDS[kind][0]


def model_names(model: mujoco.MjModel, kind: mujoco.mjtObj) -> tuple[str, ...]:
    """Every non-empty name of objects of `kind` in `model`, in id order."""
    count = int(getattr(model, _KINDS[kind][1]))
    found = (mujoco.mj_id2name(model, kind, i) for i in range(count))
    return tuple(n for n in found if n)


def model_id(model: mujoco.MjModel, kind: mujoco.mjtObj, value: Any, path: str) -> int:
    """The id of the object of `kind` named `value` in `model`.

    Raises:
        json_fields.FieldError: `value` is not a name, or no object of `kind` has it (the
            message lists close matches).
    """
    word = kind_word(kind)
    name = fields.string(value, path, what=f"a {word} name")
    idx = int(mujoco.mj_name2id(model, kind, name))
    if idx < 0:
        hint = fields.close_matches(name, model_names(model, kind))
        raise fields.FieldError(path, f"unknown {word} {name!r}{hint}")
    return idx


def joint_dofs(model: mujoco.MjModel, joint: int) -> tuple[int, ...]:
    """The dof (qvel) indices of joint id `joint`: 6 for a free joint, 3 for a ball, else 1."""
    adr = int(model.jnt_dofadr[joint])
    return tuple(range(adr, adr + _WIDTH.get(int(model.jnt_type[joint]), 1)))
