"""Curves of whole characters: pasted on bodies, stable names, attribute sets, rig curves."""

from __future__ import annotations

import os
import re

import mujoco
import numpy as np
import pytest

import scenes
from squidgets3d.curves import SquidgetCurve, abstraction_curves, rig_curves

EYE = np.array([2.6, -1.6, 1.5])
NAME = re.compile(r"^(silhouette|crease|boundary):[A-Za-z0-9_]+(\+[A-Za-z0-9_]+)*:\d+$")


@pytest.fixture(scope="module")
def axe() -> scenes.Scene:
    return scenes.load("axe_chopper")


@pytest.fixture(scope="module")
def axe_curves(axe: scenes.Scene) -> tuple[SquidgetCurve, ...]:
    axe.reset()
    return abstraction_curves(axe, EYE)


def _subtree(model: mujoco.MjModel, root: int) -> set[int]:
    out = {root}
    for b in range(model.nbody):
        a = b
        while a > 0:
            if a == root:
                out.add(b)
                break
            a = int(model.body_parentid[a])
    return out


def _world_by_mujoco(data: mujoco.MjData, curve: SquidgetCurve) -> np.ndarray:
    """Each point through MuJoCo's own body pose (xpos, xquat), one at a time."""
    out = np.empty((len(curve), 3))
    for i, (b, p) in enumerate(zip(curve.bodies, curve.local_points, strict=True)):
        rotated = np.empty(3)
        mujoco.mju_rotVecQuat(rotated, p, data.xquat[b])
        out[i] = data.xpos[b] + rotated
    return out


def test_names_are_readable_unique_and_stable(axe: scenes.Scene, axe_curves) -> None:
    names = [c.name for c in axe_curves]
    assert len(set(names)) == len(names)
    assert all(NAME.match(n) for n in names), [n for n in names if not NAME.match(n)]
    again = abstraction_curves(axe, EYE)
    assert [c.name for c in again] == names
    for a, b in zip(axe_curves, again, strict=True):
        assert np.array_equal(a.bodies, b.bodies)
        assert np.allclose(a.local_points, b.local_points)


def test_the_curves_a_person_would_draw_are_there(axe: scenes.Scene, axe_curves) -> None:
    names = [c.name for c in axe_curves]
    for part in ("head", "right_forearm", "left_thigh", "right_shank", "axe", "right_foot"):
        assert any(
            part in n.split(":")[1].split("+") for n in names if n.startswith("silhouette:")
        ), part
    assert any(n.startswith("crease:axe:") for n in names)  # the axe head's edges
    assert any("+" in n for n in names)  # outlines that run over several bodies


def test_moving_a_joint_moves_exactly_the_points_below_it(axe: scenes.Scene, axe_curves) -> None:
    axe.reset()
    model, data = axe.model, axe.data
    before = [c.world_points(data) for c in axe_curves]
    elbow = axe.joint("right_elbow")
    below = _subtree(model, int(model.jnt_bodyid[elbow.id]))
    qpos = axe.qpos
    qpos[elbow.qpos.start] += 0.4
    axe.set_qpos(qpos)
    moved_any = False
    for curve, old in zip(axe_curves, before, strict=True):
        new = curve.world_points(data)
        assert np.allclose(new, _world_by_mujoco(data, curve), atol=1e-12)
        moved = np.linalg.norm(new - old, axis=1) > 1e-9
        in_subtree = np.isin(curve.bodies, list(below))
        assert np.array_equal(moved, in_subtree), curve.name
        moved_any |= bool(moved.any())
    assert moved_any
    axe.reset()


