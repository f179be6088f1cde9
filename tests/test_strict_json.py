"""squidgets3d.strict_json: strict parsing, deep-freezing of free JSON, show()."""

from __future__ import annotations

import enum
import json
import math
from collections import ChainMap
from types import MappingProxyType
from typing import Any

import pytest

from squidgets3d import strict_json as S


def _nested(depth: int, leaf: Any = 1) -> Any:
    value = leaf
    for _ in range(depth):
        value = [value]
    return value


# --- loads -----------------------------------------------------------------------------------


def test_loads_is_json_loads_for_valid_text() -> None:
    text = '{"a": [1, 2.5, -0.0, 1e300, true, null, "x\\u00e9"], "b": {}, "": 12345678901234567890}'
    assert S.loads(text) == json.loads(text)
    assert S.loads('"\\ud800"') == "\ud800"  # a lone surrogate is JSON; freeze refuses it
    assert S.loads("  7 ") == 7


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_loads_refuses_constants(token: str) -> None:
    with pytest.raises(S.ConstantRefused) as info:
        S.loads(f'{{"a": [1, {token}]}}')
    assert info.value.token == token
    assert str(info.value) == f"{token} is not a JSON number"
    assert isinstance(info.value, S.StrictJSONError) and isinstance(info.value, ValueError)


def test_loads_refuses_duplicate_keys_at_any_depth() -> None:
    for text in ('{"x": 1, "x": 1}', '{"a": [{"b": 0, "x": 1, "x": 2}]}'):
        with pytest.raises(S.DuplicateKey, match="key 'x' appears twice") as info:
            S.loads(text)
        assert info.value.key == "x"
    assert S.loads('{"x": {"x": 1}}') == {"x": {"x": 1}}  # the same key in two objects is fine


def test_loads_reports_json_errors_with_line_and_column() -> None:
    with pytest.raises(S.InvalidJSON) as info:
        S.loads('{\n  "a": 1,\n  "b": }')
    exc = info.value
    assert (exc.msg, exc.lineno, exc.colno) == ("Expecting value", 3, 8)
    assert str(exc) == "Expecting value: line 3 column 8 (char 19)"
    with pytest.raises(S.InvalidJSON, match="Extra data"):
        S.loads('{"a": 1}\n{"b": 2}')
    with pytest.raises(S.InvalidJSON, match="Unexpected UTF-8 BOM"):
        S.loads('\ufeff{"a": 1}')


def test_loads_refuses_deep_nesting_and_huge_integers() -> None:
    with pytest.raises(S.NestedTooDeep, match=r"^JSON nested too deeply$"):
        S.loads("[" * 100_000)
    with pytest.raises(S.StrictJSONError, match="Exceeds the limit") as info:
        S.loads("1" * 5000)
    assert type(info.value) is S.StrictJSONError


# --- freeze and thaw -------------------------------------------------------------------------


def test_freeze_deep_freezes_and_thaw_gives_the_plain_form_back() -> None:
    plain = {"a": [1, 2.5, {"b": None, "c": True}], "d": "", "e": {}}
    frozen = S.freeze(plain, "meta")
    assert isinstance(frozen, MappingProxyType) and isinstance(frozen["a"], tuple)
    assert isinstance(frozen["a"][2], MappingProxyType)
    with pytest.raises(TypeError):
        frozen["x"] = 1  # type: ignore[index]
    assert S.thaw(frozen) == plain
    assert S.freeze(frozen, "meta") == frozen  # freezing is idempotent
    assert S.freeze((1, [2]), "meta") == (1, (2,))


def test_freeze_normalises_number_subclasses() -> None:
    class Small(enum.IntEnum):
        ONE = 1

    class Real(float):
        pass

    frozen = S.freeze([Small.ONE, Real(0.5)], "meta")
    assert [type(v) for v in frozen] == [int, float] and frozen == (1, 0.5)


