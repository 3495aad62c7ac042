"""docs/simulation.md's "Bending stiffness and stretch" quotes studies/bending.json (python
-m studies.bending classical / crack / elastica; ``docs`` writes the tables): every table
block in the page is the one the JSON makes now, and the claims the prose makes of the
data hold in it."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import bending, bending_tables  # noqa: E402


@pytest.fixture(scope="module")
def d() -> dict:
    return json.loads(bending.CACHE.read_text())


def test_the_page_quotes_the_json(d: dict) -> None:
    for name, text in bending_tables.tables(d).items():
        page = (ROOT / "docs" / bending_tables.PARTS[name][0]).read_text()
        block = page.split(f"<!-- bending:{name} -->\n")[1].split(f"\n<!-- /bending:{name} -->")[0]
        assert block == text, name


def test_the_crack_converges_at_ei_1e_4(d: dict) -> None:
    # the check: simulate --kink 0 --bending 1e-4 --n N, max_tip_speed changes by
    # less than 2% from N = 800 to 1600
    c = d["crack"]
    v800, v1600 = c["0.0001/800"]["max_tip_speed"], c["0.0001/1600"]["max_tip_speed"]
    assert abs(v1600 / v800 - 1) < 0.02


def test_the_classical_checks_hold_in_the_study(d: dict) -> None:
    assert abs(d["cantilever"]["1/100"]["error"]) < 5e-3  # the 0.5% at N = 100
    assert abs(d["cantilever"]["2/100"]["error"]) < 5e-3
    e = [abs(d["static"][str(n)]["error"]) for n in (25, 50, 100, 200)]
    assert all(3.8 < a / b < 4.2 for a, b in zip(e, e[1:], strict=False))  # second order
    energies = [d["start_energy"][str(n)]["energy"] for n in (400, 800, 1600, 3200, 6400)]
    steps = [b - a for a, b in zip(energies, energies[1:], strict=False)]
    assert max(steps) / min(steps) < 1.05  # log N: the same increment per doubling
