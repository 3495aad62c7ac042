"""Run every setup of the plan once, serially (so that wall times are comparable)."""

from __future__ import annotations

import sys
import time

from .plan import everything
from .runs import Run, Setup, run


def run_all(setups: list[Setup] | None = None) -> dict[Setup, Run]:
    """Each setup's Run, with a progress line on stderr."""
    out: dict[Setup, Run] = {}
    todo = everything() if setups is None else setups
    start = time.perf_counter()
    for i, setup in enumerate(todo):
        out[setup] = run(setup)
        print(f"[{i + 1}/{len(todo)}] {setup.scene} {setup.label} n={setup.n} "
              f"start={setup.start} courant={setup.courant} rtol={setup.rtol}: "
              f"{out[setup].wall_time:.2f} s ({time.perf_counter() - start:.0f} s total)",
              file=sys.stderr, flush=True)
    return out
