"""The simulated sweep's sidecar and lock as hostile input (stringsplice/io/partial.py,
kinksweep.checked_row): opened without following links and only if regular files (a
planted link, a FIFO, /dev/zero are refused in one line, at once); every row read back is
checked, and one that fails is computed again, never copied into the final file. The
campaign plants hypothesis-made rows and asserts that the file holds only computed values.
"""

from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from cli_support import executable, files_in, invoke
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stringsplice.kinksweep import SIMULATED_COLUMNS

SWEEP = ("sweep", "--from", "0.2", "--to", "0.4", "--num", "3", "--simulate", "--n", "6",
         "--frames", "5", "--workers", "1")
COLUMNS = ("kink", "E", *SIMULATED_COLUMNS)


def table(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        return {n: f["sweep"][n][()] for n in COLUMNS}


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """An untouched run: its final columns, its rows as the sidecar holds them, and the
    sidecar's header line (caught while the sweep runs)."""
    d = tmp_path_factory.mktemp("clean")
    side = d / ".p.h5.partial"
    proc = subprocess.Popen([executable(), *SWEEP, "-o", "p.h5"], cwd=d,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    header = None
    while proc.poll() is None and header is None:
        with_header = side.read_text().split("\n") if side.exists() else []
        if len(with_header) > 1:
            header = with_header[0]
        time.sleep(0.01)  # 1 ms polling cost 2 s of CPU over the sweep's seconds
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert header is not None, "the sweep ended before its sidecar was seen"
    cols = table(d / "p.h5")
    rows = [{"index": i, **{n: float(cols[n][i]) for n in COLUMNS}} for i in range(3)]
    return {"columns": cols, "rows": rows, "header": header}


def encode(row: dict[str, Any]) -> str:
    return json.dumps({k: None if isinstance(v, float) and math.isnan(v) else v
                       for k, v in row.items()}, sort_keys=True)


def resume(d: Path, header: str, lines: list[bytes]) -> Any:
    """Plant a sidecar of ``lines`` under the real header, and run the sweep in-process."""
    (d / ".p.h5.partial").write_bytes(header.encode() + b"\n" + b"".join(
        ln + b"\n" for ln in lines))
    return invoke(*SWEEP, "-o", d / "p.h5", ok=False)


def only_computed(d: Path, clean: dict[str, Any], r: Any) -> None:
    assert r.exit_code == 0, r.stderr
    assert "Traceback" not in r.stderr
    got = table(d / "p.h5")
    for n in COLUMNS:  # bit for bit what an untouched run wrote (NaN where it has NaN)
        np.testing.assert_array_equal(got[n], clean["columns"][n], err_msg=n)
    assert files_in(d) == ["p.h5"]


def damaged(row: dict[str, Any]) -> list[bytes]:
    """Rows that are wrong in one way each (for the parametrized cases)."""
    out = []
    for k in row:
        out.append(encode({m: v for m, v in row.items() if m != k}).encode())  # missing key
    for k, bad in (("max_deviation", math.nan), ("deviation_at_zero", -1e-300),
                   ("free_end_acceleration_error", -0.0 - 1e-9), ("E", row["E"] * 0.5),
                   ("kink", row["kink"] + 1e-16), ("index", 3), ("index", -1),
                   ("index", True), ("min_tension", "0.1"), ("max_deviation", 0),
                   ("relative_energy_residual", [1.0]), ("E", None),
                   # final_deviation joined the columns with issue 19: below 0 and above
                   # the max deviation (found by the hypothesis campaign after the merge)
                   ("final_deviation", -1.0), ("final_deviation", row["max_deviation"] * 2),
                   ("relative_energy_residual", -1.0)):
        out.append(encode({**row, k: bad}).encode())
    out.append(b'{"index": 0, "max_deviation": Infinity}')
    out.append(b"\xff\xfe not UTF-8")
    out.append(b"[" * 100_000 + b"]" * 100_000)  # deep nesting: RecursionError in json
    out.append(b'{"a": ' * 5_000 + b"1" + b"}" * 5_000)
    out.append(b"42")
    return out


@pytest.mark.slow  # a sweep per case; the planted and good rows below stay
@pytest.mark.parametrize("every", [3, pytest.param(1, marks=pytest.mark.slow)])
def test_damaged_rows_are_computed_again(tmp_path: Path, clean: dict[str, Any],
                                         every: int) -> None:
    """Each damaged row is dropped (no traceback) and its kink simulated again: on 0586305 a
    row without index raised KeyError, non-UTF-8 UnicodeDecodeError, deep JSON
    RecursionError, and a NaN or a fake least error went into the file. The default suite
    runs every third case (a sweep each), the slow stage all of them."""
    row = clean["rows"][1]
    for i, line in enumerate(damaged(row)[::every]):
        d = tmp_path / str(i)
        d.mkdir()
        only_computed(d, clean, resume(d, clean["header"], [line]))


def test_a_second_row_of_one_kink_is_not_believed(tmp_path: Path,
                                                  clean: dict[str, Any]) -> None:
    """A sweep writes each kink once: a planted copy of a finished kink with smaller errors
    replaced the real row and was reported as the least (found by an outside check). Both
    rows are dropped and the kink simulated again."""
    real = clean["rows"][1]
    fake = {**real, "deviation_at_zero": 0.01, "max_deviation": 0.02, "final_deviation": 0.015}
    r = resume(tmp_path, clean["header"], [encode(real).encode(), encode(fake).encode()])
    only_computed(tmp_path, clean, r)


def test_a_planted_least_error_is_not_reported(tmp_path: Path, clean: dict[str, Any]) -> None:
    """A planted row with a tiny error (and another grid's kink) was reported as the least."""
    fake = {**clean["rows"][2], "kink": 0.35, "max_deviation": 1e-12,
            "deviation_at_zero": 1e-12}
    (tmp_path / ".p.h5.partial").write_text(clean["header"] + "\n" + encode(fake) + "\n")
    r = invoke(*SWEEP, "--json", "-o", tmp_path / "p.h5", ok=False)
    assert r.exit_code == 0, r.stderr
    least = json.loads(r.stdout)["least"]
    assert least["max_deviation"]["value"] == float(np.min(clean["columns"]["max_deviation"]))
    only_computed(tmp_path, clean, r)


def test_good_rows_are_kept(tmp_path: Path, clean: dict[str, Any]) -> None:
    lines = [encode(r).encode() for r in clean["rows"][:2]]
    r = resume(tmp_path, clean["header"], lines)
    assert "resuming, 2 of 3 kinks already done" in r.stderr
    only_computed(tmp_path, clean, r)


JSON = st.recursive(st.none() | st.booleans() | st.integers(-5, 5) | st.text(max_size=5)
                    | st.floats(allow_nan=True, allow_infinity=True),
                    lambda inner: st.lists(inner, max_size=3)
                    | st.dictionaries(st.text(max_size=5), inner, max_size=3), max_leaves=8)


@st.composite
def hostile_rows(draw: st.DrawFn, rows: list[dict[str, Any]]) -> bytes:
    """A real row with some keys removed, retyped, made non-finite, moved out of range or
    nested, or bytes that are no JSON row at all. Not a forgery of plausible numbers (a
    negative min_tension, a small positive error at the right kink): nothing can tell
    those from computed ones (docs/cli.md, "Resuming")."""
    kind = draw(st.sampled_from(["row", "row", "row", "json", "bytes"]))
    if kind == "bytes":
        return draw(st.binary(max_size=60)).replace(b"\n", b" ")
    if kind == "json":
        return json.dumps(draw(JSON)).encode()
    row = dict(draw(st.sampled_from(rows)))
    for key in draw(st.lists(st.sampled_from(sorted(row)), min_size=1, max_size=3)):
        how = draw(st.sampled_from(["drop", "nan", "inf", "negative", "tiny", "index",
                                    "type", "nested"]))
        if how == "drop":
            row.pop(key, None)
        elif how == "index":
            row["index"] = draw(st.sampled_from([-1, 3, 10**20, 1.0, "0", None]))
        elif how == "type":
            row[key] = draw(JSON.filter(lambda v: type(v) is not float))
        elif how == "nested":
            row[key] = json.loads("[" * 50 + "1" + "]" * 50)
        elif key != "index":
            v = {"nan": math.nan, "inf": math.inf, "negative": -1.0, "tiny": 1e-300}[how]
            if how == "negative" and key in ("min_tension", "relative_energy_residual"):
                v = math.inf  # a negative tension or residual is plausible: not damage
            row[key] = v
            if how == "tiny" and key not in ("kink", "E", "index") and \
                    type(row.get("kink")) is float:  # (not one made a list or dropped above)
                row["kink"] += 1e-9  # a value no run gave, placed at a kink no task has
    text = json.dumps({k: None if isinstance(v, float) and math.isnan(v) else v
                       for k, v in row.items()})
    return text.encode()


def campaign(tmp_path: Path, clean: dict[str, Any], examples: int) -> None:
    counter = iter(range(10**6))

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture,
                                     HealthCheck.too_slow])
    @given(st.lists(hostile_rows(clean["rows"]), min_size=1, max_size=4))
    def trial(lines: list[bytes]) -> None:
        d = tmp_path / str(next(counter))
        d.mkdir()
        only_computed(d, clean, resume(d, clean["header"], lines))

    trial()


