"""The select-drag steps of a `Session`: dragging a curve rigidly with the controller, or
scrubbing a bookmark chain along its path (docs/engine.md, docs/bookmarks.md). A part of
the session: it keeps the drag in progress and works on the session's `Workspace`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from squidgets3d.bookmarks import board_item, closest_parameter
from squidgets3d.engine._bookmark_steps import BookmarkSteps
from squidgets3d.engine._records import EditRecord
from squidgets3d.engine._selection import Drag, Selection
from squidgets3d.engine._stroke import StrokeBuilder
from squidgets3d.engine._targets import vertex_targets
from squidgets3d.engine._workspace import Workspace
from squidgets3d.events import ControllerSample, Pose

# Squeeze hysteresis of a drag: it begins at SQUEEZE_PRESS and ends at SQUEEZE_RELEASE.
SQUEEZE_PRESS = 0.6
SQUEEZE_RELEASE = 0.4


class DragSteps:
    """Select-drag: one warm-started solve (or chain restore) per controller sample."""

    def __init__(
        self, ws: Workspace, bookmarks: BookmarkSteps, builders: dict[str, StrokeBuilder]
    ) -> None:
        self.ws = ws
        self.bookmarks = bookmarks
        self.builders = builders  # a hand drawing a stroke does not start a drag
        self.drag: Drag | None = None  # the drag in progress

    # ---------------------------------------------------------------- drag
    def step(self, s: ControllerSample) -> list[EditRecord]:
        drag = self.drag
        if drag is not None and drag.hand == s.hand and s.squeeze <= SQUEEZE_RELEASE:
            return self.end(s.time)
        pose = s.grip_pose or s.pose
        if drag is None:
            sel = self.ws.picked.selection
            if (
                self.ws.doc.workflow == "select_drag"
                and sel is not None
                and s.squeeze >= SQUEEZE_PRESS
                and s.tracking_valid
                and not self.builders[s.hand].drawing
            ):
                self.drag = self._start(s.hand, sel, pose)
            return []
        if drag.hand != s.hand or not s.tracking_valid:
            return []
        if drag.chain is not None:  # scrub: the controller's nearest point on the path
            path = self.ws.doc.board.path(drag.chain)
            drag.parameter = closest_parameter(path, np.asarray(pose.position))
            drag.last = self.bookmarks.chain_restore(drag.chain, drag.parameter, drag.qpos_before)
        else:
            assert drag.handle is not None
            rot = pose.rotation @ drag.start_rot.T
            targets = (drag.start_points - drag.start_pos) @ rot.T + np.asarray(pose.position)
            drag.last = drag.handle.update(targets)
        self.ws.set_pose(drag.last.qpos)
        return []

    def _start(self, hand: str, sel: Selection, pose: Pose) -> Drag | None:
        curve = self.ws.curves[sel.index]
        item = board_item(curve.name) if curve.kind == "bookmark" else None
        position = np.array(pose.position)
        rotation = pose.rotation
        if item is not None:
            if item[0] != "chain":  # a discrete bookmark has nothing to drag
                return None
            return Drag(
                hand,
                sel.index,
                np.zeros(0, dtype=int),
                np.zeros((0, 3)),
                rotation,
                position,
                self.ws.qpos,
                None,
                self.ws.state,
                chain=item[1],
                parameter=self.ws.doc.board.chain(item[1]).parameter,
            )
        world = curve.world_points(self.ws.data)
        m = sel.match
        points, _ = vertex_targets(
            world, curve.closed, m.curve_params, m.curve_points, m.curve_points
        )
        handle = self.ws.editor.start_drag(
            self.ws.scene,
            self.ws.qpos,
            curve,
            points,
            disabled_constraints=self.ws.doc.disabled_constraints,
        )
        return Drag(
            hand,
            sel.index,
            points,
            world[points].copy(),
            rotation,
            position,
            self.ws.qpos,
            handle,
            self.ws.state,
        )

    def end(self, time: float) -> list[EditRecord]:
        drag, self.drag = self.drag, None
        if drag is None or drag.last is None:
            return []
        if drag.chain is not None:
            board = self.ws.doc.board
            chain = board.chain(drag.chain)
            self.ws.set_board(board.with_chain(replace(chain, parameter=drag.parameter)))
            self.ws.commit(f"scrub:{chain.name}", drag.state_before)
            sel = self.ws.picked.selection
            match = sel.match if sel is not None else None
            return [
                self.ws.record(
                    time,
                    "scrub",
                    match=match,
                    before=drag.qpos_before,
                    outcome=drag.last,
                    subject=chain.name,
                )
            ]
        if drag.handle is not None:  # a sample a step trails the hand: land once let go
            drag.last = drag.handle.settle()
            self.ws.set_pose(drag.last.qpos)
        self.ws.commit(f"drag:{self.ws.curves[drag.index].name}", drag.state_before)
        sel = self.ws.picked.selection
        match = sel.match if sel is not None else None
        return [
            self.ws.record(
                time,
                "drag",
                match=match,
                before=drag.qpos_before,
                outcome=drag.last,
                points=len(drag.points),
            )
        ]
