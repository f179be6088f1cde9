"""Loader of the shared real mid-air strokes (CHI 2017 VR sketching study, pure mid-air).

The data lives beside the repository clone, in ``../shared/data/midair_strokes_chi17/``
(``userN/vr_<plane>_<shape>_<size><trial>.txt``; see its README). Each line of a file holds 7
numbers: pen tip U, V, W [m], time [100 ns ticks], pen back U, V, W [m]. About a third of the
samples repeat the previous one; :func:`load_midair_stroke` drops them.

>>> strokes = load_midair_strokes(shape="circle")  # doctest: +SKIP
>>> strokes[0].points.shape  # doctest: +SKIP
(74, 3)
"""

from __future__ import annotations

import configparser
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from squidgets3d.errors import MidairStrokeDataError

__all__ = [
    "MIDAIR_STROKES_ENV",
    "MidairStroke",
    "load_midair_stroke",
    "load_midair_strokes",
    "midair_strokes_dir",
]

MIDAIR_STROKES_ENV = "SQUIDGETS3D_MIDAIR_STROKES"
"""Environment variable that may point at the data folder instead of the default place."""

Plane = Literal["vertical", "sideways", "horizontal"]
Shape = Literal["uline", "vline", "circle"]
Size = Literal["small", "medium", "large"]

_SIZES_M: dict[str, float] = {"small": 0.1, "medium": 0.3, "large": 0.6}
_NAME = re.compile(
    r"^vr_(vertical|sideways|horizontal)_(uline|vline|circle)_(small|medium|large)(\d+)$"
)
_TICKS_PER_SECOND = 1e7


@dataclass(frozen=True)
class MidairStroke:
    """One real mid-air stroke, duplicate samples dropped.

    Attributes:
        path: the file it was read from.
        user: participant number (1-6).
        plane: orientation of the invisible target plane.
        shape: ``uline``/``vline`` (straight line along U/V) or ``circle``.
        size: ``small``/``medium``/``large``.
        size_m: line length or circle diameter [m] (0.1, 0.3, 0.6).
        trial: trial number from the file name.
        times: ``(n,)`` [s] since the stroke began, strictly increasing.
        points: ``(n, 3)`` pen tip [m] in the study's U, V, W frame (W is depth).
        pen_back: ``(n, 3)`` back of the pen [m].
    """

    path: Path
    user: int
    plane: Plane
    shape: Shape
    size: Size
    size_m: float
    trial: int
    times: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    pen_back: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        n = self.times.shape[0]
        if self.times.shape != (n,) or self.points.shape != (n, 3) or self.pen_back.shape != (n, 3):
            raise MidairStrokeDataError(
                f"{self.path}: inconsistent shapes times {self.times.shape}, points "
                f"{self.points.shape}, pen_back {self.pen_back.shape}"
            )
        if n < 1:
            raise MidairStrokeDataError(f"{self.path}: no samples")


def midair_strokes_dir(repo_root: str | os.PathLike[str] | None = None) -> Path:
    """The data folder: ``$SQUIDGETS3D_MIDAIR_STROKES``, else ``<repo root>/../shared/data/...``,
    else the same beside the local repository this checkout was cloned from.

    Raises:
        MidairStrokeDataError: when the folder does not exist (the message says where it
            was looked for and how to point at it).
    """
    env = os.environ.get(MIDAIR_STROKES_ENV)
    if env:
        folder = Path(env)
        if not folder.is_dir():
            raise MidairStrokeDataError(
                f"mid-air stroke data not found at {folder} (${MIDAIR_STROKES_ENV})"
            )
        return folder
    root = Path(repo_root) if repo_root is not None else Path(__file__).resolve().parents[1]
    places = [root]
    origin = _local_origin(root)  # a clone of a clone on this machine (a scratch checkout)
    if origin is not None:
        places.append(origin)
    for place in places:
        folder = place.parent / "shared" / "data" / "midair_strokes_chi17"
        if folder.is_dir():
            return folder
    expected = root.parent / "shared" / "data" / "midair_strokes_chi17"
    raise MidairStrokeDataError(
        f"mid-air stroke data not found at {expected}; it is expected beside the repository "
        f"clone (../shared/data/midair_strokes_chi17), beside the local repository it was "
        f"cloned from, or where ${MIDAIR_STROKES_ENV} points"
    )


