"""Invariants over every registered scene (dm_control's suite test, for our registry)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import scenes

GRIP_TOL = 1e-3  # [m]
FOOT_TOL = 1e-3  # [m]


@pytest.fixture(scope="module", params=scenes.available())
def scene(request: pytest.FixtureRequest) -> scenes.Scene:
    return scenes.load(request.param)


def _names(model: mujoco.MjModel, obj: mujoco.mjtObj, count: int) -> list[str | None]:
    return [mujoco.mj_id2name(model, obj, i) for i in range(count)]


def test_everything_is_named(scene: scenes.Scene) -> None:
    m = scene.model
    for obj, count in (
        (mujoco.mjtObj.mjOBJ_BODY, m.nbody),
        (mujoco.mjtObj.mjOBJ_JOINT, m.njnt),
        (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom),
        (mujoco.mjtObj.mjOBJ_SITE, m.nsite),
        (mujoco.mjtObj.mjOBJ_EQUALITY, m.neq),
        (mujoco.mjtObj.mjOBJ_KEY, m.nkey),
    ):
        names = _names(m, obj, count)[1 if obj == mujoco.mjtObj.mjOBJ_BODY else 0 :]
        assert all(names), f"unnamed {obj.name} in {scene.name}: {names}"
        assert len(set(names)) == len(names)


def test_every_hinge_is_limited(scene: scenes.Scene) -> None:
    for joint in scene.joints:
        if joint.type in ("hinge", "slide"):
            assert joint.range is not None, joint.name
            lo, hi = joint.range
            assert lo < hi


def test_keyframes_inside_limits(scene: scenes.Scene) -> None:
    assert scene.keyframe_names
    for key in scene.keyframe_names:
        q = scene.keyframe_qpos(key)
        for joint in scene.joints:
            if joint.range is not None:
                value = q[joint.qpos.start]
                assert joint.range[0] <= value <= joint.range[1], (key, joint.name, value)


def test_keyframes_hold_equalities(scene: scenes.Scene) -> None:
    m = scene.model
    for key in scene.keyframe_names:
        scene.reset(key)
        d = scene.data
        for eq in range(m.neq):
            if m.eq_objtype[eq] != mujoco.mjtObj.mjOBJ_SITE:
                continue
            a, b = m.eq_obj1id[eq], m.eq_obj2id[eq]
            gap = np.linalg.norm(d.site_xpos[a] - d.site_xpos[b])
            assert gap < GRIP_TOL, (key, m.eq(eq).name, gap)
            if m.eq_type[eq] == mujoco.mjtEq.mjEQ_WELD:
                rel = d.site_xmat[a].reshape(3, 3).T @ d.site_xmat[b].reshape(3, 3)
                assert np.degrees(np.arccos(np.clip((np.trace(rel) - 1) / 2, -1, 1))) < 0.1


def test_simulation_step_is_deterministic_and_finite(scene: scenes.Scene) -> None:
    m = scene.model
    runs = []
    for _ in range(2):
        scene.reset()
        d = scene.data
        if m.nkey:
            d.ctrl[:] = m.key_ctrl[scene.keyframe_names.index(scene.keyframe_names[0])]
        for _ in range(200):
            mujoco.mj_step(m, d)
        runs.append(d.qpos.copy())
    assert np.all(np.isfinite(runs[0]))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_definition_names_resolve(scene: scenes.Scene) -> None:
    definition = scene.definition
    assert definition.attribute_groups
    for spec in definition.rig_curves:
        assert scene.dofs(spec.attributes).size > 0
        for point in spec.points:
            scene.id("body", point.body)
    for canvas in definition.canvases:
        assert np.isclose(np.linalg.norm(canvas.normal), 1.0)
        assert scene.dofs(canvas.attributes).size > 0


def test_groups_do_not_overlap(scene: scenes.Scene) -> None:
    seen: dict[int, str] = {}
    for name, group in scene.definition.attribute_groups.items():
        for dof in group.dofs:
            assert dof not in seen, f"dof {dof} in {seen.get(dof)} and {name}"
            seen[dof] = name
