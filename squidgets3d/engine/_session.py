"""`Session`: input events in, selections and pose edits out, through the paper's workflows.

See docs/engine.md. All state changes happen in `feed`; an event that raises `InputError`
leaves the session unchanged (edits made before are kept).
"""

from __future__ import annotations

import itertools
import logging
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.bookmarks import (
    Board,
    Bookmark,
    Canvas,
    Chain,
    blend,
    board_curves,
    board_item,
    canvas_facing,
    closest_parameter,
    with_values,
)
from squidgets3d.curves import CurveSet, SquidgetCurve, abstraction_curves, rig_curves
from squidgets3d.curves._attributes import attribute_joints
from squidgets3d.engine._canvas_gesture import canvas_gesture
from squidgets3d.engine._editor import ConstrainedEditor, DragHandle, Editor, EditOutcome
from squidgets3d.engine._history import History
from squidgets3d.engine._records import EditRecord, Feedback, SolveSummary
from squidgets3d.engine._state import SessionState
from squidgets3d.engine._stroke import Stroke, StrokeBuilder
from squidgets3d.engine._targets import vertex_targets
from squidgets3d.errors import InputError
from squidgets3d.events import HANDS, WORKFLOWS, ActionEvent, ControllerSample, HeadSample
from squidgets3d.matching import CurveMatch, MatchWeights, match_curves
from squidgets3d.solve import PlausibilityReport, plausibility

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
SQUEEZE_PRESS = 0.6
SQUEEZE_RELEASE = 0.4
# Abstraction curves are recomputed when the head has moved this far [m] from the eye they
# were computed for (and no stroke or drag is in progress).
EYE_MOVE_THRESHOLD = 0.10
# Matches considered when picking the selection and its alternates (see Session._distinct).
ALTERNATE_POOL = 12
# A bookmark keeps at most this many points of the stroke it was drawn with.
BOOKMARK_POINTS = 64


@dataclass
class _Selection:
    index: int
    match: CurveMatch
    alternates: list[CurveMatch]
    pending: bool  # one_stroke: selected by a click, the next stroke manipulates it
    applied_edit: bool  # a one-stroke edit was made with this match (next candidate redoes)


@dataclass
class _Drag:
    hand: str
    index: int
    points: np.ndarray  # (v,) dragged vertex indices
    start_points: np.ndarray  # (v, 3) [m] their world positions when the drag began
    start_rot: np.ndarray  # (3, 3) controller orientation when the drag began
    start_pos: np.ndarray  # (3,) [m] controller position when the drag began
    qpos_before: np.ndarray
    handle: DragHandle | None  # None for a chain scrub (each sample restores a blend)
    state_before: SessionState
    last: EditOutcome | None = None
    chain: str | None = None  # scrubbing along this chain's path
    parameter: float = 0.0


def rig_body_attributes(scene: Scene) -> dict[str, list[str]]:
    """Body name -> attribute names, for bodies that carry a whole rig curve of the scene.

    A rig curve whose points all lie on one body says how that body is meant to be moved
    (the axe's `axe_handle`: both arms, the spine and the axe), so the abstraction curves on
    that body (the axe's outlines and edges) get the same attribute set instead of the
    kinematic-tree rule (which gives a carried prop only its own free joint, and the grips
    then hold it still). Several such rig curves on one body: the union, in order.
    """
    out: dict[str, list[str]] = {}
    for spec in scene.definition.rig_curves:
        bodies = {p.body for p in spec.points}
        if len(bodies) == 1:
            names = out.setdefault(bodies.pop(), [])
            names.extend(a for a in spec.attributes if a not in names)
    return out


def default_eye(scene: Scene) -> np.ndarray:
    """(3,) [m] the eye used before any valid head sample: the renderer's default camera
    position (framing everything that moves, from the model's default azimuth/elevation)."""
    from squidgets3d.rendering import default_camera

    return default_camera(scene).eye


def _subsample(points: np.ndarray, k: int) -> np.ndarray:
    """At most k rows of points, evenly by index, keeping both ends (deterministic)."""
    if points.shape[0] <= k:
        return points
    return points[np.unique(np.linspace(0, points.shape[0] - 1, k).round().astype(int))]


