"""The ride comfort command of `regshock` (issue 11):

    regshock comfort FILE --node body [--element suspension] [--tyre tyre] [--stroke 0.1]
                     [--static-load N]
                     [--set k=v]... [--t-end T] [--average-from T0] [--json]

It runs the netlist's first analysis as `simulate` does (a steady state for periodic inputs
unless --t-end asks for a transient) and prints, over its window, the node's acceleration RMS
and peak, the ISO 2631-1 weighted RMS (Wk, Wd) with the comfort band beside it, the VDV, the
jerk RMS and peak over the smooth parts and the largest acceleration step at an event; with
--element the travel of that element (against --stroke, flagged when exceeded), with --tyre
the dynamic load of that element (with --static-load, for a linear tyre, flagged where it
would pull the wheel down); for every tyre_contact (or the --tyre one) the dynamic load
coefficient, the time in flight and the lift-offs; for every end stop and backlash the contacts,
the peak force and the node's peak acceleration in contact. --json prints the report as one
JSON object (sections "tyres" and "stops").
"""
from __future__ import annotations

import json
import math

from .common import UsageError, add_file_arguments, fraction_bar, load, run_first_analysis


def _stroke(text: str | None, unit: str | None) -> float | None:
    """--stroke as a number in the travel's SI unit (m, or rad for a rotational element)."""
    if text is None:
        return None
    if unit is None:
        raise UsageError("--stroke needs --element: the stroke limits that element's travel")
    from ..core.errors import RegshockError
    from ..core.units import to_si
    try:
        value = float(to_si(text, unit))
    except RegshockError as exc:
        raise UsageError(f"--stroke {text}: {exc.message}") from None
    if not 0 < value < math.inf:
        raise UsageError(f"--stroke {text}: the stroke must be a length > 0")
    return value


def _static_load(text: str | None, tyre: str | None, model) -> float | None:
    """--static-load as a force in N, for a linear --tyre (a tyre_contact has its preload)."""
    if text is None:
        return None
    from ..analyses.contact_metrics import TYRE_TYPES, contacts
    if tyre is None or tyre in contacts(model, TYRE_TYPES):
        raise UsageError("--static-load needs --tyre naming a linear tyre (a spring); a tyre_contact's "
                         "static load is its preload")
    from ..core.errors import RegshockError
    from ..core.units import to_si
    try:
        value = float(to_si(text, "N"))
    except RegshockError as exc:
        raise UsageError(f"--static-load {text}: {exc.message}") from None
    if not 0 < value < math.inf:
        raise UsageError(f"--static-load {text}: the static load must be a force > 0")
    return value


def cmd_comfort(args) -> int:
    from ..analyses.comfort import check_subjects, comfort_report
    from ..sim.model import Model
    nl = load(args)
    model = Model(nl.network)
    units = check_subjects(model, args.node, args.element, args.tyre)      # before the run
    stroke = _stroke(args.stroke, units["element"]["travel"] if "element" in units else None)
    static_load = _static_load(args.static_load, args.tyre, model)
    result = run_first_analysis(args, nl, model)
    with fraction_bar(f"{nl.network.name}: comfort") as progress:         # the report after the run
        report = comfort_report(result, args.node, args.element, args.tyre, stroke, static_load, progress,
                                args.axis)
    from ..analyses.road_statistics import weighted_intervals
    intervals = weighted_intervals(result, args.node) if report.wk_rms is not None else {}
    if args.json:
        doc = report.to_json()
        doc.update({f"{w.lower()}_rms_ci95": v for w, v in intervals.items()})
        print(json.dumps(doc, default=float))
    else:
        lines = _lines(report)
        lines += [f"  {'95 % interval ' + w + ' (road)':<34} [{lo:.6g}, {hi:.6g}] {report.units['accel']}"
                  for w, (lo, hi) in intervals.items()]
        print("\n".join(lines))
    return 0


def _value(v: float | None, unit: str) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.8g} {unit}"


