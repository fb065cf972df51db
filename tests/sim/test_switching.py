"""Exact hybrid switching (issue 3) against independent references.

References used here share no code with the engine:
- closed forms of the thesis: the disengagement instant t1 (eq 3-43), the generator's free
  decay while disengaged (eq 3-49), the re-engagement condition (eq 3-50, solved here with
  brentq) and the energy identity of eq 3-69;
- an event-driven scipy ``solve_ivp`` integration of a Coulomb stick-slip oscillator written
  in this file;
- the same network built from primitives and from the shipped macros (they must agree to
  rounding, 1e-12).

The reversal, ideal-bridge and stick-slip tests pinned an engine bug when they were written (a
guard whose terms all vanish at the event was never "at its boundary"); it was fixed by the
norm-wise zero floor of ``switching._zero_tolerance``. See docs/thesis_cases.md, "Engine issues".
"""
from __future__ import annotations

import json
import os
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import regshock_net as rn
from helpers import add_mmr
from regshock_net import SimulationError
from regshock_net.components import (AngularVelocitySource, BridgeRectifier, CoulombFriction,
                                     DcGenerator, Diode, ForceSource, Inertia, Mass, Mmr,
                                     Resistor, RotationalDamper, Spring, TorqueSource)
from regshock_net.sim.model import Model
from regshock_net.sim.trajectory import Event, run
from regshock_net.sim.event_location import grid_step
from regshock_net.sim.switching import SwitchingLogic

from helpers import NETLISTS, ROOT
MODELS = ROOT / "models"

def rel_err(got: float, expected: float) -> float:
    return abs(got - expected) / abs(expected)


# ---------------------------------------------------------------------------------------------
# networks
# ---------------------------------------------------------------------------------------------

def velocity_rig(W=0.55, f=1.0, J=1.21, c_e=1.0, primitives=False, name="rig") -> rn.Network:
    """Thesis 3.2.2: shaft speed W cos(2 pi f t) -> MMR -> generator J loaded by c_e."""
    net = rn.Network(name)
    net.add(AngularVelocitySource("shaft", ["w_in", "ground"], waveform=rn.Cosine(amplitude=W, frequency=f)))
    add_mmr(net, "w_in", "w_g", primitives)
    net.add(Inertia("generator", ["w_g"], J=J), RotationalDamper("load", ["w_g", "ground"], c=c_e))
    return net


def torque_rig(T0=1.0, f=10.0, J_2=0.105, c_m=15.0, J_g=0.221, c_e=1.0, primitives=False) -> rn.Network:
    """Thesis 3.2.3: T0 sin(2 pi f t) on the primary inertia J_2 (with c_m) -> MMR -> J_g, c_e."""
    net = rn.Network("torque-rig")
    net.add(TorqueSource("torque", ["w_in", "ground"], waveform=rn.Sine(amplitude=T0, frequency=f)),
            Inertia("primary", ["w_in"], J=J_2), RotationalDamper("mechanical", ["w_in", "ground"], c=c_m))
    add_mmr(net, "w_in", "w_g", primitives)
    net.add(Inertia("generator", ["w_g"], J=J_g), RotationalDamper("electrical", ["w_g", "ground"], c=c_e))
    return net


K_TABLE_4_1 = 0.114 * 0.02 * 2 * math.pi / (0.025 * 10)   # V s/rad: V_max = 0.3600432 f (thesis_cases.md)


def bridge_rig(f=10.0, v_f=0.35, k=K_TABLE_4_1, R_L=1.0, primitives=False) -> rn.Network:
    """Thesis 4.2: a shaft swinging one radian at f drives a DC machine k into a full-wave
    diode bridge and a load R_L: EMF k 2 pi f sin(2 pi f t)."""
    net = rn.Network("bridge-rig")
    net.add(AngularVelocitySource("shaft", ["w", "ground"], waveform=rn.Sine(amplitude=2 * math.pi * f, frequency=f)),
            DcGenerator("generator", ["w", "ground", "p", "n"], k=k))
    if primitives:
        for name, nodes in {"d1": ["p", "dc"], "d2": ["n", "dc"], "d3": ["ground", "p"],
                            "d4": ["ground", "n"]}.items():
            net.add(Diode(name, nodes, v_f=v_f))
    else:
        net.add(BridgeRectifier("bridge", ["p", "n", "dc", "ground"], v_f=v_f))
    net.add(Resistor("load", ["dc", "ground"], R=R_L))
    return net


# ---------------------------------------------------------------------------------------------
# independent closed forms for the velocity-source MMR (thesis eqs 3-43, 3-49, 3-50)
# ---------------------------------------------------------------------------------------------

