"""`squidgets3d vr`: pose a scene live in VR through OpenXR; every session records itself."""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from pathlib import Path

from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.cli._args import add_scene_source, load_scene_source
from squidgets3d.errors import InputError


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "vr",
        help="pose a scene live in VR (OpenXR controllers, headset view); records the session",
        description=(
            "Open the OpenXR runtime, read both controllers and the head, feed them to the "
            "interaction engine (the same path as `replay`) and render the scene with its "
            "curves and strokes in the headset. Every session is recorded (format v1); stop "
            "with Ctrl-C (or SIGTERM). Exit status: 0 done, 2 no usable runtime, 3 the "
            "runtime went away mid-session (the recording is complete up to then)."
        ),
    )
    add_scene_source(p)
    p.add_argument(
        "--record",
        type=Path,
        metavar="FILE",
        help="recording to write (default: out/sessions/<scene>-<UTC time>.jsonl)",
    )
    p.add_argument(
        "--stage",
        default="0,0,0,0",
        metavar="X,Y,Z,YAW",
        help="where the user's stage sits in the scene: metres and degrees (default 0,0,0,0)",
    )
    p.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help="stop after N headset frames (with --headless-input: N input polls)",
    )
    p.add_argument(
        "--headless-input",
        action="store_true",
        help="input only, no headset view (XR_MND_headless: runtimes or CI without GL)",
    )
    p.add_argument("--rate", type=float, default=250.0, help="input polls per second (default 250)")
    p.add_argument(
        "--eye-size",
        type=int,
        default=512,
        metavar="PX",
        help="cap of the per-eye image size in pixels (default 512)",
    )
    p.add_argument(
        "--workflow",
        choices=("one_stroke", "select_manipulate", "select_drag"),
        help="start in this workflow (default one_stroke; the in-headset menu switches them)",
    )
    p.add_argument(
        "--shadows",
        action="store_true",
        help="render shadows, reflections and the skybox in the headset (slow without a GPU)",
    )
    p.add_argument(
        "--graphics",
        choices=("auto", "egl", "glx"),
        default="auto",
        help=(
            "the headset view's OpenGL binding: egl (XR_MNDX_egl_enable, no X server; Monado), "
            "glx (XR_KHR_opengl_enable on the X display DISPLAY; any runtime), auto (default: "
            "egl when the runtime offers it and DISPLAY is unset, else glx)"
        ),
    )
    p.add_argument("--hide-curves", action="store_true", help="do not draw the scene's curves")
    p.add_argument(
        "--bindings",
        type=Path,
        metavar="FILE",
        help=(
            "controller bindings merged over the shipped table (vr/bindings.json: profile -> "
            "action -> component, button -> action, drawing_hand; docs/vr.md, Bindings)"
        ),
    )
    p.add_argument(
        "--autosave",
        type=Path,
        metavar="FILE",
        help=(
            "session file rewritten atomically after every edit, bookmark, toggle, undo and "
            "redo (docs/session-format.md; default: the recording's name with .session.json)"
        ),
    )
    p.add_argument(
        "--summary", type=Path, metavar="FILE", help="also write the session summary as JSON"
    )
    p.set_defaults(func=run)


def scene_meta(args: argparse.Namespace) -> dict[str, object]:
    """Recording-header `meta` naming a foreign scene's files (absolute), so that `replay`
    loads the same scene again; empty for a registered scene."""
    if args.mjcf is None:
        return {}
    meta: dict[str, object] = {"mjcf": str(Path(args.mjcf).resolve())}
    if args.sidecar is not None:
        meta["sidecar"] = str(Path(args.sidecar).resolve())
    return meta


def _ms(seconds: float) -> str:
    return "n/a" if seconds != seconds else f"{1000 * seconds:.1f} ms"


