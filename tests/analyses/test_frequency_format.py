"""analyses/frequency_format.py: the text, LaTeX and JSON forms of a response (a damper's
mobility 1/c, a mass-spring-damper's s / (m s^2 + c s + k)), numerator and denominator in
descending powers of s, nested forms printed exactly (round-trip floats)."""
from __future__ import annotations

import math

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses.frequency import S as s, mobility
from regshock_net.analyses.frequency_format import (collect_s, format_rational, nested_text, nice_number,
                                                    response_json)
from regshock_net.components import Damper, Mass, Spring


def test_a_damper_mobility_is_one_over_c():
    net = rn.Network("d")
    net.add(Damper("d", ["x", "ground"], c=4))
    resp = mobility(net, ("x", "ground"))
    assert response_json(resp, [1.0, 10.0]) == {"expression": "0.25", "values": [[1.0, 0.25, 0.0], [10.0, 0.25, 0.0]]}
    assert format_rational(resp.symbolic) == "1/c_{d}"


def test_mass_spring_damper_mobility_in_descending_powers():
    net = rn.Network("msd")
    net.add(Mass("m", ["x"], m=2), Spring("k", ["x", "ground"], k=8), Damper("d", ["x", "ground"], c=4))
    resp = mobility(net, ("x", "ground"))
    m, k, c = (sp.Symbol(n, positive=True) for n in ("m_{m}", "k_{k}", "c_{d}"))
    assert sp.simplify(resp.symbolic - s / (m * s**2 + c * s + k)) == 0
    assert format_rational(2 * s / (4 * s**2 + 8 * s + 16)) == "s/(2*s**2 + 4*s + 8)"
    assert format_rational(s / (2 * s**2 + 4 * s + 8), latex=True) == r"\frac{s}{2 s^{2} + 4 s + 8}"
    doc = response_json(resp, [0.5])                        # numeric: the denominator monic
    assert doc["expression"] == "0.5*s/(s**2 + 2*s + 4)"
    (f, re, im), = doc["values"]
    jw = 2j * math.pi * f
    h = jw / (2 * jw**2 + 4 * jw + 8)
    assert f == 0.5 and re == pytest.approx(h.real, rel=1e-12) and im == pytest.approx(h.imag, rel=1e-12)


def test_common_powers_and_signs_come_out_and_the_text_parses_back():
    h = (2 * s + 3) / (s**2 + 4 * s)
    assert format_rational(h) == "(2*s + 3)/(s*(s + 4))"
    assert format_rational(h, latex=True) == r"\frac{2 s + 3}{s \left(s + 4\right)}"
    assert format_rational(-s / (s + 1)) == "-s/(s + 1)"
    assert format_rational(3 * s**2 + s) == "s*(3*s + 1)"
    assert format_rational(sp.Integer(0)) == "0"
    for expr in (h, -s / (s + 1), s / (2 * s**2 + 4 * s + 8)):
        assert sp.simplify(sp.sympify(format_rational(expr), locals={"s": s}) - expr) == 0
    assert collect_s(1 / s + 1 / (s + 1)) == (2 * s + 1) / (s**2 + s)


def test_nested_text_keeps_the_form_and_every_bit_of_the_floats():
    third = 1 / 3
    expr = sp.Float(0.1) + 1 / (s + sp.Float(third))
    text = nested_text(expr)
    assert text == "0.1 + 1/(s + 0.3333333333333333)"
    back = sp.sympify(text, locals={"s": s})
    assert sorted(float(x) for x in back.atoms(sp.Float)) == [0.1, third]            # bit for bit
    assert nice_number(3.0) == sp.Integer(3) and isinstance(nice_number(3.0), sp.Integer)
    assert nice_number(0.1) == sp.Float(0.1) and float(nice_number(0.1)) == 0.1
