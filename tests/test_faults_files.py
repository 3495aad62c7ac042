"""plot against damaged files: a corpus of copies broken with h5py (tests/damage.py), and
the extremes of what the commands write (sweeps ending a few ulps below pi/2, tiny kinks
whose fields hold inf). Each damaged file: one line, ``malformed stringsplice file ...``
(or, for a broken header, another one-line refusal), exit 1, nothing written."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from cli_support import files_in, invoke
from damage import corpus

KINDS = {
    "solve": ("solve", "--kink", "4/9", "--fields", "all", "--frames", "5", "--points", "21"),
    "sweep": ("sweep", "--num", "20"),
    "simulate": ("simulate", "--kink", "0", "--n", "8", "--frames", "5"),
}


@pytest.fixture(scope="module")
def sources(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("sources")
    out = {}
    for kind, args in KINDS.items():
        out[kind] = d / f"{kind}.h5"
        invoke(*args, "-o", out[kind])
    return out


def damaged(kind: str, sources: dict[str, Path], directory: Path) -> list[tuple[str, Path]]:
    return corpus(sources[kind], kind, directory)


def check_corpus(kind: str, sources: dict[str, Path], directory: Path, drawn: bool) -> None:
    """Plot every damaged file; those that draw (an optional member removed) only if
    ``drawn`` (each takes a second)."""
    files = directory / "in"
    out = directory / "out"
    files.mkdir()
    out.mkdir()
    refused = 0
    for label, path in damaged(kind, sources, files):
        if label.endswith("removed") and not drawn:
            continue
        r = invoke("plot", path, "-o", out, "--force", ok=False)
        if r.exit_code == 0:  # an optional member removed: still a valid file
            assert label.endswith("removed"), label
            for p in out.iterdir():
                p.unlink()
            continue
        assert r.exit_code == 1, (label, r.stderr)
        lines = r.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error: "), (label, r.stderr)
        if not label.startswith(("@format ", "@format_version")):
            assert f"malformed stringsplice file '{path}': " in lines[0], (label, lines)
        assert len(lines[0]) < 300, label
        assert files_in(out) == [], label
        refused += 1
    assert refused >= 30  # the corpus is not empty


@pytest.mark.parametrize("kind", [  # solve's, simulate's corpus: 2 s, 4 s
    k if k == "sweep" else pytest.param(k, marks=pytest.mark.slow) for k in sorted(KINDS)])
def test_every_damaged_file_is_one_line(kind: str, sources: dict[str, Path],
                                        tmp_path: Path) -> None:
    check_corpus(kind, sources, tmp_path, drawn=False)


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_damaged_file_is_drawn_or_one_line(kind: str, sources: dict[str, Path],
                                                 tmp_path: Path) -> None:
    check_corpus(kind, sources, tmp_path, drawn=True)


def test_the_member_is_named(sources: dict[str, Path], tmp_path: Path) -> None:
    by_label = dict(damaged("solve", sources, tmp_path))
    cases = {
        "snapshots/x cut short": "dataset 'snapshots/x' has shape (4, 21), not (5, 21) (t, s)",
        "snapshots/t turned 2-D":
            "dataset 'snapshots/t' has shape (5, 1): a dimension scale is 1-D",
        "snapshots/sigma strings": "dataset 'snapshots/sigma' holds |S8 values, not floating point",
        "@half_window a string":
            "root attribute 'half_window' must be a finite number > 0 (not subnormal), not '0.5'",
        "@kink 2 values":
            "root attribute 'kink' must be a kink in [0, pi/2), not array([0.5, 0.6])",
        "@half_window zero":
            "root attribute 'half_window' must be a finite number > 0 (not subnormal), not 0.0",
    }
    for label, what in cases.items():
        r = invoke("plot", by_label[label], "-o", tmp_path, ok=False)
        assert r.stderr == f"Error: malformed stringsplice file '{by_label[label]}': {what}\n"


TOP = repr(math.nextafter(math.pi / 2, 0))


def _slow(*args: str) -> object:
    return pytest.param(args, marks=pytest.mark.slow)


@pytest.mark.parametrize("args", [
    _slow("sweep", "--from", "1.5707963", "--to", TOP, "--num", "2"),  # a figure each
    _slow("solve", "--kink", "5e-324", "--fields", "all", "--frames", "11", "--points", "21"),
    _slow("sweep", "--from", "1.5", "--to", TOP, "--num", "50"),
    _slow("sweep", "--from", TOP, "--to", TOP, "--num", "3"),
    _slow("sweep", "--from", "0", "--to", "0", "--num", "1"),
    _slow("solve", "--kink", TOP, "--frames", "11"),
])
def test_extremes_of_the_domain_are_drawn(tmp_path: Path, args: tuple[str, ...]) -> None:
    # FreeType's "raster overflow" came from a label placed 10^9 pixels away
    invoke(*args, "-o", tmp_path / "f.h5")
    r = invoke("plot", tmp_path / "f.h5", "-o", tmp_path)
    assert r.stdout.strip() and r.stderr == ""
