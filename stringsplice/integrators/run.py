"""``run_chain``: the chain from a state at t0 through the frames, by any integrator."""

from __future__ import annotations

import math

from numpy.typing import ArrayLike

from ..chain import Chain, TowMotion
from ..errors import ParameterError, plain
from .engine import ChainRun, chain_run, checked_state
from .protocol import Integrator, Progress
from .registry import DEFAULT_INTEGRATOR, as_integrator


def run_chain(
    chain: Chain,
    tow: TowMotion,
    theta0: ArrayLike,
    omega0: ArrayLike,
    t0: float,
    t1: float,
    *,
    t_eval: ArrayLike | None = None,
    integrator: Integrator | str = DEFAULT_INTEGRATOR,
    max_step: float = math.inf,
    progress: Progress = None,
) -> ChainRun:
    """Integrate the chain from the state (theta0, omega0) at t0 to t1.

    Parameters
    ----------
    tow : the towed end's motion, t -> (3, 2) array (position, velocity, acceleration).
    theta0, omega0 : initial link angles and rates, (N,) each (see ``Chain.project``).
    t_eval : frame times in [t0, t1], increasing; default 101 evenly spaced.
    integrator : ``Rattle()`` (default) or ``DOP853()``, with their settings (or the name
        of one, for its defaults); the run keeps it.
    max_step : the longest step it may take.
    progress : called with the simulated time after every accepted step.
    """
    t0, t1, th0, om0, frames = checked_state(chain, theta0, omega0, t0, t1, t_eval)
    integrator = as_integrator(integrator)
    if not float(max_step) > 0:
        raise ParameterError(f"max_step must be positive, got {plain(max_step)}")
    states, stats = integrator.run(chain, tow, th0, om0, t0, t1, frames, max_step, progress)
    return chain_run(chain, tow, frames, states, stats, integrator)
