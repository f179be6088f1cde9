"""Where a session file's `mjcf` points: resolved against the file's own folder, and confined.

A session of a scene loaded with `scenes.load_mjcf` names that MJCF file. Read back, a
relative `mjcf` is relative to the session file's folder (not the working directory), and
the file it names must lie under that folder or be a registered scene's MJCF: a session file
from elsewhere cannot make MuJoCo parse an arbitrary file (`"mjcf": "/etc/passwd"`). Only a
path the user gives on the command line (`--mjcf`) overrides that. Written, `mjcf` is
relative to the session file's folder when the MJCF lies under it, else absolute.
"""

from __future__ import annotations

import os
from pathlib import Path

from squidgets3d.persistence._saved import SavedSession
from squidgets3d.persistence.errors import SessionFileError


def mjcf_for_file(source: str | os.PathLike[str], session_file: str | os.PathLike[str]) -> str:
    """The `mjcf` to write for MJCF `source` in session file `session_file`: a path relative
    to the session file's folder when `source` lies under it, else the absolute path."""
    mjcf = Path(source).resolve()
    folder = Path(session_file).resolve().parent
    return mjcf.relative_to(folder).as_posix() if mjcf.is_relative_to(folder) else str(mjcf)


def resolve_mjcf(
    saved: SavedSession,
    session_file: str | os.PathLike[str],
    *,
    override: str | os.PathLike[str] | None = None,
) -> Path | None:
    """The MJCF file to load for `saved`, read from `session_file`; None for a registered scene.

    `override` (a path the user gave, e.g. `--mjcf`) is used as it is. Otherwise `saved.mjcf`
    is resolved against the session file's folder and must lie under it or be a registered
    scene's MJCF.

    Raises:
        SessionFileError: `mjcf` points elsewhere (the message says how to open it anyway).
    """
    if override is not None:
        return Path(override)
    if saved.mjcf is None:
        return None
    import scenes

    folder = Path(session_file).resolve().parent
    target = (folder / saved.mjcf).resolve()  # an absolute mjcf stays itself
    registered = {scenes.mjcf_file(name).resolve() for name in scenes.available()}
    if target.is_relative_to(folder) or target in registered:
        return target
    raise SessionFileError(
        f"{session_file}: field 'mjcf': {saved.mjcf!r} is outside the session file's folder "
        f"{folder} and not a registered scene's MJCF; if you trust it, pass it on the command "
        f"line: --mjcf {target}"
    )
