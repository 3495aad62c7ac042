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
#: Rounding only, as it grows over a run's 10^3 to 10^4 steps (and past the crack): the
#: same commands on a baseline CPU (.ci/baseline-cpu: numpy's SSE4 paths, numba generic)
#: differ by at most 1.3e-10 relative (kink 4/9, graded, final deviation); 1e-8 leaves a
#: margin of 77 and still catches any change of the scheme (its errors are 1e-6 and more).
RTOL = 1e-8
#: Energy residuals, KE - KE(t0) - W, are differences of O(0.1) energies: their rounding is
#: absolute, at most 6.9e-12 on the baseline CPU (the graded chain); 1e-10 leaves 15.
ENERGY_ATOL = 1e-10
#: Renamed by the change: ``nfev`` counted tridiagonal solves under both integrators.
RENAMED = {"nfev": "nsolves"}
#: Settings the old summary printed under rattle although rattle has none of them.
NOT_RATTLE = ("rtol", "atol")
#: Redefined on purpose by issue 19 (stringsplice.measures: the median after the start's
#: wave has crossed the bulk, not after t0 + 0.05 T) and issue 27 (the free end's
#: acceleration from second differences over the frames, not the chain's instantaneous
#: one); tests/test_measures.py checks it.
#: Redefined on purpose by issue 25: projection_energy is KE(t0) - KE of the start's data
#: (signed, over all N+1 nodes; it was the Carnot distance), and the relative energy
#: residual is over the energy exchanged (the tow's work, the kinetic and potential
#: energies' changes), no longer over the largest kinetic energy, which a start inflates;
#: tests/test_tow_start.py checks both.
REDEFINED = ("free_end_acceleration_error", "projection_energy",
             "max_relative_energy_residual", "relative_energy_residual")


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
        atol = ENERGY_ATOL if "energy_residual" in where else 0.0
        assert math.isclose(got, want, rel_tol=RTOL, abs_tol=atol), (where, got, want)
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
