"""Network: named nodes joined by elements; domain inference and topology checks."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Hashable, Iterable, Mapping, Sequence

from .cache import NetworkCache
from .elements import GROUND, REGISTRY, Branch, Coupling, Element, Kind, check_name
from .errors import ParameterError, RegshockError, TopologyError
from .laws import fixes
from .read_values import ReadValues
from .lazy_sympy import sympy as sp
from .waveforms import Waveform


class Macro(Element):
    """A sub-network used as one element; ``expand`` returns its elements with scoped names
    ('macro.inner', nodes 'macro.node' for internal nodes). It is pure: a shipped macro builds
    its elements from its values, a YAML subcircuit (``Subcircuit``) from its records."""

    def expand(self, env: Mapping[sp.Symbol, float] | None = None) -> list[Element]:
        """Inner elements; `env` gives the user parameter values for structural choices
        (an optional value of 0 leaves an element out)."""
        raise NotImplementedError

    def inner(self, cls, local: str, nodes: Sequence[str], **values) -> Element:
        """An inner element named 'macro.local' on nodes mapped from the macro's terminals
        (any other name becomes the internal node 'macro.name')."""
        ports = dict(zip(self.terminals, self.nodes))
        mapped = [ports.get(n, n if n == GROUND else f"{self.name}.{n}") for n in nodes]
        el = cls(f"{self.name}.{local}", mapped, **values)
        el.line = self.line
        return el

    def branches(self, mode=None, numeric=None):
        raise TypeError("macros are expanded before reduction")


@dataclass(frozen=True)
class ElementRecord:
    """One element inside a Subcircuit, as plain data: its type (a key of ``REGISTRY``, or
    'subcircuit' for a nested subcircuit), scoped name, nodes (mapped), values (sympy
    expressions of the user parameters), waveform, netlist line; a nested subcircuit's ports
    and records. A shipped macro (mmr, dc_generator) stays a macro record: its expand makes
    its structural choices from the parameter values of each flattening."""
    type_name: str
    name: str
    nodes: tuple[str, ...]
    values: Mapping[str, sp.Expr] = field(default_factory=dict)
    waveform: Waveform | None = None
    line: int | None = None
    ports: tuple[str, ...] = ()
    records: tuple["ElementRecord", ...] = ()

    @classmethod
    def of(cls, el: Element) -> "ElementRecord":
        """The record of a built element (a registered type or a Subcircuit)."""
        if isinstance(el, Subcircuit):
            return cls(Subcircuit.type_name, el.name, tuple(el.nodes), {}, None, el.line, el.terminals, el.records)
        if REGISTRY.get(el.type_name) is not type(el):
            raise TypeError(f"{type(el).__name__} is not a registered element type; a subcircuit holds those only")
        return cls(el.type_name, el.name, tuple(el.nodes), dict(el.values), el.waveform, el.line)

    @property
    def cls(self) -> type[Element]:
        return Subcircuit if self.type_name == Subcircuit.type_name else REGISTRY[self.type_name]

    def build(self) -> Element:
        """A fresh element from the record."""
        if self.type_name == Subcircuit.type_name:
            el: Element = Subcircuit(self.name, self.nodes, self.ports, self.records)
        else:
            el = REGISTRY[self.type_name](self.name, list(self.nodes), waveform=self.waveform, **self.values)
        el.line = self.line
        return el


class Subcircuit(Macro):
    """A use of a user subcircuit (YAML ``subcircuits:``): its inner elements as records,
    read and checked once when the netlist is loaded; ``expand`` instantiates them, with no
    parser involved. Terminals are the subcircuit's ports."""
    type_name = "subcircuit"

    def __init__(self, name: str, nodes: Sequence[str], ports: Sequence[str], records: Iterable[ElementRecord],
                 line: int | None = None):
        self.name, self.nodes, self.values, self.waveform, self.line = name, list(nodes), {}, None, line
        self.terminals = tuple(ports)
        self.domains = ()
        self.records = tuple(records)

    def expand(self, env: Mapping[sp.Symbol, float] | None = None) -> list[Element]:
        return [r.build() for r in self.records]


FLAT_READS = 16        # flattenings kept for reuse by the values their macros read


