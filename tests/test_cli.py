"""The command line: output formats, values against the engine, every bad input, and the
installed executable (start-up imports, Ctrl-C)."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from importlib.metadata import version
from pathlib import Path
from typing import Any

import mpmath
import numpy as np
import pytest
from cli_support import ROOT, decimal_grid, files_in, invoke, run_exe, strict_json

import stringsplice as ss
from stringsplice.cli import sweep as sweep_module
from stringsplice.cli.sweep import grid
from stringsplice.io import atomic

CONSTANTS = ("kink", "c", "d2", "phi_e", "phi_b", "E", "phase_shift", "accel_prefactor",
             "half_window")


# ---------------------------------------------------------------------------- help, version


@pytest.mark.parametrize("command", [[], ["solve"], ["sweep"], ["plot"]])
def test_help_has_examples(command: list[str]) -> None:
    out = invoke(*command, "--help").output
    assert "Usage: stringsplice" in out
    assert "Examples:" in out


def test_version_matches_metadata() -> None:
    out = invoke("--version").output.strip()
    assert out == f"stringsplice {ss.__version__}"
    assert ss.__version__ == version("stringsplice")


# ---------------------------------------------------------------------------- solve


def test_solve_json_equals_engine() -> None:
    out = invoke("solve", "--kink", "0.44", "--json").stdout
    keys = list(json.loads(out, object_pairs_hook=lambda pairs: [k for k, _ in pairs]))
    assert keys == sorted(keys)
    data = strict_json(out)
    sol = ss.solve(0.44)
    for n in CONSTANTS:
        assert data[n] == float(getattr(sol, n)), n  # repr round-trip: exactly equal
    assert data["mu_tilde"] == 16 / 9 and data["length"] == 1.0 and data["mu"] == 1.0
    assert data["precision"] == "double"


def test_solve_fraction_kink_and_parameters() -> None:
    data = strict_json(invoke("solve", "--kink", "4/9", "--mu-tilde", "2", "--length",
                              "0.5", "--mu", "3", "--json").stdout)
    sol = ss.solve(4 / 9, ss.StringParams(3.0, 2.0, 0.5))
    assert data["kink"] == 4 / 9
    for n in CONSTANTS:
        assert data[n] == float(getattr(sol, n)), n
    assert (data["mu"], data["mu_tilde"], data["length"]) == (3.0, 2.0, 0.5)


@pytest.mark.parametrize("zero", ["-0", "-0.0", "-0/3"])
def test_negative_zero_kink_is_zero(zero: str) -> None:
    data = strict_json(invoke("solve", "--kink", zero, "--json").stdout)
    assert math.copysign(1.0, data["kink"]) == 1.0 and data["kink"] == 0.0
    assert math.copysign(1.0, data["c"]) == 1.0
    rows = strict_json(invoke("sweep", "--from", zero, "--to", "0", "--num", "2",
                              "--json").stdout)["rows"]
    assert all(math.copysign(1.0, r["kink"]) == 1.0 for r in rows)


def test_solve_json_says_what_was_written(tmp_path: Path) -> None:
    out = tmp_path / "j.h5"
    data = strict_json(invoke("solve", "--kink", "0", "--fields", "stress,splice", "-o", out,
                              "--frames", "3", "--points", "5", "--json").stdout)
    assert data["output"] == str(out) and data["scene"] == "sym"
    assert (data["frames"], data["points"]) == (3, 5)
    assert data["fields"] == ["sigma", "splice"]
    from stringsplice.io import read

    assert read(out).attrs["fields"] == ",".join(data["fields"])


def test_solve_help_names_the_kink_option() -> None:
    out = invoke("solve", "--help").output
    assert "for one kink (--kink)" in out and "one KINK" not in out


def test_solve_table_lists_every_constant() -> None:
    out = invoke("solve", "--kink", "0").stdout
    rows = {line.split()[0]: line.split()[1] for line in out.splitlines()[1:]}
    sol = ss.solve(0.0)
    for n in CONSTANTS:
        assert float(rows[n]) == float(getattr(sol, n)), n
    assert float(rows["d2"]) == 2.4 and float(rows["c"]) == 0.0


def test_solve_high_precision_digits(reference: dict) -> None:
    ref = next(r for r in reference["kinks"] if r["label"] == "0")
    data = strict_json(invoke("solve", "--kink", "0", "--precision", "high", "--digits", "35",
                              "--json").stdout)
    assert data["digits"] == 35 and data["precision"] == "high"
    for n in ("c", "d2", "phi_e", "phi_b", "E", "phase_shift"):
        assert isinstance(data[n], str), n
        with mpmath.workdps(60):
            got, want = mpmath.mpf(data[n]), mpmath.mpf(ref[n])
            assert abs(got - want) <= mpmath.mpf(10) ** -34 * max(1, abs(want)), n
    # N significant digits, trailing zeros kept
    mantissa = data["E"].replace("-", "").replace(".", "").lstrip("0")
    assert len(mantissa) == 35


def test_solve_high_precision_takes_the_written_kink() -> None:
    # near pi/2, c = 1.5 tan(kink) amplifies the kink's float64 rounding: the digits count
    data = strict_json(invoke("solve", "--kink", "1.5707963", "--precision", "high",
                              "--json").stdout)
    with mpmath.workdps(60):
        want = 1.5 * mpmath.tan(mpmath.mpf("1.5707963"))
        assert abs(mpmath.mpf(data["c"]) / want - 1) < mpmath.mpf(10) ** -35
    assert data["kink"].startswith("1.5707963000000000")


def test_solve_high_precision_takes_the_written_parameters() -> None:
    # T = L^(3/4) sqrt(mu_tilde/(c^2 + 1)) = 4/3 exactly for continuous tangents, L = 1 and
    # mu_tilde = 16/9: exact only if the default 16/9 is taken as the fraction
    data = strict_json(invoke("solve", "--kink", "0", "--precision", "high", "--json").stdout)
    assert data["half_window"] == "1." + "3" * 39
    with mpmath.workdps(60):
        d2 = mpmath.mpf(12) / 5
        want = 4 * d2 * mpmath.cbrt(mpmath.mpf(9) / 16) ** 2 / 9  # (4/9) mu d2 (1/mu~)^(2/3)
        assert abs(mpmath.mpf(data["accel_prefactor"]) / want - 1) < mpmath.mpf(10) ** -39
    # a typed fraction and a typed decimal, all their digits
    data = strict_json(invoke("solve", "--kink", "0", "--precision", "high", "--mu-tilde",
                              "1/3", "--length", "0.1", "--json").stdout)
    with mpmath.workdps(60):
        want = mpmath.mpf("0.1") ** mpmath.mpf(0.75) * mpmath.sqrt(mpmath.mpf(1) / 3)
        assert abs(mpmath.mpf(data["half_window"]) / want - 1) < mpmath.mpf(10) ** -39
    assert data["mu_tilde"] == 1 / 3 and data["length"] == 0.1  # the parameters: float64


@pytest.mark.parametrize("args,named", [
    (["--length", "1e308", "--mu-tilde", "1e308"], "'--mu-tilde' = 1e308, '--length' = 1e308"),
    (["--mu", "1e308", "--mu-tilde", "1e-308"], "'--mu' = 1e308, '--mu-tilde' = 1e-308"),
    (["--length", "1e308", "-o", "x.h5"], "'--length' = 1e308: too extreme: the scene's "
                                          "positions or fields overflow float64"),
    (["--length", "1e308", "--mu-tilde", "1e308", "--precision", "high", "-o", "x.h5"],
     "too extreme: T_half = 9.07106e+384 does not fit the file's float64"),
])
def test_parameters_float64_cannot_take(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        args: list[str], named: str) -> None:
    monkeypatch.chdir(tmp_path)
    r = invoke("solve", "--kink", "0.3", *args, "--json", ok=False)
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: ") and len(r.stderr.splitlines()) == 1, r.stderr
    assert named in r.stderr
    assert r.stdout == "" and files_in(tmp_path) == []


def test_huge_length_alone_is_fine_without_a_file() -> None:
    # T = L^(3/4) ... = 1.2e231 fits float64: a result, no warning, no null
    data = strict_json(invoke("solve", "--kink", "0.3", "--length", "1e308", "--json").stdout)
    assert data["half_window"] == float(ss.solve(0.3, ss.StringParams(length=1e308)).half_window)
    assert 1e231 < data["half_window"] < 1e232


# ---------------------------------------------------------------------------- sweep


def test_sweep_json_rows_and_minimum(reference: dict) -> None:
    data = strict_json(invoke("sweep", "--from", "0.1", "--to", "0.9", "--num", "9",
                              "--json").stdout)
    kinks = decimal_grid("0.1", "0.9", 9)
    sol = ss.solve(kinks)
    assert [r["kink"] for r in data["rows"]] == kinks.tolist()
    for n in ("c", "d2", "phi_e", "E"):
        assert [r[n] for r in data["rows"]] == getattr(sol, n).tolist(), n
    for row in data["rows"]:
        assert list(row) == sorted(row)
    m = data["minimum"]
    assert abs(m["kink"] - float(reference["error_minimum"]["kink"])) < 1e-10
    assert abs(m["E"] - float(reference["error_minimum"]["E"])) < 1e-15
    assert m["converged"] is True and m["in_range"] is True
    assert m["rtol"] == ss.DEFAULT_RTOL
    assert data["grid"] == {"from": 0.1, "to": 0.9, "num": 9}


def test_sweep_minimum_is_not_the_best_grid_point(reference: dict) -> None:
    data = strict_json(invoke("sweep", "--num", "4", "--json").stdout)
    best_grid = min(data["rows"], key=lambda r: r["E"])["kink"]
    ref = float(reference["error_minimum"]["kink"])
    assert abs(best_grid - ref) > 0.1
    assert abs(data["minimum"]["kink"] - ref) < 1e-10


def test_sweep_rtol_option() -> None:
    loose = strict_json(invoke("sweep", "--num", "2", "--rtol", "1e-6", "--json").stdout)
    assert loose["minimum"]["rtol"] == 1e-6
    assert abs(loose["minimum"]["kink"] - 0.328087523514567) < 1e-5


def test_sweep_csv_equals_engine() -> None:
    result = invoke("sweep", "--from", "0", "--to", "1.5", "--num", "31", "--csv")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert list(rows[0]) == ["kink", "c", "d2", "phi_e", "E"]
    kinks = decimal_grid("0", "1.5", 31)
    sol = ss.solve(kinks)
    assert [float(r["kink"]) for r in rows] == kinks.tolist()
    for n in ("c", "d2", "phi_e", "E"):
        assert [float(r[n]) for r in rows] == getattr(sol, n).tolist(), n
    assert "E is least" in result.stderr  # the minimum goes to stderr, not into the CSV


def test_sweep_high_precision_json() -> None:
    data = strict_json(invoke("sweep", "--num", "3", "--precision", "high", "--digits", "25",
                              "--json").stdout)
    sol = ss.solve(decimal_grid("0", "1.5", 3), precision="high", digits=25)
    for row, c in zip(data["rows"], sol.c, strict=True):
        assert row["c"] == mpmath.nstr(c, 25, strip_zeros=False)
    best = ss.error_minimum(precision="high", digits=25)
    assert data["minimum"]["kink"] == mpmath.nstr(best.kink, 25, strip_zeros=False)


def test_sweep_table() -> None:
    out = invoke("sweep", "--from", "0.3", "--to", "0.36", "--num", "7").stdout
    lines = out.splitlines()
    assert lines[0].split() == ["kink", "c", "d2", "phi_e", "E"]
    assert len(lines) == 1 + 7 + 1 and lines[-1].startswith("E is least")


def test_sweep_chunks_equal_one_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sweep_module.CHUNK, "double", 7)
    data = strict_json(invoke("sweep", "--num", "50", "--json").stdout)
    sol = ss.solve(decimal_grid("0", "1.5", 50))
    assert [r["E"] for r in data["rows"]] == sol.E.tolist()


@pytest.mark.parametrize("a,b,n", [("0", "1.5", 151), ("0.3", "0.36", 7), ("0.2", "0.2", 5),
                                   ("0", "1.5", 1), ("1e-12", "1.5707963267948963", 99_991),
                                   ("4/9", "1", 12)])
def test_grid_values_are_the_nearest_floats_to_the_decimal_grid(a: str, b: str,
                                                               n: int) -> None:
    """Each grid value, computed a chunk at a time, is the float64 nearest the exact
    a + k (b - a)/(n - 1) (Fraction -> float is correctly rounded): 0.33 is 0.33."""
    from fractions import Fraction

    from stringsplice.cli.types import NUMBER

    na, nb = NUMBER.convert(a, None, None), NUMBER.convert(b, None, None)
    parts = [grid(na, nb, n, i, min(i + 1000, n)) for i in range(0, n, 1000)]
    got = np.concatenate(parts)
    fa, fb = Fraction(a), Fraction(b)
    ks = range(n) if n < 2000 else [0, 1, 2, 33, n // 2, n - 2, n - 1]
    want = [float(fa) if n == 1 else float(fa + k * (fb - fa) / (n - 1)) for k in ks]
    assert got[list(ks)].tolist() == want
    if (a, b, n) == ("0", "1.5", 151):
        assert got[33] == 0.33 and repr(float(got[35])) == "0.35"


def test_grid_with_pi_falls_back_to_numpy() -> None:
    from stringsplice.cli.types import NUMBER

    a, b = NUMBER.convert("0", None, None), NUMBER.convert("pi/4", None, None)
    assert np.array_equal(grid(a, b, 9, 0, 9), np.linspace(0.0, np.pi / 4, 9))


def test_progress_bar_on_a_terminal_only_and_never_in_json(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sweep_module.CHUNK, "double", 10)
    monkeypatch.setattr(sweep_module, "_stderr_is_tty", lambda: True)
    shown = invoke("sweep", "--num", "100")
    # click draws the bar itself only on a real terminal; here it writes its label once
    assert shown.stderr.startswith("sweep")
    assert not shown.stdout.startswith("sweep") and "\r" not in shown.stdout
    quiet = invoke("sweep", "--num", "100", "--json")
    assert quiet.stderr == ""
    strict_json(quiet.stdout)
    monkeypatch.setattr(sweep_module, "_stderr_is_tty", lambda: False)
    assert invoke("sweep", "--num", "100").stderr == ""


def test_no_progress_bar_over_a_table_on_the_terminal(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    # both on one terminal, the bar's carriage returns garble the table
    monkeypatch.setitem(sweep_module.CHUNK, "double", 10)
    monkeypatch.setattr(sweep_module, "_stderr_is_tty", lambda: True)
    monkeypatch.setattr(sweep_module, "_stdout_is_tty", lambda: True)
    table = invoke("sweep", "--num", "100")
    assert table.stderr == "" and len(table.stdout.splitlines()) == 102
    # with -o only a summary line goes to stdout: the bar is drawn
    written = invoke("sweep", "--num", "100", "-o", tmp_path / "s.h5")
    assert written.stderr.startswith("sweep")
    # the table to a file or a pipe, the bar on the terminal
    monkeypatch.setattr(sweep_module, "_stdout_is_tty", lambda: False)
    assert invoke("sweep", "--num", "100").stderr.startswith("sweep")


# ---------------------------------------------------------------------------- bad inputs

NOT_HDF5 = "not-hdf5.h5"
FOREIGN = "foreign.h5"

BAD = [
    # (arguments, exit code, words the one-line message must contain)
    (["solve", "--kink", "1.6"], 2, "outside the valid range 0 <= kink < pi/2"),
    (["solve", "--kink", "-0.1"], 2, "outside the valid range"),
    (["solve", "--kink", "1.5707963267948966"], 2, "outside the valid range"),
    # what was typed, and what it rounds to (not a seemingly different number)
    (["solve", "--kink", "1.5707963267948965"], 2,
     "kink 1.5707963267948965 (as a float64, 1.5707963267948966) is outside"),
    (["solve", "--kink", "16/9"], 2, "kink 16/9 (as a float64, 1.7777777777777777) is "),
    (["solve", "--kink", "3"], 2, "kink 3 is outside"),
    (["sweep", "--to", "1.5707963267948965"], 2, "'--to': kink 1.5707963267948965 (as a"),
    (["solve", "--kink", "1.6", "--precision", "high"], 2, "kink 1.6 is outside"),
    (["solve", "--kink", "nan"], 2, "not a finite number"),
    (["solve", "--kink", "inf"], 2, "not a finite number"),
    (["solve", "--kink", "abc"], 2, "is not a number"),
    (["solve", "--kink", "1/0"], 2, "is not a number"),
    (["solve"], 2, "Missing option '--kink'"),
    (["solve", "--kink", "0", "--scene", "spin", "-o", "x.h5"], 2, "'spin' is not one of"),
    (["solve", "--kink", "0", "--mu-tilde", "0"], 2, "is not positive"),
    (["solve", "--kink", "0", "--length", "-1"], 2, "is not positive"),
    (["solve", "--kink", "0", "--mu", "nan"], 2, "not a finite number"),
    (["solve", "--kink", "0", "--frames", "0", "-o", "x.h5"], 2, "'--frames': 0 is not in"),
    (["solve", "--kink", "0", "--frames", "-3", "-o", "x.h5"], 2, "'--frames'"),
    (["solve", "--kink", "0", "--points", "1", "-o", "x.h5"], 2, "'--points': 1 is not in"),
    (["solve", "--kink", "0", "--fields", "sigma,foo", "-o", "x.h5"], 2, "unknown field 'foo'"),
    (["solve", "--kink", "0", "--frames", "5"], 2, "'--frames' shapes the output file"),
    # bounded counts (docs/cli.md says why): never a MemoryError or ValueError traceback
    (["solve", "--kink", "0", "--points", "1000000000", "-o", "x.h5"], 2,
     "'--points': 1000000000 is not in the range 2<=x<=1000000"),
    (["solve", "--kink", "0", "--frames", "100000000000000000000", "-o", "x.h5"], 2,
     "'--frames': 100000000000000000000 is not in the range 1<=x<=100000"),
    (["solve", "--kink", "0", "--frames", "1e20", "-o", "x.h5"], 2, "'--frames'"),
    (["solve", "--kink", "0", "--frames", "100000", "--points", "100000", "-o", "x.h5"], 2,
     "'--frames' x '--points' = 1e+10 values per field, more than 10^9"),
    (["sweep", "--num", "100000000000"], 2, "'--num': 100000000000 is not in the range"),
    (["solve", "--kink", "0", "--digits", "30"], 2, "needs --precision high"),
    (["solve", "--kink", "0", "--precision", "high", "--digits", "5"], 2, "'--digits'"),
    (["solve", "--kink", "0", "--precision", "quad"], 2, "'quad' is not one of"),
    (["solve", "--kink", "0", "-o", "missing-dir/x.h5"], 2, "does not exist"),
    (["solve", "--kink", "0", "-o", "."], 2, "is a directory"),
    (["sweep", "--num", "0"], 2, "'--num': 0 is not in"),
    (["sweep", "--num", "-5"], 2, "'--num'"),
    (["sweep", "--to", "1.6"], 2, "outside the valid range"),
    (["sweep", "--from", "-1"], 2, "outside the valid range"),
    (["sweep", "--from", "1", "--to", "0.5"], 2, "must not exceed --to"),
    (["sweep", "--rtol", "1e-20"], 2, "rtol must be a number from 4*eps"),
    (["sweep", "--rtol", "10"], 2, "to 0.001 (a looser one locates the kink to fewer"),
    (["sweep", "--rtol", "0"], 2, "is not positive"),
    (["sweep", "--json", "--csv"], 2, "exclusive"),
    (["sweep", "--precision", "high", "--rtol", "1e-12"], 2, "applies to --precision double"),
    (["sweep", "-o", "missing-dir/s.h5"], 2, "does not exist"),
    (["plot", "missing.h5"], 2, "does not exist"),
    (["plot", NOT_HDF5], 1, "is not an HDF5 file"),
    (["plot", FOREIGN], 1, "stringsplice did not write"),
    (["plot", "good.h5", "-o", "good.h5"], 2, "is a file"),  # (a missing one is made)
    (["plot", "good.h5", "-o", "good.h5/sub"], 2, "cannot be made"),
    (["plot", "good.h5", "--format", "bmp"], 2, "'bmp' is not one of"),
    (["plot", "good.h5", "--numbered"], 2, "'--numbered' numbers the composed figures"),
    (["plot", "good.h5", "--animate", "--fps", "0"], 2, "'--fps'"),
    (["plot", "good.h5", "--fps", "10"], 2,
     "'--fps' is the animation's frame rate: give --animate"),
    (["bogus"], 2, "No such command 'bogus'"),
]


@pytest.fixture
def inputs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working directory with a good solve file, a text file and a foreign HDF5 file."""
    import h5py

    monkeypatch.chdir(tmp_path)
    (tmp_path / NOT_HDF5).write_text("this is not HDF5\n")
    with h5py.File(tmp_path / FOREIGN, "w") as f:
        f["data"] = np.arange(3.0)
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "5", "-o", "good.h5")
    return tmp_path


