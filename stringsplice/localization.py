"""Where the pseudosolution's error lives along the string, and where the real splice
point goes (docs/simulation.md, "Where the error lives").

* :func:`distance_map`: |X_chain - X_ps|(s, t) / L at the chain's nodes (nt, N+1);
* :func:`influence_extent`: at each frame the largest s at which that distance exceeds a
  fraction f of its maximum over s at that instant (NaN where the maximum is 0);
* :func:`splice_front`: the chain's corner s_c(t), the first link midpoint, going from the
  free end, whose tangent angle differs from the free end link's by more than ``delta``:
  where the straight end piece meets the curved bulk. Before t = 0 the chain's end piece
  is straight (to a few 1e-3 rad); after the crack the tip link whips round and s_c is
  the tip's, not a corner's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The tangent-angle departure that marks the corner, rad (docs/simulation.md compares
#: 0.01 and 0.1: the front moves by less than 0.01 L between them before t = 0).
FRONT_DELTA = 0.03


def distance_map(sim: object) -> FloatArray:
    """|X_chain - X_ps| / L at the nodes and frames of a ``simulate.Simulation`` (nt, N+1)."""
    r = sim.run  # type: ignore[attr-defined]
    d = np.hypot(r.x - sim.pseudo_x, r.y - sim.pseudo_y)  # type: ignore[attr-defined]
    return np.asarray(d / sim.params.length)  # type: ignore[attr-defined]


def influence_extent(distance: FloatArray, s: FloatArray, fraction: float,
                     between_nodes: bool = False) -> FloatArray:
    """max{s_j : d(s_j, t) > fraction * max_s d(s, t)} at each frame (nt,); NaN where
    max_s d = 0 (the first frame of a start that matches its data). ``between_nodes``: the
    s where d, linear between that node and the next, falls to the threshold (a continuous
    function of the data, where the node itself jumps by a link as N changes)."""
    d = np.asarray(distance, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    top = np.max(d, axis=1)
    level = fraction * top
    over = d > level[:, None]
    last = d.shape[1] - 1 - np.argmax(over[:, ::-1], axis=1)
    out = s[last]
    if between_nodes:
        rows = np.arange(d.shape[0])
        nxt = np.minimum(last + 1, d.shape[1] - 1)
        d0, d1 = d[rows, last], d[rows, nxt]
        inner = (nxt > last) & (d0 > d1)
        w = np.where(inner, (d0 - level) / np.where(inner, d0 - d1, 1.0), 0.0)
        out = out + w * (s[nxt] - out)
    return np.where(top > 0, out, np.nan)


def splice_front(theta: FloatArray, s_link: FloatArray, delta: float = FRONT_DELTA
                 ) -> FloatArray:
    """s_c at each frame (nt,): the first link midpoint whose angle differs from link 0's
    by more than ``delta`` (NaN if none does)."""
    th = np.asarray(theta, dtype=np.float64)
    off = np.abs(th - th[:, :1]) > delta
    first = np.argmax(off, axis=1)
    return np.where(off.any(axis=1), np.asarray(s_link, dtype=np.float64)[first], np.nan)


__all__ = ["FRONT_DELTA", "distance_map", "influence_extent", "splice_front"]
