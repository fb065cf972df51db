"""Parameter studies: evaluate an analysis and its metrics at many points, in this process, in
local worker processes or on a Dask cluster, one row per point.

A study runs on a model factory, ``model_for(point) -> (Model, AnalysisSpec)``: a picklable
callable (local workers and Dask receive it) that gives the model and analysis of a point
{parameter: value [SI]}. ``NetworkModels`` is the one of a Network built in Python (a point
overrides its parameters); io.sweep_study supplies the one of a netlist file. The arguments
are grouped: the points (``StudyPoints``), the metrics (``StudyMetrics``) and where they run
(``Execution``). ``evaluate_point`` makes every row: the point's values, the metrics, "status"
("ok"|"error") and "error" (a message); a point that fails gives an error row and the study
goes on. Workers keep their factory, so what it caches (reduced modes) lasts the study.

Stopping: an exception in the caller while rows are coming in (KeyboardInterrupt for Ctrl-C,
the command line's SIGTERM) stops the study's workers before it goes on: local workers are
terminated, Dask tasks cancelled and a LocalCluster closed. Local workers also die with their
parent (analyses.sweep_workers, where a worker process is set up and the points are cut into
tasks). A Dask scheduler must answer a
handshake within ``Execution.timeout`` (10 s by default), and a scheduler or worker lost
during the study is a ``ClusterLost`` (one line, the rows so far are the caller's).
"""
from __future__ import annotations

import contextlib
import math
import numbers
import os
import re
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator, Mapping, Sequence

from ..core.errors import AnalysisError, RegshockError
from ..core.network import Network
from ..sim.model import Model
from .metrics import check_metrics, default_metrics
from .road_statistics import interval_metrics, metric_values, strip_interval_metrics
from .results import Result, simulate, steady_state
from .sweep_points import point_key
# ClusterLost and default_workers are read from here too (the command line, tests)
from .sweep_workers import (ClusterLost, chunks, default_workers, prepare_worker, run_processes,  # noqa: F401
                            study_threads)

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


ModelFor = Callable[[Mapping[str, float]], "tuple[Model, AnalysisSpec]"]
"""``model_for(point) -> (Model, AnalysisSpec)``; ``model_for({})`` is the base model (the
default metrics and the metric names are read from it). Optionally ``model_for.check(names)``:
AnalysisError before anything runs when a point may not set one of `names`."""


@dataclass(frozen=True)
class NetworkModels:
    """The model factory of a Network built in Python: a point's values override its parameters
    (element values; its waveforms are numbers), ``Model(network, point)`` (the network's cache)."""
    network: Network
    analysis: AnalysisSpec

    @classmethod
    def of(cls, network: Network, analysis: AnalysisSpec | AnalysisRequest | None = None) -> "NetworkModels":
        if not isinstance(analysis, AnalysisSpec):
            analysis = (analysis or AnalysisRequest()).resolve(None, Model(network).exo.periodic())
        return cls(network, analysis)

    def __call__(self, point: Mapping[str, float]) -> tuple[Model, AnalysisSpec]:
        return Model(self.network, dict(point)), self.analysis

    def check(self, names: Iterable[str]) -> None:
        known = {str(s) for s in self.network.parameters}
        for n in names:
            if n not in known:
                raise AnalysisError(f"no parameter '{n}' to sweep; parameters: {', '.join(sorted(known)) or 'none'}")


def _finite(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class StudyPoints:
    """The points of a study, each {parameter: finite value [SI]}, all over the same names."""
    points: tuple[dict[str, float], ...]

    def __post_init__(self):
        if isinstance(self.points, (str, bytes, Mapping)) or not isinstance(self.points, Iterable):
            raise AnalysisError(f"the points are a list of {{parameter: value}} mappings, got {self.points!r:.80}")
        points = []
        for p in self.points:
            if not isinstance(p, Mapping) or not all(isinstance(k, str) for k in p):
                raise AnalysisError(f"a point is a mapping {{parameter name: value}}, got {p!r:.80}")
            bad = next((k for k, v in p.items() if not _finite(v)), None)
            if bad is not None:
                raise AnalysisError(f"point {dict(p)!r:.80}: the value of '{bad}' must be a finite number, "
                                    f"got {p[bad]!r}")
            if points and set(p) != set(points[0]):
                raise AnalysisError(f"every point sets the same parameters: {sorted(points[0])} then {sorted(p)}")
            points.append({k: float(v) for k, v in p.items()})
        object.__setattr__(self, "points", tuple(points))

    @property
    def names(self) -> list[str]:
        """The swept parameters, in the first point's order (the columns of the rows)."""
        return list(self.points[0]) if self.points else []

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True)
class StudyMetrics:
    """The metrics of each row, by name; none given: every element's mean power (of the base
    model, ``check_study``)."""
    names: tuple[str, ...] = ()

    def __post_init__(self):
        if isinstance(self.names, str) or not isinstance(self.names, Iterable):
            raise AnalysisError(f"the metrics are a list of names such as ['load.mean_power'], got {self.names!r}")
        names = tuple(self.names)
        bad = next((n for n in names if not isinstance(n, str) or not n), None)
        if bad is not None:
            raise AnalysisError(f"a metric is a name such as 'load.mean_power', got {bad!r}")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise AnalysisError(f"metric {twice[0]!r} is asked for twice; give each metric once")
        object.__setattr__(self, "names", names)


