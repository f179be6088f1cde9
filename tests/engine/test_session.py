"""Session workflows on the axe scene with synthetic controller samples along real rig curves.

The editor here is the Session default, `LeastSquaresEditor`: an unconstrained stand-in for
the constrained solve over the real kinematics.
"""

from __future__ import annotations

import numpy as np
import pytest

import scenes
from squidgets3d.engine import DEFAULT_BUTTON_ACTIONS, History, Session
from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose

EYE = [2.0, -1.0, 1.6]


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


def posed_arm_points() -> tuple[np.ndarray, np.ndarray]:
    """(world points of rig:right_arm now, at a reachable changed pose)."""
    scene = scenes.load("axe_chopper")
    session = Session(scene)
    arm = next(c for c in session.curves if c.name == "rig:right_arm")
    now = arm.world_points(scene.data)
    q = scene.qpos.copy()
    for name, delta in (("right_shoulder_flex", 0.05), ("right_elbow", 0.08)):
        q[scene.model.joint(name).qposadr[0]] += delta
    scene.set_qpos(q)
    return now, arm.world_points(scene.data)


def new_session(**kw: object) -> Session:
    session = Session(scenes.load("axe_chopper"), **kw)  # type: ignore[arg-type]
    session.feed(HeadSample(time=0.0, pose=Pose(EYE)))
    return session


def test_one_stroke_selects_and_fits() -> None:
    now, target = posed_arm_points()
    session = new_session()
    (record,) = session.feed_all(stroke_events(dense(target), 0.1))
    assert record.kind == "one_stroke" and record.curve == "rig:right_arm"
    assert record.alternates and record.solve is not None
    arm = next(c for c in session.curves if c.name == "rig:right_arm")
    # the matcher slides the correspondence by ~1-2 cm along the curve (partial matching),
    # which bounds how closely the fit can follow the stroke: about 5 mm here
    assert np.abs(arm.world_points(session.data) - target).max() < 1e-2
    assert not np.allclose(now, target, atol=2e-2)


def test_live_feedback_while_drawing() -> None:
    _, target = posed_arm_points()
    session = new_session()
    events = stroke_events(dense(target), 0.1)
    session.feed_all(events[:-1])
    fb = session.feedback
    assert fb.drawing and fb.live_curve == "rig:right_arm" and fb.live_energy is not None
    session.feed(events[-1])
    assert not session.feedback.drawing and session.feedback.selected == "rig:right_arm"


def test_select_manipulate_two_strokes_and_deselect() -> None:
    now, target = posed_arm_points()
    session = new_session(workflow="select_manipulate")
    (select,) = session.feed_all(stroke_events(dense(now), 0.1))
    assert select.kind == "select" and select.curve == "rig:right_arm"
    np.testing.assert_array_equal(select.qpos_before, select.qpos_after)
    (edit,) = session.feed_all(stroke_events(dense(target), 1.0))
    assert edit.kind == "manipulate" and edit.curve == "rig:right_arm"
    assert session.feedback.selected == "rig:right_arm"  # stays selected
    session.feed_all([button(2.0, "thumbstick"), release(2.01)])
    assert session.feedback.selected is None


def test_click_selects_then_manipulates_in_one_stroke() -> None:
    now, _ = posed_arm_points()
    session = new_session()
    (click,) = session.feed_all(stroke_events(now[2:3], 0.1))
    assert click.kind == "select" and click.curve == "rig:right_arm" and click.stroke.click
    (edit,) = session.feed_all(stroke_events(now[2:3] + np.array([0.0, 0.0, 0.05]), 1.0))
    assert edit.kind == "manipulate" and edit.curve == "rig:right_arm"


def test_select_drag_follows_the_controller() -> None:
    now, _ = posed_arm_points()
    session = new_session(workflow="select_drag")
    (select,) = session.feed_all(stroke_events(dense(now), 0.1))
    assert select.curve == "rig:right_arm"
    grip = [
        ControllerSample(
            time=1.0 + 0.01 * i,
            hand="right",
            pose=Pose(now[2] + [0.0, 0.0, 0.004 * i]),
            squeeze=1.0,
        )
        for i in range(10)
    ]
    records = session.feed_all([*grip, release(1.2)])
    assert [r.kind for r in records] == ["drag"] and records[0].curve == "rig:right_arm"
    assert not np.array_equal(records[0].qpos_before, records[0].qpos_after)
    assert session.history.can_undo


def test_next_candidate_replaces_the_edit() -> None:
    _, target = posed_arm_points()
    session = new_session()
    (first,) = session.feed_all(stroke_events(dense(target), 0.1))
    second_name = first.alternates[0][0]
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
    _, target = posed_arm_points()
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
    now, target = posed_arm_points()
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
    _, target = posed_arm_points()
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
    session.feed(ActionEvent(time=6.0, action="toggle_constraint", argument="balance"))
    assert session.disabled_constraints == {"balance"}
    np.testing.assert_array_equal(session.qpos, q)
    assert len(session.records) == 1 and session.history.can_undo


def test_menu_cycles_workflow_and_mapping_documented() -> None:
    session = new_session()
    session.feed_all([button(0.1, "menu"), release(0.2)])
    assert session.workflow == "select_manipulate"
    assert DEFAULT_BUTTON_ACTIONS["b"] == "undo"
    with pytest.raises(InputError):
        Session(scenes.load("axe_chopper"), workflow="nope")
