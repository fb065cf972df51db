"""Parameter studies of netlists (``regshock sweep``, ``rn.sweep``).

A point's values are the netlist's parameters, as ``--set`` would give them. Where the swept
parameters reach only element values, every point reuses one loaded network (reduced once
per worker); where they reach a waveform, an analysis time, an initial value or another
parameter's expression, each point reloads the netlist (the reduced modes are still shared,
by structure).
"""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from ..analyses.sweep import AnalysisRequest, AnalysisSpec, NetworkEvaluator, evaluate_point, run_points
from ..analyses.sweep_points import point_key
from ..core.errors import AnalysisError
from ..core.network import Network
from ..sim.model import Model
from .netlist import Netlist, build_netlist
from .yaml_reader import load_yaml, read_text_file


def analysis_of(nl: Netlist, requested: AnalysisSpec | AnalysisRequest | None = None) -> AnalysisSpec:
    """The analysis to run on a loaded netlist: `requested` where it is a whole AnalysisSpec,
    else the request completed from the netlist (``AnalysisRequest.resolve``)."""
    if isinstance(requested, AnalysisSpec):
        return requested
    declared = nl.analyses[0] if nl.analyses else None
    try:
        periodic = declared is not None or Model(nl.network).exo.periodic()     # only read without a declared analysis
        return (requested or AnalysisRequest()).resolve(declared, periodic)
    except AnalysisError as exc:
        raise exc.located(nl.path, declared.line if declared else None) from None


@dataclass
class NetlistEvaluator:
    """Evaluates points of a netlist file (picklable: it carries the text, not the network)."""
    path: str
    text: str
    overrides: dict[str, str]
    analysis: AnalysisSpec | AnalysisRequest | None
    metrics: Sequence[str] = ()
    allow_outside: bool = False
    _state: dict = field(default_factory=dict, repr=False, compare=False)

    def __getstate__(self):
        kept = {k: v for k, v in self._state.items() if k == "element_only"}     # not the network
        return {k: v for k, v in self.__dict__.items() if k != "_state"} | {"_state": kept}

    def _load(self, point: Mapping[str, float]) -> Netlist:
        """``loads_netlist`` of the text with the point's values; the YAML is parsed once per
        process and each point builds from a copy of the document."""
        values = {**self.overrides, **{k: repr(float(v)) for k, v in point.items()}}
        if "document" not in self._state:
            self._state["document"] = load_yaml(self.text, self.path)
        return build_netlist(copy.deepcopy(self._state["document"]), self.path, values, self.allow_outside)

    @property
    def base(self) -> NetworkEvaluator:
        """The evaluator on the netlist as loaded (with --set), built once per process."""
        if "base" not in self._state:
            nl = self._load({})
            self._state["netlist"] = nl
            self._state["base"] = NetworkEvaluator(nl.network, analysis_of(nl, self.analysis), self.metrics)
            self.metrics = self._state["base"].metrics
        return self._state["base"]

    def check(self, points: Sequence[Mapping[str, float]]) -> None:
        """Errors before anything runs: unknown parameter or metric; and whether the swept
        parameters reach only element values (then one network serves every point)."""
        names = sorted({k for p in points for k in p})
        known = set(self.base.parameter_names())
        for n in names:
            if n not in known:
                raise AnalysisError(f"no parameter '{n}' in {self.path}; parameters: {', '.join(sorted(known))}")
        self.base.check(())
        self._state["element_only"] = self._element_only(points)

    def _element_only(self, points: Sequence[Mapping[str, float]]) -> bool:
        """Whether a probe point (each swept value the one farthest from the loaded value)
        changes anything but element values."""
        base = self._state["netlist"]
        point = {}
        for name in {k for p in points for k in p}:
            loaded = base.parameters.get(name)
            point[name] = max((p[name] for p in points if name in p), key=lambda v: abs(v - loaded))
        if all(point[k] == base.parameters.get(k) for k in point):
            return True
        try:
            probe = self._load(point)
        except Exception:                 # noqa: BLE001  (the point's own run reports it)
            return False
        others = lambda nl: {k: v for k, v in nl.parameters.items() if k not in point}  # noqa: E731
        return (others(probe) == others(base) and probe.analyses == base.analyses
                and _inputs(probe.network) == _inputs(base.network)
                and probe.network.initial == base.network.initial)

    def prepare(self, point: Mapping[str, float]) -> tuple[Model, AnalysisSpec]:
        base = self.base
        if self._state.get("element_only"):
            return base.prepare(point)
        nl = self._load(point)                  # its modes reduce once, in the base network's cache
        return Model(nl.network, cache=base.network.cache), analysis_of(nl, self.analysis)

    def evaluate(self, point: Mapping[str, float]) -> dict:
        self.base
        if "element_only" not in self._state:          # no check() on this copy: decide per point
            self._state["element_only"] = False
        return evaluate_point(self, point)


def _inputs(net: Network) -> list:
    return [(e.name, repr(sorted(e.inputs().items()))) for e in net.flat_elements()]


def evaluator_for(network_or_file: Network | str | os.PathLike, *, overrides: Mapping[str, str] | None = None,
                  analysis: AnalysisSpec | AnalysisRequest | None = None, metrics: Sequence[str] = (),
                  allow_outside: bool = False):
    """A point evaluator for a netlist file or a Network built in Python."""
    if isinstance(network_or_file, Network):
        if not isinstance(analysis, AnalysisSpec):
            analysis = (analysis or AnalysisRequest()).resolve(None, Model(network_or_file).exo.periodic())
        return NetworkEvaluator(network_or_file, analysis, metrics)
    path = str(network_or_file)
    text = read_text_file(path)
    return NetlistEvaluator(path, text, dict(overrides or {}), analysis, metrics, allow_outside)


