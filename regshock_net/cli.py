"""The `regshock` command line (DESIGN section 8).

Exit codes: 0 success, 1 model or simulation error, 2 usage error. Errors print one line;
``--debug`` shows the traceback. Output files are written atomically, only on success.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Sequence

from .errors import RegshockError


def _overrides(pairs: Sequence[str] | None) -> dict[str, float]:
    from .units import to_si
    out = {}
    for pair in pairs or []:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip():
            raise _Usage(f"--set expects name=value, got '{pair}'")
        try:
            out[name.strip()] = float(to_si(value.strip()))
        except RegshockError as exc:
            raise _Usage(f"--set {pair}: {exc.message}") from None
    return out


def _time(text: str | None, flag: str) -> float | None:
    if text is None:
        return None
    from .units import to_si
    try:
        return float(to_si(text, "s"))
    except RegshockError as exc:
        raise _Usage(f"{flag} {text}: {exc.message}") from None


def _mode(text: str | None) -> dict[str, str] | None:
    if not text:
        return None
    out = {}
    for part in text.split(","):
        name, sep, state = part.partition("=")
        if not sep:
            raise _Usage(f"--mode expects NAME=state,..., got '{part}'")
        out[name.strip()] = state.strip()
    return out


class _Usage(Exception):
    """A command-line usage error (exit 2)."""


def _load(args):
    from .netlist import load_netlist
    return load_netlist(args.file, _overrides(getattr(args, "set", None)))


# --- commands --------------------------------------------------------------------------------------

def cmd_check(args) -> int:
    from .model import Model
    nl = _load(args)
    net = nl.network
    model = Model(net)
    doms = net.node_domains()
    print(f"{net.name}: ok")
    print(f"  nodes ({len(doms)}): " + ", ".join(f"{n} [{d}]" for n, d in doms.items()))
    types: dict[str, int] = {}
    for el in net.flat_elements():
        types[el.type_name] = types.get(el.type_name, 0) + 1
    print(f"  elements ({len(net.flat_elements())}): " + ", ".join(f"{k} x{v}" if v > 1 else k
                                                               for k, v in types.items()))
    if model.switches:
        n_modes = math.prod(len(s.modes()) for s in model.switches)
        print(f"  switches ({len(model.switches)}): " + ", ".join(
            f"{s.name} [{'/'.join(s.modes())}]" for s in model.switches) + f"; {n_modes} mode combinations")
    else:
        print("  switches: none (one linear mode)")
    from .simulation import initial_stores
    key = model.logic.initial_mode(initial_stores(model), model.exo.state_at(0.0))
    sysm = model.system(key)
    label = ", ".join(f"{k}={v}" for k, v in key) if key else "linear"
    print(f"  initial mode ({label}): {sysm.n_states} state(s) "
          f"({', '.join(sysm.state_names()) or 'none'})")
    if nl.analyses:
        print("  analyses: " + ", ".join(a.type for a in nl.analyses))
    return 0


def cmd_simulate(args) -> int:
    from .analysis import simulate, steady_state
    from .errors import NetlistError
    from .model import Model
    nl = _load(args)
    analysis = nl.analyses[0] if nl.analyses else None
    t_end = _time(args.t_end, "--t-end")
    average_from = _time(args.average_from, "--average-from")
    model = Model(nl.network)
    periodic = model.exo.period() not in (None, float("inf"))
    wants_steady = analysis.type == "steady_state" if analysis else periodic
    if wants_steady and t_end is None:
        result = steady_state(model, periods=(analysis.periods if analysis else None) or 1, points=args.points)
    else:
        t_end = t_end if t_end is not None else (analysis.t_end if analysis else None)
        if t_end is None:
            raise NetlistError("no analysis in the netlist and the inputs are not periodic; give --t-end "
                               "or add 'analyses: [{type: transient, t_end: ...}]'", file=args.file)
        if average_from is None and analysis is not None and args.t_end is None:
            average_from = analysis.average_from
        if average_from is not None and average_from >= t_end:
            raise _Usage(f"--average-from {average_from:g} must be before t_end {t_end:g}")
        result = simulate(model, t_end, average_from=average_from, points=args.points)
    names = nl.outputs or None
    if args.out:
        result.write_csv(args.out, names)
    if args.plot:
        from .plotting import plot_series
        plot_series(result, args.plot, names)
    if args.json:
        print(json.dumps(result.to_json(), indent=None, default=float))
    else:
        _print_summary(result)
    return 0


def _print_summary(result) -> None:
    w = result.window
    print(f"{result.model.network.name}: {result.analysis}, t_end = {result.t_end:g} s, "
          f"window [{w.t0:g}, {w.t1:g}] s")
    print(f"  {'element':<28} {'mean power [W]':>16} {'energy [J]':>16}")
    for name, e in result.element_energies().items():
        print(f"  {name:<28} {e / (w.t1 - w.t0):>16.8g} {e:>16.8g}")
    if result.model.switches:
        for name, s in result.switch_summary().items():
            print(f"  switch {name}: {s['events']} events, on {100 * s['on_fraction']:.2f} % of the window")
    print(f"  energy balance residual: {result.energy_balance_residual:.3e}")
    scale = max((abs(e) for e in result.element_energies().values()), default=0.0)
    if abs(result.initial_jump_energy) > 1e-9 * scale:       # not rounding noise
        print(f"  initial jump energy: {result.initial_jump_energy:.6g} J")


def cmd_equations(args) -> int:
    from .equations import state_equations
    nl = _load(args)
    eqs = state_equations(nl.network, _mode(args.mode))
    print(eqs.latex() if args.latex else str(eqs))
    return 0


# --- parser ------------------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="regshock", description="Regenerative shock absorber networks: "
                                "check, simulate, state equations, impedance and mobility.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp_):
        sp_.add_argument("file", help="YAML netlist")
        sp_.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
        sp_.add_argument("--debug", action="store_true", help="show tracebacks")

    c = sub.add_parser("check", help="validate a netlist and summarise it")
    common(c)
    c.set_defaults(func=cmd_check)
    s = sub.add_parser("simulate", help="run the first transient or steady_state analysis")
    common(s)
    s.add_argument("--t-end", help="end time (e.g. 10 or '10 s')")
    s.add_argument("--average-from", help="start of the averaging window")
    s.add_argument("--out", help="write the time series to this CSV file")
    s.add_argument("--plot", help="write a PNG plot of the time series")
    s.add_argument("--json", action="store_true", help="print the results as one JSON object")
    s.add_argument("--points", type=int, default=2001, help="output samples (default 2001)")
    s.set_defaults(func=cmd_simulate)
    e = sub.add_parser("equations", help="print the state equations of a mode")
    common(e)
    e.add_argument("--mode", help="NAME=state,... (default: the mode a run starts in; switches not "
                                  "named take their first state)")
    e.add_argument("--latex", action="store_true", help="print LaTeX")
    e.set_defaults(func=cmd_equations)
    try:
        from .cli_frequency import add_frequency_commands
    except ImportError:
        add_frequency_commands = None
    if add_frequency_commands is not None:
        add_frequency_commands(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except _Usage as exc:
        print(f"regshock {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RegshockError as exc:
        if args.debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 1
    except BrokenPipeError:            # output piped into `head`: not an error of ours
        sys.stderr.close()
        return 0
    except Exception as exc:   # an engine bug: still one line, but say so
        if args.debug:
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (please report; --debug shows the traceback)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
