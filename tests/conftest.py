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
sys.path.insert(0, str(REFERENCE_DIR))

# Solver tests must not be flaky on slow machines; CI gets hypothesis's own "ci" profile.
settings.register_profile("dev", deadline=None, max_examples=100)
settings.register_profile("ci", deadline=None, max_examples=100, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """tests/reference/splice_reference.json, made by tests/reference/make_reference.py."""
    with open(REFERENCE_DIR / "splice_reference.json") as f:
        return json.load(f)