def t1_closed_form(c_e, J, f):
    """eq 3-43 with k = 0: disengagement instant under a cosine shaft speed."""
    w = 2 * math.pi * f
    return math.atan(c_e / (w * J)) / w


def t2_closed_form(W, c_e, J, f):
    """eq 3-50: the generator, decaying from W cos(w t1) (eq 3-49), is caught by |W cos(w t)|."""
    w = 2 * math.pi * f
    t1 = t1_closed_form(c_e, J, f)
    w_off = W * math.cos(w * t1)
    g = lambda t: w_off * math.exp(-c_e / J * (t - t1)) - abs(W * math.cos(w * t))  # noqa: E731
    T = 1 / f
    return brentq(g, T / 4, T / 2, xtol=1e-15, rtol=4 * np.finfo(float).eps)


CASES_T1 = [  # (W, f, J, c_e)
    (0.55, 1.0, 1.21, 1.0),
    (0.55, 1.0, 1.21, 10.0),
    (2.2, 4.0, 1.21, 1.0),
    (0.55, 1.0, 0.121, 1.0),
    (1.0, 2.0, 3.21, 20.0),
]


@pytest.fixture(scope="module")
def velocity_runs():
    """Transients over 2.5 periods (from the consistent start) for CASES_T1."""
    return {case: rn.simulate(velocity_rig(*case[:1], f=case[1], J=case[2], c_e=case[3]), 2.5 / case[1])
            for case in CASES_T1}


@pytest.mark.parametrize("case", CASES_T1, ids=lambda c: f"W={c[0]},f={c[1]},J={c[2]},ce={c[3]}")
def test_disengagement_instant_eq_3_43(velocity_runs, case):
    W, f, J, c_e = case
    r = velocity_runs[case]
    t1 = t1_closed_form(c_e, J, f)
    half = 0.5 / f
    offs = [e for e in r.events if e.state == "off"]
    # k-th disengagement at t1 + k pi / w (forward clutch for even k, backward for odd k)
    assert len(offs) == 5
    for k, e in enumerate(offs):
        assert abs(e.t - (t1 + k * half)) <= 1e-10 * max(1.0, e.t), (k, e, t1 + k * half)
        assert e.element == ("rectifier.forward" if k % 2 == 0 else "rectifier.backward")
    pairs = r.switching_instants("rectifier")
    for k, (t_off, _) in enumerate(pairs):
        assert abs(t_off - (t1 + k * half)) <= 1e-10 * max(1.0, t_off)


@pytest.mark.parametrize("case", CASES_T1, ids=lambda c: f"W={c[0]},f={c[1]},J={c[2]},ce={c[3]}")
def test_reengagement_instant_eq_3_50(velocity_runs, case):
    W, f, J, c_e = case
    r = velocity_runs[case]
    t2 = t2_closed_form(W, c_e, J, f)
    pairs = r.switching_instants("rectifier")
    ons = [p[1] for p in pairs if not math.isnan(p[1])]
    assert len(ons) == 5                            # t2 + k pi / w, k = 0..4, all before 2.5 T
    for k, t_on in enumerate(ons):
        assert abs(t_on - (t2 + k * 0.5 / f)) <= 1e-10 * max(1.0, t_on), (k, t_on, t2 + k * 0.5 / f)
    on_events = [e for e in r.events if e.state == "on"]
    # after a forward (positive) half cycle the backward clutch catches the generator, and so on
    assert [e.element for e in on_events] == ["rectifier.backward", "rectifier.forward"] * 2 + \
        ["rectifier.backward"]


def test_consistent_start_generator_jumps_to_shaft_speed(velocity_runs):
    """DESIGN 4: a generator locked by an engaged clutch to a moving input starts at its speed;
    the jump's energy 0.5 J W^2 is reported apart."""
    case = CASES_T1[0]
    W, f, J, c_e = case
    r = velocity_runs[case]
    assert r.trajectory.initial_modes == {"rectifier.forward": "on", "rectifier.backward": "off"}
    assert r.series(["w_g"], np.array([0.0]))["w_g"][0] == pytest.approx(W, rel=1e-13)
    assert r.initial_jump_energy == pytest.approx(0.5 * J * W**2, rel=1e-12)


