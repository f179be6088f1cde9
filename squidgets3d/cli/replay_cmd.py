"""`squidgets3d replay REC.jsonl`: run a recording through the engine; report and pictures."""

from __future__ import annotations

import argparse
from pathlib import Path

from squidgets3d.events import WORKFLOWS


def add_parser(sub: argparse._SubParsersAction) -> None:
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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from squidgets3d.replay import replay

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
