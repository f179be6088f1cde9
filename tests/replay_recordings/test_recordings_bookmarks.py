"""The bundled bookmark take (`bookmark_chop`): pose, bookmark, chain, scrub, restore, undo.

The story (scripts/make_recordings.py, `bookmark_chop`): from stance a tick on the "poses"
canvas bookmarks it; the axe is grabbed and carried overhead to where the raise keyframe
holds it and bookmarked; carried down onto the log as in the strike keyframe and
bookmarked; a stroke across the three ticks chains them; a squeeze drag along the chain
scrubs it; a tick across the path halfway between the first two bookmarks sets the blend
there; retracing the middle tick restores the raise pose; undo, redo.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from bundled_replay import check_plausible, check_selection, replay

from squidgets3d.bookmarks import blend
from squidgets3d.engine import Session

NAME = "bookmark_chop"


def _axe(rep, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    data = mujoco.MjData(rep.scene.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(rep.scene.model, data)
    return data.body("axe").xpos.copy(), data.body("axe").xmat.reshape(3, 3).copy()


def _records(rep, kind: str) -> list:  # type: ignore[no-untyped-def]
    return [r for r in rep.records if r.kind == kind]


def test_kinds_and_curves_in_order() -> None:
    rep = replay(NAME)
    check_selection(rep)
    board = rep.session.board
    assert [b.name for b in board.bookmarks] == ["bookmark_1", "bookmark_2", "bookmark_3"]
    (chain,) = board.chains
    assert chain.bookmarks == ("bookmark_1", "bookmark_2", "bookmark_3")


def test_bookmarks_hold_the_poses_they_were_drawn_at() -> None:
    rep = replay(NAME)
    drags = _records(rep, "drag")
    marks = {b.name: b for b in rep.session.board.bookmarks}
    start = rep.scene.keyframe_qpos("stance")
    np.testing.assert_array_equal(marks["bookmark_1"].qpos, start)  # drawn before any edit
    np.testing.assert_array_equal(marks["bookmark_2"].qpos, drags[0].qpos_after)
    np.testing.assert_array_equal(marks["bookmark_3"].qpos, drags[1].qpos_after)
    # the carries put the axe where the raise and strike keyframes hold it: within 2 mm and
    # its handle's direction within 1 degree (the handle's points lie on one line, so the
    # drag does not say how the axe turns about it)
    for mark, key in (("bookmark_2", "raise"), ("bookmark_3", "strike")):
        (p, r), (pk, rk) = _axe(rep, marks[mark].qpos), _axe(rep, rep.scene.keyframe_qpos(key))
        assert np.linalg.norm(p - pk) < 2e-3
        axis = (
            rep.scene.model.site("axe_head_centre").pos - rep.scene.model.site("axe_knob_end").pos
        )
        axis /= np.linalg.norm(axis)
        angle = np.degrees(np.arccos(np.clip((r @ axis) @ (rk @ axis), -1.0, 1.0)))
        assert angle < 1.0


def test_retraced_bookmark_restores_its_pose_exactly() -> None:
    rep = replay(NAME)
    (restore,) = _records(rep, "restore")
    mark = rep.session.board.bookmark("bookmark_2")
    # the bookmarked pose satisfies every constraint, so the restore is the pose, bit for bit
    np.testing.assert_array_equal(restore.qpos_after, mark.qpos)
    assert restore.solve is not None and restore.solve.converged
    assert restore.solve.status == "target_feasible"


def test_scrub_along_the_chain_ends_at_the_last_bookmark_and_the_tick_halfway() -> None:
    rep = replay(NAME)
    drag_scrub, tick_scrub = _records(rep, "scrub")
    board = rep.session.board
    marks = board.bookmark_parameters("chain_1")
    # the hand moved from the first tick to the last: the drag ends near parameter 1
    end = board.chain_point("chain_1", 1.0)
    assert (end.first, end.second, end.weight) == ("bookmark_2", "bookmark_3", 1.0)
    assert drag_scrub.solve is not None and drag_scrub.solve.converged
    last = rep.session.board.bookmark("bookmark_3")
    hinges = [rep.scene.joint(j).qpos for j in rep.scene.joint_names
              if rep.scene.joint(j).type == "hinge"]  # fmt: skip
    idx = np.concatenate([np.arange(s.start, s.stop) for s in hinges])
    assert np.max(np.abs(drag_scrub.qpos_after[idx] - last.qpos[idx])) < 0.05  # [rad]
    # the tick halfway between bookmarks 1 and 2 sets the parameter halfway between them
    half = 0.5 * (marks[0] + marks[1])
    states = [e.after for e in rep.session.history.done if e.label == "scrub:chain_1"]
    assert states[-1].board.chain("chain_1").parameter == pytest.approx(half, abs=0.03)
    assert tick_scrub.solve is not None and tick_scrub.solve.converged


def test_midpoint_is_the_expected_blend_held_by_the_constraints() -> None:
    rep = replay(NAME)
    board = rep.session.board
    a, b = board.bookmark("bookmark_1"), board.bookmark("bookmark_2")
    marks = board.bookmark_parameters("chain_1")
    mid = rep.session.chain_pose("chain_1", 0.5 * (marks[0] + marks[1]), rep.session.qpos)
    expected = blend(rep.scene.model, rep.session.qpos, a.qpos, b.qpos, 0.5, a.joints)
    np.testing.assert_allclose(mid, expected, atol=1e-12)
    for name in ("lumbar_flex", "right_elbow", "left_knee"):
        i = rep.scene.joint(name).qpos.start
        assert mid[i] == pytest.approx(0.5 * (a.qpos[i] + b.qpos[i]), abs=1e-12)


def test_undo_and_redo_round_trip_the_restore() -> None:
    rep = replay(NAME)
    restore, undo, redo = rep.records[-3:]
    assert (restore.kind, undo.kind, redo.kind) == ("restore", "undo", "redo")
    np.testing.assert_array_equal(undo.qpos_after, restore.qpos_before)
    np.testing.assert_array_equal(redo.qpos_after, restore.qpos_after)
    np.testing.assert_array_equal(rep.session.qpos, restore.qpos_after)


def test_every_pose_is_plausible() -> None:
    rep = replay(NAME)
    check_plausible(rep, grips=1e-3, feet=2e-3)
    for r in rep.records:
        if r.solve is not None:
            worst = max(v for _, v in r.solve.violations)
            assert worst < 1e-4, (r.kind, r.solve.violations)


def test_saved_session_loads_back_identically(tmp_path: Path) -> None:
    rep = replay(NAME)
    path = rep.session.save(tmp_path / "chop.session.json")
    fresh = Session(rep.scene.__class__(rep.scene.name, rep.scene.model, rep.scene.definition))
    fresh.load(path)
    assert fresh.state.same_as(rep.session.state)
    assert fresh.workflow == rep.session.workflow
    assert [e.label for e in fresh.history.done] == [e.label for e in rep.session.history.done]
    assert all(
        x.before.same_as(y.before) and x.after.same_as(y.after)
        for x, y in zip(fresh.history.done, rep.session.history.done, strict=True)
    )
