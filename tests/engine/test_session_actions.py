"""The board and file actions (issue 18): bookmark_pose, chain_bookmarks, scrub_chain,
new_canvas_at, save and export_keyframes, each through `Session.feed(ActionEvent(...))`:
the record and the board they give, undo, bad arguments, and a recording of them that
replays to the same board and joint values (docs/engine.md, docs/bookmarks.md)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

import scenes
from squidgets3d.bookmarks import GLYPH_CLEARANCE, Board
from squidgets3d.engine import Session
from squidgets3d.errors import InputError
from squidgets3d.events import ACTIONS, ActionEvent, ControllerSample, HeadSample, Pose
from squidgets3d.persistence import read_session_file
from squidgets3d.recording import RecordingHeader, RecordingWriter
from squidgets3d.replay import read_keyframes, replay

EYE = np.array([0.40, -1.05, 1.62])  # in front of the axe scene's "poses" canvas
TOL = 1e-9


class Driver:
    """Feeds samples, strokes and actions with increasing times, keeping every event (so
    the take can be written as a recording)."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.t = 0.0
        self.events: list[object] = []
        self.feed(HeadSample(time=0.0, pose=Pose(EYE)))

    def feed(self, event: object) -> list:
        records = self.session.feed(event)
        self.events.append(event)
        return records

    def sample(self, hand: str, position: np.ndarray, **kw: object) -> list:
        self.t += 0.011
        return self.feed(ControllerSample(self.t, hand, Pose(position), **kw))  # type: ignore[arg-type]

    def stroke(self, points: np.ndarray, hand: str = "right") -> list:
        out = []
        for p in points:
            out += self.sample(hand, p, trigger=1.0)
        return out + self.sample(hand, points[-1], trigger=0.0)

    def action(self, name: str, argument: str | None = None) -> list:
        self.t += 0.05
        return self.feed(ActionEvent(self.t, name, argument))  # type: ignore[arg-type]


def dense(points: np.ndarray, per_segment: int = 10) -> np.ndarray:
    out = [points[0]]
    for a, b in itertools.pairwise(points):
        out += [a + (b - a) * k / per_segment for k in range(1, per_segment + 1)]
    return np.array(out)


def new(keyframe: str = "stance", **kw: object) -> Driver:
    scene = scenes.load("axe_chopper")
    scene.reset(keyframe)
    return Driver(Session(scene, **kw))  # type: ignore[arg-type]


def select_right_arm(d: Driver) -> None:
    d.action("set_workflow", "select_manipulate")
    arm = next(c for c in d.session.curves if c.name == "rig:right_arm")
    (sel,) = d.stroke(dense(arm.world_points(d.session.data)))
    assert (sel.kind, sel.curve) == ("select", "rig:right_arm")


