"""Are `compare --fit`'s uncertainties honest, and does the misfit verdict fire where it
should? (docs/compare.md, "Calibration"; issue 28.)

    python -m studies.fit_calibration          # about a minute here; prints the tables

1. Pulls: the pseudosolution, hidden kink, clock and frame drawn at random (kink 0.1-0.8,
   offset +-0.2 tau, rotation +-pi, translation +-1 L), 9 frames over +-0.75 T, each frame
   20-60 points at random s, noise sigma per coordinate log-uniform in [1e-3, 5e-3] L;
   SEEDS seeds, fitted as tracked data (s unknown, projected) and as a grid (the same
   points' s known, one random set of s for all frames). For each parameter the RMS of the
   pull (fit - true) / uncertainty (1 if the bars are right), and the scatter and the noise
   estimate over the true sigma (the misfit verdict's inputs).
2. A chain's data (not a pseudosolution): `stringsplice simulate --kink 4/9 --n 200 --frames
   21 --t1 -0.05`, sampled at 20-60 random points a frame (linear between the chain's
   nodes), rotated by 0.7 rad, moved by (0.4, -0.3) L, re-clocked by +0.137 tau, with noise
   2e-3 L, written as a tracked CSV, and `stringsplice compare FILE --fit --json
   --bootstrap 20` run with and without --fix rotation=0.7 --fix translation=0.4,-0.3
   --fix time_offset=0.137, as a user would (subprocesses).

Nothing is written outside a temporary directory; no test runs this.
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

import h5py
import numpy as np

import stringsplice as ss
from stringsplice.fit import MISFIT_RATIO, Points, fit_points, rotate
from stringsplice.tracked import Track, usable

SEEDS = 24
NAMES = ("kink", "time_offset", "rotation", "translation_x", "translation_y")


def draw(rng: np.random.Generator) -> tuple[list[float], float, list[int]]:
    """Hidden (kink, offset, rotation, bx, by), the noise, and each frame's point count."""
    truth = [rng.uniform(0.1, 0.8), rng.uniform(-0.2, 0.2), rng.uniform(-np.pi, np.pi),
             rng.uniform(-1, 1), rng.uniform(-1, 1)]
    return truth, float(np.exp(rng.uniform(np.log(1e-3), np.log(5e-3)))), \
        [int(n) for n in rng.integers(20, 61, 9)]


def sample(truth: list[float], sigma: float, counts: list[int], rng: np.random.Generator,
           known: bool) -> Points:
    """The points: tracked (each frame its own random s, s unknown) or a grid (one random
    set of s, known)."""
    k, tau, th, bx, by = truth
    ps = ss.Pseudosolution.from_kink(k)
    grid_s = np.sort(rng.uniform(0, 1, max(counts)))
    ts, ss_, xs, ys = [], [], [], []
    for ti, n in zip(np.linspace(-0.75, 0.75, len(counts)) * ps.half_window, counts,
                     strict=True):
        s = grid_s if known else np.sort(rng.uniform(0, 1, n))
        f = ps.evaluate(s, np.full(s.size, ti), ("x", "y"))
        x, y = rotate(th, f["x"], f["y"])
        ts.append(np.full(s.size, ti + tau))
        ss_.append(s)
        xs.append(x + bx + sigma * rng.standard_normal(s.size))
        ys.append(y + by + sigma * rng.standard_normal(s.size))
    t, x, y = np.concatenate(ts), np.concatenate(xs), np.concatenate(ys)
    if known:
        return Points(t, np.concatenate(ss_), x, y)
    kept, _ = usable(Track(t, x, y), 1.0)
    return kept.points(1.0)


