"""Loading MJCF nobody here wrote, and the clear errors for files that cannot be used."""

from __future__ import annotations

import os
from pathlib import Path

import gymnasium
import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import scenes
from squidgets3d.curves import rig_curves
from squidgets3d.engine import Session
from squidgets3d.events import ControllerSample, HeadSample, Pose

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
    assert {c.name for c in scene.definition.rig_curves} == limbs | {"spine"}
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


def _curve_ends(scene: scenes.Scene, name: str) -> np.ndarray:
    curve = next(c for c in rig_curves(scene) if c.name == f"rig:{name}")
    points = curve.world_points(scene.data)
    assert np.max(np.linalg.norm(np.diff(points, axis=0), axis=1)) <= 0.03 + 1e-9
    return points[[0, -1]]


def _geom_centre(scene: scenes.Scene, name: str) -> np.ndarray:
    return scene.data.geom_xpos[scene.id("geom", name)]


def test_humanoid_rig_curves_cover_whole_limbs() -> None:
    scene = scenes.load_mjcf(HUMANOID)
    d = scene.data
    start, end = _curve_ends(scene, "right_upper_arm")  # shoulder to hand
    assert np.linalg.norm(start - d.xpos[scene.id("body", "right_upper_arm")]) < 1e-6
    assert np.linalg.norm(end - _geom_centre(scene, "right_hand")) < 1e-6
    start, end = _curve_ends(scene, "left_thigh")  # hip to foot
    assert np.linalg.norm(start - d.xpos[scene.id("body", "left_thigh")]) < 1e-6
    assert np.linalg.norm(end - _geom_centre(scene, "left_foot")) < 1e-6
    start, end = _curve_ends(scene, "spine")  # pelvis (its joint) to the head
    assert np.linalg.norm(start - d.xanchor[scene.joint("abdomen_x").id]) < 1e-6
    assert np.linalg.norm(end - _geom_centre(scene, "head")) < 1e-6
    spine = next(c for c in scene.definition.rig_curves if c.name == "spine")
    assert spine.attributes == ("root", "right_thigh", "left_thigh", "spine")


def test_humanoid_default_constraints_and_rest_pose() -> None:
    scene = scenes.load_mjcf(HUMANOID)
    specs = {c.name: c for c in scene.definition.default_constraints}
    assert list(specs) == ["joint_limits", "planted_feet"]  # no equalities; round feet
    assert dict(specs["planted_feet"].params) == {
        "bodies": ["right_foot", "left_foot"],
        "surface": "floor",
    }
    # qpos0 of the file has both knees 2 degrees outside their range and the feet 10.7 cm
    # above the floor: the scene starts clipped and standing.
    for j in scene.joints:
        if j.range is not None:
            assert j.range[0] <= scene.qpos[j.qpos.start] <= j.range[1], j.name
    fromto = np.zeros(6)
    floor = scene.id("geom", "floor")
    for foot in ("right_foot", "left_foot"):
        gap = mujoco.mj_geomDistance(
            scene.model, scene.data, scene.id("geom", foot), floor, 1.0, fromto
        )
        assert abs(gap) < 1e-6
    assert "lowered by 0.1071 m onto 'floor'" in scene.definition.description
    text = scenes.describe_definition(scene.definition)
    assert "planted_feet (planted_contact): bodies: right_foot, left_foot; surface: floor" in text


def _one_stroke_elbow(scene: scenes.Scene, degrees: float) -> tuple[Session, float]:
    """A one-stroke edit over the right arm's curve drawn with the forearm turned by
    `degrees` about the elbow; returns the session and the worst joint-range excess [rad]."""
    session = Session(scene, abstraction=False)
    session.feed(HeadSample(time=0.0, pose=Pose([3.0, -0.5, 1.4])))
    curve = next(c for c in session.curves if c.name == "rig:right_upper_arm")
    p = curve.world_points(session.data)
    elbow = scene.data.xpos[scene.id("body", "right_lower_arm")]
    k = int(np.argmin(np.linalg.norm(p - elbow, axis=1)))
    axis = np.cross(p[k] - p[0], p[-1] - p[k])
    turn = Rotation.from_rotvec(np.radians(degrees) * axis / np.linalg.norm(axis))
    stroke = p.copy()
    stroke[k:] = p[k] + turn.apply(p[k:] - p[k])
    events = [
        ControllerSample(time=1 + 0.01 * i, hand="right", pose=Pose(x), trigger=1.0)
        for i, x in enumerate(stroke)
    ]
    events.append(ControllerSample(time=2.0, hand="right", pose=Pose(stroke[-1]), trigger=0.0))
    records = session.feed_all(events)
    assert [(r.kind, r.curve) for r in records] == [("one_stroke", "rig:right_upper_arm")]
    q = session.qpos
    excess = max(
        max(j.range[0] - q[j.qpos.start], q[j.qpos.start] - j.range[1])
        for j in scene.joints
        if j.range is not None
    )
    return session, float(excess)


