"""Every number of a fixed set of commands, before and after a refactoring (issue 26).

    python tests/reference/commands.py capture TREE OUT.json   # run the commands from TREE
    python tests/reference/commands.py compare BEFORE.json AFTER.json

``capture`` runs each command of COMMANDS with the package of the source tree TREE (a
checkout or a ``git archive`` of one; put first on sys.path, so an installed stringsplice is
shadowed) in a scratch folder, and keeps its exit code, its stdout (parsed when it is
JSON), its stderr, and every HDF5 file it wrote (each member's attributes and datasets, as
values). ``compare`` walks two captures key by key: strings, integers, flags and shapes
exactly, floats to TOLERANCE_ULPS units in the last place (a refactoring that moves code
leaves the same operations in the same order: 0 expected), NaN equal to NaN; keys in
VOLATILE (wall clocks, the command line) are left out, and seconds in stderr are masked.
It prints the largest difference seen and exits 1 on any difference beyond that.

The scene files (a tow path, a shape, a tracked CSV) are written by this script, the same
bytes every time; the PyElastica file is /work/shared/data's (skipped if absent).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

#: Floats may differ by this many units in the last place (0 expected: the same code).
TOLERANCE_ULPS = 4
#: Keys whose values are the clock's or the run's provenance, not numbers of the physics.
VOLATILE = {"wall_time", "cpu_time", "accuracy_wall_time", "chain_wall_time",
            "chain_accuracy_wall_time", "simulate_wall_time", "command_line", "created",
            "history", "DIMENSION_LIST", "REFERENCE_LIST", "accuracy_message",
            "chain_accuracy_message", "elapsed"}
PYELASTICA = "/work/shared/data/pyelastica-kink0-n200.csv.gz"

#: (name, arguments): run in one scratch folder, in this order (later ones read files that
#: earlier ones wrote).
COMMANDS: list[tuple[str, list[str]]] = [
    ("solve", ["solve", "--kink", "4/9", "--json"]),
    ("solve-file", ["solve", "--kink", "0.3", "--scene", "pull", "-o", "solve.h5", "--json"]),
    ("sweep", ["sweep", "--from", "0.3", "--to", "0.36", "--num", "7", "--json"]),
    ("sim-0", ["simulate", "--kink", "0", "--n", "50", "--frames", "21", "--json",
               "-o", "sim0.h5"]),
    ("sim-4/9", ["simulate", "--kink", "4/9", "--n", "50", "--frames", "21", "--json",
                 "-o", "sim49.h5"]),
    ("sim-0.9", ["simulate", "--kink", "0.9", "--n", "40", "--frames", "11", "--grading",
                 "0.5", "--start", "links", "--end-mass", "full", "--json"]),
    ("sim-table", ["simulate", "--kink", "0.3", "--n", "30", "--frames", "11"]),
    ("sim-dop853", ["simulate", "--kink", "0.3", "--n", "20", "--frames", "11",
                    "--integrator", "dop853", "--rtol", "1e-6", "--atol", "1e-7", "--json",
                    "-o", "dop.h5"]),
    ("sim-courant", ["simulate", "--kink", "0.3", "--n", "30", "--frames", "11",
                     "--courant", "0.3", "--max-turn", "0.05", "--json"]),
    ("sim-times", ["simulate", "--kink", "0", "--n", "30", "--times", "-0.8,-0.4,0,0.4,0.8",
                   "--json"]),
    ("sim-refine3", ["simulate", "--kink", "0.3", "--n", "20", "--frames", "21",
                     "--refine", "3", "--json", "-o", "refine.h5"]),
    ("sim-refine-table", ["simulate", "--kink", "0.3", "--n", "20", "--frames", "21",
                          "--refine"]),
    ("sim-accuracy", ["simulate", "--kink", "0", "--n", "20", "--frames", "21",
                      "--accuracy", "0.3", "--json"]),
    ("compare-pyelastica", ["compare", PYELASTICA, "--kink", "0", "--json", "-o", "cmp-pe.h5"]),
    ("compare-pyelastica-table", ["compare", PYELASTICA, "--kink", "0"]),
    ("compare-file", ["compare", "sim49.h5", "--json"]),
    ("compare-chain", ["compare", "sim49.h5", "--chain", "--n", "20", "--json",
                       "-o", "cmp-chain.h5"]),
    ("compare-chain-refine", ["compare", "sim0.h5", "--chain", "--n", "10", "--refine",
                              "--integrator", "dop853", "--rtol", "1e-6", "--json"]),
    ("compare-chain-table", ["compare", "sim0.h5", "--chain", "--n", "20"]),
    ("compare-fit", ["compare", "tracked.csv", "--fit", "--json", "-o", "fit.h5"]),
    ("compare-fit-h5", ["compare", "sim49.h5", "--fit", "--json"]),
    ("sweep-simulate", ["sweep", "--simulate", "--from", "0", "--to", "0.6", "--num", "3",
                        "--n", "20", "--frames", "11", "--workers", "1", "--json",
                        "-o", "simsweep.h5"]),
    ("sweep-simulate-refine", ["sweep", "--simulate", "--from", "0.2", "--to", "0.4",
                               "--num", "2", "--n", "10", "--frames", "11", "--workers",
                               "1", "--refine", "--integrator", "dop853", "--sim-rtol",
                               "1e-6", "--csv"]),
    ("tow-shape-gravity", ["simulate", "--tow", "wand.csv", "--shape", "hanging",
                           "--gravity", "1", "--n", "30", "--frames", "11", "--json",
                           "-o", "wand.h5"]),
    ("tow-table", ["simulate", "--tow", "wand.csv", "--shape", "hanging:1:0.01",
                   "--gravity", "1", "--n", "20", "--frames", "11"]),
    ("tow-shape-file", ["simulate", "--tow", "wand.csv", "--shape", "shape.csv", "--n", "20",
                        "--frames", "11", "--json"]),
    ("tow-kink", ["simulate", "--kink", "0", "--shape", "straight:0.3", "--gravity", "0.5",
                  "--n", "20", "--frames", "11", "--json", "-o", "towk.h5"]),
    ("tow-kink-refine", ["simulate", "--kink", "0.3", "--gravity", "0.2", "--n", "10",
                         "--frames", "11", "--refine", "--json"]),
    # the elastic rod (issue 29), its settings declared with the chain's (issue 26)
    ("sim-bending", ["simulate", "--kink", "0", "--n", "20", "--frames", "11", "--bending",
                     "1e-3", "--towed-end", "clamped", "--json", "-o", "bend.h5"]),
    ("sim-bending-table", ["simulate", "--kink", "0", "--n", "20", "--frames", "11",
                           "--bending", "1e-3"]),
    ("sim-stretch", ["simulate", "--kink", "0.3", "--n", "20", "--frames", "11", "--stretch",
                     "1e4", "--json"]),
    ("tow-bending", ["simulate", "--tow", "wand.csv", "--shape", "hanging", "--gravity", "1",
                     "--n", "20", "--frames", "11", "--bending", "1e-3", "--json"]),
    ("compare-chain-bending", ["compare", "sim0.h5", "--chain", "--n", "20", "--bending",
                               "1e-3", "--json"]),
    ("sweep-simulate-bending", ["sweep", "--simulate", "--from", "0", "--to", "0.3", "--num",
                                "2", "--n", "10", "--frames", "11", "--workers", "1",
                                "--bending", "1e-3", "--json"]),
    ("refused-stretch", ["simulate", "--kink", "0", "--stretch", "1e3", "--integrator",
                         "dop853"]),
    ("refused-foreign", ["simulate", "--kink", "0", "--rtol", "1e-3"]),
    ("refused-sweep", ["sweep", "--simulate", "--num", "2", "--courant", "3"]),
    ("refused-compare", ["compare", "sim0.h5", "--integrator", "dop853"]),
    # the loads (issue 30): drag, a free and a pulled end, a tip mass, a density
    ("tow-free-drag", ["simulate", "--tow", "none", "--shape", "straight:0.2", "--gravity",
                       "1", "--drag-normal", "2", "--drag-tangent", "0.5", "--drag-law",
                       "quadratic", "--flow", "0.1,0", "--n", "20", "--frames", "11",
                       "--json", "-o", "free.h5"]),
    ("tow-pull-tip", ["simulate", "--pull", "pull.csv", "--shape", "hanging", "--gravity",
                      "1", "--tip-mass", "0.5", "--n", "20", "--frames", "11", "--json"]),
    ("tow-density", ["simulate", "--tow", "wand.csv", "--shape", "hanging", "--gravity", "1",
                     "--density", "power:1", "--tip-mass", "0.1", "--n", "20", "--frames",
                     "11", "--json", "-o", "dens.h5"]),
    ("sim-drag", ["simulate", "--kink", "0", "--n", "20", "--frames", "11", "--drag-normal",
                  "0.3", "--json"]),
    ("refused-drag", ["simulate", "--kink", "0", "--drag-normal", "1", "--integrator",
                      "dop853"]),
]


def _scene_files(folder: Path) -> None:
    """The tow path (a wand's tip moving up and sideways), a shape (a straight line) and a
    pull (a force t,fx,fy)."""
    rows = ["t,x,y"]
    for i in range(41):
        t = -0.5 + i / 40
        rows.append(f"{t!r},{0.1 * math.sin(2 * t)!r},{1.0 + 0.05 * t * t!r}")
    (folder / "wand.csv").write_text("\n".join(rows) + "\n")
    rows = ["s,x,y"]
    for i in range(21):
        s = i / 20
        x0, y0 = 0.1 * math.sin(-1.0), 1.0 + 0.05 * 0.25  # the tow at t0 = -0.5
        rows.append(f"{s!r},{x0 - 0.2 * (1 - s)!r},{y0 - (1 - s) * 0.96**0.5!r}")
    (folder / "shape.csv").write_text("\n".join(rows) + "\n")
    rows = ["t,fx,fy"]  # a force pulling the top node up and sideways (issue 30)
    for i in range(11):
        t = i / 10
        rows.append(f"{t!r},{0.3 * math.sin(3 * t)!r},{1.2!r}")
    (folder / "pull.csv").write_text("\n".join(rows) + "\n")


def _tracked(folder: Path, tree: Path) -> None:
    """A tracked CSV t,x,y: the kink-0.3 pseudosolution's points at 7 frames, 9 a frame."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "import numpy as np\n"
        "from stringsplice.pseudosolution import Pseudosolution\n"
        "ps = Pseudosolution.from_kink(0.3)\n"
        "T = ps.half_window\n"
        "out = ['t,x,y']\n"
        "for t in np.linspace(-0.6 * T, -0.1 * T, 7).tolist():\n"
        "    s = np.linspace(0, 1, 9)\n"
        "    f = ps.evaluate(s, t, ('x', 'y'))\n"
        "    out += [f'{t!r},{x!r},{y!r}' for x, y in zip(f['x'].tolist(), f['y'].tolist())]\n"
        "open(sys.argv[2], 'w').write('\\n'.join(out) + '\\n')\n")
    subprocess.run([sys.executable, "-c", code, str(tree), str(folder / "tracked.csv")],
                   check=True)


