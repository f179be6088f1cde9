"""`Workspace`: what the parts of a `Session` share, and the steps every part takes.

The session's parts (`_stroke_edits`, `_bookmark_steps`, `_drag_steps`, `_actions`) each
hold the one `Workspace` of their session. It has:
- the `Document` (pose, board, constraint settings, history, files) and the editor;
- the selectable curves (`ShownCurves`), which follow the board and the viewer's eye;
- what is picked (`Picked`: the selection, "nothing selected", the live match);
- the records made so far, and `record`, the one place an `EditRecord` is made;
- the settings of the edits (`EditSettings`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.bookmarks import Board, board_curves, board_item
from squidgets3d.curves import SquidgetCurve
from squidgets3d.document import SessionState
from squidgets3d.engine._document import Document
from squidgets3d.engine._editor import Editor, EditOutcome
from squidgets3d.engine._records import (
    AlternateMatch,
    EditKind,
    EditRecord,
    SelectionReport,
    SolveSummary,
)
from squidgets3d.engine._selection import Picked, reindexed
from squidgets3d.engine._shown_curves import ShownCurves
from squidgets3d.engine._stroke import Stroke
from squidgets3d.matching import CurveMatch, MatchWeights, match_curves
from squidgets3d.solve import plausibility

# Record kinds whose record lists no next candidates (they act on one curve as it is).
_NO_ALTERNATES: frozenset[str] = frozenset({"manipulate", "restore", "scrub"})


@dataclass
class EditSettings:
    """How a session edits (the `Session` arguments of the same names, docs/engine.md).

    hold_seconds: [s] simulated hold in each edit's plausibility report (0: none);
    alternates: how many next candidates a selection keeps; stroke_points / live_points:
    strokes are subsampled to this many points for matching (final / live); live_interval:
    [s] of event time between live matches while drawing; synthesis_candidates and
    trial_iters: how many matches the one-stroke search solves, and its Gauss-Newton
    iterations per trial (`_one_stroke`).
    """

    hold_seconds: float
    alternates: int
    stroke_points: int
    live_points: int
    live_interval: float
    synthesis_candidates: int
    trial_iters: int


class Workspace:
    """The state a session's parts share and the steps they all take (module docstring)."""

    def __init__(
        self,
        scene: Scene,
        document: Document,
        shown: ShownCurves,
        editor: Editor,
        settings: EditSettings,
    ) -> None:
        self.scene = scene
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = scene.data
        self.doc = document
        self.shown = shown
        self.editor = editor
        self.settings = settings
        self.picked = Picked()
        self.records: list[EditRecord] = []
        self.scratch = mujoco.MjData(self.model)  # forward kinematics of trial poses
        self.set_curves(shown.rig)

    # ------------------------------------------------------------------ document
    @property
    def qpos(self) -> np.ndarray:
        """(nq,) a copy of the pose now."""
        return self.doc.qpos

    @property
    def state(self) -> SessionState:
        return self.doc.state

    def set_pose(self, qpos: np.ndarray) -> None:
        self.doc.set_pose(qpos)

    def commit(self, label: str, before: SessionState) -> None:
        """One step of the document, from `before` to now: history and autosave."""
        self.doc.commit(label, before)

    def restore(self, state: SessionState) -> None:
        """Make `state` the document (undo, redo, load); the curves follow its board."""
        if self.doc.restore(state):
            self.follow_board()

    def set_board(self, board: Board) -> None:
        """A new board; its bookmarks and chains become the selectable board curves."""
        self.doc.board = board
        self.follow_board()

    # ------------------------------------------------------------------ curves
    @property
    def curves(self) -> list[SquidgetCurve]:
        """The selectable curves, in the order records and matches index them."""
        return self.shown.curves

    def curve_index(self, name: str) -> int:
        """The index of the selectable curve called `name` (it must exist)."""
        return next(i for i, c in enumerate(self.curves) if c.name == name)

    def selected_curve(self) -> SquidgetCurve | None:
        sel = self.picked.selection
        return self.curves[sel.index] if sel is not None else None

    def set_curves(
        self, base: list[SquidgetCurve], board: list[SquidgetCurve] | None = None
    ) -> None:
        """Selectable curves: `base` (abstraction and rig curves), then the board's
        bookmarks and chain paths on visible canvases (`board`, when already made)."""
        self.shown.set(base, board_curves(self.doc.board, self.model) if board is None else board)

    def ensure_curves(self, *, refresh: bool) -> None:
        """Compute the abstraction curves the first time they are needed; with `refresh`,
        recompute them when the eye has moved more than the shown curves' threshold."""
        new = self.shown.remade_base(self.data, refresh=refresh)
        if new is not None:
            self.replace_curves(new)
            self.shown.made_for(self.shown.viewer_eye())

    def follow_board(self) -> None:
        """The board changed: the same base curves, the board's curves made anew."""
        self.replace_curves(self.shown.base)

    def replace_curves(self, base: list[SquidgetCurve]) -> None:
        """New base curves (or a changed board), keeping the selection and its alternates
        valid by name; a selected curve that is gone stays selectable until deselected,
        unless it was a bookmark or chain that no longer exists (then nothing is selected)."""
        old = self.curves
        sel = self.picked.selection
        kept = old[sel.index] if sel is not None else None
        board = board_curves(self.doc.board, self.model)
        on_board = {c.name for c in board}
        if kept is not None and board_item(kept.name) is not None and kept.name not in on_board:
            self.picked.selection, sel, kept = None, None, None
        if kept is not None and kept.name not in {c.name for c in base} | on_board:
            base = [*base, kept]
        self.set_curves(base, board)
        if sel is not None and kept is not None:
            names = {c.name: i for i, c in enumerate(self.curves)}
            sel.index = names[kept.name]
            sel.match = reindexed(sel.match, sel.index)
            sel.alternates = [
                reindexed(a, names[old[a.index].name])
                for a in sel.alternates
                if old[a.index].name in names
            ]

    # ------------------------------------------------------------------ matching
    @staticmethod
    def weights(preset: str) -> MatchWeights:
        return MatchWeights.preset(preset)  # type: ignore[arg-type]

    def match(
        self, points: np.ndarray, preset: str, top_k: int, max_energy: float | None = None
    ) -> list[CurveMatch]:
        """Best `top_k` matches of points (n, 3) [m] against every curve at the current pose
        (`max_energy`: the preset's rejection threshold by default)."""
        self.ensure_curves(refresh=False)
        if not self.curves:  # nothing to select in this scene (no curve is visible)
            return []
        return match_curves(
            points,
            self.shown.curve_set.world_points_each(self.data),
            closed=self.shown.closed,
            weights=self.weights(preset),
            eye=self.shown.tracked_eye,
            top_k=top_k,
            max_energy=max_energy,
        )

    # ------------------------------------------------------------------ records
    def record(
        self,
        time: float,
        kind: EditKind,
        *,
        stroke: Stroke | None = None,
        match: CurveMatch | None = None,
        before: np.ndarray | None = None,
        after: np.ndarray | None = None,
        outcome: EditOutcome | None = None,
        points: int = 0,
        subject: str | None = None,
        curve: str | None = None,
        selection: SelectionReport | None = None,
    ) -> EditRecord:
        """Make, keep and return the record of one step. `before` / `after`: the poses
        around it (default: the pose now); `match`: the match it used (its curve and energy;
        the selection's next candidates are listed, except for steps on one curve as it is);
        `outcome`: the editor's result (then the record has a solve summary and a
        plausibility report); `points`: how many curve vertices the solve moved; `curve`:
        the curve's name when no match names it."""
        before = self.qpos if before is None else before
        after = self.qpos if after is None else after
        sel = self.picked.selection
        alternates = (
            tuple(
                AlternateMatch(curve=self.curves[a.index].name, energy=a.energy)
                for a in sel.alternates
            )
            if sel is not None and match is not None and kind not in _NO_ALTERNATES
            else ()
        )
        record = EditRecord(
            time=float(time),
            workflow=self.doc.workflow,
            kind=kind,
            stroke=stroke,
            curve=self.curves[match.index].name if match is not None else curve,
            energy=match.energy if match is not None else None,
            alternates=alternates,
            solve=None if outcome is None else _summary(outcome, points),
            qpos_before=before,
            qpos_after=after,
            plausibility=(
                None
                if outcome is None
                else plausibility(
                    self.scene,
                    after,
                    reference=before,
                    hold_seconds=self.settings.hold_seconds,
                )
            ),
            subject=subject,
            selection=selection,
        )
        self.records.append(record)
        return record


def _summary(outcome: EditOutcome, points: int) -> SolveSummary:
    return SolveSummary(
        solver=outcome.solver,
        fit_error=outcome.fit_error,
        converged=outcome.converged,
        violations=outcome.violations,
        fit_max=outcome.fit_max,
        status=outcome.status,
        iterations=outcome.iterations,
        points=points,
    )
