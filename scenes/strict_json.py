"""Strict JSON for every file the project reads (scene definitions, recordings, sessions, ...).

`read_file` reads a whole file as a JSON value: bytes, then UTF-8 (refusing invalid bytes),
then `loads`. `loads` parses JSON text the way every format requires: NaN, Infinity and
-Infinity are refused (they are not JSON numbers), and so is a key given twice in one object.
`freeze` checks a free JSON value (the `meta` of a file) and deep-freezes it: numbers finite,
integers within 64 bits, strings valid Unicode, object keys strings, nesting at most
`MAX_DEPTH` deep; `thaw` gives back its plain form. `show` prints a value for messages.

Every refusal is a `StrictJSONError` (a `ValueError`) that says what was wrong and, for
`freeze`, where (`path`). Its subclasses tell the cases apart and carry the details, so each
format words its own messages (and names the file and line) from them.

It lives in `scenes`, the lowest package (it needs nothing but the standard library), so that
scene definitions are read through it too; `squidgets3d.strict_json` re-exports it.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Final, cast

MAX_DEPTH: Final = 32
"""Deepest nesting of arrays and objects `freeze` accepts (the value itself is depth 0)."""

MAX_INT: Final = 2**63
"""Integers `freeze` accepts lie in (-MAX_INT, MAX_INT): they fit a signed 64-bit integer."""


class StrictJSONError(ValueError):
    """JSON text or a JSON value is refused.

    `problem` says what was wrong; `path` is where, for a value checked by `freeze`
    (e.g. `meta.stage[2]`), "" when not known. The message is "path: problem", or the
    problem alone without a path.
    """

    def __init__(self, problem: str, path: str = "") -> None:
        super().__init__(f"{path}: {problem}" if path else problem)
        self.problem = problem
        self.path = path


class ConstantRefused(StrictJSONError):
    """The text holds NaN, Infinity or -Infinity (`token`), which JSON has no numbers for."""

    def __init__(self, token: str) -> None:
        super().__init__(f"{token} is not a JSON number")
        self.token = token


class DuplicateKey(StrictJSONError):
    """An object of the text gives key `key` twice (which value counts would be a guess)."""

    def __init__(self, key: str) -> None:
        super().__init__(f"key {key!r} appears twice")
        self.key = key


class InvalidJSON(StrictJSONError):
    """The text is not JSON (truncated, damaged or something else). The message is json's own,
    with line and column; `msg` is it without them, and `lineno`, `colno` (from 1) and `pos`
    (from 0) are where the parser stopped."""

    def __init__(self, error: json.JSONDecodeError) -> None:
        super().__init__(str(error))
        self.msg = error.msg
        self.lineno = error.lineno
        self.colno = error.colno
        self.pos = error.pos


class NestedTooDeep(StrictJSONError):
    """Arrays and objects are nested too deeply: for `loads`, deeper than the interpreter can
    parse ("JSON nested too deeply"); for `freeze`, deeper than `MAX_DEPTH` (at `path`)."""


class LoneSurrogate(StrictJSONError):
    """A string (or, when `is_key`, an object key) `value` holds a lone surrogate, i.e. is not
    valid Unicode: JSON's `"\\ud800"` decodes to one, and UTF-8 cannot encode it."""

    def __init__(self, value: str, path: str, *, is_key: bool) -> None:
        what = "key" if is_key else "string"
        super().__init__(f"{what} is not valid Unicode (lone surrogate): {show(value)}", path)
        self.value = value
        self.is_key = is_key