def test_energy_while_disengaged_eq_3_69():
    """The load's energy over one disengaged interval equals the generator's kinetic energy
    change 0.5 J (w_off^2 - w_on^2) (eq 3-69), and the closed form of the free decay."""
    W, f, J, c_e = 0.55, 1.0, 1.21, 1.0
    r = rn.simulate(velocity_rig(W, f, J, c_e), 1.5, average_from=0.5)
    assert r.energy_balance_residual < 1e-12
    (t_off, t_on), *_ = r.switching_instants("rectifier")
    w = 2 * math.pi * f
    w_off, w_on = W * math.cos(w * t_off), abs(W * math.cos(w * t_on))
    kinetic = 0.5 * J * (w_off**2 - w_on**2)
    # free decay (eq 3-49) integrated in closed form: c_e int w_off^2 exp(-2 c_e (t-t1)/J) dt
    decay = 0.5 * J * w_off**2 * (1 - math.exp(-2 * c_e / J * (t_on - t_off)))
    assert kinetic == pytest.approx(decay, rel=1e-12)
    # exact window integral of the engine
    win = r.trajectory.window(t_off, t_on)
    assert win.energy["load"] == pytest.approx(kinetic, rel=1e-11)
    assert win.energy["shaft"] == pytest.approx(0.0, abs=1e-14)     # source disconnected
    assert win.energy_balance_residual < 1e-11
    # the same from sampled series: load power and the generator's stored energy
    ts = np.linspace(t_off, t_on, 4001)
    s = r.series(["load.power", "generator.stored", "w_g"], ts)
    from scipy.integrate import simpson
    assert simpson(s["load.power"], x=ts) == pytest.approx(kinetic, rel=1e-9)
    assert s["generator.stored"][0] - s["generator.stored"][-1] == pytest.approx(kinetic, rel=1e-9)
    # generator speed is eq 3-49 inside the interval
    expected = w_off * np.exp(-c_e / J * (ts[1:-1] - t_off))
    assert np.max(np.abs(s["w_g"][1:-1] - expected)) <= 1e-12 * W
    # and eq 3-69's right side: J int_{t2}^{t1+T/2} w_in w_in' dt = 0.5 J (w_in(t1+T/2)^2 - w_in(t2)^2)
    rhs = 0.5 * J * ((W * math.cos(w * (t_off + 0.5 / f)))**2 - (W * math.cos(w * t_on))**2)
    assert win.energy["load"] == pytest.approx(rhs, rel=1e-11)


def test_energy_balance_across_switching_torque_rig():
    r = rn.simulate(torque_rig(), 0.6, average_from=0.3)
    assert len(r.events) > 10
    assert r.energy_balance_residual < 1e-10
    # the ideal MMR and the clutches absorb nothing
    for name in ("rectifier", "rectifier.forward", "rectifier.backward", "rectifier.direct"):
        assert abs(r.mean_power(name)) < 1e-15


# ---------------------------------------------------------------------------------------------
# primitives vs macros (exact agreement)
# ---------------------------------------------------------------------------------------------

def _same_run(ra, rb, rename, quantities, t_end, power_names):
    ev_a = [(e.t, rename.get(e.element, e.element), e.state) for e in ra.events]
    ev_b = [(e.t, e.element, e.state) for e in rb.events]
    assert len(ev_a) == len(ev_b) > 0
    for (ta, na, sa), (tb, nb, sb) in zip(ev_a, ev_b):
        assert (na, sa) == (nb, sb)
        assert abs(ta - tb) <= 1e-12 * max(1.0, ta)
    for n in power_names:
        pa, pb = ra.mean_power(n), rb.mean_power(n)
        assert abs(pa - pb) <= 1e-12 * max(abs(pa), 1e-300), n
    ts = np.linspace(0, t_end, 257)
    sa, sb = ra.series(quantities, ts), rb.series(quantities, ts)
    for q in quantities:
        a, b = sa[q], sb[q]
        assert np.array_equal(np.isnan(a), np.isnan(b)), q
        ok = ~np.isnan(a)
        assert np.max(np.abs(a[ok] - b[ok]), initial=0.0) <= 1e-12 * max(np.max(np.abs(a[ok]), initial=0), 1), q


def test_mmr_primitives_equal_macro_velocity_source():
    ra = rn.simulate(velocity_rig(primitives=True), 3.0, average_from=2.0)
    rb = rn.simulate(velocity_rig(), 3.0, average_from=2.0)
    _same_run(ra, rb, {"c_plus": "rectifier.forward", "c_minus": "rectifier.backward"},
              ["w_g", "w_in", "load.power", "generator.stored"], 3.0, ["load", "shaft", "generator"])
    assert ra.mean_power("load") == pytest.approx(0.2339402263113461, rel=1e-9)   # T3-3/ce=1


def test_mmr_primitives_equal_macro_torque_source():
    ra = rn.simulate(torque_rig(primitives=True), 0.4, average_from=0.2)
    rb = rn.simulate(torque_rig(), 0.4, average_from=0.2)
    _same_run(ra, rb, {"c_plus": "rectifier.forward", "c_minus": "rectifier.backward"},
              ["w_g", "w_in", "electrical.power"], 0.4, ["electrical", "mechanical", "torque"])


