"""Benchmark of curve matching: selection accuracy against baselines, and latency.

    python3 benchmarks/bench_matching.py [--trials-per-difficulty 150] [--seed 0]

Prints, in one run: the noise model calibrated on the real CHI 2017 mid-air strokes; top-1 and
top-3 accuracy per difficulty (easy / spatial / shape / partial, see matching_trials/scenes.py)
for our matcher (default preset, with the eye) and the baselines (nearest curve by mean
closest-point distance, a 3D $1/Protractor-style shape-only recogniser, open-ended DTW); and
latency p50/p95/p99 of one stroke (100 points) against one curve (200 points) and against 100
curves. Single-threaded; the shared data folder must be beside the clone.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from matching_trials.baselines import BASELINES
from matching_trials.noise import calibrate
from matching_trials.scenes import DIFFICULTIES, Trial, make_trial

from squidgets3d import MatchWeights, match_curves
from squidgets3d.midair_strokes import load_midair_strokes, midair_strokes_dir
from squidgets3d.polyline import resample_by_count

REPO_ROOT = Path(__file__).resolve().parents[1]

Ranker = Callable[[Trial], list[int]]


def _ours(preset: str, with_eye: bool) -> Ranker:
    weights = MatchWeights.preset(preset)  # type: ignore[arg-type]

    def rank(trial: Trial) -> list[int]:
        matches = match_curves(
            trial.stroke,
            trial.curves,
            closed=trial.closed,
            weights=weights,
            eye=trial.eye if with_eye else None,
            top_k=3,
        )
        return [m.index for m in matches]

    return rank


def _baseline(name: str) -> Ranker:
    function = BASELINES[name]
    return lambda trial: function(trial.stroke, trial.curves, trial.closed)[:3]


def accuracy(trials: dict[str, list[Trial]], rankers: dict[str, Ranker]) -> str:
    header = f"| method | {' | '.join(DIFFICULTIES)} | overall |"
    lines = [
        "top-1 / top-3 accuracy [%] (n = "
        + ", ".join(f"{d} {len(trials[d])}" for d in DIFFICULTIES)
        + ")",
        header,
        "|" + "---|" * (len(DIFFICULTIES) + 2),
    ]
    for name, rank in rankers.items():
        cells = []
        top1_all = top3_all = 0
        for difficulty in DIFFICULTIES:
            ranked = [rank(t) for t in trials[difficulty]]
            top1 = sum(
                bool(r) and r[0] == t.target
                for r, t in zip(ranked, trials[difficulty], strict=True)
            )
            top3 = sum(t.target in r[:3] for r, t in zip(ranked, trials[difficulty], strict=True))
            top1_all += top1
            top3_all += top3
            n = len(trials[difficulty])
            cells.append(f"{100 * top1 / n:.1f} / {100 * top3 / n:.1f}")
        total = sum(len(v) for v in trials.values())
        cells.append(f"{100 * top1_all / total:.1f} / {100 * top3_all / total:.1f}")
        lines.append(f"| {name} | {' | '.join(cells)} |")
    return "\n".join(lines)


def _percentiles(samples: list[float]) -> str:
    p50, p95, p99 = np.percentile(np.array(samples) * 1e3, [50, 95, 99])
    return f"{p50:.2f} | {p95:.2f} | {p99:.2f}"


def latency(trials: list[Trial], repeats: int) -> str:
    """One stroke resampled to 100 points, curves to 200 points; 100-curve scenes are four
    trial scenes put side by side (1.6 m apart)."""
    lines = [
        "latency [ms] (one core, one_stroke weights, with the eye)",
        "| case | p50 | p95 | p99 |",
        "|---|---|---|---|",
    ]
    cases: list[tuple[np.ndarray, list[np.ndarray], list[bool], np.ndarray]] = []
    for i in range(0, min(len(trials), 4 * repeats), 4):
        group = trials[i : i + 4]
        if len(group) < 4:
            break
        curves: list[np.ndarray] = []
        closed: list[bool] = []
        for k, trial in enumerate(group):
            shift = np.array([1.6 * (k % 2), 1.6 * (k // 2), 0.0])
            curves += [resample_by_count(c, 200) + shift for c in trial.curves]
            closed += trial.closed
        stroke = resample_by_count(group[0].stroke, 100)
        target = group[0].curves[group[0].target]
        cases.append((stroke, curves[:100], closed[:100], group[0].eye))
        cases[-1] = (*cases[-1][:3], group[0].eye)
        del target
    weights = MatchWeights.preset("one_stroke")
    one, hundred, hundred_all, peer = [], [], [], []
    nearest = BASELINES["nearest"]
    for stroke, curves, closed, eye in cases:
        target_index = int(
            np.argmin([np.linalg.norm(c.mean(axis=0) - stroke.mean(axis=0)) for c in curves])
        )
        for _ in range(3):
            t0 = time.perf_counter()
            match_curves(
                stroke,
                [curves[target_index]],
                closed=[closed[target_index]],
                weights=weights,
                eye=eye,
            )
            one.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            match_curves(stroke, curves, closed=closed, weights=weights, eye=eye, top_k=1)
            hundred.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            match_curves(stroke, curves, closed=closed, weights=weights, eye=eye)
            hundred_all.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            nearest(stroke, curves, closed)
            peer.append(time.perf_counter() - t0)
    lines.append(f"| 1 stroke (100 pts) vs 1 curve (200 pts) | {_percentiles(one)} |")
    lines.append(f"| vs 100 curves, best match only (top_k=1) | {_percentiles(hundred)} |")
    lines.append(
        f"| vs 100 curves, every match under the threshold | {_percentiles(hundred_all)} |"
    )
    lines.append(f"| peer: nearest-curve baseline vs 100 curves | {_percentiles(peer)} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials-per-difficulty", type=int, default=150)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--latency-scenes", type=int, default=40)
    parser.add_argument("--skip-baselines", action="store_true")
    args = parser.parse_args(argv)
    model = calibrate(load_midair_strokes(midair_strokes_dir(REPO_ROOT)))
    print("noise model (calibrated on ../shared/data/midair_strokes_chi17):")
    print("  " + model.describe())
    rng = np.random.default_rng(args.seed)
    trials = {
        d: [make_trial(d, rng, model) for _ in range(args.trials_per_difficulty)]
        for d in DIFFICULTIES
    }
    print(
        f"trials: {sum(len(v) for v in trials.values())} (seed {args.seed}), "
        f"{len(trials['easy'][0].curves)} curves each"
    )
    rankers: dict[str, Ranker] = {
        "ours (one_stroke, eye)": _ours("one_stroke", True),
        "ours (one_stroke, no eye)": _ours("one_stroke", False),
        "ours (select, eye)": _ours("select", True),
    }
    if not args.skip_baselines:
        rankers |= {
            "nearest (mean closest-point distance)": _baseline("nearest"),
            "3D $1/Protractor (shape only)": _baseline("protractor"),
            "open-ended DTW": _baseline("dtw"),
        }
    t0 = time.perf_counter()
    print()
    print(accuracy(trials, rankers))
    print(f"(accuracy pass {time.perf_counter() - t0:.0f} s)")
    print()
    rng_latency = np.random.default_rng(args.seed + 1)
    latency_trials = [
        make_trial(str(rng_latency.choice(DIFFICULTIES)), rng_latency, model)
        for _ in range(4 * args.latency_scenes)
    ]
    print(latency(latency_trials, args.latency_scenes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
