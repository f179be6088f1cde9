"""`squidgets3d match STROKE.json CURVES.json`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from matching_shapes import part, scene

from squidgets3d.cli import main

NAMES = ["bent", "spiral", "zigzag", "blob"]


@pytest.fixture()
def files(tmp_path: Path) -> tuple[Path, Path]:
    curves, closed = scene()
    curves_file = tmp_path / "curves.json"
    curves_file.write_text(
        json.dumps(
            {
                "curves": [
                    {"name": n, "points": c.tolist(), "closed": f}
                    for n, c, f in zip(NAMES, curves, closed, strict=True)
                ]
            }
        )
    )
    stroke = part(curves[3], True, 0.9, 1.2, 80)
    stroke_file = tmp_path / "stroke.json"
    stroke_file.write_text(json.dumps({"points": stroke.tolist(), "times": list(range(80))}))
    return stroke_file, curves_file


def test_prints_the_matches_as_json(
    files: tuple[Path, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    stroke, curves = files
    assert (
        main(
            [
                "match",
                str(stroke),
                str(curves),
                "--top-k",
                "2",
                "--preset",
                "select",
                "--eye",
                "0,0,2",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert [m["name"] for m in out["matches"]] == ["blob"]  # the rest is rejected
    best = out["matches"][0]
    assert set(best) == {"name", "index", "energy", "coverage", "transform"}
    assert best["index"] == 3 and 0.25 < best["coverage"] < 0.35
    assert len(best["transform"]) == 4
    assert main(["match", str(stroke), str(curves), "--all"]) == 0
    assert len(json.loads(capsys.readouterr().out)["matches"]) == 4


@pytest.mark.parametrize(
    ("stroke_text", "message"),
    [
        ("{", "not valid JSON"),
        ('{"pts": []}', "field 'pts': unknown field; did you mean 'points'?"),
        ('{"points": [[0, 0, 0]], "times": [0, 1]}', "field 'times': expected one time per point"),
        ('{"points": [[0, 0, "a"]]}', "field 'points[0]': expected [x, y, z] in metres"),
        ('{"points": [[0, 0, 1e308]]}', "within +-1000"),
        ('{"points": [[0, 0, NaN]]}', "NaN is not a valid number"),
        ('{"points": [[0, 0, 0], [1, 0, 0]], "times": [1, 1]}', "times must increase strictly"),
    ],
)
def test_bad_files_give_one_line(
    files: tuple[Path, Path],
    capsys: pytest.CaptureFixture[str],
    stroke_text: str,
    message: str,
) -> None:
    stroke, curves = files
    stroke.write_text(stroke_text)
    assert main(["match", str(stroke), str(curves)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_bad_options_are_rejected(files: tuple[Path, Path]) -> None:
    stroke, curves = files
    with pytest.raises(SystemExit):
        main(["match", str(stroke), str(curves), "--eye", "1,2"])
    with pytest.raises(SystemExit):
        main(["match", str(stroke), str(curves), "--preset", "axe"])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b'{"curves": [{"points": [[0, 0, 0], [1, 0, 0]]}]}\xff', "not valid UTF-8 at byte 49"),
        (b'{"curves": [], "curves": []}', "key 'curves' appears twice"),
        (b'{"curves": []}', "field 'curves': expected 1 to"),
        (b'{"curves": [{"points": [[0, 0, 0], [1e308, 0, 0]]}]}', "curves[0].points[1]"),
        (b'{"curves": [{"points": [[0, 0, 0], [1, 0, 0]], "closed": "no"}]}', "true or false"),
    ],
)
def test_bad_curve_files_give_one_line(
    files: tuple[Path, Path], capsys: pytest.CaptureFixture[str], data: bytes, message: str
) -> None:
    stroke, curves = files
    curves.write_bytes(data)
    assert main(["match", str(stroke), str(curves)]) == 2
    err = capsys.readouterr().err
    assert message in err and str(curves) in err and err.count("\n") == 1
