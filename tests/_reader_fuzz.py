"""Structural mutations of the project's real input files, and one judge per reader.

Shared by `tests/test_reader_fuzz.py` (hypothesis, a few hundred examples) and
`benchmarks/fuzz_readers.py` (>= 10,000 examples, counted). A mutation is driven by a
`random.Random`, so the same code serves both: it takes the parsed JSON of a real file and
replaces a value (null, booleans, NaN, huge numbers, strings, nested junk), deletes or adds a
key, deletes or duplicates an item; or works on the bytes (truncation, byte flips, invalid
UTF-8, a key given twice, a BOM). Each judge reads one mutated file with the project's
reader and says what came out:

- "valid": the reader returned an object, and every number in it is finite;
- "refused": the project's own error, naming the file (and, for field errors, the field);
- or it raises `Escaped` (another exception, an error that does not name the file, or a
  non-finite number accepted).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"

JUNK: tuple[Any, ...] = (
    None,
    True,
    False,
    math.nan,
    math.inf,
    -math.inf,
    1e308,
    -1e308,
    1e-320,
    10**30,
    -(10**19),
    0,
    -1,
    "",
    "x",
    "nan",
    "inf",
    "1e308",
    "a\x00b",
    "\ud800",
    "pelvis\x00",
    "🪓",
    [],
    {},
    [[[]]],
    {"a": [None, {"b": math.nan}]},
    [1, 2, 3, 4, 5],
    [0, 0, 0],
    [1e308, 1e308, 1e308],
    ["nan", "inf"],
    [None, None, None],
)


class Escaped(AssertionError):
    """A reader let something through that it must not: the message says what."""


# ---------------------------------------------------------------- mutations


def _paths(value: Any, here: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path (keys and indices) to a node of `value`, the root included."""
    out = [here]
    if isinstance(value, dict):
        for k, v in value.items():
            out.extend(_paths(v, (*here, k)))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out.extend(_paths(v, (*here, i)))
    return out


def _get(value: Any, path: tuple[Any, ...]) -> Any:
    for step in path:
        value = value[step]
    return value


def _junk(rng: random.Random, near: Any) -> Any:
    """A fresh junk value (never one of `JUNK`'s objects itself: mutations change it)."""
    if rng.random() < 0.15 and isinstance(near, list) and near:  # the same shape, one bad item
        items = copy.deepcopy(near)
        items[rng.randrange(len(items))] = copy.deepcopy(rng.choice(JUNK))
        return items
    if rng.random() < 0.1:
        depth = rng.randrange(1, 40)
        nested: Any = copy.deepcopy(rng.choice(JUNK))
        for _ in range(depth):
            nested = [nested] if rng.random() < 0.5 else {"k": nested}
        return nested
    return copy.deepcopy(rng.choice(JUNK))


def mutate_value(value: Any, rng: random.Random) -> Any:
    """`value` (parsed JSON, not changed) with one to three structural mutations."""
    value = copy.deepcopy(value)
    for _ in range(rng.randint(1, 3)):
        paths = _paths(value)
        path = rng.choice(paths)
        node = _get(value, path)
        parent = _get(value, path[:-1]) if path else None
        action = rng.random()
        if not path or action < 0.5:
            if path:
                parent[path[-1]] = _junk(rng, node)
            else:
                value = _junk(rng, node)
        elif action < 0.65 and isinstance(parent, dict):
            del parent[path[-1]]
        elif action < 0.75 and isinstance(parent, list):
            del parent[path[-1]]
        elif action < 0.85 and isinstance(parent, list):
            parent.insert(path[-1], copy.deepcopy(node))
        elif isinstance(node, dict):
            keys = list(node) or ["x"]
            near = rng.choice(keys)
            key = rng.choice([near + "s", near[:-1], near.upper(), "weight", "", "\ud800"])
            node[key] = _junk(rng, None)
        elif isinstance(parent, dict):
            parent[path[-1]] = _junk(rng, node)
    return value