class CannotRead(StrictJSONError):
    """The file cannot be read at all (missing, a folder, no permission); `reason` says why."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"cannot read: {reason}")
        self.reason = reason


class NotUTF8(StrictJSONError):
    """The bytes are not UTF-8; `byte` is the 1-based offset of the first bad byte."""

    def __init__(self, byte: int) -> None:
        super().__init__(f"not valid UTF-8 at byte {byte} (a damaged file, or not a text file)")
        self.byte = byte


class _Constant(Exception):  # raised inside the parser: plain, so it costs no Python frame
    pass


class _Duplicate(Exception):
    pass


def _refuse_constant(token: str) -> Any:
    raise _Constant(token)


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    obj = dict(pairs)
    if len(obj) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _Duplicate(key)
            seen.add(key)
    return obj


# One decoder for every call (json.loads would build one per call). Calling its `decode`
# directly also keeps the parser as deep in the stack as `json.loads` would put it, so the
# nesting at which Python gives up is the same as with a direct `json.loads` call.
_DECODER: Final = json.JSONDecoder(
    parse_constant=_refuse_constant, object_pairs_hook=_no_duplicates
)


def loads(text: str) -> Any:
    """The value of JSON text `text`, parsed strictly.

    Exactly `json.loads(text)` (objects are dicts, numbers int or float, a byte order mark
    refused) except that NaN, Infinity and -Infinity are refused, and so is a key given twice
    in one object (`json` would keep the last value).

    Raises:
        ConstantRefused: NaN, Infinity or -Infinity ("NaN is not a JSON number").
        DuplicateKey: a key given twice in one object ("key 'x' appears twice").
        InvalidJSON: not JSON; json's message with line and column.
        NestedTooDeep: nested deeper than Python can parse ("JSON nested too deeply").
        StrictJSONError: another value Python refuses, e.g. an integer with more digits than
            `sys.get_int_max_str_digits()` (the message is Python's).
    """
    try:
        if text.startswith("\ufeff"):  # what json.loads does before decoding
            raise json.JSONDecodeError("Unexpected UTF-8 BOM (decode using utf-8-sig)", text, 0)
        return _DECODER.decode(text)
    except _Constant as exc:
        raise ConstantRefused(exc.args[0]) from None
    except _Duplicate as exc:
        raise DuplicateKey(exc.args[0]) from None
    except json.JSONDecodeError as exc:
        raise InvalidJSON(exc) from None
    except RecursionError:
        raise NestedTooDeep("JSON nested too deeply") from None
    except ValueError as exc:  # e.g. an integer with thousands of digits
        raise StrictJSONError(str(exc)) from None


def decode_utf8(data: bytes) -> str:
    """`data` decoded as UTF-8 (no byte order mark allowed: `loads` refuses it).

    Raises:
        NotUTF8: an invalid byte ("not valid UTF-8 at byte 17 ...").
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise NotUTF8(exc.start + 1) from None


def read_file(path: str | os.PathLike[str]) -> Any:
    """The JSON value of the file at `path`: read, decoded as UTF-8, parsed by `loads`.

    The value is not checked further: each format checks its fields (see `scenes.json_fields`).

    Raises:
        CannotRead: the file cannot be read (the OS's reason).
        NotUTF8: the bytes are not UTF-8.
        StrictJSONError: any refusal of `loads` (its subclasses).
    """
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        raise CannotRead(exc.strerror or str(exc)) from None
    return loads(decode_utf8(data))


def describe(error: StrictJSONError) -> str:
    """A message for a file's JSON refusal, the same wording for every format.

    E.g. "not valid JSON (a truncated or damaged file?): Expecting value at line 3 column 5",
    "NaN is not a valid number; only finite numbers are allowed", "key 'x' appears twice".
    """
    if isinstance(error, InvalidJSON):
        return (
            f"not valid JSON (a truncated or damaged file?): {error.msg} at line "
            f"{error.lineno} column {error.colno}"
        )
    if isinstance(error, ConstantRefused):
        return f"{error.token} is not a valid number; only finite numbers are allowed"
    return str(error)


def show(value: Any, limit: int = 60) -> str:
    """`value` as it would appear in JSON, shortened to about `limit` characters (for messages).

    Non-finite floats show as NaN, Infinity, -Infinity; a value JSON cannot hold shows as its
    type name in angle brackets (`<object>`). Text longer than `limit` is cut to `limit - 3`
    characters followed by "...".
    """
    try:
        text = json.dumps(value, ensure_ascii=False, allow_nan=True)
    except (TypeError, ValueError):
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def join(path: str, name: str | int) -> str:
    """The path of object field `name` (`path.name`, or `name` at the top) or of array item
    `name` (an int: `path[name]`) inside `path`."""
    if isinstance(name, int):
        return f"{path}[{name}]"
    return f"{path}.{name}" if path else name


def freeze(
    value: Any,
    where: str,
    *,
    join: Callable[[str, str | int], str] = join,
    depth: int = 0,
    check_keys: bool = True,
    mappings: tuple[type, ...] = (Mapping,),
) -> Any:
    """`value`, a free JSON value (such as a file's `meta`), checked and deep-frozen.

    Objects become read-only `MappingProxyType`s and arrays (lists or tuples) tuples; None,
    booleans and strings stay as they are, integers become `int` and floats `float`. Numbers
    must be finite and integers within 64 bits (`MAX_INT`), strings valid Unicode, object
    keys strings (also valid Unicode when `check_keys`), and arrays and objects nested at
    most `MAX_DEPTH` deep. Freezing a frozen value gives an equal one, so the same check
    serves writing and reading.

    Args:
        value: the value (from `loads`, or given by a caller).
        where: the path of `value`, for errors (e.g. "meta").
        join: the path of a field (str) or item (int) inside a path; `join` by default.
        depth: the nesting depth of `value` (0 at the top).
        check_keys: whether object keys must be valid Unicode too (the session format
            has never checked them).
        mappings: the types taken for JSON objects (any `Mapping` by default).

    Raises:
        NestedTooDeep: nested deeper than `MAX_DEPTH` ("nested deeper than 32 levels").
        LoneSurrogate: a string or key that is not valid Unicode.
        StrictJSONError: an integer out of the 64-bit range, a non-finite number, a key that
            is not a string, or a value JSON cannot hold. `path` is the place of the value
            (of the object, for a key).
    """
    if depth > MAX_DEPTH:
        raise NestedTooDeep(f"nested deeper than {MAX_DEPTH} levels", where)
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, int):
        if not -MAX_INT < value < MAX_INT:
            raise StrictJSONError(f"integer out of the 64-bit range: {show(value)}", where)
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise StrictJSONError(f"numbers must be finite, got {show(value)}", where)
        return float(value)
    if isinstance(value, str):
        _unicode(value, where, is_key=False)
        return value
    if isinstance(value, list | tuple):
        return tuple(
            freeze(
                v,
                join(where, i),
                join=join,
                depth=depth + 1,
                check_keys=check_keys,
                mappings=mappings,
            )
            for i, v in enumerate(value)
        )
    if isinstance(value, mappings):
        frozen = {}
        for key, item in cast(Mapping[Any, Any], value).items():
            if not isinstance(key, str):
                raise StrictJSONError(f"object keys must be strings, got {show(key)}", where)
            if check_keys:
                _unicode(key, where, is_key=True)
            frozen[key] = freeze(
                item,
                join(where, key),
                join=join,
                depth=depth + 1,
                check_keys=check_keys,
                mappings=mappings,
            )
        return MappingProxyType(frozen)
    raise StrictJSONError(f"expected a JSON value, got a {type(value).__name__}", where)


def _unicode(text: str, where: str, *, is_key: bool) -> None:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise LoneSurrogate(text, where, is_key=is_key) from exc


def thaw(value: Any) -> Any:
    """The plain JSON form (dicts and lists) of a value frozen by `freeze`."""
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    return value