def test_attribute_rule_stops_at_the_group_boundary(axe: scenes.Scene, axe_curves) -> None:
    forearm = axe.id("body", "right_forearm")
    arm = [c for c in axe_curves if forearm in c.bodies]
    assert arm
    right_arm = set(axe.dofs(["right_arm"]).tolist())
    for c in arm:
        assert {"right_elbow", "right_shoulder_flex"} <= set(c.joint_names)
        assert set(c.dofs.tolist()) <= right_arm  # not the spine, not the hips
    head = [c for c in axe_curves if c.name.startswith("silhouette:head:")]
    assert head and all(
        set(c.joint_names) == {"neck_flex", "neck_bend", "neck_twist"} for c in head
    )
    axe_only = [c for c in axe_curves if c.name.split(":")[1] == "axe"]
    assert axe_only and all(c.joint_names == ("axe_root",) for c in axe_only)


def test_attribute_rule_is_overridable_per_body(axe: scenes.Scene) -> None:
    axe.reset()
    curves = abstraction_curves(axe, EYE, attributes={"axe": ["axe", "right_arm", "left_arm"]})
    on_axe = [c for c in curves if c.name.split(":")[1] == "axe"]
    expected = set(axe.dofs(["axe", "right_arm", "left_arm"]).tolist())
    assert on_axe and all(set(c.dofs.tolist()) == expected for c in on_axe)
    from squidgets3d.errors import InputError

    with pytest.raises(InputError, match="unknown body 'axe_head'"):
        abstraction_curves(axe, EYE, attributes={"axe_head": ["axe"]})
    with pytest.raises(InputError, match="unknown group or joint 'arm'"):
        abstraction_curves(axe, EYE, attributes={"axe": ["arm"]})


def test_rig_curves_of_the_axe_scene(axe: scenes.Scene) -> None:
    axe.reset()
    curves = {c.name: c for c in rig_curves(axe)}
    expected = {spec.name: spec for spec in axe.definition.rig_curves}
    assert set(curves) == {f"rig:{n}" for n in expected}
    assert "rig:line_of_action" in curves
    for name, spec in expected.items():
        curve = curves[f"rig:{name}"]
        assert curve.kind == "rig"
        assert np.array_equal(curve.dofs, axe.dofs(spec.attributes))
        for joint in curve.joint_names:
            axe.joint(joint)
    arm = curves["rig:right_arm"].world_points(axe.data)
    sites = ["right_shoulder", "right_elbow", "right_wrist", "right_grip"]
    assert np.allclose(arm, [axe.data.site_xpos[axe.id("site", s)] for s in sites])
    assert set(curves["rig:axe_handle"].joint_names) >= {"axe_root", "right_elbow", "lumbar_flex"}


def test_the_external_humanoid_yields_curves_for_every_limb() -> None:
    gymnasium = pytest.importorskip("gymnasium")
    path = os.path.join(os.path.dirname(gymnasium.__file__), "envs/mujoco/assets/humanoid.xml")
    scene = scenes.load_mjcf(path)
    curves = abstraction_curves(scene, [3.0, -0.5, 1.4])
    on = {int(b) for c in curves for b in np.unique(c.bodies)}
    limbs = [
        "right_upper_arm",
        "right_lower_arm",
        "left_upper_arm",
        "left_lower_arm",
        "right_thigh",
        "right_shin",
        "right_foot",
        "left_thigh",
        "left_shin",
        "left_foot",
    ]
    missing = [b for b in limbs if scene.id("body", b) not in on]
    assert not missing
    assert rig_curves(scene)  # the derived definition's limb curves
    for c in curves:
        assert c.dofs.size > 0


def test_curve_set_matches_each_curve(axe: scenes.Scene, axe_curves) -> None:
    from squidgets3d.curves import CurveSet
    from squidgets3d.errors import InputError

    axe.reset("raise")
    every = CurveSet([*axe_curves, *rig_curves(axe)])
    each = every.world_points_each(axe.data)
    assert len(each) == len(every)
    for curve, points in zip(every, each, strict=True):
        assert np.array_equal(points, curve.world_points(axe.data))
    assert every.index("rig:line_of_action") == len(axe_curves)
    with pytest.raises(InputError, match="unknown curve 'rig:tail'"):
        every.index("rig:tail")
    with pytest.raises(InputError, match="repeated"):
        CurveSet([axe_curves[0], axe_curves[0]])
    axe.reset()
