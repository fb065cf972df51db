"""Linear engine (issue 2) against independent references: closed forms from the thesis
(section 3.1 / 3.3.1, eqs 3-7, 3-14, 3-18), the phasor solver in tests/reference, and exact
solutions where A is singular or the input resonates.

Every expected value here is derived by hand (or by the phasor reference, which shares no
code with the engine); nothing is taken from the engine itself.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import close
import yaml

from reference.phasor import phasors, steady_state_powers
from regshock_net import (Constant, Cosine, Multisine, Network, Ramp, Sine, load_netlist,
                          loads_netlist, simulate, steady_state)
from regshock_net.components import (Capacitor, CurrentSource, Damper, ForceSource, Gear,
                                     Inductor, Inerter, Inertia, LeadScrew, Mass,
                                     RotationalDamper, Spring, TorqueSource, VelocitySource)

from helpers import NETLISTS, ROOT

# ---------------------------------------------------------------------------------------------
# 1. linear clamped rig (thesis 3.1, 3.3.1): b = 10 kg, k = 394 N/m, c_e = 10, c_m = 15 N s/m,
#    f(t) = F sin(w t), F = 1 N
# ---------------------------------------------------------------------------------------------
B, K, CE, CM, F0 = 10.0, 394.0, 10.0, 15.0, 1.0
W_N = math.sqrt(K / B)          # 6.2769 rad/s: the thesis rounds it to 2 pi (f = 1 Hz)


def rig(frequency: float, spring: bool = True) -> Network:
    net = Network("clamped-rig")
    net.add(ForceSource("force", ["x", "ground"], waveform=Sine(amplitude=F0, frequency=frequency)),
            Inerter("inertance", ["x", "ground"], b=B),
            Damper("electrical", ["x", "ground"], c=CE),
            Damper("mechanical", ["x", "ground"], c=CM))
    if spring:
        net.add(Spring("spring", ["x", "ground"], k=K))
    return net


def rig_amplitude(w: float, k: float = K) -> complex:
    """Displacement phasor X of b x'' + (c_e + c_m) x' + k x = F sin(w t), x = Im(X e^{jwt})."""
    return F0 / (k - B * w**2 + 1j * w * (CE + CM))


RIG_FREQUENCIES = [pytest.param(1.0, id="f=1Hz"), pytest.param(W_N / (2 * math.pi), id="f=f_n")]


@pytest.mark.parametrize("f", RIG_FREQUENCIES)
def test_rig_energy_per_cycle_eq_3_7(f):
    """Energy per cycle in c_e is pi c_e w X^2 (eq 3-7 for one damper); input = dissipation."""
    w = 2 * math.pi * f
    X = abs(rig_amplitude(w))
    r = steady_state(rig(f))
    T = 1 / f
    assert r.period == pytest.approx(T, rel=1e-12)
    assert r.energy("electrical") == pytest.approx(math.pi * CE * w * X**2, rel=1e-9)
    assert r.energy("mechanical") == pytest.approx(math.pi * CM * w * X**2, rel=1e-9)
    e_in = -r.energy("force")
    assert e_in == pytest.approx(math.pi * (CE + CM) * w * X**2, rel=1e-9)       # eq 3-7
    assert e_in == pytest.approx(r.energy("electrical") + r.energy("mechanical"), rel=1e-9)
    # eqs 3-5, 3-6: spring and inerter exchange no net energy over a cycle
    assert abs(r.energy("spring")) <= 1e-9 * e_in
    assert abs(r.energy("inertance")) <= 1e-9 * e_in
    assert r.energy_balance_residual < 1e-9
    assert r.steady_state_residual < 1e-9


def test_rig_at_exact_resonance_input_power_is_dissipated_instantaneously():
    """At w = sqrt(k/b): X = F / (w c), the velocity is in phase with the force and
    p_in(t) = p_d(t) at every instant (K' + U' = 0, thesis 3.1 and Figure 3-12)."""
    f = W_N / (2 * math.pi)
    r = steady_state(rig(f))
    c = CE + CM
    X = F0 / (W_N * c)
    assert abs(rig_amplitude(W_N)) == pytest.approx(X, rel=1e-12)
    assert r.mean_power("electrical") == pytest.approx(CE * (W_N * X) ** 2 / 2, rel=1e-9)
    t = np.linspace(0, 1 / f, 257)
    s = r.series(["x", "force.power", "electrical.power", "mechanical.power", "spring.power",
                  "inertance.power", "force.flow"], t)
    v = F0 / c * np.sin(W_N * t)                      # velocity in phase with the force
    close(s["x"], v, 1e-9)
    p_in = -s["force.power"]
    close(p_in, F0**2 / c * np.sin(W_N * t) ** 2, 1e-9)
    assert np.all(p_in >= -1e-12)                     # never falls below zero (Figure 3-12)
    close(s["electrical.power"] + s["mechanical.power"], p_in, 1e-9, scale=np.max(p_in))
    close(s["spring.power"] + s["inertance.power"], 0 * t, 1e-9, scale=np.max(p_in))
    # the source's own flow (a -> b) is -s(t)
    close(s["force.flow"], -F0 * np.sin(W_N * t), 1e-12)


