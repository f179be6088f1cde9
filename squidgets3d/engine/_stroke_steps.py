"""The stroke steps of a `Session`: what a finished stroke does in each workflow
(docs/engine.md): select a curve, make a one-stroke edit (chosen by what the edit does,
`_one_stroke`), manipulate the selected curve, or a bookmark gesture on a canvas; and the
"next candidate" correction. A part of the session, on its `Workspace`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from squidgets3d.bookmarks import board_item
from squidgets3d.engine._bookmark_steps import BookmarkSteps
from squidgets3d.engine._one_stroke import (
    OneStrokeSearch,
    Trial,
    distinct_edits,
    likeliest,
    rank,
)
from squidgets3d.engine._records import AlternateEdit, EditKind, EditRecord, SelectionReport
from squidgets3d.engine._selection import Selection, click_match, subsample
from squidgets3d.engine._stroke import Stroke
from squidgets3d.engine._synthesis import reaches
from squidgets3d.engine._targets import vertex_targets
from squidgets3d.engine._workspace import Workspace
from squidgets3d.matching import CurveMatch, match_curves

# Matches considered when picking the selection and its alternates (see StrokeSteps.distinct).
ALTERNATE_POOL = 12


class StrokeSteps:
    """Strokes in, selections and pose edits out, by the workflow the document is in."""

    def __init__(self, ws: Workspace, bookmarks: BookmarkSteps) -> None:
        self.ws = ws
        self.bookmarks = bookmarks

    def live_match(self, points: np.ndarray) -> None:
        """The best match of the stroke drawn so far (coarse: `live_points`), for the view."""
        if points.shape[0] == 0:
            return
        ws = self.ws
        preset = "one_stroke" if ws.doc.workflow == "one_stroke" else "select"
        found = ws.match(subsample(points, ws.settings.live_points), preset, top_k=1)
        ws.picked.live = (ws.curves[found[0].index].name, found[0].energy) if found else None

    def take(self, stroke: Stroke) -> EditRecord:
        """A finished stroke. It was drawn over the curves shown while drawing: those are
        matched; a head that moved meanwhile updates them at its next sample."""
        ws = self.ws
        canvas = self.bookmarks.canvas_taking(stroke.points)
        if canvas is not None:  # drawn on a canvas: a bookmark gesture (docs/bookmarks.md)
            return self.bookmarks.canvas_stroke(stroke, canvas)
        sel = ws.picked.selection
        if ws.doc.workflow == "one_stroke":
            if sel is not None and sel.pending:
                ws.picked.selection = None
                return self.manipulate(stroke, sel.index)
            return self.select(stroke, "one_stroke", edit=not stroke.click)
        if ws.doc.workflow == "select_manipulate" and sel is not None:
            return self.manipulate(stroke, sel.index)
        return self.select(stroke, "select", edit=False)

    def select(self, stroke: Stroke, preset: str, *, edit: bool) -> EditRecord:
        ws = self.ws
        time = stroke.times[-1]
        points = subsample(stroke.points, ws.settings.stroke_points)
        if edit:  # a one-stroke edit: chosen by what the edit does (analysis by synthesis)
            pool = ws.match(points, preset, top_k=ALTERNATE_POOL, max_energy=math.inf)
            if pool and ws.curves[pool[0].index].kind != "bookmark":
                return self.synthesized_edit(stroke, points, pool)
            # a bookmark first: select as below, from the same matches under the threshold
            limit = ws.weights(preset).max_energy
            found = self.distinct([m for m in pool if m.energy <= limit])
        else:
            found = self.distinct(ws.match(points, preset, top_k=ALTERNATE_POOL))
        if not found:
            ws.picked.select_nothing()
            return ws.record(time, "nothing_selected", stroke=stroke)
        best, rest = found[0], list(found[1:])
        pending = ws.doc.workflow == "one_stroke" and not edit
        selection = Selection(best.index, best, rest, pending, applied_edit=edit)
        curve = ws.curves[best.index]
        if curve.kind == "bookmark":  # selecting a bookmark restores it
            selection.pending = False
        ws.picked.select(selection)
        if curve.kind == "bookmark":
            item = board_item(curve.name)
            if not edit and item is not None and item[0] == "chain":
                return ws.record(time, "select", stroke=stroke, match=best)
            return self.bookmarks.activate(time, stroke, best)
        if not edit:
            return ws.record(time, "select", stroke=stroke, match=best)
        return self.apply(time, "one_stroke", stroke, best)

    def synthesized_edit(
        self, stroke: Stroke, points: np.ndarray, pool: list[CurveMatch]
    ) -> EditRecord:
        """Apply the one-stroke edit whose solved curve lies on the stroke (the search:
        `_one_stroke.OneStrokeSearch`); nothing is selected when none reaches it, and the
        record then names the constraints that hold the curve the stroke resembles most."""
        ws = self.ws
        time = stroke.times[-1]
        state, before = ws.state, ws.qpos
        search = OneStrokeSearch(
            ws.scene,
            ws.curves,
            ws.editor,
            disabled=ws.doc.disabled_constraints,
            eye=ws.shown.tracked_eye,
            scratch=ws.scratch,
            weights=ws.weights("one_stroke"),
            candidates=ws.settings.synthesis_candidates,
            trial_iters=ws.settings.trial_iters,
        )
        trials = search.trials(points, pool)
        if not trials or not reaches(trials[0].score, points):
            ws.picked.select_nothing()
            report = None
            if trials:
                meant = likeliest(trials)
                held = search.blocked_by(meant, points, ws.doc.constraint_names)
                report = replace(self.selection_report(meant, []), blocked_by=held)
            return ws.record(time, "nothing_selected", stroke=stroke, selection=report)
        best = trials[0]
        alternates = distinct_edits(trials, ws.shown.dofs, ws.settings.alternates)
        # next-candidate alternates: the solved edits, best first, then matches not solved
        # (on other curves, by energy), solved when a correction picks them
        solved = {best.match.index, *(a.match.index for a in alternates)}
        rest = [m for m in self.distinct(pool) if m.index not in solved]
        chosen = [a.match for a in alternates] + rest
        ws.picked.select(
            Selection(
                best.match.index,
                best.match,
                chosen[: ws.settings.alternates],
                False,
                applied_edit=True,
            )
        )
        ws.set_pose(best.outcome.qpos)
        ws.commit(f"one_stroke:{ws.curves[best.match.index].name}", state)
        return ws.record(
            time,
            "one_stroke",
            stroke=stroke,
            match=best.match,
            before=before,
            outcome=best.outcome,
            points=len(best.vertices),
            selection=self.selection_report(best, alternates),
        )

    def fit_without(self, record: EditRecord) -> tuple[tuple[str, float], ...]:
        """What holds back a one-stroke edit that did not converge: per constraint enabled
        now, the edit's largest fit error [m] with that constraint switched off alone (its
        solve run again: the vertices `record.selection` names moved to their targets from
        `record.qpos_before`). () for an edit that converged, for other records, or when the
        curve is no longer shown. One solve per enabled constraint: computed when asked,
        not with every edit (a stroke that selected nothing has `selection.blocked_by`)."""
        ws, sel, solve = self.ws, record.selection, record.solve
        if record.kind != "one_stroke" or sel is None or solve is None or solve.converged:
            return ()
        curve = next((c for c in ws.curves if c.name == sel.curve), None)
        if curve is None:
            return ()
        disabled = ws.doc.disabled_constraints
        fits = []
        for name in ws.doc.constraint_names:
            if name in disabled:
                continue
            outcome = ws.editor.edit(
                ws.scene,
                record.qpos_before,
                curve,
                sel.vertices,
                sel.targets,
                disabled_constraints=disabled | {name},
            )
            fits.append((name, outcome.fit_max))
        return tuple(fits)

    def selection_report(self, best: Trial, alternates: list[Trial]) -> SelectionReport:
        curves = self.ws.curves
        curve = curves[best.match.index]
        return SelectionReport(
            curve=curve.name,
            joints=curve.joint_names,
            attributes=curve.attributes,
            hypothesis=best.label,
            score=best.score,
            coverage=best.match.coverage,
            motion=best.motion,
            rank=rank(best)[0],
            vertices=best.vertices,
            targets=best.targets,
            alternatives=tuple(
                AlternateEdit(
                    curve=curves[a.match.index].name,
                    score=a.score,
                    motion=a.motion,
                    rank=rank(a)[0],
                )
                for a in alternates
            ),
        )

    def distinct(self, found: list[CurveMatch]) -> list[CurveMatch]:
        """The best match, then alternates on other parts of the scene: a match whose bodies
        overlap those of a better one already kept is dropped (a shank's outline is no real
        alternative to the leg's rig curve), up to `alternates` of them."""
        kept: list[CurveMatch] = []
        covered: set[int] = set()
        for m in found:
            bodies = self.ws.shown.bodies[m.index]
            if kept and bodies & covered:
                continue
            kept.append(m)
            covered |= bodies
            if len(kept) > self.ws.settings.alternates:
                break
        return kept

    def manipulate(self, stroke: Stroke, index: int) -> EditRecord:
        """The stroke says where the selected curve (`index`) goes."""
        ws = self.ws
        time = stroke.times[-1]
        points = subsample(stroke.points, ws.settings.stroke_points)
        curve = ws.curves[index]
        world = curve.world_points(ws.data)
        if curve.kind == "bookmark":  # a chain: the pose where the stroke ends along it
            return self.bookmarks.activate(time, stroke, click_match(index, world, points[-1]))
        if stroke.click:  # a click moves the curve's nearest point onto the click point
            clicked = click_match(index, world, points.mean(axis=0))
            return self.apply(time, "manipulate", stroke, clicked)
        found = match_curves(
            points,
            [world],
            closed=[curve.closed],
            weights=ws.weights("manipulate"),
            eye=ws.shown.tracked_eye,
            max_energy=math.inf,
        )
        if not found:
            return ws.record(time, "nothing_selected", stroke=stroke)
        return self.apply(time, "manipulate", stroke, replace(found[0], index=index))

    def apply(
        self, time: float, kind: EditKind, stroke: Stroke | None, m: CurveMatch
    ) -> EditRecord:
        """Move curve `m.index`'s vertices onto the match's stroke points (the editor's
        constrained solve); a bookmark or chain curve restores its pose instead."""
        ws = self.ws
        curve = ws.curves[m.index]
        if curve.kind == "bookmark":  # bookmarks and chains restore poses, they do not move
            return self.bookmarks.activate(time, stroke, m)
        state, before = ws.state, ws.qpos
        world = curve.world_points(ws.data)
        points, targets = vertex_targets(
            world, curve.closed, m.curve_params, m.curve_points, m.stroke_points
        )
        outcome = ws.editor.edit(
            ws.scene,
            before,
            curve,
            points,
            targets,
            disabled_constraints=ws.doc.disabled_constraints,
        )
        ws.set_pose(outcome.qpos)
        ws.commit(f"{kind}:{curve.name}", state)
        return ws.record(
            time,
            kind,
            stroke=stroke,
            match=m,
            before=before,
            outcome=outcome,
            points=len(points),
        )

    def next_candidate(self, time: float) -> list[EditRecord]:
        """Swap the selection for its next candidate; a one-stroke edit is undone and made
        again with it (one step: "correction")."""
        ws = self.ws
        sel = ws.picked.selection
        if sel is None or not sel.alternates:
            return []
        new = sel.alternates[0]
        sel.alternates = [*sel.alternates[1:], sel.match]
        sel.index, sel.match = new.index, new
        if not sel.applied_edit:
            return [ws.record(time, "select", match=new)]
        entry = ws.doc.history.undo()
        if entry is not None:
            ws.restore(entry.before)
        return [self.apply(time, "correction", ws.records[-1].stroke, new)]
