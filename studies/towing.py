"""Any towed path, checked against the hanging chain; and the wand loop of docs/towing.md.

    python -m studies.towing            # the tables, the figure, the GIF

* The hanging chain (top fixed, g = L = 1), started at rest in mode k (k = 1, 2, 3) with
  lateral displacement a_k J0(j_{0,k} sqrt(s/L)), a_k = 0.01 (j_{0,1}/j_{0,k})^2 (the same
  largest slope, 0.0145, for every mode): the period from the free end's zero crossings
  (linear interpolation, 1.6 periods at 500 frames a period) against 4 pi / j_{0,k}, at
  N = 50 .. 800, RATTLE at its defaults. And the discrete chain's own modes
  (:func:`discrete_modes`): their periods against the continuum's (second order in 1/N),
  and RATTLE started at rest in one of them against its own period (:func:`modal_period`,
  the modal coordinate's zero crossings), mode 3 at N = 400 against the amplitude.
* The wand loop: ``stringsplice simulate --tow wand.csv --shape hanging --gravity 1``, the
  wand's tip circling forward (docs/towing.md), written to a temporary file and drawn to
  docs/img/towing-wand.png and docs/img/towing-wand.gif; and the same run with 1201 frames,
  against which the figure's free-end path between the 121 frames (the cubic through
  positions and velocities) and the polygon through them are measured.
* The pseudosolution's own towed end sampled into a CSV path, its start at the nodes into
  a shape CSV: ``simulate --kink 0 --tow --shape`` against ``simulate --kink 0``, compared
  through the files with h5py alone, and the deviation at t = 0 against the samples.

Prints the numbers and tables docs/towing.md quotes (markdown).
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


def hanging(k: int, n: int, a1: float = 0.01) -> float:
    """The measured period of mode k with N = n links, mode 1's amplitude a1."""
    mode = HangingMode(k, a1 * (HangingMode(1, 0).root / HangingMode(k, 0).root) ** 2)
    exact = mode.period(1.0, 1.0)
    chain = Chain(n, gravity=1.0)
    t1 = 1.6 * exact
    tt = np.linspace(0.0, t1, 8)
    x, y, vx, vy = mode.nodes(chain.s, 1.0, np.zeros(2))
    times = np.linspace(0.0, t1, 801)
    run = towed_run(chain, PathTow(tt, 0 * tt, 0 * tt), x, y, vx, vy, 0.0, t1, times=times)
    return period(run.run.x[:, 0], times)