@pytest.mark.parametrize("f", RIG_FREQUENCIES)
def test_rig_steady_state_matches_long_transient(f):
    """Time constant 2 b / c = 0.8 s: after 60 periods the transient is e^-75 of the orbit."""
    T = 1 / f
    ss = steady_state(rig(f))
    tr = simulate(rig(f), 60 * T, average_from=59 * T)
    for name in ("force", "electrical", "mechanical"):
        assert tr.mean_power(name) == pytest.approx(ss.mean_power(name), rel=1e-9)
    assert tr.energy_balance_residual < 1e-9
    t = np.linspace(59 * T, 60 * T, 101)
    w = 2 * math.pi * f
    V = 1j * w * rig_amplitude(w)                     # velocity phasor, v = Im(V e^{jwt})
    close(tr.series(["x"], t)["x"], np.imag(V * np.exp(1j * w * t)), 1e-9)
    close(ss.series(["x"], t - 59 * T)["x"], np.imag(V * np.exp(1j * w * t)), 1e-9)


def test_rig_without_spring_off_resonance_power_balance():
    """k = 0 (thesis Figure 3-13): no natural frequency, still E_in = E_d over a cycle."""
    w = 2 * math.pi
    X = abs(F0 / (-B * w**2 + 1j * w * (CE + CM)))
    r = steady_state(rig(1.0, spring=False))
    assert r.energy("electrical") == pytest.approx(math.pi * CE * w * X**2, rel=1e-9)
    assert -r.energy("force") == pytest.approx(math.pi * (CE + CM) * w * X**2, rel=1e-9)
    assert abs(r.energy("inertance")) < 1e-9 * r.energy("electrical")
    # instantaneous input power goes negative: reactive power flows back to the source
    s = r.series(["force.power"], np.linspace(0, 1, 401))
    assert np.max(s["force.power"]) > 0


def test_shipped_clamped_rig_model():
    nl = load_netlist(ROOT / "models" / "clamped_rig_linear.yaml")
    a = nl.analyses[0]
    assert a.type == "transient"
    r = simulate(nl.network, a.t_end, average_from=a.average_from)
    w = 2 * math.pi
    X = abs(rig_amplitude(w))
    assert r.energy("electrical") == pytest.approx(math.pi * CE * w * X**2, rel=1e-9)
    assert -r.mean_power("force") == pytest.approx(
        r.mean_power("electrical") + r.mean_power("mechanical"), rel=1e-9)
    doc = r.to_json()
    assert set(doc["elements"]) == {"force", "inertance", "spring", "electrical", "mechanical"}
    assert doc["energy_balance_residual"] < 1e-9


# ---------------------------------------------------------------------------------------------
# 2. reflected inertance: lead screw (eq 3-18) and gear train (eq 3-14)
# ---------------------------------------------------------------------------------------------
LEAD = 0.025          # m (Table 3-1)
N_LS = 2 * math.pi / LEAD
J_LS, J_LG, J_SG, J_G = 2.0e-4, 5.0e-4, 1.0e-4, 1.21e-3   # kg m^2
R_G, R_N = 1.0, 4.0   # bevel gear ratio (1:1 in the thesis rig), generator gearhead
C_E_ROT, C_M_ROT = 2.0e-3, 1.0e-3                          # N m s/rad
F_SRC = 2.0


def j_eq(r_g: float, r_n: float) -> float:
    """eq 3-14 with each reflected inertia weighted by the square of its speed ratio.

    The thesis writes 2 r_g J_sg + r_N J_g; an ideal gear w2 = r w1 reflects J2 as r^2 J2
    (kinetic energy J2 (r w1)^2 / 2). The two agree for r_g = r_N = 1; the tests use the
    physical r^2 (a disagreement with the printed eq 3-14 to be recorded in the notes)."""
    return J_LS + 2 * J_LG + 2 * r_g**2 * J_SG + r_n**2 * J_G


