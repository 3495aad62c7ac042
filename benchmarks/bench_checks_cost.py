"""What the input bounds and checks cost a normal run: this tree against a baseline, in one run.

    python benchmarks/bench_checks_cost.py --baseline /path/to/baseline/venv/bin/stringsplice
    python benchmarks/bench_checks_cost.py --baseline ... --repeat 9

The baseline is another installation of stringsplice (for issue 21: a ``git worktree`` of
0586305 with its own venv, ``pip install -e .``). Two commands, each run ``--repeat`` times
on both executables, alternately (baseline, this, baseline, this, ...), so that a change of
load on the machine falls on both alike:

* ``solve --kink 4/9 --json``: start-up (click, the number parser, numpy) and one solve;
* ``sweep --num 1000000 -o FILE --force``: the sweep end to end, 10^6 kinks written to HDF5.

Prints each command's median wall time on both and the ratio this/baseline (median of the
pairs' ratios) with the spread of those ratios, and checks that both wrote the same JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = Path(sys.executable).parent / "stringsplice"


def timed(exe: str, args: list[str], cwd: str) -> tuple[float, str]:
    start = time.perf_counter()
    r = subprocess.run([exe, *args], capture_output=True, text=True, check=True, cwd=cwd)
    return time.perf_counter() - start, r.stdout


def compare(name: str, args: list[str], baseline: str, repeat: int, cwd: str) -> None:
    base_t, this_t, ratios = [], [], []
    outputs = set()
    for _ in range(repeat):
        tb, ob = timed(baseline, args, cwd)
        tt, ot = timed(str(EXE), args, cwd)
        base_t.append(tb)
        this_t.append(tt)
        ratios.append(tt / tb)
        if "--json" in args:
            outputs.add(json.dumps(json.loads(ob), sort_keys=True))
            outputs.add(json.dumps(json.loads(ot), sort_keys=True))
    same = "same output" if len(outputs) <= 1 else "OUTPUTS DIFFER"
    print(f"{name}: baseline {statistics.median(base_t):.3f} s, this "
          f"{statistics.median(this_t):.3f} s; ratio this/baseline "
          f"{statistics.median(ratios):.3f} (pairs from {min(ratios):.3f} to "
          f"{max(ratios):.3f}, {repeat} pairs; {same})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="the baseline's stringsplice")
    parser.add_argument("--repeat", type=int, default=5)
    opts = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        compare("solve --json start-up", ["solve", "--kink", "4/9", "--json"], opts.baseline,
                opts.repeat, tmp)
        compare("sweep --num 1000000", ["sweep", "--num", "1000000", "-o", "s.h5", "--force"],
                opts.baseline, opts.repeat, tmp)
    print(f"load average {os.getloadavg()[0]:.2f} (2 cores shared)")


if __name__ == "__main__":
    main()
