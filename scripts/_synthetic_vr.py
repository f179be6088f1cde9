"""Synthetic VR input for the bundled recordings: a mid-air noise model and a take builder.

`MidairNoise.calibrate()` measures, on the real CHI 2017 mid-air strokes
(`squidgets3d.midair_strokes`), what a person's hand adds to an intended path: tremor (RMS of
the stroke minus its 1 cm smoothing), slow wobble across the path (lateral) and in depth
(larger), a constant depth error, end hooks and the share of duplicate tracker samples.
`Take` turns intentions (walk here, draw this path, press that button, hold squeeze and
move) into the raw 90 Hz events of recording format v1: head and controller samples with
trigger ramps, minimum-jerk hand motion at hand speed, and explicit actions.

Everything is deterministic for a given `numpy.random.Generator` seed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation, Slerp

from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, InputEvent, Pose
from squidgets3d.midair_strokes import MidairStroke, load_midair_strokes
from squidgets3d.polyline import arc_length_params, points_at_arc_length, resample_to_spacing

RATE = 90.0  # [Hz] controller and head sample rate
HAND_SPEED = 0.5  # [m/s] mean hand speed while drawing and reaching
WALK_SPEED = 0.8  # [m/s] mean walking speed of the head
TRIGGER_RAMP = 0.09  # [s] trigger travel time, 0 to 1 or back


def _resample(points: np.ndarray, spacing: float) -> np.ndarray:
    return resample_to_spacing(np.asarray(points, dtype=float), spacing)


def _line_residual(points: np.ndarray) -> np.ndarray:
    """(n, 3) offsets of points from their best-fit line."""
    rel = points - points.mean(axis=0)
    axis = np.linalg.svd(rel, full_matrices=False)[2][0]
    return rel - np.outer(rel @ axis, axis)


def _tail(points: np.ndarray, threshold: float = 0.006) -> float:
    """[m] length of the start of a line stroke that leaves its fitted line by > threshold."""
    off = np.linalg.norm(_line_residual(points), axis=1)
    inside = np.nonzero(off < threshold)[0]
    if inside.size == 0 or inside[0] == 0:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(points[: inside[0] + 1], axis=0), axis=1)))


@dataclass(frozen=True)
class MidairNoise:
    """What a hand adds to an intended mid-air path, measured on real strokes.

    tremor: [m] RMS high-frequency tremor; lateral, depth: [m] RMS slow wobble across the
    path and along the view direction; depth_offset: [m] sd of a constant depth error;
    hook_rate: share of stroke ends with a hook; hook_lengths: [m] observed hook tails;
    duplicate_share: share of tracker samples repeating the previous one.
    """

    tremor: float
    lateral: float
    depth: float
    depth_offset: float
    hook_rate: float
    hook_lengths: np.ndarray = field(repr=False)
    duplicate_share: float

    @classmethod
    def calibrate(cls, strokes: list[MidairStroke] | None = None) -> MidairNoise:
        """Measure the model on the CHI 2017 mid-air strokes (about two seconds)."""
        strokes = load_midair_strokes() if strokes is None else strokes
        tremor, lateral, depth, hooks = [], [], [], []
        ends = repeats = samples = 0
        for stroke in strokes:
            even = _resample(stroke.points, 0.002)
            if even.shape[0] < 12:
                continue
            smooth = gaussian_filter1d(even, 5.0, axis=0, mode="nearest")
            tremor.append(float(np.sqrt(np.mean(np.sum((even - smooth) ** 2, axis=1)))))
            rows = [ln.split()[:3] for ln in stroke.path.read_text().split("\n") if ln.strip()]
            repeats += sum(1 for a, b in itertools.pairwise(rows) if a == b)
            samples += len(rows)
            if stroke.shape == "circle" or stroke.size != "medium":
                continue
            off = _line_residual(smooth)  # W (index 2) is the study's depth axis
            depth.append(float(np.sqrt(np.mean(off[:, 2] ** 2))))
            lateral.append(float(np.sqrt(np.mean(np.sum(off[:, :2] ** 2, axis=1)))))
            for tail in (_tail(even), _tail(even[::-1])):
                ends += 1
                if tail > 0.0:
                    hooks.append(tail)
        return cls(
            tremor=float(np.median(tremor)),
            lateral=float(np.median(lateral)) / 2.0,  # medium lines are 0.3 m; ours ~0.15 m
            depth=float(np.median(depth)) / 2.0,
            depth_offset=0.006,
            hook_rate=len(hooks) / max(ends, 1),
            hook_lengths=np.array(sorted(hooks) or [0.01]),
            duplicate_share=repeats / max(samples, 1),
        )

    def to_json(self) -> dict[str, float]:
        """The calibrated numbers, for a recording's meta."""
        return {
            "tremor_m": round(self.tremor, 6),
            "lateral_m": round(self.lateral, 6),
            "depth_m": round(self.depth, 6),
            "depth_offset_m": self.depth_offset,
            "hook_rate": round(self.hook_rate, 4),
            "hook_median_m": round(float(np.median(self.hook_lengths)), 4),
            "duplicate_share": round(self.duplicate_share, 4),
        }


