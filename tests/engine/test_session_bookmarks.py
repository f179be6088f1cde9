"""Bookmarks through the engine: canvas gestures, restores through the constraints, chains,
hidden canvases, canvases for a selection, undo/redo of every step, saved sessions and
autosave (docs/bookmarks.md, docs/session-format.md)."""

from __future__ import annotations

import itertools
from pathlib import Path

import mujoco
import numpy as np
import pytest

import scenes
from squidgets3d.bookmarks import Board, Bookmark, Canvas
from squidgets3d.engine import Session
from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, Pose
from squidgets3d.persistence import SessionFileError, read_session_file

EYE = np.array([0.40, -1.05, 1.62])  # in front of the axe scene's "poses" canvas


class Driver:
    """Feeds strokes (trigger held over points) and actions with increasing times."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.t = 0.0
        session.feed(HeadSample(time=0.0, pose=Pose(EYE)))

    def stroke(self, points: np.ndarray) -> list:
        events: list[object] = []
        for p in points:
            self.t += 0.011
            events.append(ControllerSample(self.t, "right", Pose(p), trigger=1.0))
        self.t += 0.011
        events.append(ControllerSample(self.t, "right", Pose(points[-1]), trigger=0.0))
        return self.session.feed_all(events)

    def action(self, name: str, argument: str | None = None) -> list:
        self.t += 0.05
        return self.session.feed(ActionEvent(self.t, name, argument))  # type: ignore[arg-type]


def _dense(points: np.ndarray, per_segment: int = 10) -> np.ndarray:
    out = [points[0]]
    for a, b in itertools.pairwise(points):
        out += [a + (b - a) * k / per_segment for k in range(1, per_segment + 1)]
    return np.array(out)


def canvas(session: Session) -> Canvas:
    return session.board.canvas("poses")


def tick(session: Session, u: float) -> np.ndarray:
    c = canvas(session)
    uv = np.array([[u - 0.025, -0.035], [u, 0.0], [u + 0.035, 0.05]])
    return _dense(c.from_plane(uv) + 0.01 * c.normal)


def across(session: Session, u0: float, u1: float, v: float = 0.0) -> np.ndarray:
    c = canvas(session)
    return _dense(c.from_plane(np.array([[u0, v], [u1, v]])) + 0.01 * c.normal, 40)


def scratch(session: Session, u: float) -> np.ndarray:
    """A zig-zag back and forth across the tick at `u` while moving along it."""
    c = canvas(session)
    uv = np.array([[u + 0.03 * (-1) ** k, -0.035 + 0.017 * k] for k in range(6)])
    return _dense(c.from_plane(uv) + 0.01 * c.normal, 6)


def grip_gap(scene: scenes.Scene, qpos: np.ndarray) -> float:
    data = mujoco.MjData(scene.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(scene.model, data)
    return float(np.linalg.norm(data.site("right_grip").xpos - data.site("axe_grip_high").xpos))


def new(keyframe: str = "stance", **kw: object) -> Driver:
    scene = scenes.load("axe_chopper")
    scene.reset(keyframe)
    return Driver(Session(scene, **kw))  # type: ignore[arg-type]


def test_tick_bookmarks_the_pose_and_a_retrace_restores_it_bit_for_bit() -> None:
    d = new("stance")
    (made,) = d.stroke(tick(d.session, -0.1))
    assert (made.kind, made.subject, made.curve) == (
        "bookmark",
        "bookmark_1",
        "bookmark:bookmark_1",
    )
    mark = d.session.board.bookmark("bookmark_1")
    stance = d.session.scene.keyframe_qpos("stance")
    np.testing.assert_array_equal(mark.qpos, stance)
    assert np.allclose(canvas(d.session).plane_coords(mark.points)[1], 0.0, atol=1e-12)
    # elsewhere: the raise pose; a retrace of the tick brings stance back exactly
    (moved,) = d.action("set_keyframe", "raise")
    assert moved.kind == "keyframe" and moved.subject == "raise"
    (restore,) = d.stroke(tick(d.session, -0.1))
    assert (restore.kind, restore.curve) == ("restore", "bookmark:bookmark_1")
    np.testing.assert_array_equal(d.session.qpos, stance)


def test_restore_from_before_a_grip_change_keeps_the_grip() -> None:
    scene = scenes.load("axe_chopper")
    scene.reset("stance")
    stance = scene.qpos
    elbow = scene.joint("right_elbow").qpos.start
    off = stance.copy()
    off[elbow] += 0.35  # the right hand off the handle: drawn while the grips were off
    assert grip_gap(scene, off) > 0.03
    d = Driver(Session(scene, board=one_bookmark_board(scene, off)))
    (restore,) = d.stroke(tick(d.session, -0.1))
    assert restore.kind == "restore" and restore.solve is not None
    assert restore.solve.converged and restore.solve.status != "target_feasible"
    assert grip_gap(scene, d.session.qpos) < 1e-4  # the grip holds
    assert dict(restore.solve.violations)["grips"] < 1e-4
    # and everything the grip does not need stays as bookmarked
    knee = scene.joint("left_knee").qpos.start
    assert abs(d.session.qpos[knee] - off[knee]) < 0.02
    assert abs(d.session.qpos[elbow] - stance[elbow]) < abs(off[elbow] - stance[elbow])


def one_bookmark_board(scene: scenes.Scene, pose: np.ndarray) -> Board:
    """The scene's first canvas holding one bookmark "b" of `pose`, its mark a tick."""
    c = Canvas.from_spec(scene.definition.canvases[0])
    points = c.from_plane(np.array([[-0.125, -0.035], [-0.1, 0.0], [-0.065, 0.05]]))
    mark = Bookmark("b", "poses", points, pose, tuple(scene.joint_names))
    return Board.from_canvases([c]).with_bookmark(mark)


