"""Every input bounded before any work: the cases that once ran until memory or patience
ran out are refused at once (well under a second of work past start-up), in one line that
names the option or key and the bound."""

from __future__ import annotations

import resource
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import files_in, invoke, run_exe

#: CPU seconds (user + system) of the refusing process: start-up (Python, click, numpy) takes
#: 0.15 to 0.3 s here, and each case refused runs for minutes or exhausts memory when it is
#: not. CPU, not wall time: other processes on the machine stretch the wall time (2.7 s
#: once under a load of 9 on 2 cores), not the work done.
LIMIT_S = 2.0


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def refused(args: list[str], cwd: Path, *words: str, code: int = 2) -> str:
    start = _children_cpu()
    r = run_exe(*args, cwd=cwd, timeout=30)
    elapsed = _children_cpu() - start
    assert r.returncode == code, (args, r.stderr)
    assert elapsed < LIMIT_S, (args, elapsed)
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert r.stdout == ""
    return lines[0]


@pytest.mark.parametrize("args,words", [
    (["simulate", "--kink", "0", "--frames", "1000000000"], ["'--frames'", "10^5"]),
    (["simulate", "--kink", "0", "--integrator", "dop853", "--atol", "1e-300"],
     ["'--atol'", "1e-14"]),
    (["simulate", "--kink", "0", "--integrator", "dop853", "--rtol", "1e-300"],
     ["'--rtol'", "100*eps"]),
    (["simulate", "--kink", "0", "--n", "1000000"], ["'--n'", "10^4"]),
    (["simulate", "--kink", "0", "--n", "10000", "--frames", "10000"],
     ["frames", "10^7"]),
    (["simulate", "--kink", "0", "--length", "1e-300"], ["'--length'", "1e-6"]),
    (["sweep", "--precision", "high", "--num", "1000000000"], ["'--num'", "10^6"]),
])
def test_unbounded_options_are_refused(tmp_path: Path, args: list[str],
                                       words: list[str]) -> None:
    refused(args, tmp_path, *words)
    assert files_in(tmp_path) == []


def test_config_files_are_bounded(tmp_path: Path) -> None:
    refused(["solve", "--config", "/dev/zero"], tmp_path, "/dev/zero", "not a regular file")
    big = tmp_path / "big.toml"
    big.write_text('kink = "' + "1" * (2 << 20) + '"\n')
    refused(["solve", "--config", str(big)], tmp_path, "big.toml", "1 MiB")
    # a long value under the size limit is echoed cut, not whole
    long = tmp_path / "long.toml"
    long.write_text('kink = "' + "x" * 100_000 + '"\n')
    line = refused(["solve", "--config", str(long)], tmp_path, "key 'kink'")
    assert len(line) < 300


def _long_solve_file(src: Path, path: Path, frames: int) -> None:
    """A legal solve file of ``frames`` snapshots at 2 points (as `solve --frames N
    --points 2` writes, without the minute that takes)."""
    shutil.copyfile(src, path)
    with h5py.File(path, "r+") as f:
        g = f["snapshots"]
        T = float(f.attrs["half_window"])
        t = np.linspace(-T, T, frames)
        for name in list(g):
            del g[name]
        g["t"], g["s"] = t, np.array([0.0, 1.0])
        g["s_m"] = np.ones(frames)
        g["x"], g["y"] = np.zeros((frames, 2)), np.zeros((frames, 2))
        f.attrs["frames"] = frames


def test_animate_is_bounded(tmp_path: Path) -> None:
    src = tmp_path / "s.h5"
    invoke("solve", "--kink", "0.3", "--frames", "3", "--points", "2", "--fields",
           "snapshots,splice", "-o", src)
    big = tmp_path / "big.h5"
    _long_solve_file(src, big, 100_000)
    refused(["plot", str(big), "--animate", "-o", str(tmp_path)], tmp_path, "--animate",
            "1000", "100000")
    assert files_in(tmp_path) == ["big.h5", "s.h5"]


def test_a_tiny_kink_is_written(tmp_path: Path) -> None:
    # it solves (c = 7.4e-324) and its fields hold inf beside the singularity, as at kink 0
    r = invoke("solve", "--kink", "5e-324", "--fields", "all", "-o", tmp_path / "t.h5")
    assert r.stderr == f"wrote {tmp_path / 't.h5'}\n"


def test_parameters_not_given_are_not_blamed_on_a_config(tmp_path: Path) -> None:
    r = invoke("solve", "--kink", "0", "--mu-tilde", "5e-324", "-o", tmp_path / "t.h5",
               ok=False)
    assert r.exit_code == 2 and r.stderr.startswith("Error: '--mu-tilde' = 5e-324: too extreme")
    assert "config key" not in r.stderr


# ------------------------------------------------ no non-finite numbers where finite ones are due


