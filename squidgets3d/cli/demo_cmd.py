"""`squidgets3d demo`: the main job. Replays the bundled axe-chopping recordings.

Feeds `scenes/axe_chopper/recordings/demo_chop.jsonl` through the interaction engine (the
same path live input takes), writes the replay's report, before/after pictures of each edit,
a contact sheet of them and the poses as MJCF keyframes into `out/demo/`; then the bookmark
take `bookmark_chop.jsonl` (stance, raise and strike bookmarked, chained and scrubbed) into
`out/demo/bookmarks/`, with the chain's contact sheet, its timed keyframes and the saved
session; and says where they are. If the bundled recording is missing (a partial
checkout), it falls back to rendering every keyframe of the scene, and says so.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

import scenes
from squidgets3d.rendering import contact_sheet, framing_camera, render_image, save_png

DEMO_SCENE = "axe_chopper"
DEMO_RECORDING = "demo_chop.jsonl"
BOOKMARK_RECORDING = "bookmark_chop.jsonl"


def bundled_recording(scene_name: str = DEMO_SCENE, name: str = DEMO_RECORDING) -> Path:
    """Path of a bundled recording of a scene (it may not exist)."""
    source = scenes.load(scene_name).source
    folder = source.parent if source is not None else Path(scenes.__file__).parent / scene_name
    return folder / "recordings" / name


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: replay the bundled axe-chopping recording, write pictures and report",
        description=(
            "Replay the bundled axe-chopping recording through the interaction engine and "
            "write report.json, before/after pictures of each edit (edits.png: all of them), "
            "timings.json and keyframes.xml into --out; then the bundled bookmark take "
            f"({BOOKMARK_RECORDING}) into --out/bookmarks, with its chain's contact sheet "
            "(chain_chain_1.png), timed keyframes and session.json."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="folder for the results")
    p.add_argument(
        "--recording",
        type=Path,
        default=None,
        help=f"replay only this recording instead of the bundled {DEMO_RECORDING} and "
        f"{BOOKMARK_RECORDING}",
    )
    p.add_argument("--no-pictures", action="store_true", help="skip the PNGs (faster)")
    p.add_argument(
        "--mjcf",
        type=Path,
        metavar="FILE",
        help="any MJCF file instead of the axe scene: replay --recording on it, or without "
        "one, list its derived definition and picture its rest pose and keyframes",
    )
    p.add_argument(
        "--sidecar",
        type=Path,
        metavar="FILE",
        help="with --mjcf: the sidecar to apply (default: FILE's <stem>.squidgets.json if any)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.sidecar is not None and args.mjcf is None:
        raise scenes.SceneValueError("--sidecar goes with --mjcf FILE")
    if args.mjcf is not None:
        if args.recording is not None:
            _replay(
                args.recording,
                args.out,
                pictures=not args.no_pictures,
                mjcf=args.mjcf,
                sidecar=args.sidecar,
            )
            return 0
        scene = scenes.load_mjcf(args.mjcf, sidecar=args.sidecar)
        print(scenes.describe_definition(scene.definition))
        return _keyframes(args.out, scene)
    recording = args.recording if args.recording is not None else bundled_recording()
    if args.recording is None and not recording.is_file():
        print(f"note: the bundled recording {recording} is missing; rendering the keyframes")
        return _keyframes(args.out)
    _replay(recording, args.out, pictures=not args.no_pictures)
    bookmarks = bundled_recording(name=BOOKMARK_RECORDING)
    if args.recording is None and bookmarks.is_file():
        print()
        _replay(bookmarks, args.out / "bookmarks", pictures=not args.no_pictures)
    print("report.json schema: docs/replay.md; bookmarks: docs/bookmarks.md")
    return 0


def _replay(
    recording: Path,
    out: Path,
    *,
    pictures: bool,
    mjcf: Path | None = None,
    sidecar: Path | None = None,
) -> None:
    from squidgets3d.replay import replay

    result = replay(
        recording,
        out=out,
        pictures=pictures,
        name=recording.name,
        mjcf=mjcf,
        sidecar=sidecar,
        hold_check=True,
    )
    lines = result.summary().splitlines()
    pictured = [e for e in result.report["edits"] if e["pictures"]]
    if pictured:  # edit order, before | after
        images, labels = [], []
        for entry in pictured:
            for when in ("before", "after"):
                picture = out / entry["pictures"][when]
                images.append(np.asarray(Image.open(picture).convert("RGB")))
                labels.append(f"edit {entry['index']} {when}: {edit_label(entry)}")
        sheet = save_png(contact_sheet(images, labels, columns=2), out / "edits.png")
        # the demo's pictures line (with the contact sheet) instead of the replay's
        sheet_line = f"pictures: {sheet} (every edit, before | after) and edit_*.png in {out}/"
        lines = [sheet_line if line.startswith("pictures: ") else line for line in lines]
    for entry in result.report["edits"]:  # each edit that did not converge: why, below it
        reason = why_not_converged(entry)
        if reason is None:
            continue
        why = f"    why not converged: {reason}"
        at = next(
            (i for i, t in enumerate(lines) if t.startswith(f"  t={entry['time']:.2f}s ")), None
        )
        lines.insert(len(lines) if at is None else at + 1, why)
    print("\n".join(lines))


# A joint this close to its range's end [rad] (0.5 degrees), or a balance margin this small
# [m], counts as the limit that stopped the solve.
AT_LIMIT = np.radians(0.5)
AT_BALANCE_EDGE = 1e-3


def edit_label(entry: dict[str, Any]) -> str:
    """An edit in a few words for its pictures: the curve, its energy, the solve's outcome."""
    words = [entry["curve"] or entry["subject"] or entry["kind"]]
    if entry["energy"] is not None:
        words.append(f"energy {entry['energy']:.2f}")
    solve = entry["solve"]
    if solve is not None:
        fit = f"{solve['fit_max'] * 1e3:.1f} mm"
        words.append(f"converged, fit {fit}" if solve["converged"] else f"NOT converged, {fit} off")
    return ", ".join(words)