def test_restore_of_a_pose_normalised_only_to_rounding() -> None:
    """A chain blend's quaternions are unit only to rounding; when the pose breaks a
    constraint, the restore solves from it normalised (it raised before: the constraints
    were bound at the pose itself, `solve_curve_fit` started from it normalised)."""
    scene = scenes.load("axe_chopper")
    scene.reset("stance")
    off = scene.qpos
    off[scene.joint("right_elbow").qpos.start] += 0.35  # the right hand off the handle
    root = scene.joint("root")
    assert root.type == "free"
    off[root.qpos.start + 3 : root.qpos.stop] *= 1.0 + 1e-12  # its quaternion
    d = Driver(Session(scene, board=one_bookmark_board(scene, off)))
    (restore,) = d.stroke(tick(d.session, -0.1))
    assert restore.kind == "restore" and restore.solve is not None
    assert restore.solve.status not in ("target_feasible", "fallback")
    assert grip_gap(scene, d.session.qpos) < 1e-4


def test_chain_scrub_scratch_out_and_undo_redo_of_every_step() -> None:
    d = new("stance")
    s = d.session
    start = s.state
    kinds = []
    kinds += [r.kind for r in d.stroke(tick(s, -0.15))]
    kinds += [r.kind for r in d.action("set_keyframe", "raise")]
    kinds += [r.kind for r in d.stroke(tick(s, 0.0))]
    kinds += [r.kind for r in d.action("set_keyframe", "strike")]
    kinds += [r.kind for r in d.stroke(tick(s, 0.15))]
    kinds += [r.kind for r in d.stroke(across(s, -0.22, 0.22))]
    assert kinds == ["bookmark", "keyframe", "bookmark", "keyframe", "bookmark", "chain"]
    (chain,) = s.board.chains
    assert chain.bookmarks == ("bookmark_1", "bookmark_2", "bookmark_3")
    # drawn again along the same ticks, right to left: not a second chain but a scrub
    (again,) = d.stroke(across(s, 0.22, -0.12))
    assert again.kind == "scrub" and len(s.board.chains) == 1
    assert s.board.chain("chain_1").parameter < 0.2
    # a tick across the path between the last two bookmarks: the blend there
    (cross,) = d.stroke(_dense(canvas(s).from_plane(np.array([[0.07, -0.05], [0.08, 0.05]]))))
    assert cross.kind == "scrub"
    assert s.board.chain_point("chain_1").first == "bookmark_2"
    # scratching out the middle tick deletes it; the chain keeps the other two
    (gone,) = d.stroke(scratch(s, 0.0))
    assert (gone.kind, gone.subject) == ("delete", "bookmark_2")
    assert s.board.chain("chain_1").bookmarks == ("bookmark_1", "bookmark_3")
    (shown,) = d.action("toggle_canvas", "poses")
    assert shown.kind == "canvas" and not s.board.canvas("poses").visible
    assert not [c for c in s.curves if c.kind == "bookmark"]
    (toggled,) = d.action("toggle_constraint", "balance")
    assert toggled.kind == "constraint" and "balance" in s.disabled_constraints
    end = s.state
    steps = len(s.history)
    for _ in range(steps):
        d.action("undo")
    assert s.state.same_as(start)
    for _ in range(steps):
        d.action("redo")
    assert s.state.same_as(end)


