"""Runs from rest near a resonance, where the split form y = w + Y xi cancels: states, window
energies, means and mean squares against independent references in mpmath (closed forms, and
the unsplit state equations written out here, exponentiated at 40 digits)."""
from __future__ import annotations

from functools import lru_cache

import mpmath as mp
import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Capacitor, Damper, ForceSource, Inductor, Mass, Resistor, Spring, VoltageSource
from regshock_net.sim import unsplit_pieces
from regshock_net.sim.unsplit_pieces import cancels

mp.mp.dps = 40
M_KG, K_N_M, AMPLITUDE, HZ = 5.8921609320195305, 10.0, 13.108061150913091, 0.2    # the defect's mass on a spring
TOL = 1e-13


def _omega(model: rn.Model) -> float:
    """The input's angular frequency as the engine runs it [rad/s]: its exosystem's block, the
    source's omega to 15 digits (near resonance, 7 s on, 2e-15 in w moves v by 1e-13)."""
    (w,) = model.exo.omegas
    return float(w)


@lru_cache(maxsize=None)
def _oscillator(ratio: float, damping: float = 0.0):
    """A mass on a spring (and a damper) driven by A sin(w t) at w = ratio w_n, as a Model, and w."""
    k = M_KG * (2 * np.pi * HZ / ratio) ** 2 if ratio != 0.96 else K_N_M
    net = rn.Network()
    net.add(Mass("m1", ["x1"], m=M_KG), Spring("k1", ["x1", "ground"], k=k),
            ForceSource("f", ["x1", "ground"], waveform=rn.Sine(AMPLITUDE, HZ)))
    if damping:
        net.add(Damper("c1", ["x1", "ground"], c=damping))
    model = rn.Model(net)
    return model, k, _omega(model)


def _closed_form(k: float, w: float, t: float) -> tuple[mp.mpf, mp.mpf]:
    """(x, v) of x'' = -a k x + b sin(w t) from rest, a = 1/m and b = A/m the floats the engine
    holds (near resonance x at 7 s moves by 1e-13 between those and exact 1/m): x = c (sin w t
    - (w / w_n) sin w_n t), c = b / (a k - w^2), w_n^2 = a k; at w = w_n in floats c is 1e16
    and 40 digits still leave 24."""
    a, b, k, w, t = (mp.mpf(v) for v in (1.0 / M_KG, AMPLITUDE / M_KG, k, w, t))
    wn = mp.sqrt(a * k)
    c = b / (a * k - w ** 2)
    return c * (mp.sin(w * t) - w / wn * mp.sin(wn * t)), c * w * (mp.cos(w * t) - mp.cos(wn * t))


def _rel(a: float, b) -> float:
    return float(abs(mp.mpf(a) - b) / abs(b))


# ratio: 0.96 is the defect (the lead's random networks); 0.9999 keeps the sine split with
# |Y| ~ 1e4; 1.0 is exact resonance (the sine stays in the core: a Jordan block)
@pytest.mark.parametrize("ratio", [0.96, 0.9999, 1.0])
@pytest.mark.parametrize("T", [1e-3, 0.03, 1.3, 7.3])     # not at a zero of x or v
def test_mass_on_spring_from_rest_near_resonance(ratio, T):
    model, k, w = _oscillator(ratio)
    r = rn.simulate(model, t_end=T)
    x, v = _closed_form(k, w, T)
    got = r.series(["x1.v", "x1.x"], np.array([T]))
    assert _rel(got["x1.v"][0], v) < TOL and _rel(got["x1.x"][0], x) < TOL
    energies = r.element_energies()
    assert _rel(energies["m1"], M_KG * v * v / 2) < TOL
    assert _rel(energies["k1"], k * x * x / 2) < TOL
    assert _rel(-energies["f"], (M_KG * v * v + k * x * x) / 2) < TOL
    assert r.energy_balance_residual < TOL


def test_window_moments_from_rest_near_resonance():
    """Mean and mean square of the velocity and the displacement over [0, T] (mpmath quadrature
    of the closed form)."""
    model, k, w = _oscillator(0.96)
    T = 0.01
    r = rn.simulate(model, t_end=T)
    for name, part in (("x1.v", 1), ("x1.x", 0)):
        mean = mp.quad(lambda t: _closed_form(k, w, t)[part], [0, T]) / T
        square = mp.quad(lambda t: _closed_form(k, w, t)[part] ** 2, [0, T]) / T
        assert _rel(r.mean(name), mean) < TOL
        assert _rel(r.rms(name), mp.sqrt(square)) < TOL


