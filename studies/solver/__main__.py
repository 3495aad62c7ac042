"""``python -m studies.solver [--quick]``: run the study, write results.json and the figure."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import command, fields, splice
from .figure import work_precision
from .reference import ROOT

RESULTS = Path(__file__).with_name("results.json")
FIGURE = ROOT / "docs" / "img" / "work-precision.png"


@dataclass(frozen=True)
class Machine:
    """Where and when the numbers were measured."""

    machine: str
    cores: int | None
    python: str
    numpy: str
    date: str


@dataclass(frozen=True)
class Results:
    """Everything the study measured (docs/performance.md quotes it)."""

    machine: Machine
    sweeps: list[splice.SweepSpeed]
    accuracy: list[splice.Accuracy]
    extremes: list[splice.Extreme]
    representation: splice.Representation
    high_precision: list[splice.HighPrecision]
    minimum: list[splice.Minimum]
    fields: list[fields.FieldError]
    critical_phi_shift: float
    grid_costs: list[fields.GridCost]
    curve_lengths: list[fields.CurveLength]
    end_E: float
    residual_steps: list[fields.ResidualStep]
    start_up: list[command.StartUp]
    sweep_end_to_end: command.SweepEndToEnd | None
    solve_files: list[command.SolveFile]


def run(quick: bool) -> Results:
    """Every measurement, in the order docs/performance.md reports them."""
    import stringsplice as ss

    sizes = [10**3, 10**4] if quick else [10**3, 10**4, 10**5, 10**6]
    table, extremes = splice.accuracy()
    exe = command.executable()
    return Results(
        Machine(platform.machine(), os.cpu_count(), platform.python_version(),
                np.__version__, time.strftime("%Y-%m-%d")),
        splice.sweep_speeds(sizes), table, extremes, splice.representation(),
        splice.high_precision(), splice.minimum(), fields.field_errors(),
        fields.critical_phi_shift(), fields.grid_costs(), fields.curve_lengths(),
        float(ss.solve(4 / 9).E), fields.residual_steps(),
        command.start_up(exe) if exe else [],
        command.sweep_end_to_end(exe, 10**5 if quick else 10**6) if exe else None,
        command.solve_files(exe) if exe else [],
    )


def work_precision_points(r: Results) -> dict[str, tuple[float, float]]:
    """The figure's points: the largest sweep's time per kink, and the worst error."""
    last = r.sweeps[-1]
    vec, naive = r.accuracy
    points = {
        "vectorized double": (last.vectorized_seconds / last.kinks,
                              max(vec.c, vec.d2, vec.phi_e, vec.E)),
        f"naive brentq ({naive.failures} of 76 kinks fail)": (
            last.naive_seconds / last.kinks, max(naive.c, naive.d2, naive.phi_e, naive.E)),
    }
    for h in r.high_precision:
        floor = " (the reference's floor)" if h.max_error <= 1e-60 else ""
        points[f"high, {h.digits} digits{floor}"] = (h.seconds_per_kink, h.max_error)
    return points


def jsonable(value: Any) -> Any:
    """Dataclasses as dicts, tuples as lists, inf (a failure) as null."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def main() -> None:
    ap = argparse.ArgumentParser(prog="python -m studies.solver",
                                 description="Speed against accuracy of the splice solver.")
    ap.add_argument("--quick", action="store_true",
                    help="sweeps up to 10^4 kinks; print the JSON, write nothing")
    args = ap.parse_args()
    results = run(args.quick)
    text = json.dumps(jsonable(results), indent=1, sort_keys=True, allow_nan=False) + "\n"
    if args.quick:
        print(text)
        return
    RESULTS.write_text(text)
    work_precision(work_precision_points(results), FIGURE)
    print(f"wrote {RESULTS.relative_to(ROOT)} and {FIGURE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
