"""The chain's elastic node forces, compiled (numba): bending and stretch on node positions.

Notation as in ``rattle_step``: node positions z_j = x_j + i y_j (j = 0..N, node N the
towed end), chords d_k = z_{k+1} - z_k, forces F_j complex (N+1,), added to in place.

Bending (module ``forces``): E_b = sum_j c_j psi_j^2 / 2, psi_j = atan2(d_{j-1} x d_j,
d_{j-1} . d_j) the turning angle at node j (j = 1..N-1), and at the towed end, when
clamped, psi_N the angle from the last chord to the clamp's direction (a ghost chord
along it). With M_j = c_j psi_j (M_0 = 0 at the free end, M_N = 0 at a hinge), link k's
angle carries the torque tau_k = dE/dtheta_k = M_k - M_{k+1}, and d theta_k / d d_k =
i d_k / |d_k|^2, so F_k += tau_k i d_k / |d_k|^2 and F_{k+1} -= the same.

Stretch: link k a spring of rest length h_k, T_k = EA (|d_k| / h_k - 1), F_k += T_k d_k/|d_k|,
F_{k+1} -= the same, E_s = sum_k EA h_k (|d_k|/h_k - 1)^2 / 2.

Each also returns a bound on the square of the fastest frequency its geometric
(force-dependent) stiffness adds, by Gershgorin's theorem on the blocks of M^-1 K: link
k's Hessian block has norm |tau_k| / |d_k|^2 (bending) and max(EA / h_k, |T_k| / |d_k|)
(stretch), and node j's row of M^-1 K is bounded by 2 (1/m_j) (the two blocks' norms).
"""

from __future__ import annotations

import math

from .rattle_step import compiled

#: ``bending``'s and ``stretch``'s summary (``out``): the energy, the clamp's moment M_N
#: (bending), the Gershgorin bound on omega^2, the least tension and its link, the
#: largest |T| (stretch)
ENERGY, CLAMP_MOMENT, OMEGA2, T_MIN, T_ARGMIN, T_MAX = range(6)
OUT_SIZE = 6


@compiled
def bending(z, stiff, clamp, im, F, out):
    """F += the bending forces at positions z (N+1,); stiff (N+1,): c_j = EI / lbar_j at
    j = 1..N-1, c_N the clamp's (0: a hinge; c_0 unused); clamp: the clamp's direction,
    a unit complex number (read only if c_N != 0); im (N+1,): 1/m_j (0 where prescribed).
    out[ENERGY], out[CLAMP_MOMENT] = E_b, M_N; out[OMEGA2] = the geometric bound."""
    n = z.size - 1
    m_prev = 0.0
    energy = 0.0
    g_prev = 0.0
    geo = 0.0
    dk = z[1] - z[0]
    for k in range(n):
        dn = z[k + 2] - z[k + 1] if k + 1 < n else clamp
        c = stiff[k + 1]
        m_next = 0.0
        if c != 0.0:
            cross = dk.real * dn.imag - dk.imag * dn.real
            dot = dk.real * dn.real + dk.imag * dn.imag
            psi = math.atan2(cross, dot)
            m_next = c * psi
            energy += 0.5 * c * psi * psi
        tau = m_prev - m_next
        r2 = dk.real * dk.real + dk.imag * dk.imag
        s = tau / r2
        f = complex(-s * dk.imag, s * dk.real)
        F[k] += f
        F[k + 1] -= f
        g = abs(s)
        geo = max(geo, 2.0 * (g_prev + g) * im[k])
        g_prev = g
        m_prev = m_next
        dk = dn
    geo = max(geo, 2.0 * g_prev * im[n])
    out[ENERGY] = energy
    out[CLAMP_MOMENT] = m_prev
    out[OMEGA2] = geo


@compiled
def stretch(z, ea, hk, im, F, T, out):
    """F += the links' spring forces at positions z (N+1,), T (N,) their tensions
    EA (|d_k| / h_k - 1); im (N+1,) as in ``bending``. out[ENERGY] = E_s, out[OMEGA2] the
    bound, out[T_MIN], out[T_ARGMIN], out[T_MAX]."""
    n = hk.size
    energy = 0.0
    geo = 0.0
    b_prev = 0.0
    tmin = math.inf
    imin = 0
    tmax = 0.0
    for k in range(n):
        dk = z[k + 1] - z[k]
        r = abs(dk)
        h = hk[k]
        e = r / h - 1.0
        tk = ea * e
        T[k] = tk
        energy += 0.5 * ea * h * e * e
        s = tk / r
        f = complex(s * dk.real, s * dk.imag)
        F[k] += f
        F[k + 1] -= f
        b = max(ea / h, abs(s))
        geo = max(geo, 2.0 * (b_prev + b) * im[k])
        b_prev = b
        if tk < tmin:
            tmin = tk
            imin = k
        tmax = max(tmax, abs(tk))
    geo = max(geo, 2.0 * b_prev * im[n])
    out[ENERGY] = energy
    out[OMEGA2] = geo
    out[T_MIN] = tmin
    out[T_ARGMIN] = imin
    out[T_MAX] = tmax
