"""What a Session reports: edit records and the feedback state a view draws."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np

from squidgets3d.engine._stroke import Stroke
from squidgets3d.solve import PlausibilityReport

# What one record is (EditRecord.kind; docs/engine.md lists what each means).
EditKind = Literal[
    "select",
    "one_stroke",
    "manipulate",
    "drag",
    "nothing_selected",
    "correction",
    "undo",
    "redo",
    "bookmark",
    "restore",
    "chain",
    "scrub",
    "delete",
    "canvas",
    "constraint",
    "keyframe",
    "save",
    "export",
]
EDIT_KINDS: tuple[str, ...] = get_args(EditKind)


@dataclass(frozen=True, kw_only=True)
class AlternateMatch:
    """A next candidate of a selection: a curve (by name) and its match energy."""

    curve: str
    energy: float


@dataclass(frozen=True, kw_only=True)
class AlternateEdit:
    """A next-best distinct one-stroke edit: a curve (by name), its score [m] (the solved
    curve's distance to the stroke; lower is better), how much of the scene it moves [m]
    (`scene_motion`) and its rank [m] (what the choice minimised: score plus the costs of
    coverage and motion, `synthesis_rank`)."""

    curve: str
    score: float
    motion: float
    rank: float


@dataclass(frozen=True, eq=False, kw_only=True)
class SolveSummary:
    """The editor's report for one edit.

    solver: what solved it ("constrained", "constrained_drag", ...); fit_error / fit_max:
    RMS and largest distance [m] of the moved curve points to their targets; converged;
    violations: (constraint name, violation in its unit: m or rad) per enabled constraint;
    status: why the solve stopped; iterations: Gauss-Newton steps (of the last sample for a
    drag); points: how many curve vertices were moved.
    """

    solver: str
    fit_error: float
    converged: bool
    violations: tuple[tuple[str, float], ...] = ()
    fit_max: float = 0.0
    status: str = ""
    iterations: int = 0
    points: int = 0


@dataclass(frozen=True, eq=False, kw_only=True)
class SelectionReport:
    """How a one-stroke edit chose its curve (analysis by synthesis, docs/engine.md).

    curve: the picked curve; joints: its attribute set (the joints the edit may change);
    attributes: the same set by the scene's names (`SquidgetCurve.attributes`: groups);
    hypothesis: the correspondence used ("matched", "forward", "reverse"); score: [m] the
    solved curve's distance to the stroke (lower is better); coverage: share of the curve
    the correspondence claims; motion: [m] the RMS displacement of the scene's movable
    bodies (`scene_motion`); rank: [m] what the choice minimised (`synthesis_rank`: score
    plus the costs of coverage and motion); vertices (v,) and targets (v, 3) [m]: what the
    solve moved where; alternatives: the next-best distinct edits (`AlternateEdit`), best
    first (by rank);
    blocked_by: on a stroke that selected nothing, the enabled constraints without which
    the nearest edit (this one) would have reached the stroke (e.g. "planted_feet").
    """

    curve: str
    joints: tuple[str, ...]
    attributes: tuple[str, ...]
    hypothesis: str
    score: float
    coverage: float
    motion: float
    rank: float
    vertices: np.ndarray = field(repr=False)
    targets: np.ndarray = field(repr=False)
    alternatives: tuple[AlternateEdit, ...] = ()
    blocked_by: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False, kw_only=True)
class EditRecord:
    """One completed interaction step.

    kind: "select" (selection only), "one_stroke", "manipulate", "drag", "correction"
    (next candidate re-applied a one-stroke edit), "nothing_selected", "undo", "redo", or a
    bookmark step (docs/bookmarks.md): "bookmark" (drawn), "restore" (a bookmark's pose set),
    "chain" (bookmarks chained), "scrub" (a chain's parameter set), "delete" (a bookmark or
    chain), "canvas" (made, shown or hidden), "constraint" (toggled), "keyframe" (the pose
    set to a scene keyframe), "save" (the session file written: `subject` its file name),
    "export" (the keyframes file written: `subject` its file name). `subject` names what a
    bookmark, canvas or constraint step is about ("bookmark_1", "chain_1", "poses", "grips").
    `curve` is the selected curve's name (None when nothing was selected), `energy` its
    match energy, `alternates` the next candidates (`AlternateMatch`: name and energy), best
    first. `qpos_before`/`qpos_after` (nq,) are equal for steps that do not edit; `solve`
    and `plausibility` are None for them.
    `plausibility` is the report on `qpos_after` with foot slip measured from `qpos_before`.
    `selection` tells how a one-stroke edit (or its correction) chose its curve.
    """

    time: float
    workflow: str
    kind: EditKind
    stroke: Stroke | None
    curve: str | None
    energy: float | None
    alternates: tuple[AlternateMatch, ...]
    solve: SolveSummary | None
    qpos_before: np.ndarray = field(repr=False)
    qpos_after: np.ndarray = field(repr=False)
    plausibility: PlausibilityReport | None = field(default=None, repr=False)
    subject: str | None = None
    selection: SelectionReport | None = field(default=None, repr=False)

    def same_as(self, other: EditRecord) -> bool:
        """Bit-for-bit equality (stroke, names, energies, poses)."""
        return (
            (self.time, self.workflow, self.kind, self.curve, self.energy, self.alternates)
            == (other.time, other.workflow, other.kind, other.curve, other.energy, other.alternates)
            and self.subject == other.subject
            and repr(_selection_key(self.selection)) == repr(_selection_key(other.selection))
            and (self.stroke == other.stroke if self.stroke is not None else other.stroke is None)
            and repr(self.solve) == repr(other.solve)
            and repr(self.plausibility) == repr(other.plausibility)
            and np.array_equal(self.qpos_before, other.qpos_before)
            and np.array_equal(self.qpos_after, other.qpos_after)
        )


def _selection_key(s: SelectionReport | None) -> object:
    if s is None:
        return None
    return (
        s.curve,
        s.joints,
        s.attributes,
        s.hypothesis,
        s.score,
        s.coverage,
        s.motion,
        s.rank,
        s.alternatives,
        s.blocked_by,
        s.vertices.tolist(),
        s.targets.tolist(),
    )


@dataclass(frozen=True)
class Feedback:
    """What a view draws now.

    drawing: a stroke is in progress; live_curve/live_energy: its best match so far (coarse);
    selected: the selected curve's name; alternates: next-best names; nothing_selected: the
    last selection attempt matched nothing; dragging: a select-drag is in progress;
    grabbed: the canvas a controller holds (moving, turning or resizing it), or None.
    """

    workflow: str
    drawing: bool = False
    live_curve: str | None = None
    live_energy: float | None = None
    selected: str | None = None
    alternates: tuple[str, ...] = ()
    nothing_selected: bool = False
    dragging: bool = False
    grabbed: str | None = None
