"""The flagship scene: a plausible adult, a two-handed axe held by constraints, keyframes."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import scenes


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def _foot_corners(scene: scenes.Scene, foot: str) -> np.ndarray:
    m, d = scene.model, scene.data
    g = m.geom(foot).id
    half = m.geom_size[g]
    corners = np.array([[sx * half[0], sy * half[1], -half[2]] for sx in (-1, 1) for sy in (-1, 1)])
    return d.geom_xpos[g] + corners @ d.geom_xmat[g].reshape(3, 3).T


def test_anthropometry(scene: scenes.Scene) -> None:
    assert 68.0 <= scene.character_mass() <= 72.0
    scene.reset()
    qpos = scene.model.qpos0.copy()
    scene.set_qpos(qpos)  # neutral standing pose
    assert 1.72 <= scene.data.site("head_top").xpos[2] <= 1.78
    for body in ("thorax", "right_thigh", "right_hand"):
        assert np.all(scene.model.body_inertia[scene.id("body", body)] > 0)


def test_articulation(scene: scenes.Scene) -> None:
    names = set(scene.joint_names)
    required = {"root", "lumbar_flex", "thoracic_flex", "neck_twist", "right_elbow",
                "right_forearm_twist", "left_wrist_flex", "left_wrist_dev", "right_hip_rot",
                "left_knee", "right_ankle_inv"}  # fmt: skip
    assert required <= names
    for side in ("left", "right"):
        assert {f"{side}_shoulder_flex", f"{side}_shoulder_abd", f"{side}_shoulder_rot"} <= names
    assert scene.joint("axe_root").type == "free"


def test_axe_is_held_by_constraints_not_by_parentage(scene: scenes.Scene) -> None:
    m = scene.model
    axe = scene.id("body", "axe")
    assert m.body_parentid[axe] == 0  # a free body of its own
    handle = m.geom("axe_handle")
    length = 2 * (handle.size[1])
    assert 0.70 <= length + 2 * handle.size[0] <= 0.80
    kinds = {m.eq(i).name: int(m.eq_type[i]) for i in range(m.neq)}
    assert kinds == {
        "grip_left": int(mujoco.mjtEq.mjEQ_WELD),
        "grip_right": int(mujoco.mjtEq.mjEQ_CONNECT),
    }


@pytest.mark.parametrize("key", ["stance", "raise", "strike"])
def test_keyframe_feet_rest_on_the_ground(scene: scenes.Scene, key: str) -> None:
    scene.reset(key)
    for foot in ("left_foot", "right_foot"):
        z = _foot_corners(scene, foot)[:, 2]
        assert np.all(z >= 0.0), (key, foot, z)
        assert np.all(z <= 1e-3), (key, foot, z)


def test_strike_puts_the_blade_on_the_log(scene: scenes.Scene) -> None:
    scene.reset("strike")
    edge = scene.data.site("axe_blade_edge").xpos
    top = scene.data.site("log_top_centre").xpos
    assert abs(edge[2] - top[2]) < 2e-3
    assert np.linalg.norm(edge[:2] - top[:2]) < 0.05


def test_raise_holds_the_axe_overhead(scene: scenes.Scene) -> None:
    scene.reset("raise")
    head_top = scene.data.site("head_top").xpos[2]
    assert scene.data.site("axe_head_centre").xpos[2] > head_top + 0.3
    assert scene.data.site("left_grip").xpos[2] > head_top


def test_collision_filtering(scene: scenes.Scene) -> None:
    """Character and axe never collide with each other; they collide with the environment."""
    m = scene.model

    def collide(a: int, b: int) -> bool:
        return bool(
            (m.geom_contype[a] & m.geom_conaffinity[b])
            or (m.geom_contype[b] & m.geom_conaffinity[a])
        )

    moving = [
        g
        for g in range(m.ngeom)
        if m.body_weldid[m.geom_bodyid[g]] != 0 and m.geom_contype[g] | m.geom_conaffinity[g]
    ]
    env = [m.geom(n).id for n in ("ground", "stump", "log")]
    for a in moving:
        assert all(collide(a, e) for e in env), m.geom(a).name
        assert not any(collide(a, b) for b in moving)


def test_squidget_definition(scene: scenes.Scene) -> None:
    definition = scene.definition
    assert set(definition.attribute_groups) >= {"root", "spine", "head", "right_arm", "left_arm",
                                                "right_leg", "left_leg", "axe"}  # fmt: skip
    rig = {c.name for c in definition.rig_curves}
    assert {
        "line_of_action",
        "right_arm",
        "left_arm",
        "right_leg",
        "left_leg",
        "axe_handle",
        "gaze",
    } <= rig
    assert {c.name for c in definition.default_constraints} >= {"grips", "planted_feet"}
    assert definition.canvases


def test_bad_values_are_clear(scene: scenes.Scene) -> None:
    with pytest.raises(
        scenes.SceneValueError, match="unknown keyframe 'swing'; known: stance, raise, strike"
    ):
        scene.reset("swing")
    with pytest.raises(scenes.SceneValueError, match=r"expected shape \(49,\)"):
        scene.set_qpos(np.zeros(3))
    q = scene.qpos
    q[10] = np.nan
    with pytest.raises(scenes.SceneValueError, match="non-finite"):
        scene.set_qpos(q)
    with pytest.raises(scenes.SceneValueError, match="unknown joint 'elbow'"):
        scene.joint("elbow")
    with pytest.raises(scenes.UnknownSceneError, match="unknown scene 'axe'; known: axe_chopper"):
        scenes.load("axe")