EXECUTORS = ("serial", "local", "dask")
SCHEDULER_TIMEOUT = 10.0        # s: a Dask scheduler answers its handshake within this, or is refused
_ADDRESS = re.compile(r"(?:(tcp|tls|ws|wss|ucx)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):([0-9]{1,5})")


def check_scheduler_address(address) -> str:
    """A Dask scheduler's address, [tcp|tls|ws|wss|ucx://]HOST:PORT; AnalysisError otherwise
    (an empty address is not a local run)."""
    if not isinstance(address, str) or not address.strip():
        raise AnalysisError(f"the Dask scheduler's address is tcp://HOST:PORT, got {address!r} (--dask local "
                            f"runs a local cluster)")
    m = _ADDRESS.fullmatch(address.strip())
    if m is None or not 1 <= int(m.group(3)) <= 65535:
        raise AnalysisError(f"the Dask scheduler's address is tcp://HOST:PORT (a port from 1 to 65535), got "
                            f"{address!r:.80}")
    return address.strip()


@dataclass(frozen=True)
class Execution:
    """Where the points run: "serial" (this process), "local" (worker processes) or "dask" (a
    LocalCluster of `workers` processes, or the cluster at `scheduler`, tcp://HOST:PORT); `workers`
    default all cores; `progress(row)` as each row finishes (in this process); `timeout` [s]: how
    long a Dask scheduler may take to answer (its handshake, and reconnecting when lost)."""
    executor: str = "local"
    workers: int | None = None
    scheduler: str | None = None
    progress: Callable[[dict], None] | None = None
    timeout: float = SCHEDULER_TIMEOUT

    def __post_init__(self):
        if self.executor not in EXECUTORS:
            raise AnalysisError(f"executor must be serial, local or dask, got {self.executor!r}")
        if self.workers is not None and (isinstance(self.workers, bool) or not isinstance(self.workers, int)
                                         or self.workers < 1):
            raise AnalysisError(f"workers must be a whole number >= 1, got {self.workers!r}")
        if self.scheduler is not None and (self.executor != "dask" or not isinstance(self.scheduler, str)):
            raise AnalysisError(f"scheduler= is the address of a Dask cluster (with executor='dask'), got "
                                f"{self.scheduler!r} with executor={self.executor!r}")
        if self.scheduler is not None:
            object.__setattr__(self, "scheduler", check_scheduler_address(self.scheduler))
        if not _finite(self.timeout) or not 0 < self.timeout <= 3600:
            raise AnalysisError(f"the scheduler timeout is a number of seconds above 0 and at most 3600, got "
                                f"{self.timeout!r}")
        if self.progress is not None and not callable(self.progress):
            raise AnalysisError(f"progress must be a function of a row, got {self.progress!r}")


def check_study(model_for: ModelFor, points: StudyPoints, metrics: StudyMetrics) -> StudyMetrics:
    """Errors before anything runs: a parameter the factory does not know, an unknown metric.
    The metrics, the defaults filled in."""
    check = getattr(model_for, "check", None)
    if check is not None:
        check(points.names)
    model, analysis = model_for({})         # a road's transient adds METRIC_ci95_lo/_hi (road_statistics)
    metrics = StudyMetrics(strip_interval_metrics(metrics.names) or tuple(default_metrics(model)))
    check_metrics(model, metrics.names)
    return StudyMetrics(interval_metrics(model, analysis, metrics.names))


def evaluate_point(model_for: ModelFor, metrics: StudyMetrics, point: Mapping[str, float]) -> dict:
    """The row of one point: its values, the metrics, status and the error's first line."""
    row: dict = dict(point)
    failed = lambda message: row.update({m: math.nan for m in metrics.names if m not in row},  # noqa: E731
                                        status="error", error=message.splitlines()[0] if message else "error")
    try:
        model, analysis = model_for(point)
        result = analysis.run(model)
        row.update(metric_values(result, metrics.names))
        row.update(status="ok", error="")
    except RegshockError as exc:
        failed(str(exc))
    except Exception as exc:  # noqa: BLE001  (an engine bug must not stop the study)
        failed(f"internal error: {type(exc).__name__}: {exc}")
    return row


def run_study(model_for: ModelFor, points: StudyPoints, metrics: StudyMetrics,
              execution: Execution = Execution()) -> list[dict]:
    """Rows of every point, in point order (`execution.progress(row)` as each finishes), after
    ``check_study``."""
    metrics = check_study(model_for, points, metrics)
    if execution.executor == "dask" and isinstance(model_for, NetworkModels):
        raise AnalysisError("a network built in Python cannot be sent to Dask workers: save it as a YAML "
                            "netlist and sweep the file")
    names = points.names
    order = {point_key(p, names): i for i, p in enumerate(points.points)}
    rows = []
    # closed at once when the caller stops (Ctrl-C, SIGTERM, an error): that stops the workers
    with contextlib.closing(run_points(_Rows(model_for, metrics), points.points, execution)) as finished:
        for row in finished:
            rows.append(row)
            if execution.progress:
                execution.progress(row)
    return sorted(rows, key=lambda r: order.get(point_key(r, names), len(order)))


