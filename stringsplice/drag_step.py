"""The drag forces on the chain's nodes, compiled (numba): ``loads.drag_forces``'s loop.

Notation as in ``rattle_step``: node positions z_j and velocities v_j complex (N+1,),
links k = 0..N-1 of rest length h_k. Link k, moving at its midpoint's velocity relative to
the flow, w = (v_k + v_{k+1})/2 - U, along its unit tangent e_k, feels
f_k = -h_k (CN |w_n|^p w_n + CT |w_t|^p w_t), half on each of its nodes (module ``loads``).
"""

from __future__ import annotations

import math

from .rattle_step import compiled


@compiled
def drag(z, v, hk, cn, ct, quadratic, flow, out, rate):
    """Assign the drag forces to ``out`` (N+1,) and each node's rate numerator, the sum of
    its links' h_k c_k / 2 (c = C linear, 2 C |w| quadratic: the force's derivative), to
    ``rate`` (N+1,); return the power sum_k f_k . (v_k + v_{k+1})/2."""
    n = hk.size
    for j in range(n + 1):
        out[j] = 0j
        rate[j] = 0.0
    power = 0.0
    for k in range(n):
        d = z[k + 1] - z[k]
        inv = 1.0 / math.sqrt(d.real * d.real + d.imag * d.imag)
        ex, ey = d.real * inv, d.imag * inv
        mx = 0.5 * (v[k].real + v[k + 1].real)
        my = 0.5 * (v[k].imag + v[k + 1].imag)
        wx, wy = mx - flow.real, my - flow.imag
        wt = wx * ex + wy * ey
        nx, ny = wx - wt * ex, wy - wt * ey
        a, b = cn, ct
        if quadratic:
            a, b = cn * math.sqrt(nx * nx + ny * ny), ct * abs(wt)
        fx = -hk[k] * (a * nx + b * wt * ex)
        fy = -hk[k] * (a * ny + b * wt * ey)
        half = complex(0.5 * fx, 0.5 * fy)
        out[k] += half
        out[k + 1] += half
        slope = 0.5 * hk[k] * max(a, b) * (2.0 if quadratic else 1.0)
        rate[k] += slope
        rate[k + 1] += slope
        power += fx * mx + fy * my
    return power
