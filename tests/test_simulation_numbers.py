"""Every number docs/simulation.md (and the simulate section of docs/performance.md) quotes
from the simulation study agrees with docs/simulation-numbers.json, to the digits quoted.

A quoted number is written ``12.3<!--kink0.speed.ratio-->``: the comment names its path in
the JSON (dots between keys, list indices as integers). ``python -m studies.simulation``
rewrites the JSON; the prose is written by hand.
"""

from __future__ import annotations

import json
import re
from decimal import Decimal
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
NUMBERS = json.loads((DOCS / "simulation-numbers.json").read_text())
TAG = re.compile(r"(-?\d+(?:\.\d+)?(?:e[-+]?\d+)?)<!--([\w./-]+)-->")


def lookup(path: str) -> float:
    node: object = NUMBERS
    for key in path.split("."):
        node = node[int(key)] if isinstance(node, list) else node[key]  # type: ignore[index]
    assert isinstance(node, (int, float)), path
    return float(node)


def quoted(name: str) -> list[tuple[str, str]]:
    return TAG.findall((DOCS / name).read_text())


def half_unit(text: str) -> float:
    """Half a unit in the last quoted digit: 0.25 -> 0.005, 2.3e-4 -> 5e-6, 12 -> 0.5."""
    exp = Decimal(text).as_tuple().exponent
    assert isinstance(exp, int)
    return 0.5 * 10.0**exp


@pytest.mark.parametrize("name", ["simulation.md", "performance.md"])
def test_every_quoted_number_agrees_with_the_study(name: str) -> None:
    tags = quoted(name)
    assert len(tags) >= (20 if name == "simulation.md" else 3)
    bad = []
    for text, path in tags:
        want = lookup(path)
        if abs(float(text) - want) > half_unit(text) * (1 + 1e-9):
            bad.append(f"{path}: quoted {text}, study {want!r}")
    assert not bad, "\n".join(bad)


def test_half_unit() -> None:
    assert half_unit("0.25") == pytest.approx(0.005)
    assert half_unit("2.3e-4") == pytest.approx(5e-6)
    assert half_unit("12") == 0.5
    assert TAG.findall("x 1.5e-3<!--a.b.0--> y") == [("1.5e-3", "a.b.0")]
