"""YAML netlist, format 1 (DESIGN section 7): parse, validate, build a Network.

Every error names the file, the line and the element, and says what would fix it. Values are
numbers, quantities with units ("25 mm") or expressions of parameters read by a safe parser.
"""
from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import sympy as sp

import regshock_net.components  # noqa: F401  (fills the element registry)
from ..core.cache import NetworkCache
from ..core.elements import GROUND, REGISTRY, Element, check_name
from ..core.laws import stored
from ..core.limits import time_window_problem
from ..core.errors import NetlistError, ParameterError, RegshockError
from ..core.network import ElementRecord, Network, Subcircuit
from ..core.quantities import ACCELERATION_WHATS, QUANTITY_WHATS, resolve_quantity
from ..core.units import (angle_units, check_expression_dimension, expression_dimension, format_dimension,
                          parse_quantity, quantity_dimension)
from ..symbolic.reduction import check_network
from .gravity_reader import apply_gravity, prepare_gravity
from .netlist_checks import check_parameter_names, check_size, check_subcircuits
from .analysis_entry import Analysis  # noqa: F401  (io.netlist.Analysis, as before)
from .netlist_context import Context, line_of, resolve_file, with_line
from .road_reader import apply_road, prepare_road
from .waveform_reader import read_waveform
from .yaml_reader import load_yaml, load_yaml_file

RESERVED = {"pi", "e", "s", "t", "sqrt", "sin", "cos", "tan", "exp", "log", "abs", GROUND}
TOP_KEYS = {"regshock", "name", "description", "parameters", "elements", "initial", "analyses",
            "subcircuits", "include", "outputs", "road", "gravity"}
ANALYSIS_TYPES = {"transient", "steady_state"}


@dataclass
class Netlist:
    """A loaded netlist: the network plus what the file asks to run."""
    network: Network
    analyses: list[Analysis]
    outputs: list[str]
    path: str
    parameters: dict[str, float] = field(default_factory=dict)
    # the parameters no value fixed at load time reads (no other parameter's expression, waveform,
    # road, initial value or analysis): they reach only element values, which a Model binds, so
    # ``Model(network, {name: value})`` is the netlist loaded with that value
    element_only: frozenset[str] = frozenset()
    # the other files read: include: and table file: paths, resolved (a command never writes over them)
    files: tuple[str, ...] = ()


def load_netlist(path: str | os.PathLike, overrides: Mapping[str, float | str] | None = None, *,
                 allow_outside: bool = False) -> Netlist:
    """Read a YAML netlist file; ``overrides`` replace parameter values (CLI ``--set``).
    ``include:`` and table ``file:`` paths are relative to the netlist's folder and must stay
    inside it unless ``allow_outside`` (CLI ``--allow-outside``)."""
    path = str(path)
    data = load_yaml_file(path)
    return build_netlist(data, path, overrides or {}, allow_outside)


def loads_netlist(text: str, overrides: Mapping[str, float | str] | None = None, path: str = "<string>", *,
                  allow_outside: bool = False) -> Netlist:
    """Read a YAML netlist from a string (files it names are relative to the working folder)."""
    return build_netlist(load_yaml(text, path), path, overrides or {}, allow_outside)