def geared_rig(r_g: float, r_n: float, force, damped: bool = True) -> Network:
    """Force on the nut; lead screw to shaft s1 (screw + large bevel gear); small bevel gear
    s2 = r_g s1 and the idler small gear s4 = r_g s3; second large gear s3 = -s1 (reverses);
    generator wg = r_N s3 behind its gearhead. All inertias are locked together: one state."""
    net = Network("geared-rig")
    net.add(ForceSource("force", ["x", "ground"], waveform=force),
            LeadScrew("screw", ["x", "ground", "s1", "ground"], l=LEAD),
            Inertia("J_ls", ["s1"], J=J_LS),
            Inertia("J_lg1", ["s1"], J=J_LG),
            Gear("bevel1", ["s1", "ground", "s2", "ground"], r=r_g),
            Inertia("J_sg1", ["s2"], J=J_SG),
            Gear("bevel2", ["s2", "ground", "s3", "ground"], r=-1 / r_g),
            Inertia("J_lg2", ["s3"], J=J_LG),
            Gear("idler", ["s3", "ground", "s4", "ground"], r=r_g),
            Inertia("J_sg2", ["s4"], J=J_SG),
            Gear("gearhead", ["s3", "ground", "wg", "ground"], r=r_n),
            Inertia("J_g", ["wg"], J=J_G))
    if damped:
        net.add(RotationalDamper("c_e", ["wg", "ground"], c=C_E_ROT),
                RotationalDamper("c_m", ["s1", "ground"], c=C_M_ROT))
    return net


def lumped_rig(b: float, c: float | None, force) -> Network:
    net = Network("lumped")
    net.add(ForceSource("force", ["x", "ground"], waveform=force), Inerter("b_eq", ["x", "ground"], b=b))
    if c is not None:
        net.add(Damper("c_eq", ["x", "ground"], c=c))
    return net


def test_lead_screw_reflected_inertance_eq_3_18():
    """A force on a nut turning an inertia J through a lead l feels b = (2 pi / l)^2 J."""
    J, c_r = 1.21e-3, 3.0e-3
    b_eq, c_eq = N_LS**2 * J, N_LS**2 * c_r
    wave = Sine(amplitude=F_SRC, frequency=1.5, phase=0.2)
    net = Network("screw")
    net.add(ForceSource("force", ["x", "ground"], waveform=wave),
            LeadScrew("screw", ["x", "ground", "w", "ground"], l=LEAD),
            Inertia("J", ["w"], J=J), RotationalDamper("c", ["w", "ground"], c=c_r))
    ss, ref = steady_state(net), steady_state(lumped_rig(b_eq, c_eq, wave))
    w = 2 * math.pi * 1.5
    P = F_SRC**2 * c_eq / (2 * (c_eq**2 + (b_eq * w) ** 2))
    assert ss.mean_power("c") == pytest.approx(P, rel=1e-9)
    assert ref.mean_power("c_eq") == pytest.approx(P, rel=1e-9)
    assert ss.mean_power("force") == pytest.approx(-P, rel=1e-9)
    assert abs(ss.mean_power("screw")) < 1e-9 * P             # an ideal two-port absorbs nothing
    t = np.linspace(0, 1 / 1.5, 97)
    a, b = ss.series(["x", "w", "screw.port1.flow", "screw.port2.flow"], t), ref.series(["x"], t)
    close(a["x"], b["x"], 1e-9)
    close(a["w"], N_LS * a["x"], 1e-12)                       # w = (2 pi / l) v
    close(a["screw.port1.flow"], -N_LS * a["screw.port2.flow"], 1e-12)   # f1 = -n f2
    # transient from rest with a constant force and no damper: x = F t^2 / (2 b_eq), exact
    net = Network("screw-free")
    net.add(ForceSource("force", ["x", "ground"], waveform=Constant(level=F_SRC)),
            LeadScrew("screw", ["x", "ground", "w", "ground"], l=LEAD), Inertia("J", ["w"], J=J))
    r = simulate(net, 3.0)
    t = np.linspace(0.1, 3.0, 30)
    s = r.series(["x", "x.x", "w", "w.x", "J.stored"], t)
    close(s["x"], F_SRC * t / b_eq, 1e-9)
    close(s["x.x"], F_SRC * t**2 / (2 * b_eq), 1e-9)
    close(s["w.x"], N_LS * F_SRC * t**2 / (2 * b_eq), 1e-9)
    close(s["J.stored"], 0.5 * b_eq * (F_SRC * t / b_eq) ** 2, 1e-9)


