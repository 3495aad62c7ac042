"""What issue 27 costs a plain run (no --refine, no --accuracy): this tree against a
baseline, in one run.

    python benchmarks/bench_default_path.py --baseline /path/to/baseline/venv/bin/stringsplice

The baseline is another installation of stringsplice (for issue 27: ``git archive 4515712``
unpacked with its own venv, ``pip install .``); run this script with the python of a venv
where this tree is installed the same way (``pip install .``, not editable: the strict
editable install's import hooks cost about 0.05 s of start-up on their own). Each command
runs ``--repeat`` times on both executables, alternately, so that a change of load falls
on both alike, and is timed by its CPU time (user + system); a plain run still runs one
chain and adds only the measures (the frame-averaged acceleration error, the influence
extents: O(frames x N), against the chain's O(N^2)). Prints each command's median CPU time
on both and the ratio this/baseline (median of the pairs' ratios, with their
spread), and the measures both agree on.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

EXE = Path(sys.executable).parent / "stringsplice"
#: Unchanged by issue 27 (the E analogue and t0's meaning changed on purpose).
SAME = ("deviation_at_zero", "max_deviation", "final_deviation", "nsteps", "n")


def timed(exe: str, args: list[str], cwd: str) -> tuple[float, dict]:
    """The child's CPU time (user + system: less at the mercy of the shared machine's load
    than its wall time) and its JSON."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run([exe, *args], capture_output=True, text=True, check=True, cwd=cwd)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, json.loads(r.stdout)


def compare(name: str, args: list[str], baseline: str, repeat: int, cwd: str) -> None:
    base_t, this_t, ratios = [], [], []
    for _ in range(repeat):
        tb, ob = timed(baseline, args, cwd)
        tt, ot = timed(str(EXE), args, cwd)
        base_t.append(tb)
        this_t.append(tt)
        ratios.append(tt / tb)
    same = all(ob[k] == ot[k] for k in SAME)
    print(f"{name}: CPU time, baseline {statistics.median(base_t):.3f} s, this "
          f"{statistics.median(this_t):.3f} s; ratio this/baseline "
          f"{statistics.median(ratios):.3f} (pairs from {min(ratios):.3f} to "
          f"{max(ratios):.3f}, {repeat} pairs; {', '.join(SAME)} "
          f"{'the same' if same else 'DIFFER'})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="the baseline's stringsplice")
    parser.add_argument("--repeat", type=int, default=5)
    opts = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        compare("simulate --kink 4/9 --json", ["simulate", "--kink", "4/9", "--json"],
                opts.baseline, opts.repeat, tmp)
        compare("simulate --kink 0 --n 1600 --json",
                ["simulate", "--kink", "0", "--n", "1600", "--json"], opts.baseline,
                opts.repeat, tmp)
    print(f"load average {os.getloadavg()[0]:.2f} (2 cores shared)")


if __name__ == "__main__":
    main()
