"""Benchmark of curve matching: selection accuracy against baselines, and latency.

    python3 benchmarks/bench_matching.py [--trials-per-difficulty 150] [--seed 0]
        [--latency-only] [--against REV] [--lateral-wobble lines|circles]

Prints, in one run: the noise model calibrated on the real CHI 2017 mid-air strokes; top-1 and
top-3 accuracy per difficulty (easy / spatial / shape / partial, see matching_trials/scenes.py)
for our matcher (default preset, with the eye) and the baselines (nearest curve by mean
closest-point distance, a 3D $1/Protractor-style shape-only recogniser, open-ended DTW); and
latency p50/p95/p99 of one stroke (100 points) against one curve (200 points) and against 100
curves. Single-threaded; the shared data folder must be beside the clone.

``--against REV`` also times the matcher of git revision ``REV`` (e.g. ``HEAD~3``) in the same
run, interleaved call by call with this one on the same inputs, and counts the calls whose
results (indices and energies) differ. ``--lateral-wobble circles`` restores the older noise
model whose lateral wobble was the radial spread of the freehand circles (see main()).
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from io import BytesIO
from pathlib import Path
from types import ModuleType

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from matching_trials.baselines import BASELINES
from matching_trials.noise import calibrate
from matching_trials.scenes import DIFFICULTIES, Trial, make_trial

import squidgets3d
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


Case = tuple[np.ndarray, list[np.ndarray], list[bool], np.ndarray]


def latency_cases(trials: list[Trial], count: int) -> list[Case]:
    """One stroke resampled to 100 points and 100 curves of 200 points: five trial scenes
    side by side (1.6 m apart), the first 100 of their 120 curves (the stroke's scene first)."""
    cases: list[Case] = []
    for i in range(0, min(len(trials), 5 * count), 5):
        group = trials[i : i + 5]
        if len(group) < 5:
            break
        curves: list[np.ndarray] = []
        closed: list[bool] = []
        for k, trial in enumerate(group):
            shift = np.array([1.6 * (k % 3), 1.6 * (k // 3), 0.0])
            curves += [resample_by_count(c, 200) + shift for c in trial.curves]
            closed += trial.closed
        stroke = resample_by_count(group[0].stroke, 100)
        cases.append((stroke, curves[:100], closed[:100], group[0].eye))
    return cases


def _reference(revision: str, folder: Path) -> ModuleType:
    """The ``squidgets3d`` package of git ``revision``, importable as ``squidgets3d_ref``."""
    archive = subprocess.run(
        ["git", "-C", str(REPO_ROOT), "archive", revision, "squidgets3d"],
        check=True,
        capture_output=True,
    ).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    (folder / "squidgets3d").rename(folder / "squidgets3d_ref")
    for path in (folder / "squidgets3d_ref").rglob("*.py"):
        path.write_text(re.sub(r"\bsquidgets3d\b", "squidgets3d_ref", path.read_text()))
    sys.path.insert(0, str(folder))
    return importlib.import_module("squidgets3d_ref")


def _summary(matches: list) -> list[tuple[int, float]]:
    return [(m.index, m.energy) for m in matches]


def latency(cases: list[Case], reference: ModuleType | None = None, repeats: int = 3) -> str:
    """Wall-clock latency per call (every repetition a sample) and, steadier on a shared
    machine, the fastest of the repetitions per case; with ``reference`` the same calls of
    the reference implementation, interleaved call by call (ABBA order)."""
    lines = [
        "latency [ms] (one core, one_stroke weights, with the eye; "
        f"{len(cases)} scenes x {repeats} repetitions)",
        "| case | p50 | p95 | p99 | fastest of the repetitions: p50 | p95 | p99 |",
        "|---|---|---|---|---|---|---|",
    ]
    impls: dict[str, ModuleType] = {"this": squidgets3d}
    if reference is not None:
        impls["reference"] = reference
    rows = ("1 vs 1", "1 vs 100, top_k=1", "1 vs 100, all")
    times = {(name, row): [] for name in impls for row in rows}
    fastest = {(name, row): [] for name in impls for row in rows}
    peer: list[float] = []
    differ = calls = 0
    nearest = BASELINES["nearest"]
    for stroke, curves, closed, eye in cases:
        target = int(
            np.argmin([np.linalg.norm(c.mean(axis=0) - stroke.mean(axis=0)) for c in curves])
        )
        calls_of: dict[str, tuple] = {
            "1 vs 1": ([curves[target]], {"closed": [closed[target]]}),
            "1 vs 100, top_k=1": (curves, {"closed": closed, "top_k": 1}),
            "1 vs 100, all": (curves, {"closed": closed}),
        }
        case_times = {key: [] for key in times}
        results: dict[tuple[str, str], list[tuple[int, float]]] = {}
        for repetition in range(repeats):
            names = list(impls) if repetition % 2 == 0 else list(impls)[::-1]
            for row in rows:
                for name in names:
                    module = impls[name]
                    weights = module.MatchWeights.preset("one_stroke")
                    what, kwargs = calls_of[row]
                    t0 = time.perf_counter()
                    found = module.match_curves(stroke, what, weights=weights, eye=eye, **kwargs)
                    case_times[(name, row)].append(time.perf_counter() - t0)
                    results[(name, row)] = _summary(found)
            t0 = time.perf_counter()
            nearest(stroke, curves, closed)
            peer.append(time.perf_counter() - t0)
        for key, values in case_times.items():
            times[key] += values
            fastest[key].append(min(values))
        if reference is not None:
            for row in rows:
                calls += 1
                differ += results[("this", row)] != results[("reference", row)]
    labels = {
        "1 vs 1": "1 stroke (100 pts) vs 1 curve (200 pts)",
        "1 vs 100, top_k=1": "vs 100 curves, best match only (top_k=1)",
        "1 vs 100, all": "vs 100 curves, every match under the threshold",
    }
    for name in impls:
        for row in rows:
            label = labels[row] + ("" if name == "this" else " [reference]")
            key = (name, row)
            lines.append(f"| {label} | {_percentiles(times[key])} | {_percentiles(fastest[key])} |")
    lines.append(f"| peer: nearest-curve baseline vs 100 curves | {_percentiles(peer)} | | | |")
    if reference is not None:
        lines.append(
            f"results (indices and energies) differing from the reference: {differ} of {calls}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials-per-difficulty", type=int, default=150)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--latency-scenes", type=int, default=40)
    parser.add_argument("--skip-baselines", action="store_true")
    parser.add_argument("--latency-only", action="store_true", help="skip the accuracy pass")
    parser.add_argument(
        "--against", metavar="REV", help="also time the matcher of this git revision"
    )
    parser.add_argument(
        "--lateral-wobble",
        choices=("lines", "circles"),
        default="lines",
        help="lateral wobble from the real lines (default) or the circles' radial spread",
    )
    args = parser.parse_args(argv)
    strokes = load_midair_strokes(midair_strokes_dir(REPO_ROOT))
    # the lines' lateral deviation is the wobble across a stroke, measured like its depth
    # wobble (from the fitted line); the circles' radial spread also holds their shape error
    model = calibrate(strokes, lateral_from=args.lateral_wobble)
    print("noise model (calibrated on ../shared/data/midair_strokes_chi17):")
    print(f"  {model.describe()} (lateral wobble from the {args.lateral_wobble})")
    reference = None
    with tempfile.TemporaryDirectory() as folder:
        if args.against:
            reference = _reference(args.against, Path(folder))
            print(f"reference: the matcher of {args.against}")
        if not args.latency_only:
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
            for _ in range(5 * args.latency_scenes)
        ]
        print(latency(latency_cases(latency_trials, args.latency_scenes), reference))
    return 0


if __name__ == "__main__":
    sys.exit(main())
