"""The in-headset menu, as a model: what it lists, where its panel is, what a ray points at.

Pure: no OpenXR, no rendering, no engine thread. `MenuContext` is what the menu shows of a
session (taken with `menu_context(session)` on the engine thread, under its lock);
`menu_items(context, drawing_hand)` the rows (every action with its state, and the info rows:
selection and why the last edit stopped); `MenuPanel` the panel's rectangle attached to the
off hand's grip and `MenuPanel.hit(origin, direction)` the ray-panel test that says which row
the drawing hand's aim ray points at. `vr.controls.LiveControls` runs the menu (open, point,
pick, mask the trigger); `squidgets3d.overlays.menu_drawing` draws it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from squidgets3d.engine import EditRecord, Session
from squidgets3d.events import ACTIONS, WORKFLOWS, Pose

# Panel geometry in the off hand's grip frame (world convention: the controller points along
# its local +y, its top is local +z): above the hand, facing back towards the user.
PANEL_OFFSET = (0.0, 0.02, 0.10)  # [m] panel's top centre from the grip
PANEL_WIDTH = 0.22  # [m]
ROW_HEIGHT = 0.022  # [m]
RAY_REACH = 3.0  # [m] pointing farther than this hits nothing
_BOARD_PREFIXES = ("bookmark:", "chain:")  # names of the board's selectable curves


@dataclass(frozen=True)
class MenuContext:
    """What the menu shows of the session. constraints: (name, enabled) in the scene's order;
    canvas: the current canvas (its bookmarks are what "chain" chains), bookmarks/chains on
    it, newest last; last_stop: why the last edit stopped (`last_stop`)."""

    workflow: str = WORKFLOWS[0]
    constraints: tuple[tuple[str, bool], ...] = ()
    canvas: str | None = None
    bookmarks: tuple[str, ...] = ()
    chains: tuple[str, ...] = ()
    chain_parameters: tuple[float, ...] = ()
    selected: str | None = None
    last_stop: str = "-"
    can_undo: bool = False
    can_redo: bool = False
    has_alternates: bool = False


@dataclass(frozen=True)
class MenuItem:
    """One row. key: stable id ("workflow", "constraint:planted_feet", "undo", "info:...");
    label: what the row says, state included; action/argument: the engine action a pick
    feeds (None: a row of the menu itself: "scrub" toggles scrub mode; info rows pick
    nothing); enabled: whether a pick does anything now."""

    key: str
    label: str
    action: str | None = None
    argument: str | None = None
    enabled: bool = True

    @property
    def info(self) -> bool:
        """A row that shows state and picks nothing (selection, why the last edit stopped)."""
        return self.key.startswith("info:")

    @property
    def pickable(self) -> bool:
        return self.enabled and not self.info


def last_stop(record: EditRecord | None) -> str:
    """Why the last edit stopped, in a few words: "converged", "not converged (max_iters)",
    "at a limit: planted_feet 0.012", "nothing selected", "blocked by planted_feet"."""
    if record is None:
        return "-"
    if record.kind == "nothing_selected":
        held = record.selection.blocked_by if record.selection is not None else ()
        return f"blocked by {', '.join(held)}" if held else "nothing selected"
    solve = record.solve
    if solve is None:
        return record.kind
    if solve.violations:
        worst = max(solve.violations, key=lambda v: abs(v[1]))
        if abs(worst[1]) > 1e-6:
            return f"at a limit: {worst[0]} {worst[1]:.3g}"
    if not solve.converged:
        return f"not converged ({solve.status or 'stopped'})"
    return "converged"


def current_canvas(session: Session) -> str | None:
    """The canvas the menu's bookmark and chain rows act on: the canvas of the newest
    bookmark, else the newest visible canvas, else None."""
    board = session.board
    visible = {c.name for c in board.visible_canvases()}
    for bookmark in reversed(board.bookmarks):
        if bookmark.canvas in visible:
            return bookmark.canvas
    canvases = [c.name for c in board.canvases if c.name in visible]
    return canvases[-1] if canvases else None


def menu_context(session: Session) -> MenuContext:
    """The menu's view of `session` now (call on the engine thread, under its lock)."""
    canvas = current_canvas(session)
    bookmarks: tuple[str, ...] = ()
    chains: tuple[str, ...] = ()
    parameters: tuple[float, ...] = ()
    if canvas is not None:
        on_canvas, chained = session.board.on_canvas(canvas)
        bookmarks = tuple(b.name for b in on_canvas)
        chains = tuple(c.name for c in chained)
        parameters = tuple(float(c.parameter) for c in chained)
    names = [c.name for c in session.scene.definition.default_constraints]
    feedback = session.feedback
    return MenuContext(
        workflow=session.workflow,
        constraints=tuple((n, n not in session.disabled_constraints) for n in names),
        canvas=canvas,
        bookmarks=bookmarks,
        chains=chains,
        chain_parameters=parameters,
        selected=feedback.selected,
        last_stop=last_stop(session.records[-1] if session.records else None),
        can_undo=session.history.can_undo,
        can_redo=session.history.can_redo,
        has_alternates=bool(feedback.alternates),
    )


