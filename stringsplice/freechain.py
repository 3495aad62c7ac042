"""A chain whose towed end nothing prescribes (``loads.FreeEnd``: ``--tow none``, or
``--pull``, a force on node N), run by RATTLE with node N free (module ``loads``).

The start is the chain's (``Chain.start``, node N at the shape's own velocity), its
multipliers' first guess the tensions of the free chain (``loads.free_tensions``); the
forced step runs with ``Geometry.inv_mass_tow`` = 1/m_N and the model ``LoadForces``
(pull, drag, bending, gravity), its tow a dummy that prescribes nothing (velocity 0: the
constraint's power on node N is internal to the chain, and the work W is the model's:
the pull's F . v_N and the drag's). The frames are node states; their tensions are the
free chain's tension system at each frame, solved with the model's forces there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .chain import Chain
from .loads import FreeEnd, LoadForces, frame_forces, free_tensions
from .rattle import Geometry, RattleResult, State, integrate

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class FreeFrames:
    """A free chain's frames: link angles theta (nt, N) (link 0's followed through every
    step), node positions and velocities (nt, N+1), tensions (nt, N), the work of the
    loads since t0 (nt,), and the integrator's own result."""

    theta: FloatArray
    x: FloatArray
    y: FloatArray
    vx: FloatArray
    vy: FloatArray
    tension: FloatArray
    work: FloatArray
    result: RattleResult


def free_start(chain: Chain, tow: FreeEnd, theta0: FloatArray, omega0: FloatArray,
               t0: float) -> tuple[State, LoadForces, Geometry]:
    """RATTLE's state at t0 (node N where and as fast as ``tow`` starts it), the force
    model and the geometry with node N free."""
    tw0 = tow(t0)
    x, y = chain.positions(theta0, tw0[0])
    vx, vy = chain.velocities(theta0, omega0, tw0[1])
    z, v = x + 1j * y, vx + 1j * vy
    model = LoadForces(chain, tow)
    tension = free_tensions(chain, theta0, omega0, frame_forces(model, tow, t0, z, v))
    geo = Geometry(chain.links, 1.0 / chain.node_mass[:-1], chain.mu, chain.gravity,
                   inv_mass_tow=model.im_tow, wave_weight=chain.wave_weight)
    return State(z, v, tension.copy(), tension.copy()), model, geo


def no_tow(t: float) -> FloatArray:
    """What the forced step is told of a free node N: nothing moves it (no power)."""
    return np.zeros((3, 2))


def free_run(chain: Chain, tow: FreeEnd, start: tuple[State, LoadForces, Geometry],
             theta0: FloatArray, t0: float, frames: FloatArray,
             limits: tuple[float, float, float],
             progress: Callable[[float], None] | None) -> FreeFrames:
    """Run the free chain from ``start`` (``free_start`` of the angles ``theta0``) through
    ``frames``; ``limits``: RATTLE's courant, max_turn and max_step."""
    state, model, geo = start
    courant, max_turn, max_step = limits
    res = integrate(geo, no_tow, state, frames, t0, courant=courant, max_turn=max_turn,
                    max_step=max_step, progress=progress, forces=model)
    theta = np.unwrap(np.arctan2(np.diff(res.y, axis=-1), np.diff(res.x, axis=-1)), axis=-1)
    a = float(theta0[0])  # link 0's angle as followed through every step, from theta0[0]
    theta += (a - math.atan2(math.sin(a), math.cos(a)) + res.angle - theta[:, 0])[:, None]
    c, s = np.cos(theta), np.sin(theta)
    omega = (c * np.diff(res.vy, axis=-1) - s * np.diff(res.vx, axis=-1)) / chain.links
    tension = np.empty((frames.size, chain.n))
    for i, t in enumerate(frames):
        z, v = res.x[i] + 1j * res.y[i], res.vx[i] + 1j * res.vy[i]
        tension[i] = free_tensions(chain, theta[i], omega[i],
                                   frame_forces(model, tow, float(t), z, v))
    return FreeFrames(theta, res.x, res.y, res.vx, res.vy, tension, res.work, res)
