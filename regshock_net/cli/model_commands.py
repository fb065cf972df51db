"""The model commands of `regshock`: check, simulate and equations (DESIGN section 8).

Each handler takes the parsed arguments and returns an exit code; user errors are raised as
RegshockError (exit 1) or UsageError (exit 2) for `regshock_net.cli.main` to print on one line.
"""
from __future__ import annotations

import json
import math

from .common import (PLOT_SUFFIXES, TABLE_SUFFIXES, add_file_arguments, add_mkdir_argument, add_plot_arguments,
                     check_outputs, load, load_with_snapshot, netlist_inputs, output_path, parse_mode, run_first_analysis,
                     sample_count)


# --- commands --------------------------------------------------------------------------------------

def cmd_cache(args) -> int:
    """The disk cache's folder, how many entries it holds and their size (or remove them)."""
    from ..core import disk_cache
    folder = disk_cache.cache_dir()
    removed = disk_cache.clear() if args.clear and folder is not None else 0
    files = [p for p in folder.glob("*/*.json") if p.is_file()] if folder is not None and folder.is_dir() else []
    info = {"folder": None if folder is None else str(folder), "enabled": folder is not None, "entries": len(files),
            "bytes": sum(p.stat().st_size for p in files), "removed": removed}
    if args.json:
        print(json.dumps(info))
    elif folder is None:
        print("disk cache: off (--no-cache or REGSHOCK_NO_CACHE)")
    else:
        print(f"disk cache: {folder}: {info['entries']} entries, {info['bytes']} bytes"
              + (f" ({removed} removed)" if args.clear else ""))
    return 0


LISTED = 24     # check lists at most this many nodes and switches


def cmd_check(args) -> int:
    """Validate and summarise; everything is computed before anything is printed."""
    return load_with_snapshot(args, lambda nl, model: _check(args, nl, model))


def _check(args, nl, model) -> int:
    from ..sim.switching import switching_logic
    from ..sim.trajectory import initial_stores
    net = nl.network
    doms = net.node_domains()
    key = switching_logic(model).initial_mode(initial_stores(model), model.exo.state_at(0.0))
    sysm = model.system(key)
    types: dict[str, int] = {}
    for el in net.flat_elements():
        types[el.type_name] = types.get(el.type_name, 0) + 1
    shown = [f"{n} [{d}]" for n, d in doms.items()]
    lines = [f"{net.name}: ok",
             f"  nodes ({len(doms)}): " + ", ".join(shown[:LISTED]) + (", ..." if len(shown) > LISTED else ""),
             f"  elements ({len(net.flat_elements())}): " + ", ".join(f"{k} x{v}" if v > 1 else k
                                                                     for k, v in types.items())]
    if model.switches:
        n_modes = math.prod(len(s.modes()) for s in model.switches)
        listed = [f"{s.name} [{'/'.join(s.modes())}]" for s in model.switches]
        lines.append(f"  switches ({len(model.switches)}): " + ", ".join(listed[:LISTED])
                     + (", ..." if len(listed) > LISTED else "") + f"; {n_modes} mode combinations")
    else:
        lines.append("  switches: none (one linear mode)")
    label = ", ".join(f"{k}={v}" for k, v in key) if key else "linear"
    states = sysm.state_names()
    lines.append(f"  initial mode ({label}): {sysm.n_states} state(s) ({', '.join(states[:LISTED]) or 'none'}"
                 f"{', ...' if len(states) > LISTED else ''})")
    if nl.analyses:
        lines.append("  analyses: " + ", ".join(a.type for a in nl.analyses))
    if args.json:
        print(json.dumps({"model": net.name, "ok": True, "nodes": doms, "elements": types,
                          "switches": {s.name: list(s.modes()) for s in model.switches},
                          "mode_combinations": math.prod(len(s.modes()) for s in model.switches),
                          "initial_mode": dict(key), "states": states,
                          "analyses": [a.type for a in nl.analyses]}))
        return 0
    print("\n".join(lines))
    return 0


