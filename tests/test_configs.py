"""configs/: each file reproduces its paper figure; config files are checked strictly."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from cli_support import CONFIGS, colours, files_in, invoke, strict_json
from figure_checks import snapshot_xy
from PIL import Image

from stringsplice import io as ssio
from stringsplice import plot as ssplot

V0 = 8 / (3 * math.sqrt(16 / 9))  # the paper's 8/(3 sqrt(mu_tilde)), L = 1


def check_image(path: Path, fig: object, dpi: int = 150) -> None:
    w, h = fig.get_size_inches() * dpi  # type: ignore[attr-defined]
    with Image.open(path) as im:
        assert abs(im.size[0] - w) <= 1 and abs(im.size[1] - h) <= 1, (im.size, w, h)
        px = np.asarray(im.convert("RGB"), dtype=float)
    assert px.std() > 10 and colours(px) > 50


def lines_by_gid(fig: object) -> dict[str, np.ndarray]:
    return {ln.get_gid(): np.asarray(ln.get_xydata())
            for ax in fig.axes for ln in ax.lines if ln.get_gid()}  # type: ignore[attr-defined]


def make(files: dict[str, Path], config: str) -> tuple[ssio.Contents, list[Path]]:
    """The config's file (conftest's config_files: written once per session), plotted
    beside it; returns the file and the figures."""
    h5 = files[Path(config).stem]
    figs = [Path(p) for p in invoke("plot", h5, "-o", h5.parent, "--force").stdout.split()]
    return ssio.read(h5), figs


def check_figures(c: ssio.Contents, figs: list[Path]) -> dict[str, dict[str, np.ndarray]]:
    """Every figure the plot command wrote: right size, not blank, and its lines are the
    file's arrays (the figure rebuilt from the file, as the command builds it)."""
    rebuilt = ssplot.RENDERERS[c.kind](c)
    assert sorted(p.name for p in figs) == sorted(f"{c.path.stem}-{n}.png" for n in rebuilt)
    out = {}
    for name, fig in rebuilt.items():
        check_image(c.path.parent / f"{c.path.stem}-{name}.png", fig)
        out[name] = lines_by_gid(fig)
    return out


def check_snapshots(c: ssio.Contents, got: dict[str, np.ndarray]) -> None:
    snap, traj = c.groups["snapshots"], c.groups["splice"]
    assert snap["t"].size == 11  # "eleven evenly spaced times between t = +-T"
    np.testing.assert_allclose(np.diff(snap["t"]), 2 * c.attrs["half_window"] / 10, rtol=1e-12)
    for i in range(11):  # the end piece and the bulk, joined
        np.testing.assert_array_equal(snapshot_xy(got, i), np.c_[snap["x"][i], snap["y"][i]])
    np.testing.assert_array_equal(got["trajectory"], np.c_[traj["x"], traj["y"]])


def check_figure1(c: ssio.Contents, got: dict[str, np.ndarray]) -> None:
    snap = c.groups["snapshots"]
    i = ssplot.figure1_frame(c)
    assert snap["t"][i] == pytest.approx(c.attrs["half_window"] / 5, rel=1e-12)
    for n in ("sigma", "kappa"):
        joined = np.concatenate([got[f"{n}-end"], got[f"{n}-bulk"]])
        np.testing.assert_array_equal(joined, np.c_[snap["s"], snap[n][i]])


@pytest.mark.slow  # draws at 150 dpi; test_figure_3_pulled, test_golden stay
def test_figures_1_and_2_continuous(config_files: dict[str, Path]) -> None:
    c, figs = make(config_files, "fig12-continuous.toml")
    a = c.attrs
    assert (a["kink"], a["c"], a["d2"]) == (0.0, 0.0, 2.4)  # "c = 0, d^2 = 2.4"
    assert a["E"] == pytest.approx(1 / 6, rel=1e-15)
    assert a["mu_tilde"] == 16 / 9 and a["length"] == 1.0 and a["scene"] == "sym"
    assert (a["scene_vx"], a["scene_vy"]) == (0.0, V0)
    got = check_figures(c, figs)
    check_snapshots(c, got["snapshots"])
    check_figure1(c, got["stress-curvature"])
    # the curvature diverges at the splice point for continuous tangents (Figure 1c)
    bulk = got["stress-curvature"]["kappa-bulk"][:, 1]
    assert bulk[0] > 10 * bulk[-1]


