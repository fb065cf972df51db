"""The fit command of `regshock` (issue 12): identify netlist parameters from a measured record.

    regshock fit NETLIST --data record.csv --params b,c,f_c [--plot fit.png] [--json] [--set k=v]...
                 [--steady-state | --from-rest] [--input SOURCE=COLUMN]... [--harmonics N]
                 [--quantities q1,q2] [--bound NAME=LO:HI]... [--max-evaluations N]
    regshock fit NETLIST --data record.csv --fourier FORCE [--displacement COLUMN] [--json]

Exit codes: 0 fitted, 1 model, record or simulation error, or no fit (the optimiser ran out of
evaluations, or the residuals are well above the record's noise: the best values are printed,
marked as not a fit), 2 usage error.
"""
from __future__ import annotations

import json
import math

from .common import (PLOT_SUFFIXES, add_plot_arguments, UsageError, add_file_arguments, add_mkdir_argument, check_outputs, load,
                     netlist_inputs, output_path, positive_int)


def _names(text: str | None, flag: str) -> list[str]:
    names = [n.strip() for n in (text or "").split(",")]
    if not text or any(not n for n in names):
        raise UsageError(f"{flag} expects comma-separated names, e.g. {flag} b,c,f_c; got '{text or ''}'")
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        raise UsageError(f"{flag}: '{twice}' is named twice; name each once")
    return names


def _pairs(items: list[str] | None, flag: str) -> dict[str, str]:
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise UsageError(f"{flag} expects NAME=VALUE, got '{item}'")
        out[name.strip()] = value.strip()
    return out


def _bounds(items: list[str] | None) -> dict[str, tuple[float, float]]:
    out = {}
    for name, text in _pairs(items, "--bound").items():
        lo, sep, hi = text.partition(":")
        try:
            a = float(lo) if lo.strip() else -math.inf
            b = float(hi) if hi.strip() else math.inf
        except ValueError:
            raise UsageError(f"--bound {name}={text}: expected LO:HI in SI units (either may be empty)") from None
        if not sep or not a < b:
            raise UsageError(f"--bound {name}={text}: expected LO:HI with LO < HI")
        out[name] = (a, b)
    return out


def _start(args) -> str:
    if args.steady_state and args.from_rest:
        raise UsageError("--steady-state and --from-rest exclude each other")
    return "steady_state" if args.steady_state else "rest" if args.from_rest else "auto"


def cmd_fit(args) -> int:
    plot = output_path(args.plot, "--plot", args, PLOT_SUFFIXES)
    if args.fourier:
        if args.params or args.input or args.quantities or args.bound or plot:
            raise UsageError("--fourier takes the force column (and --displacement); it fits no --params and "
                             "plots nothing")
        return _fourier(args)
    if args.displacement:
        raise UsageError("--displacement goes with --fourier FORCE")
    params = _names(args.params, "--params")
    inputs = _pairs(args.input, "--input")
    quantities = _names(args.quantities, "--quantities") if args.quantities is not None else None
    bounds, start = _bounds(args.bound), _start(args)
    from ..analyses.identification import fit
    from ..io.records import read_record
    nl = load(args)
    check_outputs(args, [("--plot", plot)], netlist_inputs(args, nl) + [("the --data record", args.data)])
    record = read_record(args.data)
    result = fit(nl, record, params, quantities=quantities, start=start, inputs=inputs,
                 harmonics=args.harmonics, bounds=bounds, max_evaluations=args.max_evaluations)
    if plot:
        from ..io.records import plot_fit
        from ..io.quantity_units import quantity_unit
        from ..sim.model import Model
        model = Model(nl.network)
        plot_fit(result, plot, dpi=args.dpi, units={q: quantity_unit(model, q)[1] for q in result.quantities})
    if args.json:
        doc = result.to_json()
        doc["provenance"] = fit_provenance(args, nl, params, quantities, start)
        print(json.dumps(doc, default=float))
    else:
        _print_fit(result)
    if not result.converged:
        import sys
        print(f"warning: {result.model}: not a fit ({result.status}); the values printed are the best found",
              file=sys.stderr)
        return 1
    return 0


def fit_provenance(args, nl, params, quantities, start) -> dict:
    """What a fit's JSON comes from (io.study_files): the netlist's sha256 and those of the
    files it read, the record's, --set, the fit's options and the engine version."""
    from ..io.study_files import FORMAT, engine_version, file_sha256, netlist_record
    from ..io.yaml_reader import read_text_file
    from .common import parse_overrides
    return {"format": FORMAT, "kind": "fit",
            "netlist": netlist_record(args.file, read_text_file(args.file, what="netlist"), nl.files),
            "record": {"path": args.data, "sha256": file_sha256(args.data)},
            "overrides": parse_overrides(args.set), "params": params, "quantities": quantities, "start": start,
            "inputs": _pairs(args.input, "--input"), "harmonics": args.harmonics,
            "bounds": {k: list(v) for k, v in _bounds(args.bound).items()},
            "max_evaluations": args.max_evaluations, "engine": engine_version()}


