"""The `regshock sweep` command: a parameter study of a netlist, one row per point.

    regshock sweep FILE (--grid NAME=START:STOP:N[:log] | --grid NAME=v1,v2,... | --list points.csv
                         | --random N --range NAME=LO:HI[:log] [--seed S])
                        [--metric Q]... [--analysis steady_state|transient --t-end T --average-from T0]
                        [--out results.csv|.parquet [--overwrite]] [--workers N]
                        [--dask local | --scheduler tcp://HOST:PORT [--scheduler-timeout S]] [--plot fig.png]

Values are SI numbers. Without --out the rows are printed as CSV. A rerun into the same --out
resumes only the same study (io.sweep_study.resumable_study); --overwrite replaces a file of
another study when the new one completes. Ctrl-C (exit 130) and SIGTERM (exit 143) stop the
workers, keep the finished rows in --out and say how to resume; a lost cluster is one line
(exit 1) with the same.
"""
from __future__ import annotations

import math
import sys

from .common import (PLOT_SUFFIXES, TABLE_SUFFIXES, add_plot_arguments, UsageError, add_file_arguments, add_mkdir_argument, check_outputs, load,
                     netlist_inputs, output_path, parse_overrides, parse_time, positive_int, seed_number)

OUT_SUFFIXES = TABLE_SUFFIXES               # what io.sweep_table writes


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{what}: '{text}' is not a number (sweep values are SI numbers)") from None
    if not math.isfinite(value):
        raise UsageError(f"{what}: '{text}' is not finite")
    return value


def parse_grid(spec: str):
    """NAME=START:STOP:N[:log] or NAME=v1,v2,... -> an Axis."""
    from ..analyses.sweep_points import linear_axis, value_axis
    name, sep, rest = spec.partition("=")
    name = name.strip()
    if not sep or not name or not rest.strip():
        raise UsageError(f"--grid expects NAME=START:STOP:N[:log] or NAME=v1,v2,..., got '{spec}'")
    if ":" in rest:
        parts = rest.split(":")
        log = parts[-1].strip().lower() == "log"
        if log:
            parts = parts[:-1]
        if len(parts) != 3:
            raise UsageError(f"--grid {spec}: expected START:STOP:N or START:STOP:N:log")
        start, stop = (_number(p, f"--grid {name}") for p in parts[:2])
        try:
            n = int(parts[2])
        except ValueError:
            raise UsageError(f"--grid {spec}: N must be a whole number, got '{parts[2]}'") from None
        if n < 1:
            raise UsageError(f"--grid {spec}: N must be at least 1")
        return linear_axis(name, start, stop, n, log)
    return value_axis(name, [_number(v, f"--grid {name}") for v in rest.split(",")])


def parse_range(spec: str) -> tuple[str, tuple[float, float], bool]:
    name, sep, rest = spec.partition("=")
    parts = rest.split(":")
    log = parts[-1].strip().lower() == "log"
    if log:
        parts = parts[:-1]
    if not sep or not name.strip() or len(parts) != 2:
        raise UsageError(f"--range expects NAME=LO:HI[:log], got '{spec}'")
    lo, hi = (_number(p, f"--range {name}") for p in parts)
    if not lo < hi:
        raise UsageError(f"--range {spec}: LO must be below HI")
    return name.strip(), (lo, hi), log


def _points(args):
    from ..analyses.sweep_points import grid, latin_hypercube
    given = [bool(args.grid), bool(args.list), args.random is not None]
    if sum(given) != 1:
        raise UsageError("give the points one way: --grid (repeatable), --list points.csv or --random N --range ...")
    if args.range and args.random is None:
        raise UsageError("--range goes with --random N")
    if args.grid:
        return grid([parse_grid(g) for g in args.grid])
    if args.list:
        from ..io.sweep_table import read_points
        return read_points(args.list)
    if not args.range:
        raise UsageError("--random N needs at least one --range NAME=LO:HI")
    ranges = [parse_range(r) for r in args.range]
    _once([n for n, _, _ in ranges], "--range")
    return latin_hypercube({n: r for n, r, _ in ranges}, args.random, args.seed, [n for n, _, lg in ranges if lg])


def _once(names: list[str], flag: str) -> None:
    """A usage error if a parameter is given twice with `flag`."""
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"{flag} {twice[0]} is given twice; give each once")