def calibrate(known: bool, seeds: int = SEEDS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Part 1 for tracked (known=False) or grid (known=True) data: the pulls (seeds, 5),
    the noise estimate over sigma and the scatter over the noise estimate (seeds,)."""
    z, ratio, est = [], [], []
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        truth, sigma, counts = draw(rng)
        fit = fit_points(sample(truth, sigma, counts, rng, known))
        vals = [fit.kink, fit.time_offset, fit.rotation, *fit.translation]
        errs = [fit.kink_uncertainty, fit.time_offset_uncertainty, fit.rotation_uncertainty,
                *fit.translation_uncertainty]
        d = np.subtract(vals, truth)
        d[2] = np.angle(np.exp(1j * d[2]))  # a rotation modulo 2 pi
        z.append(d / np.array(errs, dtype=np.float64))
        ratio.append(float(fit.scatter or np.nan) / float(fit.noise or np.nan))
        est.append(float(fit.noise or np.nan) / sigma)
    return np.array(z), np.array(est), np.array(ratio)


def pulls(known: bool) -> None:
    """Table 1's row."""
    z, est, ratio = calibrate(known)
    rms = np.sqrt(np.mean(np.square(z), axis=0))
    print(f"| {'grid, s known' if known else 'tracked, s unknown'} | "
          + " | ".join(f"{v:.2f}" for v in rms)
          + f" | {np.max(np.abs(z)):.1f} | {np.min(est):.2f}-{np.max(est):.2f} | "
          f"{np.min(ratio):.2f}-{np.max(ratio):.2f} |")


def chain_data(folder: Path) -> Path:
    """Part 2's tracked CSV from a chain run (module docstring)."""
    sim = folder / "chain.h5"
    subprocess.run(["stringsplice", "simulate", "--kink", "4/9", "--n", "200", "--frames",
                    "21", "--t1", "-0.05", "-o", str(sim)], check=True, capture_output=True)
    with h5py.File(sim) as f:
        t, s, x, y = (f[f"nodes/{k}"][()] for k in ("t", "s", "x", "y"))
    rng = np.random.default_rng(7)
    rows = ["t,x,y"]
    for i, ti in enumerate(t):
        n = int(rng.integers(20, 61))
        at = np.sort(rng.uniform(0, 1, n))
        px, py = rotate(0.7, np.interp(at, s, x[i]), np.interp(at, s, y[i]))
        px = px + 0.4 + 2e-3 * rng.standard_normal(n)
        py = py - 0.3 + 2e-3 * rng.standard_normal(n)
        rows += [f"{float(ti) + 0.137!r},{float(a)!r},{float(b)!r}"
                 for a, b in zip(px, py, strict=True)]
    path = folder / "chain-tracked.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def chain(folder: Path) -> None:
    """Table 2: the chain's data fitted free and with the frame and clock fixed."""
    path = chain_data(folder)
    fixes = ["--fix", "rotation=0.7", "--fix", "translation=0.4,-0.3", "--fix",
             "time_offset=0.137"]
    for extra in ([], fixes):
        r = subprocess.run(["stringsplice", "compare", str(path), "--fit", "--json",
                            "--bootstrap", "20", *extra],
                           capture_output=True, text=True, check=True)
        fit = json.loads(r.stdout)["fit"]

        def pm(name: str, fit: dict = fit) -> str:
            e = fit[f"{name}_uncertainty"]
            return f"{fit[name]:.4f}" + ("" if e is None else f" ± {e:.2g}")

        b = fit["bootstrap"]
        spread = ", ".join("—" if b[n] is None else f"{b[n]:.2g}"
                           for n in ("kink", "rotation", "time_offset"))
        print(f"| {'frame and clock fixed' if extra else 'all free'} | {pm('kink')} | "
              f"{pm('rotation')} | {pm('time_offset')} | {fit['scatter']:.2g} L | "
              f"{fit['noise']:.2g} L | {'yes' if fit['misfit'] else 'no'} | {spread} |")
        print(f"|   stderr: {r.stderr.strip()} |")


def main() -> None:
    print(f"1. pull RMS over {SEEDS} seeds (kink, time_offset, rotation, translation x, y | "
          "largest |pull| | noise estimate / sigma | scatter / noise estimate; the misfit "
          f"verdict at {MISFIT_RATIO:g}):")
    pulls(known=False)
    pulls(known=True)
    print("\n2. a chain of kink 4/9 (true rotation 0.7, time offset 0.137):")
    with tempfile.TemporaryDirectory() as d:
        chain(Path(d))


if __name__ == "__main__":
    main()
