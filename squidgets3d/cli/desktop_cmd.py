"""`squidgets3d desktop`: pose a scene with the mouse in a window; every session records itself."""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import signal
from pathlib import Path

from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.cli._args import add_scene_arguments, image_size, scene_from_args, vector3
from squidgets3d.errors import InputError

DEFAULT_SESSION_DIR = Path("out") / "sessions"


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "desktop",
        help="pose a scene with the mouse in a window (no headset); records the session",
        description=(
            "Open a window with the scene rendered by MuJoCo and its curves drawn in the "
            "paper's colours. Strokes drawn with the left mouse button are lifted to 3D (the "
            "surface under the cursor, else a view-facing plane) and fed with the camera as "
            "the head to the same engine as `vr` and `replay`; right-drag rotates, middle "
            "(or shift+right) drag pans, the wheel zooms; H shows every key. Every session "
            "is recorded (format v1, replay it with `squidgets3d replay FILE`) and autosaved. "
            "Exit status: 0 done, 2 no display (one line) or bad options."
        ),
    )
    add_scene_arguments(p)
    p.add_argument(
        "--record",
        type=Path,
        metavar="FILE",
        help="recording to write (default: out/sessions/<scene>-desktop-<UTC time>.jsonl)",
    )
    p.add_argument(
        "--size", type=image_size, default=(1280, 720), metavar="WxH", help="window size"
    )
    p.add_argument(
        "--workflow",
        choices=("one_stroke", "select_manipulate", "select_drag"),
        help="start in this workflow (recorded as an action at t = 0; keys 1-3 switch)",
    )
    p.add_argument(
        "--eye", type=vector3, metavar="X,Y,Z", help="start the camera here [m] (with --look-at)"
    )
    p.add_argument(
        "--look-at",
        type=vector3,
        metavar="X,Y,Z",
        help="point the starting camera looks at [m] (default: a view framing the character; "
        "Home returns to the starting view)",
    )
    p.add_argument("--frames", type=int, metavar="N", help="stop after N frames")
    p.add_argument("--no-vsync", action="store_true", help="do not wait for the display's refresh")
    p.add_argument(
        "--autosave",
        type=Path,
        metavar="FILE",
        help="session file rewritten after every step (default: the recording's name with "
        ".session.json; refused if it exists)",
    )
    p.add_argument(
        "--state-file",
        type=Path,
        metavar="FILE",
        help="keep a JSON file of what the window shows (camera, view, selection, pose, "
        "frames) up to date, for scripts and tests",
    )
    p.add_argument(
        "--summary", type=Path, metavar="FILE", help="also write the session summary as JSON"
    )
    p.set_defaults(func=run)


def _ms(seconds: object) -> str:
    return (
        "n/a"
        if not isinstance(seconds, float) or seconds != seconds
        else f"{1000 * seconds:.1f} ms"
    )


def default_recording_path(scene_name: str) -> Path:
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S.%fZ")
    return DEFAULT_SESSION_DIR / f"{scene_name}-desktop-{stamp}.jsonl"


def run(args: argparse.Namespace) -> int:
    from squidgets3d.desktop import DesktopApp, DesktopWindow
    from squidgets3d.engine import Session
    from squidgets3d.events import ActionEvent

    if args.frames is not None and args.frames < 1:
        raise InputError(f"--frames: expected a positive count, got {args.frames}")
    camera = None
    if args.eye is not None or args.look_at is not None:
        if args.eye is None or args.look_at is None:
            raise InputError("--eye and --look-at go together")
        from squidgets3d.rendering import camera_looking_from

        camera = camera_looking_from(args.eye, args.look_at)
    scene = scene_from_args(args)
    scene_name = scene.name
    record = args.record if args.record is not None else default_recording_path(scene_name)
    if record.exists():
        raise InputError(f"--record: {record} already exists; choose another file")
    autosave = args.autosave or record.with_name(
        record.name.removesuffix(".jsonl") + ".session.json"
    )
    if autosave.exists():
        raise InputError(f"--autosave: {autosave} already exists; choose another file")
    from squidgets3d.cli.vr_cmd import scene_meta  # the mjcf/sidecar that `replay` reads

    meta: dict[str, object] = scene_meta(args)
    if args.keyframe:
        meta["keyframe"] = args.keyframe
    window = DesktopWindow(
        scene.model, width=args.size[0], height=args.size[1], vsync=not args.no_vsync
    )
    window.open()  # no display: DisplayUnavailable, one line, before anything is written
    try:
        autosave.parent.mkdir(parents=True, exist_ok=True)
        app = DesktopApp(
            scene,
            scene_name,
            record,
            window,
            session=Session(scene, autosave=autosave),
            camera=camera,
            meta=meta,
            state_file=args.state_file,
        )
        if args.workflow:
            app.emit(ActionEvent(0.0, "set_workflow", args.workflow))
        previous = {s: signal.signal(s, lambda *_: app.stop()) for s in (signal.SIGTERM,)}
        print(f"squidgets3d desktop: recording to {record} (H: keys, Q: quit)", flush=True)
        try:
            summary = app.run(frames=args.frames)
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
    finally:
        window.close()
    data = summary.to_json()
    if args.summary is not None:
        args.summary.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.summary, json.dumps(data, indent=1) + "\n")
    kinds: dict[str, int] = {}
    for r in summary.records:
        kinds[r.kind] = kinds.get(r.kind, 0) + 1
    print(f"recording: {summary.recording} ({summary.events} events, profile desktop)")
    if autosave.exists():
        print(f"session: {autosave} (squidgets3d session info|export|render)")
    print(f"edits: {kinds or 'none'}")
    last = next((r for r in reversed(summary.records) if r.curve), None)
    if last is not None:
        print(f"last curve: {last.curve} ({last.kind})")
    print(
        f"frames: {summary.frames}, frame time p50 {_ms(data['frame_time_p50'])}, "
        f"p95 {_ms(data['frame_time_p95'])}; release to applied edit p50 "
        f"{_ms(data['edit_latency_p50'])}"
    )
    if summary.gl_errors:
        print(f"OpenGL errors: {len(summary.gl_errors)} (codes {sorted(set(summary.gl_errors))})")
    return 0
