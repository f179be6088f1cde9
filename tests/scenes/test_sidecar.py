"""Sidecars: the public JSON beside a foreign MJCF that names groups, picks curves and adds
constraints, and the errors for one that names what the model lacks."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import gymnasium
import pytest

import scenes
from constraints import ConstraintSet
from squidgets3d.cli import main

HUMANOID = Path(os.path.dirname(gymnasium.__file__)) / "envs" / "mujoco" / "assets" / "humanoid.xml"
HEAD = {"format": "squidgets3d-sidecar", "version": 1}
SIDECAR: dict[str, Any] = {
    **HEAD,
    "description": "the gymnasium humanoid, named for posing",
    "rename_groups": {"right_upper_arm": "right_arm", "left_upper_arm": "left_arm"},
    "attribute_groups": {"belly": ["abdomen_z"]},
    "rig_curves": {
        "keep": ["spine", "right_arm"],
        "add": [
            {
                "name": "hands",
                "attributes": ["right_arm", "left_arm"],
                "points": [
                    {"body": "right_lower_arm", "pos": [0.18, 0.18, 0.18]},
                    {"body": "left_lower_arm", "pos": [0.18, -0.18, 0.18]},
                ],
            }
        ],
    },
    "constraints": {
        "disable": ["planted_feet"],
        "add": [{"name": "lock_belly", "type": "joint_lock", "joints": ["abdomen_z"]}],
    },
}


def _beside(tmp_path: Path, sidecar: dict[str, Any]) -> Path:
    model = tmp_path / "humanoid.xml"
    shutil.copy(HUMANOID, model)
    (tmp_path / "humanoid.squidgets.json").write_text(json.dumps(sidecar))
    return model


def test_a_sidecar_beside_the_model_edits_the_derived_definition(tmp_path: Path) -> None:
    scene = scenes.load_mjcf(_beside(tmp_path, SIDECAR))
    d = scene.definition
    assert d.description == "the gymnasium humanoid, named for posing"
    groups = d.attribute_groups
    assert groups["right_arm"].joints == ("right_shoulder1", "right_shoulder2", "right_elbow")
    assert groups["belly"].joints == ("abdomen_z",)
    assert "abdomen_z" not in groups["spine"].joints  # a joint is in one group only
    assert "right_upper_arm" not in groups
    assert [c.name for c in d.rig_curves] == ["spine", "right_arm", "hands"]
    assert next(c for c in d.rig_curves if c.name == "right_arm").attributes == ("right_arm",)
    constraints = ConstraintSet.from_scene(scene)
    assert constraints.names == ("joint_limits", "planted_feet", "lock_belly")
    assert constraints.enabled == ("joint_limits", "lock_belly")
    # sidecar=False ignores it; a dict is the same as the file
    plain = scenes.load_mjcf(tmp_path / "humanoid.xml", sidecar=False)
    assert "right_upper_arm" in plain.definition.attribute_groups
    same = scenes.load_mjcf(HUMANOID, sidecar=SIDECAR).definition
    assert same.attribute_groups == d.attribute_groups and same.rig_curves == d.rig_curves


def test_cli_scenes_shows_the_sidecar(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "elsewhere.xml"
    shutil.copy(HUMANOID, model)
    sidecar = tmp_path / "mine.json"
    sidecar.write_text(json.dumps(SIDECAR))
    assert main(["scenes", "--mjcf", str(model), "--sidecar", str(sidecar)]) == 0
    out = capsys.readouterr().out
    assert "  belly: abdomen_z\n" in out
    assert "hands: right_lower_arm -> left_lower_arm, 2 points; moves right_arm, left_arm" in out
    assert "planted_feet (planted_contact, off)" in out


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            {"attribute_groups": {"arm": ["right_elbw"]}},
            "attribute_groups.arm[0]: the model has no joint 'right_elbw'; close: right_elbow",
        ),
        (
            {
                "rig_curves": {
                    "add": [{"name": "c", "attributes": [], "points": [{"body": "rigth_foot"}]}]
                }
            },
            "points[0].body: the model has no body 'rigth_foot'; close: right_foot",
        ),
        (
            {"rig_curves": {"keep": ["right_arm"]}},
            "rig_curves.keep[0]: no derived rig curve 'right_arm'; close: right_upper_arm",
        ),
        (
            {
                "constraints": {
                    "add": [
                        {
                            "name": "p",
                            "type": "planted_contact",
                            "bodies": ["left_fot"],
                            "surface": "floor",
                        }
                    ]
                }
            },
            "constraints.add[0].bodies[0]: the model has no body 'left_fot'; close: left_foot",
        ),
        (
            {"constraints": {"remove": ["balanse"]}},
            "constraints.remove[0]: no constraint 'balanse'; known: joint_limits, planted_feet",
        ),
        (
            {"rename_groups": {"right_arm": "arm"}},
            "rename_groups.right_arm: no group 'right_arm'; close: right_upper_arm",
        ),
        (
            {"default_keyframe": "stand"},
            "default_keyframe: the model has no keyframe 'stand'; known: none",
        ),
        ({"colours": {}}, "unknown field 'colours'; known: format, version"),
        (
            {
                "rig_curves": {
                    "add": [{"name": "c", "attributes": ["spine"], "points": [{"body": "torso"}]}]
                }
            },
            "(merged with the derived definition): field 'rig_curves[5].points': expected 2 to",
        ),
    ],
)
def test_sidecar_errors_name_the_file_the_field_and_close_names(
    tmp_path: Path, edit: dict[str, Any], message: str
) -> None:
    model = _beside(tmp_path, {**HEAD, **edit})
    with pytest.raises(scenes.SceneLoadError) as caught:
        scenes.load_mjcf(model)
    assert str(caught.value).startswith(str(tmp_path / "humanoid.squidgets.json"))
    assert message in str(caught.value)


def test_sidecar_of_another_format(tmp_path: Path) -> None:
    with pytest.raises(scenes.SceneLoadError, match="expected format 'squidgets3d-sidecar'"):
        scenes.load_mjcf(_beside(tmp_path, {"format": "squidgets3d-scene-definition"}))
    (tmp_path / "humanoid.squidgets.json").write_text("{")
    with pytest.raises(scenes.SceneLoadError, match="cannot read sidecar"):
        scenes.load_mjcf(tmp_path / "humanoid.xml")
