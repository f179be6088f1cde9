"""Whether a saved session fits a scene: same model, known joints, attributes, constraints."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from squidgets3d.persistence import _fields as F
from squidgets3d.persistence._encode import encode_session
from squidgets3d.persistence._saved import SavedSession
from squidgets3d.persistence.errors import SessionFileError

if TYPE_CHECKING:
    from scenes import Scene


def _listed(names: Any, limit: int = 12) -> str:
    names = list(names)
    more = f", ... ({len(names)} in all)" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


def check_against_scene(saved: SavedSession, scene: Scene) -> None:
    """Raise `SessionFileError` unless `saved` can be loaded into `scene` as it is.

    Checks, in this order: the model's nq and joint names (in id order) equal the scene's;
    a session of a registered scene (`mjcf` None) was saved on a scene of that name; every
    bookmark restores joints of the scene and stores nq values; every canvas attribute is an
    attribute group or joint of the scene (`Scene.dofs` accepts it); every disabled
    constraint is one of the scene definition's `default_constraints`. Messages name the
    file (`saved.source`), the field path as in the file (`bookmarks[2].joints[0]`), what
    was found and what is valid. Changes nothing.
    """
    name = str(saved.source) if saved.source is not None else "saved session"

    def fail(path: str, message: str) -> SessionFileError:
        return SessionFileError(f"{name}: field {path!r}: {message}")

    try:
        obj = encode_session(saved)
    except F.FieldError as exc:
        raise fail(exc.path, exc.message) from None
    model = scene.model
    if obj["model"]["nq"] != model.nq:
        raise fail(
            "model.nq",
            f"saved on scene {saved.scene!r} with nq = {obj['model']['nq']}; scene "
            f"{scene.name!r} has nq = {model.nq}",
        )
    theirs, ours = list(scene.joint_names), obj["model"]["joints"]
    if ours != theirs:
        if len(ours) != len(theirs):
            raise fail(
                "model.joints",
                f"saved on scene {saved.scene!r} with {len(ours)} joints; scene {scene.name!r} "
                f"has {len(theirs)}: {_listed(theirs)}",
            )
        i = next(k for k, (a, b) in enumerate(zip(ours, theirs, strict=True)) if a != b)
        raise fail(
            f"model.joints[{i}]",
            f"joint {i} is {ours[i]!r} in the file but {theirs[i]!r} in scene {scene.name!r}",
        )
    if saved.mjcf is None and saved.scene != scene.name:
        raise fail("scene", f"saved on scene {saved.scene!r}, not on {scene.name!r}")
    known = set(theirs)
    for i, row in enumerate(obj["bookmarks"]):
        for j, joint in enumerate(row["joints"]):
            if joint not in known:
                raise fail(
                    f"bookmarks[{i}].joints[{j}]",
                    f"bookmark {row['name']!r} restores unknown joint {joint!r}; scene "
                    f"{scene.name!r} has {_listed(theirs)}",
                )
    groups = list(scene.definition.attribute_groups)
    for i, row in enumerate(obj["canvases"]):
        for j, attribute in enumerate(row["attributes"]):
            try:
                scene.dofs([attribute])
            except ValueError:
                raise fail(
                    f"canvases[{i}].attributes[{j}]",
                    f"canvas {row['name']!r}: unknown attribute {attribute!r} in scene "
                    f"{scene.name!r}; known: attribute groups {_listed(groups)} or joint names",
                ) from None
    constraints = [c.name for c in scene.definition.default_constraints]
    for i, row in enumerate(obj["states"]):
        for j, constraint in enumerate(row["disabled_constraints"]):
            if constraint not in constraints:
                raise fail(
                    f"states[{i}].disabled_constraints[{j}]",
                    f"unknown constraint {constraint!r} in scene {scene.name!r}; known: "
                    f"{_listed(constraints)}",
                )