def in_plane(board: Board, canvas: str, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return board.canvas(canvas).plane_coords(points)


# ----------------------------------------------------------------- bookmark_pose
def test_bookmark_pose_bookmarks_the_canvas_joints_at_a_free_spot_and_undoes() -> None:
    d = new("stance")
    s = d.session
    empty = s.state
    (made,) = d.action("bookmark_pose", "poses")
    assert (made.kind, made.subject, made.curve) == (
        "bookmark",
        "bookmark_1",
        "bookmark:bookmark_1",
    )
    assert made.stroke is None and made.solve is None
    np.testing.assert_array_equal(made.qpos_before, made.qpos_after)
    first = s.board.bookmark("bookmark_1")
    np.testing.assert_array_equal(first.qpos, s.scene.keyframe_qpos("stance"))
    assert first.canvas == "poses"
    uv, depth = in_plane(s.board, "poses", first.points)
    half = np.asarray(s.board.canvas("poses").size) / 2
    assert np.all(np.abs(depth) < 1e-12) and np.all(np.abs(uv) <= half)
    # a second one lands clear of the first
    d.action("set_keyframe", "raise")
    (second,) = d.action("bookmark_pose", "poses")
    mark = s.board.bookmark(second.subject)
    gaps = np.linalg.norm(in_plane(s.board, "poses", mark.points)[0][:, None] - uv[None], axis=2)
    assert gaps.min() >= GLYPH_CLEARANCE
    np.testing.assert_array_equal(mark.qpos, s.scene.keyframe_qpos("raise"))
    # it selects like a drawn bookmark: a stroke over the first restores stance
    (restore,) = d.stroke(dense(first.points + 0.01 * s.board.canvas("poses").normal, 2))
    assert (restore.kind, restore.curve) == ("restore", "bookmark:bookmark_1")
    np.testing.assert_allclose(s.qpos, s.scene.keyframe_qpos("stance"), atol=TOL)
    for _ in range(4):  # restore, bookmark_2, keyframe, bookmark_1
        d.action("undo")
    assert s.state.same_as(empty)


def test_bookmark_pose_is_deterministic_and_refuses_unknown_or_hidden_canvases() -> None:
    boards = []
    for _ in range(2):
        d = new("stance")
        for _ in range(3):
            d.action("bookmark_pose", "poses")
        boards.append(d.session.board)
    assert boards[0] == boards[1]
    d = new("stance")
    before = d.session.state
    with pytest.raises(InputError, match=r"unknown canvas 'nope'; known: \['poses'\]"):
        d.action("bookmark_pose", "nope")
    d.action("toggle_canvas", "poses")
    with pytest.raises(InputError, match="hidden; show it first"):
        d.action("bookmark_pose", "poses")
    d.action("toggle_canvas", "poses")
    assert d.session.board == before.board


def test_a_full_canvas_still_takes_a_bookmark_at_its_emptiest_spot() -> None:
    d = new("stance")
    for _ in range(25):  # more than the 5 x 3 grid of the 0.5 x 0.4 m canvas
        d.action("bookmark_pose", "poses")
    board = d.session.board
    assert len(board.bookmarks) == 25
    centres = [in_plane(board, "poses", b.points)[0].mean(axis=0) for b in board.bookmarks[:15]]
    spots = {tuple(np.round(c, 9)) for c in centres}
    assert len(spots) == 15  # the first 15 take every free spot once


# --------------------------------------------------------------- chain_bookmarks
def two_bookmarks() -> Driver:
    d = new("stance")
    d.action("bookmark_pose", "poses")
    d.action("set_keyframe", "raise")
    d.action("bookmark_pose", "poses")
    return d


def test_chain_bookmarks_chains_them_in_order_and_selects_the_chain() -> None:
    d = two_bookmarks()
    s = d.session
    before = s.state
    (made,) = d.action("chain_bookmarks", "bookmark_2, bookmark_1")
    assert (made.kind, made.subject, made.curve) == ("chain", "chain_1", "chain:chain_1")
    assert s.board.chain("chain_1").bookmarks == ("bookmark_2", "bookmark_1")
    assert s.feedback.selected == "chain:chain_1"
    d.action("undo")
    assert s.state.same_as(before)


def test_chain_bookmarks_refuses_bad_lists_naming_what_is_valid() -> None:
    d = two_bookmarks()
    before = d.session.state
    for argument, message in (
        ("bookmark_1", "at least 2 distinct bookmark names joined by commas"),
        ("bookmark_1,bookmark_1", "at least 2 distinct"),
        ("bookmark_1,,bookmark_2", "at least 2 distinct"),
    ):
        with pytest.raises(InputError, match=message):
            ActionEvent(1.0, "chain_bookmarks", argument)
    with pytest.raises(InputError, match=r"unknown bookmark 'b9'; known: \['bookmark_1'"):
        d.action("chain_bookmarks", "bookmark_1,b9")
    assert d.session.state.same_as(before)


# ------------------------------------------------------------------- scrub_chain
def test_scrub_chain_sets_the_parameter_and_the_pose_along_the_chain() -> None:
    d = two_bookmarks()
    s = d.session
    d.action("chain_bookmarks", "bookmark_1,bookmark_2")
    before = s.state
    (half,) = d.action("scrub_chain", "chain_1=0.5")
    assert (half.kind, half.subject, half.curve) == ("scrub", "chain_1", "chain:chain_1")
    assert s.board.chain("chain_1").parameter == 0.5
    assert half.solve is not None and half.plausibility is not None
    stance, raised = s.scene.keyframe_qpos("stance"), s.scene.keyframe_qpos("raise")
    assert not np.allclose(s.qpos, stance) and not np.allclose(s.qpos, raised)
    (end,) = d.action("scrub_chain", "chain_1=0")
    np.testing.assert_allclose(s.qpos, stance, atol=TOL)  # the ends are the bookmarks
    d.action("scrub_chain", "chain_1=1.0")
    np.testing.assert_allclose(s.qpos, raised, atol=TOL)
    assert end.qpos_before.tolist() == half.qpos_after.tolist()
    for _ in range(3):
        d.action("undo")
    assert s.state.same_as(before)


@pytest.mark.parametrize(
    ("argument", "message"),
    [
        ("chain_1", "must be '<chain name>=<parameter>'"),
        ("=0.5", "must be '<chain name>=<parameter>'"),
        ("chain_1=half", "is not a number"),
        ("chain_1=1.5", r"must be in \[0, 1\]"),
        ("chain_1=-0.1", r"must be in \[0, 1\]"),
        ("chain_1=nan", r"must be in \[0, 1\]"),
    ],
)
def test_scrub_chain_arguments_are_checked_on_construction(argument: str, message: str) -> None:
    with pytest.raises(InputError, match=f"action 'scrub_chain': .*{message}"):
        ActionEvent(1.0, "scrub_chain", argument)


def test_scrub_chain_of_an_unknown_chain_lists_the_known_ones() -> None:
    d = two_bookmarks()
    with pytest.raises(InputError, match=r"unknown chain 'chain_9'; known: \[\]"):
        d.action("scrub_chain", "chain_9=0.5")


# ----------------------------------------------------------------- new_canvas_at
def test_new_canvas_at_a_hand_stands_at_its_last_aim_facing_the_eye() -> None:
    d = new("stance")
    s = d.session
    with pytest.raises(InputError, match="no tracked sample of the left controller"):
        d.action("new_canvas_at", "left")
    where = np.array([0.1, -0.6, 1.4])
    d.sample("left", where)
    d.sample("left", where + 1.0, tracking_valid=False)  # not tracked: not where it aims
    with pytest.raises(InputError, match="new_canvas_at: select a curve first"):
        d.action("new_canvas_at", "left")
    select_right_arm(d)
    before = s.state
    (made,) = d.action("new_canvas_at", "left")
    assert (made.kind, made.subject) == ("canvas", "canvas_1")
    canvas = s.board.canvas("canvas_1")
    np.testing.assert_allclose(canvas.centre, where, atol=TOL)
    view = (where - EYE) / np.linalg.norm(where - EYE)
    np.testing.assert_allclose(canvas.normal, -view, atol=TOL)
    arm = next(c for c in s.curves if c.name == "rig:right_arm")
    assert set(canvas.attributes) == set(arm.joint_names)
    # the right hand drew the selecting stroke: its canvas stands where that stroke ended
    (right,) = d.action("new_canvas_at", "right")
    np.testing.assert_allclose(
        s.board.canvas(right.subject).centre, arm.world_points(s.data)[-1], atol=TOL
    )
    d.action("undo")
    d.action("undo")
    assert s.state.same_as(before)
    with pytest.raises(InputError, match=r"unknown hand 'up'; known: \['left', 'right'\]"):
        ActionEvent(1.0, "new_canvas_at", "up")


# ------------------------------------------------------------ save and export
def test_save_without_a_path_says_how_to_set_one() -> None:
    d = new("stance")
    with pytest.raises(InputError, match=r"save: no session file configured.*save_path=FILE"):
        d.action("save")
    with pytest.raises(InputError, match="export_keyframes: no session file configured"):
        d.action("export_keyframes")
    with pytest.raises(InputError, match="takes no argument"):
        ActionEvent(1.0, "save", "here.json")


def test_save_writes_the_session_file_and_export_the_keyframes_beside_it(tmp_path: Path) -> None:
    path = tmp_path / "take.session.json"
    d = new("stance", save_path=path)
    s = d.session
    assert s.save_path == path
    d.action("bookmark_pose", "poses")
    d.action("set_keyframe", "raise")
    (saved,) = d.action("save")
    assert (saved.kind, saved.subject) == ("save", "take.session.json")
    assert read_session_file(path).state.same_as(s.state)
    (exported,) = d.action("export_keyframes")
    assert (exported.kind, exported.subject) == ("export", "take_keyframes.xml")
    keys = read_keyframes(tmp_path / "take_keyframes.xml", s.model)
    assert [k[0] for k in keys] == ["current", "bookmark_1"]
    np.testing.assert_allclose(keys[0][2], s.scene.keyframe_qpos("raise"), atol=TOL)
    np.testing.assert_allclose(keys[1][2], s.scene.keyframe_qpos("stance"), atol=TOL)
    assert len(s.history.done) == 2  # saving and exporting change no document
    # the default save path is the autosave file
    other = new("stance", autosave=tmp_path / "auto.json").session
    assert other.save_path == tmp_path / "auto.json"


def test_unknown_actions_at_apply_time_list_the_known_ones() -> None:
    s = new("stance").session
    with pytest.raises(InputError, match=r"unknown action 'fly'; known: \[.*'bookmark_pose'"):
        s.actions.run(1.0, "fly", None)  # what a button table naming no action would reach


# ---------------------------------------------------------------------- replay
def test_a_recording_of_the_actions_replays_to_the_same_board_and_pose(tmp_path: Path) -> None:
    d = new("stance", save_path=tmp_path / "live" / "session.json")
    d.action("bookmark_pose", "poses")
    d.action("set_keyframe", "raise")
    d.action("bookmark_pose", "poses")
    d.action("chain_bookmarks", "bookmark_1,bookmark_2")
    d.action("scrub_chain", "chain_1=0.25")
    d.sample("left", np.array([0.1, -0.6, 1.4]))
    select_right_arm(d)
    d.action("new_canvas_at", "left")
    d.action("save")
    d.action("export_keyframes")
    live = d.session
    rec = tmp_path / "take.jsonl"
    header = RecordingHeader(scene="axe_chopper", meta={"keyframe": "stance"})
    with RecordingWriter(rec, header) as writer:
        writer.write_all(d.events)  # type: ignore[arg-type]
    out = tmp_path / "replayed"
    result = replay(rec, out=out, pictures=False)
    assert result.report["input_errors"] == []
    kinds = [r.kind for r in result.records]
    assert kinds == [r.kind for r in live.records]
    assert kinds.count("save") == 1 and kinds.count("export") == 1
    np.testing.assert_allclose(result.final_qpos, live.qpos, atol=TOL)
    board = read_session_file(out / "session.json").state.board
    assert_boards_close(board, live.board)
    assert (out / "session_keyframes.xml").is_file()  # written by the recording's action


def assert_boards_close(a: Board, b: Board) -> None:
    assert [c.name for c in a.canvases] == [c.name for c in b.canvases]
    for x, y in zip(a.canvases, b.canvases, strict=True):
        assert (x.visible, x.attributes) == (y.visible, y.attributes)
        np.testing.assert_allclose(x.size, y.size, atol=TOL)
        for field in ("centre", "normal", "up"):
            np.testing.assert_allclose(getattr(x, field), getattr(y, field), atol=TOL)
    assert [(m.name, m.canvas, m.joints) for m in a.bookmarks] == [
        (m.name, m.canvas, m.joints) for m in b.bookmarks
    ]
    for x, y in zip(a.bookmarks, b.bookmarks, strict=True):
        np.testing.assert_allclose(x.points, y.points, atol=TOL)
        np.testing.assert_allclose(x.qpos, y.qpos, atol=TOL)
    assert [(c.name, c.canvas, c.bookmarks) for c in a.chains] == [
        (c.name, c.canvas, c.bookmarks) for c in b.chains
    ]
    for x, y in zip(a.chains, b.chains, strict=True):
        assert abs(x.parameter - y.parameter) <= TOL


def test_every_action_has_one_handler_in_the_table() -> None:
    s = new("stance").session
    assert set(s.actions.table) == {*ACTIONS, "cycle_workflow"}