def dump(value: Any, rng: random.Random) -> bytes:
    """JSON text of `value` (NaN and Infinity written as the tokens), as UTF-8 bytes."""
    text = json.dumps(value, allow_nan=True, ensure_ascii=rng.random() < 0.5)
    return text.encode("utf-8", "surrogatepass")


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    """`data` damaged at the byte level: truncated, bytes flipped, invalid UTF-8 inserted, a
    key doubled, a byte order mark, or emptied."""
    action = rng.random()
    if not data:
        return b"\xff"
    if action < 0.3:
        return data[: rng.randrange(len(data))]
    if action < 0.55:
        out = bytearray(data)
        for _ in range(rng.randint(1, 4)):
            out[rng.randrange(len(out))] ^= 1 << rng.randrange(8)
        return bytes(out)
    if action < 0.7:
        at = rng.randrange(len(data))
        return data[:at] + rng.choice([b"\xff", b"\xc3", b"\xed\xa0\x80", b"\x00"]) + data[at:]
    if action < 0.85:
        brace = data.find(b"{")
        if brace >= 0:
            key = data[brace + 1 :].split(b":", 1)[0].strip()
            return data[: brace + 1] + key + b": 1, " + data[brace + 1 :]
        return data + data
    if action < 0.95:
        return b"\xef\xbb\xbf" + data
    return b""


def mutated_file(base: Any, raw: bytes, rng: random.Random) -> bytes:
    """A mutation of a real file whose parsed value is `base` and bytes `raw`."""
    action = rng.random()
    if action < 0.65:
        return dump(mutate_value(base, rng), rng)
    if action < 0.9:
        return mutate_bytes(raw, rng)
    return mutate_bytes(dump(mutate_value(base, rng), rng), rng)


# ---------------------------------------------------------------- checking what came out


def non_finite(value: Any, where: str = "", seen: set[int] | None = None) -> str | None:
    """The place of a non-finite float inside `value` (dataclasses, mappings, sequences,
    numpy arrays), or None."""
    seen = set() if seen is None else seen
    if isinstance(value, float | np.floating):
        return None if math.isfinite(value) else where or "value"
    if isinstance(value, str | bytes | int | bool | Path) or value is None:
        return None
    if id(value) in seen:
        return None
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
            return where or "array"
        return None
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        items: Any = ((f.name, getattr(value, f.name)) for f in dataclasses.fields(value))
    elif hasattr(value, "items"):
        items = value.items()
    elif isinstance(value, list | tuple | set | frozenset):
        items = enumerate(value)
    else:
        return None
    for key, item in items:
        found = non_finite(item, f"{where}.{key}", seen)
        if found:
            return found
    return None


def judge(read: Callable[[Path], Any], errors: tuple[type[BaseException], ...], path: Path) -> str:
    """Read `path` with `read`: "valid" or "refused" (see the module), else `Escaped`."""
    try:
        result = read(path)
    except errors as exc:
        message = str(exc)
        if str(path) not in message:
            raise Escaped(f"error does not name the file: {message}") from exc
        if "field " in message and "field '" not in message:
            raise Escaped(f"field error without the field's path: {message}") from exc
        return "refused"
    except Exception as exc:
        raise Escaped(f"uncaught {type(exc).__name__}: {exc}") from exc
    where = non_finite(result)
    if where is not None:
        raise Escaped(f"non-finite number accepted at {where}")
    return "valid"


# ---------------------------------------------------------------- the readers


@dataclasses.dataclass(frozen=True)
class Reader:
    """One reader under test: its real input files (`bases`: parsed value and bytes), the
    file name to write a mutation to, and how to read one (`check(path) -> outcome`)."""

    name: str
    bases: tuple[tuple[Any, bytes], ...]
    file_name: str
    check: Callable[[Path], str]


def _base(path: Path) -> tuple[Any, bytes]:
    raw = path.read_bytes()
    return json.loads(raw), raw


def definition_readers() -> tuple[Reader, ...]:
    """`scenes` definition files: the squidgets.json of every registered scene, read against
    that scene's compiled model."""
    import mujoco

    import scenes
    from scenes._definition import parse_definition

    def reader(name: str) -> Reader:
        model = mujoco.MjModel.from_xml_path(str(scenes.mjcf_file(name)))

        def check(path: Path) -> str:
            return judge(lambda p: parse_definition(p, model), (scenes.SceneLoadError,), path)

        base = _base(SCENES / name / "squidgets.json")
        return Reader(f"scene definition ({name})", (base,), "squidgets.json", check)

    return tuple(reader(name) for name in scenes.available())


def match_files(folder: Path) -> tuple[Path, Path]:
    """A real STROKE.json and CURVES.json: the axe scene's rig curves at its default pose
    (as `curves --json` writes them) and a stroke along the axe handle, 2 cm off."""
    import scenes
    from squidgets3d.curves import rig_curves

    scene = scenes.load("axe_chopper")
    curves = rig_curves(scene)
    payload = {
        "curves": [
            {
                "name": c.name,
                "points": np.round(c.world_points(scene.data), 6).tolist(),
                "closed": bool(c.closed),
            }
            for c in curves
        ]
    }
    handle = next(c for c in curves if c.name.endswith("axe_handle"))
    points = handle.world_points(scene.data) + np.array([0.0, 0.02, 0.0])
    stroke = {
        "points": np.round(points, 6).tolist(),
        "times": [round(0.01 * i, 3) for i in range(len(points))],
    }
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "stroke.json").write_text(json.dumps(stroke))
    (folder / "curves.json").write_text(json.dumps(payload))
    return folder / "stroke.json", folder / "curves.json"