class Network:
    """A lumped multi-domain network. ``ground`` is the reference of every domain."""

    def __init__(self, name: str = "network", parameters: Mapping[str, float] | None = None):
        self.name = name
        self.elements: dict[str, Element] = {}        # as added (macros unexpanded)
        self.parameters: dict[sp.Symbol, float] = {}   # user parameter symbol -> value
        self.initial: dict[str, float] = {}            # element -> initial store value
        # derived parameters (a tyre's static load under gravity): each maps the user values to
        # the values of symbols that no user sets (``analyses.static_load.use_gravity``)
        self.derived: list[Callable[[Mapping[sp.Symbol, float]], Mapping[sp.Symbol, float]]] = []
        self._flat_cache: dict[tuple, tuple[list[Element], dict[str, list[str]]]] = {}
        # (the values the macros' expansions read, that flattening): ``flat_elements`` of other
        # values that agree on those (a sweep over values no macro reads) reuses it
        self._flat_reads: list[tuple[tuple[dict, frozenset], tuple]] = []
        self.cache = NetworkCache()                    # what its Models share (core.cache)
        self._checked: set[sp.Symbol] = set()          # set_parameter names an element must read
        for k, v in (parameters or {}).items():
            self.set_parameter(k, v)

    # --- building --------------------------------------------------------------------------
    def add(self, *elements: Element) -> "Network":
        for el in elements:
            if not isinstance(el, Element):
                raise TopologyError(f"Network.add expects elements (from regshock_net.components), got "
                                    f"{type(el).__name__}")
            check_name(el.name, "element name", scoped=True)   # dots: names matching a macro's members
            for n in el.nodes:
                check_name(n, f"node of element '{el.name}'")
            if el.name in self.elements:
                raise TopologyError("duplicate element name; give every element a unique name",
                                    element=el.name)
            self.elements[el.name] = el
        self._flat_cache.clear()
        self._flat_reads.clear()
        return self

    def __repr__(self) -> str:
        names = [e.name for e in self.elements.values()]
        try:
            nodes = self.nodes()
        except RegshockError:
            nodes = sorted({n for e in self.elements.values() for n in e.nodes} - {GROUND})
        def short(items):
            return ", ".join(items[:8]) + (f", ... ({len(items)})" if len(items) > 8 else "")
        return (f"<Network '{self.name}': {len(nodes)} nodes ({short(list(nodes))}), "
                f"{len(names)} elements ({short(names)})>")

    def _rows(self) -> list[tuple[str, str, str, str]]:
        """(name, type, nodes, values) of each element as added, for the notebook views."""
        return [(e.name, e.type_name, ", ".join(e.nodes), ", ".join(f"{k} = {v}" for k, v in e.values.items()))
                for e in self.elements.values()]

    def _repr_html_(self) -> str:
        """A table of the elements (notebooks)."""
        import html
        cells = "".join(f"<tr><td>{html.escape(n)}</td><td>{html.escape(t)}</td><td>{html.escape(nodes)}</td>"
                        f"<td>{html.escape(vals)}</td></tr>" for n, t, nodes, vals in self._rows())
        return (f"<p>Network <b>{html.escape(self.name)}</b></p><table><tr><th>element</th><th>type</th>"
                f"<th>nodes</th><th>values</th></tr>{cells}</table>")

    def _repr_latex_(self) -> str:
        """The elements as a LaTeX array (notebooks): names as text, values as symbols."""
        def text(t: str) -> str:
            return r"\text{" + t.replace("_", r"\_") + "}"
        rows = [" & ".join([text(n), text(t), text(nodes),
                            ", ".join(f"{k} = {sp.latex(v)}" for k, v in self.elements[n].values.items())])
                for n, t, nodes, _ in self._rows()]
        head = " & ".join(text(h) for h in ("element", "type", "nodes", "values"))
        return r"$$\begin{array}{llll}" + head + r" \\ \hline " + r" \\ ".join(rows) + r"\end{array}$$"

    def set_parameter(self, name: str | sp.Symbol, value: float, *, checked: bool = True) -> None:
        """Bind a parameter symbol to a finite number. A `checked` name (every call but the
        netlist reader's, whose parameters may feed waveforms and times alone, and a builder's
        that binds a value before adding the element that reads it) must be read by some element
        value or waveform: once the network has elements, a name none of them reads is a
        ParameterError at the call; on a network with no elements yet, at the first analysis
        (``check_parameters``, which simulate and steady_state call)."""
        sym = name if isinstance(name, sp.Symbol) else sp.Symbol(str(name))
        if checked and sym not in self.parameters:
            known = self.parameter_symbols() if self.elements else None
            if known is not None and sym not in known:
                raise ParameterError(self._unknown_parameter(str(sym), known))
            self._checked = getattr(self, "_checked", set()) | {sym}
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"parameter {sym}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ParameterError(f"parameter {sym}: {number} is not a finite number")
        self.parameters[sym] = number
        self._flat_cache.clear()
        self._flat_reads.clear()

    def check_parameters(self) -> None:
        """ParameterError naming a parameter bound by ``set_parameter`` that no element value
        or waveform reads (a misspelt name, silently unused otherwise)."""
        checked = getattr(self, "_checked", None)
        if not checked:
            return
        known = self.parameter_symbols()
        unused = sorted(str(s) for s in checked - known)
        if unused:
            raise ParameterError(self._unknown_parameter(unused[0], known))

    def _unknown_parameter(self, name: str, known: set[sp.Symbol]) -> str:
        return (f"no parameter '{name}' in network '{self.name}'; parameters: "
                f"{', '.join(sorted(map(str, known))) or 'none'}")

    def parameter_symbols(self) -> set[sp.Symbol]:
        """The symbols the elements' values and waveforms read (the network's parameters)."""
        found: set[sp.Symbol] = set()
        for el in self.flat_elements():
            fields = list(el.values.values()) + (list(vars(el.waveform).values()) if el.waveform is not None else [])
            for v in fields:
                found |= {s for s in getattr(v, "free_symbols", ()) if isinstance(s, sp.Symbol)}
        return found

    def set_initial(self, element: str, value: float) -> None:
        """Initial value of an independent store: across of an inerter/mass/inertia/capacitor,
        flow of a spring/inductor."""
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"initial value of '{element}': expected a number, got {value!r}") from None
        if not math.isfinite(number) or abs(number) > 1e100:
            raise ParameterError(f"initial value of '{element}': {number} is not a finite number of a "
                                 f"physical size (|x| <= 1e100)", element=str(element))
        self.initial[element] = number

    # --- structure -------------------------------------------------------------------------
    def _env_key(self, env: Mapping[sp.Symbol, float] | None) -> tuple:
        env = self.environment() if env is None else env
        return tuple(sorted((k.name if isinstance(k, sp.Symbol) else str(k), float(v)) for k, v in env.items()))

    def flat_elements(self, env: Mapping[sp.Symbol, float] | None = None) -> list[Element]:
        """Primitive elements, macros expanded recursively under the parameter values `env`
        (default: the network's own; an optional macro value of 0 leaves an element out)."""
        key = self._env_key(env)
        cache = self._flat_cache
        if key not in cache:
            values = dict(key)
            env_syms = ReadValues({sp.Symbol(k): v for k, v in values.items()})
            seen = next((flat for (read, symbols), flat in self._flat_reads if env_syms.same_as(read, symbols)), None)
            if seen is not None:              # the macros read the same values: the same expansion
                if len(cache) >= 256:
                    del cache[next(iter(cache))]
                cache[key] = seen
                return seen[0]
            out: list[Element] = []
            groups: dict[str, list[str]] = {}

            def walk(el: Element):
                if isinstance(el, Macro):
                    start = len(out)
                    for inner in el.expand(env_syms):
                        walk(inner)
                    groups[el.name] = [e.name for e in out[start:]]
                else:
                    out.append(el)
            for el in self.elements.values():
                walk(el)
            names = [e.name for e in out]
            dup = [n for n in names if names.count(n) > 1]
            if dup:
                raise TopologyError("duplicate element name after macro expansion", element=dup[0])
            if len(cache) >= 256:              # a sweep: keep the latest parameter sets only
                del cache[next(iter(cache))]
            cache[key] = (out, groups)
            record = env_syms.record()
            if record is not None:             # expansions are pure: reused where these values recur
                self._flat_reads.insert(0, (record, cache[key]))
                del self._flat_reads[FLAT_READS:]
        return cache[key][0]

    def macro_members(self, env: Mapping[sp.Symbol, float] | None = None) -> dict[str, list[str]]:
        """Macro name -> names of the primitive elements inside it (recursively)."""
        self.flat_elements(env)
        return self._flat_cache[self._env_key(env)][1]

    def nodes(self, env: Mapping[sp.Symbol, float] | None = None) -> list[str]:
        """Non-ground node names in order of first appearance."""
        seen: dict[str, None] = {}
        for el in self.flat_elements(env):
            for n in el.nodes:
                if n != GROUND:
                    seen.setdefault(n, None)
        return list(seen)

    def node_domains(self, env: Mapping[sp.Symbol, float] | None = None) -> dict[str, str]:
        """Infer each node's domain from the terminals on it; mixed domains are an error."""
        doms: dict[str, tuple[str, str]] = {}
        for el in self.flat_elements(env):
            for node, dom in zip(el.nodes, el.domains):
                if node == GROUND:
                    continue
                if node in doms and doms[node][0] != dom:
                    other = doms[node][1]
                    raise TopologyError(
                        f"node '{node}' joins {doms[node][0]} element '{other}' and {dom} element "
                        f"'{el.name}'; connect domains through a transducer (lead_screw, gear, "
                        f"dc_machine, linear_machine)", element=el.name)
                doms.setdefault(node, (dom, el.name))
        return {n: d for n, (d, _) in doms.items()}

    # --- parameters -------------------------------------------------------------------------
    def environment(self, overrides: Mapping[str, float] | None = None) -> dict[sp.Symbol, float]:
        """User parameter values, with overrides, then the derived parameters computed from them."""
        env = dict(self.parameters)
        for k, v in (overrides or {}).items():
            env[sp.Symbol(k)] = float(v)
        for derive in self.derived:
            env.update(derive(dict(env)))
        return env

    def element_values(self, env: Mapping[sp.Symbol, float]) -> dict[sp.Symbol, float]:
        """Numeric value of every element parameter symbol (validated against its range)."""
        out: dict[sp.Symbol, float] = {}
        for el in self.flat_elements(env):
            vals = el.validate(env)
            for p, v in vals.items():
                out[el.symbol(p)] = v
        return out

    def symbolic_values(self, env: Mapping[sp.Symbol, float] | None = None) -> dict[sp.Symbol, sp.Expr]:
        """Element parameter symbol -> its expression in user parameters (or number)."""
        return {el.symbol(p): el.values[p] for el in self.flat_elements(env) for p in el.values}

    # --- checks ----------------------------------------------------------------------------
    def closed_branches(self, env: Mapping[sp.Symbol, float] | None = None
                        ) -> tuple[list[Branch], list[Coupling]]:
        """Branches and couplings with every switch closed (its first mode), values bound."""
        env = self.environment() if env is None else env
        els = self.flat_elements(env)
        values = self.element_values(env)
        branches, couplings = [], []
        for el in els:
            mode = el.modes()[0] if el.switching else None
            b, c = el.branches(mode, {p: values[el.symbol(p)] for p in el.values})
            branches += b
            couplings += c
        return branches, couplings

    def check(self, env: Mapping[sp.Symbol, float] | None = None) -> None:
        """Raise TopologyError / ParameterError for a network whose topology cannot be solved
        (every switch closed). Dependencies through transformers show only in the reduction
        (``regshock_net.symbolic.reduction.check_network``)."""
        env = self.environment() if env is None else env
        els = self.flat_elements(env)
        if not els:
            raise TopologyError("the network has no elements")
        self.node_domains(env)
        branches, couplings = self.closed_branches(env)
        check_topology(branches, couplings, [e.name for e in els if e.switching])


