"""Fault campaign over the commands' inputs (hypothesis): whatever the options, one line
on error, the right exit code, no traceback, no warning, no stray or clobbered file.

The default suite runs a few hundred examples in-process; the slow mark runs more."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from cli_support import files_in, invoke
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

NUMBERS = ["0", "-0", "1", "-1", "4/9", "1/0", "0/0", "1e-320", "5e-324", "1e-300", "1e-160",
           "1e-10", "1e308", "1.7976931348623157e308", "nan", "inf", "-inf", "1.5707963",
           "1.5707963267948966", "1.5707963267948963", "0.44", "1e5", "", " ", "0x10", "1_0",
           "abc", "9" * 400, "1" + "0" * 400 + "/3"]
#: Counts: bad ones, small ones, and ones just past a bound (a valid huge count is a long
#: run, not a fault: the bounds tests check those are refused or stated).
COUNTS = ["0", "1", "2", "3", "-1", "11", "2.5", "1e3", "100001", "1000001", "10000000000",
          "abc", "9" * 400]
SWEEP_COUNTS = [c for c in COUNTS if c not in ("100001", "1000001")]
SOLVE = {"--kink": NUMBERS, "--mu": NUMBERS, "--mu-tilde": NUMBERS, "--length": NUMBERS,
         "--frames": COUNTS[:9], "--points": COUNTS[:9], "--scene": ["sym", "pull", "x"],
         "--precision": ["double", "high"], "--digits": ["15", "14", "40", "100000", "x"],
         "--fields": ["all", "x", "splice", "", "nonsense"]}
SWEEP = {"--from": NUMBERS, "--to": NUMBERS, "--num": SWEEP_COUNTS, "--rtol": NUMBERS,
         "--precision": ["double", "high"], "--digits": ["15", "14", "40", "x"]}
SIMULATE = {"--kink": NUMBERS, "--n": ["0", "1", "2", "3", "10", "-5", "1000000", "x"],
            "--frames": ["0", "1", "2", "5", "1000000000", "-1"],
            "--rtol": ["1e-8", "1e-300", "0", "-1", "nan", "1e300", "1e-6"],
            "--atol": ["1e-8", "1e-300", "0", "-1", "nan", "1e300", "1e-6"],
            "--t0": NUMBERS[:12], "--t1": NUMBERS[:12], "--mu": NUMBERS[:12],
            "--length": NUMBERS[:12], "--scene": ["sym", "pull", "none"]}
COMMANDS = {"solve": SOLVE, "sweep": SWEEP, "simulate": SIMULATE}
#: What an error line must never contain.
LEAKS = re.compile(r"np\.float64\(|Traceback|Warning|\.~[0-9]+-|\.tmp\b")
#: The longest error line: values echoed are cut, not printed whole.
MAX_LINE = 600


@st.composite
def argv(draw: st.DrawFn, command: str) -> list[str]:
    options = COMMANDS[command]
    chosen = draw(st.lists(st.sampled_from(sorted(options)), max_size=5, unique=True))
    if command == "simulate":  # keep a valid run small: the cost is N^2
        chosen = [c for c in chosen if c != "--n"] + ["--n"]
    args = [command]
    for name in chosen:
        values = options[name]
        if command == "simulate" and name == "--n":
            values = ["0", "1", "2", "3", "-5", "1000000", "x"]
        args += [name, draw(st.sampled_from(values))]
    if command == "simulate" and "--frames" not in chosen:
        args += ["--frames", "3"]
    if command == "simulate" and "--kink" not in chosen:
        args += ["--kink", "0"]
    if draw(st.booleans()):
        args += ["-o", "old.h5"] + (["--force"] if draw(st.booleans()) else [])
    return args


def check_outcome(args: list[str], directory: Path) -> None:
    old = directory / "old.h5"
    old.write_bytes(b"old")
    before = os.getcwd()
    os.chdir(directory)
    try:
        r = invoke(*args, ok=False)  # fails on a traceback (any exception but SystemExit)
    finally:
        os.chdir(before)
    assert r.exit_code in (0, 1, 2), (args, r.exit_code, r.stderr)
    lines = r.stderr.splitlines()
    if r.exit_code:
        assert len(lines) == 1 and lines[0].startswith("Error: "), (args, r.stderr)
        assert len(lines[0]) <= MAX_LINE, (args, len(lines[0]))
        assert r.stdout == "", args
        assert old.read_bytes() == b"old", args  # never clobbered on failure
    assert not any(LEAKS.search(line) for line in lines), (args, r.stderr)
    if "--force" not in args:
        assert old.read_bytes() == b"old", args
    assert files_in(directory) == ["old.h5"], (args, files_in(directory))
    for p in directory.iterdir():
        p.unlink()


@pytest.mark.parametrize("command", sorted(COMMANDS))
@settings(max_examples=50, deadline=None,  # the slow stage's campaign draws 600
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_inputs_campaign(tmp_path: Path, command: str, data: st.DataObject) -> None:
    check_outcome(data.draw(argv(command)), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(COMMANDS))
@settings(max_examples=600, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_inputs_campaign_long(tmp_path: Path, command: str, data: st.DataObject) -> None:
    check_outcome(data.draw(argv(command)), tmp_path)
