"""The plots draw typed objects from memory as they draw their files (issue 18): a
Simulation, a Comparison and a sweep's results give the same figures, line for line, as
the files written from them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import stringsplice as ss
from stringsplice.io import read
from stringsplice.plot import figures


def _lines(figs: dict[str, Any]) -> dict[tuple[str, int, int], np.ndarray]:
    return {(name, i, j): np.asarray(ln.get_xydata(), dtype=float)
            for name, fig in figs.items() for i, ax in enumerate(fig.axes)
            for j, ln in enumerate(ax.lines)}


def _same(memory: dict[str, Any], file: dict[str, Any]) -> None:
    assert set(memory) == set(file) and memory
    a, b = _lines(memory), _lines(file)
    assert a.keys() == b.keys() and a
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=str(k))
    titles = [[ax.get_title() for ax in f.axes] for f in (memory[n] for n in sorted(memory))]
    assert titles == [[ax.get_title() for ax in f.axes] for f in (file[n] for n in
                                                                  sorted(file))]


@pytest.mark.slow  # draws twice; the comparison stays
def test_a_simulation_plots_from_memory_as_from_its_file(tmp_path: Path) -> None:
    from stringsplice.io.simulate import write_simulation
    from stringsplice.simulate import simulate_model

    model = ss.Pseudosolution.from_kink(4 / 9)
    sim = simulate_model(model, n=12, frames=7)
    path = write_simulation(tmp_path / "s.h5", sim, model)
    _same(figures(sim), figures(read(path)))
    _same(figures(sim, model), figures(read(path)))


def test_a_comparison_plots_from_memory_as_from_its_file(tmp_path: Path) -> None:
    from stringsplice.compare import compare_chain, compare_motion
    from stringsplice.io.compare import write_compare
    from stringsplice.io.external import read_motion
    from stringsplice.io.simulate import write_simulation
    from stringsplice.simulate import simulate_model

    model = ss.Pseudosolution.from_kink(0.3)
    sim = simulate_model(model, n=12, frames=9)
    motion = read_motion(write_simulation(tmp_path / "s.h5", sim, model), None)
    result = compare_motion(model, motion)
    chain = compare_chain(motion, sim.run.chain.s, sim.run.x, sim.run.y, sim.deviation,
                          model.params.length)
    path = write_compare(tmp_path / "c.h5", result, model, chain)
    _same(figures(result, model, chain), figures(read(path)))
    with pytest.raises(TypeError, match="needs its model"):
        figures(result)


@pytest.mark.slow  # draws twice; the comparison stays
def test_sweep_results_plot_from_memory_as_from_the_file(tmp_path: Path) -> None:
    from cli_support import invoke

    from stringsplice.grid import kink_grid
    from stringsplice.io.memory import sweep_contents
    from stringsplice.kinksweep import KinkTask, sweep_kinks
    from stringsplice.optimum import error_minimum
    from stringsplice.simulate import SimulateOptions
    from stringsplice.splice import solve

    path = tmp_path / "w.h5"
    invoke("sweep", "--from", "0", "--to", "1.2", "--num", "3", "--simulate", "--n", "10",
           "--frames", "11", "--workers", "1", "-o", path)
    kinks = kink_grid(0, 1.2, 3)
    opts = SimulateOptions(n=10, frames=11)
    results = list(sweep_kinks([KinkTask(i, k, ss.StringParams(), "sym", opts)
                                for i, k in enumerate(kinks.tolist())]))
    memory = sweep_contents(solve(kinks), error_minimum(), results, opts)
    _same(figures(memory), figures(read(path)))
    assert {k: memory.attrs[k] for k in memory.attrs if k.startswith("simulate_")} == {
        k: v for k, v in read(path).attrs.items() if k.startswith("simulate_")}


def test_other_objects_are_refused() -> None:
    with pytest.raises(TypeError, match="cannot draw a dict"):
        figures({})