@pytest.mark.parametrize("args,code,words", BAD, ids=[" ".join(b[0]) for b in BAD])
def test_bad_input(inputs: Path, args: list[str], code: int, words: str) -> None:
    before = files_in(inputs)
    result = invoke(*args, ok=False)
    assert result.exit_code == code, result.output
    # one line: no "Usage: ..." and "Try ... --help" before it, as click prints by default
    message = result.stderr.splitlines()
    assert len(message) == 1 and message[0].startswith("Error: "), result.stderr
    assert words in message[0]
    assert result.stdout == ""
    assert files_in(inputs) == before  # no file made, none changed


def test_bare_command_still_shows_the_help() -> None:
    r = invoke(ok=False)
    assert r.exit_code == 2 and "Usage: stringsplice" in r.output and "Commands:" in r.output


def test_broken_pipe_is_quiet(monkeypatch: pytest.MonkeyPatch) -> None:
    def closed(*args: Any) -> None:
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(sweep_module, "_emit_csv", closed)
    r = invoke("sweep", "--csv", ok=False)
    assert r.exit_code == 141 and r.stderr == ""


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX pipes")
@pytest.mark.parametrize("fmt", ["--csv", "--json"])
@pytest.mark.slow  # a 10^6 sweep; test_broken_pipe_is_quiet stays
def test_executable_broken_pipe(tmp_path: Path, fmt: str) -> None:
    # `stringsplice sweep --num 1000000 --csv | head -2`
    from cli_support import executable

    with subprocess.Popen([executable(), "sweep", "--num", "1000000", fmt], cwd=tmp_path,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        assert proc.stdout is not None and proc.stderr is not None
        proc.stdout.read(200)
        proc.stdout.close()
        err = proc.stderr.read().decode()
        assert proc.wait(timeout=60) == 141
    assert err == ""


def test_out_of_memory_is_one_line(inputs: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import stringsplice.io

    def read(path: object) -> None:
        raise MemoryError("Unable to allocate 12.0 GiB for an array with shape (1000000, "
                          "401, 4) and data type float64")

    monkeypatch.setattr(stringsplice.io, "read", read)
    r = invoke("plot", "good.h5", ok=False)
    assert r.exit_code == 1
    assert r.stderr == ("Error: out of memory: Unable to allocate 12.0 GiB for an array with "
                        "shape (1000000, 401, 4) and data type float64\n")


def test_existing_output_needs_force(tmp_path: Path) -> None:
    out = tmp_path / "s.h5"
    invoke("solve", "--kink", "0", "-o", out, "--frames", "3", "--points", "5")
    first = out.read_bytes()
    again = invoke("solve", "--kink", "0.4", "-o", out, "--frames", "3", "--points", "5",
                   ok=False)
    assert again.exit_code == 2 and "exists; pass --force" in again.stderr
    assert out.read_bytes() == first
    invoke("solve", "--kink", "0.4", "-o", out, "--frames", "3", "--points", "5", "--force")
    assert out.read_bytes() != first
    assert files_in(tmp_path) == ["s.h5"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="POSIX FIFOs")
@pytest.mark.parametrize("command", [["solve", "--kink", "0"], ["sweep", "--num", "3"]])
def test_force_never_replaces_a_fifo(tmp_path: Path, command: list[str]) -> None:
    fifo = tmp_path / "out.h5"
    os.mkfifo(fifo)
    for force in ([], ["--force"]):
        r = invoke(*command, "-o", fifo, *force, ok=False)
        assert r.exit_code == 2, r.output
        assert r.stderr.strip().endswith("exists and is not a regular file; stringsplice "
                                         "replaces only regular files")
        assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert files_in(tmp_path) == ["out.h5"]


@pytest.mark.slow
def test_force_never_replaces_a_symlink(tmp_path: Path) -> None:
    (tmp_path / "real.h5").write_bytes(b"old")
    link = tmp_path / "link.h5"
    link.symlink_to("real.h5")
    dangling = tmp_path / "dangling.h5"
    dangling.symlink_to("nowhere.h5")
    for target in (link, dangling):
        r = invoke("solve", "--kink", "0", "-o", target, "--force", ok=False)
        assert r.exit_code == 2
        assert "is a symbolic link" in r.stderr and "give the path of the file" in r.stderr
    assert link.is_symlink() and dangling.is_symlink()
    assert (tmp_path / "real.h5").read_bytes() == b"old"
    assert files_in(tmp_path) == ["dangling.h5", "link.h5", "real.h5"]
    # the figures of plot too
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "5", "-o", tmp_path / "k.h5")
    (tmp_path / "figs").mkdir()
    (tmp_path / "figs" / "k-snapshots.png").symlink_to(tmp_path / "real.h5")
    r = invoke("plot", tmp_path / "k.h5", "-o", tmp_path / "figs", "--force", ok=False)
    assert r.exit_code == 2 and "is a symbolic link" in r.stderr
    assert (tmp_path / "real.h5").read_bytes() == b"old"


def test_a_special_file_appearing_while_writing_is_not_replaced(tmp_path: Path) -> None:
    target = tmp_path / "a.h5"
    with pytest.raises(atomic.OutputPathError, match="symbolic link"):
        with atomic.atomic_path(target, force=True) as tmp:
            tmp.write_bytes(b"new")
            target.symlink_to(tmp_path / "elsewhere")
    assert target.is_symlink() and files_in(tmp_path) == ["a.h5"]


# ---------------------------------------------------------------------------- the executable


def test_executable_json_and_errors(tmp_path: Path) -> None:
    ok = run_exe("solve", "--kink", "0.44", "--json", cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert strict_json(ok.stdout)["c"] == float(ss.solve(0.44).c)
    bad = run_exe("solve", "--kink", "2", cwd=tmp_path)
    assert bad.returncode == 2
    assert "Traceback" not in bad.stderr
    assert bad.stderr.strip().splitlines()[-1].startswith("Error: Invalid value for '--kink'")
    (tmp_path / "x.h5").write_text("text")
    noth5 = run_exe("plot", "x.h5", cwd=tmp_path)
    assert noth5.returncode == 1 and "Traceback" not in noth5.stderr
    assert noth5.stderr.strip() == "Error: 'x.h5' is not an HDF5 file"


@pytest.mark.slow  # subprocess figures; .ci/run smoke-runs the install
def test_executable_writes_and_plots(tmp_path: Path) -> None:
    r = run_exe("solve", "--kink", "4/9", "-o", "k.h5", "--frames", "5", "--points", "50",
                cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    p = run_exe("plot", "k.h5", "-o", ".", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(p.stdout.split()) == ["k-snapshots.png", "k-stress-curvature.png"]


HEAVY = ("numpy", "h5py", "matplotlib", "scipy", "mpmath", "numba")


def _slow(*args: object) -> object:  # a process each: three stay in the default suite
    return pytest.param(*args, marks=pytest.mark.slow)


@pytest.mark.parametrize("args,allowed", [
    (["--help"], ()),
    _slow(["--version"], ()),
    _slow(["solve", "--help"], ()),
    (["solve", "--kink", "9"], ()),
    _slow(["solve", "--kink", "0", "-o", "missing-dir/x.h5"], ()),
    _slow(["sweep", "--to", "2"], ()),
    _slow(["plot", "missing.h5"], ()),
    (["solve", "--kink", "0.44", "--json"], ("numpy",)),
])
def test_start_up_imports_nothing_heavy(tmp_path: Path, args: list[str],
                                        allowed: tuple[str, ...]) -> None:
    code = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from stringsplice.cli.main import cli\n"
        f"CliRunner().invoke(cli, {args!r})\n"
        f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    loaded = set(filter(None, out.stdout.strip().split(",")))
    assert loaded <= set(allowed), loaded


@pytest.fixture
def interrupts() -> Iterator[None]:
    """The interrupt flag is process-wide: start and end each test without one."""
    atomic.clear_interrupts()
    yield
    atomic.clear_interrupts()


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 1)])
def test_sweep_stops_after_a_lost_interrupt(tmp_path: Path, interrupts: None,
                                            monkeypatch: pytest.MonkeyPatch,
                                            sig: int, code: int) -> None:
    # the signal's exception discarded (as in one of h5py's weakref callbacks): the flag
    # stops the sweep at the next chunk, with the interrupt's exit code and no file
    import stringsplice.splice

    monkeypatch.setitem(sweep_module.CHUNK, "double", 10)
    real = stringsplice.splice.solve
    calls = []

    def solve(*args: Any, **kwargs: Any) -> Any:
        calls.append(1)
        if len(calls) == 3:
            with contextlib.suppress(BaseException):
                atomic.on_signal(sig, None)
        return real(*args, **kwargs)

    monkeypatch.setattr(stringsplice.splice, "solve", solve)
    r = invoke("sweep", "--num", "100", "-o", tmp_path / "s.h5", ok=False)
    assert r.exit_code == code
    assert len(calls) == 3
    assert files_in(tmp_path) == []


def test_executable_reports_a_lost_interrupt(tmp_path: Path) -> None:
    # an interrupt lost after the last check: the work is done, but the exit code says so
    code = (
        "import contextlib, signal, sys\n"
        "from stringsplice.io import atomic\n"
        "from stringsplice.cli import main, solve\n"
        "real = solve.table\n"
        "def table(*a):\n"
        "    with contextlib.suppress(BaseException):\n"
        "        atomic.on_signal(signal.SIGTERM, None)\n"
        "    return real(*a)\n"
        "solve.table = table\n"
        "sys.argv = ['stringsplice', 'solve', '--kink', '0.44']\n"
        "main.main()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 143, out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 1), pytest.param(  # SIGTERM:
    signal.SIGTERM, 143, marks=pytest.mark.slow)])  # test_faults_signals's [15] stays
