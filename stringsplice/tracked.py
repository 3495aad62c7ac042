"""Tracked data as they come from video: points (t, x, y) without s, each frame's points in
order from the free end, any number of points per frame (docs/compare.md, "Tracked data").

s is the polyline's arc length from each frame's first point. ``Track.points`` gives the
data's own points for the fit (``stringsplice.fit``); ``resample`` puts each frame on one
grid of s over [0, L] (linear interpolation along the polyline) for ``compare_motion``.
Noise lengthens a polyline (by about n sigma^2 / h over n segments of length h, sigma per
coordinate), so its arc lengths run a little past L; docs/compare.md measures what that
does to the measures.

Pure numerics: the reader is ``stringsplice.io.tracked``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .compare import LENGTH_TOLERANCE, Motion
from .errors import DataError
from .fit import Points

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Track:
    """Tracked points t, x, y (n,), in the order tracked: a frame is all points of one t,
    its points in order from the free end (frames may come in any order)."""

    t: FloatArray
    x: FloatArray
    y: FloatArray
    source: str = "data"

    def __post_init__(self) -> None:
        for name in ("t", "x", "y"):
            v = getattr(self, name)
            if v.ndim != 1 or v.shape != self.t.shape:
                raise DataError(f"{self.source}: t, x and y must be 1-D of one length")
            if not np.all(np.isfinite(v)):
                raise DataError(f"{self.source}: {name} holds NaN or infinite values")
        if self.t.size == 0:
            raise DataError(f"{self.source}: no points")
        times, counts = np.unique(self.t, return_counts=True)
        if np.any(counts < 2):
            raise DataError(f"{self.source}: the frame t = {times[np.argmin(counts)]!r} has "
                            "one point: a frame needs 2 or more (free end first)")

    def frames(self) -> list[NDArray[np.intp]]:
        """The indices of each frame's points, frames in increasing t, points in order."""
        order = np.argsort(self.t, kind="stable")
        cuts = np.flatnonzero(np.diff(self.t[order])) + 1
        return list(np.split(order, cuts))

    def arc_length(self) -> FloatArray:
        """s (n,): each point's arc length along its frame's polyline from the first."""
        s = np.empty(self.t.shape)
        for idx in self.frames():
            seg = np.hypot(np.diff(self.x[idx]), np.diff(self.y[idx]))
            s[idx] = np.concatenate([[0.0], np.cumsum(seg)])
        return s

    def points(self) -> Points:
        """The data's own points, with s = ``arc_length`` (for ``fit_points``)."""
        return Points(self.t.copy(), self.arc_length(), self.x.copy(), self.y.copy())


def resample(track: Track, length: float, points: int | None = None) -> Motion:
    """Each frame's polyline at s = linspace(0, L, points) (default: the most points any
    frame has), x and y linear in arc length; a frame shorter than L is continued along its
    last segment. Raises DataError for a frame whose polyline length is not L to
    LENGTH_TOLERANCE L (the data are not the whole string, or --length is wrong)."""
    frames = track.frames()
    ns = max(len(i) for i in frames) if points is None else int(points)
    s = np.linspace(0.0, length, max(ns, 2))
    arc = track.arc_length()
    x, y = np.empty((len(frames), s.size)), np.empty((len(frames), s.size))
    for k, idx in enumerate(frames):
        a, fx, fy = arc[idx], track.x[idx], track.y[idx]
        keep = np.concatenate([[True], np.diff(a) > 0])  # repeated points add no length
        a, fx, fy = a[keep], fx[keep], fy[keep]
        if a.size < 2 or abs(a[-1] - length) > LENGTH_TOLERANCE * length:
            raise DataError(
                f"{track.source}: at t = {track.t[idx[0]]!r} the tracked polyline is "
                f"{a[-1]:.6g} long, not L = {length!r} (tolerance {LENGTH_TOLERANCE:g} L): "
                "the frame is not the whole string, or --length is wrong")
        if a[-1] < length:  # continue along the last segment to s = L
            d = (length - a[-2]) / (a[-1] - a[-2])
            a = np.append(a, length)
            fx = np.append(fx, fx[-2] + d * (fx[-1] - fx[-2]))
            fy = np.append(fy, fy[-2] + d * (fy[-1] - fy[-2]))
        x[k], y[k] = np.interp(s, a, fx), np.interp(s, a, fy)
    t = np.array([track.t[i[0]] for i in frames])
    return Motion(t, s, x, y, source=track.source)
