"""The third outside hostile round (issue 25, section 3), one test (or a few) per class of
mishandled case, each at the class's root: names that are not UTF-8, compressed and
tracked CSV, HDF5 links that point outside the file, options a run would ignore, work
without a bound, attributes of other types or values, misleading messages, the API.
Each of these failed on the main branch before the fix it names."""

from __future__ import annotations

import gzip
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import executable, files_in, invoke


def write_tow(path: Path, t1: float = 2.0, samples: int = 41) -> None:
    """A smooth tow path t,x,y: the top moved sideways, x = 0.3 sin 3t, y = 0.3 (1 - cos 3t)."""
    t = np.linspace(0.0, t1, samples)
    rows = "".join(f"{a},{0.3 * np.sin(3 * a)},{0.3 * (1 - np.cos(3 * a))}\n"
                   for a in t.tolist())
    path.write_text("t,x,y\n" + rows)

# ------------------------------------------------------------------ names not UTF-8


def test_names_that_are_not_utf8_are_recorded_not_a_traceback(tmp_path: Path) -> None:
    """An -o (or --tow) of bytes that are not UTF-8 reaches Python as lone surrogates
    (PEP 383), which h5py cannot encode: on main a UnicodeEncodeError traceback from
    io/hdf5.set_attrs. The file is written, and its text attributes say the byte."""
    out = tmp_path / "\udcff.h5"  # the file name b"\xff.h5"
    r = invoke("solve", "--kink", "0", "-o", out)
    assert b"\xff.h5" in os.listdir(os.fsencode(tmp_path))
    assert "Traceback" not in r.output
    with h5py.File(out, "r") as f:
        line = f.attrs["command_line"]
    assert "\\xff.h5" in (line.decode() if isinstance(line, bytes) else line)
    tow = tmp_path / "\udcfe.csv"  # a tow path of the same kind: the tow file's title
    write_tow(tow)
    invoke("simulate", "--tow", tow, "--shape", "hanging", "--n", "8", "--frames", "3",
           "--json", "-o", tmp_path / "tow.h5")  # JSON escapes the name (the runner's
    # stdout is strict UTF-8; the executable's prints the name's bytes: cli/main.py)
    with h5py.File(tmp_path / "tow.h5", "r") as f:
        assert "\\xfe.csv" in f.attrs["title"] and "\\xfe.csv" in f.attrs["tow"]


def test_a_non_ascii_name_under_the_c_locale_is_kept(tmp_path: Path) -> None:
    """LC_ALL=C without UTF-8 mode: Python decodes a UTF-8 name as ASCII with surrogates;
    the attribute holds the name as typed (UTF-8 bytes decoded), not escapes."""
    name = "tö.h5"
    env = {**os.environ, "LC_ALL": "C", "PYTHONUTF8": "0", "PYTHONIOENCODING": ""}
    r = subprocess.run([executable(), "solve", "--kink", "0", "-o", name.encode()],
                       cwd=tmp_path, capture_output=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr.decode(errors="replace")
    with h5py.File(tmp_path / name, "r") as f:
        assert f"-o {name}" in f.attrs["command_line"].replace("'", "")