@pytest.mark.slow  # 8 sweeps; the planted and good rows stay
def test_hostile_rows_never_reach_the_file(tmp_path: Path, clean: dict[str, Any]) -> None:
    campaign(tmp_path, clean, 8)


@pytest.mark.slow
def test_hostile_rows_never_reach_the_file_long(tmp_path: Path, clean: dict[str, Any]) -> None:
    campaign(tmp_path, clean, 300)


def refused_at_once(d: Path, *words: str, timeout: float = 30) -> str:
    """Run the sweep (its memory capped: /dev/zero read whole would take it all) and
    expect a one-line refusal, exit 1, well before ``timeout``."""
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_DATA, (2 << 30, 2 << 30))

    r = subprocess.run([executable(), *SWEEP, "-o", "p.h5"], cwd=d, capture_output=True,
                       text=True, timeout=timeout, preexec_fn=cap)
    lines = r.stderr.splitlines()
    assert r.returncode == 1 and len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    for w in words:
        assert w in lines[0], lines
    assert not (d / "p.h5").exists()
    return lines[0]


@pytest.mark.slow  # a process; the FIFO sidecar stays
def test_a_planted_lock_link_creates_nothing(tmp_path: Path) -> None:
    """On 0586305 the sweep opened the lock through the link and created its target."""
    (tmp_path / ".p.h5.partial.lock").symlink_to(tmp_path / "created-by-the-link")
    refused_at_once(tmp_path, ".p.h5.partial.lock", "symbolic link")
    assert not (tmp_path / "created-by-the-link").exists()


@pytest.mark.slow  # a sweep's process each; a huge sidecar, in-process, stays
@pytest.mark.parametrize("name", [".p.h5.partial", pytest.param(
    ".p.h5.partial.lock", marks=pytest.mark.slow)])
def test_a_fifo_sidecar_or_lock_does_not_block(tmp_path: Path, name: str) -> None:
    os.mkfifo(tmp_path / name)
    refused_at_once(tmp_path, name, "FIFO")


@pytest.mark.slow  # a process; the FIFO sidecar stays
def test_a_sidecar_linked_to_dev_zero_is_not_read(tmp_path: Path) -> None:
    (tmp_path / ".p.h5.partial").symlink_to("/dev/zero")
    refused_at_once(tmp_path, ".p.h5.partial", "symbolic link")


def test_a_huge_sidecar_is_not_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from stringsplice.io import partial

    monkeypatch.setattr(partial, "MAX_BYTES", 1000)
    (tmp_path / ".p.h5.partial").write_bytes(b"x" * 1001)
    r = invoke(*SWEEP, "-o", tmp_path / "p.h5", ok=False)
    assert r.exit_code == 1 and "more than the 1000" in r.stderr, r.stderr
    assert len(r.stderr.splitlines()) == 1
