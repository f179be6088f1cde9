"""A session file's `mjcf`: relative to the file's folder, confined to it (or a registered
scene's MJCF) unless the user names the MJCF with --mjcf."""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

import pytest

import scenes
from squidgets3d.cli import main
from squidgets3d.engine import Session
from squidgets3d.persistence import SessionFileError, read_session_file, resolve_mjcf

AXE = Path(scenes.mjcf_file("axe_chopper"))


def _foreign_session(folder: Path, name: str = "foreign.session.json") -> Path:
    """A session of the axe scene loaded as a foreign MJCF ("my_axe") copied into `folder`."""
    (folder / "models").mkdir(parents=True, exist_ok=True)
    shutil.copy(AXE.with_name("axe_chopper_keyframes.xml"), folder / "models")
    xml = shutil.copy(AXE, folder / "models" / "my_axe.xml")
    session = Session(scenes.load_mjcf(xml, "my_axe"), abstraction=False)
    return session.save(folder / name)


def test_save_writes_mjcf_relative_to_the_session_folder(tmp_path: Path) -> None:
    path = _foreign_session(tmp_path)
    assert read_session_file(path).mjcf == "models/my_axe.xml"


def test_relative_mjcf_resolves_against_the_file_not_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _foreign_session(tmp_path / "project")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert (
        resolve_mjcf(read_session_file(path), path)
        == (tmp_path / "project" / "models" / "my_axe.xml").resolve()
    )
    assert main(["session", "info", os.path.relpath(path)]) == 0
    assert "scene my_axe" in capsys.readouterr().out


@pytest.mark.parametrize("mjcf", ["/etc/passwd", "../outside.xml", "models/../../outside.xml"])
def test_mjcf_outside_the_folder_is_refused_unless_given_on_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], mjcf: str
) -> None:
    folder = tmp_path / "project"
    path = _foreign_session(folder)
    saved = dataclasses.replace(read_session_file(path), mjcf=mjcf)
    with pytest.raises(SessionFileError, match=r"field 'mjcf': .* outside the session file's"):
        resolve_mjcf(saved, path)
    text = path.read_text().replace('"models/my_axe.xml"', f'"{mjcf}"')
    path.write_text(text)
    assert main(["session", "info", str(path)]) == 2
    err = capsys.readouterr().err
    assert "outside the session file's folder" in err and "--mjcf" in err
    model = folder / "models" / "my_axe.xml"
    assert main(["session", "info", str(path), "--mjcf", str(model)]) == 0
    assert "scene my_axe" in capsys.readouterr().out


def test_a_registered_scenes_mjcf_is_allowed_anywhere(tmp_path: Path) -> None:
    path = _foreign_session(tmp_path)
    saved = dataclasses.replace(read_session_file(path), mjcf=str(AXE))
    assert resolve_mjcf(saved, path) == AXE.resolve()


def test_registered_scene_sessions_name_no_mjcf(tmp_path: Path) -> None:
    session = Session(scenes.load("desk_lamp"), abstraction=False)
    path = session.save(tmp_path / "s.json")
    assert resolve_mjcf(read_session_file(path), path) is None
