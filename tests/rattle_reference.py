"""The RATTLE step written with numpy and LAPACK, as it was before the step was compiled
(module ``stringsplice.rattle_step``): an independent reference for tests.

Same scheme, different arithmetic: vectorized array operations, the Newton Jacobian solved
by LAPACK's dgtsv (partial pivoting) and the velocity projection by dptsv (Cholesky), where
the kernel eliminates from both ends without pivoting. Agreement to rounding checks the
kernel's bands, kicks, recursions and bookkeeping.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgtsv, dptsv

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
EPS = float(np.finfo(np.float64).eps)


def _square(a: ComplexArray) -> FloatArray:
    return np.asarray(a.real**2 + a.imag**2)


def solve_positions(hk: FloatArray, im: FloatArray, p: ComplexArray, d: ComplexArray,
                    w0: FloatArray, tol: FloatArray) -> tuple[ComplexArray, FloatArray, int]:
    """q = p + kick(w) with |q_{k+1} - q_k| = h_k: Newton in w, dgtsv; |r_k| <= tol_k on
    r = |D|^2 - h^2. D = P + A w, A tridiagonal: -(1/m_k + 1/m_{k+1}) d_k on the diagonal,
    d_{k+1}/m_{k+1} above, d_{k-1}/m_k below (1/m_N = 0)."""
    imn = np.append(im[1:], 0.0)
    a0, aup, alo = -(im + imn) * d, im[1:] * d[1:], im[1:] * d[:-1]
    w = w0.copy()
    D = p[1:] - p[:-1] + a0 * w
    D[:-1] += aup * w[1:]
    D[1:] += alo * w[:-1]
    for it in range(1, 11):
        r = _square(D) - hk**2
        diag = 2 * (D * a0.conj()).real
        upper = 2 * (D[:-1] * aup.conj()).real
        lower = 2 * (D[1:] * alo.conj()).real
        _, _, _, step, info = dgtsv(lower, diag, upper, r)
        assert info == 0
        w -= step
        D -= a0 * step
        D[:-1] -= aup * step[1:]
        D[1:] -= alo * step[:-1]
        if np.all(np.abs(_square(D) - hk**2) <= tol):
            f = w * d
            q = p.copy()
            q[:-1] += f * im
            q[1:-1] -= f[:-1] * im[1:]
            return q, w, it
    raise AssertionError("the reference's Newton did not converge")


def project_velocities(hk: FloatArray, im: FloatArray, D: ComplexArray, u: ComplexArray
                       ) -> tuple[ComplexArray, FloatArray]:
    """The mass-metric projection onto D_k . (v_{k+1} - v_k) = 0, node N kept (dptsv)."""
    imn = np.append(im[1:], 0.0)
    off = -im[1:] * (D[:-1] * D[1:].conj()).real
    stretch = (D.conj() * (u[1:] - u[:-1])).real
    _, _, K, info = dptsv((im + imn) * hk**2, off, stretch)
    assert info == 0
    v = u.copy()
    f = K * D
    v[:-1] += f * im
    v[1:-1] -= f[:-1] * im[1:]
    return v, K


def step(hk: FloatArray, im: FloatArray, z: ComplexArray, v: ComplexArray, lam: FloatArray,
         dt: float, z_tow: complex, v_tow: complex, tol: FloatArray, gravity: float = 0.0
         ) -> tuple[ComplexArray, ComplexArray, FloatArray, FloatArray, int]:
    """One step: new positions, velocities, position- and velocity-stage tensions, solves;
    gravity g along -y kicks every free node by -i g dt/2 before and after the drift."""
    p = z + dt * (v - 0.5j * dt * gravity)
    p[-1] = z_tow
    scale = 0.5 * dt * dt / hk
    q, w, solves = solve_positions(hk, im, p, np.diff(z), lam * scale, tol)
    u = (q - z) / dt - 0.5j * dt * gravity
    u[-1] = v_tow
    vel, K = project_velocities(hk, im, np.diff(q), u)
    return q, vel, w / scale, K * (2.0 / dt) * hk, solves + 1
