"""The scene registry and the loader for any MJCF file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from scenes._definition import parse_definition
from scenes._derive import derive_definition
from scenes._scene import Scene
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


def load_mjcf(path: str | Path, name: str | None = None) -> Scene:
    """Load any MJCF character; its attribute groups and rig curves come from its tree."""
    path = Path(path)
    model = _compile(path)
    articulated = [j for j in range(model.njnt) if int(model.jnt_type[j]) in _ARTICULATED]
    if not articulated:
        raise SceneLoadError(
            f"{path}: no articulated body (no hinge, slide or ball joint): nothing to pose"
        )
    return Scene(name or path.stem, model, derive_definition(model), source=path)


def _compile(path: Path) -> mujoco.MjModel:
    if not path.is_file():
        raise SceneLoadError(f"{path}: no such MJCF file")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo's XML/compile errors, incl. missing includes and assets
        message = " ".join(str(exc).split())
        raise SceneLoadError(f"{path}: MuJoCo cannot load it: {message}") from exc
