"""The scene registry and the loader for any MJCF file."""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeAlias

import mujoco

from scenes._definition import ConstraintSpec, parse_definition
from scenes._derive import character_root, derive_definition
from scenes._mjcf_defaults import rest_pose
from scenes._scene import Scene
from scenes._sidecar import apply_sidecar, sidecar_for
from scenes.errors import SceneLoadError, UnknownSceneError

_HERE = Path(__file__).resolve().parent
_ARTICULATED = (
    int(mujoco.mjtJoint.mjJNT_HINGE),
    int(mujoco.mjtJoint.mjJNT_SLIDE),
    int(mujoco.mjtJoint.mjJNT_BALL),
)


@dataclass(frozen=True)
class SceneEntry:
    name: str
    xml: Path
    definition: Path
    summary: str


_REGISTRY: dict[str, SceneEntry] = {}


def register(name: str, xml: Path, definition: Path, summary: str) -> None:
    _REGISTRY[name] = SceneEntry(name, xml, definition, summary)


register(
    "axe_chopper",
    _HERE / "axe_chopper" / "axe_chopper.xml",
    _HERE / "axe_chopper" / "squidgets.json",
    "an adult chopping wood with a two-handed axe (the flagship scene)",
)
register(
    "desk_lamp",
    _HERE / "desk_lamp" / "desk_lamp.xml",
    _HERE / "desk_lamp" / "squidgets.json",
    "a desk lamp with a turning base, two hinged arms and a tilting shade",
)


def available() -> tuple[str, ...]:
    """Names of the registered scenes."""
    return tuple(_REGISTRY)


def entry(name: str) -> SceneEntry:
    if name not in _REGISTRY:
        raise UnknownSceneError(f"unknown scene {name!r}; known: {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


def mjcf_file(name: str) -> Path:
    """The MJCF file of registered scene `name` (raises `UnknownSceneError` like `load`)."""
    return entry(name).xml


def load(name: str) -> Scene:
    """Load a registered scene with its squidget definition, reset to its default keyframe."""
    item = entry(name)
    model = _compile(item.xml)
    return Scene(name, model, parse_definition(item.definition, model), source=item.xml)


MjcfSource: TypeAlias = str | os.PathLike[str] | mujoco.MjModel | mujoco.MjSpec
"""What `load_mjcf` takes: an MJCF file, a compiled model or an (uncompiled) spec."""


def load_mjcf(
    source: MjcfSource,
    name: str | None = None,
    *,
    constraints: Sequence[ConstraintSpec] | None = None,
    sidecar: str | os.PathLike[str] | Mapping[str, Any] | Literal[False] | None = None,
) -> Scene:
    """Load any MJCF character: a file path, an `MjModel` or an `MjSpec`.

    Its attribute groups, rig curves (whole limbs, the spine to the head) and default
    constraints (joint limits, its equality constraints as grips, feet resting on the floor,
    balance) are derived from the model (docs/scenes.md, "Foreign MJCF"); `constraints`
    replaces the derived constraints. A sidecar (docs/scenes.md, "Sidecar": a file or its
    JSON object) then names groups, picks curves and adds constraints; by default the file
    `<stem>.squidgets.json` beside a model file is used when it exists (`sidecar=False`: never).
    The scene starts at, and `scene.reset()` returns to, the
    rest pose `scene.rest_qpos` (qpos0 with limited joints clipped into range, a floating
    character lowered onto its floor). The caller's model or spec is not changed.

    Raises:
        SceneLoadError: a missing or broken file, a spec that does not compile, a model
            with nothing articulated (no hinge, slide or ball joint), or a sidecar that
            cannot be used (naming a joint or body the model lacks, with close matches).
    """
    path: Path | None = None
    if isinstance(source, mujoco.MjModel):
        model = copy.copy(source)
        where, default_name = "model", "mjcf"
    elif isinstance(source, mujoco.MjSpec):
        where = "spec"
        try:
            model = source.copy().compile()
        except ValueError as exc:
            message = " ".join(str(exc).split())
            raise SceneLoadError(f"spec: MuJoCo cannot compile it: {message}") from exc
        default_name = source.modelname or "mjcf"
    elif isinstance(source, str | os.PathLike):
        path = Path(source)
        model = _compile(path)
        where, default_name = str(path), path.stem
    else:
        raise SceneLoadError(
            f"load_mjcf: expected a file path, mujoco.MjModel or mujoco.MjSpec, "
            f"got {type(source).__name__}"
        )
    articulated = [j for j in range(model.njnt) if int(model.jnt_type[j]) in _ARTICULATED]
    if not articulated:
        raise SceneLoadError(
            f"{where}: no articulated body (no hinge, slide or ball joint): nothing to pose"
        )
    root = character_root(model)
    rest, notes = rest_pose(model, root)
    definition = derive_definition(model, "; ".join(notes), rest, constraints)
    chosen = sidecar_for(path, sidecar)
    if chosen is not None:
        definition = apply_sidecar(definition, model, chosen)  # its keyframe wins over rest
    scene = Scene(name or default_name, model, definition, source=path, rest_qpos=rest)
    if chosen is not None and not isinstance(chosen, Mapping):
        scene.sidecar = Path(chosen)
    return scene


def _compile(path: Path) -> mujoco.MjModel:
    if not path.is_file():
        raise SceneLoadError(f"{path}: no such MJCF file")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo's XML/compile errors, incl. missing includes and assets
        message = " ".join(str(exc).split())
        raise SceneLoadError(f"{path}: MuJoCo cannot load it: {message}") from exc