@pytest.mark.parametrize("r_g, r_n", [(1.0, 1.0), (1.0, R_N), (2.5, R_N)])
def test_gear_train_reflected_inertance_eq_3_14(r_g, r_n):
    """Screw + two bevel-gear pairs + generator gearhead = one inerter
    b_eq = (2 pi / l)^2 J_eq (eq 3-18) and damper (2 pi / l)^2 (r_N^2 c_e + c_m) (eq 3-19)."""
    b_eq = N_LS**2 * j_eq(r_g, r_n)
    c_eq = N_LS**2 * (r_n**2 * C_E_ROT + C_M_ROT)
    if r_g == r_n == 1.0:    # the thesis's own formula (linear in r) coincides
        assert b_eq == pytest.approx(N_LS**2 * (J_LS + 2 * J_LG + 2 * r_g * J_SG + r_n * J_G))
    wave = Multisine(components=[Sine(amplitude=F_SRC, frequency=1.0),
                                 Cosine(amplitude=0.5, frequency=3.0, phase=0.4)])
    ss, ref = steady_state(geared_rig(r_g, r_n, wave)), steady_state(lumped_rig(b_eq, c_eq, wave))
    P = sum(A**2 * c_eq / (2 * (c_eq**2 + (b_eq * w) ** 2)) for A, w in ((F_SRC, 2 * math.pi),
                                                                          (0.5, 6 * math.pi)))
    assert ref.mean_power("c_eq") == pytest.approx(P, rel=1e-9)
    assert ss.mean_power("c_e") + ss.mean_power("c_m") == pytest.approx(P, rel=1e-9)
    assert ss.mean_power("force") == pytest.approx(-P, rel=1e-9)
    split = r_n**2 * C_E_ROT / (r_n**2 * C_E_ROT + C_M_ROT)
    assert ss.mean_power("c_e") == pytest.approx(split * P, rel=1e-9)
    t = np.linspace(0, 1, 65)
    a = ss.series(["x", "s1", "s2", "s3", "s4", "wg"], t)
    close(a["x"], ref.series(["x"], t)["x"], 1e-9)
    close(a["s1"], N_LS * a["x"], 1e-12)
    close(a["s2"], r_g * a["s1"], 1e-12)
    close(a["s3"], -a["s1"], 1e-12)
    close(a["s4"], r_g * a["s3"], 1e-12)
    close(a["wg"], r_n * a["s3"], 1e-12)


@pytest.mark.parametrize("r_g, r_n", [(1.0, R_N), (2.5, 0.5)])
def test_gear_train_transient_closed_form(r_g, r_n):
    """Constant force from rest: v = (F / c)(1 - exp(-c t / b)) with b, c of eqs 3-18, 3-19;
    undamped: x = F t^2 / (2 b)."""
    b_eq = N_LS**2 * j_eq(r_g, r_n)
    c_eq = N_LS**2 * (r_n**2 * C_E_ROT + C_M_ROT)
    t = np.linspace(0.05, 4.0, 40)
    r = simulate(geared_rig(r_g, r_n, Constant(level=F_SRC)), 4.0)
    s = r.series(["x", "x.x", "wg"], t)
    v = F_SRC / c_eq * (1 - np.exp(-c_eq * t / b_eq))
    close(s["x"], v, 1e-9)
    close(s["x.x"], F_SRC / c_eq * (t - b_eq / c_eq * (1 - np.exp(-c_eq * t / b_eq))), 1e-9)
    close(s["wg"], -r_n * N_LS * v, 1e-9)
    assert r.energy_balance_residual < 1e-9
    r = simulate(geared_rig(r_g, r_n, Constant(level=F_SRC), damped=False), 4.0)
    s = r.series(["x", "x.x"], t)
    close(s["x"], F_SRC * t / b_eq, 1e-9)
    close(s["x.x"], F_SRC * t**2 / (2 * b_eq), 1e-9)
    stored = r.series([f"{n}.stored" for n in ("J_ls", "J_lg1", "J_sg1", "J_lg2", "J_sg2", "J_g")], t)
    total = sum(v for k, v in stored.items() if k != "t")
    close(total, 0.5 * b_eq * (F_SRC * t / b_eq) ** 2, 1e-9)   # = work F x of the force


# ---------------------------------------------------------------------------------------------
# 3. 2-DOF quarter car, Table 6-1 (passenger car): m_s = 240 kg, m_us = 36 kg, k_s = 16 kN/m,
#    k_t = 160 kN/m, c = 980 N s/m; road displacement under the tyre
# ---------------------------------------------------------------------------------------------
ROAD = {"shape": "multisine", "components": [
    {"amplitude": 0.01, "frequency": 1.0, "phase": 0.0},
    {"amplitude": 0.004, "frequency": 1.5, "phase": 0.7},
    {"amplitude": 0.001, "frequency": 10.0, "phase": -0.4}]}     # common period 2 s


