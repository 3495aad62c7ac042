"""The third outside hostile round (issue 25, section 3), one test (or a few) per class of
mishandled case, each at the class's root: names that are not UTF-8, compressed and
tracked CSV, HDF5 links that point outside the file, options a run would ignore, work
without a bound, attributes of other types or values, misleading messages, the API.
Each of these failed on the main branch before the fix it names."""

from __future__ import annotations

import gzip
import json
import math
import os
import subprocess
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


@pytest.mark.slow  # a subprocess; the in-process tests beside it are the fast ones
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


# ------------------------------------------------------------------ compressed and tracked CSV

COMPRESSORS = {".gz": gzip.compress, ".bz2": __import__("bz2").compress,
               ".xz": __import__("lzma").compress}


def grid_csv(path: Path, kink: float = 0.0) -> bytes:
    """The pseudosolution of ``kink`` on a small (t, s) grid, as compare's CSV t,s,x,y."""
    from stringsplice.params import StringParams
    from stringsplice.pseudosolution import Pseudosolution

    ps = Pseudosolution.from_kink(kink, StringParams(), "sym")
    t = np.linspace(-0.8, 0.0, 9) * ps.half_window
    s = np.linspace(0.0, 1.0, 11)
    T, S = np.meshgrid(t, s, indexing="ij")
    f = ps.evaluate(S, T, ("x", "y"))
    rows = np.c_[T.ravel(), S.ravel(), f["x"].ravel(), f["y"].ravel()]
    text = "t,s,x,y\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)
    path.write_text(text)
    return text.encode()


@pytest.mark.parametrize("suffix", sorted(COMPRESSORS))
def test_compressed_csv_is_read_as_the_csv(tmp_path: Path, suffix: str) -> None:
    """issue 28, item 5: on main "not HDF5 or CSV (install xarray ...)". The same numbers
    as the plain file, for a grid (compare), a tracked CSV (t,x,y) and a tow path."""
    raw = grid_csv(tmp_path / "d.csv")
    (tmp_path / f"d.csv{suffix}").write_bytes(COMPRESSORS[suffix](raw))
    plain = json.loads(invoke("compare", tmp_path / "d.csv", "--kink", "0", "--json").stdout)
    packed = json.loads(invoke("compare", tmp_path / f"d.csv{suffix}", "--kink", "0",
                               "--json").stdout)
    assert {k: v for k, v in packed.items() if k != "data"} == \
        {k: v for k, v in plain.items() if k != "data"}
    lines = raw.decode().splitlines()
    tracked = "t,x,y\n" + "".join(",".join(r.split(",")[i] for i in (0, 2, 3)) + "\n"
                                  for r in lines[1:])
    (tmp_path / f"k.csv{suffix}").write_bytes(COMPRESSORS[suffix](tracked.encode()))
    (tmp_path / "k.csv").write_text(tracked)
    a = json.loads(invoke("compare", tmp_path / "k.csv", "--kink", "0", "--json").stdout)
    b = json.loads(invoke("compare", tmp_path / f"k.csv{suffix}", "--kink", "0",
                          "--json").stdout)
    assert a["max_deviation"] == b["max_deviation"] and a["frames"] == b["frames"] == 9
    write_tow(tmp_path / "tow.csv")
    (tmp_path / f"tow.csv{suffix}").write_bytes(COMPRESSORS[suffix](
        (tmp_path / "tow.csv").read_bytes()))
    runs = [json.loads(invoke("simulate", "--tow", tmp_path / name, "--shape", "hanging",
                              "--n", "8", "--frames", "3", "--json").stdout)
            for name in ("tow.csv", f"tow.csv{suffix}")]
    assert runs[0]["max_tip_speed"] == runs[1]["max_tip_speed"]


