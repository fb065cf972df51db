"""Dependent energy stores (DESIGN section 5, issue 2 item 3) against closed forms.

A store whose across (or flow) is fixed by sources and other stores is not a state; the
physics must still come out right: the force on a velocity source driving a mass straight
is -m ds/dt, inertias locked by a gear move as one, a spring in a cut-set with a force source
carries the source's force, a displacement source accelerates a mass with d^2s/dt^2, and a
velocity source moving at t = 0 shares its impulse by momentum balance (DESIGN section 4).
Sign conventions (DESIGN section 2): a source's flow runs a -> b through it; KCL at a node
sums the flows leaving it, so the flow of a source [x, ground] is minus what the rest of the
network draws from x.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import close

from regshock_net import Constant, Cosine, Network, Sine, simulate, steady_state
from regshock_net.components import (AngularVelocitySource, Damper, DisplacementSource, ForceSource,
                                     Gear, Inerter, Inertia, LeadScrew, Mass, RotationalDamper,
                                     Spring, TorqueSource, VelocitySource)

V0, FREQ, M = 0.3, 1.2, 4.0
W = 2 * math.pi * FREQ
T_END = 3 / FREQ
TT = np.linspace(0, T_END, 181)


# --- a mass driven straight by a velocity source ----------------------------------------------

def test_mass_driven_straight_by_velocity_source():
    c = 2.5
    net = Network("v-mass").add(VelocitySource("src", ["x", "ground"], waveform=Sine(amplitude=V0, frequency=FREQ)),
                                Mass("m", ["x"], m=M), Damper("d", ["x", "ground"], c=c))
    r = simulate(net, T_END, average_from=T_END - 1 / FREQ)
    s = r.series(["x", "x.x", "src.flow", "m.flow", "m.stored", "m.power", "src.power"], TT)
    v = V0 * np.sin(W * TT)
    dv = V0 * W * np.cos(W * TT)
    close(s["x"], v, 1e-12)
    close(s["x.x"], V0 / W * (1 - np.cos(W * TT)), 1e-9)
    close(s["m.flow"], M * dv, 1e-9)
    close(s["src.flow"], -(M * dv + c * v), 1e-9)          # force on the source: -(m ds/dt + c s)
    close(s["m.stored"], M * v**2 / 2, 1e-9)
    close(s["m.power"], M * v * dv, 1e-9)
    close(s["src.power"], -(M * dv + c * v) * v, 1e-9)
    assert r.mean_power("src") == pytest.approx(-c * V0**2 / 2, rel=1e-9)
    assert abs(r.mean_power("m")) < 1e-9 * c * V0**2
    assert r.energy_balance_residual < 1e-9
    assert r.initial_jump_energy == pytest.approx(0.0, abs=1e-15)


def test_mass_on_a_velocity_source_moving_at_t0_jumps_with_it():
    """Cosine source: the mass must be at V0 at t = 0+; the jump stores m V0^2 / 2."""
    net = Network("v-mass-cos").add(VelocitySource("src", ["x", "ground"], waveform=Cosine(amplitude=V0, frequency=FREQ)),
                                    Mass("m", ["x"], m=M))
    r = simulate(net, T_END)
    s = r.series(["x", "src.flow", "m.stored"], TT)
    close(s["x"], V0 * np.cos(W * TT), 1e-12)
    close(s["src.flow"], M * V0 * W * np.sin(W * TT), 1e-9)   # -m d/dt(V0 cos)
    assert r.initial_jump_energy == pytest.approx(M * V0**2 / 2, rel=1e-12)


def test_mass_driven_by_velocity_source_through_lead_screw():
    """Velocity source on the nut, inertia J on the screw: w = (2 pi / l) s and the force on
    the source is -(2 pi / l)^2 (J ds/dt + c_r s)."""
    lead, J, c_r = 0.01, 2e-3, 1e-3
    n = 2 * math.pi / lead
    net = Network("v-screw").add(
        VelocitySource("src", ["x", "ground"], waveform=Sine(amplitude=V0, frequency=FREQ)),
        LeadScrew("screw", ["x", "ground", "w", "ground"], l=lead),
        Inertia("J", ["w"], J=J), RotationalDamper("c", ["w", "ground"], c=c_r))
    r = simulate(net, T_END, average_from=T_END - 1 / FREQ)
    s = r.series(["x", "w", "w.x", "src.flow", "J.flow", "J.stored", "screw.port1.flow",
                  "screw.port2.flow"], TT)
    v, dv = V0 * np.sin(W * TT), V0 * W * np.cos(W * TT)
    close(s["w"], n * v, 1e-12)
    close(s["w.x"], n * V0 / W * (1 - np.cos(W * TT)), 1e-9)
    close(s["J.flow"], J * n * dv, 1e-9)
    close(s["src.flow"], -n**2 * (J * dv + c_r * v), 1e-9)
    close(s["J.stored"], J * (n * v) ** 2 / 2, 1e-9)
    # port 2 delivers -f2 = J dw/dt + c_r w into the shaft; port 1 takes f1 = -n f2
    close(-s["screw.port2.flow"], n * (J * dv + c_r * v), 1e-9)
    close(s["screw.port1.flow"], n**2 * (J * dv + c_r * v), 1e-9)
    assert r.mean_power("src") == pytest.approx(-n**2 * c_r * V0**2 / 2, rel=1e-9)
    assert r.mean_power("c") == pytest.approx(n**2 * c_r * V0**2 / 2, rel=1e-9)
    assert abs(r.mean_power("screw")) < 1e-9 * n**2 * c_r * V0**2
    assert r.energy_balance_residual < 1e-9


def test_angular_velocity_source_straight_on_inertia_steady_state():
    J = 0.05
    net = Network("w-J").add(AngularVelocitySource("src", ["w", "ground"], waveform=Sine(amplitude=2.0, frequency=FREQ)),
                             Inertia("J", ["w"], J=J))
    r = steady_state(net)
    assert r.mean_power("src") == pytest.approx(0.0, abs=1e-12)
    t = np.linspace(0, 1 / FREQ, 50)
    close(r.series(["src.flow"], t)["src.flow"], -J * 2.0 * W * np.cos(W * t), 1e-9)


# --- inertias locked together by a gear -------------------------------------------------------

@pytest.mark.parametrize("ratio", [3.0, -1.0, 0.4])
def test_inertias_locked_by_a_gear(ratio):
    """Torque T on J1, gear w2 = r w1, J2 on w2: J_eff = J1 + r^2 J2, one state."""
    J1, J2, Tq, c2 = 0.02, 0.05, 0.3, 0.01
    net = Network("locked").add(TorqueSource("T", ["w1", "ground"], waveform=Constant(level=Tq)),
                                Inertia("J1", ["w1"], J=J1), Gear("g", ["w1", "ground", "w2", "ground"], r=ratio),
                                Inertia("J2", ["w2"], J=J2), RotationalDamper("c", ["w2", "ground"], c=c2))
    Je, ce = J1 + ratio**2 * J2, ratio**2 * c2
    t = np.linspace(0, 10, 51)
    r = simulate(net, 10.0)
    s = r.series(["w1", "w2", "J2.flow", "g.port2.flow", "g.port1.flow", "J1.stored", "J2.stored"], t)
    w1 = Tq / ce * (1 - np.exp(-ce * t / Je))
    dw1 = Tq / Je * np.exp(-ce * t / Je)
    close(s["w1"], w1, 1e-9)
    close(s["w2"], ratio * w1, 1e-9)
    close(s["J2.flow"], J2 * ratio * dw1, 1e-9)
    # the gear's port 2 delivers -f2 = J2 dw2/dt + c2 w2; port 1 takes r times that
    close(-s["g.port2.flow"], J2 * ratio * dw1 + c2 * ratio * w1, 1e-9)
    close(s["g.port1.flow"], ratio * (J2 * ratio * dw1 + c2 * ratio * w1), 1e-9)
    close(s["J1.stored"] + s["J2.stored"], Je * w1**2 / 2, 1e-9)
    assert r.energy_balance_residual < 1e-9


@pytest.mark.parametrize("which", ["J1", "J2"])
def test_locked_inertias_share_an_initial_spin_by_angular_momentum(which):
    """One inertia spun to w0 before t = 0 is locked to the other through the gear: the
    angular momentum (referred to shaft 1) is conserved across the jump, the energy is not."""
    J1, J2, ratio, w0 = 0.02, 0.05, 2.0, 10.0
    net = Network("spin").add(Inertia("J1", ["w1"], J=J1), Gear("g", ["w1", "ground", "w2", "ground"], r=ratio),
                              Inertia("J2", ["w2"], J=J2), RotationalDamper("c", ["w1", "ground"], c=1e-3))
    net.set_initial(which, w0)
    Je = J1 + ratio**2 * J2
    L1 = J1 * w0 if which == "J1" else ratio * J2 * w0       # momentum referred to shaft 1
    w1_0 = L1 / Je
    r = simulate(net, 1.0)
    t = np.linspace(0, 1, 11)
    s = r.series(["w1", "w2"], t)
    w1 = w1_0 * np.exp(-1e-3 * t / Je)
    close(s["w1"], w1, 1e-9)
    close(s["w2"], ratio * w1, 1e-9)
    E_before = (J1 if which == "J1" else J2) * w0**2 / 2
    assert r.initial_jump_energy == pytest.approx(Je * w1_0**2 / 2 - E_before, rel=1e-9)
    assert r.initial_jump_energy < 0


# --- springs in a cut-set with a force source -------------------------------------------------

def test_spring_in_series_with_force_source():
    """Force F sin on node x, spring x-y, mass on y: the spring carries F(t) exactly,
    v_y = F (1 - cos w t) / (m w), v_x = v_y + (dF/dt) / k."""
    k, Fa = 200.0, 1.5
    net = Network("f-spring").add(ForceSource("F", ["x", "ground"], waveform=Sine(amplitude=Fa, frequency=FREQ)),
                                  Spring("k", ["x", "y"], k=k), Mass("m", ["y"], m=M))
    r = simulate(net, T_END + 0.2)
    s = r.series(["x", "y", "k.flow", "k.stored", "k.across", "y.x", "x.x"], TT)
    F = Fa * np.sin(W * TT)
    dF = Fa * W * np.cos(W * TT)
    vy = Fa * (1 - np.cos(W * TT)) / (M * W)
    close(s["k.flow"], F, 1e-9)
    close(s["k.stored"], F**2 / (2 * k), 1e-9)
    close(s["y"], vy, 1e-9)
    close(s["x"], vy + dF / k, 1e-9)
    close(s["k.across"], dF / k, 1e-9)
    close(s["y.x"], Fa * (TT / W - np.sin(W * TT) / W**2) / M, 1e-9)
    close(s["x.x"] - s["y.x"], F / k, 1e-9, scale=Fa / k)      # deflection = force / k
    assert r.energy_balance_residual < 1e-9


def test_two_springs_in_a_cut_set_with_a_force_source():
    """Force on x, springs x-y-z in series, damper z-ground: both springs carry F(t)."""
    k1, k2, c, Fa = 100.0, 300.0, 4.0, 2.0
    net = Network("cutset").add(ForceSource("F", ["x", "ground"], waveform=Sine(amplitude=Fa, frequency=FREQ)),
                                Spring("k1", ["x", "y"], k=k1), Spring("k2", ["y", "z"], k=k2),
                                Damper("d", ["z", "ground"], c=c))
    r = simulate(net, T_END, average_from=T_END - 1 / FREQ)
    s = r.series(["x", "y", "z", "k1.flow", "k2.flow"], TT)
    F, dF = Fa * np.sin(W * TT), Fa * W * np.cos(W * TT)
    close(s["k1.flow"], F, 1e-9)
    close(s["k2.flow"], F, 1e-9)
    close(s["z"], F / c, 1e-9)
    close(s["y"], F / c + dF / k2, 1e-9)
    close(s["x"], F / c + dF / k2 + dF / k1, 1e-9)
    assert r.mean_power("d") == pytest.approx(Fa**2 / (2 * c), rel=1e-9)
    assert r.mean_power("F") == pytest.approx(-Fa**2 / (2 * c), rel=1e-9)
    assert r.energy_balance_residual < 1e-9


def test_torsional_spring_flows_through_a_gear_cut_set():
    """Torque source on w1, gear to w2, torsional spring w2-w3, inertia on w3: the spring
    torque is fixed by the source through the gear: T_spring = T(t) / r."""
    from regshock_net.components import TorsionalSpring
    ratio, k, J, Ta = 2.0, 50.0, 0.1, 0.8
    net = Network("gear-cutset").add(
        TorqueSource("T", ["w1", "ground"], waveform=Sine(amplitude=Ta, frequency=FREQ)),
        Gear("g", ["w1", "ground", "w2", "ground"], r=ratio),
        TorsionalSpring("k", ["w2", "w3"], k=k), Inertia("J", ["w3"], J=J))
    r = simulate(net, T_END)
    s = r.series(["k.flow", "w3", "w1"], TT)
    Tk = Ta * np.sin(W * TT) / ratio
    close(s["k.flow"], Tk, 1e-9)
    w3 = Ta / ratio * (1 - np.cos(W * TT)) / (J * W)
    close(s["w3"], w3, 1e-9)
    close(s["w1"], (w3 + Ta / ratio * W * np.cos(W * TT) / k) / ratio, 1e-9)


# --- a displacement source on a mass (second derivative) --------------------------------------

def test_displacement_source_on_a_mass():
    """s = X sin(w t): velocity X w cos(w t) (jumps to X w at t = 0), force on the source
    -m d^2s/dt^2 = m X w^2 sin(w t), node displacement x.x = s(t) - s(0)."""
    X, ph = 0.02, 0.6
    net = Network("x-mass").add(DisplacementSource("src", ["x", "ground"], waveform=Sine(amplitude=X, frequency=FREQ, phase=ph)),
                                Mass("m", ["x"], m=M))
    r = simulate(net, T_END)
    s = r.series(["x", "x.x", "src.flow", "m.flow", "src.across"], TT)
    arg = W * TT + ph
    close(s["x"], X * W * np.cos(arg), 1e-12)
    close(s["src.across"], X * W * np.cos(arg), 1e-12)
    close(s["x.x"], X * (np.sin(arg) - math.sin(ph)), 1e-9)
    close(s["m.flow"], -M * X * W**2 * np.sin(arg), 1e-9)
    close(s["src.flow"], M * X * W**2 * np.sin(arg), 1e-9)
    assert r.initial_jump_energy == pytest.approx(M * (X * W * math.cos(ph)) ** 2 / 2, rel=1e-12)


def test_displacement_source_through_spring_and_on_mass_steady_state():
    """Displacement source on a mass in parallel with a damper: mean power c (X w)^2 / 2."""
    X, c = 0.01, 30.0
    net = Network("x-mass-d").add(DisplacementSource("src", ["x", "ground"], waveform=Sine(amplitude=X, frequency=FREQ)),
                                  Mass("m", ["x"], m=M), Damper("d", ["x", "ground"], c=c))
    r = steady_state(net)
    assert r.mean_power("d") == pytest.approx(c * (X * W) ** 2 / 2, rel=1e-9)
    assert r.mean_power("src") == pytest.approx(-c * (X * W) ** 2 / 2, rel=1e-9)


# --- an inerter between a velocity source and a mass: momentum sharing at t = 0 ---------------

@pytest.mark.parametrize("b", [1.0, 4.0, 25.0])
def test_inerter_between_velocity_source_and_mass_shares_impulse(b):
    """Constant source v0 on node a from t = 0, inerter a-y, mass m on y, damper c on y:
    impulse balance gives v_y(0+) = b v0 / (b + m); afterwards (m + b) v_y' + c v_y = b v0' = 0,
    so v_y = b v0 / (b + m) exp(-c t / (m + b))."""
    m, c, v0 = 3.0, 2.0, 0.5
    net = Network("share").add(VelocitySource("src", ["a", "ground"], waveform=Constant(level=v0)),
                               Inerter("b", ["a", "y"], b=b), Mass("m", ["y"], m=m),
                               Damper("d", ["y", "ground"], c=c))
    r = simulate(net, 5.0)
    t = np.linspace(0, 5, 51)
    s = r.series(["a", "y", "y.x", "a.x", "b.flow", "src.flow"], t)
    tau = (m + b) / c
    vy = b * v0 / (b + m) * np.exp(-t / tau)
    close(s["a"], v0 + 0 * t, 1e-12)
    close(s["y"], vy, 1e-9)
    close(s["y.x"], b * v0 / (b + m) * tau * (1 - np.exp(-t / tau)), 1e-9)
    close(s["a.x"], v0 * t, 1e-9)
    # inerter force b d(v_a - v_y)/dt = -b v_y' = c b v_y / (m + b) after the jump
    close(s["b.flow"], c * b * vy / (m + b), 1e-9)
    close(s["src.flow"], -c * b * vy / (m + b), 1e-9)
    E_after = 0.5 * b * (v0 - vy[0]) ** 2 + 0.5 * m * vy[0] ** 2
    assert E_after == pytest.approx(0.5 * v0**2 * b * m / (b + m))
    assert r.initial_jump_energy == pytest.approx(E_after, rel=1e-9)


def test_inerter_between_sinusoidal_velocity_source_and_mass():
    """Cosine source V0 cos(w t) through an inerter into a mass: v_y = b s / (b + m) for all
    t (the t = 0 jump makes the constant zero); force on the source -(b m / (b + m)) ds/dt."""
    b, m = 2.0, 6.0
    net = Network("share-cos").add(VelocitySource("src", ["a", "ground"], waveform=Cosine(amplitude=V0, frequency=FREQ)),
                                   Inerter("b", ["a", "y"], b=b), Mass("m", ["y"], m=m))
    r = simulate(net, T_END)
    s = r.series(["y", "src.flow", "b.stored", "m.stored"], TT)
    sv = V0 * np.cos(W * TT)
    ds = -V0 * W * np.sin(W * TT)
    close(s["y"], b * sv / (b + m), 1e-9)
    close(s["src.flow"], -(b * m / (b + m)) * ds, 1e-9)
    close(s["b.stored"] + s["m.stored"], 0.5 * (b * m / (b + m)) * sv**2, 1e-9)
    assert r.initial_jump_energy == pytest.approx(0.5 * (b * m / (b + m)) * V0**2, rel=1e-9)


def test_inertias_on_an_angular_velocity_source_and_behind_a_gear():
    """Angular velocity source on w1 driving an inertia through a gear (dependent store behind a
    transformer) in parallel with an inertia on the source node: both follow the source."""
    ratio, J1, J2 = -1.5, 0.02, 0.03
    net = Network("w-gear").add(
        AngularVelocitySource("src", ["w1", "ground"], waveform=Sine(amplitude=1.0, frequency=FREQ)),
        Inertia("J1", ["w1"], J=J1), Gear("g", ["w1", "ground", "w2", "ground"], r=ratio), Inertia("J2", ["w2"], J=J2))
    r = simulate(net, T_END)
    s = r.series(["w2", "src.flow"], TT)
    close(s["w2"], ratio * np.sin(W * TT), 1e-12)
    close(s["src.flow"], -(J1 + ratio**2 * J2) * W * np.cos(W * TT), 1e-9)


def test_energy_residual_of_lossless_network_returning_to_rest():
    """Force F sin on a spring in series with a mass over whole periods: every element's net
    energy over the window is 0 (roundoff), nothing dissipates, the stored energy returns to 0.
    The balance holds exactly, so the reported residual should be tiny, not 1."""
    net = Network("f-spring").add(ForceSource("F", ["x", "ground"], waveform=Sine(amplitude=1.5, frequency=FREQ)),
                                  Spring("k", ["x", "y"], k=200.0), Mass("m", ["y"], m=M))
    r = simulate(net, T_END)
    assert r.energy_balance_residual < 1e-9


def test_steady_state_residual_of_dependent_capacitor_on_voltage_source():
    from regshock_net.components import Capacitor, Resistor, VoltageSource
    net = Network("rc").add(VoltageSource("u", ["n0", "n1"], waveform=Sine(amplitude=0.1, frequency=0.2)),
                            Capacitor("C", ["n1", "n0"], C=0.1), Resistor("R0", ["n0", "ground"], R=0.1),
                            Resistor("R1", ["n1", "ground"], R=0.1))
    r = steady_state(net)
    # the powers are right (the orbit is exact) ...
    assert r.mean_power("R0") == pytest.approx(0.1**2 / 4 / (2 * 0.1), rel=1e-9)
    assert abs(r.mean_power("C")) < 1e-12
    # ... but the reported residual is not
    assert r.steady_state_residual < 1e-9


# --- impulses through transformers and given initial values ------------------------------------

def test_velocity_source_moving_at_t0_spins_inertia_behind_lead_screw():
    """Cosine velocity source on the nut: the screw inertia starts at (2 pi / l) V0."""
    lead, J = 0.01, 2e-3
    n = 2 * math.pi / lead
    net = Network("jump-screw").add(VelocitySource("src", ["x", "ground"], waveform=Cosine(amplitude=V0, frequency=FREQ)),
                                    LeadScrew("screw", ["x", "ground", "w", "ground"], l=lead), Inertia("J", ["w"], J=J))
    r = simulate(net, T_END)
    close(r.series(["w"], TT)["w"], n * V0 * np.cos(W * TT), 1e-12)
    assert r.initial_jump_energy == pytest.approx(J * (n * V0) ** 2 / 2, rel=1e-12)


def test_inerter_shares_impulse_with_inertia_behind_lead_screw():
    """Constant v0 from t = 0 through an inerter b into a nut whose screw turns J: the nut sees
    b_J = (2 pi / l)^2 J, so v_nut(0+) = b v0 / (b + b_J) and w = (2 pi / l) v_nut (no damping)."""
    lead, J, b, v0 = 0.01, 2e-3, 5.0, 0.4
    n = 2 * math.pi / lead
    bJ = n**2 * J
    net = Network("share-screw").add(VelocitySource("src", ["a", "ground"], waveform=Constant(level=v0)),
                                     Inerter("b", ["a", "y"], b=b), LeadScrew("screw", ["y", "ground", "w", "ground"], l=lead),
                                     Inertia("J", ["w"], J=J))
    r = simulate(net, 2.0)
    t = np.linspace(0, 2, 9)
    s = r.series(["y", "w"], t)
    vy = b * v0 / (b + bJ)
    close(s["y"], vy + 0 * t, 1e-9)
    close(s["w"], n * vy + 0 * t, 1e-9)
    assert r.initial_jump_energy == pytest.approx(0.5 * b * (v0 - vy) ** 2 + 0.5 * bJ * vy**2, rel=1e-9)


def test_initial_value_of_a_mass_held_by_a_velocity_source_is_overridden():
    """A mass moving at 2 m/s before t = 0 on a source that starts at 0: the source wins and the
    kinetic energy m 2^2 / 2 is lost in the jump."""
    net = Network("held").add(VelocitySource("src", ["x", "ground"], waveform=Sine(amplitude=V0, frequency=FREQ)),
                              Mass("m", ["x"], m=M))
    net.set_initial("m", 2.0)
    r = simulate(net, T_END)
    close(r.series(["x"], TT)["x"], V0 * np.sin(W * TT), 1e-12)
    assert r.initial_jump_energy == pytest.approx(-M * 2.0**2 / 2, rel=1e-12)


# --- flow stores in a cut-set with different initial values: the across-impulse balance -------

def _series_coils(L1, L2, i1, i2, R, diode=False):
    from regshock_net.components import Diode, Inductor, Resistor
    net = Network("series-coils").add(Inductor("l1", ["a", "b"], L=L1), Inductor("l2", ["b", "c" if diode else "ground"], L=L2),
                                      Resistor("r", ["a", "ground"], R=R))
    if diode:
        net.add(Diode("d", ["c", "ground"]))          # conducts the coils' current from c to ground
    net.set_initial("l1", i1)
    net.set_initial("l2", i2)
    return net


@pytest.mark.parametrize("diode", [False, True])
def test_coils_in_series_with_different_currents_keep_their_flux_linkage(diode):
    """Coils L1, L2 in series (a cut-set of flow stores) given currents i1, i2 before t = 0: the
    loop's flux linkage is kept, i+ = (L1 i1 + L2 i2) / (L1 + L2), and then the current decays
    through R, i = i+ exp(-R t / (L1 + L2)); the jump loses L1 L2 (i1 - i2)^2 / 2 (L1 + L2)
    (the dual of two capacitors sharing charge). Before, the current of one coil was kept (3 A
    here) and the jump *gained* 4 J. Through a diode the start is decided by the switching
    logic, with the same jump."""
    L1, L2, i1, i2, R = 1.0, 3.0, 1.0, 3.0, 2.0
    r = simulate(_series_coils(L1, L2, i1, i2, R, diode), 1.0)
    i0 = (L1 * i1 + L2 * i2) / (L1 + L2)
    t = np.linspace(0, 1, 11)
    s = r.series(["l1.flow", "l2.flow"], t)
    close(s["l1.flow"], i0 * np.exp(-R * t / (L1 + L2)), 1e-12)
    close(s["l2.flow"], s["l1.flow"], 1e-12)
    assert r.initial_jump_energy == pytest.approx(-L1 * L2 * (i1 - i2) ** 2 / (2 * (L1 + L2)), rel=1e-12)
    assert r.energy_balance_residual < 1e-12


def test_springs_in_series_with_different_forces_keep_their_total_deflection():
    """The mechanical dual: springs k1, k2 in series (no mass between) with forces f1, f2: the
    deflection f1/k1 + f2/k2 is kept, f+ = (f1/k1 + f2/k2) / (1/k1 + 1/k2), and the force
    then relaxes through the damper with time constant c (1/k1 + 1/k2)."""
    k1, k2, f1, f2, c = 1.0, 3.0, 1.0, 3.0, 0.5
    net = Network("series-springs").add(Spring("k1", ["a", "b"], k=k1), Spring("k2", ["b", "ground"], k=k2),
                                        Damper("d", ["a", "ground"], c=c))
    net.set_initial("k1", f1)
    net.set_initial("k2", f2)
    r = simulate(net, 1.0)
    compliance = 1 / k1 + 1 / k2
    f0 = (f1 / k1 + f2 / k2) / compliance
    t = np.linspace(0, 1, 11)
    close(r.series(["k1.flow"], t)["k1.flow"], f0 * np.exp(-t / (c * compliance)), 1e-12)
    before = f1 ** 2 / (2 * k1) + f2 ** 2 / (2 * k2)
    assert r.initial_jump_energy == pytest.approx(f0 ** 2 * compliance / 2 - before, rel=1e-12)


def test_a_spring_given_a_force_its_force_source_contradicts_takes_the_source_value():
    """A spring in series with a force source carries the source's force from t = 0+ whatever
    its initial value (the source takes the displacement jump)."""
    k, F0, c = 50.0, 2.0, 4.0
    net = Network("held-spring").add(ForceSource("F", ["x", "ground"], waveform=Constant(F0)),
                                     Spring("k", ["x", "y"], k=k), Damper("d", ["y", "ground"], c=c))
    net.set_initial("k", 7.0)
    r = simulate(net, 0.5)
    close(r.series(["k.flow"], np.linspace(0, 0.5, 6))["k.flow"], np.full(6, F0), 1e-12)
    assert r.initial_jump_energy == pytest.approx((F0 ** 2 - 7.0 ** 2) / (2 * k), rel=1e-12)


SCREW_JUMP = """
regshock: 1
name: screw-jump
parameters: {lead: 1e-5 m, b_2: 70 kg}
elements:
  - {name: road, type: velocity_source, nodes: [r, ground], waveform: {shape: constant, value: 1}}
  - {name: primary, type: inerter, nodes: [body, r], b: 60}
  - {name: screw, type: lead_screw, nodes: [body, r, w, ground], l: lead}
  - {name: g, type: gear, nodes: [w, ground, w_g, ground], r: 1}
  - {name: generator, type: rotational_inerter, nodes: [w_g, ground], b: b_2*(lead/(2*pi))**2}
  - {name: sprung, type: mass, nodes: [body], m: 240}
"""


@pytest.mark.parametrize("lead", [1e-5, 1e-3, 2 * math.pi, 1e4])
def test_a_velocity_step_through_a_lead_screw_shares_momentum_at_any_lead(lead):
    """A 1 m/s road step through an inerter (60 kg) and a lead screw turning a flywheel whose
    reflected inertance is 70 kg whatever the lead: v_body(0+) = 130 / 370 m/s and the stored
    energy after the jump is the same for every lead. At a 10 um lead (ratio 6e5 rad/m, a
    1.8e-10 kg m^2 flywheel) the momentum balance used to lose the flywheel (v_body = 1)."""
    from regshock_net import loads_netlist
    net = loads_netlist(SCREW_JUMP, {"lead": repr(lead)}).network
    r = simulate(net, 0.01)
    v = 130 / 370
    assert r.series(["body"], np.array([0.0]))["body"][0] == pytest.approx(v, rel=1e-12)
    stored = 0.5 * 240 * v ** 2 + 0.5 * 60 * (1 - v) ** 2 + 0.5 * 70 * (1 - v) ** 2
    assert r.initial_jump_energy == pytest.approx(stored, rel=1e-12)
