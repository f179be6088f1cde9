"""ConstraintSet: built from a scene's defaults; add, remove, toggle by name; clear errors."""

from __future__ import annotations

import pytest

import scenes
from constraints import ConstraintSet, ConstraintValueError, UnknownConstraintError
from scenes import ConstraintSpec


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def test_defaults_from_the_scene(scene: scenes.Scene) -> None:
    cs = ConstraintSet.from_scene(scene)
    on = ("joint_limits", "grips", "planted_feet", "axe_clear", "balance")
    off = (
        "keep_head_level",
        "keep_pelvis_level",
        "lock_neck_twist",
    )  # declared off: locks to switch on
    assert cs.names == on + off
    assert cs.enabled == on
    assert not any(cs.is_enabled(name) for name in off)


def test_toggle_remove_add(scene: scenes.Scene) -> None:
    cs = ConstraintSet.from_scene(scene)
    assert cs.toggle("balance") is False
    assert "balance" not in cs.enabled
    assert cs.toggle("balance") is True
    cs.disable("axe_clear").remove("grips")
    assert "grips" not in cs
    cs.add("lock", "joint_lock", joints=["right_elbow"])
    cs.add(ConstraintSpec("level", "rotation_lock", {"body": "pelvis"}), enabled=False)
    assert cs.enabled == ("joint_limits", "planted_feet", "balance", "lock")
    bound = cs.build(scene)
    assert bound.names == cs.enabled
    assert cs.copy().enabled == cs.enabled


def test_unknown_names_list_the_known_ones(scene: scenes.Scene) -> None:
    cs = ConstraintSet.from_scene(scene)
    for op in (cs.toggle, cs.remove, cs.enable, cs.disable, cs.spec):
        with pytest.raises(UnknownConstraintError, match="known: joint_limits, grips"):
            op("gripz")
    with pytest.raises(UnknownConstraintError, match="known: joint_limits"):
        cs.build(scene)["nope"]


@pytest.mark.parametrize(
    ("name", "type_", "params", "message"),
    [
        ("grips", "equality", {"equalities": ["grip_left"]}, "already in the set"),
        ("x", "teleport", {}, "unknown type 'teleport'; known: joint_limits"),
        ("x", "joint_lock", {"joint": ["a"]}, "unknown parameter 'joint'; known: joints"),
        ("x", "planted_contact", {"bodies": ["left_foot"]}, "missing 'surface'"),
    ],
)
def test_bad_specs(scene: scenes.Scene, name: str, type_: str, params: dict, message: str) -> None:
    cs = ConstraintSet.from_scene(scene)
    with pytest.raises(ConstraintValueError, match=message):
        cs.add(name, type_, **params)


@pytest.mark.parametrize(
    ("type_", "params", "message"),
    [
        ("joint_lock", {"joints": ["elbow"]}, "unknown joint 'elbow'"),
        ("equality", {"equalities": ["grip"]}, "unknown equality 'grip'; known: grip_left"),
        ("planted_contact", {"bodies": ["left_foot"], "surface": "log"}, "must be a plane"),
        ("rotation_lock", {"body": "pelvis", "axes": ["w"]}, "unknown axis 'w'"),
        ("translation_lock", {"body": "head", "axis": "x", "normal": "z"}, "not both"),
        ("static_balance", {"support": "grips"}, "not a planted_contact"),
    ],
)
def test_bad_params_fail_at_build(
    scene: scenes.Scene, type_: str, params: dict, message: str
) -> None:
    cs = ConstraintSet.from_scene(scene)
    cs.add("x", type_, **params)
    with pytest.raises(ConstraintValueError, match=message):
        cs.build(scene)
