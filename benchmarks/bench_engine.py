"""Benchmark the interaction engine on recordings: per drawing sample and per one-stroke edit.

Replays bundled recordings (default: the demo, `scenes/axe_chopper/recordings/demo_chop.jsonl`,
and `select_drag_line_of_action.jsonl`) through a default `Session` and times every `feed`
call (wall clock, `perf_counter`):

* drawing sample: a controller sample taken while a stroke is in progress that does not end
  it. Most only append the point; every 1/30 s of event time one also refreshes the live best
  match (16-point subsample against every curve). Reported for all samples and for the
  samples that ran a live match.
* select-drag sample: a sample of the dragging hand while squeeze is held: one warm-started
  `DragSolver.update` (one Gauss-Newton step by default) and the pose update;
* select-drag release: the sample letting go of the squeeze: the drag solved on to
  convergence from its last sample (`DragHandle.settle`), the history entry and the record;
* chain scrub sample (`bookmark_chop`): a sample of the hand dragging along a bookmark
  chain: the nearest path point, the blend of two bookmarks, restored through the
  constraints (a constrained solve whenever the blend breaks the grips or the feet);
* bookmark steps: the sample ending a stroke on a canvas that draws a bookmark, chains
  bookmarks, restores one or scrubs a chain by a tick;
* one-stroke edit: the sample that ends a stroke in the one_stroke workflow: match the
  stroke (128 points) against every curve, vertex targets, the constrained solve to
  convergence, the plausibility report (no simulated hold), the history entry.

Peers, in the same run on the same inputs:

* live match alone: `match_curves` of the same 16-point subsample against the same curves
  (what the engine adds around the matcher is the difference);
* edit with the unconstrained solve: the same recording through a Session whose editor is
  `ConstrainedEditor(constraints="none")` (the same Gauss-Newton solve without grips, feet,
  limits, clearance or balance);
* the solve alone on each edit's own targets, constrained (the default editor) and
  unconstrained (the same edit, same start pose, same targets);
* matching alone: `match_curves` of the completed stroke (128 points, best `ALTERNATE_POOL`),
  as the edit runs it.

    python benchmarks/bench_engine.py [--repeat 3] [--recording NAME ...] [--all] [--against DIR]

`--against DIR` replays the same recordings with another checkout's code (e.g. `../main`)
in a child process (PYTHONPATH=DIR), the two taking turns replay by replay, and prints
its rows under ours.
"""

from __future__ import annotations

import argparse
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

import scenes
from squidgets3d.engine import ConstrainedEditor, Session, vertex_targets

try:
    from squidgets3d.engine._selection import subsample
except ImportError:  # an older checkout as the peer (--against)
    from squidgets3d.engine._selection import _subsample as subsample
from squidgets3d.engine._session import ALTERNATE_POOL
from squidgets3d.events import ControllerSample
from squidgets3d.matching import MatchWeights, match_curves
from squidgets3d.recording import Recording, read_recording

RECORDINGS = Path(__file__).resolve().parents[1] / "scenes" / "axe_chopper" / "recordings"


def start_scene(rec: Recording) -> scenes.Scene:
    scene = scenes.load(rec.header.scene)
    keyframe = rec.header.meta.get("keyframe")
    if isinstance(keyframe, str):
        scene.reset(keyframe)
    return scene


class Watch:
    """What the benchmark reads of a session while it runs: this checkout's read-only views
    (`Session.drawing`, `live_time`, `drag`, `selection`, `stroke_so_far`, `settings`), or
    the private state an older checkout kept instead when it runs as the peer (--against)."""

    def __init__(self, session: Session) -> None:
        self.s = session
        self.new = hasattr(type(session), "live_time")

    @property
    def drawing(self) -> bool:
        s = self.s
        return s.drawing if self.new else any(b.drawing for b in s._builders.values())

    @property
    def live_time(self) -> float:
        return self.s.live_time if self.new else self.s._live_time

    @property
    def drag(self):
        return self.s.drag if self.new else self.s._drag

    @property
    def selection(self):
        return self.s.selection if self.new else self.s._selection

    def stroke_so_far(self, hand: str) -> np.ndarray:
        s = self.s
        return s.stroke_so_far(hand) if self.new else s._builders[hand].current_points()

    @property
    def live_points(self) -> int:
        return self.s.settings.live_points if self.new else self.s.live_points

    @property
    def stroke_points(self) -> int:
        return self.s.settings.stroke_points if self.new else self.s.stroke_points


