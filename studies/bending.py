"""Bending stiffness and stretch (issue 29): the classical checks and the whip's crack.

    nice -n 10 python -m studies.bending crack       # the crack against N and EI (long)
    python -m studies.bending classical              # the cantilever, the stretchy chain
    python -m studies.bending table                  # print docs' tables from the cache
    python -m studies.bending docs                   # write them into docs/, and the figure

Every run's numbers are cached in studies/bending.json as soon as it ends (a run already
there is not run again; delete its entry to redo it), so a long study survives an
interruption. docs/simulation.md ("Bending, stretch and the crack") quotes the tables
``table`` prints.

* **crack**: ``simulate --kink 0 --bending EI --n N`` (scene sym, the default window, 101
  frames, RATTLE at its defaults) for N = 400 .. 3200 at EI = 1e-3, 1e-4, 1e-5, and the
  converged peak against smaller EI: the free end's greatest speed and when
  (``max_tip_speed``, ``max_tip_speed_t``), the E analogue (``free_end_acceleration_error``),
  steps, seconds, the energy balance and the least tension.
* **classical**: the cantilever's omega_1, omega_2 (N = 25 .. 200) and static deflection,
  the hanging stretchy chain's static stretch, the axial pulse's arrival, and EI -> 0,
  EA -> oo against the flexible rigid chain (tests/test_bending.py makes the same runs at
  fewer N).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CACHE = Path(__file__).with_suffix(".json")
CRACK_NS = (400, 800, 1600, 3200)
CRACK_EIS = (1e-3, 1e-4, 1e-5)
#: the converged peak against EI: these EI at the N listed (the finest two give its bar)
LIMIT_RUNS = {3e-4: (800, 1600), 3e-5: (1600, 3200), 1e-6: (1600, 3200, 6400),
              1e-7: (1600, 3200, 6400)}


def load() -> dict[str, Any]:
    return json.loads(CACHE.read_text()) if CACHE.exists() else {}


def save(data: dict[str, Any]) -> None:
    tmp = CACHE.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    tmp.replace(CACHE)


def cached(section: str, key: str, make: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """The cached result of ``make`` under section/key, made (and saved) if missing."""
    data = load()
    if key in data.get(section, {}):
        return dict(data[section][key])
    start = time.time()
    value = make()
    value["study_seconds"] = time.time() - start
    value["load_average"] = os.getloadavg()[0]
    data = load()  # another process may have added entries meanwhile
    data.setdefault(section, {})[key] = value
    save(data)
    print(f"{section} {key}: {value}", flush=True)
    return value


def crack_run(ei: float, n: int) -> dict[str, Any]:
    from stringsplice.measures import of_simulation
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import simulate_model

    model = Pseudosolution.from_kink(0.0)
    sim = simulate_model(model, n=n, bending=ei)
    r = sim.run
    m = of_simulation(model, sim)
    return {"ei": ei, "n": n, "max_tip_speed": r.tip_max_speed,
            "max_tip_speed_t": r.tip_max_time, "max_tip_x": r.tip_max_x,
            "max_tip_y": r.tip_max_y, "nsteps": r.nsteps, "wall_time": r.wall_time,
            "cpu_time": r.cpu_time, "relative_energy_residual": r.relative_energy_residual,
            "min_tension": r.min_tension, "min_tension_t": r.min_tension_time,
            "min_tension_s": r.min_tension_s,
            "free_end_acceleration_error": m.free_end_acceleration_error,
            "deviation_at_zero": m.deviation_at_zero, "max_deviation": m.max_deviation}


def crack() -> None:
    runs = [(ei, n) for ei in CRACK_EIS for n in CRACK_NS]
    runs += [(ei, n) for ei, ns in LIMIT_RUNS.items() for n in ns]
    for ei, n in sorted(runs, key=lambda r: r[1] ** 2 * math.sqrt(r[0])):  # cheapest first
        cached("crack", f"{ei:g}/{n}", lambda ei=ei, n=n: crack_run(ei, n))


def main() -> None:
    what = sys.argv[1] if len(sys.argv) > 1 else "table"
    if what == "crack":
        crack()
    elif what == "classical":
        from .bending_classical import classical

        classical(cached)
    elif what == "elastica":
        from .bending_elastica import chain_run, elastica_run, shared_run

        cached("elastica", "shared", shared_run)
        cached("elastica", "pyelastica", elastica_run)
        cached("elastica", "chain", chain_run)
    elif what == "table":
        from .bending_tables import tables

        print("\n\n".join(tables(load()).values()))
    elif what == "docs":
        from .bending_tables import figure, write_docs

        write_docs(load(), ROOT / "docs")
        figure(load(), str(ROOT / "docs" / "img" / "bending-crack.png"))
    else:
            raise SystemExit(f"unknown part {what!r}: crack, classical, elastica, table or docs")


if __name__ == "__main__":
    main()
