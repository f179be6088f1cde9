"""`squidgets3d replay REC.jsonl`: run a recording through the engine; report and pictures."""

from __future__ import annotations

import argparse
from pathlib import Path

from squidgets3d.events import WORKFLOWS


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "replay",
        help="replay a recording through the engine; write report.json, pictures, keyframes",
        description=(
            "Feed a recording (format v1, docs/recording-format.md) to an interaction session "
            "on the recording's scene, exactly as live input would be, and write into --out: "
            "report.json (every selection and edit: curve, energy, alternates, solve result, "
            "plausibility; identical for two replays), timings.json (wall-clock), "
            "edit_NNN_before/after.png (stroke in orange, matched curve in its kind's colour) "
            "and keyframes.xml (each edited pose and the final one as MJCF <key>s)."
        ),
    )
    p.add_argument("recording", type=Path, help="the recording, REC.jsonl")
    p.add_argument("--out", type=Path, default=Path("out/replay"), help="output folder")
    p.add_argument(
        "--mjcf",
        type=Path,
        metavar="FILE",
        help="replay on this MJCF file instead of the recording's scene (default: the "
        "header's meta.mjcf when `vr --mjcf` recorded it, else its registered scene)",
    )
    p.add_argument(
        "--sidecar",
        type=Path,
        metavar="FILE",
        help="with --mjcf: the sidecar to apply (default: FILE's <stem>.squidgets.json if any)",
    )
    p.add_argument(
        "--workflow",
        choices=WORKFLOWS,
        default=None,
        help="starting workflow (default one_stroke; the recording's set_workflow still apply)",
    )
    p.add_argument("--no-pictures", action="store_true", help="skip the before/after PNGs")
    p.add_argument(
        "--no-hold-check",
        action="store_true",
        help="skip simulating each keyframe 2 s with its holding ctrl (report.json holds)",
    )
    p.add_argument(
        "--hold",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="simulated hold in each plausibility report (slow; default 0: none)",
    )
    p.add_argument(
        "--progress",
        choices=("auto", "on", "off"),
        default="auto",
        help="progress bar on stderr (auto: on a terminal, for long recordings)",
    )
    p.add_argument(
        "--watch",
        action="store_true",
        help="play the recording back in a desktop window at its recorded speed instead "
        "(the camera follows the recorded head; space pauses, Q quits; needs a display)",
    )
    p.add_argument(
        "--speed", type=float, default=1.0, help="with --watch: playback speed (default 1)"
    )
    p.add_argument(
        "--exit-at-end", action="store_true", help="with --watch: close after the last event"
    )
    p.set_defaults(func=run)


def _watch(args: argparse.Namespace) -> int:
    from squidgets3d.desktop import watch_recording
    from squidgets3d.errors import InputError

    if not (args.speed > 0 and args.speed < 1000):
        raise InputError(f"--speed: expected a factor in (0, 1000), got {args.speed}")
    summary = watch_recording(
        args.recording,
        speed=args.speed,
        exit_at_end=args.exit_at_end,
        mjcf=args.mjcf,
        sidecar=args.sidecar,
    )
    last = next((r for r in reversed(summary.records) if r.curve), None)
    print(
        f"watched {summary.recording}: {summary.fed}/{summary.events} events, "
        f"{len(summary.records)} records, {summary.frames} frames"
        + (f"; last curve {last.curve} ({last.kind})" if last is not None else "")
    )
    return 0


def run(args: argparse.Namespace) -> int:
    from squidgets3d.replay import replay

    if args.watch:
        return _watch(args)

    result = replay(
        args.recording,
        out=args.out,
        workflow=args.workflow,
        pictures=not args.no_pictures,
        hold_seconds=args.hold,
        progress={"auto": None, "on": True, "off": False}[args.progress],
        mjcf=args.mjcf,
        sidecar=args.sidecar,
        hold_check=not args.no_hold_check,
    )
    print(result.summary())
    return 0
