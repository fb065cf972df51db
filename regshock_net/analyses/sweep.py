"""Parameter studies: evaluate an analysis and its metrics at many points, in this process, in
local worker processes or on a Dask cluster, one row per point.

An evaluator (picklable) turns a point {parameter: value [SI]} into a row {parameter..., metric...,
"status": "ok"|"error", "error": message}. A point that fails gives an error row and the study
goes on. Workers keep their evaluator, so a network is reduced once per worker, not per point.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping, Sequence

from ..core.errors import AnalysisError, RegshockError
from ..core.network import Network
from ..sim.model import Model
from .metrics import check_metrics, default_metrics, metric_value
from .results import Result, simulate, steady_state

ANALYSES = ("steady_state", "transient")


@dataclass(frozen=True)
class AnalysisSpec:
    """What to run at each point: a transient (t_end, average_from [s]) or a steady state."""
    type: str = "steady_state"
    t_end: float | None = None
    average_from: float | None = None
    periods: int = 1
    points: int = 2001

    def __post_init__(self):
        if self.type not in ANALYSES:
            raise AnalysisError(f"analysis must be one of {', '.join(ANALYSES)}, got {self.type!r}")
        if self.type == "transient" and (self.t_end is None or not self.t_end > 0):
            raise AnalysisError("a transient sweep needs t_end > 0 (--t-end, or t_end in the netlist's analysis)")

    def run(self, model: Model) -> Result:
        if self.type == "steady_state":
            return steady_state(model, periods=self.periods, points=self.points)
        return simulate(model, self.t_end, average_from=self.average_from, points=self.points)


@dataclass(frozen=True)
class AnalysisRequest:
    """What a user asked for (``--analysis``, ``--t-end``, ``--average-from``, or ``sweep()``'s
    arguments), any of it absent; ``resolve`` completes it from the netlist. The one place
    that decides which analysis a netlist runs, for ``simulate`` and ``sweep`` alike."""
    type: str | None = None
    t_end: float | None = None              # s
    average_from: float | None = None       # s

    def resolve(self, declared, periodic: bool, points: int | None = None) -> AnalysisSpec:
        """The analysis to run. `declared`: the netlist's first analysis (with type, t_end,
        average_from, periods, points) or None; `periodic`: whether the inputs are periodic.
        Without a type, a given t_end means a transient, else the netlist's analysis, else a
        steady state for periodic inputs. A transient takes t_end from the request, else from
        a declared transient, and its averaging window with it (a new t_end drops the declared
        window). AnalysisError where no t_end is known or the window is not before t_end."""
        if self.type is not None and self.type not in ANALYSES:
            raise AnalysisError(f"analysis must be one of {', '.join(ANALYSES)}, got {self.type!r}")
        kind = self.type or ("transient" if self.t_end is not None else None) or \
            (declared.type if declared is not None else ("steady_state" if periodic else "transient"))
        points = points or (declared.points if declared is not None and declared.points else 2001)
        if kind == "steady_state":
            if self.t_end is not None:
                raise AnalysisError("t_end (--t-end) applies to a transient, not to a steady state (it runs "
                                    "whole periods)")
            if self.average_from is not None:
                raise AnalysisError("average_from (--average-from) applies to a transient: give t_end "
                                    "(--t-end) too")
            periods = declared.periods if declared is not None and declared.type == kind else None
            return AnalysisSpec(kind, periods=periods or 1, points=points)
        same = declared is not None and declared.type == "transient"
        t_end, average_from = self.t_end, self.average_from
        if t_end is None and same:
            t_end = declared.t_end
            average_from = declared.average_from if average_from is None else average_from
        if t_end is None:
            raise AnalysisError("a transient needs its end time: give --t-end (t_end=), or add "
                                "'analyses: [{type: transient, t_end: ...}]' to the netlist"
                                + ("" if periodic or declared is not None else "; the inputs are not periodic"))
        if average_from is not None and not average_from < t_end:
            raise AnalysisError(f"average_from {average_from:g} s must be before t_end {t_end:g} s")
        return AnalysisSpec(kind, t_end, average_from, points=points)


@dataclass
class NetworkEvaluator:
    """Evaluates points on one network: a point's values override its parameters (element
    values; a network built in Python carries its waveforms as numbers)."""
    network: Network
    analysis: AnalysisSpec
    metrics: Sequence[str] = ()
    _checked: bool = field(default=False, repr=False)

    def __post_init__(self):
        self.metrics = list(self.metrics) or default_metrics(Model(self.network))

    def parameter_names(self) -> set[str]:
        return {str(s) for s in self.network.parameters}

    def check(self, names: Iterable[str]) -> None:
        """AnalysisError before anything runs: unknown swept parameter or metric."""
        known = self.parameter_names()
        for n in names:
            if n not in known:
                raise AnalysisError(f"no parameter '{n}' to sweep; parameters: {', '.join(sorted(known)) or 'none'}")
        check_metrics(Model(self.network), self.metrics)

    def prepare(self, point: Mapping[str, float]) -> tuple[Model, AnalysisSpec]:
        """The model and analysis of one point."""
        return Model(self.network, dict(point)), self.analysis

    def evaluate(self, point: Mapping[str, float]) -> dict:
        return evaluate_point(self, point)


def evaluate_point(evaluator, point: Mapping[str, float]) -> dict:
    """The row of one point: its values, `evaluator.metrics`, status and the error's first line.
    `evaluator.prepare(point)` gives the model and analysis."""
    row: dict = dict(point)
    failed = lambda message: row.update({m: math.nan for m in evaluator.metrics if m not in row},  # noqa: E731
                                        status="error", error=message.splitlines()[0] if message else "error")
    try:
        model, analysis = evaluator.prepare(point)
        result = analysis.run(model)
        for m in evaluator.metrics:
            row[m] = metric_value(result, m)
        row.update(status="ok", error="")
    except RegshockError as exc:
        failed(str(exc))
    except Exception as exc:  # noqa: BLE001  (an engine bug must not stop the study)
        failed(f"internal error: {type(exc).__name__}: {exc}")
    return row


# --- executors --------------------------------------------------------------------------------

_WORKER: dict = {}


def _init_worker(evaluator) -> None:
    _WORKER["evaluator"] = evaluator


def _evaluate_in_worker(points: Sequence[Mapping[str, float]]) -> list[dict]:
    return [_WORKER["evaluator"].evaluate(p) for p in points]


def _evaluate_on_dask(evaluator, points: Sequence[Mapping[str, float]]) -> list[dict]:
    return [evaluator.evaluate(p) for p in points]


CHUNK = 16      # points per task at most: a task costs ~0.3 ms of inter-process traffic, a point ~10 ms


def _chunks(points: Sequence[Mapping[str, float]], workers: int) -> list[list]:
    """The points in tasks of up to CHUNK, at least eight tasks per worker while there are
    enough points (each row is computed alone, so the rows do not depend on the grouping)."""
    size = max(1, min(CHUNK, len(points) // (8 * workers)))
    return [list(points[i:i + size]) for i in range(0, len(points), size)]


def default_workers() -> int:
    """All the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:         # not on Linux
        return max(1, os.cpu_count() or 1)