def quarter_car(inerter: float | None = None) -> dict:
    els = [
        {"name": "road", "type": "displacement_source", "nodes": ["r", "ground"], "waveform": ROAD},
        {"name": "tyre", "type": "spring", "nodes": ["r", "wheel"], "k": 160e3},
        {"name": "unsprung", "type": "mass", "nodes": ["wheel"], "m": 36.0},
        {"name": "suspension", "type": "spring", "nodes": ["wheel", "body"], "k": 16e3},
        {"name": "damper", "type": "damper", "nodes": ["wheel", "body"], "c": 980.0},
        {"name": "sprung", "type": "mass", "nodes": ["body"], "m": 240.0},
    ]
    if inerter:
        els.append({"name": "inerter", "type": "inerter", "nodes": ["wheel", "body"], "b": inerter})
    return {"elements": els}


def netlist_from_dict(d: dict, name: str = "reference-netlist"):
    return loads_netlist(yaml.safe_dump({"regshock": 1, "name": name, "elements": d["elements"]},
                                        sort_keys=False))


def assert_powers_match(result, reference: dict, rel=1e-6, floor=1e-9):
    """Every element's mean power within rel of the reference; elements whose power is below
    floor x (total absorbed power) are compared absolutely at that floor."""
    total = sum(abs(p) for p in reference.values()) / 2
    for name, expected in reference.items():
        got = result.mean_power(name)
        tol = max(rel * abs(expected), floor * total)
        assert abs(got - expected) <= tol, f"{name}: got {got!r}, reference {expected!r}"


@pytest.mark.parametrize("inerter", [None, 500.0], ids=["table-6-1", "with-inerter-b=500"])
def test_quarter_car_steady_state_against_phasors(inerter):
    d = quarter_car(inerter)
    ref = steady_state_powers(d)
    r = steady_state(netlist_from_dict(d).network)
    assert r.period == pytest.approx(2.0, rel=1e-12)
    assert_powers_match(r, ref)
    assert ref["damper"] > 0 and r.mean_power("damper") == pytest.approx(ref["damper"], rel=1e-6)
    # wheel and body velocities against the phasor sum
    t = np.linspace(0, 2, 201)
    s = r.series(["wheel", "body", "damper.flow"], t)
    for node in ("wheel", "body"):
        expected = sum(np.real(phasors(d, w)[0][node] * np.exp(1j * w * t))
                       for w in (2 * math.pi, 3 * math.pi, 20 * math.pi))
        close(s[node], expected, 1e-6)


def test_quarter_car_long_transient_against_phasors():
    """Slowest decay: body mode, zeta w ~ 2 /s; after 24 s the transient is below e^-40."""
    d = quarter_car()
    ref = steady_state_powers(d)
    r = simulate(netlist_from_dict(d).network, 24.0, average_from=22.0)
    assert_powers_match(r, ref)
    assert r.energy_balance_residual < 1e-9
    # the road moves the tyre's lower end exactly: r.x = s(t) - s(0)
    t = np.linspace(0, 24, 97)
    s = r.series(["r.x"], t)["r.x"]
    road = sum(c["amplitude"] * (np.sin(2 * math.pi * c["frequency"] * t + c["phase"]) - math.sin(c["phase"]))
               for c in ROAD["components"])
    close(s, road, 1e-9)


def test_quarter_car_fixture_netlist():
    """The same car written by hand in YAML with units and expressions."""
    nl = load_netlist(NETLISTS / "quarter_car_2dof.yaml")
    ref = steady_state_powers(quarter_car())
    assert_powers_match(steady_state(nl.network), ref)


# ---------------------------------------------------------------------------------------------
# 5. exactness where A is singular or the input resonates (compared to 1e-9 relative)
# ---------------------------------------------------------------------------------------------
M1 = 3.0


def test_free_mass_constant_force_is_exact():
    """A free mass (A = 0): v = F t / m, x = F t^2 / (2 m)."""
    Fc = 2.0
    net = Network("free-mass").add(ForceSource("F", ["x", "ground"], waveform=Constant(level=Fc)),
                                   Mass("m", ["x"], m=M1))
    r = simulate(net, 50.0, average_from=10.0)
    t = np.array([0.0, 1e-3, 0.5, 1.0, 7.3, 20.0, 49.9, 50.0])
    s = r.series(["x", "x.x", "m.flow", "m.stored"], t)
    close(s["x"], Fc * t / M1, 1e-9)
    close(s["x.x"], Fc * t**2 / (2 * M1), 1e-9)
    close(s["m.flow"], Fc + 0 * t, 1e-9)
    close(s["m.stored"], (Fc * t) ** 2 / (2 * M1), 1e-9)
    # energy over [10, 50]: work of the force = change of kinetic energy
    dE = (Fc * 50) ** 2 / (2 * M1) - (Fc * 10) ** 2 / (2 * M1)
    assert r.energy("m") == pytest.approx(dE, rel=1e-9)
    assert r.energy("F") == pytest.approx(-dE, rel=1e-9)
    assert r.energy_balance_residual < 1e-9


