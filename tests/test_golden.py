"""Every command's output for the configs/ scenes is what it was when captured, by value.

The reference (tests/golden/outputs.json and values.npz, written by tests/golden/capture.py)
was first captured before the code was reorganized; its values are byte for byte the ones
whose SHA-256 the earlier version of this test kept. Names, shapes, dtypes, strings and
integers must match exactly. Floats must match to a tolerance that says what it guards: the
last bits of numpy's sin, cos, power and cbrt depend on the CPU's SIMD paths and the library
build (docs/testing.md, "Another CPU"), so the same code gives other last bits
on another machine. Every tolerance below is some ulps, scaled by the value's condition
where the formula loses digits, and far below 1e-9: a refactoring that changes a value
beyond rounding still fails (the mutation tests at the end check that it does).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).parent / "golden"  # on sys.path (conftest.py)

from capture import RUNS, capture  # noqa: E402

EPS = float(np.finfo(np.float64).eps)
# Printed numbers and float attributes come from closed forms (the splice constants, E) and
# the root-finder for E's minimum: measured at most 2 ulps apart between the AVX-512, AVX2
# and SSE4 paths; 64 ulps leaves room for other CPUs and libms.
TEXT_RTOL = 64 * EPS
# Positions, stresses, s_m and the splice path are sums and products of O(scale) terms (s,
# cos phi, t^(4/3)), so their rounding is relative to the dataset's scale, not to each value
# (x passes through 0 where its terms cancel): measured at most 60 eps * scale between those
# paths (splice/y); 1024 eps * scale (2.3e-13) leaves a margin of 17.
SCALE_RTOL = 1024 * EPS
# The bulk curvature kappa = t / (2 s w), w = sqrt(mu_tilde s^(3/2) - t^2), loses digits as
# w -> 0 at the splice point with continuous tangents: its relative condition is
# r (r + |t|) / w^2, r = sqrt(mu_tilde) s^(3/4), which is 1 in the straight end piece. Measured
# at most 1.5 eps times that condition (3.5e3 at most here); 1024 eps leaves a wide margin.
KAPPA_RTOL = 1024 * EPS
BLANKS = re.compile(r"[ \t]+")
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|\bnan\b|\binf\b")


def _is_float_token(token: str) -> bool:
    return any(ch in token for ch in ".eEn") or "inf" in token


def assert_same_text(got: str, want: str, rtol: float = TEXT_RTOL, where: str = "") -> None:
    """Text equal but for its floats, which agree to ``rtol`` relative; integers exactly.

    Runs of spaces count as one: a table's columns are as wide as its longest number.
    """
    got_words, want_words = ([BLANKS.sub(" ", w) for w in NUMBER.split(text)]
                             for text in (got, want))
    assert got_words == want_words, f"{where}: the text around the numbers differs"
    got_nums, want_nums = NUMBER.findall(got), NUMBER.findall(want)
    for i, (g, w) in enumerate(zip(got_nums, want_nums, strict=True)):
        if not (_is_float_token(g) and _is_float_token(w)):
            assert g == w, f"{where}: integer {i} is {g}, was {w}"
            continue
        a, b = float(g), float(w)
        if not (np.isfinite(a) and np.isfinite(b)):
            assert g == w, f"{where}: number {i} is {g}, was {w}"
        else:
            assert abs(a - b) <= rtol * max(abs(a), abs(b)), f"{where}: number {i} is {g}, was {w}"


def kappa_condition(values: dict[str, np.ndarray], stem: str, mu_tilde: float) -> np.ndarray:
    """r (r + |t|) / w^2 for each stored kappa, from the stored s, t and kappa themselves."""
    s = values[f"{stem}:snapshots/s"][None, :]
    t = np.abs(values[f"{stem}:snapshots/t"])[:, None]
    kappa = values[f"{stem}:snapshots/kappa"]
    r = np.sqrt(mu_tilde) * s**0.75
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        two_s_kappa_over_t = np.where(t > 0, 2 * s * kappa / np.where(t > 0, t, 1.0), 0.0)
        return 1.0 + r * (r + t) * two_s_kappa_over_t**2


def float_tolerance(member: str, want: np.ndarray, values: dict[str, np.ndarray],
                    stem: str, mu_tilde: float) -> np.ndarray:
    """The allowed |got - want| for each value of one float dataset (see the constants)."""
    finite = want[np.isfinite(want)]
    scale = float(np.max(np.abs(finite))) if finite.size else 0.0
    if member == "snapshots/kappa":
        cond = kappa_condition(values, stem, mu_tilde)
        return np.where(np.isfinite(cond), KAPPA_RTOL * np.abs(want) * cond, 0.0)
    return np.full(want.shape, SCALE_RTOL * scale)


def assert_same_values(got: np.ndarray, want: np.ndarray, tol: np.ndarray, where: str) -> None:
    assert got.dtype == want.dtype, f"{where}: dtype {got.dtype}, was {want.dtype}"
    assert got.shape == want.shape, f"{where}: shape {got.shape}, was {want.shape}"
    if want.dtype.kind != "f":
        assert np.array_equal(got, want), f"{where}: values differ"
        return
    finite = np.isfinite(want)
    assert np.array_equal(np.isfinite(got), finite), f"{where}: non-finite values moved"
    assert np.array_equal(got[~finite], want[~finite], equal_nan=True), f"{where}: inf/nan"
    excess = np.abs(got[finite] - want[finite]) - tol[finite]
    worst = int(np.argmax(excess)) if excess.size else 0
    assert excess.size == 0 or excess[worst] <= 0, (
        f"{where}: {got[finite][worst]!r} against {want[finite][worst]!r} "
        f"(tolerance {tol[finite][worst]:.3g})")


def assert_same_run(stem: str, now: tuple[dict, dict], then: tuple[dict, dict]) -> None:
    """One configs/ scene: its file's members, attributes and values."""
    (got_meta, got_values), (want_meta, want_values) = now, then
    got, want = got_meta[stem], want_meta[stem]
    assert sorted(got) == sorted(want), "members differ"
    mu_tilde = float(want["/"]["attrs"].get("mu_tilde", "float64:nan").split(":")[1])
    for member, entry in want.items():
        assert sorted(got[member]["attrs"]) == sorted(entry["attrs"]), f"{member}: attributes"
        for name, text in entry["attrs"].items():
            assert_same_text(got[member]["attrs"][name], text, where=f"{member}@{name}")
        if "shape" not in entry:
            continue
        key = f"{stem}:{member}"
        want_v = want_values[key]
        tol = float_tolerance(member, want_v, want_values, stem, mu_tilde)
        assert_same_values(got_values[key], want_v, tol, key)


