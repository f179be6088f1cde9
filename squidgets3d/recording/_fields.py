"""Field checks shared by the recording reader and writer (pure Python, no events built).

Each check takes a value decoded from JSON (or about to be encoded to it) and either returns
the converted value or raises `FieldError` naming the field, what was received and what is
valid. The reader turns a `FieldError` into a `RecordingError` with file and line.
"""

from __future__ import annotations

import json
import math
from types import MappingProxyType
from typing import Any

from squidgets3d import strict_json
from squidgets3d.events import ACTIONS, ACTIONS_WITH_ARGUMENT, BUTTONS, HANDS

# Re-exported: the codec and the model call `F.show` with the other field checks.
from squidgets3d.strict_json import show as show

MAX_TIME = 1.0e6
"""Largest event time [s] since the start of the recording (about 11.6 days)."""

MAX_ABS_POSITION = 1.0e3
"""Largest absolute position coordinate [m] in the world frame."""

QUAT_NORM_TOL = 1e-3
"""How far from 1 a recorded quaternion's norm may be (the same tolerance as `Pose`)."""

MAX_META_DEPTH = strict_json.MAX_DEPTH
"""Deepest nesting of lists and objects allowed in the header's `meta`."""

MAX_META_INT = strict_json.MAX_INT
"""Integers in `meta` must lie in (-2**63, 2**63)."""


class FieldError(Exception):
    """A field of one line is invalid: `field` is its name (None for the line as a whole)."""

    def __init__(self, field: str | None, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.message = message


def is_number(value: Any) -> bool:
    """True for JSON numbers (int or float), False for booleans and everything else."""
    kind = type(value)
    return (
        kind is float
        or kind is int
        or (isinstance(value, int | float) and not isinstance(value, bool))
    )


def number(value: Any, field: str, low: float, high: float, what: str) -> float:
    """A number in [low, high] as a float; `what` describes the valid range in messages."""
    # Comparisons between int and float are exact in Python, so huge ints never overflow here.
    if not is_number(value) or not low <= value <= high:
        raise FieldError(field, f"expected {what}, got {show(value)}")
    return float(value)


def time(value: Any) -> float:
    """An event time `t` [s] since the start of the recording."""
    return number(value, "t", 0.0, MAX_TIME, "a number of seconds in [0, 1e6]")


def unit_interval(value: Any, field: str) -> float:
    """An analogue value in [0, 1] (trigger, squeeze)."""
    return number(value, field, 0.0, 1.0, "a number in [0, 1]")


def numbers(value: Any, field: str, size: int, low: float, high: float, what: str) -> list[float]:
    """A JSON array of exactly `size` numbers, each in [low, high], as floats."""
    if isinstance(value, list) and len(value) == size:
        out = []
        for v in value:
            if not is_number(v) or not low <= v <= high:
                break
            out.append(float(v))
        else:
            return out
    raise FieldError(field, f"expected {what}, got {show(value)}")


def position(value: Any, field: str) -> list[float]:
    """A world-frame position [x, y, z] [m], each coordinate within +-1000 m."""
    return numbers(
        value,
        field,
        3,
        -MAX_ABS_POSITION,
        MAX_ABS_POSITION,
        "[x, y, z]: 3 numbers in metres within [-1000, 1000]",
    )


def quaternion(value: Any, field: str) -> list[float]:
    """A world-frame orientation [w, x, y, z] of unit norm (within `QUAT_NORM_TOL`)."""
    quat = numbers(value, field, 4, -2.0, 2.0, "[w, x, y, z]: 4 numbers forming a unit quaternion")
    norm = math.sqrt(math.fsum(q * q for q in quat))
    if abs(norm - 1.0) > QUAT_NORM_TOL:
        raise FieldError(
            field,
            f"expected [w, x, y, z], a unit quaternion (norm within {QUAT_NORM_TOL} of 1), "
            f"got norm {norm:.6g}",
        )
    return quat


def stick(value: Any) -> list[float]:
    """The thumbstick [x, y], each axis in [-1, 1]."""
    return numbers(value, "stick", 2, -1.0, 1.0, "[x, y]: 2 numbers in [-1, 1]")


def boolean(value: Any, field: str) -> bool:
    """A JSON true or false."""
    if not isinstance(value, bool):
        raise FieldError(field, f"expected true or false, got {show(value)}")
    return value


def choice(value: Any, field: str, known: tuple[str, ...]) -> str:
    """One of the strings in `known`."""
    if not isinstance(value, str) or value not in known:
        listed = ", ".join(json.dumps(k) for k in known)
        raise FieldError(field, f"expected one of {listed}, got {show(value)}")
    return value


def hand(value: Any) -> str:
    """The controller's hand: "left" or "right"."""
    return choice(value, "hand", HANDS)


def buttons(value: Any) -> frozenset[str]:
    """Pressed digital buttons: a list of distinct names from `BUTTONS`."""
    listed = ", ".join(json.dumps(b) for b in BUTTONS)
    if not isinstance(value, list) or not all(isinstance(b, str) for b in value):
        raise FieldError(
            "buttons", f"expected a list of button names ({listed}), got {show(value)}"
        )
    unknown = [b for b in value if b not in BUTTONS]
    if unknown:
        raise FieldError("buttons", f"unknown button {show(unknown[0])}; known: {listed}")
    if len(set(value)) != len(value):
        raise FieldError("buttons", f"a button is listed twice in {show(value)}")
    return frozenset(value)


def text(value: Any, field: str) -> str:
    """A non-empty string that is valid Unicode (no lone surrogates)."""
    if not isinstance(value, str) or not value:
        raise FieldError(field, f"expected a non-empty string, got {show(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise FieldError(
            field, f"string is not valid Unicode (lone surrogate): {show(value)}"
        ) from exc
    return value


def action(value: Any) -> str:
    """The action name: one of `ACTIONS`."""
    return choice(value, "action", ACTIONS)


def action_argument(name: str, value: Any) -> str | None:
    """The `arg` of action `name`: a string where `ACTIONS_WITH_ARGUMENT` says so, else null."""
    if name in ACTIONS_WITH_ARGUMENT:
        if value is None:
            raise FieldError("arg", f"action {json.dumps(name)} needs a string argument, got null")
        return text(value, "arg")
    if value is not None:
        raise FieldError(
            "arg", f"action {json.dumps(name)} takes no argument (null), got {show(value)}"
        )
    return None


def meta_value(value: Any, where: str, depth: int = 0) -> Any:
    """A free JSON value for the header's `meta`, deep-frozen (objects read-only, lists tuples).

    Numbers must be finite and integers within 64 bits; strings valid Unicode; nesting at
    most `MAX_META_DEPTH` deep. `where` is the path of the value, for messages. The checks
    are `strict_json.freeze`'s; objects are dicts or mapping proxies (other mappings are
    refused), and keys must be valid Unicode too.
    """
    try:
        return strict_json.freeze(value, where, depth=depth, mappings=(dict, MappingProxyType))
    except strict_json.NestedTooDeep as exc:
        raise FieldError("meta", f"{exc.problem} at {exc.path}") from None
    except strict_json.LoneSurrogate as exc:
        what = "key" if exc.is_key else "string"
        raise FieldError("meta", f"{exc.path}: {what} is not valid Unicode") from exc.__cause__
    except strict_json.StrictJSONError as exc:
        raise FieldError("meta", f"{exc.path}: {exc.problem}") from None


thaw = strict_json.thaw