def run(rec: Recording, editor: ConstrainedEditor) -> dict[str, list[float]]:
    """One replay: feed times [ms] by category, plus the matcher-alone peers."""
    session = Session(start_scene(rec), editor=editor)
    out: dict[str, list[float]] = {
        "sample": [],
        "drag": [],
        "release": [],
        "scrub": [],
        "bookmark": [],
        "restore": [],
        "live": [],
        "live_match_alone": [],
        "edit": [],
        "edit_match_alone": [],
        "solve_constrained": [],
        "solve_unconstrained": [],
    }
    peers = {
        "solve_constrained": ConstrainedEditor(),
        "solve_unconstrained": ConstrainedEditor(constraints="none"),
    }
    watch = Watch(session)
    for event in rec.events:
        drawing = isinstance(event, ControllerSample) and watch.drawing
        live_before = watch.live_time
        dragging = watch.drag is not None
        t0 = time.perf_counter()
        records = session.feed(event)
        ms = (time.perf_counter() - t0) * 1e3
        if dragging and watch.drag is not None and isinstance(event, ControllerSample):
            if event.hand == watch.drag.hand and event.tracking_valid:
                out["scrub" if watch.drag.chain is not None else "drag"].append(ms)
        if isinstance(event, ControllerSample) and drawing and not records and watch.drawing:
            out["sample"].append(ms)
            if watch.live_time != live_before:
                out["live"].append(ms)
                points = watch.stroke_so_far(event.hand)
                curves = session.curve_set.world_points_each(session.data)
                preset = "one_stroke" if session.workflow == "one_stroke" else "select"
                t0 = time.perf_counter()
                match_curves(
                    subsample(points, watch.live_points),
                    curves,
                    closed=session.shown.closed,
                    weights=MatchWeights.preset(preset),  # type: ignore[arg-type]
                    eye=session.shown.tracked_eye,
                    top_k=1,
                )
                out["live_match_alone"].append((time.perf_counter() - t0) * 1e3)
        for r in records:
            if r.kind == "drag":
                out["release"].append(ms)
            if r.stroke is not None and r.kind in ("bookmark", "chain"):
                out["bookmark"].append(ms)
            if r.stroke is not None and r.kind in ("restore", "scrub"):
                out["restore"].append(ms)
            if r.kind == "one_stroke" and r.stroke is not None:
                out["edit"].append(ms)
                # matching alone, at the pose the edit started from
                session.data.qpos[:] = r.qpos_before
                mujoco.mj_kinematics(session.model, session.data)
                curves = session.curve_set.world_points_each(session.data)
                t0 = time.perf_counter()
                match_curves(
                    subsample(r.stroke.points, watch.stroke_points),
                    curves,
                    closed=session.shown.closed,
                    weights=MatchWeights.preset("one_stroke"),
                    eye=session.shown.tracked_eye,
                    top_k=ALTERNATE_POOL,
                )
                out["edit_match_alone"].append((time.perf_counter() - t0) * 1e3)
                # the solve alone on the edit's own targets, with and without constraints
                sel = watch.selection
                if sel is not None and not r.stroke.click:
                    curve = session.curves[sel.index]
                    m = sel.match
                    points, targets = vertex_targets(
                        curve.world_points(session.data),
                        curve.closed,
                        m.curve_params,
                        m.curve_points,
                        m.stroke_points,
                    )
                    for key, peer in peers.items():
                        t0 = time.perf_counter()
                        peer.edit(session.scene, r.qpos_before, curve, points, targets)
                        out[key].append((time.perf_counter() - t0) * 1e3)
                session.data.qpos[:] = r.qpos_after  # back to the session's pose
                mujoco.mj_forward(session.model, session.data)
    return out


def row(label: str, values: list[float]) -> str:
    if not values:
        return f"{label:<44} {'-':>8} {'-':>8} {'-':>8} {0:>6}"
    p50, p95, p99 = np.percentile(values, [50, 95, 99])
    return f"{label:<44} {p50:8.3f} {p95:8.3f} {p99:8.3f} {len(values):>6}"


