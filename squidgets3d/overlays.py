"""What a live view (the headset, the desktop window) draws over the scene, from the engine.

`FrameContent` is one frame's snapshot: the pose, the overlays (tubes in the world, drawn into
MuJoCo's scene with `squidgets3d.rendering`) and the status panel's lines. `snapshot` builds it
from a `Session` and the stroke being drawn (the caller holds the engine's lock, if any,
meanwhile); `add_overlay` puts one overlay into a `mujoco.MjvScene` as cheaply as software
GL allows.
"""

from __future__ import annotations

import itertools
import logging
import threading
from collections.abc import Collection, Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from squidgets3d.bookmarks import board_overlays
from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine import Session, StrokeBuilder
from squidgets3d.events import ControllerSample
from squidgets3d.rendering import COLOURS, Overlay, add_overlay_tubes

logger = logging.getLogger(__name__)

CURVE_WIDTH = 0.006  # [m]
DRAWN_POINTS = 24  # curves are drawn with at most this many points (software GL is slow)
HIGHLIGHT_WIDTH = 0.012  # [m]


@dataclass(frozen=True)
class Label:
    """A text drawn at a world point (3,) [m] (the in-headset menu's rows)."""

    position: np.ndarray
    text: str


@dataclass(frozen=True)
class Backdrop:
    """A dark, half-transparent rectangle behind a panel: centre (3,) [m], unit axes `right`
    and `down` (3,) in its plane, width and height [m]."""

    centre: np.ndarray
    right: np.ndarray
    down: np.ndarray
    width: float
    height: float


@dataclass(frozen=True)
class FrameContent:
    """One frame: qpos (nq,), overlays in the world frame, status panel lines, labels, and
    backdrops (the in-headset menu's)."""

    qpos: np.ndarray
    overlays: tuple[Overlay, ...]
    status: tuple[str, str]
    labels: tuple[Label, ...] = ()
    backdrops: tuple[Backdrop, ...] = ()


def _thin(points: np.ndarray, k: int = DRAWN_POINTS) -> np.ndarray:
    """At most k of the rows of points (n, 3), evenly by index, both ends kept."""
    if points.shape[0] <= k:
        return points
    thinned: np.ndarray = points[
        np.unique(np.linspace(0, points.shape[0] - 1, k).round().astype(int))
    ]
    return thinned


class StrokeShadow:
    """The strokes being drawn, cut exactly as the engine cuts them (its own `StrokeBuilder`
    per hand, fed the same samples as they are recorded, before the engine gets them, so a
    busy engine never delays the stroke on screen): the engine keeps its builders private.
    Thread-safe: fed by the input thread, read by the frame loop."""

    def __init__(self, hands: tuple[str, ...]) -> None:
        self.builders = {hand: StrokeBuilder(hand) for hand in hands}
        self._lock = threading.Lock()

    def feed(self, event: object) -> None:
        if isinstance(event, ControllerSample) and event.hand in self.builders:
            with self._lock:
                self.builders[event.hand].feed(event)

    def drawing(self) -> list[np.ndarray]:
        """(n, 3) points of every stroke in progress."""
        out = []
        with self._lock:
            for builder in self.builders.values():
                if builder.drawing:
                    points = np.array(builder.current_points(), dtype=float)
                    if points.shape[0]:
                        out.append(points)
        return out

    def overlays(self) -> tuple[Overlay, ...]:
        """The strokes in progress as overlays, in the paper's stroke colour."""
        return tuple(
            Overlay(points, rgb=COLOURS["stroke"], width=0.008, dots=len(points) < 3)
            for points in self.drawing()
        )


