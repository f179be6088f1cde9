"""A scene's squidget definition: attribute groups, default constraints, rig curves, canvases.

The definition lives next to the MJCF as JSON (format documented in `docs/scenes.md`). It is
read through `scenes.strict_json` (UTF-8, no NaN/Infinity, no duplicate keys) and every
field is checked (type, shape, range, finiteness; names as strings and against the compiled
model, with close matches) before any value reaches numpy or MuJoCo, so a bad file is a
`SceneLoadError` naming the file and the field, never a crash. Scenes loaded from foreign
MJCF files get a definition derived from the kinematic tree (`derive_definition`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco

from scenes import json_fields as fields
from scenes import strict_json
from scenes._constraint_params import PARAMS, check_params
from scenes._model_names import joint_dofs, model_id, model_names
from scenes.errors import SceneLoadError
from scenes.strict_json import join, show

FORMAT = "squidgets3d-scene-definition"
VERSION = 1
CONSTRAINT_TYPES = tuple(PARAMS)
MAX_CURVE_POINTS = 1000
"""Most points a rig curve may declare."""


@dataclass(frozen=True)
class AttributeGroup:
    """A named set of joints a manipulation may change together (e.g. `right_arm`)."""

    name: str
    joints: tuple[str, ...]
    dofs: tuple[int, ...]  # dof (qvel) indices of those joints, in model order


@dataclass(frozen=True)
class CurvePointSpec:
    """A rig-curve point: a site, or a point `pos` [m] in a body's frame."""

    body: str
    pos: tuple[float, float, float]
    site: str | None = None


@dataclass(frozen=True)
class RigCurveSpec:
    name: str
    points: tuple[CurvePointSpec, ...]
    attributes: tuple[str, ...]  # group or joint names
    closed: bool = False


@dataclass(frozen=True)
class CanvasSpec:
    """A bookmark canvas: a rectangle `size` (width, height) [m] at `centre`, facing `normal`."""

    name: str
    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    up: tuple[float, float, float]
    size: tuple[float, float]
    attributes: tuple[str, ...]


@dataclass(frozen=True)
class ConstraintSpec:
    """A plausibility constraint as declared by a scene; `params` are type-specific."""

    name: str
    type: str
    params: Mapping[str, Any] = field(default_factory=dict)
    enabled: bool = True  # declared off: available to switch on (toggle_constraint) by name


@dataclass(frozen=True)
class SquidgetDefinition:
    description: str
    character_root: str
    default_keyframe: str | None
    attribute_groups: Mapping[str, AttributeGroup]
    default_constraints: tuple[ConstraintSpec, ...]
    rig_curves: tuple[RigCurveSpec, ...]
    canvases: tuple[CanvasSpec, ...]

    def resolve_dofs(self, model: mujoco.MjModel, attributes: Sequence[str]) -> tuple[int, ...]:
        """Dof indices of a list of attribute-group or joint names, sorted, no repeats."""
        dofs: set[int] = set()
        for name in attributes:
            if name in self.attribute_groups:
                dofs.update(self.attribute_groups[name].dofs)
            else:
                dofs.update(_joint_dofs(model, name, "attribute"))
        return tuple(sorted(dofs))


def _joint_dofs(model: mujoco.MjModel, name: str, where: str) -> tuple[int, ...]:
    """Dof indices of joint `name` (checked as a name first); `where` prefixes the error."""
    try:
        return joint_dofs(model, model_id(model, mujoco.mjtObj.mjOBJ_JOINT, name, ""))
    except fields.FieldError as exc:
        raise SceneLoadError(f"{where}: unknown joint or group {show(name)}") from exc


_TOP_REQUIRED = ("format", "version", "character_root", "attribute_groups")
_TOP_OPTIONAL = ("description", "default_keyframe", "default_constraints", "rig_curves", "canvases")


def parse_definition(path: Path, model: mujoco.MjModel) -> SquidgetDefinition:
    """Read and validate a definition file against `model`.

    Raises:
        SceneLoadError: the first problem, as "FILE: field 'rig_curves[2].points[0].pos':
            expected [x, y, z] in metres within +-1000, got [1, "a", 3]" (or without a field
            for a file that cannot be read or is not JSON).
    """
    try:
        raw = strict_json.read_file(path)
    except strict_json.StrictJSONError as exc:
        raise SceneLoadError(
            f"{path}: cannot read scene definition: {strict_json.describe(exc)}"
        ) from None
    try:
        return definition_from_json(raw, model)
    except fields.FieldError as exc:
        raise SceneLoadError(f"{path}: {exc}") from None


