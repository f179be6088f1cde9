"""`Document`: what a session edits and what undo, saving and autosave cover.

The pose (the scene's `MjData`), the board (canvases, bookmarks, chains) and the
constraint settings, with their undo history (`squidgets3d.document.History`) and the files
they are kept in (`_session_files.SessionFiles`). Every change of the document is one
`commit`: pushed on the history, then autosaved.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.bookmarks import Board
from squidgets3d.document import History, SessionState
from squidgets3d.engine._session_files import SessionFiles

if TYPE_CHECKING:  # persistence imports the engine's state: imported where used at run time
    from squidgets3d.persistence import SavedSession


def _registered() -> tuple[str, ...]:
    import scenes

    return scenes.available()


class Document:
    """The scene's pose, the board and the constraint settings; their history and files.

    `workflow` is kept here because the session file stores it, but it is not part of the
    undoable state (`SessionState`).
    """

    def __init__(
        self,
        scene: Scene,
        board: Board,
        *,
        workflow: str,
        autosave: str | os.PathLike[str] | None,
        save_path: str | os.PathLike[str] | None,
    ) -> None:
        self.scene = scene
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = scene.data
        self.board = board
        self.workflow = workflow
        self.history = History()
        # Constraints the scene declares off (axis locks to switch on) start disabled.
        self.disabled_constraints: frozenset[str] = frozenset(
            c.name for c in scene.definition.default_constraints if not c.enabled
        )
        self.constraint_names = tuple(c.name for c in scene.definition.default_constraints)
        self.files = SessionFiles(self.saved, autosave, save_path)

    @property
    def qpos(self) -> np.ndarray:
        """(nq,) a copy of the pose now."""
        qpos: np.ndarray = self.data.qpos.copy()  # (MjData's arrays are Any to mypy)
        return qpos

    @property
    def state(self) -> SessionState:
        """The document now: pose, board and constraint settings (what undo restores)."""
        return SessionState(self.data.qpos, self.board, self.disabled_constraints)

    def set_pose(self, qpos: np.ndarray) -> None:
        """The pose becomes `qpos` (at rest), with every derived quantity recomputed."""
        self.data.qpos[:] = qpos
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def commit(self, label: str, before: SessionState) -> None:
        """Record the change from `before` to the state now in the history; autosave."""
        self.history.push(label, before, self.state)
        self.autosave()

    def autosave(self) -> None:
        """After a step of the document (`SessionFiles.step`)."""
        self.files.step(self.workflow, self.state, self.history)

    def restore(self, state: SessionState) -> bool:
        """Make `state` the document (undo, redo, load): pose, board, constraints. Returns
        whether the board changed (the selectable curves then follow it)."""
        self.disabled_constraints = state.disabled_constraints
        board_changed = state.board is not self.board
        self.board = state.board
        self.set_pose(np.array(state.qpos))
        return board_changed

    def saved(self) -> SavedSession:
        """The document as a `persistence.SavedSession` value (a foreign scene is kept by
        its MJCF path)."""
        from squidgets3d.persistence import SavedSession

        scene = self.scene
        source = str(scene.source) if scene.source is not None else None
        return SavedSession.from_scene(
            scene,
            mjcf=None if scene.name in _registered() else source,
            workflow=self.workflow,
            state=self.state,
            done=self.history.done,
            undone=self.history.undone,
        )