def _analysis(args):
    """The request of --analysis / --t-end / --average-from, completed per netlist."""
    from ..analyses.sweep import AnalysisRequest
    return AnalysisRequest(args.analysis, parse_time(args.t_end, "--t-end"),
                           parse_time(args.average_from, "--average-from"))


def _scheduler(args) -> str | None:
    """--scheduler's address (a usage error when empty or malformed), or None."""
    if args.scheduler is None:
        return None
    from ..analyses.sweep import check_scheduler_address
    from ..core.errors import AnalysisError
    try:
        return check_scheduler_address(args.scheduler)
    except AnalysisError as exc:
        raise UsageError(f"--scheduler: {exc.message}") from None


def _seconds(text: str) -> float:
    """argparse type of --scheduler-timeout: seconds, above 0 and at most 3600."""
    import argparse
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got '{text}'") from None
    if not (math.isfinite(value) and 0 < value <= 3600):
        raise argparse.ArgumentTypeError(f"must be above 0 and at most 3600 s, got '{text}'")
    return value


def _saved(done: int, total: int, out) -> str:
    """What an interrupted or lost study kept, and how to go on."""
    if out is None and not done:
        return "no rows were made"
    if out is None:
        return f"{done} of {total} points were done and not kept (give --out to keep the rows of a long study)"
    return f"{done} of {total} rows saved in {out}; rerun the same command to resume"


def cmd_sweep(args) -> int:
    from ..analyses.sweep import SCHEDULER_TIMEOUT, ClusterLost, Execution, StudyMetrics, StudyPoints, check_study
    from .signals import exit_code, signal_name
    from ..io.sweep_study import models_for, resumable_study, study_units
    _once(args.metric or [], "--metric")
    out = output_path(args.out, "--out", args, OUT_SUFFIXES)
    args._read_only_ok = {"--out"}      # a finished study's file is read; adding rows to it is refused there
    plot = output_path(args.plot, "--plot", args, PLOT_SUFFIXES)
    if args.dask and args.scheduler is not None:
        raise UsageError("give --dask local or --scheduler ADDRESS, not both")
    scheduler = _scheduler(args)
    if args.scheduler_timeout is not None and scheduler is None:
        raise UsageError("--scheduler-timeout goes with --scheduler ADDRESS")
    executor = "dask" if (args.dask or scheduler) else "local"
    from ..core.limits import check_workers
    check_workers(args.workers, args.force_workers)
    points = StudyPoints(_points(args))
    names = points.names
    model_for = models_for(args.file, overrides=parse_overrides(args.set), analysis=_analysis(args),
                           allow_outside=args.allow_outside)
    metrics = check_study(model_for, points, StudyMetrics(args.metric or ()))     # errors before the progress bar
    base = getattr(model_for, "base", None)            # the netlist check_study loaded, else load it
    check_outputs(args, [("--out", out), ("--plot", plot)],
                  netlist_inputs(args, base[0] if base else load(args)) + [("the --list points file", args.list)])
    bar = _Bar(len(points), args.file)
    if args.overwrite and not out:
        raise UsageError("--overwrite goes with --out FILE")
    kept = []
    execution = Execution(executor, args.workers, scheduler, bar.update,
                          args.scheduler_timeout or SCHEDULER_TIMEOUT)
    try:
        rows = resumable_study(model_for, points, metrics, execution, out=out, skipped=bar.skip,
                               overwrite=args.overwrite, kept=kept.append)
    except KeyboardInterrupt as exc:          # Ctrl-C or SIGTERM: the workers are stopped, the file closed
        bar.close()
        print(f"regshock sweep: interrupted by {signal_name(exc)}; {_saved(bar.done, len(points), out)}",
              file=sys.stderr)
        return exit_code(exc)
    except ClusterLost as exc:
        bar.close()
        print(f"error: {exc}; {_saved(bar.done, len(points), out)}", file=sys.stderr)
        return 1
    bar.close()
    metrics = list(metrics.names)
    failed = [r for r in rows if r.get("status") != "ok"]
    if args.json:
        _print_json(rows, names + metrics + ["status", "error"], failed, out, kept[0] if kept else 0,
                    study_units(model_for, names, metrics))
    elif out is None:
        _print_csv(rows, names + metrics + ["status", "error"])
    print(f"{len(rows)} points: {len(rows) - len(failed)} ok, {len(failed)} failed"
          + (f" (first: {failed[0]['error']})" if failed else "") + (f"; rows in {out}" if out else "")
          + (f" (with {kept[0]} rows of other points from earlier runs, kept)" if kept and kept[0] else ""),
          file=sys.stderr)
    if plot:
        from ..analyses.road_statistics import strip_interval_metrics
        from ..io.sweep_plots import plot_sweep
        shown = list(strip_interval_metrics(metrics))        # the interval columns are no panels
        plot_sweep(rows, names, shown, plot, dpi=args.dpi, units=study_units(model_for, names, shown))
    return 0 if not failed or len(failed) < len(rows) else 1


