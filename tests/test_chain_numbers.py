"""Numbers unchanged by issue 18 (integrators as classes, the chain options said once):
``simulate`` and ``sweep --simulate`` at kinks 0 and 4/9 give the values captured before
the change (tests/reference/chain_before_issue18.json, written at commit 0586305 by
tests/reference/make_chain_before_issue18.py), to rounding."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from cli_support import invoke, strict_json

REFERENCE = json.loads((Path(__file__).parent / "reference" / "chain_before_issue18.json")
                       .read_text())
#: Rounding only: the same arithmetic in the same order gives the same floats here; this
#: leaves room for a last-bit difference in a reordered sum.
RTOL = 1e-12
#: Renamed by the change: ``nfev`` counted tridiagonal solves under both integrators.
RENAMED = {"nfev": "nsolves"}
#: Settings the old summary printed under rattle although rattle has none of them.
NOT_RATTLE = ("rtol", "atol")
#: Redefined on purpose by issue 19 (stringsplice.measures: the median after the start's
#: wave has crossed the bulk, not after t0 + 0.05 T); tests/test_measures.py checks it.
REDEFINED = ("free_end_acceleration_error",)


def _close(got: Any, want: Any, where: str) -> None:
    if isinstance(want, dict):
        for k, v in want.items():
            if k in REDEFINED:
                assert k in got, where
                continue
            _close(got[RENAMED.get(k, k)], v, f"{where}.{k}")
    elif isinstance(want, list):
        assert len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _close(g, w, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert math.isclose(got, want, rel_tol=RTOL, abs_tol=0.0), (where, got, want)
    else:
        assert got == want, (where, got, want)


@pytest.mark.parametrize("name", sorted(REFERENCE["commands"]))
def test_numbers_unchanged(name: str) -> None:
    case = REFERENCE["commands"][name]
    want = dict(case["values"])
    got = strict_json(invoke(*case["args"]).stdout)
    if want.get("integrator") == "rattle":
        for k in NOT_RATTLE:
            del want[k]
            assert k not in got  # and the new summary does not claim them
    if "simulate" in want:  # the sweep's record of its options: compared in test_cli_chain
        del want["simulate"]
    _close(got, want, name)
