"""The true error against the kink: one chain simulation per kink, on any executor.

For every kink of a grid, ``simulate_model`` runs the chain over the default window
(-f T, f T) of that kink (module ``simulate``) and keeps a few numbers (:class:`KinkResult`):

* the true-error measures of ``stringsplice.measures``, defined there once:
  ``deviation_at_zero`` (the middle frame: the window is symmetric and ``frames`` odd),
  ``max_deviation`` (reached at ``max_deviation_time``, in units of T: after t = 0 in every
  run seen, when the end has whipped round and the chain's motion magnifies rounding;
  docs/kinks.md), ``final_deviation`` and ``free_end_acceleration_error`` (the median after
  the start's wave has crossed the bulk, before t = 0: the measured counterpart of E);
  the influence extents (``measures.EXTENTS``); with ``KinkTask.refine`` levels (N, 2N,
  ...), each of these at the finest with ``<name>_uncertainty``, the bar of that value
  (NaN when not converged), ``<name>_converged`` (1 or 0), and with three levels
  ``_order``, ``_richardson`` (module ``gci``);
* ``min_tension`` and ``relative_energy_residual`` as checks on the run.

:func:`sweep_kinks` takes any ``concurrent.futures.Executor`` (a ProcessPoolExecutor, or
dask's ``Client.get_executor()``: emcee's ``pool=`` convention) and yields results as they
complete, at most ``in_flight`` tasks submitted ahead, so that memory is one task's frames
per worker and a few numbers per kink, never all kinks' frames. A task that fails comes back
as a :class:`KinkFailure` naming its kink; the others go on. Pure: no files, no dask import.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Generator, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .accuracy import Accuracy, refine_until
from .errors import ParameterError, plain
from .measure_table import EXTENTS, JUDGED, MEASURES, REFINED, TABLE
from .measures import of_simulation, refined
from .params import StringParams
from .pseudosolution import Pseudosolution
from .simulate import SimulateOptions, simulate_model

#: The columns each kink adds to a sweep, in order.
SIMULATED_COLUMNS = (*MEASURES, "min_tension", "relative_energy_residual", *EXTENTS)


#: The columns --accuracy adds: the finest N, 1 if the tolerance was met, and the wall time
#: and steps of all levels' integrations.
ACCURACY_COLUMNS = ("accuracy_n", "accuracy_met", "accuracy_wall_time", "accuracy_nsteps")


def refined_columns(refine: int, accuracy: bool = False) -> tuple[str, ...]:
    """The columns a sweep with ``refine`` levels (or --accuracy, three or more) adds after
    SIMULATED_COLUMNS (a ``_converged`` column is 1.0 or 0.0: the sweep's table holds
    numbers)."""
    if refine < 2 and not accuracy:
        return ()
    suffixes = ("_uncertainty", "_converged") + (("_order", "_richardson")
                                                  if refine > 2 or accuracy else ())
    return (tuple(f"{m}{x}" for m in REFINED for x in suffixes)
            + (ACCURACY_COLUMNS if accuracy else ()))


def check_sweep_options(options: SimulateOptions) -> SimulateOptions:
    """``options`` if its frames (or ``times``) are an odd number, >= 3, so that the
    middle one is t = 0 in the symmetric default window, else ParameterError."""
    count = options.frames if options.times is None else len(options.times)
    if count < 3 or count % 2 == 0:
        raise ParameterError(f"a simulated sweep needs an odd number of frames (>= 3), "
                             f"so that t = 0 is one; got {count!r}")
    return options


@dataclass(frozen=True)
class KinkTask:
    """One kink of the grid: ``index`` in the grid, the kink, the string and the scene.
    Only the kink is needed: ``KinkTask(kink=0.3)`` is index 0, the paper's string, scene
    sym and simulate's defaults (``KinkTask(i, k, params, scene, options)`` as before)."""

    index: int = 0
    kink: float = math.nan  # a placeholder, refused: the kink has no default
    params: StringParams = field(default_factory=StringParams)
    scene: str = "sym"
    options: SimulateOptions = field(default_factory=SimulateOptions)
    #: chains at options.n, 2 options.n, ... (``refine`` of them; 1: options.n only)
    refine: int = 1
    #: or as many as this asks for (``accuracy.refine_until``), refine then ignored
    accuracy: Accuracy | None = None

    def columns(self) -> tuple[str, ...]:
        """The columns this task adds after SIMULATED_COLUMNS (``refined_columns``)."""
        return refined_columns(self.refine, self.accuracy is not None)

    def __post_init__(self) -> None:
        if not isinstance(self.index, (int, np.integer)) or isinstance(self.index, bool):
            raise ParameterError(f"KinkTask: index {self.index!r} is not an integer (give "
                                 "the kink by name: KinkTask(kink=0.3))")
        if math.isnan(self.kink):
            raise ParameterError("KinkTask: give the kink (KinkTask(kink=0.3))")
        check_sweep_options(self.options)


