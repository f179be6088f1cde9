"""Recordings of what goes wrong: nothing selected, a wrong pick, tracking lost."""

from __future__ import annotations

import numpy as np
from bundled_replay import check_plausible, check_selection, replay


def test_far_stroke_selects_nothing_and_keeps_the_pose() -> None:
    rep = replay("nothing_selected")
    check_selection(rep)
    (record,) = rep.edits
    assert record.curve is None and record.solve is None
    assert np.array_equal(record.qpos_after, record.qpos_before)
    assert rep.session.feedback.nothing_selected


def test_next_candidate_corrects_the_wrong_pick() -> None:
    rep = replay("next_candidate")
    check_selection(rep)  # feet let go, rig:left_leg first, then the correction to rig:right_leg
    toggle, wrong, corrected = rep.edits
    assert toggle.subject == "planted_feet" and wrong.selection is not None
    assert any(a.curve == "rig:right_leg" for a in wrong.alternates)
    # the correction starts from the pose before the wrong edit (that edit is undone)
    assert np.array_equal(corrected.qpos_before, wrong.qpos_before)
    assert corrected.stroke == wrong.stroke
    rep.require_constrained_solve()
    check_plausible(rep, feet=None)  # the take lets the feet go; the grips still hold
    assert rep.session.disabled_constraints >= {"planted_feet"}


def test_tracking_lost_ends_the_stroke_cleanly() -> None:
    rep = replay("tracking_lost")
    check_selection(rep)
    (record,) = rep.edits
    assert record.stroke is not None and record.stroke.end == "tracking_lost"
    assert len(record.stroke) > 20
    rep.require_constrained_solve()
    check_plausible(rep)
