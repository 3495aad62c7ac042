"""Shared fixtures: the checked-in 40-digit reference table and the live mpmath module."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import settings

REFERENCE_DIR = Path(__file__).parent / "reference"
GOLDEN_DIR = Path(__file__).parent / "golden"
sys.path.insert(0, str(REFERENCE_DIR))
sys.path.insert(0, str(GOLDEN_DIR))

# Solver tests must not be flaky on slow machines; CI gets hypothesis's own "ci" profile.
settings.register_profile("dev", deadline=None, max_examples=100)
settings.register_profile("ci", deadline=None, max_examples=100, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """tests/reference/splice_reference.json, made by tests/reference/make_reference.py."""
    with open(REFERENCE_DIR / "splice_reference.json") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def config_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Each configs/ scene written once per session, ``<command> --config configs/<stem>.toml
    -o <stem>.h5``, each in a directory of its own: test_configs plots them, test_golden
    fingerprints them. Read them; do not change them."""
    from capture import RUNS, write

    out = {}
    for stem in RUNS:
        path = tmp_path_factory.mktemp(stem) / f"{stem}.h5"
        write(stem, path)
        out[stem] = path
    return out