def cmd_simulate(args) -> int:
    out = output_path(args.out, "--out", args, TABLE_SUFFIXES)
    plot = output_path(args.plot, "--plot", args, PLOT_SUFFIXES)
    return load_with_snapshot(args, lambda nl, model: _simulate(args, nl, model, out, plot))


def _simulate(args, nl, model, out: str | None, plot: str | None) -> int:
    """The run, its road statistics, then the files and the output (nothing written before the
    run and its statistics are done: ``load_with_snapshot`` may run it again)."""
    check_outputs(args, [("--out", out), ("--plot", plot)], netlist_inputs(args, nl))
    result = run_first_analysis(args, nl, model, args.points)
    result.event_rows = args.events
    names = nl.outputs or None
    from ..analyses.road_statistics import road_statistics
    stats = road_statistics(result, quadrature=not args.no_quadrature)
    if out:
        from ..io.tables import write_result
        write_result(result, out, names)
    if plot:
        from ..io.plotting import plot_series
        plot_series(result, plot, names, args.dpi, args.all, road=stats)
    if args.json:
        print(json.dumps(_with_intervals(result.to_json(), stats), indent=None, default=float))
    else:
        _print_summary(result, args.all, stats, args.no_quadrature)
    return 0


def _with_intervals(doc: dict, stats) -> dict:
    """simulate's JSON with a road run's 95 % intervals: ``mean_power_ci95`` beside each
    element's mean power, ``rms_ci95`` in each node's entry, and ``road`` (analyses.road_statistics)."""
    if stats is None:
        return doc
    for name, entry in doc["elements"].items():
        if name in stats.mean_power:
            entry["mean_power_ci95"] = stats.mean_power[name]
    for node, entry in doc["nodes"].items():
        if node in stats.rms and entry.get("rms") is not None:
            entry["rms_ci95"] = stats.rms[node]
    doc["road"] = stats.to_json()
    return doc


def _leading(convergence: dict, shown: set, share: float = 0.1) -> list[tuple[str, list[float]]]:
    """The elements' (Q_N, Q_N/2) pairs of the shown elements that move `share` or more of the
    largest mean power (the sources and the dissipators, not the stores)."""
    pairs = [(k[:-len(".mean_power")], v) for k, v in convergence.items()
             if k.endswith(".mean_power") and k[:-len(".mean_power")] in shown]
    top = max((abs(v[0]) for _, v in pairs), default=0.0)
    return [(n, v) for n, v in pairs if abs(v[0]) >= share * top > 0]


NOISE_FLOOR = 1e-12      # energies below this fraction of the largest print as 0 (the JSON stays exact)


def _print_summary(result, every: bool = False, stats=None, skipped_quadrature: bool = False) -> None:
    """The run's powers (the elements that carry power; every one with `every`; with a road's
    `stats`, each mean power +- its 95 % interval's half width), switches and energy balance."""
    w = result.window
    print(f"{result.model.network.name}: {result.analysis}, t_end = {result.t_end:g} s, "
          f"window [{w.t0:g}, {w.t1:g}] s")
    print(f"  {'element':<28} {'mean power [W]':>16} {'energy [J]':>16}"
          + (f"  {'95 % interval (road)':>22}" if stats else ""))
    energies = result.element_energies()
    floor = NOISE_FLOOR * max((abs(e) for e in energies.values()), default=0.0)
    shown = set(energies) if every else set(result.power_carriers())
    for name, e in energies.items():
        if name not in shown:
            continue
        e = 0.0 if abs(e) <= floor else e           # rounding noise of an ideal element
        line = f"  {name:<28} {e / (w.t1 - w.t0):>16.8g} {e:>16.8g}"
        if stats is not None and name in stats.mean_power:
            line += f"  {'± ' + format(stats.half_width(name), '.3g'):>22}"
        print(line)
    if result.model.switches:
        for name, s in result.switch_summary().items():
            print(f"  switch {name}: {s['events']} events, on {100 * s['on_fraction']:.2f} % of the window")
    for a in result.trajectory.accumulations:
        print(f"  {a.element}: impacts accumulate at t = {a.t_limit:.10g} s (passed at t = {a.t:.10g} s, "
              f"{a.skipped:.3g} J of skipped impacts absorbed); closed from there")
    print(f"  energy balance residual: {result.energy_balance_residual:.3e}")
    if stats is not None:
        print(f"  road {stats.source}: {stats.n_frequencies} sines; intervals by {stats.method} over the window "
              + ("+ the quadrature error |Q_N - Q_N/2|" if stats.convergence else _no_quadrature(skipped_quadrature)))
        if stats.convergence:
            print(f"  convergence ({stats.n_frequencies} against {max(1, stats.n_frequencies // 2)} sines, "
                  f"{'long-run values' if stats.method == 'random phases' else 'window means of two runs'}): "
                  + ", ".join(f"{n} {a:.4g} / {b:.4g} W" for n, (a, b) in _leading(stats.convergence, shown)))
        for line in stats.advice:
            print(f"  advice: {line}")
    scale = max((abs(e) for e in result.element_energies().values()), default=0.0)
    if abs(result.initial_jump_energy) > 1e-9 * scale:       # not rounding noise
        print(f"  initial jump energy: {result.initial_jump_energy:.6g} J")


