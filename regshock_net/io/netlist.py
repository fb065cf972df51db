"""YAML netlist, format 1 (DESIGN section 7): parse, validate, build a Network.

Every error names the file, the line and the element, and says what would fix it. Values are
numbers, quantities with units ("25 mm") or expressions of parameters read by a safe parser.
"""
from __future__ import annotations

import difflib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import sympy as sp

import regshock_net.components  # noqa: F401  (fills the element registry)
from ..core import waveforms as wf
from ..core.elements import GROUND, REGISTRY, Element
from ..core.errors import NetlistError, ParameterError, RegshockError
from ..core.network import Macro, Network
from ..core.units import check_expression_dimension, expression_dimension, parse_quantity, quantity_dimension
from ..symbolic.reduction import check_network
from .yaml_reader import LineDict, load_yaml, load_yaml_file

RESERVED = {"pi", "e", "s", "t", "sqrt", "sin", "cos", "tan", "exp", "log", "abs", GROUND}
TOP_KEYS = {"regshock", "name", "description", "parameters", "elements", "initial", "analyses",
            "subcircuits", "include", "outputs"}
ANALYSIS_TYPES = {"transient", "steady_state"}


@dataclass
class Analysis:
    """One entry of ``analyses:`` with its times resolved to seconds."""
    type: str
    t_end: float | None = None
    average_from: float | None = None
    points: int | None = None
    periods: int | None = None
    line: int | None = None


@dataclass
class Netlist:
    """A loaded netlist: the network plus what the file asks to run."""
    network: Network
    analyses: list[Analysis]
    outputs: list[str]
    path: str
    parameters: dict[str, float] = field(default_factory=dict)


def _line(obj: Any, key: str | None = None) -> int | None:
    if isinstance(obj, LineDict):
        return obj.line_of(key) if key is not None else obj.line
    return getattr(obj, "line", None)


class _Context:
    """Parameter symbols and values, and the file being read (for messages)."""

    def __init__(self, path: str, overrides: Mapping[str, float]):
        self.path = path
        self.overrides = dict(overrides)
        self.symbols: dict[str, sp.Expr] = {}
        self.values: dict[str, float] = {}
        self.macros: dict[str, "SubcircuitDef"] = {}
        self.dims: dict[str, object] = {}       # parameter -> pint dimensionality (None: no units)

    def error(self, cls, message: str, obj: Any = None, key: str | None = None, element: str | None = None):
        return cls(message, file=self.path, line=_line(obj, key), element=element)

    def numeric(self, value: Any, what: str, unit: str | None = None, obj: Any = None,
                key: str | None = None) -> float:
        """A value with every parameter bound: a float."""
        try:
            expr = parse_quantity(value, {k: sp.Float(v) for k, v in self.values.items()}, unit=unit, what=what)
            out = float(expr)
        except RegshockError as exc:
            raise exc.located(self.path, _line(obj, key)) from None
        except (TypeError, ValueError):
            raise self.error(NetlistError, f"{what}: '{value}' does not evaluate to a number", obj, key) from None
        return out

    def symbolic(self, value: Any, what: str, unit: str | None, obj: Any, key: str) -> sp.Expr:
        """A value kept in terms of the parameter symbols (numbers stay numbers)."""
        try:
            return parse_quantity(value, self.symbols, unit=unit, what=what)
        except RegshockError as exc:
            raise exc.located(self.path, _line(obj, key)) from None


def load_netlist(path: str | os.PathLike, overrides: Mapping[str, float] | None = None) -> Netlist:
    """Read a YAML netlist file; ``overrides`` replace parameter values (CLI ``--set``)."""
    path = str(path)
    data = load_yaml_file(path)
    return build_netlist(data, path, overrides or {})


def loads_netlist(text: str, overrides: Mapping[str, float] | None = None, path: str = "<string>") -> Netlist:
    """Read a YAML netlist from a string."""
    return build_netlist(load_yaml(text, path), path, overrides or {})


