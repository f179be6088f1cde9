"""Pulling the line of action far sideways keeps the balance; the plausibility report."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _solve_curves import line_of_action

import scenes
from squidgets3d.solve import plausibility, solve_curve_fit


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def _hips_and_legs(scene: scenes.Scene) -> list[int]:
    return scene.dofs(["root", "right_leg", "left_leg"]).tolist()


def test_line_of_action_pulled_sideways_keeps_balance(scene: scenes.Scene) -> None:
    scene.reset("stance")
    curve = line_of_action(scene)
    targets = curve.world_points(scene.data) + np.array([0.0, 0.8, 0.0])  # far to the left
    extra = _hips_and_legs(scene)  # the pelvis may sway over planted feet
    free = solve_curve_fit(
        scene,
        curve,
        targets,
        extra_dofs=extra,
        constraints=["joint_limits", "grips", "planted_feet"],
    )
    balanced = solve_curve_fit(scene, curve, targets, extra_dofs=extra)
    before = plausibility(scene, free.q, hold_seconds=0.0)
    after = plausibility(scene, balanced.q, reference=scene.qpos, hold_seconds=1.5)
    assert before.balance_margin < 0.0  # without the balance constraint it tips over
    assert balanced.violations["balance"] <= 1e-4
    assert after.balance_margin >= 0.02 - 1e-4  # projected back inside, with the margin
    assert after.root_force < 0.05 * after.weight
    assert max(after.foot_slip.values()) < 1e-3
    assert max(after.grip_drift.values()) < 1e-3
    assert after.hold is not None
    # the balanced pose still leaned as far as it could towards the stroke
    start = curve.world_points(scene.data)
    assert balanced.fit_error.max < np.max(np.linalg.norm(targets - start, axis=1))


@pytest.mark.parametrize("side", [0.8, -0.8, 0.4])
def test_balanced_lean_survives_the_simulated_hold(scene: scenes.Scene, side: float) -> None:
    scene.reset("stance")
    curve = line_of_action(scene)
    targets = curve.world_points(scene.data) + np.array([0.0, side, 0.0])
    balanced = solve_curve_fit(scene, curve, targets, extra_dofs=_hips_and_legs(scene))
    report = plausibility(scene, balanced.q, reference=scene.qpos, hold_seconds=1.5)
    assert report.hold is not None and report.hold.feedforward
    assert not report.hold.fell
    assert report.hold.pelvis_drop < 0.05  # settles by millimetres to 2 cm; a fall is > 0.15
    assert report.hold.peak_torque < 300.0  # within human hip/knee/ankle torques [N m]


@pytest.mark.parametrize("side", [0.8, -0.4])
def test_unbalanced_lean_falls_in_the_simulated_hold(scene: scenes.Scene, side: float) -> None:
    scene.reset("stance")
    curve = line_of_action(scene)
    targets = curve.world_points(scene.data) + np.array([0.0, side, 0.0])
    unbalanced = solve_curve_fit(
        scene,
        curve,
        targets,
        extra_dofs=_hips_and_legs(scene),
        constraints=["joint_limits", "grips", "planted_feet"],
    )
    report = plausibility(scene, unbalanced.q, reference=scene.qpos, hold_seconds=1.5)
    assert report.balance_margin < 0.0
    assert report.root_force > 0.0  # the feet cannot carry it: the root needs help
    assert report.hold is not None and report.hold.fell
    assert not report.plausible


def test_hold_without_feedforward_sags(scene: scenes.Scene) -> None:
    """Position servos alone must deflect by tau / kp to make the static torques."""
    scene.reset("stance")
    with_ff = plausibility(scene, hold_seconds=0.5)
    without = plausibility(scene, hold_seconds=0.5, feedforward=False)
    assert with_ff.hold is not None and without.hold is not None
    assert not without.hold.feedforward
    assert with_ff.hold.pelvis_drop < without.hold.pelvis_drop


def test_report_of_a_floating_pose(scene: scenes.Scene) -> None:
    scene.reset("stance")
    q = scene.qpos
    q[2] += 0.3  # the whole character 30 cm up in the air, the axe left behind
    report = plausibility(scene, q, hold_seconds=0.5)
    assert report.root_force > 0.3 * report.weight
    assert max(report.grip_drift.values()) > 0.1
    assert report.hold is not None and report.hold.fell
    assert not report.plausible


def test_report_renders_as_table_and_json(scene: scenes.Scene) -> None:
    scene.reset("stance")
    report = plausibility(scene, hold_seconds=0.2)
    text = report.table()
    assert "balance margin" in text and "root force" in text and "hold: fell" in text
    data = json.loads(report.to_json())
    assert data["plausible"] is True
    assert set(data["grip_drift"]) == {"grip_left", "grip_right"}
    assert data["hold"]["fell"] is False
    assert str(report) == text