def _smooth_field(rng: np.random.Generator, n: int, correlation: float) -> np.ndarray:
    """(n, 3) zero-mean noise of unit RMS, correlated over `correlation` samples."""
    pad = 4 * int(correlation) + 4
    raw = gaussian_filter1d(rng.normal(size=(n + 2 * pad, 3)), max(correlation, 0.5), axis=0)
    out = raw[pad : pad + n]
    return out / max(float(np.sqrt(np.mean(out**2))), 1e-12)


def noisy_path(
    noise: MidairNoise,
    path: npt.ArrayLike,
    view: npt.ArrayLike,
    rng: np.random.Generator,
    *,
    scale: float = 1.0,
    hooks: bool = True,
) -> np.ndarray:
    """(m, 3) [m] a dense drawn path over the intended polyline `path` (k, 3).

    `view` is the direction from the eye to the path (depth); `scale` multiplies every noise
    amplitude (a careful person draws a precise edit more slowly and steadily).
    """
    dense = _resample(np.asarray(path, dtype=float), 0.002)
    n = dense.shape[0]
    d = np.asarray(view, dtype=float)
    d = d / np.linalg.norm(d)
    wobble = _smooth_field(rng, n, n / 6)
    across = wobble - np.outer(wobble @ d, d)
    across /= max(float(np.sqrt(np.mean(np.sum(across**2, axis=1)))), 1e-12)
    dense = dense + scale * noise.lateral * across
    dense = dense + scale * noise.depth * np.outer(_smooth_field(rng, n, n / 6)[:, 0], d)
    dense = dense + scale * d * rng.normal(0.0, noise.depth_offset)
    dense = dense + scale * noise.tremor * _smooth_field(rng, n, 2.5)
    parts = [dense]
    for end in (0, 1) if hooks and n > 2 else ():
        if rng.random() < noise.hook_rate:
            tail = min(float(rng.choice(noise.hook_lengths)), 0.02) * scale
            at = dense[-1] if end else dense[0]
            inward = dense[-3] - dense[-1] if end else dense[2] - dense[0]
            inward /= max(float(np.linalg.norm(inward)), 1e-12)
            side = np.cross(inward, rng.normal(size=3))
            side /= max(float(np.linalg.norm(side)), 1e-12)
            turn = np.radians(rng.uniform(30.0, 80.0))
            hook = at + np.linspace(0.0, tail, 6)[1:, None] * (
                np.cos(turn) * -inward + np.sin(turn) * side
            )
            parts = [*parts, hook] if end else [hook[::-1], *parts]
    return np.concatenate(parts)


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress in [0, 1] for normalised time tau in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def look_quat(forward: npt.ArrayLike) -> np.ndarray:
    """(4,) unit quaternion (w, x, y, z) turning the body x axis to `forward`, z kept up."""
    f = np.asarray(forward, dtype=float)
    f = f / np.linalg.norm(f)
    left = np.cross([0.0, 0.0, 1.0], f)
    left = left / max(float(np.linalg.norm(left)), 1e-9)
    up = np.cross(f, left)
    m = np.column_stack([f, left, up])
    w = np.sqrt(max(1.0 + m[0, 0] + m[1, 1] + m[2, 2], 1e-12)) / 2.0
    q = np.array(
        [
            w,
            (m[2, 1] - m[1, 2]) / (4 * w),
            (m[0, 2] - m[2, 0]) / (4 * w),
            (m[1, 0] - m[0, 1]) / (4 * w),
        ]
    )
    return q / np.linalg.norm(q)


