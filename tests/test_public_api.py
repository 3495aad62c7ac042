"""The package's public API (issue 26 item 5): both halves, the solver and the simulation,
from ``import stringsplice``, each name loaded on first use so that the import stays light."""

from __future__ import annotations

import subprocess
import sys
from importlib import import_module

import numpy as np

import stringsplice as ss

#: What ``import stringsplice`` must not load (the command line's start-up and the
#: simulation's compiled step).
HEAVY = ("numpy", "scipy", "numba", "mpmath", "h5py", "click", "matplotlib")


def test_import_stringsplice_loads_nothing_heavy() -> None:
    code = ("import sys, stringsplice; "
            f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "", out.stdout


def test_every_exported_name_is_its_module_s_object() -> None:
    names = ss.__all__
    assert len(set(names)) == len(names)
    assert set(names) <= set(dir(ss))
    for name in ("simulate", "simulate_model", "Simulation", "Rattle", "DOP853",
                 "compare_motion", "fit_points", "register", "run_chain", "solve"):
        assert name in names
    lazy = ss._LAZY  # noqa: SLF001 - the table the package's __getattr__ reads
    for name in names:
        value = getattr(ss, name)
        if name in lazy and name != "simulate":  # the module (next test)
            assert value is getattr(import_module(f"stringsplice.{lazy[name]}"), name), name


def test_simulate_is_callable_and_stays_the_module() -> None:
    from stringsplice import simulate as module
    from stringsplice.simulate import simulate, simulate_model

    assert ss.simulate is module is sys.modules["stringsplice.simulate"]
    assert callable(module.start_data)  # the module, as every import of it expects
    # calling it calls its function: the public API runs what the module path runs
    a = ss.simulate(0.3, n=20, frames=5)
    b = simulate_model(ss.Pseudosolution.from_kink(0.3), n=20, frames=5)
    c = simulate(0.3, n=20, frames=5)
    assert isinstance(a, ss.Simulation) and isinstance(a.run.integrator, ss.Rattle)
    for other in (b, c):
        assert np.array_equal(a.run.x, other.run.x) and np.array_equal(a.run.y, other.run.y)
