"""`sweep --simulate`: identical numbers on 1 and 2 workers and on a local Dask cluster, a
failing kink reported without losing the others, bounded submission, and resuming."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from cli_support import executable, files_in, invoke, strict_json

import stringsplice as ss
from stringsplice.kinksweep import (
    SIMULATED_COLUMNS,
    KinkFailure,
    KinkResult,
    KinkTask,
    SimulateOptions,
    measure,
    sweep_kinks,
)

GRID = ("--from", "0", "--to", "1.2", "--num", "4")
SIM = ("--simulate", "--n", "10", "--frames", "21")


def rows(*extra: Any) -> list[dict[str, Any]]:
    return strict_json(invoke("sweep", *GRID, *SIM, "--json", *extra).stdout)["rows"]


@pytest.fixture(scope="module")
def serial() -> list[dict[str, Any]]:
    return rows("--workers", "1")


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_one_and_two_workers_agree_bit_for_bit(serial: list[dict[str, Any]]) -> None:
    assert rows("--workers", "2") == serial
    # the sweep's grid: each kink the float64 nearest the exact decimal 0.4 k
    assert [r["kink"] for r in serial] == [0.0, 0.4, 0.8, 1.2]
    assert all(set(SIMULATED_COLUMNS) <= set(r) for r in serial)


@pytest.mark.slow  # a cluster, 2 s; the scheduler option's refusals stay
@pytest.mark.parametrize("processes", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_a_local_dask_cluster_agrees(serial: list[dict[str, Any]], processes: bool) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1,
                                  processes=processes, protocol="tcp://",
                                  dashboard_address=None) as cluster:
        got = rows("--scheduler", cluster.scheduler_address)
    assert got == serial


def test_the_numbers_are_the_simulation_s(serial: list[dict[str, Any]]) -> None:
    # the row of kink 0.4, against a direct simulate_model run with the same options
    from stringsplice.simulate import simulate_model

    k = serial[1]["kink"]
    sim = simulate_model(ss.Pseudosolution.from_kink(k), n=10, frames=21)
    assert sim.t[10] == 0.0 or abs(sim.t[10]) < 1e-15
    assert serial[1]["deviation_at_zero"] == float(sim.deviation[10])
    assert serial[1]["max_deviation"] == float(np.max(sim.deviation))
    assert serial[1]["E"] == sim.E


def test_the_acceleration_median_never_takes_the_middle_frame() -> None:
    # raw linspace puts the middle frame of 1.05 - 1e-9 rad's window at -5.6e-17, not 0,
    # where the pseudosolution's acceleration is all but infinite (error 1); selecting by
    # t < 0 took that frame for this kink and not for 1.05, and the median jumped by 0.1
    # at N = 800. simulate's own frames now put it at 0; here the instants are given raw.
    # The measure is the second difference over the frames (stringsplice.measures): the
    # stencil of the middle frame straddles t = 0, and is left out either way.
    from stringsplice.compare import second_difference
    from stringsplice.measures import transient_end
    from stringsplice.simulate import default_window, simulate_model

    k = 1.05 - 1e-9
    model = ss.Pseudosolution.from_kink(k)
    raw = np.linspace(*default_window(model), 101)
    assert -1e-15 < raw[50] < 0
    sim = simulate_model(model, n=20, times=raw)
    t = sim.t
    assert t[50] == raw[50] and sim.free_end_acceleration_error[50] > 0.99  # the old pick
    a = second_difference(t, sim.free_end)
    ap = second_difference(t, sim.pseudo_free_end)
    err = np.hypot(*(a - ap).T) / np.hypot(*ap.T)  # rows: the frames 1 .. 99
    first = int(np.argmax(t >= transient_end(model, sim.t0)))
    assert 0 < first < 40 and np.all(np.isfinite(err[first - 1:49]))
    opts = SimulateOptions(n=20, frames=101, times=tuple(raw))
    got = measure(KinkTask(0, k, ss.StringParams(), "sym", opts))
    assert got.free_end_acceleration_error == float(np.median(err[first - 1:49]))
    j = int(np.argmax(sim.deviation))
    assert got.max_deviation == sim.deviation[j]
    assert got.max_deviation_time == t[j] / model.half_window


def test_errors_from_a_worker_arrive_whole() -> None:
    # a process pool pickles a worker's exception; rebuilt from its message (args), a
    # KinkOutOfRange named its own message as the kink and SimulationFailed could not be
    # rebuilt at all (missing t)
    import pickle

    from stringsplice.chain import SimulationFailed

    e = ss.KinkOutOfRange(-1e-9)
    e.where = "kink 3 of 25"  # type: ignore[attr-defined]  # set later: comes along too
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is ss.KinkOutOfRange and back.kink == -1e-9
    assert str(back) == str(e) and back.reason == "negative"
    assert back.where == "kink 3 of 25"  # type: ignore[attr-defined]
    f = pickle.loads(pickle.dumps(SimulationFailed("the chain's state became non-finite", 0.25)))
    assert type(f) is SimulationFailed and f.t == 0.25
    assert str(f) == "the chain's state became non-finite"


def test_a_failing_kink_is_reported_and_the_others_kept() -> None:
    p = ss.StringParams()
    good = SimulateOptions(n=8, frames=5)
    tasks = [KinkTask(0, 0.0, p, "sym", good), KinkTask(1, 0.2, p, "sym", good),
             KinkTask(2, 0.4, p, "sym", good)]
    # a chain whose waves are too fast for its window at kink 0.2 only: a huge mu_tilde
    # there (the options themselves are checked when made, so a bad one never reaches it)
    tasks[1] = KinkTask(1, 0.2, ss.StringParams(mu_tilde=1e-300), "sym", good)
    with ThreadPoolExecutor(2) as ex:
        out = sorted(sweep_kinks(tasks, ex), key=lambda r: r.index)
    assert [type(r) for r in out] == [KinkResult, KinkFailure, KinkResult]
    assert isinstance(out[1], KinkFailure) and out[1].kink == 0.2
    assert out[1].error.startswith("SimulationFailed: ")
    assert out[0] == measure(tasks[0])  # a thread pool changes nothing either


class CountingExecutor(Executor):
    """Runs each task at once, counting how many futures were ever outstanding."""

    def __init__(self) -> None:
        self.outstanding = self.most = 0

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        fut: Future[Any] = Future()
        self.outstanding += 1
        self.most = max(self.most, self.outstanding)
        fut.add_done_callback(lambda _: setattr(self, "outstanding", self.outstanding - 1))
        fut.set_result(fn(*args, **kwargs))
        return fut


def test_submission_is_bounded() -> None:
    p = ss.StringParams()
    opts = SimulateOptions(n=4, frames=3)
    tasks = (KinkTask(i, 0.1 * i, p, "sym", opts) for i in range(7))
    ex = CountingExecutor()
    got = list(sweep_kinks(tasks, ex, in_flight=2))
    assert len(got) == 7 and ex.most <= 2


def test_options_need_simulate_and_odd_frames() -> None:
    r = invoke("sweep", "--n", "10", ok=False)
    assert r.exit_code == 2 and "--simulate only" in r.stderr
    r = invoke("sweep", *GRID, *SIM[:-2], "--frames", "20", ok=False)
    assert r.exit_code == 2 and "odd" in r.stderr


RESUME = ("sweep", "--from", "0", "--to", "1.2", "--num", "6", "--simulate", "--n", "24",
          "--frames", "11", "--workers", "2")


def _contents(path: Path) -> dict[str, Any]:
    """Every dataset and attribute, but the creation time (and the history holding it)."""
    out: dict[str, Any] = {}
    with h5py.File(path) as f:
        out.update({f"@{k}": v for k, v in f.attrs.items() if k not in ("created", "history")})
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset)
                     else None)
    return out


def _same(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    d = tmp_path_factory.mktemp("whole")
    r = subprocess.run([executable(), *RESUME, "-o", "out.h5"], cwd=d, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert files_in(d) == ["out.h5"]  # the sidecar is gone
    return _contents(d / "out.h5")


@pytest.mark.slow  # three processes sweep; test_faults_sidecar resumes in-process
@pytest.mark.parametrize("sig", [signal.SIGINT, pytest.param(signal.SIGKILL,
                                                               marks=pytest.mark.slow)])
def test_an_interrupted_sweep_resumes_to_the_same_file(
        tmp_path: Path, uninterrupted: dict[str, Any], sig: int) -> None:
    side = tmp_path / ".out.h5.partial"
    proc = subprocess.Popen([executable(), *RESUME, "-o", "out.h5"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (side.exists() and side.read_text().count("\n") >= 3):  # header + 2 rows
        assert proc.poll() is None and time.monotonic() < deadline, "finished too soon"
        time.sleep(0.01)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0 and "Traceback" not in err, err
    assert not (tmp_path / "out.h5").exists()
    done = [json.loads(line) for line in side.read_text().splitlines()[1:]]
    assert 2 <= len(done) < 6
    r = subprocess.run([executable(), *RESUME, "-o", "out.h5"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f"resuming, {len(done)} of 6 kinks already done" in r.stderr
    assert files_in(tmp_path) == ["out.h5"]
    _same(_contents(tmp_path / "out.h5"), uninterrupted)


def test_a_torn_last_line_is_dropped_and_another_sweep_refused(tmp_path: Path) -> None:
    from stringsplice.io.partial import PartialMismatch, PartialSweep

    header = {"grid": [0, 1, 3]}
    with PartialSweep(tmp_path / "o.h5", header) as p:
        p.add({"index": 0, "value": 0.1})
        p.add({"index": 1, "value": float("nan")})
    side = tmp_path / ".o.h5.partial"
    side.write_text(side.read_text() + '{"index": 2, "val')  # a kill mid-write
    with PartialSweep(tmp_path / "o.h5", header) as p:
        assert sorted(p.rows) == [0, 1] and p.rows[0]["value"] == 0.1
        assert np.isnan(p.rows[1]["value"])
    assert side.read_text().count("\n") == 3 and side.read_text().endswith("\n")
    with pytest.raises(PartialMismatch, match="different sweep"):
        with PartialSweep(tmp_path / "o.h5", {"grid": [0, 1, 4]}):
            pass
    from stringsplice.io.partial import PartialBusy

    with PartialSweep(tmp_path / "o.h5", header):  # a second sweep of the same output
        with pytest.raises(PartialBusy, match="another sweep"):
            with PartialSweep(tmp_path / "o.h5", header):
                pass
    r = invoke("sweep", *GRID, *SIM, "-o", tmp_path / "o.h5", ok=False)
    assert r.exit_code == 2 and "different sweep" in r.stderr


def test_simulate_options_are_typed_and_recorded_as_they_ran() -> None:
    args = ("sweep", "--from", "0.2", "--to", "0.2", "--num", "1", *SIM, "--workers", "1",
            "--start", "links", "--json")
    out = strict_json(invoke(*args).stdout)
    assert out["simulate"] == {"n": 10, "frames": 21, "end_mass": "half",
                               "integrator": "rattle", "courant": 0.5, "max_turn": 0.1,
                               "grading": 0.0, "start": "links"}  # the given start, the rest
    got = out["rows"][0]
    want = measure(KinkTask(0, 0.2, ss.StringParams(), "sym", SimulateOptions(
        n=10, frames=21, start="links")))
    assert got["deviation_at_zero"] == want.deviation_at_zero
    out = strict_json(invoke(*args[:-1], "--integrator", "dop853", "--sim-rtol", "1e-5",
                             "--sim-atol", "1e-6", "--json").stdout)
    assert (out["simulate"]["integrator"], out["simulate"]["rtol"],
            out["simulate"]["atol"]) == ("dop853", 1e-5, 1e-6)
    assert "courant" not in out["simulate"]


@pytest.mark.slow  # 1.1 s; the figures in memory: test_plot_memory
def test_the_file_holds_the_rows_and_plots_them(tmp_path: Path,
                                                serial: list[dict[str, Any]]) -> None:
    from stringsplice.io import read
    from stringsplice.plot import RENDERERS

    out = tmp_path / "true.h5"
    r = invoke("sweep", *GRID, *SIM, "--workers", "1", "-o", out)
    assert r.stdout.count("\n") == 1 and "deviation_at_zero is least" in r.stdout
    c = read(out)
    g = c.groups["sweep"]
    for name in ("kink", "E", *SIMULATED_COLUMNS):
        np.testing.assert_array_equal(g[name], [row[name] for row in serial], err_msg=name)
    assert c.attrs["simulate_n"] == 10 and c.attrs["scene"] == "sym"
    # the defaults simulate chose are named too
    assert (c.attrs["simulate_integrator"], c.attrs["simulate_grading"],
            c.attrs["simulate_start"]) == ("rattle", 0.0, "mass")
    figs = RENDERERS["sweep"](c)
    assert set(figs) == {"sweep", "true-error"}
    lines = {ln.get_gid(): ln for ax in figs["true-error"].axes for ln in ax.lines}
    np.testing.assert_array_equal(lines["E"].get_ydata(), g["E"])
    assert files_in(tmp_path) == ["true.h5"]


class DyingExecutor(CountingExecutor):
    """As CountingExecutor, but the task of kink 0.2 dies with its worker."""

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        if args[0].kink == 0.2:
            from concurrent.futures.process import BrokenProcessPool

            fut: Future[Any] = Future()
            fut.set_exception(BrokenProcessPool("a worker was killed"))
            return fut
        return super().submit(fn, *args, **kwargs)


def test_a_worker_that_dies_fails_its_kink_only() -> None:
    p = ss.StringParams()
    opts = SimulateOptions(n=4, frames=3)
    tasks = [KinkTask(i, k, p, "sym", opts) for i, k in enumerate((0.0, 0.2, 0.4))]
    out = sorted(sweep_kinks(tasks, DyingExecutor()), key=lambda r: r.index)
    assert [type(r) for r in out] == [KinkResult, KinkFailure, KinkResult]
    assert isinstance(out[1], KinkFailure) and "BrokenProcessPool" in out[1].error


@pytest.mark.slow  # a process; test_cli start-up imports stay
def test_nothing_imports_dask_unless_asked() -> None:
    import sys as _sys

    code = ("import sys\n"
            "from stringsplice.cli.main import cli\n"
            "from click.testing import CliRunner\n"
            "r = CliRunner().invoke(cli, ['sweep', '--simulate', '--num', '1', '--n', '4', "
            "'--frames', '3', '--workers', '1'])\n"
            "assert r.exit_code == 0, r.output\n"
            "assert not {'dask', 'distributed'} & set(sys.modules), 'dask imported'\n")
    r = subprocess.run([_sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr


def test_a_malformed_scheduler_address_is_a_usage_error(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    r = invoke("sweep", *GRID, *SIM, "--scheduler", "nonsense", "-o", tmp_path / "o.h5",
               ok=False)
    assert r.exit_code == 2 and "tcp://HOST:PORT" in r.stderr
    assert r.stderr.count("\n") == 1
    assert files_in(tmp_path) == []  # refused before any sidecar


@pytest.mark.parametrize("address", ["notaproto://x:1", "ws://[::1"])
def test_an_unknown_protocol_or_a_bad_host_is_a_usage_error(tmp_path: Path,
                                                             address: str) -> None:
    # they were exit 1, "it answers, but not as a Dask scheduler (ValueError)"
    pytest.importorskip("distributed")
    r = invoke("sweep", *GRID, *SIM, "--scheduler", address, "-o", tmp_path / "o.h5",
               ok=False)
    assert r.exit_code == 2 and "is not a scheduler address" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and files_in(tmp_path) == []
