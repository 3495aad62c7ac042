"""The true-error measures (stringsplice.measures), --refine and sweep --simulate's best kink."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from cli_support import invoke, strict_json
from scipy.integrate import quad

import stringsplice as ss
from stringsplice.bestkink import locate
from stringsplice.gci import convergence
from stringsplice.measures import (
    REFINED,
    bulk_crossing_time,
    compression_at_tip,
    measures,
    of_simulation,
    refined,
    transient_end,
)
from stringsplice.simulate import default_window, simulate_model


def test_the_bulk_crossing_time_is_the_wave_time_from_the_splice_point_to_the_tow() -> None:
    # independent quadrature (scipy's adaptive quad on the stress at single points)
    for kink in (0.0, 4 / 9):
        model = ss.Pseudosolution.from_kink(kink)
        t0, _ = default_window(model)
        sm = float(model.splice_point(t0))

        def slowness(s: float, m: ss.Pseudosolution = model, t: float = t0) -> float:
            sig = m.evaluate(np.array([s]), t, ("sigma",), piece="bulk")["sigma"][0]
            return 1.0 / math.sqrt(sig / m.params.mu)

        want, _ = quad(slowness, sm, model.params.length, epsabs=1e-12)
        assert bulk_crossing_time(model, t0, sm) == pytest.approx(want, rel=1e-10)
        assert transient_end(model, t0) == pytest.approx(t0 + want, rel=1e-10)
        assert 0.1 < want < 0.3  # the bulk's wave speed is about 1 over 0.2 L


def test_refined_names_the_gci_of_every_quantity() -> None:
    # v_N = 1 + 3 / N: first order, the GCI 1.25 |e32| / (2 - 1), Richardson the limit 1
    levels = [{"a": 1 + 3 / n, "b": 2.0 + (-1) ** k / n} for k, n in enumerate((100, 200, 400))]
    out = refined(levels, ("a", "b"))
    assert out["a"] == levels[-1]["a"] and out["a_converged"] is True
    assert out["a_uncertainty"] == pytest.approx(1.25 * 3 / 400, rel=1e-12)
    assert out["a_order"] == pytest.approx(1.0, abs=1e-12)
    assert out["a_richardson"] == pytest.approx(1.0, abs=1e-12)
    assert out["a_convergence"] == convergence([lv["a"] for lv in levels]).reason
    # b oscillates with a shrinking change (0.015 then 0.0075): at order 1, times 3
    assert out["b_converged"] and out["b_uncertainty"] == pytest.approx(3 * 0.0075)
    assert math.isnan(out["b_richardson"])
    two = refined(levels[:2], ("a",))
    assert two["a_uncertainty"] == pytest.approx(3 * 1.5 / 100) and "a_order" not in two


@pytest.mark.parametrize("start", [400])
def test_acceleration_error_agrees_at_n_n1_n2(start: int) -> None:
    # the issue's: at t0 alone the E analogue was 0.406, 1.66, 3.62 at N = 400, 401, 402
    got = [strict_json(invoke("simulate", "--kink", "4/9", "--n", str(n), "--json").stdout)
           for n in (start, start + 1, start + 2)]
    e = [g["free_end_acceleration_error"] for g in got]
    assert max(e) / min(e) - 1 < 0.10, e
    t0 = [g["free_end_acceleration_error_t0"] for g in got]
    assert max(t0) / min(t0) - 1 > 1.0  # the start's impulse alone: what the rule leaves out
    assert all(g["acceleration_frames"] >= 30 for g in got)


def test_simulate_refine_reports_the_uncertainty(tmp_path: Path) -> None:
    path = tmp_path / "r.h5"
    out = strict_json(invoke("simulate", "--kink", "0.3", "--n", "100", "--refine", "--json",
                             "-o", str(path)).stdout)
    runs = [simulate_model(ss.Pseudosolution.from_kink(0.3), n=n) for n in (100, 200)]
    m = [of_simulation(ss.Pseudosolution.from_kink(0.3), s).values() for s in runs]
    assert out["n"] == 200 and out["refine_n"] == [100, 200]
    for name in REFINED:
        assert out[name] == pytest.approx(m[1][name], rel=1e-12)
        # two levels: 3 |v_2N - v_N|, first order assumed (stringsplice.gci)
        assert out[f"{name}_uncertainty"] == pytest.approx(
            3 * abs(m[1][name] - m[0][name]), rel=1e-9, abs=1e-15)
        assert out[f"{name}_converged"] is True
    import h5py

    with h5py.File(path) as f:
        assert f.attrs["max_deviation_uncertainty"] == out["max_deviation_uncertainty"]
        assert f.attrs["refine_n"] == "100,200"
    table = invoke("simulate", "--kink", "0.3", "--n", "20", "--frames", "11",
                   "--refine").output
    assert "±" in table.split("max_deviation")[1].splitlines()[0]


def test_the_compression_warning_says_whose_it_is_once() -> None:
    res = invoke("simulate", "--kink", "0.3", "--n", "50", "--refine")
    lines = [x for x in res.stderr.splitlines() if "compression" in x]
    assert len(lines) == 1, res.stderr
    assert "free end's links" in lines[0] and "N = 50" in lines[0] and "N = 100" in lines[0]
    sim = simulate_model(ss.Pseudosolution.from_kink(0.3), n=50)
    assert sim.compression and compression_at_tip(sim.run)


def test_refine_bounds_and_scope() -> None:
    res = invoke("simulate", "--kink", "0", "--n", "6000", "--refine", ok=False)
    assert res.exit_code == 2 and "10^4" in res.output
    res = invoke("compare", "x.csv", "--kink", "0", "--refine", ok=False)
    assert res.exit_code == 2


def test_compare_chain_refine(tmp_path: Path) -> None:
    path = tmp_path / "s.h5"
    invoke("simulate", "--kink", "4/9", "--n", "24", "--frames", "21", "-o", str(path))
    out = strict_json(invoke("compare", str(path), "--chain", "--n", "12", "--refine",
                             "--json").stdout)
    assert out["n"] == 24 and out["chain_refine_n"] == [12, 24]
    assert out["chain_max_deviation"] == pytest.approx(out["max_deviation"])  # same chain
    assert out["chain_max_deviation_uncertainty"] > 0
    assert out["data_chain_max_deviation"] == 0.0


def test_locate_finds_a_parabola_minimum_between_grid_points() -> None:
    grid = [0.0, 0.1, 0.2, 0.3, 0.4]
    calls: list[float] = []

    def f(k: float) -> dict[str, float]:
        return {"m": (k - 0.1234) ** 2 + 1.0, "m_uncertainty": 1e-6}

    def evaluate(ks: list[float]) -> dict[float, dict[str, float]]:
        calls.extend(ks)
        return {k: f(k) for k in ks}

    rows = {k: f(k) for k in grid}
    best = locate(grid, rows, "m", evaluate)
    assert best is not None
    assert abs(best.kink - 0.1234) <= 0.1 / 16  # the last round's spacing
    assert best.kink_fit == pytest.approx(0.1234, abs=1e-9)  # a parabola is fit exactly
    assert best.interval[0] <= best.kink <= best.interval[1]
    assert best.tied == () and best.value <= min(r["m"] for r in rows.values())
    assert all(0.0 <= k <= 0.2 for k in calls) and best.evaluated == len(calls)


@pytest.mark.slow  # a sweep --refine, 1.6 s; simulate --refine stays
def test_sweep_refine_rows_and_best(tmp_path: Path) -> None:
    out = strict_json(invoke("sweep", "--simulate", "--from", "0", "--to", "0.4", "--num",
                             "3", "--n", "12", "--frames", "11", "--refine", "--workers",
                             "1", "--json").stdout)
    assert all("deviation_at_zero_uncertainty" in r for r in out["rows"])
    best = out["best"]["deviation_at_zero"]
    assert best["interval"][0] <= best["kink"] <= best["interval"][1]
    assert best["value"] <= min(r["deviation_at_zero"] for r in out["rows"])
    # the best is a real run at that kink: the same from the library, at N and 2N
    model = ss.Pseudosolution.from_kink(best["kink"])
    m = [of_simulation(model, simulate_model(model, n=n, frames=11)).values()
         for n in (12, 24)]
    assert best["value"] == pytest.approx(m[1]["deviation_at_zero"], rel=1e-12)
    assert best["uncertainty"] == pytest.approx(
        3 * abs(m[1]["deviation_at_zero"] - m[0]["deviation_at_zero"]), rel=1e-9, abs=1e-15)


@pytest.mark.slow
def test_sweep_refine_as_the_issue_asks() -> None:
    out = strict_json(invoke("sweep", "--simulate", "--from", "0", "--to", "0.6", "--num",
                             "7", "--n", "200", "--refine", "--json").stdout)
    assert all(math.isfinite(r["deviation_at_zero_uncertainty"]) for r in out["rows"])
    b = out["best"]["deviation_at_zero"]
    assert 0.0 < b["kink"] < 0.2 and b["value"] < 0.148


@pytest.mark.slow  # a sweep --refine, 1.4 s; simulate --refine stays
def test_sweep_file_holds_the_uncertainty_and_plot_draws_it(tmp_path: Path) -> None:
    path = tmp_path / "s.h5"
    invoke("sweep", "--simulate", "--from", "0", "--to", "0.4", "--num", "3", "--n", "12",
           "--frames", "11", "--refine", "--workers", "1", "-o", str(path))
    from stringsplice.io import read
    from stringsplice.plot.kinks import figures

    c = read(path)
    g = c.groups["sweep"]
    u = np.asarray(g["deviation_at_zero_uncertainty"])
    assert u.shape == (3,) and np.all(u > 0)
    assert c.attrs["best_deviation_at_zero_value"] <= np.min(g["deviation_at_zero"])
    ax = figures(c)["true-error"].axes[0]
    bars = next(col for col in ax.collections if col.get_gid() == "deviation_at_zero")
    half = [abs(seg[1][1] - seg[0][1]) / 2 for seg in bars.get_segments()]
    np.testing.assert_allclose(half, u, rtol=1e-12)


def test_a_refined_sidecar_row_is_taken_back() -> None:
    # a resumed sweep --refine keeps its finished kinks: the sidecar's rows hold the
    # refined columns too, and checked_row takes them (and refuses a row without them)
    from stringsplice.cli.simsweep import result_row
    from stringsplice.kinksweep import KinkTask, checked_row, measure
    from stringsplice.simulate import SimulateOptions

    opts = SimulateOptions(n=12, frames=11)
    tasks = [KinkTask(0, 0.2, ss.StringParams(), "sym", opts, refine=2)]
    row = json_round_trip(result_row(measure(tasks[0])))
    assert checked_row(row, tasks) == row
    short = {k: v for k, v in row.items() if not k.endswith("_uncertainty")}
    assert checked_row(short, tasks) is None
    bad = {**row, "max_deviation_uncertainty": -1.0}
    assert checked_row(bad, tasks) is None


def json_round_trip(row: dict) -> dict:
    import json

    return json.loads(json.dumps(row))


def test_each_declared_measure_has_its_function_and_every_output_its_row() -> None:
    # the one table (stringsplice.measure_table) drives every place a measure appears
    import ast

    from stringsplice import measure_table
    from stringsplice.cli import compare as cli_compare
    from stringsplice.cli import refine as cli_refine
    from stringsplice.io.names import SIMULATED_SWEEP_INFO, SUMMARY_INFO
    from stringsplice.kinksweep import SIMULATED_COLUMNS
    from stringsplice.measures import COMPUTE
    from stringsplice.plot.kinks import PANEL_B, PANELS

    tree = ast.parse(Path(measure_table.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imported <= {"__future__", "dataclasses", "typing"}  # light: parsed without numpy
    names = [m.name for m in measure_table.TABLE]
    assert len(set(names)) == len(names) and set(COMPUTE) == set(names)
    assert cli_refine.REFINED == measure_table.REFINED == tuple(names)
    summary = {n: u for n, u, _ in cli_compare.SUMMARY}
    chain = {n: u for n, u, _ in cli_compare.CHAIN_SUMMARY}
    for m in measure_table.TABLE:
        assert SUMMARY_INFO[m.name][1] == SIMULATED_SWEEP_INFO[m.name][1] == m.unit
        assert SIMULATED_SWEEP_INFO[f"{m.name}_uncertainty"][1] == m.unit
        assert m.name in SIMULATED_COLUMNS
        assert (m.name in summary) == bool(m.data)
        assert (f"chain_{m.name}" in chain) == (m.kind == "measure")
        assert (m.name in cli_refine.MEASURES) == m.judged
        assert (m.name in [p[0] for p in (*PANELS, *PANEL_B)]) == bool(m.panel)
    # each function against its definition (module docstring) on a hand-made motion
    model = ss.Pseudosolution.from_kink(0.3)
    T = float(model.half_window)
    t = np.linspace(-T, 0.5 * T, 7)  # t = 0 is frame 4
    dev = np.array([0.1, 0.5, 0.2, 0.3, 0.25, 0.4, 0.05])
    err = np.arange(7.0)
    got = measures(model, t, dev, t, err, t0=-T).values()
    assert list(got) == names
    keep = (t >= transient_end(model, -T)) & (t < 0)  # t_c <= t < 0
    assert keep.sum() >= 2 and got["free_end_acceleration_error"] == np.median(err[keep])
    assert got["deviation_at_zero"] == 0.25 and got["max_deviation"] == 0.5
    assert got["final_deviation"] == 0.05
    assert math.isnan(got["extent_10_at_zero"])  # no distance map given
