"""Every constraint's Jacobian agrees with central finite differences on the manifold."""

from __future__ import annotations

import numpy as np
import pytest

import constraints as C
import scenes
from scenes import ConstraintSpec

EPS = 1e-6


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def _all_constraints(scene: scenes.Scene) -> C.BoundConstraints:
    cs = C.ConstraintSet.from_scene(scene)
    cs.add("spine_lock", "joint_lock", joints=["lumbar_twist", "root", "axe_root"])
    cs.add("pelvis_level", "rotation_lock", body="pelvis", axes=["x", "y"])
    cs.add("head_on_line", "translation_lock", body="head", point=[0.01, 0, 0.1], axis=[0, 1, 1])
    cs.add("chest_in_plane", "translation_lock", body="thorax", normal="z")
    cs.add("hand_fixed", "translation_lock", body="right_hand")
    cs.add("hands_clear", "non_penetration", geoms=["right_hand", "left_hand"], obstacles=["log"])
    return cs.build(scene, scene.keyframe_qpos("strike"))


def _moved_pose(bound: C.BoundConstraints, scale: float, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    ws = bound.workspace
    dq = rng.normal(scale=scale, size=ws.nv)
    return ws.integrate(bound.reference, dq)


def _values(c: C.PlausibilityConstraint, ws: C.Workspace) -> np.ndarray:
    if isinstance(c, C.EqualityConstraint):
        return c.compute_error(ws)
    assert isinstance(c, C.InequalityConstraint)
    return c.compute_margin(ws)


def _jacobian(c: C.PlausibilityConstraint, ws: C.Workspace) -> np.ndarray:
    if isinstance(c, C.EqualityConstraint):
        return c.compute_jacobian(ws)
    assert isinstance(c, C.InequalityConstraint)
    return c.compute_margin_jacobian(ws)


NAMES = [
    "joint_limits",
    "grips",
    "planted_feet",
    "axe_clear",
    "balance",
    "spine_lock",
    "pelvis_level",
    "head_on_line",
    "chest_in_plane",
    "hand_fixed",
]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("scale", [0.0, 0.05])
def test_jacobian_matches_finite_differences(scene: scenes.Scene, name: str, scale: float) -> None:
    bound = _all_constraints(scene)
    ws = bound.workspace
    c = bound[name]
    q = _moved_pose(bound, scale)
    ws.update(q)
    base = _values(c, ws)
    jac = _jacobian(c, ws)
    assert jac.shape == (base.shape[0], ws.nv)
    if name == "axe_clear":
        assert base.size > 0, "the axe head should be in contact range of the log at strike"
    numeric = np.zeros_like(jac)
    for i in range(ws.nv):
        step = np.zeros(ws.nv)
        step[i] = EPS
        ws.update(ws.integrate(q, step))
        plus = _values(c, ws)
        ws.update(ws.integrate(q, -step))
        minus = _values(c, ws)
        if plus.shape != base.shape or minus.shape != base.shape:
            pytest.skip("contact set changed under the perturbation")
        numeric[:, i] = (plus - minus) / (2 * EPS)
    ws.update(q)
    np.testing.assert_allclose(jac, numeric, atol=2e-6, rtol=1e-5)


def test_qp_inequalities_are_the_negated_margin_jacobian(scene: scenes.Scene) -> None:
    bound = _all_constraints(scene)
    ws = bound.workspace
    ws.update(bound.reference)
    for c in bound.inequalities:
        rows = c.compute_qp_inequalities(ws)
        np.testing.assert_array_equal(rows.G, -c.compute_margin_jacobian(ws))
        np.testing.assert_array_equal(rows.h, c.compute_margin(ws))


def test_reference_pose_satisfies_everything(scene: scenes.Scene) -> None:
    bound = _all_constraints(scene)
    bound.update(bound.reference)
    violations = bound.violations()
    assert violations["planted_feet"] == 0.0
    assert violations["spine_lock"] == 0.0
    assert violations["grips"] < 1e-4
    assert violations["joint_limits"] == 0.0
    assert violations["balance"] == 0.0


def test_spec_round_trip_through_constraint_spec(scene: scenes.Scene) -> None:
    spec = ConstraintSpec("lock", "joint_lock", {"joints": ["right_elbow"]})
    bound = C.build_constraints(scene, [spec])
    assert bound.names == ("lock",)
