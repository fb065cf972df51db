"""Parameter studies of netlists (``regshock sweep``, ``rn.sweep``): the model factory of a
netlist file, and studies saved to a resumable table.

A point's values are the netlist's parameters, given as numbers (never printed and read back).
``NetlistModels`` parses the YAML once per process and keeps the study's one cache
(core.cache.NetworkCache), so each mode is reduced once per process whatever the points change.
A point that sets only parameters the reader recorded as reaching element values alone
(``Netlist.element_only``) binds them on the loaded network; any other point builds its
netlist from the document with its values.
"""
from __future__ import annotations

import copy
import dataclasses
import os
from typing import Callable, Mapping, Sequence

from ..analyses.sweep import (AnalysisRequest, AnalysisSpec, Execution, ModelFor, NetworkModels, StudyMetrics,
                              StudyPoints, check_study, run_study)
from ..analyses.sweep_points import point_key
from ..core.cache import NetworkCache
from ..core.errors import AnalysisError, RegshockError
from ..core.network import Network
from ..sim.model import Model
from .netlist import Netlist, build_netlist, element_line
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


class NetlistModels:
    """The model factory of a netlist file: ``model_for(point)`` is the netlist with the
    point's values, and the analysis it runs. Picklable as its text and options; each process
    parses the text once and holds its own cache, which every point's Model uses."""

    def __init__(self, path: str, text: str, overrides: Mapping[str, float | str] | None = None,
                 analysis: AnalysisSpec | AnalysisRequest | None = None, allow_outside: bool = False):
        self.path, self.text, self.allow_outside = path, text, allow_outside
        self.overrides = dict(overrides or {})        # --set text as typed, or numbers
        self.analysis = analysis
        self.cache = NetworkCache()
        self._document = None
        self._base: tuple[Netlist, AnalysisSpec] | None = None

    def __reduce__(self):           # the text, not the network (a worker builds its own)
        return NetlistModels, (self.path, self.text, self.overrides, self.analysis, self.allow_outside)

    def netlist(self, point: Mapping[str, float]) -> Netlist:
        """The netlist loaded with the point's values over the overrides."""
        if self._document is None:
            self._document = load_yaml(self.text, self.path)
        return build_netlist(copy.deepcopy(self._document), self.path, {**self.overrides, **point},
                             self.allow_outside, self.cache)

    @property
    def base(self) -> tuple[Netlist, AnalysisSpec]:
        """The netlist as loaded (with the overrides) and its analysis, once per process."""
        if self._base is None:
            nl = self.netlist({})
            self._base = nl, analysis_of(nl, self.analysis)
        return self._base

    def check(self, names: Sequence[str]) -> None:
        known = self.base[0].parameters
        for n in names:
            if n not in known:
                raise AnalysisError(f"no parameter '{n}' in {self.path}; parameters: {', '.join(sorted(known))}")

    def __call__(self, point: Mapping[str, float]) -> tuple[Model, AnalysisSpec]:
        base, analysis = self.base
        if base.element_only.issuperset(point):       # the loaded network, the values bound
            try:        # the Model's checks are the reader's (``check_values``), the topology's once per structure
                return Model(base.network, dict(point), cache=self.cache), analysis
            except RegshockError as exc:                # located as loading the netlist with them would
                raise exc.located(base.path, element_line(base.network, exc.element)) from None
        nl = self.netlist(point)                      # its network holds the study's cache
        return Model(nl.network, cache=self.cache), analysis_of(nl, self.analysis)


def models_for(network_or_file: Network | str | os.PathLike, *, overrides: Mapping[str, float | str] | None = None,
               analysis: AnalysisSpec | AnalysisRequest | None = None, allow_outside: bool = False) -> ModelFor:
    """The model factory of a netlist file or of a Network built in Python."""
    if isinstance(network_or_file, Network):
        return NetworkModels.of(network_or_file, analysis)
    path = str(network_or_file)
    return NetlistModels(path, read_text_file(path), overrides, analysis, allow_outside)


def sweep(network_or_file: Network | str | os.PathLike, *, grid: Mapping[str, Sequence[float]] | None = None,
          points: Sequence[Mapping[str, float]] | None = None, random: int | None = None,
          ranges: Mapping[str, tuple[float, float]] | None = None, seed: int = 0,
          metrics: Sequence[str] = (), analysis: AnalysisSpec | str | None = None, t_end: float | None = None,
          average_from: float | None = None, executor: str = "local", workers: int | None = None,
          scheduler: str | None = None, out: str | os.PathLike | None = None,
          overrides: Mapping[str, float] | None = None, progress: Callable[[dict], None] | None = None,
          overwrite: bool = False):
    """A parameter study: one row per point with the parameter values, the metrics (default:
    every element's mean power), `status` and `error`, in SI units.

    Points: `grid` {name: values} (the full grid), `points` (a list of dicts) or `random` N
    Latin-hypercube points within `ranges` {name: (lo, hi)}. `analysis`: "steady_state",
    "transient" (with `t_end`, `average_from`) or the netlist's own. `executor`: "local"
    (worker processes, `workers` default all cores), "serial" or "dask" (a LocalCluster, or the
    cluster at `scheduler`). With `out` (.csv, .parquet or .json) the rows are saved as they finish and
    a rerun of the same study computes only the missing points; a file of another study is
    refused unless `overwrite` (``resumable_study``). Returns a pandas DataFrame when pandas is
    installed, else a dict of lists."""
    from ..analyses.sweep_points import grid as full_grid, latin_hypercube, value_axis
    if sum(x is not None for x in (grid, points, random)) != 1:
        raise AnalysisError("give exactly one of grid=, points= or random=")
    if grid is not None:
        pts = full_grid([value_axis(k, v) for k, v in grid.items()])
    elif points is not None:
        pts = points
    else:
        pts = latin_hypercube(dict(ranges or {}), random, seed)
    study = StudyPoints(pts)
    if not isinstance(analysis, AnalysisSpec):
        analysis = AnalysisRequest(analysis, t_end, average_from)
    execution = Execution(executor, workers, scheduler, progress)
    model_for = models_for(network_or_file, overrides=overrides, analysis=analysis)
    metrics = check_study(model_for, study, StudyMetrics(metrics))
    rows = resumable_study(model_for, study, metrics, execution, out=out, overwrite=overwrite)
    return as_table(rows, study.names, metrics.names)


