"""Compile every numba kernel an edit uses before the first stroke needs it.

The matcher's (`squidgets3d.matching.warm_up`), the solve's (`squidgets3d.solve.warm_up`)
and the one-stroke search's score kernel compile on their first call: seconds with an empty
numba cache (once a machine, or after a kernel file changed), well under a second when the
cache is warm. The live and desktop sessions call `warm_up` before their frame loops, so
the first edit does not wait for the compiler.
"""

from __future__ import annotations

import time

import numpy as np

from squidgets3d import matching, solve
from squidgets3d.engine._synthesis_kernels import mean_distance_to_polyline


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel of an edit; returns the seconds."""
    start = time.perf_counter()
    matching.warm_up()
    solve.warm_up()
    mean_distance_to_polyline(np.zeros((2, 3)), np.zeros((1, 3)))
    return time.perf_counter() - start
