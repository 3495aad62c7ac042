"""Fault campaign over the number parser (stringsplice.numerals): whatever the text, a
finite float or the parser's own one-line NumeralError, at once: no hang, no RecursionError,
no MemoryError, no OverflowError. Hostile cases from the outside trial (issue 21), then a
hypothesis strategy for expressions (random nesting, powers, signs, literals)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import mpmath
import pytest
from cli_support import files_in, invoke, run_exe
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stringsplice import numerals
from stringsplice.errors import NumeralError

#: Texts that hung, recursed too deep or ran out of memory (each under MAX_LENGTH).
HOSTILE = [
    "9^9^9^9", "((10^1000)^1000)^1000", "1e999999999", "1e-999999999", "pi^pi^pi^pi^pi",
    "(" * 400 + "1" + ")" * 400, "2^" * 300 + "2", "(pi^pi)^(pi^pi)^(pi^pi)",
    "(1+1e-300)^(1e299)", "10^10000*10^10000", "2**2**2**2**2**2", "-(" * 300 + "1" + ")" * 300,
]
#: Texts near those that are numbers, and their float64 values.
FINE = {"-" * 998 + "1": 1.0, "1e-400": 0.0, "0e999999999": 0.0, "(1+1e-60)^(1e9)": 1.0,
        "1e400/1e399": 10.0, "(-1)^(10^5000)": 1.0, "0^(10^5000)": 0.0, "((((2))))^10": 1024.0,
        "9^9^2": 9.0**81, "(10^100)^3": 1e300, "2^-1074": 5e-324}
#: A bound on one evaluation in the subprocess below: each case takes milliseconds (the
#: old parser took longer than any patience on the first four).
BOUND_S = 60


def test_hostile_texts_are_refused_at_once() -> None:
    # in a subprocess with a timeout: in-process, a hang would hang the suite
    code = ("import json, sys\nfrom stringsplice import numerals\nout = []\n"
            "for text in json.loads(sys.argv[1]):\n"
            "    try:\n        out.append(repr(numerals.evaluate(text)))\n"
            "    except ValueError as e:\n        out.append(type(e).__name__ + ': ' + str(e))\n"
            "print(json.dumps(out))\n")
    r = subprocess.run([sys.executable, "-c", code, json.dumps(HOSTILE)], capture_output=True,
                       text=True, timeout=BOUND_S)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert len(out) == len(HOSTILE)
    for text, line in zip(HOSTILE, out, strict=True):
        assert line.startswith("NumeralError: "), (text[:40], line)
        assert "\n" not in line and len(line) < 300, line


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_texts_raise_the_parsers_error(text: str) -> None:
    with pytest.raises(NumeralError):
        numerals.evaluate(text)
    with pytest.raises(NumeralError):
        numerals.to_mpf(text, 50)


@pytest.mark.parametrize("text,value", sorted(FINE.items()))
def test_texts_near_the_bounds_are_numbers(text: str, value: float) -> None:
    assert numerals.evaluate(text) == value


def test_bounds_are_stated() -> None:
    with pytest.raises(NumeralError, match=r"more than 50 deep"):
        numerals.evaluate("(" * 51 + "1" + ")" * 51)
    assert numerals.evaluate("(" * 50 + "1" + ")" * 50) == 1.0
    with pytest.raises(NumeralError, match=r"beyond 10\^\+-10000"):
        numerals.evaluate("1e10001")
    assert numerals.fraction("1e-400").denominator == 10**400


@pytest.mark.parametrize("args,words", [
    (["solve", "--kink", "9^9^9^9"], ["'--kink'", "out of range", "10^+-10000"]),
    (["solve", "--kink", "0.3", "--mu", "1e999999999"], ["'--mu'", "out of range"]),
    (["sweep", "--to", "(" * 400 + "1" + ")" * 400], ["'--to'", "50 deep"]),
    (["solve", "--kink", "pi^pi^pi^pi^pi"], ["'--kink'", "out of range"]),
])
def test_the_command_line_refuses_them_in_one_line(tmp_path: Path, args: list[str],
                                                   words: list[str]) -> None:
    r = run_exe(*args, cwd=tmp_path, timeout=BOUND_S)
    assert r.returncode == 2, r.stderr[-2000:]
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.stderr[-2000:]
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert files_in(tmp_path) == []


def test_a_config_files_long_run_of_signs(tmp_path: Path) -> None:
    cfg = tmp_path / "signs.toml"
    cfg.write_text(f'kink = "{"-" * 990}0.3"\n')  # even: +0.3
    out = json.loads(invoke("solve", "--config", cfg, "--json").stdout)
    assert out["kink"] == 0.3
    cfg.write_text(f'kink = "{"(" * 300}0.3{")" * 300}"\n')
    r = invoke("solve", "--config", cfg, ok=False)
    assert r.exit_code == 2 and "key 'kink'" in r.stderr and "50 deep" in r.stderr


@pytest.mark.parametrize("digits", [989, 990, 1200])
def test_high_precision_fraction_at_many_digits(digits: int) -> None:
    # the CLI once handed the engine 4/9's decimal expansion, longer than MAX_LENGTH at
    # --digits >= 989, which the engine refused as "not a number"
    out = json.loads(invoke("solve", "--kink", "4/9", "--precision", "high", "--digits",
                            digits, "--json").stdout)
    with mpmath.workdps(digits + 20):
        want = mpmath.mpf(4) / 9
        got = mpmath.mpf(out["kink"])
        assert abs(got - want) < mpmath.mpf(10) ** -(digits - 1)


# ---------------------------------------------------------------------------- generalised

LITERALS = st.one_of(
    st.integers(0, 10**6).map(str),
    st.sampled_from(["0", "1", "9", "10", "0.5", ".25", "3.", "pi", "1e308", "1e-308",
                     "5e-324", "1e999999999", "1e-999999999", "0e99999", "1e10000",
                     "1e-10000", "9" * 50, "0." + "0" * 50 + "1"]),
    st.builds(lambda m, e: f"{m}e{e}", st.integers(0, 99), st.integers(-10**12, 10**12)),
)


def _binary(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.builds(lambda a, op, b: f"{a}{op}{b}", children,
                     st.sampled_from(["+", "-", "*", "/", "^", "**", " ^ ", " / "]), children)


EXPRESSIONS = st.recursive(
    LITERALS,
    lambda children: st.one_of(
        _binary(children),
        children.map(lambda e: f"({e})"),
        st.builds(lambda signs, e: signs + e, st.text("+-", min_size=1, max_size=20), children),
        st.builds(lambda n, e: "(" * n + e + ")" * n, st.integers(1, 60), children),
        st.builds(lambda e, n: "^".join([e] * n), children, st.integers(2, 6)),
    ),
    max_leaves=30,
)


def check_expression(text: str) -> None:
    """A finite float or NumeralError; the same for to_mpf, whose value is within bounds."""
    try:
        value = numerals.evaluate(text)
    except NumeralError as e:
        assert "\n" not in str(e) and len(str(e)) < 400, str(e)
    else:
        assert math.isfinite(value)
    try:
        m = numerals.to_mpf(text, 30)
    except NumeralError:
        return
    assert mpmath.isfinite(m) and (m == 0 or abs(mpmath.mag(m)) < 40_000)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=EXPRESSIONS)
def test_expressions_campaign(text: str) -> None:
    check_expression(text)


@pytest.mark.slow
@settings(max_examples=5000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=EXPRESSIONS)
def test_expressions_campaign_long(text: str) -> None:
    check_expression(text)
