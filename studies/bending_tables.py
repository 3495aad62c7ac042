"""The markdown tables docs/simulation.md and docs/performance.md quote, from
studies/bending.json (``python -m studies.bending table``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: the flexible rigid chain's crack (docs/simulation-numbers.json: kink0.crack.uniform)
RIGID_PEAK = {400: 4.342, 800: 5.023, 1600: 5.849, 3200: 6.863, 6400: 8.121}


def _e(x: float) -> str:
    return f"{x:.2e}" if x != 0 else "0"


def cantilever(d: dict[str, Any]) -> str:
    rows = ["| N | mode 1: period (error) | mode 2: period (error) | static deflection error |",
            "|---|---|---|---|", "| exact | 17.87019 | 2.85087 | mu g L^4 / (8 EI) |"]
    c, st = d.get("cantilever", {}), d.get("static", {})
    for n in (25, 50, 100, 200, 400):
        cells = []
        for k in (1, 2):
            r = c.get(f"{k}/{n}")
            cells.append(f"{r['period']:.5f} ({r['error']:+.1e})" if r else "")
        s = st.get(str(n))
        cells.append(f"{s['error']:+.1e}" if s else "")
        rows.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def stretchy(d: dict[str, Any]) -> str:
    h, p = d.get("hanging_stretch", {}), d.get("pulse", {})
    out = ["| EA (N = 100) | mean stretch / (mu g L^2 / 2 EA) - 1 | largest / it |",
           "|---|---|---|"]
    out += [f"| {float(k):g} | {r['error']:+.1e} | {r['max_over_exact']:.5f} |"
            for k, r in h.items()]
    out += ["", "| N (EA = 100) | pulse arrival (exact 0.105) | error |", "|---|---|---|"]
    out += [f"| {k} | {r['arrival']:.5f} | {r['error']:+.1e} |" for k, r in p.items()]
    return "\n".join(out)


def limits(d: dict[str, Any]) -> str:
    lim = d.get("limit", {})
    rows = ["| chain (kink 0, N = 400) | max distance to the rigid flexible chain | at t = 0 "
            "| max tip speed (t) | E analogue | steps |", "|---|---|---|---|---|---|"]
    for k, r in lim.items():
        rows.append(f"| {k} | {_e(r['max_distance'])} | {_e(r['distance_t0'])} | "
                    f"{r['max_tip_speed']:.3f} ({r['max_tip_speed_t']:.4f}) | "
                    f"{r['free_end_acceleration_error']:.3f} | {r['nsteps']} |")
    return "\n".join(rows)


def crack(d: dict[str, Any]) -> str:
    runs = d.get("crack", {})
    eis = sorted({r["ei"] for r in runs.values()}, reverse=True)
    ns = sorted({r["n"] for r in runs.values()})
    head = "| EI \\ N | " + " | ".join(str(n) for n in ns) + " |"
    rows = [head, "|---" * (len(ns) + 1) + "|"]
    for ei in eis:
        cells = []
        for n in ns:
            r = runs.get(f"{ei:g}/{n}")
            cells.append(f"{r['max_tip_speed']:.3f} at {r['max_tip_speed_t']:.4f}" if r else "")
        rows.append(f"| {ei:g} | " + " | ".join(cells) + " |")
    rows.append("| 0 (rigid) | " + " | ".join(f"{RIGID_PEAK[n]:.3f}" if n in RIGID_PEAK
                                              else "" for n in ns) + " |")
    return "\n".join(rows)


#: the rigid chain's steps over the default window (kink 0; docs/simulation-numbers.json
#: has N = 1600's, kink0.speed.rattle_1600_steps; the others from the same study's runs)
def steps(d: dict[str, Any]) -> str:
    runs = d.get("crack", {})
    eis = sorted({r["ei"] for r in runs.values()}, reverse=True)
    ns = sorted({r["n"] for r in runs.values()})
    out = ["| steps: EI \\ N | " + " | ".join(str(n) for n in ns) + " |",
           "|---" * (len(ns) + 1) + "|"]
    for ei in eis:
        cells = [f"{runs[k]['nsteps']}" if (k := f"{ei:g}/{n}") in runs else "" for n in ns]
        out.append(f"| {ei:g} | " + " | ".join(cells) + " |")
    se = d.get("start_energy", {})
    if se:
        out += ["", "| N | bending energy at t0 (EI = 1e-4) | largest turning angle | at s |",
                "|---|---|---|---|"]
        out += [f"| {k} | {r['energy']:.3e} | {r['max_turn']:.4f} | {r['at_s']:.3f} |"
                for k, r in sorted(se.items(), key=lambda kv: int(kv[0]))]
    return "\n".join(out)


def analogue(d: dict[str, Any]) -> str:
    runs = d.get("crack", {})
    eis = sorted({r["ei"] for r in runs.values()}, reverse=True)
    ns = sorted({r["n"] for r in runs.values()})
    out = ["| E analogue: EI \\ N | " + " | ".join(str(n) for n in ns) + " |",
           "|---" * (len(ns) + 1) + "|"]
    for ei in eis:
        cells = [f"{runs[k]['free_end_acceleration_error']:.3g}" if (k := f"{ei:g}/{n}") in runs
                 else "" for n in ns]
        out.append(f"| {ei:g} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def converged(d: dict[str, Any]) -> str:
    """The finest two N of each EI: the peak, its bar |v_N - v_N/2|, and the fit
    v = A EI^-b over the EI whose bar is below 2%."""
    runs = d.get("crack", {})
    eis = sorted({r["ei"] for r in runs.values()}, reverse=True)
    rows = ["| EI | finest N | max tip speed | change from N/2 | at t |", "|---|---|---|---|---|"]
    fit = []
    for ei in eis:
        mine = sorted((r for r in runs.values() if r["ei"] == ei), key=lambda r: r["n"])
        if len(mine) < 2:
            continue
        a, b = mine[-2], mine[-1]
        change = b["max_tip_speed"] / a["max_tip_speed"] - 1
        rows.append(f"| {ei:g} | {b['n']} | {b['max_tip_speed']:.3f} | {change:+.1%} | "
                    f"{b['max_tip_speed_t']:.4f} |")
        if abs(change) < 0.02:
            fit.append((ei, b["max_tip_speed"]))
    out = "\n".join(rows)
    if len(fit) >= 2:
        x, y = np.log([f[0] for f in fit]), np.log([f[1] for f in fit])
        slope, icpt = np.polyfit(x, y, 1)
        out += (f"\n\nfit over the converged EI ({', '.join(f'{f[0]:g}' for f in fit)}): "
                f"max tip speed = {math.exp(icpt):.3f} EI^{slope:.4f}")
        rn = np.log(list(RIGID_PEAK)), np.log(list(RIGID_PEAK.values()))
        s2, _ = np.polyfit(*rn, 1)
        out += f"; the rigid chain: {s2:.4f} per log N"
    return out


def elastica(d: dict[str, Any]) -> str:
    e = d.get("elastica", {})
    if "pyelastica" not in e or "chain" not in e:
        return ""
    pe, ch = e["pyelastica"], e["chain"]
    m = min(len(pe["t"]), len(ch["t"]))
    gap = np.hypot(np.array(pe["x"][:m]) - ch["x"][:m], np.array(pe["y"][:m]) - ch["y"][:m])
    t = np.array(ch["t"][:m])
    before = gap[t <= 0]
    span = ch["t"][-1] - ch["t"][0]
    rows = ["| | PyElastica 1.0 (PositionVerlet) | stringsplice (RATTLE's velocity Verlet) |",
            "|---|---|---|"]
    for name, key, fmt in (("steps", "nsteps", "{:d}"), ("wall time, s", "wall_time", "{:.1f}"),
                           ("CPU time, s", "cpu_time", "{:.1f}"),
                           ("max tip speed", "max_tip_speed", "{:.3f}"),
                           ("at t", "max_tip_speed_t", "{:.4f}")):
        rows.append(f"| {name} | {fmt.format(pe[key])} | {fmt.format(ch[key])} |")
    rows.append(f"| steps per tau | {pe['nsteps'] / span:.0f} | {ch['nsteps'] / span:.0f} |")
    rows.append(f"| CPU per step, us | {pe['cpu_time'] / pe['nsteps'] * 1e6:.0f} | "
                f"{ch['cpu_time'] / ch['nsteps'] * 1e6:.0f} |")
    out = "\n".join(rows)
    out += (f"\n\ntip distance between the two: max {np.max(before):.2e} L up to t = 0, "
            f"{np.max(gap):.2e} L over the window (at t = {t[int(np.argmax(gap))]:.4f})")
    sh = e.get("shared")
    if sh:
        out += ("\n\n| the shared PyElastica run (EI = 1e-6, EA = 1e4, N = 200, to t = 0) "
                "against | the free end, max over the frames | any node | where (s, t) |\n"
                "|---|---|---|---|\n")
        for name, what in (("elastic", "the rod, EI = 1e-6, EA = 1e4, N = 200"),
                           ("rigid", "the rigid flexible chain, N = 200")):
            r = sh[name]
            out += (f"| {what} | {r['tip_distance']:.1e} | {r['max_distance']:.1e} | "
                    f"{r['max_distance_s']:.3f}, {r['max_distance_t']:.3f} |\n")
        out = out.rstrip("\n")
    return out


#: docs' blocks, each between <!-- bending:NAME --> and <!-- /bending:NAME --> in the page
PARTS: dict[str, tuple[str, Any]] = {
    "cantilever": ("simulation.md", cantilever), "stretchy": ("simulation.md", stretchy),
    "limits": ("simulation.md", limits), "crack": ("simulation.md", crack),
    "analogue": ("simulation.md", analogue), "converged": ("simulation.md", converged),
    "steps": ("simulation.md", steps),
    "elastica": ("simulation.md", elastica),
}


def tables(d: dict[str, Any]) -> dict[str, str]:
    """Each block's text (``PARTS``)."""
    return {name: make(d) for name, (_, make) in PARTS.items()}