def build_netlist(data: Any, path: str, overrides: Mapping[str, float]) -> Netlist:
    ctx = _Context(path, overrides)
    if not isinstance(data, dict):
        raise ctx.error(NetlistError, "a netlist is a YAML mapping with 'regshock: 1' and 'elements:'", data)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ctx.error(NetlistError, f"unknown top-level key '{unknown[0]}'; allowed: {', '.join(sorted(TOP_KEYS))}",
                        data, unknown[0])
    if data.get("regshock") != 1:
        raise ctx.error(NetlistError, "missing or unsupported format: start the file with 'regshock: 1'", data,
                        "regshock" if "regshock" in data else None)
    _read_parameters(ctx, data.get("parameters") or {}, data)
    for inc in _as_list(ctx, data.get("include") or [], "include", data):
        _include(ctx, inc, data)
    _read_subcircuits(ctx, data.get("subcircuits") or {}, data)
    net = Network(str(data.get("name") or Path(path).stem))
    for name, value in ctx.values.items():
        net.set_parameter(name, value)
    elements = data.get("elements")
    if not isinstance(elements, list) or not elements:
        raise ctx.error(NetlistError, "'elements:' must be a non-empty list of elements", data, "elements")
    for item in elements:
        el = build_element(ctx, item, scope="")
        try:
            net.add(el)
        except RegshockError as exc:
            raise exc.located(path, _line(item)) from None
    _read_initial(ctx, net, data.get("initial") or {}, data)
    analyses = [_read_analysis(ctx, a) for a in _as_list(ctx, data.get("analyses") or [], "analyses", data)]
    outputs = [str(o) for o in _as_list(ctx, data.get("outputs") or [], "outputs", data)]
    _check_outputs(ctx, net, outputs, data)
    try:
        net.node_domains()
        check_network(net, net.environment())
    except RegshockError as exc:
        el = exc.element
        line = _element_line(net, el)
        raise exc.located(path, line) from None
    return Netlist(net, analyses, outputs, path, dict(ctx.values))


def _element_line(net: Network, name: str | None) -> int | None:
    if not name:
        return None
    top = name.split(".")[0]
    for el in [*net.elements.values()]:
        if el.name == name or el.name == top:
            return el.line
    return None


def _with_line(data: dict, like: Any) -> LineDict:
    """A LineDict holding `data` with the line information of `like`."""
    out = LineDict(data)
    out.line = _line(like)
    out.key_lines = dict(getattr(like, "key_lines", {}))
    return out


def _as_list(ctx: _Context, value: Any, key: str, parent: Any) -> list:
    if isinstance(value, list):
        return value
    raise ctx.error(NetlistError, f"'{key}:' must be a list", parent, key)


