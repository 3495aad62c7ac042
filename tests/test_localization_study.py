"""docs/simulation.md's "Where the error lives", "Compression" and "A fair reference" quote
studies/localization.json and studies/fair_reference.json (python -m studies.localization,
python -m studies.fair_reference); the JSON's summary is its own data's
(studies.localization.summarize)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import localization  # noqa: E402

DOC = (ROOT / "docs" / "simulation.md").read_text()


@pytest.fixture(scope="module")
def d() -> dict:
    return json.loads(localization.JSON_OUT.read_text())


def test_the_summary_is_the_data_s(d: dict) -> None:
    assert json.loads(json.dumps(localization.summarize(d))) == d["summary"]


def _cell(x: dict, digits: int, unit: str = "") -> str:
    """A summary median as the page writes it: "0.964 L ± 5e-06", or "..., not converged"."""
    head = f"{x['median']:.{digits}f}{unit}"
    if x["bar"] is None:
        return head + ", not converged"
    bar = f"{x['bar']:.0e}" if x["bar"] < 1e-3 else f"{x['bar']:.3f}"
    return f"{head} ± {bar.replace('e-0', 'e-0')}"


def test_the_page_quotes_the_json(d: dict) -> None:
    sm = d["summary"]
    table = next(x for x in DOC.splitlines() if x.startswith("| largest s where"))
    one = next(x for x in DOC.splitlines() if x.startswith("| the same at 1%"))
    share = next(x for x in DOC.splitlines() if x.startswith("| share of"))
    for k in ("0", "0.07", "4/9"):
        assert _cell(sm[k]["extent_10"], 3, " L") in table, k
        assert _cell(sm[k]["extent_1"], 3, " L") in one, k
        assert _cell(sm[k]["end_piece_fraction"], 3) in share, k
    corner = {x.split(" |")[0]: x for x in DOC.splitlines() if x.startswith("| ")}
    for j, k in enumerate(("0", "4/9")):
        f = sm[k]["front"]
        assert f"{f['at_zero']:.3f} L" in corner["| s_c at t = 0 (s_m = 0), N = 800 (a link's "
                                                  "midpoint: its levels do not converge)"]
        row = next(x for x in DOC.splitlines() if x.startswith("| s_c reaches the free end"))
        assert f"{f['arrival']:.3f} ± {f['arrival_bar']:.3f}" in row.split(" | ")[j + 1]
        row = next(x for x in DOC.splitlines() if x.startswith("| the crack"))
        assert f"{f['crack']:.4f} ± {f['crack_bar']:.4f}" in row.split(" | ")[j + 1]
        bulk = next(x for x in DOC.splitlines() if x.startswith("| −ds_c/dt over the bulk"))
        own = next(x for x in DOC.splitlines() if x.startswith("| −ds_c/dt over the chain"))
        assert ", ".join(f"{p['over_bulk']:.2f}" for p in f["spans"]) in bulk.split(" | ")[j + 1]
        assert ", ".join(f"{p['over_chain']:.2f}" for p in f["spans"]) in own.split(" | ")[j + 1]
        assert all(0.95 < p["over_chain"] < 1.06 for p in f["spans"])  # as the page says
    for k, row in (("0", "kink 0: extent at 10% / 1%"), ("4/9", "kink 4/9: extent at 10% / 1%")):
        t = d["localization"][k]["table"]
        line = next(x for x in DOC.splitlines() if x.startswith(f"| {row}"))
        for x in ("-0.5", "0", "0.5"):
            assert f"{t[x]['extent_10']:.3f} / {t[x]['extent_1']:.3f} L" in line


def test_the_compression_table_is_the_json_s(d: dict) -> None:
    rows = d["compression"]
    assert all(r["at_tip"] and r["min_tension"] < 0 and r["s"] <= 0.0075 for r in rows)
    for kink, grading, name in ((0.0, 0.0, "0, uniform"), (4 / 9, 0.0, "4/9, uniform")):
        vals = [r["min_tension"] for r in rows if r["kink"] == kink and r["grading"] == grading]
        line = next(x for x in DOC.splitlines() if x.startswith(f"| {name}"))
        assert " / ".join(f"{v:.2g}".replace("-", "−") for v in vals) in line


def test_the_front_arrives_with_the_crack(d: dict) -> None:
    for k in ("0", "4/9"):
        f = d["summary"][k]["front"]
        assert abs(f["arrival"] - f["crack"]) <= f["frame_spacing"]


def test_influence_extent_and_front_on_known_profiles() -> None:
    from stringsplice.localization import influence_extent, splice_front

    s = np.linspace(0, 1, 11)
    d = np.array([np.where(s <= 0.6, 1.0 - s, 0.0), np.zeros(11)])
    ext = influence_extent(d, s, 0.5)
    assert ext[0] == pytest.approx(0.4) and np.isnan(ext[1])  # 1 - s > 0.5 for s < 0.5
    th = np.array([[0.0, 0.0, 0.0, 0.2, 0.3], [0.1, 0.1, 0.1, 0.1, 0.1]])
    sl = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    front = splice_front(th, sl, 0.03)
    assert front[0] == 0.7 and np.isnan(front[1])


def test_the_fair_reference_table_is_its_json_s() -> None:
    from studies import fair_reference

    d = json.loads(fair_reference.JSON_OUT.read_text())
    refs = ("rattle", "dop853", "richardson_rattle", "richardson_dop853")
    for k in ("0", "4/9"):
        for m, what in (("t0", "at t = 0"), ("window", "over the window")):
            want = " | ".join(f"{d[k][r]['ratio'][f'400_{m}']:.2f}" for r in refs)
            assert f"| kink {k}, {what} | {want} |" in DOC
        ratios = [d[k][r]["ratio"]["400_window"] for r in refs]
        assert f"from {min(ratios):.2f} to {max(ratios):.2f}" in DOC


def test_the_window_end_extents_are_the_json_s(d: dict) -> None:
    last = {k: d["localization"][k]["extent_10"][-1] for k in ("0", "4/9")}
    assert f"out to {last['4/9']:.2f} L (kink 4/9) and {last['0']:.2f} L (kink 0)" in " ".join(
        DOC.split())
    assert all(d["localization"][k]["extent_1"][-1] > 0.96 for k in ("0", "4/9"))
