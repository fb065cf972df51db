"""One name per node quantity (issue 23 item 3): ``NODE.v`` (the node's across, the same as
``NODE``), ``NODE.x`` and ``NODE.a`` are read by ``outputs:``, ``transfer``, ``Result.rms``,
``mean`` and ``peak``, sweep metrics, ``fit`` and ``random-response``.

The reference is the closed form of a mass-spring-damper driven by a sine force on its periodic
orbit: velocity amplitude V = F0 / |c + i (m w - k / w)|, acceleration amplitude w V.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses.frequency import FrequencyAnalysis
from regshock_net.analyses.identification import fit
from regshock_net.analyses.metrics import metric_value
from regshock_net.core.quantities import canonical_quantity, parse_quantity_name
from regshock_net.io.quantity_units import quantity_unit

M, K, C, F0, FREQ = 2.0, 800.0, 12.0, 5.0, 3.0
OSCILLATOR = f"""regshock: 1
name: oscillator
parameters: {{m: {M} kg, k: {K} N/m, c: {C} N*s/m}}
elements:
  - {{name: push, type: force_source, nodes: [x, ground], waveform: {{shape: sine, amplitude: {F0}, frequency: {FREQ}}}}}
  - {{name: body, type: mass, nodes: [x], m: m}}
  - {{name: spring, type: spring, nodes: [x, ground], k: k}}
  - {{name: damper, type: damper, nodes: [x, ground], c: c}}
outputs: [x.v, x.a, x.x]
analyses:
  - {{type: steady_state}}
"""


def velocity_amplitude(c: float = C) -> float:
    w = 2 * math.pi * FREQ
    return F0 / abs(complex(c, M * w - K / w))


@pytest.fixture(scope="module")
def orbit():
    return rn.steady_state(rn.loads_netlist(OSCILLATOR).network)


def test_the_canonical_spelling():
    nodes = {"x", "rect.f"}
    assert canonical_quantity("x.v", nodes) == "x"
    assert canonical_quantity("x.acceleration", nodes) == "x.a"
    assert canonical_quantity("rect.f.v", nodes) == "rect.f"
    assert canonical_quantity("y.v", nodes) == "y.v"               # not a node: left for the error
    assert canonical_quantity("x.x", nodes) == "x.x"
    assert parse_quantity_name("x.v", nodes).name == "x"
    with pytest.raises(rn.AnalysisError, match=r"NODE \(NODE.v\)"):
        parse_quantity_name("y.v", nodes)


def test_result_statistics_read_every_spelling_against_the_closed_form(orbit):
    V = velocity_amplitude()
    w = 2 * math.pi * FREQ
    assert orbit.rms("x.v") == pytest.approx(V / math.sqrt(2), rel=1e-9)
    assert orbit.rms("x.v") == orbit.rms("x")
    assert orbit.rms("x.a") == pytest.approx(w * V / math.sqrt(2), rel=1e-9)
    assert abs(orbit.mean("x.v")) < 1e-9 * V
    # peaks at the 2001 samples of one period: within (pi/2000)^2/2 of the amplitude
    assert orbit.peak("x.v") == pytest.approx(V, rel=2e-6)
    assert orbit.peak("x.a") == pytest.approx(w * V, rel=2e-6)
    swing = metric_value(orbit, "x.x.max") - metric_value(orbit, "x.x.min")    # x.x has a mean offset
    assert swing == pytest.approx(2 * V / w, rel=2e-6)
    s = orbit.series(["x.v", "x", "x.acceleration", "x.a"])
    assert np.array_equal(s["x.v"], s["x"]) and np.array_equal(s["x.acceleration"], s["x.a"])
    with pytest.raises(rn.AnalysisError, match="available"):
        orbit.peak("y.v")


def test_outputs_units_and_sweep_metrics(orbit):
    model = orbit.model
    assert quantity_unit(model, "x.v") == ("velocity", "m/s")
    assert quantity_unit(model, "x.a")[1] == "m/s^2"
    assert metric_value(orbit, "x.v.rms") == orbit.rms("x")
    assert metric_value(orbit, "x.a.peak") == orbit.peak("x.a")
    net = rn.loads_netlist(OSCILLATOR)
    assert net.outputs == ["x.v", "x.a", "x.x"]


def test_transfer_of_the_velocity_is_s_times_the_displacement():
    fa = FrequencyAnalysis(rn.loads_netlist(OSCILLATOR).network)
    s = sp.Symbol("s")
    hv, hx, h = (fa.transfer("push", q).expression for q in ("x.v", "x.x", "x"))
    assert sp.simplify(hv - s * hx) == 0 and sp.simplify(hv - h) == 0
    f = np.array([1.0, FREQ, 10.0])
    ha = fa.transfer("push", "x.a").evaluate(f)
    assert np.allclose(ha, 2j * np.pi * f * fa.transfer("push", "x.v").evaluate(f), rtol=1e-12)


def test_fit_reads_an_acceleration_record():
    """c recovered from a noiseless record of x.a (the closed form), starting 50 % off."""
    w = 2 * math.pi * FREQ
    z = complex(C, M * w - K / w)
    t = np.linspace(0.0, 1.0 / FREQ, 61)
    accel = np.real(1j * w * F0 / z * np.exp(1j * (w * t - math.pi / 2)))   # F = F0 sin(w t)
    net = rn.loads_netlist(OSCILLATOR.replace(f"c: {C} N*s/m", f"c: {1.5 * C} N*s/m"))
    res = fit(net, {"t": t, "x.a": accel}, ["c"], start="steady_state")
    assert res.parameters["c"].value == pytest.approx(C, rel=1e-6)
    assert res.units["x.a"] == "m/s^2"
