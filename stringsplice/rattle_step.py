"""One RATTLE step of the chain, compiled (numba): the arithmetic of module ``rattle``.

Why compiled: a step is about a dozen passes over the N links and two to four tridiagonal
solves (one per Newton iteration for the lengths, one for the velocities). Written with
numpy, each pass was a separate call with its own overhead: about 80 calls, 0.25-0.3 ms a
step at N = 1600, of which the LAPACK solves were a third. Compiled, the passes are loops
and the step is 40-55 us (docs/simulation.md, "Step limits and where the time goes";
benchmarks/bench_rattle_step.py).

Notation as in ``rattle``: nodes j = 0..N (node N the towed end, prescribed), links
k = 0..N-1 with chords d_k = z_{k+1} - z_k stored as complex numbers, 1/m_j the inverse
masses of the free nodes (N,). An impulse w_k along d_k moves node k by +w_k d_k / m_k
and node k+1 by -w_k d_k / m_{k+1} ("kick"), none at node N.

Tridiagonal systems are solved by elimination from both ends toward the middle (a
twisted factorization, "burn at both ends"): the two recursions are independent, so the
processor overlaps their dependent divisions, which is what bounds a one-way Thomas sweep.
There is no pivoting. The velocity system is symmetric positive definite. The Newton
Jacobian G(D) M^-1 G(d)^T is that matrix at chords that moved by one step's turn, a small
perturbation of it. Elimination without pivoting is stable for both. A pivot that is not
finite makes the step fail, and the driver halves it.

The compiled functions take and fill preallocated arrays; none of them allocates.
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np


def _drop_bad_thread_count() -> None:
    """numba does not import with NUMBA_NUM_THREADS set to 0 or less (a ValueError from
    numba.np.ufunc.parallel) and warns for a value that is not an integer. The step never
    uses numba's threads (no parallel=True), so such a setting is dropped for this process
    (and the workers it starts), not allowed to stop the run."""
    value = os.environ.get("NUMBA_NUM_THREADS")
    if value is not None and not (value.strip().isdigit() and int(value) >= 1):
        del os.environ["NUMBA_NUM_THREADS"]


_drop_bad_thread_count()

from numba import config, njit  # noqa: E402 (after the environment is made importable)
from numba.core.caching import FunctionCache, NullCache  # noqa: E402


def cache_dir() -> str:
    """Where the compiled step is cached: the first of NUMBA_CACHE_DIR (if set), the user's
    cache directory ($XDG_CACHE_HOME or ~/.cache) under stringsplice/numba, and a private
    stringsplice-numba-UID in the temporary directory that can be made and written (as
    numba tests it, with a file) and is safe (:func:`trusted_dir`: numba loads pickles
    from its cache, and runs what they name); "" if none is, and the step is then compiled
    in every process instead."""
    places = [(Path(_setting()), False)] if _setting() else []
    try:
        home = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        places.append((home / "stringsplice" / "numba", False))
    except RuntimeError:  # no home directory to be found
        pass
    uid = getattr(os, "getuid", None)
    try:
        tmp = Path(tempfile.gettempdir()) / f"stringsplice-numba-{uid() if uid else 'user'}"
        places.append((tmp, True))
    except OSError:  # no usable temporary directory at all
        pass
    return next((str(p) for p, private in places if _usable(p, private)), "")


def _usable(where: Path, private: bool) -> bool:
    """Can ``where`` be made (0700) and a file written in it, and is it trusted? A
    ``private`` one (in a shared temporary directory, under a name others can guess) must
    also not be a symbolic link."""
    try:
        where.mkdir(mode=0o700, parents=True, exist_ok=True)
        if private and not stat.S_ISDIR(os.lstat(where).st_mode):
            return False
        if not trusted_dir(where):
            return False
        with tempfile.TemporaryFile(dir=where):
            return True
    except OSError:
        return False


def _owned(st: os.stat_result) -> bool:
    """Owned by this user or by root (who could do anything anyway)."""
    uid = getattr(os, "getuid", None)
    return uid is None or st.st_uid in (uid(), 0)


def trusted_dir(where: Path) -> bool:
    """Is ``where`` a directory that only this user (or root) can change, and so is every
    directory above it (a sticky one such as /tmp may be writable by all: nobody else can
    rename or remove what is ours in it)? A directory another user owns, or one others can
    write, could have its cache replaced by a crafted pickle."""
    real = Path(os.path.realpath(where))
    for i, p in enumerate([real, *real.parents]):
        st = os.lstat(p)
        if not stat.S_ISDIR(st.st_mode) or not _owned(st):
            return False
        if st.st_mode & 0o022 and (i == 0 or not st.st_mode & stat.S_ISVTX):
            return False
    return True


def _trusted_files(where: Path) -> bool:
    """Is every entry of the cache folder ``where`` (numba's, for this source directory) a
    regular file of ours that nobody else can write, the folder itself trusted? Checked
    when numba is about to unpickle from it, not only when the directory was chosen."""
    try:
        if not where.exists():
            return True  # nothing to load; numba makes it when it saves
        if not trusted_dir(where):
            return False
        with os.scandir(where) as it:
            for entry in it:
                st = entry.stat(follow_symlinks=False)
                if not stat.S_ISREG(st.st_mode) or not _owned(st) or st.st_mode & 0o022:
                    return False
        return True
    except OSError:
        return False


#: Told, once a process, that the step is about to be compiled: numba's cache held no entry
#: for it (the first run on a machine, a new numba, another CPU) or there is no cache.
#: ``listener(cached)``: whether the compiled step will be saved for later runs. The
#: command line says so on stderr; the library says nothing (:func:`on_compile`).
_LISTENERS: list[Callable[[bool], None]] = []
_TOLD: list[bool] = []


def on_compile(listener: Callable[[bool], None]) -> None:
    """Call ``listener(cached)`` just before the step is compiled in this process (at most
    once a process, and only when a compile really happens, not when numba loads it from
    its cache). A listener given twice is kept once."""
    if listener not in _LISTENERS:
        _LISTENERS.append(listener)


def _compiling(cached: bool) -> None:
    if not _TOLD:
        _TOLD.append(True)
        for listener in list(_LISTENERS):
            listener(cached)


class NoCache(NullCache):
    """numba's no-cache, telling :func:`on_compile`'s listeners of the compile it means."""

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        _compiling(False)
        return None


class CheckedCache(FunctionCache):
    """numba's cache of one function, loading only from a trusted folder
    (:func:`_trusted_files`), and discarding a damaged entry (a truncated or corrupt
    .nbi/.nbc file: numba would raise at every later call) so the step is compiled again
    and the cache rebuilt. A cache that cannot be saved to is a cost, not an error."""

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        if not _trusted_files(Path(self.cache_path)):
            _compiling(False)
            return None
        try:
            found = super().load_overload(sig, target_context)
        except Exception:  # noqa: BLE001 - any damage: compile again, rebuild the index
            with contextlib.suppress(Exception):
                self.flush()
            found = None
        if found is None:  # a miss: numba compiles now
            _compiling(True)
        return found

    def save_overload(self, sig: Any, data: Any) -> None:
        if not _trusted_files(Path(self.cache_path)):
            return
        with contextlib.suppress(Exception):
            super().save_overload(sig, data)


def _setting() -> str:
    # numba.config's settings are set at import from the environment, unknown to mypy
    return str(getattr(config, "CACHE_DIR", ""))


def compiled(fn: Callable[..., Any]) -> Any:
    """``njit``, cached in ``cache_dir()`` rather than beside this module, through
    :class:`CheckedCache`.

    numba's default cache is the package's own __pycache__. pip does not know those files,
    so ``pip uninstall`` leaves the folder behind, and an editable install of stringsplice
    in the same environment then imports that empty folder as a namespace package. numba
    chooses the cache's place when it decorates a function, from ``config.CACHE_DIR``, so
    the setting is made for these functions only and restored: other numba users in the
    process are not affected. Given a directory it cannot make, numba would fall back to
    the package's __pycache__ after all, so ``cache_dir`` tries its places first and, if
    none works, the step is not cached. error_model="numpy": a zero pivot gives inf or
    NaN, caught as a failed step, rather than raising ZeroDivisionError from compiled code."""
    old, where = _setting(), cache_dir()
    config.CACHE_DIR = where  # type: ignore[attr-defined]
    try:
        dispatcher = njit(cache=bool(where), nogil=True, error_model="numpy")(fn)
        # numba has no public way to choose the cache class
        dispatcher._cache = CheckedCache(dispatcher.py_func) if where else NoCache()  # type: ignore[attr-defined]
        return dispatcher
    finally:
        config.CACHE_DIR = old  # type: ignore[attr-defined]


EPS = float(np.finfo(np.float64).eps)

#: rows of the geometry array G (8, N) that ``rattle.Geometry`` packs for the kernel
HK, H2, INV_H, INV_MASS, TOL_H2, PROJ_DIAG, INV_H2, INV_TURN2 = range(8)
#: rows of the real work array (7, N): the three bands, the right side, the solution and
#: the two recursions' coefficients
BAND_A, BAND_B, BAND_C, RHS, SOL, CF, RF = range(7)
#: what ``step`` writes to ``out``: the largest T_k / h_k^2 and |v_{k+1} - v_k|^2 /
#: max(h_k, hbar/4)^2 (the next step's limits), the least position-stage tension and its
#: link, link 0's turn, the tow's power at the step's two ends, the free node's speed, the
#: largest |T_k| of the position stage (against which ``rattle`` weighs its rounding)
WAVE, RATE2, LAM_MIN, LAM_ARGMIN, TURN0, POWER_OLD, POWER_NEW, TIP_SPEED, LAM_MAX = range(9)
OUT_SIZE = 9


def mass_factors(inv_mass, im_tow=0.0):
    """The bands' mass factors (4, N), from 1/m_j of the free nodes (N,): Newton's
    2/m_k (below, row k), -2 (1/m_k + 1/m_{k+1}) (diagonal), 2/m_{k+1} (above), and the
    velocity projection's -1/m_{k+1} (above row k, below row k+1); 1/m_N = im_tow (0: the
    towed node is prescribed)."""
    im = np.asarray(inv_mass, dtype=np.float64)
    nxt = np.append(im[1:], im_tow)
    return np.stack([2.0 * im, -2.0 * (im + nxt), 2.0 * nxt, -nxt])


@compiled
def solve_tridiagonal(a, b, c, r, x, cf, rf):
    """x (n,) with a_k x_{k-1} + b_k x_k + c_k x_{k+1} = r_k (a_0, c_{n-1} ignored),
    eliminating from row 0 down and from row n-1 up to the middle row m = n // 2.
    cf, rf: work (n,). Returns False if the solution is not finite."""
    n = b.size
    m = n // 2
    ct = rt = cb = rb = 0.0
    for i in range(m):
        # rows above m: x_i = rf_i - cf_i x_{i+1}
        ai = a[i] if i > 0 else 0.0
        inv = 1.0 / (b[i] - ai * ct)
        ct = c[i] * inv
        rt = (r[i] - ai * rt) * inv
        cf[i] = ct
        rf[i] = rt
        # rows below m: x_j = rf_j - cf_j x_{j-1}
        j = n - 1 - i
        if j > m:
            cj = c[j] if j < n - 1 else 0.0
            inv = 1.0 / (b[j] - cj * cb)
            cb = a[j] * inv
            rb = (r[j] - cj * rb) * inv
            cf[j] = cb
            rf[j] = rb
    am = a[m] if m > 0 else 0.0
    cm = c[m] if m < n - 1 else 0.0
    xm = (r[m] - am * rt - cm * rb) / (b[m] - am * ct - cm * cb)
    x[m] = xm
    up = down = xm
    total = xm
    for i in range(1, max(m, n - 1 - m) + 1):
        if m - i >= 0:
            up = rf[m - i] - cf[m - i] * up
            x[m - i] = up
            total += up
        if m + i < n:
            down = rf[m + i] - cf[m + i] * down
            x[m + i] = down
            total += down
    return math.isfinite(total)


@compiled
def _kick(q, w, d, im, sign):
    """q += sign kick(w along d), in place; q (N+1,), w, d, im (N,). Node k receives
    (f_k - f_{k-1}) / m_k, f_k = sign w_k d_k (f_{-1} = 0): one pass, no node written
    twice, so the loop vectorizes."""
    f_prev = 0j
    for k in range(w.size):
        s, dk = sign * w[k], d[k]
        f = complex(s * dk.real, s * dk.imag)
        g = im[k]
        e = f - f_prev
        q[k] += complex(e.real * g, e.imag * g)
        f_prev = f


@compiled
def _drift(z, v, lam, dt, z_tow, G, q, w, d, gravity):
    """q = z + dt v - i dt^2 g / 2 (node N: the tow's new position; g the gravity along
    -y, a force m_j g on every node), d the old chords, w the first guess of the impulses
    from the last step's tensions, dt^2 T_k / (2 h_k)."""
    n = lam.size
    half = 0.5 * dt * dt
    fall = half * gravity
    inv_h = G[INV_H]
    for j in range(n):
        zj, vj = z[j], v[j]
        q[j] = complex(zj.real + dt * vj.real, zj.imag + dt * vj.imag - fall)
    q[n] = z_tow
    for j in range(n):
        d[j] = z[j + 1] - z[j]
    for j in range(n):
        w[j] = lam[j] * half * inv_h[j]


