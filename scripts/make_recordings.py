"""Synthesise the bundled recordings of the axe-chopping scene (recording format v1).

    python scripts/make_recordings.py                   # scenes/axe_chopper/recordings/
    python scripts/make_recordings.py --out DIR --only demo_chop click_select

Each recording is a person in VR: a head at eye height ~1.7 m that walks up from ~1.6 m
away to draw, a right controller moving at hand speed (~0.5 m/s) at 90 Hz with trigger ramps,
strokes drawn over or near a target curve's world points (computed from the scene at the
recording's starting keyframe: only the scene's kinematics and its abstraction curves, never
the solve, so that the files do not change with it) with noise measured on the real
CHI 2017 mid-air strokes (`scripts/_synthetic_vr.py`), button presses and squeeze holds.
Deterministic: each recording has its own seed, the header's start time is fixed, and the
same inputs write the same bytes. See docs/recordings.md.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _synthetic_vr import MidairNoise, Take  # noqa: E402

import scenes  # noqa: E402
from scenes import Scene  # noqa: E402
from squidgets3d.curves import SquidgetCurve, abstraction_curves, rig_curves  # noqa: E402
from squidgets3d.recording import RecordingHeader, RecordingWriter  # noqa: E402

OUT = ROOT / "scenes" / "axe_chopper" / "recordings"
START_TIME = "2026-12-12T12:00:00Z"  # fixed: informational only, and files stay byte-stable
GENERATOR = "scripts/make_recordings.py v1"
# Where the person stands to draw: eye ~1.6 m high (leaning in a little), looking at the
# character's right side and the axe; and where they start, ~1.6 m from the pelvis.
START_EYE = np.array([0.55, -1.55, 1.72])
DRAW_EYE = np.array([0.60, -0.85, 1.62])
LOOK_AT = np.array([0.55, 0.0, 0.95])


@dataclass
class Context:
    """The scene at the starting keyframe, the noise model, one take and its intent."""

    scene: Scene
    noise: MidairNoise
    take: Take
    expect: dict[str, Any]

    def site(self, name: str) -> np.ndarray:
        """(3,) [m] world position of a site at the starting keyframe."""
        return self.scene.data.site(name).xpos.copy()

    def rig(self, name: str) -> SquidgetCurve:
        """The rig curve `rig:<name>`."""
        return {c.name: c for c in rig_curves(self.scene)}[f"rig:{name}"]

    def points(self, curve: SquidgetCurve) -> np.ndarray:
        """(k, 3) [m] the curve's world points at the starting keyframe."""
        return curve.world_points(self.scene.data)

    def axe_silhouette(self) -> np.ndarray:
        """(k, 3) [m] the longest axe silhouette seen from the drawing eye (the head pose)."""
        curves = [c for c in abstraction_curves(self.scene, self.take.eye) if ":axe:" in c.name]
        best = max(
            curves,
            key=lambda c: float(np.sum(np.linalg.norm(np.diff(self.points(c), axis=0), axis=1))),
        )
        return self.points(best)


def _rounded(point: np.ndarray) -> list[float]:
    """A point for the header's meta, to 1 um (stable against last-digit changes)."""
    return [round(float(v), 6) for v in point]


def _rotate(points: np.ndarray, centre: np.ndarray, axis: str, degrees: float) -> np.ndarray:
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    rot = {
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]
    return (points - centre) @ rot.T + centre


# ----------------------------------------------------------------------- the stories
def _axe_onto_log(ctx: Context, *, silhouette: bool) -> None:
    """One stroke over the axe drawn 9 cm further out: blade edge onto the log top's centre.

    silhouette: draw the axe's outline as seen (else the handle: knob end to head centre).
    """
    shift = ctx.site("log_top_centre") - ctx.site("axe_blade_edge")
    shift[2] = 0.0
    ctx.expect["blade_target"] = _rounded(ctx.site("axe_blade_edge") + shift)
    handle = ctx.rig("axe_handle")
    path = (ctx.axe_silhouette() if silhouette else ctx.points(handle)) + shift
    ctx.take.draw(path, scale=0.5)


