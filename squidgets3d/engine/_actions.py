"""The actions of a `Session` (docs/engine.md, "Actions"): one handler per action name, in
one table. Each handler takes the action's time and argument and returns the records it
made; an argument it cannot use is an `InputError` naming the allowed values, with nothing
changed. A part of the session, on its `Workspace`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from squidgets3d.engine._bookmark_steps import BookmarkSteps
from squidgets3d.engine._records import EditKind, EditRecord
from squidgets3d.engine._session_files import needed_save_path, write_keyframes_beside
from squidgets3d.engine._stroke_steps import StrokeSteps
from squidgets3d.engine._workspace import Workspace
from squidgets3d.errors import InputError
from squidgets3d.events import ACTIONS, WORKFLOWS

Handler = Callable[[float, str | None], list[EditRecord]]


class Actions:
    """The action table: `run(time, action, argument)` calls the action's handler.

    `aim_position(hand)` gives a hand's last tracked aim position (or None), where
    `new_canvas_at` puts its canvas.
    """

    def __init__(
        self,
        ws: Workspace,
        strokes: StrokeSteps,
        bookmarks: BookmarkSteps,
        aim_position: Callable[[str], np.ndarray | None],
    ) -> None:
        self.ws = ws
        self.strokes = strokes
        self.bookmarks = bookmarks
        self.aim_position = aim_position
        b = bookmarks
        self.table: dict[str, Handler] = {
            "set_workflow": self._set_workflow,
            "cycle_workflow": self._cycle_workflow,
            "deselect": self._deselect,
            "undo": self._undo,
            "redo": self._redo,
            "next_candidate": lambda time, _: strokes.next_candidate(time),
            "toggle_constraint": self._toggle_constraint,
            "toggle_canvas": self._toggle_canvas,
            "set_keyframe": self._set_keyframe,
            "new_canvas": lambda time, _: [b.new_canvas(time)],
            "delete_bookmark": lambda time, arg: [b.delete(time, None, "bookmark", str(arg))],
            "delete_chain": lambda time, arg: [b.delete(time, None, "chain", str(arg))],
            "bookmark_pose": lambda time, arg: [b.bookmark_pose(time, str(arg))],
            "chain_bookmarks": lambda time, arg: [b.chain_bookmarks(time, str(arg))],
            "scrub_chain": lambda time, arg: [b.scrub_chain(time, str(arg))],
            "new_canvas_at": self._new_canvas_at,
            "save": lambda time, _: [self._write_file(time, "save")],
            "export_keyframes": lambda time, _: [self._write_file(time, "export_keyframes")],
        }
        missing = set(ACTIONS) - set(self.table)
        assert not missing, f"actions without a handler: {sorted(missing)}"

    def run(self, time: float, action: str, argument: str | None) -> list[EditRecord]:
        handler = self.table.get(action)
        if handler is None:
            raise InputError(f"unknown action {action!r}; known: {[*ACTIONS, 'cycle_workflow']}")
        return handler(time, argument)

    # ------------------------------------------------------------------ handlers
    def _set_workflow(self, time: float, argument: str | None) -> list[EditRecord]:
        if argument not in WORKFLOWS:
            raise InputError(f"unknown workflow {argument!r}; known: {list(WORKFLOWS)}")
        self.ws.doc.workflow = argument
        self.ws.picked.select(None)
        return []

    def _cycle_workflow(self, time: float, argument: str | None) -> list[EditRecord]:
        now = WORKFLOWS.index(self.ws.doc.workflow)
        return self._set_workflow(time, WORKFLOWS[(now + 1) % len(WORKFLOWS)])

    def _deselect(self, time: float, argument: str | None) -> list[EditRecord]:
        self.ws.picked.select(None)
        return []

    def _undo(self, time: float, argument: str | None) -> list[EditRecord]:
        return self._step_history(time, "undo")

    def _redo(self, time: float, argument: str | None) -> list[EditRecord]:
        return self._step_history(time, "redo")

    def _step_history(self, time: float, kind: EditKind) -> list[EditRecord]:
        ws = self.ws
        before = ws.qpos
        history = ws.doc.history
        entry = history.undo() if kind == "undo" else history.redo()
        if entry is None:
            return []
        ws.picked.selection = None
        ws.restore(entry.before if kind == "undo" else entry.after)
        ws.doc.autosave()
        return [ws.record(time, kind, before=before, subject=entry.label)]

    def _toggle_constraint(self, time: float, argument: str | None) -> list[EditRecord]:
        doc = self.ws.doc
        if argument not in doc.constraint_names:
            raise InputError(
                f"unknown constraint {argument!r}; known: {list(doc.constraint_names)}"
            )
        before = doc.state
        doc.disabled_constraints = doc.disabled_constraints ^ {argument}
        doc.commit(f"constraint:{argument}", before)
        return [self.ws.record(time, "constraint", subject=argument)]

    def _toggle_canvas(self, time: float, argument: str | None) -> list[EditRecord]:
        ws = self.ws
        canvas = ws.doc.board.canvas(str(argument))  # unknown: InputError, known listed
        before = ws.state
        ws.set_board(ws.doc.board.with_canvas(canvas.with_visible(not canvas.visible)))
        ws.commit(f"canvas:{canvas.name}", before)
        return [ws.record(time, "canvas", subject=canvas.name)]

    def _set_keyframe(self, time: float, argument: str | None) -> list[EditRecord]:
        ws = self.ws
        if argument not in ws.scene.keyframe_names:
            raise InputError(
                f"unknown keyframe {argument!r}; known: {list(ws.scene.keyframe_names)}"
            )
        state, before = ws.state, ws.qpos
        ws.picked.selection = None
        ws.set_pose(ws.scene.keyframe_qpos(argument))
        ws.commit(f"keyframe:{argument}", state)
        return [ws.record(time, "keyframe", before=before, subject=argument)]

    def _new_canvas_at(self, time: float, argument: str | None) -> list[EditRecord]:
        hand = str(argument)
        return [self.bookmarks.new_canvas_at(time, hand, self.aim_position(hand))]

    def _write_file(self, time: float, action: str) -> EditRecord:
        """`save` (the session file at `save_path`) or `export_keyframes` (the keyframes
        file beside it): `_session_files`; recorded with the file's name."""
        ws = self.ws
        path = needed_save_path(action, ws.doc.files.save_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if action == "save":
            written = ws.doc.files.write(path)
        else:
            written = write_keyframes_beside(ws.scene, path, ws.qpos, ws.doc.board)
        done: EditKind = "save" if action == "save" else "export"
        return ws.record(time, done, subject=written.name)
