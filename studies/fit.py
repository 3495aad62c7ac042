"""`compare --fit`, tracked data and the towed-end warning, measured (docs/compare.md).

    python -m studies.fit        # about 90 s; prints the three tables docs/compare.md quotes

1. Hidden parameters: the pseudosolution on 31 frames x 51 points (21 where the noise is
   3e-3 L or more, or the polygon-length check refuses the frames), rotated, translated,
   re-timed and noisy, written to HDF5, and ``stringsplice compare FILE --fit --json`` run
   as a user would (a subprocess); and the same as a tracked CSV t,x,y.
2. Tracking noise: kink 4/9, 21 frames over +-0.8 T, points at random s, 5 seeds: what the
   noise does to the polyline's length, the measures at the true kink (each point at its
   projected s), and the fitted kink, s projected (the fit) or held at the polyline's
   scaled arc length (main's fit before issue 28).
3. The towed-end warning: the RMS over frames of the towed end's distance, for a clock in
   T_half, an offset clock, a rotated camera, a wrong scene, a wrong kink.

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
from stringsplice.compare import Motion, compare_motion
from stringsplice.fit import Points, fit_points, rotate, towed_end_distance
from stringsplice.tracked import Track, compare_track

HIDDEN = [(0.3, 0.12, 0.4, (0.25, -0.6), 2e-3, 1), (4 / 9, -0.2, -2.0, (1.5, 0.7), 4e-3, 2),
          (0.8, 0.05, 1.1, (-0.3, 0.2), 1e-3, 3), (0.05, 0.3, 3.0, (0.0, 2.0), 3e-3, 4)]
KEYS = ("kink", "time_offset", "rotation")


def hidden(folder: Path, tracked: bool) -> None:
    """Table 1: the fit through the command line, (fit - true) / uncertainty."""
    for kink, tau, th, b, sig, seed in HIDDEN:
        rng = np.random.default_rng(seed)
        ps = ss.Pseudosolution.from_kink(kink)
        t = np.linspace(-0.75, 0.75, 31) * ps.half_window + tau
        s = np.linspace(0, 1, 21 if sig >= 3e-3 else 51)
        f = ps.fields(s, t - tau, ("x", "y")).values
        x, y = rotate(th, f["x"], f["y"])
        x = x + b[0] + sig * rng.standard_normal(x.shape)
        y = y + b[1] + sig * rng.standard_normal(y.shape)
        path = folder / f"hidden{seed}.{'csv' if tracked else 'h5'}"
        if tracked:
            rows = [f"{float(ti)!r},{float(a)!r},{float(c)!r}"
                    for i, ti in enumerate(t) for a, c in zip(x[i], y[i], strict=True)]
            path.write_text("\n".join(["t,x,y", *rows]) + "\n")
        else:
            with h5py.File(path, "w") as h:
                h["t"], h["s"], h["x"], h["y"] = t, s, x, y
        r = subprocess.run(["stringsplice", "compare", str(path), "--fit", "--json"],
                           capture_output=True, text=True)
        if r.returncode:
            print(f"| {kink:.4g}, {tau}, {th}, {b}; {sig:g} | {r.stderr.strip()} | |")
            continue
        fit = json.loads(r.stdout)["fit"]
        vals = [fit[k] for k in KEYS] + fit["translation"]
        errs = [fit[f"{k}_uncertainty"] for k in KEYS] + fit["translation_uncertainty"]
        z = [(v - w) / e for v, w, e in zip(vals, [kink, tau, th, *b], errs, strict=True)]
        shown = ", ".join(f"{v:.5f} ± {e:.2g}" for v, e in zip(vals, errs, strict=True))
        print(f"| {kink:.4g}, {tau}, {th}, {b}; {sig:g} | {shown} | "
              f"{', '.join(f'{v:+.2f}' for v in z)} |")


def track(ps: ss.Pseudosolution, t: np.ndarray, rng: np.random.Generator, sig: float,
          n: int) -> Track:
    ts, xs, ys = [], [], []
    for ti in t:
        s = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, n - 2)), [1.0]])
        f = ps.evaluate(s, ti, ("x", "y"))
        ts.append(np.full(n, ti))
        xs.append(f["x"] + sig * rng.standard_normal(n))
        ys.append(f["y"] + sig * rng.standard_normal(n))
    return Track(np.concatenate(ts), np.concatenate(xs), np.concatenate(ys))


def noise() -> None:
    """Table 2: tracking noise against the measures and the fitted kink."""
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t = np.linspace(-0.8, 0.8, 21) * ps.half_window
    for n in (25, 50):
        for sig in (0.0, 1e-3, 2e-3, 3e-3):
            rows = []
            for seed in range(5):
                tr = track(ps, t, np.random.default_rng(seed), sig, n)
                s = tr.arc_length()
                excess = float(np.mean([s[i[-1]] for i in tr.frames()])) - 1.0
                c = compare_track(ps, tr.points(1.0))
                held = fit_points(Points(tr.t, tr.arc_lengths(1.0), tr.x, tr.y))  # s fixed
                fit = fit_points(tr.points(1.0))  # s projected
                rows.append((excess, c.max_deviation, c.max_free_end_acceleration_error,
                             fit.kink - 4 / 9, fit.kink_uncertainty, held.kink - 4 / 9,
                             held.kink_uncertainty))
            r = np.array(rows, dtype=np.float64)
            print(f"| {n}, {sig:g} | {r[:, 0].mean():+.2g} L | {r[:, 1].mean():.2g} | "
                  f"{r[:, 2].mean():.2g} | {r[:, 3].mean():+.2g} ({r[:, 4].mean():.1g}) | "
                  f"{r[:, 5].mean():+.2g} ({r[:, 6].mean():.1g}) |")


def towed() -> None:
    """Table 3: RMS over frames of the towed end's distance, in L."""
    s = np.linspace(0, 1, 21)
    for k in (0.0, 0.3, 4 / 9, 0.6):
        ps = ss.Pseudosolution.from_kink(k)
        T = ps.half_window
        t = np.linspace(-0.8, 0.8, 17) * T
        f = ps.fields(s, t, ("x", "y")).values
        x, y = rotate(0.01, f["x"], f["y"])

        def rms(model: ss.Pseudosolution, tt: np.ndarray, xx: np.ndarray,
                yy: np.ndarray) -> str:
            c = compare_motion(model, Motion(tt, s, xx, yy))
            return f"{float(np.sqrt(np.mean(towed_end_distance(c) ** 2))):.2g} L"

        other = ss.Pseudosolution.from_kink(0.3 if k != 0.3 else 0.0)
        print(f"| {k:.3g} | {rms(ps, t / T, f['x'], f['y'])} | "
              f"{rms(ps, t + 0.05, f['x'], f['y'])} | {rms(ps, t, x, y)} | "
              f"{rms(ss.Pseudosolution.from_kink(k, scene='pull'), t, f['x'], f['y'])} | "
              f"{rms(other, t, f['x'], f['y'])} |")


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        print("1. compare FILE --fit --json, HDF5 grid:")
        hidden(Path(d), tracked=False)
        print("\n   the same as a tracked CSV t,x,y:")
        hidden(Path(d), tracked=True)
    print("\n2. tracking noise (kink 4/9):")
    noise()
    print("\n3. towed end (t/T_half | t + 0.05 tau | rotated 0.01 rad | pull read as sym | "
          "another kink):")
    towed()


if __name__ == "__main__":
    main()
