"""analyses/frequency_response.py: a FrequencyResponse of a mass-spring-damper (mobility
Y = s / (m s^2 + c s + k)) against its closed forms: coefficients, poles, natural frequency and
damping ratio, the resonance at sqrt(k/m), exact arithmetic with numbers and other responses."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses.frequency import S as s, mobility
from regshock_net.analyses.frequency_response import FrequencyResponse
from regshock_net.components import Damper, Mass, Spring

M, K, C = 2.0, 8.0, 4.0            # w_n = 2 rad/s, zeta = c / (2 sqrt(k m)) = 0.5


@pytest.fixture(scope="module")
def resp() -> FrequencyResponse:
    net = rn.Network("msd")
    net.add(Mass("m", ["x"], m=M), Spring("k", ["x", "ground"], k=K), Damper("d", ["x", "ground"], c=C))
    return mobility(net, ("x", "ground"))


def test_forms_and_coefficients(resp):
    assert isinstance(resp, FrequencyResponse)
    num, den = resp.coefficients()                 # monic denominator, highest power first
    np.testing.assert_allclose(num, [1 / M, 0.0], rtol=1e-14)
    np.testing.assert_allclose(den, [1.0, C / M, K / M], rtol=1e-14)
    assert sp.simplify(resp.numeric_expression() - (s / M) / (s**2 + C / M * s + K / M)) == 0
    f = np.array([0.1, 1 / math.pi, 3.0])
    jw = 2j * math.pi * f
    np.testing.assert_allclose(resp.evaluate(f), jw / (M * jw**2 + C * jw + K), rtol=1e-13)


def test_poles_natural_frequency_and_resonance(resp):
    wn, zeta = math.sqrt(K / M), C / (2 * math.sqrt(K * M))
    p = -zeta * wn + 1j * wn * math.sqrt(1 - zeta**2)
    np.testing.assert_allclose(sorted(resp.poles_hz(), key=lambda z: z.imag), [p.conjugate() / (2 * math.pi),
                                                                               p / (2 * math.pi)], rtol=1e-12)
    np.testing.assert_allclose(resp.zeros_hz(), [0.0], atol=1e-15)
    fn, z = resp.natural_frequencies_hz()
    assert fn == pytest.approx([wn / (2 * math.pi)], rel=1e-12) and z == pytest.approx([zeta], rel=1e-12)
    # a mobility's peak is at w_n whatever the damping: |Y| = 1 / |c + j(w m - k/w)|
    assert resp.resonances_hz() == pytest.approx([wn / (2 * math.pi)], rel=1e-6)
    assert abs(resp.evaluate(wn / (2 * math.pi))) == pytest.approx(1 / C, rel=1e-12)


def test_arithmetic_is_exact(resp):
    z = resp.reciprocal()                                      # impedance m s + c + k / s
    assert sp.simplify(z.numeric_expression() - (M * s + C + K / s)) == 0
    assert sp.simplify((resp * z).numeric_expression() - 1) == 0
    assert sp.simplify((2 * resp + 1).numeric_expression() - (2 * s / (M * s**2 + C * s + K) + 1)) == 0
    assert sp.simplify((-resp).numeric_expression() + resp.numeric_expression()) == 0
    assert (resp - resp).is_zero and not resp.is_zero
    assert (1 * resp).named("Y_x", "mobility at x").label == "Y_x"
    with pytest.raises(rn.AnalysisError, match="identically zero"):
        (resp / (resp - resp)).numeric_expression()