def snapshot(
    session: Session,
    shadow: StrokeShadow | None,
    *,
    show_curves: bool = True,
    frame_note: str = "",
    kinds: Collection[str] | None = None,
    points_per_curve: int = DRAWN_POINTS,
) -> FrameContent:
    """The frame content of `session` now, with the strokes of `shadow` if given (call with
    the engine's lock held). `kinds`: the curve kinds drawn ("abstraction", "rig",
    "bookmark": the board); None draws every kind. The live match, the selection and its
    alternates are drawn whatever `kinds` says. `points_per_curve`: at most this many points
    of each plain curve are drawn (every GL line costs in software GL)."""
    feedback = session.feedback
    by_name: Mapping[str, SquidgetCurve] = {c.name: c for c in session.curves}
    overlays: list[Overlay] = []
    if show_curves:
        # canvases, bookmarks and chain paths (with the ring where the chain stands)
        if kinds is None or "bookmark" in kinds:
            overlays.extend(board_overlays(session.board))
        for curve in session.curves:
            if curve.kind == "bookmark":  # drawn with the board above
                continue
            if kinds is not None and curve.kind not in kinds:
                continue
            colour = COLOURS.get(curve.kind, COLOURS["abstraction"])
            overlays.append(
                Overlay(
                    _thin(curve.world_points(session.data), points_per_curve),
                    rgb=colour,
                    width=CURVE_WIDTH,
                    closed=curve.closed,
                )
            )
    for name in feedback.alternates:
        alternate = by_name.get(name)
        if alternate is not None:
            overlays.append(
                Overlay(
                    alternate.world_points(session.data),
                    rgb=COLOURS["selected"],
                    width=CURVE_WIDTH * 1.5,
                    closed=alternate.closed,
                    alpha=0.4,
                )
            )
    for wanted, width, colour in (
        (feedback.live_curve, HIGHLIGHT_WIDTH, COLOURS["stroke"]),
        (feedback.selected, HIGHLIGHT_WIDTH, COLOURS["selected"]),
    ):
        highlighted = by_name.get(wanted) if wanted else None
        if highlighted is not None:
            overlays.append(
                Overlay(
                    highlighted.world_points(session.data),
                    rgb=colour,
                    width=width,
                    closed=highlighted.closed,
                )
            )
    if shadow is not None:
        overlays.extend(shadow.overlays())
    return FrameContent(
        qpos=np.array(session.data.qpos),
        overlays=tuple(overlays),
        status=status_lines(session, frame_note),
    )


def status_lines(session: Session, frame_note: str = "") -> tuple[str, str]:
    """(labels, values) of the status panel: workflow, selection, last edit and violations."""
    feedback = session.feedback
    last = session.records[-1] if session.records else None
    violations = "none"
    if last is not None and last.solve is not None and last.solve.violations:
        violations = ", ".join(f"{name} {value:.3g}" for name, value in last.solve.violations[:3])
    labels = ["workflow", "selected", "last edit", "violations"]
    values = [
        feedback.workflow + (" (dragging)" if feedback.dragging else ""),
        feedback.selected or ("nothing matched" if feedback.nothing_selected else "-"),
        "-" if last is None else f"{last.kind} {last.curve or ''}".strip(),
        violations,
    ]
    if frame_note:
        labels.append("frame")
        values.append(frame_note)
    return "\n".join(labels), "\n".join(values)


LINE_PIXELS = 2.0  # width of the plain curves, drawn as lines [px]


def add_overlay(scene: mujoco.MjvScene, overlay: Overlay) -> None:
    """Add one overlay to `scene`: thin ones (the plain curves) as GL lines, which cost next to
    nothing; wide ones (stroke, live match, selection) as tubes (`squidgets3d.rendering`).

    Capsules are expensive in software GL: a thousand of them (every curve of the axe scene)
    take about 0.4 s per 160 px eye with llvmpipe, the same curves as lines a few ms."""
    if overlay.width > CURVE_WIDTH or overlay.dots or len(overlay.points) < 2:
        add_overlay_tubes(scene, overlay)
        return
    points = overlay.points
    if overlay.closed and len(points) > 2:
        points = np.vstack([points, points[:1]])
    if scene.ngeom + len(points) - 1 > scene.maxgeom:
        logger.warning("overlay dropped: the scene holds at most %d geoms", scene.maxgeom)
        return
    rgba = np.array([*(c / 255.0 for c in overlay.rgb), overlay.alpha], dtype=np.float32)
    identity = np.eye(3).ravel()
    for a, b in itertools.pairwise(points):
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(
            geom, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), identity, rgba
        )
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, LINE_PIXELS, a, b)
        geom.emission = 1.0
        scene.ngeom += 1


# -- the in-headset menu (vr.menu's panel; drawn here so every view draws it alike) ---------
MENU_COLOURS: dict[str, tuple[int, int, int]] = {
    "frame": (235, 235, 235),
    "highlight": COLOURS["selected"],
    "ray": COLOURS["stroke"],
}
MENU_LINE = 0.002  # [m] panel and row outlines: thin, drawn as GL lines