def check_study(evaluator, points: Sequence[Mapping[str, float]]) -> None:
    """Errors before anything runs: unknown parameters or metrics."""
    if isinstance(evaluator, NetlistEvaluator):
        evaluator.check(points)
    else:
        evaluator.check({k for p in points for k in p})


def run_study(evaluator, points: Sequence[Mapping[str, float]], *, executor: str = "local",
              workers: int | None = None, scheduler: str | None = None,
              on_row: Callable[[dict], None] | None = None, checked: bool = False) -> list[dict]:
    """Rows of every point, in point order; `on_row(row)` as each finishes. `checked`: the
    caller has run check_study on these points."""
    if not checked:
        check_study(evaluator, points)
    names = list(points[0]) if points else []
    order = {point_key(p, names): i for i, p in enumerate(points)}
    if executor == "dask" and isinstance(evaluator, NetworkEvaluator):
        raise AnalysisError("a network built in Python cannot be sent to Dask workers: save it as a YAML "
                            "netlist and sweep the file")
    rows = []
    for row in run_points(evaluator, points, executor=executor, workers=workers, scheduler=scheduler):
        rows.append(row)
        if on_row:
            on_row(row)
    return sorted(rows, key=lambda r: order.get(point_key(r, names), len(order)))


def sweep(network_or_file: Network | str | os.PathLike, *, grid: Mapping[str, Sequence[float]] | None = None,
          points: Sequence[Mapping[str, float]] | None = None, random: int | None = None,
          ranges: Mapping[str, tuple[float, float]] | None = None, seed: int = 0,
          metrics: Sequence[str] = (), analysis: AnalysisSpec | str | None = None, t_end: float | None = None,
          average_from: float | None = None, executor: str = "local", workers: int | None = None,
          scheduler: str | None = None, out: str | os.PathLike | None = None,
          overrides: Mapping[str, float] | None = None, progress: Callable[[dict], None] | None = None):
    """A parameter study: one row per point with the parameter values, the metrics (default:
    every element's mean power), `status` and `error`, in SI units.

    Points: `grid` {name: values} (the full grid), `points` (a list of dicts) or `random` N
    Latin-hypercube points within `ranges` {name: (lo, hi)}. `analysis`: "steady_state",
    "transient" (with `t_end`, `average_from`) or the netlist's own. `executor`: "local"
    (worker processes, `workers` default all cores), "serial" or "dask" (a LocalCluster, or the
    cluster at `scheduler`). With `out` (.csv or .parquet) the rows are saved as they finish and
    a rerun computes only the missing points. Returns a pandas DataFrame when pandas is
    installed, else a dict of lists."""
    from ..analyses.sweep_points import grid as full_grid, latin_hypercube, value_axis
    if sum(x is not None for x in (grid, points, random)) != 1:
        raise AnalysisError("give exactly one of grid=, points= or random=")
    if grid is not None:
        pts = full_grid([value_axis(k, v) for k, v in grid.items()])
    elif points is not None:
        pts = [{k: float(v) for k, v in p.items()} for p in points]
    else:
        pts = latin_hypercube(dict(ranges or {}), random, seed)
    if not isinstance(analysis, AnalysisSpec):
        analysis = AnalysisRequest(analysis, t_end, average_from)
    ev = evaluator_for(network_or_file, overrides={k: repr(float(v)) for k, v in (overrides or {}).items()},
                       analysis=analysis, metrics=metrics)
    rows = resumable_study(ev, pts, out=out, executor=executor, workers=workers, scheduler=scheduler,
                           on_row=progress)
    return as_table(rows, list(pts[0]) if pts else [], list(ev.metrics))


def resumable_study(evaluator, points: Sequence[Mapping[str, float]], *, out=None, executor="local",
                    workers=None, scheduler=None, on_row=None, skipped: Callable[[int], None] | None = None,
                    checked: bool = False) -> list[dict]:
    """run_study, saving rows to `out` as they finish and skipping the points already there."""
    from .sweep_table import STATUS_COLUMNS, SweepTable
    if not checked:
        check_study(evaluator, points)
    if out is None:
        return run_study(evaluator, points, executor=executor, workers=workers, scheduler=scheduler, on_row=on_row,
                         checked=True)
    names = list(points[0]) if points else []
    table = SweepTable(out, names + list(evaluator.metrics) + list(STATUS_COLUMNS))
    done = {point_key(r, names): r for r in table.rows}
    todo = [p for p in points if point_key(p, names) not in done]
    if skipped:
        skipped(len(points) - len(todo))
    finished = False
    try:
        def record(row):
            table.add(row)
            done[point_key(row, names)] = row
            if on_row:
                on_row(row)
        if todo:
            run_study(evaluator, todo, executor=executor, workers=workers, scheduler=scheduler, on_row=record,
                      checked=True)
        finished = True
    finally:
        ordered = [done[point_key(p, names)] for p in points] if finished else None
        table.close(ordered)
    return ordered


def as_table(rows: Sequence[Mapping], names: Sequence[str], metrics: Sequence[str]):
    """A pandas DataFrame of the rows when pandas is installed, else a dict of lists."""
    columns = list(names) + list(metrics) + ["status", "error"]
    data = {c: [r.get(c) for r in rows] for c in columns}
    try:
        import pandas as pd
    except ImportError:
        return data
    return pd.DataFrame(data, columns=columns)
