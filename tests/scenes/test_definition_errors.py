"""The scene definition reader: every bad field is a SceneLoadError naming the file and the
field, with what was received and what is valid; never a crash inside MuJoCo or numpy."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import pytest

import scenes
from scenes._definition import parse_definition

ROOT = Path(__file__).resolve().parents[2]
AXE_DEFINITION = ROOT / "scenes" / "axe_chopper" / "squidgets.json"
BASE = json.loads(AXE_DEFINITION.read_text())


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(scenes.mjcf_file("axe_chopper")))


def _set(path: list[Any], value: Any) -> Callable[[dict[str, Any]], None]:
    def change(d: dict[str, Any]) -> None:
        node: Any = d
        for step in path[:-1]:
            node = node[step]
        node[path[-1]] = value

    return change


def _delete(path: list[Any]) -> Callable[[dict[str, Any]], None]:
    def change(d: dict[str, Any]) -> None:
        node: Any = d
        for step in path[:-1]:
            node = node[step]
        del node[path[-1]]

    return change


def _write(tmp_path: Path, change: Callable[[dict[str, Any]], None]) -> Path:
    data = copy.deepcopy(BASE)
    change(data)
    path = tmp_path / "squidgets.json"
    path.write_text(json.dumps(data, allow_nan=True))
    return path


NULL_JOINT = _set(["attribute_groups", "spine", 0], None)

CASES = [
    (NULL_JOINT, "field 'attribute_groups.spine[0]': expected a joint name (a non-empty string)"),
    (
        _set(["attribute_groups", "spine", 0], "lumbar_flx"),
        "unknown joint 'lumbar_flx'; did you mean 'lumbar_flex'",
    ),
    (_set(["attribute_groups", "spine", 0], "lumbar_flex\x00junk"), "without NUL characters"),
    (_set(["attribute_groups", "spine", 0], "\ud800"), "lone surrogate"),
    (_set(["attribute_groups", "spine", 1], "lumbar_flex"), "'lumbar_flex' given twice"),
    (_set(["attribute_groups", "spine"], []), "expected 1 to"),
    (_set(["canvases", 0, "size"], ["nan", "inf"]), "field 'canvases[0].size': expected"),
    (_set(["canvases", 0, "size"], [-1, 0]), "both > 0 [m], got [-1, 0]"),
    (_set(["canvases", 0, "size"], [1, 2, 3, 4, 5]), "[width, height] [m]"),
    (
        _set(["canvases", 0, "normal"], [0, 0, 0]),
        "field 'canvases[0].normal': expected a direction",
    ),
    (_set(["canvases", 0, "up"], [0.7071, -0.7071, 0.0]), "must not be parallel"),
    (_set(["canvases", 0, "centre"], [1e308, 0, 0]), "within +-1000"),
    (_set(["rig_curves", 0, "closed"], "no"), "field 'rig_curves[0].closed': expected true or"),
    (_set(["rig_curves", 1, "name"], "line_of_action"), "'line_of_action' given twice"),
    (_set(["rig_curves", 0, "points"], [{"site": "lumbar"}]), "expected 2 to 1000 items"),
    (_set(["rig_curves", 0, "points", 0], {"site": None}), "points[0].site': expected a site"),
    (_set(["rig_curves", 0, "points", 0], 3), 'points[0]\': expected {"site": name}'),
    (_set(["rig_curves", 6, "points", 1, "pos"], [0.4, "a", 0]), "points[1].pos': expected"),
    (_set(["rig_curves", 0, "attributes", 0], "spin"), "did you mean 'spine'?"),
    (_set(["default_constraints", 1, "weight"], float("nan")), "NaN is not a valid number"),
    (_set(["default_constraints", 1, "weight"], 1.0), "unknown parameter of equality"),
    (_set(["default_constraints", 4, "margin"], 5), "field 'default_constraints[4].margin'"),
    (_set(["default_constraints", 4, "support"], "planted_fet"), "did you mean 'planted_feet'?"),
    (_set(["default_constraints", 0, "type"], "limits"), "expected one of joint_limits"),
    (_set(["default_constraints", 0, "enabled"], "yes"), "enabled': expected true or false"),
    (_set(["default_constraints", 1, "name"], "joint_limits"), "'joint_limits' given twice"),
    (_delete(["default_constraints", 2, "surface"]), "surface': missing (required by"),
    (_set(["default_constraints", 5, "axes"], ["w"]), "axes[0]': expected one of x, y, z"),
    (_set(["default_constraints", 5, "axes"], [[0, 0, 0]]), "axes[0]': expected a direction"),
    (_set(["character_root"], None), "field 'character_root': expected a body name"),
    (_set(["default_keyframe"], "stanse"), "did you mean 'stance'?"),
    (_set(["version"], True), "field 'version': expected 1, got true"),
    (_set(["rig_curve"], []), "field 'rig_curve': unknown field; did you mean 'rig_curves'?"),
    (_delete(["attribute_groups"]), "field 'attribute_groups': missing"),
    (_set(["description"], 3), "field 'description': expected a string"),
]


@pytest.mark.parametrize(("change", "fragment"), CASES)
def test_bad_fields_name_the_file_and_the_field(
    tmp_path: Path, model: mujoco.MjModel, change: Callable[[dict[str, Any]], None], fragment: str
) -> None:
    path = _write(tmp_path, change)
    with pytest.raises(scenes.SceneLoadError) as info:
        parse_definition(path, model)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and fragment in message, message


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        (AXE_DEFINITION.read_bytes()[:-40], "not valid JSON (a truncated or damaged file?)"),
        (b'{"format": 1, "format": 2}', "key 'format' appears twice"),
        (AXE_DEFINITION.read_bytes().replace(b"0.02", b"NaN"), "NaN is not a valid number"),
        (AXE_DEFINITION.read_bytes().replace(b"pelvis", b"p\xe9lvis"), "not valid UTF-8 at byte"),
        (b"[]", "expected a JSON object, got []"),
    ],
)
def test_bad_files_name_the_file(
    tmp_path: Path, model: mujoco.MjModel, data: bytes, fragment: str
) -> None:
    path = tmp_path / "squidgets.json"
    path.write_bytes(data)
    with pytest.raises(scenes.SceneLoadError, match="^" + str(path)) as info:
        parse_definition(path, model)
    assert fragment in str(info.value)


def test_every_bundled_definition_reads(model: mujoco.MjModel) -> None:
    definition = parse_definition(AXE_DEFINITION, model)
    assert [c.name for c in definition.rig_curves][:2] == ["line_of_action", "right_arm"]
    assert definition.canvases[0].size == (0.5, 0.4)
    for name in scenes.available():
        assert scenes.load(name).definition.rig_curves


SEGFAULT = """
import sys
import mujoco
import scenes
from scenes._definition import parse_definition
model = mujoco.MjModel.from_xml_path(str(scenes.mjcf_file("axe_chopper")))
try:
    parse_definition(sys.argv[1], model)
except scenes.SceneLoadError as exc:
    print(exc)
    sys.exit(2)
"""


def test_null_joint_name_is_an_error_not_a_segfault(tmp_path: Path) -> None:
    """Regression (issue 17): a null joint name in attribute_groups went into
    mujoco.mj_name2id and killed the interpreter (exit 139, no message)."""
    path = _write(tmp_path, NULL_JOINT)
    done = subprocess.run(
        [sys.executable, "-c", SEGFAULT, str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "field 'attribute_groups.spine[0]': expected a joint name" in done.stdout


def test_resolve_dofs_refuses_a_non_name(model: mujoco.MjModel) -> None:
    definition = parse_definition(AXE_DEFINITION, model)
    with pytest.raises(scenes.SceneLoadError, match="unknown joint or group null"):
        definition.resolve_dofs(model, [None])  # type: ignore[list-item]
    assert definition.resolve_dofs(model, ["head"]) == definition.attribute_groups["head"].dofs
