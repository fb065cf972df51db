"""sim/exosystem.py: the inputs generated exactly by d(xi)/dt = S xi: a sine's (sin, cos) block,
a constant's integrator chain, a table's (value, slope) block reset at its breakpoints; the
k-th derivative of a channel is row(c, k) @ xi, against the waveforms' closed forms."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from regshock_net.core.waveforms import Constant, Sine, Table
from regshock_net.sim.exosystem import Exosystem


@pytest.fixture(scope="module")
def exo() -> Exosystem:
    return Exosystem({"a": Sine(amplitude=2, frequency=1, phase=0.3), "b": Sine(amplitude=1, frequency=3),
                      "c": Constant(level=5)})


def test_sines_and_a_constant_are_generated_exactly(exo):
    np.testing.assert_allclose(exo.omegas, [2 * math.pi, 6 * math.pi], rtol=1e-14)
    for t in (0.0, 0.37, 2.9):
        xi = exo.state_at(t)
        np.testing.assert_allclose(xi, expm(exo.S * t) @ exo.state_at(0.0), atol=1e-12)   # d(xi)/dt = S xi
        w = 2 * math.pi
        assert exo.row("a") @ xi == pytest.approx(2 * math.sin(w * t + 0.3), abs=1e-13)
        assert exo.row("a", 1) @ xi == pytest.approx(2 * w * math.cos(w * t + 0.3), abs=1e-12)
        assert exo.row("a", 2) @ xi == pytest.approx(-2 * w * w * math.sin(w * t + 0.3), abs=1e-11)
        assert exo.row("b") @ xi == pytest.approx(math.sin(3 * w * t), abs=1e-13)
        assert exo.row("c") @ xi == 5.0 and exo.one_row() @ xi == 1.0 and exo.row("c", 1) @ xi == 0.0
    assert exo.periodic() and not exo.drifts()
    assert exo.period() == pytest.approx(1.0, rel=1e-12)           # 1 Hz and 3 Hz repeat every second
    assert exo.breakpoints(0.0, 10.0) == []


def test_a_table_is_piecewise_linear_with_its_slopes_reset_at_breakpoints():
    exo = Exosystem({"t": Table(times=np.array([0.0, 1.0, 3.0]), values=np.array([0.0, 2.0, 0.0]))})
    assert exo.breakpoints(0.0, 5.0) == [1.0, 3.0] and exo.breakpoints(0.5, 2.0) == [1.0]
    assert exo.drifts() and not exo.periodic() and exo.period() is None
    for t, value, slope in ((0.5, 1.0, 2.0), (2.0, 1.0, -1.0), (4.0, 0.0, 0.0)):
        xi = exo.state_at(t)
        assert (exo.row("t") @ xi, exo.row("t", 1) @ xi) == (pytest.approx(value, abs=1e-15), pytest.approx(slope))
    # propagated with S across t = 1 the slope is still the first interval's; reset gives the next one's
    xi = expm(exo.S * 1.0) @ exo.state_at(0.0)
    assert exo.row("t", 1) @ xi == pytest.approx(2.0)
    xi = exo.reset(xi, 1.0)
    assert exo.row("t") @ xi == pytest.approx(2.0) and exo.row("t", 1) @ xi == pytest.approx(-1.0)
