"""Benchmark of the live VR loop on the headless runtime (Monado, remote driver, null compositor).

1. Drag latency: `squidgets3d vr --headless-input --workflow select_drag` selects the axe from
   a scripted stroke, then the grip drags it along a scripted path; for every controller sample
   that updated the drag, the time from the start of the OpenXR poll that read it to the engine
   having applied it (solve included). Peer: the very same `Session` fed the recording that live
   session wrote, without OpenXR: the time of `Session.feed` for the same drag samples.
2. Frame time: `squidgets3d vr --frames N` (EGL surfaceless, overlays drawn, input on its own
   thread) on the null compositor (a fixed 20 frames/s, so at most 50 ms can be waited for).
   Peer: the same scene and overlays rendered offscreen by MuJoCo twice (two eyes) per frame,
   without OpenXR, in a process run through Monado's loader (the same Mesa as the view).

    python3 benchmarks/bench_live.py [--frames 60] [--eye-size 160] [--drag-steps 60]

Installs nothing: needs Monado (`scripts/install_monado.sh`).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "live"))  # the scripted-controller helpers of the tests

from live_session_cli import (  # noqa: E402
    HEAD_WORLD,
    HOLD,
    axe_handle_stroke,
    draw_stroke,
    near,
    put_head,
    remote_controller,
    start_vr,
)

import scenes  # noqa: E402
from squidgets3d.engine import Session  # noqa: E402
from squidgets3d.overlays import StrokeShadow, snapshot  # noqa: E402
from vr import read_recording  # noqa: E402
from vr.monado import MonadoService, find_monado, run_python_in_runtime  # noqa: E402
from vr.monado_remote import RemoteDriverClient  # noqa: E402


def line(name: str, values: list[float] | np.ndarray) -> str:
    ms = np.asarray(values, dtype=float) * 1e3
    if ms.size == 0:
        return f"  {name:<46} (no samples)"
    p50, p95, p99 = np.percentile(ms, [50, 95, 99])
    return f"  {name:<46} p50 {p50:7.2f} ms  p95 {p95:7.2f} ms  p99 {p99:7.2f} ms  (n={ms.size})"


def live_drag(service: MonadoService, folder: Path, steps: int) -> tuple[dict, Path]:
    vr = start_vr(service, folder, "--headless-input", "--workflow", "select_drag", name="drag")
    stroke = axe_handle_stroke(offset=(0.0, 0.0, 0.0))
    with RemoteDriverClient(service.port) as remote:
        put_head(remote)
        vr.wait_live()
        draw_stroke(remote, vr, stroke)
        hold = stroke[-1]
        remote.send_controller("right", remote_controller(hold, squeeze=0.9))
        vr.wait_recorded("the squeeze", lambda e: e.get("squeeze", 0.0) > 0.8 and near(e, hold))
        angles = np.linspace(0.0, 2.0 * np.pi, steps)
        path = hold + 0.06 * np.stack([np.sin(angles), np.zeros(steps), 1 - np.cos(angles)], 1)
        for point in path:
            remote.send_controller("right", remote_controller(point, squeeze=0.9))
            time.sleep(HOLD)
        remote.send_controller("right", remote_controller(path[-1], squeeze=0.0))
        vr.wait_recorded("the release", lambda e: near(e, path[-1]) and e["squeeze"] < 0.1)
    code, _out, err, summary = vr.finish()
    if code != 0 or summary is None:
        raise SystemExit(f"live drag run failed ({code}):\n{err}")
    return summary, vr.recording


def replay_drag_feed_times(path: Path) -> list[float]:
    """Session.feed time of every sample that updated a drag, replaying without OpenXR."""
    recording = read_recording(path)
    session = Session(scenes.load(recording.header.scene))
    times = []
    for event in recording.events:
        start = time.perf_counter()
        session.feed(event)
        elapsed = time.perf_counter() - start
        if session.feedback.dragging and getattr(event, "squeeze", 0.0) > 0.4:
            times.append(elapsed)
    return times


def live_frames(service: MonadoService, folder: Path, frames: int, eye: int) -> dict:
    vr = start_vr(service, folder, "--frames", str(frames), "--eye-size", str(eye), name="frames")
    with RemoteDriverClient(service.port) as remote:
        put_head(remote)
        vr.wait_live(timeout=120.0)
        code, _out, err, summary = vr.wait(timeout=600.0)
    if code != 0 or summary is None:
        raise SystemExit(f"live headset run failed ({code}):\n{err}")
    return summary


def offscreen_frames(frames: int, eye: int) -> list[float]:
    """Two offscreen renders (the eyes) of the scene with the same overlays, per frame, with
    the headset's render flags (no shadows, reflections or skybox)."""
    from squidgets3d.events import HeadSample, Pose
    from squidgets3d.overlays import add_overlay
    from squidgets3d.rendering import SceneRenderer

    scene = scenes.load("axe_chopper")
    session = Session(scene)
    session.feed(HeadSample(0.0, Pose(HEAD_WORLD)))
    content = snapshot(session, StrokeShadow(session.hands))
    holder = SceneRenderer(scene.model, eye, eye)  # makes the headless GL context
    renderer = holder._renderer
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = scene.data.site("axe_head_centre").xpos
    camera.distance = float(np.linalg.norm(HEAD_WORLD - camera.lookat))
    camera.azimuth, camera.elevation = 90.0, -20.0
    off = (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION,
           mujoco.mjtRndFlag.mjRND_SKYBOX)  # fmt: skip
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        renderer.update_scene(scene.data, camera)
        for overlay in content.overlays:
            add_overlay(renderer.scene, overlay)
        for flag in off:
            renderer.scene.flags[flag] = 0
        for _eye in range(2):
            renderer.render()
        times.append(time.perf_counter() - start)
    holder.close()
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--eye-size", type=int, default=160)
    parser.add_argument("--drag-steps", type=int, default=60)
    parser.add_argument("--offscreen-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.offscreen_only:  # the peer, run through Monado's loader: the same Mesa as the view
        print(json.dumps(offscreen_frames(args.frames, args.eye_size)))
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        with MonadoService() as service:
            drag, recording = live_drag(service, folder, args.drag_steps)
        peer = replay_drag_feed_times(recording)
        with MonadoService() as service:
            frames = live_frames(service, folder, args.frames, args.eye_size)
    print("Drag update latency, controller sample to applied edit (select_drag on the axe):")
    print(
        f"  live loop: OpenXR poll (sync + locate, Monado IPC) + Session.feed "
        f"({drag['drag_updates']} drag updates, {drag['polls']} polls)"
    )
    print(
        f"  {'live (poll start -> edit applied)':<46} p50 {1e3 * drag['drag_latency_p50']:7.2f} ms"
        f"  p95 {1e3 * drag['drag_latency_p95']:7.2f} ms  p99 {1e3 * drag['drag_latency_p99']:7.2f}"
        f" ms  (n={drag['drag_updates']})"
    )
    print(
        f"  {'  of which the OpenXR poll (all 3 samples)':<46} p50 "
        f"{1e3 * drag['poll_time_p50']:7.2f} ms  p95 {1e3 * drag['poll_time_p95']:7.2f} ms  "
        f"p99 {1e3 * drag['poll_time_p99']:7.2f} ms  (n={drag['polls']} polls)"
    )
    print(line("peer: Session.feed from the recording", peer))
    print(f"Headset frame time ({args.eye_size} px per eye, overlays, null compositor 20 Hz):")
    print(
        f"  {'live (wait + render 2 eyes + submit)':<46} p50 {1e3 * frames['frame_time_p50']:7.2f}"
        f" ms  p95 {1e3 * frames['frame_time_p95']:7.2f} ms  p99 "
        f"{1e3 * frames['frame_time_p99']:7.2f} ms  (n={frames['frames']}, "
        f"{frames['rendered']} rendered, {frames['polls']} input polls meanwhile)"
    )
    counts = frames["overlays_per_frame"]
    print(f"  overlays per frame: {min(counts)}..{max(counts)}, median {np.median(counts):.0f}")
    peer = run_python_in_runtime(
        [__file__, "--offscreen-only", "--frames", str(args.frames), "--eye-size",
         str(args.eye_size)],
        install=find_monado(),
        timeout=900.0,
    )  # fmt: skip
    if peer.returncode != 0:
        raise SystemExit(f"offscreen peer failed:\n{peer.stderr}")
    offscreen = json.loads(peer.stdout.strip().splitlines()[-1])
    print(line("peer: 2 offscreen renders, no OpenXR", offscreen))


if __name__ == "__main__":
    main()