def _arm_elbow_out(ctx: Context, *, degrees: float = 30.0) -> None:
    """The right arm drawn with its elbow swung out and up about the shoulder-grip axis."""
    arm = ctx.rig("right_arm")
    path = ctx.points(arm)
    axis = (path[2] - path[0]) / np.linalg.norm(path[2] - path[0])
    a, rel = np.radians(degrees), path[1] - path[0]
    path[1] = path[0] + (
        rel * np.cos(a) + np.cross(axis, rel) * np.sin(a) + axis * (axis @ rel) * (1 - np.cos(a))
    )
    ctx.take.draw(path, scale=0.5)
    ctx.expect.setdefault("elbow_targets", []).append(_rounded(path[1]))


def _upright(ctx: Context, degrees: float = -6.0) -> np.ndarray:
    loa = ctx.rig("line_of_action")
    path = _rotate(ctx.points(loa), ctx.site("pelvis_centre"), "y", degrees)
    ctx.take.draw(path, scale=0.5)
    return path


def demo_chop(ctx: Context) -> str:
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    ctx.take.wait(0.4)
    _axe_onto_log(ctx, silhouette=True)
    ctx.take.wait(0.5)
    _arm_elbow_out(ctx)
    ctx.take.wait(0.5)
    _upright(ctx)
    ctx.take.wait(0.4)
    ctx.expect.update(
        kinds=["one_stroke", "one_stroke", "one_stroke"],
        curves=["silhouette:axe:0", "rig:right_arm", "rig:line_of_action"],
    )
    return (
        "Demo: from stance, a one-stroke over the axe's silhouette drawn 9 cm further out "
        "brings the blade edge onto the centre of the log's top; then the right arm is drawn "
        "with its elbow swung 30 degrees up and out (as far as the grips allow); then the "
        "line of action 6 degrees more upright. Grips and feet hold throughout."
    )


def one_stroke_axe(ctx: Context) -> str:
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    ctx.take.wait(0.3)
    _axe_onto_log(ctx, silhouette=True)
    ctx.take.wait(0.4)
    ctx.expect.update(kinds=["one_stroke"], curves=["silhouette:axe:0"])
    return (
        "One stroke over the axe's silhouette (as seen from the drawing eye), drawn 9 cm "
        "further out: intended, the blade edge lands on the centre of the log's top."
    )


def select_manipulate_arm(ctx: Context) -> str:
    ctx.take.action("set_workflow", "select_manipulate")
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    arm = ctx.rig("right_arm")
    ctx.take.draw(ctx.points(arm), scale=0.6)  # select: over the arm as it is
    ctx.take.wait(0.4)
    _arm_elbow_out(ctx)  # manipulate: elbow swung out
    ctx.take.wait(0.3)
    ctx.take.press("thumbstick")  # deselect
    ctx.take.wait(0.3)
    ctx.expect.update(kinds=["select", "manipulate"], curves=["rig:right_arm", "rig:right_arm"])
    return (
        "select_manipulate: a stroke over the right arm selects it, a second stroke with the "
        "elbow swung 30 degrees out moves it there; thumbstick click deselects."
    )


def select_drag_line_of_action(ctx: Context) -> str:
    ctx.take.action("set_workflow", "select_drag")
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    loa = ctx.rig("line_of_action")
    ctx.take.draw(ctx.points(loa), scale=0.6)
    ctx.take.wait(0.3)
    offset = np.array([-0.05, 0.0, 0.0])
    ctx.take.drag(offset, seconds=1.0)
    ctx.take.wait(0.3)
    ctx.expect.update(
        kinds=["select", "drag"],
        curves=["rig:line_of_action", "rig:line_of_action"],
        drag_offset=offset.tolist(),
    )
    return (
        "select_drag: a stroke over the line of action selects it, then squeeze held while "
        "the hand moves 5 cm back drags it (solved every frame), released."
    )


def click_select(ctx: Context) -> str:
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    knee = ctx.site("right_knee")
    ctx.take.click(knee)
    ctx.take.wait(0.4)
    ctx.expect.update(kinds=["select"], curves=["rig:right_leg"], click=_rounded(knee))
    return "A click (trigger pressed and released in place) at the right knee selects the leg."


