"""Numeric bounds that say why, and the margins they keep (docs/testing.md, "Margins").

Every float bound in the suite is either **derived** (from a tolerance, an order, a formula,
said beside it) or **measured**, with the observation written beside it and a margin of at
least ``MEASURED_MARGIN``. The checks here assert a bound and record how close the value
came (value / bound, 1 at the bound):

* ``within(value, bound, why)``: |value| (its largest element) at most ``bound``;
  ``observed=`` states what was measured, and the check itself refuses a bound less than
  ``MEASURED_MARGIN`` times it, so a measured bound cannot be set at a value;
* ``close(actual, desired, rtol=, atol=, why=)``: ``np.testing.assert_allclose``'s test,
  recording the worst |actual - desired| / (atol + rtol |desired|);
* ``between(value, lo, hi, why)``: a window, as for a measured order of convergence.

``pytest --margins=FILE`` (or ``STRINGSPLICE_MARGINS=FILE pytest``) writes every record of
the run to FILE (JSON, xdist workers included), and ``python tests/bounds.py FILE`` prints the
tightest as a table.

Shaking (``STRINGSPLICE_SHAKE=SEED``, the shaking stage of .ci/run): in a test marked
``numeric``, ``shake(x)`` moves every nonzero element of a start state by a few ulps and
``shake_tol(tol)`` scales an adaptive integrator's tolerance by 1 +- 1e-3, both drawn from
SEED and the test's name, so the test reruns from other last bits. A bound that then fails
was set at what one rounding printed. Unset (and in every other test) both return their
input unchanged.
"""

from __future__ import annotations

import json
import math
import os
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np

#: The least margin of a measured bound over its observation (HELPER.md, the standards).
MEASURED_MARGIN = 10.0
#: Shaking: start states move by up to this many ulps, tolerances by a factor 1 +- TOL_SHAKE.
SHAKE_ULPS = 4
TOL_SHAKE = 1e-3
SHAKE_ENV = "STRINGSPLICE_SHAKE"
#: Where pytest writes the records when --margins is not given (.ci/run sets it).
MARGINS_ENV = "STRINGSPLICE_MARGINS"

#: Records of the current test, moved into its report by tests/conftest.py.
records: list[dict[str, Any]] = []
_rng: np.random.Generator | None = None


def _where() -> str:
    """file:line of the test line that called the check."""
    frame = sys._getframe(2)
    while frame.f_back is not None and Path(frame.f_code.co_filename).name == "bounds.py":
        frame = frame.f_back
    return f"{Path(frame.f_code.co_filename).name}:{frame.f_lineno}"


def _record(ratio: float, value: float, bound: float, why: str,
            observed: float | None) -> None:
    # plain floats: xdist sends the records to the controller, and cannot send numpy's
    records.append({"where": _where(), "ratio": float(ratio), "value": float(value),
                    "bound": float(bound), "kind": "derived" if observed is None else "measured",
                    "observed": None if observed is None else float(observed), "why": str(why)})


def _check_margin(bound: float, observed: float | None, why: str) -> None:
    if observed is not None:
        assert bound >= MEASURED_MARGIN * observed, (
            f"{why}: a measured bound {bound:.3g} is less than {MEASURED_MARGIN:g}x its "
            f"observation {observed:.3g}")


def within(value: Any, bound: float, why: str, observed: float | None = None) -> float:
    """Assert max |value| <= bound (NaN fails); record value / bound. Returns max |value|."""
    v = float(np.max(np.abs(np.asarray(value, dtype=np.float64))))
    _check_margin(bound, observed, why)
    ratio = v / bound if bound > 0 else (0.0 if v == 0 else math.inf)
    _record(ratio, v, bound, why, observed)
    assert v <= bound, f"{why}: {v:.4g} > {bound:.4g}"
    return v


