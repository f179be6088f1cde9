"""The demo recording (`squidgets3d demo` replays it): axe onto the log, arm, line of action."""

from __future__ import annotations

import numpy as np
from bundled_replay import check_plausible, check_selection, replay


def test_demo_selects_axe_then_arm_then_line_of_action() -> None:
    rep = replay("demo_chop")
    check_selection(rep)
    assert all(r.stroke is not None and r.stroke.end == "released" for r in rep.edits)
    duration = rep.recording.events[-1].time
    assert duration < 20.0


def test_demo_blade_on_log_and_pose_plausible() -> None:
    rep = replay("demo_chop")
    rep.require_constrained_solve()
    blade = rep.site("axe_blade_edge", rep.edits[0].qpos_after)
    assert np.linalg.norm(blade - np.array(rep.expect["blade_target"])) < 0.01, blade
    assert -1e-3 < blade[2] - rep.site("log_top_centre")[2] < 0.01
    check_plausible(rep)  # grips within 1 mm, feet within 1 mm at the end of the story


def test_what_holds_back_the_arm_edit_is_the_grips() -> None:
    """The demo's right-arm edit stops 5 cm short of its stroke. Switched off alone, the
    grips (hands on the axe) let the arm get more than 1 cm closer; no other constraint
    does, and an edit that converged has nothing holding it back."""
    rep = replay("demo_chop")
    arm = next(r for r in rep.edits if r.curve == "rig:right_arm")
    assert arm.solve is not None and not arm.solve.converged and arm.solve.fit_max > 0.04
    fits = dict(rep.session.fit_without(arm))
    enabled = rep.session.document.constraint_names
    assert sorted(fits) == sorted(n for n in enabled if n not in rep.session.disabled_constraints)
    assert fits["grips"] < arm.solve.fit_max - 0.01, fits
    others = {n: f for n, f in fits.items() if n != "grips"}
    assert all(f > arm.solve.fit_max - 0.001 for f in others.values()), others
    done = next(r for r in rep.edits if r.solve is not None and r.solve.converged)
    assert rep.session.fit_without(done) == ()
