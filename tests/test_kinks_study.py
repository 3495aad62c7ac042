"""docs/kinks.md is what studies/kinks.py renders from studies/kinks.json (so every number
the page quotes is the JSON's), and the figure the page shows is there."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import kinks  # noqa: E402


@pytest.fixture(scope="module")
def d() -> dict:
    return json.loads(kinks.JSON_OUT.read_text())


def test_the_page_is_the_json_s(d: dict) -> None:
    assert kinks.DOC.read_text() == kinks.render(d)
    assert kinks.FIG.stat().st_size > 10_000


def test_the_json_records_the_integrator_n_and_start_models(d: dict) -> None:
    assert d["integrator"] == "rattle" == d["options"]["integrator"]
    assert set(d["starts"]) == {"mass", "links"} == set(d["runs"])
    assert d["n"][2] == 2 * d["n"][1] == 4 * d["n"][0] >= 1600
    assert d["options"]["n"] == d["n"][-1]
    assert np.allclose(d["kinks"], np.linspace(0, 1.2, len(d["kinks"])))
    for r in d["runs"].values():
        assert len(r["coarse"]) == len(r["fine"]) == len(r["finest"]) == len(d["kinks"])


def bars(d: dict, s: str, m: str) -> list[float]:
    """The grid-convergence index of N, 2N, 4N at every kink (inf: not converged)."""
    from stringsplice.gci import convergence

    r = d["runs"][s]
    out = []
    for a, b, c in zip(r["coarse"], r["fine"], r["finest"], strict=True):
        g = convergence([a[m], b[m], c[m]])
        out.append(g.uncertainty if g.converged else float("inf"))
    return out


def test_the_answer_is_the_least_of_the_finest_chain(d: dict) -> None:
    for s in d["starts"]:
        a = kinks.analyse(d, s)
        for m in kinks.MEASURES:
            v = [r[m] for r in d["runs"][s]["finest"]]
            assert a[m]["value"] == min(v) and d["kinks"][a[m]["least"]] == a[m]["kink"]
            assert a[m]["bar"] == bars(d, s, m)[a[m]["least"]]


def test_rank_correlation_and_swaps_against_their_definitions(d: dict) -> None:
    """Spearman's rho by the textbook formula 1 - 6 sum(d^2) / (n (n^2 - 1)) (no ties), and
    the swaps (also with the rounding check's changes on the bars) by a loop over every
    pair of kinks."""
    c = kinks.compare(d, "mass", "links")
    n = len(d["kinks"])
    for m in kinks.MEASURES:
        va = np.array([r[m] for r in d["runs"]["mass"]["finest"]])
        vb = np.array([r[m] for r in d["runs"]["links"]["finest"]])
        assert len(set(va)) == len(set(vb)) == n  # no ties: the formula holds
        ra = [sorted(va).index(x) for x in va]
        rb = [sorted(vb).index(x) for x in vb]
        rho = 1 - 6 * sum((x - y) ** 2 for x, y in zip(ra, rb, strict=True)) / (n * (n * n - 1))
        assert c[m]["spearman"] == pytest.approx(rho, abs=1e-12)
        fa = [u * kinks.CONSERVATIVE for u in bars(d, "mass", m)]
        fb = [u * kinks.CONSERVATIVE for u in bars(d, "links", m)]
        want = {(i, j) for i in range(n) for j in range(n)
                if va[i] + fa[i] < va[j] - fa[j] and vb[j] + fb[j] < vb[i] - fb[i]}
        assert {(i, j) for i, j in c[m]["swaps"]} == want
        sa, sb = kinks.sensitivity(d, "mass", m), kinks.sensitivity(d, "links", m)
        assert sa is not None and sb is not None
        ga, gb = [f + x for f, x in zip(fa, sa, strict=True)], [
            f + x for f, x in zip(fb, sb, strict=True)]
        robust = {(i, j) for i in range(n) for j in range(n)
                  if va[i] + ga[i] < va[j] - ga[j] and vb[j] + gb[j] < vb[i] - gb[i]}
        assert {(i, j) for i, j in c[m]["robust"]} == robust <= want


def test_the_rounding_check_is_the_largest_change_under_the_nudge(d: dict) -> None:
    """Every kink nudged by -/+ d["nudge"] (kink 0 only up) on the coarse chain."""
    assert 0 < d["nudge"] < 1e-6
    for s in d["starts"]:
        r = d["runs"][s]
        assert [x["kink"] for x in r["plus"]] == pytest.approx(
            [k + d["nudge"] for k in d["kinks"]], abs=1e-15)
        for m in kinks.MEASURES:
            want = [max(abs(p[m] - c[m]), abs(q[m] - c[m]))
                    for c, p, q in zip(r["coarse"], r["plus"], r["minus"], strict=True)]
            sens = kinks.sensitivity(d, s, m)
            assert sens is not None and sens.tolist() == want


@pytest.mark.slow  # the default suite under a minute (docs/testing.md)
def test_the_figure_draws_both_start_models_finest_values(d: dict) -> None:
    fig = kinks.figure(d)
    lines: dict = {}
    for ax in fig.axes:  # the first line of a gid is the data (errorbar's caps follow)
        for ln in ax.lines:
            lines.setdefault(ln.get_gid(), ln)
    for s in d["starts"]:
        for m in kinks.MEASURES:
            y = np.asarray(lines[f"{m}-{s}"].get_ydata())
            assert y.tolist() == [r[m] for r in d["runs"][s]["finest"]]
            least = lines[f"{m}-{s}-least"]
            assert np.asarray(least.get_ydata())[0] == min(y)
    assert np.asarray(lines["E"].get_ydata()).tolist() == [
        r["E"] for r in d["runs"][d["starts"][0]]["finest"]]