def why_not_converged(entry: dict[str, Any]) -> str | None:
    """One line on why an edit of the report (docs/replay.md) did not converge, from what
    its record holds: the constraints holding it (`selection`'s `blocked_by`, or its
    `fit_without`: the fit with each switched off alone), the solve's status, a joint or
    the balance at its limit; None when it converged or is not a solve."""
    from squidgets3d.solve import DEFAULT_TOL

    solve = entry["solve"]
    if solve is None or solve["converged"]:
        return None
    off = (
        f"{solve['fit_max'] * 1e3:.1f} mm from the stroke "
        f"(converging means within {DEFAULT_TOL * 1e3:g} mm)"
    )
    selection = entry.get("selection") or {}
    held = selection.get("blocked_by") or []  # (on strokes that selected nothing)
    if held:
        return f"held by {', '.join(held)} {off}; switched off, the curve reaches the stroke"
    moved = ", ".join(selection.get("attributes") or []) or "its joints"
    # constraints that, switched off alone, bring the curve closer by more than the
    # solve's tolerance (`fit_without`)
    fits = selection.get("fit_without") or {}
    closer = sorted(
        (fit, name) for name, fit in fits.items() if fit < solve["fit_max"] - DEFAULT_TOL
    )
    if closer and closer[0][0] <= DEFAULT_TOL:
        return f"held by {closer[0][1]} {off}; switched off, the solve converges"
    if closer:
        names = " and ".join(name for _, name in closer)
        without = ", ".join(f"{name} off: {fit * 1e3:.1f} mm" for fit, name in closer)
        return (
            f"{off}; {names} hold{'s' if len(closer) == 1 else ''} it back ({without}); "
            f"beyond that, moving {moved} brings the curve no closer"
        )
    if solve["status"] == "fallback":
        return f"the solved pose broke a constraint, so the pose before was kept ({off})"
    if solve["status"] == "qp_failed":
        return f"the constrained step found no solution: constraints in conflict ({off})"
    if solve["status"] == "max_iters":
        return f"out of iterations ({solve['iterations']}) {off}"
    plausibility = entry.get("plausibility") or {}
    if plausibility.get("joint_limit_margin", np.inf) < AT_LIMIT:
        return f"{plausibility['tightest_joint']} is at its joint limit, {off}"
    if plausibility.get("balance_margin", np.inf) < AT_BALANCE_EDGE:
        return f"the character is at the edge of its balance, {off}"
    return (
        f"{solve['status']} after {solve['iterations']} iterations {off}; no joint at a limit, "
        f"no constraint violated: with the constraints on, moving {moved} brings the curve "
        "no closer"
    )


def _keyframes(out: Path, scene: scenes.Scene | None = None) -> int:
    """The fallback (and `--mjcf` without a recording): the scene's start pose and each of
    its keyframes from the model's default view and from its side, one camera each for
    every pose (framed on all of them: nothing is cut off in any), and a summary."""
    from squidgets3d.replay import SIDE_TURN

    scene = scene if scene is not None else scenes.load(DEMO_SCENE)
    print(scene.summary())
    print(f"  character mass {scene.character_mass():.1f} kg, {len(scene.joints)} joints")
    keys: list[str | None] = list(scene.keyframe_names)
    if scene.definition.default_keyframe is None:
        keys.insert(0, None)  # the rest pose
    poses = []
    for key in keys:
        scene.reset(key)
        poses.append(scene.qpos)
    size = (800, 600)
    front = framing_camera(scene, poses, size=size)
    side = framing_camera(scene, poses, size=size, azimuth=front.azimuth + SIDE_TURN)
    images, labels = [], []
    for key, q in zip(keys, poses, strict=True):
        scene.set_qpos(q)
        views = [render_image(scene, camera=c, size=size) for c in (front, side)]
        label = key or "rest"
        save_png(np.hstack(views), out / f"{label}.png")
        images += views
        labels += [f"{label} (default view)", f"{label} (turned {-SIDE_TURN:g} deg)"]
    sheet = save_png(contact_sheet(images, labels, columns=2), out / "keyframes.png")
    print(f"pictures: {sheet} and one PNG per keyframe in {out}/")
    return 0
