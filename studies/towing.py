"""Any towed path, checked against the hanging chain; and the wand loop of docs/towing.md.

    python -m studies.towing            # the table (about 30 s here), the figure, the GIF

* The hanging chain (top fixed, g = L = 1), started at rest in mode k (k = 1, 2, 3) with
  lateral displacement a_k J0(j_{0,k} sqrt(s/L)), a_k = 0.01 (j_{0,1}/j_{0,k})^2 (the same
  largest slope, 0.0145, for every mode): the period from the free end's zero crossings
  (linear interpolation, 1.6 periods at 500 frames a period) against 4 pi / j_{0,k}, at
  N = 50 .. 800, RATTLE at its defaults.
* The wand loop: ``stringsplice simulate --tow wand.csv --shape hanging --gravity 1``, the
  wand's tip circling forward (docs/towing.md), written to a temporary file and drawn to
  docs/img/towing-wand.png and docs/img/towing-wand.gif.

Prints the table as docs/towing.md quotes it (markdown).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from stringsplice.chain import Chain
from stringsplice.shapes import HangingMode
from stringsplice.tow import PathTow, towed_run

ROOT = Path(__file__).resolve().parents[1]
NS = (50, 100, 200, 400, 800)
MODES = (1, 2, 3)
#: the wand: its tip circles with radius R at angular frequency W while moving forward at V
R, W, V, T_WAND = 0.2, 4.0, 0.2, 6.0


def period(x: np.ndarray, t: np.ndarray) -> float:
    """Twice the mean spacing of the zero crossings of x(t), linearly interpolated."""
    i = np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return 2 * float(np.mean(np.diff(tc)))


def hanging(k: int, n: int) -> float:
    """The measured period of mode k with N = n links."""
    mode = HangingMode(k, 0.01 * (HangingMode(1, 0).root / HangingMode(k, 0).root) ** 2)
    exact = mode.period(1.0, 1.0)
    chain = Chain(n, gravity=1.0)
    t1 = 1.6 * exact
    tt = np.linspace(0.0, t1, 8)
    x, y, vx, vy = mode.nodes(chain.s, 1.0, np.zeros(2))
    times = np.linspace(0.0, t1, 801)
    run = towed_run(chain, PathTow(tt, 0 * tt, 0 * tt), x, y, vx, vy, 0.0, t1, times=times)
    return period(run.run.x[:, 0], times)


def table() -> str:
    head = "| N | " + " | ".join(f"mode {k}: period (error)" for k in MODES) + " |"
    rows = [head, "|---|" + "---|" * len(MODES)]
    exact = {k: HangingMode(k, 0.0).period(1.0, 1.0) for k in MODES}
    rows.append("| exact, 4π / j₀,ₖ | " + " | ".join(f"{exact[k]:.5f}" for k in MODES) + " |")
    for n in NS:
        cells = []
        for k in MODES:
            p = hanging(k, n)
            cells.append(f"{p:.5f} ({p / exact[k] - 1:+.1e})")
        rows.append(f"| {n} | " + " | ".join(cells) + " |")
        print(rows[-1], file=sys.stderr, flush=True)
    return "\n".join(rows)


def wand(where: Path) -> None:
    """The wand loop's path as CSV, its simulation, its figure and GIF."""
    t = np.linspace(0.0, T_WAND, 601)
    x = V * t + R * np.sin(W * t)
    y = R * (1 - np.cos(W * t))
    path = where / "wand.csv"
    np.savetxt(path, np.c_[t, x, y], delimiter=",", header="t,x,y", comments="")
    out = where / "wand.h5"
    run = ["stringsplice"]
    subprocess.run([*run, "simulate", "--tow", str(path), "--shape", "hanging",
                    "--gravity", "1", "--n", "400", "--frames", "121", "-o", str(out)],
                   check=True)
    img = ROOT / "docs" / "img"
    subprocess.run([*run, "plot", str(out), "-o", str(where), "--animate", "--dpi", "80"],
                   check=True)
    for name in sorted(where.iterdir()):
        if name.suffix in (".png", ".gif"):
            target = img / f"towing-wand{name.suffix}"
            target.write_bytes(name.read_bytes())
            print(f"wrote {target.relative_to(ROOT)}", file=sys.stderr)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        wand(Path(tmp))
    print(table())


if __name__ == "__main__":
    main()