def between(value: float, lo: float, hi: float, why: str) -> float:
    """Assert lo < value < hi, both positive; record the nearer edge's ratio."""
    v = float(value)
    ratio = max(lo / v, v / hi) if v > 0 else math.inf
    _record(ratio, v, hi if v / hi >= lo / v else lo, why, None)
    assert lo < v < hi, f"{why}: {v:.4g} not in ({lo:.4g}, {hi:.4g})"
    return v


def close(actual: Any, desired: Any, *, why: str, rtol: float = 0.0, atol: float = 0.0,
          observed: float | None = None) -> float:
    """``np.testing.assert_allclose(actual, desired, rtol, atol)`` (shapes broadcast, NaN
    fails), recording the worst |actual - desired| / (atol + rtol |desired|). ``observed``
    is the measured worst error in the units of the one tolerance given."""
    a = np.asarray(actual, dtype=np.float64)
    d = np.asarray(desired, dtype=np.float64)
    if observed is not None:
        assert (rtol == 0) != (atol == 0), "observed= needs exactly one of rtol, atol"
        _check_margin(rtol or atol, observed, why)
    a, d = np.broadcast_arrays(a, d)
    err = np.abs(a - d).reshape(-1)
    allowed = (atol + rtol * np.abs(d)).reshape(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(err == 0, 0.0, err / allowed)
    ratios[np.isnan(ratios)] = math.inf  # NaN on either side fails
    i = int(np.argmax(ratios)) if ratios.size else 0
    worst, e, b = ((float(ratios[i]), float(err[i]), float(allowed[i])) if ratios.size
                   else (0.0, 0.0, 0.0))
    _record(worst, e, b, why, observed)
    assert worst <= 1.0, (f"{why}: |actual - desired| = {e:.4g} > {b:.4g} "
                          f"(atol {atol:.3g}, rtol {rtol:.3g})")
    return worst


# --- derived bounds -----------------------------------------------------------------


def energy_gradient(run: Any) -> tuple[np.ndarray, np.ndarray]:
    """d(KE + PE)/d theta and d(KE + PE)/d omega, each (nt, N), at a ChainRun's frames:
    with P_k = sum_{j <= k} m_j v_j (the momentum from the free end to node k) and M_k its
    mass, v_j = v_N - sum_{i >= j} h_i omega_i n_i and y_j = y_N - sum_{i >= j} h_i sin
    theta_i give dKE/d omega_k = -h_k n_k . P_k, dKE/d theta_k = h_k omega_k e_k . P_k
    and dPE/d theta_k = -g h_k cos theta_k M_k (tests/test_bounds.py checks it against
    finite differences)."""
    chain = run.chain
    m, hk = chain.node_mass, chain.links
    c, s = np.cos(run.theta), np.sin(run.theta)
    px = np.cumsum(m * run.vx, axis=-1)[:, :-1]
    py = np.cumsum(m * run.vy, axis=-1)[:, :-1]
    d_omega = -hk * (-s * px + c * py)
    d_theta = hk * run.omega * (c * px + s * py) - chain.gravity * hk * c * np.cumsum(m)[:-1]
    return d_theta, d_omega


def dop853_energy_bound(run: Any) -> float:
    """What DOP853's error control allows the energy balance R = KE + PE - W (up to its
    value at t0) to drift over a run, from the tolerances and the number of steps.

    An accepted step's error estimate e on the state y = (theta, omega, W) has
    sqrt(mean((e_i / sc_i)^2)) <= 1, sc_i = atol + rtol |y_i| (scipy's norm), so by
    Cauchy-Schwarz it moves R by at most sqrt(2N + 1) |grad R * sc|_2. Summed over the
    steps without growth (t1 - t0 a few periods, no chaos), the bound is nsteps times the
    largest of that over the frames."""
    integ = run.integrator
    d_theta, d_omega = energy_gradient(run)

    def sc(v: np.ndarray) -> np.ndarray:
        return integ.atol + integ.rtol * np.abs(v)

    per_step = np.sqrt(np.sum((d_theta * sc(run.theta)) ** 2 + (d_omega * sc(run.omega)) ** 2,
                              axis=-1) + sc(run.work) ** 2)
    return float(run.nsteps * math.sqrt(2 * run.chain.n + 1) * np.max(per_step))


def dop853_drift_bound(run: Any, values: np.ndarray) -> float:
    """How far DOP853's error control lets state components ``values`` (angles or rates of
    a ChainRun) drift from an exact solution over the run: an accepted step's error
    estimate has |e_i| <= sqrt(2N + 1) sc_i (scipy's RMS norm at most 1), summed over the
    steps without growth."""
    integ = run.integrator
    sc = integ.atol + integ.rtol * float(np.max(np.abs(values)))
    return float(run.nsteps * math.sqrt(2 * run.chain.n + 1) * sc)


# --- shaking ------------------------------------------------------------------------


def start_test(nodeid: str, numeric: bool) -> None:
    """Called by tests/conftest.py before each test: shaking on only for a ``numeric`` test
    under STRINGSPLICE_SHAKE, with a generator seeded by the seed and the test's name."""
    global _rng
    records.clear()
    seed = os.environ.get(SHAKE_ENV, "")
    _rng = (np.random.default_rng([int(seed), zlib.crc32(nodeid.encode())])
            if seed and numeric else None)


def shaking() -> bool:
    return _rng is not None


def shake(x: Any, ulps: int = SHAKE_ULPS) -> Any:
    """x with every nonzero element (real and imaginary parts apart) moved by up to ``ulps``
    ulps (a float stays a float), when shaking; x itself otherwise. Zeros stay zero: a state
    at rest stays at rest."""
    if _rng is None:
        return x
    if np.iscomplexobj(x):
        return shake(np.real(x), ulps) + 1j * shake(np.imag(x), ulps)
    a = np.asarray(x, dtype=np.float64)
    k = _rng.integers(-ulps, ulps + 1, size=a.shape)
    out = np.where(a == 0, a, a + k * np.spacing(a))
    return float(out) if np.ndim(x) == 0 else out


def shake_tol(tol: float) -> float:
    """tol scaled by 1 + u TOL_SHAKE, u uniform in [-1, 1], when shaking; tol otherwise."""
    if _rng is None:
        return tol
    return float(tol * (1 + TOL_SHAKE * _rng.uniform(-1.0, 1.0)))


# --- the report ---------------------------------------------------------------------


def write(path: str | Path, rows: list[dict[str, Any]]) -> None:
    Path(path).write_text(json.dumps(sorted(rows, key=lambda r: -r["ratio"]), indent=1))


def table(rows: list[dict[str, Any]], top: int = 20) -> str:
    """The ``top`` tightest records (value / bound nearest 1), as a Markdown table."""
    rows = sorted(rows, key=lambda r: -r["ratio"])[:top]
    out = ["| value / bound | value | bound | kind | where | test | why |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        test = r["test"].split("::", 1)[-1]
        out.append(f"| {r['ratio']:.3g} | {r['value']:.3g} | {r['bound']:.3g} | {r['kind']} "
                   f"| {r['where']} | `{test}` | {r['why']} |")
    return "\n".join(out)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="The tightest margins of a pytest "
                                     "--margins FILE run.")
    parser.add_argument("file")
    parser.add_argument("--top", type=int, default=20)
    args = parser.parse_args()
    data = json.loads(Path(args.file).read_text())
    print(f"{len(data)} checks recorded; the {min(args.top, len(data))} tightest:\n")
    print(table(data, args.top))
    # a measured bound keeps 10x over what this run measured, not only over the observation
    # written beside it (a value that drifted up since is an observation to update)
    thin = [r for r in data if r["kind"] == "measured" and r["value"] > 0
            and r["bound"] < MEASURED_MARGIN * r["value"]]
    print(f"\nmeasured bounds under {MEASURED_MARGIN:g}x this run's value: {len(thin)}")
    for r in thin:
        print(f"  {r['test']} ({r['where']}): {r['value']:.3g} of {r['bound']:.3g}, "
              f"observed {r['observed']:.3g} written")
    raise SystemExit(1 if thin else 0)
