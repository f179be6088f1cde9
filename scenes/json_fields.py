"""Checks of the fields of a JSON value read by `scenes.strict_json`, one small function each.

Every input format of the project (scene definitions, `match` strokes and curves, ...) checks
its value with these before any number reaches numpy or MuJoCo: type, shape, range and
finiteness. Each check returns the value in a plain Python form (floats, tuples, str) or
raises `FieldError` naming the field's path (`rig_curves[2].points[0].pos`), what was
received and what is valid; the format's reader adds the file name.

    obj = fields.expect_object(value, "", required=("points",), optional=("times",))
    points = fields.points(obj["points"], "points")
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Sequence
from typing import Any, Final

from scenes.strict_json import join, show

MAX_ABS_COORDINATE: Final = 1000.0
"""Largest absolute coordinate [m] accepted anywhere (the recordings' bound)."""

MAX_ITEMS: Final = 100_000
"""Longest array accepted (points of a stroke or curve, names of a group, ...)."""

MAX_NAME_LENGTH: Final = 1000
"""Longest name (of a joint, body, curve, ...) accepted."""

MIN_NORM: Final = 1e-9
"""Shortest direction vector accepted (a normal, an axis): shorter is the zero vector."""


class FieldError(ValueError):
    """A field of a JSON value is refused: `path` is where ("" for the whole value), `problem`
    what is wrong (received and valid). The message is "field 'path': problem"."""

    def __init__(self, path: str, problem: str) -> None:
        super().__init__(f"field {path!r}: {problem}" if path else problem)
        self.path = path
        self.problem = problem


def is_number(value: Any) -> bool:
    """Whether `value` is a JSON number (int or float, not a boolean)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def close_matches(name: str, known: Iterable[str], limit: int = 6) -> str:
    """A hint for an unknown `name`: "; did you mean 'a', 'b'?" when some of `known` are close,
    else "; known: a, b, c" (at most `limit` names, then "...")."""
    names = sorted(set(known))
    near = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    if near:
        return "; did you mean " + ", ".join(repr(n) for n in near) + "?"
    if not names:
        return "; there are none"
    listed = ", ".join(names[:limit]) + (", ..." if len(names) > limit else "")
    return f"; known: {listed}"


def expect_object(
    value: Any, path: str, *, required: Sequence[str] = (), optional: Sequence[str] = ()
) -> dict[str, Any]:
    """`value` as a JSON object holding every key of `required` and no key outside
    `required` and `optional` (an unknown key is named with close matches)."""
    if not isinstance(value, dict):
        raise FieldError(path, f"expected a JSON object, got {show(value)}")
    allowed = (*required, *optional)
    for key in value:  # first: a misspelt key is named as such, not as a missing one
        if key not in allowed:
            raise FieldError(
                join(path, key), f"unknown field{close_matches(key, allowed, limit=20)}"
            )
    for key in required:
        if key not in value:
            raise FieldError(join(path, key), "missing")
    return value


def array(
    value: Any, path: str, *, min_items: int = 0, max_items: int = MAX_ITEMS, what: str = ""
) -> list[Any]:
    """`value` as a JSON array of `min_items` to `max_items` items (`what` describes one)."""
    items = f" of {what}" if what else ""
    if not isinstance(value, list):
        raise FieldError(path, f"expected an array{items}, got {show(value)}")
    if not min_items <= len(value) <= max_items:
        bound = f"{min_items} to {max_items}" if min_items != max_items else f"{min_items}"
        raise FieldError(path, f"expected {bound} items{items}, got {len(value)}")
    return value


def string(value: Any, path: str, *, what: str = "a string") -> str:
    """`value` as a non-empty string of valid Unicode without NUL, at most `MAX_NAME_LENGTH`
    characters (names are passed to MuJoCo, which stops at a NUL)."""
    if not isinstance(value, str) or not value:
        raise FieldError(path, f"expected {what} (a non-empty string), got {show(value)}")
    if len(value) > MAX_NAME_LENGTH:
        raise FieldError(path, f"expected {what} of at most {MAX_NAME_LENGTH} characters")
    if "\x00" in value:
        raise FieldError(path, f"expected {what} without NUL characters, got {show(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise FieldError(path, f"not valid Unicode (lone surrogate): {show(value)}") from None
    return value


def text(value: Any, path: str) -> str:
    """`value` as a string (possibly empty) of valid Unicode: free text like a description."""
    if not isinstance(value, str):
        raise FieldError(path, f"expected a string, got {show(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise FieldError(path, f"not valid Unicode (lone surrogate): {show(value)}") from None
    return value


def names(value: Any, path: str, *, what: str = "name", min_items: int = 1) -> tuple[str, ...]:
    """`value` as a JSON array of distinct names (strings, see `string`)."""
    items = array(value, path, min_items=min_items, what=f"{what}s")
    out = tuple(string(v, join(path, i), what=f"a {what}") for i, v in enumerate(items))
    seen: set[str] = set()
    for i, name in enumerate(out):
        if name in seen:
            raise FieldError(join(path, i), f"{what} {name!r} given twice")
        seen.add(name)
    return out


def boolean(value: Any, path: str) -> bool:
    """`value` as JSON true or false (no other value stands for one)."""
    if not isinstance(value, bool):
        raise FieldError(path, f"expected true or false, got {show(value)}")
    return value


def choice(value: Any, path: str, allowed: Sequence[str]) -> str:
    """`value` as one of the strings `allowed`."""
    if not isinstance(value, str) or value not in allowed:
        raise FieldError(path, f"expected one of {', '.join(allowed)}; got {show(value)}")
    return value


def number(
    value: Any,
    path: str,
    low: float,
    high: float,
    *,
    what: str = "a number",
    open_low: bool = False,
) -> float:
    """`value` as a finite float in [low, high] ((low, high] when `open_low`)."""
    if is_number(value) and math.isfinite(value) and (value > low if open_low else value >= low):
        if value <= high:
            return float(value)
    left = "(" if open_low else "["
    raise FieldError(path, f"expected {what} in {left}{low:g}, {high:g}], got {show(value)}")


def vector(
    value: Any, path: str, size: int, bound: float = MAX_ABS_COORDINATE, *, what: str = ""
) -> tuple[float, ...]:
    """`value` as a JSON array of exactly `size` finite numbers, each within +-`bound`."""
    if isinstance(value, list) and len(value) == size:
        if all(is_number(v) and math.isfinite(v) and abs(v) <= bound for v in value):
            return tuple(float(v) for v in value)
    described = what or f"{size} numbers"
    raise FieldError(path, f"expected {described} within +-{bound:g}, got {show(value)}")


def position(value: Any, path: str) -> tuple[float, float, float]:
    """`value` as [x, y, z] [m], each coordinate within +-`MAX_ABS_COORDINATE`."""
    x, y, z = vector(value, path, 3, what="[x, y, z] in metres")
    return (x, y, z)


def direction(value: Any, path: str) -> tuple[float, float, float]:
    """`value` as [x, y, z], not the zero vector (norm at least `MIN_NORM`), coordinates within
    +-`MAX_ABS_COORDINATE` (so its norm is computed without overflow)."""
    x, y, z = vector(value, path, 3, what="[x, y, z], a direction")
    if math.sqrt(x * x + y * y + z * z) < MIN_NORM:
        raise FieldError(path, f"expected a direction, got the zero vector {show(value)}")
    return (x, y, z)


def points(
    value: Any, path: str, *, min_items: int = 1, max_items: int = MAX_ITEMS
) -> list[tuple[float, float, float]]:
    """`value` as an (n, 3) JSON array of positions [m] (see `position`), n in the bounds."""
    items = array(value, path, min_items=min_items, max_items=max_items, what="[x, y, z] points")
    return [position(p, join(path, i)) for i, p in enumerate(items)]
