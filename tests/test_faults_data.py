"""``compare DATA`` (and ``plot FILE``) against hostile inputs (stringsplice/io/external.py,
io/reader.py, io/inputs.py): every input checked for what it is before it is opened (a
FIFO blocked, /dev/zero was read whole), memory bounded from declared shapes and file
sizes before anything is read, and each malformed file one line, exit 2, no traceback,
no warning (a ComplexWarning dropped the imaginary part)."""

from __future__ import annotations

import os
import resource
import subprocess
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import executable, invoke


def run_capped(args: list[str], cwd: Path, timeout: float = 30) -> subprocess.CompletedProcess[str]:
    """The executable, its memory capped (2 GiB) and its time bounded: on 0586305 these
    cases blocked forever or took more than 3 GB."""
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_DATA, (2 << 30, 2 << 30))

    return subprocess.run([executable(), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, preexec_fn=cap)


def one_line(stderr: str, *words: str) -> str:
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), stderr
    assert "Traceback" not in stderr and "Warning" not in stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def huge(p: Path) -> None:
    """10 KB on disk, datasets declared 1e10 values (chunked, never written)."""
    with h5py.File(p, "w") as f:
        for n in "ts":
            f.create_dataset(n, shape=(100_000,), dtype="f8", chunks=True)
        for n in "xy":
            f.create_dataset(n, shape=(100_000, 100_000), dtype="f8", chunks=(100, 100))


@pytest.mark.parametrize("make, words", [
    (lambda p: os.mkfifo(p.with_suffix(".csv")), ("FIFO",)),
    pytest.param(lambda p: os.mkfifo(p), ("FIFO",), marks=pytest.mark.slow),  # 2 processes
    pytest.param(lambda p: p.symlink_to("/dev/zero"), ("character device",),
                 marks=pytest.mark.slow),
    (huge, ("declares 1e+10 values", "more than the 1e+07")),
], ids=["FIFO .csv", "FIFO .h5", "link to /dev/zero", "declared huge"])
def test_special_and_huge_inputs_are_refused_unread(tmp_path: Path,
                                                    make: Callable[[Path], None],
                                                    words: tuple[str, ...]) -> None:
    p = tmp_path / "data.h5"
    make(p)
    name = next(q.name for q in tmp_path.iterdir())
    r = run_capped(["compare", name, "--kink", "0.3"], tmp_path)
    assert r.returncode == 2, r.stderr
    one_line(r.stderr, *words)
    if not name.endswith(".csv"):  # plot reads HDF5 only
        r = run_capped(["plot", name, "-o", "."], tmp_path)
        assert r.returncode == 1, r.stderr
        one_line(r.stderr)


def grid_file(p: Path, **over: object) -> None:
    t, s = np.linspace(-1, 1, 5), np.linspace(0, 1, 4)
    data = {"t": t, "s": s, "x": np.zeros((5, 4)), "y": np.zeros((5, 4)), **over}
    with h5py.File(p, "w") as f:
        for k, v in data.items():
            if v is not None:
                f[k] = v


def simulate_like(p: Path, groups: bool = False, **attrs: object) -> None:
    with h5py.File(p, "w") as f:
        f.attrs.update({"format": "stringsplice", "kind": "simulate", "format_version": 1,
                        "kink": 0.3, **attrs})
        if groups:
            f.create_group("nodes")
            f.create_group("links")


CASES: dict[str, tuple[Callable[[Path], None], str]] = {
    "complex x": (lambda p: grid_file(p, x=np.zeros((5, 4)) + 1j), "holds complex values"),
    "x a group": (lambda p: (grid_file(p, x=None), h5py.File(p, "a").create_group("x")),
                  "is a group, not a dataset"),
    "text x": (lambda p: grid_file(p, x=np.full((5, 4), b"a")), "is not numeric"),
    "simulate, no groups": (simulate_like, "without its groups 'nodes' and 'links'"),
    "simulate, text kink": (lambda p: simulate_like(p, kink="abc"), "without its groups"),
    "simulate, array attrs": (lambda p: simulate_like(p, True, mu=np.array([1.0, 2.0]),
                                                      scene=np.array([1])),
                              "no dataset 't'"),
    "format an array": (lambda p: grid_file(p) or h5py.File(p, "a").attrs.update(
        {"format": np.array([1, 2]), "kind": "simulate"}), "the data are not an inextensible"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_hdf5_is_one_line(tmp_path: Path, case: str) -> None:
    """On 0586305: KeyError ('nodes'), TypeError/ValueError (float() of text or an array,
    an array's truth value), a ComplexWarning and the real part compared."""
    make, words = CASES[case]
    p = tmp_path / "d.h5"
    make(p)
    r = invoke("compare", p, "--kink", "0.3", ok=False)
    assert r.exit_code == 2, (case, r.stderr)
    one_line(r.stderr, words)


CSV = {
    "huge field": ("t,s,x,y\n" + "1" * 200_000 + ",0,0,0\n", "field larger than field limit"),
    "unclosed quote": ('t,s,x,y\n"1,0,0,0\n', "unexpected end of data"),
    "repeated column": ("t,s,x,y,x\n0,0,0,0,1\n", "names 'x' more than once"),
    "repeated after strip": ("t,s,x,y, t\n0,0,0,0,1\n", "names 't' more than once"),
    "not UTF-8": ("t,s,x,y\n\udcff,0,0,0\n", "not a text (UTF-8) CSV file"),
}


@pytest.mark.parametrize("case", sorted(CSV))
def test_malformed_csv_is_one_line(tmp_path: Path, case: str) -> None:
    text, words = CSV[case]
    p = tmp_path / "d.csv"
    p.write_bytes(text.encode("utf-8", "surrogateescape"))
    r = invoke("compare", p, "--kink", "0.3", ok=False)
    assert r.exit_code == 2, (case, r.stderr)
    one_line(r.stderr, words)


def test_a_csv_larger_than_the_bound_is_not_read(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from stringsplice.io import formats

    monkeypatch.setattr(formats, "CSV_MAX_BYTES", 100)
    p = tmp_path / "d.csv"
    p.write_text("t,s,x,y\n" + "0,0,0,0\n" * 20)
    r = invoke("compare", p, "--kink", "0.3", ok=False)
    assert r.exit_code == 2
    one_line(r.stderr, "holds 168 bytes, more than the 100")
