"""Scene-like selection trials: >= 20 curves, one target, a simulated mid-air stroke.

Difficulties (as in the paper's study: spatial and shape difficulty, plus partial strokes):
- easy: distractors of random shapes anywhere in a 1.6 m box;
- spatial: also 4 different-but-similar curves 3-7 cm from the target (same kind of shape,
  parameters changed by 25-50 %, turned a little);
- shape: also 4 near-duplicates of the target (parameters within 8 %), 15-45 cm away;
- partial: like spatial and shape together, and the stroke covers only 30-50 % of the target;
- edit: like spatial, and the stroke is drawn where the target should go, as a one-stroke
  edit is: moved 6-25 cm and turned up to 20 degrees from the target, covering 60-100 % of it.
The stroke covers a random 30-100 % of the target (30-50 % for partial), is displaced (1 cm
per lateral axis; depth error comes from the noise model), turned (by the real lines' RMS turn
from their guide, about 5 degrees) and carries the calibrated noise. The eye is 0.7 m from the
stroke, looking at it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from matching_trials.noise import NoiseModel, draw_stroke
from scipy.spatial.transform import Rotation

from squidgets3d.polyline import arc_length_params, points_at_arc_length, resample_by_count

Difficulty = Literal["easy", "spatial", "shape", "partial", "edit"]
DIFFICULTIES: tuple[Difficulty, ...] = ("easy", "spatial", "shape", "partial", "edit")
KINDS = ("arc", "helix", "corners", "loop", "wave", "line")
CURVE_POINTS = 200


@dataclass(frozen=True)
class Trial:
    difficulty: Difficulty
    curves: list[np.ndarray]
    closed: list[bool]
    target: int
    stroke: np.ndarray
    eye: np.ndarray


def _params(kind: str, rng: np.random.Generator) -> dict[str, float | np.ndarray]:
    if kind == "arc":
        return {"radius": rng.uniform(0.08, 0.3), "angle": rng.uniform(1.2, 4.5)}
    if kind == "helix":
        return {
            "radius": rng.uniform(0.05, 0.12),
            "turns": rng.uniform(1.0, 2.5),
            "pitch": rng.uniform(0.04, 0.1),
        }
    if kind == "corners":
        count = int(rng.integers(3, 6))
        return {
            "lengths": rng.uniform(0.08, 0.22, count),
            "turns": rng.uniform(0.9, 2.3, count - 1) * rng.choice([-1, 1], count - 1),
            "lift": rng.uniform(-0.3, 0.3, count - 1),
        }
    if kind == "loop":
        return {
            "a": rng.uniform(0.07, 0.2),
            "ratio": rng.uniform(0.5, 1.0),
            "bump": rng.uniform(0.0, 0.2),
            "lobes": float(rng.integers(2, 5)),
        }
    if kind == "wave":
        return {
            "length": rng.uniform(0.25, 0.6),
            "amplitude": rng.uniform(0.03, 0.1),
            "waves": rng.uniform(0.8, 2.0),
        }
    return {"length": rng.uniform(0.15, 0.6)}


def _perturb(
    params: dict[str, float | np.ndarray], share: float, rng: np.random.Generator
) -> dict[str, float | np.ndarray]:
    out: dict[str, float | np.ndarray] = {}
    for key, value in params.items():
        if key == "lobes":
            out[key] = value
            continue
        factor = 1.0 + share * rng.choice([-1.0, 1.0], np.shape(value)) * rng.uniform(
            0.6, 1.0, np.shape(value)
        )
        out[key] = np.asarray(value) * factor if np.ndim(value) else float(value) * float(factor)
    return out


def _shape(kind: str, p: dict[str, float | np.ndarray]) -> tuple[np.ndarray, bool]:
    """Points of a curve of ``kind`` about the origin, and whether it is closed."""
    t = np.linspace(0.0, 1.0, 400)
    if kind == "arc":
        a = float(p["angle"]) * t
        return np.c_[np.cos(a), np.sin(a), 0 * a] * float(p["radius"]), False
    if kind == "helix":
        a = 2 * np.pi * float(p["turns"]) * t
        r = float(p["radius"])
        return np.c_[r * np.cos(a), r * np.sin(a), float(p["pitch"]) * a / (2 * np.pi)], False
    if kind == "corners":
        direction = np.array([1.0, 0.0, 0.0])
        points = [np.zeros(3)]
        lengths = np.asarray(p["lengths"])
        for i, length in enumerate(lengths):
            points.append(points[-1] + length * direction)
            if i < lengths.size - 1:
                turn = Rotation.from_rotvec([0.0, 0.0, float(np.asarray(p["turns"])[i])])
                lift = Rotation.from_rotvec([0.0, float(np.asarray(p["lift"])[i]), 0.0])
                direction = (lift * turn).apply(direction)
        return np.array(points), False
    if kind == "loop":
        a = 2 * np.pi * t[:-1]
        r = 1.0 + float(p["bump"]) * np.cos(float(p["lobes"]) * a)
        return np.c_[
            float(p["a"]) * r * np.cos(a),
            float(p["a"]) * float(p["ratio"]) * r * np.sin(a),
            0.02 * np.sin(a),
        ], True
    if kind == "wave":
        x = float(p["length"]) * t
        y = float(p["amplitude"]) * np.sin(2 * np.pi * float(p["waves"]) * t)
        return np.c_[x, y, 0 * x], False
    return np.c_[float(p["length"]) * t, 0 * t, 0 * t], False


def _curve(
    kind: str, p: dict[str, float | np.ndarray], rotation: Rotation, position: np.ndarray
) -> tuple[np.ndarray, bool]:
    points, closed = _shape(kind, p)
    if closed:
        points = resample_by_count(np.vstack([points, points[:1]]), CURVE_POINTS + 1)[:-1]
    else:
        points = resample_by_count(points, CURVE_POINTS)
    points = points - points.mean(axis=0)
    return rotation.apply(points) + position, closed


def _small_turn(rng: np.random.Generator, sd_deg: float) -> Rotation:
    axis = rng.normal(size=3)
    return Rotation.from_rotvec(np.radians(rng.normal(0.0, sd_deg)) * axis / np.linalg.norm(axis))


def make_trial(
    difficulty: Difficulty, rng: np.random.Generator, model: NoiseModel, count: int = 24
) -> Trial:
    """One trial with ``count`` curves (target included)."""
    curves: list[np.ndarray] = []
    closed: list[bool] = []

    def add(
        kind: str, p: dict[str, float | np.ndarray], rotation: Rotation, position: np.ndarray
    ) -> None:
        points, is_closed = _curve(kind, p, rotation, position)
        curves.append(points)
        closed.append(is_closed)

    kind = str(rng.choice(KINDS))
    params = _params(kind, rng)
    rotation = Rotation.random(random_state=rng)
    centre = np.zeros(3)
    add(kind, params, rotation, centre)
    if difficulty in ("spatial", "partial", "edit"):
        for _ in range(4):
            offset = rng.normal(size=3)
            offset *= rng.uniform(0.03, 0.07) / np.linalg.norm(offset)
            add(
                kind,
                _perturb(params, rng.uniform(0.25, 0.5), rng),
                _small_turn(rng, 10.0) * rotation,
                centre + offset,
            )
    if difficulty in ("shape", "partial"):
        for _ in range(4):
            offset = rng.normal(size=3)
            offset *= rng.uniform(0.15, 0.45) / np.linalg.norm(offset)
            add(
                kind,
                _perturb(params, 0.08, rng),
                _small_turn(rng, 15.0) * rotation,
                centre + offset,
            )
    while len(curves) < count:
        other = str(rng.choice(KINDS))
        add(
            other, _params(other, rng), Rotation.random(random_state=rng), rng.uniform(-0.8, 0.8, 3)
        )
    # The stroke over part of the target, displaced and turned a little, with noise.
    target, is_closed = curves[0], closed[0]
    poly = np.vstack([target, target[:1]]) if is_closed else target
    params_t = arc_length_params(poly)
    share = {"partial": (0.3, 0.5), "edit": (0.6, 1.0)}.get(difficulty, (0.3, 1.0))
    share = rng.uniform(*share)
    start = rng.uniform(0.0, 1.0) if is_closed else rng.uniform(0.0, 1.0 - share)
    s = (start + np.linspace(0.0, share, 300)) * params_t[-1]
    path = points_at_arc_length(poly, np.mod(s, params_t[-1]) if is_closed else s, params=params_t)
    view = rng.normal(size=3)
    view[2] = abs(view[2]) + 0.5
    view /= np.linalg.norm(view)
    eye = path.mean(axis=0) + 0.7 * view
    middle = path.mean(axis=0)
    turn = _small_turn(rng, np.degrees(model.turn_sd))
    lateral = rng.normal(0.0, 0.01, 3)
    lateral -= view * (lateral @ view)
    path = turn.apply(path - middle) + middle + lateral  # depth error: in the noise model
    if difficulty == "edit":  # where the curve should go: moved and turned like a real edit
        move = rng.normal(size=3)
        move *= rng.uniform(0.06, 0.25) / np.linalg.norm(move)
        axis = rng.normal(size=3)
        edit_turn = Rotation.from_rotvec(
            np.radians(rng.uniform(0.0, 20.0)) * axis / np.linalg.norm(axis)
        )
        path = edit_turn.apply(path - middle) + middle + move
    stroke = draw_stroke(model, path, view, rng)
    # Shuffle so the target's index tells nothing.
    order = rng.permutation(len(curves))
    return Trial(
        difficulty=difficulty,
        curves=[curves[i] for i in order],
        closed=[closed[i] for i in order],
        target=int(np.flatnonzero(order == 0)[0]),
        stroke=stroke,
        eye=eye,
    )
