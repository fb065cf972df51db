"""The frequency-domain commands of `regshock` (DESIGN section 8): mobility, impedance,
transfer, and sir (the source-isolator-receiver analysis of thesis chapter 6).

    regshock mobility  FILE --port A,B [--at F1,F2,...] [--json] [--latex] [--plot bode.png]
                       [--mode NAME=on|off,...] [--omit NAME,...] [--set k=v]...
    regshock impedance FILE --port A,B ...                    (the same options)
    regshock transfer  FILE --input SOURCE --output QUANTITY ...
    regshock sir       FILE --isolator NAMES [--nodes S,R] [--input SOURCE] [--harvester NAMES]
                       [--at ...] [--amplitude V] [--json] [--plot fig.png] ...

Frequencies are in Hz. ``--json`` prints exactly one object
``{"expression": "<sympy-parsable text in s, numbers bound>", "values": [[f_Hz, re, im], ...]}``
(values at the ``--at`` frequencies; an empty list without ``--at``; a non-finite part, e.g. at
a pole, is null). ``--symbolic`` puts the expression in the netlist's parameters instead.
Without ``--json`` the command prints the expression in the parameters, its poles, zeros,
resonances and a table at the ``--at`` frequencies; ``--latex`` prints the LaTeX form alone.
``--plot`` writes a Bode magnitude / phase PNG (over ``--range F1,F2``, default a decade
beyond the poles and zeros), atomically.

A large response (more than ``EXPANDED_SYMBOLS`` = 12 element values in the analysed mode, e.g.
a chain of five or more masses with springs and dampers: see analyses/frequency.py) is printed
in its nested form (text, ``--json``, ``--latex``), exact but never expanded, and every number
(``--at`` values, resonances, ``--plot``) comes from the numeric solve of the network
equations; its poles and zeros are not listed (they would need the expanded form) and the
default range is a decade beyond the network's natural frequencies.

Each handler takes the parsed arguments and returns an exit code; user errors are raised as
``RegshockError`` (exit 1) or ``UsageError`` (exit 2) subclasses for the main CLI to print on one line.
"""
from __future__ import annotations

import argparse
import json
import math

from ..core.errors import RegshockError
from .common import (PLOT_SUFFIXES, add_plot_arguments, UsageError, add_file_arguments, add_mkdir_argument, check_outputs,
                     finite_positive, load, netlist_inputs, output_path, parse_mode)

__all__ = ["add_frequency_commands", "cmd_mobility", "cmd_impedance", "cmd_transfer", "cmd_sir"]


def _frequencies(text: str | None, flag: str = "--at") -> list[float]:
    if not text:
        return []
    from ..core.units import to_si
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            f = float(to_si(part, "Hz"))
        except RegshockError:
            raise UsageError(f"{flag}: '{part}' is not a frequency (Hz, e.g. 1.5 or '1.5 Hz')") from None
        from ..core.limits import MAX_FREQUENCY
        if not math.isfinite(f) or not 0 <= f <= MAX_FREQUENCY:
            raise UsageError(f"{flag}: frequency {part} must be from 0 to {MAX_FREQUENCY:g} Hz")
        out.append(f)
    return out


def _range(text: str | None):
    if not text:
        return None
    fs = _frequencies(text, "--range")
    if len(fs) != 2 or not 0 < fs[0] < fs[1]:
        raise UsageError(f"--range expects F_MIN,F_MAX with 0 < F_MIN < F_MAX, got '{text}'")
    return fs[0], fs[1]


def _load(args):
    """The netlist, once --plot is checked against it and its files."""
    plot = output_path(args.plot, "--plot", args, PLOT_SUFFIXES)
    nl = load(args)
    check_outputs(args, [("--plot", plot)], netlist_inputs(args, nl))
    return nl


def _analysis(args):
    from ..analyses.frequency import FrequencyAnalysis
    nl = _load(args)
    return FrequencyAnalysis(nl, parse_mode(getattr(args, "mode", None)), omit=getattr(args, "omit", None) or None)