def _describe(branches: Iterable[Branch]) -> str:
    names = sorted({b.element for b in branches})
    return ", ".join(f"'{n}'" for n in names)


# --- graphs: connectivity without a graph library (networkx costs 0.15 s of every start-up) ---------

class DisjointSets:
    """Union-find over hashable items (path halving, union by size): which items a set of
    edges connects. Items are remembered in the order first seen."""

    def __init__(self, items: Iterable[Hashable] = ()):
        self._parent: dict = {}
        self._size: dict = {}
        for x in items:
            self.add(x)

    def add(self, x: Hashable) -> None:
        if x not in self._parent:
            self._parent[x] = x
            self._size[x] = 1

    def find(self, x: Hashable) -> Hashable:
        self.add(x)
        parent = self._parent
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(self, a: Hashable, b: Hashable) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            if self._size[ra] < self._size[rb]:
                ra, rb = rb, ra
            self._parent[rb] = ra
            self._size[ra] += self._size[rb]

    def connected(self, a: Hashable, b: Hashable) -> bool:
        return a in self._parent and b in self._parent and self.find(a) == self.find(b)

    def groups(self) -> list[set]:
        """The connected sets, in the order of their first-seen item (the order in which
        networkx.connected_components yields them for a graph built in the same order)."""
        out: dict = {}
        for x in self._parent:
            out.setdefault(self.find(x), set()).add(x)
        return list(out.values())


