"""The loads' cost to a run without them (issue 30 §5), a ratio measured in one run; and a
step with drag against the plain step.

    python benchmarks/bench_loads.py                  # N = 400, baseline c8637e4
    python benchmarks/bench_loads.py --n 1600 --repeat 5 --baseline REV

1. **Before and after** (``bench_force_seam.before_after``): ``simulate(kink, n=N)`` in
   fresh subprocesses, alternating the baseline revision's tree (``git archive``) and the
   current one ``--repeat`` times each; the fastest integration time per step of each, their
   ratio (issue: within 5%), and whether steps, tip speed and positions agree bit for bit.
2. **A towed run** the same way: the hanging chain under a fixed top (a path tow, the
   code path ``loads.scene_forces`` now chooses for), gravity 1, mode 1, over 5 tau.
3. **Drag's own cost**: in this process, that towed run with linear drag against without
   (CPU seconds per step; drag is evaluated in numpy between the compiled stages).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_force_seam import before_after  # noqa: E402

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
TOWED = """
import json, sys
import numpy as np
from stringsplice.chain import Chain
from stringsplice.shapes import HangingMode
from stringsplice.tow import PathTow, simulate_towed
t = np.linspace(0.0, 5.0, 8)
tow = PathTow(t, 0 * t, 0 * t)
simulate_towed(Chain(20, gravity=1.0), tow, HangingMode(1, 0.01), 0.0, 5.0, t)
r = simulate_towed(Chain(int(sys.argv[1]), gravity=1.0), tow, HangingMode(1, 0.01), 0.0, 5.0,
                   np.linspace(0.0, 5.0, 51)).run
print(json.dumps({"per_step": r.wall_time / r.nsteps, "cpu": r.cpu_time / r.nsteps,
                  "nsteps": r.nsteps, "x": float(r.x[-1].sum())}))
"""


def towed(tree: Path, n: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", TOWED, str(n)], cwd=tree, env=env,
                         capture_output=True, text=True, check=True)
    return dict(json.loads(out.stdout.splitlines()[-1]))


def towed_before_after(baseline: Path, n: int, repeat: int) -> None:
    runs: dict[str, list[dict[str, float]]] = {"baseline": [], "current": []}
    for _ in range(repeat):
        runs["baseline"].append(towed(baseline, n))
        runs["current"].append(towed(ROOT, n))
    best = {k: min(v, key=lambda r: r["per_step"]) for k, v in runs.items()}
    cpu = {k: min(r["cpu"] for r in v) for k, v in runs.items()}
    same = all(best["baseline"][k] == best["current"][k] for k in ("nsteps", "x"))
    print(f"hanging chain under a fixed top, N = {n}: per step baseline "
          f"{best['baseline']['per_step'] * 1e6:.2f} us, current "
          f"{best['current']['per_step'] * 1e6:.2f} us: ratio "
          f"{best['current']['per_step'] / best['baseline']['per_step']:.3f} (CPU "
          f"{cpu['current'] / cpu['baseline']:.3f}); same steps and positions: {same}")


def drag_cost(n: int, repeat: int) -> None:
    import numpy as np

    from stringsplice.chain import Chain
    from stringsplice.shapes import HangingMode
    from stringsplice.tow import PathTow, simulate_towed

    t = np.linspace(0.0, 5.0, 8)
    tow = PathTow(t, 0 * t, 0 * t)
    best: dict[str, float] = {}
    for _ in range(repeat):
        for name, kw in (("no drag", {}), ("linear drag 0.1", {"drag_normal": 0.1})):
            r = simulate_towed(Chain(n, gravity=1.0, **kw), tow,  # type: ignore[arg-type]
                               HangingMode(1, 0.01), 0.0, 5.0, np.linspace(0, 5, 51)).run
            best[name] = min(best.get(name, np.inf), r.cpu_time / r.nsteps)
    base = best["no drag"]
    print(f"N = {n}: " + "; ".join(f"{k} {c * 1e6:.1f} us CPU a step ({c / base:.2f}x)"
                                   for k, c in best.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", default="c8637e4", help="git revision before the loads")
    args = ap.parse_args()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.baseline],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        for kink in (0.0, 4 / 9):
            before_after(Path(tmp), kink, args.n, args.repeat)
        towed_before_after(Path(tmp), args.n, args.repeat)
    drag_cost(args.n, args.repeat)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