def test_interrupt_leaves_no_file(tmp_path: Path, sig: signal.Signals, code: int) -> None:
    # wherever the signal lands (in numpy, in h5py's callbacks, between chunks), the
    # outcome is the same: the interrupt's exit code, one line at most, no file
    from cli_support import executable

    proc = subprocess.Popen([executable(), "sweep", "--num", "100000000", "-o", "big.h5"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.monotonic() + 30
    while not any(n.endswith(".tmp") for n in files_in(tmp_path)):  # writing has begun
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the sweep never started writing"
        time.sleep(0.02)
    time.sleep(0.1)  # well inside the writing of chunks
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == code, err
    assert "Traceback" not in err and "Exception ignored" not in err
    assert err.strip() == ("Aborted!" if sig == signal.SIGINT else "")
    assert files_in(tmp_path) == []


def test_ci_runs_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Quickstart", 1)[1].split("```", 2)[1]
    commands = [ln for ln in block.splitlines()[1:] if ln.strip() and not ln.startswith("#")]
    assert len(commands) == 2
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1].strip() in ci.splitlines()


def test_json_never_holds_non_finite_values() -> None:
    # the largest float below pi/2: c and E are ~1e16 but finite; JSON stays strict
    k = math.nextafter(math.pi / 2, 0)
    data = strict_json(invoke("solve", "--kink", repr(k), "--json").stdout)
    assert all(math.isfinite(data[n]) for n in CONSTANTS)
    rows = strict_json(invoke("sweep", "--from", repr(k), "--to", repr(k), "--num", "1",
                              "--json").stdout)["rows"]
    assert math.isfinite(rows[0]["E"])


def test_files_record_the_command_line(tmp_path: Path) -> None:
    from stringsplice.io import read

    out = tmp_path / "a b.h5"
    invoke("solve", "--kink", "4/9", "--frames", "3", "--points", "5", "-o", out)
    assert read(out).attrs["command_line"] == (
        f"stringsplice solve --kink 4/9 --frames 3 --points 5 -o '{out}'")


def test_the_group_s_help_imports_no_command(tmp_path: Path) -> None:
    """``stringsplice --help`` lists the commands from cli/main.py's SHORT_HELP (each
    command's own short_help), importing none of their modules nor the declarations
    their options come from."""
    from stringsplice.cli.main import COMMANDS, SHORT_HELP, cli

    code = ("import sys\nfrom click.testing import CliRunner\n"
            "from stringsplice.cli.main import cli\n"
            "r = CliRunner().invoke(cli, ['--help'])\n"
            "print(sorted(m for m in sys.modules if m.startswith('stringsplice')))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60, check=True)
    assert "cli.simulate" not in out.stdout and "integrators" not in out.stdout, out.stdout
    assert set(SHORT_HELP) == set(COMMANDS)
    ctx = cli.make_context("stringsplice", ["--help"], resilient_parsing=True)
    for name in COMMANDS:
        command = cli.get_command(ctx, name)
        assert command is not None and command.short_help == SHORT_HELP[name], name
