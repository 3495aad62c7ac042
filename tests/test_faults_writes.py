"""Concurrent writers, stale temporary files and long names (stringsplice/io/atomic.py):
of many writers without --force exactly one wins; with --force every file is whole; a
temporary file left by a killed process is removed by the next write; no message names
a temporary file."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from cli_support import executable, files_in, invoke
from faults import race

from stringsplice.io import atomic


@pytest.mark.slow  # the default suite under a minute (docs/testing.md)
def test_concurrent_writers_one_wins(tmp_path: Path) -> None:
    for trial in range(1):
        d = tmp_path / str(trial)
        d.mkdir()
        t = race(3, d)  # 6 races of 30 in the slow stage
        assert t.codes.count(0) == 1, t
        assert set(t.codes) == {0, 1} or set(t.codes) == {0, 1, 2}, t
        assert t.files == ["race.h5"], t  # no temporary file left
        assert t.file_kink == t.winner_kink  # the file is the winner's, whole
        for m in t.messages:
            assert m.count("\n") == 1 and m.startswith("Error: "), m
            assert ".tmp" not in m and ".~" not in m, m


@pytest.mark.slow
def test_concurrent_writers_one_wins_long(tmp_path: Path) -> None:
    for trial in range(6):  # 180 writers: 165 s of CPU for 20 trials kept the stage over 5 min
        d = tmp_path / str(trial)
        d.mkdir()
        t = race(30, d)
        assert t.codes.count(0) == 1 and t.files == ["race.h5"], t
        assert t.file_kink == t.winner_kink


@pytest.mark.slow  # 4 processes; test_concurrent_writers_one_wins stays
def test_forced_writers_leave_a_whole_file(tmp_path: Path) -> None:
    procs = [subprocess.Popen([executable(), "solve", "--kink", f"0.{i}", "-o", "f.h5",
                               "--force"], cwd=tmp_path, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for i in range(4)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0] * 4, outs
    assert files_in(tmp_path) == ["f.h5"]
    with h5py.File(tmp_path / "f.h5", "r") as f:  # whole: one writer's, readable
        assert float(f.attrs["kink"]) in [float(f"0.{i}") for i in range(4)]
        assert f["snapshots/x"].shape == (11, 401)


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporaries_are_removed(tmp_path: Path) -> None:
    dead = tmp_path / f".a.h5.~{_dead_pid()}-0123456789ab.tmp"
    dead_gif = tmp_path / f".m.gif.~{_dead_pid()}-0123456789ab.tmp.gif"
    live = tmp_path / f".b.h5.~{os.getpid()}-0123456789ab.tmp"
    other = tmp_path / ".notours.tmp"
    for p in (dead, dead_gif, live, other):
        p.write_bytes(b"x" * 100)
    invoke("solve", "--kink", "0.3", "-o", tmp_path / "c.h5")
    assert files_in(tmp_path) == sorted([live.name, other.name, "c.h5"])


def test_long_names_never_show_the_temporary_name(tmp_path: Path) -> None:
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    ok = tmp_path / ("n" * (limit - 3) + ".h5")  # legal, but its temporary name would not be
    r = invoke("solve", "--kink", "0.3", "-o", ok)
    assert files_in(tmp_path) == [ok.name], r.stderr
    too_long = tmp_path / ("n" * limit + ".h5")
    r = invoke("solve", "--kink", "0.3", "-o", too_long, ok=False)
    assert r.exit_code == 2 and f"longer than the {limit} bytes" in r.stderr
    assert ".~" not in r.stderr and r.stderr.count("\n") == 1
    assert files_in(tmp_path) == [ok.name]


def test_a_name_taken_while_writing_is_refused(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "a.h5"
    with pytest.raises(atomic.OutputPathError, match="appeared while"):
        with atomic.atomic_path(target) as tmp:
            tmp.write_bytes(b"mine")
            target.write_bytes(b"theirs")
    assert target.read_bytes() == b"theirs"
    assert files_in(tmp_path) == ["a.h5"]


@pytest.mark.parametrize("name", ["newdir/", "out.h5/"])
def test_an_output_ending_in_a_slash_is_refused(tmp_path: Path, name: str) -> None:
    # it created a regular file named newdir (or out.h5)
    r = invoke("solve", "--kink", "0.3", "-o", f"{tmp_path}/{name}", ok=False)
    assert r.exit_code == 2 and "ends in '/'" in r.stderr and len(r.stderr.splitlines()) == 1
    assert files_in(tmp_path) == []


def test_a_long_output_name_has_a_sidecar_name_that_fits(tmp_path: Path) -> None:
    from stringsplice.io import partial

    long = tmp_path / ("a" * 250 + ".h5")  # legal: 253 bytes
    atomic.check_output_path(long)
    side, lock = partial.sidecar_path(long), partial.lock_path(long)
    assert len(os.fsencode(lock.name)) <= 255 and side.parent == tmp_path
    assert partial.sidecar_path(long) == side  # the same on a rerun, so it resumes
    assert partial.sidecar_path(tmp_path / ("b" * 250 + ".h5")) != side
    assert partial.sidecar_path(tmp_path / "p.h5").name == ".p.h5.partial"  # as before
    lock.write_text("")  # the file system takes the name
    side.write_text("")


@pytest.mark.slow
def test_plot_checks_every_output_before_writing_any(tmp_path: Path) -> None:
    a = tmp_path / "a.h5"
    invoke("solve", "--kink", "0.3", "--points", "21", "-o", a)
    out = tmp_path / "figs"
    out.mkdir()
    other = tmp_path / "x"
    other.mkdir()
    (other / "a.h5").write_bytes(a.read_bytes())
    for second in (a, other / "a.h5"):  # it wrote a's figures, then failed on "exists"
        r = invoke("plot", a, second, "-o", out, ok=False)
        assert r.exit_code == 2 and "would both be drawn as" in r.stderr, r.stderr
        assert len(r.stderr.splitlines()) == 1 and files_in(out) == []


@pytest.mark.slow  # draws; the check before drawing stays
def test_plot_warns_of_a_figure_from_another_scene(tmp_path: Path) -> None:
    a = tmp_path / "a.h5"
    invoke("solve", "--kink", "0.3", "--points", "21", "-o", a)  # scene sym
    r = invoke("plot", a, "--figure", "figure3", "-o", tmp_path)
    warnings = [line for line in r.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "'pull' scene" in warnings[0] and "'sym'" in warnings[0]
