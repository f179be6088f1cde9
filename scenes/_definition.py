"""A scene's squidget definition: attribute groups, default constraints, rig curves, canvases.

The definition lives next to the MJCF as JSON (format documented in `docs/scenes.md`) and is
validated against the compiled model when loaded, so every name in it is known to exist.
Scenes loaded from foreign MJCF files get a definition derived from the kinematic tree
(`derive_definition`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from scenes.errors import SceneLoadError

FORMAT = "squidgets3d-scene-definition"
VERSION = 1
CONSTRAINT_TYPES = (
    "joint_limits",
    "equality",
    "planted_contact",
    "non_penetration",
    "static_balance",
    "joint_lock",
    "translation_lock",
    "rotation_lock",
)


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
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if jid < 0:
        raise SceneLoadError(f"{where}: unknown joint or group {name!r}")
    adr = int(model.jnt_dofadr[jid])
    width = {0: 6, 1: 3}.get(int(model.jnt_type[jid]), 1)  # free, ball, else hinge/slide
    return tuple(range(adr, adr + width))


def _need(obj: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in obj:
        raise SceneLoadError(f"{where}: missing field {key!r}")
    return obj[key]


def _name_exists(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, where: str) -> int:
    idx = mujoco.mj_name2id(model, kind, name)
    if idx < 0:
        raise SceneLoadError(f"{where}: unknown {kind.name[6:].lower()} {name!r}")
    return idx


def parse_definition(path: Path, model: mujoco.MjModel) -> SquidgetDefinition:
    """Read and validate a definition file against `model`; errors name the file and field."""
    try:
        raw = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SceneLoadError(f"{path}: cannot read scene definition: {exc}") from exc
    where = str(path)
    if raw.get("format") != FORMAT or raw.get("version") != VERSION:
        raise SceneLoadError(
            f"{where}: expected format {FORMAT!r} version {VERSION}, "
            f"got {raw.get('format')!r} version {raw.get('version')!r}"
        )
    groups: dict[str, AttributeGroup] = {}
    for gname, joints in _need(raw, "attribute_groups", where).items():
        dofs: list[int] = []
        for joint in joints:
            dofs.extend(_joint_dofs(model, joint, f"{where}: attribute_groups.{gname}"))
        groups[gname] = AttributeGroup(gname, tuple(joints), tuple(sorted(dofs)))
    definition_groups = groups

    def attributes(values: Sequence[str], field_where: str) -> tuple[str, ...]:
        for value in values:
            if value not in definition_groups:
                _joint_dofs(model, value, field_where)
        return tuple(values)

    constraints = []
    for i, item in enumerate(raw.get("default_constraints", [])):
        cwhere = f"{where}: default_constraints[{i}]"
        ctype = _need(item, "type", cwhere)
        if ctype not in CONSTRAINT_TYPES:
            raise SceneLoadError(
                f"{cwhere}: unknown type {ctype!r}; known: {list(CONSTRAINT_TYPES)}"
            )
        params = {k: v for k, v in item.items() if k not in ("name", "type", "enabled")}
        enabled = item.get("enabled", True)
        if not isinstance(enabled, bool):
            raise SceneLoadError(
                f"{cwhere}: field 'enabled': expected true or false, got {enabled!r}"
            )
        for eq in params.get("equalities", []):
            _name_exists(model, mujoco.mjtObj.mjOBJ_EQUALITY, eq, cwhere)
        for body in [*params.get("bodies", []), *([params["body"]] if "body" in params else [])]:
            _name_exists(model, mujoco.mjtObj.mjOBJ_BODY, body, cwhere)
        for geom in [*params.get("geoms", []), *params.get("obstacles", [])]:
            _name_exists(model, mujoco.mjtObj.mjOBJ_GEOM, geom, cwhere)
        for joint in params.get("joints", []):
            _joint_dofs(model, joint, cwhere)
        if "surface" in params:
            _name_exists(model, mujoco.mjtObj.mjOBJ_GEOM, params["surface"], cwhere)
        constraints.append(ConstraintSpec(_need(item, "name", cwhere), ctype, params, enabled))

    curves = []
    for i, item in enumerate(raw.get("rig_curves", [])):
        cwhere = f"{where}: rig_curves[{i}]"
        points = []
        for j, point in enumerate(_need(item, "points", cwhere)):
            points.append(_point_spec(model, point, f"{cwhere}.points[{j}]"))
        if len(points) < 2:
            raise SceneLoadError(f"{cwhere}: a rig curve needs at least 2 points")
        curves.append(
            RigCurveSpec(
                name=_need(item, "name", cwhere),
                points=tuple(points),
                attributes=attributes(_need(item, "attributes", cwhere), cwhere),
                closed=bool(item.get("closed", False)),
            )
        )

    canvases = []
    for i, item in enumerate(raw.get("canvases", [])):
        cwhere = f"{where}: canvases[{i}]"
        canvases.append(
            CanvasSpec(
                name=_need(item, "name", cwhere),
                centre=_triple(_need(item, "centre", cwhere), f"{cwhere}.centre"),
                normal=_triple(_need(item, "normal", cwhere), f"{cwhere}.normal"),
                up=_triple(_need(item, "up", cwhere), f"{cwhere}.up"),
                size=tuple(float(v) for v in _need(item, "size", cwhere)),  # type: ignore[arg-type]
                attributes=attributes(_need(item, "attributes", cwhere), cwhere),
            )
        )
    root = raw.get("character_root", "")
    _name_exists(model, mujoco.mjtObj.mjOBJ_BODY, root, f"{where}: character_root")
    return SquidgetDefinition(
        description=str(raw.get("description", "")),
        character_root=root,
        default_keyframe=raw.get("default_keyframe"),
        attribute_groups=groups,
        default_constraints=tuple(constraints),
        rig_curves=tuple(curves),
        canvases=tuple(canvases),
    )


def _triple(value: Any, where: str) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise SceneLoadError(f"{where}: expected 3 finite numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _point_spec(model: mujoco.MjModel, point: Mapping[str, Any], where: str) -> CurvePointSpec:
    if "site" in point:
        sid = _name_exists(model, mujoco.mjtObj.mjOBJ_SITE, point["site"], where)
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.site_bodyid[sid]))
        pos = model.site_pos[sid]
        return CurvePointSpec(body, (float(pos[0]), float(pos[1]), float(pos[2])), point["site"])
    body = _need(point, "body", where)
    _name_exists(model, mujoco.mjtObj.mjOBJ_BODY, body, where)
    return CurvePointSpec(body, _triple(point.get("pos", (0.0, 0.0, 0.0)), f"{where}.pos"))
