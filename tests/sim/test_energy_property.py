"""Property test (hypothesis): random passive linear networks in the DESIGN vocabulary,
written as YAML and read with loads_netlist, conserve energy in a transient and reach the
periodic steady state the independent phasor solver predicts."""
from __future__ import annotations

import copy
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings

from reference.phasor import steady_state_powers
from reference.random_networks import linear_netlists
from regshock_net import loads_netlist, simulate, steady_state

SETTINGS = dict(max_examples=25, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def to_network(d: dict):
    text = yaml.safe_dump({"regshock": 1, "name": "random", "elements": d["elements"]}, sort_keys=False)
    return loads_netlist(text).network


def commensurate(d: dict, step: float = 0.1) -> dict:
    """The same network with every source frequency rounded to a multiple of `step` Hz, so the
    inputs have a common period (at most 1 / step seconds)."""
    d = copy.deepcopy(d)

    def fix(w):
        if w.get("shape") == "multisine":
            for c in w["components"]:
                fix(c)
        elif "frequency" in w:
            w["frequency"] = max(step, round(w["frequency"] / step) * step)
    for el in d["elements"]:
        if "waveform" in el:
            fix(el["waveform"])
    return d


def describe(d: dict) -> str:
    return yaml.safe_dump(d["elements"], sort_keys=False, default_flow_style=True, width=200)


@settings(**SETTINGS)
@given(linear_netlists())
def test_random_networks_conserve_energy_in_transient(d):
    net = to_network(d)
    r = simulate(net, 3.0, average_from=1.0)
    assert r.energy_balance_residual < 1e-9, describe(d)
    w = r.window
    assert w.dissipated > 0, describe(d)
    # Tellegen: the absorbed energies of all elements (sources negative) sum to zero
    energies = r.element_energies()
    total = sum(energies.values())
    scale = max(abs(w.dissipated), abs(w.energy_in), max(abs(v) for v in energies.values()))
    assert abs(total) <= 1e-9 * scale, describe(d)


@settings(**SETTINGS)
@given(linear_netlists())
def test_random_networks_steady_state_matches_phasor_reference(d):
    d = commensurate(d)
    ref = steady_state_powers(d)
    r = steady_state(to_network(d))
    total = sum(abs(p) for p in ref.values()) / 2          # = power delivered by the sources
    floor = 1e-9 * total
    for name, expected in ref.items():
        got = r.mean_power(name)
        assert abs(got - expected) <= max(1e-6 * abs(expected), floor), \
            f"{name}: got {got!r}, reference {expected!r}\n{describe(d)}"
    assert r.energy_balance_residual < 1e-9, describe(d)