@compiled
def _residual(q, D, r, G, scale):
    """D the chords of q, r_k = |D_k|^2 - h_k^2; True if every
    |r_k| <= CONSTRAINT_TOL h_k^2 + scale h_k (a length error of about half that / h_k)."""
    h2, tol_h2, hk = G[H2], G[TOL_H2], G[HK]
    bad = 0
    for k in range(r.size):
        Dk = q[k + 1] - q[k]
        D[k] = Dk
        rk = Dk.real * Dk.real + Dk.imag * Dk.imag - h2[k]
        r[k] = rk
        bad += not abs(rk) <= tol_h2[k] + scale * hk[k]  # counts NaN
    return bad == 0


@compiled
def _jacobian(D, d, X, im2):
    """The Newton Jacobian of r in w, 2 D_k . A_kj, into the bands of X:
    2 (D_k . d_{k-1}) / m_k below, -2 (1/m_k + 1/m_{k+1}) D_k . d_k on the diagonal
    (1/m_N = 0), 2 (D_k . d_{k+1}) / m_{k+1} above. im2: ``mass_factors``. (D = P + A w
    with A as in the numpy reference, tests/rattle_reference.py.)"""
    n = D.size
    lower, diag, upper = X[BAND_A], X[BAND_B], X[BAND_C]
    f_lo, f_di, f_up = im2[0], im2[1], im2[2]
    for k in range(n):
        x, y = D[k], d[k]
        diag[k] = f_di[k] * (x.real * y.real + x.imag * y.imag)
    for k in range(n - 1):
        x, y = D[k], d[k + 1]
        upper[k] = f_up[k] * (x.real * y.real + x.imag * y.imag)
    for k in range(1, n):
        x, y = D[k], d[k - 1]
        lower[k] = f_lo[k] * (x.real * y.real + x.imag * y.imag)


