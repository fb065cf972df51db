"""A network's flattening is reused for parameter values that agree on those its macros read
(core/read_values.py, ``Network.flat_elements``): a sweep over a value no macro reads expands
once, while a value that decides a macro's structure (an optional inertia of 0) expands anew."""
from __future__ import annotations

import sympy as sp

import regshock_net as rn
from regshock_net.components import Inertia, Mmr, RotationalDamper
from regshock_net.core.read_values import ReadValues


def _rig() -> rn.Network:
    net = rn.Network("m", {"J_in": 0.0, "c": 1.0})
    net.add(Mmr("rectifier", ["w_in", "ground", "w_g", "ground"], J_in=sp.Symbol("J_in")),
            Inertia("generator", ["w_g"], J=0.2), RotationalDamper("load", ["w_g", "ground"], c=sp.Symbol("c")))
    return net


def _flat(net: rn.Network, **values) -> list:
    return net.flat_elements(net.environment(values))


def test_values_no_macro_reads_share_one_expansion():
    net = _rig()
    first = _flat(net, c=1.0)
    again = _flat(net, c=7.5)
    assert again is first and [e.name for e in first][-2:] == ["generator", "load"]


def test_a_value_a_macro_reads_expands_anew_and_is_reused_when_it_recurs():
    net = _rig()
    without = _flat(net, J_in=0.0, c=1.0)
    with_inertia = _flat(net, J_in=0.3, c=1.0)
    assert "rectifier.inertia_in" in {e.name for e in with_inertia}
    assert "rectifier.inertia_in" not in {e.name for e in without}
    assert _flat(net, J_in=0.0, c=4.0) is without
    assert _flat(net, J_in=0.3, c=4.0) is with_inertia
    net.set_parameter("c", 2.0)                     # the network changed: nothing is reused
    assert _flat(net, J_in=0.0, c=4.0) is not without


def test_read_values_record_lookups_and_give_up_on_iteration():
    a, b = sp.symbols("a b")
    values = ReadValues({a: 1.0, b: 2.0})
    assert values[a] == 1.0 and values.get(b) == 2.0 and sp.Symbol("z") not in values
    assert values.read == {a, b, sp.Symbol("z")}
    assert (a * b).xreplace(values) == 2.0 and values and values.read >= {a, b, sp.Symbol("z")}
    dict(values)                                    # a copy reads everything
    assert values.read is None
