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
    # `plot F` then `plot F --animate`: --animate redraws the figures too, so it is refused
    # (never overwrite silently), and the message says how to add just the animation
    src = tmp_path / "k.h5"
    invoke("solve", "--kink", "0", "--frames", "3", "--points", "10", "-o", src)
    invoke("plot", src, "-o", tmp_path)
    r = invoke("plot", src, "-o", tmp_path, "--animate", ok=False)
    assert r.exit_code == 2 and "--only gif writes the animation alone" in r.stderr
    assert not (tmp_path / "k-motion.gif").exists()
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