def rig_curve_gaze(ctx: Context) -> str:
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    gaze = ctx.rig("gaze")
    path = _rotate(ctx.points(gaze), ctx.site("eyes"), "z", -15.0)
    ctx.take.draw(path, scale=0.5)
    ctx.take.wait(0.4)
    ctx.expect.update(kinds=["one_stroke"], curves=["rig:gaze"], gaze_tip=_rounded(path[-1]))
    return "A rig-curve edit: the gaze curve drawn 15 degrees to the right turns the head."


def nothing_selected(ctx: Context) -> str:
    """From where they stand, a stroke in the air in front of the person, ~1 m from anything."""
    ctx.take.wait(0.3)
    far = np.array([[0.25, -1.15, 1.25], [0.4, -1.12, 1.35], [0.55, -1.15, 1.3]])
    ctx.take.draw(far, scale=0.6)
    ctx.take.wait(0.4)
    ctx.expect.update(kinds=["nothing_selected"], curves=[None])
    return (
        "A stroke in the air just in front of the person, about 1 m from every curve of the "
        "character: nothing is selected and the pose does not change."
    )


def next_candidate(ctx: Context) -> str:
    # With both feet planted neither leg can move (a stroke asking it is refused, naming
    # planted_feet): they are let go first.
    ctx.take.action("toggle_constraint", "planted_feet")
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    left, right = ctx.rig("left_leg"), ctx.rig("right_leg")
    # Meant for the right leg, drawn closer to the left one: the left leg is picked first.
    path = ctx.points(right) + 0.55 * (ctx.points(left) - ctx.points(right)).mean(axis=0)
    ctx.take.draw(path, scale=0.3)
    ctx.take.wait(0.5)
    ctx.take.press("a")
    ctx.take.wait(0.4)
    ctx.expect.update(
        kinds=["constraint", "one_stroke", "correction"],
        curves=[None, "rig:left_leg", "rig:right_leg"],
    )
    return (
        "Planted feet switched off, then a stroke meant for the right leg drawn closer to the "
        "left one: the left leg is picked; pressing 'a' (next candidate) re-applies the "
        "stroke to the right leg."
    )


def axis_lock(ctx: Context) -> str:
    """The line of action more upright while the head is kept level (a rotation lock)."""
    ctx.take.action("toggle_constraint", "keep_head_level")
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    _upright(ctx, -5.0)
    ctx.take.wait(0.4)
    # the toggle is an undoable step of its own: a "constraint" record
    ctx.expect.update(kinds=["constraint", "one_stroke"], curves=[None, "rig:line_of_action"])
    return (
        "The line of action drawn 5 degrees more upright while the head is kept level: the "
        "scene's declared-off lock keep_head_level (no rotation about world x and y) is "
        "switched on first with a toggle_constraint action."
    )


def balance_tip(ctx: Context) -> str:
    """The line of action selected, then pulled far sideways: a lean that would tip a person."""
    ctx.take.action("set_workflow", "select_manipulate")
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    loa = ctx.rig("line_of_action")
    ctx.take.draw(ctx.points(loa), scale=0.5)
    ctx.take.wait(0.4)
    path = ctx.points(loa)
    # The whole line (pelvis included) drawn 0.3 m to the character's right, its top
    # leaning a further 0.3 m: the centre of mass would leave the feet's support.
    lean = np.array([0.0, -0.3, -0.05])
    path += lean + np.linspace(0.0, 1.0, path.shape[0])[:, None] * np.array([0.0, -0.3, 0.0])
    ctx.take.draw(path, scale=0.5)
    ctx.take.wait(0.4)
    ctx.expect.update(
        kinds=["select", "manipulate"],
        curves=["rig:line_of_action", "rig:line_of_action"],
        lean=lean.tolist(),
    )
    return (
        "select_manipulate: the line of action selected, then drawn 0.3 m to the character's "
        "right with its top leaning a further 0.3 m: the centre of mass would leave the feet's "
        "support (margin -0.10 m without balance); the solve keeps it inside with the declared "
        "0.02 m margin and stops short of the stroke."
    )


def tracking_lost(ctx: Context) -> str:
    ctx.take.walk(DRAW_EYE, LOOK_AT)
    arm = ctx.rig("right_arm")
    path = ctx.points(arm)
    ctx.take.draw(path, scale=0.5, lose_tracking=(0.6, 0.4))
    ctx.take.wait(0.4)
    ctx.expect.update(kinds=["one_stroke"], curves=["rig:right_arm"], end="tracking_lost")
    return (
        "Tracking lost 60% into a stroke over the right arm for 0.4 s: the stroke ends "
        "cleanly at its last valid sample and still selects the arm."
    )


