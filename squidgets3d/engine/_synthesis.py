"""Analysis by synthesis: choose a one-stroke edit by what it does, not by match energy alone.

A one-stroke edit is drawn where a curve should go. The matcher ranks curves by how well
the stroke resembles each of them *now*; siblings (a hand's crease and its silhouette, the
axe's outline and its handle's rig curve) resemble it alike, yet only the curve meant lands
on the stroke once the pose is solved. So for the best few candidates, and for each of a
few correspondence hypotheses between stroke and curve, the edit is solved, and the
candidate whose *solved* curve lies on the stroke wins.

Candidates (`plausible_candidates`): the matches within `ENERGY_SPREAD` times the best
energy (a stroke must still look like the curve it moves), at most a few.

Hypotheses for one candidate (`correspondence_hypotheses`):
- `matched`: the matcher's own correspondence (it may cover only part of the curve: a
  stroke over part of a long outline);
- `spread`: the whole stroke spread over the whole curve by arc length, in the matched
  direction (a stroke traced over all of a curve; the matcher's partial matching slides
  on round or symmetric outlines and claims only part of it). On a closed curve the loop
  starts at the matched start point.

The score (`synthesis_score`, metres): the mean of the stroke's distance to the solved curve
(is the stroke explained?) and the claimed stretch's distance to the stroke (does the
claimed part lie on it?), plus the worst constraint violation. Both are means over points
spread evenly by arc length, so a curve of 4 vertices is judged as one of 40 would be. The
choice minimises the score plus small costs for the part of the curve left out and for how
much of the scene the edit moves (`synthesis_rank`, `scene_motion`). A stroke is rejected
only when no hypothesis gets near it (`reaches`), relative to the stroke's size.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from squidgets3d.engine._synthesis_kernels import mean_distance_to_polyline
from squidgets3d.engine._targets import arc_lengths, vertex_targets
from squidgets3d.matching import CurveMatch
from squidgets3d.polyline import (
    arc_length_params,
    points_at_arc_length,
    polyline_length,
    resample_by_count,
)

# Samples of stroke and curve in a spread hypothesis and in the score.
SPREAD_SAMPLES = 48
SCORE_SAMPLES = 32
# A match claiming at least this share of its curve already spreads the stroke over it.
FULL_COVERAGE = 0.9
# Candidates whose match energy is within this factor of the best are solved: the curve a
# person meant was within 1.6 times the best energy in 83 % and within 3 times in all of 120
# benchmark trials (bench_one_stroke, 4 scenes); farther ones do not look like the stroke
# (an axe handle bent onto a stroke drawn along the arm may fit it, but was not meant).
ENERGY_SPREAD = 3.0
# [m] what leaving a whole curve out of a correspondence costs in the choice. Straight
# outline pieces (the axe head's edges) fit a stroke alike; a part of a longer one fits a
# short stroke as well as the whole of the one meant. bench_one_stroke (128 trials, a
# quarter over part of a curve only), 0 / 0.01 / 0.02: exact 80 / 82 / 84 %, fit 55 / 62 /
# 62 %; on the partial strokes the fit stays 43 % (the exact pick drops from 82 to 71 %:
# a shorter piece of the same body, the same pose).
COVERAGE_PENALTY = 0.01
# What moving the scene costs in the choice, per metre of RMS body displacement (`scene_motion`):
# of two edits that explain the stroke about equally, the one that moves less of the scene
# is the one meant. A hand gripping the axe: its crease's edit moves one arm, the axe
# outline's edit swings the axe (a free body, so any of its pieces can be bent onto a short
# stroke, and it fits the stroke's noise better) and both arms with it. bench_one_stroke,
# 16 trials per scene and band, chosen among the solved trials of seeds 1 and 2 and held
# out on seeds 0, 3, 4 and 5 (group / exact / fit < 20 mm, at 0 -> 0.1): seeds 1+2 96.5 /
# 87.5 / 66.0 -> 97.3 / 87.5 / 65.6; seed 0 93.8 / 84.4 / 64.1 -> 96.9 / 87.5 / 66.4; seed
# 3 98.4 / 88.3 / 60.2 -> 99.2 / 91.4 / 62.5. Twice as much (0.2) lets a short fit lose
# to a lazy one (fit 66.0 -> 62.9 % on seeds 1+2).
MOTION_COST = 0.1
# A stroke is reached when the best solved curve lies, on average, within this share of
# the stroke's length of it (and never needs to be closer than REACH_FLOOR [m]): mid-air
# strokes of a curve that was reached lie about 1-2 cm off it (depth offset, size error);
# in bench_one_stroke every edit that landed within 20 mm of the pose meant scored <= 26 mm.
REACH_SHARE = 0.10
REACH_FLOOR = 0.03


@dataclass(frozen=True, eq=False)
class Hypothesis:
    """A candidate correspondence: `match` (its params and point pairs) named `label`."""

    label: str
    match: CurveMatch


def _closed_loop(world: np.ndarray) -> np.ndarray:
    return np.vstack([world, world[:1]])


def correspondence_hypotheses(
    match: CurveMatch, world: np.ndarray, closed: bool, stroke: np.ndarray
) -> list[Hypothesis]:
    """The matcher's correspondence, then (unless it already claims nearly all of the
    curve) the whole stroke spread over the whole curve in the matched direction.

    world: (k, 3) [m] the curve now; stroke: (n, 3) [m]."""
    out = [Hypothesis("matched", match)]
    if match.click or match.coverage >= FULL_COVERAGE or stroke.shape[0] < 2:
        return out
    _, length = arc_lengths(world, closed)
    if length <= 0.0 or polyline_length(stroke) <= 0.0:
        return out
    poly = _closed_loop(world) if closed else world
    sp = arc_length_params(stroke)
    stroke_at = np.linspace(0.0, float(sp[-1]), SPREAD_SAMPLES)
    backwards = match.curve_params.size > 1 and match.curve_params[-1] < match.curve_params[0]
    if closed:  # once round the loop from the matched start, the matched way round
        sign = -1.0 if backwards else 1.0
        along = float(match.curve_params[0]) + sign * np.linspace(0.0, length, SPREAD_SAMPLES)
        at = np.mod(along, length)
    else:
        along = (
            np.linspace(length, 0.0, SPREAD_SAMPLES)
            if backwards
            else np.linspace(0.0, length, SPREAD_SAMPLES)
        )
        at = along
    curve_points = points_at_arc_length(poly, at, params=arc_length_params(poly))
    spread = replace(
        match,
        coverage=1.0,
        curve_params=along,
        stroke_params=stroke_at,
        curve_points=curve_points,
        stroke_points=points_at_arc_length(stroke, stroke_at, params=sp),
    )
    return [*out, Hypothesis("spread", spread)]


def plausible_candidates(pool: list[CurveMatch], limit: int) -> list[CurveMatch]:
    """The matches worth solving: within ENERGY_SPREAD times the best energy, at most
    `limit`, best first (`pool` sorted by energy)."""
    if not pool:
        return []
    bound = ENERGY_SPREAD * max(pool[0].energy, 1e-12)
    return [m for m in pool if m.energy <= bound][:limit]


def hypothesis_targets(
    hypothesis: Hypothesis, world: np.ndarray, closed: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Vertex indices (v,) and targets (v, 3) [m] of one hypothesis."""
    m = hypothesis.match
    return vertex_targets(world, closed, m.curve_params, m.curve_points, m.stroke_points)


