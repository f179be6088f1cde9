"""The README's command examples run as written (from the repository root)."""

from __future__ import annotations

import json
import shlex
import shutil
from pathlib import Path

import pytest

from squidgets3d.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _readme_command(start: str) -> list[str]:
    for line in (ROOT / "README.md").read_text().splitlines():
        if line.startswith(start):
            return shlex.split(line.split("#")[0])[1:]  # without .venv/bin/squidgets3d
    raise AssertionError(f"README has no line starting {start!r}")


def test_curves_then_match_as_in_the_readme(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "examples").mkdir()
    shutil.copy(ROOT / "examples" / "stroke.json", tmp_path / "examples" / "stroke.json")
    monkeypatch.chdir(tmp_path)  # the files the commands write go here, not into the repo
    assert main(_readme_command(".venv/bin/squidgets3d curves --keyframe strike")) == 0
    assert (tmp_path / "curves.json").is_file()
    capsys.readouterr()
    assert main(_readme_command(".venv/bin/squidgets3d match ")) == 0
    matches = json.loads(capsys.readouterr().out)["matches"]
    assert len(matches) == 3 and matches[0]["name"] == "rig:right_arm"
