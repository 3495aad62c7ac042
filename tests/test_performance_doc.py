"""Every number docs/performance.md's solver sections quote is in studies/solver/results.json.

The prose is written by hand; ``python -m studies.solver`` writes the JSON. Each section is
checked against the part of the results it reports on: every number in its text (headings
and `code spans` aside: those are titles, commands and formulas) must be one of those
results rounded as the text rounds it, or appear in one of their labels ("4 eps (default)",
"pi/2-1e-9"). A number before ms, µs or ns is a result in seconds read in that unit, or one
already in that unit (``ns_per_point``). Inputs of the study that it does not record (a
kink, a reference's precision) are written as code. So a quoted number that no
run produced, or one left behind by a new run, fails here.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "performance.md"
RESULTS = ROOT / "studies" / "solver" / "results.json"

#: Heading (its start) -> the results it quotes (None: any of them). Sections with other
#: headings (another study's) are not checked here.
SECTIONS: dict[str, tuple[str, ...] | None] = {
    "Performance: speed against accuracy": ("machine",),
    "Which setting buys what": None,
    "Splice solver: kinks per second and accuracy": ("sweeps",),
    "Maximum relative error against the 40-digit reference": ("accuracy", "extremes",
                                                               "representation"),
    "High precision": ("high_precision",),
    "The E minimum: tolerance against cost": ("minimum",),
    "Fields at the extremes": ("fields", "critical_phi_shift"),
    "Cost of the fields against points × frames": ("grid_costs",),
    "Field-based checks against resolution": ("curve_lengths", "end_E", "residual_steps"),
    "The command line, end to end": ("start_up", "sweep_end_to_end", "solve_files"),
}
NUMBER = re.compile(r"(?<![\w.])[-−]?\d[\d,]*(?:\.\d+)?(?:e[-+]?\d+)?")
UNIT = re.compile(r"\s*(ms|µs|ns)\b")
SCALE = {"ms": 1e3, "µs": 1e6, "ns": 1e9}


def sections(text: str) -> dict[str, str]:
    """Heading -> the section's text up to the next heading of any level (headings out)."""
    out: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in text.splitlines():
        if line.startswith("#"):
            current = out.setdefault(line.lstrip("#").strip(), [])
        elif current is not None:
            current.append(line)
    return {k: "\n".join(v) for k, v in out.items()}


def prose(text: str) -> str:
    """The text without code spans, link targets and images (paths, commands, formulas)."""
    text = re.sub(r"!\[[^\]]*\]\([^)]*\)", " ", text)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    return re.sub(r"`[^`]*`", " ", text)


def quoted_numbers(text: str) -> Iterator[tuple[str, str | None]]:
    """(number as written, unit after it or None) for every number in ``text``."""
    for m in NUMBER.finditer(text):
        unit = UNIT.match(text, m.end())
        yield m.group(), unit.group(1) if unit else None


def leaves(tree: Any) -> Iterator[Any]:
    if isinstance(tree, dict):
        for v in tree.values():
            yield from leaves(v)
    elif isinstance(tree, list):
        for v in tree:
            yield from leaves(v)
    else:
        yield tree


def _normal(token: str) -> str:
    return token.replace(",", "").replace("−", "-")


def rounds_to(value: float, token: str) -> bool:
    """Whether ``value`` printed as ``token`` prints it (same digits, same exponent)."""
    token = _normal(token)
    if "e" in token:
        mantissa, exp = token.split("e")
        digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
        m2, e2 = f"{value:.{digits}e}".split("e")
        return m2 == mantissa and int(e2) == int(exp)
    digits = len(token.split(".")[1]) if "." in token else 0
    return f"{value:.{digits}f}" == token


def unquoted(text: str, results: Any) -> list[str]:
    """The numbers in ``text`` that none of ``results`` (a JSON subtree) accounts for."""
    values = [v for v in leaves(results) if isinstance(v, int | float)
              and not isinstance(v, bool)]
    labels = {_normal(t) for v in leaves(results) if isinstance(v, str)
              for t, _ in quoted_numbers(v)}
    missing = []
    for token, unit in quoted_numbers(prose(text)):
        if _normal(token) in labels and unit is None:
            continue
        scales = (1.0, SCALE[unit]) if unit else (1.0,)
        if not any(rounds_to(v * k, token) for v in values for k in scales):
            missing.append(f"{token} {unit or ''}".strip())
    return missing


@pytest.fixture(scope="module")
def results() -> dict[str, Any]:
    with open(RESULTS) as f:
        data: dict[str, Any] = json.load(f)
    return data


@pytest.fixture(scope="module")
def doc() -> dict[str, str]:
    return sections(DOC.read_text())


@pytest.mark.parametrize("heading", sorted(SECTIONS))
def test_every_number_quoted_is_a_result(doc: dict[str, str], results: dict[str, Any],
                                         heading: str) -> None:
    matches = [h for h in doc if h.startswith(heading)]
    assert len(matches) == 1, f"section {heading!r} not found once in {DOC.name}"
    keys = SECTIONS[heading]
    tree = results if keys is None else {k: results[k] for k in keys}
    text = doc[matches[0]]
    assert list(quoted_numbers(prose(text))), "a section without numbers checks nothing"
    assert unquoted(text, tree) == []


def test_the_check_can_fail(results: dict[str, Any]) -> None:
    # a number no run produced, a result at a precision it does not round to, a unit
    # misread: each is caught
    rate = results["sweeps"][-1]["vectorized_kinks_per_second"]
    assert unquoted("9.99e-99", results) == ["9.99e-99"]
    assert unquoted(f"{rate:.2e}", results) == []
    assert unquoted(f"{rate * 1.01:.2e}", results) != []
    ms = results["minimum"][-1]["seconds"] * 1e3
    assert unquoted(f"{ms:.1f} ms", results) == []
    assert unquoted(f"{ms:.1f} µs", results) != []


def test_rounding_rules() -> None:
    assert rounds_to(1.4995897e-16, "1.5e-16") and not rounds_to(1.4995897e-16, "1.4e-16")
    assert rounds_to(1e-5, "1e-5") and rounds_to(1e-5, "1e-05")
    assert rounds_to(1000, "1,000") and rounds_to(-6.4079e-05, "−6.41e-05")
    assert rounds_to(214.4, "214") and not rounds_to(214.6, "214")