def chain_pair(context: MenuContext) -> tuple[str, ...]:
    """The bookmarks the "chain" row chains: the selected bookmark (when it is on the current
    canvas) then the newest other one; else the last two of the canvas; () with fewer."""
    marks = context.bookmarks
    chosen = context.selected.removeprefix("bookmark:") if context.selected else None
    if chosen is not None and context.selected != chosen and chosen in marks:
        others = [b for b in marks if b != chosen]
        return (chosen, others[-1]) if others else ()
    return marks[-2:] if len(marks) >= 2 else ()


def _known(action: str) -> bool:
    return action in ACTIONS


def menu_items(
    context: MenuContext, drawing_hand: str = "right", *, scrubbing: str | None = None
) -> tuple[MenuItem, ...]:
    """The rows, top to bottom. `scrubbing`: the chain in scrub mode, if any."""
    next_workflow = WORKFLOWS[(WORKFLOWS.index(context.workflow) + 1) % len(WORKFLOWS)]
    rows = [
        MenuItem("workflow", f"workflow: {context.workflow}", "set_workflow", next_workflow),
    ]
    for name, enabled in context.constraints:
        rows.append(
            MenuItem(
                f"constraint:{name}",
                f"{name}: {'on' if enabled else 'off'}",
                "toggle_constraint",
                name,
            )
        )
    canvas = context.canvas
    rows.append(
        MenuItem(
            "bookmark_pose",
            f"bookmark pose ({canvas or 'no canvas'})",
            "bookmark_pose",
            canvas,
            enabled=canvas is not None and _known("bookmark_pose"),
        )
    )
    # a canvas stores the selected curve's attributes: it needs a selection (not a bookmark)
    plain = context.selected is not None and not context.selected.startswith(_BOARD_PREFIXES)
    rows.append(
        MenuItem(
            "new_canvas_at",
            "new canvas here" if plain else "new canvas (select a curve first)",
            "new_canvas_at",
            drawing_hand,
            enabled=plain and _known("new_canvas_at"),
        )
    )
    pair = chain_pair(context)
    rows.append(
        MenuItem(
            "chain",
            f"chain {' + '.join(pair)}" if len(pair) == 2 else "chain (needs 2 bookmarks)",
            "chain_bookmarks",
            ",".join(pair) if len(pair) == 2 else None,
            enabled=len(pair) == 2 and _known("chain_bookmarks"),
        )
    )
    chain = scrubbing or (context.chains[-1] if context.chains else None)
    rows.append(
        MenuItem(
            "scrub",
            (f"scrubbing {chain} (stick x)" if scrubbing else f"scrub {chain}")
            if chain
            else "scrub (needs a chain)",
            None,
            chain,
            enabled=chain is not None and _known("scrub_chain"),
        )
    )
    rows.append(MenuItem("save", "save session", "save", enabled=_known("save")))
    rows.append(
        MenuItem(
            "export_keyframes",
            "export keyframes",
            "export_keyframes",
            enabled=_known("export_keyframes"),
        )
    )
    rows.append(MenuItem("undo", "undo", "undo", enabled=context.can_undo))
    rows.append(MenuItem("redo", "redo", "redo", enabled=context.can_redo))
    rows.append(
        MenuItem(
            "next_candidate", "next candidate", "next_candidate", enabled=context.has_alternates
        )
    )
    rows.append(MenuItem("info:selected", f"selected: {context.selected or '-'}", enabled=False))
    rows.append(MenuItem("info:last_stop", f"last edit: {context.last_stop}", enabled=False))
    return tuple(rows)


