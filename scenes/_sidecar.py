"""Sidecars: a JSON file beside a foreign MJCF that names groups, picks curves, adds constraints.

`scenes.load_mjcf(path)` derives a squidget definition from the model (docs/scenes.md); a
sidecar edits that definition. It is found beside the model as `<stem>.squidgets.json`, or
given (`load_mjcf(path, sidecar=FILE or dict)`, `apply_sidecar(...)`). Format (every field
optional except `format` and `version`; docs/scenes.md, "Sidecar"):

    {"format": "squidgets3d-sidecar", "version": 1,
     "description": "...", "default_keyframe": "stand",
     "rename_groups": {"right_upper_arm": "right_arm"},
     "attribute_groups": {"head": ["neck_x", "neck_y"]},
     "rig_curves": {"keep": ["spine", "right_arm"], "add": [<rig curve>, ...]},
     "constraints": {"remove": ["balance"], "disable": ["planted_feet"],
                     "add": [<constraint>, ...]},
     "canvases": [<canvas>, ...]}

Rig curves, constraints and canvases are written as in a scene definition file. Every name
is checked against the model first; an unknown one is a `SceneLoadError` naming the file,
the field and the closest names the model has. The merged definition then goes through the
scene-definition reader (`definition_from_json`), so it obeys exactly the rules a bundled
scene's `squidgets.json` does.
"""

from __future__ import annotations

import difflib
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Literal

import mujoco

from scenes import json_fields as fields
from scenes import strict_json
from scenes._definition import FORMAT as DEFINITION_FORMAT
from scenes._definition import VERSION as DEFINITION_VERSION
from scenes._definition import SquidgetDefinition, definition_from_json
from scenes.errors import SceneLoadError

SIDECAR_FORMAT = "squidgets3d-sidecar"
SIDECAR_VERSION = 1
SIDECAR_SUFFIX = ".squidgets.json"
_FIELDS = (
    "format",
    "version",
    "description",
    "default_keyframe",
    "rename_groups",
    "attribute_groups",
    "rig_curves",
    "constraints",
    "canvases",
)
_KINDS: Mapping[str, tuple[mujoco.mjtObj, str]] = {
    "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    "site": (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    "equality": (mujoco.mjtObj.mjOBJ_EQUALITY, "neq"),
}
# constraint parameter -> kind of name it holds (lists or single names)
_PARAM_KINDS = {
    "joints": "joint",
    "equalities": "equality",
    "bodies": "body",
    "body": "body",
    "geoms": "geom",
    "obstacles": "geom",
    "surface": "geom",
}


def sidecar_beside(path: str | os.PathLike[str]) -> Path:
    """Where a model's sidecar is looked for: `humanoid.xml` -> `humanoid.squidgets.json`."""
    p = Path(path)
    return p.with_name(p.stem + SIDECAR_SUFFIX)