def _lines(rep) -> list[str]:
    """The report as text: one metric a line, with its unit (and the comfort band)."""
    u = rep.units
    out = [f"{rep.model}: {rep.analysis}, window [{rep.window[0]:g}, {rep.window[1]:g}] s, node {rep.node}"]
    row = lambda label, text: out.append(f"  {label:<34} {text}")  # noqa: E731
    row("acceleration RMS", _value(rep.accel_rms, u["accel"]))
    row("acceleration peak", _value(rep.accel_peak, u["accel"]))
    if rep.wk_rms is not None:
        row("weighted RMS Wk (ISO 2631-1)", f"{_value(rep.wk_rms, u['accel'])}   {rep.wk_band or ''}".rstrip())
        row("weighted RMS Wd (ISO 2631-1)", f"{_value(rep.wd_rms, u['accel'])}   {rep.wd_band or ''}".rstrip())
        row("VDV (Wk)", _value(rep.vdv, u["vdv"]))
    else:
        row("weighted RMS (ISO 2631-1)", "n/a (the weightings apply to a translational node)")
    row("jerk RMS (smooth parts)", _value(rep.jerk_rms, u["jerk"]))
    row("jerk peak (smooth parts)", _value(rep.jerk_peak, u["jerk"]))
    step = _value(rep.accel_step, u["accel"])
    if rep.accel_step_time is not None:
        step += f" at t = {rep.accel_step_time:.8g} s"
    elif rep.accel_step == 0:
        step += " (no event in the window)"
    row("largest acceleration step", step)
    if rep.element is not None:
        row(f"travel RMS ({rep.element})", _value(rep.travel_rms, u["travel"]))
        peak = _value(rep.travel_peak, u["travel"])
        if rep.stroke is not None:
            verdict = "EXCEEDS" if rep.stroke_exceeded else "within"
            peak += f"   {verdict} the stroke limit {rep.stroke:g} {u['travel']}"
        row(f"travel peak ({rep.element})", peak)
    if rep.tyre is not None:
        row(f"dynamic load RMS ({rep.tyre})", _value(rep.load_rms, u["load"]))
        row(f"dynamic load peak ({rep.tyre})", _value(rep.load_peak, u["load"]))
        if rep.static_load is not None:
            row(f"lowest dynamic load ({rep.tyre})", f"{_value(rep.tyre_min_load, u['load'])}   static load "
                f"{rep.static_load:g} {u['load']}")
            if rep.tyre_pulls:
                out.append(f"  WARNING: the tyre would pull the wheel down (dynamic load below -static load at "
                           f"t = {rep.tyre_pull_time:.8g} s): use tyre_contact")
    for name, m in rep.tyres.items():
        times = m["lift_off_times"]
        first = f", the first at t = {times[0]:.8g} s" if times else ""
        row(f"static load ({name})", _value(m["static_load"], "N"))
        row(f"dynamic load RMS ({name})", _value(m["dynamic_load_rms"], "N"))
        row(f"dynamic load coefficient ({name})", _value(m["dlc"], "").rstrip())
        row(f"time in flight ({name})", f"{_value(m['flight_time'], 's')} ({m['flight_fraction']:.6g} of the "
            f"window)")
        row(f"lift-offs ({name})", f"{m['lift_offs']}{first}")
    for name, m in rep.stops.items():
        row(f"contacts ({name})", f"{m['contacts']}, closed {_value(m['contact_time'], 's')}")
        force = _value(m["peak_force"], m["force_unit"])
        if m["peak_force_time"] is not None:
            force += f" at t = {m['peak_force_time']:.8g} s"
        row(f"peak force ({name})", force)
        if m["peak_decel"] is not None:
            decel = _value(m["peak_decel"], u["accel"])
            if m["peak_decel_time"] is not None:
                decel += f" at t = {m['peak_decel_time']:.8g} s"
            row(f"peak |accel| in contact ({name})", decel)
    return out


def add_comfort_commands(sub) -> None:
    """Register `comfort` on the `regshock` subparsers."""
    c = sub.add_parser("comfort", help="ride comfort: acceleration, ISO 2631-1 weighted RMS and band, VDV, "
                                       "jerk, travel and tyre load")
    add_file_arguments(c)
    c.add_argument("--node", required=True, help="the body node (its acceleration is assessed)")
    c.add_argument("--axis", choices=["vertical", "horizontal"], default="vertical",
                   help="the direction the node moves in: the comfort band is given beside Wk for vertical "
                        "(default), beside Wd for horizontal")
    c.add_argument("--element", help="a two-terminal element whose travel is reported (the suspension)")
    c.add_argument("--tyre", help="an element whose flow is the dynamic load (the tyre spring)")
    c.add_argument("--stroke", help="allowed |travel| of --element from its unstressed position "
                                    "(e.g. 0.1 or '100 mm'); a peak beyond it is flagged")
    c.add_argument("--static-load", help="static load of a linear --tyre (a spring), e.g. '2.8 kN': a dynamic "
                                         "load below -static load is flagged (use tyre_contact)")
    c.add_argument("--t-end", help="end time of a transient (e.g. 10 or '10 s')")
    c.add_argument("--average-from", help="start of the window of a transient")
    c.add_argument("--json", action="store_true", help="print the report as one JSON object")
    c.set_defaults(func=cmd_comfort)
