"""Every script in examples/ runs, writes its pictures and shows the difference it is about."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_tested() -> None:
    tested = {
        "lean_with_and_without_balance",
        "lean_with_and_without_axis_lock",
        "replay_with_a_constraint_off",
    }
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_lean_with_and_without_balance(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _load("lean_with_and_without_balance").main([str(tmp_path)]) == 0
    reports = json.loads((tmp_path / "reports.json").read_text())
    assert reports["balanced"]["balance_margin"] >= 0.0
    assert reports["balance off"]["balance_margin"] < 0.0
    assert {p.name for p in tmp_path.glob("*.png")} == {
        "before.png",
        "balanced.png",
        "balance_off.png",
        "sheet.png",
    }
    assert "balance margin" in capsys.readouterr().out


def test_lean_with_and_without_axis_lock(tmp_path: Path) -> None:
    assert _load("lean_with_and_without_axis_lock").main([str(tmp_path)]) == 0
    reports = json.loads((tmp_path / "reports.json").read_text())
    assert reports["pelvis level"]["pelvis_tilt_deg"] < 1e-6
    assert reports["free pelvis"]["pelvis_tilt_deg"] > 1.0
    assert (tmp_path / "sheet.png").stat().st_size > 1000


def test_replay_with_a_constraint_off(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    module = _load("replay_with_a_constraint_off")
    assert module.main([str(tmp_path), "--recording", "rig_curve_gaze", "--off", "grips"]) == 0
    assert (tmp_path / "all_constraints.png").is_file()
    assert (tmp_path / "grips_off.png").is_file()
    assert "one_stroke rig:gaze" in capsys.readouterr().out