def test_bridge_primitives_equal_macro():
    ra = rn.simulate(bridge_rig(primitives=True), 0.25, average_from=0.05)
    rb = rn.simulate(bridge_rig(), 0.25, average_from=0.05)
    _same_run(ra, rb, {f"d{i}": f"bridge.d{i}" for i in range(1, 5)}, ["dc", "p", "n", "load.power"],
              0.25, ["load", "shaft"])


# ---------------------------------------------------------------------------------------------
# simultaneous events
# ---------------------------------------------------------------------------------------------

def test_bridge_leg_switches_together():
    """With v_f > 0 the two diodes of a conducting path (d1 with d4, d2 with d3) turn on and
    off at the same instant: the thesis's t_lower / t_upper (eqs 4-9, 4-10)."""
    f, v_f = 10.0, 0.35
    r = rn.simulate(bridge_rig(f=f, v_f=v_f), 0.1, average_from=0.0)
    ev = r.events
    assert len(ev) == 8 and len(ev) % 2 == 0
    V_max = K_TABLE_4_1 * 2 * math.pi * f
    w = 2 * math.pi * f
    t_a = math.asin(2 * v_f / V_max) / w          # |V_max sin(w t)| = 2 v_f (whole-bridge drop)
    expected = []
    for k in range(2):
        base = k * 0.5 / f
        pair = ("bridge.d1", "bridge.d4") if k == 0 else ("bridge.d2", "bridge.d3")
        expected += [(base + t_a, pair, "on"), (base + 0.5 / f - t_a, pair, "off")]
    for (t, pair, state), (e1, e2) in zip(expected, zip(ev[0::2], ev[1::2])):
        assert e1.t == e2.t                         # handled together: the very same instant
        assert {e1.element, e2.element} == set(pair)
        assert e1.state == e2.state == state
        assert abs(e1.t - t) <= 1e-10


def test_both_clutches_switch_at_reversal():
    """An MMR driving a pure damper never disengages: at every reversal of the shaft both
    clutches change state at once (forward off + backward on); P = c_e W^2 / 2."""
    W, f, c_e = 0.55, 1.0, 1.0
    net = rn.Network("reversal")
    net.add(AngularVelocitySource("shaft", ["w_in", "ground"], waveform=rn.Sine(amplitude=W, frequency=f)),
            Mmr("rectifier", ["w_in", "ground", "w_g", "ground"]),
            RotationalDamper("load", ["w_g", "ground"], c=c_e))
    r = rn.simulate(net, 1.75, average_from=0.0 + 0.75)
    assert r.mean_power("load") == pytest.approx(c_e * W**2 / 2, rel=1e-10)
    by_time: dict[float, set] = {}
    for e in r.events:
        by_time.setdefault(round(e.t, 9), set()).add((e.element, e.state))
    assert by_time[0.5] == {("rectifier.forward", "off"), ("rectifier.backward", "on")}
    assert by_time[1.0] == {("rectifier.forward", "on"), ("rectifier.backward", "off")}
    assert by_time[1.5] == {("rectifier.forward", "off"), ("rectifier.backward", "on")}


def test_ideal_bridge_all_four_diodes_at_zero_crossing():
    """v_f = 0: at each EMF zero crossing one path turns off and the other on (4 events at one
    instant); P = V_max^2 / (2 R_L)."""
    f = 10.0
    r = rn.simulate(bridge_rig(f=f, v_f=0.0), 0.2, average_from=0.1)
    V_max = K_TABLE_4_1 * 2 * math.pi * f
    assert r.mean_power("load") == pytest.approx(V_max**2 / 2, rel=1e-10)
    at = [e for e in r.events if abs(e.t - 0.05) < 1e-9]
    assert {(e.element, e.state) for e in at} == {("bridge.d1", "off"), ("bridge.d4", "off"),
                                                 ("bridge.d2", "on"), ("bridge.d3", "on")}


# ---------------------------------------------------------------------------------------------
# floating AC side: every diode off
# ---------------------------------------------------------------------------------------------

def test_bridge_every_diode_off_floats():
    """V_max = 0.36 V < 2 v_f: the bridge never conducts (Table 4-2, 1 Hz). The all-off mode
    leaves the AC potentials undetermined: they read NaN; only the DC side is defined."""
    r = rn.steady_state(bridge_rig(f=1.0))
    assert r.events == []
    assert set(r.trajectory.initial_modes.values()) == {"off"}
    assert r.mean_power("load") == 0.0
    assert r.mean("dc") == 0.0
    ts = np.linspace(0, 1, 11)
    s = r.series(["p", "n", "dc", "load.power", "w", "generator.machine.port2.across"], ts)
    assert np.all(np.isnan(s["p"])) and np.all(np.isnan(s["n"]))
    assert np.all(s["dc"] == 0) and np.all(s["load.power"] == 0)
    w = 2 * math.pi * np.sin(2 * math.pi * ts)
    assert np.allclose(s["w"], w, atol=1e-12)
    # the EMF p - n is determined although p and n are not
    assert np.allclose(s["generator.machine.port2.across"], K_TABLE_4_1 * w, atol=1e-12)


