"""The workflow recordings: one-stroke, select-manipulate, select-drag and click."""

from __future__ import annotations

import numpy as np
from bundled_replay import check_plausible, check_selection, replay


def test_one_stroke_axe_silhouette_puts_blade_on_log_top_centre() -> None:
    rep = replay("one_stroke_axe_onto_log")
    check_selection(rep)
    rep.require_constrained_solve()
    blade = rep.site("axe_blade_edge")
    target = np.array(rep.expect["blade_target"])  # the log top's centre, at blade height
    log_top = rep.site("log_top_centre")[2]
    assert np.linalg.norm(blade - target) < 0.01, blade
    assert -1e-3 < blade[2] - log_top < 0.01  # on the top surface, not in it
    check_plausible(rep)


def test_select_manipulate_arm_moves_elbow_towards_stroke() -> None:
    rep = replay("select_manipulate_arm")
    check_selection(rep)
    select, manipulate = rep.edits
    assert np.array_equal(select.qpos_before, select.qpos_after)  # selecting moves nothing
    rep.require_constrained_solve()
    target = np.array(rep.expect["elbow_targets"][0])
    start = np.linalg.norm(rep.site("right_elbow", manipulate.qpos_before) - target)
    end = np.linalg.norm(rep.site("right_elbow") - target)
    assert end < 0.5 * start, (start, end)
    check_plausible(rep)
    assert rep.session.feedback.selected is None  # thumbstick click deselected


def test_select_drag_line_of_action_follows_the_hand() -> None:
    rep = replay("select_drag_line_of_action")
    check_selection(rep)
    drag = rep.edits[1]
    assert drag.solve is not None and drag.solve.solver.endswith("drag")
    rep.require_constrained_solve()
    moved = rep.site("head_top") - rep.site("head_top", drag.qpos_before)
    offset = np.array(rep.expect["drag_offset"])
    assert moved @ offset / np.linalg.norm(offset) > 0.6 * np.linalg.norm(offset)
    check_plausible(rep)


def test_click_selects_the_leg_and_changes_nothing() -> None:
    rep = replay("click_select")
    check_selection(rep)
    (record,) = rep.edits
    assert record.stroke is not None and record.stroke.click
    assert np.linalg.norm(record.stroke.points.mean(axis=0) - rep.expect["click"]) < 0.01
    assert np.array_equal(record.qpos_after, record.qpos_before)
    assert rep.session.feedback.selected == "rig:right_leg"
