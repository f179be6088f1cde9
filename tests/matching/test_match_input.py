"""Bad input raises a clear ValueError subclass naming the argument; weights validate."""

from __future__ import annotations

import math

import numpy as np
import pytest

from squidgets3d import MatchWeights, match_curves
from squidgets3d.errors import InputError, MatchInputError, SquidgetsError
from squidgets3d.matching import DEVICES, PRESETS

LINE = np.array([[0.0, 0, 0], [1, 0, 0]])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"stroke": [[0, 0, np.nan]]}, "stroke: contains NaN"),
        ({"stroke": [[0, 0, np.inf], [1, 1, 1]]}, "stroke: contains NaN or infinite"),
        ({"stroke": np.zeros((4, 2))}, r"stroke: expected an \(n, 3\) array"),
        ({"stroke": np.zeros((0, 3))}, "stroke: expected"),
        ({"stroke": "abc"}, "stroke: expected"),
        ({"curves": []}, "curves: expected at least one curve"),
        ({"curves": [LINE, [[0, 0, 0], [0, 0, 0]]]}, r"curves\[1\]: zero-length curve"),
        ({"curves": [LINE, [[0, 0, 0]]]}, r"curves\[1\]: expected an \(m, 3\) array with m >= 2"),
        ({"curves": [[[0, 0, np.nan], [1, 0, 0]]]}, r"curves\[0\]: contains NaN"),
        ({"curves": LINE}, "curves: expected a sequence of"),
        ({"closed": [True, False]}, r"closed: expected one bool per curve \(1\), got 2"),
        ({"closed": ["yes"]}, "closed: expected bools"),
        ({"eye": [0, 0]}, "eye: expected 3 finite numbers"),
        ({"eye": [0, 0, np.nan]}, "eye: expected 3 finite numbers"),
        ({"eye": [0, 0, 1001]}, r"eye: expected 3 finite numbers \[m\] within \+-1000"),
        ({"stroke": [[0, 0, 1e308], [1, 1, 1]]}, r"stroke: coordinates must lie within \+-1000 m"),
        ({"curves": [LINE, [[0, 0, 0], [-1e308, 0, 0]]]}, r"curves\[1\]: coordinates must lie"),
        ({"top_k": 0}, "top_k: expected None or an integer >= 1"),
        ({"top_k": True}, "top_k"),
        ({"max_energy": float("nan")}, "max_energy"),
        ({"weights": "select"}, "weights: expected MatchWeights"),
    ],
)
def test_bad_input_names_the_argument(kwargs: dict[str, object], message: str) -> None:
    arguments: dict[str, object] = {"stroke": [[0.1, 0.01, 0], [0.5, 0.01, 0]], "curves": [LINE]}
    arguments.update(kwargs)
    stroke = arguments.pop("stroke")
    curves = arguments.pop("curves")
    with pytest.raises(MatchInputError, match=message) as info:
        match_curves(stroke, curves, **arguments)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError | InputError | SquidgetsError)


def test_unknown_preset_and_device_list_the_valid_names() -> None:
    with pytest.raises(MatchInputError, match="unknown preset 'axe'; known: one_stroke, select"):
        MatchWeights.preset("axe")  # type: ignore[arg-type]
    with pytest.raises(MatchInputError, match="unknown device 'glove'; known: controller, pen"):
        MatchWeights.preset("select", "glove")  # type: ignore[arg-type]


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("device", DEVICES)
def test_every_preset_and_device_is_valid(preset: str, device: str) -> None:
    weights = MatchWeights.preset(preset, device)  # type: ignore[arg-type]
    assert 0.0 < weights.depth <= 1.0
    assert weights.max_energy < math.inf  # every workflow can reject a stroke


def test_device_adjustments_follow_the_paper() -> None:
    controller = MatchWeights.preset("select")
    assert MatchWeights.preset("select", "mouse").corner < controller.corner  # noisier input
    assert MatchWeights.preset("select", "pen").corner > controller.corner
    assert (
        MatchWeights.preset("select").translation > MatchWeights.preset("one_stroke").translation
    )  # a dedicated selection stroke weighs space heavily


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"translation": -1.0}, "weights.translation: expected >= 0"),
        ({"rotation": float("nan")}, "weights.rotation: expected a number"),
        ({"shape": math.inf}, "weights.shape: expected a finite weight"),
        ({"depth": 0.0}, r"weights.depth: expected in \(0, 1\]"),
        ({"corner_scale": 0.0}, "weights.corner_scale: expected a positive length"),
        ({"corner_angle": 4.0}, "weights.corner_angle"),
    ],
)
def test_weights_validate(changes: dict[str, float], message: str) -> None:
    with pytest.raises(MatchInputError, match=message):
        MatchWeights().replace(**changes)


def test_weights_are_frozen() -> None:
    weights = MatchWeights.preset("drag")
    with pytest.raises(AttributeError):
        weights.corner = 3.0  # type: ignore[misc]
