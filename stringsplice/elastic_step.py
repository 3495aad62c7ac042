"""The chain's elastic node forces, compiled (numba): bending and stretch on node positions.

Notation as in ``rattle_step``: node positions z_j = x_j + i y_j (j = 0..N, node N the
towed end), chords d_k = z_{k+1} - z_k, unit tangents t_k = d_k / |d_k|, forces F_j complex
(N+1,), added to in place.

Bending (module ``forces``): E_b = sum_j c_j (1 - t_{j-1} . t_j) = sum_j c_j (1 - cos
psi_j), psi_j the turning angle at node j (j = 1..N-1), and at a clamped towed end a ghost
tangent t_N along the clamp's direction. Its gradient needs no angle at all: dE/dt_k =
-(c_k t_{k-1} + c_{k+1} t_{k+1}), and dt_k/dd_k = (I - t_k t_k^T) / |d_k|.

Stretch: link k a spring of rest length h_k, T_k = EA (|d_k| / h_k - 1), F_k += T_k d_k/|d_k|,
F_{k+1} -= the same, E_s = sum_k EA h_k (|d_k|/h_k - 1)^2 / 2.

Each also returns a bound on the square of the fastest frequency its geometric
(force-dependent) stiffness adds, by Gershgorin's theorem on the blocks of M^-1 K: link k's
Hessian block has norm at most 3 |a_k| / |d_k|^2 (bending: the projection's and 1/|d|'s
derivatives; not needed for rigid links, where E_b equals the quadratic form
sum c_j |d_j/h_j - d_{j-1}/h_{j-1}|^2 / 2 on the constraint manifold) and
max(EA / h_k, |T_k| / |d_k|) (stretch), and node j's row of M^-1 K is bounded by 2 (1/m_j)
(the two blocks' norms).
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
def bending(z, stiff, clamp, im, F, out, inv_h, rigid):
    """F = the bending forces at positions z (N+1,) (assigned: the first force written);
    stiff (N+1,): c_j = EI / lbar_j at j = 1..N-1, c_N the clamp's (0: a hinge; c_0
    unused); clamp: the clamp's direction, a unit complex number (read only if c_N != 0);
    im (N+1,): 1/m_j (0 where prescribed). E_b = sum_j c_j (1 - t_{j-1} . t_j),
    t_k = d_k / |d_k| (t_N = clamp): link k feels a_k = dE/dt_k = -(c_k t_{k-1} +
    c_{k+1} t_{k+1}), and g_k = dE/dd_k = (a_k - t_k (t_k . a_k)) / |d_k|, across the
    link, gives F_k += g_k, F_{k+1} -= g_k (for rigid links g_k = tau_k n_k / h_k,
    tau_k = M_k - M_{k+1}, M_j = c_j sin psi_j). ``rigid``: the links keep their lengths
    (1/|d_k| = inv_h, to Newton's tolerance: no square root) and their geometric
    stiffness is not needed (module docstring). out[ENERGY], out[CLAMP_MOMENT] = E_b,
    M_N = c_N t_{N-1} x clamp; out[OMEGA2] = max_j 2 (1/m_j) sum of its links'
    3 |a_k| / |d_k|^2 (0 if rigid)."""
    n = z.size - 1
    energy = 0.0
    b_prev = 0.0
    geo = 0.0
    px = py = 0.0  # t_{k-1} (none before link 0)
    gpx = gpy = 0.0  # g_{k-1}
    dx, dy = z[1].real - z[0].real, z[1].imag - z[0].imag
    inv_r = inv_h[0] if rigid else 1.0 / math.sqrt(dx * dx + dy * dy)
    tx, ty = dx * inv_r, dy * inv_r
    for k in range(n):
        if k + 1 < n:
            dx, dy = z[k + 2].real - z[k + 1].real, z[k + 2].imag - z[k + 1].imag
            inv_next = inv_h[k + 1] if rigid else 1.0 / math.sqrt(dx * dx + dy * dy)
            nx, ny = dx * inv_next, dy * inv_next
        else:
            inv_next = 1.0
            nx, ny = clamp.real, clamp.imag
        ck, cn = stiff[k], stiff[k + 1]  # stiff[0] = 0: the free end
        ax, ay = -(ck * px + cn * nx), -(ck * py + cn * ny)
        ta = tx * ax + ty * ay
        gx, gy = (ax - ta * tx) * inv_r, (ay - ta * ty) * inv_r
        F[k] = complex(gx - gpx, gy - gpy)
        energy += cn * (1.0 - (tx * nx + ty * ny))
        if not rigid:
            b = 3.0 * math.sqrt(ax * ax + ay * ay) * inv_r * inv_r
            geo = max(geo, 2.0 * (b_prev + b) * im[k])
            b_prev = b
        px, py, tx, ty, inv_r, gpx, gpy = tx, ty, nx, ny, inv_next, gx, gy
    F[n] = complex(-gpx, -gpy)
    geo = max(geo, 2.0 * b_prev * im[n])
    out[ENERGY] = energy
    out[CLAMP_MOMENT] = stiff[n] * (px * clamp.imag - py * clamp.real)  # t_{N-1} x clamp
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


#: ``evaluate``'s summary beyond ``bending``'s and ``stretch``'s rows
TOTAL_OMEGA2, TOTAL_ENERGY = 6, 7
EVAL_SIZE = 8


@compiled
def evaluate(z, stiff, clamp, im, inv_h, bends, ea, hk, F, T, acc, gravity, out_b, out_s,
             total):
    """All the elastic forces in one call (``forces.ElasticForces.evaluate``): bending if
    ``bends``, stretch if ea > 0 (then the links are not rigid), F zeroed first if neither
    writes it; then the accelerations a_j = F_j / m_j + (0, -g) of the free nodes (node N
    prescribed: 0). total[TOTAL_OMEGA2] = the two geometric bounds added,
    total[TOTAL_ENERGY] = E_b + E_s."""
    n = z.size - 1
    stretchy = ea > 0.0
    energy = 0.0
    w2 = 0.0
    if bends:
        bending(z, stiff, clamp, im, F, out_b, inv_h, not stretchy)
        energy += out_b[ENERGY]
        w2 += out_b[OMEGA2]
    else:
        for j in range(n + 1):
            F[j] = 0j
    if stretchy:
        stretch(z, ea, hk, im, F, T, out_s)
        energy += out_s[ENERGY]
        w2 += out_s[OMEGA2]
    for j in range(n):
        f, g = F[j], im[j]
        acc[j] = complex(f.real * g, f.imag * g - gravity)
    acc[n] = 0j
    total[TOTAL_OMEGA2] = w2
    total[TOTAL_ENERGY] = energy