def test_a_compressed_file_is_bounded_as_it_decompresses(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """A zip bomb (a 1 MB gzip of 10^9 bytes) is refused after CSV_MAX_BYTES are
    decompressed, not decompressed whole; a damaged or truncated one, or an HDF5 file
    compressed, is one line that does not send the user to xarray."""
    from stringsplice.io import formats

    monkeypatch.setattr(formats, "CSV_MAX_BYTES", 10_000)
    bomb = gzip.compress(b"t,s,x,y\n" + b"0,0,0,0\n" * 1_000_000)
    (tmp_path / "bomb.csv.gz").write_bytes(bomb)
    r = invoke("compare", tmp_path / "bomb.csv.gz", "--kink", "0", ok=False)
    assert r.exit_code == 2 and "more than the 10000" in r.stderr, r.stderr
    (tmp_path / "cut.csv.gz").write_bytes(gzip.compress(b"t,s,x,y\n0,0,0,0\n")[:-6])
    (tmp_path / "junk.csv.xz").write_bytes(b"not xz at all")
    grid_csv(tmp_path / "d.csv")
    with h5py.File(tmp_path / "d.h5", "w") as f:
        f["t"] = np.zeros(2)
    (tmp_path / "d.h5.gz").write_bytes(gzip.compress((tmp_path / "d.h5").read_bytes()))
    for name, words in (("cut.csv.gz", "gzip"), ("junk.csv.xz", "xz"),
                        ("d.h5.gz", "decompress")):
        r = invoke("compare", tmp_path / name, "--kink", "0", ok=False)
        assert r.exit_code == 2, (name, r.stderr)
        line = one_line(r.stderr, words)
        assert "xarray" not in line, line


def test_tracked_csv_is_bounded_and_its_bom_is_not_a_column(tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch
                                                            ) -> None:
    """On main io/tracked.read_tracked read a file of any size (328 MB was read whole), and
    a BOM before t,x,y made the header "\\ufefft", so the file was a grid that "lacks s"."""
    from stringsplice.io import formats

    grid = grid_csv(tmp_path / "d.csv").decode().splitlines()
    tracked = "t,x,y\n" + "".join(",".join(r.split(",")[i] for i in (0, 2, 3)) + "\n"
                                  for r in grid[1:])
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + tracked.encode())
    out = json.loads(invoke("compare", tmp_path / "bom.csv", "--kink", "0", "--json").stdout)
    assert out["frames"] == 9
    monkeypatch.setattr(formats, "CSV_MAX_BYTES", 1000)
    r = invoke("compare", tmp_path / "bom.csv", "--kink", "0", ok=False)
    assert r.exit_code == 2
    one_line(r.stderr, "more than the 1000")


def one_line(stderr: str, *words: str) -> str:
    """The one line of a refusal: "Error: ...", no traceback or warning, with ``words``."""
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), stderr
    assert "Traceback" not in stderr and "Warning" not in stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# ------------------------------------------------------------------ HDF5 links out of the file


def outward(path: Path, target: str, how: str, kind: str = "grid") -> None:
    """A file compare (``grid``: t, s, x, y), --tow (``tow``: t, x, y) or plot (``solve``:
    a solve file) reads, whose ``x`` (or snapshots/x) reaches ``target``: through an
    external link, a virtual dataset, or a dataset stored in an external raw file."""
    if kind == "solve":
        invoke("solve", "--kink", "0", "--frames", "3", "--points", "5", "-o", path)
        group, shape = "snapshots", (3, 5)
    else:
        with h5py.File(path, "w") as f:
            if kind == "grid":
                f["t"], f["s"], f["y"] = np.linspace(-1, 0, 3), np.linspace(0, 1, 5), \
                    np.zeros((3, 5))
                shape = (3, 5)
            else:
                f["t"], f["y"] = np.linspace(0, 1, 9), np.zeros(9)
                shape = (9,)
        group = "/"
    with h5py.File(path, "a") as f:
        g = f[group]
        if "x" in g:
            del g["x"]
        if how == "external link":
            g["x"] = h5py.ExternalLink(target, "/x")
        elif how == "virtual dataset":
            layout = h5py.VirtualLayout(shape=shape, dtype="f8")
            layout[...] = h5py.VirtualSource(target, "x", shape=shape)
            g.create_virtual_dataset("x", layout, fillvalue=0.0)
        else:
            g.create_dataset("x", shape=shape, dtype="f8",
                             external=[(target, 0, h5py.h5f.UNLIMITED)])