def match_readers(folder: Path) -> tuple[Reader, Reader]:
    """`squidgets3d match` STROKE.json and CURVES.json, read and matched (the whole
    command: what the file reader lets through must not break the matcher either)."""
    from squidgets3d.cli.match_cmd import load_curves, load_stroke
    from squidgets3d.errors import MatchInputError
    from squidgets3d.matching import match_curves

    stroke_file, curves_file = match_files(folder)
    stroke = load_stroke(stroke_file)
    _, curves, closed = load_curves(curves_file)

    def match(stroke_points: Any, curve_points: Any, flags: Any, path: Path) -> Any:
        try:
            return match_curves(stroke_points, curve_points, closed=flags)
        except MatchInputError as exc:  # what match_cmd.run does: name the file
            raise MatchInputError(f"{path}: {exc}") from None

    def check_stroke(path: Path) -> str:
        def read(p: Path) -> Any:
            points = load_stroke(p)
            return points, match(points, curves, closed, p)

        return judge(read, (MatchInputError,), path)

    def check_curves(path: Path) -> str:
        def read(p: Path) -> Any:
            _, points, flags = load_curves(p)
            return points, match(stroke, points, flags, p)

        return judge(read, (MatchInputError,), path)

    return (
        Reader("match stroke", (_base(stroke_file),), "stroke.json", check_stroke),
        Reader("match curves", (_base(curves_file),), "curves.json", check_curves),
    )


def session_reader(folder: Path) -> Reader:
    """Session files: a real saved session of the axe scene with a board (canvas,
    bookmarks, a chain) and a history, read, checked against the scene, `mjcf` resolved."""
    import scenes
    from squidgets3d.bookmarks import Board, Bookmark, Canvas, Chain
    from squidgets3d.engine import Session
    from squidgets3d.persistence import (
        SessionFileError,
        check_against_scene,
        read_session_file,
        resolve_mjcf,
    )

    scene = scenes.load("axe_chopper")
    canvas = Canvas.from_spec(scene.definition.canvases[0])
    joints = tuple(scene.joint_names)
    marks = []
    for i, key in enumerate(("stance", "raise", "strike")):
        u = -0.15 + 0.15 * i
        pts = canvas.from_plane(np.array([[u - 0.02, -0.03], [u + 0.02, 0.03]]))
        marks.append(Bookmark(f"b{i}", "poses", pts, scene.keyframe_qpos(key), joints))
    board = Board((canvas,), tuple(marks), (Chain("swing", "poses", ("b0", "b1", "b2"), 0.5),))
    session = Session(scene, abstraction=False, board=board)
    folder.mkdir(parents=True, exist_ok=True)
    path = session.save(folder / "base.session.json")

    def read(p: Path) -> Any:
        saved = read_session_file(p)
        resolve_mjcf(saved, p)
        if saved.scene == scene.name:
            check_against_scene(saved, scene)
        return saved

    def check(p: Path) -> str:
        return judge(read, (SessionFileError,), p)

    return Reader("session file", (_base(path),), "session.json", check)


def recording_reader() -> Reader:
    """Recordings: the smallest bundled take, one line (or the bytes) mutated."""
    from vr import read_recording
    from vr.errors import RecordingError

    path = SCENES / "axe_chopper" / "recordings" / "nothing_selected.jsonl"
    raw = path.read_bytes()

    def check(p: Path) -> str:
        return judge(read_recording, (RecordingError,), p)

    return Reader("recording", ((None, raw),), "take.jsonl", check)


def mutated_recording(raw: bytes, rng: random.Random) -> bytes:
    """A bundled recording with one line structurally mutated, or its bytes damaged."""
    lines = raw.split(b"\n")
    if rng.random() < 0.7:
        i = rng.randrange(len(lines) - 1)
        lines[i] = dump(mutate_value(json.loads(lines[i]), rng), rng)
        return b"\n".join(lines)
    return mutate_bytes(raw, rng)


def mutation_for(reader: Reader, rng: random.Random) -> bytes:
    """One mutated input for `reader`."""
    base, raw = rng.choice(reader.bases)
    if reader.name == "recording":
        return mutated_recording(raw, rng)
    return mutated_file(base, raw, rng)