def _read_parameters(ctx: _Context, params: Any, parent: Any) -> None:
    if not isinstance(params, dict):
        raise ctx.error(NetlistError, "'parameters:' must be a mapping of name: value", parent, "parameters")
    for name in ctx.overrides:
        if name not in params:
            close = difflib.get_close_matches(name, list(params), 1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise NetlistError(f"--set {name}: no such parameter in the netlist{hint}", file=ctx.path)
    for name, value in params.items():
        name = str(name)
        if name in RESERVED or not name.isidentifier():
            raise ctx.error(NetlistError, f"'{name}' cannot be a parameter name (reserved or not an identifier)",
                            params, name)
        if name in ctx.overrides:
            ctx.values[name] = float(ctx.overrides[name])
        else:
            ctx.values[name] = ctx.numeric(value, f"parameter {name}", None, params, name)
        ctx.dims[name] = _parameter_dimension(ctx, value, params, name)
        ctx.symbols[name] = sp.Symbol(name)


def _parameter_dimension(ctx: _Context, value: Any, params: Any, name: str):
    """Dimension of a parameter: from its unit, or from the parameters its expression uses."""
    dim = quantity_dimension(value)
    if dim is not None or not isinstance(value, str):
        return dim
    try:
        return expression_dimension(parse_quantity(value, ctx.symbols), ctx.dims)
    except RegshockError as exc:
        raise exc.located(ctx.path, _line(params, name)) from None


def _include(ctx: _Context, inc: Any, parent: Any) -> None:
    base = Path(ctx.path).parent
    target = base / str(inc)
    data = load_yaml_file(target)
    if not isinstance(data, dict) or set(data) - {"regshock", "subcircuits", "parameters"}:
        raise ctx.error(NetlistError, f"include '{inc}' must hold 'subcircuits:' (and optionally parameters)",
                        parent, "include")
    sub = _Context(str(target), {})
    sub.symbols, sub.values, sub.macros = ctx.symbols, ctx.values, ctx.macros
    _read_subcircuits(sub, data.get("subcircuits") or {}, data)


def _read_subcircuits(ctx: _Context, subs: Any, parent: Any) -> None:
    if not isinstance(subs, dict):
        raise ctx.error(NetlistError, "'subcircuits:' must map a name to {ports, parameters, elements}",
                        parent, "subcircuits")
    for name, body in subs.items():
        name = str(name)
        if name in REGISTRY:
            raise ctx.error(NetlistError, f"subcircuit '{name}' would shadow the built-in type '{name}'", subs, name)
        if not isinstance(body, dict) or not isinstance(body.get("ports"), list) \
                or not isinstance(body.get("elements"), list):
            raise ctx.error(NetlistError, f"subcircuit '{name}' needs 'ports:' (list) and 'elements:' (list)",
                            subs, name)
        params = body.get("parameters") or {}
        if not isinstance(params, dict):
            raise ctx.error(NetlistError, f"subcircuit '{name}': 'parameters:' must be a mapping", body, "parameters")
        ctx.macros[name] = SubcircuitDef(name, [str(p) for p in body["ports"]], dict(params), body["elements"],
                                         ctx.path, _line(subs, name))


# --- elements ------------------------------------------------------------------------------------

def build_element(ctx: _Context, item: Any, scope: str, symbols: Mapping[str, sp.Expr] | None = None) -> Element:
    """One element (or macro use) from its YAML mapping."""
    if not isinstance(item, dict):
        raise ctx.error(NetlistError, "each element is a mapping {name, type, nodes, ...}", item)
    name = item.get("name")
    if not name:
        raise ctx.error(NetlistError, "element without a 'name:'", item)
    name = f"{scope}{name}"
    typ = item.get("type")
    if typ is None:
        raise ctx.error(NetlistError, "missing 'type:'", item, element=name)
    typ = str(typ)
    nodes = item.get("nodes")
    if not isinstance(nodes, list) or not all(isinstance(n, (str, int)) for n in nodes):
        raise ctx.error(NetlistError, "'nodes:' must be a list of node names", item, "nodes", element=name)
    nodes = [str(n) for n in nodes]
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
                raise ctx.error(ParameterError, f"{typ} has no parameter '{key}'"
                                f"{f' (did you mean {hint[0]!r}?)' if hint else ''}; it takes "
                                f"{', '.join(declared) or 'none'}", item, key, element=name)
            try:
                values[key] = parse_quantity(value, syms, unit=declared[key].unit, what=f"{typ} field {key}")
                if isinstance(value, str) and symbols is None:
                    check_expression_dimension(values[key], ctx.dims, declared[key].unit, value,
                                               f"{typ} field {key}")
            except RegshockError as exc:
                exc.element = exc.element or name
                raise exc.located(ctx.path, _line(item, key)) from None
        waveform = None
        if "waveform" in item:
            if not cls.has_waveform:
                raise ctx.error(ParameterError, f"{typ} takes no waveform", item, "waveform", element=name)
            waveform = read_waveform(ctx, item["waveform"], name, syms)
        try:
            el = cls(name, nodes, waveform=waveform, **values)
        except RegshockError as exc:
            raise exc.located(ctx.path, _line(item)) from None
    else:
        close = difflib.get_close_matches(typ, list(REGISTRY) + list(ctx.macros), 1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; known types: {', '.join(sorted(REGISTRY))}"
        raise ctx.error(NetlistError, f"unknown element type '{typ}'{hint}", item, "type", element=name)
    el.line = _line(item)
    return el


def read_waveform(ctx: _Context, spec: Any, element: str, syms: Mapping[str, sp.Expr] | None = None) -> wf.Waveform:
    """A waveform mapping {shape: sine, amplitude, frequency, phase, ...}."""
    if not isinstance(spec, dict) or "shape" not in spec:
        raise ctx.error(NetlistError, "waveform must be a mapping with 'shape:' (sine, cosine, multisine, constant, "
                        "ramp, table, iso8608)", spec, element=element)
    shape = str(spec["shape"])
    allowed = {"sine": {"amplitude", "frequency", "phase", "offset"},
               "cosine": {"amplitude", "frequency", "phase", "offset"},
               "multisine": {"components", "offset"},
               "constant": {"value"}, "ramp": {"slope", "offset"},
               "table": {"time", "value", "file"},
               "iso8608": {"road_class", "speed", "length", "seed", "n_frequencies"}}
    if shape not in allowed:
        raise ctx.error(NetlistError, f"unknown waveform shape '{shape}'; use one of {', '.join(allowed)}",
                        spec, "shape", element=element)
    extra = sorted(set(spec) - allowed[shape] - {"shape"})
    if extra:
        raise ctx.error(NetlistError, f"waveform {shape} has no field '{extra[0]}' (fields: "
                        f"{', '.join(sorted(allowed[shape]))})", spec, extra[0], element=element)
    num = lambda key, default=None, unit=None: (  # noqa: E731
        ctx.numeric(spec[key], f"element '{element}' waveform {key}", unit, spec, key) if key in spec else default)
    try:
        if shape in ("sine", "cosine"):
            cls = wf.Sine if shape == "sine" else wf.Cosine
            return cls(amplitude=num("amplitude", 1.0), frequency=num("frequency", 1.0, "Hz"),
                       phase=num("phase", 0.0, "rad"), offset=num("offset", 0.0))
        if shape == "multisine":
            comps = spec.get("components")
            if not isinstance(comps, list) or not comps:
                raise ctx.error(NetlistError, "multisine needs 'components:' (a list of sine/cosine mappings)",
                                spec, "components", element=element)
            parts = []
            for c in comps:
                if isinstance(c, dict) and "shape" not in c:
                    c = _with_line({**c, "shape": "sine"}, c)
                parts.append(read_waveform(ctx, c, element, syms))
            return wf.Multisine(components=parts, offset=num("offset", 0.0))
        if shape == "constant":
            return wf.Constant(level=num("value", 0.0))
        if shape == "ramp":
            return wf.Ramp(slope=num("slope", 1.0), offset=num("offset", 0.0))
        if shape == "table":
            return _table(ctx, spec, element)
        return wf.iso8608(str(spec.get("road_class", "C")), speed=num("speed", 10.0, "m/s"),
                          length=num("length", 100.0, "m"), seed=int(num("seed", 0)),
                          n_frequencies=int(num("n_frequencies", 200)))
    except ValueError as exc:
        raise ctx.error(NetlistError, f"waveform {shape}: {exc}", spec, element=element) from None


def _table(ctx: _Context, spec: Any, element: str) -> wf.Table:
    if "file" in spec:
        import csv
        target = Path(ctx.path).parent / str(spec["file"])
        try:
            with open(target, newline="") as fh:
                rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
        except OSError as exc:
            raise ctx.error(NetlistError, f"cannot read table file '{target}': {exc.strerror}", spec, "file",
                            element=element) from None
        try:
            start = 0 if _is_number(rows[0][0]) else 1
            times = [float(r[0]) for r in rows[start:]]
            values = [float(r[1]) for r in rows[start:]]
        except (ValueError, IndexError):
            raise ctx.error(NetlistError, f"table file '{target}' must have two numeric columns time,value",
                            spec, "file", element=element) from None
    else:
        t, v = spec.get("time"), spec.get("value")
        if not isinstance(t, list) or not isinstance(v, list):
            raise ctx.error(NetlistError, "table needs 'time:' and 'value:' lists (or 'file:')", spec,
                            element=element)
        times = [ctx.numeric(x, f"element '{element}' table time", "s", spec, "time") for x in t]
        values = [ctx.numeric(x, f"element '{element}' table value", None, spec, "value") for x in v]
    return wf.Table(times=times, values=values)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _read_initial(ctx: _Context, net: Network, initial: Any, parent: Any) -> None:
    if not isinstance(initial, dict):
        raise ctx.error(NetlistError, "'initial:' must map an element name to its initial value", parent, "initial")
    names = {e.name for e in net.flat_elements()}
    for name, value in initial.items():
        if str(name) not in names:
            raise ctx.error(NetlistError, f"initial value for unknown element '{name}'", initial, name)
        net.set_initial(str(name), ctx.numeric(value, f"initial value of '{name}'", None, initial, name))


def _check_outputs(ctx: _Context, net: Network, outputs: list[str], parent: Any) -> None:
    """Each output names a node (NODE, NODE.x) or an element quantity."""
    nodes = set(net.nodes())
    elements = {e.name for e in net.flat_elements()} | set(net.macro_members())
    for name in outputs:
        base, _, what = name.rpartition(".")
        port_base, _, port = base.rpartition(".")
        ok = (name in nodes or (what == "x" and base in nodes)
              or (base in elements and what in ("flow", "across", "power", "stored"))
              or (port_base in elements and port in ("port1", "port2") and what in ("flow", "across")))
        if not ok:
            raise ctx.error(NetlistError, f"output '{name}' names no quantity; use NODE, NODE.x, ELEMENT.flow, "
                            f"ELEMENT.across, ELEMENT.power or ELEMENT.stored", parent, "outputs")


def _read_analysis(ctx: _Context, item: Any) -> Analysis:
    if not isinstance(item, dict) or item.get("type") not in ANALYSIS_TYPES:
        raise ctx.error(NetlistError, f"each analysis needs 'type:' {' or '.join(sorted(ANALYSIS_TYPES))}", item)
    allowed = {"type", "t_end", "average_from", "points", "periods"}
    extra = sorted(set(item) - allowed)
    if extra:
        raise ctx.error(NetlistError, f"analysis has no field '{extra[0]}' (fields: {', '.join(sorted(allowed))})",
                        item, extra[0])
    get = lambda k, unit=None: ctx.numeric(item[k], f"analysis {k}", unit, item, k) if k in item else None  # noqa
    a = Analysis(str(item["type"]), get("t_end", "s"), get("average_from", "s"),
                 int(get("points")) if "points" in item else None,
                 int(get("periods")) if "periods" in item else None, _line(item))
    if a.type == "transient" and a.t_end is None:
        raise ctx.error(NetlistError, "a transient analysis needs 't_end:'", item)
    if a.t_end is not None and not a.t_end > 0:
        raise ctx.error(NetlistError, f"t_end must be a positive time, got {a.t_end:g}", item, "t_end")
    if a.average_from is not None and a.t_end is not None and not 0 <= a.average_from < a.t_end:
        raise ctx.error(NetlistError, f"average_from ({a.average_from:g}) must lie in [0, t_end)", item,
                        "average_from")
    if a.periods is not None and a.periods < 1:
        raise ctx.error(NetlistError, "periods must be at least 1", item, "periods")
    return a


# --- user macros --------------------------------------------------------------------------------

@dataclass
class SubcircuitDef:
    """A macro defined in YAML: ports, parameters with defaults, elements."""
    name: str
    ports: list[str]
    parameters: dict[str, Any]
    elements: list
    path: str
    line: int | None

    def instantiate(self, ctx: _Context, name: str, nodes: list[str], fields: dict, outer: Mapping[str, sp.Expr],
                    item: Any) -> "SubcircuitMacro":
        if len(nodes) != len(self.ports):
            raise ctx.error(NetlistError, f"subcircuit {self.name} has ports [{', '.join(self.ports)}]; "
                            f"got {len(nodes)} nodes", item, "nodes", element=name)
        extra = sorted(set(fields) - set(self.parameters))
        if extra:
            raise ctx.error(ParameterError, f"subcircuit {self.name} has no parameter '{extra[0]}' "
                            f"(it takes {', '.join(self.parameters) or 'none'})", item, extra[0], element=name)
        inner: dict[str, sp.Expr] = {}
        for p, default in self.parameters.items():
            src, obj, syms = (fields[p], item, outer) if p in fields else (default, self.parameters, {**outer, **inner})
            if src is None:
                raise ctx.error(ParameterError, f"subcircuit {self.name} needs parameter '{p}'", item, element=name)
            try:
                inner[str(p)] = parse_quantity(src, syms, what=f"subcircuit {self.name} parameter {p}")
            except RegshockError as exc:
                raise exc.located(ctx.path, _line(obj, p)) from None
        return SubcircuitMacro(self, ctx, name, nodes, {**outer, **inner})


class SubcircuitMacro(Macro):
    """A use of a YAML subcircuit; expands into its elements with scoped names."""
    type_name = "subcircuit"

    def __init__(self, definition: SubcircuitDef, ctx: _Context, name: str, nodes: list[str],
                 symbols: Mapping[str, sp.Expr]):
        self.definition, self.ctx, self.scope_symbols = definition, ctx, dict(symbols)
        self.name, self.nodes, self.values, self.waveform, self.line = name, nodes, {}, None, None
        self.terminals = tuple(definition.ports)
        self.domains = ()

    def expand(self, env=None) -> list[Element]:
        port_map = dict(zip(self.definition.ports, self.nodes))
        out = []
        for item in self.definition.elements:
            if isinstance(item, dict) and isinstance(item.get("nodes"), list):
                mapped = [port_map.get(str(n), n if str(n) == GROUND else f"{self.name}.{n}") for n in item["nodes"]]
                item = _with_line({**item, "nodes": mapped}, item)
            sub = _Context(self.definition.path, {})
            sub.symbols, sub.values, sub.macros = self.scope_symbols, self.ctx.values, self.ctx.macros
            out.append(build_element(sub, item, scope=f"{self.name}.", symbols=self.scope_symbols))
        return out
