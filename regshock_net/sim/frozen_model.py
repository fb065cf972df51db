"""A Model rebuilt from numbers alone: the numeric snapshot that a first run of a netlist leaves
in the disk cache (``freeze``), and the model a later process builds from it (``thaw``) without
sympy, the netlist reader or the reduction.

The snapshot holds what the engine read from the symbolic side during that run: the element
values in SI (per element, validated), the waveforms, the nodes and switches, every branch with
its coefficient evaluated (as ``Model.coef`` gives it), and per mode visited its solved system
(``NumericMode.T`` and the labels of its unknowns and knowns), its jump balance and the modes
the network cannot take (their TopologyError). A ``FrozenModel`` answers the engine with those
numbers, the same floats the first run computed, so a run repeats the first one exactly; what
it does not hold (a mode the first run never reached, a new --mode) raises ``ModeNotCached``,
and the caller runs the full path instead (cli: the symbolic model, which writes a new snapshot).
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..core.cache import NetworkCache
from ..core.elements import REGISTRY, Branch, Element
from .frozen_codec import (Unfreezable, array_data, array_of, branch_data, branch_of, coupling_data, coupling_of,
                           error_data, error_of, label_of, value_data, value_of)
from .jump_system import JumpSystem
from .model import Model, ModeKey, _exosystem, _input_channels
from .numeric_mode import NumericMode

FORMAT = 1


class ModeNotCached(Exception):
    """The snapshot does not hold what the run asked for: run the full (symbolic) path."""


class FrozenNetwork:
    """What the engine reads of a Network: its name, node domains, elements and initial values."""

    def __init__(self, name: str, domains: dict[str, str], flat: list[Element], top: dict[str, Element],
                 initial: dict[str, float]):
        self.name, self._domains, self._flat, self.elements, self.initial = name, domains, flat, top, initial
        self.parameters: dict = {}

    def node_domains(self, env: Any = None) -> dict[str, str]:
        return dict(self._domains)

    def flat_elements(self, env: Any = None) -> list[Element]:
        return list(self._flat)

    def check_parameters(self) -> None:
        """Checked by the first run (a snapshot is only kept of a run that passed)."""


class FrozenSystem:
    """The parts of a reduced mode (symbolic.reduction.ModeSystem) that the numeric engine reads."""

    def __init__(self, mode: dict, branches: list[Branch], couplings: list, states: list[str], groups: list,
                 known: list[tuple], unknown: list[tuple]):
        self.mode, self.branches, self.couplings = mode, branches, couplings
        self.by_name = {b.name: b for b in branches}
        self.states = [self.by_name[n] for n in states]
        self.n_states = len(self.states)
        self.groups = groups
        self.known_labels = known
        self.known_index = {lab: i for i, lab in enumerate(known)}
        self.unknown_labels = unknown
        self.unknown_index = {lab: i for i, lab in enumerate(unknown)}

    def state_names(self) -> list[str]:
        from ..core.laws import store_quantity
        return [store_quantity(b) for b in self.states]


class FrozenModel(Model):
    """A Model answered from a snapshot (module docstring); the rest of Model (the augmented
    modes, jumps, store values and energies) runs unchanged on those numbers."""

    def __init__(self, body: Mapping[str, Any]):          # no Model.__init__: nothing symbolic
        self.cache = NetworkCache()
        elements, classes = {}, _element_classes()
        for doc in body["elements"]:
            el = _element_of(doc, classes)
            elements[el.name] = el
        self.elements = list(elements.values())
        self.element_of = elements
        self.numeric_params = {n: {str(k): float(v) for k, v in p.items()} for n, p in body["numeric_params"].items()}
        self.macro_members = {str(k): [str(n) for n in v] for k, v in body["macro_members"].items()}
        self.nodes = [str(n) for n in body["nodes"]]
        self.node_index = {n: i for i, n in enumerate(self.nodes)}
        self.switches = [elements[n] for n in body["switches"]]
        self.switch_index = {e.name: i for i, e in enumerate(self.switches)}
        top = {n: elements[n] for n in body["top"]}
        self.network = FrozenNetwork(str(body["name"]), {str(k): str(v) for k, v in body["domains"].items()},
                                     self.elements, top, {str(k): float(v) for k, v in body["initial"].items()})
        self.env = {str(k): float(v) for k, v in body["env"].items()}
        self.structure = None
        self.exo = _exosystem(self.cache, _input_channels(self.elements, self.numeric_params))
        self._systems, self._augmented, self._coef_cache, self._flux_systems = {}, {}, {}, {}
        self._jump_systems: dict[ModeKey, JumpSystem] = {}
        self.logic, self.carries, self.topology = None, {}, ("frozen",)
        self._frozen = {_key_of(m["key"]): m for m in body["modes"]}
        self._failed = {_key_of(k): error_of(e) for k, e in body["failed"]}
        self._branch_sets = {_key_of(k): ([branch_of(b) for b in br], [coupling_of(c) for c in cp])
                             for k, br, cp in body["branch_sets"]}
        self._defaults = {n: [branch_of(b) for b in br] for n, br in body["default_branches"].items()}
        self.store_branches = {n: [branch_of(b) for b in br] for n, br in body["store_branches"].items()}
        self._numeric: dict[ModeKey, NumericMode] = {}

    def mode_key(self, mode: Mapping[str, str] | None) -> ModeKey:
        full = {s.name: s.modes()[0] for s in self.switches}
        for name, state in dict(mode or {}).items():
            if name not in full or state not in self.element_of[name].modes():
                raise ModeNotCached(f"mode {mode}")                 # the full path words the error
            full[name] = state
        return tuple(sorted(full.items()))

    def branches(self, key: ModeKey) -> tuple[list[Branch], list]:
        if key not in self._branch_sets:
            raise ModeNotCached(f"branches of mode {key}")
        return self._branch_sets[key]

    def check(self) -> None:
        """Passed by the first run."""

    def system(self, key: ModeKey) -> FrozenSystem:
        if key in self._failed:
            raise self._failed[key]
        if key not in self._systems:
            doc = self._frozen.get(key)
            if doc is None:
                raise ModeNotCached(f"mode {key}")
            br, cp = self.branches(key)
            self._systems[key] = FrozenSystem(dict(key), br, cp, [str(n) for n in doc["states"]],
                                              [[str(n) for n in g] for g in doc["groups"]],
                                              [label_of(x) for x in doc["known"]], [label_of(x) for x in doc["unknown"]])
        return self._systems[key]

    def numeric(self, key: ModeKey) -> NumericMode:
        if key not in self._numeric:
            self._numeric[key] = NumericMode(self.system(key), array_of(self._frozen[key]["T"]))
        return self._numeric[key]

    def coef(self, expr) -> float:
        """A coefficient: the snapshot's branches hold floats, the law table's own are 0, 1, -1."""
        if type(expr) is float:
            return expr
        if type(expr) is int:
            return float(expr)
        raise ModeNotCached(f"coefficient {expr!r}")

    def _jump_system(self, key: ModeKey) -> JumpSystem:
        if key not in self._jump_systems:
            doc = self._frozen.get(key, {}).get("jump")
            if doc is None:
                raise ModeNotCached(f"jump of mode {key}")
            self._jump_systems[key] = _jump_of(doc)
        return self._jump_systems[key]

    def _flux_system(self, key: ModeKey):
        doc = self._frozen.get(key, {})
        if "flux" not in doc:
            raise ModeNotCached(f"flux balance of mode {key}")
        return None                                  # freeze keeps only modes without one

    def default_branches(self, element: Element) -> list[Branch]:
        if element.name not in self._defaults:
            raise ModeNotCached(f"branches of {element.name}")
        return self._defaults[element.name]


def _key_of(doc: Any) -> ModeKey:
    return tuple((str(n), str(s)) for n, s in doc)


def _class_name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _element_classes() -> dict[str, type]:
    """Every loaded element class of the library (core, components: io imports them), by module
    and name: the registered ones and the variants a registered type picks by its values (an
    elastic or a rigid end stop)."""
    found, todo = {}, [Element]
    while todo:
        cls = todo.pop()
        if cls.__module__.startswith(("regshock_net.components", "regshock_net.core")):
            found[_class_name(cls)] = cls
        todo += cls.__subclasses__()
    return found


def _element_of(doc: Mapping[str, Any], classes: Mapping[str, type]) -> Element:
    """A primitive element of a library class with float values, made without its __init__
    (which would parse its values through sympy); the values were validated by the first run."""
    cls = classes.get(doc["class"])
    if cls is None or cls.type_name != doc["type"]:
        raise ValueError(f"unknown element class {doc['class']!r}")
    el = cls.__new__(cls)
    el.name, el.nodes, el.line = str(doc["name"]), [str(n) for n in doc["nodes"]], doc["line"]
    el.values = {str(k): float(v) for k, v in doc["values"].items()}
    el.waveform = None if doc["waveform"] is None else value_of(doc["waveform"])
    return el


def _jump_of(doc: Mapping[str, Any]) -> JumpSystem:
    states = [(array_of(r), None) if r is not None else (None, str(n)) for r, n in doc["states"]]
    return JumpSystem(int(doc["size"]), array_of(doc["solve"]),
                      [(int(i), str(n), float(c)) for i, n, c in doc["store_terms"]],
                      [(int(i), array_of(r)) for i, r in doc["source_terms"]], states,
                      [(str(n), int(c)) for n, c in doc["impulses"]], array_of(doc["A"]),
                      {str(k): int(v) for k, v in doc["across_rows"].items()})


# --- freezing a model that ran -----------------------------------------------------------------

def _numeric_branch(model: Model, b: Branch) -> Branch:
    """`b` with its coefficients as the floats ``model.coef`` gives."""
    coef = None if b.coef is None else float(model.coef(b.coef))
    signal = b.signal
    if signal is not None:
        signal = type(signal)(signal.channel, signal.order, float(model.coef(signal.scale)))
    return Branch(b.name, b.element, b.a, b.b, b.kind, coef, signal, b.dissipative)


def _branches_data(model: Model, branches) -> list:
    return [branch_data(_numeric_branch(model, b)) for b in branches]


def _element_data(model: Model, el: Element, classes: Mapping[str, type]) -> dict:
    if classes.get(_class_name(type(el))) is not type(el) or el.type_name not in REGISTRY:
        raise Unfreezable(f"element {el.name} of a class outside the library")
    return {"type": el.type_name, "class": _class_name(type(el)), "name": el.name, "nodes": list(el.nodes), "line": el.line,
            "values": dict(model.numeric_params[el.name]),
            "waveform": None if el.waveform is None else value_data(el.waveform)}


def _jump_data(jump: JumpSystem) -> dict:
    return {"size": jump.size, "solve": array_data(jump.solve),
            "store_terms": [[int(i), n, float(c)] for i, n, c in jump.store_terms],
            "source_terms": [[int(i), array_data(r)] for i, r in jump.source_terms],
            "states": [[None if r is None else array_data(r), n] for r, n in jump.states],
            "impulses": [[n, int(c)] for n, c in jump.impulses], "A": array_data(jump.A),
            "across_rows": {k: int(v) for k, v in jump.across_rows.items()}}


def _mode_data(model: Model, key: ModeKey) -> dict:
    sysm = model.system(key)
    doc = {"key": [list(p) for p in key], "T": array_data(model.numeric(key).T),
           "states": [b.name for b in sysm.states], "groups": [list(g) for g in sysm.groups],
           "known": [list(lab) for lab in sysm.known_labels], "unknown": [list(lab) for lab in sysm.unknown_labels]}
    if key in model._jump_systems:
        doc["jump"] = _jump_data(model._jump_systems[key])
    if key in model._flux_systems:
        if model._flux_systems[key] is not None:
            raise Unfreezable(f"mode {key} has a flux balance")
        doc["flux"] = None
    return doc


def freeze(model: Model) -> dict:
    """The snapshot of a Model after its run (plain data; ``FrozenModel(body)`` rebuilds it);
    Unfreezable where something in it has no plain form."""
    if isinstance(model, FrozenModel):
        raise Unfreezable("a model rebuilt from a snapshot")
    keys = list(model._systems)
    first = model.mode_key(None)
    branch_keys = list(dict.fromkeys(keys + [first] + list(model._failed)))
    top, classes = list(model.network.elements), _element_classes()
    missing = [n for n in top if n not in model.element_of and n not in model.macro_members]
    if missing:
        raise Unfreezable(f"top-level elements {missing} are neither primitives nor macros")
    return {"format": FORMAT, "name": model.network.name, "nodes": list(model.nodes),
            "domains": dict(model.network.node_domains()), "top": [n for n in top if n in model.element_of],
            "elements": [_element_data(model, el, classes) for el in model.elements],
            "numeric_params": {n: dict(p) for n, p in model.numeric_params.items()},
            "macro_members": {k: list(v) for k, v in model.macro_members.items()},
            "switches": [s.name for s in model.switches],
            "initial": {str(k): float(v) for k, v in model.network.initial.items()},
            "env": {str(k): float(v) for k, v in model.env.items()},
            "modes": [_mode_data(model, k) for k in keys],
            "failed": [[[list(p) for p in k], error_data(e)] for k, e in model._failed.items()],
            "branch_sets": [[[list(p) for p in k], _branches_data(model, model.branches(k)[0]),
                             [coupling_data(type(c)(c.port1, c.port2, float(model.coef(c.ratio))))
                              for c in model.branches(k)[1]]] for k in branch_keys],
            "default_branches": {el.name: _branches_data(model, model.default_branches(el)) for el in model.elements},
            "store_branches": {n: _branches_data(model, br) for n, br in model.store_branches.items()}}


def thaw(body: Any) -> FrozenModel:
    """The FrozenModel of a snapshot; ValueError (TypeError, KeyError) where it does not decode."""
    if not isinstance(body, dict) or body.get("format") != FORMAT:
        raise ValueError("not a model snapshot of this format")
    return FrozenModel(body)


__all__ = ["FrozenModel", "FrozenNetwork", "FrozenSystem", "ModeNotCached", "Unfreezable", "freeze", "thaw"]
