"""Speed-up of ``sweep --simulate`` on 2 worker processes against 1, in one run.

    python benchmarks/bench_sweep_simulate.py            # N = 1600 (about 30 s)
    python benchmarks/bench_sweep_simulate.py --n 3200 --repeat 2   # about 3 minutes

The chains run with simulate's default integrator, RATTLE, whose step is compiled: about
0.6 s a kink at N = 1600, where the pool's start-up of 1 to 3 s weighs on the 2-worker
time, and about 2 s at N = 3200.

Runs ``stringsplice sweep --simulate --from 0 --to 1.2 --num 25 --n N --json`` with
--workers 1 and --workers 2, alternately, ``--repeat`` times each, checks that the rows are
identical, and prints the wall times, the speed-up (median of the pairs' ratios) and the
load average, since other processes on the machine take cores from the workers. A control
beside each pair, the same pure-Python busy loop on 1 process and on 2, shows what speed-up
the machine itself offered at that moment: if it is near 1, another load had the cores.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

EXE = Path(sys.executable).parent / "stringsplice"


def timed(n: int, workers: int) -> tuple[float, list[dict]]:
    args = [str(EXE), "sweep", "--simulate", "--from", "0", "--to", "1.2", "--num", "25",
            "--n", str(n), "--json", "--workers", str(workers)]
    start = time.perf_counter()
    r = subprocess.run(args, capture_output=True, text=True, check=True)
    return time.perf_counter() - start, json.loads(r.stdout)["rows"]


def _burn(n: int) -> int:
    total = 0
    for i in range(n):
        total += i * i
    return total


def control(n: int = 4_000_000) -> float:
    """The machine's own 2-process speed-up on 4 equal busy loops."""
    from concurrent.futures import ProcessPoolExecutor

    start = time.perf_counter()
    for _ in range(4):
        _burn(n)
    one = time.perf_counter() - start
    start = time.perf_counter()
    with ProcessPoolExecutor(2) as ex:
        list(ex.map(_burn, [n] * 4))
    return one / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1600)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    ratios = []
    print(f"load average (1, 5, 15 min) at the start: {_loads()}", flush=True)
    for i in range(args.repeat):
        load = os.getloadavg()[0]
        t1, rows1 = timed(args.n, 1)
        t2, rows2 = timed(args.n, 2)
        assert rows1 == rows2, "1 and 2 workers disagree"
        ratios.append(t1 / t2)
        print(f"run {i + 1}: N = {args.n}, 25 kinks: --workers 1 {t1:.1f} s, --workers 2 "
              f"{t2:.1f} s, speed-up {t1 / t2:.2f}x (load average before: {load:.2f}, "
              f"after: {os.getloadavg()[0]:.2f}, on {os.cpu_count()} cores; the machine's "
              f"own 2-process speed-up just then: {control():.2f}x)", flush=True)
    print(f"speed-up, median of {len(ratios)}: {statistics.median(ratios):.2f}x; rows "
          f"identical; load average (1, 5, 15 min) at the end: {_loads()}")


def _loads() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


if __name__ == "__main__":
    main()
