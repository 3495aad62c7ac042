"""Errors of a run against a reference run, at common material points s."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .runs import FloatArray, Run


def at_points(ref: Run, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The reference's node positions interpolated (linearly in s) at material points s,
    (nt, len(s)) each: second order in the reference's links, which are the finest."""
    x = np.array([np.interp(s, ref.s, row) for row in ref.x])
    y = np.array([np.interp(s, ref.s, row) for row in ref.y])
    return x, y


@dataclass(frozen=True)
class Errors:
    """max_s |X - X_ref| / L over the window and at t = 0; the free end's position
    error after t = 0 (max over frames t > 0) and at t = 0; its speed error after t = 0."""

    window: float
    t0: float
    tip_t0: float
    tip_after: float
    tip_speed_after: float


def errors(run: Run, ref: Run) -> Errors:
    """``run`` against ``ref`` (same scene and frames; L = 1)."""
    xr, yr = at_points(ref, run.s)
    d = np.hypot(run.x - xr, run.y - yr)
    i0 = run.i0
    after = slice(i0 + 1, None)
    return Errors(
        window=float(np.max(d)), t0=float(np.max(d[i0])), tip_t0=float(d[i0, 0]),
        tip_after=float(np.max(d[after, 0])),
        tip_speed_after=float(np.max(np.abs(run.tip_speed[after] - ref.tip_speed[after]))),
    )


def orders(values: list[float]) -> list[float]:
    """Observed orders log2(e_N / e_2N) of a sequence taken at N, 2N, 4N, ..."""
    return [float(np.log2(a / b)) for a, b in zip(values, values[1:], strict=False)]