@compiled
def _positions(z, v, lam, dt, z_tow, G, X, C, q, w, max_newton, length, im2, gravity):
    """The position stage: q = drift + kick(w) with every |q_{k+1} - q_k| = h_k, by Newton
    in the impulses w from the last step's tensions; at least one Newton step. C[0] holds
    the old chords, C[1] the new. Returns the Newton solves, or -1 if Newton failed."""
    d, D = C[0], C[1]
    _drift(z, v, lam, dt, z_tow, G, q, w, d, gravity)
    # the rounding of a difference of positions: every node lies within the chain's length
    # of the towed end (and within a step of that), so |coordinates| <= |tow's| + L
    scale = 8.0 * EPS * (max(abs(z_tow.real), abs(z_tow.imag)) + length)
    _kick(q, w, d, G[INV_MASS], 1.0)
    _residual(q, D, X[RHS], G, scale)
    for it in range(max_newton):
        _jacobian(D, d, X, im2)
        if not solve_tridiagonal(X[BAND_A], X[BAND_B], X[BAND_C], X[RHS], X[SOL], X[CF],
                                 X[RF]):
            return -1
        delta = X[SOL]
        for k in range(w.size):
            w[k] -= delta[k]
        _kick(q, delta, d, G[INV_MASS], -1.0)
        if _residual(q, D, X[RHS], G, scale):
            return it + 1
    return -1