LINKS = ("external link", "virtual dataset", "external storage")
COMMANDS = {"grid": ("compare", "{}", "--kink", "0"),
            "tow": ("simulate", "--tow", "{}", "--shape", "hanging", "--n", "8"),
            "solve": ("plot", "{}", "-o", "out")}


@pytest.mark.parametrize("how", LINKS)
@pytest.mark.parametrize("kind", sorted(COMMANDS))
def test_data_outside_the_file_is_refused_before_it_is_read(tmp_path: Path, kind: str,
                                                            how: str) -> None:
    """An input's links are checked like the input: on main a link to a text file was a
    KeyError traceback, and one to another HDF5 file (or a raw file of numbers) was read
    from there, unchecked. Refused, naming the member, before anything reads it."""
    (tmp_path / "notes.txt").write_text("not HDF5\n" * 100)
    outward(tmp_path / "in.h5", "notes.txt", how, kind)
    args = [a.format(tmp_path / "in.h5") for a in COMMANDS[kind]]
    r = invoke(*args, ok=False)
    assert r.exit_code in (1, 2), (args, r.output)
    one_line(r.stderr, "'x'", {"external link": "external link",
                               "virtual dataset": "virtual dataset",
                               "external storage": "stored in"}[how])
    assert "out" not in files_in(tmp_path)