def _print_fit(result) -> None:
    head = "fitted" if result.converged else f"NOT A FIT ({result.status}), best values for"
    print(f"{result.model}: {head} {', '.join(result.quantities)} at {result.times.size} samples "
          f"({result.start.replace('_', ' ')}, {result.evaluations} simulations, dof {result.dof})")
    print(f"  {'parameter':<16} {'value':>14} {'stderr':>12} {'95 % interval':>29} {'start':>12}")
    for name, e in result.parameters.items():
        ci = f"[{e.ci95[0]:.6g}, {e.ci95[1]:.6g}]"
        mark = "" if result.converged else "  (not a fit)"
        print(f"  {name:<16} {e.value:>14.7g} {e.stderr:>12.3g} {ci:>29} {e.initial:>12.6g}{mark}")
    for q, r in result.residuals.items():
        unit = result.units.get(q, "")
        print(f"  residual rms {q}: {r:.6g} {unit} (noise {result.noise.get(q, float('nan')):.3g} {unit})".rstrip())
    print(f"  weighted residual rms {result.weighted_residual_rms:.3g} x noise (limit {result.goodness_limit:.3g}); "
          f"noise per column: MAD of its 4th differences")
    for w in result.warnings:
        print(f"  warning: {w}")


def _fourier(args) -> int:
    """The chapter 5 Fourier route: frequency and velocity from the netlist's displacement or
    velocity source (the first periodic one), unless --displacement names a record column."""
    from ..analyses.identification_records import fourier_fit
    from ..io.records import read_record
    nl = load(args)
    record = read_record(args.data)
    f, V, phase = _excitation(nl.network) if args.displacement is None else (_frequency(nl.network), None, 0.0)
    res = fourier_fit(record, args.fourier, f, displacement=args.displacement, velocity_amplitude=V,
                      velocity_phase=phase)
    if args.json:
        doc = res.to_json()
        doc["provenance"] = fit_provenance(args, nl, [], None, "fourier")
        print(json.dumps(doc, default=float))
    else:
        print(f"{nl.network.name}: Fourier fundamental of {args.fourier} at {res.frequency:g} Hz over "
              f"{res.periods} period(s), velocity amplitude {res.velocity_amplitude:.6g} m/s")
        print(f"  equivalent damping {res.equivalent_damping:.6g} N s/m, inertance {res.inertance:.6g} kg")
        print(f"  friction (force at zero velocity) {res.friction:.6g} N, viscous damping {res.damping:.6g} N s/m")
    return 0


def _sources(net):
    return [e for e in net.flat_elements() if e.has_waveform and e.waveform.analytic and e.waveform.terms()[0]]


def _frequency(net) -> float:
    sines = [s for e in _sources(net) for s in e.waveform.terms()[0] if s.omega > 0 and s.amplitude != 0]
    if not sines:
        raise UsageError("--fourier: the netlist has no sinusoidal source to take the frequency from")
    return min(s.omega for s in sines) / (2 * math.pi)


def _excitation(net) -> tuple[float, float, float]:
    """(f [Hz], V [m/s], phase) of v = V cos(2 pi f t + phase) of the first single-sine source:
    a displacement source differentiates its sine, a velocity source is the velocity itself."""
    for e in _sources(net):
        sines = [s for s in e.waveform.terms()[0] if s.omega > 0 and s.amplitude != 0]
        if len(sines) != 1 or e.type_name not in ("displacement_source", "velocity_source"):
            continue
        s = sines[0]
        if e.type_name == "displacement_source":        # X sin(wt + p) -> X w cos(wt + p)
            return s.omega / (2 * math.pi), s.amplitude * s.omega, s.phase
        return s.omega / (2 * math.pi), s.amplitude, s.phase - math.pi / 2
    raise UsageError("--fourier: no single-sine displacement or velocity source in the netlist; give the "
                     "record's displacement column with --displacement")


def add_fit_commands(sub) -> None:
    """Register `fit` on the `regshock` subparsers."""
    p = sub.add_parser("fit", help="fit netlist parameters to a measured record (least squares on the exact "
                                   "simulation, with confidence intervals)")
    add_file_arguments(p)
    p.add_argument("--data", required=True, help="record CSV: a 't' column and quantities named as simulate names "
                                                 "them (load_cell.flow, load.across), SI units")
    p.add_argument("--params", help="comma-separated netlist parameters to fit, e.g. b,c,f_c")
    p.add_argument("--quantities", help="record columns to fit (default: all but t and --input columns)")
    p.add_argument("--steady-state", action="store_true",
                   help="simulate the periodic orbit (default: as the netlist's first analysis)")
    p.add_argument("--from-rest", action="store_true", help="simulate from rest at t = 0 on the record's clock")
    p.add_argument("--input", action="append", metavar="SOURCE=COLUMN",
                   help="drive SOURCE with a record column (harmonics of its netlist period, else a table)")
    p.add_argument("--harmonics", type=positive_int, default=8, help="harmonics for --input columns (default 8)")
    p.add_argument("--bound", action="append", metavar="NAME=LO:HI", help="tighten a parameter's range (SI)")
    p.add_argument("--max-evaluations", type=positive_int, default=200, help="optimiser budget (default 200)")
    p.add_argument("--fourier", metavar="FORCE", help="chapter 5 Fourier-fundamental estimate from the FORCE "
                                                      "column instead of a least-squares fit")
    p.add_argument("--displacement", help="with --fourier: the record's displacement column (default: the "
                                          "netlist's source)")
    add_plot_arguments(p, "measured against fitted")
    add_mkdir_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=cmd_fit)
