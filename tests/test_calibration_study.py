"""docs/simulation.md's "Their uncertainty", "Accuracy on demand", "The measures" and "What
limits the order" quote studies/calibration.json and studies/orders.json; the first is what
studies.calibration makes of its cache (studies/calibration-runs.json), without a run."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import calibration, orders  # noqa: E402

DOC = (ROOT / "docs" / "simulation.md").read_text()
LINES = DOC.splitlines()


@pytest.fixture(scope="module")
def d() -> dict:
    return json.loads(calibration.JSON_OUT.read_text())


def row(start: str) -> str:
    return next(x for x in LINES if x.startswith(start))


def test_the_tables_are_the_cache_s(d: dict) -> None:
    cache = json.loads(calibration.CACHE.read_text())
    assert set(cache) == {f"{k}@{n}" for k in calibration.KINKS for n in calibration.LEVELS}
    assert json.loads(json.dumps(calibration.calibration(cache))) == d


def test_the_calibration_table_is_the_json_s(d: dict) -> None:
    t = d["tables"]
    rows = [x for x in LINES if x.startswith(("| before:", "| before |",
                                              "| grid-convergence index"))]
    assert len(rows) == 4
    for line, key in zip(rows, ("before/2", "before/3", "gci/2", "gci/3"), strict=True):
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]  # not \|
        for part, cov, sharp in (("tuned", 2, 3), ("held_out", 4, 5)):
            x = t[f"measures/{key}"][part]
            assert cells[cov] == (f"{x['covered']} / {x['decided']} "
                                  f"({100 * x['coverage']:.0f}%)"), (key, part)
            got = float(cells[sharp])
            assert abs(got - x["median_sharpness"]) <= 0.051, (key, part)
    gci3 = t["measures/gci/3"]["held_out"]
    assert gci3["coverage"] >= 0.95 and gci3["median_sharpness"] <= 5  # the goal
    ext = t["extents/gci/3"]
    assert (f"{ext['tuned']['covered']} / {ext['tuned']['decided']} tuned and "
            f"{ext['held_out']['covered']} / {ext['held_out']['decided']} held out") in " ".join(
        DOC.split())


def test_the_reference_and_the_must_show_numbers(d: dict) -> None:
    ref = d["references"]["0.3/deviation_at_zero"]
    assert f"{ref['value']:.5f} ± {ref['uncertainty']:.0e}".replace("e-05", "e-5") in DOC
    assert abs(ref["value"] - 0.18239) <= 2e-4  # the limit, within its uncertainty
    cache = json.loads(calibration.CACHE.read_text())
    from stringsplice.gci import convergence

    c = convergence([cache[f"0.3@{n}"]["deviation_at_zero"] for n in (100, 200, 400)])
    assert abs(c.value - ref["value"]) + ref["uncertainty"] <= c.uncertainty  # covered
    assert abs(c.value - 0.18239) + 2e-4 <= c.uncertainty  # and against the limit
    bar = f"{c.uncertainty:.1e}".replace("e-0", "e-")
    assert f"{c.value:.6f} with\nthe bar {bar}" in DOC


def test_the_accuracy_table_is_the_json_s(d: dict) -> None:
    for r in d["accuracy"]:
        if r["n0"] != 400:
            continue
        tol = f"{r['tolerance']:.0e}".replace("e-0", "e-")
        line = row(f"| {r['kink']} | {tol} |")
        cells = [c.strip() for c in line.split("|")[1:-1]]
        assert cells[2].startswith(f"{r['n']}, {'met' if r['met'] else 'not met'}")
        assert cells[3] == f"{r['seconds']:.0f}" and cells[4] == str(r["nsteps"])
        worst = max(r["judged"], key=lambda m: r["bars"][m])
        assert cells[5] == f"{r['bars'][worst]:.1e} ({worst})".replace("e-0", "e-")
        assert cells[6] == f"{max(r['errors'].values()):.1e}".replace("e-0", "e-")


def test_the_e_analogue_table_is_the_cache_s(d: dict) -> None:
    cache = json.loads(calibration.CACHE.read_text())
    line = row("| `free_end_acceleration_error`, N = 100 / 400 / 1600")
    limits = row("| its limit (N = 3200")
    for j, k in enumerate(("0", "0.15", "0.3", "4/9", "0.6", "0.8")):
        v = [cache[f"{k}@{n}"]["free_end_acceleration_error"] for n in (100, 400, 1600)]
        digits = 4 if v[0] < 1 else 3
        want = " / ".join(f"{x:.{digits}f}" for x in v)
        assert line.split(" | ")[j + 1].strip(" |") == want, k
        ref = d["references"][f"{k}/free_end_acceleration_error"]["value"]
        assert f"{ref:.5g}" == limits.split(" | ")[j + 1].strip(" |"), k


def test_the_orders_table_is_the_json_s() -> None:
    o = json.loads(orders.JSON_OUT.read_text())
    names = {"default": "| default |", "courant 0.25": "| time step halved",
             "start links": "| start \"links\"", "N + 1": "| the kink between two nodes",
             "graded 0.5": "| graded links", "smooth 0.02": "| the start's corner rounded"}
    for r in o["variants"]:
        if abs(r["kink"] - 0.3) > 1e-12:
            continue
        line = row(names[r["variant"]])
        vals = ", ".join(f"{x:.6f}" for x in r["values"]["deviation_at_zero"])
        ords = ", ".join(f"{p:.2f}".replace("-", "−") for p in r["orders"]["deviation_at_zero"])
        assert vals in line and ords in line, r["variant"]
