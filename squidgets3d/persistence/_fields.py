"""Field checks of the session file: a JSON value in, a checked Python value out.

Every check raises `FieldError(path, message)`, `path` being the field's place in the file
(`states[3].qpos`); the reader adds the file name and turns it into a `SessionFileError`.
"""

from __future__ import annotations

import json
import math
from typing import Any

from squidgets3d import strict_json

# Re-exported: the decoders call `F.join` and `F.show` with the other field checks.
from squidgets3d.strict_json import join as join
from squidgets3d.strict_json import show as show

MAX_META_DEPTH = strict_json.MAX_DEPTH
"""Deepest nesting of lists and objects allowed in `meta`."""

MAX_INT = strict_json.MAX_INT
"""Integers (indices, `meta` values) must lie in (-2**63, 2**63)."""


class FieldError(Exception):
    """A field is invalid: `path` is where it is in the file ("" for the file as a whole)."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(message)
        self.path = path
        self.message = message


def kind_of(value: Any) -> str:
    """The JSON type name of a decoded value ("object", "array", "string", ...)."""
    if isinstance(value, bool):
        return "boolean"
    if value is None:
        return "null"
    if isinstance(value, dict):
        return "object"
    if isinstance(value, list):
        return "array"
    if isinstance(value, str):
        return "string"
    return "number"


def is_number(value: Any) -> bool:
    """True for JSON numbers (int or float), False for booleans and everything else."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def obj(
    value: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict[str, Any]:
    """A JSON object with exactly the `required` fields and maybe the `optional` ones."""
    if not isinstance(value, dict):
        raise FieldError(path, f"expected an object, got {kind_of(value)} {show(value)}")
    for name in value:
        if name not in required and name not in optional:
            known = ", ".join(required + optional)
            raise FieldError(join(path, name), f"unknown field; known: {known}")
    for name in required:
        if name not in value:
            raise FieldError(
                join(path, name), f"missing; {path or 'the file'} needs {', '.join(required)}"
            )
    return value


def array(value: Any, path: str, what: str = "an array") -> list[Any]:
    """A JSON array."""
    if not isinstance(value, list):
        raise FieldError(path, f"expected {what}, got {kind_of(value)} {show(value)}")
    return value


def number(value: Any, path: str) -> float:
    """A finite JSON number as a float (integers accepted; 1e400 parses as inf: refused)."""
    if is_number(value):
        try:
            out = float(value)
        except OverflowError:
            out = math.inf
        if math.isfinite(out):
            return out
    raise FieldError(path, f"expected a finite number, got {show(value)}")


def numbers(value: Any, path: str, size: int | None = None, what: str = "") -> list[float]:
    """A JSON array of finite numbers (of exactly `size` if given) as floats."""
    want = what or (f"{size} finite numbers" if size is not None else "finite numbers")
    items = array(value, path, f"an array of {want}")
    if size is not None and len(items) != size:
        raise FieldError(path, f"expected {want}, got {len(items)} values")
    return [number(v, join(path, i)) for i, v in enumerate(items)]


def text(value: Any, path: str) -> str:
    """A non-empty string of valid Unicode."""
    if not isinstance(value, str) or not value:
        raise FieldError(path, f"expected a non-empty string, got {show(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise FieldError(
            path, f"string is not valid Unicode (lone surrogate): {show(value)}"
        ) from None
    return value


def texts(value: Any, path: str) -> list[str]:
    """A JSON array of non-empty strings."""
    items = array(value, path, "an array of names")
    return [text(v, join(path, i)) for i, v in enumerate(items)]


def boolean(value: Any, path: str) -> bool:
    """A JSON true or false."""
    if not isinstance(value, bool):
        raise FieldError(path, f"expected true or false, got {show(value)}")
    return value


def index(value: Any, path: str, size: int, table: str) -> int:
    """An index into table `table` of `size` entries."""
    if not isinstance(value, int) or isinstance(value, bool):
        raise FieldError(path, f"expected an index into {table} (an integer), got {show(value)}")
    if not 0 <= value < size:
        valid = f"0..{size - 1}" if size else f"none: {table} is empty"
        raise FieldError(path, f"index {value} out of range for {table} ({valid})")
    return value


def indices(value: Any, path: str, size: int, table: str) -> list[int]:
    """A JSON array of distinct indices into `table`."""
    items = array(value, path, f"an array of indices into {table}")
    out = [index(v, join(path, i), size, table) for i, v in enumerate(items)]
    if len(set(out)) != len(out):
        raise FieldError(path, f"an index into {table} appears twice in {show(items)}")
    return out


def meta_value(value: Any, path: str, depth: int = 0) -> Any:
    """A free JSON value, deep-frozen (objects read-only mappings, arrays tuples).

    Numbers finite, integers within 64 bits, strings valid Unicode, nesting at most
    `MAX_META_DEPTH` deep. Used for `meta` both when writing and when reading. The checks
    are `strict_json.freeze`'s; object keys must be strings but, as always in session
    files, are not checked for lone surrogates.
    """
    try:
        return strict_json.freeze(value, path, join=join, depth=depth, check_keys=False)
    except strict_json.StrictJSONError as exc:
        raise FieldError(exc.path, exc.problem) from None


thaw = strict_json.thaw


def json_text(value: Any) -> str:
    """Compact JSON; floats by repr (they read back bit for bit); NaN and inf refused."""
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
