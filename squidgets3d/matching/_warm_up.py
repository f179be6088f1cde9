"""Compile the matcher's numba kernels before the first stroke needs them.

The kernels compile on their first call (several seconds with an empty cache, a few tenths
of a second when numba's on-disk cache is warm). A live session calls :func:`warm_up` before
its frame loop so that the first stroke drawn does not stall the headset.
"""

from __future__ import annotations

import time

import numpy as np

from squidgets3d.matching._match import match_curves
from squidgets3d.matching._weights import MatchWeights


def warm_up() -> float:
    """Run the matcher once on every path its kernels take (open and closed curves, with and
    without an eye, corners, a click); returns the seconds it took."""
    start = time.perf_counter()
    t = np.linspace(0.0, 1.0, 60)
    arc = np.c_[0.2 * np.cos(2.0 * t), 0.2 * np.sin(2.0 * t), 0.0 * t]
    loop = np.c_[0.1 * np.cos(2 * np.pi * t[:-1]), 0.1 * np.sin(2 * np.pi * t[:-1]), 0.0 * t[:-1]]
    zigzag = np.array([[0.0, 0.0, 0.3], [0.1, 0.1, 0.3], [0.2, 0.0, 0.3], [0.3, 0.1, 0.3]])
    curves = [arc, loop + 0.5, zigzag]
    closed = [False, True, False]
    strokes = [arc[10:50] + 0.004, loop[5:45] + 0.503, zigzag + 0.003, arc[20:21]]
    for preset in ("one_stroke", "manipulate"):
        weights = MatchWeights.preset(preset)
        for stroke in strokes:
            for eye in (None, np.array([0.0, -0.7, 0.2])):
                match_curves(stroke, curves, closed=closed, weights=weights, eye=eye)
    return time.perf_counter() - start
