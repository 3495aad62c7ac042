"""Timers: best of a few runs (the least disturbed), and peak traced memory."""

from __future__ import annotations

import math
import time
import tracemalloc
from collections.abc import Callable
from typing import Any


def best_time(fn: Callable[[], Any], repeat: int = 3) -> float:
    """The shortest of ``repeat`` wall times of ``fn()``, in seconds."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def once(fn: Callable[[], Any]) -> float:
    """The wall time of one call of ``fn()``, in seconds."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def peak_bytes(fn: Callable[[], Any]) -> int:
    """Peak memory that Python's allocators traced during ``fn()`` (numpy's included)."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