def _rotation(quat: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def _reindexed(m: CurveMatch, index: int) -> CurveMatch:
    """The same match pointing at curve `index` of a new curve list."""
    return replace(m, index=index)


def _registered() -> tuple[str, ...]:
    import scenes

    return scenes.available()


def _source(scene: Scene) -> str | None:
    return str(scene.source) if scene.source is not None else None


def _click_match(index: int, world: np.ndarray, point: np.ndarray) -> CurveMatch:
    """A one-correspondence match: the nearest point of polyline `world` (k, 3) to `point`."""
    a, b = world[:-1], world[1:]
    ab = b - a
    t = np.clip(
        np.einsum("ij,ij->i", point - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18),
        0.0,
        1.0,
    )
    near = a + t[:, None] * ab
    i = int(np.argmin(np.linalg.norm(near - point, axis=1)))
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(ab, axis=1))])
    param = cum[i] + t[i] * np.linalg.norm(ab[i])
    transform = np.eye(4)
    transform[:3, 3] = point - near[i]
    return CurveMatch(
        index,
        float(np.linalg.norm(point - near[i])),
        0.0,
        np.array([param]),
        np.zeros(1),
        near[i][None, :].copy(),
        np.array(point, dtype=float)[None, :],
        transform,
        click=True,
    )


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
        autosave: a session file (docs/session-format.md) rewritten atomically after every
            change of the document (edit, bookmark, toggle, undo, redo), so a crash loses at
            most the step in progress.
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
    ) -> None:
        if workflow not in WORKFLOWS:
            raise InputError(f"unknown workflow {workflow!r}; known: {list(WORKFLOWS)}")
        self.scene = scene
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = scene.data
        self._fixed = curves is not None
        self._abstraction = bool(abstraction) and curves is None
        self.board: Board = (
            board
            if board is not None
            else Board.from_canvases(Canvas.from_spec(c) for c in scene.definition.canvases)
        )
        self.autosave: Path | None = Path(autosave) if autosave is not None else None
        self._rig = list(curves) if curves is not None else list(rig_curves(scene))
        self._set_curves(self._rig)
        self._attribute_overrides = rig_body_attributes(scene)
        unknown = sorted(set(hands).difference(HANDS))
        if unknown or not hands:
            raise InputError(f"hands: unknown {unknown}; known: {list(HANDS)}")
        for button, action in button_actions.items():
            if action not in (*DEFAULT_BUTTON_ACTIONS.values(), "redo"):
                raise InputError(f"button {button!r}: unknown action {action!r}")
        if not (eye_threshold > 0.0 and math.isfinite(eye_threshold)):
            raise InputError(f"eye_threshold: expected a positive number [m], got {eye_threshold}")
        if not (hold_seconds >= 0.0 and math.isfinite(hold_seconds)):
            raise InputError(f"hold_seconds: expected >= 0 [s], got {hold_seconds}")
        self.workflow = workflow
        self.editor: Editor = editor if editor is not None else ConstrainedEditor()
        self.hands = tuple(hands)
        self.button_actions = dict(button_actions)
        self.n_alternates = int(alternates)
        self.live_interval = float(live_interval)
        self.stroke_points = int(stroke_points)
        self.live_points = int(live_points)
        self.eye_threshold = float(eye_threshold)
        self.hold_seconds = float(hold_seconds)
        self.history = History()
        self.records: list[EditRecord] = []
        self._head_time: float | None = None
        self._action_time: float | None = None
        # Constraints the scene declares off (axis locks to switch on) start disabled.
        self.disabled_constraints: frozenset[str] = frozenset(
            c.name for c in scene.definition.default_constraints if not c.enabled
        )
        self._constraint_names = tuple(c.name for c in scene.definition.default_constraints)
        self._builders = {h: StrokeBuilder(h) for h in self.hands}
        self._buttons = {h: frozenset[str]() for h in self.hands}
        self._stick = dict.fromkeys(self.hands, 0.0)
        self._eye: np.ndarray | None = None
        if eye is not None:
            e = np.asarray(eye, dtype=float)
            if e.shape != (3,) or not np.all(np.isfinite(e)):
                raise InputError(f"eye: expected 3 finite numbers [m], got {eye!r}")
            self._default_eye: np.ndarray | None = e
        else:
            self._default_eye = None
        self.curve_eye: np.ndarray | None = None  # eye the abstraction curves were made for
        self.curve_updates = 0  # how many times the abstraction curves were computed
        self._selection: _Selection | None = None
        self._drag: _Drag | None = None
        self._nothing = False
        self._live: tuple[str, float] | None = None
        self._live_time = -math.inf
        mujoco.mj_kinematics(self.model, self.data)

    # ----------------------------------------------------------------- curves
    def _set_curves(self, base: Sequence[SquidgetCurve]) -> None:
        """Selectable curves: `base` (abstraction and rig curves), then the board's
        bookmarks and chain paths on visible canvases."""
        curves = [*base, *board_curves(self.board, self.model)]
        names = [c.name for c in curves]
        if not curves or len(set(names)) != len(names):
            raise InputError(f"curves: need at least one, with unique names; got {names}")
        self._base_curves = list(base)
        self.curves: list[SquidgetCurve] = curves
        self.curve_set = CurveSet(self.curves)
        self._closed = [c.closed for c in self.curves]
        self._bodies = [frozenset(int(b) for b in c.bodies) for c in self.curves]

    def _idle(self) -> bool:
        return self._drag is None and not any(b.drawing for b in self._builders.values())

    def _ensure_curves(self, *, refresh: bool) -> None:
        """Compute the abstraction curves the first time they are needed; with `refresh`,
        recompute them when the eye has moved more than `eye_threshold`."""
        if not self._abstraction:
            return
        eye = self._eye if self._eye is not None else self._default_eye
        if eye is None:
            eye = self._default_eye = default_eye(self.scene)
        if self.curve_eye is not None and (
            not refresh or float(np.linalg.norm(eye - self.curve_eye)) <= self.eye_threshold
        ):
            return
        mujoco.mj_kinematics(self.model, self.data)
        new = [
            *abstraction_curves(self.scene, eye, attributes=self._attribute_overrides),
            *self._rig,
        ]
        self._replace_curves(new)
        self.curve_eye = np.array(eye)
        self.curve_updates += 1
        log.debug("abstraction curves for eye %s: %d curves", eye.tolist(), len(new))

    def _replace_curves(self, base: list[SquidgetCurve]) -> None:
        """New base curves (or a changed board), keeping the selection and its alternates
        valid by name; a selected curve that is gone stays selectable until deselected,
        unless it was a bookmark or chain that no longer exists (then nothing is selected)."""
        old = self.curves
        sel = self._selection
        kept = old[sel.index] if sel is not None else None
        if kept is not None and board_item(kept.name) is not None:
            if kept.name not in {c.name for c in board_curves(self.board, self.model)}:
                self._selection, sel, kept = None, None, None
        if kept is not None and kept.name not in {c.name for c in base} | {
            c.name for c in board_curves(self.board, self.model)
        }:
            base = [*base, kept]
        self._set_curves(base)
        if sel is not None and kept is not None:
            names = {c.name: i for i, c in enumerate(self.curves)}
            sel.index = names[kept.name]
            sel.match = _reindexed(sel.match, sel.index)
            sel.alternates = [
                _reindexed(a, names[old[a.index].name])
                for a in sel.alternates
                if old[a.index].name in names
            ]

    # ----------------------------------------------------------------- public
    @property
    def qpos(self) -> np.ndarray:
        """(nq,) a copy of the current pose."""
        return self.data.qpos.copy()

    @property
    def state(self) -> SessionState:
        """The document now: pose, board and constraint settings (what undo restores)."""
        return SessionState(self.data.qpos, self.board, self.disabled_constraints)

    def _commit(self, label: str, before: SessionState) -> None:
        """Record the change from `before` to the state now in the history; autosave."""
        self.history.push(label, before, self.state)
        self._autosave()

    def _restore_state(self, state: SessionState) -> None:
        """Make `state` the document (undo, redo, load): pose, board, constraints."""
        self.disabled_constraints = state.disabled_constraints
        board_changed = state.board is not self.board
        self.board = state.board
        self._set_pose(np.array(state.qpos))
        if board_changed:
            self._replace_curves(self._base_curves)

    def _set_board(self, board: Board) -> None:
        self.board = board
        self._replace_curves(self._base_curves)

    def _autosave(self) -> None:
        if self.autosave is not None:
            self.save(self.autosave)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the session (scene, workflow, document and whole history) to a session
        file, atomically (docs/session-format.md). Returns the path."""
        from squidgets3d.persistence import write_session_file

        write_session_file(path, self.saved())
        return Path(path)

    def saved(self) -> object:
        """The session as a `persistence.SavedSession` value."""
        from squidgets3d.persistence import SavedSession

        return SavedSession.from_scene(
            self.scene,
            mjcf=None if self.scene.name in _registered() else _source(self.scene),
            workflow=self.workflow,
            state=self.state,
            done=self.history.done,
            undone=self.history.undone,
        )

    def load(self, path: str | os.PathLike[str]) -> None:
        """Replace the document and history by a session file's. The file is read and
        checked against this session's scene completely first: a damaged or foreign file
        raises `SessionFileError` (an InputError) and leaves the session as it was."""
        from squidgets3d.persistence import check_against_scene, read_session_file

        saved = read_session_file(path)
        check_against_scene(saved, self.scene)
        if saved.scene != self.scene.name:
            from squidgets3d.persistence import SessionFileError

            raise SessionFileError(
                f"{path}: field 'scene': the file is for scene {saved.scene!r}, "
                f"this session edits {self.scene.name!r}"
            )
        self._end_drag_silently()
        self._selection, self._nothing, self._live = None, False, None
        self.workflow = saved.workflow
        self.history = History.from_entries(saved.done, saved.undone)
        self._restore_state(saved.state)
        self._replace_curves(self._base_curves)

    def _end_drag_silently(self) -> None:
        self._drag = None

    @property
    def feedback(self) -> Feedback:
        """What a view should draw now."""
        sel = self._selection
        return Feedback(
            workflow=self.workflow,
            drawing=any(b.drawing for b in self._builders.values()),
            live_curve=self._live[0] if self._live else None,
            live_energy=self._live[1] if self._live else None,
            selected=self.curves[sel.index].name if sel else None,
            alternates=tuple(self.curves[m.index].name for m in sel.alternates) if sel else (),
            nothing_selected=self._nothing,
            dragging=self._drag is not None,
        )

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
                self._eye = np.array(event.pose.position)
                if self._idle():
                    self._ensure_curves(refresh=True)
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

    # ---------------------------------------------------------------- controller
    def _controller(self, s: ControllerSample) -> list[EditRecord]:
        builder = self._builders[s.hand]
        stroke = builder.feed(s)  # raises (state unchanged) on time going backwards
        out: list[EditRecord] = []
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
        out.extend(self._drag_step(s))
        if stroke is not None:
            self._live = None
            out.extend(self._stroke(stroke))
        elif builder.drawing and s.time - self._live_time >= self.live_interval:
            self._live_time = s.time
            self._live_match(builder.current_points())
        return out

    def _weights(self, preset: str) -> MatchWeights:
        return MatchWeights.preset(preset)  # type: ignore[arg-type]

    def _match(self, points: np.ndarray, preset: str, top_k: int) -> list[CurveMatch]:
        """Best `top_k` matches of points (n, 3) [m] against every curve at the current pose."""
        self._ensure_curves(refresh=False)
        curves = self.curve_set.world_points_each(self.data)
        return match_curves(
            points,
            curves,
            closed=self._closed,
            weights=self._weights(preset),
            eye=self._eye,
            top_k=top_k,
        )

    def _live_match(self, points: np.ndarray) -> None:
        if points.shape[0] == 0:
            return
        preset = "one_stroke" if self.workflow == "one_stroke" else "select"
        found = self._match(_subsample(points, self.live_points), preset, top_k=1)
        self._live = (self.curves[found[0].index].name, found[0].energy) if found else None

    # ---------------------------------------------------------------- strokes
    def _stroke(self, stroke: Stroke) -> list[EditRecord]:
        # the stroke was drawn over the curves shown while drawing: match those; a head that
        # moved meanwhile updates them at its next sample
        canvas = self._canvas_taking(stroke.points)
        if canvas is not None:  # drawn on a canvas: a bookmark gesture (docs/bookmarks.md)
            return [self._canvas_stroke(stroke, canvas)]
        sel = self._selection
        if self.workflow == "one_stroke":
            if sel is not None and sel.pending:
                self._selection = None
                return [self._manipulate(stroke, sel.index)]
            return [self._select(stroke, "one_stroke", edit=not stroke.click)]
        if self.workflow == "select_manipulate" and sel is not None:
            return [self._manipulate(stroke, sel.index)]
        return [self._select(stroke, "select", edit=False)]

    def _select(self, stroke: Stroke, preset: str, *, edit: bool) -> EditRecord:
        points = _subsample(stroke.points, self.stroke_points)
        found = self._distinct(self._match(points, preset, top_k=ALTERNATE_POOL))
        q = self.qpos
        if not found:
            self._selection, self._nothing = None, True
            return self._record(stroke.times[-1], "nothing_selected", stroke, None, q, q, None)
        self._nothing = False
        best, rest = found[0], list(found[1:])
        pending = self.workflow == "one_stroke" and not edit
        self._selection = _Selection(best.index, best, rest, pending, applied_edit=edit)
        if self.curves[best.index].kind == "bookmark":  # selecting a bookmark restores it
            self._selection.pending = False
            if not edit and board_item(self.curves[best.index].name)[0] == "chain":  # type: ignore[index]
                return self._record(stroke.times[-1], "select", stroke, best, q, q, None)
            return self._activate(stroke.times[-1], stroke, best)
        if not edit:
            return self._record(stroke.times[-1], "select", stroke, best, q, q, None)
        return self._apply(stroke.times[-1], "one_stroke", stroke, best)

    def _distinct(self, found: list[CurveMatch]) -> list[CurveMatch]:
        """The best match, then alternates on other parts of the scene: a match whose bodies
        overlap those of a better one already kept is dropped (a shank's outline is no real
        alternative to the leg's rig curve), up to `alternates` of them."""
        kept: list[CurveMatch] = []
        covered: set[int] = set()
        for m in found:
            bodies = self._bodies[m.index]
            if kept and bodies & covered:
                continue
            kept.append(m)
            covered |= bodies
            if len(kept) > self.n_alternates:
                break
        return kept

    def _manipulate(self, stroke: Stroke, index: int) -> EditRecord:
        points = _subsample(stroke.points, self.stroke_points)
        curve = self.curves[index]
        world = curve.world_points(self.data)
        if curve.kind == "bookmark":  # a chain: the pose where the stroke ends along it
            return self._activate(stroke.times[-1], stroke, _click_match(index, world, points[-1]))
        if stroke.click:  # a click moves the curve's nearest point onto the click point
            return self._apply(
                stroke.times[-1],
                "manipulate",
                stroke,
                _click_match(index, world, points.mean(axis=0)),
            )
        found = match_curves(
            points,
            [world],
            closed=[curve.closed],
            weights=self._weights("manipulate"),
            eye=self._eye,
            max_energy=math.inf,
        )
        if not found:
            q = self.qpos
            return self._record(stroke.times[-1], "nothing_selected", stroke, None, q, q, None)
        f = found[0]
        match = CurveMatch(
            index,
            f.energy,
            f.coverage,
            np.array(f.curve_params),
            np.array(f.stroke_params),
            np.array(f.curve_points),
            np.array(f.stroke_points),
            np.array(f.transform),
            f.terms,
            f.click,
        )
        return self._apply(stroke.times[-1], "manipulate", stroke, match)

    def _apply(self, time: float, kind: str, stroke: Stroke | None, m: CurveMatch) -> EditRecord:
        curve = self.curves[m.index]
        if curve.kind == "bookmark":  # bookmarks and chains restore poses, they do not move
            return self._activate(time, stroke, m)
        state = self.state
        before = self.qpos
        points, targets = vertex_targets(
            curve.world_points(self.data),
            curve.closed,
            m.curve_params,
            m.curve_points,
            m.stroke_points,
        )
        outcome = self.editor.edit(
            self.scene,
            before,
            curve,
            points,
            targets,
            disabled_constraints=self.disabled_constraints,
        )
        self._set_pose(outcome.qpos)
        self._commit(f"{kind}:{curve.name}", state)
        return self._record(time, kind, stroke, m, before, self.qpos, outcome, len(points))

    def _report(self, before: np.ndarray, after: np.ndarray) -> PlausibilityReport:
        return plausibility(self.scene, after, reference=before, hold_seconds=self.hold_seconds)

    def _record(
        self,
        time: float,
        kind: str,
        stroke: Stroke | None,
        m: CurveMatch | None,
        before: np.ndarray,
        after: np.ndarray,
        outcome: EditOutcome | None,
        points: int = 0,
        *,
        subject: str | None = None,
        curve: str | None = None,
    ) -> EditRecord:
        sel = self._selection
        alternates = (
            tuple((self.curves[a.index].name, a.energy) for a in sel.alternates)
            if sel is not None and m is not None and kind not in ("manipulate", "restore", "scrub")
            else ()
        )
        solve = (
            None
            if outcome is None
            else SolveSummary(
                solver=outcome.solver,
                fit_error=outcome.fit_error,
                converged=outcome.converged,
                violations=outcome.violations,
                fit_max=outcome.fit_max,
                status=outcome.status,
                iterations=outcome.iterations,
                points=points,
            )
        )
        record = EditRecord(
            time=float(time),
            workflow=self.workflow,
            kind=kind,
            stroke=stroke,
            curve=self.curves[m.index].name if m is not None else curve,
            energy=m.energy if m is not None else None,
            alternates=alternates,
            solve=solve,
            qpos_before=before,
            qpos_after=after,
            plausibility=self._report(before, after) if outcome is not None else None,
            subject=subject,
        )
        self.records.append(record)
        log.debug("%s %s %s", kind, record.curve, record.energy)
        return record

    def _set_pose(self, qpos: np.ndarray) -> None:
        self.data.qpos[:] = qpos
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- bookmarks
    def _canvas_taking(self, points: np.ndarray) -> Canvas | None:
        """The visible canvas a stroke is drawn on (the nearest, if several), or None."""
        taking = [c for c in self.board.visible_canvases() if c.takes(points)]
        if not taking:
            return None
        return min(taking, key=lambda c: float(np.mean(np.abs(c.plane_coords(points)[1]))))

    def _canvas_stroke(self, stroke: Stroke, canvas: Canvas) -> EditRecord:
        points = _subsample(stroke.points, self.stroke_points)
        time = stroke.times[-1]
        gesture = canvas_gesture(
            self.board,
            canvas,
            points,
            click=stroke.click,
            model=self.model,
            eye=self._eye,
            weights=self._weights("select"),
        )
        q = self.qpos
        if gesture is None:
            self._nothing = True
            return self._record(time, "nothing_selected", stroke, None, q, q, None)
        self._nothing = False
        if gesture.kind == "bookmark":
            assert gesture.points is not None
            return self._new_bookmark(time, stroke, canvas, gesture.points)
        if gesture.kind == "chain":
            return self._new_chain(time, stroke, canvas, gesture.names)
        if gesture.kind in ("delete_bookmark", "delete_chain"):
            kind = "bookmark" if gesture.kind == "delete_bookmark" else "chain"
            return self._delete(time, stroke, kind, gesture.names[0])
        name = gesture.names[0]
        prefix = "bookmark:" if gesture.kind == "restore" else "chain:"
        index = next(i for i, c in enumerate(self.curves) if c.name == prefix + name)
        match = _click_match(index, self.curves[index].world_points(self.data), points[-1])
        if gesture.energy is not None:
            match = replace(match, energy=gesture.energy, click=False)
        self._selection = _Selection(index, match, [], pending=False, applied_edit=False)
        if gesture.kind == "restore":
            return self._restore_bookmark(time, stroke, name, match)
        assert gesture.parameter is not None
        return self._scrub(time, stroke, name, gesture.parameter, match)

    def _activate(self, time: float, stroke: Stroke | None, m: CurveMatch) -> EditRecord:
        """A bookmark curve was selected or manipulated: restore it, or scrub a chain to
        the stroke's end."""
        item = board_item(self.curves[m.index].name)
        assert item is not None
        if item[0] == "bookmark":
            return self._restore_bookmark(time, stroke, item[1], m)
        end = stroke.points[-1] if stroke is not None else m.stroke_points[-1]
        parameter = closest_parameter(self.board.path(item[1]), np.asarray(end))
        return self._scrub(time, stroke, item[1], parameter, m)

    def _restore_bookmark(
        self, time: float, stroke: Stroke | None, name: str, m: CurveMatch
    ) -> EditRecord:
        bookmark = self.board.bookmark(name)
        state, before = self.state, self.qpos
        target = with_values(self.model, before, bookmark.qpos, bookmark.joints)
        outcome = self.editor.restore(
            self.scene,
            target,
            self.curves[m.index],
            disabled_constraints=self.disabled_constraints,
        )
        self._set_pose(outcome.qpos)
        self._commit(f"restore:{name}", state)
        return self._record(time, "restore", stroke, m, before, self.qpos, outcome, subject=name)

    def chain_pose(
        self, chain: str, parameter: float, base: np.ndarray | None = None
    ) -> np.ndarray:
        """(nq,) the blend of a chain at `parameter` in [0, 1] on `base` (default: the pose
        now), before the constraints: the two bookmarks around it, blended (hinges
        linearly, quaternions by slerp) over the joints both store."""
        point = self.board.chain_point(chain, parameter)
        a, b = self.board.bookmark(point.first), self.board.bookmark(point.second)
        joints = tuple(j for j in a.joints if j in set(b.joints))
        base = self.qpos if base is None else base
        return blend(self.model, base, a.qpos, b.qpos, point.weight, joints)

    def chain_sequence(
        self, chain: str, *, per_segment: int = 4, duration: float = 2.0
    ) -> list[tuple[str, np.ndarray, float]]:
        """A chain as a timed sequence: each stretch between two of its bookmarks split into
        `per_segment` equal steps of the parameter (so every bookmark is a sample), each
        pose the chain's blend on the pose now, through the constraints (as a scrub would
        set it), at time parameter x `duration` [s] (the path's length is its timing);
        named `<chain>@<parameter>`. What `replay` exports as keyframes and tiles as the
        chain's contact sheet."""
        if isinstance(per_segment, bool) or not isinstance(per_segment, int) or per_segment < 1:
            raise InputError(f"per_segment: expected an integer >= 1, got {per_segment!r}")
        if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
            raise InputError(f"duration: expected a number of seconds > 0, got {duration!r}")
        marks = self.board.bookmark_parameters(chain)  # unknown chain: InputError
        params = [float(marks[0])]
        for a, b in itertools.pairwise(marks):
            params += [float(a + (b - a) * k / per_segment) for k in range(1, per_segment)]
            params.append(float(b))
        base = self.qpos
        return [
            (f"{chain}@{p:.3f}", self._chain_restore(chain, p, base).qpos, p * float(duration))
            for p in params
        ]

    def _chain_restore(self, chain: str, parameter: float, base: np.ndarray) -> EditOutcome:
        curve = next(c for c in self.curves if c.name == f"chain:{chain}")
        return self.editor.restore(
            self.scene,
            self.chain_pose(chain, parameter, base),
            curve,
            disabled_constraints=self.disabled_constraints,
        )

    def _scrub(
        self,
        time: float,
        stroke: Stroke | None,
        name: str,
        parameter: float,
        m: CurveMatch | None,
    ) -> EditRecord:
        state, before = self.state, self.qpos
        outcome = self._chain_restore(name, parameter, before)
        self._set_pose(outcome.qpos)
        chain = self.board.chain(name)
        self._set_board(self.board.with_chain(replace(chain, parameter=parameter)))
        self._commit(f"scrub:{name}", state)
        return self._record(
            time,
            "scrub",
            stroke,
            m,
            before,
            self.qpos,
            outcome,
            subject=name,
            curve=f"chain:{name}",
        )

    def _canvas_joints(self, canvas: Canvas) -> tuple[str, ...]:
        ids = sorted(attribute_joints(self.scene, canvas.attributes))
        return tuple(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ids)

    def _new_bookmark(
        self, time: float, stroke: Stroke, canvas: Canvas, points: np.ndarray
    ) -> EditRecord:
        state, q = self.state, self.qpos
        name = self.board.new_name("bookmark")
        bookmark = Bookmark(
            name, canvas.name, _subsample(points, BOOKMARK_POINTS), q, self._canvas_joints(canvas)
        )
        self._set_board(self.board.with_bookmark(bookmark))
        self._commit(f"bookmark:{name}", state)
        self._selection = None
        return self._record(
            time, "bookmark", stroke, None, q, q, None, subject=name, curve=f"bookmark:{name}"
        )

    def _new_chain(
        self, time: float, stroke: Stroke, canvas: Canvas, names: tuple[str, ...]
    ) -> EditRecord:
        state, q = self.state, self.qpos
        name = self.board.new_name("chain")
        self._set_board(self.board.with_chain(Chain(name, canvas.name, names)))
        self._commit(f"chain:{name}", state)
        index = next(i for i, c in enumerate(self.curves) if c.name == f"chain:{name}")
        match = _click_match(index, self.curves[index].world_points(self.data), stroke.points[-1])
        self._selection = _Selection(index, match, [], pending=False, applied_edit=False)
        return self._record(
            time, "chain", stroke, None, q, q, None, subject=name, curve=f"chain:{name}"
        )

    def _delete(self, time: float, stroke: Stroke | None, kind: str, name: str) -> EditRecord:
        state, q = self.state, self.qpos
        board = (
            self.board.without_bookmark(name)
            if kind == "bookmark"
            else self.board.without_chain(name)
        )  # an unknown name raises InputError, nothing changed
        self._set_board(board)
        self._commit(f"delete:{name}", state)
        return self._record(
            time, "delete", stroke, None, q, q, None, subject=name, curve=f"{kind}:{name}"
        )

    def _new_canvas(self, time: float) -> EditRecord:
        sel = self._selection
        if sel is None or self.curves[sel.index].kind == "bookmark":
            raise InputError(
                "new_canvas: select a curve first; the canvas stores that curve's attributes"
            )
        curve = self.curves[sel.index]
        eye = self._eye if self._eye is not None else self._default_eye
        if eye is None:
            eye = self._default_eye = default_eye(self.scene)
        state, q = self.state, self.qpos
        name = self.board.new_name("canvas")
        canvas = canvas_facing(
            name, eye, curve.world_points(self.data).mean(axis=0), tuple(curve.joint_names)
        )
        self._set_board(self.board.with_canvas(canvas))
        self._commit(f"canvas:{name}", state)
        return self._record(time, "canvas", None, None, q, q, None, subject=name)

    # ---------------------------------------------------------------- drag
    def _drag_step(self, s: ControllerSample) -> list[EditRecord]:
        drag = self._drag
        if drag is not None and drag.hand == s.hand and s.squeeze <= SQUEEZE_RELEASE:
            return self._end_drag(s.time)
        pose = s.grip_pose or s.pose
        if drag is None:
            sel = self._selection
            if (
                self.workflow == "select_drag"
                and sel is not None
                and s.squeeze >= SQUEEZE_PRESS
                and s.tracking_valid
                and not self._builders[s.hand].drawing
            ):
                self._drag = self._start_drag(s.hand, sel, pose)
            return []
        if drag.hand != s.hand or not s.tracking_valid:
            return []
        if drag.chain is not None:  # scrub: the controller's nearest point on the path
            path = self.board.path(drag.chain)
            drag.parameter = closest_parameter(path, np.asarray(pose.position))
            drag.last = self._chain_restore(drag.chain, drag.parameter, drag.qpos_before)
        else:
            assert drag.handle is not None
            rot = _rotation(pose.orientation) @ drag.start_rot.T
            targets = (drag.start_points - drag.start_pos) @ rot.T + np.asarray(pose.position)
            drag.last = drag.handle.update(targets)
        self._set_pose(drag.last.qpos)
        return []

    def _start_drag(self, hand: str, sel: _Selection, pose: object) -> _Drag | None:
        curve = self.curves[sel.index]
        item = board_item(curve.name) if curve.kind == "bookmark" else None
        position = np.array(pose.position)  # type: ignore[attr-defined]
        rotation = _rotation(pose.orientation)  # type: ignore[attr-defined]
        if item is not None:
            if item[0] != "chain":  # a discrete bookmark has nothing to drag
                return None
            return _Drag(
                hand,
                sel.index,
                np.zeros(0, dtype=int),
                np.zeros((0, 3)),
                rotation,
                position,
                self.qpos,
                None,
                self.state,
                chain=item[1],
                parameter=self.board.chain(item[1]).parameter,
            )
        world = curve.world_points(self.data)
        m = sel.match
        points, _ = vertex_targets(
            world, curve.closed, m.curve_params, m.curve_points, m.curve_points
        )
        handle = self.editor.start_drag(
            self.scene,
            self.qpos,
            curve,
            points,
            disabled_constraints=self.disabled_constraints,
        )
        return _Drag(
            hand,
            sel.index,
            points,
            world[points].copy(),
            rotation,
            position,
            self.qpos,
            handle,
            self.state,
        )

    def _end_drag(self, time: float) -> list[EditRecord]:
        drag, self._drag = self._drag, None
        if drag is None or drag.last is None:
            return []
        if drag.chain is not None:
            chain = self.board.chain(drag.chain)
            self._set_board(self.board.with_chain(replace(chain, parameter=drag.parameter)))
            self._commit(f"scrub:{chain.name}", drag.state_before)
            sel = self._selection
            match = sel.match if sel is not None else None
            return [
                self._record(
                    time,
                    "scrub",
                    None,
                    match,
                    drag.qpos_before,
                    self.qpos,
                    drag.last,
                    subject=chain.name,
                )
            ]
        self._commit(f"drag:{self.curves[drag.index].name}", drag.state_before)
        sel = self._selection
        match = sel.match if sel is not None else None
        return [
            self._record(
                time,
                "drag",
                None,
                match,
                drag.qpos_before,
                self.qpos,
                drag.last,
                len(drag.points),
            )
        ]

    # ---------------------------------------------------------------- actions
    def _action(self, time: float, action: str, argument: str | None) -> list[EditRecord]:
        out = self._end_drag(time) if action != "toggle_constraint" else []
        q = self.qpos
        if action in ("set_workflow", "cycle_workflow"):
            if action == "cycle_workflow":
                argument = WORKFLOWS[(WORKFLOWS.index(self.workflow) + 1) % len(WORKFLOWS)]
            if argument not in WORKFLOWS:
                raise InputError(f"unknown workflow {argument!r}; known: {list(WORKFLOWS)}")
            self.workflow, self._selection, self._nothing = argument, None, False
        elif action == "deselect":
            self._selection, self._nothing = None, False
        elif action in ("undo", "redo"):
            entry = self.history.undo() if action == "undo" else self.history.redo()
            if entry is not None:
                self._selection = None
                self._restore_state(entry.before if action == "undo" else entry.after)
                self._autosave()
                out.append(
                    self._record(time, action, None, None, q, self.qpos, None, subject=entry.label)
                )
        elif action == "next_candidate":
            out.extend(self._next_candidate(time))
        elif action == "toggle_constraint":
            if argument not in self._constraint_names:
                raise InputError(
                    f"unknown constraint {argument!r}; known: {list(self._constraint_names)}"
                )
            before = self.state
            self.disabled_constraints = self.disabled_constraints ^ {argument}
            self._commit(f"constraint:{argument}", before)
            out.append(self._record(time, "constraint", None, None, q, q, None, subject=argument))
        elif action == "toggle_canvas":
            canvas = self.board.canvas(str(argument))
            before = self.state
            self._set_board(self.board.with_canvas(canvas.with_visible(not canvas.visible)))
            self._commit(f"canvas:{canvas.name}", before)
            out.append(self._record(time, "canvas", None, None, q, q, None, subject=canvas.name))
        elif action == "set_keyframe":
            if argument not in self.scene.keyframe_names:
                raise InputError(
                    f"unknown keyframe {argument!r}; known: {list(self.scene.keyframe_names)}"
                )
            target = self.scene.keyframe_qpos(str(argument))
            state = self.state
            self._selection = None
            self._set_pose(target)
            self._commit(f"keyframe:{argument}", state)
            out.append(
                self._record(time, "keyframe", None, None, q, self.qpos, None, subject=argument)
            )
        elif action == "new_canvas":
            out.append(self._new_canvas(time))
        elif action in ("delete_bookmark", "delete_chain"):
            kind = "bookmark" if action == "delete_bookmark" else "chain"
            out.append(self._delete(time, None, kind, str(argument)))
        else:
            raise InputError(f"unknown action {action!r}")
        return out

    def _next_candidate(self, time: float) -> list[EditRecord]:
        sel = self._selection
        if sel is None or not sel.alternates:
            return []
        new = sel.alternates[0]
        sel.alternates = [*sel.alternates[1:], sel.match]
        sel.index, sel.match = new.index, new
        if not sel.applied_edit:
            q = self.qpos
            return [self._record(time, "select", None, new, q, q, None)]
        entry = self.history.undo()
        if entry is not None:
            self._restore_state(entry.before)
        return [self._apply(time, "correction", self.records[-1].stroke, new)]