class KinkTasks(Sequence[KinkTask]):
    """The tasks of a grid of kinks, made when asked for (``tasks[i]`` is KinkTask(i,
    kinks[i], ...)): a sweep never holds them all (a list of 10^8 took 5 GiB before the
    first kink ran)."""

    def __init__(self, kinks: ArrayLike, params: StringParams, scene: str,
                 options: SimulateOptions, refine: int = 1,
                 accuracy: Accuracy | None = None) -> None:
        self.kinks = np.asarray(kinks, dtype=np.float64).reshape(-1)
        self.params, self.scene, self.options, self.refine = params, scene, options, refine
        self.accuracy = accuracy
        check_sweep_options(options)

    def __len__(self) -> int:
        return int(self.kinks.size)

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        j = int(i) + (len(self) if int(i) < 0 else 0)
        if not 0 <= j < len(self):
            raise IndexError(i)
        return KinkTask(j, float(self.kinks[j]), self.params, self.scene, self.options,
                        refine=self.refine, accuracy=self.accuracy)


def preflight(task: KinkTask) -> None:
    """ParameterError now if ``task``'s finest chain would be refused for its work
    (``integrators.check_run_work``): a sweep checks its costliest kink before any runs,
    rather than fail every kink the same way."""
    from .chain import Chain
    from .integrators import check_run_work
    from .model import evenly_spaced
    from .simulate import PseudosolutionTow, default_window, start_data

    model = Pseudosolution.from_kink(task.kink, task.params, task.scene)
    o = task.options
    p = model.params
    levels = 3 if task.accuracy is not None else max(1, task.refine)  # at least
    chain = Chain(o.n * 2 ** (levels - 1), p.mu, p.length, o.end_mass, o.grading)
    t0, t1 = default_window(model)
    f0 = start_data(model, chain.s, t0)
    tow = PseudosolutionTow(model)
    st = chain.start(f0["x"], f0["y"], f0["vx"], f0["vy"], o.start, tow(t0)[1])
    frames = evenly_spaced(t0, t1, o.frames) if o.times is None else np.asarray(o.times)
    check_run_work(chain, tow, st.theta, st.omega, t0, frames, o.integrator)


@dataclass(frozen=True)
class KinkResult:
    """What a kink's simulation measured (module docstring): every declared measure
    (``measure_table``) by name in ``measured`` (also as attributes:
    ``result.max_deviation``); ``nsteps`` its cost. ``max_deviation_time`` and ``nsteps``
    are diagnostics, not sweep columns."""

    index: int
    kink: float
    E: float
    measured: tuple[tuple[str, float], ...]
    min_tension: float
    relative_energy_residual: float
    nsteps: int
    max_deviation_time: float
    #: with refinement: (name, value) of refined_columns(refine)
    uncertainty: tuple[tuple[str, float], ...] = ()

    def __getattr__(self, name: str) -> float:
        for key, value in self.__dict__.get("measured", ()):
            if key == name:
                return value
        raise AttributeError(f"{type(self).__name__!r} has no attribute {name!r}")

    def row(self) -> dict[str, float]:
        """The simulated columns (SIMULATED_COLUMNS, then any refined ones) by name."""
        values = {**dict(self.measured), "min_tension": self.min_tension,
                  "relative_energy_residual": self.relative_energy_residual}
        return {**{n: values[n] for n in SIMULATED_COLUMNS}, **dict(self.uncertainty)}


