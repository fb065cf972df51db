"""Issue 19: the caches the Models of one network share live in one declared object,
``core.cache.NetworkCache`` (``Network.cache``, or passed as ``Model(..., cache=)``), and still
share: a mode is reduced once, a sweep over element values reuses the reductions, the bounds
hold and the cache pickles."""
from __future__ import annotations

import pickle

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.components import Damper, ForceSource, Mass, Spring
from regshock_net.core.cache import NetworkCache
from regshock_net.core.network import Network
from regshock_net.core.waveforms import Sine
from regshock_net.sim.model import Model, _exosystem
from regshock_net.sim.numeric_mode import NUMERIC_CACHE
from regshock_net.symbolic.reduction import ModeSystem

from helpers import ROOT  # noqa: E402
RIG = ROOT / "models" / "mmr_rig_velocity.yaml"


@pytest.fixture
def reductions(monkeypatch) -> list:
    """Every ModeSystem built from now on (its mode)."""
    made = []
    init = ModeSystem.__init__

    def counting(self, branches, couplings, nodes, mode=None, selection=None):
        made.append(dict(mode or {}))
        init(self, branches, couplings, nodes, mode, selection)
    monkeypatch.setattr(ModeSystem, "__init__", counting)
    return made


def _oscillator() -> Network:
    net = Network("osc", {"m": 2.0, "k": 800.0, "c": 3.0})
    m, k, c = sp.symbols("m k c")
    net.add(Mass("mass", ["x"], m=m), Spring("spring", ["x", "ground"], k=k), Damper("damper", ["x", "ground"], c=c),
            ForceSource("drive", ["x", "ground"], waveform=Sine(1.0, 1.0)))
    return net


def test_two_models_of_one_network_reduce_each_mode_once(reductions):
    net = rn.load_netlist(RIG).network
    first = Model(net)
    rn.steady_state(first)
    assert isinstance(net.cache, NetworkCache) and first.cache is net.cache
    visited = len(reductions)
    assert visited == len(first._systems) == len(net.cache.mode_systems) >= 2
    second = Model(net)
    r = rn.steady_state(second)
    assert len(reductions) == visited                               # nothing reduced again
    for key, system in second._systems.items():
        assert system is first._systems[key]
        assert second.augmented(key).propagator is first.augmented(key).propagator
    assert second.exo is first.exo
    assert r.mean_power("load") == rn.steady_state(first).mean_power("load")


def test_a_sweep_over_an_element_value_reuses_the_reductions(reductions):
    net = rn.load_netlist(RIG).network
    rn.steady_state(Model(net))
    visited = len(reductions)
    table = rn.sweep(net, grid={"c_e": [0.5, 2.0, 8.0]}, metrics=["load.mean_power"], executor="serial")
    assert list(table["status"]) == ["ok"] * 3
    assert len(reductions) == visited                               # every point reused them
    for c_e, p in zip([0.5, 2.0, 8.0], table["load.mean_power"]):
        assert p == rn.steady_state(Model(net, {"c_e": c_e})).mean_power("load")


def test_a_cache_passed_explicitly_is_shared_between_networks_built_apart(reductions):
    base = rn.load_netlist(RIG).network
    rn.steady_state(Model(base))
    visited = len(reductions)
    other = rn.load_netlist(RIG, {"c_e": "3.0"}).network            # a sweep point's own network
    model = Model(other, cache=base.cache)
    shared = rn.steady_state(model)
    assert len(reductions) == visited and not other.cache.mode_systems
    alone = rn.steady_state(Model(rn.load_netlist(RIG, {"c_e": "3.0"}).network))
    assert shared.mean_power("load") == alone.mean_power("load")


def test_the_bounds_hold():
    net = _oscillator()
    for i in range(70):                                            # 70 distinct mode matrices
        model = Model(net, {"k": 100.0 + i})
        model.augmented(model.mode_key(None)).propagator
    assert len(net.cache.propagators) == NetworkCache.PROPAGATORS == 64
    assert len(net.cache.mode_systems) == 1                        # one structure, one reduction
    system = next(iter(net.cache.mode_systems.values()))
    assert len(net.cache.numeric_modes[system].modes) == NUMERIC_CACHE == 64
    newest = Model(net, {"k": 169.0})
    assert newest.augmented(newest.mode_key(None)).propagator in net.cache.propagators.values()
    cache = NetworkCache()
    for level in range(10):
        _exosystem(cache, {"drop": float(level)})
    assert len(cache.exosystems) == NetworkCache.EXOSYSTEMS == 8
    assert cache.exosystems[0][0] == {"drop": 9.0}                 # newest first
    cache.clear()
    assert not (cache.mode_systems or cache.exosystems or cache.topology_passed or cache.propagators
                or cache.clusters)


SUBCIRCUIT = """
regshock: 1
name: wrapped
parameters: {J_g: 1.21 kg*m^2, c_e: 1 N*m*s/rad}
subcircuits:
  unit:
    ports: [in, ref]
    parameters: {J: 2 kg*m^2, c: 1 N*m*s/rad}
    elements:
      - {name: rect, type: mmr, nodes: [in, ref, w, ground]}
      - {name: rotor, type: inertia, nodes: [w], J: J}
      - {name: load, type: rotational_damper, nodes: [w, ground], c: c}
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: cosine, amplitude: 0.55, frequency: 1}}
  - {name: gen, type: unit, nodes: [w_in, ground], J: J_g, c: c_e}
"""


def test_the_cache_pickles_empty_and_the_symbols_with_their_element():
    nl = rn.load_netlist(RIG)
    before = rn.steady_state(Model(nl.network))
    cache = nl.network.cache
    assert cache.mode_systems and cache.propagators and cache.exosystems and cache.topology_passed
    copy = pickle.loads(pickle.dumps(cache))                        # its modes' evaluators are generated code
    assert isinstance(copy, NetworkCache) and copy is not cache
    assert not (copy.mode_systems or copy.exosystems or copy.topology_passed or copy.propagators or copy.clusters)
    assert rn.steady_state(Model(nl.network, cache=copy)).mean_power("load") == before.mean_power("load")
    assert copy.mode_systems.keys() == cache.mode_systems.keys()    # rebuilt alike
    mmr = nl.network.elements["rectifier"]
    made = mmr.symbol("J_in")
    assert mmr.symbol("J_in") is made and mmr._symbols == {"J_in": made}
    assert pickle.loads(pickle.dumps(mmr))._symbols == {"J_in": made}
    wrapped = rn.loads_netlist(SUBCIRCUIT).network
    unit = wrapped.elements["gen"]                                  # a Subcircuit (core.network)
    assert type(unit).__name__ == "Subcircuit" and unit.symbols() == {} and unit._symbols == {}
    assert rn.steady_state(wrapped).mean_power("gen.load") > 0


def test_no_cache_is_written_into_another_objects_dict():
    """The issue's grep: no ``__dict__`` anywhere in the engine or the library."""
    hits = [f"{p.relative_to(ROOT)}:{i}" for base in ("regshock_net", "components")
            for p in sorted((ROOT / base).rglob("*.py"))
            for i, line in enumerate(p.read_text().splitlines(), 1) if "__dict__" in line]
    assert hits == []