def _emit(resp, args, kind: str) -> int:
    """Compute everything first, then print (nothing reaches stdout before an error)."""
    freqs = _frequencies(args.at)
    rng = _range(getattr(args, "range", None))
    if args.json:
        text = json.dumps(resp.to_json(freqs, symbolic=args.symbolic))
    elif args.latex:
        text = resp.latex()
    else:
        text = "\n".join(_summary(resp, freqs, rng))
    if args.plot:
        from ..io.plotting import plot_bode
        plot_bode(resp, args.plot, rng, freqs, dpi=args.dpi, decibels=args.db)
    print(text)
    return 0


def _summary(resp, freqs, rng) -> list[str]:
    lines = [f"{resp.description}" + (f" [{resp.unit}]" if resp.unit else "") + ":",
             f"  {resp.label}(s) = {resp.text()}"]
    try:
        num = resp.text("numeric")
    except RegshockError:
        return lines
    if resp.large:
        from ..analyses.frequency import EXPANDED_SYMBOLS
        if {str(x) for x in resp.nested().free_symbols} - {"s"}:      # named parameters
            lines.append(f"  bound: {num}")
        lines.append(f"  (nested form: the network has more than {EXPANDED_SYMBOLS} element values, so the "
                     f"expanded rational function, its poles and zeros are not formed; the numbers below "
                     f"come from the numeric solve)")
    else:
        lines.append(f"  bound: {num}")
        poles, zeros = resp.poles_hz(), resp.zeros_hz()
        lines.append(f"  poles [Hz]: {_fmt_roots(poles)}")
        lines.append(f"  zeros [Hz]: {_fmt_roots(zeros)}")
        from ..analyses.frequency_format import format_pole_zero_table, pole_zero_table
        table = pole_zero_table(resp)
        if table:
            lines.append("  poles and zeros (upper half plane; natural frequency and damping ratio):")
            lines += format_pole_zero_table(table)
    res, anti = resp.resonances_hz(rng), resp.antiresonances_hz(rng)
    lines.append(f"  resonances (peaks of |H|) [Hz]: {', '.join(f'{x:.6g}' for x in res) or 'none'}")
    lines.append(f"  anti-resonances (dips of |H|) [Hz]: {', '.join(f'{x:.6g}' for x in anti) or 'none'}")
    if freqs:
        import numpy as np
        vals = resp.evaluate(np.array(freqs))
        lines.append(f"  {'f [Hz]':>12} {'|H|':>14} {'phase [deg]':>12} {'re':>14} {'im':>14}")
        for f, h in zip(freqs, vals):
            lines.append(f"  {f:>12.6g} {abs(h):>14.6e} {math.degrees(np.angle(h)):>12.3f} {h.real:>14.6e} "
                         f"{h.imag:>14.6e}")
    return lines


def _fmt_roots(r) -> str:
    if not len(r):
        return "none"
    return ", ".join(f"{x.real:.6g}{x.imag:+.6g}j" if abs(x.imag) > 1e-12 * max(1.0, abs(x)) else f"{x.real:.6g}"
                     for x in r)


def cmd_mobility(args) -> int:
    fa = _analysis(args)
    return _emit(fa.mobility(args.port), args, "mobility")


def cmd_impedance(args) -> int:
    fa = _analysis(args)
    return _emit(fa.impedance(args.port), args, "impedance")


def cmd_transfer(args) -> int:
    fa = _analysis(args)
    return _emit(fa.transfer(args.input, args.output), args, "transfer")


