"""The small things a researcher's afternoon hit (issue 20, item 4), one test each."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from cli_support import ROOT, invoke

import stringsplice as ss
from stringsplice.cli.main import COMMANDS, cli
from stringsplice.kinksweep import KinkTask, SimulateOptions


@pytest.mark.slow  # draws; the plot tests of test_plot stay
def test_plot_makes_its_output_directory(tmp_path: Path) -> None:
    # the README's `plot --config configs/paper-figures.toml -o figures` without mkdir
    src = tmp_path / "k.h5"
    invoke("solve", "--kink", "0", "--frames", "11", "--points", "20", "-o", src)
    out = tmp_path / "new" / "figures"
    written = invoke("plot", src, "-o", out).stdout.split()
    assert out.is_dir() and sorted(Path(p).name for p in written) == [
        "k-snapshots.png", "k-stress-curvature.png"]


@pytest.mark.slow  # draws; the plot tests of test_plot stay
def test_second_animate_names_only_gif(tmp_path: Path) -> None:
    # `plot F` then `plot F --animate`: the figures plot drew are redrawn in place (issue 28
    # item 9); a file of a figure's name that plot did not draw is refused (never
    # overwrite silently), and the message says how to add just the animation
    src = tmp_path / "k.h5"
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "10", "-o", src)
    invoke("plot", src, "-o", tmp_path)
    r = invoke("plot", src, "-o", tmp_path, "--animate")
    assert (tmp_path / "k-motion.gif").stat().st_size > 0
    (tmp_path / "k-snapshots.png").write_bytes(b"someone's")
    r = invoke("plot", src, "-o", tmp_path, "--animate", ok=False)
    assert r.exit_code == 2 and "--only gif writes the animation alone" in r.stderr
    assert (tmp_path / "k-snapshots.png").read_bytes() == b"someone's"
    invoke("plot", src, "-o", tmp_path, "--only", "gif")  # the way it names
    assert (tmp_path / "k-motion.gif").stat().st_size > 0


@pytest.mark.slow  # draws; the plot tests of test_plot stay
def test_animate_skips_a_compare_file_among_others(tmp_path: Path) -> None:
    src, sim, cmp_ = tmp_path / "k.h5", tmp_path / "s.h5", tmp_path / "c.h5"
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "10", "-o", src)
    invoke("simulate", "--kink", "0", "--n", "10", "--frames", "3", "--t0", "-0.5",
           "--t1", "-0.4", "-o", sim)
    invoke("compare", sim, "--kink", "0", "-o", cmp_)
    out = tmp_path / "out"
    r = invoke("plot", src, cmp_, "-o", out, "--animate")
    names = sorted(Path(p).name for p in r.stdout.split())
    assert names == ["c-compare.png", "k-motion.gif", "k-snapshots.png",
                     "k-stress-curvature.png"]
    assert [ln for ln in r.stderr.splitlines() if "c.h5" in ln] == [
        f"note: {cmp_}: no animation (a compare file holds no motion to animate); its "
        "figures are written"]
    # alone, it is still a usage error, and nothing is written
    r = invoke("plot", cmp_, "-o", tmp_path / "alone", "--animate", ok=False)
    assert r.exit_code == 2 and "--animate needs snapshots" in r.stderr
    assert not any((tmp_path / "alone").glob("*.png"))


def test_result_reprs_are_summarised() -> None:
    sol = ss.solve(np.linspace(0, 1.5, 1000))
    text = repr(sol)
    assert len(text) < 3000  # was about 180 000 characters
    # the ends still at full precision, and the shape said
    c = [repr(float(v)) for v in sol.c]
    assert f"c=[{c[0]}, {c[1]}, {c[2]}, ..., {c[-3]}, {c[-2]}, {c[-1]}] (shape (1000,))" in text
    # a small result is shown whole, as before
    assert repr(ss.solve(np.array([0.1, 0.2]))).count("...") == 0
    ps = ss.Pseudosolution.from_kink(0.3)
    f = ps.fields(np.linspace(0, 1, 1001), ps.snapshot_times(101), ("x", "y"))
    assert len(repr(f)) < 5000 and "shape=(101, 1001)" in repr(f)


def test_kink_task_needs_only_the_kink() -> None:
    task = KinkTask(kink=0.3)
    assert task == KinkTask(0, 0.3, ss.StringParams(), "sym", SimulateOptions())
    with pytest.raises(ss.ParameterError, match="give the kink"):
        KinkTask()
    with pytest.raises(ss.ParameterError, match="not an integer"):
        KinkTask(0.3)  # type: ignore[arg-type]  # the kink given where the index goes


def test_cli_md_lists_every_command_and_offers_only_what_the_cli_takes() -> None:
    text = (ROOT / "docs" / "cli.md").read_text()
    block = text.split("```", 2)[1]
    listed = dict(re.findall(r"^  (\w+) +(.+)$", block, re.M))
    from click import Context

    ctx = Context(cli)
    for name in COMMANDS:
        cmd = cli.get_command(ctx, name)
        assert cmd is not None
        assert listed.get(name) == cmd.get_short_help_str(limit=200), name
    # simulate's synopsis: the scenes the option accepts
    synopsis = re.search(r"stringsplice simulate --kink K \[--scene ([^\]]+)\]", text)
    assert synopsis is not None
    r = invoke("simulate", "--kink", "0", "--scene", "0.1,0", ok=False)
    assert r.exit_code == 2  # VX,VY is refused, so the docs must not offer it
    assert synopsis.group(1).split("|") == ["sym", "pull", "none"]


def test_docs_install_the_dask_extra_from_a_checkout() -> None:
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for line in doc.read_text().splitlines():
            if "pip install 'stringsplice[dask]'" in line:
                assert "'.[dask]'" in line or "index" in line, (doc.name, line)
    assert "pip install '.[dask]'" in (ROOT / "docs" / "cli.md").read_text()


def test_a_failed_plot_leaves_no_empty_directory(tmp_path: Path) -> None:
    # plot -o DIR makes DIR, but only once its inputs are read and drawn (an outside check
    # found an empty DIR left by a FIFO or damaged input)
    import os

    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    r = invoke("plot", fifo, "-o", tmp_path / "figs", ok=False)
    assert r.exit_code != 0 and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "figs").exists()


# --------------------------------------------------- issue 28, item 9: the small frictions


@pytest.mark.slow
def test_a_figure_is_redrawn_in_place_and_no_other_file_is(tmp_path: Path) -> None:
    """A researcher iterating on a figure needed --force every time: a figure plot drew (its
    metadata says so, in every format) is redrawn without it; a file plot did not write,
    and every data file, still needs --force."""
    from matplotlib.figure import Figure
    from PIL import Image

    from stringsplice.plot import MARK, drawn_by_plot, save

    for fmt in ("png", "pdf", "svg"):  # the mark, in each format's metadata
        save(Figure(figsize=(1, 1)), tmp_path / f"f.{fmt}", fmt)
        assert drawn_by_plot(tmp_path / f"f.{fmt}"), fmt
    src = tmp_path / "k.h5"
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "10", "-o", src)
    first = invoke("plot", src, "-o", tmp_path, "--only", "snapshots").stdout.split()
    again = invoke("plot", src, "-o", tmp_path, "--only", "snapshots").stdout.split()
    assert first == again == [str(tmp_path / "k-snapshots.png")]
    gif = invoke("plot", src, "-o", tmp_path, "--only", "gif").stdout.split()
    assert invoke("plot", src, "-o", tmp_path, "--only", "gif").stdout.split() == gif
    with Image.open(gif[0]) as im:
        assert im.info["comment"] == MARK.encode()
    # not plot's: refused and kept (--force replaces it: test_plot.py); a link to plot's
    # own figure is not plot's figure
    theirs = tmp_path / "k-snapshots.png"
    (tmp_path / "real.png").write_bytes(theirs.read_bytes())
    Image.new("RGB", (8, 8)).save(theirs)  # a PNG, but not one plot drew
    assert not drawn_by_plot(theirs)
    r = invoke("plot", src, "-o", tmp_path, "--only", "snapshots", ok=False)
    assert r.exit_code == 2 and "exists; pass --force" in r.stderr
    assert not drawn_by_plot(theirs)
    theirs.unlink()
    theirs.symlink_to(tmp_path / "real.png")
    assert drawn_by_plot(tmp_path / "real.png") and not drawn_by_plot(theirs)
    # data: never replaced without --force
    r = invoke("solve", "--kink", "0", "--frames", "3", "--points", "10", "-o", src, ok=False)
    assert r.exit_code == 2 and "exists; pass --force" in r.stderr


@pytest.mark.slow
def test_animation_says_its_progress(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """8-12 s of silence while a GIF was drawn: one line on a terminal, updated in place;
    said once elsewhere (a log gets one line, not a flood)."""
    import io
    import sys

    from stringsplice import io as ssio
    from stringsplice import plot as ssplot
    from stringsplice.cli.plot import frame_progress

    src = tmp_path / "k.h5"
    invoke("solve", "--kink", "0", "--frames", "9", "--points", "10", "-o", src)
    r = invoke("plot", src, "-o", tmp_path, "--only", "gif")
    assert [ln for ln in r.stderr.splitlines() if "drawing" in ln] == [
        "drawing k-motion.gif: 9 frames"]
    calls: list[tuple[int, int]] = []
    ssplot.animate(ssio.read(src), tmp_path / "m.gif",
                   progress=lambda done, total: calls.append((done, total)))
    assert calls == [(i, 9) for i in range(1, 10)]  # after each frame

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    with frame_progress("k-motion.gif", 3) as report:
        for i in range(1, 4):
            report(i, 3)
    out = term.getvalue()
    assert "\n" not in out  # one line, rewritten with \r
    assert out.count("\r") >= 2 and "frame 3 of 3" in out and out.endswith("\r\x1b[K")


@pytest.mark.slow
def test_a_compile_is_said_once_and_only_when_it_happens(tmp_path: Path) -> None:
    """The first simulate on a machine compiled the step for about 8 s in silence. The
    kernel tells its listener (the command line's note) just before a compile, that is
    only when numba's cache has no entry: a fresh cache compiles (told, cached), the
    next process loads it (not told), and without a cache every process compiles (told,
    not cached). The smallest compiled function, as in test_faults_cache.py."""
    import os
    import subprocess
    import sys

    script = ("from stringsplice import rattle_step as k\n"
              "import numpy as np\n"
              "k.on_compile(lambda cached: print('compiling', cached))\n"
              "a = np.zeros(3); b = np.full(3, 2.0); r = np.array([2.0, 4, 6])\n"
              "x, cf, rf = np.zeros(3), np.zeros(3), np.zeros(3)\n"
              "k.solve_tridiagonal(a, b, a.copy(), r, x, cf, rf)\n"
              "k.solve_tridiagonal(a, b, a.copy(), r, x, cf, rf)\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")

    def run(code: str) -> str:
        out = subprocess.run([sys.executable, "-W", "error", "-c", code], env=env,
                             cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return out.stdout

    assert run(script) == "compiling True\n"  # once, though called twice
    assert run(script) == ""  # loaded from the cache: no compile, nothing said
    # without a cache directory (cache_dir() == ""), every call compiles: told, not cached
    assert run("from stringsplice import rattle_step as k\n"
               "k.on_compile(lambda cached: print('compiling', cached))\n"
               "k.NoCache().load_overload(None, None)\n"
               "k.NoCache().load_overload(None, None)\n") == "compiling False\n"


def test_the_compile_note_names_its_cost_and_cache(capsys: pytest.CaptureFixture[str]
                                                   ) -> None:
    from stringsplice.cli.simulate import COMPILE_SECONDS, compile_notice

    compile_notice(True)
    compile_notice(False)
    first, second = capsys.readouterr().err.splitlines()
    assert first.startswith("note: compiling the chain's step once") and COMPILE_SECONDS in first
    assert "cached in " in first and "for later runs" in first
    assert "every run compiles it" in second


@pytest.mark.slow
def test_first_simulate_says_it_compiles(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                         ) -> None:
    """End to end, through the installed command: an empty cache, the note once; then
    none. (Slow: the compile takes 5-10 s.)"""
    from cli_support import run_exe

    cache = tmp_path / "cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(cache))
    runs = [run_exe("simulate", "--kink", "0", "--n", "8", "--frames", "3", "--json",
                    cwd=tmp_path, timeout=300) for _ in range(2)]
    notes = [ln for ln in runs[0].stderr.splitlines() if "compiling" in ln]
    assert len(notes) == 1 and str(cache) in notes[0], runs[0].stderr
    assert "compiling" not in runs[1].stderr