def menu_drawing(
    top: np.ndarray,
    right: np.ndarray,
    down: np.ndarray,
    *,
    width: float,
    row_height: float,
    labels: Collection[str],
    enabled: Collection[bool],
    highlighted: int | None = None,
    ray: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[tuple[Overlay, ...], tuple[Label, ...], Backdrop]:
    """The menu panel as overlays, labels and its backdrop: the panel's outline, the
    highlighted row's outline in the selection colour, the pointing ray (origin, hit point) in
    the stroke colour, each row's text at its left end ("> " marks the highlighted row, "- " a
    row that picks nothing now; MuJoCo draws labels at a fixed pixel size), a dark backdrop
    behind it all.
    top (3,) [m]: the panel's top centre; right, down (3,): unit axes in its plane."""
    top, right, down = (np.asarray(v, dtype=float) for v in (top, right, down))
    rows = len(labels)
    half = 0.5 * width * right
    overlays: list[Overlay] = []
    out_labels: list[Label] = []

    def rect(y0: float, y1: float) -> np.ndarray:
        a, b = top + y0 * down, top + y1 * down
        return np.array([a - half, a + half, b + half, b - half])

    overlays.append(
        Overlay(rect(0.0, rows * row_height), rgb=MENU_COLOURS["frame"], width=MENU_LINE,
                closed=True)
    )  # fmt: skip
    for i, (text, on) in enumerate(zip(labels, enabled, strict=True)):
        centre = top + (i + 0.5) * row_height * down
        mark = "> " if i == highlighted else ("  " if on else "- ")
        out_labels.append(Label(centre - 0.45 * width * right, mark + text))
    if highlighted is not None and 0 <= highlighted < rows:
        box = rect(highlighted * row_height, (highlighted + 1) * row_height)
        overlays.append(
            Overlay(box, rgb=MENU_COLOURS["highlight"], width=HIGHLIGHT_WIDTH * 0.5, closed=True)
        )
    if ray is not None:
        overlays.append(
            Overlay(np.array([ray[0], ray[1]]), rgb=MENU_COLOURS["ray"], width=MENU_LINE)
        )
    height = rows * row_height
    backdrop = Backdrop(top + 0.5 * height * down, right, down, width, height)
    return tuple(overlays), tuple(out_labels), backdrop


def add_label(scene: mujoco.MjvScene, label: Label) -> None:
    """Add a text label at `label.position` (an invisible point geom carrying the text, which
    `mjr_render` draws)."""
    if scene.ngeom >= scene.maxgeom:
        logger.warning("label dropped: the scene holds at most %d geoms", scene.maxgeom)
        return
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom,
        mujoco.mjtGeom.mjGEOM_SPHERE,
        np.array([0.002, 0.0, 0.0]),
        np.asarray(label.position, dtype=float),
        np.eye(3).ravel(),
        np.array([1.0, 1.0, 1.0, 0.0], dtype=np.float32),
    )
    geom.label = label.text[:99]
    scene.ngeom += 1


BACKDROP_RGBA = (0.05, 0.05, 0.08, 0.6)
BACKDROP_DEPTH = 0.004  # [m] behind the panel's plane, so outlines and texts stay in front


def add_backdrop(scene: mujoco.MjvScene, backdrop: Backdrop) -> None:
    """Add a backdrop to `scene`: one thin box geom."""
    if scene.ngeom >= scene.maxgeom:
        logger.warning("backdrop dropped: the scene holds at most %d geoms", scene.maxgeom)
        return
    right = np.asarray(backdrop.right, dtype=float)
    up = -np.asarray(backdrop.down, dtype=float)
    normal = np.cross(right, up)  # towards the viewer
    frame = np.column_stack([right, up, normal])
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom,
        mujoco.mjtGeom.mjGEOM_BOX,
        np.array([0.5 * backdrop.width, 0.5 * backdrop.height, 0.5 * BACKDROP_DEPTH]),
        np.asarray(backdrop.centre, dtype=float) - BACKDROP_DEPTH * normal,
        frame.ravel(),
        np.array(BACKDROP_RGBA, dtype=np.float32),
    )
    scene.ngeom += 1
