"""Tracked data as they come from video: points (t, x, y) without s, each frame's points in
order from the free end, any number of points per frame (docs/compare.md, "Tracked data").

A point's arc length is an unknown: the fit (``stringsplice.fit``, ``Points.free_s``) and
the comparison (``compare_track``) find it by projecting the point onto the model curve
(``stringsplice.projection``). The polyline's arc length from each frame's first point,
scaled so that the frame's polyline is L long, is only the projection's starting guess.

A frame is used (``usable``) if it has 2 points or more and its polyline is L long to
FRAME_LENGTH_BOUND L: noise lengthens a polyline by about n sigma^2 / h over n segments of
length h (sigma per coordinate): +9 % of L for 60 points at sigma = 5e-3 L; chords shorten
it where it bends (a few tenths of a % of L), and a tip left out (20 points that miss the
curled end) by 3 %. A frame outside that bound is not the whole string, or --length is
wrong: it is dropped, with a note counting the dropped, and the data are refused only when
fewer than MIN_FRAMES frames (or fewer than all, for shorter data) remain.

Pure numerics: the reader is ``stringsplice.io.tracked``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .compare import Comparison, Motion, compare_motion
from .errors import DataError
from .fit import Points
from .params import real_array
from .projection import project
from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

#: A frame's polyline must be L long to this fraction of L (module docstring: the noise's
#: stretch is at most 9 % of L over the range of the calibration, chords and a cut tip 3 %).
FRAME_LENGTH_BOUND = 0.25
#: The least number of usable frames (the free end's acceleration needs 3).
MIN_FRAMES = 3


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
        """s (n,): ``arc_length`` scaled by L / (the frame's polyline length), the starting
        guess of the projection (0 for a frame of no length)."""
        arc = self.arc_length()
        s = np.zeros(arc.shape)
        for idx in self.frames():
            end = float(arc[idx[-1]])
            if end > 0:
                s[idx] = arc[idx] * (length / end)
        return s

    def points(self, length: float) -> Points:
        """The data's own points, frame by frame, s = ``arc_lengths(length)`` as the guess
        (``Points.free_s``: for ``fit_points`` and ``compare_track``)."""
        order = np.concatenate(self.frames())
        return Points(self.t[order], self.arc_lengths(length)[order], self.x[order],
                      self.y[order], free_s=True)


def usable(track: Track, length: float) -> tuple[Track, int]:
    """The frames that can be used (module docstring) and how many were dropped. Raises
    DataError when fewer than min(MIN_FRAMES, all) remain."""
    arc = track.arc_length()
    frames = track.frames()
    keep = [idx for idx in frames if idx.size >= 2
            and abs(float(arc[idx[-1]]) - length) <= FRAME_LENGTH_BOUND * length]
    if len(keep) < min(MIN_FRAMES, len(frames)):
        raise DataError(
            f"{track.source}: {len(keep)} of {len(frames)} frames usable (each needs 2 "
            f"points or more and a polyline L = {length!r} long to {FRAME_LENGTH_BOUND:g} "
            f"L), fewer than {min(MIN_FRAMES, len(frames))}: the frames are not the whole "
            "string, or --length is wrong")
    if len(keep) == len(frames):
        return track, 0
    idx = np.sort(np.concatenate(keep))
    return Track(track.t[idx], track.x[idx], track.y[idx], track.source), \
        len(frames) - len(keep)


def resample(points: Points, length: float, ns: int | None = None,
             source: str = "data") -> Motion:
    """Each frame's points, ordered by s, at s = linspace(0, L, ns) (default: the most
    points any frame has), x and y linear in s (held at the ends): a grid for the
    measures that need one (the free end's, the plots, the chain) and for -o."""
    p = points
    order = np.lexsort((p.s, p.t))
    t, s, x, y = p.t[order], p.s[order], p.x[order], p.y[order]
    cuts = np.flatnonzero(np.diff(t)) + 1
    frames = np.split(np.arange(t.size), cuts)
    n = max(len(i) for i in frames) if ns is None else int(ns)
    grid = np.linspace(0.0, length, max(n, 2))
    gx, gy = np.empty((len(frames), grid.size)), np.empty((len(frames), grid.size))
    for k, idx in enumerate(frames):
        keep = np.concatenate([[True], np.diff(s[idx]) > 0])  # a repeated s: once
        a = s[idx][keep]
        gx[k], gy[k] = np.interp(grid, a, x[idx][keep]), np.interp(grid, a, y[idx][keep])
    return Motion(t[np.concatenate([[0], cuts])], grid, gx, gy, source=source)


def compare_track(model: Pseudosolution, points: Points, source: str = "data"
                  ) -> Comparison:
    """Tracked points (in the model's frame and clock) against the model at their own
    points: each point's s its projection onto the curve at its time, its deviation its
    distance from it there; per frame the largest, over L (``Comparison.deviation``), and
    that of its last point (the largest s: ``Comparison.towed_end``). The other measures
    are those of the points resampled at those s (``resample``), without the polygon's
    length check (noise lengthens it)."""
    L = model.params.length
    proj = project(model, points.t, points.x, points.y, points.s, L)
    at = Points(points.t, proj.s, points.x, points.y, free_s=True)
    m = resample(at, L, source=source)
    c = compare_motion(model, m, inextensible=False)
    dist = np.hypot(proj.x - points.x, proj.y - points.y) / L
    frame = np.searchsorted(m.t, points.t)
    deviation = np.zeros(m.t.size)
    np.maximum.at(deviation, frame, dist)
    last = np.lexsort((proj.s, frame))[np.r_[np.flatnonzero(np.diff(np.sort(frame))),
                                             frame.size - 1]]  # each frame's largest s
    return dataclasses.replace(c, deviation=deviation, towed_end=dist[last])