def test_bridge_potentials_nan_only_while_all_off():
    f, v_f = 10.0, 0.35
    r = rn.steady_state(bridge_rig(f=f, v_f=v_f))
    V_max = K_TABLE_4_1 * 2 * math.pi * f
    w = 2 * math.pi * f
    t_a = math.asin(2 * v_f / V_max) / w
    conducting = np.array([0.025, 0.075])        # EMF peaks
    blocked = np.array([0.5 * t_a, 0.05, 0.1 - 0.5 * t_a])
    s_on = r.series(["p", "n", "dc"], conducting)
    s_off = r.series(["p", "n", "dc"], blocked)
    assert np.all(np.isfinite(s_on["p"])) and np.all(np.isfinite(s_on["n"]))
    emf = V_max * np.sin(w * conducting)
    assert np.allclose(s_on["p"] - s_on["n"], emf, atol=1e-12)
    assert np.allclose(s_on["dc"], np.abs(emf) - 2 * v_f, atol=1e-12)
    assert np.all(np.isnan(s_off["p"])) and np.all(np.isnan(s_off["n"]))
    assert np.all(s_off["dc"] == 0)


# ---------------------------------------------------------------------------------------------
# Coulomb friction: stick-slip against an independent event-driven solve_ivp integration
# ---------------------------------------------------------------------------------------------

def friction_reference(m, k, f_c, F0, freq, t_avg, t_end, rtol=1e-11, atol=1e-13):
    """Mass m on spring k (to ground) with Coulomb friction f_c (to ground) under
    F0 sin(2 pi freq t), from rest. Returns (mean friction power, mean absorbed force-source
    power) over [t_avg, t_end] and the event list [(t, new state)]."""
    w = 2 * math.pi * freq
    F = lambda t: F0 * math.sin(w * t)  # noqa: E731

    def rhs(mode):
        s = {"slip+": 1.0, "slip-": -1.0}.get(mode)

        def f(t, y):
            if s is None:                                   # stick: nothing moves
                return [0.0, 0.0, 0.0, 0.0]
            x, v = y[0], y[1]
            return [v, (F(t) - k * x - s * f_c) / m, f_c * abs(v), -F(t) * v]
        return f

    t, y, mode, events, marks = 0.0, np.zeros(4), "stick", [], {}
    while t < t_end:
        t_stop = t_avg if t < t_avg else t_end
        if mode == "stick":
            evs = [lambda t, y: f_c - (F(t) - k * y[0]), lambda t, y: f_c + (F(t) - k * y[0])]
        else:
            sgn = 1.0 if mode == "slip+" else -1.0
            evs = [lambda t, y, sgn=sgn: sgn * y[1]]
        for e in evs:
            e.terminal, e.direction = True, -1
        sol = solve_ivp(rhs(mode), (t, t_stop), y, method="DOP853", rtol=rtol, atol=atol, events=evs,
                        max_step=0.02 / freq)
        if sol.status == 1:
            i = next(j for j, te in enumerate(sol.t_events) if te.size)
            t, y = float(sol.t_events[i][0]), sol.y_events[i][0].copy()
            if mode == "stick":
                mode = "slip+" if i == 0 else "slip-"
            else:
                y[1] = 0.0
                net = F(t) - k * y[0]
                mode = "stick" if abs(net) <= f_c else ("slip+" if net > 0 else "slip-")
            events.append((t, mode))
        else:
            t, y = t_stop, sol.y[:, -1].copy()
            marks[t] = y.copy()
    e0, e1 = marks[t_avg], marks[t_end]
    return (e1[2] - e0[2]) / (t_end - t_avg), (e1[3] - e0[3]) / (t_end - t_avg), events


FRICTION = dict(m=1.0, k=10.0, f_c=0.8, F0=2.0, freq=0.2)   # stick phases every half period


def friction_net(m, k, f_c, F0, freq):
    net = rn.Network("stick-slip")
    net.add(ForceSource("force", ["x", "ground"], waveform=rn.Sine(amplitude=F0, frequency=freq)),
            Mass("mass", ["x"], m=m), Spring("spring", ["x", "ground"], k=k),
            CoulombFriction("friction", ["x", "ground"], f_c=f_c))
    return net


def test_friction_reference_has_stick_phases():
    """Self-check of the reference: the chosen case really sticks and slips both ways."""
    _, _, events = friction_reference(**FRICTION, t_avg=10.0, t_end=20.0)
    states = [s for _, s in events]
    assert {"stick", "slip+", "slip-"} <= set(states)
    assert states.count("stick") >= 6


