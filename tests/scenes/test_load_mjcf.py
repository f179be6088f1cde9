"""Loading MJCF nobody here wrote, and the clear errors for files that cannot be used."""

from __future__ import annotations

import os
from pathlib import Path

import gymnasium
import pytest

import scenes

HUMANOID = Path(os.path.dirname(gymnasium.__file__)) / "envs" / "mujoco" / "assets" / "humanoid.xml"


def test_external_humanoid_gets_groups_from_its_tree() -> None:
    scene = scenes.load_mjcf(HUMANOID)
    groups = scene.definition.attribute_groups
    assert "root" in groups and "spine" in groups
    limbs = {name for name in groups if name not in ("root", "spine")}
    assert limbs == {"right_thigh", "left_thigh", "right_upper_arm", "left_upper_arm"}
    assert set(groups["right_thigh"].joints) == {
        "right_hip_x",
        "right_hip_z",
        "right_hip_y",
        "right_knee",
    }
    assert {c.name for c in scene.definition.rig_curves} == limbs
    every = sorted(d for g in groups.values() for d in g.dofs)
    assert every == list(range(scene.model.nv))  # every dof in exactly one group


def test_file_without_articulation(tmp_path: Path) -> None:
    path = tmp_path / "rock.xml"
    path.write_text(
        "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"
    )
    with pytest.raises(scenes.SceneLoadError, match=r"rock\.xml: no articulated body"):
        scenes.load_mjcf(path)


def test_broken_file(tmp_path: Path) -> None:
    path = tmp_path / "broken.xml"
    path.write_text("<mujoco><worldbody><body>")
    with pytest.raises(scenes.SceneLoadError, match=r"broken\.xml: MuJoCo cannot load it"):
        scenes.load_mjcf(path)


def test_missing_include(tmp_path: Path) -> None:
    path = tmp_path / "main.xml"
    path.write_text("<mujoco><include file='nowhere.xml'/></mujoco>")
    with pytest.raises(
        scenes.SceneLoadError, match=r"main\.xml: MuJoCo cannot load it.*nowhere\.xml"
    ):
        scenes.load_mjcf(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(scenes.SceneLoadError, match="no such MJCF file"):
        scenes.load_mjcf(tmp_path / "absent.xml")