def connected_components(nodes: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]]) -> list[set]:
    """Connected sets of the graph of `nodes` and `edges` (edge ends not among the nodes join
    it, after them), in the order of their first node."""
    sets = DisjointSets(nodes)
    for a, b in edges:
        sets.union(a, b)
    return sets.groups()


class _Forest:
    """A forest grown edge by edge (each edge joining two trees): the unique path between
    two connected nodes, as the payloads of its edges."""

    def __init__(self):
        self.sets = DisjointSets()
        self.adjacent: dict = {}

    def add_edge(self, a: Hashable, b: Hashable, payload) -> None:
        self.sets.union(a, b)
        self.adjacent.setdefault(a, []).append((b, payload))
        self.adjacent.setdefault(b, []).append((a, payload))

    def path(self, a: Hashable, b: Hashable) -> list | None:
        """Payloads of the edges from a to b, or None if they are not connected."""
        if not self.sets.connected(a, b):
            return None
        back = {a: None}
        queue = [a]
        for node in queue:
            if node == b:
                break
            for nxt, payload in self.adjacent.get(node, ()):
                if nxt not in back:
                    back[nxt] = (node, payload)
                    queue.append(nxt)
        out = []
        while back[b] is not None:
            b, payload = back[b]
            out.append(payload)
        return out[::-1]


