"""The four views of a branch (symbolic/stamps.py), each derived from the law table, against
the constitutive laws written out by hand."""
from __future__ import annotations

import sympy as sp

from regshock_net.core.elements import Branch, Kind, Signal
from regshock_net.symbolic.stamps import (floating_groups, flux_stamp, impulse_stamp, laplace_stamp, time_stamp,
                                          transformer_stamp)

s, c = sp.symbols("s c", positive=True)
INERTER = Branch("b", "b", "x", "y", Kind.ACROSS_STORE, coef=c)
SPRING = Branch("k", "k", "x", "y", Kind.FLOW_STORE, coef=c)
DAMPER = Branch("d", "d", "x", "y", Kind.CONDUCTANCE, coef=c, signal=Signal("d.v_f"))
VSRC = Branch("v", "v", "x", "ground", Kind.ACROSS_SOURCE, signal=Signal("v"))
FSRC = Branch("f", "f", "x", "ground", Kind.FLOW_SOURCE, signal=Signal("f"))


def test_time_domain_rows():
    assert time_stamp(INERTER, {}, state=0) == [({("e", "x"): 1, ("e", "y"): -1}, {("x", 0): 1}),
                                                 ({("f", "b"): 1, ("d", 0): -c}, {})]
    assert time_stamp(SPRING, {}, state=1) == [({("f", "k"): 1}, {("x", 1): 1}),
                                               ({("e", "x"): 1, ("e", "y"): -1, ("d", 1): -c}, {})]
    w = {("w", "d.v_f", 0): 1}
    assert time_stamp(DAMPER, w) == [({("e", "x"): -c, ("e", "y"): c, ("f", "d"): 1}, {("w", "d.v_f", 0): -c})]
    assert time_stamp(VSRC, {("w", "v", 0): 1}) == [({("e", "x"): 1}, {("w", "v", 0): 1})]
    assert time_stamp(FSRC, {("w", "f", 0): 1}) == [({("f", "f"): 1}, {("w", "f", 0): -1})]
    # a dependent inerter: its rate from the network, d/dt of (x_0 + w) = d_0 + w'
    assert time_stamp(INERTER, {}, dependent_rate=({("d", 0): 1}, {("w", "v", 1): 1})) == \
        [({("f", "b"): 1, ("d", 0): -c}, {("w", "v", 1): c})]


def test_laplace_forms_are_the_admittances_by_hand():
    assert laplace_stamp(INERTER, s).admittance == c * s
    assert sp.simplify(laplace_stamp(SPRING, s).admittance - 1 / (c * s)) == 0
    damper = laplace_stamp(DAMPER, s)
    assert (damper.form, damper.admittance, damper.source) == ("admittance", c, -c)    # f = c u - c v_f
    assert laplace_stamp(VSRC, s).form == "across" and laplace_stamp(VSRC, s).source == 1
    assert laplace_stamp(FSRC, s).form == "flow" and laplace_stamp(FSRC, s).source == -1


def test_jump_views():
    law = impulse_stamp(INERTER)
    assert (law.form, law.flow, law.rate) == ("store", 1, -c)          # P - c (u+ - u-) = 0
    assert impulse_stamp(VSRC).form == "across"                        # u+ = s, P free
    assert impulse_stamp(DAMPER) is None and impulse_stamp(SPRING) is None and impulse_stamp(FSRC) is None
    flux = flux_stamp(SPRING)
    assert (flux.form, flux.across, flux.rate) == ("store", 1, -c)     # Lambda - c (f+ - f-) = 0
    assert flux_stamp(INERTER).form == flux_stamp(DAMPER).form == flux_stamp(VSRC).form == "none"
    assert flux_stamp(FSRC) is None


def test_transformer_rows_and_floating_groups():
    p1 = Branch("t.port1", "t", "a", "ground", None)
    p2 = Branch("t.port2", "t", "b", "ground", None)
    assert transformer_stamp(p1, p2, 3) == [{("e", "a"): -3, ("e", "b"): 1}, {("f", "t.port1"): 1, ("f", "t.port2"): 3}]
    # a node joined to the rest only by a flow source floats; a transformer port ties
    assert floating_groups(["x", "z"], [VSRC, Branch("f2", "f2", "x", "z", Kind.FLOW_SOURCE)]) == [["z"]]
    assert floating_groups(["a", "b"], [p1, p2]) == []