@dataclass(frozen=True)
class KinkFailure:
    """A kink whose simulation raised: its index, kink and the one-line error."""

    index: int
    kink: float
    error: str


#: Simulated columns that are never negative (the measures declared so: maxima, medians of
#: magnitudes, arc lengths; the energy residual a magnitude).
NON_NEGATIVE = (*(m.name for m in TABLE if m.non_negative), "relative_energy_residual")


def checked_row(row: Any, tasks: Sequence[KinkTask]) -> dict[str, Any] | None:
    """``row`` (a finished kink read back from a sidecar: JSON values, NaN for null) if it
    is one this sweep could have computed, else None (the kink is simulated again): exactly
    the keys index, kink, E and SIMULATED_COLUMNS; ``index`` an int in range; ``kink`` and
    ``E`` that task's kink and its E (eq. properr), exactly; every column a finite float,
    >= 0 in NON_NEGATIVE, max_deviation >= deviation_at_zero and final_deviation. A row
    with NaN is refused too, although a run can give one (the acceleration error with no
    frame between the start-up transient and t = 0): that kink is only simulated again, and
    gives its NaN again. A row of plausible numbers cannot be told from a computed one:
    this keeps out damage, rows of another sweep and values no run gives (NaN, a negative
    least error).
    With ``KinkTask.refine``, also its refined columns (``refined_columns``): each
    ``_converged`` 1.0 or 0.0, and the uncertainty finite and >= 0 where it is 1, NaN
    where it is 0 (an order or Richardson estimate may be NaN)."""
    if not isinstance(row, dict):
        return None
    i = row.get("index")
    if type(i) is not int or not 0 <= i < len(tasks) or tasks[i].index != i:
        return None
    extra = tasks[i].columns()
    if set(row) != {"index", "kink", "E", *SIMULATED_COLUMNS, *extra}:
        return None
    values = [row["kink"], row["E"], *(row[n] for n in (*SIMULATED_COLUMNS, *extra))]
    if not all(type(v) is float for v in values):
        return None
    for n in (x for x in extra if x.endswith("_converged")):
        u = row[n.removesuffix("_converged") + "_uncertainty"]
        if row[n] not in (0.0, 1.0) or not (
                (row[n] == 1.0 and math.isfinite(u) and u >= 0) or (row[n] == 0.0
                                                                   and math.isnan(u))):
            return None
    t = tasks[i]
    if row["kink"] != t.kink or row["E"] != Pseudosolution.from_kink(t.kink, t.params,
                                                                      t.scene).splice.E:
        return None
    for n in SIMULATED_COLUMNS:
        v = row[n]
        if not math.isfinite(v) or (n in NON_NEGATIVE and v < 0):
            return None
    if not row["max_deviation"] >= max(row["deviation_at_zero"], row["final_deviation"]):
        return None  # the max over the frames, which hold t = 0 and the last one
    return dict(row)


