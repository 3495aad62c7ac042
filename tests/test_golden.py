"""Every command's output for the configs/ scenes is what it was when captured.

The reference, tests/golden/outputs.json, was written by tests/golden/capture.py before the
code was reorganized, so a refactoring that changes a printed digit or a stored byte fails
here. Datasets are compared by the SHA-256 of their bytes, attributes by repr.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden"  # on sys.path (conftest.py)

from capture import RUNS, capture  # noqa: E402


@pytest.fixture(scope="module")
def now(config_files: dict[str, Path]) -> dict:
    return capture(config_files)


@pytest.fixture(scope="module")
def then() -> dict:
    with open(GOLDEN / "outputs.json") as f:
        return json.load(f)


@pytest.mark.parametrize("stem", sorted(RUNS))
def test_printed_output_unchanged(stem: str, now: dict, then: dict) -> None:
    assert now[stem]["table"] == then[stem]["table"]
    assert now[stem]["json"] == then[stem]["json"]


@pytest.mark.parametrize("stem", sorted(RUNS))
def test_file_unchanged(stem: str, now: dict, then: dict) -> None:
    got, want = now[stem]["file"], then[stem]["file"]
    assert sorted(got) == sorted(want), "members differ"
    for member in want:
        assert got[member] == want[member], member
