"""Numbers as text (stringsplice.numerals): exact where possible, pi at any precision, no eval."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
import pytest

import stringsplice as ss
from stringsplice import numerals

ROOT = Path(__file__).resolve().parents[1]


def _nearest(x: mpmath.mpf) -> float:
    """The float64 nearest x, decided by comparing the two neighbours at 60 digits."""
    with mpmath.workdps(60):
        f = float(x)
        lo, hi = math.nextafter(f, -math.inf), math.nextafter(f, math.inf)
        return min((lo, f, hi), key=lambda v: abs(mpmath.mpf(v) - x))


@pytest.mark.parametrize("text,exact", [
    ("4/9", Fraction(4, 9)), ("0.44", Fraction(44, 100)), ("1e-3", Fraction(1, 1000)),
    ("0.1 + 0.2", Fraction(3, 10)), ("-(3/8)^2", -Fraction(9, 64)), ("2^-2", Fraction(1, 4)),
    (".5", Fraction(1, 2)), ("16/9", Fraction(16, 9)),
])
def test_rational_expressions_round_once(text: str, exact: Fraction) -> None:
    assert numerals.evaluate(text) == float(exact)  # Fraction -> float is correctly rounded


@pytest.mark.parametrize("text,ref", [
    ("pi/2 - 1", lambda: mpmath.pi / 2 - 1), ("pi/4", lambda: mpmath.pi / 4),
    ("3*pi/8", lambda: 3 * mpmath.pi / 8), ("(pi/4)^2", lambda: (mpmath.pi / 4) ** 2),
])
def test_pi_is_evaluated_at_high_precision_then_rounded(text: str, ref) -> None:
    with mpmath.workdps(60):
        want = ref()
    assert numerals.evaluate(text) == _nearest(want)
    with mpmath.workdps(60):
        assert abs(numerals.to_mpf(text, 50) - want) < mpmath.mpf(10) ** -50


def test_pi_over_2_minus_1_is_the_nearest_float_not_math_pi_s() -> None:
    # math.pi / 2 - 1 carries pi's rounding: one ulp off the nearest float
    assert numerals.evaluate("pi/2 - 1") == math.nextafter(math.pi / 2 - 1, 1.0)


@pytest.mark.parametrize("bad", ["", "x", "1/0", "2^^3", "pi pi", "(1", "nan", "inf", "1e999",
                                 "__import__('os')", "4/9)", "0^-1", "(-1)^0.5"])
def test_bad_text_is_a_one_line_value_error(bad: str) -> None:
    with pytest.raises(ValueError) as e:
        numerals.evaluate(bad)
    assert "\n" not in str(e.value)


def test_decimal_keeps_written_digits_and_evaluates_expressions() -> None:
    assert numerals.decimal("1.5707963267948965579989817", 20) == "1.5707963267948965579989817"
    with mpmath.workdps(40):
        assert mpmath.mpf(numerals.decimal("pi/2 - 1", 25)) == pytest.approx(
            mpmath.pi / 2 - 1, rel=1e-34)


def test_solve_takes_text_like_the_command_line() -> None:
    assert float(ss.solve("4/9").c) == float(ss.solve(4 / 9).c)
    np.testing.assert_array_equal(ss.solve(["4/9", "pi/8"]).kink, [4 / 9, math.pi / 8])
    with pytest.raises(ss.KinkOutOfRange):
        ss.solve("pi/2")
    with pytest.raises(ss.KinkOutOfRange, match="not a number"):
        ss.solve("four ninths")
    high = ss.solve("pi/2 - 1", precision="high", digits=50)
    with mpmath.workdps(60):
        assert abs(high.kink - (mpmath.pi / 2 - 1)) < mpmath.mpf(10) ** -50


def test_reprs_show_values_at_their_precision() -> None:
    high = ss.solve("4/9", precision="high", digits=30)
    text = repr(high)
    assert "kink=0.444444444444444444444444444444," in text and "digits=30" in text
    assert "c=0.7143321498367415," in repr(ss.solve("4/9"))
    ps = ss.Pseudosolution.from_kink("4/9", scene="pull")
    assert repr(ps).startswith("Pseudosolution(kink=0.4444444444444444, scene='pull'")
    assert ss.Pseudosolution.from_kink.__doc__
    assert repr(ss.StraightSplice(c2=2.0)).startswith("StraightSplice(c2=2.0, phi_b=0.0")


def test_package_ships_its_type_hints() -> None:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    assert (ROOT / "stringsplice" / "py.typed").exists()
    with open(ROOT / "pyproject.toml", "rb") as f:
        cfg = tomllib.load(f)["tool"]["setuptools"]
    assert "py.typed" in cfg["package-data"]["stringsplice"]
    assert {"stringsplice.io", "stringsplice.plot"} <= set(cfg["packages"])


def test_cli_high_precision_kink_with_pi_is_evaluated_at_the_digits_asked() -> None:
    import json

    from cli_support import invoke

    out = json.loads(invoke("solve", "--kink", "pi/2 - 1", "--precision", "high",
                            "--digits", "50", "--json").stdout)
    with mpmath.workdps(70):
        want = mpmath.nstr(mpmath.pi / 2 - 1, 50, strip_zeros=False)
    assert out["kink"] == want


def test_times_from_a_config_file(tmp_path: Path) -> None:
    from cli_support import invoke

    import stringsplice.io as ssio

    cfg = tmp_path / "t.toml"
    cfg.write_text('kink = "pi/8"\ntimes = [0.2, -1, "-1/2"]\npoints = 5\n')
    invoke("solve", "--config", cfg, "-o", tmp_path / "t.h5")
    c = ssio.read(tmp_path / "t.h5")
    np.testing.assert_allclose(c.groups["snapshots"]["t"] / c.attrs["half_window"],
                               [-1, -0.5, 0.2], rtol=1e-15)
    assert c.attrs["kink"] == math.pi / 8
