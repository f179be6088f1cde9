"""Matching weights: a frozen value object with presets per workflow and input device.

Every energy term is made dimensionless by its weight, so each weight reads as "one unit of
energy per ...": ``translation = 50`` means 2 cm of displacement costs as much as one unmatched
corner (``corner = 1``). All lengths are metres; no pixel or scene-scale constants.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, get_args

from squidgets3d.errors import MatchInputError

Preset = Literal["one_stroke", "select", "manipulate", "drag"]
Device = Literal["controller", "pen", "mouse"]

PRESETS: tuple[str, ...] = get_args(Preset)
DEVICES: tuple[str, ...] = get_args(Device)


@dataclass(frozen=True)
class MatchWeights:
    """Weights and thresholds of :func:`match_curves` (energy units per physical unit).

    Attributes:
        corner: energy of one corner left unmatched (on the stroke, or on the curve inside the
            matched part). High when corners are reliable (pen), low for noisy input.
        translation: [1/m] per metre of distance: between matched corners (DP), and the mean
            distance of stroke samples from the matched part of the curve.
        rotation: [1/rad] per radian of rotation: between matched corner frames (DP) and of the
            best rigid fit of each matched segment.
        shape: per stroke length of arc-length disparity between corresponding segments and
            of stroke beyond the ends of the curve (the paper's coarse shape energy, made
            relative: people misjudge sizes by a share, not by centimetres).
        residual: per unit of ``mean squared residual / tolerance^2`` after each segment's
            rigid best fit (the paper's ``w_p``): how much the stroke's shape may differ.
        residual_floor: [m] the residual tolerance of a tiny stroke (tremor and depth noise).
        residual_share: the residual tolerance grows by this share of the stroke's length
            (mid-air shapes err by a share of their size: circles 1-5 cm radially at 0.1-0.6 m).
        max_energy: rejection threshold: a match worse than this selects nothing.
        click_radius: [m] a stroke shorter than this is a click, which selects the nearest curve
            within this radius.
        depth: weight (0, 1] of error along the view direction relative to lateral error when
            the eye is known (mid-air depth error is larger than lateral error).
        corner_angle: [rad] least turning angle of a corner.
        corner_scale: [m] least arc-length scale over which a corner's turn is measured; below
            it, turns are tremor.
        smoothing: [m] Gaussian smoothing (standard deviation, by arc length) of the stroke
            before corners and arc lengths are measured: removes tremor.
    """

    corner: float = 1.0
    translation: float = 30.0
    rotation: float = 1.3
    shape: float = 3.0
    residual: float = 0.5
    residual_floor: float = 0.0025
    residual_share: float = 0.025
    max_energy: float = 20.0
    click_radius: float = 0.02
    depth: float = 0.7
    corner_angle: float = math.radians(55.0)
    corner_scale: float = 0.015
    smoothing: float = 0.003

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or math.isnan(value):
                raise MatchInputError(f"weights.{f.name}: expected a number, got {value!r}")
            if value < 0.0:
                raise MatchInputError(f"weights.{f.name}: expected >= 0, got {value}")
        for name in ("corner", "translation", "rotation", "shape", "residual"):
            if math.isinf(getattr(self, name)):
                raise MatchInputError(f"weights.{name}: expected a finite weight")
        if not 0.0 < self.depth <= 1.0:
            raise MatchInputError(f"weights.depth: expected in (0, 1], got {self.depth}")
        if not 0.0 < self.corner_angle < math.pi:
            raise MatchInputError(
                f"weights.corner_angle: expected in (0, pi) rad, got {self.corner_angle}"
            )
        for name in ("corner_scale", "click_radius", "residual_floor"):
            if not 0.0 < getattr(self, name) < math.inf:
                raise MatchInputError(f"weights.{name}: expected a positive length [m]")

    @classmethod
    def preset(cls, name: Preset = "one_stroke", device: Device = "controller") -> MatchWeights:
        """The weights of a workflow, adjusted for an input device.

        Workflows (the paper's study): ``one_stroke`` (one stroke both selects and edits),
        ``select`` (a dedicated selection stroke, traced over the curve), ``manipulate`` (the
        edit stroke after a selection: only correspondence matters), ``drag`` (a quick coarse
        selection stroke followed by dragging). Devices: ``controller`` (tracked mid-air, the
        calibration), ``pen`` (tracked pen on a surface), ``mouse`` (mouse or trackpad).
        Raises :class:`MatchInputError` listing the valid names for an unknown one.
        """
        if name not in _PRESETS:
            raise MatchInputError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
        if device not in _DEVICE_ADJUSTMENTS:
            raise MatchInputError(f"unknown device {device!r}; known: {', '.join(DEVICES)}")
        weights = _PRESETS[name]
        scale = _DEVICE_ADJUSTMENTS[device]
        changes = {
            key: getattr(weights, key) * factor for key, factor in scale.items() if factor != 1.0
        }
        return dataclasses.replace(weights, **changes)

    def replace(self, **changes: float) -> MatchWeights:
        """A copy with some values changed (validated again)."""
        return dataclasses.replace(self, **changes)


# Calibration for a tracked controller in mid-air (CHI 2017 strokes, ../shared/data): tremor
# about 1 mm at 1 cm scale, low-frequency shape error of 5-10 % of the stroke's size (circles
# drawn 0.1-0.6 m wide deviate 1-5 cm radially), depth error about 9 mm against a few mm
# laterally. The residual tolerance (4 mm + 3 % of the stroke's length) makes this noise cost
# about one unit.
_PRESETS: dict[str, MatchWeights] = {
    # One stroke selects and edits: it is drawn where the curve should go, so it may sit a few
    # centimetres away and turned. Still, in scenes with many curves spatial proximity is what
    # disambiguates most reliably (the paper's finding, and ours: on the calibrated benchmark,
    # tuned on seeds 1-2, top-1 on spatial distractors rises from 88 % to 93 % as translation
    # goes from 30 to 150 and flattens after): 1 unit per 6.7 mm of mean offset. Shape
    # (1.5 per share of length) and residual (0.2 per squared tolerance) are lenient: sizes are
    # misjudged by ~16 % and shapes wobble by ~3 % of their length, so a distractor of the
    # "right" size must not beat the curve the stroke lies on. Rejection at 30: a stroke about
    # 20 cm off everything selects nothing.
    # Rotation 9 (1 unit per 6.4 degrees): the real mid-air lines turn from their guide by 5.1
    # degrees RMS (p90 8.4), so a typical turn costs 0.8, a third of a typical offset, while a
    # similar curve nearby is usually turned by more (seeds 1-2, spatial distractors: 281 of 300
    # at rotation 1.3, 285 at 6, 287 at 9 and at 12). A deliberate 30 degree turn still costs
    # only 4.7.
    "one_stroke": MatchWeights(
        corner=1.0, translation=150.0, rotation=9.0, shape=1.5, residual=0.2, max_energy=30.0
    ),
    # A dedicated selection stroke traces over the curve (the paper weights space heavily
    # for it): 1 unit per 5 mm of offset or 4.8 degrees of turn (it turns only by error, 5.1
    # degrees RMS; seeds 1-2, spatial distractors: 282 of 300 at rotation 2, 289 at 12);
    # rejection about 17 cm off.
    "select": MatchWeights(
        corner=1.0, translation=200.0, rotation=12.0, shape=1.5, residual=0.2, max_energy=35.0
    ),
    # After selection the curve is known: the manipulation stroke may be far away and turned;
    # only the correspondence matters, so space is nearly free (1 unit per 50 cm) and shape
    # and corners decide. Rejection only for strokes metres away (VR edits move curves far).
    "manipulate": MatchWeights(
        corner=2.0, translation=2.0, rotation=0.3, shape=6.0, residual=1.0, max_energy=10.0
    ),
    # Select-then-drag: a quick, coarse selection stroke close to the curve; its shape is
    # sloppy (fast strokes), so residual, shape and corners count less than for one_stroke and
    # space leads as much (on the calibrated benchmark, seed 1, spatial distractors: 89 % at
    # translation 50, 93 % at 150); rejection about 20 cm off; 3 cm click radius.
    "drag": MatchWeights(
        corner=0.5,
        translation=150.0,
        rotation=1.5,
        shape=1.0,
        residual=0.1,
        max_energy=30.0,
        click_radius=0.03,
    ),
}

# Multipliers per device (the paper: mice and trackpads are noisier than pens, hence a lower
# corner weight; a pen on a surface has ~1 mm depth error instead of ~9 mm).
_DEVICE_ADJUSTMENTS: dict[str, dict[str, float]] = {
    "controller": {},
    # Pen on a surface: corners and shape are reliable (corner x1.5, residual x4 for ~2.5x
    # smaller noise), finer corners (scale x0.7), smaller clicks, depth nearly as good as
    # lateral (depth weight x1.4, i.e. 0.98).
    "pen": {
        "corner": 1.5,
        "residual": 4.0,
        "corner_scale": 0.7,
        "click_radius": 0.5,
        "depth": 1.4,
    },
    # Mouse or trackpad: jittery, imprecise shapes (corner x0.5, residual x0.5), corners only
    # at coarser scale (x1.5), more smoothing (x1.5).
    "mouse": {"corner": 0.5, "residual": 0.5, "corner_scale": 1.5, "smoothing": 1.5},
}
