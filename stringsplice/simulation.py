"""A chain simulation beside its pseudosolution: the result type ``Simulation`` (the
chain's run and the pseudosolution at the same nodes and frames, with the derived
deviations, accelerations and energies) and ``compared``, which builds it from a run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .integrators import ChainRun, EnergyBalance
from .params import StringParams
from .pseudo_energy import cumulative_work, pseudo_energy
from .pseudosolution import Pseudosolution, Scene
from .reprs import summary_repr

FloatArray = NDArray[np.float64]

__all__ = ["Simulation", "compared"]


@dataclass(frozen=True)
class Simulation:
    """A chain simulation of one pseudosolution scene, with the pseudosolution beside it.

    Attributes
    ----------
    kink, E : the splice's kink (rad) and its relative error E (eq. properr).
    params, scene : the string and the scene's uniform velocity.
    t0, t1 : the simulated window (t0 the run's start, which may precede the first frame
        of ``times``); run : the chain's motion (``ChainRun``) at the frames.
    pseudo_x, pseudo_y, pseudo_vx, pseudo_vy : the pseudosolution's positions and velocities
        at the nodes (nt, N+1).
    pseudo_sigma : its stress at the link midpoints (nt, N), beside ``run.tension``.
    pseudo_free_end_acceleration : its free end's acceleration d^2X/dt^2(0, t) (nt, 2),
        the end piece's; infinite at t = 0, where A(t) ~ |t|^(-2/3).
    splice_point : s_m at each frame (nt,).
    pseudo_kinetic, pseudo_work : the continuum pseudosolution's kinetic energy and the work
        its towed end's tension does on it since t0 (nt,); equal changes mean it balances.
    projection_energy : the kinetic energy the start's impulse gave (> 0) or took (< 0):
        KE(t0) - the pseudosolution's KE at the nodes, over all N+1 nodes
        (``ChainStart.energy``).
    start : how the start was made consistent with rigid links ("mass" or "links").
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    kink: float
    E: float
    params: StringParams
    scene: Scene
    t0: float
    t1: float
    run: ChainRun
    pseudo_x: FloatArray
    pseudo_y: FloatArray
    pseudo_vx: FloatArray
    pseudo_vy: FloatArray
    pseudo_sigma: FloatArray
    pseudo_free_end_acceleration: FloatArray
    splice_point: FloatArray
    pseudo_kinetic: FloatArray
    pseudo_work: FloatArray
    projection_energy: float
    start: str = "mass"

    @property
    def t(self) -> FloatArray:
        return self.run.t

    @property
    def n(self) -> int:
        return self.run.chain.n

    @property
    def free_end(self) -> FloatArray:
        """The chain's free-end trajectory X(0, t), (nt, 2)."""
        return np.stack([self.run.x[:, 0], self.run.y[:, 0]], axis=-1)

    @property
    def pseudo_free_end(self) -> FloatArray:
        """The pseudosolution's free-end trajectory at the same frames, (nt, 2)."""
        return np.stack([self.pseudo_x[:, 0], self.pseudo_y[:, 0]], axis=-1)

    @property
    def deviation(self) -> FloatArray:
        """max over the nodes of |X_sim - X_pseudo| / L at each frame (nt,)."""
        d = np.hypot(self.run.x - self.pseudo_x, self.run.y - self.pseudo_y)
        return np.max(d, axis=-1) / self.params.length

    @property
    def free_end_distance(self) -> FloatArray:
        """|X_sim(0, t) - X_pseudo(0, t)| at each frame (nt,)."""
        return np.hypot(self.run.x[:, 0] - self.pseudo_x[:, 0],
                        self.run.y[:, 0] - self.pseudo_y[:, 0])

    @property
    def free_end_acceleration(self) -> FloatArray:
        """The chain's free-end acceleration T_0 e_0 / m_0 at each frame, (nt, 2)."""
        return self.run.free_end_acceleration

    @property
    def free_end_acceleration_error(self) -> FloatArray:
        """|a_chain(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)| at each frame (nt,).

        The free end's relative acceleration error: the quantity E (eq. properr) bounds
        for the pseudosolution's end piece, measured against the chain. NaN where the
        pseudosolution's acceleration is infinite (t = 0).
        """
        a_p = self.pseudo_free_end_acceleration
        norm_p = np.hypot(a_p[:, 0], a_p[:, 1])
        ok = np.isfinite(norm_p) & (norm_p > 0)
        d = self.free_end_acceleration - np.where(ok[:, None], a_p, 0.0)
        out = np.full(norm_p.shape, np.nan)
        out[ok] = np.hypot(d[ok, 0], d[ok, 1]) / norm_p[ok]
        return out

    @property
    def min_tension(self) -> float:
        return self.run.min_tension

    @property
    def compression(self) -> bool:
        """True if some link was ever compressed, beyond the tensions' rounding
        (``ChainRun.compression``): the string model breaks down there."""
        return self.run.compression

    @property
    def energy_residual(self) -> FloatArray:
        """The chain's KE(t) - KE(t0) - W(t) (nt,)."""
        return self.run.energy_residual

    @property
    def energy_balance(self) -> EnergyBalance:
        """The chain's balance in a few numbers (``integrators.EnergyBalance``)."""
        return self.run.energy_balance

    @property
    def relative_energy_residual(self) -> float:
        """The chain's max |KE - KE(t0) - W| over the energy it exchanged
        (``ChainRun.relative_energy_residual``)."""
        return self.run.relative_energy_residual

    @property
    def pseudo_energy_residual(self) -> FloatArray:
        """The pseudosolution's KE(t) - KE(t0) - W(t) (nt,): zero for a true motion."""
        return self.pseudo_kinetic - self.pseudo_kinetic[0] - self.pseudo_work

    @property
    def pseudo_relative_energy_residual(self) -> float:
        """The pseudosolution's max |KE - KE(t0) - W| / max KE."""
        return float(np.max(np.abs(self.pseudo_energy_residual))
                     / np.max(self.pseudo_kinetic))


def compared(model: Pseudosolution, run: ChainRun, times: FloatArray, energy: float,
             start: str, t0: float | None = None) -> Simulation:
    """The Simulation of a chain ``run`` (from any tow and start, begun at ``t0``) beside
    ``model``'s pseudosolution at the same material points (the chain's nodes s_j and link
    midpoints) and frames; ``t0`` the run's start (default the first frame: --times may
    begin after it). ``simulate_model``'s, and module ``tow``'s with --kink."""
    chain = run.chain
    ps = model.evaluate(chain.s[None, :], times[:, None], ("x", "y", "vx", "vy"))
    sig = model.evaluate(chain.s_link[None, :], times[:, None], ("sigma",))["sigma"]
    acc = model.evaluate(np.zeros_like(times), times, ("ax", "ay"))
    ke, _ = pseudo_energy(model, times)
    return Simulation(
        kink=float(model.splice.kink), E=float(model.splice.E), params=model.params,
        scene=model.scene, t0=float(times[0] if t0 is None else t0), t1=float(times[-1]),
        run=run,
        pseudo_x=ps["x"], pseudo_y=ps["y"], pseudo_vx=ps["vx"], pseudo_vy=ps["vy"],
        pseudo_sigma=sig, pseudo_free_end_acceleration=np.stack([acc["ax"], acc["ay"]], -1),
        splice_point=model.splice_point(times), pseudo_kinetic=ke,
        pseudo_work=cumulative_work(model, times), projection_energy=energy, start=start,
    )
