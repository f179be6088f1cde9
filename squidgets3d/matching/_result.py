"""The result of matching a stroke with one curve."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from squidgets3d.errors import MatchInputError


@dataclass(frozen=True)
class EnergyTerms:
    """The parts of a match's energy (each already weighted; they sum to the energy).

    ``corner``: matched corners' translation and rotation plus unmatched corners;
    ``shape``: arc-length disparity and stroke beyond the curve; ``spatial``: mean distance of
    stroke samples from their curve points; ``rotation`` and ``residual``: of the segments'
    rigid best fits. A click has only ``spatial``.
    """

    corner: float = 0.0
    shape: float = 0.0
    spatial: float = 0.0
    rotation: float = 0.0
    residual: float = 0.0


@dataclass(frozen=True)
class CurveMatch:
    """How a stroke corresponds to (part of) one curve.

    Attributes:
        index: index of the curve in the ``curves`` passed to :func:`match_curves`.
        energy: lower is better; comparable across the curves of one call.
        coverage: share of the curve's arc length that is matched, in ``[0, 1]``.
        curve_params: ``(c,)`` [m] arc length along the curve of the corresponding points,
            monotone (decreasing when the stroke runs against the curve; on closed curves it
            may wrap once from near the length to near 0).
        stroke_params: ``(c,)`` [m] arc length along the (de-duplicated) stroke, increasing.
        curve_points: ``(c, 3)`` [m] the curve points at ``curve_params``.
        stroke_points: ``(c, 3)`` [m] the stroke points at ``stroke_params``.
        transform: ``(4, 4)`` rigid transform taking the matched curve part onto the stroke
            (least squares over the corresponding points).
        terms: the energy's parts.
        click: whether the stroke was a click (one correspondence, at the nearest point).
    """

    index: int
    energy: float
    coverage: float
    curve_params: np.ndarray = field(repr=False)
    stroke_params: np.ndarray = field(repr=False)
    curve_points: np.ndarray = field(repr=False)
    stroke_points: np.ndarray = field(repr=False)
    transform: np.ndarray = field(repr=False)
    terms: EnergyTerms = field(default_factory=EnergyTerms)
    click: bool = False

    def __post_init__(self) -> None:
        c = self.curve_params.shape[0]
        if self.curve_params.shape != (c,) or self.stroke_params.shape != (c,) or c < 1:
            raise MatchInputError(
                f"curve_params/stroke_params: expected equal (c,) with c >= 1, got "
                f"{self.curve_params.shape} and {self.stroke_params.shape}"
            )
        if self.curve_points.shape != (c, 3) or self.stroke_points.shape != (c, 3):
            raise MatchInputError(
                f"curve_points/stroke_points: expected ({c}, 3), got "
                f"{self.curve_points.shape} and {self.stroke_points.shape}"
            )
        if self.transform.shape != (4, 4):
            raise MatchInputError(f"transform: expected (4, 4), got {self.transform.shape}")
        if not 0.0 <= self.coverage <= 1.0:
            raise MatchInputError(f"coverage: expected in [0, 1], got {self.coverage}")
        for array in (
            self.curve_params,
            self.stroke_params,
            self.curve_points,
            self.stroke_points,
            self.transform,
        ):
            array.setflags(write=False)