def test_coulomb_stick_slip_against_solve_ivp():
    p_ref, p_in_ref, events = friction_reference(**FRICTION, t_avg=10.0, t_end=20.0)
    r = rn.simulate(friction_net(**FRICTION), 20.0, average_from=10.0)
    assert r.trajectory.initial_modes == {"friction": "stick"}
    assert rel_err(r.mean_power("friction"), p_ref) < 1e-5
    assert rel_err(-r.mean_power("force"), -p_in_ref) < 1e-5
    assert r.energy_balance_residual < 1e-10
    got = [(e.t, e.state) for e in r.events]
    assert len(got) == len(events)
    for (tg, sg), (te, se) in zip(got, events):
        assert sg == ("stick" if se == "stick" else "slip")
        assert abs(tg - te) < 1e-7
    ts = np.array([e for e, s in events if s == "stick"]) + 0.05
    assert np.all(np.abs(r.series(["x"], ts)["x"]) < 1e-12)       # stuck: velocity zero


# ---------------------------------------------------------------------------------------------
# chattering / Zeno detection
# ---------------------------------------------------------------------------------------------

def test_chatter_budget_raises_with_time_and_elements():
    """The budget itself: events at distinct instants 1e-12 s apart trip it ..."""
    model = Model(velocity_rig())
    logic = SwitchingLogic(model, chatter_events=5)
    t = 0.25
    events = [Event(t + i * 1e-12, name, state) for i, (name, state) in
              enumerate([("rectifier.forward", "off"), ("rectifier.backward", "on")] * 3)]
    with pytest.raises(SimulationError) as info:
        logic.budget(events, events[-1].t)
    msg = str(info.value)
    assert "0.25" in msg and "rectifier.forward" in msg and "rectifier.backward" in msg
    assert "chatter" in msg.lower() or "zeno" in msg.lower()
    # spread-out events are fine
    logic.budget([Event(0.1 * i, "rectifier.forward", "off") for i in range(10)], 1.0)


def zeno_network(ratio: float = 0.9):
    """A genuine accumulation of switching: a diode and a resistor on a voltage whose sign
    reverses ever faster (a table with breakpoints at 1 - ratio^k, values +-1), so the diode
    switches in every interval and the switching instants converge on t = 1."""
    from regshock_net.components import Diode, Resistor, VoltageSource
    ts, k = [0.0], 1
    while 1 - ratio ** k - ts[-1] > 4e-16:
        ts.append(1 - ratio ** k)
        k += 1
    vals = [(-1.0) ** i for i in range(len(ts))]
    return rn.Network("zeno").add(VoltageSource("src", ["a", "ground"], waveform=rn.Table(times=ts, values=vals)),
                                  Diode("d", ["a", "b"]), Resistor("load", ["b", "ground"], R=1.0))


def test_genuine_chattering_stops_with_the_time_and_the_element():
    with pytest.raises(SimulationError) as info:
        rn.simulate(zeno_network(), 1.5)
    msg = str(info.value)
    stamp = re.search(r"t = ([0-9.eE+-]+) s", msg)
    assert stamp and 1 - 1e-8 < float(stamp.group(1)) < 1.0, msg
    assert "'d'" in msg or " d" in msg
    assert "zeno" in msg.lower()


def test_many_legitimate_events_and_simultaneous_switches_never_trip_the_budget():
    """A long run with hundreds of events, and 8 diodes switching at one instant, run through."""
    r = rn.simulate(bridge_rig(), 2.0)
    assert len(r.events) > 70
    r = rn.loads_netlist(open(os.path.join(NETLISTS, "switching",
                                           "stiff_bridge.yaml")).read()).network
    assert rn.simulate(r, 0.05).events


# ---------------------------------------------------------------------------------------------
# CLI: simulate --json (DESIGN section 8)
# ---------------------------------------------------------------------------------------------

def _regshock():
    exe = Path(sys.executable).with_name("regshock")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "regshock_net"]


