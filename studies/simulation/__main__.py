"""Run the simulation study: ``python -m studies.simulation`` from the repository root.

Writes docs/simulation-numbers.json and docs/img/simulation-{work-precision,cost}.png.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import time
from pathlib import Path
from typing import Any

from . import plan
from .figures import cost_figure, work_precision_figure
from .measure import run_all
from .results import (
    agreement,
    comparison,
    convergence,
    cost,
    crack,
    speed,
    starts,
    work_precision,
)
from .runs import SCENES, Run, Setup

ROOT = Path(__file__).resolve().parents[2]
NUMBERS = ROOT / "docs" / "simulation-numbers.json"
IMG = ROOT / "docs" / "img"


def scene_numbers(runs: dict[Setup, Run], scene: str) -> dict[str, Any]:
    """Everything the study reports about one scene, as plain data."""
    pts = work_precision(runs, scene)
    asdict = dataclasses.asdict
    return {
        "work_precision": [asdict(p) for p in pts],
        "speed": asdict(speed(pts)),
        "cost": asdict(cost(runs, scene)),
        "convergence": {
            "uniform": asdict(convergence(runs, scene, 0.0, plan.UNIFORM_NS)),
            "graded": asdict(convergence(runs, scene, plan.GRADING, plan.GRADED_NS)),
        },
        "agreement": asdict(agreement(runs, scene)),
        "crack": {
            "uniform": asdict(crack(runs, [Setup(scene, n) for n in
                                           (*plan.UNIFORM_NS[2:], plan.REF_N)])),
            "graded": asdict(crack(runs, [Setup(scene, n, grading=plan.GRADING)
                                          for n in plan.GRADED_NS])),
        },
        "starts": [asdict(s) for s in starts(runs, scene)],
        "comparison": asdict(comparison(runs, scene)),
    }


def main() -> None:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    start = time.perf_counter()
    runs = run_all()
    numbers: dict[str, Any] = {name: scene_numbers(runs, name) for name in SCENES}
    numbers["meta"] = {"study_seconds": time.perf_counter() - start,
                       "machine": platform.machine(), "python": platform.python_version(),
                       "cpus": os.cpu_count(), "load_average": os.getloadavg()[0]}
    IMG.mkdir(parents=True, exist_ok=True)
    work_precision_figure({s: work_precision(runs, s) for s in SCENES},
                          IMG / "simulation-work-precision.png")
    cost_figure({s: cost(runs, s) for s in SCENES}, IMG / "simulation-cost.png")
    NUMBERS.write_text(json.dumps(numbers, indent=1, sort_keys=True) + "\n")
    print(f"wrote {NUMBERS} in {numbers['meta']['study_seconds']:.0f} s")


if __name__ == "__main__":
    main()