def _local_origin(root: Path) -> Path | None:
    """The directory `root`'s git checkout was cloned from, when that is a local path."""
    config = root / ".git" / "config"
    if not config.is_file():
        return None
    parser = configparser.ConfigParser(strict=False)
    try:
        parser.read(config, encoding="utf-8")
        url = parser.get('remote "origin"', "url", fallback="")
    except (configparser.Error, UnicodeDecodeError):
        return None
    url = url.removeprefix("file://")
    path = Path(url)
    return path.resolve() if url and path.is_absolute() and path.is_dir() else None


def _parse_name(path: Path) -> tuple[int, str, str, str, int]:
    match = _NAME.match(path.stem)
    user_match = re.fullmatch(r"user(\d+)", path.parent.name)
    if match is None or user_match is None:
        raise MidairStrokeDataError(
            f"{path}: file name does not follow userN/vr_<plane>_<shape>_<size><trial>.txt"
        )
    plane, shape, size, trial = match.groups()
    return int(user_match.group(1)), plane, shape, size, int(trial)


def load_midair_stroke(path: str | os.PathLike[str]) -> MidairStroke:
    """Read, validate and de-duplicate one stroke file.

    A sample that repeats the previous pen-tip position is dropped (the tracker ran faster than
    the pen moved). Raises :class:`MidairStrokeDataError` naming the file and line when a line
    does not hold 7 finite numbers or time goes backwards.
    """
    file = Path(path)
    user, plane, shape, size, trial = _parse_name(file)
    rows: list[list[float]] = []
    try:
        text = file.read_text()
    except OSError as exc:
        raise MidairStrokeDataError(f"{file}: cannot read ({exc.strerror})") from exc
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = line.split()
        if len(fields) != 7:
            raise MidairStrokeDataError(
                f"{file}, line {number}: expected 7 numbers, got {len(fields)}"
            )
        try:
            values = [float(f) for f in fields]
        except ValueError as exc:
            raise MidairStrokeDataError(f"{file}, line {number}: not a number ({exc})") from exc
        if not all(np.isfinite(values)):
            raise MidairStrokeDataError(f"{file}, line {number}: NaN or infinite value")
        if rows and values[3] < rows[-1][3]:
            raise MidairStrokeDataError(f"{file}, line {number}: time goes backwards")
        rows.append(values)
    if not rows:
        raise MidairStrokeDataError(f"{file}: no samples")
    data = np.array(rows)
    tip = data[:, 0:3]
    keep = np.concatenate([[True], np.any(np.diff(tip, axis=0) != 0.0, axis=1)])
    # A repeated time stamp with a new position is kept only if time still advances.
    data = data[keep]
    times = (data[:, 3] - data[0, 3]) / _TICKS_PER_SECOND
    advancing = np.concatenate([[True], np.diff(times) > 0.0])
    data, times = data[advancing], times[advancing]
    return MidairStroke(
        path=file,
        user=user,
        # _NAME's groups admit only the Plane, Shape and Size literals
        plane=plane,  # type: ignore[arg-type]
        shape=shape,  # type: ignore[arg-type]
        size=size,  # type: ignore[arg-type]
        size_m=_SIZES_M[size],
        trial=trial,
        times=times,
        points=np.ascontiguousarray(data[:, 0:3]),
        pen_back=np.ascontiguousarray(data[:, 4:7]),
    )


def _iter_files(folder: Path) -> Iterator[Path]:
    yield from sorted(folder.glob("user*/vr_*.txt"))


def load_midair_strokes(
    folder: str | os.PathLike[str] | None = None,
    *,
    shape: Shape | None = None,
    plane: Plane | None = None,
    size: Size | None = None,
) -> list[MidairStroke]:
    """Every stroke of the data folder (default :func:`midair_strokes_dir`), filtered.

    Returns the strokes sorted by path. Raises :class:`MidairStrokeDataError` when the folder
    is missing or holds no matching stroke.
    """
    root = midair_strokes_dir() if folder is None else Path(folder)
    if not root.is_dir():
        raise MidairStrokeDataError(f"mid-air stroke data not found at {root}")
    strokes: list[MidairStroke] = []
    for path in _iter_files(root):
        _, p, s, z, _ = _parse_name(path)
        if (shape and s != shape) or (plane and p != plane) or (size and z != size):
            continue
        strokes.append(load_midair_stroke(path))
    if not strokes:
        raise MidairStrokeDataError(
            f"{root}: no strokes with shape={shape}, plane={plane}, size={size}"
        )
    return strokes
