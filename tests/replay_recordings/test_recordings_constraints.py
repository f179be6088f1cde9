"""Recordings under constraints: an axis lock, a lean that would tip, a rig-curve edit."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from bundled_replay import (
    RECORDINGS,
    check_plausible,
    check_selection,
    hinge_qpos,
    replay,
    run,
)

from squidgets3d.events import ActionEvent


def _head_tilt(rep, qpos: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """(2,) [rad] the x and y parts of the head's rotation vector from the start pose."""
    model = rep.scene.model
    data = mujoco.MjData(model)
    mats = []
    for q in (rep.edits[0].qpos_before, qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mats.append(data.body("head").xmat.reshape(3, 3).copy())
    rel = mats[1] @ mats[0].T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rel.ravel())
    vel = np.zeros(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel[:2]


def test_axis_lock_keeps_the_head_level_exactly() -> None:
    rep = replay("axis_lock")
    check_selection(rep)
    rep.require_constrained_solve()
    toggle, record = rep.edits
    assert (toggle.kind, toggle.subject) == ("constraint", "keep_head_level")
    violations = dict(record.solve.violations)  # type: ignore[union-attr]
    assert violations["keep_head_level"] < 1e-9
    assert np.max(np.abs(_head_tilt(rep, record.qpos_after))) < 1e-6
    check_plausible(rep)
    spine = hinge_qpos(rep.scene, ["spine"])
    assert np.max(np.abs(record.qpos_after[spine] - record.qpos_before[spine])) > 0.01


def test_without_the_lock_the_same_stroke_tilts_the_head() -> None:
    free = run(RECORDINGS / "axis_lock.jsonl", drop_toggles=True)
    free.require_constrained_solve()
    assert np.max(np.abs(_head_tilt(free, free.edits[0].qpos_after))) > 0.01


def test_balance_tip_stays_balanced() -> None:
    rep = replay("balance_tip")
    check_selection(rep)
    rep.require_constrained_solve()
    record = rep.edits[-1]
    assert record.plausibility is not None
    # held at the declared 0.02 m margin: the balance constraint is what stopped the lean
    assert record.plausibility.balance_margin == pytest.approx(0.02, abs=1e-4)
    assert dict(record.solve.violations)["balance"] <= 1e-6  # type: ignore[union-attr]
    assert not record.solve.converged  # type: ignore[union-attr]  # stopped short of the lean
    check_plausible(rep)


def test_balance_tip_without_balance_tips_over() -> None:
    off = run(
        RECORDINGS / "balance_tip.jsonl",
        extra_events=(ActionEvent(0.0, "toggle_constraint", "balance"),),
    )
    on = replay("balance_tip")
    off.require_constrained_solve()
    a, b = on.edits[-1].plausibility, off.edits[-1].plausibility
    assert a is not None and b is not None
    assert b.balance_margin < -0.05 and not b.plausible  # the same stroke tips it over
    assert a.balance_margin > b.balance_margin + 0.05 and a.plausible


def test_gaze_rig_curve_turns_the_head() -> None:
    rep = replay("rig_curve_gaze")
    check_selection(rep)
    rep.require_constrained_solve()
    (record,) = rep.edits
    tip = np.array(rep.expect["gaze_tip"])
    curve = next(c for c in rep.session.curves if c.name == "rig:gaze")
    before = curve.world_points(_data(rep, record.qpos_before))[-1]
    after = curve.world_points(rep.scene.data)[-1]
    assert np.linalg.norm(after - tip) < 0.5 * np.linalg.norm(before - tip)
    check_plausible(rep)
    # only the neck turns; the axe (a free body held by the grips) may settle by microns
    changed = np.abs(record.qpos_after - record.qpos_before) > 1e-5
    assert set(np.nonzero(changed)[0].tolist()) <= set(hinge_qpos(rep.scene, ["head"]).tolist())


def _data(rep, qpos: np.ndarray) -> mujoco.MjData:  # type: ignore[no-untyped-def]
    data = mujoco.MjData(rep.scene.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(rep.scene.model, data)
    return data
