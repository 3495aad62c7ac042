"""RATTLE, the default integrator: its declaration (the numerics: ``engine.RattleRun``,
module ``stringsplice.rattle``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from ..settings import check_declared, setting, settings_of

if TYPE_CHECKING:
    from ..chain import Chain, TowMotion
    from .protocol import FloatArray, Progress, RunStats


@dataclass(frozen=True)
class Rattle:
    """RATTLE (module ``rattle``): steps of ``courant`` (0, 1] times the CFL limit
    h_k / sqrt(T_k / mu), no link turning by more than ``max_turn`` (0, 1] rad a step,
    landing on the frames. Second order, exact link lengths; symplectic and time-reversible
    without drag (with it, second order but not symmetric: module ``loads``)."""

    name: ClassVar[str] = "rattle"
    #: The names table's word for it (the ``integrator`` row).
    brief: ClassVar[str] = "CFL steps"
    #: What --integrator's help says of it.
    summary: ClassVar[str] = ("second order, time-reversible without drag, steps set by the "
                              "chain's "
                              "wave speed")
    #: A step's cost in RATTLE steps (``engine.check_work``).
    step_cost: ClassVar[float] = 1.0
    courant: float = setting(
        0.5, low=0.0, high=1.0, low_open=True, why="the leapfrog CFL limit is 1",
        fix="use courant = 0.5 or less",
        help="the step as a fraction of the chain's CFL limit",
        meaning="step over the CFL limit h_k / sqrt(T_k / mu)")
    max_turn: float = setting(
        0.1, low=0.0, high=1.0, low_open=True, unit="rad",
        help="the most a link may turn in one step, rad",
        meaning="most a link may turn in one step")

    def __post_init__(self) -> None:
        check_declared(self)

    def settings(self) -> dict[str, Any]:
        return settings_of(self)

    def run(self, chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
            t0: float, t1: float, frames: FloatArray, max_step: float,
            progress: Progress) -> tuple[FloatArray, RunStats]:
        from .engine import RattleRun

        return RattleRun.run(self, chain, tow, theta0, omega0, t0, t1, frames, max_step,
                             progress)
