"""scipy's DOP853, kept for comparison: its declaration (the numerics: ``engine.DOP853Run``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from ..settings import check_declared, setting, settings_of

if TYPE_CHECKING:
    from ..chain import Chain, TowMotion
    from .protocol import FloatArray, Progress, RunStats

#: scipy's RK solvers raise rtol to 100 eps anyway; below the bounds the steps shrink
#: without end (``--atol 1e-300`` took 198 s at N = 10).
RTOL_MIN = 100 * 2.220446049250313e-16
ATOL_MIN = 1e-14
TOL_MAX = 0.1
SHRINK = "below, the integrator's steps shrink without end"


@dataclass(frozen=True)
class DOP853:
    """scipy's DOP853 on (theta, omega, W), tolerances ``rtol`` in [100 eps, 0.1] and
    ``atol`` in [1e-14, 0.1] on every state, one tension solve per right-hand side
    (``chain.chain_rhs``)."""

    name: ClassVar[str] = "dop853"
    #: The names table's word for it (the ``integrator`` row).
    brief: ClassVar[str] = "adaptive"
    summary: ClassVar[str] = "scipy's adaptive 8th order"
    #: DOP853's steps are estimated at its stability limit (the wave's CFL step, courant
    #: 1), which it takes about 2.5 times as often as that, each of 12 right-hand sides:
    #: 60 RATTLE steps (measured at N = 200: 1083 steps in 4.5 s).
    step_cost: ClassVar[float] = 60.0
    #: The scipy.integrate solver ``engine.DOP853Run`` drives (any of its adaptive
    #: methods taking rtol, atol, max_step, first_step).
    scipy_method: ClassVar[str] = "DOP853"
    rtol: float = setting(1e-8, low=RTOL_MIN, high=TOL_MAX, low_text="100*eps", why=SHRINK,
                          help="relative tolerance", meaning="relative tolerance",
                          sweep_flag="sim-rtol")
    atol: float = setting(1e-8, low=ATOL_MIN, high=TOL_MAX, low_text="1e-14", why=SHRINK,
                          help="absolute tolerance", meaning="absolute tolerance",
                          sweep_flag="sim-atol")

    def __post_init__(self) -> None:
        check_declared(self)

    def settings(self) -> dict[str, Any]:
        return settings_of(self)

    def run(self, chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
            t0: float, t1: float, frames: FloatArray, max_step: float,
            progress: Progress) -> tuple[FloatArray, RunStats]:
        from .engine import DOP853Run

        return DOP853Run.run(self, chain, tow, theta0, omega0, t0, t1, frames, max_step,
                             progress)