@compiled
def _velocities(z, q, dt, v_tow, G, X, D, u, K, im2, gravity):
    """The velocity stage: u = (q - z)/dt - i dt g / 2 (node N: the tow's new velocity; the
    second half of gravity's kick), projected in
    the mass metric onto D_k . (u_{k+1} - u_k) = 0: u += kick(K along D) with
    A K = D_k . (u_{k+1} - u_k), A = (1/m_k + 1/m_{k+1}) h_k^2 on the diagonal,
    -(D_k . D_{k+1}) / m_{k+1} beside it. Returns False if the solve failed."""
    n = K.size
    idt = 1.0 / dt
    kick = 0.5 * dt * gravity
    for j in range(n):
        du = q[j] - z[j]
        u[j] = complex(du.real * idt, du.imag * idt - kick)
    u[n] = v_tow
    rhs = X[RHS]
    for k in range(n):
        Dk, du = D[k], u[k + 1] - u[k]
        rhs[k] = Dk.real * du.real + Dk.imag * du.imag
    upper, lower, f_up = X[BAND_C], X[BAND_A], im2[3]
    for k in range(n - 1):  # -(D_k . D_{k+1}) / m_{k+1}, above row k and below row k+1
        x, y = D[k], D[k + 1]
        off = f_up[k] * (x.real * y.real + x.imag * y.imag)
        upper[k] = off
        lower[k + 1] = off
    if not solve_tridiagonal(X[BAND_A], G[PROJ_DIAG], X[BAND_C], rhs, K, X[CF], X[RF]):
        return False
    _kick(u, K, D, G[INV_MASS], 1.0)
    return True


