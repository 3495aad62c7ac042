"""The independent references: tests/reference/mp_paper.py (mpmath root-finding on the
paper's printed equations, written without looking at stringsplice) and its 40-digit table."""

from __future__ import annotations

import importlib.util
import json
import math
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

import mpmath
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "reference"
#: The constants compared.
KEYS = ("c", "d2", "phi_e", "E")
#: Kinks at the ends of the domain, each one of the reference table's rows.
EXTREMES = (("0", 0.0), ("1e-12", 1e-12), ("1e-6", 1e-6), ("pi/2-1", math.pi / 2 - 1),
            ("pi/2-1e-6", math.pi / 2 - 1e-6), ("pi/2-1e-9", math.pi / 2 - 1e-9))


@cache
def mp_paper() -> ModuleType:
    """tests/reference/mp_paper.py, loaded from its path (it is not a package)."""
    spec = importlib.util.spec_from_file_location("mp_paper", REFERENCE / "mp_paper.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def reference_table() -> dict[str, Any]:
    """tests/reference/splice_reference.json: 40-digit constants and the E minimum."""
    with open(REFERENCE / "splice_reference.json") as f:
        data: dict[str, Any] = json.load(f)
    return data


def reference_kinks() -> tuple[list[dict[str, str]], np.ndarray]:
    """The table's rows and their kinks as float64."""
    rows = reference_table()["kinks"]
    return rows, np.array([float(r["kink"]) for r in rows])


def relative_errors(got: dict[str, Any], rows: list[dict[str, str]]) -> dict[str, np.ndarray]:
    """Relative error of each of KEYS at each reference row (absolute where the reference
    is 0), at 50 digits; a NaN (a failure) becomes inf."""
    out = {}
    with mpmath.workdps(50):
        for key in KEYS:
            errs = []
            for i, r in enumerate(rows):
                want = mpmath.mpf(r[key])
                g = got[key][i]
                if isinstance(g, float | np.floating) and not math.isfinite(g):
                    errs.append(math.inf)
                    continue
                g = g if isinstance(g, mpmath.mpf) else mpmath.mpf(g)
                errs.append(float(abs(g - want) / abs(want) if want != 0 else abs(g)))
            out[key] = np.array(errs)
    return out


def worst(errors: dict[str, np.ndarray], i: int | None = None) -> float:
    """The largest finite error over KEYS (at row i, or over all rows); inf if none."""
    vals = [e if i is None else e[i:i + 1] for e in errors.values()]
    finite = [float(v[np.isfinite(v)].max()) for v in vals if np.isfinite(v).any()]
    return max(finite) if finite else math.inf