def _print_json(rows, columns, failed, out, kept: int, units) -> None:
    """The summary as one JSON object: points, ok, failed, the first error, the file; without
    --out the rows too, column-wise (NaN as null), with their units."""
    import json
    doc = {"points": len(rows), "ok": len(rows) - len(failed), "failed": len(failed),
           "first_error": failed[0]["error"] if failed else None, "out": out, "kept_other_rows": kept,
           "units": units}
    if out is None:
        clean = lambda v: None if isinstance(v, float) and not math.isfinite(v) else v  # noqa: E731
        doc["data"] = {c: [clean(r.get(c)) for r in rows] for c in columns}
    print(json.dumps(doc))


def _print_csv(rows, columns) -> None:
    import csv
    from ..io.sweep_table import _cell
    w = csv.writer(sys.stdout)
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c, "")) for c in columns])


class _Bar:
    """Points done, on stderr when it is a terminal (tqdm)."""

    def __init__(self, total: int, label: str):
        self.done, self._bar = 0, None
        if sys.stderr.isatty():
            from tqdm import tqdm
            self._bar = tqdm(total=total, desc=label, unit="pt", leave=False, file=sys.stderr)

    def skip(self, n: int) -> None:
        self.done += n
        if self._bar is not None and n:
            self._bar.update(n)
            self._bar.set_postfix_str(f"{n} already in the file")

    def update(self, row) -> None:
        self.done += 1
        if self._bar is not None:
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def add_study_commands(sub) -> None:
    """Register `sweep` on the `regshock` subparsers."""
    s = sub.add_parser("sweep", help="a parameter study: one row per point (CSV or Parquet), resumable")
    add_file_arguments(s)
    s.add_argument("--grid", action="append", metavar="NAME=START:STOP:N[:log]",
                   help="a swept parameter (repeat for a full grid); or NAME=v1,v2,...")
    s.add_argument("--list", metavar="POINTS.csv", help="points from a CSV, one column per parameter")
    s.add_argument("--random", type=positive_int, metavar="N", help="N Latin-hypercube points within --range")
    s.add_argument("--range", action="append", metavar="NAME=LO:HI[:log]", help="a range for --random")
    s.add_argument("--seed", type=seed_number, default=0, help="seed of --random (default 0)")
    s.add_argument("--metric", action="append", metavar="Q",
                   help="a metric per row, e.g. load.mean_power, rectifier.forward.on_fraction, body.rms, "
                        "body.wk_rms (repeatable; default: every element's mean power)")
    s.add_argument("--analysis", choices=["steady_state", "transient"],
                   help="what to run at each point (default: the netlist's first analysis)")
    s.add_argument("--t-end", help="end time of a transient")
    s.add_argument("--average-from", help="start of a transient's averaging window")
    s.add_argument("--out", help="results file (.csv, .parquet or .json, by the suffix; with units); a rerun of the same study computes only the "
                                 "missing points and keeps every row; a file of another study is refused")
    add_mkdir_argument(s)
    s.add_argument("--overwrite", action="store_true",
                   help="replace an --out of another study (when the new study completes)")
    s.add_argument("--workers", type=positive_int, help="worker processes (default: all cores; at most their "
                                                          "number unless --force-workers)")
    s.add_argument("--force-workers", action="store_true", help="allow more --workers than CPUs")
    s.add_argument("--dask", choices=["local"], help="run on a dask.distributed LocalCluster")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask cluster")
    s.add_argument("--scheduler-timeout", type=_seconds, metavar="S",
                   help="seconds the scheduler has to answer, at the start and after a lost connection "
                        "(default 10)")
    s.add_argument("--json", action="store_true", help="print the summary (and, without --out, the rows) as one "
                                                       "JSON object on stdout")
    add_plot_arguments(s, "the metrics over the swept parameters: a line over one, a heat map of a full 2-D "
                          "grid, else a scatter; one panel per metric (and power against weighted acceleration "
                          "with its Pareto front, when both are metrics)")
    s.set_defaults(func=cmd_sweep)