# Where the person stands to bookmark: in front of the "poses" canvas, within arm's reach.
BOOKMARK_EYE = np.array([0.40, -1.05, 1.62])
TICK_SPOTS = (-0.15, 0.0, 0.15)  # [m] along the canvas width: stance, raise, strike


def _at_keyframe(ctx: Context, key: str) -> mujoco.MjData:
    data = mujoco.MjData(ctx.scene.model)
    data.qpos[:] = ctx.scene.keyframe_qpos(key)
    mujoco.mj_kinematics(ctx.scene.model, data)
    return data


def _tick(ctx: Context, u: float) -> np.ndarray:
    """A short tick mark (8 cm, slanted) on the canvas at `u` [m] along its width."""
    canvas = ctx.scene.definition.canvases[0]
    from squidgets3d.bookmarks import Canvas

    c = Canvas.from_spec(canvas)
    uv = np.array([[u - 0.025, -0.035], [u, 0.0], [u + 0.035, 0.05]])
    return c.from_plane(uv) + 0.01 * c.normal


def _carry_axe(ctx: Context, start: str, goal: str) -> None:
    """Select the axe handle (a stroke over it where keyframe `start` has it), grab it at its
    upper grip and carry it, turning the hand with it, to where keyframe `goal` has it."""
    a, b = _at_keyframe(ctx, start), _at_keyframe(ctx, goal)
    handle = ctx.rig("axe_handle")
    ctx.take.draw(handle.world_points(a), scale=0.6)
    ctx.take.wait(0.3)
    grip = int(np.flatnonzero(handle.bodies)[2])  # axe_grip_high
    ra, rb = a.xmat[handle.bodies[grip]].reshape(3, 3), b.xmat[handle.bodies[grip]].reshape(3, 3)
    ctx.take.reach(handle.world_points(a)[grip])
    ctx.take.grab_move(handle.world_points(b)[grip], rb @ ra.T, seconds=1.6)
    ctx.take.wait(0.3)


def bookmark_chop(ctx: Context) -> str:
    canvas = ctx.scene.definition.canvases[0]
    centre = np.asarray(canvas.centre)
    ctx.take.action("set_workflow", "select_drag")
    poses = [("stance", None), ("raise", "stance"), ("strike", "raise")]
    for (key, previous), u in zip(poses, TICK_SPOTS, strict=True):
        if previous is not None:
            ctx.take.walk(DRAW_EYE, LOOK_AT)
            _carry_axe(ctx, previous, key)
        ctx.take.walk(BOOKMARK_EYE, centre)
        ctx.take.draw(_tick(ctx, u), scale=1.0, hooks=False)
        ctx.take.wait(0.3)
    from squidgets3d.bookmarks import Canvas

    c = Canvas.from_spec(canvas)
    ctx.take.draw(c.from_plane([[-0.22, 0.0], [0.22, 0.0]]) + 0.01 * c.normal, hooks=False)
    ctx.take.wait(0.3)
    # scrub: squeeze and move the hand along the chain from the first tick to the last
    ctx.take.reach(c.from_plane([[TICK_SPOTS[0], 0.0]])[0])
    ctx.take.grab_move(c.from_plane([[TICK_SPOTS[-1], 0.0]])[0], np.eye(3), seconds=2.5)
    ctx.take.wait(0.3)
    # a tick across the path halfway between the first two bookmarks: the pose there
    half = 0.5 * (TICK_SPOTS[0] + TICK_SPOTS[1])
    ctx.take.draw(c.from_plane([[half, -0.05], [half + 0.01, 0.05]]) + 0.01 * c.normal, hooks=False)
    ctx.take.wait(0.3)
    ctx.take.draw(_tick(ctx, TICK_SPOTS[1]), scale=1.0, hooks=False)  # retrace "raise"
    ctx.take.wait(0.3)
    ctx.take.press("b")  # undo the restore
    ctx.take.wait(0.2)
    ctx.take.action("redo")
    ctx.take.wait(0.3)
    steps = [  # (record kind, curve) in order
        ("bookmark", "bookmark:bookmark_1"),
        ("select", "rig:axe_handle"),
        ("drag", "rig:axe_handle"),
        ("bookmark", "bookmark:bookmark_2"),
        ("select", "rig:axe_handle"),
        ("drag", "rig:axe_handle"),
        ("bookmark", "bookmark:bookmark_3"),
        ("chain", "chain:chain_1"),
        ("scrub", "chain:chain_1"),
        ("scrub", "chain:chain_1"),
        ("restore", "bookmark:bookmark_2"),
    ]  # then an undo and a redo (which the outcome tests check on their own)
    ctx.expect.update(
        kinds=[k for k, _ in steps], curves=[c for _, c in steps], half_parameter=0.25
    )
    return (
        "Bookmarks: from stance, a tick on the 'poses' canvas bookmarks it; the axe is "
        "grabbed (select_drag) and carried overhead to where the raise keyframe holds it, "
        "bookmarked; carried down onto the log as in the strike keyframe, bookmarked. A "
        "stroke across the three ticks chains them; squeezing and moving the hand along the "
        "chain scrubs from stance to strike; a tick across the path halfway between the "
        "first two sets the blend there; retracing the middle tick restores the raise pose "
        "exactly; undo and redo."
    )