def definition_from_json(raw: Any, model: mujoco.MjModel) -> SquidgetDefinition:
    """The definition held by JSON value `raw` (as `strict_json` parses it), checked against
    `model` (see `parse_definition`).

    Raises:
        json_fields.FieldError: the first invalid field (its path and the problem).
    """
    obj = fields.expect_object(raw, "", required=_TOP_REQUIRED, optional=_TOP_OPTIONAL)
    if obj["format"] != FORMAT:
        raise fields.FieldError("format", f"expected {FORMAT!r}, got {show(obj['format'])}")
    version = obj["version"]
    if not fields.is_number(version) or version != VERSION:
        raise fields.FieldError("version", f"expected {VERSION}, got {show(version)}")
    groups = _attribute_groups(model, obj["attribute_groups"], "attribute_groups")
    constraints = _constraints(model, obj.get("default_constraints", []), "default_constraints")
    curves = _rig_curves(model, groups, obj.get("rig_curves", []), "rig_curves")
    canvases = _canvases(model, groups, obj.get("canvases", []), "canvases")
    root = obj["character_root"]
    model_id(model, mujoco.mjtObj.mjOBJ_BODY, root, "character_root")
    keyframe = obj.get("default_keyframe")
    if keyframe is not None:
        model_id(model, mujoco.mjtObj.mjOBJ_KEY, keyframe, "default_keyframe")
    return SquidgetDefinition(
        description=fields.text(obj.get("description", ""), "description"),
        character_root=root,
        default_keyframe=keyframe,
        attribute_groups=groups,
        default_constraints=constraints,
        rig_curves=curves,
        canvases=canvases,
    )


def _attribute_groups(model: mujoco.MjModel, value: Any, path: str) -> dict[str, AttributeGroup]:
    if not isinstance(value, dict):
        raise fields.FieldError(
            path, f"expected an object of group: [joint names], got {show(value)}"
        )
    groups: dict[str, AttributeGroup] = {}
    for name, joints in value.items():
        where = join(path, name)
        fields.string(name, where, what="a group name")
        checked = fields.names(joints, where, what="joint name")
        dofs: list[int] = []
        for i, joint in enumerate(checked):
            dofs.extend(
                joint_dofs(model, model_id(model, mujoco.mjtObj.mjOBJ_JOINT, joint, join(where, i)))
            )
        groups[name] = AttributeGroup(name, checked, tuple(sorted(dofs)))
    return groups


def _attributes(
    model: mujoco.MjModel, groups: Mapping[str, AttributeGroup], value: Any, path: str
) -> tuple[str, ...]:
    """Attribute-group or joint names, each known."""
    names = fields.names(value, path, what="group or joint name")
    for i, name in enumerate(names):
        if name not in groups and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) < 0:
            known = (*groups, *model_names(model, mujoco.mjtObj.mjOBJ_JOINT))
            raise fields.FieldError(
                join(path, i),
                f"unknown attribute group or joint {name!r}{fields.close_matches(name, known)}",
            )
    return names


def _unique_name(value: Any, path: str, seen: set[str], what: str) -> str:
    name = fields.string(value, path, what=f"a {what} name")
    if name in seen:
        raise fields.FieldError(path, f"{what} name {name!r} given twice")
    seen.add(name)
    return name


def _constraints(model: mujoco.MjModel, value: Any, path: str) -> tuple[ConstraintSpec, ...]:
    items = fields.array(value, path, what="constraints")
    out: list[ConstraintSpec] = []
    seen: set[str] = set()
    for i, item in enumerate(items):
        where = join(path, i)
        if not isinstance(item, dict):
            raise fields.FieldError(where, f"expected a JSON object, got {show(item)}")
        fields.expect_object(item, where, required=("name", "type"), optional=tuple(item))
        name = _unique_name(item["name"], join(where, "name"), seen, "constraint")
        ctype = fields.choice(item["type"], join(where, "type"), CONSTRAINT_TYPES)
        enabled = fields.boolean(item.get("enabled", True), join(where, "enabled"))
        out.append(ConstraintSpec(name, ctype, check_params(model, ctype, item, where), enabled))
    for i, spec in enumerate(out):
        if spec.type == "static_balance":
            support = spec.params["support"]
            planted = [s.name for s in out if s.type == "planted_contact"]
            if support not in planted:
                raise fields.FieldError(
                    join(join(path, i), "support"),
                    f"expected the name of a planted_contact constraint of this file, got "
                    f"{show(support)}{fields.close_matches(support, planted)}",
                )
    return tuple(out)