@pytest.mark.slow  # draws at 150 dpi; test_figure_3_pulled, test_golden stay
def test_figures_1_and_2_kinked(config_files: dict[str, Path]) -> None:
    c, figs = make(config_files, "fig12-kinked.toml")
    a = c.attrs
    assert a["kink"] == 4 / 9
    assert round(a["c"], 3) == 0.714 and round(a["d2"], 2) == 1.76  # the caption's values
    assert a["E"] == pytest.approx(1 / 6, abs=5e-4)
    got = check_figures(c, figs)
    check_snapshots(c, got["snapshots"])
    check_figure1(c, got["stress-curvature"])
    # "the overall angular phase shifts of both curves are ~ -2 pi/3"
    assert a["phase_shift"] == pytest.approx(-2 * math.pi / 3, abs=0.1)


@pytest.mark.slow  # draws at 150 dpi; test_golden checks the configs
def test_figure_3_pulled(config_files: dict[str, Path]) -> None:
    c, figs = make(config_files, "fig3-pulled.toml")
    a = c.attrs
    assert a["scene"] == "pull" and (a["c"], a["d2"]) == (0.0, 2.4)
    pe = abs(a["phi_e"])
    assert a["scene_vx"] == pytest.approx(V0 / math.tan(pe), rel=1e-15)  # eq. pulleq
    got = check_figures(c, figs)
    assert list(got) == ["snapshots"]
    check_snapshots(c, got["snapshots"])
    # "The splice point ... initially moves down and to the left, then reverses course"
    traj = c.groups["splice"]
    assert traj["x"][1] < traj["x"][0] and traj["y"][1] < traj["y"][0]
    assert traj["x"][-1] > traj["x"][0]


@pytest.mark.slow  # draws at 150 dpi; test_figure_3_pulled, test_golden stay
def test_sweep_of_E_against_kink(config_files: dict[str, Path], reference: dict) -> None:
    c, figs = make(config_files, "sweep-E.toml")
    g, a = c.groups["sweep"], c.attrs
    assert g["kink"][0] == 0.0 and g["kink"][-1] == 1.5 and g["kink"].size == 1501
    assert abs(a["minimum_kink"] - float(reference["error_minimum"]["kink"])) < 1e-10
    assert a["minimum_kink"] == pytest.approx(1 / 3, abs=0.01)  # "about 1/3 radian"
    flat = g["kink"] <= math.pi / 2 - 1
    assert np.all((g["E"][flat] > 0.15) & (g["E"][flat] < 0.24))  # "a bit more than 15%"
    assert np.all(g["E"][g["kink"] > 1.0] > 1.0)  # "growing large outside it"
    got = check_figures(c, figs)["sweep"]
    for n in ("E", "c", "d2"):
        np.testing.assert_array_equal(got[n], np.c_[g["kink"], g[n]])


# ---------------------------------------------------------------------------- strictness


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "c.toml"
    p.write_text(text)
    return p


BAD_CONFIGS = [
    ("solve", "kink = 0\nkinc = 1\n", "unknown key 'kinc'"),
    ("solve", "kink = 0\n[solve]\nframes = 3\n", "unknown key 'solve'"),
    ("solve", "kink = 0\noutput = 'x.h5'\n", "unknown key 'output'"),
    ("solve", "kink = 'abc'\n", "key 'kink': 'abc' is not a number"),
    ("solve", "kink = nan\n", "key 'kink': nan is not a finite number"),
    ("solve", "kink = inf\n", "key 'kink': inf is not a finite number"),
    ("solve", "kink = true\n", "key 'kink' must be a number"),
    ("solve", "kink = 2\n", "config key 'kink'"),
    ("solve", "kink = 0\nframes = 11.5\n", "key 'frames' must be an integer"),
    ("solve", "kink = 0\nframes = '11'\n", "key 'frames' must be an integer"),
    ("solve", "kink = 0\nframes = 0\n", "key 'frames': 0 is not in the range"),
    ("solve", "kink = 0\npoints = -4\n", "key 'points'"),
    ("solve", "kink = 0\nframes = 1_000_000_000\n", "key 'frames': 1000000000 is not in"),
    ("solve", "kink = 0\nframes = 1e20\n", "key 'frames' must be an integer"),
    ("sweep", "num = 9_000_000_000_000_000_000\n", "key 'num'"),
    ("solve", "kink = 0\nmu_tilde = -1\n", "key 'mu_tilde': -1 is not positive"),
    ("solve", "kink = 0\nscene = 'spin'\n", "key 'scene': 'spin' is not one of"),
    ("solve", "kink = 0\nscene = 1\n", "key 'scene' must be one of"),
    ("solve", "kink = 0\nfields = ['x', 'bogus']\n", "unknown field 'bogus'"),
    ("solve", "kink = 0\nfields = [1]\n", "key 'fields'"),
    ("solve", "kink = 0\ndigits = 30\n", "config key 'digits' needs --precision high"),
    ("solve", "kink = 0\nmu-tilde = 2\nmu_tilde = 3\n", "given twice"),
    ("solve", "kink = [0\n", "not valid TOML"),
    ("sweep", "from = 0\nto = 1.6\n", "config key 'to'"),
    ("sweep", "num = 0\n", "key 'num': 0 is not in the range"),
    ("sweep", "kink = 0.3\n", "unknown key 'kink' for 'sweep'"),
    ("sweep", "rtol = 1e-30\n", "config key 'rtol'"),
]