def _van_loan_mp(A: mp.matrix, s0: mp.matrix, T: float) -> tuple[mp.matrix, mp.matrix, mp.matrix]:
    """(s(T), int_0^T s dt, int_0^T s s^T dt) of ds/dt = A s in mpmath: the exponentials of
    [[A, s0 s0^T], [0, -A^T]] and [[A, s0], [0, 0]]."""
    n = A.rows
    H = mp.zeros(2 * n, 2 * n)
    L = mp.zeros(n + 1, n + 1)
    for i in range(n):
        L[i, n] = s0[i]
        for j in range(n):
            H[i, j], H[n + i, n + j], H[i, n + j] = A[i, j], -A[j, i], s0[i] * s0[j]
            L[i, j] = A[i, j]
    E = mp.expm(H * T)
    Phi = E[:n, :n]
    P = E[:n, n:] * Phi.T
    S = mp.expm(L * T)[:n, n]
    return Phi * s0, S, P


def test_damped_oscillator_from_rest_near_resonance():
    """A light damper (zeta = 1e-4): energies, the damper's dissipation and the state against
    the state equations m v' = F - c v - F_k, F_k' = k v with F = A sin(w t) in mpmath."""
    c = 1.5e-3
    model, k, w = _oscillator(0.96, damping=c)
    m, A = mp.mpf(M_KG), mp.mpf(AMPLITUDE)
    Amat = mp.matrix([[-mp.mpf(c) / m, -1 / m, A / m, 0], [mp.mpf(k), 0, 0, 0], [0, 0, 0, mp.mpf(w)],
                      [0, 0, -mp.mpf(w), 0]])                                   # [v, F_k, sin, cos]
    for T in (2e-3, 0.05):
        sT, _, P = _van_loan_mp(Amat, mp.matrix([0, 0, 0, 1]), T)
        r = rn.simulate(model, t_end=T)
        e = r.element_energies()
        assert _rel(r.series(["x1.v"], np.array([T]))["x1.v"][0], sT[0]) < TOL
        assert _rel(e["m1"], m * sT[0] ** 2 / 2) < TOL
        assert _rel(e["k1"], sT[1] ** 2 / (2 * k)) < TOL
        assert _rel(e["c1"], c * P[0, 0]) < TOL
        assert _rel(-e["f"], A * P[0, 2]) < TOL
        assert r.energy_balance_residual < TOL


def test_series_rlc_from_rest_near_resonance():
    """A series RLC driven by a voltage source at 0.99 of its resonance, from rest: the
    inductor's current, each element's energy and the current's mean square against L i' = u -
    R i - v_C, C v_C' = i in mpmath."""
    L, C, R = 0.2, 5e-3, 0.05
    w = 0.99 / np.sqrt(L * C)
    net = rn.Network()
    net.add(VoltageSource("u", ["n1", "ground"], waveform=rn.Sine(2.0, w / (2 * np.pi))),
            Resistor("R", ["n1", "n2"], R=R), Inductor("L", ["n2", "n3"], L=L), Capacitor("C", ["n3", "ground"], C=C))
    model = rn.Model(net)
    w = _omega(model)
    Lm, Cm, Rm = mp.mpf(L), mp.mpf(C), mp.mpf(R)
    Amat = mp.matrix([[-Rm / Lm, -1 / Lm, 2 / Lm, 0], [1 / Cm, 0, 0, 0], [0, 0, 0, mp.mpf(w)],
                      [0, 0, -mp.mpf(w), 0]])                                   # [i, v_C, sin, cos]
    for T in (1e-3, 0.03):
        sT, S, P = _van_loan_mp(Amat, mp.matrix([0, 0, 0, 1]), T)
        r = rn.simulate(model, t_end=T)
        e = r.element_energies()
        assert _rel(r.series(["L.flow"], np.array([T]))["L.flow"][0], sT[0]) < TOL
        assert _rel(e["L"], Lm * sT[0] ** 2 / 2) < TOL
        assert _rel(e["C"], Cm * sT[1] ** 2 / 2) < TOL
        assert _rel(e["R"], Rm * P[0, 0]) < TOL
        assert _rel(r.mean("L.flow"), S[0] / T) < TOL
        assert _rel(r.rms("L.flow"), mp.sqrt(P[0, 0] / T)) < TOL
        assert r.energy_balance_residual < TOL


def test_cancellation_ratio_flags_only_the_cancelling_state():
    w0, w1 = np.array([1.0, 5.0]), np.array([1.0, 5.0])
    small, large = np.array([1e-3, 5.0]), np.array([1.0, 5.0])
    assert cancels(w0, w1, small, small, 100.0) and not cancels(w0, w1, large, large, 100.0)
    assert not cancels(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), 100.0)    # nothing there


def test_taylor_terms_reach_the_tail():
    for reach in (1e-6, 0.1, 0.5):
        j = unsplit_pieces._terms(reach)
        assert j >= 4 and reach ** j / mp.factorial(j) <= unsplit_pieces.TAIL
