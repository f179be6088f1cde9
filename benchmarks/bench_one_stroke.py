"""Scene-level benchmark of one-stroke edits: does the character take the pose the person meant?

    python3 benchmarks/bench_one_stroke.py [--trials 30] [--seed 0] [--out out/bench_one_stroke]
        [--scenes stance,raise,strike,humanoid] [--against ../main]

For each scene (the axe chopper at its stance, raise and strike keyframes; the gymnasium
humanoid loaded with `load_mjcf`) and each move band (4-10 cm, 10-25 cm), `--trials` trials
(benchmarks/one_stroke/trials.py): one curve's attribute group moved by a random feasible
change, the moved curve drawn with the CHI 2017 participants' noise from a plausible eye, fed
to a fresh `Session` as a recording would be. Three methods, in the same run, on the same
strokes, through the same engine and solve:
- `session`: the engine as a user runs it (every curve the viewer sees, selection and edit);
- `nearest`: the curve nearest to the stroke (mean closest-point distance), then the edit;
- `oracle`: handed the intended curve (isolates the solve and the correspondence);
  it runs again on the same path drawn without noise (`clean.fit`), without the depth
  offset (`no_depth_offset.fit`) and without the size error (`no_size.fit`), so the report
  shows what the stroke noise, and each of those two errors, costs (whole-curve and
  partial strokes apart).
Per trial: the group moved (the picked curve has the intended curve's attribute set), the
exact curve, fit (RMS of the intended curve's points to where they were meant, < 20 mm is a
success), constraint violations (m, and rad with every joint range, declared or not) and the
stroke-end-to-record latency. Tables per scene and band, pooled totals, the latency p50/p95/
p99; written to OUT/report.md and OUT/report.json. Single-threaded.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pickle
import subprocess
import sys
import time
import zlib
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from matching_trials.baselines import nearest
from matching_trials.noise import calibrate
from one_stroke.run import Outcome, run_session
from one_stroke.trials import (
    SIZE_BANDS,
    EditTrial,
    make_trial,
    plausible_eye,
    redrawn,
    world_points,
)

import scenes
from squidgets3d import Session, SquidgetCurve, visible_curves
from squidgets3d.engine import ConstrainedEditor, default_eye
from squidgets3d.engine._one_stroke import SYNTHESIS_CANDIDATES, TRIAL_ITERS
from squidgets3d.matching import warm_up
from squidgets3d.midair_strokes import MIDAIR_STROKES_ENV, midair_strokes_dir

METHODS = ("session", "nearest", "oracle")


def humanoid_path() -> Path:
    import gymnasium

    return Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / "humanoid.xml"


def load(name: str) -> tuple[scenes.Scene, np.ndarray]:
    """(scene, start pose) for a benchmark scene name."""
    if name == "humanoid":
        scene = scenes.load_mjcf(humanoid_path())
        scene.reset()
    else:
        scene = scenes.load("axe_chopper")
        scene.reset(name)
    return scene, scene.data.qpos.copy()


def _session(scene: scenes.Scene, trial: EditTrial, **kw) -> Session:
    session = Session(scene, eye=trial.eye, **kw)
    settings = getattr(session, "settings", session)  # older checkouts kept them on Session
    settings.synthesis_candidates = SETTINGS["candidates"]
    settings.trial_iters = SETTINGS["trial_iters"]
    return session


SETTINGS = {"candidates": SYNTHESIS_CANDIDATES, "trial_iters": TRIAL_ITERS}
WARMED: list[str] = []  # the scene whose first trial was run once untimed


def run_scene(
    name: str, trials_per_band: int, seed: int, noise, peer: Peer | None = None
) -> tuple[list[dict], list[dict]]:
    """Rows of this code and, with a `peer`, of the peer's code on the very same trials
    (each trial made here and handed over; the two take turns going first)."""
    scene, q0 = load(name)
    base_eye = default_eye(scene)
    centre = scene.data.subtree_com[scene.character_bodies()[0]].copy()
    rows: list[dict] = []
    peer_rows: list[dict] = []
    for b, band in enumerate(SIZE_BANDS):
        made = 0
        k = 0
        while made < trials_per_band and k < trials_per_band * 4:
            trial_seed = seed * 1_000_003 + zlib.crc32(name.encode()) % 10_000 * 1000 + b * 500 + k
            k += 1
            rng = np.random.default_rng(trial_seed)
            eye = plausible_eye(scene, centre, base_eye, rng)
            scene.data.qpos[:] = q0
            scene.forward()
            curves = visible_curves(scene, eye)
            trial = make_trial(scene, name, q0, curves, eye, band, noise, trial_seed)
            if trial is None:
                continue
            made += 1
            if not WARMED:  # the first edit compiles the kernels (numba): not timed, both sides
                WARMED.append(name)
                evaluate(scene, q0, trial)
                if peer is not None:
                    peer.evaluate(name, trial)
            if peer is not None and made % 2 == 0:
                peer_rows.append(peer.evaluate(name, trial))
            rows.append(evaluate(scene, q0, trial))
            if peer is not None and made % 2 == 1:
                peer_rows.append(peer.evaluate(name, trial))
    return rows, peer_rows


def evaluate(scene: scenes.Scene, q0: np.ndarray, trial: EditTrial) -> dict:
    """One trial through the three methods (the scene is left at `q0`)."""
    scene.data.qpos[:] = q0
    scene.forward()
    curves = visible_curves(scene, trial.eye)
    by_name = {c.name: c for c in curves}
    intended = by_name[trial.intended]
    near = curves[
        nearest(
            trial.stroke,
            [c.world_points(scene.data) for c in curves],
            [c.closed for c in curves],
        )[0]
    ]
    makers = {
        "session": _session,
        "nearest": lambda s, t, c=near: _session(s, t, curves=[c]),
        "oracle": lambda s, t, c=intended: _session(s, t, curves=[c]),
    }
    outcomes = {m: run_session(m, scene, trial, makers[m], _curve_of, intended) for m in METHODS}
    row = {**_row(trial, outcomes), "exact.fit": exact_target_fit(scene, trial, intended)}
    for key in ABLATIONS:
        row[f"{key}.fit"] = ablated_fit(scene, trial, intended, key)
    scene.data.qpos[:] = q0
    scene.forward()
    return row


class Peer:
    """This benchmark in a child process running another checkout's code (`--against`):
    PYTHONPATH=<dir>, the same interpreter, the same benchmark helpers. Trials go over
    pickled; rows come back."""

    def __init__(self, root: Path) -> None:
        env = dict(os.environ, PYTHONPATH=str(root))
        env.setdefault(MIDAIR_STROKES_ENV, str(midair_strokes_dir()))
        argv = [sys.executable, str(Path(__file__).resolve()), "--worker"]
        argv += ["--candidates", str(SETTINGS["candidates"])]
        argv += ["--trial-iters", str(SETTINGS["trial_iters"])]
        self.proc = subprocess.Popen(argv, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.root = root

    def evaluate(self, name: str, trial: EditTrial) -> dict:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        pickle.dump((name, trial), self.proc.stdin)
        self.proc.stdin.flush()
        row: dict = pickle.load(self.proc.stdout)
        return row

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def worker() -> int:
    """--worker: evaluate pickled (scene name, trial) requests from stdin until it closes."""
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # the pipe carries pickles only
    import squidgets3d

    print(f"peer: squidgets3d from {Path(squidgets3d.__file__).parent}", file=sys.stderr)
    warm_up()
    loaded: dict[str, tuple[scenes.Scene, np.ndarray]] = {}
    while True:
        try:
            name, trial = pickle.load(sys.stdin.buffer)
        except EOFError:
            return 0
        if name not in loaded:
            loaded[name] = load(name)
        pickle.dump(evaluate(*loaded[name], trial), out)
        out.flush()


def _curve_of(session: Session, name: str) -> SquidgetCurve | None:
    return next((c for c in session.curves if c.name == name), None)


# The noise model with parts of it set to zero (`main` sets them from the calibrated one), by
# the row key of the oracle's fit on the stroke drawn with it: "clean" draws the trial's very
# path without noise; "no_depth_offset" and "no_size" leave out one error each (every random
# draw is still taken, so the rest of the stroke is the same).
ABLATED_NOISE: dict = {}
ABLATIONS = {
    "clean": "noise-free",
    "no_depth_offset": "without the depth offset",
    "no_size": "without the size error",
}


def ablated_noise(noise) -> dict:
    """The models ABLATIONS names, from the calibrated `noise`."""
    zero = dict.fromkeys(("tremor", "lateral_share", "depth_share", "depth_offset"), 0.0)
    zero.update(size_sd=0.0, turn_sd=0.0, hook_rate=0.0, duplicate_share=0.0)
    return {
        "clean": dataclasses.replace(noise, **zero),
        "no_depth_offset": dataclasses.replace(noise, depth_offset=0.0),
        "no_size": dataclasses.replace(noise, size_sd=0.0),
    }


def ablated_fit(scene: scenes.Scene, trial: EditTrial, intended: SquidgetCurve, key: str) -> float:
    """[m] the oracle's fit when the same path (the same curve, target, cut or part) is
    drawn with the noise `ABLATED_NOISE[key]` from the same random draws (`redrawn`): on a
    perfect stroke ("clean"), what the correspondence and the solve miss; beside the noisy
    oracle, the difference is what the stroke noise (or the one error left out) costs."""
    if key not in ABLATED_NOISE:
        return float("nan")
    make = lambda s, t, c=intended: _session(s, t, curves=[c])  # noqa: E731
    return run_session(
        "oracle", scene, redrawn(trial, ABLATED_NOISE[key]), make, _curve_of, intended
    ).fit


def exact_target_fit(scene: scenes.Scene, trial: EditTrial, curve: SquidgetCurve) -> float:
    """[m] RMS of the intended curve's points to the target when the solve is handed the
    curve and the exact (noise-free) target of every point: the solve alone."""
    off = frozenset(c.name for c in scene.definition.default_constraints if not c.enabled)
    outcome = ConstrainedEditor().edit(
        scene,
        trial.q_start,
        curve,
        np.arange(len(curve)),
        trial.target_points,
        disabled_constraints=off,
    )
    landed = world_points(scene, outcome.qpos, curve)
    return float(np.sqrt(np.mean(np.sum((landed - trial.target_points) ** 2, axis=1))))


def _row(trial: EditTrial, outcomes: dict[str, Outcome]) -> dict:
    return {
        "scene": trial.scene,
        "band": trial.band,
        "seed": trial.seed,
        "intended": trial.intended,
        "move": trial.move,
        "partial": trial.partial,
        **{
            f"{m}.{k}": getattr(o, k)
            for m, o in outcomes.items()
            for k in (
                "picked",
                "kind",
                "exact",
                "group",
                "fit",
                "violation_m",
                "violation_rad",
                "seconds",
                "score",
                "hypothesis",
            )
        },
    }


def _share(rows: list[dict], key: str) -> float:
    return float(np.mean([bool(r[key]) for r in rows])) if rows else float("nan")


def _success(rows: list[dict], method: str) -> float:
    return float(np.mean([r[f"{method}.fit"] < 0.020 for r in rows])) if rows else float("nan")


def table(rows: list[dict], title: str) -> str:
    lines = [
        f"### {title} ({len(rows)} trials)",
        "",
        "| method | group | exact curve | fit < 20 mm | nothing selected "
        "| worst violation (mm / rad) |",
        "|---|---|---|---|---|---|",
    ]
    for m in METHODS:
        nothing = np.mean([r[f"{m}.kind"] in ("nothing_selected", "none") for r in rows])
        vm = max((r[f"{m}.violation_m"] for r in rows), default=0.0)
        vr = max((r[f"{m}.violation_rad"] for r in rows), default=0.0)
        lines.append(
            f"| {m} | {_share(rows, f'{m}.group'):.0%} | {_share(rows, f'{m}.exact'):.0%} | "
            f"{_success(rows, m):.0%} | {nothing:.0%} | {vm * 1e3:.2f} / {vr:.4f} |"
        )
    return "\n".join(lines)


def exact_target(rows: list[dict]) -> str:
    fits = np.array([r["exact.fit"] for r in rows])
    return (
        f"solve alone (intended curve, exact targets): within 5 mm in {np.mean(fits < 0.005):.0%}"
        f" of {fits.size} trials, median {np.median(fits) * 1e3:.2f} mm"
    )


def noise_free(rows: list[dict]) -> str:
    """The oracle's fit < 20 mm on the noisy strokes and on the same strokes drawn without
    noise, or without one of its errors (ABLATIONS), whole and partial."""
    parts = []
    for label, sel in (
        ("all", rows),
        ("whole curve", [r for r in rows if not r["partial"]]),
        ("40-70 % of it", [r for r in rows if r["partial"]]),
    ):
        shares = [f"{_success(sel, 'oracle'):.0%} noisy"] if sel else []
        for key, name in ABLATIONS.items():
            fits = [r[f"{key}.fit"] for r in sel if np.isfinite(r.get(f"{key}.fit", np.nan))]
            if fits:
                shares.append(f"{np.mean(np.array(fits) < 0.020):.0%} {name}")
        if len(shares) > 1:
            parts.append(f"{label}: {', '.join(shares)} ({len(sel)} trials)")
    return "oracle fit < 20 mm, the stroke with and without (parts of) its noise: " + "; ".join(
        parts
    )


def latency(rows: list[dict], method: str) -> str:
    t = np.array([r[f"{method}.seconds"] for r in rows]) * 1e3
    p50, p95, p99 = np.percentile(t, [50, 95, 99])
    return f"{method}: p50 {p50:.1f} ms, p95 {p95:.1f} ms, p99 {p99:.1f} ms ({t.size} edits)"


def picks_compared(rows: list[dict], peer_rows: list[dict]) -> list[str]:
    """Per method, the trials where this code and the peer picked another curve or
    hypothesis (the same trials, in the same order)."""
    lines = []
    for m in METHODS:
        differ = [
            f"{r['scene']} {r['band']} seed {r['seed']}: {p[f'{m}.picked']}/"
            f"{p[f'{m}.hypothesis']} -> {r[f'{m}.picked']}/{r[f'{m}.hypothesis']}"
            for r, p in zip(rows, peer_rows, strict=True)
            if (r[f"{m}.picked"], r[f"{m}.hypothesis"]) != (p[f"{m}.picked"], p[f"{m}.hypothesis"])
        ]
        lines.append(f"{m}: same pick and hypothesis in {len(rows) - len(differ)}/{len(rows)}")
        lines += [f"  differs: {d}" for d in differ]
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=30, help="trials per scene and move band")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenes", default="stance,raise,strike,humanoid")
    ap.add_argument("--out", type=Path, default=Path("out/bench_one_stroke"))
    ap.add_argument("--candidates", type=int, default=SYNTHESIS_CANDIDATES)
    ap.add_argument("--trial-iters", type=int, default=TRIAL_ITERS)
    ap.add_argument(
        "--against",
        type=Path,
        default=None,
        help="another checkout (e.g. main): its code runs the same trials, interleaved",
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    SETTINGS.update(candidates=args.candidates, trial_iters=args.trial_iters)
    if args.worker:
        return worker()
    warm_up()
    noise = calibrate()
    print(f"noise (CHI 2017 mid-air strokes): {noise.describe()}")
    ABLATED_NOISE.update(ablated_noise(noise))
    peer = Peer(args.against) if args.against is not None else None
    rows: list[dict] = []
    peer_rows: list[dict] = []
    started = time.perf_counter()
    for name in args.scenes.split(","):
        scene_rows, scene_peer = run_scene(name, args.trials, args.seed, noise, peer)
        rows.extend(scene_rows)
        peer_rows.extend(scene_peer)
        for band in SIZE_BANDS:
            print()
            print(table([r for r in scene_rows if r["band"] == band], f"{name}, {band}"))
        sys.stdout.flush()
    if peer is not None:
        peer.close()
    report = [
        "# One-stroke edits on real characters",
        "",
        f"seed {args.seed}, {args.trials} trials per scene and band; noise: {noise.describe()}",
        "",
    ]
    for name in args.scenes.split(","):
        for band in SIZE_BANDS:
            sel = [r for r in rows if r["scene"] == name and r["band"] == band]
            report += [table(sel, f"{name}, {band}"), ""]
    whole = [r for r in rows if not r["partial"]]
    part = [r for r in rows if r["partial"]]
    report += [
        table(rows, "all scenes and bands pooled"),
        "",
        table(whole, "strokes over the whole curve (ends cut or overshot)"),
        "",
        table(part, "strokes over 40-70 % of the curve"),
        "",
        exact_target(rows),
        "",
        noise_free(rows),
        "",
        "## Latency (stroke end to record)",
        "",
    ]
    report += [f"- {latency(rows, m)}" for m in METHODS]
    if peer is not None:
        report += ["", f"## Peer: {args.against} on the same trials, interleaved", ""]
        report += [table(peer_rows, f"peer ({args.against}), all scenes and bands pooled"), ""]
        report += [exact_target(peer_rows), ""]
        report += [f"- peer {latency(peer_rows, m)}" for m in METHODS]
        report += ["", *picks_compared(rows, peer_rows)]
    text = "\n".join(report) + "\n"
    for rows_of, title in (
        (whole, "strokes over the whole curve"),
        (part, "strokes over 40-70 % of the curve"),
        (rows, "all scenes and bands pooled"),
    ):
        print()
        print(table(rows_of, title))
    print(exact_target(rows))
    print(noise_free(rows))
    for m in METHODS:
        print(latency(rows, m))
    if peer is not None:
        print()
        print(table(peer_rows, f"peer ({args.against}), all scenes and bands pooled"))
        print(f"peer {exact_target(peer_rows)}")
        for m in METHODS:
            print(f"peer {latency(peer_rows, m)}")
        print("\n".join(picks_compared(rows, peer_rows)))
    print(f"{len(rows)} trials in {time.perf_counter() - started:.0f} s")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "report.md").write_text(text)
    (args.out / "report.json").write_text(json.dumps(rows, indent=1, default=str))
    if peer is not None:
        (args.out / "peer.json").write_text(json.dumps(peer_rows, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