@pytest.mark.parametrize("command,text,words", BAD_CONFIGS,
                         ids=[f"{c}:{t.strip()}" for c, t, _ in BAD_CONFIGS])
def test_bad_config(tmp_path: Path, command: str, text: str, words: str) -> None:
    cfg = write(tmp_path, text)
    out = tmp_path / "out.h5"
    r = invoke(command, "--config", cfg, "-o", out, ok=False)
    assert r.exit_code == 2, r.output
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("Error:")]
    assert len(errors) == 1 and words in errors[0], r.stderr
    assert files_in(tmp_path) == ["c.toml"]


@pytest.mark.parametrize("data", [b"\xff\xfe = 1\n", b"kink = 0\n# caf\xe9 (latin-1)\n",
                                  "kink = 0\n".encode("utf-16")])
def test_config_that_is_not_utf8(tmp_path: Path, data: bytes) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_bytes(data)
    r = invoke("solve", "--config", cfg, "-o", tmp_path / "out.h5", ok=False)
    assert r.exit_code == 2
    assert r.stderr.splitlines() == [r.stderr.strip()]  # one line
    assert r.stderr.startswith(f"Error: config {cfg}: not UTF-8 text")
    assert "TOML files must be UTF-8" in r.stderr
    assert files_in(tmp_path) == ["c.toml"]


def test_missing_config_file(tmp_path: Path) -> None:
    r = invoke("solve", "--config", tmp_path / "nope.toml", ok=False)
    assert r.exit_code == 2 and "does not exist" in r.stderr


def test_command_line_overrides_the_file(tmp_path: Path) -> None:
    cfg = CONFIGS / "fig12-kinked.toml"
    from_file = strict_json(invoke("solve", "--config", cfg, "--json").stdout)
    assert from_file["kink"] == 4 / 9
    over = strict_json(invoke("solve", "--config", cfg, "--kink", "0.1", "--mu-tilde", "2",
                              "--json").stdout)
    assert over["kink"] == 0.1 and over["mu_tilde"] == 2.0
    h5 = tmp_path / "o.h5"
    invoke("solve", "--config", cfg, "--frames", "3", "--points", "9", "-o", h5)
    snap = ssio.read(h5).groups["snapshots"]
    assert snap["t"].size == 3 and snap["s"].size == 9
    sweep = strict_json(invoke("sweep", "--config", CONFIGS / "sweep-E.toml", "--num", "3",
                               "--json").stdout)
    assert sweep["grid"] == {"from": 0.0, "to": 1.5, "num": 3}


def test_dashes_and_underscores_are_the_same_key(tmp_path: Path) -> None:
    a = strict_json(invoke("solve", "--config", write(tmp_path, "kink = 0\nmu-tilde = 2\n"),
                           "--json").stdout)
    assert a["mu_tilde"] == 2.0


def test_every_config_names_its_command_in_a_comment() -> None:
    for cfg in sorted(CONFIGS.glob("*.toml")):
        text = cfg.read_text()
        assert f"--config configs/{cfg.name}" in text, cfg.name


def test_every_config_the_docs_name_exists() -> None:
    import re

    from cli_support import ROOT

    texts = [*(ROOT / "cli").glob("*.py"), ROOT / "README.md", *(ROOT / "docs").glob("*.md")]
    named = {m for p in texts if p.exists()
             for m in re.findall(r"configs/([\w.-]+\.toml)", p.read_text())}
    assert named, "no config is named anywhere"
    missing = sorted(n for n in named if not (CONFIGS / n).exists())
    assert not missing
