"""Signals at random times, and repeated: never a segfault (exit 139), never a traceback,
never a partial or lost file. The old file survives any interrupted --force write."""

from __future__ import annotations

import random
import signal
from pathlib import Path

import pytest
from faults import during_startup, signal_run


def check(run: object, sig: int = signal.SIGINT) -> None:
    code, err, files = run.code, run.stderr, run.files  # type: ignore[attr-defined]
    assert code != 139 and code != -signal.SIGSEGV, run
    assert files == ["sw.h5"], run  # no temporary file left, the file never lost
    if during_startup(run, sig):
        return
    assert "Traceback" not in err and "Exception ignored" not in err, run
    assert files == ["sw.h5"], run  # no temporary file left, the file never lost
    if code != 0:
        assert code == (1 if sig == signal.SIGINT else 143), run
        # "wrote sw.h5" first when the signal came after the file was in place
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines in ([], ["Aborted!"], ["wrote sw.h5"], ["wrote sw.h5", "Aborted!"]), run


def old_or_whole(path: Path, num: int) -> None:
    """An interrupted --force write leaves the old file, or (a signal after the new file
    was put in place, docs/cli.md "Signals") the complete new one, never anything else."""
    if path.read_bytes() == b"old":
        return
    from stringsplice.io import read

    c = read(path)
    assert c.kind == "sweep" and c.groups["sweep"]["E"].size == num


@pytest.mark.slow  # the default suite under a minute (docs/testing.md)
def test_random_time_interrupts(tmp_path: Path) -> None:
    rng = random.Random(1)
    for _ in range(2):  # 200 in the slow stage
        run = signal_run(tmp_path, rng.uniform(0.1, 0.4), num=2_000_000)  # a 0.3-0.5 s run
        check(run)
        if run.code != 0:
            old_or_whole(tmp_path / "sw.h5", 2_000_000)


@pytest.mark.parametrize("sig", [  # SIGINT: test_cli's interrupt test
    pytest.param(signal.SIGINT, marks=pytest.mark.slow), signal.SIGTERM])
def test_repeated_signals(tmp_path: Path, sig: int) -> None:
    for delay in (0.0, 0.8):
        run = signal_run(tmp_path, delay, sig=sig, num=2_000_000, repeat=5)
        check(run, sig)


@pytest.mark.slow
def test_random_time_interrupts_long(tmp_path: Path) -> None:
    rng = random.Random(2)
    for _ in range(200):  # over the 5-million-kink sweep's 0.8 s (a later signal finds it gone)
        check(signal_run(tmp_path, rng.uniform(0.0, 1.0)))


def _forkserver_of(pgid: int) -> bool:
    """Is a multiprocessing forkserver running in process group ``pgid``?"""
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[2]) == pgid and \
                    b"forkserver" in (d / "cmdline").read_bytes():
                return True
        except (OSError, ValueError, IndexError):
            continue
    return False


def interrupt_worker_start_up(directory: Path, after: float) -> tuple[int, str]:
    """``sweep --simulate --workers 2``, Ctrl-C (SIGINT to the process group, as a terminal
    sends it) ``after`` seconds after its forkserver appears: while the server imports the
    simulation code and the first worker is forked."""
    import os
    import subprocess
    import time

    from cli_support import executable

    p = subprocess.Popen([executable(), "sweep", "--from", "0", "--to", "1.2", "--num", "8",
                          "--simulate", "--n", "30", "--frames", "11", "--workers", "2"],
                         cwd=directory, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while not _forkserver_of(p.pid) and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    time.sleep(after)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    return p.returncode, err


@pytest.mark.slow  # a worker pool each; test_repeated_signals stays
@pytest.mark.parametrize("after", [0.05, pytest.param(0.5, marks=pytest.mark.slow),
                                   pytest.param(1.0, marks=pytest.mark.slow),
                                   pytest.param(1.5, marks=pytest.mark.slow)])
def test_ctrl_c_while_the_workers_start(tmp_path: Path, after: float) -> None:
    """On 0586305 the forkserver printed a KeyboardInterrupt traceback from its imports,
    or a worker forked after the sweep had gone a FileNotFoundError one (4 runs in 10)."""
    code, err = interrupt_worker_start_up(tmp_path, after)
    assert "Traceback" not in err and "Exception" not in err, err
    if code == -signal.SIGINT:  # the run had ended: Python was finalizing, its handlers gone
        assert "sweep: 8/8 kinks" in err and "Aborted!" not in err, err
        return
    assert code in (0, 1), err
    if code == 1:  # progress lines of the kinks finished before the interrupt, then Aborted!
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines[-1:] == ["Aborted!"], err
        assert all(ln.startswith("sweep: ") for ln in lines[:-1]), err