def pointing_ray(pose: Pose) -> tuple[np.ndarray, np.ndarray]:
    """(origin (3,), unit direction (3,)) [m] of a controller's aim pose: its local +y."""
    return np.array(pose.position), pose.rotation[:, 1].copy()


@dataclass(frozen=True)
class MenuPanel:
    """The panel's rectangle in the world: top centre `top` (3,) [m], unit `right` and `down`
    axes in its plane, `normal` facing the user; `rows` rows of `row_height` [m], `width` [m].
    """

    top: np.ndarray
    right: np.ndarray
    down: np.ndarray
    normal: np.ndarray
    rows: int
    width: float = PANEL_WIDTH
    row_height: float = ROW_HEIGHT
    corners: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        half = 0.5 * self.width * self.right
        bottom = self.top + self.rows * self.row_height * self.down
        corners = np.array([self.top - half, self.top + half, bottom + half, bottom - half])
        object.__setattr__(self, "corners", corners)

    @classmethod
    def at_hand(
        cls,
        grip: Pose,
        rows: int,
        *,
        offset: Sequence[float] = PANEL_OFFSET,
        width: float = PANEL_WIDTH,
        row_height: float = ROW_HEIGHT,
    ) -> MenuPanel:
        """The panel attached to the off hand's `grip` pose: `offset` [m] in the grip frame,
        the panel in the grip's x-z plane (x right, z up), facing -y (back to the user)."""
        r = grip.rotation
        top = np.asarray(grip.position) + r @ np.asarray(offset, dtype=float)
        top = top + rows * row_height * r[:, 2]  # rows hang down from the top edge
        return cls(
            top=top,
            right=r[:, 0].copy(),
            down=-r[:, 2],
            normal=-r[:, 1],
            rows=rows,
            width=width,
            row_height=row_height,
        )

    def row_centre(self, index: int) -> np.ndarray:
        """(3,) [m] the centre of row `index`."""
        centre: np.ndarray = self.top + (index + 0.5) * self.row_height * self.down
        return centre

    def hit(
        self, origin: npt.ArrayLike, direction: npt.ArrayLike, reach: float = RAY_REACH
    ) -> tuple[int, np.ndarray] | None:
        """(row index, hit point (3,)) of the ray `origin + t direction` (t in (0, reach])
        on the panel, or None when it misses (parallel, behind, beyond reach, outside)."""
        o = np.asarray(origin, dtype=float)
        d = np.asarray(direction, dtype=float)
        norm = float(np.linalg.norm(d))
        if not norm > 0.0:
            return None
        d = d / norm
        facing = float(d @ self.normal)
        if abs(facing) < 1e-9:
            return None
        t = float((self.top - o) @ self.normal) / facing
        if not 0.0 < t <= reach:
            return None
        p = o + t * d
        local = p - self.top
        x, y = float(local @ self.right), float(local @ self.down)
        if abs(x) > 0.5 * self.width or not 0.0 <= y < self.rows * self.row_height:
            return None
        return int(y // self.row_height), p