def test_free_mass_ramp_force_is_exact():
    """F = F0 + a t: v = (F0 t + a t^2 / 2) / m, x = (F0 t^2 / 2 + a t^3 / 6) / m."""
    a, F0_ = 0.7, -1.5
    net = Network("ramp").add(ForceSource("F", ["x", "ground"], waveform=Ramp(slope=a, offset=F0_)),
                              Mass("m", ["x"], m=M1))
    r = simulate(net, 30.0)
    t = np.linspace(0, 30, 61)
    s = r.series(["x", "x.x"], t)
    close(s["x"], (F0_ * t + a * t**2 / 2) / M1, 1e-9)
    close(s["x.x"], (F0_ * t**2 / 2 + a * t**3 / 6) / M1, 1e-9)
    assert r.energy_balance_residual < 1e-9


def test_free_mass_with_damper_between_it_and_a_ramp_velocity_source():
    """Velocity source v = a t on node p, damper p-x, free mass on x: the mass velocity obeys
    m v' = c (a t - v), v = a (t - tau (1 - exp(-t / tau))), tau = m / c; node p.x = a t^2/2."""
    a, c = 0.4, 1.7
    tau = M1 / c
    net = Network("ramp-v").add(VelocitySource("src", ["p", "ground"], waveform=Ramp(slope=a)),
                                Damper("d", ["p", "x"], c=c), Mass("m", ["x"], m=M1))
    r = simulate(net, 20.0)
    t = np.linspace(0, 20, 41)
    s = r.series(["x", "x.x", "p.x"], t)
    close(s["x"], a * (t - tau * (1 - np.exp(-t / tau))), 1e-9)
    close(s["x.x"], a * (t**2 / 2 - tau * t + tau**2 * (1 - np.exp(-t / tau))), 1e-9)
    close(s["p.x"], a * t**2 / 2, 1e-9)


def test_undamped_mass_spring_driven_at_resonance_grows_linearly():
    """m x'' + k x = F sin(w0 t) from rest: v = F t sin(w0 t) / (2 m),
    x = F (sin(w0 t) - w0 t cos(w0 t)) / (2 m w0^2)."""
    m, k, Fa = 2.0, 50.0, 1.5
    w0 = math.sqrt(k / m)
    net = Network("resonant").add(
        ForceSource("F", ["x", "ground"], waveform=Sine(amplitude=Fa, frequency=w0 / (2 * math.pi))),
        Mass("m", ["x"], m=m), Spring("k", ["x", "ground"], k=k))
    t_end = 40 * 2 * math.pi / w0
    r = simulate(net, t_end)
    t = np.linspace(0, t_end, 1001)
    s = r.series(["x", "x.x", "k.flow"], t)
    x = Fa * (np.sin(w0 * t) - w0 * t * np.cos(w0 * t)) / (2 * m * w0**2)
    close(s["x"], Fa * t * np.sin(w0 * t) / (2 * m), 1e-9)
    close(s["x.x"], x, 1e-9)
    close(s["k.flow"], k * x, 1e-9)
    assert r.energy_balance_residual < 1e-9


def test_undamped_lc_driven_at_resonance_grows_linearly():
    """Current I sin(w0 t) into L || C from rest: V = I t sin(w0 t) / (2 C)."""
    L, C, I = 0.2, 5e-3, 0.3
    w0 = 1 / math.sqrt(L * C)
    net = Network("lc").add(
        CurrentSource("I", ["n", "ground"], waveform=Sine(amplitude=I, frequency=w0 / (2 * math.pi))),
        Inductor("L", ["n", "ground"], L=L), Capacitor("C", ["n", "ground"], C=C))
    t_end = 25 * 2 * math.pi / w0
    r = simulate(net, t_end)
    t = np.linspace(0, t_end, 777)
    s = r.series(["n", "L.flow", "C.flow"], t)
    close(s["n"], I * t * np.sin(w0 * t) / (2 * C), 1e-9)
    # i_L = (1/L) int V = I (sin(w0 t) - w0 t cos(w0 t)) / 2
    close(s["L.flow"], I * (np.sin(w0 * t) - w0 * t * np.cos(w0 * t)) / 2, 1e-9)
    close(s["L.flow"] + s["C.flow"], I * np.sin(w0 * t), 1e-9, scale=np.max(np.abs(s["L.flow"])))
    assert r.energy_balance_residual < 1e-9


