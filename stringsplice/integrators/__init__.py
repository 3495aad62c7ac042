"""The chain's integrators, as a family (emcee's ``moves/``): one frozen class each.

An integrator is a frozen dataclass whose fields are its settings, each declared once with
:func:`setting` (``stringsplice.settings``: default, bounds, unit, help, meaning), with a
class attribute ``name`` and a method ``run`` that takes the chain from a state at t0
through the frames (:class:`Integrator`, the protocol; module ``protocol``).
``run_chain(..., integrator=Rattle())`` takes any of them, and its :class:`ChainRun` keeps
the object, so what a file or a table records (:func:`described`) is what ran.

* :class:`Rattle` (the default; module ``rattle``): RATTLE in node coordinates, steps of
  ``courant`` times the chain's CFL limit, no link turning by more than ``max_turn`` rad a
  step (module ``chain``'s docstring says why it is the default).
* :class:`DOP853` (module ``dop853``): scipy's adaptive 8th-order Runge-Kutta on (theta,
  omega, W) with tolerances ``rtol``, ``atol``, one tension solve per right-hand side.

``INTEGRATORS`` (module ``registry``) maps each name to its class; plugins add theirs
(``STRINGSPLICE_PLUGINS``, or the entry points ``stringsplice.integrators``:
docs/architecture.md, "Adding an integrator"). The declarations are light; the numerics
(module ``engine``: the runs, ``run_chain``, ``ChainRun``) load on first use.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from ..settings import Setting, check_declared, setting
from .dop853 import DOP853
from .protocol import Integrator, Progress, RunStats
from .rattle import Rattle
from .registry import (
    DEFAULT_INTEGRATOR,
    ENTRY_POINT_GROUP,
    INTEGRATORS,
    PLUGINS_VARIABLE,
    PluginError,
    as_integrator,
    described,
    integrator_named,
    integrator_settings,
    owners,
    recorded,
    register,
)

#: The numerics, loaded on first use (PEP 562): ``import stringsplice.integrators`` stays
#: light for the command line.
_ENGINE = ("CLOCK_RESOLUTION", "ENERGY_ROUNDING", "MAX_WORK", "STEP_OVERHEAD",
           "TENSION_ROUNDING", "ChainRun", "DOP853Run", "EnergyBalance", "RattleRun",
           "check_run_work", "check_work", "energy_balance", "frame_tension_rounding",
           "run_chain", "tow_step")

if TYPE_CHECKING:
    from .engine import (
        CLOCK_RESOLUTION,
        ENERGY_ROUNDING,
        MAX_WORK,
        STEP_OVERHEAD,
        TENSION_ROUNDING,
        ChainRun,
        DOP853Run,
        EnergyBalance,
        RattleRun,
        check_run_work,
        check_work,
        energy_balance,
        frame_tension_rounding,
        tow_step,
    )
    from .run import run_chain


def __getattr__(name: str) -> Any:
    if name not in _ENGINE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(".run" if name == "run_chain" else ".engine", __name__),
                    name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_ENGINE))


__all__ = [
    "DEFAULT_INTEGRATOR", "DOP853", "ENTRY_POINT_GROUP", "INTEGRATORS", "PLUGINS_VARIABLE",
    "Integrator", "PluginError", "Progress", "Rattle", "RunStats", "Setting",
    "as_integrator", "check_declared", "described", "integrator_named",
    "integrator_settings", "owners", "recorded", "register", "setting",
    # the numerics (_ENGINE)
    "CLOCK_RESOLUTION", "ENERGY_ROUNDING", "MAX_WORK", "STEP_OVERHEAD", "TENSION_ROUNDING",
    "ChainRun", "DOP853Run", "EnergyBalance", "RattleRun", "check_run_work", "check_work",
    "energy_balance", "frame_tension_rounding", "run_chain", "tow_step",
]