@compiled
def _summary(dt, v_tow_old, v_tow, G, C, u, w, K, out):
    """Impulses to tensions in place (w -> T of the position stage, K -> of the velocity
    stage), and ``out`` (the module's WAVE ... LAM_MAX)."""
    n = w.size
    to_lam = 2.0 / (dt * dt)
    to_nu = 2.0 / dt
    wave = rate2 = lmax = 0.0
    lmin = math.inf
    imin = 0
    total = 0.0  # NaN-aware: max() and < pass a NaN by
    for k in range(n):
        hk = G[HK, k]
        lk = w[k] * to_lam * hk
        nk = K[k] * to_nu * hk
        w[k] = lk
        K[k] = nk
        total += lk + nk
        wave = max(wave, max(lk, nk) * G[INV_H2, k])
        dv = u[k + 1] - u[k]
        rate2 = max(rate2, (dv.real * dv.real + dv.imag * dv.imag) * G[INV_TURN2, k])
        if lk < lmin:
            lmin = lk
            imin = k
        lmax = max(lmax, abs(lk))
    d, D = C[0], C[1]
    out[WAVE] = wave
    out[RATE2] = rate2
    out[LAM_MIN] = lmin
    out[LAM_ARGMIN] = imin
    a, b = d[0], D[0]
    out[TURN0] = math.atan2(a.real * b.imag - a.imag * b.real, a.real * b.real + a.imag * b.imag)
    e_old, e_new = d[n - 1], D[n - 1]
    ih = G[INV_H, n - 1]
    out[POWER_OLD] = w[n - 1] * ih * (e_old.real * v_tow_old.real + e_old.imag * v_tow_old.imag)
    out[POWER_NEW] = K[n - 1] * ih * (e_new.real * v_tow.real + e_new.imag * v_tow.imag)
    out[TIP_SPEED] = abs(u[0])
    out[LAM_MAX] = lmax
    return math.isfinite(total + wave + rate2)


