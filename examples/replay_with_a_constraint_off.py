"""Replay a bundled recording twice, the second time with one constraint switched off.

    python examples/replay_with_a_constraint_off.py OUT_DIR [--recording demo_chop] [--off grips]

Both replays feed the recording's events to a `Session` (the path `squidgets3d replay`
takes); the second is preceded by a `toggle_constraint` action, exactly as a person
pressing the toggle would send it. Prints the plausibility of each edit side by side and
writes the final pose of each replay (strokes drawn in orange) to OUT_DIR.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import scenes
from squidgets3d.engine import EditRecord, Session
from squidgets3d.events import ActionEvent
from squidgets3d.recording import read_recording
from squidgets3d.rendering import COLOURS, Overlay, contact_sheet, render_image, save_png

RECORDINGS = Path(scenes.__file__).resolve().parent / "axe_chopper" / "recordings"
SIZE = (480, 360)


def replay(path: Path, off: str | None) -> tuple[scenes.Scene, list[EditRecord]]:
    """Feed a recording to a fresh Session (with `off` toggled first); scene and records."""
    recording = read_recording(path)
    scene = scenes.load(recording.header.scene)
    scene.reset(str(recording.header.meta.get("keyframe", "stance")))
    session = Session(scene, hold_seconds=1.0)
    if off is not None:
        session.feed(ActionEvent(0.0, "toggle_constraint", off))
    return scene, session.feed_all(recording.events)


def main(argv: list[str] | None = None) -> int:
    """Replay with every default constraint and with `--off` switched off; compare."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path, help="folder for the pictures")
    parser.add_argument("--recording", default="demo_chop", help="a bundled recording's name")
    parser.add_argument("--off", default="grips", help="the default constraint to switch off")
    args = parser.parse_args(argv)
    path = RECORDINGS / f"{args.recording}.jsonl"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in RECORDINGS.glob("*.jsonl")))
        parser.error(f"unknown recording {args.recording!r}; known: {known}")
    pictures, labels = [], []
    runs = {}
    for label, off in (("all constraints", None), (f"{args.off} off", args.off)):
        scene, records = replay(path, off)
        runs[label] = records
        strokes = [Overlay(r.stroke.points, COLOURS["stroke"]) for r in records if r.stroke]
        pictures.append(render_image(scene, camera="side", size=SIZE, overlays=strokes))
        labels.append(label)
    print(f"{'edit':<34} {'plausible':>18} {'balance mm':>18} {'grip drift mm':>18}")
    for a, b in zip(*runs.values(), strict=False):
        if a.plausibility is None or b.plausibility is None:
            continue
        pa, pb = a.plausibility, b.plausibility
        row = (
            f"{a.kind + ' ' + str(a.curve):<34} {pa.plausible!s:>8} / {pb.plausible!s:<7} "
            f"{pa.balance_margin * 1e3:>8.1f} / {pb.balance_margin * 1e3:<7.1f} "
            f"{max(pa.grip_drift.values()) * 1e3:>8.2f} / {max(pb.grip_drift.values()) * 1e3:<7.2f}"
        )
        print(row)
    args.out.mkdir(parents=True, exist_ok=True)
    for label, image in zip(labels, pictures, strict=True):
        save_png(image, args.out / f"{label.replace(' ', '_')}.png")
    save_png(contact_sheet(pictures, labels), args.out / "sheet.png")
    print(f"pictures in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