def test_cli_simulate_json_keys():
    out = subprocess.run(_regshock() + ["simulate", str(MODELS / "mmr_rig_velocity.yaml"), "--json"],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    for key in ("model", "t_end", "window", "elements", "switches", "initial_modes",
                "energy_balance_residual", "initial_jump_energy", "events"):
        assert key in doc, key
    assert doc["model"] == "mmr-rig-velocity"
    assert set(doc["switches"]) == {"rectifier.forward", "rectifier.backward"}
    for sw in doc["switches"].values():
        assert set(sw) >= {"events", "on_fraction"}
        assert sw["events"] == 2
        assert 0 < sw["on_fraction"] < 1
    assert doc["initial_modes"] == {"rectifier.forward": "on", "rectifier.backward": "off"}
    for name in ("shaft", "rectifier", "rectifier.forward", "rectifier.backward", "rectifier.direct",
                 "rectifier.reverser", "generator", "load"):
        assert set(doc["elements"][name]) >= {"mean_power", "energy"}
    assert doc["elements"]["load"]["mean_power"] == pytest.approx(0.2339402263113461, rel=1e-9)
    assert doc["elements"]["shaft"]["mean_power"] == pytest.approx(-0.2339402263113461, rel=1e-9)
    assert doc["energy_balance_residual"] < 1e-10
    assert len(doc["events"]) == 4
    for e in doc["events"]:
        assert set(e) == {"t", "element", "state"} and e["state"] in ("on", "off")
    t1 = t1_closed_form(1.0, 1.21, 1.0)
    assert abs(doc["events"][0]["t"] - t1) <= 1e-10
    assert doc["events"][0]["element"] == "rectifier.forward" and doc["events"][0]["state"] == "off"


def test_stiff_bridge_grid_resolves_the_fast_transient_then_grows():
    """r_on C = 1e-7 s next to a 50 Hz input: the bracketing step starts at the fast time scale
    after each event and grows to the slow one; events and energy stay exact."""
    path = NETLISTS / "switching" / "stiff_bridge.yaml"
    net = rn.load_netlist(path).network
    r = rn.simulate(net, 0.1, average_from=0.08)
    assert r.energy_balance_residual < 1e-9
    counts = {k: v["events"] for k, v in r.switch_summary().items()}
    assert counts == {"bridge.d1": 10, "bridge.d2": 10, "bridge.d3": 10, "bridge.d4": 10}
    model = r.model
    aug = max((model.augmented(seg.key) for seg in r.trajectory.segments),
              key=lambda a: np.abs(a.eigenvalues).max())          # a conducting mode: r_on C
    steps = [grid_step(aug, tau) for tau in (0.0, 1e-7, 1e-6, 1e-5, 1e-3)]
    assert steps == sorted(steps) and steps[-1] > 100 * steps[0]
    # guards are tracked exactly: diode currents at the off events are zero
    for e in r.events:
        if e.state == "off":
            i = r.series([f"{e.element}.flow"], np.array([e.t - 1e-12]))[f"{e.element}.flow"][0]
            assert abs(i) < 1e-6


SPRING_ON_A_CLUTCH = """
regshock: 1
name: spring-clutch
parameters: {{k: 100 N*m/rad, J: 0.1 kg*m^2}}
elements:
  - {{name: spring, type: torsional_spring, nodes: [a, ground], k: k}}
  - {{name: clutch, type: sprag_clutch, nodes: [a, b]}}
  - {{name: fly, type: inertia, nodes: [b], J: J}}
initial: {{spring: {T}}}
"""


def test_a_wound_spring_on_a_clutch_drives_the_flywheel_or_lets_go():
    """The mechanical dual of a coil on a diode: a torsional spring whose only way out is a
    sprag clutch. Wound to push the clutch forward (T = -1 N m), releasing it would need the
    massless node to jump forward, which engages the clutch: T_s = T0 cos(W t), w = -T0 sin(W t)
    / (J W), W = sqrt(k / J), until the spring is slack at a quarter period and the flywheel
    coasts at T0 / (J W). Wound the other way the clutch overruns and the spring's energy
    T0^2 / 2k goes at once (a massless end lets go)."""
    import regshock_net as rn
    W = math.sqrt(100 / 0.1)
    r = rn.simulate(rn.loads_netlist(SPRING_ON_A_CLUTCH.format(T=-1.0)).network, 0.2)
    assert r.initial_jump_energy == 0.0 and r.trajectory.initial_modes == {"clutch": "on"}
    t = np.array([1e-3, 0.02, 0.15])
    s = r.series(["spring.flow", "fly.across"], t)
    assert s["spring.flow"][:2] == pytest.approx(-np.cos(W * t[:2]), rel=1e-12)
    assert s["fly.across"][:2] == pytest.approx(np.sin(W * t[:2]) / (0.1 * W), rel=1e-12)
    assert s["fly.across"][2] == pytest.approx(1 / (0.1 * W), rel=1e-12)
    loose = rn.simulate(rn.loads_netlist(SPRING_ON_A_CLUTCH.format(T=1.0)).network, 0.2)
    assert loose.trajectory.initial_modes == {"clutch": "off"}
    assert loose.initial_jump_energy == pytest.approx(-1 / 200, rel=1e-12)


# --- input tables: a displacement's velocity steps at every sample ----------------------------

TABLE_RIG = """
regshock: 1
name: rig-table
parameters: {lead: 25 mm, J_g: 0.01 kg*m^2, c_e: 10 N*m*s/rad}
elements:
  - {name: actuator, type: displacement_source, nodes: [x, ground],
     waveform: {shape: table, time: [0, 0.5, 1.0, 1.5], value: VALUES}}
  - {name: screw, type: lead_screw, nodes: [x, ground, w_in, ground], l: lead}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
"""


@pytest.mark.parametrize("values, locked", [([0, 0.01, 0.01, 0.01], 0.5),      # stops at 0.5 s
                                            ([0, 0.01, 0.0, 0.0], 1.0)])       # reverses, stops at 1 s
def test_a_clutch_whose_table_input_stops_overruns_and_the_flywheel_coasts(values, locked):
    """An actuator moving at 0.02 m/s (w = 0.02 * 2 pi / 25 mm = 5.03 rad/s through the screw)
    stops at a table sample, or reverses there and stops later: the engaged clutch overruns (or
    hands over to the other one at zero slip), and the flywheel coasts down, w_g = w e^(-c t' / J).
    The load takes c w^2 while the input drives it and J w^2 / 2 afterwards. Before, a sample was
    made consistent in the mode it was reached in: the flywheel stopped dead with the input
    (0.126 J lost, an energy-balance residual of 1e-3), and the reversal was refused."""
    J, c, w = 0.01, 10.0, 0.02 * 2 * math.pi / 0.025
    r = rn.simulate(rn.loads_netlist(TABLE_RIG.replace("VALUES", str(values))).network, 2.0)
    assert r.mean_power("load") * 2.0 == pytest.approx(c * w ** 2 * locked + 0.5 * J * w ** 2, rel=1e-12)
    t = locked + np.array([0.0, 1e-3, 5e-3])
    assert r.series(["w_g"], t)["w_g"] == pytest.approx(w * np.exp(-c * (t - locked) / J), rel=1e-9)
    last = [e for e in r.events if e.t == pytest.approx(locked, abs=1e-12)]
    assert [e.state for e in last] == ["off"]
    assert r.energy_balance_residual < 1e-12


def test_momentum_jumps_at_a_table_road_s_samples_are_set_apart_in_the_balance():
    """The quarter car with MMR on a road given as a displacement table: the road's velocity
    steps at each sample, and the primary inerter between road and body makes the network jump
    (an impulsive loss, in no element's power). The balance sets those jumps apart, so it holds
    to rounding; before, the residual read 1.4e-2."""
    text = (ROOT / "models" / "quarter_car_mmr.yaml").read_text()
    times = [round(0.1 * k, 1) for k in range(21)]
    values = [round(0.05 * math.sin(2 * math.pi * t), 5) for t in times]
    text = text.replace("waveform: {shape: sine, amplitude: X, frequency: f}",
                        f"waveform: {{shape: table, time: {times}, value: {values}}}")
    r = rn.simulate(rn.loads_netlist(text).network, 2.0)
    jumps = r.trajectory.breakpoint_jumps
    assert len(jumps) == 19 and max(abs(e) for _, e in jumps) > 1e-3
    assert r.energy_balance_residual < 1e-12


def test_a_belt_that_steps_its_speed_drags_the_body_through_friction_not_an_impulse():
    """A belt (displacement table) at 0.05 m/s steps to 0.2 m/s at t = 1 s; the body (1 kg,
    damper 0.1 N s/m to ground) rides it through Coulomb friction of 1 N: it slips, with
    m v' = f_c - c v, v = 10 - 9.95 e^(-0.1 (t - 1)), and sticks again where v = 0.2 m/s,
    t = 1 + 10 ln(9.95 / 9.8). Before, the step jumped the body to 0.2 m/s at once (an impulse
    through friction; residual 0.94)."""
    text = """
regshock: 1
name: belt-step
elements:
  - {name: belt, type: displacement_source, nodes: [b, ground], waveform: {shape: table, time: [0, 1, 2], value: [0, 0.05, 0.25]}}
  - {name: fr, type: coulomb_friction, nodes: [v, b], f_c: 1.0}
  - {name: body, type: mass, nodes: [v], m: 1.0}
  - {name: d, type: damper, nodes: [v, ground], c: 0.1}
"""
    r = rn.simulate(rn.loads_netlist(text).network, 1.5)
    stick = 1 + 10 * math.log(9.95 / 9.8)
    assert [(e.state, round(e.t, 9)) for e in r.events if e.t >= 1.0] == [("slip", 1.0), ("stick", round(stick, 9))]
    t = np.array([1.0, 1.05, 1.1])
    assert r.series(["v"], t)["v"] == pytest.approx(10 - 9.95 * np.exp(-0.1 * (t - 1)), rel=1e-12)
    assert r.energy_balance_residual < 1e-12