def discrete_modes(n: int, gravity: float = 1.0, length: float = 1.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The hanging chain's own small oscillations: (omega (n,), ascending, and the modes
    (n, n), column k the lateral displacements of nodes 0 .. N-1, the top N fixed, the
    largest 1 and the free end's >= 0). Linearized about hanging straight down, with tensions
    T_k = g m(below link k) = g mu s_mid,k (``Chain.s_link``), m_j u_j'' =
    T_j (u_(j+1) - u_j) / h_j - T_(j-1) (u_j - u_(j-1)) / h_(j-1): K u = omega^2 M u, K
    tridiagonal; solved symmetric, M^(-1/2) K M^(-1/2) (scipy.linalg.eigh_tridiagonal)."""
    from scipy.linalg import eigh_tridiagonal

    chain = Chain(n, 1.0, length, gravity=gravity)
    h, m = chain.links, chain.node_mass[:-1]
    k = gravity * chain.mu * chain.s_link / h  # T_k / h_k, links 0 .. N-1
    diag = k + np.concatenate([[0.0], k[:-1]])
    off = -k[:-1]
    r = 1.0 / np.sqrt(m)
    w2, v = eigh_tridiagonal(diag * r * r, off * r[:-1] * r[1:])
    modes = v * r[:, None]
    modes /= np.max(np.abs(modes), axis=0) * np.where(modes[0] < 0, -1.0, 1.0)
    return np.sqrt(w2), modes


def discrete_start(chain: Chain, mode: np.ndarray, a: float) -> tuple[np.ndarray, ...]:
    """x, y, vx, vy at the nodes: the chain at rest in the discrete mode (``discrete_modes``
    column), lateral displacement a L mode_j, every link keeping its length."""
    u = np.concatenate([a * chain.length * mode, [0.0]])
    du, h = np.diff(u), chain.links
    y = np.concatenate([-np.cumsum(np.sqrt(h * h - du * du)[::-1])[::-1], [0.0]])
    return u, y, np.zeros_like(u), np.zeros_like(u)


def modal_period(k: int, n: int, a1: float = 0.01) -> tuple[float, float]:
    """(the discrete chain's own period of mode k, RATTLE's period of it): started at rest
    in the discrete mode, amplitude a_k = a1 (j_01 / j_0k)^2 as the J0 starts, and measured
    by the zero crossings of the modal coordinate q(t) = sum_j m_j phi_j x_j(t)."""
    omega, modes = discrete_modes(n)
    phi = modes[:, k - 1]
    a = a1 * (HangingMode(1, 0).root / HangingMode(k, 0).root) ** 2
    own = 2 * np.pi / float(omega[k - 1])
    chain = Chain(n, gravity=1.0)
    x, y, vx, vy = discrete_start(chain, phi, a)
    t1 = 1.6 * own
    tt = np.linspace(0.0, t1, 8)
    times = np.linspace(0.0, t1, 801)
    run = towed_run(chain, PathTow(tt, 0 * tt, 0 * tt), x, y, vx, vy, 0.0, t1, times=times)
    q = run.run.x[:, :-1] @ (chain.node_mass[:-1] * phi)
    return own, period(q, times)


def modal_table() -> str:
    """The discrete chain's eigenperiods against the continuum's 4 pi / j_0k (O(N^-2)), and
    RATTLE's period of each discrete mode against the chain's own."""
    exact = {k: HangingMode(k, 0.0).period(1.0, 1.0) for k in MODES}
    rows = ["| N | " + " | ".join(f"mode {k}: discrete − continuum" for k in MODES)
            + " | " + " | ".join(f"mode {k}: RATTLE − discrete" for k in MODES) + " |",
            "|---|" + "---|" * 2 * len(MODES)]
    prev: dict[int, float] = {}
    for n in NS:
        got = {k: modal_period(k, n) for k in MODES}
        cont = []
        for k in MODES:
            e = got[k][0] / exact[k] - 1
            order = f", order {np.log2(prev[k] / e):.2f}" if k in prev and e != 0 else ""
            cont.append(f"{e:+.2e}{order}")
            prev[k] = e
        own = [f"{got[k][1] / got[k][0] - 1:+.1e}" for k in MODES]
        rows.append(f"| {n} | " + " | ".join(cont) + " | " + " | ".join(own) + " |")
        print(rows[-1], file=sys.stderr, flush=True)
    return "\n".join(rows)


def _ratio(pair: tuple[float, float]) -> float:
    return pair[1] / pair[0] - 1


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
    """The wand loop's path as CSV (positions and their exact velocities: the ribbon then
    starts exactly at rest, only its top moving), its simulation, its figure and GIF."""
    t = np.linspace(0.0, T_WAND, 601)
    x = V * t + R * np.sin(W * t)
    y = R * (1 - np.cos(W * t))
    vx, vy = V + R * W * np.cos(W * t), R * W * np.sin(W * t)
    path = where / "wand.csv"
    np.savetxt(path, np.c_[t, x, y, vx, vy], delimiter=",", header="t,x,y,vx,vy",
               comments="", fmt="%.17g")
    out = where / "wand.h5"
    run = ["stringsplice"]
    subprocess.run([*run, "simulate", "--tow", str(path), "--shape", "hanging",
                    "--gravity", "1", "--n", "400", "--frames", "121", "-o", str(out)],
                   check=True)
    img = ROOT / "docs" / "img"
    subprocess.run([*run, "plot", str(out), "-o", str(where), "--animate"], check=True)
    for name in sorted(where.iterdir()):
        if name.suffix in (".png", ".gif"):
            target = img / f"towing-wand{name.suffix}"
            target.write_bytes(name.read_bytes())
            print(f"wrote {target.relative_to(ROOT)}", file=sys.stderr)


def free_end_between_frames(where: Path) -> str:
    """How well the towed figure's free-end path (the cubic through the 121 frames'
    positions and velocities, ``plot.style.hermite_path``) follows the free end of the same
    run with 1201 frames, against the polygon through the 121 frames: the distance from the
    1080 frames in between, in L."""
    from stringsplice.io import read
    from stringsplice.plot.style import hermite_path

    dense = where / "wand-dense.h5"
    subprocess.run(["stringsplice", "simulate", "--tow", str(where / "wand.csv"), "--shape",
                    "hanging", "--gravity", "1", "--n", "400", "--frames", "1201", "-o",
                    str(dense)], check=True, capture_output=True)
    g = read(dense).groups["nodes"]
    t, x, y, vx, vy = g["t"], g["x"][:, 0], g["y"][:, 0], g["vx"][:, 0], g["vy"][:, 0]
    k = np.arange(0, t.size, 10)
    mid = np.setdiff1d(np.arange(t.size), k)
    _, hx, hy = hermite_path(t[k], x[k], y[k], vx[k], vy[k], per_step=10)
    errors = {"cubic": np.hypot(hx - x, hy - y)[mid],
              "polygon": np.hypot(np.interp(t, t[k], x[k]) - x,
                                  np.interp(t, t[k], y[k]) - y)[mid]}
    return "free end between the 121 frames, distance from the 1201-frame run (L): " + \
        "; ".join(f"{n}: median {np.median(e):.2g}, 99th percentile "
                  f"{np.percentile(e, 99):.2g}, largest {e.max():.2g}"
                  for n, e in errors.items())


def pseudosolution_files(where: Path, samples: int = 201) -> tuple[Path, Path]:
    """The kink-0 pseudosolution's towed end over the default window, ``samples`` instants
    (positions only), and its start at the N = 400 chain's nodes, as CSV files."""
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    ps = Pseudosolution.from_kink(0.0)
    t0, t1 = default_window(ps)
    ts = np.linspace(t0, t1, samples)
    a = np.array([PseudosolutionTow(ps)(v) for v in ts])
    tow, shape = where / "ps-tow.csv", where / "ps-shape.csv"
    np.savetxt(tow, np.c_[ts, a[:, 0]], delimiter=",", header="t,x,y", comments="",
               fmt="%.17g")
    s = Chain(400).s
    f0 = start_data(ps, s, t0)
    np.savetxt(shape, np.c_[s, f0["x"], f0["y"], f0["vx"], f0["vy"]], delimiter=",",
               header="s,x,y,vx,vy", comments="", fmt="%.17g")
    return tow, shape