def _rig_curves(
    model: mujoco.MjModel, groups: Mapping[str, AttributeGroup], value: Any, path: str
) -> tuple[RigCurveSpec, ...]:
    items = fields.array(value, path, what="rig curves")
    out: list[RigCurveSpec] = []
    seen: set[str] = set()
    for i, item in enumerate(items):
        where = join(path, i)
        obj = fields.expect_object(
            item, where, required=("name", "points", "attributes"), optional=("closed",)
        )
        name = _unique_name(obj["name"], join(where, "name"), seen, "rig curve")
        raw_points = fields.array(
            obj["points"],
            join(where, "points"),
            min_items=2,
            max_items=MAX_CURVE_POINTS,
            what='points ({"site"} or {"body", "pos"})',
        )
        points = tuple(
            _point_spec(model, p, join(join(where, "points"), j)) for j, p in enumerate(raw_points)
        )
        out.append(
            RigCurveSpec(
                name=name,
                points=points,
                attributes=_attributes(model, groups, obj["attributes"], join(where, "attributes")),
                closed=fields.boolean(obj.get("closed", False), join(where, "closed")),
            )
        )
    return tuple(out)


def _point_spec(model: mujoco.MjModel, value: Any, path: str) -> CurvePointSpec:
    """A rig-curve point: {"site": name} or {"body": name, "pos": [x, y, z]} (pos optional)."""
    if isinstance(value, dict) and "site" in value:
        point = fields.expect_object(value, path, required=("site",))
        sid = model_id(model, mujoco.mjtObj.mjOBJ_SITE, point["site"], join(path, "site"))
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.site_bodyid[sid]))
        pos = model.site_pos[sid]
        return CurvePointSpec(body, (float(pos[0]), float(pos[1]), float(pos[2])), point["site"])
    if not isinstance(value, dict):
        raise fields.FieldError(
            path,
            f'expected {{"site": name}} or {{"body": name, "pos": [x, y, z]}}, got {show(value)}',
        )
    point = fields.expect_object(value, path, required=("body",), optional=("pos",))
    model_id(model, mujoco.mjtObj.mjOBJ_BODY, point["body"], join(path, "body"))
    pos = fields.position(point.get("pos", [0.0, 0.0, 0.0]), join(path, "pos"))
    return CurvePointSpec(point["body"], pos)


def _canvases(
    model: mujoco.MjModel, groups: Mapping[str, AttributeGroup], value: Any, path: str
) -> tuple[CanvasSpec, ...]:
    items = fields.array(value, path, what="canvases")
    out: list[CanvasSpec] = []
    seen: set[str] = set()
    for i, item in enumerate(items):
        where = join(path, i)
        obj = fields.expect_object(
            item, where, required=("name", "centre", "normal", "up", "size", "attributes")
        )
        name = _unique_name(obj["name"], join(where, "name"), seen, "canvas")
        normal = fields.direction(obj["normal"], join(where, "normal"))
        up = fields.direction(obj["up"], join(where, "up"))
        if _parallel(normal, up):
            raise fields.FieldError(
                join(where, "up"), f"must not be parallel to the normal {show(list(normal))}"
            )
        width, height = fields.vector(
            obj["size"], join(where, "size"), 2, what="[width, height] [m]"
        )
        if not (width > 0 and height > 0):
            raise fields.FieldError(
                join(where, "size"),
                f"expected [width, height], both > 0 [m], got {show(obj['size'])}",
            )
        out.append(
            CanvasSpec(
                name=name,
                centre=fields.position(obj["centre"], join(where, "centre")),
                normal=normal,
                up=up,
                size=(width, height),
                attributes=_attributes(model, groups, obj["attributes"], join(where, "attributes")),
            )
        )
    return tuple(out)


def _parallel(normal: tuple[float, float, float], up: tuple[float, float, float]) -> bool:
    """Whether `up` has (almost) no part orthogonal to `normal`: `bookmarks.Canvas`'s test."""
    norm = math.sqrt(sum(x * x for x in normal))
    unit = [x / norm for x in normal]
    along = sum(u * x for u, x in zip(unit, up, strict=True))
    rest = [x - along * u for u, x in zip(unit, up, strict=True)]
    return math.sqrt(sum(r * r for r in rest)) < 1e-6