@compiled
def step(z, v, lam, dt, z_tow, v_tow, v_tow_old, G, im2, X, C, q, u, w, K, max_newton,
         length, out, gravity):
    """One RATTLE step of length dt from (z, v) with the last position-stage tensions lam,
    into (q, u) and the new tensions (w: position stage, K: velocity stage).

    z_tow, v_tow: the towed end at t + dt; v_tow_old: its velocity at t. G (8, N): the
    geometry; im2 (4, N): the bands' ``mass_factors``; length: the chain's. X (7, N) and
    C (2, N): work. gravity: g >= 0 along -y, a force m_j g on every free node (0: none).
    Returns the tridiagonal solves taken, or -1 if the step failed (the driver halves it)."""
    solves = _positions(z, v, lam, dt, z_tow, G, X, C, q, w, max_newton, length, im2,
                        gravity)
    if solves < 0:
        return -1
    if not _velocities(z, q, dt, v_tow, G, X, C[1], u, K, im2, gravity):
        return -1
    if not _summary(dt, v_tow_old, v_tow, G, C, u, w, K, out):
        return -1
    return solves + 1


# --- the forced step: RATTLE with node forces F(q) in both kicks ----------------------
#
#     q^{n+1} = q^n + dt v^n + dt^2/2 M^-1 (F(q^n) + G^T lam),
#     v^{n+1} = (q^{n+1} - q^n)/dt + dt/2 M^-1 (F(q^{n+1}) + G^T nu),
#
# with the forces given as accelerations a_j = F_j / m_j + (0, -g) over all N+1 nodes
# (``acc``). ``step`` above is this with a = (0, -g), kept apart so that a chain with no
# force model runs exactly the code it ran before. The forced step comes in two stages,
# so that the driver can evaluate F(q^{n+1}) between them (``rattle.integrate``). Node N
# is prescribed when im_tow = 1/m_N is 0 (its position and velocity the tow's); with
# im_tow > 0 it is free like the others (a pulled end, a free chain), its mass in the
# bands (``mass_factors(inv_mass, im_tow)``). Without constraints (``constrained``
# False: an extensible chain) the two stages are velocity Verlet.


@compiled
def _drift_forced(z, v, lam, dt, z_tow, G, q, w, d, acc, im_tow):
    """q = z + dt v + dt^2 a / 2 over the free nodes (node N the tow's new position if
    im_tow = 0), d the old chords, w the first guess of the impulses (``_drift``)."""
    n = lam.size
    half = 0.5 * dt * dt
    inv_h = G[INV_H]
    for j in range(n + 1):
        zj, vj, aj = z[j], v[j], acc[j]
        q[j] = complex(zj.real + dt * vj.real + half * aj.real,
                       zj.imag + dt * vj.imag + half * aj.imag)
    if im_tow == 0.0:
        q[n] = z_tow
    for j in range(n):
        d[j] = z[j + 1] - z[j]
    for j in range(n):
        w[j] = lam[j] * half * inv_h[j]


@compiled
def _kick_tow(q, w, d, im_tow, sign):
    """Node N's share of a kick along the last chord, when it is free (im_tow > 0)."""
    if im_tow != 0.0:
        n = w.size
        s = sign * w[n - 1] * im_tow
        dk = d[n - 1]
        q[n] -= complex(s * dk.real, s * dk.imag)