EDITORS = {
    "constrained": lambda: ConstrainedEditor(),
    "unconstrained": lambda: ConstrainedEditor(constraints="none"),
}


class Peer:
    """`run` in a child process on another checkout's code; requests and results pickled."""

    def __init__(self, root: Path) -> None:
        env = dict(os.environ, PYTHONPATH=str(root))
        argv = [sys.executable, str(Path(__file__).resolve()), "--worker"]
        self.proc = subprocess.Popen(argv, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def run(self, name: str, label: str) -> dict[str, list[float]]:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        pickle.dump((name, label), self.proc.stdin)
        self.proc.stdin.flush()
        out: dict[str, list[float]] = pickle.load(self.proc.stdout)
        return out

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def worker() -> None:
    """--worker: replay pickled (recording name, editor label) requests until stdin closes."""
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # the pipe carries pickles only
    while True:
        try:
            name, label = pickle.load(sys.stdin.buffer)
        except EOFError:
            return
        pickle.dump(run(read_recording(RECORDINGS / f"{name}.jsonl"), EDITORS[label]()), out)
        out.flush()


def report(total: dict[str, dict[str, list[float]]], who: str = "") -> None:
    c, u = total["constrained"], total["unconstrained"]
    print(f"{who + 'engine latency per feed() [ms]':<44} {'p50':>8} {'p95':>8} {'p99':>8} {'n':>6}")
    print(row("drawing sample (all)", c["sample"]))
    print(row("drawing sample with live best match", c["live"]))
    print(row("  peer: live match_curves alone", c["live_match_alone"]))
    print(row("select-drag sample (DragSolver, warm start)", c["drag"]))
    print(row("  peer: same, unconstrained", u["drag"]))
    print(row("select-drag release (settle, history entry)", c["release"]))
    print(row("chain scrub sample (blend + restore)", c["scrub"]))
    print(row("  peer: same, unconstrained", u["scrub"]))
    print(row("canvas stroke: new bookmark or chain", c["bookmark"]))
    print(row("canvas stroke: restore or scrub", c["restore"]))
    print(row("  peer: same, unconstrained", u["restore"]))
    print(row("one-stroke edit (constrained, default)", c["edit"]))
    print(row("  peer: same edit, unconstrained solve", u["edit"]))
    print(row("  peer: match_curves of the stroke alone", c["edit_match_alone"]))
    print(row("  its solve alone, constrained", c["solve_constrained"]))
    print(row("  peer: its solve alone, unconstrained", c["solve_unconstrained"]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="replays of each recording")
    parser.add_argument(
        "--recording",
        nargs="*",
        default=["demo_chop", "select_drag_line_of_action"],
        help="bundled recording names",
    )
    parser.add_argument("--all", action="store_true", help="every bundled recording")
    parser.add_argument("--against", type=Path, default=None, help="another checkout's code")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker()
        return
    names = sorted(p.stem for p in RECORDINGS.glob("*.jsonl")) if args.all else list(args.recording)
    recs = {n: read_recording(RECORDINGS / f"{n}.jsonl") for n in names}
    events = sum(len(r.events) for r in recs.values())
    print(f"recordings: {', '.join(names)} ({events} events), {args.repeat} replays each")
    peer = Peer(args.against) if args.against is not None else None
    ours: dict[str, dict[str, list[float]]] = {label: {} for label in EDITORS}
    theirs: dict[str, dict[str, list[float]]] = {label: {} for label in EDITORS}
    # one untimed replay first on each side: numba compiles the kernels on first use
    first = next(iter(recs))
    run(recs[first], ConstrainedEditor())
    if peer is not None:
        peer.run(first, "constrained")
    turn = 0
    for _ in range(args.repeat):
        for name, rec in recs.items():
            for label, make in EDITORS.items():
                sides = ["ours", "peer"] if peer is not None else ["ours"]
                if turn % 2:
                    sides.reverse()
                turn += 1
                for side in sides:
                    if side == "ours":
                        got, acc = run(rec, make()), ours[label]
                    else:
                        assert peer is not None
                        got, acc = peer.run(name, label), theirs[label]
                    for k, v in got.items():
                        acc.setdefault(k, []).extend(v)
    report(ours)
    if peer is not None:
        peer.close()
        print()
        report(theirs, f"peer {args.against}: ")


if __name__ == "__main__":
    main()
