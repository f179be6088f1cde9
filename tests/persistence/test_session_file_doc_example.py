"""The example in docs/session-format.md is a real session file of the desk lamp."""

from __future__ import annotations

import re
from pathlib import Path

import scenes
from squidgets3d.persistence import check_against_scene, parse_session_text, session_bytes

DOC = Path(__file__).resolve().parents[2] / "docs" / "session-format.md"


def test_doc_example_reads_checks_and_rewrites_identically() -> None:
    example = re.findall(r"```json\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)[-1]
    saved = parse_session_text(example, "session-format.md")
    check_against_scene(saved, scenes.load("desk_lamp"))
    assert (len(saved.done), len(saved.undone)) == (3, 1)
    assert [b.name for b in saved.state.board.bookmarks] == ["bookmark_1", "bookmark_2"]
    assert session_bytes(saved).decode("utf-8") == example