@compiled
def positions_forced(z, v, lam, dt, z_tow, G, X, C, q, w, max_newton, length, im2, acc,
                     im_tow, constrained):
    """The forced position stage (``_positions`` with the accelerations ``acc``): Newton
    solves, or -1 if Newton failed; without constraints the drift alone (0 solves)."""
    d, D = C[0], C[1]
    _drift_forced(z, v, lam, dt, z_tow, G, q, w, d, acc, im_tow)
    if not constrained:
        for k in range(w.size):
            w[k] = 0.0
            D[k] = q[k + 1] - q[k]
        return 0
    scale = 8.0 * EPS * (max(abs(z_tow.real), abs(z_tow.imag)) + length)
    _kick(q, w, d, G[INV_MASS], 1.0)
    _kick_tow(q, w, d, im_tow, 1.0)
    _residual(q, D, X[RHS], G, scale)
    for it in range(max_newton):
        _jacobian(D, d, X, im2)
        if not solve_tridiagonal(X[BAND_A], X[BAND_B], X[BAND_C], X[RHS], X[SOL], X[CF],
                                 X[RF]):
            return -1
        delta = X[SOL]
        for k in range(w.size):
            w[k] -= delta[k]
        _kick(q, delta, d, G[INV_MASS], -1.0)
        _kick_tow(q, delta, d, im_tow, -1.0)
        if _residual(q, D, X[RHS], G, scale):
            return it + 1
    return -1


@compiled
def velocities_forced(z, q, dt, v_tow, G, X, D, u, K, im2, acc, im_tow, proj_diag,
                      constrained):
    """The forced velocity stage: u = (q - z)/dt + dt a / 2 (node N the tow's velocity if
    im_tow = 0), projected as in ``_velocities`` (the diagonal ``proj_diag`` counts a free
    node N); without constraints u alone (velocity Verlet's second half kick). False if
    the solve failed."""
    n = K.size
    idt = 1.0 / dt
    hdt = 0.5 * dt
    for j in range(n + 1):
        du, aj = q[j] - z[j], acc[j]
        u[j] = complex(du.real * idt + hdt * aj.real, du.imag * idt + hdt * aj.imag)
    if im_tow == 0.0:
        u[n] = v_tow
    if not constrained:
        for k in range(n):
            K[k] = 0.0
        return True
    rhs = X[RHS]
    for k in range(n):
        Dk, du = D[k], u[k + 1] - u[k]
        rhs[k] = Dk.real * du.real + Dk.imag * du.imag
    upper, lower, f_up = X[BAND_C], X[BAND_A], im2[3]
    for k in range(n - 1):
        x, y = D[k], D[k + 1]
        off = f_up[k] * (x.real * y.real + x.imag * y.imag)
        upper[k] = off
        lower[k + 1] = off
    if not solve_tridiagonal(X[BAND_A], proj_diag, X[BAND_C], rhs, K, X[CF], X[RF]):
        return False
    _kick(u, K, D, G[INV_MASS], 1.0)
    _kick_tow(u, K, D, im_tow, 1.0)
    return True


@compiled
def velocities_summary(z, q, dt, v_tow, v_tow_old, G, X, C, u, w, K, im2, acc, im_tow,
                       constrained, out):
    """``velocities_forced`` then ``_summary`` (the same quantities from the forced
    stages), one call: False if either failed."""
    if not velocities_forced(z, q, dt, v_tow, G, X, C[1], u, K, im2, acc, im_tow, G[PROJ_DIAG],
                             constrained):
        return False
    return _summary(dt, v_tow_old, v_tow, G, C, u, w, K, out)


@compiled
def accelerations(F, im, im_tow, gravity, acc):
    """a_j = F_j / m_j + (0, -g) for the free nodes j < N, and for node N if im_tow > 0
    (else 0: the tow prescribes it). F, acc: (N+1,) complex; im: (N,)."""
    n = im.size
    for j in range(n):
        f, g = F[j], im[j]
        acc[j] = complex(f.real * g, f.imag * g - gravity)
    f = F[n]
    acc[n] = complex(f.real * im_tow, f.imag * im_tow - gravity) if im_tow != 0.0 else 0j
