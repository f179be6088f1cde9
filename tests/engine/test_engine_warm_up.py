"""engine.warm_up: after it, a real one-stroke edit compiles nothing new (the first stroke in
the headset or the desktop window does not wait for numba)."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from numba.core.registry import CPUDispatcher

import constraints
import scenes
import squidgets3d.engine
import squidgets3d.matching
import squidgets3d.solve
from squidgets3d.engine import Session, warm_up
from squidgets3d.recording import read_recording

DEMO = Path(scenes.__file__).parent / "axe_chopper" / "recordings" / "demo_chop.jsonl"


def _kernels() -> dict[str, CPUDispatcher]:
    found = {}
    for package in (squidgets3d.matching, squidgets3d.solve, squidgets3d.engine, constraints):
        for info in pkgutil.iter_modules(package.__path__):
            module = importlib.import_module(f"{package.__name__}.{info.name}")
            for name, value in vars(module).items():
                if isinstance(value, CPUDispatcher):
                    found[f"{module.__name__}.{name}"] = value
    return found


def test_after_warm_up_a_one_stroke_edit_compiles_nothing_new() -> None:
    warm_up()
    kernels = _kernels()
    assert any(name.startswith("constraints.") for name in kernels)
    assert any(name.startswith("squidgets3d.solve.") for name in kernels)
    assert any(name.startswith("squidgets3d.engine.") for name in kernels)
    before = {name: len(k.signatures) for name, k in kernels.items()}
    session = Session(scenes.load("axe_chopper"))
    edits = []
    for event in read_recording(DEMO).events:
        edits += [r for r in session.feed(event) if r.kind == "one_stroke"]
        if edits:
            break
    assert edits and edits[0].solve is not None and edits[0].solve.solver == "constrained"
    after = {name: len(k.signatures) for name, k in kernels.items()}
    assert after == before