def _no_quadrature(skipped: bool) -> str:
    """Why a road's intervals carry no quadrature term."""
    if skipped:
        return "(no quadrature term: --no-quadrature)"
    return "(no quadrature term: the road is on several sources, which are not rebuilt from N/2 sines)"


def cmd_equations(args) -> int:
    from ..analyses.equations import state_equations
    nl = load(args)
    eqs = state_equations(nl.network, parse_mode(args.mode))
    print(json.dumps(eqs.to_json()) if args.json else eqs.latex() if args.latex else str(eqs))
    return 0


def add_model_commands(sub) -> None:
    """Register check, simulate and equations on the `regshock` subparsers."""
    c = sub.add_parser("check", help="validate a netlist and summarise it")
    add_file_arguments(c)
    c.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    c.set_defaults(func=cmd_check)
    s = sub.add_parser("simulate", help="run the first transient or steady_state analysis")
    add_file_arguments(s)
    s.add_argument("--t-end", help="end time (e.g. 10 or '10 s')")
    s.add_argument("--average-from", help="start of the averaging window")
    s.add_argument("--out", help="write the time series, with units, as the suffix says: .csv (headers "
                                 "'name [unit]'), .parquet (units in the field metadata) or .json (a units map)")
    add_plot_arguments(s, "a plot of the time series")
    s.add_argument("--events", action="store_true", help="add a row at every switching event to --out and "
                                                         "--plot (default: the uniform grid of --points)")
    s.add_argument("--all", action="store_true", help="list (and plot) every element, also those that carry no "
                                                      "power (ideal gears, screws, clutches)")
    add_mkdir_argument(s)
    s.add_argument("--json", action="store_true", help="print the results as one JSON object")
    s.add_argument("--points", type=sample_count, default=None,
                   help="output samples (default: the analysis's points, else 2001)")
    s.add_argument("--no-quadrature", action="store_true",
                   help="on a switching network driven by a road, skip the second run on N/2 sines: the "
                        "intervals then hold the window's batch means alone, without the road's quadrature term")
    s.set_defaults(func=cmd_simulate)
    e = sub.add_parser("equations", help="print the state equations of a mode")
    add_file_arguments(e)
    e.add_argument("--mode", help="NAME=state,... (default: the mode a run starts in; switches not "
                                  "named take their first state)")
    e.add_argument("--latex", action="store_true", help="print LaTeX")
    e.add_argument("--json", action="store_true", help="print the equations as one JSON object (A, B as text)")
    e.set_defaults(func=cmd_equations)
    k = sub.add_parser("cache", help="show (or --clear) the disk cache of reduced modes")
    k.add_argument("--clear", action="store_true", help="remove every entry")
    k.add_argument("--json", action="store_true", help="print the folder and its entries as one JSON object")
    k.set_defaults(func=cmd_cache)