def synthesis_score(
    solved: np.ndarray, closed: bool, claimed: np.ndarray, stroke: np.ndarray, violation: float
) -> float:
    """[m] how far the solved curve is from the stroke; lower is better.

    solved: (k, 3) [m] the curve at the solved pose; claimed: (v,) the vertices the
    hypothesis moved; stroke: (n, 3) [m]; violation: worst constraint violation [m or rad]
    of the solved pose (a pose that breaks a constraint does not win on fit)."""
    poly = _closed_loop(solved) if closed else solved
    samples = resample_by_count(stroke, SCORE_SAMPLES) if stroke.shape[0] > 1 else stroke
    explained: float = mean_distance_to_polyline(_floats(poly), _floats(samples))
    stretch = claimed_stretch(solved, closed, claimed, SCORE_SAMPLES)
    if stroke.shape[0] > 1:
        on_stroke = mean_distance_to_polyline(_floats(stroke), _floats(stretch))
    else:
        on_stroke = float(np.linalg.norm(stretch - stroke[0], axis=1).min())
    return 0.5 * (explained + on_stroke) + max(float(violation), 0.0)


def claimed_stretch(
    solved: np.ndarray, closed: bool, claimed: np.ndarray, count: int
) -> np.ndarray:
    """(count, 3) [m] points spread evenly by arc length over the stretch of `solved`
    (k, 3) between the `claimed` vertices (a contiguous run, wrapping on a closed curve);
    the claimed vertices themselves when they span no length.

    By vertices, a rig curve of 4 points overhanging a stroke's ends by a few centimetres
    would count its two end vertices as half the curve, and a correspondence that slides
    the curve along a straight stroke (claiming less of it) would win on that alone."""
    inside = np.zeros(solved.shape[0], dtype=bool)
    inside[claimed] = True
    order = np.flatnonzero(inside)
    if closed and inside.all():  # once round the loop
        order = np.append(order, order[0])
    elif closed:  # the run in order from where it begins, across the seam
        begins = np.flatnonzero(inside & ~np.roll(inside, 1))
        order = np.roll(order, -int(np.searchsorted(order, begins[0])))
    run = solved[order]
    if run.shape[0] < 2 or polyline_length(run) <= 0.0:
        vertices: np.ndarray = solved[claimed]
        return vertices
    return resample_by_count(run, count)


def _floats(points: np.ndarray) -> np.ndarray:
    # one layout for the kernel (C-contiguous, writable float64): a read-only stroke would
    # otherwise compile a second specialisation on the first edit
    floats: np.ndarray = np.require(points, np.float64, ["C", "W"])
    return floats


def synthesis_rank(score: float, coverage: float, motion: float) -> float:
    """[m] what the choice minimises: the score, plus COVERAGE_PENALTY for the share of the
    curve the correspondence leaves out (an edit that accounts for all of a curve explains
    the stroke better than one that moves only part of a longer one onto it), plus
    MOTION_COST times the edit's `scene_motion` [m]."""
    left_out = 1.0 - min(max(coverage, 0.0), 1.0)
    return score + COVERAGE_PENALTY * left_out + MOTION_COST * max(motion, 0.0)


def scene_motion(before: np.ndarray, after: np.ndarray) -> float:
    """[m] how much of the scene an edit moves: the RMS displacement of the bodies that can
    move, from `before` (b, 3) [m] to `after` (b, 3) [m] (their positions). 0 for none."""
    if before.shape[0] == 0:
        return 0.0
    return float(np.sqrt(np.mean(np.sum((after - before) ** 2, axis=1))))


def reaches(score: float, stroke: np.ndarray) -> bool:
    """Whether a solved curve `score` [m] away from `stroke` (n, 3) counts as reaching it."""
    length = polyline_length(stroke) if stroke.shape[0] > 1 else 0.0
    return score <= max(REACH_SHARE * length, REACH_FLOOR)