def build_netlist(data: Any, path: str, overrides: Mapping[str, float | str], allow_outside: bool = False,
                  cache: NetworkCache | None = None) -> Netlist:
    """The netlist of a parsed YAML document. ``overrides`` replace parameter values: a number
    is taken as SI exactly as given (a sweep point's value), text is read as ``--set`` reads it
    (a quantity whose unit must fit the parameter). `cache`: the network's (``Network.cache``),
    to share one between the networks of a study (default a new one)."""
    ctx = Context(path, overrides, allow_outside)
    if not isinstance(data, dict):
        raise ctx.error(NetlistError, "a netlist is a YAML mapping with 'regshock: 1' and 'elements:'", data)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ctx.error(NetlistError, f"unknown top-level key '{unknown[0]}'; allowed: {', '.join(sorted(TOP_KEYS))}",
                        data, unknown[0])
    if type(data.get("regshock")) is not int or data.get("regshock") != 1:
        raise ctx.error(NetlistError, "missing or unsupported format: start the file with 'regshock: 1'", data,
                        "regshock" if "regshock" in data else None)
    _read_parameters(ctx, data.get("parameters") or {}, data)
    for inc in _as_list(ctx, data.get("include") or [], "include", data):
        _include(ctx, inc, data)
    _read_subcircuits(ctx, data.get("subcircuits") or {}, data)
    _check_macro_cycles(ctx)
    net = Network(str(data.get("name") or Path(path).stem))
    net.cache = net.cache if cache is None else cache
    for name, value in ctx.values.items():
        net.set_parameter(name, value, checked=False)     # may feed waveforms and times alone
    elements = data.get("elements")
    if not isinstance(elements, list) or not elements:
        raise ctx.error(NetlistError, "'elements:' must be a non-empty list of elements", data, "elements")
    check_size(ctx, elements, data)
    gravity, elements = prepare_gravity(ctx, data, elements)
    road, elements = prepare_road(ctx, data, elements)
    for item in elements:
        el = build_element(ctx, item, scope="")
        try:
            net.add(el)
        except RegshockError as exc:
            raise exc.located(path, line_of(item)) from None
    _read_initial(ctx, net, data.get("initial") or {}, data)
    analyses = [_read_analysis(ctx, a) for a in _as_list(ctx, data.get("analyses") or [], "analyses", data)]
    outputs = [str(o) for o in _as_list(ctx, data.get("outputs") or [], "outputs", data)]
    _check_outputs(ctx, net, outputs, data)
    apply_gravity(ctx, gravity, net)
    check_values(net, path)
    apply_road(ctx, road, net)
    return Netlist(net, analyses, outputs, path, dict(ctx.values), frozenset(ctx.values) - ctx.read,
                   tuple(str(f) for f in ctx.files))


def check_values(net: Network, path: str, overrides: Mapping[str, float] | None = None) -> None:
    """The reader's checks of a network (node domains, values in range, topology) under its
    parameter values and `overrides`, the errors located as the reader locates them."""
    try:
        net.node_domains()
        check_network(net, net.environment(overrides))
    except RegshockError as exc:
        raise exc.located(path, element_line(net, exc.element)) from None


def element_line(net: Network, name: str | None) -> int | None:
    """The netlist line of an element, or of the top-level macro that holds it."""
    top = (name or "").split(".")[0]
    return next((el.line for el in net.elements.values() if name and el.name in (name, top)), None)


def _as_list(ctx: Context, value: Any, key: str, parent: Any) -> list:
    if not isinstance(value, list):
        raise ctx.error(NetlistError, f"'{key}:' must be a list", parent, key)
    return value


