"""stringsplice: free-end pseudosolutions of a moving inextensible string.

Reference implementation of J. A. Hanna and C. D. Santangelo, "At the end of a moving
string". The core is pure numerics: no files, no terminal.

>>> import stringsplice as ss
>>> sol = ss.solve(0.0)
>>> float(sol.d2), float(sol.E)
(2.4, 0.16666666666666669)

Both halves are here: the solver (``solve``, ``Pseudosolution``, ``error_minimum``, ...)
and the simulation (``simulate``, ``simulate_model``, ``Simulation``, the integrators
``Rattle`` and ``DOP853`` with ``register`` for one's own, ``run_chain``, ``Chain``,
``compare_motion``, ``fit_points``, ``PathTow``, ...), each loaded on first use, so that
``import stringsplice`` loads neither numpy nor numba. ``stringsplice.simulate`` is the
module of that name, and calling it calls its function ``simulate`` (so
``ss.simulate(0.3, n=200)`` and ``from stringsplice.simulate import start_data`` both work).

>>> sim = ss.simulate(0.3, n=40, frames=5, integrator=ss.DOP853(1e-8, 1e-8))  # doctest: +SKIP
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from ._version import __version__
from .errors import (
    DomainError,
    KinkOutOfRange,
    NumeralError,
    ParameterError,
    StringspliceError,
)

# The numerical modules load on first use (PEP 562), so that `import stringsplice.cli`, and
# with it `stringsplice --help`, does not pay for numpy: the CLI's start-up budget is
# about that of importing click.
_LAZY = {
    "FIELD_NAMES": "fields", "Fields": "fields",
    "DEFAULT_RTOL": "optimum", "ErrorMinimum": "optimum", "error_minimum": "optimum",
    "MU_TILDE_PAPER": "params", "StringParams": "params",
    "SCENES": "pseudosolution", "Pseudosolution": "pseudosolution", "Scene": "pseudosolution",
    "make_scene": "pseudosolution",
    "KINK_MAX": "splice", "Conditions": "splice", "Splice": "splice",
    "check_kink": "splice", "conditions": "splice", "solve": "splice",
    "StraightSplice": "straight",
    # the simulation half
    "simulate_model": "simulate", "Simulation": "simulation", "compared": "simulation",
    "SimulateOptions": "options", "default_window": "window", "check_window": "window",
    "PseudosolutionTow": "pseudotow", "run_summary": "summary",
    "Chain": "chain", "SimulationFailed": "chain",
    "Integrator": "integrators", "INTEGRATORS": "integrators", "Rattle": "integrators",
    "DOP853": "integrators", "RunStats": "integrators", "register": "integrators",
    "setting": "integrators", "run_chain": "integrators", "ChainRun": "integrators",
    "PathTow": "tow", "Towed": "tow", "simulate_towed": "tow",
    "Motion": "compare", "Comparison": "compare", "ChainComparison": "compare",
    "compare_motion": "compare", "compare_chain": "compare",
    "Fit": "fit", "Points": "fit", "fit_points": "fit",
    "Measures": "measures", "of_simulation": "measures",
}

if TYPE_CHECKING:
    from .chain import Chain, SimulationFailed
    from .compare import ChainComparison, Comparison, Motion, compare_chain, compare_motion
    from .fields import FIELD_NAMES, Fields
    from .fit import Fit, Points, fit_points
    from .integrators import (
        DOP853,
        INTEGRATORS,
        ChainRun,
        Integrator,
        Rattle,
        RunStats,
        register,
        run_chain,
        setting,
    )
    from .measures import Measures, of_simulation
    from .optimum import DEFAULT_RTOL, ErrorMinimum, error_minimum
    from .options import SimulateOptions
    from .params import MU_TILDE_PAPER, StringParams
    from .pseudosolution import SCENES, Pseudosolution, Scene, make_scene
    from .pseudotow import PseudosolutionTow
    from .simulate import simulate_model
    from .simulation import Simulation, compared
    from .splice import KINK_MAX, Conditions, Splice, check_kink, conditions, solve
    from .straight import StraightSplice
    from .summary import run_summary
    from .tow import PathTow, Towed, simulate_towed
    from .window import check_window, default_window


def __getattr__(name: str) -> Any:
    if name == "simulate":  # the module, callable as its function simulate()
        return import_module(".simulate", __name__)
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | {"simulate"})


__all__ = [
    "DEFAULT_RTOL", "FIELD_NAMES", "KINK_MAX", "MU_TILDE_PAPER", "SCENES",
    "Conditions", "DomainError", "ErrorMinimum", "Fields", "KinkOutOfRange", "NumeralError",
    "ParameterError", "Pseudosolution", "Scene", "Splice", "StringParams",
    "StraightSplice", "StringspliceError", "check_kink", "conditions", "error_minimum",
    "make_scene", "solve",
    "__version__",
    # the simulation half
    "DOP853", "INTEGRATORS", "Chain", "ChainComparison", "ChainRun", "Comparison", "Fit",
    "Integrator", "Measures", "Motion", "PathTow", "Points", "PseudosolutionTow", "Rattle",
    "RunStats", "SimulateOptions", "Simulation", "SimulationFailed", "Towed",
    "check_window", "compare_chain", "compare_motion", "compared", "default_window",
    "fit_points", "of_simulation", "register", "run_chain", "run_summary", "setting",
    "simulate", "simulate_model", "simulate_towed",
]