@dataclass(frozen=True)
class _Rows:
    """What a worker holds: the factory and the metrics; called on a chunk of points."""
    model_for: ModelFor
    metrics: StudyMetrics

    def __call__(self, points: Sequence[Mapping[str, float]]) -> list[dict]:
        return [evaluate_point(self.model_for, self.metrics, p) for p in points]


# --- executors --------------------------------------------------------------------------------

def _evaluate_on_dask(rows: _Rows, points: Sequence[Mapping[str, float]]) -> list[dict]:
    prepare_worker()                    # once per Dask worker process
    return rows(points)


def run_points(rows: _Rows, points: Sequence[Mapping[str, float]], execution: Execution) -> Iterator[dict]:
    """Rows of the points, as they finish, where `execution` says."""
    workers = execution.workers or default_workers()
    if execution.executor == "serial" or (execution.executor == "local" and (workers == 1 or len(points) <= 1)):
        with study_threads():           # BLAS held to one thread once for the study, not per point
            for p in points:
                yield from rows([p])
    elif execution.executor == "local":
        yield from run_processes(rows, points, workers)
    else:
        yield from _run_dask(rows, points, workers, execution.scheduler, execution.timeout)


def _handshake(address: str, timeout: float) -> None:
    """Ask the scheduler at `address` who it is, within `timeout` s (distributed's Client waits
    for a handshake without a timeout); OSError or TimeoutError otherwise. In a thread of its
    own, so it runs whether or not this thread has an event loop (Jupyter)."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor
    from distributed.comm import connect

    async def ask():
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            await comm.read()
        finally:
            comm.abort()

    with ThreadPoolExecutor(1) as one:
        one.submit(asyncio.run, asyncio.wait_for(ask(), timeout)).result()


def _run_dask(rows: _Rows, points, workers: int, scheduler: str | None,
              timeout: float = SCHEDULER_TIMEOUT) -> Iterator[dict]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise AnalysisError("--dask/--scheduler need dask.distributed: pip install 'regshock_net[dask]'") from None
    import asyncio
    import logging
    from concurrent.futures import CancelledError
    try:
        from distributed import KilledWorker
    except ImportError:                 # older distributed
        from distributed.scheduler import KilledWorker
    # a lost scheduler: CommClosedError (an OSError), FutureCancelledError (a CancelledError) once
    # the client gives up reconnecting, TimeoutError
    lost = (OSError, CancelledError, asyncio.TimeoutError, TimeoutError)
    # its reconnect errors and tracebacks are silenced for the study: the one line is ours
    quiet = [logging.getLogger(n) for n in ["distributed", *logging.root.manager.loggerDict]
             if n == "distributed" or n.startswith("distributed.")]
    was = [log.disabled for log in quiet]
    for log in quiet:
        log.disabled = True
    cluster = client = None
    try:
        if scheduler:
            try:
                _handshake(scheduler, timeout)
                client = Client(scheduler, timeout=timeout)
            except lost as exc:
                raise ClusterLost(scheduler, f"the Dask scheduler at {scheduler} did not answer within {timeout:g} s "
                                             f"({_why(exc)})") from None
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
        address = scheduler or cluster.scheduler_address
        futures = []
        try:
            try:
                shared = client.scatter(rows, broadcast=True)
            except (asyncio.TimeoutError, TimeoutError) as exc:
                if "no valid workers" not in str(exc).lower():
                    raise
                raise ClusterLost(address, f"the Dask cluster at {address} has no workers (none joined within "
                                           f"{timeout:g} s)") from None
            tasks = chunks(points, workers)
            futures = client.map(_evaluate_on_dask, [shared] * len(tasks), tasks, pure=False)
            for f in as_completed(futures):
                yield from f.result()
        except KilledWorker as exc:
            raise ClusterLost(address, f"Dask workers kept dying on a task of the study ({_why(exc)})") from None
        except lost as exc:
            raise ClusterLost(address, f"the Dask scheduler at {address} stopped answering ({_why(exc)})") from None
        except BaseException:
            with contextlib.suppress(Exception):
                client.cancel(futures)
            raise
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close(timeout=timeout)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=timeout)
        for log, disabled in zip(quiet, was):
            log.disabled = disabled


def _why(exc: BaseException) -> str:
    """An exception in a few words: its type, and its message's first line."""
    text = str(exc).strip().splitlines()
    if text and "for reason: " in text[0]:          # a cancelled future: its key says nothing
        text = [text[0].split("for reason: ", 1)[1].rstrip(".")]
    return f"{type(exc).__name__}: {text[0][:160]}" if text else type(exc).__name__