def resumable_study(model_for: ModelFor, points: StudyPoints, metrics: StudyMetrics,
                    execution: Execution = Execution(), *, out: str | os.PathLike | None = None,
                    skipped: Callable[[int], None] | None = None, overwrite: bool = False,
                    kept: Callable[[int], None] | None = None) -> list[dict]:
    """``run_study``, saving the rows to `out` (.csv, .parquet or .json) as they finish and skipping
    the points already there; `skipped(n)` is told how many, `kept(n)` how many rows of other
    points (earlier runs of the same study) the file keeps.

    The file resumes only the same study (``study_provenance``: netlist and the files it
    reads, parameter values, analysis, metrics, engine version); another is refused before
    anything runs, unless `overwrite`: then the file is replaced when the study completes (an
    interrupted overwrite leaves the old file). Nothing is ever deleted: the file ends with this
    study's points in point order, then the rows of other points it held, in their order. A
    second writer of `out` is refused (io.study_files.study_lock). Returns this study's rows."""
    from .study_files import study_lock
    from .sweep_table import STATUS_COLUMNS, SweepTable
    if out is None:
        return run_study(model_for, points, metrics, execution)
    metrics = check_study(model_for, points, metrics)           # the table's columns
    names = points.names
    provenance = study_provenance(model_for, points, metrics)
    with study_lock(out):
        table = SweepTable(out, names + list(metrics.names) + list(STATUS_COLUMNS), provenance, overwrite,
                           study_units(model_for, names, metrics.names))
        done = {point_key(r, names): r for r in table.rows}
        todo = [p for p in points.points if point_key(p, names) not in done]
        if todo:
            table.writable()
        if skipped:
            skipped(len(points) - len(todo))
        finished = False
        try:
            def record(row):
                table.add(row)
                done[point_key(row, names)] = row
                if execution.progress:
                    execution.progress(row)
            if todo:
                run_study(model_for, StudyPoints(todo), metrics, dataclasses.replace(execution, progress=record))
            finished = True
        finally:
            ordered = [done[point_key(p, names)] for p in points.points] if finished else None
            others = []
            if finished:
                mine = {point_key(p, names) for p in points.points}
                seen = set()
                for r in table.rows:
                    k = point_key(r, names)
                    if k not in mine and k not in seen:
                        seen.add(k)
                        others.append(r)
            table.close(ordered + others if finished else None)
    if kept:
        kept(len(others))
    return ordered


def study_units(model_for: ModelFor, names: Sequence[str], metrics: Sequence[str]) -> dict[str, str]:
    """{column: SI unit} of a study's table: the swept parameters that are element values (their
    declared unit) and the metrics (io.quantity_units); the others have none."""
    from .quantity_units import metric_unit, parameter_units
    model = model_for({})[0]
    known = parameter_units(model.network)
    units = {n: known[n] for n in names if n in known}
    units.update({m: u for m in metrics for u in [metric_unit(model, m)[1]] if u})
    return units


def study_provenance(model_for: ModelFor, points: StudyPoints, metrics: StudyMetrics) -> dict:
    """What a results file of this study holds (io.study_files): the swept names, the metrics,
    the analysis and its times, the netlist's sha256 and those of the files it read, the
    parameter values after --set (the swept ones left out: each row has its own), the
    overrides as typed and the engine version."""
    from .study_files import FORMAT, engine_version, netlist_record
    swept = set(points.names)
    if isinstance(model_for, NetlistModels):
        nl, analysis = model_for.base
        netlist = netlist_record(model_for.path, model_for.text, nl.files)
        values = nl.parameters
        overrides = {k: v if isinstance(v, str) else float(v) for k, v in model_for.overrides.items()}
    elif isinstance(model_for, NetworkModels):
        analysis = model_for.analysis
        netlist = {"network": model_for.network.name}
        values = {str(k): v for k, v in model_for.network.parameters.items()}
        overrides = {}
    else:
        analysis = model_for({})[1]
        netlist = {"factory": f"{type(model_for).__module__}.{type(model_for).__qualname__}"}
        values, overrides = {}, {}
    return {"format": FORMAT, "kind": "sweep", "swept": list(points.names), "metrics": list(metrics.names),
            "analysis": dataclasses.asdict(analysis) if dataclasses.is_dataclass(analysis) else repr(analysis),
            "netlist": netlist, "parameters": {k: float(v) for k, v in values.items() if k not in swept},
            "overrides": overrides, "engine": engine_version()}


def as_table(rows: Sequence[Mapping], names: Sequence[str], metrics: Sequence[str]):
    """A pandas DataFrame of the rows when pandas is installed, else a dict of lists."""
    columns = list(names) + list(metrics) + ["status", "error"]
    data = {c: [r.get(c) for r in rows] for c in columns}
    try:
        import pandas as pd
    except ImportError:
        return data
    return pd.DataFrame(data, columns=columns)