def read_sidecar(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The JSON object of a sidecar file, its format and version checked."""
    where = str(path)
    try:
        raw = strict_json.read_file(Path(path))
    except strict_json.StrictJSONError as exc:
        raise SceneLoadError(f"{where}: cannot read sidecar: {strict_json.describe(exc)}") from None
    return _checked(raw, where)


def _checked(raw: Any, where: str) -> dict[str, Any]:
    if not isinstance(raw, Mapping):
        raise SceneLoadError(f"{where}: a sidecar is a JSON object, got {type(raw).__name__}")
    if raw.get("format") != SIDECAR_FORMAT or raw.get("version") != SIDECAR_VERSION:
        raise SceneLoadError(
            f"{where}: expected format {SIDECAR_FORMAT!r} version {SIDECAR_VERSION}, "
            f"got {raw.get('format')!r} version {raw.get('version')!r}"
        )
    unknown = [k for k in raw if k not in _FIELDS]
    if unknown:
        raise SceneLoadError(f"{where}: unknown field {unknown[0]!r}; known: {', '.join(_FIELDS)}")
    return dict(raw)


def _names(model: mujoco.MjModel, kind: str) -> list[str]:
    obj, count = _KINDS[kind]
    names = (mujoco.mj_id2name(model, obj, i) for i in range(int(getattr(model, count))))
    return [n for n in names if n]


def _need_name(model: mujoco.MjModel, kind: str, name: Any, where: str) -> None:
    if not isinstance(name, str):
        raise SceneLoadError(f"{where}: expected a {kind} name, got {name!r}")
    if mujoco.mj_name2id(model, _KINDS[kind][0], name) >= 0:
        return
    close = difflib.get_close_matches(name, _names(model, kind), n=3, cutoff=0.5)
    count = len(_names(model, kind))
    hint = f"; close: {', '.join(close)}" if close else f"; the model names {count} {kind}s"
    raise SceneLoadError(f"{where}: the model has no {kind} {name!r}{hint}")


def _object(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SceneLoadError(f"{where}: expected a JSON object, got {value!r}")
    return value


def _list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise SceneLoadError(f"{where}: expected a list, got {value!r}")
    return value


def _attribute_names(model: mujoco.MjModel, groups: Iterable[str], values: Any, where: str) -> None:
    known = set(groups)
    for i, value in enumerate(_list(values, where)):
        if value not in known:
            if isinstance(value, str) and mujoco.mj_name2id(model, _KINDS["joint"][0], value) >= 0:
                continue
            close = difflib.get_close_matches(
                str(value), [*known, *_names(model, "joint")], n=3, cutoff=0.5
            )
            hint = f"; close: {', '.join(close)}" if close else ""
            raise SceneLoadError(
                f"{where}[{i}]: {value!r} is neither a group ({', '.join(sorted(known))}) "
                f"nor a joint of the model{hint}"
            )


def _definition_json(definition: SquidgetDefinition) -> dict[str, Any]:
    """A definition written in the scene-definition file format (docs/scenes.md)."""
    return {
        "format": DEFINITION_FORMAT,
        "version": DEFINITION_VERSION,
        "description": definition.description,
        "character_root": definition.character_root,
        "default_keyframe": definition.default_keyframe,
        "attribute_groups": {n: list(g.joints) for n, g in definition.attribute_groups.items()},
        "default_constraints": [
            {"name": c.name, "type": c.type, "enabled": c.enabled, **dict(c.params)}
            for c in definition.default_constraints
        ],
        "rig_curves": [
            {
                "name": c.name,
                "attributes": list(c.attributes),
                "closed": c.closed,
                "points": [
                    {"site": p.site} if p.site else {"body": p.body, "pos": list(p.pos)}
                    for p in c.points
                ],
            }
            for c in definition.rig_curves
        ],
        "canvases": [
            {
                "name": c.name,
                "centre": list(c.centre),
                "normal": list(c.normal),
                "up": list(c.up),
                "size": list(c.size),
                "attributes": list(c.attributes),
            }
            for c in definition.canvases
        ],
    }


def apply_sidecar(
    definition: SquidgetDefinition,
    model: mujoco.MjModel,
    sidecar: str | os.PathLike[str] | Mapping[str, Any],
) -> SquidgetDefinition:
    """`definition` edited by a sidecar (a file, or its JSON object as a dict).

    Order: rename groups (curves and canvases follow), add or replace groups, keep the
    chosen rig curves and add the sidecar's, remove / disable / add constraints, set the
    description, default keyframe and canvases.

    Raises:
        SceneLoadError: unreadable file, wrong format or version, unknown field, a name the
            model or the definition lacks (with the closest ones), or a merged definition the
            scene-definition reader rejects.
    """
    if isinstance(sidecar, Mapping):
        where, raw = "sidecar", _checked(sidecar, "sidecar")
    else:
        where, raw = str(sidecar), read_sidecar(sidecar)
    doc = _definition_json(definition)
    groups: dict[str, list[str]] = doc["attribute_groups"]
    curves: list[dict[str, Any]] = doc["rig_curves"]

    renames = _object(raw.get("rename_groups", {}), f"{where}: rename_groups")
    for old, new in renames.items():
        field = f"{where}: rename_groups.{old}"
        if old not in groups:
            close = difflib.get_close_matches(old, list(groups), n=3, cutoff=0.5)
            known = ", ".join(close or list(groups))
            label = "close" if close else "known"
            raise SceneLoadError(f"{field}: no group {old!r}; {label}: {known}")
        if not isinstance(new, str) or not new or (new in groups and new != old):
            raise SceneLoadError(f"{field}: expected a new, unused group name, got {new!r}")
        groups = {new if k == old else k: v for k, v in groups.items()}
        for item in [*curves, *doc["canvases"]]:
            item["attributes"] = [new if a == old else a for a in item["attributes"]]
        for item in curves:  # a limb's curve carries its group's name
            if item["name"] == old:
                item["name"] = new

    added = _object(raw.get("attribute_groups", {}), f"{where}: attribute_groups")
    for gname, joints in added.items():
        field = f"{where}: attribute_groups.{gname}"
        for i, joint in enumerate(_list(joints, field)):
            _need_name(model, "joint", joint, f"{field}[{i}]")
        taken = set(joints)
        removed: set[str] = set()
        for other in list(groups):  # a joint is in at most one group: the sidecar's wins
            if other != gname:
                groups[other] = [j for j in groups[other] if j not in taken]
                if not groups[other]:
                    del groups[other]
                    removed.add(other)
        groups[gname] = list(joints)
        for item in [*curves, *doc["canvases"]]:  # a group emptied by this one is gone
            item["attributes"] = [a for a in item["attributes"] if a not in removed]

    picks = _object(raw.get("rig_curves", {}), f"{where}: rig_curves")
    for key in picks:
        if key not in ("keep", "add"):
            raise SceneLoadError(f"{where}: rig_curves: unknown field {key!r}; known: keep, add")
    if "keep" in picks:
        keep = _list(picks["keep"], f"{where}: rig_curves.keep")
        have = [c["name"] for c in curves]
        for i, name in enumerate(keep):
            if name not in have:
                close = difflib.get_close_matches(str(name), have, n=3, cutoff=0.5)
                raise SceneLoadError(
                    f"{where}: rig_curves.keep[{i}]: no derived rig curve {name!r}; "
                    f"{'close' if close else 'known'}: {', '.join(close or have)}"
                )
        curves = [c for c in curves if c["name"] in keep]
    for i, item in enumerate(_list(picks.get("add", []), f"{where}: rig_curves.add")):
        field = f"{where}: rig_curves.add[{i}]"
        item = dict(_object(item, field))
        for j, point in enumerate(_list(item.get("points", []), f"{field}.points")):
            point = _object(point, f"{field}.points[{j}]")
            if "site" in point:
                _need_name(model, "site", point["site"], f"{field}.points[{j}].site")
            else:
                _need_name(model, "body", point.get("body"), f"{field}.points[{j}].body")
        _attribute_names(model, groups, item.get("attributes", []), f"{field}.attributes")
        curves = [c for c in curves if c["name"] != item.get("name")] + [item]

    constraints = _object(raw.get("constraints", {}), f"{where}: constraints")
    specs: list[dict[str, Any]] = doc["default_constraints"]
    for key in constraints:
        if key not in ("remove", "disable", "add"):
            raise SceneLoadError(
                f"{where}: constraints: unknown field {key!r}; known: remove, disable, add"
            )
    for verb in ("remove", "disable"):
        names = [s["name"] for s in specs]
        for i, name in enumerate(_list(constraints.get(verb, []), f"{where}: constraints.{verb}")):
            if name not in names:
                close = difflib.get_close_matches(str(name), names, n=3, cutoff=0.5)
                raise SceneLoadError(
                    f"{where}: constraints.{verb}[{i}]: no constraint {name!r}; "
                    f"{'close' if close else 'known'}: {', '.join(close or names) or 'none'}"
                )
            if verb == "remove":
                specs = [s for s in specs if s["name"] != name]
            else:
                for s in specs:
                    if s["name"] == name:
                        s["enabled"] = False
    for i, item in enumerate(_list(constraints.get("add", []), f"{where}: constraints.add")):
        field = f"{where}: constraints.add[{i}]"
        item = dict(_object(item, field))
        for param, kind in _PARAM_KINDS.items():
            if param not in item:
                continue
            values = item[param] if isinstance(item[param], list) else [item[param]]
            for j, value in enumerate(values):
                index = f"[{j}]" if isinstance(item[param], list) else ""
                _need_name(model, kind, value, f"{field}.{param}{index}")
        specs = [s for s in specs if s["name"] != item.get("name")] + [item]

    doc.update(attribute_groups=groups, rig_curves=curves, default_constraints=specs)
    if "description" in raw:
        doc["description"] = str(raw["description"])
    if "default_keyframe" in raw:
        key = raw["default_keyframe"]
        keys = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_KEY, k) for k in range(model.nkey)]
        if key is not None and key not in keys:
            raise SceneLoadError(
                f"{where}: default_keyframe: the model has no keyframe {key!r}; "
                f"known: {', '.join(k for k in keys if k) or 'none'}"
            )
        doc["default_keyframe"] = key
    if "canvases" in raw:
        canvases = _list(raw["canvases"], f"{where}: canvases")
        for i, item in enumerate(canvases):
            field = f"{where}: canvases[{i}]"
            attributes = _object(item, field).get("attributes", [])
            _attribute_names(model, groups, attributes, f"{field}.attributes")
        doc["canvases"] = canvases
    return _parse(doc, model, where)


def _parse(doc: Mapping[str, Any], model: mujoco.MjModel, where: str) -> SquidgetDefinition:
    """The merged definition through the scene-definition reader; its messages name the
    sidecar (and the merged document's field)."""
    try:
        return definition_from_json(json.loads(json.dumps(doc)), model)
    except fields.FieldError as exc:
        raise SceneLoadError(f"{where} (merged with the derived definition): {exc}") from None


def sidecar_for(
    source: str | os.PathLike[str] | None,
    sidecar: str | os.PathLike[str] | Mapping[str, Any] | Literal[False] | None,
) -> str | os.PathLike[str] | Mapping[str, Any] | None:
    """The sidecar `load_mjcf` applies: `sidecar` when given, None when False, else the
    file beside `source` if there is one."""
    if sidecar is False:
        return None
    if sidecar is not None:
        return sidecar
    if source is None:
        return None
    beside = sidecar_beside(source)
    return beside if beside.is_file() else None
