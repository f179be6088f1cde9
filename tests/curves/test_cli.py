"""`squidgets3d curves`: writes a picture and the curves in the JSON `squidgets3d match` reads."""

from __future__ import annotations

import json
from pathlib import Path

from squidgets3d.cli import main


def test_curves_command_writes_png_and_match_json(tmp_path: Path, capsys) -> None:
    png, out = tmp_path / "curves.png", tmp_path / "curves.json"
    code = main(
        [
            "curves",
            "--scene",
            "axe_chopper",
            "--keyframe",
            "raise",
            "--eye",
            "2.5,-1.5,1.6",
            "--size",
            "320x240",
            "--out",
            str(png),
            "--json",
            str(out),
        ]
    )
    assert code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    payload = json.loads(out.read_text())
    assert set(payload) == {"curves"}
    names = [c["name"] for c in payload["curves"]]
    assert "rig:line_of_action" in names and any(n.startswith("silhouette:") for n in names)
    for c in payload["curves"]:
        assert set(c) == {"name", "points", "closed"}
        assert isinstance(c["closed"], bool)
        assert len(c["points"]) >= 2 and all(len(p) == 3 for p in c["points"])
    assert "curves" in capsys.readouterr().out


def test_curves_command_rejects_an_unknown_keyframe(tmp_path: Path, capsys) -> None:
    code = main(["curves", "--keyframe", "swing", "--out", str(tmp_path / "x.png")])
    assert code == 2
    assert "unknown keyframe 'swing'" in capsys.readouterr().err