def sampled_pseudosolution(where: Path) -> list[str]:
    """simulate --kink 0 against simulate --kink 0 --tow ps-tow.csv --shape ps-shape.csv,
    compared through the files with h5py alone; and the deviation at t = 0 against the
    number of samples, with and without the derivatives (library calls)."""
    import h5py

    tow, shape = pseudosolution_files(where)
    ref, got = where / "ref.h5", where / "tow.h5"
    subprocess.run(["stringsplice", "simulate", "--kink", "0", "-o", str(ref)], check=True,
                   capture_output=True)
    subprocess.run(["stringsplice", "simulate", "--kink", "0", "--tow", str(tow), "--shape",
                    str(shape), "-o", str(got)], check=True, capture_output=True)
    lines = []
    with h5py.File(ref) as f, h5py.File(got) as g:
        i = int(np.flatnonzero(f["frames/t"][()] == 0.0)[0])
        s = f["nodes/s"][()]
        # at t = 0 the kink-0 pseudosolution is the line X = (s, 0)
        d_ref, d_got = (float(np.max(np.hypot(h["nodes/x"][i] - s, h["nodes/y"][i])))
                        for h in (f, g))
        gap = np.hypot(g["nodes/x"][()] - f["nodes/x"][()], g["nodes/y"][()] - f["nodes/y"][()])
        lines += [f"deviation at t = 0 from (s, 0), h5py only: kink 0 {d_ref:.7f}, sampled "
                  f"tow {d_got:.7f}, difference {d_got - d_ref:.2g}",
                  f"files' stored deviation at t = 0: {f['frames/deviation'][i]:.7f}, "
                  f"{g['frames/deviation'][i]:.7f}",
                  f"nodes apart at t = 0: {float(np.max(gap[i])):.2g}, over the window "
                  f"{float(np.max(gap)):.2g}"]
    return lines + _samples_table()


def _samples_table() -> list[str]:
    from stringsplice.model import evenly_spaced
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.shapes import sampled
    from stringsplice.simulate import (
        PseudosolutionTow,
        default_window,
        simulate_model,
        start_data,
    )
    from stringsplice.tow import simulate_towed

    ps = Pseudosolution.from_kink(0.0)
    ref = simulate_model(ps)
    i = int(np.flatnonzero(ref.t == 0.0)[0])
    t0, t1 = default_window(ps)
    chain = Chain(400)
    f0 = start_data(ps, chain.s, t0)
    shape = sampled(chain.s, f0["x"], f0["y"], f0["vx"], f0["vy"])
    rows = ["| samples | positions only | with vx, vy |", "|---|---|---|"]
    for m in (51, 101, 201, 401, 1001):
        ts = np.linspace(t0, t1, m)
        a = np.array([PseudosolutionTow(ps)(v) for v in ts])
        cells = []
        for kw in ({}, {"vx": a[:, 1, 0], "vy": a[:, 1, 1]}):
            tow = PathTow(ts, a[:, 0, 0], a[:, 0, 1], **kw)
            sim = simulate_towed(chain, tow, shape, t0, t1, evenly_spaced(t0, t1, 101),
                                 model=ps)
            cells.append(f"{sim.deviation[i] - ref.deviation[i]:+.1e}")  # type: ignore[union-attr]
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return rows


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        wand(Path(tmp))
        print(free_end_between_frames(Path(tmp)))
        for line in sampled_pseudosolution(Path(tmp)):
            print(line)
    print(table())
    print(modal_table())
    print("mode 3 at N = 400, RATTLE against the discrete chain, against the amplitude: "
          + ", ".join(f"a1 = {a:g}: {_ratio(modal_period(3, 400, a)):+.1e}"
                      for a in (0.01, 0.005, 0.0025)))
    exact = HangingMode(1, 0.0).period(1.0, 1.0)
    print("mode 1 at N = 400 against the amplitude: " + ", ".join(
        f"a = {a:g}: {hanging(1, 400, a) / exact - 1:+.1e}" for a in (0.01, 0.005, 0.0025)))


if __name__ == "__main__":
    main()
