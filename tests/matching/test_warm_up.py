"""warm_up: after it, the usual strokes compile nothing new (no stall on the first stroke)."""

from __future__ import annotations

import importlib
import pkgutil

import numpy as np
from numba.core.registry import CPUDispatcher

import squidgets3d.matching
from squidgets3d.matching import MatchWeights, match_curves, warm_up


def _kernels() -> dict[str, CPUDispatcher]:
    found = {}
    for info in pkgutil.iter_modules(squidgets3d.matching.__path__):
        module = importlib.import_module(f"squidgets3d.matching.{info.name}")
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher):
                found[f"{info.name}.{name}"] = value
    return found


def test_after_warm_up_usual_strokes_compile_nothing_new() -> None:
    warm_up()
    kernels = _kernels()
    before = {name: len(k.signatures) for name, k in kernels.items()}
    # kernels called only from other kernels compile inside them and list no signature
    assert sum(before.values()) >= 3, before
    t = np.linspace(0.0, 1.0, 80)
    wave = np.c_[0.3 * t, 0.05 * np.sin(6 * t), 0.0 * t] + 1.0
    ring = np.c_[0.15 * np.cos(6.2 * t), 0.15 * np.sin(6.2 * t), 0.01 * t]
    corner = np.array([[0.0, 0.0, -0.5], [0.2, 0.0, -0.5], [0.2, 0.2, -0.5]])
    curves, closed = [wave, ring, corner], [False, True, False]
    eye = np.array([0.3, -0.8, 0.4])
    for preset in ("one_stroke", "select", "drag", "manipulate"):
        for stroke in (wave[5:70] + 0.003, ring[::-1][10:60], corner + 0.002, ring[:1]):
            for view in (None, eye):
                match_curves(
                    stroke,
                    curves,
                    closed=closed,
                    weights=MatchWeights.preset(preset),  # type: ignore[arg-type]
                    eye=view,
                )
    after = {name: len(k.signatures) for name, k in kernels.items()}
    assert after == before