def test_resonant_input_with_free_mass_and_polynomial_together():
    """A free mass under F = F1 + F2 cos(w t) (singular A and a sine together):
    v = (F1 t + F2 sin(w t) / w) / m, x = (F1 t^2 / 2 + F2 (1 - cos(w t)) / w^2) / m."""
    F1, F2, f = 0.5, 2.0, 0.8
    w = 2 * math.pi * f
    wave = Multisine(components=[Cosine(amplitude=F2, frequency=f)], offset=F1)
    net = Network("mixed").add(ForceSource("F", ["x", "ground"], waveform=wave), Mass("m", ["x"], m=M1))
    r = simulate(net, 12.0)
    t = np.linspace(0, 12, 121)
    s = r.series(["x", "x.x"], t)
    close(s["x"], (F1 * t + F2 * np.sin(w * t) / w) / M1, 1e-9)
    close(s["x.x"], (F1 * t**2 / 2 + F2 * (1 - np.cos(w * t)) / w**2) / M1, 1e-9)


def test_json_document_of_a_linear_run():
    r = simulate(rig(1.0), 5.0, average_from=4.0)
    doc = r.to_json()
    assert doc["t_end"] == pytest.approx(5.0)
    assert doc["window"] == pytest.approx([4.0, 5.0])
    assert set(doc["elements"]) == {"force", "inertance", "electrical", "mechanical", "spring"}
    for v in doc["elements"].values():
        assert v["mean_power"] == pytest.approx(v["energy"] / 1.0)
    assert doc["switches"] == {} and doc["events"] == []
    assert doc["initial_jump_energy"] == pytest.approx(0.0, abs=1e-15)


# ---------------------------------------------------------------------------------------------
# initial values (DESIGN section 7 'initial:') and tabulated inputs
# ---------------------------------------------------------------------------------------------

def test_initial_spring_force_free_oscillation():
    """Spring preloaded to F0, mass at rest: f_k = F0 cos(w0 t), v = -F0 sin(w0 t) / (m w0);
    node displacement starts at 0: x.x = F0 (cos(w0 t) - 1) / k."""
    m, k, Fk = 2.0, 50.0, 3.0
    w0 = math.sqrt(k / m)
    net = Network("preload").add(Mass("m", ["x"], m=m), Spring("k", ["x", "ground"], k=k))
    net.set_initial("k", Fk)
    r = simulate(net, 5.0)
    t = np.linspace(0, 5, 101)
    s = r.series(["x", "x.x", "k.flow", "k.stored", "m.stored"], t)
    close(s["k.flow"], Fk * np.cos(w0 * t), 1e-9)
    close(s["x"], -Fk * np.sin(w0 * t) / (m * w0), 1e-9)
    close(s["x.x"], Fk * (np.cos(w0 * t) - 1) / k, 1e-9)
    close(s["k.stored"] + s["m.stored"], Fk**2 / (2 * k) + 0 * t, 1e-9)
    assert r.initial_jump_energy == pytest.approx(0.0, abs=1e-12)


def test_initial_values_from_yaml_rc_and_rl_discharge():
    text = """regshock: 1
name: discharge
parameters: {C0: 1 mF, R0: 1 kohm, L0: 2 H}
elements:
  - {name: C, type: capacitor, nodes: [p, ground], C: C0}
  - {name: R, type: resistor, nodes: [p, ground], R: R0}
  - {name: L, type: inductor, nodes: [q, ground], L: L0}
  - {name: R2, type: resistor, nodes: [q, ground], R: 4 ohm}
initial: {C: 5 V, L: 1.5}
analyses:
  - {type: transient, t_end: 2 s}
"""
    nl = loads_netlist(text)
    r = simulate(nl.network, nl.analyses[0].t_end)
    t = np.array([0.0, 0.3, 1.0, 2.0])
    s = r.series(["p", "L.flow", "q"], t)
    close(s["p"], 5 * np.exp(-t / 1.0), 1e-9)              # tau = R C = 1 s
    close(s["L.flow"], 1.5 * np.exp(-2 * t), 1e-9)         # tau = L / R = 0.5 s
    close(s["q"], -4 * 1.5 * np.exp(-2 * t), 1e-9)         # V = L di/dt
    E_R = 0.5 * 1e-3 * 25 * (1 - math.exp(-4))
    assert r.energy("R") == pytest.approx(E_R, rel=1e-9)
    assert r.energy("R2") == pytest.approx(0.5 * 2 * 1.5**2 * (1 - math.exp(-8)), rel=1e-9)


