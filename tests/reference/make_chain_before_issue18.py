"""Capture `simulate --json` and `sweep --simulate --json` numbers for kinks 0 and 4/9.

Run once, at commit 0586305 (before issue 18 turned the integrators into classes and the
chain options into one set), to write chain_before_issue18.json beside this script:

    python tests/reference/make_chain_before_issue18.py

tests/test_chain_numbers.py runs the same commands on the current code and compares every
number with a relative tolerance (rounding only). Timings (wall_time, cpu_time) and the
output path are left out: they are not results.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

#: The commands, as argument lists after ``stringsplice``: small N, so the test is quick.
COMMANDS: dict[str, list[str]] = {
    "simulate_kink_0": ["simulate", "--kink", "0", "--n", "40", "--frames", "11", "--json"],
    "simulate_kink_4/9": ["simulate", "--kink", "4/9", "--n", "40", "--frames", "11",
                          "--json"],
    "simulate_kink_4/9_dop853": ["simulate", "--kink", "4/9", "--n", "20", "--frames", "5",
                                 "--integrator", "dop853", "--rtol", "1e-6", "--atol", "1e-6",
                                 "--json"],
    "simulate_kink_4/9_graded_links": ["simulate", "--kink", "4/9", "--n", "40", "--frames",
                                       "11", "--grading", "0.5", "--start", "links",
                                       "--end-mass", "full", "--json"],
    "sweep_simulate_0_4/9": ["sweep", "--simulate", "--from", "0", "--to", "4/9", "--num", "2",
                             "--n", "20", "--frames", "11", "--workers", "1", "--json"],
}
#: Not results: timings.
DROPPED = ("wall_time", "cpu_time")
COMMIT = "0586305"


def run(args: list[str]) -> dict[str, object]:
    out = subprocess.run(["stringsplice", *args],
                         capture_output=True, text=True, check=True).stdout
    values = json.loads(out)
    for k in DROPPED:
        values.pop(k, None)
    return values


def main() -> None:
    data = {"commit": COMMIT, "commands": {k: {"args": a, "values": run(a)}
                                           for k, a in COMMANDS.items()}}
    path = Path(__file__).with_name("chain_before_issue18.json")
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
