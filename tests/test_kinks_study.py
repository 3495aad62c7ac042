"""docs/kinks.md is what studies/kinks.py renders from studies/kinks.json (so every number
the page quotes is the JSON's), and the figure the page shows is there."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies import kinks  # noqa: E402


def test_the_page_is_the_json_s() -> None:
    d = json.loads(kinks.JSON_OUT.read_text())
    assert kinks.DOC.read_text() == kinks.render(d)
    assert kinks.FIG.stat().st_size > 10_000


def test_the_answer_is_the_least_of_the_fine_chain() -> None:
    d = json.loads(kinks.JSON_OUT.read_text())
    a = kinks.analyse(d)
    for m in kinks.MEASURES:
        v = [r[m] for r in d["fine"]]
        assert a[m]["value"] == min(v) and d["kinks"][a[m]["least"]] == a[m]["kink"]
        assert a[m]["bar"] == abs(v[a[m]["least"]] - d["coarse"][a[m]["least"]][m])
    assert d["n"][1] == 2 * d["n"][0]
    assert np.allclose(d["kinks"], np.linspace(0, 1.2, len(d["kinks"])))
