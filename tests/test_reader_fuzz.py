"""Property tests over every reader of input files (issue 17): structural mutations of the
real files (values replaced by null, booleans, NaN, huge numbers, strings, nested junk; keys
deleted and added; items deleted and duplicated; truncation; byte flips; invalid UTF-8)
give either a valid object (every number finite) or the project's own error naming the file
(and the field). `benchmarks/fuzz_readers.py` runs the same mutations 10,000+ times."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from _reader_fuzz import (
    Escaped,
    Reader,
    definition_readers,
    match_readers,
    mutate_bytes,
    mutation_for,
    non_finite,
    recording_reader,
    session_reader,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

FUZZ = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    database=None,
)


@pytest.fixture(scope="module")
def readers(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Reader]:
    folder = tmp_path_factory.mktemp("fuzz_bases")
    found = [
        *definition_readers(),
        *match_readers(folder / "match"),
        session_reader(folder / "session"),
        recording_reader(),
    ]
    return {r.name: r for r in found}


NAMES = [
    "scene definition (axe_chopper)",
    "scene definition (desk_lamp)",
    "match stroke",
    "match curves",
    "session file",
]


def _outcome(reader: Reader, data: bytes, folder: Path) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / reader.file_name
    path.write_bytes(data)
    return reader.check(path)


def test_the_real_files_are_valid(readers: dict[str, Reader], tmp_path: Path) -> None:
    for name, reader in readers.items():
        for _, raw in reader.bases:
            assert _outcome(reader, raw, tmp_path / "real") == "valid", name


@pytest.mark.parametrize("name", NAMES)
@FUZZ
@given(rng=st.randoms(use_true_random=False))
def test_mutated_files_are_valid_or_refused_by_name(
    readers: dict[str, Reader], tmp_path: Path, name: str, rng: random.Random
) -> None:
    reader = readers[name]
    assert _outcome(reader, mutation_for(reader, rng), tmp_path / "case") in ("valid", "refused")


@settings(FUZZ, max_examples=40)
@given(rng=st.randoms(use_true_random=False))
def test_mutated_recordings_are_valid_or_refused_by_name(
    readers: dict[str, Reader], tmp_path: Path, rng: random.Random
) -> None:
    reader = readers["recording"]
    assert _outcome(reader, mutation_for(reader, rng), tmp_path / "case") in ("valid", "refused")


def test_the_judge_catches_what_it_must(readers: dict[str, Reader], tmp_path: Path) -> None:
    """The property can fail: a non-finite number accepted, an error without the file name
    and a stray exception are all `Escaped`."""
    assert non_finite({"a": [1.0, (2.0, float("nan"))]}) == ".a.1.1"
    assert non_finite({"a": [1.0, 2]}) is None
    from _reader_fuzz import judge

    path = tmp_path / "f.json"
    path.write_text("{}")
    with pytest.raises(Escaped, match="non-finite"):
        judge(lambda p: [float("inf")], (ValueError,), path)
    with pytest.raises(Escaped, match="does not name the file"):
        judge(lambda p: (_ for _ in ()).throw(ValueError("bad")), (ValueError,), path)
    with pytest.raises(Escaped, match="uncaught KeyError"):
        judge(lambda p: {}["x"], (ValueError,), path)
    assert judge(lambda p: [1.0], (ValueError,), path) == "valid"


def test_byte_mutations_change_the_bytes() -> None:
    rng = random.Random(0)
    data = b'{"points": [[0, 0, 0]]}'
    assert all(mutate_bytes(data, rng) != data for _ in range(50))
