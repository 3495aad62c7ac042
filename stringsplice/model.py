"""What every model (the pseudosolution, Appendix B's straight splice) offers its callers."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DomainError, ParameterError, plain
from .fields import Fields, check_names, grid_axis
from .params import StringParams

FloatArray = NDArray[np.float64]
Piece = Literal["bulk", "end", "end-exact"]
PIECES = ("bulk", "end", "end-exact")

#: Fields computed when a caller names none.
DEFAULT_NAMES = ("x", "y", "phi", "sigma", "kappa")


def evenly_spaced(t0: float, t1: float, n: int) -> FloatArray:
    """``numpy.linspace(t0, t1, n)``, with t = 0 exact: an inner value within
    4 eps |t1 - t0| of 0 is 0 (the ends stay t0 and t1). For many kinks linspace leaves a
    few 1e-17 to 1e-16 in the middle of the window [-T, T] (-5.6e-17 for 1.05 - 1e-9 rad),
    and t = 0 is where the splice point reaches the free end (s_m = 0, the end's
    acceleration infinite)."""
    t = np.linspace(t0, t1, n)
    inner = t[1:-1]  # a view
    inner[np.abs(inner) <= 4 * np.finfo(np.float64).eps * abs(t1 - t0)] = 0.0
    return t


class Model(ABC):
    """A spliced motion of the string: a bulk piece s_m(t) <= s <= L and an end piece
    0 <= s < s_m(t), defined for -T <= t <= T (``half_window``)."""

    params: StringParams
    #: True for a model that does not exist at t = 0 (Appendix B's straight splice).
    singular_at_zero = False

    @property
    @abstractmethod
    def half_window(self) -> float:
        """T: the model is defined for |t| <= T."""

    @abstractmethod
    def splice_point(self, t: ArrayLike) -> FloatArray:
        """s_m(t)."""

    @abstractmethod
    def splice_speed(self, t: ArrayLike) -> FloatArray:
        """d s_m / dt."""

    @abstractmethod
    def splice_time(self, s: ArrayLike) -> FloatArray:
        """|t| at which s_m(t) = s: the inverse of the splice point."""

    @abstractmethod
    def splice_trajectory(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s_m, x, y) of the splice point at times t."""

    @abstractmethod
    def _evaluate(
        self, s: FloatArray, t: FloatArray, names: tuple[str, ...], piece: Piece | None
    ) -> dict[str, FloatArray]:
        """Fields at points (s, t) of one shape; ``piece`` forces one piece's formulas."""

    def check_times(self, t: FloatArray) -> None:
        T = self.half_window
        if np.any(np.abs(t) > T):
            raise DomainError(
                f"t must lie in the window [-T, T] = [{plain(-T)}, {plain(T)}] (T: s_m reaches "
                "s = L)"
            )

    def check_arclength(self, s: FloatArray) -> None:
        L = self.params.length
        if np.any((s < 0) | (s > L)):
            raise DomainError(f"s must lie in [0, L] = [0, {plain(L)}]")

    def evaluate(
        self,
        s: ArrayLike,
        t: ArrayLike,
        names: Any = DEFAULT_NAMES,
        *,
        piece: Piece | None = None,
    ) -> dict[str, FloatArray]:
        """Fields at points (s, t), broadcast against each other (any shapes).

        ``piece=None`` uses the end formulas for s < s_m(t) and the bulk ones for s >= s_m;
        "bulk" or "end" forces one piece everywhere (the bulk only exists where
        s^(3/2) >= t^2/mu_tilde); "end-exact" is the end solution X^e before the
        position error is subtracted (pseudosolution only).
        """
        names = check_names(names)
        if piece is not None and piece not in PIECES:
            raise ParameterError(f"piece must be one of {PIECES} or None, got {piece!r}")
        S, T = np.broadcast_arrays(
            np.asarray(s, dtype=np.float64), np.asarray(t, dtype=np.float64)
        )
        if not (np.all(np.isfinite(S)) and np.all(np.isfinite(T))):
            raise ParameterError("s and t must be finite")
        self.check_times(T)
        if piece is None:
            self.check_arclength(S)
        return self._evaluate(S.copy(), T.copy(), names, piece)

    def fields(self, s: ArrayLike, t: ArrayLike, names: Any = DEFAULT_NAMES) -> Fields:
        """Fields on the grid t x s (arrays of shape (len(t), len(s)))."""
        s1, t1 = grid_axis("s", s), grid_axis("t", t)
        values = self.evaluate(s1[None, :], t1[:, None], names)
        return Fields(t=t1, s=s1, s_m=self.splice_point(t1), values=values)

    def snapshot_times(self, frames: int) -> FloatArray:
        """``frames`` instants evenly spaced over [-T, T] (the paper's Figures 2 and 3;
        with 11 frames t = T/5 is one of them, Figure 1). A model singular at t = 0
        (``singular_at_zero``) leaves out the middle instant of an odd ``frames``, the one
        meant to be t = 0: it then gives frames - 1 instants, and frames = 1 is refused."""
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
            raise ParameterError(f"frames must be an integer of at least 1, got {plain(frames)}")
        T = self.half_window
        n = int(frames)
        t = evenly_spaced(-T, T, n) if n > 1 else np.zeros(1)
        if self.singular_at_zero and n % 2 == 1:
            if n == 1:
                raise ParameterError("frames = 1 asks only for t = 0, where this model is "
                                     "singular: ask for at least 2")
            t = np.delete(t, n // 2)
        return t

    def times_at(self, fractions: ArrayLike) -> FloatArray:
        """Instants given as fractions of the half window, t = f T, -1 <= f <= 1 (the CLI's
        --times); checked like any time of the model (t = 0 refused where it is singular)."""
        f = grid_axis("times", fractions)
        if np.any(np.abs(f) > 1):
            raise DomainError(f"times are fractions of the half window T and must lie in "
                              f"[-1, 1], got {float(f[np.abs(f) > 1][0])!r}")
        t = f * self.half_window
        self.check_times(t)
        return t