@dataclass(frozen=True)
class Spec:
    """One bundled recording: its file stem, seed, start keyframe and story."""

    name: str
    seed: int
    keyframe: str
    story: Callable[[Context], str]


SPECS: tuple[Spec, ...] = (
    Spec("demo_chop", 1001, "stance", demo_chop),
    Spec("one_stroke_axe_onto_log", 1002, "stance", one_stroke_axe),
    Spec("select_manipulate_arm", 1003, "stance", select_manipulate_arm),
    Spec("select_drag_line_of_action", 1004, "stance", select_drag_line_of_action),
    Spec("click_select", 1005, "stance", click_select),
    Spec("rig_curve_gaze", 1006, "stance", rig_curve_gaze),
    Spec("nothing_selected", 1007, "stance", nothing_selected),
    Spec("next_candidate", 1008, "stance", next_candidate),
    Spec("axis_lock", 1009, "stance", axis_lock),
    Spec("balance_tip", 1010, "stance", balance_tip),
    Spec("tracking_lost", 1011, "stance", tracking_lost),
    Spec("bookmark_chop", 1012, "stance", bookmark_chop),
)


def make(spec: Spec, noise: MidairNoise, out: Path) -> Path:
    """Write one recording to `out/<name>.jsonl` (overwriting); return its path."""
    scene = scenes.load("axe_chopper")
    scene.reset(spec.keyframe)
    mujoco.mj_forward(scene.model, scene.data)
    rng = np.random.default_rng(spec.seed)
    take = Take(noise, rng, eye=START_EYE, look_at=LOOK_AT)
    ctx = Context(scene, noise, take, {})
    take.wait(0.3)
    description = spec.story(ctx)
    header = RecordingHeader(
        scene="axe_chopper",
        device="synthetic",
        profile="synthetic",
        start_time=START_TIME,
        meta={
            "generator": GENERATOR,
            "seed": spec.seed,
            "keyframe": spec.keyframe,
            "description": description,
            "expect": ctx.expect,
            "noise": noise.to_json(),
        },
    )
    path = out / f"{spec.name}.jsonl"
    with RecordingWriter(path, header, overwrite=True, fsync_interval=60.0) as writer:
        writer.write_all(take.events)
    return path


def main(argv: list[str] | None = None) -> int:
    """Command line: write the recordings (all, or the ones named with --only)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=OUT, help=f"folder (default {OUT})")
    parser.add_argument("--only", nargs="*", default=None, help="recording names to write")
    args = parser.parse_args(argv)
    known = [s.name for s in SPECS]
    unknown = sorted(set(args.only or ()).difference(known))
    if unknown:
        parser.error(f"unknown recordings {unknown}; known: {', '.join(known)}")
    args.out.mkdir(parents=True, exist_ok=True)
    noise = MidairNoise.calibrate()
    for spec in SPECS:
        if args.only is None or spec.name in args.only:
            path = make(spec, noise, args.out)
            print(f"{path}  {path.stat().st_size / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
