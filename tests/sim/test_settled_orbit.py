"""The steady state of networks whose guards read displacements (sim/settled_orbit.py): the
impact oscillator's periodic orbit against a hand-written solve_ivp run settled over many
periods, with Newton's impact map applied at each terminal event."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.components import Damper, EndStop, ForceSource, Mass, Spring
from regshock_net.sim.settled_orbit import reads_displacements

M, K, C, F, W, GAP, E = 1.0, 100.0, 0.5, 20.0, 8.0, 0.3, 0.6
T = 2 * math.pi / W


def _reference(periods: int):
    """Impact times and the energy absorbed per impact over `periods` periods from rest."""
    rhs = lambda t, y: [y[1], (F * math.sin(W * t) - K * y[0] - C * y[1]) / M]      # noqa: E731
    wall = lambda t, y: y[0] - GAP                                                  # noqa: E731
    wall.terminal, wall.direction = True, 1
    t, y, hits = 0.0, np.zeros(2), []
    while True:
        sol = solve_ivp(rhs, (t, periods * T), y, method="DOP853", rtol=1e-11, atol=1e-14, events=[wall],
                        max_step=1e-2)
        if not len(sol.t_events[0]) or sol.t_events[0][0] <= t + 1e-12:
            return hits
        t, (x, v) = sol.t_events[0][0], sol.y_events[0][0]
        hits.append((t, 0.5 * M * (1 - E * E) * v * v))
        y = np.array([x, -E * v])


def test_the_impact_oscillator_settles_on_the_reference_orbit():
    net = rn.Network()
    net.add(Mass("m", ["x"], m=M), Spring("k", ["x", "ground"], k=K), Damper("c", ["x", "ground"], c=C),
            ForceSource("f", ["x", "ground"], waveform=rn.Sine(F, W / (2 * math.pi))),
            EndStop("stop", ["x", "ground"], gap=GAP, restitution=E))
    r = rn.steady_state(net)
    assert reads_displacements(r.model)
    assert r.period == pytest.approx(T, rel=1e-15) and r.steady_state_residual < 1e-8
    hits = _reference(120)
    last = [(t, w) for t, w in hits if t > 119 * T]
    [(t_ref, w_ref)] = last                          # one impact per period on the orbit
    [ev] = [e for e in r.events if e.element == "stop"]
    assert ev.t == pytest.approx(t_ref - 119 * T, abs=1e-7)
    assert r.element_energies()["stop"] == pytest.approx(w_ref, rel=1e-6)
    # the whole period balances: the force's work goes into the damper and the stop
    energies = r.element_energies()
    assert -energies["f"] == pytest.approx(energies["c"] + energies["stop"], rel=1e-9)
    assert r.energy_balance_residual < 1e-9
