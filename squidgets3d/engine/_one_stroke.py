"""The search behind a one-stroke edit (docs/engine.md, "One-stroke edits").

`OneStrokeSearch` trial-solves the plausible candidates and their correspondence
hypotheses (`_synthesis`), retraces siblings at the best trial's pose, finishes the best
few, refines the winner and ranks everything; when nothing reaches the stroke it solves the
rest before giving up. It never changes the scene's pose. The
`Session` applies what it returns, keeps the history and writes the record.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine._editor import Editor, EditOutcome
from squidgets3d.engine._synthesis import (
    correspondence_hypotheses,
    hypothesis_targets,
    plausible_candidates,
    reaches,
    scene_motion,
    synthesis_rank,
    synthesis_score,
)
from squidgets3d.matching import CurveMatch, MatchWeights, match_curves
from squidgets3d.polyline import arc_length_params, closest_points_on_polyline, points_at_arc_length

# Best matches whose edits a one-stroke stroke solves before choosing (analysis by synthesis).
# bench_one_stroke (128 trials): 5 candidates at 3 trial iterations pick as well as 8 at 4
# (exact 80 %, fit 61-62 %) in 0.7 times the time; 4 at 2 lose 3-5 points.
SYNTHESIS_CANDIDATES = 5
# Curves of the same bodies that the stroke traces at the best trial's pose, solved too.
RETRACE = 2
# The best trial edits solved to convergence before the choice.
FINALISTS = 2
# Besides the FINALISTS, every trial solve that stopped at its iteration limit while already
# within reach of the stroke (`reaches`) is finished before the choice: it was still
# closing in, and a long move's trial often is (bench_one_stroke seeds 1 and 2, 128 trials
# each: exact 85.9 -> 87.5 % and 85.2 -> 86.7 %, fit 62.5 -> 64.1 % and 66.4 -> 67.2 %,
# group unchanged, no scene and band worse; mean latency +27 % and +8 %).
# Iterations of the trial solves that rank candidate edits (most solves converge in 2-8;
# the winner is then solved to convergence).
TRIAL_ITERS = 3
# Matches beyond the pool solved before a stroke is rejected, best first: a long move leaves
# the curve meant far from where it is drawn, and curves nearer the stroke can fill the pool
# (bench_one_stroke seed 0 has a hand moved 10-25 cm whose outline is not among the 12 best).
WIDER_POOL = 12
# Two edits whose poses differ by less than this [rad or m per joint value] are the same
# edit: the second is no alternative to the first.
SAME_EDIT = 1e-3


@dataclass(frozen=True, eq=False)
class Trial:
    """One solved correspondence hypothesis of a candidate curve: `label` ("matched",
    "spread", "refined"), the match (curve index and point pairs), the vertices moved and
    their targets (v, 3) [m], the solve's outcome, the score [m] and how much of the scene
    the edit moves (`scene_motion`, m)."""

    label: str
    match: CurveMatch
    vertices: np.ndarray
    targets: np.ndarray
    outcome: EditOutcome
    score: float
    motion: float


def rank(t: Trial) -> tuple[float, int]:
    """What the choice minimises (then the curve index, for determinism)."""
    return (synthesis_rank(t.score, t.match.coverage, t.motion), t.match.index)


def chosen_first(trials: list[Trial], points: np.ndarray) -> list[Trial]:
    """`trials` in the order the choice takes them: the edits whose solved curve reaches
    the stroke `points` (n, 3) [m] first, each part by `rank`. A stroke is rejected only
    when no edit reaches it, so one that does is never passed over for one that does not,
    however much less the other moves the scene."""
    return sorted(trials, key=lambda t: (not reaches(t.score, points), rank(t)))


def likeliest(trials: list[Trial]) -> Trial:
    """The best-ranked hypothesis of the curve the stroke resembles most (match energy)."""
    meant = min(trials, key=lambda t: (t.match.energy, t.match.index)).match.index
    return min((t for t in trials if t.match.index == meant), key=rank)


def distinct_edits(
    trials: list[Trial], dofs: Sequence[frozenset[int]], limit: int = 3
) -> list[Trial]:
    """After the best (trials[0]), the next-best edits of other curves, one per curve, best
    first, up to `limit`. An edit of a curve with the same attribute set (`dofs`, per
    curve index) as one kept, to the same pose, is the same edit and no alternative."""
    kept = [trials[0]]
    for t in trials[1:]:
        if len(kept) > limit:
            break
        if any(t.match.index == k.match.index for k in kept):
            continue
        if any(
            dofs[t.match.index] == dofs[k.match.index]
            and np.max(np.abs(t.outcome.qpos - k.outcome.qpos)) < SAME_EDIT
            for k in kept
        ):
            continue
        kept.append(t)
    return kept[1:]


def _rebased(m: CurveMatch, world: np.ndarray, closed: bool) -> CurveMatch:
    """Match `m` (made at another pose) with its curve points taken at the same arc
    lengths along `world` (k, 3) [m], the curve at the current pose."""
    poly = np.vstack([world, world[:1]]) if closed else world
    params = arc_length_params(poly)
    at = np.mod(m.curve_params, params[-1]) if closed and params[-1] > 0 else m.curve_params
    at = np.clip(at, 0.0, params[-1])
    return replace(m, curve_points=points_at_arc_length(poly, at, params=params))


class OneStrokeSearch:
    """Candidate one-stroke edits of `curves` at the scene's current pose, solved by
    `editor` with `disabled` constraints off; `eye` [m] and `weights` (default: the
    one-stroke preset's) as the pool was matched with; `scratch` an MjData of the scene's
    model for the kinematics of trial poses."""

    def __init__(
        self,
        scene: Scene,
        curves: Sequence[SquidgetCurve],
        editor: Editor,
        *,
        disabled: frozenset[str],
        eye: np.ndarray | None,
        scratch: mujoco.MjData,
        weights: MatchWeights | None = None,
        candidates: int = SYNTHESIS_CANDIDATES,
        trial_iters: int = TRIAL_ITERS,
    ) -> None:
        self.scene = scene
        self.weights = MatchWeights.preset("one_stroke") if weights is None else weights
        self.curves = list(curves)
        self.editor = editor
        self.disabled = disabled
        self.eye = eye
        self.candidates = int(candidates)
        self.trial_iters = int(trial_iters)
        self._scratch = scratch
        self._before = scene.data.qpos.copy()
        # the bodies an edit can move (not welded to the world) and where they are now
        self._movable = np.flatnonzero(scene.model.body_weldid != 0)
        self._at(self._before)
        self._placed = scratch.xpos[self._movable].copy()
        self._closed = [c.closed for c in self.curves]
        self._bodies = [frozenset(int(b) for b in c.bodies) for c in self.curves]

    def trials(self, points: np.ndarray, pool: list[CurveMatch]) -> list[Trial]:
        """Every trial, best first (`chosen_first`; the first is finished and refined).
        points: (n, 3) [m] the stroke; pool: matches of it at the current pose, best
        first."""
        trials: list[Trial] = []
        editable = [m for m in pool if self.curves[m.index].kind != "bookmark"]
        for m in plausible_candidates(editable, self.candidates):
            trials.extend(self._hypotheses(m, points))
        trials.sort(key=rank)
        if trials:  # what the stroke traces once the pose is there (a sibling, often)
            for m in self._retraced(trials[0], points, {t.match.index for t in trials}):
                trials.extend(self._hypotheses(m, points))
            trials.sort(key=rank)
        # trial solves stop early: finish the best few and those within reach, then choose
        for i, t in enumerate(trials):
            finalist = i < FINALISTS or reaches(t.score, points)
            if finalist and t.outcome.status == "max_iters":
                trials[i] = self._finished(t, points)
        trials = chosen_first(trials, points)
        self._refine_best(trials, points)
        if not trials or not reaches(trials[0].score, points):
            trials = chosen_first(self._before_rejecting(trials, points, editable), points)
            self._refine_best(trials, points)
        return trials

    def _refine_best(self, trials: list[Trial], points: np.ndarray) -> None:
        """The winner's targets re-taken where its solved curve meets the stroke."""
        if trials and trials[0].label != "refined":
            refined = self._refined(trials[0], points)
            if refined.score < trials[0].score:
                trials[0] = refined

    def _before_rejecting(
        self, trials: list[Trial], points: np.ndarray, editable: list[CurveMatch]
    ) -> list[Trial]:
        """When no trial reaches the stroke: the trials still closing in, finished best
        first, then the matches not tried yet (any energy, best first), then the best
        WIDER_POOL matches of the curves the pool left out, until one reaches.

        A trial stopped at its iteration limit has not said how close its curve gets (a
        long move's often ranks low after a few steps and lands within millimetres when
        finished), and a long move can put the stroke nearer other curves than the one it
        moves: the stroke is rejected only once every candidate has been solved."""
        out = list(trials)
        for i, t in enumerate(out):
            if t.outcome.status == "max_iters":
                out[i] = self._finished(t, points)
                if reaches(out[i].score, points):
                    return sorted(out, key=rank)
        tried = {t.match.index for t in out}
        for m in self._untried(points, editable):
            if m.index in tried:
                continue
            for t in self._hypotheses(m, points):
                done = self._finished(t, points) if t.outcome.status == "max_iters" else t
                out.append(done)
                if reaches(done.score, points):
                    return sorted(out, key=rank)
        return sorted(out, key=rank)

    def _untried(self, points: np.ndarray, editable: list[CurveMatch]) -> Iterator[CurveMatch]:
        """The pool's editable matches, then (matched only once those are used up) the best
        WIDER_POOL matches among the other curves, at the current pose."""
        yield from editable
        pooled = {m.index for m in editable}
        rest = [i for i, c in enumerate(self.curves) if i not in pooled and c.kind != "bookmark"]
        if not rest:
            return
        found = match_curves(
            points,
            [self.curves[i].world_points(self.scene.data) for i in rest],
            closed=[self._closed[i] for i in rest],
            weights=self.weights,
            eye=self.eye,
            top_k=WIDER_POOL,
            max_energy=math.inf,
        )
        for f in found:
            yield replace(f, index=rest[f.index])

    def blocked_by(
        self, trial: Trial, points: np.ndarray, constraints: Sequence[str]
    ) -> tuple[str, ...]:
        """Of the enabled `constraints`, those without which `trial`'s curve would reach
        the stroke (each switched off alone, solved to convergence)."""
        blocked = []
        for name in constraints:
            if name in self.disabled:
                continue
            again = self._resolved(trial, points, start=None, disabled=self.disabled | {name})
            if reaches(again.score, points):
                blocked.append(name)
        return tuple(blocked)

    def _retraced(self, trial: Trial, points: np.ndarray, solved: set[int]) -> list[CurveMatch]:
        """Matches of the stroke at the pose `trial` reached, against curves of the same
        bodies not solved yet, in the current pose's coordinates: the best RETRACE of them.

        At a solved pose near the one meant, the stroke lies over the curve the person drew
        (a crease's edit may bring the hand there, and then its outline is what was drawn)."""
        trial_bodies = self._bodies[trial.match.index]
        near = [
            i
            for i, c in enumerate(self.curves)
            if i not in solved and c.kind != "bookmark" and self._bodies[i] & trial_bodies
        ]
        if not near:
            return []
        self._at(trial.outcome.qpos)
        found = match_curves(
            points,
            [self.curves[i].world_points(self._scratch) for i in near],
            closed=[self._closed[i] for i in near],
            weights=MatchWeights.preset("select"),
            eye=self.eye,
            top_k=RETRACE,
            max_energy=math.inf,
        )
        out = []
        for f in found:
            index = near[f.index]
            world = self.curves[index].world_points(self.scene.data)
            out.append(_rebased(replace(f, index=index), world, self._closed[index]))
        return out

    def _hypotheses(self, m: CurveMatch, points: np.ndarray) -> list[Trial]:
        """Each correspondence hypothesis of match `m`, trial-solved (at most
        `trial_iters` iterations), scored."""
        curve = self.curves[m.index]
        world = curve.world_points(self.scene.data)
        out = []
        for h in correspondence_hypotheses(m, world, curve.closed, points):
            vertices, targets = hypothesis_targets(h, world, curve.closed)
            out.append(self._solved(h.label, h.match, vertices, targets, points, self.trial_iters))
        return out

    def _refined(self, trial: Trial, points: np.ndarray) -> Trial:
        """One closest-point step: each moved vertex targets the stroke point nearest to it
        at the trial's solved pose (the correspondence no longer slides along the stroke),
        solved again, continuing from that pose."""
        if points.shape[0] < 2:
            return trial
        self._at(trial.outcome.qpos)
        solved = self.curves[trial.match.index].world_points(self._scratch)[trial.vertices]
        targets = closest_points_on_polyline(points, solved)[0]
        return self._solved(
            "refined",
            trial.match,
            trial.vertices,
            targets,
            points,
            None,
            start=trial.outcome.qpos,
        )

    def _finished(self, trial: Trial, points: np.ndarray) -> Trial:
        """The trial's edit solved to convergence, continuing from where it stopped."""
        return self._resolved(trial, points, start=trial.outcome.qpos)

    def _resolved(
        self,
        trial: Trial,
        points: np.ndarray,
        *,
        start: np.ndarray | None,
        disabled: frozenset[str] | None = None,
    ) -> Trial:
        """The trial's own targets solved again to convergence, from `start` (None: the
        pose before the stroke), with `disabled` constraints off (default: the search's)."""
        return self._solved(
            trial.label,
            trial.match,
            trial.vertices,
            trial.targets,
            points,
            None,
            disabled=disabled,
            start=start,
        )

    def _solved(
        self,
        label: str,
        m: CurveMatch,
        vertices: np.ndarray,
        targets: np.ndarray,
        points: np.ndarray,
        max_iters: int | None,
        *,
        disabled: frozenset[str] | None = None,
        start: np.ndarray | None = None,
    ) -> Trial:
        curve = self.curves[m.index]
        outcome = self.editor.edit(
            self.scene,
            self._before,
            curve,
            vertices,
            targets,
            disabled_constraints=self.disabled if disabled is None else disabled,
            max_iters=max_iters,
            start=start,
        )
        self._at(outcome.qpos)
        worst = max((v for _, v in outcome.violations), default=0.0)
        score = synthesis_score(
            curve.world_points(self._scratch), curve.closed, vertices, points, worst
        )
        motion = scene_motion(self._placed, self._scratch.xpos[self._movable])
        return Trial(label, m, vertices, targets, outcome, score, motion)

    def _at(self, qpos: np.ndarray) -> None:
        self._scratch.qpos[:] = qpos
        mujoco.mj_kinematics(self.scene.model, self._scratch)