def _pose(position: np.ndarray, quat: np.ndarray) -> Pose:
    """A pose at tracker precision: 0.1 mm positions, 1e-5 quaternion components."""
    q = np.round(quat / np.linalg.norm(quat), 5)
    return Pose(np.round(position, 4), q / np.linalg.norm(q))


@dataclass
class _Hand:
    pos: np.ndarray
    quat: np.ndarray
    trigger: float = 0.0
    squeeze: float = 0.0
    buttons: frozenset[str] = frozenset()
    valid: bool = True


class Take:
    """Builds one recording's events tick by tick at `RATE` Hz.

    Every tick emits a head sample and one sample per hand in `hands`; methods advance the
    clock while moving the head or a hand. Positions in the world frame [m].
    """

    def __init__(
        self,
        noise: MidairNoise,
        rng: np.random.Generator,
        *,
        eye: npt.ArrayLike,
        look_at: npt.ArrayLike,
        hands: tuple[str, ...] = ("right",),
    ) -> None:
        self.noise = noise
        self.rng = rng
        self.eye = np.asarray(eye, dtype=float)
        self.look_at = np.asarray(look_at, dtype=float)
        self.events: list[InputEvent] = []
        self.tick = 0
        self.hands: dict[str, _Hand] = {}
        for hand in hands:
            side = -1.0 if hand == "right" else 1.0
            self.hands[hand] = _Hand(self.rest(hand), look_quat(self.look_at - self.eye))
            del side
        self._sway_phase = rng.uniform(0, 2 * np.pi, 3)

    @property
    def time(self) -> float:
        """[s] the time of the last tick."""
        return self.tick / RATE

    def view(self) -> np.ndarray:
        """(3,) unit direction from the eye to the point looked at."""
        v = self.look_at - self.eye
        return v / np.linalg.norm(v)

    def rest(self, hand: str) -> np.ndarray:
        """(3,) where a hand rests: below and in front of the eye, to its side."""
        f = self.look_at - self.eye
        f[2] = 0.0
        f /= max(float(np.linalg.norm(f)), 1e-9)
        left = np.cross([0.0, 0.0, 1.0], f)
        side = -0.2 if hand == "right" else 0.2
        return self.eye + 0.3 * f + side * left + np.array([0.0, 0.0, -0.45])

    # ----------------------------------------------------------------- ticks
    def _emit(self) -> None:
        self.tick += 1
        t = self.time
        sway = 0.002 * np.sin(0.7 * t + self._sway_phase)
        head = self.eye + sway
        self.events.append(HeadSample(t, _pose(head, look_quat(self.look_at - head))))
        for name, hand in self.hands.items():
            self.events.append(
                ControllerSample(
                    t,
                    name,  # type: ignore[arg-type]
                    _pose(hand.pos, hand.quat),
                    trigger=round(float(np.clip(hand.trigger, 0.0, 1.0)), 4),
                    squeeze=round(float(np.clip(hand.squeeze, 0.0, 1.0)), 4),
                    buttons=hand.buttons,
                    tracking_valid=hand.valid,
                )
            )

    def _ticks(self, seconds: float) -> int:
        return max(1, round(seconds * RATE))

    def _tremor(self) -> np.ndarray:
        return self.rng.normal(0.0, self.noise.tremor / np.sqrt(3.0), 3)

    # ----------------------------------------------------------------- motions
    def wait(self, seconds: float) -> None:
        """Hold still (with tremor on the hands) for `seconds`."""
        base = {h: s.pos.copy() for h, s in self.hands.items()}
        for _ in range(self._ticks(seconds)):
            for h, s in self.hands.items():
                s.pos = base[h] + 0.3 * self._tremor()
            self._emit()
        for h, s in self.hands.items():
            s.pos = base[h]

    def walk(self, eye: npt.ArrayLike, look_at: npt.ArrayLike | None = None) -> None:
        """Move the head to `eye` (minimum jerk, walking speed); the hands come along."""
        start, goal = self.eye.copy(), np.asarray(eye, dtype=float)
        look0 = self.look_at.copy()
        look1 = look0 if look_at is None else np.asarray(look_at, dtype=float)
        n = self._ticks(max(np.linalg.norm(goal - start) / WALK_SPEED * 1.6, 0.5))
        offsets = {h: s.pos - self.eye for h, s in self.hands.items()}
        for k in range(1, n + 1):
            a = float(min_jerk(np.array(k / n)))
            self.eye = start + a * (goal - start)
            self.look_at = look0 + a * (look1 - look0)
            for h, s in self.hands.items():
                s.pos = self.eye + offsets[h]
                s.quat = look_quat(self.look_at - self.eye)
            self._emit()

    def reach(
        self, target: npt.ArrayLike, hand: str = "right", *, speed: float = HAND_SPEED
    ) -> None:
        """Move a hand to `target` with a minimum-jerk profile at hand speed."""
        s = self.hands[hand]
        start, goal = s.pos.copy(), np.asarray(target, dtype=float)
        dist = float(np.linalg.norm(goal - start))
        n = self._ticks(max(dist / speed * 1.5, 0.25))
        for k in range(1, n + 1):
            s.pos = start + float(min_jerk(np.array(k / n))) * (goal - start) + self._tremor()
            self._emit()
        s.pos = goal

    def _trigger(self, hand: str, to: float) -> None:
        s = self.hands[hand]
        start = s.trigger
        n = self._ticks(TRIGGER_RAMP * (1.0 + 0.3 * self.rng.random()))
        for k in range(1, n + 1):
            s.trigger = start + float(min_jerk(np.array(k / n))) * (to - start)
            s.pos = s.pos + 0.2 * self._tremor()
            self._emit()

    def draw(
        self,
        path: npt.ArrayLike,
        hand: str = "right",
        *,
        scale: float = 1.0,
        speed: float = HAND_SPEED,
        hooks: bool = True,
        lose_tracking: tuple[float, float] | None = None,
    ) -> np.ndarray:
        """Reach the start of `path`, press the trigger, draw it, release; return the drawn
        points (m, 3). `lose_tracking=(start, seconds)` marks tracking invalid from the
        given share of the stroke on for `seconds` (the pose freezes, as runtimes report)."""
        drawn = noisy_path(self.noise, path, self.view(), self.rng, scale=scale, hooks=hooks)
        self.reach(drawn[0], hand)
        self._trigger(hand, 0.95)
        s = self.hands[hand]
        params = arc_length_params(drawn)
        n = self._ticks(max(params[-1] / speed * 1.3, 0.2))
        lost_from = lost_to = -1
        if lose_tracking is not None:
            lost_from = round(lose_tracking[0] * n)
            lost_to = lost_from + self._ticks(lose_tracking[1])
        k, frozen = 0, s.pos.copy()
        while k < n or k < lost_to:
            k += 1
            along = float(min_jerk(np.array(k / n))) * params[-1]
            pos = points_at_arc_length(drawn, np.array([along]), params=params)[0]
            s.valid = not lost_from <= k < lost_to
            if s.valid:
                if k > 1 and self.rng.random() < self.noise.duplicate_share:
                    pos = s.pos.copy()  # the tracker repeating its previous sample
                s.pos, frozen = pos, pos
            else:
                s.pos = frozen
            s.trigger = 0.95 + 0.04 * np.sin(k / 9.0)
            self._emit()
        s.valid = True
        s.pos = drawn[-1].copy()
        self._trigger(hand, 0.0)
        return drawn

    def click(self, point: npt.ArrayLike, hand: str = "right") -> None:
        """Reach `point`, press and release the trigger there (a degenerate stroke)."""
        self.reach(point, hand)
        self._trigger(hand, 0.95)
        self.wait(0.08)
        self._trigger(hand, 0.0)

    def press(self, button: str, hand: str = "right", *, hold: float = 0.12) -> None:
        """Press a digital button for `hold` seconds."""
        s = self.hands[hand]
        s.buttons = s.buttons | {button}
        self.wait(hold)
        s.buttons = s.buttons - {button}
        self._emit()

    def drag(self, offset: npt.ArrayLike, hand: str = "right", *, seconds: float = 1.0) -> None:
        """Hold squeeze, move the hand by `offset` [m] over `seconds`, release squeeze."""
        s = self.hands[hand]
        for to in (1.0,):
            start = s.squeeze
            for k in range(1, self._ticks(0.15) + 1):
                s.squeeze = start + float(min_jerk(np.array(k / self._ticks(0.15)))) * (to - start)
                self._emit()
        begin = s.pos.copy()
        n = self._ticks(seconds)
        for k in range(1, n + 1):
            s.pos = begin + float(min_jerk(np.array(k / n))) * np.asarray(offset) + self._tremor()
            self._emit()
        s.pos = begin + np.asarray(offset)
        self.wait(0.1)
        for k in range(1, self._ticks(0.15) + 1):
            s.squeeze = 1.0 - float(min_jerk(np.array(k / self._ticks(0.15))))
            self._emit()

    def grab_move(
        self,
        position: npt.ArrayLike,
        rotation: npt.ArrayLike,
        hand: str = "right",
        *,
        seconds: float = 1.5,
    ) -> None:
        """Hold squeeze and carry the hand to `position` [m] while turning it by the world
        rotation matrix `rotation` (3, 3) (slerped, minimum jerk), then release squeeze:
        grabbing what is selected and putting it somewhere else."""
        s = self.hands[hand]
        ramp = self._ticks(0.15)
        for k in range(1, ramp + 1):
            s.squeeze = float(min_jerk(np.array(k / ramp)))
            self._emit()
        begin, goal = s.pos.copy(), np.asarray(position, dtype=float)
        turn = Rotation.from_matrix(np.asarray(rotation, dtype=float))
        start = Rotation.from_quat(np.roll(s.quat, -1))  # (w, x, y, z) -> scipy's (x, y, z, w)
        path = Slerp([0.0, 1.0], Rotation.concatenate([Rotation.identity(), turn]))
        n = self._ticks(seconds)
        for k in range(1, n + 1):
            a = float(min_jerk(np.array(k / n)))
            s.pos = begin + a * (goal - begin) + self._tremor()
            s.quat = np.roll((path([a])[0] * start).as_quat(), 1)
            self._emit()
        s.pos = goal
        self.wait(0.1)
        for k in range(1, ramp + 1):
            s.squeeze = 1.0 - float(min_jerk(np.array(k / ramp)))
            self._emit()

    def action(self, name: str, argument: str | None = None) -> None:
        """An explicit action event at the current time."""
        self.events.append(ActionEvent(self.time, name, argument))  # type: ignore[arg-type]