def test_table_force_on_free_mass_is_piecewise_exact():
    """Triangle force 0 -> 2 N -> 0 over [0, 2] s, held at 0 afterwards: v = (int F) / m."""
    from regshock_net import Table
    m = 2.0
    net = Network("table").add(ForceSource("F", ["x", "ground"], waveform=Table(times=[0, 1, 2], values=[0, 2, 0])),
                               Mass("m", ["x"], m=m))
    r = simulate(net, 3.0)
    t = np.linspace(0, 3, 31)
    impulse = np.where(t < 1, t**2, np.where(t < 2, 4 * t - t**2 - 2, 2.0))
    close(r.series(["x"], t)["x"], impulse / m, 1e-7)   # an accurate ODE solver is allowed here


# ---------------------------------------------------------------------------------------------
# every shipped linear model with sinusoidal inputs against the phasor reference
# ---------------------------------------------------------------------------------------------

def _waveform_dict(w):
    if isinstance(w, (Sine, Cosine)):
        if w.offset:
            return None
        return {"shape": "sine" if isinstance(w, Sine) else "cosine", "amplitude": w.amplitude,
                "frequency": w.frequency, "phase": w.phase}
    if isinstance(w, Multisine):
        comps = [_waveform_dict(c) for c in w.components]
        if w.offset or any(c is None for c in comps):
            return None
        return {"shape": "multisine", "components": comps}
    return None


def reference_dict(network):
    """The loaded network in the phasor reference's vocabulary (None if it has elements or
    waveforms the reference does not cover: switches, friction, constants, tables ...)."""
    import reference.phasor as ph
    env = network.environment()
    out = []
    for e in network.flat_elements():
        if e.type_name not in ph._KNOWN:
            return None
        d = {"name": e.name, "type": e.type_name, "nodes": list(e.nodes)}
        d.update({p: e.numeric(p, env) for p in e.values})
        if e.has_waveform:
            d["waveform"] = _waveform_dict(e.waveform)
            if d["waveform"] is None:
                return None
        out.append(d)
    return {"elements": out}


@pytest.mark.parametrize("path", sorted(p for p in (ROOT / "models").glob("*.yaml")       # netlists only, not
                                         if p.read_text().startswith("regshock: 1")),   # design specs/catalogues
                         ids=lambda p: p.name)
def test_shipped_linear_models_against_phasor_reference(path):
    nl = load_netlist(path)
    d = reference_dict(nl.network)
    if d is None:
        pytest.skip("not a linear network with sinusoidal inputs")
    ref = steady_state_powers(d)
    assert_powers_match(steady_state(nl.network), ref)


RC_MAINS = """
regshock: 1
name: rc-mains
parameters: {A: 325 V, f: 50 Hz, R: 1 ohm, C: 10 nF}
elements:
  - {name: src, type: voltage_source, nodes: [in, ground], waveform: {shape: sine, amplitude: A, frequency: f}}
  - {name: r1, type: resistor, nodes: [in, out], R: R}
  - {name: c1, type: capacitor, nodes: [out, ground], C: C}
"""


@pytest.mark.parametrize("C", [1e-5, 1e-7, 1e-8, 1e-9, 1e-11])
def test_a_capacitor_that_follows_its_source_dissipates_the_closed_form(C):
    """1 ohm and C on 325 V at 50 Hz: P_R = (A w C)^2 R / 2 (1 + (w R C)^2), a power 1e-5 to
    1e-11 of the capacitor's reactive one (w R C = 3e-3 .. 3e-9). The current is the small
    difference of the source and the capacitor's voltage; it is now formed once in each row (the
    window's quadratic forms in the split's coordinates), and the stiff pole (1/RC up to 1e11
    1/s) no longer keeps the sine in the exponential. Before: 4e-8 wrong at 100 nF, 2e-5 at
    10 nF, 26 % at 100 pF."""
    nl = loads_netlist(RC_MAINS, {"C": repr(C)})
    w, A = 2 * math.pi * 50.0, 325.0
    exact = (A * w * C) ** 2 / (2 * (1 + (w * C) ** 2))
    r = steady_state(nl.network)
    assert r.mean_power("r1") == pytest.approx(exact, rel=1e-12)
    # (the source's and the capacitor's real powers, second order in w R C, are known only to
    # eps / (w R C)^2 of their reactive power A^2 w C / 2 from states that follow the source)
