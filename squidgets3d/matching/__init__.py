"""Perceptual curve matching in 3D: which curve, and which part of it, a stroke means.

The paper's matcher (corners, DP corner correspondence, partial matching, ICP, per-segment
Kabsch energies, closed curves), for mid-air strokes. numpy/scipy, with the inner loops
compiled by numba (``warm_up`` compiles them ahead); see docs/matching.md.
"""

from __future__ import annotations

from squidgets3d.matching._match import match_curves as match_curves
from squidgets3d.matching._result import CurveMatch as CurveMatch
from squidgets3d.matching._result import EnergyTerms as EnergyTerms
from squidgets3d.matching._warm_up import warm_up as warm_up
from squidgets3d.matching._weights import DEVICES as DEVICES
from squidgets3d.matching._weights import PRESETS as PRESETS
from squidgets3d.matching._weights import Device as Device
from squidgets3d.matching._weights import MatchWeights as MatchWeights
from squidgets3d.matching._weights import Preset as Preset