def test_hidden_canvas_takes_no_strokes_and_shows_no_bookmarks() -> None:
    d = new("stance")
    d.stroke(tick(d.session, 0.0))
    d.action("toggle_canvas", "poses")
    records = d.stroke(tick(d.session, 0.1))
    assert [r.kind for r in records] != ["bookmark"]
    assert len(d.session.board.bookmarks) == 1
    d.action("toggle_canvas", "poses")
    assert any(c.name == "bookmark:bookmark_1" for c in d.session.curves)


def test_new_canvas_for_a_selection_stores_only_its_attributes() -> None:
    d = new("stance", workflow="select_manipulate")
    with pytest.raises(InputError, match="select a curve first"):
        d.action("new_canvas")
    s = d.session
    arm = next(c for c in s.curves if c.name == "rig:right_arm")
    (sel,) = d.stroke(_dense(arm.world_points(s.data)))
    assert (sel.kind, sel.curve) == ("select", "rig:right_arm")
    (made,) = d.action("new_canvas")
    assert made.kind == "canvas" and made.subject == "canvas_1"
    new_canvas = s.board.canvas("canvas_1")
    assert set(new_canvas.attributes) == set(arm.joint_names)
    # beside the arm as seen from the eye, facing back along the view
    target = arm.world_points(s.data).mean(axis=0)
    view = (target - EYE) / np.linalg.norm(target - EYE)
    assert float(-view @ new_canvas.normal) > 0.999
    assert 0.3 < np.linalg.norm(new_canvas.centre - EYE) < 0.8
    uv = np.array([[-0.03, -0.03], [0.0, 0.0], [0.04, 0.05]])
    (mark,) = d.stroke(_dense(new_canvas.from_plane(uv) + 0.01 * new_canvas.normal))
    assert mark.kind == "bookmark"
    assert set(s.board.bookmark(mark.subject).joints) == set(arm.joint_names)


def test_unknown_names_are_input_errors_and_change_nothing() -> None:
    d = new("stance")
    d.stroke(tick(d.session, 0.0))
    before = d.session.state
    for action, name in (
        ("delete_bookmark", "nope"),
        ("delete_chain", "nope"),
        ("toggle_canvas", "x"),
    ):
        with pytest.raises(InputError, match="unknown"):
            d.action(action, name)
    assert d.session.state.same_as(before)


def test_autosave_follows_every_step_and_loads_back(tmp_path: Path) -> None:
    path = tmp_path / "auto.session.json"
    d = new("stance", autosave=path)
    s = d.session
    d.stroke(tick(s, -0.15))
    assert read_session_file(path).state.same_as(s.state)
    d.action("set_keyframe", "raise")
    d.stroke(tick(s, 0.0))
    d.stroke(across(s, -0.22, 0.05))
    d.action("undo")
    saved = read_session_file(path)
    assert saved.state.same_as(s.state) and len(saved.undone) == 1
    other = new("strike")
    other.session.load(path)
    assert other.session.state.same_as(s.state)
    other.action("redo")
    d.action("redo")
    assert other.session.state.same_as(s.state)


def test_loading_a_damaged_or_foreign_file_leaves_the_session_untouched(tmp_path: Path) -> None:
    d = new("stance")
    d.stroke(tick(d.session, 0.0))
    good = d.session.save(tmp_path / "good.json")
    before, history = d.session.state, d.session.history.done
    text = good.read_text(encoding="utf-8")
    cases = {
        "truncated.json": text[: len(text) // 2],
        "foreign.json": '{"format": "something-else", "version": 1}',
        "recording.jsonl": (
            Path(scenes.__file__).parent / "axe_chopper" / "recordings" / "click_select.jsonl"
        ).read_text(encoding="utf-8"),
    }
    for name, content in cases.items():
        bad = tmp_path / name
        bad.write_text(content, encoding="utf-8")
        with pytest.raises(SessionFileError, match=name):
            d.session.load(bad)
        assert d.session.state.same_as(before)
        assert d.session.history.done == history
    lamp = Session(scenes.load("desk_lamp"))
    with pytest.raises(SessionFileError):
        lamp.load(good)