@pytest.fixture(scope="module")
def now(config_files: dict[str, Path]) -> tuple[dict, dict]:
    return capture(config_files)


@pytest.fixture(scope="module")
def then() -> tuple[dict, dict]:
    with open(GOLDEN / "outputs.json") as f:
        meta = json.load(f)
    with np.load(GOLDEN / "values.npz", allow_pickle=False) as npz:
        values = {k: npz[k] for k in npz.files}
    return meta, values


@pytest.mark.parametrize("stem", sorted(RUNS))
@pytest.mark.parametrize("kind", ["table", "json"])
def test_printed_output_unchanged(stem: str, kind: str, now: tuple, then: tuple) -> None:
    key = f"{stem}:{kind}"
    assert_same_text(str(now[1][key]), str(then[1][key]), where=key)


@pytest.mark.parametrize("stem", sorted(RUNS))
def test_file_unchanged(stem: str, now: tuple, then: tuple) -> None:
    assert_same_run(stem, now, then)


# --- the comparison itself: a change beyond rounding fails, a change of an ulp does not ---

def _nudged(then: tuple[dict, dict], key: str, index: tuple[int, ...], factor: float) -> tuple:
    meta, values = then
    changed = dict(values)
    changed[key] = values[key].copy()
    changed[key][index] *= factor
    return meta, changed


def _largest(values: dict[str, np.ndarray], key: str) -> tuple[int, ...]:
    v = values[key]
    return tuple(int(i) for i in np.unravel_index(np.argmax(np.abs(np.nan_to_num(v, posinf=0,
                                                                                 neginf=0))),
                                                  v.shape))


@pytest.mark.parametrize("stem,member", [
    ("fig12-continuous", "snapshots/kappa"), ("fig12-kinked", "snapshots/x"),
    ("fig3-pulled", "snapshots/y"), ("sweep-E", "sweep/E"), ("fig12-kinked", "splice/y"),
])
def test_a_change_of_1e_9_fails_and_one_ulp_does_not(stem: str, member: str, then: tuple) -> None:
    key = f"{stem}:{member}"
    index = _largest(then[1], key)
    with pytest.raises(AssertionError, match=re.escape(key)):
        assert_same_run(stem, _nudged(then, key, index, 1 + 1e-9), then)
    assert_same_run(stem, _nudged(then, key, index, 1 + EPS), then)


@pytest.mark.parametrize("stem", ["fig12-kinked", "sweep-E"])
def test_a_printed_digit_changed_by_1e_9_fails(stem: str, then: tuple) -> None:
    text = str(then[1][f"{stem}:json"])
    match = next(m for m in NUMBER.finditer(text) if _is_float_token(m.group())
                 and float(m.group()) != 0)
    value = float(match.group())
    for factor, fails in ((1 + 1e-9, True), (1 + EPS, False)):
        changed = text[:match.start()] + repr(value * factor) + text[match.end():]
        if fails:
            with pytest.raises(AssertionError):
                assert_same_text(changed, text)
        else:
            assert_same_text(changed, text)


def test_text_around_the_numbers_must_match() -> None:
    with pytest.raises(AssertionError):
        assert_same_text("E 0.5 rad", "E 0.5 deg")
    with pytest.raises(AssertionError):
        assert_same_text("iterations 27", "iterations 28")
    with pytest.raises(AssertionError):
        assert_same_text("kink 0.1\n3", "kink 0.1 3")
    assert_same_text("kink  0.1 and 3", "kink 0.1   and 3")
