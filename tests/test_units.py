"""Every units attribute of every file the commands write parses by the documented
convention (docs/hdf5-format.md): pint with the base units of stringsplice.io.names."""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest
from cli_support import invoke

from stringsplice.io.names import (
    INFO,
    SIM_INFO,
    TOW_INFO,
    TOW_SUMMARY_INFO,
    UNIT_DEFINITIONS,
)

pint = pytest.importorskip("pint")

#: Powers of (mass, length, time) that some of the quantities must have: a units string
#: can parse and still be wrong.
DIMENSIONS = {
    "t": (0, 0, 1), "s": (0, 1, 0), "x": (0, 1, 0), "sigma": (1, 1, -2), "kappa": (0, -1, 0),
    "vx": (0, 1, -1), "ax": (0, 1, -2), "mu": (1, -1, 0), "mu_tilde": (0, -1.5, 2),
    "accel_prefactor": (1, 0, -4 / 3), "half_window": (0, 0, 1), "c2": (1, 0, -0.5),
    "kinetic": (1, 2, -2), "phi": (0, 0, 0), "E": (0, 0, 0), "tension": (1, 1, -2),
}


@pytest.fixture(scope="module")
def ureg():
    reg = pint.UnitRegistry(None)  # empty: no SI name (T is tesla there) to collide with
    for d in UNIT_DEFINITIONS:
        reg.define(d)
    return reg


def _powers(ureg, units: str) -> tuple[float, float, float]:
    d = ureg.parse_expression(units or "1").dimensionality
    return tuple(float(d.get(k, 0)) for k in ("[mass]", "[length]", "[time]"))


def test_the_table_parses_with_the_right_dimensions(ureg) -> None:
    # (a summary's wall_time is in real seconds, "s", which the string's units do not hold)
    summary = {k: v for k, v in TOW_SUMMARY_INFO.items() if k != "wall_time"}
    for table in (INFO, SIM_INFO, TOW_INFO, summary):
        for _, units in table.values():
            ureg.parse_units(units)  # raises on "T^-4/3"-style ambiguity (a scale factor)
    for name, want in DIMENSIONS.items():
        units = (INFO if name in INFO else SIM_INFO)[name][1]
        assert _powers(ureg, units) == pytest.approx(want, abs=1e-12), (name, units)
    assert _powers(ureg, TOW_INFO["potential"][1]) == _powers(ureg, SIM_INFO["kinetic"][1])
    assert _powers(ureg, TOW_SUMMARY_INFO["gravity"][1]) == (0.0, 1.0, -2.0)
    # the ambiguity the convention's parentheses avoid is caught, not misread
    with pytest.raises(ValueError, match="scaling factor"):
        ureg.parse_units("M tau^-4/3")


def _files(tmp: Path) -> list[Path]:
    out = []
    tow = tmp / "tow.csv"
    tow.write_text("t,x,y\n" + "".join(f"{0.1 * i},{0.01 * i},0\n" for i in range(8)))
    for name, args in {
        "tow": ("simulate", "--tow", tow, "--shape", "hanging", "--gravity", "1", "--n", "10",
                "--frames", "3"),
        "solve": ("solve", "--kink", "4/9", "--frames", "5", "--points", "20", "--fields",
                  "all"),
        "straight": ("solve", "--model", "straight", "--kink", "0.5", "--frames", "4",
                     "--points", "10", "--fields", "all"),
        "sweep": ("sweep", "--from", "0", "--to", "1", "--num", "11"),
        "simulate": ("simulate", "--kink", "0", "--n", "10", "--frames", "3",
                     "--t0", "-0.5", "--t1", "-0.4"),
    }.items():
        path = tmp / f"{name}.h5"
        invoke(*args, "-o", path)
        out.append(path)
    # compare's file, of the simulate file above: its times were once in "T" (tau meant)
    invoke("compare", out[-1], "--kink", "0", "-o", tmp / "compare.h5")
    return [*out, tmp / "compare.h5"]


def test_every_units_attribute_written_parses(tmp_path: Path, ureg) -> None:
    seen: dict[str, str] = {}

    def visit(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Dataset) and "units" in obj.attrs:
            u = obj.attrs["units"]
            u = u.decode() if isinstance(u, bytes) else str(u)
            seen[name] = u
            ureg.parse_units(u)

    for path in _files(tmp_path):
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    assert len(seen) > 30  # every kind of file contributed
    assert not any(" T" in u or u.startswith("T") for u in seen.values())  # tau, not T
