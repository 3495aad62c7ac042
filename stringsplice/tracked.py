"""Tracked data as they come from video: points (t, x, y) without s, each frame's points in
order from the free end, any number of points per frame (docs/compare.md, "Tracked data").

s is the polyline's arc length from each frame's first point, scaled so that the frame's
polyline is L long: each frame is the whole string, free end to towed end, and its polyline
must be L long to LENGTH_TOLERANCE L before the scaling. Noise lengthens a polyline (by about
n sigma^2 / h over n segments of length h, sigma per coordinate) evenly along it, and chords
shorten it where it bends; unscaled, the arc lengths would run ahead of s, which biased the
fitted kink by +0.011 rad (kink 4/9, 50 points a frame, sigma = 1e-3 L) against -0.0005
scaled (docs/compare.md, python -m studies.fit). ``Track.points`` gives the data's own
points for the fit (``stringsplice.fit``); ``resample`` puts each frame on one grid of s
over [0, L] (linear interpolation along the polyline) for ``compare_motion``.

Pure numerics: the reader is ``stringsplice.io.tracked``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .compare import LENGTH_TOLERANCE, Motion
from .errors import DataError
from .fit import Points
from .params import real_array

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
        for name in ("t", "x", "y"):  # real numbers, as new arrays (complex refused)
            object.__setattr__(self, name, real_array(name, getattr(self, name), self.source))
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
        """(n,): each point's arc length along its frame's polyline from the first."""
        s = np.empty(self.t.shape)
        for idx in self.frames():
            seg = np.hypot(np.diff(self.x[idx]), np.diff(self.y[idx]))
            s[idx] = np.concatenate([[0.0], np.cumsum(seg)])
        return s

    def arc_lengths(self, length: float) -> FloatArray:
        """s (n,): ``arc_length`` scaled by L / (the frame's polyline length). Raises
        DataError for a frame whose polyline is not L long to LENGTH_TOLERANCE L (it is not
        the whole string, or --length is wrong)."""
        arc = self.arc_length()
        s = np.empty(arc.shape)
        for idx in self.frames():
            end = float(arc[idx[-1]])
            if abs(end - length) > LENGTH_TOLERANCE * length:
                raise DataError(
                    f"{self.source}: at t = {self.t[idx[0]]!r} the tracked polyline is "
                    f"{end:.6g} long, not L = {length!r} (tolerance {LENGTH_TOLERANCE:g} L): "
                    "the frame is not the whole string, or --length is wrong")
            s[idx] = arc[idx] * (length / end)
        return s

    def points(self, length: float) -> Points:
        """The data's own points, s = ``arc_lengths(length)`` (for ``fit_points``)."""
        return Points(self.t.copy(), self.arc_lengths(length), self.x.copy(), self.y.copy())


def resample(track: Track, length: float, points: int | None = None) -> Motion:
    """Each frame's polyline at s = linspace(0, L, points) (default: the most points any
    frame has), x and y linear in s = ``Track.arc_lengths`` (which raises DataError for a
    frame that is not L long)."""
    frames = track.frames()
    ns = max(len(i) for i in frames) if points is None else int(points)
    s = np.linspace(0.0, length, max(ns, 2))
    arc = track.arc_lengths(length)
    x, y = np.empty((len(frames), s.size)), np.empty((len(frames), s.size))
    for k, idx in enumerate(frames):
        keep = np.concatenate([[True], np.diff(arc[idx]) > 0])  # a repeated point: once
        a, fx, fy = arc[idx][keep], track.x[idx][keep], track.y[idx][keep]
        x[k], y[k] = np.interp(s, a, fx), np.interp(s, a, fy)
    t = np.array([track.t[i[0]] for i in frames])
    return Motion(t, s, x, y, source=track.source)
