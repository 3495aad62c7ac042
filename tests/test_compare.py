"""`stringsplice compare`: simulate's own output read back, the pseudosolution itself at
other points (0), shifted by a known delta (delta), every input format, and bad data."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import invoke, strict_json

import stringsplice as ss
from stringsplice.compare import Motion, compare_motion

FAST = ("--n", "12", "--frames", "9")
KINK = 0.3


@pytest.fixture(scope="module")
def simfile(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    path = tmp_path_factory.mktemp("cmp") / "sim.h5"
    out = invoke("simulate", "--kink", "4/9", *FAST, "--json", "-o", path).stdout
    return path, strict_json(out)


def pseudo_data(rng: np.random.Generator, kink: float = KINK, nt: int = 17,
                ns: int = 41) -> tuple[ss.Pseudosolution, np.ndarray, np.ndarray, dict]:
    """The pseudosolution at random, irregular (t, s): s from 0 to L, t inside (-T, T)."""
    ps = ss.Pseudosolution.from_kink(kink)
    T = ps.half_window
    t = np.sort(rng.uniform(-0.9 * T, 0.9 * T, nt))
    s = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, ns - 2)), [1.0]])
    return ps, t, s, ps.fields(s, t, ("x", "y", "sigma")).values


def write_h5(path: Path, t: np.ndarray, s: np.ndarray, f: dict, group: str | None = None,
             **extra: np.ndarray) -> Path:
    with h5py.File(path, "w") as h:
        g = h if group is None else h.create_group(group)
        for k, v in {"t": t, "s": s, "x": f["x"], "y": f["y"], "sigma": f["sigma"],
                     **extra}.items():
            g[k] = v
    return path


def test_simulate_output_gives_back_its_deviation(simfile: tuple[Path, dict]) -> None:
    path, sim = simfile
    got = strict_json(invoke("compare", path, "--json").stdout)
    with h5py.File(path) as f:
        frames = f["frames/deviation"][()]
    np.testing.assert_allclose(got["deviation"], frames, rtol=0, atol=1e-12)
    for k in ("max_deviation", "final_deviation", "max_free_end_distance"):
        assert abs(got[k] - sim[k]) <= 1e-12, k  # the names simulate uses, the same numbers
    assert got["kink"] == sim["kink"] and got["E"] == sim["E"]  # the file's own kink


def test_the_chain_on_the_same_frames_is_the_simulate_run(simfile: tuple[Path, dict]) -> None:
    path, sim = simfile
    got = strict_json(invoke("compare", path, "--chain", "--n", "12", "--json").stdout)
    assert got["data_chain_max_deviation"] == 0.0  # the same run, bit for bit
    assert got["chain_max_deviation"] == got["max_deviation"]


@pytest.mark.parametrize("seed", [1, 2])
def test_the_pseudosolution_itself_gives_zero(seed: int) -> None:
    ps, t, s, f = pseudo_data(np.random.default_rng(seed))
    c = compare_motion(ps, Motion(t, s, f["x"], f["y"], f["sigma"]))
    assert c.max_deviation <= 1e-9
    assert c.max_free_end_distance is not None and c.max_free_end_distance <= 1e-9
    assert c.max_tension_error is not None and c.max_tension_error <= 1e-9
    assert c.acceleration_t.size >= 10
    assert c.max_free_end_acceleration_error is not None
    assert c.max_free_end_acceleration_error <= 1e-9


def test_a_known_shift_gives_itself() -> None:
    ps, t, s, f = pseudo_data(np.random.default_rng(3))
    dx, dy, L = 3e-3, -4e-3, 1.0  # |delta| = 5e-3 L
    c = compare_motion(ps, Motion(t, s, f["x"] + dx, f["y"] + dy, 1.01 * f["sigma"]))
    np.testing.assert_allclose(c.deviation, 5e-3 / L, rtol=1e-9)
    assert c.free_end_distance is not None
    np.testing.assert_allclose(c.free_end_distance, 5e-3, rtol=1e-9)
    np.testing.assert_allclose(c.tension_error, 0.01, rtol=1e-9)  # sigma off by 1 %
    # a shift uniform in t has no acceleration (rounding of X / dt^2 only)
    assert c.max_free_end_acceleration_error is not None
    assert c.max_free_end_acceleration_error < 1e-6


def test_second_difference_is_exact_for_quadratics() -> None:
    from stringsplice.compare import second_difference

    t = np.sort(np.random.default_rng(4).uniform(-1, 1, 9))
    x = 3.0 * t**2 - t + 2.0
    np.testing.assert_allclose(second_difference(t, x), 6.0, rtol=1e-10)


def _long_csv(path: Path, t: np.ndarray, s: np.ndarray, f: dict, order: np.ndarray) -> Path:
    T, S = np.meshgrid(t, s, indexing="ij")
    cols = [T.ravel(), S.ravel(), f["x"].ravel(), f["y"].ravel(), f["sigma"].ravel()]
    rows = np.stack(cols, axis=-1)[order]
    lines = ["y,s,t,x,sigma"] + [f"{r[3]!r},{r[1]!r},{r[0]!r},{r[2]!r},{r[4]!r}"
                                 for r in rows.tolist()]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_every_format_reads_the_same_motion(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    ps, t, s, f = pseudo_data(rng, nt=7, ns=9)
    x = f["x"] + 2e-3  # a known deviation
    g = {**f, "x": x}
    xr = pytest.importorskip("xarray")
    paths = {
        "root": (write_h5(tmp_path / "a.h5", t, s, g), ()),
        "group": (write_h5(tmp_path / "b.h5", t, s, g, group="run/3"), ("--group", "run/3")),
        "csv": (_long_csv(tmp_path / "c.csv", t, s, g, rng.permutation(t.size * s.size)),
                ()),
    }
    ds = xr.Dataset({k: (("t", "s"), g[k]) for k in ("x", "y", "sigma")},
                    coords={"t": t, "s": s})
    ds.to_netcdf(tmp_path / "d.nc", engine="scipy")  # netCDF3: not HDF5, read by xarray
    paths["xarray"] = (tmp_path / "d.nc", ())
    for name, (path, extra) in paths.items():
        got = strict_json(invoke("compare", path, *extra, "--kink", KINK, "--json").stdout)
        np.testing.assert_allclose(got["deviation"], 2e-3, rtol=1e-9, err_msg=name)
        assert got["max_tension_error"] <= 1e-12, name
        assert got["frames"] == t.size and got["points"] == s.size, name


@pytest.mark.slow  # draws; test_plot_memory draws a comparison
def test_file_and_figure(tmp_path: Path) -> None:
    from stringsplice.io import read
    from stringsplice.plot import RENDERERS

    ps, t, s, f = pseudo_data(np.random.default_rng(6), nt=9, ns=11)
    src = write_h5(tmp_path / "in.h5", t, s, {**f, "y": f["y"] + 1e-3})
    out = tmp_path / "cmp.h5"
    invoke("compare", src, "--kink", KINK, "-o", out)
    c = read(out)
    assert c.kind == "compare"
    np.testing.assert_allclose(c.groups["frames"]["deviation"], 1e-3, rtol=1e-9)
    assert c.attrs["max_deviation"] == pytest.approx(1e-3, rel=1e-9)
    fig = RENDERERS["compare"](c)["compare"]
    line = next(ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "deviation")
    np.testing.assert_array_equal(line.get_ydata(), c.groups["frames"]["deviation"])
    invoke("plot", out, "-o", tmp_path)
    assert (tmp_path / "cmp-compare.png").stat().st_size > 10_000


def _bad(tmp_path: Path, **change: object) -> str:
    ps, t, s, f = pseudo_data(np.random.default_rng(7), nt=7, ns=9)
    arrays = {"t": t, "s": s, "x": f["x"], "y": f["y"], "sigma": f["sigma"]}
    arrays.update(change)  # type: ignore[arg-type]
    path = tmp_path / "bad.h5"
    with h5py.File(path, "w") as h:
        for k, v in arrays.items():
            if v is not None:
                h[k] = v
    r = invoke("compare", path, "--kink", KINK, ok=False)
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    return r.stderr


def test_bad_data_is_one_line(tmp_path: Path) -> None:
    ps, t, s, f = pseudo_data(np.random.default_rng(7), nt=7, ns=9)
    T = ps.half_window
    assert "shape" in _bad(tmp_path, x=f["x"][:, :-1])
    assert "shape" in _bad(tmp_path, sigma=f["sigma"][:-1])
    assert "increase" in _bad(tmp_path, t=t[::-1].copy())
    assert "increase" in _bad(tmp_path, s=np.concatenate([s[:4], s[3:4], s[5:]]))
    y = f["y"].copy()
    y[2, 3] = np.nan
    assert "NaN" in _bad(tmp_path, y=y)
    assert "outside [0, L]" in _bad(tmp_path, s=s * 1.1)
    assert "window" in _bad(tmp_path, t=np.linspace(-T, 0.5 * T, t.size))
    assert "not an inextensible" in _bad(tmp_path, x=1.1 * f["x"])
    assert "no dataset 'y'" in _bad(tmp_path, y=None)
    src = tmp_path / "bad.h5"  # the good file, told the wrong length
    write_h5(src, t, s, f)
    r = invoke("compare", src, "--kink", KINK, "--length", "2", ok=False)
    assert r.exit_code == 2 and "towed end" in r.stderr and r.stderr.count("\n") == 1


def test_bad_csv_is_one_line(tmp_path: Path) -> None:
    ps, t, s, f = pseudo_data(np.random.default_rng(8), nt=3, ns=4)
    good = _long_csv(tmp_path / "g.csv", t, s, f, np.arange(12))
    lines = good.read_text().splitlines()
    for name, text, want in (
        ("dup.csv", "\n".join(lines + lines[-1:]), "full (t, s) grid"),
        ("hole.csv", "\n".join(lines[:-1]), "full (t, s) grid"),
        ("head.csv", "a,b\n1,2\n", "lacks t, s, x, y"),
        ("text.csv", "\n".join(lines[:2] + ["1,2,x,4,5"]), "numbers"),
    ):
        (tmp_path / name).write_text(text + "\n")
        r = invoke("compare", tmp_path / name, "--kink", KINK, ok=False)
        assert r.exit_code == 2 and want in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_usage() -> None:
    r = invoke("compare", __file__, ok=False)  # no kink, and not a simulate file
    assert r.exit_code == 2 and "--kink" in r.stderr
    r = invoke("compare", __file__, "--kink", "0", "--n", "5", ok=False)
    assert r.exit_code == 2 and "--chain" in r.stderr


def test_the_docs_script_makes_a_file_compare_reads(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    doc = (Path(__file__).resolve().parents[1] / "docs" / "compare.md").read_text()
    script = doc.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(script, "docs/compare.md", "exec"), {})
    got = strict_json(invoke("compare", tmp_path / "theirs.h5", "--group", "run1",
                             "--kink", "0.3", "--json").stdout)
    sim = ss.Pseudosolution.from_kink(0.3)
    from stringsplice.simulate import simulate_model

    run = simulate_model(sim, n=50, frames=41)
    assert abs(got["max_deviation"] - float(np.max(run.deviation))) <= 1e-12
    assert got["frames"] == 41 and got["max_tension_error"] is not None