def write_docs(d: dict[str, Any], docs: Any) -> None:
    """Put each block into its page between its markers (docs: the docs/ folder)."""
    for name, text in tables(d).items():
        path = docs / PARTS[name][0]
        page = path.read_text()
        start, end = f"<!-- bending:{name} -->\n", f"\n<!-- /bending:{name} -->"
        i, j = page.index(start) + len(start), page.index(end)
        path.write_text(page[:i] + text + page[j:])


def figure(d: dict[str, Any], path: str) -> None:
    """docs/img/bending-crack.png: the peak tip speed against N at each EI beside the
    rigid chain's (left), and the converged peak against EI (right)."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    runs = d.get("crack", {})
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    ns = sorted(RIGID_PEAK)
    ax.plot(ns, [RIGID_PEAK[n] for n in ns], "k-o", label="EI = 0 (rigid, flexible)")
    best = []
    for ei in sorted({r["ei"] for r in runs.values()}, reverse=True):
        mine = sorted((r for r in runs.values() if r["ei"] == ei), key=lambda r: r["n"])
        ax.plot([r["n"] for r in mine], [r["max_tip_speed"] for r in mine], "o-",
                label=f"EI = {ei:g}")
        if len(mine) >= 2:
            best.append((ei, mine[-1]["max_tip_speed"],
                         abs(mine[-1]["max_tip_speed"] - mine[-2]["max_tip_speed"])))
    ax.set(xscale="log", yscale="log", xlabel="links N", ylabel="max tip speed (L / tau)",
           title="kink 0: the crack against N")
    ax.set_xticks(ns, [str(n) for n in ns], minor=False)
    ax.set_xticks([], minor=True)
    ax.legend(fontsize=7)
    if best:
        e, v, u = (np.array(c) for c in zip(*best, strict=True))
        bx.errorbar(e, v, yerr=u, fmt="o", capsize=3, label="finest N (bar: change from N/2)")
        bx.set(xscale="log", yscale="log", xlabel="EI (mu L^3 tau^-2)",
               ylabel="max tip speed (L / tau)", title="the converged crack against EI")
        bx.legend(fontsize=7)
    for a in (ax, bx):
        a.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        a.yaxis.set_minor_formatter(matplotlib.ticker.ScalarFormatter())
    fig.savefig(path, dpi=90)