def _levels(task: KinkTask, model: Pseudosolution) -> tuple[list[Mapping[str, float]], Any,
                                                             dict[str, float]]:
    """The measures of every level (N, 2N, ... ``task.refine`` of them, or as
    ``task.accuracy`` decides), the finest Simulation, and --accuracy's columns."""
    kwargs = task.options.kwargs()
    sims: list[Any] = []

    def run(n: int) -> tuple[dict[str, float], float]:
        start = time.perf_counter()
        sim = simulate_model(model, **{**kwargs, "n": n})
        t, T = sim.t, model.half_window
        if abs(t[t.size // 2]) > 1e-9 * T:  # the window was not symmetric: no t = 0
            raise ParameterError(f"no frame at t = 0 (the middle frame is t = "
                                 f"{plain(t[t.size // 2])})")
        sims.append(sim)
        return of_simulation(model, sim).values(), time.perf_counter() - start

    if task.accuracy is None:
        levels: list[Mapping[str, float]] = [run(task.options.n * 2**k)[0]
                                              for k in range(max(1, task.refine))]
        return levels, sims[-1], {}
    out = refine_until(run, task.options.n, task.accuracy, JUDGED)
    return list(out.values), sims[-1], {
        "accuracy_n": float(sims[-1].n), "accuracy_met": float(out.met),
        "accuracy_wall_time": float(sum(x.run.wall_time for x in sims)),
        "accuracy_nsteps": float(sum(x.run.nsteps for x in sims))}


def measure(task: KinkTask) -> KinkResult:
    """Simulate one kink (at every refinement level) and reduce the runs to a
    :class:`KinkResult` (module docstring): the finest run's, with the uncertainties."""
    model = Pseudosolution.from_kink(task.kink, task.params, task.scene)
    levels, sim, acc = _levels(task, model)
    dev = sim.deviation
    worst = float(np.max(dev))
    extra = {**(refined(levels) if len(levels) > 1 else {}), **acc}
    return KinkResult(
        index=task.index, kink=sim.kink, E=sim.E,
        measured=tuple((n, float(levels[-1][n])) for n in REFINED),
        min_tension=float(sim.min_tension),
        relative_energy_residual=float(sim.relative_energy_residual),
        nsteps=int(sim.run.nsteps),
        max_deviation_time=(float(sim.t[np.argmax(dev)] / model.half_window)
                            if math.isfinite(worst) else math.nan),
        uncertainty=tuple((n, float(extra[n])) for n in task.columns()),
    )


def run_task(task: KinkTask) -> KinkResult | KinkFailure:
    """:func:`measure`, with any exception returned as a KinkFailure (a worker's task must
    not take the sweep down; the parent reports it with its kink)."""
    try:
        return measure(task)
    except Exception as e:  # noqa: BLE001 - reported to the user, with the kink
        return _failure(task, e)


def _failure(task: KinkTask, e: BaseException) -> KinkFailure:
    why = str(e).splitlines()[0] if str(e) else ""
    return KinkFailure(task.index, task.kink, f"{type(e).__name__}: {why}")


def sweep_kinks(tasks: Iterable[KinkTask], executor: Executor | None = None, *,
                in_flight: int | None = None) -> Generator[KinkResult | KinkFailure, None, None]:
    """Run every task, yielding results in the order they complete.

    ``executor=None`` runs them one after another in this process. Otherwise at most
    ``in_flight`` tasks (default: twice the CPU count) are submitted ahead. A task whose
    worker died (a broken process pool, a lost dask worker) comes back as a KinkFailure
    too. Closing the generator early (an interrupt) cancels the tasks not yet started.
    """
    if executor is None:
        for task in tasks:
            yield run_task(task)
        return
    limit = max(1, in_flight or 2 * (os.cpu_count() or 1))
    pending: dict[Future[KinkResult | KinkFailure], KinkTask] = {}
    queue = iter(tasks)
    try:
        while True:
            for task in queue:
                try:
                    pending[executor.submit(run_task, task)] = task
                except Exception as e:  # noqa: BLE001 - e.g. a pool a dead worker broke
                    yield _failure(task, e)
                if len(pending) >= limit:
                    break
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: pending[f].index):
                task = pending.pop(fut)
                try:
                    yield fut.result()
                except Exception as e:  # noqa: BLE001 - the worker died, or dask failed
                    yield _failure(task, e)
    finally:
        for fut in pending:
            fut.cancel()
