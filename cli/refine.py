"""``--refine``: the chain at N, 2N (, 4N) links with the same settings, and each true-error
measure (``stringsplice.measures``) at the finest with its uncertainty |v_2N - v_N|, for
``simulate``, ``compare --chain`` and ``sweep --simulate``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import click

from .config import where
from .output import format_value

#: The finest chain --refine may ask for (simulate's bound on N).
MAX_N = 10_000
#: The suffixes refinement adds to a measure's name.
SUFFIXES = ("_uncertainty", "_order", "_richardson")


def refine_levels(ctx: click.Context, n: int, refine: int | None) -> list[int]:
    """The chains' links: [N] without --refine (N's own bound is the command's), else N,
    2N (, 4N); a usage error if the finest is beyond MAX_N."""
    if refine is None:
        return [n]
    levels = [n * 2**k for k in range(refine)]
    if levels[-1] > MAX_N:
        raise click.BadParameter(
            f"--refine {refine} runs N = {', '.join(map(str, levels))}: the finest is more "
            "than 10^4 links (a run costs O(N^2)); lower --n", param_hint=where(ctx, "refine"))
    return levels


def measured(levels: Sequence[Mapping[str, float]], links: Sequence[int],
             names: Sequence[str] | None = None) -> dict[str, Any]:
    """The measures at the finest level; with more than one level also their uncertainty
    (and order, Richardson estimate) and ``refine_n``, the links of every level."""
    from stringsplice.measures import MEASURES, refined

    names = MEASURES if names is None else names
    if len(levels) == 1:
        return {n: levels[0][n] for n in names}
    return {**refined(levels, names), "refine_n": list(links)}


def with_uncertainty(values: Mapping[str, Any], name: str) -> str:
    """``values[name]`` for a table, as "v ± u" when refined (and the order and Richardson
    estimate where there)."""
    text = format_value(values[name])
    u = values.get(f"{name}_uncertainty")
    if u is None:
        return text
    text += f" ± {u:.2g}"
    rich = values.get(f"{name}_richardson")
    if rich is not None and rich == rich:
        text += f" (order {values[f'{name}_order']:.2f}, Richardson {rich:.6g})"
    return text


def file_attrs(values: Mapping[str, Any]) -> dict[str, Any]:
    """The refinement's numbers for a file's root attributes (NaN kept: HDF5 holds it;
    the levels' links as text, "100,200")."""
    return {k: ",".join(map(str, v)) if k.endswith("refine_n") else v
            for k, v in values.items()
            if k.endswith("refine_n") or any(k.endswith(s) for s in SUFFIXES)}