def cmd_sir(args) -> int:
    from ..analyses.sir import SourceIsolatorReceiver
    nl = _load(args)
    sir = SourceIsolatorReceiver(nl, args.isolator, nodes=args.nodes, input=args.input,
                                 harvester=args.harvester, mode=parse_mode(args.mode), omit=args.omit or None)
    freqs = _frequencies(args.at)
    if args.plot:
        from ..io.plotting import plot_sir
        plot_sir(sir, args.plot, _range(args.range), args.amplitude, dpi=args.dpi)
    if args.json:
        print(json.dumps(sir.to_json(freqs, args.amplitude)))
        return 0
    print(sir.summary())
    for level in (10.0, 1.0, 0.1):
        xs = sir.crossover_hz(level)
        print(f"  |(Y_R+Y_I)/Y_S| = {level:g} at [Hz]: {', '.join(f'{x:.6g}' for x in xs) or 'never'}")
    if freqs:
        tab = sir.table(freqs, args.amplitude)
        keys = ["f_Hz", "|(Y_R+Y_I)/Y_S|", "|V_us/V_free|", "|F_I/F_b|", "|V_r/V_o|", "P_e [W]", "source"]
        print("  " + " ".join(f"{k:>16}" for k in keys))
        for i in range(len(freqs)):
            print("  " + " ".join(f"{tab[k][i]:>16}" if k == "source" else f"{tab[k][i]:>16.6g}" for k in keys))
    return 0


# --- registration ----------------------------------------------------------------------------------

def add_frequency_commands(subparsers) -> None:
    """Register mobility, impedance, transfer and sir on the `regshock` subparsers."""
    def common(p: argparse.ArgumentParser, bode: bool = True) -> None:
        add_file_arguments(p)
        p.add_argument("--mode", help="NAME=on|off,... for a switching network (default: each switch closed "
                                      "unless it drives a node another closed switch drives, or the network "
                                      "would be singular: for an MMR the engaged direct path)")
        p.add_argument("--omit", help="leave these elements out (opened), e.g. --omit inerter")
        p.add_argument("--at", metavar="F1,F2,...", help="frequencies [Hz] to evaluate at")
        p.add_argument("--json", action="store_true", help="print one JSON object")
        add_plot_arguments(p, "a plot")
        add_mkdir_argument(p)
        p.add_argument("--range", metavar="F_MIN,F_MAX", help="frequency range [Hz] of --plot")
        if bode:
            p.add_argument("--latex", action="store_true", help="print the LaTeX form only")
            p.add_argument("--db", action="store_true", help="--plot the magnitude in dB (20 log10 |H|, re 1 of "
                                                              "its unit) instead of |H| on a log axis")
            p.add_argument("--symbolic", action="store_true",
                           help="with --json, the expression in the netlist's parameters")

    m = subparsers.add_parser("mobility", help="driving-point mobility (across/flow) at a port")
    common(m)
    m.add_argument("--port", required=True, metavar="A,B", help="port nodes (B defaults to ground)")
    m.set_defaults(func=cmd_mobility)
    z = subparsers.add_parser("impedance", help="driving-point impedance (flow/across) at a port")
    common(z)
    z.add_argument("--port", required=True, metavar="A,B", help="port nodes (B defaults to ground)")
    z.set_defaults(func=cmd_impedance)
    t = subparsers.add_parser("transfer", help="transfer function from a source's waveform to a quantity")
    common(t)
    t.add_argument("--input", required=True, metavar="SOURCE", help="source element whose waveform drives")
    t.add_argument("--output", required=True, metavar="QUANTITY",
                   help="NODE, NODE.x, ELEMENT.flow or ELEMENT.across")
    t.set_defaults(func=cmd_transfer)
    s = subparsers.add_parser("sir", help="source-isolator-receiver analysis (thesis chapter 6)")
    common(s, bode=False)
    s.add_argument("--isolator", required=True, metavar="NAMES", help="isolator elements or macro")
    s.add_argument("--nodes", metavar="S,R", help="source and receiver junction nodes (default: inferred)")
    s.add_argument("--input", metavar="SOURCE", help="the driving source (default: the only one)")
    s.add_argument("--harvester", metavar="NAMES", help="harvesting damper(s) (default: the isolator's dampers)")
    s.add_argument("--amplitude", type=finite_positive, default=1.0, help="peak V_o for the harvested power (default 1)")
    s.set_defaults(func=cmd_sir)