def _read_parameters(ctx: Context, params: Any, parent: Any) -> None:
    if not isinstance(params, dict):
        raise ctx.error(NetlistError, "'parameters:' must be a mapping of name: value", parent, "parameters")
    for name in ctx.overrides:
        if name not in params:
            close = difflib.get_close_matches(name, list(params), 1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise NetlistError(f"--set {name}: no such parameter in the netlist{hint}", file=ctx.path)
    for name in params:
        if str(name) in RESERVED or not str(name).isidentifier():
            raise ctx.error(NetlistError, f"'{name}' cannot be a parameter name (reserved or not an identifier)",
                            params, name)
    check_parameter_names(ctx, params)
    pending = [str(n) for n in params]
    while pending:                         # in any order: one that uses another waits for it
        waiting: dict[str, RegshockError] = {}
        for name in pending:
            try:
                _read_parameter(ctx, name, params[name], params)
            except RegshockError as exc:
                if getattr(exc, "undefined", None) not in pending or exc.undefined == name:
                    raise
                waiting[name] = exc
        if len(waiting) == len(pending):   # no progress: they use each other
            first = next(iter(waiting))
            raise ctx.error(NetlistError, f"parameters {' and '.join(sorted(waiting))} are defined through each "
                            f"other ({first} uses {waiting[first].undefined}); give one of them a value",
                            params, first)
        pending = list(waiting)


def _read_parameter(ctx: Context, name: str, value: Any, params: Any) -> None:
    ctx.dims[name] = _parameter_dimension(ctx, value, params, name)
    if angle_units(value):
        ctx.angular.add(name)
    if name in ctx.overrides:
        ctx.bind(name, _override(ctx, name, ctx.overrides[name]))
    else:
        ctx.bind(name, ctx.numeric(value, f"parameter {name}", None, params, name))
    ctx.symbols[name] = sp.Symbol(name)


def _override(ctx: Context, name: str, value: Any) -> float:
    """An overriding value: a number in SI, taken as it is (never printed and read back), or
    text (--set) whose unit must fit the dimension of the parameter it replaces."""
    if not isinstance(value, str):
        try:
            out = float(value)
        except (TypeError, ValueError):
            raise NetlistError(f"--set {name}: expected a number, got {value!r}", file=ctx.path) from None
        if not math.isfinite(out):
            raise NetlistError(f"--set {name}={value}: not a finite number", file=ctx.path)
        return out
    try:
        out = float(parse_quantity(value, {}, what=f"--set {name}"))
    except RegshockError as exc:
        raise exc.located(ctx.path) from None
    except (TypeError, ValueError):
        raise NetlistError(f"--set {name}={value}: not a number", file=ctx.path) from None
    given, expected = quantity_dimension(value), ctx.dims.get(name)
    if given is not None and expected is not None and given != expected:
        raise ParameterError(f"--set {name}={value}: has dimension {format_dimension(given)} but parameter "
                             f"{name} has {format_dimension(expected)}", file=ctx.path)
    if not math.isfinite(out):
        raise NetlistError(f"--set {name}={value}: not a finite number", file=ctx.path)
    return out


def _value_dimension(text: Any, expr: sp.Expr, dims: Mapping[str, object]):
    """Dimension of a value: from its unit, or from the dimensioned parameters it uses."""
    dim = quantity_dimension(text)
    if dim is not None or not isinstance(text, str):
        return dim
    return expression_dimension(expr, dims)


def _parameter_dimension(ctx: Context, value: Any, params: Any, name: str):
    """Dimension of a parameter: from its unit, or from the parameters its expression uses."""
    dim = quantity_dimension(value)
    if dim is not None or not isinstance(value, str):
        return dim
    try:
        with sp.evaluate(False):            # the tree alone gives the dimension; no simplification
            expr = parse_quantity(value, ctx.symbols, what=f"parameter {name}")
        return expression_dimension(expr, ctx.dims)
    except RegshockError as exc:
        raise exc.located(ctx.path, line_of(params, name)) from None


def _include(ctx: Context, inc: Any, parent: Any) -> None:
    target = resolve_file(ctx, inc, parent, "include", "include")
    try:
        data = load_yaml_file(target)
    except RegshockError as exc:
        raise exc.located(ctx.path, line_of(parent, "include")) from None
    if not isinstance(data, dict) or set(data) - {"regshock", "subcircuits", "parameters"}:
        raise ctx.error(NetlistError, f"include '{inc}' must hold 'subcircuits:' (and optionally parameters)",
                        parent, "include")
    sub = ctx.scoped(str(target))
    _read_subcircuits(sub, data.get("subcircuits") or {}, data)


def _read_subcircuits(ctx: Context, subs: Any, parent: Any) -> None:
    if not isinstance(subs, dict):
        raise ctx.error(NetlistError, "'subcircuits:' must map a name to {ports, parameters, elements}",
                        parent, "subcircuits")
    check_subcircuits(ctx, subs, ctx.values)
    for name, body in subs.items():
        name = str(name)
        if name in REGISTRY:
            raise ctx.error(NetlistError, f"subcircuit '{name}' would shadow the built-in type '{name}'", subs, name)
        if not isinstance(body, dict) or not isinstance(body.get("ports"), list) \
                or not isinstance(body.get("elements"), list):
            raise ctx.error(NetlistError, f"subcircuit '{name}' needs 'ports:' (list) and 'elements:' (list)",
                            subs, name)
        for port in body["ports"]:
            if str(port) == GROUND:
                raise ctx.error(NetlistError, f"subcircuit '{name}': a port cannot be named 'ground' (ground is "
                                f"shared by every domain); name the port and connect it to ground where used",
                                body, "ports")
            try:
                check_name(str(port), f"subcircuit '{name}' port")
            except RegshockError as exc:
                raise ctx.error(NetlistError, exc.message, body, "ports") from None
        if len(set(map(str, body["ports"]))) != len(body["ports"]):
            raise ctx.error(NetlistError, f"subcircuit '{name}': a port is listed twice", body, "ports")
        if not body["elements"]:
            raise ctx.error(NetlistError, f"subcircuit '{name}' has no elements", body, "elements")
        params = body.get("parameters") or {}
        if not isinstance(params, dict):
            raise ctx.error(NetlistError, f"subcircuit '{name}': 'parameters:' must be a mapping", body, "parameters")
        ctx.macros[name] = SubcircuitDef(name, [str(p) for p in body["ports"]], dict(params), body["elements"],
                                         ctx.path, line_of(subs, name))


def _check_macro_cycles(ctx: Context) -> None:
    """A subcircuit that uses itself, directly or through others, is an error naming the
    chain (it would expand forever)."""
    uses = {name: [str(e.get("type")) for e in d.elements if isinstance(e, dict) and str(e.get("type")) in ctx.macros]
            for name, d in ctx.macros.items()}
    state: dict[str, int] = {}
    for start in uses:
        stack = [(start, iter(uses[start]))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(nxt) == 1:
                chain = " -> ".join(path[path.index(nxt):] + [nxt])
                d = ctx.macros[nxt]
                raise NetlistError(f"subcircuit '{nxt}' uses itself ({chain}); a subcircuit cannot contain "
                                   f"itself", file=d.path, line=d.line)
            elif state.get(nxt) is None:
                state[nxt] = 1
                stack.append((nxt, iter(uses[nxt])))
                path.append(nxt)


# --- elements ------------------------------------------------------------------------------------

def build_element(ctx: Context, item: Any, scope: str, symbols: Mapping[str, sp.Expr] | None = None) -> Element:
    """One element (or macro use) from its YAML mapping."""
    if not isinstance(item, dict):
        raise ctx.error(NetlistError, "each element is a mapping {name, type, nodes, ...}", item)
    name = item.get("name")
    if name is None or name == "":
        raise ctx.error(NetlistError, "element without a 'name:'", item)
    try:
        check_name(name, "element name")
    except RegshockError as exc:
        raise ctx.error(NetlistError, exc.message, item, "name") from None
    name = f"{scope}{name}"
    typ = item.get("type")
    if typ is None:
        raise ctx.error(NetlistError, "missing 'type:'", item, element=name)
    typ = str(typ)
    nodes = item.get("nodes")
    if not isinstance(nodes, list) or not all(isinstance(n, (str, int)) for n in nodes):
        raise ctx.error(NetlistError, "'nodes:' must be a list of node names", item, "nodes", element=name)
    nodes = [str(n) for n in nodes]
    for n in nodes:
        try:
            check_name(n, "node name", scoped=bool(scope))
        except RegshockError as exc:
            raise ctx.error(NetlistError, exc.message, item, "nodes", element=name) from None
    syms = dict(ctx.symbols) if symbols is None else dict(symbols)
    fields = {k: v for k, v in item.items() if k not in ("name", "type", "nodes", "waveform")}
    if typ in ctx.macros:
        el = ctx.macros[typ].instantiate(ctx, name, nodes, fields, syms, item)
    elif typ in REGISTRY:
        cls = REGISTRY[typ]
        values = {}
        declared = {p.name: p for p in cls.params}
        for key, value in fields.items():
            if key not in declared:
                hint = difflib.get_close_matches(str(key), list(declared), 1)
                raise ctx.error(ParameterError, cls.refused_parameter(key) or f"{typ} has no parameter '{key}'"
                                f"{f' (did you mean {hint[0]!r}?)' if hint else ''}; it takes "
                                f"{', '.join(declared) or 'none'}", item, key, element=name)
            try:
                values[key] = parse_quantity(value, syms, unit=declared[key].unit, what=f"{typ} field {key}")
                if isinstance(value, str) and quantity_dimension(value) is None:
                    named = parse_quantity(value, {k: sp.Symbol(k) for k in syms}, what=f"{typ} field {key}")
                    check_expression_dimension(named, ctx.dims, declared[key].unit, value, f"{typ} field {key}")
            except RegshockError as exc:
                exc.element = exc.element or name
                raise exc.located(ctx.path, line_of(item, key)) from None
        waveform = None
        if "waveform" in item:
            if not cls.has_waveform:
                raise ctx.error(ParameterError, f"{typ} takes no waveform", item, "waveform", element=name)
            waveform = read_waveform(ctx, item["waveform"], name, syms, cls.waveform_unit)
        try:
            el = cls(name, nodes, waveform=waveform, **values)
        except RegshockError as exc:
            raise exc.located(ctx.path, line_of(item)) from None
    else:
        close = difflib.get_close_matches(typ, list(REGISTRY) + list(ctx.macros), 1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; known types: {', '.join(sorted(REGISTRY))}"
        raise ctx.error(NetlistError, f"unknown element type '{typ}'{hint}", item, "type", element=name)
    el.line = line_of(item)
    return el


_STORE_UNITS = {("translational", "across"): "m/s", ("rotational", "across"): "rad/s",
                ("electrical", "across"): "V", ("translational", "flow"): "N",
                ("rotational", "flow"): "N*m", ("electrical", "flow"): "A"}


def _read_initial(ctx: Context, net: Network, initial: Any, parent: Any) -> None:
    """initial: {ELEMENT: value}: the across of an inerter, mass, inertia or capacitor, the
    flow of a spring or inductor, in that quantity's unit."""
    if not isinstance(initial, dict):
        raise ctx.error(NetlistError, "'initial:' must map an element name to its initial value", parent, "initial")
    elements = {e.name: e for e in net.flat_elements()}
    env = net.environment()
    for name, value in initial.items():
        el = elements.get(str(name))
        if el is None:
            raise ctx.error(NetlistError, f"initial value for unknown element '{name}'", initial, name)
        try:
            numeric = el.validate(env)
            stores = [b for b in el.branches(el.modes()[0] if el.switching else None, numeric)[0]
                      if stored(b)]
        except RegshockError:
            stores = []
        if len(stores) != 1:
            raise ctx.error(NetlistError, f"'{name}' stores no energy of its own: an initial value can only be given "
                            f"to an inerter, mass, inertia, capacitor, spring or inductor", initial, name, element=el.name)
        unit = _STORE_UNITS.get((el.domains[0], stored(stores[0])))
        number = ctx.numeric(value, f"initial value of '{name}'", unit, initial, name)
        try:
            net.set_initial(str(name), number)
        except RegshockError as exc:
            raise exc.located(ctx.path, line_of(initial, name)) from None


def _check_outputs(ctx: Context, net: Network, outputs: list[str], parent: Any) -> None:
    """Each output names a node (NODE, NODE.x, NODE.a) or an element quantity."""
    nodes = set(net.nodes())
    elements = {e.name for e in net.flat_elements()} | set(net.macro_members())
    for name in outputs:
        if resolve_quantity(name, nodes, elements, whats=QUANTITY_WHATS + ACCELERATION_WHATS) is None:
            raise ctx.error(NetlistError, f"output '{name}' names no quantity; use NODE, NODE.x, NODE.a, ELEMENT.flow, "
                            f"ELEMENT.across, ELEMENT.power or ELEMENT.stored", parent, "outputs")


def _read_analysis(ctx: Context, item: Any) -> Analysis:
    if not isinstance(item, dict) or item.get("type") not in ANALYSIS_TYPES:
        raise ctx.error(NetlistError, f"each analysis needs 'type:' {' or '.join(sorted(ANALYSIS_TYPES))}", item)
    allowed = {"transient": {"type", "t_end", "average_from", "points"},
               "steady_state": {"type", "periods", "points"}}[item["type"]]
    extra = sorted(set(item) - allowed)
    if extra:
        raise ctx.error(NetlistError, f"a {item['type']} analysis has no field '{extra[0]}' (fields: "
                        f"{', '.join(sorted(allowed - {'type'}))})", item, extra[0])
    get = lambda k, unit=None: ctx.numeric(item[k], f"analysis {k}", unit, item, k) if k in item else None  # noqa

    def count(key: str, lo: int, hi: int) -> int | None:
        value = get(key)
        if value is not None and not (value == int(value) and lo <= value <= hi):
            raise ctx.error(NetlistError, f"analysis {key} must be a whole number from {lo} to {hi}, got {value:g}",
                            item, key)
        return None if value is None else int(value)
    a = Analysis(str(item["type"]), get("t_end", "s"), get("average_from", "s"), count("points", 2, 10_000_000),
                 count("periods", 1, 100_000), line_of(item))
    if a.type == "transient" and a.t_end is None:
        raise ctx.error(NetlistError, "a transient analysis needs 't_end:'", item)
    problem = time_window_problem(a.t_end) if a.t_end is not None else None
    if problem:
        raise ctx.error(NetlistError, problem, item, "t_end")
    problem = time_window_problem(a.t_end, a.average_from) if a.t_end is not None else None
    if problem:
        raise ctx.error(NetlistError, problem, item, "average_from")
    if a.periods is not None and a.periods < 1:
        raise ctx.error(NetlistError, "periods must be at least 1", item, "periods")
    return a


# --- user macros --------------------------------------------------------------------------------

@dataclass
class SubcircuitDef:
    """A macro defined in YAML: ports, parameters with defaults, elements. ``instantiate``
    reads one use into a core ``Subcircuit`` of records, at load time."""
    name: str
    ports: list[str]
    parameters: dict[str, Any]
    elements: list
    path: str
    line: int | None

    def instantiate(self, ctx: Context, name: str, nodes: list[str], fields: dict, outer: Mapping[str, sp.Expr],
                    item: Any) -> Subcircuit:
        if len(nodes) != len(self.ports):
            raise ctx.error(NetlistError, f"subcircuit {self.name} has ports [{', '.join(self.ports)}]; "
                            f"got {len(nodes)} nodes", item, "nodes", element=name)
        extra = sorted(set(fields) - set(self.parameters))
        if extra:
            raise ctx.error(ParameterError, f"subcircuit {self.name} has no parameter '{extra[0]}' "
                            f"(it takes {', '.join(self.parameters) or 'none'})", item, extra[0], element=name)
        inner: dict[str, sp.Expr] = {}
        dims: dict[str, object] = {}
        for p, default in self.parameters.items():
            src, obj, syms = (fields[p], item, outer) if p in fields else (default, self.parameters, {**outer, **inner})
            if src is None:
                raise ctx.error(ParameterError, f"subcircuit {self.name} needs parameter '{p}'", item, element=name)
            what = f"subcircuit {self.name} parameter {p}"
            try:
                inner[str(p)] = parse_quantity(src, syms, what=what)
                dims[str(p)] = _value_dimension(src, inner[str(p)], {**ctx.dims, **dims})
                declared = quantity_dimension(default)
                if p in fields and declared is not None and dims[str(p)] is not None and dims[str(p)] != declared:
                    raise ParameterError(f"{what}: '{src}' has dimension {format_dimension(dims[str(p)])} but the "
                                         f"subcircuit declares {default} ({format_dimension(declared)})")
            except RegshockError as exc:
                exc.element = exc.element or name
                raise exc.located(ctx.path, line_of(obj, p)) from None
        return Subcircuit(name, nodes, self.ports, self._records(ctx, name, nodes, {**outer, **inner}, dims))

    def _records(self, ctx: Context, name: str, nodes: list[str], symbols: Mapping[str, sp.Expr],
                 dims: Mapping[str, object]) -> list[ElementRecord]:
        """The body of one use, checked and read once: each item built in the subcircuit's file
        and scope (ports mapped, values in the user parameters), kept as a record."""
        port_map = dict(zip(self.ports, nodes))
        sub = ctx.scoped(self.path, symbols, dims)
        out = []
        for item in self.elements:
            if isinstance(item, dict) and isinstance(item.get("nodes"), list):
                for n in item["nodes"]:
                    try:
                        check_name(str(n) if isinstance(n, int) else n, "node name")
                    except RegshockError as exc:
                        raise NetlistError(exc.message, file=self.path, line=line_of(item)) from None
                mapped = [port_map.get(str(n), n if str(n) == GROUND else f"{name}.{n}") for n in item["nodes"]]
                item = with_line({**item, "nodes": mapped}, item)
            out.append(ElementRecord.of(build_element(sub, item, scope=f"{name}.", symbols=symbols)))
        return out


SubcircuitMacro = Subcircuit     # the name this class had when it lived here (core.network.Subcircuit)
