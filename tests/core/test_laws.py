"""The law table (core/laws.py): each kind's row, and what is read off it."""
from __future__ import annotations

import pytest
import sympy as sp

from regshock_net.core.elements import Branch, Kind, Signal
from regshock_net.core.laws import LAWS, energy_coefficient, fixes, incidence, law_of, store_quantity, stored

c = sp.Symbol("c", positive=True)


@pytest.mark.parametrize("kind, row, stores, fixed", [
    (Kind.ACROSS_STORE, (0, 1, -c, 0, 0), "across", None),      # f = c du/dt
    (Kind.FLOW_STORE, (1, 0, 0, -c, 0), "flow", None),          # u = c df/dt
    (Kind.CONDUCTANCE, (-c, 1, 0, 0, -c), None, None),          # f = c (u - s)
    (Kind.ACROSS_SOURCE, (1, 0, 0, 0, 1), None, "across"),      # u = s
    (Kind.FLOW_SOURCE, (0, 1, 0, 0, -1), None, "flow"),         # f = -s
])
def test_each_kind_is_one_row_and_its_role_is_read_off_it(kind, row, stores, fixed):
    t = LAWS[kind].terms(c)
    assert (t.across, t.flow, t.across_rate, t.flow_rate, t.signal) == row
    assert LAWS[kind].stored == stores and LAWS[kind].fixes == fixed


def test_duality_a_branch_whose_flow_is_free_takes_no_across_impulse():
    free = {k for k, law in LAWS.items() if law.flow_is_free}
    assert free == {Kind.ACROSS_STORE, Kind.CONDUCTANCE, Kind.ACROSS_SOURCE}
    assert {k for k, law in LAWS.items() if law.passes_impulse} == {Kind.ACROSS_STORE, Kind.ACROSS_SOURCE}


def test_branch_predicates_and_energy():
    inerter = Branch("b", "b", "x", "ground", Kind.ACROSS_STORE, coef=c)
    spring = Branch("k", "k", "x", "y", Kind.FLOW_STORE, coef=1 / c)
    source = Branch("v", "v", "x", "ground", Kind.ACROSS_SOURCE, signal=Signal("v"))
    port = Branch("t.port1", "t", "x", "ground", None)
    assert (stored(inerter), stored(spring), stored(source), stored(port)) == ("across", "flow", None, None)
    assert fixes(source) == "across" and fixes(port) is None and law_of(port) is None
    assert store_quantity(inerter) == "b.across" and store_quantity(spring) == "k.flow"
    assert energy_coefficient(inerter) == c and energy_coefficient(spring) == 1 / c    # c u^2/2, f^2/(2k)


def test_incidence_leaves_ground_out():
    assert incidence("a", "b") == {"a": 1, "b": -1}
    assert incidence("ground", "b") == {"b": -1}
    assert incidence("a", "ground") == {"a": 1}