def run_points(evaluator, points: Sequence[Mapping[str, float]], *, executor: str = "local",
               workers: int | None = None, scheduler: str | None = None) -> Iterator[dict]:
    """Rows of the points, as they finish. executor: "serial" (this process), "local" (worker
    processes), "dask" (a LocalCluster of `workers` processes, or the cluster at `scheduler`)."""
    workers = workers or default_workers()
    if executor == "serial" or (executor == "local" and (workers == 1 or len(points) <= 1)):
        for p in points:
            yield evaluator.evaluate(p)
    elif executor == "local":
        yield from _run_processes(evaluator, points, workers)
    elif executor == "dask":
        yield from _run_dask(evaluator, points, workers, scheduler)
    else:
        raise AnalysisError(f"executor must be serial, local or dask, got {executor!r}")


def _run_processes(evaluator, points, workers: int) -> Iterator[dict]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    # fork: the workers inherit the loaded network and its reduced modes (nothing to pickle)
    ctx = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(max_workers=min(workers, len(points)), mp_context=ctx,
                             initializer=_init_worker, initargs=(evaluator,)) as pool:
        futures = [pool.submit(_evaluate_in_worker, chunk) for chunk in _chunks(points, workers)]
        try:
            for f in as_completed(futures):
                yield from f.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


def _run_dask(evaluator, points, workers: int, scheduler: str | None) -> Iterator[dict]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise AnalysisError("--dask/--scheduler need dask.distributed: pip install 'regshock_net[dask]'") from None
    cluster = None
    try:
        if scheduler:
            client = Client(scheduler, timeout="10s")
        else:
            import logging
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
    except OSError as exc:
        raise AnalysisError(f"cannot reach the Dask scheduler {scheduler or '(local)'}: {exc}") from None
    try:
        shared = client.scatter(evaluator, broadcast=True)
        chunks = _chunks(points, workers)
        futures = client.map(_evaluate_on_dask, [shared] * len(chunks), chunks, pure=False)
        try:
            for f in as_completed(futures):
                yield from f.result()
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
