"""--accuracy (stringsplice.accuracy on simulate, compare --chain, sweep --simulate), the
influence extents and the E analogue's definition (stringsplice.measures), issue 27."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
from cli_support import invoke, strict_json

import stringsplice as ss
from stringsplice.accuracy import Accuracy, refine_until
from stringsplice.cli import refine as cli_refine
from stringsplice.errors import ParameterError
from stringsplice.measures import measures, of_simulation
from stringsplice.simulate import simulate_model


def series(values: Mapping[str, object]) -> tuple[list[int], object]:
    """A run function giving v_N = f(N) for each name, and the list of N it was asked for."""
    asked: list[int] = []

    def run(n: int) -> tuple[dict[str, float], float]:
        asked.append(n)
        return {k: float(f(n)) for k, f in values.items()}, 0.001 * n  # type: ignore[operator]
    return asked, run


def test_refine_until_stops_at_the_first_level_whose_bar_is_small_enough() -> None:
    # v_N = 1 + 1/N: first order, |e32| = 1/N at the finest N, GCI = 1.25 |e32| / (2 - 1)
    # = 1.25 / N; with N0 = 10 and tol = 1e-3 the first N with 1.25 / N <= 1e-3 is 1280
    # (9.8e-4; at 640, 1.95e-3)
    asked, run = series({"a": lambda n: 1 + 1 / n, "b": lambda n: 2.0})
    out = refine_until(run, 10, Accuracy(1e-3), ("a", "b"))
    assert out.met and out.links == (10, 20, 40, 80, 160, 320, 640, 1280) == tuple(asked)
    assert out.bars["a"].uncertainty == pytest.approx(1.25 / 1280, rel=1e-9)
    assert out.judged == ("a", "b")  # b is exact: converged with bar 0
    assert out.seconds == pytest.approx(0.001 * sum(asked))
    assert "met at N = 1280" in out.message and "a's, is 0.00098" in out.message


def test_refine_until_stops_at_the_bound_and_the_budget_saying_so() -> None:
    asked, run = series({"a": lambda n: 1 + 1 / n})
    out = refine_until(run, 10, Accuracy(1e-6, n_max=100), ("a",))
    assert not out.met and out.links == (10, 20, 40, 80)
    assert "stopped at N = 80, the next level, N = 160, is beyond the bound 100" in out.message
    assert "a's, is 0.016" in out.message  # 1.25 / 80
    # the times 0.01, 0.02, 0.04 s: the next, 0.08 s (growth 2), would pass 0.1 s in all
    asked, run = series({"a": lambda n: 1 + 1 / n})
    out = refine_until(run, 10, Accuracy(1e-6, budget=0.1), ("a",))
    assert out.links == (10, 20, 40) and "would pass the budget of 0.1 s" in out.message


def test_not_converged_measures_are_not_judged_unless_named() -> None:
    # b diverges (changes 10, 20, 40, ...): by default only a is judged, and 1.25 / N <= 0.02
    # from N = 80; named, b never meets
    asked, run = series({"a": lambda n: 1 + 1 / n, "b": lambda n: float(n)})
    out = refine_until(run, 10, Accuracy(0.02), ("a", "b"))
    assert out.met and out.judged == ("a",) and out.links[-1] == 80
    asked, run = series({"a": lambda n: 1 + 1 / n, "b": lambda n: float(n)})
    out = refine_until(run, 10, Accuracy(0.02, names=("b",), n_max=200), ("a", "b"))
    assert not out.met and "b not converged (diverging" in out.message
    asked, run = series({"b": lambda n: float(n)})
    out = refine_until(run, 10, Accuracy(0.02, n_max=50), ("b",))
    assert not out.met and "no quantity converged" in out.message


def test_an_accuracy_is_a_positive_number() -> None:
    for bad in (0.0, -1.0, math.nan, math.inf, True):
        with pytest.raises(ParameterError):
            Accuracy(bad)  # type: ignore[arg-type]
    with pytest.raises(ParameterError):
        Accuracy(1e-3, budget=0.0)


def test_simulate_accuracy_reports_n_time_steps_and_meets_its_bars() -> None:
    res = invoke("simulate", "--kink", "0", "--n", "20", "--frames", "21", "--accuracy",
                 "2e-3", "--json")
    out = strict_json(res.stdout)
    assert out["accuracy_met"] is True and out["accuracy"] == 2e-3
    ns = out["refine_n"]
    assert ns[0] == 20 and len(ns) >= 3
    assert all(b == 2 * a for a, b in zip(ns, ns[1:], strict=False))
    assert out["n"] == ns[-1]
    assert out["accuracy_of"] and all(out[f"{m}_converged"] for m in out["accuracy_of"])
    assert all(out[f"{m}_uncertainty"] <= 2e-3 for m in out["accuracy_of"])
    assert out["accuracy_wall_time"] >= out["wall_time"] > 0
    assert out["accuracy_nsteps"] > out["nsteps"] > 0
    assert f"met at N = {ns[-1]}" in res.stderr and f"{len(ns)} levels" in res.stderr
    # the levels before the last do not meet it (else it would have stopped there)
    from stringsplice.accuracy import judge

    model = ss.Pseudosolution.from_kink(0.0)
    vals = [of_simulation(model, simulate_model(model, n=n, frames=21)).values()
            for n in ns[:-1]]
    if len(vals) >= 3:
        assert not judge(vals, Accuracy(2e-3), cli_refine.MEASURES)[0]


def test_accuracy_usage_errors() -> None:
    for args in (("--accuracy", "1e-3", "--refine"), ("--budget", "5"),
                 ("--accuracy-of", "deviation_at_zero"),
                 ("--accuracy", "1e-3", "--accuracy-of", "nonsense"),
                 ("--accuracy", "1e-3", "--n", "3000"), ("--accuracy", "0")):
        res = invoke("simulate", "--kink", "0", "--frames", "11", *args, ok=False)
        assert res.exit_code == 2, (args, res.output)
        assert "Traceback" not in res.output


def test_accuracy_stops_at_the_budget_with_one_line(tmp_path: Path) -> None:
    res = invoke("simulate", "--kink", "0.3", "--n", "20", "--frames", "21", "--accuracy",
                 "1e-9", "--budget", "1e-6", "--json", "-o", str(tmp_path / "b.h5"))
    out = strict_json(res.stdout)
    assert out["accuracy_met"] is False and out["refine_n"] == [20]
    line = [x for x in res.stderr.splitlines() if x.startswith("warning: accuracy")]
    assert len(line) == 1 and "would pass the budget" in line[0]
    import h5py

    with h5py.File(tmp_path / "b.h5") as f:
        assert f.attrs["accuracy_met"] == 0 and f.attrs["accuracy"] == 1e-9


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_compare_chain_and_sweep_take_accuracy(tmp_path: Path) -> None:
    path = tmp_path / "s.h5"
    invoke("simulate", "--kink", "4/9", "--n", "24", "--frames", "21", "-o", str(path))
    out = strict_json(invoke("compare", str(path), "--chain", "--n", "12", "--accuracy",
                             "0.05", "--json").stdout)
    assert out["chain_accuracy_met"] is True and out["n"] == out["chain_refine_n"][-1]
    assert all(out[f"chain_{m}_uncertainty"] <= 0.05 for m in out["chain_accuracy_of"])
    sw = strict_json(invoke("sweep", "--simulate", "--from", "0", "--to", "0.2", "--num",
                            "2", "--n", "12", "--frames", "11", "--accuracy", "0.05",
                            "--workers", "1", "--json").stdout)
    assert sw["accuracy"]["tolerance"] == 0.05
    for r in sw["rows"]:
        assert r["accuracy_met"] == 1.0 and r["accuracy_n"] >= 48
        assert r["deviation_at_zero_converged"] in (0.0, 1.0)


def test_the_e_analogue_does_not_hang_on_the_time_step() -> None:
    # the chain's instantaneous tip acceleration rings at the grid's scale: its median
    # moved by 0.036 between Courant numbers 0.5 and 0.25 at N = 100 (kink 0.3), the
    # measure (second differences over the frames) by 3.2e-4; a ratio of 113, asked > 10
    from stringsplice.integrators import Rattle

    model = ss.Pseudosolution.from_kink(0.3)
    new, old = [], []
    for c in (0.5, 0.25):
        sim = simulate_model(model, n=100, integrator=Rattle(c, 0.1))
        new.append(of_simulation(model, sim).free_end_acceleration_error)
        old.append(measures(model, sim.t, sim.deviation, sim.t,
                            sim.free_end_acceleration_error, t0=sim.t0)
                   .free_end_acceleration_error)
    assert abs(old[0] - old[1]) > 10 * abs(new[0] - new[1])


def test_the_extents_are_the_localization_s_between_nodes() -> None:
    from stringsplice.localization import distance_map, influence_extent

    model = ss.Pseudosolution.from_kink(4 / 9)
    sim = simulate_model(model, n=40, frames=21)
    m = of_simulation(model, sim)
    d, s = distance_map(sim), sim.run.chain.s
    i0 = int(np.flatnonzero(sim.t == 0.0)[0])
    for name, f in (("extent_10", 0.1), ("extent_1", 0.01)):
        e = influence_extent(d, s, f, between_nodes=True)
        node = influence_extent(d, s, f)
        assert getattr(m, f"{name}_at_zero") == e[i0]
        assert node[i0] <= e[i0] <= node[i0] + 1 / 40  # within the link after the node
        before = (sim.t > sim.t0) & (sim.t < 0)
        assert getattr(m, f"{name}_median") == float(np.median(e[before]))
    assert 0.8 < m.extent_10_at_zero < m.extent_1_at_zero < 1.0


def test_simulate_reports_the_extents_and_the_run_s_start(tmp_path: Path) -> None:
    # --t0 before the first of --times: t0 is the run's start, and t_c is counted from it
    model = ss.Pseudosolution.from_kink(0.0)
    T = model.half_window
    out = strict_json(invoke("simulate", "--kink", "0", "--n", "20", "--t0",
                             repr(-0.84 * T), "--times", "-0.5,-0.25,0,0.25", "--json",
                             "-o", str(tmp_path / "t.h5")).stdout)
    from stringsplice.measures import transient_end

    assert out["t0"] == pytest.approx(-0.84 * T, rel=1e-15)
    assert out["free_end_acceleration_from"] == pytest.approx(transient_end(model,
                                                                            -0.84 * T))
    for name in ("extent_10_at_zero", "extent_1_at_zero", "extent_10_median",
                 "extent_1_median"):
        assert 0.5 < out[name] <= 1.0, name
    import h5py

    with h5py.File(tmp_path / "t.h5") as f:
        assert f.attrs["t0"] == out["t0"] and f.attrs["extent_10_at_zero"] == out[
            "extent_10_at_zero"]
    table = invoke("simulate", "--kink", "0", "--n", "20", "--frames", "11").output
    assert "extent_10_at_zero" in table and "extent_1_median" in table


def test_a_kink_without_a_bar_cannot_be_told_from_the_least() -> None:
    # sweep --simulate --refine's best: a refined row whose measure did not converge (NaN
    # bar) ties with the least; a row without refinement has no bar at all (0)
    from stringsplice.bestkink import locate

    grid = [0.0, 0.1, 0.2]
    rows = {0.0: {"m": 1.0, "m_uncertainty": 0.01}, 0.1: {"m": 2.0, "m_uncertainty": 0.01},
            0.2: {"m": 5.0, "m_uncertainty": math.nan}}
    best = locate(grid, rows, "m", lambda ks: {}, rounds=0)
    assert best is not None and best.kink == 0.0 and best.tied == (0.0, 0.2)
    plain = {k: {"m": v["m"]} for k, v in rows.items()}
    best = locate(grid, plain, "m", lambda ks: {}, rounds=0)
    assert best is not None and best.tied == (0.0,)
