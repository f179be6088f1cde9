"""The bookmark steps of a `Session`: strokes on canvases, restores, chains, scrubs
(docs/bookmarks.md), and the same steps as actions. A part of the session: it works on the
session's `Workspace` (board, curves, selection, editor, history, records)."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import mujoco
import numpy as np

from squidgets3d.bookmarks import (
    Bookmark,
    Canvas,
    Chain,
    blend,
    board_item,
    canvas_at,
    canvas_facing,
    closest_parameter,
    free_glyph,
    with_values,
)
from squidgets3d.curves import SquidgetCurve, attribute_joints
from squidgets3d.engine._canvas_gesture import canvas_gesture
from squidgets3d.engine._editor import EditOutcome
from squidgets3d.engine._records import EditRecord
from squidgets3d.engine._selection import Selection, click_match, subsample
from squidgets3d.engine._stroke import Stroke
from squidgets3d.engine._workspace import Workspace
from squidgets3d.errors import InputError
from squidgets3d.events import chain_argument, scrub_argument
from squidgets3d.matching import CurveMatch

# A bookmark keeps at most this many points of the stroke it was drawn with.
BOOKMARK_POINTS = 64


class BookmarkSteps:
    """Bookmark gestures and chain interpolation, on a session's `Workspace`."""

    def __init__(self, ws: Workspace) -> None:
        self.ws = ws

    # ---------------------------------------------------------------- bookmarks
    def canvas_taking(self, points: np.ndarray) -> Canvas | None:
        """The visible canvas a stroke is drawn on (the nearest, if several), or None."""
        taking = [c for c in self.ws.doc.board.visible_canvases() if c.takes(points)]
        if not taking:
            return None
        return min(taking, key=lambda c: float(np.mean(np.abs(c.plane_coords(points)[1]))))

    def canvas_stroke(self, stroke: Stroke, canvas: Canvas) -> EditRecord:
        points = subsample(stroke.points, self.ws.settings.stroke_points)
        time = stroke.times[-1]
        gesture = canvas_gesture(
            self.ws.doc.board,
            canvas,
            points,
            click=stroke.click,
            model=self.ws.model,
            eye=self.ws.shown.tracked_eye,
            weights=self.ws.weights("select"),
        )
        if gesture is None:
            self.ws.picked.nothing = True
            return self.ws.record(time, "nothing_selected", stroke=stroke)
        self.ws.picked.nothing = False
        if gesture.kind == "bookmark":
            assert gesture.points is not None
            return self.new_bookmark(time, stroke, canvas, gesture.points)
        if gesture.kind == "chain":
            return self.new_chain(time, stroke, canvas, gesture.names)
        if gesture.kind in ("delete_bookmark", "delete_chain"):
            kind = "bookmark" if gesture.kind == "delete_bookmark" else "chain"
            return self.delete(time, stroke, kind, gesture.names[0])
        name = gesture.names[0]
        prefix = "bookmark:" if gesture.kind == "restore" else "chain:"
        index = self.ws.curve_index(prefix + name)
        match = click_match(index, self.ws.curves[index].world_points(self.ws.data), points[-1])
        if gesture.energy is not None:
            match = replace(match, energy=gesture.energy, click=False)
        self.ws.picked.selection = Selection(index, match, [], pending=False, applied_edit=False)
        if gesture.kind == "restore":
            return self.restore_bookmark(time, stroke, name, match)
        assert gesture.parameter is not None
        return self.scrub(time, stroke, name, gesture.parameter, match)

    def activate(self, time: float, stroke: Stroke | None, m: CurveMatch) -> EditRecord:
        """A bookmark curve was selected or manipulated: restore it, or scrub a chain to
        the stroke's end."""
        item = board_item(self.ws.curves[m.index].name)
        assert item is not None
        if item[0] == "bookmark":
            return self.restore_bookmark(time, stroke, item[1], m)
        end = stroke.points[-1] if stroke is not None else m.stroke_points[-1]
        parameter = closest_parameter(self.ws.doc.board.path(item[1]), np.asarray(end))
        return self.scrub(time, stroke, item[1], parameter, m)

    def restore_bookmark(
        self, time: float, stroke: Stroke | None, name: str, m: CurveMatch
    ) -> EditRecord:
        bookmark = self.ws.doc.board.bookmark(name)
        state, before = self.ws.state, self.ws.qpos
        target = with_values(self.ws.model, before, bookmark.qpos, bookmark.joints)
        outcome = self.ws.editor.restore(
            self.ws.scene,
            target,
            self.ws.curves[m.index],
            disabled_constraints=self.ws.doc.disabled_constraints,
        )
        self.ws.set_pose(outcome.qpos)
        self.ws.commit(f"restore:{name}", state)
        return self.ws.record(
            time, "restore", stroke=stroke, match=m, before=before, outcome=outcome, subject=name
        )

    def chain_pose(
        self, chain: str, parameter: float, base: np.ndarray | None = None
    ) -> np.ndarray:
        """(nq,) the blend of a chain at `parameter` in [0, 1] on `base` (default: the pose
        now), before the constraints: the two bookmarks around it, blended (hinges
        linearly, quaternions by slerp) over the joints both store."""
        point = self.ws.doc.board.chain_point(chain, parameter)
        a, b = self.ws.doc.board.bookmark(point.first), self.ws.doc.board.bookmark(point.second)
        joints = tuple(j for j in a.joints if j in set(b.joints))
        base = self.ws.qpos if base is None else base
        return blend(self.ws.model, base, a.qpos, b.qpos, point.weight, joints)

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
        marks = self.ws.doc.board.bookmark_parameters(chain)  # unknown chain: InputError
        params = [float(marks[0])]
        for a, b in itertools.pairwise(marks):
            params += [float(a + (b - a) * k / per_segment) for k in range(1, per_segment)]
            params.append(float(b))
        base = self.ws.qpos
        return [
            (f"{chain}@{p:.3f}", self.chain_restore(chain, p, base).qpos, p * float(duration))
            for p in params
        ]

    def chain_restore(self, chain: str, parameter: float, base: np.ndarray) -> EditOutcome:
        curve = next(c for c in self.ws.curves if c.name == f"chain:{chain}")
        return self.ws.editor.restore(
            self.ws.scene,
            self.chain_pose(chain, parameter, base),
            curve,
            disabled_constraints=self.ws.doc.disabled_constraints,
        )

    def scrub(
        self,
        time: float,
        stroke: Stroke | None,
        name: str,
        parameter: float,
        m: CurveMatch | None,
    ) -> EditRecord:
        state, before = self.ws.state, self.ws.qpos
        outcome = self.chain_restore(name, parameter, before)
        self.ws.set_pose(outcome.qpos)
        chain = self.ws.doc.board.chain(name)
        self.ws.set_board(self.ws.doc.board.with_chain(replace(chain, parameter=parameter)))
        self.ws.commit(f"scrub:{name}", state)
        return self.ws.record(
            time,
            "scrub",
            stroke=stroke,
            match=m,
            before=before,
            outcome=outcome,
            subject=name,
            curve=f"chain:{name}",
        )

    def canvas_joints(self, canvas: Canvas) -> tuple[str, ...]:
        ids = sorted(attribute_joints(self.ws.scene, canvas.attributes))
        return tuple(mujoco.mj_id2name(self.ws.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ids)

    def new_bookmark(
        self, time: float, stroke: Stroke | None, canvas: Canvas, points: np.ndarray
    ) -> EditRecord:
        state, q = self.ws.state, self.ws.qpos
        name = self.ws.doc.board.new_name("bookmark")
        bookmark = Bookmark(
            name, canvas.name, subsample(points, BOOKMARK_POINTS), q, self.canvas_joints(canvas)
        )
        self.ws.set_board(self.ws.doc.board.with_bookmark(bookmark))
        self.ws.commit(f"bookmark:{name}", state)
        self.ws.picked.selection = None
        return self.ws.record(
            time, "bookmark", stroke=stroke, subject=name, curve=f"bookmark:{name}"
        )

    def new_chain(
        self, time: float, stroke: Stroke | None, canvas: Canvas, names: tuple[str, ...]
    ) -> EditRecord:
        state = self.ws.state
        name = self.ws.doc.board.new_name("chain")
        self.ws.set_board(self.ws.doc.board.with_chain(Chain(name, canvas.name, names)))
        self.ws.commit(f"chain:{name}", state)
        index = self.ws.curve_index(f"chain:{name}")
        world = self.ws.curves[index].world_points(self.ws.data)
        # selected where the stroke ended; made by an action, at the path's start
        match = click_match(index, world, stroke.points[-1] if stroke is not None else world[0])
        self.ws.picked.selection = Selection(index, match, [], pending=False, applied_edit=False)
        return self.ws.record(time, "chain", stroke=stroke, subject=name, curve=f"chain:{name}")

    def delete(self, time: float, stroke: Stroke | None, kind: str, name: str) -> EditRecord:
        state = self.ws.state
        board = (
            self.ws.doc.board.without_bookmark(name)
            if kind == "bookmark"
            else self.ws.doc.board.without_chain(name)
        )  # an unknown name raises InputError, nothing changed
        self.ws.set_board(board)
        self.ws.commit(f"delete:{name}", state)
        return self.ws.record(time, "delete", stroke=stroke, subject=name, curve=f"{kind}:{name}")

    def new_canvas(self, time: float) -> EditRecord:
        curve = self.selected_for_canvas("new_canvas")
        eye = self.ws.shown.viewer_eye()
        state = self.ws.state
        name = self.ws.doc.board.new_name("canvas")
        canvas = canvas_facing(
            name, eye, curve.world_points(self.ws.data).mean(axis=0), tuple(curve.joint_names)
        )
        self.ws.set_board(self.ws.doc.board.with_canvas(canvas))
        self.ws.commit(f"canvas:{name}", state)
        return self.ws.record(time, "canvas", subject=name)

    # ------------------------------------------------- the same steps as actions
    def shown_canvas(self, action: str, name: str) -> Canvas:
        """The canvas `name` (unknown: InputError listing the known ones), which must be
        shown: a hidden canvas's bookmarks and chains are not selectable."""
        canvas = self.ws.doc.board.canvas(name)
        if not canvas.visible:
            raise InputError(
                f"{action}: canvas {name!r} is hidden; show it first (toggle_canvas {name})"
            )
        return canvas

    def bookmark_pose(self, time: float, canvas_name: str) -> EditRecord:
        """`bookmark_pose <canvas>`: the pose now as a new bookmark on the canvas, its
        glyph at a free spot (`free_glyph`); otherwise exactly a drawn bookmark."""
        canvas = self.shown_canvas("bookmark_pose", canvas_name)
        marks, chains = self.ws.doc.board.on_canvas(canvas.name)
        taken = [b.points for b in marks] + [self.ws.doc.board.path(c) for c in chains]
        self.ws.picked.nothing = False
        return self.new_bookmark(time, None, canvas, free_glyph(canvas, taken))

    def chain_bookmarks(self, time: float, argument: str) -> EditRecord:
        """`chain_bookmarks a,b,...`: those bookmarks (one canvas, this order) chained, as a
        stroke crossing them would."""
        names = chain_argument(argument)
        marks = [self.ws.doc.board.bookmark(n) for n in names]  # unknown: InputError, known listed
        canvases = sorted({b.canvas for b in marks})
        if len(canvases) != 1:
            on = ", ".join(f"{b.name} on {b.canvas}" for b in marks)
            raise InputError(f"chain_bookmarks: the bookmarks must be on one canvas; got {on}")
        canvas = self.shown_canvas("chain_bookmarks", canvases[0])
        self.ws.picked.nothing = False
        return self.new_chain(time, None, canvas, names)

    def scrub_chain(self, time: float, argument: str) -> EditRecord:
        """`scrub_chain <chain>=<p>`: the chain's parameter set to p and the pose to the
        chain's blend there (through the constraints), as a stroke along it would; the
        chain is selected."""
        name, parameter = scrub_argument(argument)
        chain = self.ws.doc.board.chain(name)  # unknown: InputError listing the known ones
        self.shown_canvas("scrub_chain", chain.canvas)
        index = self.ws.curve_index(f"chain:{name}")
        path = self.ws.doc.board.path(chain)
        point = _path_point(path, parameter)
        match = click_match(index, self.ws.curves[index].world_points(self.ws.data), point)
        self.ws.picked.selection = Selection(index, match, [], pending=False, applied_edit=False)
        self.ws.picked.nothing = False
        return self.scrub(time, None, name, parameter, match)

    def new_canvas_at(self, time: float, hand: str, aim: np.ndarray | None) -> EditRecord:
        """`new_canvas_at <hand>`: as `new_canvas`, centred at `aim` [m] (the hand's last
        tracked aim position; None: InputError), facing the eye."""
        if aim is None:
            raise InputError(
                f"new_canvas_at {hand}: no tracked sample of the {hand} controller yet; "
                "the canvas goes where that hand last pointed"
            )
        curve = self.selected_for_canvas("new_canvas_at")
        eye = self.ws.shown.viewer_eye()
        state = self.ws.state
        name = self.ws.doc.board.new_name("canvas")
        canvas = canvas_at(name, eye, aim, tuple(curve.joint_names))
        self.ws.set_board(self.ws.doc.board.with_canvas(canvas))
        self.ws.commit(f"canvas:{name}", state)
        return self.ws.record(time, "canvas", subject=name)

    def selected_for_canvas(self, action: str) -> SquidgetCurve:
        sel = self.ws.picked.selection
        if sel is None or self.ws.curves[sel.index].kind == "bookmark":
            raise InputError(
                f"{action}: select a curve first; the canvas stores that curve's attributes"
            )
        return self.ws.curves[sel.index]


def _path_point(path: np.ndarray, parameter: float) -> np.ndarray:
    """(3,) [m] the point of polyline `path` (m, 3) at arc-length share `parameter`."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(seg.sum())
    if total <= 0.0:
        return np.array(path[0])
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = parameter * total
    i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, seg.size - 1))
    t = 0.0 if seg[i] == 0.0 else float(np.clip((s - cum[i]) / seg[i], 0.0, 1.0))
    point: np.ndarray = path[i] + t * (path[i + 1] - path[i])
    return point
