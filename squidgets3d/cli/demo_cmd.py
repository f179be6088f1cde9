"""`squidgets3d demo`: the main job. Replays the bundled axe-chopping recording.

Feeds `scenes/axe_chopper/recordings/demo_chop.jsonl` through the interaction engine (the
same path live input takes), writes the replay's report, before/after pictures of each edit,
a contact sheet of them and the poses as MJCF keyframes into `out/demo/`, and says where they
are. If the bundled recording is missing (a partial checkout), it falls back to rendering
every keyframe of the scene, as the demo did before the engine existed, and says so.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image

import scenes
from squidgets3d.rendering import contact_sheet, render_image, save_png

DEMO_SCENE = "axe_chopper"
DEMO_RECORDING = "demo_chop.jsonl"


def bundled_recording(scene_name: str = DEMO_SCENE) -> Path:
    """Path of the bundled demo recording of a scene (it may not exist)."""
    source = scenes.load(scene_name).source
    folder = source.parent if source is not None else Path(scenes.__file__).parent / scene_name
    return folder / "recordings" / DEMO_RECORDING


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: replay the bundled axe-chopping recording, write pictures and report",
        description=(
            "Replay the bundled axe-chopping recording through the interaction engine and "
            "write report.json, before/after pictures of each edit (edits.png: all of them), "
            "timings.json and keyframes.xml into --out."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="folder for the results")
    p.add_argument(
        "--recording",
        type=Path,
        default=None,
        help=f"replay this recording instead of the bundled {DEMO_RECORDING}",
    )
    p.add_argument("--no-pictures", action="store_true", help="skip the PNGs (faster)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    recording = args.recording if args.recording is not None else bundled_recording()
    if args.recording is None and not recording.is_file():
        print(f"note: the bundled recording {recording} is missing; rendering the keyframes")
        return _keyframes(args.out)
    from squidgets3d.replay import replay

    result = replay(recording, out=args.out, pictures=not args.no_pictures, name=recording.name)
    print(result.summary())
    pictures = [f for f in result.files if f.endswith(".png")]  # edit order, before | after
    if pictures:
        images = [np.asarray(Image.open(args.out / f).convert("RGB")) for f in pictures]
        labels = [f.removesuffix(".png").replace("_", " ") for f in pictures]
        sheet = save_png(contact_sheet(images, labels, columns=2), args.out / "edits.png")
        print(f"pictures: {sheet} (every edit, before | after) and edit_*.png in {args.out}/")
    print("report.json schema: docs/replay.md")
    return 0


def _keyframes(out: Path) -> int:
    """The fallback: each keyframe of the scene from two cameras, and a summary."""
    scene = scenes.load(DEMO_SCENE)
    m = scene.model
    print(scene.summary())
    print(f"  character mass {scene.character_mass():.1f} kg, {len(scene.joints)} joints")
    images, labels = [], []
    cameras = [c for c in ("front", "side") if c in {m.camera(i).name for i in range(m.ncam)}]
    for key in scene.keyframe_names:
        scene.reset(key)
        views = [render_image(scene, camera=c or None, size=(800, 600)) for c in cameras or [""]]
        save_png(np.hstack(views), out / f"{key}.png")
        images += views
        labels += [f"{key} ({c or 'auto'})" for c in cameras or [""]]
    sheet = save_png(
        contact_sheet(images, labels, columns=max(1, len(cameras))), out / "keyframes.png"
    )
    print(f"pictures: {sheet} and one PNG per keyframe in {out}/")
    return 0