def test_humanoid_one_stroke_edit_holds_joint_ranges() -> None:
    # Without constraints the edit bends the elbow 0.17 rad past its range ...
    _, free = _one_stroke_elbow(scenes.load_mjcf(HUMANOID, constraints=()), 60.0)
    assert free > 0.1
    # ... with the derived defaults it stops at the range, feet planted.
    scene = scenes.load_mjcf(HUMANOID)
    start = scene.qpos
    session, held = _one_stroke_elbow(scene, 60.0)
    assert held <= 0.01
    elbow = scene.joint("right_elbow")
    assert elbow.range is not None
    moved = session.qpos[elbow.qpos.start] - start[elbow.qpos.start]
    assert abs(moved) > 0.5  # the edit did bend the elbow ...
    assert min(abs(session.qpos[elbow.qpos.start] - r) for r in elbow.range) < 1e-9  # to its limit


def test_load_mjcf_takes_a_model_or_a_spec_and_leaves_it_alone() -> None:
    spec = mujoco.MjSpec.from_file(str(HUMANOID))
    model = spec.compile()
    qpos0 = model.qpos0.copy()
    from_model = scenes.load_mjcf(model, "humanoid")
    from_spec = scenes.load_mjcf(spec)
    from_path = scenes.load_mjcf(HUMANOID)
    assert np.array_equal(model.qpos0, qpos0)  # the caller's model is not touched
    assert from_spec.name == "humanoid" and from_model.source is None
    for scene in (from_model, from_spec):
        assert np.allclose(scene.qpos, from_path.qpos, atol=1e-12)
        assert scene.definition.default_constraints == from_path.definition.default_constraints
    with pytest.raises(scenes.SceneLoadError, match=r"expected a file path, mujoco\.MjModel"):
        scenes.load_mjcf(42)  # type: ignore[arg-type]


def test_equalities_become_grips_and_box_feet_give_balance() -> None:
    xml = """
    <mujoco>
      <worldbody>
        <geom name="ground" type="plane" size="5 5 0.1"/>
        <body name="hips" pos="0 0 1">
          <freejoint/>
          <geom type="box" size="0.1 0.15 0.05"/>
          <body name="leg_l" pos="0 0.1 0">
            <joint name="hip_l" axis="0 1 0" range="-1 1"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.8" size="0.04"/>
            <body name="foot_l" pos="0 0 -0.9"><geom type="box" size="0.1 0.05 0.02"/></body>
          </body>
          <body name="leg_r" pos="0 -0.1 0">
            <joint name="hip_r" axis="0 1 0" range="-1 1"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.8" size="0.04"/>
            <body name="foot_r" pos="0 0 -0.9"><geom type="box" size="0.1 0.05 0.02"/></body>
          </body>
        </body>
        <body name="stick" pos="0.05 0 1"><freejoint/><geom type="capsule" size="0.02 0.2"/></body>
      </worldbody>
      <equality><connect name="hold" body1="hips" body2="stick" anchor="0.05 0 0"/></equality>
    </mujoco>
    """
    scene = scenes.load_mjcf(mujoco.MjSpec.from_string(xml))
    specs = {c.name: c for c in scene.definition.default_constraints}
    assert list(specs) == ["joint_limits", "grips", "planted_feet", "balance"]
    assert dict(specs["grips"].params) == {"equalities": ["hold"]}
    assert dict(specs["planted_feet"].params) == {
        "bodies": ["foot_l", "foot_r"],
        "surface": "ground",
    }
    assert dict(specs["balance"].params) == {"support": "planted_feet", "margin": 0.02}
    # lowered 0.08 m so the foot boxes (bottom 0.92 m below the hips) touch the ground
    assert abs(scene.qpos[2] - 0.92) < 1e-9
    from constraints import ConstraintSet

    bound = ConstraintSet.from_scene(scene).build(scene)
    assert bound.feasible()


def test_cli_scenes_lists_the_derived_definition(capsys: pytest.CaptureFixture[str]) -> None:
    from squidgets3d.cli import main

    assert main(["scenes", "--mjcf", str(HUMANOID)]) == 0
    out = capsys.readouterr().out
    assert "right_upper_arm: right_upper_arm -> right_lower_arm, 23 points" in out
    assert "spine: pelvis -> torso, 20 points; moves root, right_thigh, left_thigh, spine" in out
    assert "  joint_limits (joint_limits)\n" in out
    assert "planted_feet (planted_contact): bodies: right_foot, left_foot; surface: floor" in out