def test_freeze_depth_limit() -> None:
    assert S.thaw(S.freeze(_nested(S.MAX_DEPTH), "meta")) == _nested(S.MAX_DEPTH)
    with pytest.raises(S.NestedTooDeep) as info:
        S.freeze(_nested(S.MAX_DEPTH + 1), "meta")
    assert info.value.problem == "nested deeper than 32 levels"
    assert info.value.path == "meta" + "[0]" * (S.MAX_DEPTH + 1)
    with pytest.raises(S.NestedTooDeep):  # `depth` counts from where the value is
        S.freeze(_nested(2), "meta", depth=S.MAX_DEPTH - 1)


def test_freeze_integers_within_64_bits() -> None:
    assert S.freeze([S.MAX_INT - 1, -S.MAX_INT + 1], "m") == (2**63 - 1, -(2**63) + 1)
    for bad in (2**63, -(2**63), 10**30):
        with pytest.raises(S.StrictJSONError, match="integer out of the 64-bit range") as info:
            S.freeze({"n": [bad]}, "meta")
        assert info.value.path == "meta.n[0]"
        assert str(info.value) == f"meta.n[0]: integer out of the 64-bit range: {bad}"


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_freeze_refuses_non_finite_numbers(bad: float) -> None:
    with pytest.raises(S.StrictJSONError, match="numbers must be finite, got") as info:
        S.freeze({"x": bad}, "meta")
    assert info.value.path == "meta.x"


def test_freeze_lone_surrogates() -> None:
    with pytest.raises(S.LoneSurrogate) as info:
        S.freeze({"a": ["ok", "bad \ud800"]}, "meta")
    exc = info.value
    assert (exc.path, exc.is_key, exc.value) == ("meta.a[1]", False, "bad \ud800")
    assert exc.problem == 'string is not valid Unicode (lone surrogate): "bad \ud800"'
    assert isinstance(exc.__cause__, UnicodeEncodeError)
    with pytest.raises(S.LoneSurrogate) as info:
        S.freeze({"a": {"\udc80": 1}}, "meta")
    assert (info.value.path, info.value.is_key) == ("meta.a", True)
    # Keys unchecked on request (the session format never checked them).
    assert dict(S.freeze({"\udc80": 1}, "meta", check_keys=False)) == {"\udc80": 1}


def test_freeze_refuses_what_json_cannot_hold() -> None:
    with pytest.raises(S.StrictJSONError, match="object keys must be strings, got 1") as info:
        S.freeze({"a": {1: 2}}, "meta")
    assert info.value.path == "meta.a"  # the object's place
    for bad, name in ((object(), "object"), ({1, 2}, "set"), (b"x", "bytes")):
        with pytest.raises(S.StrictJSONError, match=f"expected a JSON value, got a {name}$"):
            S.freeze([bad], "meta")


def test_freeze_mappings_and_join() -> None:
    chained = ChainMap({"a": 1})
    assert dict(S.freeze(chained, "meta")) == {"a": 1}
    with pytest.raises(S.StrictJSONError, match="expected a JSON value, got a ChainMap"):
        S.freeze(chained, "meta", mappings=(dict, MappingProxyType))

    def slashes(path: str, name: str | int) -> str:
        return f"{path}/{name}"

    with pytest.raises(S.StrictJSONError) as info:
        S.freeze({"a": [0, math.nan]}, "meta", join=slashes)
    assert info.value.path == "meta/a/1"
    assert S.join("", "a") == "a" and S.join("a", "b") == "a.b" and S.join("a", 3) == "a[3]"


def test_error_message_names_the_path_when_there_is_one() -> None:
    assert str(S.StrictJSONError("bad", "meta.x")) == "meta.x: bad"
    assert str(S.StrictJSONError("bad")) == "bad"


# --- show ------------------------------------------------------------------------------------


def test_show() -> None:
    assert S.show({"a": [1, "é"]}) == '{"a": [1, "é"]}'
    assert S.show(math.nan) == "NaN" and S.show(-math.inf) == "-Infinity"
    assert S.show(object()) == "<object>"
    assert S.show("x" * 58) == '"' + "x" * 58 + '"'  # exactly 60 characters: kept
    long = S.show("x" * 59)
    assert len(long) == 60 and long.endswith("...") and long == '"' + "x" * 56 + "..."
    assert S.show(list(range(100)), limit=10) == "[0, 1, ..."
