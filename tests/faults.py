"""The fault campaigns (not a test module): concurrent writers, random-time signals.

The suite runs small versions (tests/test_faults_*.py) and, marked slow, the full ones;
run them by hand with ``python tests/faults.py race 30 20`` or
``python tests/faults.py signals 300``, which print what they found.
"""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from cli_support import executable  # noqa: E402


@dataclass
class RaceTrial:
    """One trial: exit codes, the stderr lines of the losers, and what is left."""

    codes: list[int]
    messages: list[str]
    files: list[str]
    winner_kink: float | None = None
    file_kink: float | None = None


def race(writers: int, directory: Path) -> RaceTrial:
    """``writers`` concurrent ``solve --kink 0.0$i -o race.h5`` without --force."""
    procs = [subprocess.Popen([executable(), "solve", "--kink", f"0.0{i}", "--json", "-o",
                               "race.h5"], cwd=directory, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
             for i in range(writers)]
    outs = [p.communicate(timeout=300) for p in procs]
    trial = RaceTrial([p.returncode for p in procs], [], sorted(os.listdir(directory)))
    import json

    import h5py

    for (out, err), p in zip(outs, procs, strict=True):
        if p.returncode == 0:
            trial.winner_kink = json.loads(out)["kink"]
        else:
            trial.messages.append(err)
    if (directory / "race.h5").exists():
        with h5py.File(directory / "race.h5", "r") as f:
            trial.file_kink = float(f.attrs["kink"])
    return trial


@dataclass
class SignalRun:
    code: int
    stderr: str
    files: list[str]
    delay: float


@dataclass
class SignalCampaign:
    runs: list[SignalRun] = field(default_factory=list)

    def codes(self) -> dict[int, int]:
        out: dict[int, int] = {}
        for r in self.runs:
            out[r.code] = out.get(r.code, 0) + 1
        return out


#: Python's own start-up stages, each of which a KeyboardInterrupt can fail fatally
#: ("Fatal Python error: init_import_site: ...", "... init_sys_streams: ...")
PYTHON_STARTUP = "Fatal Python error: init_"
#: ... or, later in Python's start-up, while it sets up __main__ (seen under heavy load)
MAIN_LOADER = "python: failed to set __main__.__loader__"
#: ... or in the entry script's first imports, before stringsplice.cli.main installs
#: on_signal: Python's default handler raises KeyboardInterrupt inside the import system's
#: module-lock callback, which Python discards ("Exception ignored in: <function
#: _get_module_lock.<locals>.cb"), and the run goes on (seen once in 200 under CI's load)
LOCK_CALLBACK = "Exception ignored in: <function _get_module_lock"


def during_startup(run: object, sig: int) -> bool:
    """The signal came before stringsplice's handler was installed (Python starting, the
    entry script's first imports): Python's default action, killed by the signal or a
    KeyboardInterrupt raised while Python itself initializes, never by our handler
    (``on_signal``)."""
    code, err = run.code, run.stderr  # type: ignore[attr-defined]
    return ((code == -sig or PYTHON_STARTUP in err or MAIN_LOADER in err
             or LOCK_CALLBACK in err) and "on_signal" not in err)


def signal_run(directory: Path, delay: float, sig: int = signal.SIGINT,
               num: int = 5_000_000, repeat: int = 1) -> SignalRun:
    """``sweep --num NUM -o sw.h5 --force`` over an existing sw.h5, ``sig`` sent after
    ``delay`` seconds (``repeat`` times, 5 ms apart)."""
    old = directory / "sw.h5"
    if not old.exists():
        old.write_bytes(b"old")
    p = subprocess.Popen([executable(), "sweep", "--num", str(num), "-o", "sw.h5",
                          "--force"], cwd=directory, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    with contextlib.suppress(subprocess.TimeoutExpired):
        p.wait(timeout=delay)  # a run over before the delay: nothing left to interrupt
    for _ in range(repeat):
        if p.poll() is not None:
            break
        p.send_signal(sig)
        time.sleep(0.005)
    _, err = p.communicate(timeout=120)
    files = sorted(os.listdir(directory))
    run = SignalRun(p.returncode, err, files, delay)
    if p.returncode == 0:  # finished before the signal: the next run replaces it again
        old.write_bytes(b"old")
    return run


def signals(n: int, seed: int = 0, span: float = 2.5, repeat: int = 1) -> SignalCampaign:
    rng = random.Random(seed)
    camp = SignalCampaign()
    with tempfile.TemporaryDirectory() as d:
        for _ in range(n):
            camp.runs.append(signal_run(Path(d), rng.uniform(0, span), repeat=repeat))
    return camp


#: The cases that once ran until memory or patience ran out.
UNBOUNDED = [
    ["solve", "--config", "/dev/zero"],
    ["simulate", "--kink", "0", "--frames", "1000000000"],
    ["simulate", "--kink", "0", "--atol", "1e-300"],
    ["simulate", "--kink", "0", "--n", "1000000"],
    ["sweep", "--precision", "high", "--num", "1000000000"],
]


def bounds() -> None:
    """Time each unbounded case's refusal, start-up included."""
    with tempfile.TemporaryDirectory() as d:
        for args in UNBOUNDED:
            start = time.perf_counter()
            r = subprocess.run([executable(), *args], cwd=d, capture_output=True, text=True,
                               timeout=60)
            print(f"{time.perf_counter() - start:5.2f} s  exit {r.returncode}  "
                  f"{' '.join(args)}: {r.stderr.strip()[:150]}")


def main() -> None:
    what = sys.argv[1]
    if what == "bounds":
        bounds()
        return
    if what == "race":
        writers, trials = int(sys.argv[2]), int(sys.argv[3])
        wins = []
        for _ in range(trials):
            with tempfile.TemporaryDirectory() as d:
                t = race(writers, Path(d))
                wins.append(t.codes.count(0))
                print(f"successes {t.codes.count(0)}, codes {sorted(set(t.codes))}, "
                      f"left {t.files}, winner {t.winner_kink} file {t.file_kink}",
                      flush=True)
        print(f"{trials} trials x {writers} writers: successes per trial {sorted(set(wins))}")
    elif what == "signals":
        n = int(sys.argv[2])
        repeat = int(sys.argv[3]) if len(sys.argv) > 3 else 1
        camp = signals(n, repeat=repeat)
        # before our handler was installed (Python starting): Python's default action
        startup = [r for r in camp.runs if during_startup(r, signal.SIGINT)]
        bad = [r for r in camp.runs if r not in startup and (
            "Traceback" in r.stderr or r.code == 139 or r.files != ["sw.h5"])]
        print(f"signal while Python itself started (its default action): {len(startup)}")
        print(f"{n} SIGINTs (x{repeat}): exit codes {camp.codes()}; bad runs {len(bad)}")
        for r in bad[:10]:
            print(r)


if __name__ == "__main__":
    main()