def check_topology(branches: list[Branch], couplings: list[Coupling], switches: Iterable[str] = ()) -> None:
    """Connectivity, across-source loops and flow-source cut-sets of one mode. Branches of
    `switches` count as closed connections (DESIGN: checks apply with every switch closed)."""
    switches = set(switches)
    branches = [Branch(b.name, b.element, b.a, b.b, Kind.CONDUCTANCE) if b.element in switches else b
                for b in branches]
    nodes = list(dict.fromkeys([GROUND] + [n for b in branches for n in (b.a, b.b)]))
    for b in branches:
        if b.a == b.b:
            raise TopologyError(f"both terminals on node '{b.a}'; an element must join two different nodes",
                                element=b.element)
    for comp in connected_components(nodes, ((b.a, b.b) for b in branches)):
        if GROUND not in comp:
            members = [b for b in branches if b.a in comp]
            raise TopologyError(f"nodes {sorted(comp)} have no path to ground (through {_describe(members)}); "
                                f"connect one of them to ground", element=members[0].element if members else None)
    # potentials must be fixed by something other than flow sources
    for comp in connected_components(nodes, ((b.a, b.b) for b in branches if fixes(b) != "flow")):
        if GROUND not in comp:
            srcs = [b for b in branches if fixes(b) == "flow" and (b.a in comp or b.b in comp)]
            raise TopologyError(f"cut-set of through sources: node(s) {sorted(comp)} are joined to the "
                                f"rest only by through sources ({_describe(srcs)}), so their flow has "
                                f"nowhere to go and their potential floats; add a spring, damper or "
                                f"mass to them", element=srcs[0].element)
    loop = across_source_loop(branches)
    if loop:
        raise TopologyError(f"loop of across sources {_describe(loop)}: their values would be "
                            f"overdetermined; put an element with a flow law in the loop",
                            element=loop[-1].element)


def across_source_loop(branches: Iterable[Branch]) -> list[Branch] | None:
    """The first loop made only of branches that fix their across (sources, closed ideal
    switches), closing branch last; None if there is none."""
    src = _Forest()
    for b in branches:
        if fixes(b) == "across":
            path = src.path(b.a, b.b)
            if path is not None:
                return path + [b]
            src.add_edge(b.a, b.b, b)
    return None


def as_network(obj: object) -> Network:
    """The Network of `obj`: a Network itself, or anything that carries one as ``.network``
    (a loaded netlist, a compiled Model)."""
    net = getattr(obj, "network", obj)
    if not isinstance(net, Network):
        raise TypeError(f"expected a Network, a loaded netlist or a Model, got {type(obj).__name__}")
    return net
