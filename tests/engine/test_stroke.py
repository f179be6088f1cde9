"""Stroke segmentation: hysteresis, tracking loss, clicks, sizes, time order."""

from __future__ import annotations

import numpy as np
import pytest

from squidgets3d.engine import Stroke, StrokeBuilder
from squidgets3d.errors import InputError
from squidgets3d.events import ControllerSample, Pose


def sample(t: float, x: float, trigger: float, valid: bool = True) -> ControllerSample:
    return ControllerSample(
        time=t, hand="right", pose=Pose([x, 0.0, 1.0]), trigger=trigger, tracking_valid=valid
    )


def run(builder: StrokeBuilder, samples: list[ControllerSample]) -> list[Stroke]:
    return [s for s in (builder.feed(x) for x in samples) if s is not None]


def test_hysteresis_does_not_chatter() -> None:
    triggers = [0.0, 0.7, 0.5, 0.45, 0.55, 0.5, 0.3, 0.5, 0.59, 0.0]
    strokes = run(
        StrokeBuilder("right"), [sample(0.01 * i, 0.1 * i, v) for i, v in enumerate(triggers)]
    )
    assert len(strokes) == 1
    np.testing.assert_array_equal(strokes[0].times, 0.01 * np.arange(1, 6))
    assert not strokes[0].click and strokes[0].end == "released"


def test_short_tracking_gap_is_bridged_and_invalid_samples_dropped() -> None:
    valid = [True, True, False, False, True, True]
    samples = [sample(0.05 * i, 0.1 * i, 1.0, v) for i, v in enumerate(valid)]
    strokes = run(StrokeBuilder("right"), [*samples, sample(1.0, 0.0, 0.0)])
    assert len(strokes) == 1
    np.testing.assert_allclose(strokes[0].points[:, 0], [0.0, 0.1, 0.4, 0.5])


def test_long_tracking_loss_ends_stroke_and_needs_release() -> None:
    builder = StrokeBuilder("right", tracking_timeout=0.1)
    samples = [sample(0.05 * i, 0.1 * i, 1.0, i < 3) for i in range(10)]
    samples += [sample(0.6, 0.0, 1.0), sample(0.7, 0.0, 0.0)]
    strokes = run(builder, samples)
    assert len(strokes) == 1 and strokes[0].end == "tracking_lost"
    assert len(strokes[0]) == 3
    assert not builder.drawing


def test_click_zero_and_one_sample() -> None:
    builder = StrokeBuilder("right")
    (click,) = run(builder, [sample(0.0, 0.0, 1.0), sample(0.1, 0.005, 1.0), sample(0.2, 0.0, 0.0)])
    assert click.click and len(click) == 2
    (one,) = run(builder, [sample(0.3, 0.0, 1.0), sample(0.4, 0.0, 0.0)])
    assert one.click and len(one) == 1
    # pressed and released without one tracked sample: no stroke at all
    assert run(builder, [sample(0.5, 0.0, 1.0, False), sample(0.6, 0.0, 0.0, False)]) == []


def test_hundred_thousand_samples() -> None:
    n = 100_000
    builder = StrokeBuilder("right")
    samples = [sample(1e-4 * i, 1e-5 * i, 1.0) for i in range(n)]
    strokes = run(builder, [*samples, sample(11.0, 0.0, 0.0)])
    assert len(strokes[0]) == n and not strokes[0].click


def test_time_backwards_is_an_error_and_keeps_state() -> None:
    builder = StrokeBuilder("right")
    run(builder, [sample(1.0, 0.0, 1.0), sample(1.1, 0.1, 1.0)])
    with pytest.raises(InputError, match="backwards"):
        builder.feed(sample(0.5, 0.2, 1.0))
    with pytest.raises(InputError, match=r"time 1\.1 repeated within a stroke"):
        builder.feed(sample(1.1, 0.3, 1.0))  # recordings refuse equal times too
    (stroke,) = run(builder, [sample(1.2, 0.4, 1.0), sample(1.3, 0.0, 0.0)])
    np.testing.assert_allclose(stroke.points[:, 0], [0.0, 0.1, 0.4])


def test_a_repeated_time_outside_a_stroke_is_ignored() -> None:
    builder = StrokeBuilder("right")
    (stroke,) = run(
        builder,
        [sample(1.0, 0.0, 0.0), sample(1.0, 0.0, 0.0), sample(1.1, 0.1, 1.0), sample(1.2, 0, 0)],
    )
    np.testing.assert_allclose(stroke.times, [1.1])


def test_bad_configuration_and_wrong_hand() -> None:
    with pytest.raises(InputError):
        StrokeBuilder("middle")
    with pytest.raises(InputError):
        StrokeBuilder("right", press=0.3, release=0.5)
    with pytest.raises(InputError, match="hand"):
        StrokeBuilder("left").feed(sample(0.0, 0.0, 1.0))