def run(args: argparse.Namespace) -> int:
    """`squidgets3d vr`; without a runtime found or answering, the error carries advice
    (what to install or start, how to try the tests' Monado) for the CLI to print below it."""
    from vr.errors import RuntimeUnavailable
    from vr.runtime_advice import advises, runtime_advice

    try:
        return _run(args)
    except RuntimeUnavailable as exc:
        if advises(exc):
            exc.advice = runtime_advice()
        raise


def _run(args: argparse.Namespace) -> int:
    from squidgets3d.engine import Session
    from vr.bindings import load_bindings
    from vr.coordinates import StagePlacement
    from vr.live import default_recording_path, run_live

    if args.frames is not None and args.frames < 1:
        raise InputError(f"--frames: expected a positive count, got {args.frames}")
    if not args.rate > 0:
        raise InputError(f"--rate: expected polls per second > 0, got {args.rate}")
    placement = StagePlacement.parse(args.stage)
    bindings = load_bindings(args.bindings)  # a bad file is refused before the runtime opens
    scene = load_scene_source(args)
    record = args.record if args.record is not None else default_recording_path(scene.name)
    autosave = args.autosave or record.with_name(
        record.name.removesuffix(".jsonl") + ".session.json"
    )
    if autosave.exists():
        raise InputError(f"--autosave: {autosave} already exists; choose another file")
    autosave.parent.mkdir(parents=True, exist_ok=True)
    session = Session(scene, autosave=autosave)
    stop = threading.Event()

    def request_stop(signum: int, frame: object) -> None:
        stop.set()

    previous = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        # Restart interrupted system calls: the runtime's client library treats a recvmsg
        # failing with EINTR as a lost connection (instance lost) instead of retrying.
        signal.siginterrupt(s, False)
    try:
        summary = run_live(
            scene,
            scene.name,
            recording=record,
            session=session,
            placement=placement,
            headless=args.headless_input,
            frames=args.frames,
            rate_hz=args.rate,
            max_eye_size=args.eye_size,
            show_curves=not args.hide_curves,
            workflow=args.workflow,
            shadows=args.shadows,
            graphics=args.graphics,
            stop=stop,
            on_ready=lambda: print("squidgets3d vr: live (Ctrl-C to stop)", flush=True),
            extra_meta=scene_meta(args),
            bindings=bindings,
        )
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        session.close()  # the autosave journal compacted into the session file
    data = summary.to_json()
    if args.summary is not None:
        args.summary.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.summary, json.dumps(data, indent=1) + "\n")
    kinds: dict[str, int] = {}
    for record in summary.records:
        kinds[record.kind] = kinds.get(record.kind, 0) + 1
    print(f"recording: {summary.recording} ({summary.events} events, profile {summary.profile})")
    if autosave.exists():
        print(f"session: {autosave} (squidgets3d session info|export|render)")
    print(f"input: {summary.polls} polls; edits: {kinds or 'none'}")
    last = next((r for r in reversed(summary.records) if r.curve), None)
    if last is not None:
        print(f"last curve: {last.curve} ({last.kind})")
    if not args.headless_input:
        # to_json's values are object to mypy; these two are floats [s]
        print(
            f"frames: {summary.frames} ({summary.rendered} rendered, OpenGL through "
            f"{summary.graphics.upper() or 'n/a'}), frame time p50 "
            f"{_ms(data['frame_time_p50'])}, p95 {_ms(data['frame_time_p95'])}"  # type: ignore[arg-type]
        )
    if summary.drag_latencies:
        # floats [s], as above
        print(
            f"drag updates: {len(summary.drag_latencies)}, sample to applied edit p50 "
            f"{_ms(data['drag_latency_p50'])}, p95 {_ms(data['drag_latency_p95'])}"  # type: ignore[arg-type]
        )
    if summary.lost_reason is not None:
        print(
            f"squidgets3d vr: the session ended: {summary.lost_reason}; the recording "
            f"{summary.recording} is complete up to that moment",
            file=sys.stderr,
        )
        return 3
    return 0