@pytest.mark.parametrize("args,words", [
    # kappa ~ 1/L: the string's scale does not fit float64 (it wrote inf into kappa)
    (["solve", "--kink", "0.3", "--length", "1e-308", "--fields", "curvature"],
     ["'--length' = 1e-308", "too extreme", "overflow float64"]),
    # sigma ~ |t|^(-3/2) at t = 1e-300 T (it wrote inf sigma and NaN a_y, with a warning)
    (["solve", "--model", "straight", "--kink", "0.3", "--times", "1e-300"],
     ["'--times' = 1e-300", "too extreme", "sigma"]),
    (["solve", "--model", "straight", "--kink", "0.3", "--times", "1e-300,0.5", "--fields",
      "acceleration"], ["'--times' = 1e-300,0.5", "ax at s = L"]),
])
def test_non_finite_output_is_refused_before_writing(tmp_path: Path, args: list[str],
                                                     words: list[str]) -> None:
    r = invoke(*args, "-o", tmp_path / "out.h5", ok=False)
    assert r.exit_code == 2, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert files_in(tmp_path) == []


@pytest.mark.parametrize("option,value", [("--c2", "1e-300"), ("--c2", "1e300"),
                                          ("--length", "1e300"), ("--mu", "1e300")])
def test_appendix_b_extremes_are_usage_errors(tmp_path: Path, option: str, value: str) -> None:
    # T = (mu L / c2)^2 raised OverflowError (a traceback) or came out 0
    for out in ([], ["-o", tmp_path / "s.h5"]):
        r = invoke("solve", "--model", "straight", "--kink", "0.3", option, value, "--json",
                   *out, ok=False)
        assert r.exit_code == 2, r.stderr
        assert r.stderr.startswith(f"Error: '{option}' = {value}: too extreme: the window T")
        assert r.stdout == "" and files_in(tmp_path) == []


def test_appendix_b_engine_at_its_extremes() -> None:
    import stringsplice as ss

    with pytest.raises(ss.ParameterError, match="window T"):
        ss.StraightSplice(c2=1e-300)
    m = ss.StraightSplice(c2=1.0, kink=0.3)
    with np.errstate(over="ignore"):  # sigma and a beyond float64 at t = 1e-300: inf
        f = m.evaluate(np.array([0.5]), np.array([1e-300]), ("ax", "ay", "sigma"))
    assert not any(np.isnan(v).any() for v in f.values())  # inf * 0 was NaN


def test_sweep_rtol_is_bounded() -> None:
    r = invoke("sweep", "--rtol", "10", "--num", "3", ok=False)  # it was taken
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.startswith("Error: Invalid value for '--rtol': rtol must be a number from "
                               "4*eps") and "to 0.001" in r.stderr


def test_config_strings_boms_and_signs(tmp_path: Path) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_bytes(b"\xef\xbb\xbfkink = 0.3\n")  # a BOM: "Invalid statement" before
    assert invoke("solve", "--config", cfg, "--json").stdout.startswith("{")
    data = tmp_path / "d.csv"
    data.write_text("t,s,x,y\n")
    cfg.write_text('kink = 0.3\ngroup = "run1"\n')  # "must be text, got 'run1'" before
    r = invoke("compare", data, "--config", cfg, ok=False)
    assert "key 'group'" not in r.stderr, r.stderr
    cfg.write_text("kink = 0.3\ngroup = 5\n")
    r = invoke("compare", data, "--config", cfg, ok=False)
    assert r.exit_code == 2 and "key 'group' must be a string (in quotes), got 5" in r.stderr


def test_a_deeply_nested_config_is_one_line(tmp_path: Path) -> None:
    # tomllib recurses: a 1 KB file of nested arrays raised RecursionError (a traceback of
    # about 3000 lines) in every command that reads --config (found by an outside check)
    cfg = tmp_path / "deep.toml"
    cfg.write_text("a = " + "[" * 500 + "]" * 500 + "\n")
    r = invoke("solve", "--config", cfg, ok=False)
    assert r.exit_code == 2 and "nested too deeply" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1


def test_messages_write_plain_numbers(tmp_path: Path) -> None:
    # numpy 2 writes its scalars as np.float64(0.2); the CLI tidied its own errors, but the
    # library's messages (and the lines not tidied) carried them
    from stringsplice.errors import DataError, plain
    from stringsplice.io.external import read_motion

    assert [plain(v) for v in (np.float64(0.1), np.int64(3), 0.5, 7)] == ["0.1", "3", "0.5", "7"]
    path = tmp_path / "dec.h5"
    with h5py.File(path, "w") as f:
        f["t"], f["s"] = np.array([0.2, 0.1]), np.linspace(0, 1, 5)
        f["x"], f["y"] = np.zeros((2, 5)), np.zeros((2, 5))
    with pytest.raises(DataError) as e:
        read_motion(path)
    assert str(e.value).endswith("t must increase strictly, but t[0] = 0.2 >= t[1] = 0.1")