def _h5(path: Path) -> dict[str, Any]:
    import h5py
    import numpy as np

    out: dict[str, Any] = {}

    def value(v: Any) -> Any:
        if isinstance(v, bytes):
            return v.decode()
        a = np.asarray(v)
        if a.dtype.kind in "SOV":
            return [x.decode() if isinstance(x, bytes) else str(x) for x in a.ravel().tolist()]
        return {"dtype": str(a.dtype), "shape": list(a.shape), "values": a.ravel().tolist()}

    def visit(name: str, obj: Any) -> None:
        entry: dict[str, Any] = {"attrs": {k: value(obj.attrs[k]) for k in sorted(obj.attrs)
                                           if k not in VOLATILE}}
        if isinstance(obj, h5py.Dataset):
            entry["data"] = value(obj[()])
        out[name or "/"] = entry

    with h5py.File(path, "r") as f:
        visit("", f)
        f.visititems(visit)
    return out


def capture(tree: Path, out: Path) -> None:
    """Run COMMANDS from ``tree``; write their outputs to ``out`` (JSON)."""
    tree = tree.resolve()
    launcher = ("import sys; sys.path.insert(0, sys.argv.pop(1)); "
                "from stringsplice.cli.main import main; sys.argv[0] = 'stringsplice'; main()")
    env = {**os.environ, "COLUMNS": "100", "PYTHONHASHSEED": "0"}
    env.pop("PYTHONPATH", None)
    results: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        _scene_files(folder)
        _tracked(folder, tree)
        for name, args in COMMANDS:
            if PYELASTICA in args and not Path(PYELASTICA).exists():
                continue
            before = set(folder.iterdir())
            r = subprocess.run([sys.executable, "-c", launcher, str(tree), *args],
                               cwd=folder, env=env, capture_output=True, text=True)
            try:
                stdout: Any = json.loads(r.stdout)
            except ValueError:
                stdout = r.stdout
            files = {p.name: _h5(p) for p in sorted(set(folder.iterdir()) - before)
                     if p.suffix == ".h5"}
            results[name] = {"args": args, "exit": r.returncode, "stdout": stdout,
                             "stderr": r.stderr, "files": files}
            print(f"{name}: exit {r.returncode}", file=sys.stderr)
    out.write_text(json.dumps(results, sort_keys=True))


