"""The loader of the shared CHI 2017 mid-air strokes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from squidgets3d.errors import MidairStrokeDataError
from squidgets3d.midair_strokes import (
    MIDAIR_STROKES_ENV,
    _local_origin,
    load_midair_stroke,
    load_midair_strokes,
    midair_strokes_dir,
)

REPO_ROOT = Path(__file__).resolve().parents[2]


def test_data_folder_is_beside_the_clone_or_its_local_origin() -> None:
    folder = midair_strokes_dir(REPO_ROOT)  # raises, naming where it looked, when missing
    origin = _local_origin(REPO_ROOT)
    beside = [REPO_ROOT.parent, *([origin.parent] if origin is not None else [])]
    assert folder in [b / "shared" / "data" / "midair_strokes_chi17" for b in beside]


def test_a_scratch_clone_finds_the_data_beside_its_local_origin(tmp_path: Path) -> None:
    data = midair_strokes_dir(REPO_ROOT)
    origin = tmp_path / "work" / "checkout"  # the repository it was cloned from, beside shared/
    origin.mkdir(parents=True)
    (tmp_path / "work" / "shared").symlink_to(data.parents[1], target_is_directory=True)
    clone = tmp_path / "scratch" / "clone"
    (clone / ".git").mkdir(parents=True)
    (clone / ".git" / "config").write_text(
        f'[remote "origin"]\n\turl = {origin}\n', encoding="utf-8"
    )
    assert midair_strokes_dir(clone) == tmp_path / "work" / "shared" / data.relative_to(
        data.parents[1]
    )
    origin.rmdir()
    with pytest.raises(MidairStrokeDataError, match="beside the local repository"):
        midair_strokes_dir(clone)  # the origin is gone: nothing beside the clone either


def test_every_stroke_loads_clean() -> None:
    strokes = load_midair_strokes(midair_strokes_dir(REPO_ROOT))
    assert len(strokes) == 486
    for stroke in strokes:
        assert stroke.points.shape == (stroke.times.shape[0], 3)
        assert np.all(np.diff(stroke.times) > 0)
        assert np.all(np.any(np.diff(stroke.points, axis=0) != 0, axis=1))
        assert stroke.size_m == {"small": 0.1, "medium": 0.3, "large": 0.6}[stroke.size]
    circles = load_midair_strokes(midair_strokes_dir(REPO_ROOT), shape="circle", size="small")
    assert len(circles) == 54 and {s.shape for s in circles} == {"circle"}


def test_duplicates_are_dropped(tmp_path: Path) -> None:
    folder = tmp_path / "user1"
    folder.mkdir()
    path = folder / "vr_vertical_uline_small0.txt"
    path.write_text("0 0 0 0 1 1 1\n0 0 0 100000 1 1 1\n0.01 0 0 200000 1 1 1\n")
    stroke = load_midair_stroke(path)
    np.testing.assert_allclose(stroke.times, [0.0, 0.02])
    assert stroke.points.shape == (2, 3)
    assert (stroke.plane, stroke.shape, stroke.size, stroke.trial) == (
        "vertical",
        "uline",
        "small",
        0,
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0 0 0 0 1 1\n", "line 1: expected 7 numbers, got 6"),
        ("0 0 0 0 1 1 1\n0 0 x 1 1 1 1\n", "line 2: not a number"),
        ("0 0 0 0 1 1 1\n0 0 nan 1 1 1 1\n", "line 2: NaN"),
        ("0 0 0 5 1 1 1\n1 0 0 1 1 1 1\n", "line 2: time goes backwards"),
        ("", "no samples"),
    ],
)
def test_malformed_files_name_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    folder = tmp_path / "user2"
    folder.mkdir()
    path = folder / "vr_sideways_circle_large1.txt"
    path.write_text(text)
    with pytest.raises(MidairStrokeDataError, match=message) as info:
        load_midair_stroke(path)
    assert "vr_sideways_circle_large1.txt" in str(info.value)


def test_missing_folder_says_where(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(MIDAIR_STROKES_ENV, str(tmp_path / "nowhere"))
    with pytest.raises(MidairStrokeDataError, match="nowhere"):
        midair_strokes_dir()
    with pytest.raises(MidairStrokeDataError, match="file name"):
        load_midair_stroke(tmp_path / "stroke.txt")
