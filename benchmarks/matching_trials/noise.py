"""A mid-air stroke noise model calibrated on the real CHI 2017 strokes.

Calibration (from the pure mid-air strokes of the shared data):
- tremor: RMS of the stroke minus its 1 cm Gaussian smoothing;
- shape wobble, as shares of the stroke's length: depth from the lines (RMS distance from
  the fitted line along W); lateral from the lines too (RMS distance across the fitted line
  without its W component), by default, or, with `lateral_from="circles"`, from the circles'
  radial standard deviation, which also holds the shape error of freehand circles drawn with
  nothing to trace (the older model: lateral 2.96 % against 1.00 % in depth, the opposite of
  what the study found; a traced squidget curve is visible, like the lines' guide);
- size error: stroke length / nominal length for lines, and radius / nominal for circles;
- turn: RMS angle between each line's fitted direction and its guide (the files' U axis,
  along which every line of the data runs): how far a stroke is turned from what it traces;
- hooks: share of strokes whose ends the matcher's hook finder cuts, and the tail lengths;
- sampling: the time steps between distinct samples, and the share of duplicate samples.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from squidgets3d.matching._prepare import prepare_stroke
from squidgets3d.midair_strokes import MidairStroke, load_midair_strokes
from squidgets3d.polyline import (
    arc_length_params,
    points_at_arc_length,
    polyline_length,
    resample_to_spacing,
)


@dataclass(frozen=True)
class NoiseModel:
    tremor: float  # [m] RMS high-frequency tremor
    lateral_share: float  # RMS lateral wobble / stroke length
    depth_share: float  # RMS depth wobble / stroke length
    depth_offset: float  # [m] standard deviation of a constant depth error (README: ~9 mm median)
    size_sd: float  # standard deviation of the size factor
    turn_sd: float  # [rad] RMS turn of a stroke from the direction it traces
    hook_rate: float  # share of stroke ends with a hook
    hook_lengths: np.ndarray  # [m] observed hook tails
    time_steps: np.ndarray  # [s] observed steps between distinct samples
    duplicate_share: float  # share of samples repeating the previous one
    speed: float  # [m/s] median drawing speed

    def describe(self) -> str:
        return (
            f"tremor {self.tremor * 1e3:.2f} mm RMS; wobble lateral {self.lateral_share:.2%} "
            f"and depth {self.depth_share:.2%} of length; depth offset sd "
            f"{self.depth_offset * 1e3:.0f} mm; size sd {self.size_sd:.0%}; "
            f"turn {np.degrees(self.turn_sd):.1f} deg RMS; hooks at "
            f"{self.hook_rate:.0%} of ends (median {np.median(self.hook_lengths) * 1e3:.0f} mm);"
            f" sample step median {np.median(self.time_steps) * 1e3:.0f} ms; duplicates "
            f"{self.duplicate_share:.0%}; speed {self.speed:.2f} m/s"
        )


def _raw_duplicates(stroke: MidairStroke) -> tuple[int, int]:
    text = stroke.path.read_text().split("\n")
    rows = [line.split()[:3] for line in text if line.strip()]
    repeats = sum(1 for a, b in itertools.pairwise(rows) if a == b)
    return repeats, len(rows)


def calibrate(
    strokes: list[MidairStroke] | None = None, *, lateral_from: str = "lines"
) -> NoiseModel:
    """Measure the noise model on the real strokes (about a second); `lateral_from` says
    which strokes the lateral wobble comes from: "lines" (default) or "circles"."""
    if lateral_from not in ("lines", "circles"):
        raise ValueError(f"lateral_from: expected 'lines' or 'circles', got {lateral_from!r}")
    strokes = load_midair_strokes() if strokes is None else strokes
    tremor, depth, size, hooks, steps, speeds, turns = [], [], [], [], [], [], []
    lateral: dict[str, list[float]] = {"lines": [], "circles": []}
    ends = repeats = samples = 0
    for stroke in strokes:
        points = stroke.points
        even = resample_to_spacing(points, 0.002)
        smooth = gaussian_filter1d(even, 5.0, axis=0, mode="nearest")
        tremor.append(np.sqrt(np.mean(np.sum((even - smooth) ** 2, axis=1))))
        length = polyline_length(points)
        speeds.append(length / max(stroke.times[-1], 1e-3))
        steps.append(np.diff(stroke.times))
        r, n = _raw_duplicates(stroke)
        repeats += r
        samples += n
        if stroke.shape == "circle":
            centre = points.mean(axis=0)
            _, _, axes = np.linalg.svd(points - centre)
            radius = np.linalg.norm((points - centre) @ axes[:2].T, axis=1)
            size.append(np.median(radius) / (stroke.size_m / 2))
            lateral["circles"].append(np.std(radius) / length)
        else:
            centre = points.mean(axis=0)
            _, _, axes = np.linalg.svd(points - centre)
            rel = points - centre
            off = rel - np.outer(rel @ axes[0], axes[0])
            depth.append(np.sqrt(np.mean(off[:, 2] ** 2)) / length)
            across = np.sqrt(np.mean(off[:, 0] ** 2 + off[:, 1] ** 2))
            lateral["lines"].append(across / polyline_length(rel))
            turns.append(float(np.arccos(min(1.0, abs(float(axes[0, 0]))))))
            size.append(length / stroke.size_m)
        prepared = prepare_stroke(
            points, smoothing=0.003, min_angle=np.radians(55.0), corner_scale=0.015
        )
        full = arc_length_params(points)[-1]
        start, end = prepared.input_params[0], full - prepared.input_params[-1]
        ends += 2
        for tail in (start, end):
            if tail > 1e-6:
                hooks.append(tail)
    return NoiseModel(
        tremor=float(np.median(tremor)),
        lateral_share=float(np.median(lateral[lateral_from])),
        depth_share=float(np.median(depth)),
        depth_offset=0.013,  # median |N(0, 13 mm)| = 9 mm, the study's mid-air depth error
        size_sd=float(np.std(np.log(size))),
        turn_sd=float(np.sqrt(np.mean(np.square(turns)))),
        hook_rate=len(hooks) / ends,
        hook_lengths=np.array(hooks) if hooks else np.array([0.02]),
        time_steps=np.concatenate(steps),
        duplicate_share=repeats / samples,
        speed=float(np.median(speeds)),
    )


def _smooth_field(rng: np.random.Generator, n: int, correlation: float) -> np.ndarray:
    """``(n, 3)`` zero-mean unit-RMS noise correlated over ``correlation`` samples."""
    field = gaussian_filter1d(
        rng.normal(size=(n + 8 * int(correlation) + 8, 3)), max(correlation, 0.5), axis=0
    )
    field = field[4 * int(correlation) + 4 : 4 * int(correlation) + 4 + n]
    return field / max(float(np.sqrt(np.mean(field**2))), 1e-12)


def draw_stroke(
    model: NoiseModel, path: np.ndarray, depth_direction: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """A simulated mid-air stroke over the polyline ``path (m, 3)`` [m].

    Size error, low-frequency wobble (depth larger than lateral), a depth offset, tremor, end
    hooks, time-based uneven sampling (bell-shaped speed) and duplicate samples.
    """
    length = polyline_length(path)
    dense = resample_to_spacing(path, max(length / 400, 5e-4))
    n = dense.shape[0]
    centre = dense.mean(axis=0)
    dense = centre + (dense - centre) * float(np.exp(rng.normal(0.0, model.size_sd)))
    d = depth_direction / np.linalg.norm(depth_direction)
    # Wobble: correlated over about a quarter of the stroke.
    wobble = _smooth_field(rng, n, n / 8)
    along = wobble @ d
    lateral = wobble - np.outer(along, d)
    lateral /= max(float(np.sqrt(np.mean(np.sum(lateral**2, axis=1)))), 1e-12)
    dense = dense + lateral * model.lateral_share * length
    dense = dense + np.outer(_smooth_field(rng, n, n / 8)[:, 0], d) * (model.depth_share * length)
    dense = dense + d * rng.normal(0.0, model.depth_offset)
    # Tremor: correlated over about a centimetre.
    spacing = length / max(n - 1, 1)
    dense = dense + _smooth_field(rng, n, 0.005 / spacing) * model.tremor
    # Hooks at the ends.
    parts = [dense]
    for end in (0, 1):
        if rng.random() < model.hook_rate:
            tail = float(rng.choice(model.hook_lengths))
            at = dense[-1] if end else dense[0]
            inward = dense[-2] - dense[-1] if end else dense[1] - dense[0]
            inward /= max(float(np.linalg.norm(inward)), 1e-12)
            side = np.cross(inward, rng.normal(size=3))
            side /= max(float(np.linalg.norm(side)), 1e-12)
            turn = np.radians(rng.uniform(20.0, 80.0))  # away from the stroke's direction
            direction = np.cos(turn) * (-inward) + np.sin(turn) * side
            hook = at + np.linspace(0.0, tail, 8)[1:, None] * direction
            parts = [*parts, hook] if end else [hook[::-1], *parts]
    stroke = np.concatenate(parts)
    # Time-based sampling with a bell-shaped speed (minimum jerk) and uneven steps.
    params = arc_length_params(stroke)
    duration = params[-1] / model.speed
    times = [0.0]
    while times[-1] < duration:
        times.append(times[-1] + float(rng.choice(model.time_steps)))
    tau = np.clip(np.array(times) / duration, 0.0, 1.0)
    progress = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    samples = points_at_arc_length(stroke, progress * params[-1], params=params)
    # Duplicates: the tracker repeating a sample.
    repeat = rng.random(samples.shape[0]) < model.duplicate_share
    return np.repeat(samples, np.where(repeat, 2, 1), axis=0)