def _ulps(a: float, b: float) -> float:
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / math.ulp(max(abs(a), abs(b)))


SECONDS = re.compile(r"\d+(\.\d+)?( ?s\b| seconds)")
#: numba's note, on the first run of a tree only.
COMPILING = re.compile(r"^note: compiling the chain's step.*\n", re.M)


def _text(s: str) -> str:
    """Text with the compile note, seconds and the table rows of VOLATILE keys left out."""
    lines = [x for x in COMPILING.sub("", s).splitlines()
             if not (x.split() and x.split()[0] in VOLATILE)]
    return SECONDS.sub("<s>", "\n".join(lines))


def _walk(a: Any, b: Any, where: str, diffs: list[str], worst: list[float]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in VOLATILE:
                continue
            if k not in a or k not in b:
                diffs.append(f"{where}/{k}: only in {'after' if k in b else 'before'}")
                continue
            _walk(a[k], b[k], f"{where}/{k}", diffs, worst)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{where}: {len(a)} items before, {len(b)} after")
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _walk(x, y, f"{where}[{i}]", diffs, worst)
    elif isinstance(a, float) or isinstance(b, float):
        if type(a) is not type(b) and not (isinstance(a, (int, float))
                                           and isinstance(b, (int, float))):
            diffs.append(f"{where}: {a!r} before, {b!r} after")
            return
        u = _ulps(float(a), float(b))
        worst[0] = max(worst[0], u)
        if u > TOLERANCE_ULPS:
            diffs.append(f"{where}: {a!r} before, {b!r} after ({u:.3g} ulps)")
    elif isinstance(a, str) and isinstance(b, str) and where.endswith(("stderr", "stdout")):
        if _text(a) != _text(b):
            import difflib

            lines = difflib.unified_diff(_text(a).splitlines(), _text(b).splitlines(),
                                         "before", "after", lineterm="", n=0)
            diffs.append(f"{where}: text differs\n" + "\n".join(lines))
    elif a != b or type(a) is not type(b):
        diffs.append(f"{where}: {a!r} before, {b!r} after")


def compare(before: Path, after: Path) -> int:
    """Print every difference between two captures; 0 if none beyond TOLERANCE_ULPS."""
    a, b = json.loads(before.read_text()), json.loads(after.read_text())
    diffs: list[str] = []
    worst = [0.0]
    _walk(a, b, "", diffs, worst)
    count = sum(1 for _ in _numbers(a))
    print(f"{len(a)} commands, {count} numbers compared; largest float difference "
          f"{worst[0]:g} ulps (tolerance {TOLERANCE_ULPS}); {len(diffs)} differences")
    for d in diffs:
        print(d)
    return 1 if diffs else 0


def _numbers(x: Any) -> Any:
    if isinstance(x, dict):
        for v in x.values():
            yield from _numbers(v)
    elif isinstance(x, list):
        for v in x:
            yield from _numbers(v)
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield x


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "capture":
        capture(Path(sys.argv[2]), Path(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        sys.exit(compare(Path(sys.argv[2]), Path(sys.argv[3])))
    else:
        sys.exit(__doc__)
