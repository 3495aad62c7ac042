"""The command line end to end, in subprocesses: start-up against importing numpy and
click, a sweep of 10^6 kinks to HDF5, and solve -o against points x frames."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass

import numpy as np

from .baseline import naive_sweep
from .timing import once

BASELINE = (sys.executable, "-c", "import numpy, click")


@dataclass(frozen=True)
class StartUp:
    """Median wall time of ``command`` and the median of its ratio to BASELINE, the two
    run alternately (both see the same machine)."""

    command: str
    seconds: float
    ratio: float


@dataclass(frozen=True)
class SweepEndToEnd:
    """``sweep --num kinks -o f.h5`` against the naive loop at its rate on 20,000 kinks."""

    kinks: int
    seconds: float
    naive_seconds_per_kink: float
    naive_seconds: float
    slowdown: float


@dataclass(frozen=True)
class SolveFile:
    """``solve --kink 0.44 -o f.h5`` (default fields): best of 2, and the file's size."""

    points: int
    frames: int
    seconds: float
    megabytes: float
    bytes_per_point: float


def executable() -> str | None:
    """The ``stringsplice`` beside this Python (its venv), else the one on PATH."""
    beside = os.path.join(os.path.dirname(sys.executable), "stringsplice")
    return beside if os.path.exists(beside) else shutil.which("stringsplice")


def _run(args: list[str] | tuple[str, ...]) -> float:
    return once(lambda: subprocess.run(args, check=True, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL))


def start_up(exe: str, n: int = 15) -> list[StartUp]:
    """The baseline itself, ``--help`` and ``solve --kink 0.44 --json``."""
    base = float(np.median([_run(BASELINE) for _ in range(n)]))
    out = [StartUp('python -c "import numpy, click"', base, 1.0)]
    for args in (["--help"], ["solve", "--kink", "0.44", "--json"]):
        times, ratios = [], []
        for _ in range(n):
            tb, tc = _run(BASELINE), _run([exe, *args])
            times.append(tc)
            ratios.append(tc / tb)
        out.append(StartUp(" ".join(["stringsplice", *args]), float(np.median(times)),
                           float(np.median(ratios))))
    return out


def sweep_end_to_end(exe: str, n: int) -> SweepEndToEnd:
    """Process start, solve, E minimum and HDF5 write of n kinks."""
    with tempfile.TemporaryDirectory() as d:
        ts = _run([exe, "sweep", "--num", str(n), "-o", os.path.join(d, "f.h5")])
    k = np.linspace(0, math.pi / 2, 20_000, endpoint=False)
    per = once(lambda: naive_sweep(k)) / k.size
    return SweepEndToEnd(n, ts, per, per * n, per * n / ts)


def solve_files(exe: str) -> list[SolveFile]:
    """Wall time and file size of solve -o on growing grids."""
    out = []
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "g.h5")
        for pts, frm in ((201, 11), (2001, 11), (2001, 101), (10001, 101), (10001, 1001)):
            tw = min(_run([exe, "solve", "--kink", "0.44", "--points", str(pts), "--frames",
                           str(frm), "-o", path, "--force"]) for _ in range(2))
            size = os.path.getsize(path)
            out.append(SolveFile(pts, frm, tw, size / 1e6, size / (pts * frm)))
    return out
