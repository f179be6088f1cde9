"""`Session`: input events in, selections and pose edits out, through the paper's workflows.

See docs/engine.md. All state changes happen in `feed`; an event that raises `InputError`
leaves the session unchanged (edits made before are kept). A session is composed of parts,
each a module of this package:
- `_workspace.Workspace`: what the parts share: the `Document` (`_document`: pose, board,
  constraint settings, history, files), the selectable curves (`_shown_curves`), what is
  picked (`_selection.Picked`), the records;
- the steps, each on the workspace: `_stroke_steps.StrokeSteps` (a finished stroke in each
  workflow, one-stroke edits, "next candidate"), `_bookmark_steps.BookmarkSteps` (strokes on
  canvases, restores, chains), `_drag_steps.DragSteps` (select-drag, chain scrubs),
  `_actions.Actions` (the action table), `_canvas_grab.CanvasGrab` (canvases held in the
  hands);
- this module: routing events to them, the controllers' buttons, and the public API.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.bookmarks import Board, Canvas, board_item
from squidgets3d.curves import CurveSet, SquidgetCurve
from squidgets3d.document import History, SessionState
from squidgets3d.engine._actions import Actions
from squidgets3d.engine._bookmark_steps import BOOKMARK_POINTS as BOOKMARK_POINTS
from squidgets3d.engine._bookmark_steps import BookmarkSteps
from squidgets3d.engine._canvas_grab import CanvasGrab, GrabStep
from squidgets3d.engine._document import Document
from squidgets3d.engine._drag_steps import SQUEEZE_PRESS as SQUEEZE_PRESS
from squidgets3d.engine._drag_steps import SQUEEZE_RELEASE as SQUEEZE_RELEASE
from squidgets3d.engine._drag_steps import DragSteps
from squidgets3d.engine._editor import ConstrainedEditor, Editor
from squidgets3d.engine._hands import TrackedHands
from squidgets3d.engine._one_stroke import SYNTHESIS_CANDIDATES, TRIAL_ITERS
from squidgets3d.engine._records import EditRecord, Feedback
from squidgets3d.engine._selection import Drag, Selection
from squidgets3d.engine._session_files import SessionFiles
from squidgets3d.engine._shown_curves import EYE_MOVE_THRESHOLD as EYE_MOVE_THRESHOLD
from squidgets3d.engine._shown_curves import ShownCurves
from squidgets3d.engine._shown_curves import default_eye as default_eye
from squidgets3d.engine._shown_curves import rig_body_attributes as rig_body_attributes
from squidgets3d.engine._shown_curves import visible_curves as visible_curves
from squidgets3d.engine._stroke import StrokeBuilder
from squidgets3d.engine._stroke_steps import ALTERNATE_POOL as ALTERNATE_POOL
from squidgets3d.engine._stroke_steps import StrokeSteps
from squidgets3d.engine._workspace import EditSettings, Workspace
from squidgets3d.errors import InputError
from squidgets3d.events import HANDS, WORKFLOWS, ActionEvent, ControllerSample, HeadSample

if TYPE_CHECKING:  # persistence imports the engine's state: imported where used at run time
    from squidgets3d.persistence import SavedSession

log = logging.getLogger(__name__)

# Default mapping from controller buttons (rising edge, either hand) to actions.
# "cycle_workflow" steps through WORKFLOWS; squeeze held drags in select_drag; pushing the
# thumbstick right (x > STICK_FLICK) redoes.
DEFAULT_BUTTON_ACTIONS: Mapping[str, str] = {
    "a": "next_candidate",
    "b": "undo",
    "thumbstick": "deselect",
    "menu": "cycle_workflow",
}
STICK_FLICK = 0.8


class Session:
    """An interaction session over a scene (see docs/engine.md).

    Args:
        scene: a loaded `scenes.Scene`; its pose is edited in place.
        workflow: one of WORKFLOWS.
        editor: applies edits (default: `ConstrainedEditor()`, the constrained solve with
            the scene's default constraints minus the disabled ones).
        curves: a fixed list of selectable curves. Default (None): the scene's rig curves
            plus, when `abstraction` is True, its abstraction curves for the viewer's eye.
        abstraction: compute abstraction curves (only when `curves` is None).
        eye: [m] the eye used before the first valid head sample (default: `default_eye`).
        eye_threshold: [m] head motion that triggers recomputing the abstraction curves.
        hold_seconds: [s] simulated hold in each edit's plausibility report (0: none; the
            hold costs about 70 ms per simulated second on the axe scene).
        hands: the controllers that exist; samples of other hands are an InputError.
        button_actions: button name -> action (default `DEFAULT_BUTTON_ACTIONS`).
        alternates: how many next-best matches to keep for "next candidate".
        live_interval: [s] of event time between live-match updates while drawing.
        stroke_points / live_points: strokes are subsampled to this many points for
            matching (the recorded stroke keeps every sample).
        board: the canvases, bookmarks and chains to start with (default: the scene's
            canvases, nothing drawn).
        autosave: a session file (docs/session-format.md) kept current after every change
            of the document (edit, bookmark, toggle, undo, redo), so a crash loses at most
            the step in progress: written whole (atomically) the first time, then one line
            per step appended to the journal beside it (`<file>.journal`), whatever the
            history's length; `save` to it and `close` compact the journal into the file.
        save_path: the session file the `save` action writes (`export_keyframes` writes
            beside it); default: the `autosave` file, if any.
    """

    def __init__(
        self,
        scene: Scene,
        *,
        workflow: str = "one_stroke",
        editor: Editor | None = None,
        curves: Sequence[SquidgetCurve] | None = None,
        abstraction: bool = True,
        eye: Sequence[float] | np.ndarray | None = None,
        eye_threshold: float = EYE_MOVE_THRESHOLD,
        hold_seconds: float = 0.0,
        hands: Sequence[str] = HANDS,
        button_actions: Mapping[str, str] = DEFAULT_BUTTON_ACTIONS,
        alternates: int = 3,
        live_interval: float = 1.0 / 30.0,
        stroke_points: int = 128,
        live_points: int = 16,
        board: Board | None = None,
        autosave: str | os.PathLike[str] | None = None,
        save_path: str | os.PathLike[str] | None = None,
    ) -> None:
        if workflow not in WORKFLOWS:
            raise InputError(f"unknown workflow {workflow!r}; known: {list(WORKFLOWS)}")
        unknown = sorted(set(hands).difference(HANDS))
        if unknown or not hands:
            raise InputError(f"hands: unknown {unknown}; known: {list(HANDS)}")
        for button, action in button_actions.items():
            if action not in (*DEFAULT_BUTTON_ACTIONS.values(), "redo"):
                raise InputError(f"button {button!r}: unknown action {action!r}")
        if not (hold_seconds >= 0.0 and math.isfinite(hold_seconds)):
            raise InputError(f"hold_seconds: expected >= 0 [s], got {hold_seconds}")
        self.scene = scene
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = scene.data
        self.hands = tuple(hands)
        self.button_actions = dict(button_actions)
        if board is None:
            board = Board.from_canvases(Canvas.from_spec(c) for c in scene.definition.canvases)
        self.document = Document(
            scene, board, workflow=workflow, autosave=autosave, save_path=save_path
        )
        self.shown = ShownCurves(
            scene, fixed=curves, abstraction=abstraction, eye=eye, eye_threshold=eye_threshold
        )
        self.settings = EditSettings(
            hold_seconds=float(hold_seconds),
            alternates=int(alternates),
            stroke_points=int(stroke_points),
            live_points=int(live_points),
            live_interval=float(live_interval),
            synthesis_candidates=SYNTHESIS_CANDIDATES,
            trial_iters=TRIAL_ITERS,
        )
        editor = editor if editor is not None else ConstrainedEditor()
        self.ws = Workspace(scene, self.document, self.shown, editor, self.settings)
        self._builders = {h: StrokeBuilder(h) for h in self.hands}
        self._hands = TrackedHands(self.hands)
        self.bookmarks = BookmarkSteps(self.ws)
        self.strokes = StrokeSteps(self.ws, self.bookmarks)
        self.drags = DragSteps(self.ws, self.bookmarks, self._builders)
        self.actions = Actions(self.ws, self.strokes, self.bookmarks, self._hands.aim_position)
        self.canvas_grab = CanvasGrab()
        self._buttons = {h: frozenset[str]() for h in self.hands}
        self._stick = dict.fromkeys(self.hands, 0.0)
        self._head_time: float | None = None
        self._action_time: float | None = None
        self._live_time = -math.inf
        mujoco.mj_kinematics(self.model, self.data)

    # ----------------------------------------------------------------- the document
    @property
    def editor(self) -> Editor:
        return self.ws.editor

    @property
    def workflow(self) -> str:
        return self.document.workflow

    @property
    def board(self) -> Board:
        """The canvases, bookmarks and chains now."""
        return self.document.board

    @property
    def disabled_constraints(self) -> frozenset[str]:
        return self.document.disabled_constraints

    @property
    def history(self) -> History:
        return self.document.history

    @property
    def files(self) -> SessionFiles:
        return self.document.files

    @property
    def records(self) -> list[EditRecord]:
        """Every record made so far, in order."""
        return self.ws.records

    @property
    def qpos(self) -> np.ndarray:
        """(nq,) a copy of the current pose."""
        return self.document.qpos

    @property
    def state(self) -> SessionState:
        """The document now: pose, board and constraint settings (what undo restores)."""
        return self.document.state

    @property
    def autosave(self) -> Path | None:
        """The autosave file (None: no autosave)."""
        return self.files.autosave

    @property
    def save_path(self) -> Path | None:
        """The session file the `save` action writes."""
        return self.files.save_path

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the session (scene, workflow, document and whole history) to a session
        file, atomically (docs/session-format.md). Returns the path. Saving to the autosave
        file compacts its journal: the whole file is written and the journal removed."""
        return self.files.write(path)

    def close(self) -> None:
        """End autosaving: compact the journal into the autosave file (write the whole file
        atomically, the workflow now included, and remove the journal) and release it. Call
        it on exit; idempotent. A session that never autosaved writes nothing; later steps
        autosave again."""
        self.files.close()

    def saved(self) -> SavedSession:
        """The session as a `persistence.SavedSession` value."""
        return self.document.saved()

    def load(self, path: str | os.PathLike[str]) -> None:
        """Replace the document and history by a session file's. The file is read and
        checked against this session's scene completely first: a damaged or foreign file
        raises `SessionFileError` (an InputError) and leaves the session as it was."""
        from squidgets3d.persistence import check_against_scene, read_session_file

        saved = read_session_file(path)  # with the steps of an autosave journal beside it
        check_against_scene(saved, self.scene)  # the scene's name, nq, joints, constraints
        if saved.journal is not None:
            log.info("%s", saved.journal.describe())
        self.files.forget_journal()  # the next autosave writes the loaded session whole
        self.drags.drag = None
        self.ws.picked.clear()
        self.document.workflow = saved.workflow
        self.document.history = History.from_entries(saved.done, saved.undone)
        self.ws.restore(saved.state)  # a new board: the curves follow

    # ----------------------------------------------------------------- the curves
    @property
    def curves(self) -> list[SquidgetCurve]:
        """The selectable curves, in the order records and matches index them (`shown`)."""
        return self.shown.curves

    @property
    def curve_set(self) -> CurveSet:
        return self.shown.curve_set

    @property
    def curve_eye(self) -> np.ndarray | None:
        """[m] the eye the abstraction curves shown were made for (None: not made yet)."""
        return self.shown.curve_eye

    @property
    def curve_updates(self) -> int:
        """How many times the abstraction curves were made."""
        return self.shown.updates

    @property
    def eye_threshold(self) -> float:
        return self.shown.eye_threshold

    # ----------------------------------------------------------------- what is going on
    @property
    def selection(self) -> Selection | None:
        """The selection now (None: nothing selected); read it, do not change it."""
        return self.ws.picked.selection

    @property
    def drag(self) -> Drag | None:
        """The select-drag (or chain scrub) in progress, if any; read it, do not change it."""
        return self.drags.drag

    @property
    def drawing(self) -> bool:
        """A stroke is being drawn (by either hand)."""
        return any(b.drawing for b in self._builders.values())

    def stroke_so_far(self, hand: str) -> np.ndarray:
        """(n, 3) [m] the points of the stroke `hand` is drawing (none: (0, 3))."""
        return self._builders[hand].current_points()

    @property
    def live_time(self) -> float:
        """[s] event time of the last live match of a stroke being drawn (-inf: none)."""
        return self._live_time

    @property
    def feedback(self) -> Feedback:
        """What a view should draw now."""
        sel, picked = self.ws.picked.selection, self.ws.picked
        return Feedback(
            workflow=self.workflow,
            drawing=self.drawing,
            live_curve=picked.live[0] if picked.live else None,
            live_energy=picked.live[1] if picked.live else None,
            selected=self.curves[sel.index].name if sel else None,
            alternates=tuple(self.curves[m.index].name for m in sel.alternates) if sel else (),
            nothing_selected=picked.nothing,
            dragging=self.drags.drag is not None,
            grabbed=self.canvas_grab.canvas,
        )

    def fit_without(self, record: EditRecord) -> tuple[tuple[str, float], ...]:
        """For a one-stroke edit that did not converge: (constraint, largest fit error [m]
        with it switched off alone) per enabled constraint (`StrokeSteps.fit_without`). Ask
        right after the edit, while the same constraints are enabled."""
        return self.strokes.fit_without(record)

    # ----------------------------------------------------------------- chains
    def chain_pose(
        self, chain: str, parameter: float, base: np.ndarray | None = None
    ) -> np.ndarray:
        """(nq,) the blend of a chain at `parameter` in [0, 1] on `base` (default: the pose
        now), before the constraints (`BookmarkSteps.chain_pose`)."""
        return self.bookmarks.chain_pose(chain, parameter, base)

    def chain_sequence(
        self, chain: str, *, per_segment: int = 4, duration: float = 2.0
    ) -> list[tuple[str, np.ndarray, float]]:
        """A chain as a timed sequence of poses through the constraints
        (`BookmarkSteps.chain_sequence`): what `replay` exports as keyframes."""
        return self.bookmarks.chain_sequence(chain, per_segment=per_segment, duration=duration)

    # ----------------------------------------------------------------- events
    def feed_all(self, events: Iterable[object]) -> list[EditRecord]:
        """Feed events in order; return every record they produced."""
        out: list[EditRecord] = []
        for event in events:
            out.extend(self.feed(event))
        return out

    def feed(self, event: object) -> list[EditRecord]:
        """Consume one input event; return the records it completed (usually none)."""
        if isinstance(event, ControllerSample):
            if event.hand not in self._builders:
                raise InputError(
                    f"controller {event.hand!r} does not exist in this session; "
                    f"known: {list(self.hands)}"
                )
            return self._controller(event)
        if isinstance(event, HeadSample):
            # The head is one stream: strictly increasing times, as in a recording.
            if self._head_time is not None and event.time <= self._head_time:
                raise InputError(
                    f"head sample at t={event.time} s: time must increase "
                    f"(the previous head sample was at t={self._head_time} s)"
                )
            self._head_time = event.time
            if event.tracking_valid:
                self.shown.tracked_eye = np.array(event.pose.position)
                if self.drags.drag is None and not self.drawing:
                    self.ws.ensure_curves(refresh=True)
            return []
        if isinstance(event, ActionEvent):
            # Actions may share a time but never go backwards.
            if self._action_time is not None and event.time < self._action_time:
                raise InputError(
                    f"action {event.action!r} at t={event.time} s goes backwards "
                    f"(the previous action was at t={self._action_time} s)"
                )
            records = self._action(event.time, event.action, event.argument)
            self._action_time = event.time
            return records
        raise InputError(
            f"expected a ControllerSample, HeadSample or ActionEvent, got {type(event).__name__}"
        )

    def _controller(self, s: ControllerSample) -> list[EditRecord]:
        builder = self._builders[s.hand]
        stroke = builder.feed(s)  # raises (state unchanged) on time going backwards
        squeezed, let_go = self._hands.feed(s)
        out: list[EditRecord] = self._grab_step(s, squeezed, let_go)
        pressed = s.buttons - self._buttons[s.hand]
        self._buttons[s.hand] = s.buttons
        for button in sorted(pressed):
            action = self.button_actions.get(button)
            if action is not None:
                out.extend(self._action(s.time, action, None))
        flick = s.thumbstick[0] > STICK_FLICK and self._stick[s.hand] <= STICK_FLICK
        self._stick[s.hand] = s.thumbstick[0]
        if flick:
            out.extend(self._action(s.time, "redo", None))
        if not self.canvas_grab.owns(s.hand):  # a squeeze on a canvas grabs it, no drag
            out.extend(self.drags.step(s))
        if stroke is not None:
            self.ws.picked.live = None
            out.append(self.strokes.take(stroke))
        elif builder.drawing and s.time - self._live_time >= self.settings.live_interval:
            self._live_time = s.time
            self.strokes.live_match(builder.current_points())
        return out

    def _action(self, time: float, action: str, argument: str | None) -> list[EditRecord]:
        """An action ends a drag or canvas hold in progress first (a constraint toggle
        does not: it applies from the next sample), then runs (`_actions.Actions`)."""
        out = [] if action == "toggle_constraint" else self.drags.end(time) + self._end_grab(time)
        return out + self.actions.run(time, action, argument)

    # ----------------------------------------------------------------- canvas grab
    def _grab_step(self, s: ControllerSample, pressed: bool, released: bool) -> list[EditRecord]:
        """A canvas held in the hands follows them (`_canvas_grab`); let go, one step."""
        selected = self.ws.selected_curve()
        item = board_item(selected.name) if selected is not None else None
        scrubbing = (  # select-drag scrubs a selected chain along its path on its canvas
            self.board.chain(item[1]).canvas
            if self.workflow == "select_drag" and item is not None and item[0] == "chain"
            else None
        )
        step = self.canvas_grab.feed(
            s,
            pressed,
            released,
            self.board,
            self.state,
            drawing=self._builders[s.hand].drawing,
            scrubbing=scrubbing,
        )
        if step.board is not None:  # views draw the board: it follows every sample; the
            self.document.board = step.board  # selectable bookmark curves follow at release
        return self._grab_done(s.time, step)

    def _end_grab(self, time: float) -> list[EditRecord]:
        return self._grab_done(time, self.canvas_grab.end())

    def _grab_done(self, time: float, step: GrabStep) -> list[EditRecord]:
        if step.done is None or step.before is None:
            return []
        self.ws.follow_board()
        self.ws.commit(f"canvas:{step.done}", step.before)
        return [self.ws.record(time, "canvas", subject=step.done)]
