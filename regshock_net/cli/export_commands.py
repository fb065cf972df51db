"""The export and draw commands of `regshock` (issue 24): the network for another tool.

    regshock export FILE --to spice|modelica [--out PATH] [--t-end T] [--average-from T0] [--set k=v]...
    regshock export FILE --to fmu --out model.fmu [--set k=v]...
    regshock draw FILE --out net.svg|pdf|png [--expand] [--set k=v]...

`--to spice` writes an ngspice deck (``io.export_spice``) that prints `NAME.mean_power = VALUE`
lines; `--to modelica` a Modelica model on the standard library (``io.export_modelica``).
`--to fmu` an FMI 2.0 co-simulation FMU whose doStep runs the exact engine (``io.export_fmu``,
pythonfmu: the [fmu] extra). Without --out the text goes to stdout (an FMU needs --out). A steady-state netlist is run from its consistent start
until its slowest transient has decayed and averaged over the last period; --t-end and
--average-from choose the window instead. An element the format cannot express is refused by
name (exit 1).
"""
from __future__ import annotations

import sys

from .common import UsageError, add_file_arguments, add_mkdir_argument, check_outputs, load, netlist_inputs, \
    output_path, parse_time

FORMATS = {"spice": (".cir", ".sp", ".spice", ".net"), "modelica": (".mo",), "fmu": (".fmu",)}


def cmd_export(args) -> int:
    out = output_path(args.out, "--out", args, FORMATS[args.to])
    if args.to == "fmu":
        return _export_fmu(args, out)
    t_end = parse_time(args.t_end, "--t-end")
    average_from = parse_time(args.average_from, "--average-from")
    if average_from is not None and t_end is None:
        raise UsageError("--average-from goes with --t-end")
    nl = load(args)
    check_outputs(args, [("--out", out)], netlist_inputs(args, nl))
    text = export_text(nl, args.to, t_end, average_from, args.file)
    if out:
        from ..io.files import atomic_output
        with atomic_output(out) as tmp:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(text)
        print(f"{nl.network.name}: {args.to} written to {out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def _export_fmu(args, out: str | None) -> int:
    if out is None:
        raise UsageError("--to fmu writes a zip archive: give --out model.fmu")
    if args.t_end is not None or args.average_from is not None:
        raise UsageError("--t-end and --average-from choose a foreign tool's run; an FMU's master chooses its own")
    nl = load(args)
    check_outputs(args, [("--out", out)], netlist_inputs(args, nl))
    from ..io.export_fmu import write_fmu
    from ..io.files import atomic_output
    from .common import parse_overrides
    with atomic_output(out, ".fmu") as tmp:
        ident = write_fmu(nl, tmp, parse_overrides(args.set))
    print(f"{nl.network.name}: FMU {ident} (FMI 2.0 co-simulation) written to {out}", file=sys.stderr)
    return 0


def export_text(nl, to: str, t_end: float | None, average_from: float | None, source: str) -> str:
    """The text of one export format of a loaded netlist."""
    from ..io.export_common import export_view
    view = export_view(nl, t_end, average_from)
    if to == "spice":
        from ..io.export_spice import spice_deck
        return spice_deck(view, source)
    from ..io.export_modelica import modelica_model
    return modelica_model(view, source)


def cmd_draw(args) -> int:
    from ..io.draw import DRAW_SUFFIXES, draw
    out = output_path(args.out, "--out", args, DRAW_SUFFIXES)
    nl = load(args)
    check_outputs(args, [("--out", out)], netlist_inputs(args, nl))
    from ..io.files import atomic_output
    import os
    with atomic_output(out, os.path.splitext(out)[1]) as tmp:
        count = draw(nl.network, nl.network.environment(), tmp, expand=args.expand)
    print(f"{nl.network.name}: {count} elements drawn to {out}", file=sys.stderr)
    return 0


def add_export_commands(sub) -> None:
    """Register export and draw on the `regshock` subparsers."""
    e = sub.add_parser("export", help="write the network for another tool (ngspice deck, Modelica model, FMU)")
    add_file_arguments(e)
    e.add_argument("--to", required=True, choices=list(FORMATS), help="the format to write")
    e.add_argument("--out", help="the file to write (.cir for spice, .mo for modelica, .fmu for fmu); default: "
                                 "stdout (not for fmu)")
    e.add_argument("--t-end", help="end of the run (default: the netlist's transient, or enough whole periods "
                                   "for its steady state)")
    e.add_argument("--average-from", help="start of the averaging window (with --t-end)")
    add_mkdir_argument(e)
    e.set_defaults(func=cmd_export)
    d = sub.add_parser("draw", help="draw the network's schematic (needs schemdraw: the [draw] extra)")
    add_file_arguments(d)
    d.add_argument("--out", required=True, help="the drawing to write (.svg, .pdf or .png)")
    d.add_argument("--expand", action="store_true", help="draw the members of macros instead of boxes")
    add_mkdir_argument(d)
    d.set_defaults(func=cmd_draw)