def fifo_case(tmp_path: Path, kind: str, how: str) -> subprocess.CompletedProcess[str]:
    os.mkfifo(tmp_path / "fifo")
    outward(tmp_path / "in.h5", "fifo", how, kind)
    args = [a.format("in.h5") for a in COMMANDS[kind]]
    return subprocess.run([executable(), *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.slow  # a subprocess; the in-process tests beside it are the fast ones
def test_a_link_to_a_fifo_does_not_block(tmp_path: Path) -> None:
    """On main compare blocked in HDF5's open() of the FIFO, deaf to SIGTERM and SIGINT
    (only SIGKILL ended it); the timeout here is what a hang would hit."""
    r = fifo_case(tmp_path, "grid", "external link")
    assert r.returncode == 2, r.stderr
    one_line(r.stderr, "external link")


@pytest.mark.slow
@pytest.mark.parametrize("how", LINKS)
@pytest.mark.parametrize("kind", sorted(COMMANDS))
def test_no_command_blocks_on_a_fifo_behind_a_link(tmp_path: Path, kind: str,
                                                   how: str) -> None:
    r = fifo_case(tmp_path, kind, how)
    assert r.returncode in (1, 2), r.stderr
    one_line(r.stderr, "'x'")


# ------------------------------------------------------------------ options a run would ignore


def refused(*args: object, words: tuple[str, ...] = ()) -> str:
    """simulate's usage error: exit 2, one line (after click's usage lines), with ``words``."""
    r = invoke("simulate", *args, ok=False)
    assert r.exit_code == 2, (args, r.output)
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("Error: ") and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in line, line
    return line


def test_no_option_is_accepted_and_ignored(tmp_path: Path) -> None:
    """On main ``--refine`` (or ``refine = 3`` in a config) beside --tow, --shape or
    --gravity ran once at N and returned no refine_n, and a towed run without --kink took
    --scene, --mu-tilde and --model without using them. Each is refused naming the option
    (cli/simulate.py's IGNORED, the one table of what a kind of run does not use)."""
    write_tow(tmp_path / "side.csv")
    tow = ("--tow", tmp_path / "side.csv", "--shape", "hanging", "--n", "8", "--frames", "3")
    refused(*tow, "--refine", "2", words=("'--refine'",))
    (tmp_path / "r.toml").write_text("refine = 3\n")
    refused(*tow, "--config", tmp_path / "r.toml", words=("config key 'refine'",))
    refused(*tow, "--scene", "pull", words=("'--scene'",))
    refused(*tow, "--mu-tilde", "2", words=("'--mu-tilde'",))
    refused(*tow, "--model", "pseudosolution", words=("'--model'",))


def test_refine_is_honoured_where_a_towed_run_has_a_pseudosolution() -> None:
    """With --kink a towed run (here its own shape at t0, under gravity) is compared with
    the pseudosolution as simulate compares: --refine runs N and 2N and says so."""
    out = json.loads(invoke("simulate", "--kink", "0", "--gravity", "0.5", "--n", "10",
                            "--frames", "5", "--refine", "2", "--json").stdout)
    assert out["refine_n"] == [10, 20] and out["n"] == 20
    assert out["max_deviation_uncertainty"] >= 0


def test_an_empty_name_is_refused_not_read_as_a_default(tmp_path: Path) -> None:
    """On main ``--tow ""`` beside --kink meant the pseudosolution, and ``--shape ""``
    was sent to xarray (the message said to install it)."""
    refused("--kink", "0", "--tow", "", "--n", "8", words=("'--tow'", "empty"))
    write_tow(tmp_path / "side.csv")
    line = refused("--tow", tmp_path / "side.csv", "--shape", "", "--n", "8",
                   words=("'--shape'", "empty"))
    assert "xarray" not in line
    (tmp_path / "e.toml").write_text('tow = ""\nkink = 0\n')
    refused("--config", tmp_path / "e.toml", words=("'tow'", "empty"))


def test_a_built_in_shape_is_not_taken_for_a_file(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """On main ``--shape hanging`` was refused when the working directory held a file
    named ``hanging`` (read as a file, "neither HDF5, CSV nor ... xarray"). A built-in
    name is always the built-in shape; ``./hanging`` names the file."""
    monkeypatch.chdir(tmp_path)
    write_tow(tmp_path / "side.csv")
    (tmp_path / "hanging").write_text("junk\n")
    out = json.loads(invoke("simulate", "--tow", "side.csv", "--shape", "hanging", "--n", "8",
                            "--frames", "3", "--json").stdout)
    assert out["shape"] == "hanging"
    refused("--tow", "side.csv", "--shape", "./hanging", "--n", "8", words=("'--shape'",))


def test_a_config_names_files_relative_to_itself_only(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """On main a config's relative file missing beside the config was looked for in the
    working directory (another file of that name was run). It is looked for beside the
    config only, and the message names where."""
    (tmp_path / "scene").mkdir()
    (tmp_path / "scene" / "s.toml").write_text('tow = "wand.csv"\nshape = "hanging"\n'
                                                 'n = 8\nframes = 3\n')
    write_tow(tmp_path / "wand.csv")  # in the working directory, not beside the config
    monkeypatch.chdir(tmp_path)
    refused("--config", tmp_path / "scene" / "s.toml",
            words=(str(tmp_path / "scene" / "wand.csv"), "does not exist"))


# ------------------------------------------------------------------ work without a bound


def run_capped(args: list[object], cwd: Path, timeout: float = 60
               ) -> subprocess.CompletedProcess[str]:
    """The executable with 2 GiB of memory and ``timeout`` seconds: on main each case
    here ran for minutes (or hours), or took gigabytes, before doing anything useful."""
    import resource

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_DATA, (2 << 30, 2 << 30))

    return subprocess.run([executable(), *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, preexec_fn=cap)


@pytest.mark.slow  # a subprocess; the in-process tests beside it are the fast ones
def test_a_long_tow_window_is_refused_before_it_runs(tmp_path: Path) -> None:
    """A hanging chain (g = 1: waves at about sqrt(g L)) towed over 1e4 tau at N = 400:
    about 8e6 RATTLE steps of 400 links; on main it ran on past 70 s with no bound."""
    t = np.linspace(0.0, 1e4, 101)
    (tmp_path / "slow.csv").write_text("t,x,y\n" + "".join(
        f"{a},{0.3 * np.sin(2 * np.pi * a / 1e4)},0\n" for a in t.tolist()))
    r = run_capped(["simulate", "--tow", "slow.csv", "--shape", "hanging", "--gravity", "1",
                    "--n", "400"], tmp_path)
    assert r.returncode == 2, r.stderr
    one_line(r.stderr, "link-steps, more than the 2e+09", "shorten the window")


def test_the_work_estimate_refuses_what_it_should_and_no_more() -> None:
    """integrators.check_run_work, the one estimate every integrator makes before it runs:
    DOP853 has none on main. The largest default runs the command line allows pass (N =
    10^4 RATTLE over simulate's default window, 4.6e8 link-steps; DOP853 at N = 1600, which
    studies/simulation runs), the long hanging chain above does not, under either."""
    from stringsplice import integrators as it
    from stringsplice.chain import Chain
    from stringsplice.errors import ParameterError
    from stringsplice.model import evenly_spaced
    from stringsplice.params import StringParams
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    ps = Pseudosolution.from_kink(0.0, StringParams(), "sym")
    t0, t1 = default_window(ps)
    for n, integrator in ((10_000, it.Rattle()), (1600, it.DOP853())):
        chain = Chain(n)
        f0 = start_data(ps, chain.s, t0)
        theta, omega, _ = chain.project(f0["x"], f0["y"], f0["vx"], f0["vy"], "mass")
        it.check_run_work(chain, PseudosolutionTow(ps), theta, omega, t0,
                          evenly_spaced(t0, t1, 101), integrator)
    hanging = Chain(400, gravity=1.0)

    def fixed(t: float) -> np.ndarray:
        return np.zeros((3, 2))

    for integrator in (it.Rattle(), it.DOP853()):
        with pytest.raises(ParameterError, match="more than the 2e\\+09"):
            it.check_run_work(hanging, fixed, np.full(400, np.pi / 2), np.zeros(400), 0.0,
                              np.linspace(0.0, 1e4, 11), integrator)


def test_a_tow_path_is_bounded_by_its_memory(tmp_path: Path) -> None:
    """On main a tow at the readers' 10^7-value bound took 4.3 GiB (about 450 bytes a
    sample in PathTow). At most tow.MAX_SAMPLES, refused before the interpolant is built;
    a file declaring more is refused unread."""
    from stringsplice.errors import DataError
    from stringsplice.io.paths import read_tow
    from stringsplice.tow import MAX_SAMPLES, PathTow

    t = np.linspace(0.0, 1.0, MAX_SAMPLES + 1)
    with pytest.raises(DataError, match="more than the 1e\\+06 a path may have"):
        PathTow(t, 0 * t, 0 * t)
    with h5py.File(tmp_path / "big.h5", "w") as f:
        for k in "txy":  # declared, never written: 2e6 samples in a 10 KB file
            f.create_dataset(k, shape=(2_000_000,), dtype="f8", chunks=(1000,))
    with pytest.raises(DataError, match="declares 2e\\+06 values, more than the 1e\\+06"):
        read_tow(tmp_path / "big.h5")


def test_a_simulated_sweep_is_bounded_and_its_tasks_made_as_they_run(tmp_path: Path) -> None:
    """``sweep --simulate --num 1e8`` built its whole task list first on main (5 GiB, and
    24 GB at 1e9 before the kernel killed it): a usage error now, and the tasks of a grid
    are made one at a time (kinksweep.KinkTasks) as they are submitted."""
    r = run_capped(["sweep", "--simulate", "--num", "100000000", "--n", "10"], tmp_path)
    assert r.returncode == 2, r.stderr[-500:]
    one_line(r.stderr, "more than 1e+05")
    from stringsplice.kinksweep import KinkTask, KinkTasks
    from stringsplice.params import StringParams
    from stringsplice.simulate import SimulateOptions

    options = SimulateOptions(n=10, frames=5)
    kinks = np.linspace(0.0, 1.0, 7)
    tasks = KinkTasks(kinks, StringParams(), "sym", options)
    assert len(tasks) == 7 and list(tasks) == [
        KinkTask(i, float(k), StringParams(), "sym", options) for i, k in enumerate(kinks)]
    assert tasks[-1].kink == 1.0 and tasks[-1].index == 6


def test_a_sweep_too_costly_is_refused_before_its_first_kink(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The costliest kink's work is estimated before any kink runs (kinksweep.preflight):
    one usage error, not the same failure for every kink."""
    from stringsplice.integrators import engine  # where check_work reads it

    monkeypatch.setattr(engine, "MAX_WORK", 1e5)
    r = invoke("sweep", "--simulate", "--num", "3", "--n", "10", "--frames", "5",
               "--workers", "1", ok=False)
    assert r.exit_code == 2, r.output
    one_line(r.stderr, "more than the 1e+05")


def test_a_fit_is_bounded_by_its_points(monkeypatch: pytest.MonkeyPatch) -> None:
    """``compare --fit`` on 10^6 frames ran for hours on main, with no bound and no word:
    at most fit.MAX_POINTS points (about 0.4 ms each), refused before the search."""
    from stringsplice import fit
    from stringsplice.errors import DataError

    monkeypatch.setattr(fit, "MAX_POINTS", 50, raising=False)
    t = np.repeat(np.linspace(-0.5, 0.5, 9), 11)
    s = np.tile(np.linspace(0.0, 1.0, 11), 9)
    with pytest.raises(DataError, match="99 points, more than the 5e\\+01"):
        fit.fit_points(fit.Points(t, s, s, 0 * s))


# ------------------------------------------------------------------ plot: one schema, all or none


@pytest.fixture(scope="module")
def drawn_sources(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A compare file and a tow file, the kinds the schema (io/reader.py ROOT and GROUPS)
    had no entry for, or not every attribute of."""
    d = tmp_path_factory.mktemp("drawn")
    invoke("simulate", "--kink", "0", "--n", "8", "--frames", "5", "-o", d / "sim.h5")
    invoke("compare", d / "sim.h5", "-o", d / "compare.h5")
    write_tow(d / "side.csv")
    invoke("simulate", "--tow", d / "side.csv", "--shape", "hanging", "--n", "8",
           "--frames", "5", "-o", d / "tow.h5")
    return {"compare": d / "compare.h5", "tow": d / "tow.h5"}


#: One damage of each class (tests/damage.py's labels) for the default suite; the slow
#: stage plots the whole corpus.
REPRESENTATIVE = ("@kink a string", "@E 2 values", "@half_window zero", "@length negative",
                  "@length subnormal", "frames/deviation cut short", "@scene TeX",
                  "units TeX", "group nodes cut")


def check_drawn_corpus(kind: str, source: Path, directory: Path, every: bool) -> int:
    """Plot damaged copies of ``source`` (all, or the REPRESENTATIVE ones): each one line,
    exit 1, nothing written. Returns how many were refused."""
    from damage import corpus

    files, out = directory / "in", directory / "out"
    files.mkdir()
    out.mkdir()
    refused = 0
    for label, path in corpus(source, kind, files):
        if label.endswith("removed") or not (every or any(label.startswith(r) or
                                                        label.endswith(r)
                                                        for r in REPRESENTATIVE)):
            continue  # an optional member removed: still a valid file (drawn: slow)
        r = invoke("plot", path, "-o", out, ok=False)
        assert r.exit_code == 1, (label, r.stderr)
        lines = r.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error: "), (label, r.stderr)
        if not label.startswith(("@format ", "@format_version", "@kind")):
            assert "malformed stringsplice file" in lines[0], (label, lines)
        assert files_in(out) == [], label
        refused += 1
    return refused


@pytest.mark.parametrize("kind", ["compare", "tow"])
def test_every_attribute_plot_reads_is_checked(kind: str, drawn_sources: dict[str, Path],
                                               tmp_path: Path) -> None:
    """On main a string, an array, zero, a negative or a subnormal kink, E, half_window or
    length, a short deviation array or a TeX-like units string in a compare or tow file
    were tracebacks (ValueError, TypeError, ZeroDivisionError, matplotlib's
    ParseFatalException) or RuntimeWarnings, or drew nonsense (a negative length). Each is
    one line, "malformed stringsplice file", exit 1, nothing written (tests/damage.py)."""
    assert check_drawn_corpus(kind, drawn_sources[kind], tmp_path, every=False) >= 4


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["compare", "tow"])
def test_every_damaged_compare_and_tow_file_is_one_line(kind: str,
                                                        drawn_sources: dict[str, Path],
                                                        tmp_path: Path) -> None:
    assert check_drawn_corpus(kind, drawn_sources[kind], tmp_path, every=True) >= 40


def test_figures_are_written_all_or_none(tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """A full disk (or Ctrl-C) at the second of a file's figures left the first on main,
    beside the old second: a mixed set. Now none is put in place, the old ones stay
    whole, and no temporary file is left (cli/plot.emit through io/atomic.atomic_paths;
    the figures' own saving is stood in for, to keep this quick)."""
    import stringsplice.plot as splot

    sim = tmp_path.parent / f"{tmp_path.name}-solve.h5"  # two figures
    invoke("solve", "--kink", "0.3", "--frames", "11", "--points", "21", "-o", sim)
    stem = sim.stem
    before = {f"{stem}-{n}.png": f"old {n}".encode() for n in ("snapshots",
                                                              "stress-curvature")}
    for name, data in before.items():
        (tmp_path / name).write_bytes(data)
    for fault in (OSError(28, "No space left on device"), KeyboardInterrupt()):
        calls = [0]

        def save(fig: object, path: Path, fmt: str, fault: BaseException = fault,
                 calls: list[int] = calls, **kw: object) -> Path:
            calls[0] += 1
            if calls[0] == 2:
                raise fault
            Path(path).write_bytes(b"new")
            return Path(path)

        monkeypatch.setattr(splot, "save", save)
        monkeypatch.setitem(splot.RENDERERS, "solve", lambda c: dict.fromkeys(
            ("snapshots", "stress-curvature")))  # the figures themselves: not the point
        r = invoke("plot", sim, "-o", tmp_path, "--force", ok=False)
        assert r.exit_code == 1 and calls[0] == 2, (fault, r.output)
        if isinstance(fault, OSError):
            one_line(r.stderr, "No space left on device", f"{stem}-")
        assert {p: (tmp_path / p).read_bytes() for p in files_in(tmp_path)} == before


# ------------------------------------------------------------------ wrong refusals, misleading


@pytest.mark.parametrize("offset", [1000.0, 1.7e9])
def test_the_fit_finds_a_clock_far_from_zero(offset: float) -> None:
    """On main the fit failed for any clock offset from about 100 tau (Unix times
    included): t - tau rounded past the window's margin, "t must lie in the window". The
    fit works on the times relative to their centre, so the offset is found to the
    rounding of the data's own times (ulp(1.7e9) = 2.4e-7)."""
    from stringsplice.fit import Points, fit_points
    from stringsplice.params import StringParams
    from stringsplice.pseudosolution import Pseudosolution

    ps = Pseudosolution.from_kink(0.3, StringParams(), "sym")
    t = np.linspace(-0.8, 0.8, 9) * ps.half_window
    s = np.linspace(0.0, 1.0, 11)
    T, S = np.meshgrid(t, s, indexing="ij")
    f = ps.evaluate(S, T, ("x", "y"))
    fit = fit_points(Points((T + offset).ravel(), S.ravel(), f["x"].ravel(), f["y"].ravel()))
    # the data's times are off by up to ulp(offset)/2 from those the positions were made
    # at: the fit is as good as that (1e3: ulp 1.1e-13; 1.7e9: 2.4e-7), with margin 1e3
    tol = 1e3 * np.spacing(offset)
    assert abs(fit.time_offset - offset) < tol and abs(fit.kink - 0.3) < tol


def test_a_clock_too_coarse_for_the_steps_says_so(tmp_path: Path) -> None:
    """A tow path at t ~ 1e15 tau, where float64 times are 0.125 apart: on main "RATTLE
    could not take a step ... lower courant", and DOP853 ran on t + dt == t. Both are
    refused before the run, saying to shift the clock."""
    t = 1e15 + np.linspace(0.0, 20000.0, 201)
    (tmp_path / "late.csv").write_text("t,x,y\n" + "".join(
        f"{a!r},{0.3 * math.sin(k / 100)!r},0.0\n" for k, a in enumerate(t.tolist())))
    for integrator in ("rattle", "dop853"):
        line = refused("--tow", tmp_path / "late.csv", "--shape", "hanging", "--n", "8",
                       "--frames", "3", "--t1", "1000000000000001", "--integrator",
                       integrator, words=("shift the clock",))
        assert "courant" not in line


def test_a_path_too_short_to_differentiate_is_one_line(tmp_path: Path) -> None:
    """t spanning 1e-160 tau: its span squared underflows, a RuntimeWarning from tow.py
    on main and a "too rough ... nan%" refusal. One line saying why."""
    t = np.linspace(0.0, 1e-160, 41)
    (tmp_path / "brief.csv").write_text("t,x,y\n" + "".join(
        f"{a!r},{0.3 * math.sin(k / 10)!r},0.0\n" for k, a in enumerate(t.tolist())))
    line = refused("--tow", tmp_path / "brief.csv", "--shape", "hanging", "--n", "8",
                   words=("'--tow'", "not finite"))
    assert "nan" not in line


def test_a_fit_whose_clock_loses_the_frames_says_why(tmp_path: Path) -> None:
    """--fit with mu_tilde = 1e300 (a window 2T of 2e150 tau): on main the fitted offset
    rounded the frames together and the message blamed the data ("t must increase
    strictly"). It names the offset and the window."""
    grid_csv(tmp_path / "d.csv")
    r = invoke("compare", tmp_path / "d.csv", "--fit", "--mu-tilde", "1e300", ok=False)
    assert r.exit_code == 2
    line = one_line(r.stderr, "offset", "window 2T")
    assert "increase" not in line


def test_a_tow_animations_note_names_the_command_that_makes_its_file(
        drawn_sources: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
        ) -> None:
    """On main a tow file's GIF (5 frames) suggested `stringsplice solve ... --frames 61`."""
    import stringsplice.plot as splot

    def movie(c: object, path: Path, **kw: object) -> Path:
        Path(path).write_bytes(b"GIF")
        return Path(path)

    monkeypatch.setattr(splot, "animate", movie)
    monkeypatch.setitem(splot.RENDERERS, "tow", lambda c: {})
    r = invoke("plot", drawn_sources["tow"], "-o", tmp_path, "--only", "gif")
    note = [line for line in r.stderr.splitlines() if line.startswith("note:")]
    assert len(note) == 1 and "simulate --tow" in note[0] and "solve" not in note[0], note


# ------------------------------------------------------------------ the API


def test_the_api_takes_real_numbers_only_and_says_so() -> None:
    """One check where a number or an array enters the library (params.real, real_array):
    on main complex values in a path were cut to their real part (ComplexWarning),
    ``HangingMode(1, "0.01")`` was accepted and then a TypeError, and the fit on NaN or
    empty points a bare ValueError from scipy or numpy."""
    import warnings

    from stringsplice.compare import Motion
    from stringsplice.errors import DataError, ParameterError
    from stringsplice.fit import Points, fit_points
    from stringsplice.shapes import HangingMode, StraightShape, sampled
    from stringsplice.tow import PathTow
    from stringsplice.tracked import Track

    t = np.linspace(0.0, 1.0, 9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for make in (lambda: PathTow(t, t + 1j, 0 * t), lambda: sampled(t, t + 1j, 0 * t),
                     lambda: Track(t, t + 1j, 0 * t),
                     lambda: Motion(t, t, np.zeros((9, 9)) + 1j, np.zeros((9, 9)))):
            with pytest.raises(DataError, match="holds complex values"):
                make()
        for value in ("0.01", [0.01], 0.01j, None, True, np.nan):
            with pytest.raises(ParameterError, match="amplitude must be a"):
                HangingMode(1, value)  # type: ignore[arg-type]
        with pytest.raises(ParameterError, match="angle must be a real number"):
            StraightShape("0.3")  # type: ignore[arg-type]
        for points, why in ((lambda: Points(t, t, t * np.nan, t), "NaN"),
                            (lambda: Points(t[:0], t[:0], t[:0], t[:0]), "none"),
                            (lambda: Points(t, t[:3], t, t), "one length")):
            with pytest.raises(DataError, match=why):
                fit_points(points())
    assert HangingMode(1, np.float64(0.01)).amplitude == 0.01  # numpy's floats are real
