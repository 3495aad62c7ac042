"""What an integrator is (the protocol ``run_chain`` calls) and what its run reports.

Light: no numpy at import (the command line reads the integrators' declarations).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

if TYPE_CHECKING:
    from ..chain import Chain, TowMotion

Progress = Callable[[float], None] | None
FloatArray = Any  # numpy's NDArray[np.float64]: numpy is not imported here


@dataclass(frozen=True)
class RunStats:
    """What an integrator reports besides the states: the least tension (value, time, s),
    the free end's greatest speed (speed, t, x, y), the tridiagonal solves (DOP853: one per
    right-hand side; RATTLE: its Newton and projection solves), accepted steps, seconds,
    and the rounding of the tensions it took the least from (RATTLE's multipliers,
    ``rattle.Geometry.tension_rounding``; 0 for tensions from the tension solve)."""

    min_tension: tuple[float, float, float]
    tip_max: tuple[float, float, float, float]
    nsolves: int
    nsteps: int
    wall_time: float
    cpu_time: float
    tension_rounding: float = 0.0


class Integrator(Protocol):
    """What ``run_chain`` calls: a frozen dataclass whose fields are its settings, each
    declared with ``stringsplice.settings.setting`` (name, bounds, help, meaning)."""

    #: The registry's key (``registry.INTEGRATORS``), recorded in files as ``integrator``.
    name: ClassVar[str]

    def run(self, chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
            t0: float, t1: float, frames: FloatArray, max_step: float,
            progress: Progress) -> tuple[FloatArray, RunStats]:
        """The states (theta, omega, W) at the frames, (nt, 2N+1), W the tow's work since
        t0 (the towed node's kinetic energy included), or, for an extensible chain, its
        ``engine.NodeStates``; and the run's statistics."""
        ...
