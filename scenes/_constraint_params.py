"""The parameters each type of declared constraint takes, checked against the model.

One table, `PARAMS`: for each constraint type, its parameters with a check each (a name list
of joints, bodies, geoms or equalities resolved in the model; a number in a range; a point
or direction). `check_params` refuses unknown or missing parameters and gives back the
checked values (plain lists and floats) for `ConstraintSpec.params`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco

from scenes import json_fields as fields
from scenes._model_names import model_id
from scenes.strict_json import join, show

Check = Callable[[mujoco.MjModel, Any, str], Any]

_JOINT = mujoco.mjtObj.mjOBJ_JOINT
_BODY = mujoco.mjtObj.mjOBJ_BODY
_GEOM = mujoco.mjtObj.mjOBJ_GEOM
_EQUALITY = mujoco.mjtObj.mjOBJ_EQUALITY


def _name_list(kind: mujoco.mjtObj, word: str) -> Check:
    def check(model: mujoco.MjModel, value: Any, path: str) -> list[str]:
        names = fields.names(value, path, what=f"{word} name")
        for i, name in enumerate(names):
            model_id(model, kind, name, join(path, i))
        return list(names)

    return check


def _name(kind: mujoco.mjtObj) -> Check:
    def check(model: mujoco.MjModel, value: Any, path: str) -> str:
        model_id(model, kind, value, path)
        return str(value)

    return check


def _number(low: float, high: float, what: str) -> Check:
    def check(model: mujoco.MjModel, value: Any, path: str) -> float:
        return fields.number(value, path, low, high, what=what)

    return check


def _point(model: mujoco.MjModel, value: Any, path: str) -> list[float]:
    return list(fields.position(value, path))


def _direction(model: mujoco.MjModel, value: Any, path: str) -> list[float]:
    return list(fields.direction(value, path))


def _axes(model: mujoco.MjModel, value: Any, path: str) -> list[Any]:
    items = fields.array(value, path, min_items=1, max_items=3, what='axes ("x", "y", "z")')
    out: list[Any] = []
    for i, item in enumerate(items):
        where = join(path, i)
        if isinstance(item, str):
            out.append(fields.choice(item, where, ("x", "y", "z")))
        elif isinstance(item, list):
            out.append(list(fields.direction(item, where)))
        else:
            raise fields.FieldError(
                where, f'expected "x", "y", "z" or a direction [x, y, z], got {show(item)}'
            )
    return out


def _constraint_name(model: mujoco.MjModel, value: Any, path: str) -> str:
    # which constraint it names is checked once every constraint is read (`check_support`)
    return fields.string(value, path, what="a constraint name")


@dataclass(frozen=True)
class ParamSpec:
    check: Check
    required: bool = False


PARAMS: Mapping[str, Mapping[str, ParamSpec]] = {
    "joint_limits": {"joints": ParamSpec(_name_list(_JOINT, "joint"))},
    "equality": {"equalities": ParamSpec(_name_list(_EQUALITY, "equality"), required=True)},
    "planted_contact": {
        "bodies": ParamSpec(_name_list(_BODY, "body"), required=True),
        "surface": ParamSpec(_name(_GEOM), required=True),
    },
    "non_penetration": {
        "geoms": ParamSpec(_name_list(_GEOM, "geom"), required=True),
        "obstacles": ParamSpec(_name_list(_GEOM, "geom"), required=True),
        "clearance": ParamSpec(_number(0.0, 1.0, "a distance [m]")),
        "activation": ParamSpec(_number(0.0, 10.0, "a distance [m]")),
    },
    "static_balance": {
        "support": ParamSpec(_constraint_name, required=True),
        "margin": ParamSpec(_number(-1.0, 1.0, "a distance [m]")),
    },
    "joint_lock": {"joints": ParamSpec(_name_list(_JOINT, "joint"), required=True)},
    "translation_lock": {
        "body": ParamSpec(_name(_BODY), required=True),
        "point": ParamSpec(_point),
        "axis": ParamSpec(_direction),
        "normal": ParamSpec(_direction),
    },
    "rotation_lock": {
        "body": ParamSpec(_name(_BODY), required=True),
        "axes": ParamSpec(_axes),
    },
}
"""Every constraint type's parameters (the keys of a declared constraint besides name, type
and enabled)."""


def check_params(
    model: mujoco.MjModel, ctype: str, item: Mapping[str, Any], path: str
) -> dict[str, Any]:
    """The checked parameters of declared constraint `item` of type `ctype` at `path`.

    Raises:
        json_fields.FieldError: a missing, unknown or invalid parameter (names it).
    """
    spec = PARAMS[ctype]
    out: dict[str, Any] = {}
    for key, value in item.items():
        if key in ("name", "type", "enabled"):
            continue
        if key not in spec:
            hint = fields.close_matches(key, (*spec, "name", "type", "enabled"), limit=20)
            raise fields.FieldError(join(path, key), f"unknown parameter of {ctype}{hint}")
        out[key] = spec[key].check(model, value, join(path, key))
    for key, param in spec.items():
        if param.required and key not in out:
            raise fields.FieldError(join(path, key), f"missing (required by {ctype})")
    if ctype == "translation_lock" and "axis" in out and "normal" in out:
        raise fields.FieldError(
            join(path, "normal"), "give an axis (a line) or a normal (a plane), not both"
        )
    return out
