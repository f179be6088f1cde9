"""`Session`: input events in, selections and pose edits out, through the paper's workflows.

See docs/engine.md. All state changes happen in `feed`; an event that raises `InputError`
leaves the session unchanged (edits made before are kept).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine._editor import (
    Editor,
    EditOutcome,
    LeastSquaresEditor,
    curve_point_weights,
    points_at,
)
from squidgets3d.engine._history import History
from squidgets3d.engine._records import EditRecord, Feedback, SolveSummary
from squidgets3d.engine._rig_adapter import scene_rig_curves
from squidgets3d.engine._stroke import Stroke, StrokeBuilder
from squidgets3d.errors import InputError
from squidgets3d.events import HANDS, WORKFLOWS, ActionEvent, ControllerSample, HeadSample
from squidgets3d.matching import CurveMatch, MatchWeights, match_curves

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
    idx: np.ndarray
    frac: np.ndarray
    start_points: np.ndarray
    start_rot: np.ndarray
    start_pos: np.ndarray
    qpos_before: np.ndarray
    last: EditOutcome | None = None


def _subsample(points: np.ndarray, k: int) -> np.ndarray:
    """At most k rows of points, evenly by index, keeping both ends (deterministic)."""
    if points.shape[0] <= k:
        return points
    return points[np.unique(np.linspace(0, points.shape[0] - 1, k).round().astype(int))]


def _rotation(quat: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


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
        editor: applies edits (default: `LeastSquaresEditor`, an unconstrained stand-in).
        curves: the selectable curves (default: the scene's rig curves).
        hands: the controllers that exist; samples of other hands are an InputError.
        button_actions: button name -> action (default `DEFAULT_BUTTON_ACTIONS`).
        alternates: how many next-best matches to keep for "next candidate".
        live_interval: [s] of event time between live-match updates while drawing.
        stroke_points / live_points: strokes are subsampled to this many points for
            matching (the recorded stroke keeps every sample).
    """

    def __init__(
        self,
        scene: object,
        *,
        workflow: str = "one_stroke",
        editor: Editor | None = None,
        curves: Sequence[SquidgetCurve] | None = None,
        hands: Sequence[str] = HANDS,
        button_actions: Mapping[str, str] = DEFAULT_BUTTON_ACTIONS,
        alternates: int = 3,
        live_interval: float = 1.0 / 30.0,
        stroke_points: int = 128,
        live_points: int = 16,
    ) -> None:
        if workflow not in WORKFLOWS:
            raise InputError(f"unknown workflow {workflow!r}; known: {list(WORKFLOWS)}")
        self.scene = scene
        self.model: mujoco.MjModel = scene.model  # type: ignore[attr-defined]
        self.data: mujoco.MjData = scene.data  # type: ignore[attr-defined]
        self.curves = list(curves) if curves is not None else scene_rig_curves(scene)
        names = [c.name for c in self.curves]
        if not self.curves or len(set(names)) != len(names):
            raise InputError(f"curves: need at least one, with unique names; got {names}")
        unknown = sorted(set(hands).difference(HANDS))
        if unknown or not hands:
            raise InputError(f"hands: unknown {unknown}; known: {list(HANDS)}")
        for button, action in button_actions.items():
            if action not in (*DEFAULT_BUTTON_ACTIONS.values(), "redo"):
                raise InputError(f"button {button!r}: unknown action {action!r}")
        self.workflow = workflow
        self.editor: Editor = editor if editor is not None else LeastSquaresEditor()
        self.hands = tuple(hands)
        self.button_actions = dict(button_actions)
        self.n_alternates = int(alternates)
        self.live_interval = float(live_interval)
        self.stroke_points = int(stroke_points)
        self.live_points = int(live_points)
        self.history = History()
        self.records: list[EditRecord] = []
        self.disabled_constraints: frozenset[str] = frozenset()
        self._constraint_names = tuple(
            c.name
            for c in getattr(scene.definition, "default_constraints", ())  # type: ignore[attr-defined]
        )
        self._builders = {h: StrokeBuilder(h) for h in self.hands}
        self._buttons = {h: frozenset[str]() for h in self.hands}
        self._stick = dict.fromkeys(self.hands, 0.0)
        self._eye: np.ndarray | None = None
        self._selection: _Selection | None = None
        self._drag: _Drag | None = None
        self._nothing = False
        self._live: tuple[str, float] | None = None
        self._live_time = -math.inf
        mujoco.mj_kinematics(self.model, self.data)

    # ----------------------------------------------------------------- public
    @property
    def qpos(self) -> np.ndarray:
        """(nq,) a copy of the current pose."""
        return self.data.qpos.copy()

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
            if event.tracking_valid:
                self._eye = np.array(event.pose.position)
            return []
        if isinstance(event, ActionEvent):
            return self._action(event.time, event.action, event.argument)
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

    def _match(self, points: np.ndarray, preset: str, **kw: object) -> list[CurveMatch]:
        curves = [c.world_points(self.data) for c in self.curves]
        closed = [c.closed for c in self.curves]
        return match_curves(
            points, curves, closed=closed, weights=self._weights(preset), eye=self._eye, **kw
        )  # type: ignore[arg-type]

    def _live_match(self, points: np.ndarray) -> None:
        if points.shape[0] == 0:
            return
        preset = "one_stroke" if self.workflow == "one_stroke" else "select"
        found = self._match(_subsample(points, self.live_points), preset, top_k=1)
        self._live = (self.curves[found[0].index].name, found[0].energy) if found else None

    # ---------------------------------------------------------------- strokes
    def _stroke(self, stroke: Stroke) -> list[EditRecord]:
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
        found = self._match(points, preset, top_k=1 + self.n_alternates)
        q = self.qpos
        if not found:
            self._selection, self._nothing = None, True
            return self._record(stroke.times[-1], "nothing_selected", stroke, None, q, q, None)
        self._nothing = False
        best, rest = found[0], list(found[1:])
        pending = self.workflow == "one_stroke" and not edit
        self._selection = _Selection(best.index, best, rest, pending, applied_edit=edit)
        if not edit:
            return self._record(stroke.times[-1], "select", stroke, best, q, q, None)
        return self._apply(stroke.times[-1], "one_stroke", stroke, best)

    def _manipulate(self, stroke: Stroke, index: int) -> EditRecord:
        points = _subsample(stroke.points, self.stroke_points)
        curve = self.curves[index]
        world = curve.world_points(self.data)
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
        before = self.qpos
        outcome = self.editor(
            self.model,
            before,
            self.curves[m.index],
            np.asarray(m.curve_params),
            np.asarray(m.stroke_points),
            disabled_constraints=self.disabled_constraints,
        )
        self._set_pose(outcome.qpos)
        self.history.push(f"{kind}:{self.curves[m.index].name}", before, self.qpos)
        return self._record(time, kind, stroke, m, before, self.qpos, outcome)

    def _record(
        self,
        time: float,
        kind: str,
        stroke: Stroke | None,
        m: CurveMatch | None,
        before: np.ndarray,
        after: np.ndarray,
        outcome: EditOutcome | None,
    ) -> EditRecord:
        sel = self._selection
        alternates = (
            tuple((self.curves[a.index].name, a.energy) for a in sel.alternates)
            if sel is not None and m is not None and kind != "manipulate"
            else ()
        )
        solve = (
            None
            if outcome is None
            else SolveSummary(
                outcome.solver, outcome.fit_error, outcome.converged, outcome.violations
            )
        )
        record = EditRecord(
            time=float(time),
            workflow=self.workflow,
            kind=kind,
            stroke=stroke,
            curve=self.curves[m.index].name if m is not None else None,
            energy=m.energy if m is not None else None,
            alternates=alternates,
            solve=solve,
            qpos_before=before,
            qpos_after=after,
        )
        self.records.append(record)
        log.debug("%s %s %s", kind, record.curve, record.energy)
        return record

    def _set_pose(self, qpos: np.ndarray) -> None:
        self.data.qpos[:] = qpos
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- drag
    def _drag_step(self, s: ControllerSample) -> list[EditRecord]:
        drag = self._drag
        if drag is not None and drag.hand == s.hand and s.squeeze <= SQUEEZE_RELEASE:
            return self._end_drag(s.time)
        pose = s.grip_pose or s.pose
        if drag is None:
            if (
                self.workflow == "select_drag"
                and self._selection is not None
                and s.squeeze >= SQUEEZE_PRESS
                and s.tracking_valid
                and not self._builders[s.hand].drawing
            ):
                idx, frac = curve_point_weights(
                    self.curves[self._selection.index],
                    self.data,
                    self._selection.match.curve_params,
                )
                curve = self.curves[self._selection.index]
                self._drag = _Drag(
                    s.hand,
                    self._selection.index,
                    idx,
                    frac,
                    points_at(curve, self.data, idx, frac),
                    _rotation(pose.orientation),
                    np.array(pose.position),
                    self.qpos,
                )
            return []
        if drag.hand != s.hand or not s.tracking_valid:
            return []
        rot = _rotation(pose.orientation) @ drag.start_rot.T
        targets = (drag.start_points - drag.start_pos) @ rot.T + np.asarray(pose.position)
        curve = self.curves[drag.index]
        params = self._params(curve, drag.idx, drag.frac)
        drag.last = self.editor(
            self.model,
            self.qpos,
            curve,
            params,
            targets,
            disabled_constraints=self.disabled_constraints,
        )
        self._set_pose(drag.last.qpos)
        return []

    def _params(self, curve: SquidgetCurve, idx: np.ndarray, frac: np.ndarray) -> np.ndarray:
        pts = curve.world_points(self.data)
        if curve.closed:
            pts = np.vstack([pts, pts[:1]])
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        return cum[idx] + frac * seg[idx]

    def _end_drag(self, time: float) -> list[EditRecord]:
        drag, self._drag = self._drag, None
        if drag is None or drag.last is None:
            return []
        sel = self._selection
        self.history.push(f"drag:{self.curves[drag.index].name}", drag.qpos_before, self.qpos)
        match = sel.match if sel is not None else None
        return [self._record(time, "drag", None, match, drag.qpos_before, self.qpos, drag.last)]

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
                self._set_pose(entry.before if action == "undo" else entry.after)
                self._selection = None
                out.append(self._record(time, action, None, None, q, self.qpos, None))
        elif action == "next_candidate":
            out.extend(self._next_candidate(time))
        elif action == "toggle_constraint":
            if argument not in self._constraint_names:
                raise InputError(
                    f"unknown constraint {argument!r}; known: {list(self._constraint_names)}"
                )
            self.disabled_constraints = self.disabled_constraints ^ {argument}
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
            self._set_pose(entry.before)
        return [self._apply(time, "correction", self.records[-1].stroke, new)]
