"""Session workflows on the axe scene, through the constrained solve (the Session default).

Strokes are synthetic controller samples drawn along real rig curves at target poses that
the constraints allow (made by the solve itself from a rigid move of the axe handle), so
each edit can be checked end to end: the curve lands on the stroke, the grips hold within
1 mm and the feet stay planted.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import scenes
from squidgets3d.engine import (
    DEFAULT_BUTTON_ACTIONS,
    EditRecord,
    History,
    Session,
    visible_curves,
)
from squidgets3d.engine._synthesis import reaches, synthesis_rank
from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from squidgets3d.solve import solve_curve_fit

EYE = [2.0, -1.0, 1.6]
MM = 1e-3


def dense(points: np.ndarray, per_segment: int = 12) -> np.ndarray:
    parts = [
        np.linspace(points[i], points[i + 1], per_segment, endpoint=False)
        for i in range(len(points) - 1)
    ]
    return np.vstack([*parts, points[-1:]])


def stroke_events(points: np.ndarray, t0: float, hand: str = "right") -> list[object]:
    events: list[object] = [
        ControllerSample(time=t0 + 0.01 * i, hand=hand, pose=Pose(p), trigger=1.0)
        for i, p in enumerate(points)
    ]
    end = t0 + 0.01 * len(points)
    events.append(ControllerSample(time=end, hand=hand, pose=Pose(points[-1]), trigger=0.0))
    return events


def button(t: float, name: str, hand: str = "right") -> ControllerSample:
    return ControllerSample(
        time=t, hand=hand, pose=Pose([0.0, 0.0, 1.0]), buttons=frozenset({name})
    )


def release(t: float, hand: str = "right") -> ControllerSample:
    return ControllerSample(time=t, hand=hand, pose=Pose([0.0, 0.0, 1.0]))


def curve_points(session: Session, name: str) -> np.ndarray:
    curve = next(c for c in session.curves if c.name == name)
    return curve.world_points(session.data)


@cache
def handle_points() -> tuple[np.ndarray, np.ndarray]:
    """(rig:axe_handle now, at a plausible pose with the handle lifted 4 cm)."""
    scene = scenes.load("axe_chopper")
    session = Session(scene, abstraction=False)
    handle = next(c for c in session.curves if c.name == "rig:axe_handle")
    now = handle.world_points(scene.data)
    result = solve_curve_fit(scene, handle, now + np.array([0.0, 0.0, 0.04]))
    assert result.converged
    scene.set_qpos(result.q)
    return now, handle.world_points(scene.data)


def new_session(**kw: object) -> Session:
    session = Session(scenes.load("axe_chopper"), **kw)  # type: ignore[arg-type]
    session.feed(HeadSample(time=0.0, pose=Pose(EYE)))
    return session


def assert_plausible_edit(record: EditRecord) -> None:
    """Grips within 1 mm, feet planted (no slip, no penetration), every limit kept."""
    report = record.plausibility
    assert record.solve is not None and report is not None
    assert max(report.grip_drift.values()) < 1 * MM
    assert max(report.foot_slip.values()) < 1 * MM
    assert max(report.foot_penetration.values()) < 1 * MM
    assert report.joint_limit_margin >= 0.0
    assert dict(record.solve.violations)["grips"] < 1 * MM


def test_one_stroke_selects_and_fits() -> None:
    now, target = handle_points()
    session = new_session()
    (record,) = session.feed_all(stroke_events(dense(target), 0.1))
    assert record.kind == "one_stroke" and record.curve == "rig:axe_handle"
    assert record.alternates and record.solve is not None
    assert record.solve.solver == "constrained" and record.solve.converged
    assert record.solve.fit_max < 1 * MM
    assert_plausible_edit(record)
    # the matched vertices land within a millimetre or so of the stroke: 0.2 mm measured
    assert np.abs(curve_points(session, "rig:axe_handle") - target).max() < 2 * MM
    assert not np.allclose(now, target, atol=2e-2)
    # chosen by the solved edit: the pick's solved curve lies on the stroke, closer than
    # any alternative's; alternatives are other curves, each a different edit
    sel = record.selection
    assert sel is not None and sel.curve == "rig:axe_handle"
    assert sel.score < 2 * MM and set(sel.joints) >= {"right_elbow", "left_elbow"}
    assert sel.attributes == ("right_arm", "left_arm", "spine", "axe")
    assert sel.targets.shape == (sel.vertices.size, 3) and 0.0 < sel.coverage <= 1.0
    names = [a.curve for a in sel.alternatives]
    assert names == [a.curve for a in record.alternates][: len(names)]
    assert "rig:axe_handle" not in names and len(set(names)) == len(names)
    # best first: the edits that reach the stroke, then the rest, each by rank (the score
    # plus the costs of coverage and of moving the scene)
    order = [(not reaches(a.score, target), a.rank) for a in sel.alternatives]
    assert order == sorted(order) and all(a.rank > sel.rank for a in sel.alternatives)
    assert math.isclose(sel.rank, synthesis_rank(sel.score, sel.coverage, sel.motion))
    assert 0.0 < sel.motion < 1.0 and all(a.motion > 0.0 for a in sel.alternatives)
    assert record.alternates  # next candidate has somewhere to go (unsolved matches too)


def test_axe_outlines_move_like_the_axe_handle() -> None:
    """A body carrying a whole rig curve lends its attributes to the outlines on it."""
    session = new_session()
    handle = next(c for c in session.curves if c.name == "rig:axe_handle")
    axe = [c for c in session.curves if c.name.startswith(("silhouette:axe:", "crease:axe:"))]
    assert axe
    for curve in axe:
        assert set(curve.dofs.tolist()) == set(handle.dofs.tolist()), curve.name


def test_live_feedback_while_drawing() -> None:
    _, target = handle_points()
    session = new_session()
    events = stroke_events(dense(target), 0.1)
    session.feed_all(events[:-1])
    fb = session.feedback
    assert fb.drawing and fb.live_curve == "rig:axe_handle" and fb.live_energy is not None
    session.feed(events[-1])
    assert not session.feedback.drawing and session.feedback.selected == "rig:axe_handle"


def test_select_manipulate_two_strokes_and_deselect() -> None:
    now, target = handle_points()
    session = new_session(workflow="select_manipulate")
    (select,) = session.feed_all(stroke_events(dense(now), 0.1))
    assert select.kind == "select" and select.curve == "rig:axe_handle"
    assert select.solve is None and select.plausibility is None
    np.testing.assert_array_equal(select.qpos_before, select.qpos_after)
    (edit,) = session.feed_all(stroke_events(dense(target), 1.0))
    assert edit.kind == "manipulate" and edit.curve == "rig:axe_handle"
    assert_plausible_edit(edit)
    assert np.abs(curve_points(session, "rig:axe_handle") - target).max() < 5 * MM
    assert session.feedback.selected == "rig:axe_handle"  # stays selected
    session.feed_all([button(2.0, "thumbstick"), release(2.01)])
    assert session.feedback.selected is None


def test_click_selects_then_manipulates_in_one_stroke() -> None:
    now, _ = handle_points()
    session = new_session()
    (click,) = session.feed_all(stroke_events(now[1:2], 0.1))
    assert click.kind == "select" and click.curve == "rig:axe_handle" and click.stroke.click
    lifted = now[1] + np.array([0.0, 0.0, 0.03])
    (edit,) = session.feed_all(stroke_events(lifted[None, :], 1.0))
    assert edit.kind == "manipulate" and edit.curve == "rig:axe_handle"
    assert edit.solve is not None and edit.solve.points == 1
    assert_plausible_edit(edit)
    assert np.linalg.norm(curve_points(session, "rig:axe_handle")[1] - lifted) < 2 * MM


def test_select_drag_follows_the_controller_warm_started() -> None:
    now, _ = handle_points()
    session = new_session(workflow="select_drag")
    (select,) = session.feed_all(stroke_events(dense(now), 0.1))
    assert select.curve == "rig:axe_handle"
    lift = [np.array([0.0, 0.0, 0.004 * i]) for i in range(11)]
    grip = [
        ControllerSample(time=2.0 + 0.01 * i, hand="right", pose=Pose(now[1] + d), squeeze=1.0)
        for i, d in enumerate(lift)
    ]
    session.feed_all(grip[:3])
    assert session.feedback.dragging
    records = session.feed_all([*grip[3:], release(2.2)])
    assert [r.kind for r in records] == ["drag"] and records[0].curve == "rig:axe_handle"
    drag = records[0]
    assert drag.solve is not None and drag.solve.solver == "constrained_drag"
    assert_plausible_edit(drag)
    # the grabbed points followed the controller 4 cm up
    moved = curve_points(session, "rig:axe_handle") - now
    assert np.abs(moved[:, 2] - 0.04).max() < 3 * MM
    assert session.history.can_undo


def test_a_drag_released_after_a_fast_move_lands_where_the_hand_let_go() -> None:
    """One solve step a sample trails a hand that jumps 20 cm up in one sample (by about
    6 cm); once the hand lets go the drag is solved on to convergence, and that is the
    pose committed."""
    now, _ = handle_points()
    session = new_session(workflow="select_drag")
    session.feed_all(stroke_events(dense(now), 0.1))
    jump = np.array([0.0, 0.0, 0.2])
    at = [np.zeros(3), np.zeros(3), jump]
    grip = [
        ControllerSample(time=2.0 + 0.01 * i, hand="right", pose=Pose(now[1] + d), squeeze=1.0)
        for i, d in enumerate(at)
    ]
    session.feed_all(grip)
    trailing = np.abs(curve_points(session, "rig:axe_handle") - now - jump).max()
    (drag,) = session.feed_all([release(2.1)])
    assert drag.kind == "drag" and drag.solve is not None
    assert_plausible_edit(drag)
    landed = np.abs(curve_points(session, "rig:axe_handle") - now - jump).max()
    assert drag.solve.converged and landed < 1 * MM and trailing > 10 * MM
    assert np.array_equal(drag.qpos_after, session.data.qpos)
    session.feed_all([button(2.2, "b"), release(2.21)])  # one undo: the drag, settle and all
    assert np.abs(curve_points(session, "rig:axe_handle") - now).max() < 1e-9


def test_toggle_constraint_changes_the_solve() -> None:
    """With the grips on, the right arm cannot leave the axe; switched off, it can."""
    scene = scenes.load("axe_chopper")
    probe = Session(scene, abstraction=False)
    now = curve_points(probe, "rig:right_arm")
    q = scene.qpos.copy()
    for name, delta in (("right_shoulder_flex", 0.1), ("right_elbow", 0.15)):
        q[scene.model.joint(name).qposadr[0]] += delta
    scene.set_qpos(q)
    target = curve_points(probe, "rig:right_arm")
    assert np.abs(target - now).max() > 0.03
    outcomes = {}
    for toggled in (False, True):
        # rig curves only: the toggle's effect on the solve, not on which curve is picked
        # (with the grips on, an arm outline that lies nearer the stroke may win)
        scene.reset()
        session = Session(scene, abstraction=False)
        if toggled:
            session.feed(ActionEvent(time=0.05, action="toggle_constraint", argument="grips"))
        (record,) = session.feed_all(stroke_events(dense(target), 0.1))
        assert record.curve == "rig:right_arm"
        outcomes[toggled] = record
    held, free = outcomes[False], outcomes[True]
    assert max(held.plausibility.grip_drift.values()) < 1 * MM
    assert "grips" not in dict(free.solve.violations)
    assert max(free.plausibility.grip_drift.values()) > 1e-2
    assert free.solve.fit_max < held.solve.fit_max


def test_abstraction_curves_follow_the_eye_and_the_bodies() -> None:
    session = new_session()
    assert session.curve_updates == 1 and np.allclose(session.curve_eye, EYE)
    names = [c.name for c in session.curves]
    assert any(n.startswith("silhouette:") for n in names) and "rig:axe_handle" in names
    axe = next(c for c in session.curves if c.name.startswith("silhouette:axe"))
    before = axe.world_points(session.data)
    _, target = handle_points()
    session.feed_all(stroke_events(dense(target), 0.1))
    moved = axe.world_points(session.data) - before  # body-bound: follows the axe
    assert 0.02 < np.abs(moved[:, 2]).max() < 0.08
    session.feed(HeadSample(time=2.0, pose=Pose(np.add(EYE, [0.05, 0.0, 0.0]))))
    assert session.curve_updates == 1  # moved less than the threshold
    session.feed(HeadSample(time=2.1, pose=Pose(np.add(EYE, [0.5, 0.3, 0.0]))))
    assert session.curve_updates == 2 and np.allclose(session.curve_eye, np.add(EYE, [0.5, 0.3, 0]))
    # without any head sample the curves come from the documented default eye
    lone = Session(scenes.load("axe_chopper"))
    lone.feed_all(stroke_events(dense(target), 0.1))
    assert lone.curve_updates == 1 and lone.curve_eye is not None


def test_next_candidate_replaces_the_edit() -> None:
    _, target = handle_points()
    session = new_session()
    (first,) = session.feed_all(stroke_events(dense(target), 0.1))
    second_name = first.alternates[0].curve
    (corr,) = session.feed_all([button(2.0, "a"), release(2.01)])
    assert corr.kind == "correction" and corr.curve == second_name
    np.testing.assert_array_equal(corr.qpos_before, first.qpos_before)
    assert len(session.history) == 1


def test_far_stroke_selects_nothing() -> None:
    session = new_session()
    far = dense(np.array([[5.0, 5.0, 3.0], [5.3, 5.1, 3.2], [5.5, 5.6, 3.0]]))
    (record,) = session.feed_all(stroke_events(far, 0.1))
    assert record.kind == "nothing_selected" and record.curve is None
    assert session.feedback.nothing_selected and session.feedback.selected is None


def test_undo_redo_round_trip_is_exact() -> None:
    _, target = handle_points()
    session = new_session()
    start = session.qpos
    (edit,) = session.feed_all(stroke_events(dense(target), 0.1))
    after = session.qpos
    session.feed_all([button(2.0, "b"), release(2.01)])
    np.testing.assert_array_equal(session.qpos, start)
    session.feed_all(
        [
            ControllerSample(
                time=2.1, hand="right", pose=Pose([0.0, 0.0, 1.0]), thumbstick=(1.0, 0.0)
            ),
            release(2.2),
        ]
    )
    np.testing.assert_array_equal(session.qpos, after)
    np.testing.assert_array_equal(edit.qpos_after, after)


def test_history_unit() -> None:
    h = History()
    assert h.undo() is None and h.redo() is None
    h.push("x", [0.0, 1.0], [2.0, 3.0])
    h.push("y", [2.0, 3.0], [4.0, 5.0])
    assert h.undo().label == "y" and h.undo().label == "x" and not h.can_undo
    assert h.redo().label == "x"
    h.push("z", [2.0, 3.0], [6.0, 7.0])
    assert not h.can_redo
    with pytest.raises(InputError):
        h.push("bad", [0.0], [0.0, 1.0])


def test_deterministic() -> None:
    now, target = handle_points()
    events = [
        *stroke_events(dense(target), 0.1),
        button(2.0, "a"),
        release(2.01),
        ActionEvent(time=2.5, action="set_workflow", argument="select_manipulate"),
        *stroke_events(dense(now), 3.0),
        *stroke_events(dense(target), 4.0),
    ]
    runs = []
    for _ in range(2):
        session = new_session()
        runs.append((session.feed_all(events), session.qpos))
    assert len(runs[0][0]) == len(runs[1][0]) == 4
    assert all(a.same_as(b) for a, b in zip(runs[0][0], runs[1][0], strict=True))
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_bad_events_keep_edits() -> None:
    _, target = handle_points()
    session = new_session(hands=("right",))
    session.feed_all(stroke_events(dense(target), 0.1))
    q = session.qpos
    with pytest.raises(InputError, match="does not exist"):
        session.feed(release(5.0, hand="left"))
    with pytest.raises(InputError, match="backwards"):
        session.feed(release(0.05))
    with pytest.raises(InputError):
        session.feed({"time": 1.0})
    with pytest.raises(InputError, match="unknown constraint"):
        session.feed(ActionEvent(time=6.0, action="toggle_constraint", argument="nope"))
    declared_off = {"keep_head_level", "keep_pelvis_level", "lock_neck_twist"}
    assert session.disabled_constraints == declared_off
    session.feed(ActionEvent(time=6.0, action="toggle_constraint", argument="balance"))
    assert session.disabled_constraints == declared_off | {"balance"}
    session.feed(ActionEvent(time=6.5, action="toggle_constraint", argument="keep_head_level"))
    assert "keep_head_level" not in session.disabled_constraints
    np.testing.assert_array_equal(session.qpos, q)
    # the two accepted toggles are undoable steps with records of their own
    assert [r.kind for r in session.records] == ["one_stroke", "constraint", "constraint"]
    assert session.history.can_undo


def test_menu_cycles_workflow_and_options_checked() -> None:
    session = new_session()
    session.feed_all([button(0.1, "menu"), release(0.2)])
    assert session.workflow == "select_manipulate"
    assert DEFAULT_BUTTON_ACTIONS["b"] == "undo"
    with pytest.raises(InputError):
        Session(scenes.load("axe_chopper"), workflow="nope")
    with pytest.raises(InputError, match="hold_seconds"):
        Session(scenes.load("axe_chopper"), hold_seconds=-1.0)
    with pytest.raises(InputError, match="eye"):
        Session(scenes.load("axe_chopper"), eye=[0.0, 1.0])


def test_a_declared_off_lock_binds_once_switched_on() -> None:
    from squidgets3d.engine import ConstrainedEditor

    scene = scenes.load("axe_chopper")
    editor = ConstrainedEditor()
    session = Session(scene)
    assert not editor.constraint_set(scene, session.disabled_constraints).is_enabled(
        "keep_head_level"
    )
    session.feed(ActionEvent(time=0.0, action="toggle_constraint", argument="keep_head_level"))
    on = editor.constraint_set(scene, session.disabled_constraints)
    assert on.is_enabled("keep_head_level") and on.is_enabled("grips")


def test_head_and_action_times_never_go_backwards() -> None:
    session = Session(scenes.load("axe_chopper"))
    head = Pose((2.0, -1.0, 1.7))
    session.feed(HeadSample(time=1.0, pose=head))
    with pytest.raises(InputError, match=r"head sample at t=1\.0 s: time must increase"):
        session.feed(HeadSample(time=1.0, pose=head))
    session.feed(ActionEvent(time=2.0, action="undo"))
    session.feed(ActionEvent(time=2.0, action="redo"))  # actions may share a time
    with pytest.raises(InputError, match="goes backwards"):
        session.feed(ActionEvent(time=1.5, action="undo"))


def test_a_derived_scene_without_rig_curves_selects_its_abstraction_curves() -> None:
    # the desk lamp loaded as a foreign MJCF file: its derived definition has no rig curve,
    # so everything selectable comes from the abstraction curves, computed on first use
    scene = scenes.load_mjcf(Path(scenes.__file__).parent / "desk_lamp" / "desk_lamp.xml")
    session = Session(scene)
    session.feed(HeadSample(time=0.0, pose=Pose([2.0, -2.0, 1.5])))
    assert session.curves and all(c.kind == "abstraction" for c in session.curves)
    curve = session.curves[0]
    target = curve.world_points(session.data) + np.array([0.0, 0.0, 0.02])
    (record,) = session.feed_all(stroke_events(dense(target, 4), 0.1))
    assert (record.kind, record.curve) == ("one_stroke", curve.name)
    # the lamp's joints cannot lift its arm's outline straight up: it comes as near as they
    # allow (RMS 9 mm from the stroke, from 20 mm)
    assert record.solve is not None and record.solve.fit_error < 0.6 * 0.02
    with pytest.raises(InputError, match="need at least one"):
        Session(scene, abstraction=False)  # nothing would ever be selectable


def test_feed_refuses_a_repeated_time_within_a_stroke_as_recordings_do() -> None:
    session = new_session(abstraction=False)
    _, target = handle_points()
    events = stroke_events(dense(target), 1.0)
    session.feed_all(events[:5])
    with pytest.raises(InputError, match="repeated within a stroke"):
        session.feed(events[4])  # the same time again: a recording could not hold it
    records = session.feed_all(events[5:])  # the session went on unchanged
    assert [(r.kind, r.curve) for r in records] == [("one_stroke", "rig:axe_handle")]


def test_visible_curves_are_what_the_session_selects_from() -> None:
    session = new_session()
    session.feed_all(stroke_events(dense(handle_points()[1]), 0.1))
    scene = scenes.load("axe_chopper")
    shown = visible_curves(scene, EYE)
    assert [c.name for c in shown] == [c.name for c in session.curves]
    by_name = {c.name: c for c in shown}
    # the scene's names for each attribute set: authored on rig curves, derived on outlines
    assert by_name["rig:right_arm"].attributes == ("right_arm",)
    assert by_name["rig:axe_handle"].attributes == ("right_arm", "left_arm", "spine", "axe")
    hand = next(c for c in shown if c.name.startswith("silhouette:right_hand:"))
    assert hand.attributes == ("right_arm",)
    axe = next(c for c in shown if c.name.startswith("silhouette:axe:"))
    assert set(axe.attributes) == {"spine", "right_arm", "left_arm", "axe"}


def test_a_stroke_the_constraints_forbid_says_which_holds_it() -> None:
    """A foot's outline drawn 12 cm away with both feet planted: nothing is edited (no other
    curve is bent onto the stroke), and the record names the constraint that holds it."""
    session = new_session()
    shown = {c.name: c for c in visible_curves(session.scene, EYE)}
    foot = shown["crease:right_foot:0"].world_points(session.data)
    (record,) = session.feed_all(stroke_events(dense(foot + np.array([0.0, 0.10, 0.06])), 0.1))
    assert record.kind == "nothing_selected" and record.curve is None
    assert np.array_equal(record.qpos_after, record.qpos_before)
    sel = record.selection
    assert sel is not None and "right_foot" in sel.curve
    assert sel.blocked_by == ("planted_feet",)
    assert session.feedback.nothing_selected
