"""The spliced pseudosolution of eqs. fisheq and pulleq, on any grid of (s, t).

For |t| <= T, with s_m(t) = ((c^2+1) t^2 / mu_tilde)^(2/3) (eq. sm):

* bulk, s >= s_m: the exact bulk solution (module ``bulk``);
* end, s < s_m: the straight segment X^e - X^err = X^b(s_m(t), t) + (s - s_m) e(phi_e),
  i.e. the end solution with the position error subtracted, which hangs from the bulk's
  splice point. Its angle is phi_e for t > 0 and -phi_e for t < 0; its stress is
  sigma^e = A(t) s with A = (4/9) mu d^2 s_m / t^2 (eq. slope).

A scene adds a uniform velocity V to every point: X -> X + V t.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import bulk
from .errors import DomainError, ParameterError
from .model import Model, Piece
from .params import StringParams
from .splice import Splice, solve

FloatArray = NDArray[np.float64]

SCENES = ("sym", "pull", "none")

#: The bulk's fields, in groups computed together, as functions of (s, t, w, phi, params):
#: w is the bulk root at (s, t) and phi = bulk.angle(t, w).
BULK_FIELDS: tuple[tuple[tuple[str, ...], Callable[..., tuple[Any, ...]]], ...] = (
    (("x", "y"), lambda s, t, w, phi, p: bulk.position(s, phi)),
    (("phi",), lambda s, t, w, phi, p: (phi,)),
    (("sigma",), lambda s, t, w, phi, p: (bulk.stress(s, p),)),
    (("kappa",), lambda s, t, w, phi, p: (bulk.curvature(s, t, w, p.length),)),
    (("vx", "vy"), lambda s, t, w, phi, p: bulk.velocity(s, phi, p)),
    (("ax", "ay"), lambda s, t, w, phi, p: bulk.acceleration(s, phi, w, p)),
)


@dataclass(frozen=True)
class Scene:
    """A uniform velocity (vx, vy) added to the whole pseudosolution.

    ``sym`` (eq. fisheq): (0, V0); ``pull`` (eq. pulleq): V0 (cot|phi_e|, 1), which makes
    the end segment move along itself at early times; ``none``: (0, 0); or any custom
    (vx, vy). V0 = 8 L^(1/4) / (3 sqrt(mu_tilde)) cancels the bulk's velocity at the towed end
    s = L at t = 0 (the paper's 8/(3 sqrt(mu_tilde)) for L = 1).
    """

    name: str
    vx: float
    vy: float


def make_scene(scene: str | tuple[float, float], splice: Splice) -> Scene:
    """The scene called ``scene`` for these constants, or a custom (vx, vy)."""
    if not isinstance(scene, str):
        vx, vy = (float(v) for v in scene)
        if not (np.isfinite(vx) and np.isfinite(vy)):
            raise ParameterError("a custom scene velocity must be two finite numbers")
        return Scene("custom", vx, vy)
    v0 = splice.params.speed_coefficient * splice.params.length**0.25
    if scene == "sym":
        return Scene("sym", 0.0, v0)
    if scene == "pull":
        pe = abs(float(splice.phi_e))
        return Scene("pull", v0 * np.cos(pe) / np.sin(pe), v0)
    if scene == "none":
        return Scene("none", 0.0, 0.0)
    raise ParameterError(f"unknown scene {scene!r}; choose from {', '.join(SCENES)} or (vx, vy)")


class Pseudosolution(Model):
    """The pseudosolution for one kink, in one scene.

    >>> ps = Pseudosolution.from_kink(4/9, scene="sym")
    >>> f = ps.fields(s=np.linspace(0, 1, 201), t=ps.snapshot_times(11))
    >>> f.x.shape
    (11, 201)
    """

    def __init__(self, splice: Splice, scene: str | tuple[float, float] = "sym") -> None:
        if splice.shape != ():
            raise ParameterError("a Pseudosolution takes the constants of a single kink")
        self.splice = splice.as_float()
        self.params = splice.params
        self.scene = make_scene(scene, self.splice)
        sp = self.splice
        # s_m^(3/2) = q t^2 with q = (c^2+1)/mu_tilde; roots taken apart (no overflow)
        c2p1 = 1.0 + float(sp.c) * float(sp.c)
        self._q23 = float((np.cbrt(c2p1) / np.cbrt(self.params.mu_tilde)) ** 2)
        self._tq = float(np.sqrt(self.params.mu_tilde / c2p1))  # splice_time = s^(3/4) tq
        pb, pe = float(sp.phi_b), float(sp.phi_e)
        # bulk splice-point position over s_m, and end direction, for t > 0
        self._b = (2 * np.cos(pb) - np.cos(2 * pb), 2 * np.sin(pb) + np.sin(2 * pb))
        self._e = (np.cos(pe), np.sin(pe))

    @classmethod
    def from_kink(
        cls,
        kink: float,
        params: StringParams | None = None,
        scene: str | tuple[float, float] = "sym",
    ) -> Pseudosolution:
        """Solve the splice for ``kink`` (rad, 0 <= kink < pi/2, or text such as ``"4/9"``;
        eqs. jumpx, jumpy) and build the pseudosolution in ``scene`` ("sym": eq. fisheq,
        "pull": eq. pulleq, "none", or a custom (vx, vy)).

        >>> float(Pseudosolution.from_kink("4/9").splice.c)
        0.7143321498367415
        """
        return cls(solve(kink, params), scene)

    def __repr__(self) -> str:
        sc = self.scene
        scene = repr(sc.name) if sc.name != "custom" else repr((sc.vx, sc.vy))
        return (f"Pseudosolution(kink={float(self.splice.kink)!r}, scene={scene}, "
                f"params={self.params!r})")

    @property
    def half_window(self) -> float:
        """T = splice_time(L) = sqrt(mu_tilde L^(3/2) / (c^2+1))."""
        return float(self.splice_time(self.params.length))

    def splice_point(self, t: ArrayLike) -> FloatArray:
        """s_m(t) = ((c^2+1)/mu_tilde)^(2/3) |t|^(4/3), eq. sm."""
        return self._q23 * np.cbrt(np.abs(np.asarray(t, dtype=np.float64))) ** 4

    def splice_speed(self, t: ArrayLike) -> FloatArray:
        """ds_m/dt = (4/3) ((c^2+1)/mu_tilde)^(2/3) sgn(t) |t|^(1/3)."""
        return (4.0 / 3.0) * self._q23 * np.cbrt(np.asarray(t, dtype=np.float64))

    def splice_time(self, s: ArrayLike) -> FloatArray:
        """|t| at which s_m = s: s^(3/4) (mu_tilde / (c^2+1))^(1/2)."""
        return np.asarray(s, dtype=np.float64) ** 0.75 * self._tq

    def splice_acceleration(self, t: ArrayLike) -> FloatArray:
        """d^2 s_m/dt^2 = (4/9) ((c^2+1)/mu_tilde)^(2/3) |t|^(-2/3); infinite at t = 0."""
        ct = np.cbrt(np.abs(np.asarray(t, dtype=np.float64))) ** 2
        out = np.full(ct.shape, np.inf)
        np.divide((4.0 / 9.0) * self._q23, ct, out=out, where=ct > 0)
        return out

    def splice_trajectory(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s_m, x, y) of the splice point at times t, scene velocity included."""
        t = np.asarray(t, dtype=np.float64)
        self.check_times(t)
        sm = self.splice_point(t)
        sg = np.sign(t)
        return sm, sm * self._b[0] + self.scene.vx * t, sg * sm * self._b[1] + self.scene.vy * t

    def _bulk_root(self, s: FloatArray, t: FloatArray, sm: FloatArray) -> FloatArray:
        """w = (mu_tilde s^(3/2) - t^2)^(1/2), anchored at the splice for s >= s_m.

        There w^2 = mu_tilde (s^(3/2) - s_m^(3/2)) + c^2 t^2 with
        s^(3/2) - s_m^(3/2) = (s - s_m)(s + sqrt(s s_m) + s_m)/(sqrt(s) + sqrt(s_m)): exactly
        w = c|t| at s = s_m, never negative, and (as a hypot of square roots) free of
        underflow for tiny t. Points below s_m (only with piece="bulk" forced) use
        ``bulk.root``, which raises below the critical s.
        """
        w = np.empty(s.shape)
        up = s >= sm
        su, smu = s[up], sm[up]
        rs, rm = np.sqrt(su), np.sqrt(smu)
        den = rs + rm
        ratio = np.zeros(su.shape)
        np.divide(su + rs * rm + smu, den, out=ratio, where=den > 0)
        lever = np.sqrt(self.params.mu_tilde) * np.sqrt(su - smu) * np.sqrt(ratio)
        w[up] = np.hypot(lever, float(self.splice.c) * np.abs(t[up]))
        if not up.all():
            w[~up] = bulk.root(s[~up], t[~up], self.params.mu_tilde)
        return w

    def _evaluate(
        self, s: FloatArray, t: FloatArray, names: tuple[str, ...], piece: Piece | None
    ) -> dict[str, FloatArray]:
        sm = self.splice_point(t)
        if piece is None:
            # s = 0 belongs to the end piece whenever t != 0, also where s_m underflows to 0
            on_end = (s < sm) | ((s == 0) & (t != 0))
        else:
            on_end = np.full(s.shape, piece != "bulk")
            if piece != "bulk" and np.any(t == 0):
                raise DomainError("the end piece does not exist at t = 0 (s_m(0) = 0)")
        out = {n: np.empty(s.shape) for n in names}
        if (~on_end).any():
            self._fill_bulk(out, ~on_end, s, t, sm, names)
        if on_end.any():
            self._fill_end(out, on_end, s, t, sm, names, exact=piece == "end-exact")
        V = (self.scene.vx, self.scene.vy)
        for i, n in enumerate(("x", "y")):
            if n in out:
                out[n] += V[i] * t
        for i, n in enumerate(("vx", "vy")):
            if n in out:
                out[n] += V[i]
        return out

    def _fill_bulk(self, out: dict[str, FloatArray], m: Any, s: FloatArray, t: FloatArray,
                   sm: FloatArray, names: tuple[str, ...]) -> None:
        """The bulk solution (module ``bulk``) where ``m``: each of BULK_FIELDS' groups
        computed only if one of its fields is asked for."""
        sb, tb = s[m], t[m]
        w = self._bulk_root(sb, tb, sm[m])
        phi = bulk.angle(tb, w)
        for group, compute in BULK_FIELDS:
            if any(n in names for n in group):
                for n, v in zip(group, compute(sb, tb, w, phi, self.params), strict=True):
                    if n in names:
                        out[n][m] = v

    def _fill_end(self, out: dict[str, FloatArray], m: Any, s: FloatArray, t: FloatArray,
                  sm: FloatArray, names: tuple[str, ...], exact: bool) -> None:
        se, te, sme = s[m], t[m], sm[m]
        sg = np.sign(te)  # never 0: the end piece needs t != 0
        ex, ey = self._e[0], sg * self._e[1]
        bx, by = self._b[0], sg * self._b[1]
        d2 = float(self.splice.d2)
        sdot, sddot = self.splice_speed(te), self.splice_acceleration(te)
        if exact:
            # X^e = (s + d^2 s_m) e: the end solution before X^err is subtracted
            px, py = (se + d2 * sme) * ex, (se + d2 * sme) * ey
            vel = (d2 * sdot * ex, d2 * sdot * ey)
            acc = (d2 * sddot * ex, d2 * sddot * ey)
        else:
            # X^e - X^err = s_m b + (s - s_m) e: a rigid translation of the segment
            px, py = sme * bx + (se - sme) * ex, sme * by + (se - sme) * ey
            vel = (sdot * (bx - ex), sdot * (by - ey))
            acc = (sddot * (bx - ex), sddot * (by - ey))
        vals = {"x": px, "y": py, "vx": vel[0], "vy": vel[1], "ax": acc[0], "ay": acc[1]}
        for n in ("x", "y", "vx", "vy", "ax", "ay"):
            if n in names:
                out[n][m] = vals[n]
        if "phi" in names:
            out["phi"][m] = sg * float(self.splice.phi_e)
        if "kappa" in names:
            out["kappa"][m] = 0.0
        if "sigma" in names:
            # sigma^e = A(t) s, A = (4/9) mu d^2 s_m/t^2 = mu d^2 (d^2 s_m/dt^2)
            out["sigma"][m] = self.params.mu * d2 * sddot * se
