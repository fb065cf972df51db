"""Issue 8: real switched circuits and starts from rest, each against an independent reference
(a closed form, or tests/reference/hybrid.py on hand-written equations at rtol 1e-12).

The netlists are what a user writes on the first day: textbook rectifiers with series R, L,
v_f, r_on and a smoothing C; braking stops; a clutch-and-brake train switching at one instant;
MMR starts from rest under every waveform; many diodes on one source.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from reference.hybrid import Mode, simulate as reference
from helpers import NETLISTS

W50 = 2 * math.pi * 50


def run(text: str, t_end: float, window_from: float, **overrides):
    net = rn.loads_netlist(text, overrides).network
    return rn.simulate(net, t_end, average_from=window_from)


def rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


# --- half-wave rectifiers -------------------------------------------------------------------------

HALF_WAVE = """regshock: 1
name: half-wave
parameters: {V: 10 V, R_s: 1 ohm, v_f: 0.3 V, r_on: 0 ohm, C: 1 mF, R_L: 10 ohm}
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: V, frequency: 50 Hz}}
  - {name: rs, type: resistor, nodes: [a, b], R: R_s}
  - {name: d, type: diode, nodes: [b, out], v_f: v_f, r_on: r_on}
  - {name: cap, type: capacitor, nodes: [out, ground], C: C}
  - {name: load, type: resistor, nodes: [out, ground], R: R_L}
"""


def half_wave_reference(V=10.0, R_s=1.0, v_f=0.3, r_on=0.0, C=1e-3, R_L=10.0, t_end=0.1, t0=0.06,
                        method="DOP853"):
    src = lambda t: V * math.sin(W50 * t)  # noqa: E731
    cur = lambda t, y: (src(t) - v_f - y[0]) / (R_s + r_on)  # noqa: E731
    modes = {
        "on": Mode(lambda t, y: [(cur(t, y) - y[0] / R_L) / C], lambda t, y: [y[0] ** 2 / R_L],
                   [(cur, -1, lambda t, y: "off")]),
        "off": Mode(lambda t, y: [-y[0] / (R_L * C)], lambda t, y: [y[0] ** 2 / R_L],
                    [(lambda t, y: src(t) - v_f - y[0], 1, lambda t, y: "on")]),
    }
    # from rest: with v_f = 0 the diode conducts from t = 0 (the source rises from 0)
    return reference(modes, "on" if v_f == 0 else "off", [0.0], t_end, t0, 1, method=method)


@pytest.mark.parametrize("v_f, r_on", [(0.3, 0.0), (0.0, 0.0), (0.3, 0.05), (0.7, 0.5)])
def test_half_wave_rectifier_with_smoothing_capacitor(v_f, r_on):
    r = run(HALF_WAVE, 0.1, 0.06, v_f=v_f, r_on=r_on)
    ref = half_wave_reference(v_f=v_f, r_on=r_on)
    assert rel(r.mean_power("load"), ref.means[0]) < 1e-7
    ons = [e.t for e in r.events if e.element == "d" and e.state == "on"]
    ref_ons = [t for t, a, b in ref.events if b == "on"]
    assert len(ons) == len(ref_ons) and np.allclose(ons, ref_ons, rtol=0, atol=1e-9)
    assert r.energy_balance_residual < 1e-9


HALF_WAVE_L = """regshock: 1
name: half-wave-with-winding-inductance
parameters: {V: 10 V, R_s: 1 ohm, L: 1 mH, v_f: 0.3 V, R_L: 10 ohm}
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: V, frequency: 50 Hz}}
  - {name: rs, type: resistor, nodes: [a, b], R: R_s}
  - {name: coil, type: inductor, nodes: [b, c], L: L}
  - {name: d, type: diode, nodes: [c, out], v_f: v_f}
  - {name: load, type: resistor, nodes: [out, ground], R: R_L}
"""


def test_half_wave_with_series_inductance():
    V, R_s, L, v_f, R_L = 10.0, 1.0, 1e-3, 0.3, 10.0
    src = lambda t: V * math.sin(W50 * t)  # noqa: E731
    modes = {"on": Mode(lambda t, y: [(src(t) - v_f - (R_s + R_L) * y[0]) / L], lambda t, y: [R_L * y[0] ** 2],
                        [(lambda t, y: y[0], -1, lambda t, y: "off")]),
             "off": Mode(lambda t, y: [0.0], lambda t, y: [0.0],
                         [(lambda t, y: src(t) - v_f, 1, lambda t, y: "on")])}
    ref = reference(modes, "off", [0.0], 0.1, 0.06, 1)
    r = run(HALF_WAVE_L, 0.1, 0.06)
    assert rel(r.mean_power("load"), ref.means[0]) < 1e-7
    offs = [e.t for e in r.events if e.state == "off"]
    assert np.allclose(offs, [t for t, a, b in ref.events if b == "off"], rtol=0, atol=1e-9)


HALF_WAVE_LC = HALF_WAVE_L.replace(
    "  - {name: load, type: resistor, nodes: [out, ground], R: R_L}\n",
    "  - {name: load, type: resistor, nodes: [out, ground], R: R_L}\n"
    "  - {name: cap, type: capacitor, nodes: [out, ground], C: 470 uF}\n")


def test_half_wave_with_inductance_and_smoothing_capacitor():
    V, R_s, L, v_f, R_L, C = 10.0, 1.0, 1e-3, 0.3, 10.0, 470e-6
    src = lambda t: V * math.sin(W50 * t)  # noqa: E731
    modes = {"on": Mode(lambda t, y: [(src(t) - R_s * y[0] - v_f - y[1]) / L, (y[0] - y[1] / R_L) / C],
                        lambda t, y: [y[1] ** 2 / R_L], [(lambda t, y: y[0], -1, lambda t, y: "off")]),
             "off": Mode(lambda t, y: [0.0, -y[1] / (R_L * C)], lambda t, y: [y[1] ** 2 / R_L],
                         [(lambda t, y: src(t) - v_f - y[1], 1, lambda t, y: "on")])}
    ref = reference(modes, "off", [0.0, 0.0], 0.1, 0.06, 1)
    r = run(HALF_WAVE_LC, 0.1, 0.06)
    assert rel(r.mean_power("load"), ref.means[0]) < 1e-7


# --- full-wave bridges ------------------------------------------------------------------------------

BRIDGE = """regshock: 1
name: full-wave-bridge
parameters: {V: 12 V, R_s: 0.5 ohm, v_f: 0.35 V, C: 2 mF, R_L: 5 ohm}
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: V, frequency: 50 Hz}}
  - {name: rs, type: resistor, nodes: [a, p], R: R_s}
  - {name: bridge, type: bridge_rectifier, nodes: [p, ground, dc, dcn], v_f: v_f}
  - {name: cap, type: capacitor, nodes: [dc, dcn], C: C}
  - {name: load, type: resistor, nodes: [dc, dcn], R: R_L}
"""


def test_full_wave_bridge_with_smoothing_capacitor():
    V, R_s, v_f, C, R_L = 12.0, 0.5, 0.35, 2e-3, 5.0
    src = lambda t: V * math.sin(W50 * t)  # noqa: E731
    pos = lambda t, y: (src(t) - 2 * v_f - y[0]) / R_s  # noqa: E731
    neg = lambda t, y: (-src(t) - 2 * v_f - y[0]) / R_s  # noqa: E731
    p = lambda t, y: [y[0] ** 2 / R_L]  # noqa: E731
    modes = {"pos": Mode(lambda t, y: [(pos(t, y) - y[0] / R_L) / C], p, [(pos, -1, lambda t, y: "off")]),
             "neg": Mode(lambda t, y: [(neg(t, y) - y[0] / R_L) / C], p, [(neg, -1, lambda t, y: "off")]),
             "off": Mode(lambda t, y: [-y[0] / (R_L * C)], p,
                         [(pos, 1, lambda t, y: "pos"), (neg, 1, lambda t, y: "neg")])}
    ref = reference(modes, "off", [0.0], 0.1, 0.06, 1)
    r = run(BRIDGE, 0.1, 0.06)
    assert rel(r.mean_power("load"), ref.means[0]) < 1e-7
    assert r.energy_balance_residual < 1e-9


BRIDGE_L = BRIDGE.replace("  - {name: rs, type: resistor, nodes: [a, p], R: R_s}\n",
                          "  - {name: rs, type: resistor, nodes: [a, b], R: R_s}\n"
                          "  - {name: winding, type: inductor, nodes: [b, p], L: 3 mH}\n")


def test_full_wave_bridge_with_winding_inductance_and_capacitor():
    V, R_s, L, v_f, C, R_L = 12.0, 0.5, 3e-3, 0.35, 2e-3, 5.0
    src = lambda t: V * math.sin(W50 * t)  # noqa: E731
    p = lambda t, y: [y[1] ** 2 / R_L]  # noqa: E731
    modes = {
        "pos": Mode(lambda t, y: [(src(t) - R_s * y[0] - 2 * v_f - y[1]) / L, (y[0] - y[1] / R_L) / C], p,
                    [(lambda t, y: y[0], -1, lambda t, y: "off")]),
        "neg": Mode(lambda t, y: [(src(t) - R_s * y[0] + 2 * v_f + y[1]) / L, (-y[0] - y[1] / R_L) / C], p,
                    [(lambda t, y: y[0], 1, lambda t, y: "off")]),
        "off": Mode(lambda t, y: [0.0, -y[1] / (R_L * C)], p,
                    [(lambda t, y: src(t) - 2 * v_f - y[1], 1, lambda t, y: "pos"),
                     (lambda t, y: -src(t) - 2 * v_f - y[1], 1, lambda t, y: "neg")])}
    ref = reference(modes, "off", [0.0, 0.0], 0.1, 0.06, 1)
    r = run(BRIDGE_L, 0.1, 0.06)
    assert rel(r.mean_power("load"), ref.means[0]) < 1e-7


def test_bridge_with_dc_choke_overlap_runs_with_r_on_and_balances_energy():
    """A DC choke keeps the DC current flowing while the AC current reverses through the
    winding: all four diodes conduct during the overlap (possible with r_on > 0)."""
    text = BRIDGE_L.replace("v_f: v_f}", "v_f: v_f, r_on: 0.01}").replace(
        "  - {name: cap, type: capacitor, nodes: [dc, dcn], C: C}\n", "").replace(
        "nodes: [dc, dcn], R: R_L}", "nodes: [m, dcn], R: R_L}\n  - {name: choke, type: inductor, nodes: [dc, m], L: 0.1}")
    r = run(text, 0.1, 0.06)
    assert r.energy_balance_residual < 1e-9
    on = {n: s["on_fraction"] for n, s in r.switch_summary().items()}
    assert sum(on.values()) > 2.0 + 0.05          # more than two diodes on at a time: overlap


# --- braking, clutches ------------------------------------------------------------------------------

BRAKE = """regshock: 1
name: braked-shaft
parameters: {J: 0.5 kg*m^2, t_c: 2 N*m, c: 0.1 N*m*s/rad, w0: 10 rad/s}
elements:
  - {name: flywheel, type: inertia, nodes: [w], J: J}
  - {name: brake, type: rotational_friction, nodes: [w, ground], t_c: t_c}
  - {name: drag, type: rotational_damper, nodes: [w, ground], c: c}
initial: {flywheel: w0}
"""


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_braked_shaft_comes_to_rest_at_the_closed_form_instant(scale):
    """J w' = -t_c - c w stops at t* = (J/c) ln(1 + c w0 / t_c); the brake then sticks. The
    brake dissipates t_c int w, the drag c int w^2, together the initial kinetic energy."""
    J, t_c, c, w0 = 0.5 * scale, 2.0 * scale, 0.1 * scale, 10.0
    r = run(BRAKE, 5.0, 0.0, J=J, t_c=t_c, c=c)
    t_stop = (J / c) * math.log(1 + c * w0 / t_c)
    assert [e.state for e in r.events] == ["stick"]
    assert abs(r.events[0].t - t_stop) < 1e-10
    a, b = w0 + t_c / c, t_c / c                      # w = a exp(-c t / J) - b
    k = c / J
    brake = t_c * (a / k * (1 - math.exp(-k * t_stop)) - b * t_stop)
    assert rel(r.energy("brake"), brake) < 1e-9
    assert rel(r.energy("brake") + r.energy("drag"), 0.5 * J * w0 ** 2) < 1e-9


STICK_SLIP = """regshock: 1
name: stick-slip-restart
parameters: {J: 0.2 kg*m^2, t_c: 0.6 N*m, c: 0.05 N*m*s/rad, T0: 1 N*m}
elements:
  - {name: motor, type: torque_source, nodes: [w, ground], waveform: {shape: sine, amplitude: T0, frequency: 1 Hz}}
  - {name: flywheel, type: inertia, nodes: [w], J: J}
  - {name: brake, type: rotational_friction, nodes: [w, ground], t_c: t_c}
  - {name: drag, type: rotational_damper, nodes: [w, ground], c: c}
"""


def test_stick_slip_stops_and_restarts_like_hand_written_equations():
    J, t_c, c, T0 = 0.2, 0.6, 0.05, 1.0
    T = lambda t: T0 * math.sin(2 * math.pi * t)  # noqa: E731
    p = lambda t, y: [t_c * abs(y[0]), c * y[0] ** 2]  # noqa: E731
    modes = {"stick": Mode(lambda t, y: [0.0], lambda t, y: [0.0, 0.0],
                           [(lambda t, y: T(t) - t_c, 1, lambda t, y: "slip+"),
                            (lambda t, y: T(t) + t_c, -1, lambda t, y: "slip-")]),
             "slip+": Mode(lambda t, y: [(T(t) - t_c - c * y[0]) / J], p,
                           [(lambda t, y: y[0], -1, lambda t, y: "stick")]),
             "slip-": Mode(lambda t, y: [(T(t) + t_c - c * y[0]) / J], p,
                           [(lambda t, y: y[0], 1, lambda t, y: "stick")])}
    ref = reference(modes, "stick", [0.0], 3.0, 1.0, 2)
    r = run(STICK_SLIP, 3.0, 1.0)
    assert rel(r.mean_power("brake"), ref.means[0]) < 1e-7
    assert rel(r.mean_power("drag"), ref.means[1]) < 1e-7
    got = [(round(e.t, 9), e.state) for e in r.events]
    want = [(round(t, 9), "stick" if b == "stick" else "slip") for t, a, b in ref.events]
    assert got == want


CLUTCH_BRAKE = """regshock: 1
name: gear-clutch-brake
parameters: {J_1: 0.1 kg*m^2, c_1: 0.2 N*m*s/rad, r: 2, J_2: 1 kg*m^2, t_c: 0.1 N*m}
elements:
  - {name: motor, type: torque_source, nodes: [w1, ground], waveform: {shape: ramp, slope: 1}}
  - {name: rotor, type: inertia, nodes: [w1], J: J_1}
  - {name: bearing, type: rotational_damper, nodes: [w1, ground], c: c_1}
  - {name: gear, type: gear, nodes: [w1, ground, w1g, ground], r: r}
  - {name: clutch, type: sprag_clutch, nodes: [w1g, w2]}
  - {name: flywheel, type: inertia, nodes: [w2], J: J_2}
  - {name: brake, type: rotational_friction, nodes: [w2, ground], t_c: t_c}
initial: {rotor: -1}
"""


def test_gear_train_clutch_and_brake_switch_at_the_same_instant():
    """The rotor, turning backwards, is driven up by a ramp torque; when it passes zero the
    clutch engages the braked flywheel, and the torque it passes on (T / r) already exceeds
    the brake's t_c, so the brake slips at the same instant."""
    J1, c1, r, J2, t_c = 0.1, 0.2, 2.0, 1.0, 0.1
    modes = {
        "free": Mode(lambda t, y: [(t - c1 * y[0]) / J1], lambda t, y: [0.0, c1 * y[0] ** 2],
                     [(lambda t, y: y[0], 1, lambda t, y: "driving" if t / r > t_c else "held")]),
        "driving": Mode(lambda t, y: [(t - c1 * y[0] - r * t_c) / (J1 + r * r * J2)],
                        lambda t, y: [t_c * r * y[0], c1 * y[0] ** 2], []),
    }
    ref = reference(modes, "free", [-1.0], 2.0, 0.0, 2)
    res = run(CLUTCH_BRAKE, 2.0, 0.0)
    t_e = ref.events[0][0]
    assert ref.events[0][2] == "driving" and t_e / r > t_c
    events = [(e.element, e.state) for e in res.events]
    assert sorted(events) == [("brake", "slip"), ("clutch", "on")]
    assert all(abs(e.t - t_e) < 1e-10 for e in res.events)
    assert rel(res.energy("brake"), ref.means[0] * 2.0) < 1e-7
    assert rel(res.energy("bearing"), ref.means[1] * 2.0) < 1e-7


# --- MMR starts from rest under every waveform ------------------------------------------------------

MMR_TORQUE = """regshock: 1
name: mmr-rig-torque
parameters: {J_2: 0.105 kg*m^2, c_m: 15 N*m*s/rad, J_g: 0.221 kg*m^2, c_e: 1 N*m*s/rad}
elements:
  - {name: torque, type: torque_source, nodes: [w_in, ground], waveform: WAVE}
  - {name: primary, type: inertia, nodes: [w_in], J: J_2}
  - {name: mechanical, type: rotational_damper, nodes: [w_in, ground], c: c_m}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e}
"""

WAVES = {
    "sine": ("{shape: sine, amplitude: 1, frequency: 10}", lambda t: math.sin(20 * math.pi * t), "F"),
    "cosine": ("{shape: cosine, amplitude: 1, frequency: 10}", lambda t: math.cos(20 * math.pi * t), "F"),
    "negative sine": ("{shape: sine, amplitude: -1, frequency: 10}", lambda t: -math.sin(20 * math.pi * t), "B"),
    "ramp": ("{shape: ramp, slope: -3}", lambda t: -3 * t, "B"),
    "constant": ("{shape: constant, value: 0.5}", lambda t: 0.5, "F"),
    "multisine": ("{shape: multisine, components: [{amplitude: 1, frequency: 10}, {amplitude: -0.5, frequency: 20}]}",
                  lambda t: math.sin(20 * math.pi * t) - 0.5 * math.sin(40 * math.pi * t), "F"),
    "multisine cancelling": ("{shape: multisine, components: [{amplitude: 1, frequency: 10}, "
                             "{amplitude: -0.5, frequency: 20}, {amplitude: 0, frequency: 30}]}",
                             lambda t: math.sin(20 * math.pi * t) - 0.5 * math.sin(40 * math.pi * t), "F"),
    "table": ("{shape: table, time: [0, 0.05, 0.1, 0.3], value: [0, -1, 1, 0.2]}",
              lambda t: float(np.interp(t, [0, 0.05, 0.1, 0.3], [0, -1, 1, 0.2])), "B"),
}


def mmr_reference(T, first: str, t_end: float, t0: float, J2=0.105, cm=15.0, Jg=0.221, ce=1.0):
    J = J2 + Jg
    eng = lambda t, y: (T(t) - (cm + ce) * y[0]) / J  # noqa: E731
    pw = lambda t, y: [ce * y[1] ** 2]  # noqa: E731
    modes = {
        "F": Mode(lambda t, y: [eng(t, y), eng(t, y)], pw,
                  [(lambda t, y: Jg * eng(t, y) + ce * y[1], -1, lambda t, y: "D")]),
        "B": Mode(lambda t, y: [eng(t, y), -eng(t, y)], pw,
                  [(lambda t, y: -Jg * eng(t, y) + ce * y[1], -1, lambda t, y: "D")]),
        "D": Mode(lambda t, y: [(T(t) - cm * y[0]) / J2, -ce * y[1] / Jg], pw,
                  [(lambda t, y: y[1] - y[0], -1, lambda t, y: "F"),
                   (lambda t, y: y[1] + y[0], -1, lambda t, y: "B")]),
    }
    return reference(modes, first, [0.0, 0.0], t_end, t0, 1)


@pytest.mark.parametrize("wave", list(WAVES))
def test_mmr_rig_starts_from_rest_under_every_waveform(wave):
    spec, T, first = WAVES[wave]
    r = run(MMR_TORQUE.replace("WAVE", spec), 0.5, 0.2)
    assert r.trajectory.initial_modes == {"rectifier.forward": "on" if first == "F" else "off",
                                          "rectifier.backward": "on" if first == "B" else "off"}
    ref = mmr_reference(T, first, 0.5, 0.2)
    assert rel(r.mean_power("electrical"), ref.means[0]) < 1e-7
    assert r.energy_balance_residual < 1e-9


QUARTER_CAR = """regshock: 1
name: quarter-car-mmr-from-rest
parameters: {m_s: 240 kg, k_s: 16 kN/m, c_m: 750 N*s/m, c_e: 400 N*s/m, b_1: 60 kg, b_2: 70 kg,
             X: 0.05 m, f: 1 Hz, lead: 6.283185307179586 m}
elements:
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: SHAPE, amplitude: X, frequency: f}}
  - {name: suspension, type: spring, nodes: [body, r], k: k_s}
  - {name: mechanical, type: damper, nodes: [body, r], c: c_m}
  - {name: primary, type: inerter, nodes: [body, r], b: b_1}
  - {name: screw, type: lead_screw, nodes: [body, r, w, ground], l: lead}
  - {name: rectifier, type: mmr, nodes: [w, ground, w_g, ground]}
  - {name: generator, type: rotational_inerter, nodes: [w_g, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e*(lead/(2*pi))**2}
  - {name: sprung, type: mass, nodes: [body], m: m_s}
"""


@pytest.mark.parametrize("shape", ["sine", "cosine"])
def test_quarter_car_with_mmr_starts_from_rest(shape):
    """Road X sin or X cos: the cosine road starts with zero velocity and nonzero acceleration
    and reaches the clutches through its second derivative."""
    ms, ks, cm, ce, b1, b2, X, w = 240.0, 16e3, 750.0, 400.0, 60.0, 70.0, 0.05, 2 * math.pi
    if shape == "sine":
        vr, ar = (lambda t: X * w * math.cos(w * t)), (lambda t: -X * w * w * math.sin(w * t))
    else:
        vr, ar = (lambda t: -X * w * math.sin(w * t)), (lambda t: -X * w * w * math.cos(w * t))
    # y = [relative displacement x, body velocity v, generator speed w_g]; u = v - v_r
    eng = lambda t, y: (-ks * y[0] - (cm + ce) * (y[1] - vr(t)) + (b1 + b2) * ar(t)) / (ms + b1 + b2)  # noqa: E731
    free = lambda t, y: (-ks * y[0] - cm * (y[1] - vr(t)) + b1 * ar(t)) / (ms + b1)  # noqa: E731
    pw = lambda t, y: [ce * y[2] ** 2]  # noqa: E731
    modes = {
        "F": Mode(lambda t, y: [y[1] - vr(t), eng(t, y), eng(t, y) - ar(t)], pw,
                  [(lambda t, y: b2 * (eng(t, y) - ar(t)) + ce * y[2], -1, lambda t, y: "D")]),
        "B": Mode(lambda t, y: [y[1] - vr(t), eng(t, y), -(eng(t, y) - ar(t))], pw,
                  [(lambda t, y: -b2 * (eng(t, y) - ar(t)) + ce * y[2], -1, lambda t, y: "D")]),
        "D": Mode(lambda t, y: [y[1] - vr(t), free(t, y), -ce * y[2] / b2], pw,
                  [(lambda t, y: y[2] - (y[1] - vr(t)), -1, lambda t, y: "F"),
                   (lambda t, y: y[2] + (y[1] - vr(t)), -1, lambda t, y: "B")]),
    }
    r = run(QUARTER_CAR.replace("SHAPE", shape), 3.0, 2.0)
    if shape == "sine":        # the road velocity X w at t = 0 is shared by impulse (two-stage start)
        v0 = (b1 + b2) * X * w / (ms + b1 + b2)
        first, y0 = "B", [0.0, v0, (X * w - v0)]
        assert r.trajectory.initial_modes["rectifier.backward"] == "on"
    else:                      # the road starts moving down (a = -X w^2): the body is left behind
        first, y0 = "F", [0.0, 0.0, 0.0]
        assert r.trajectory.initial_modes == {"rectifier.forward": "on", "rectifier.backward": "off"}
    ref = reference(modes, first, y0, 3.0, 2.0, 1)
    assert rel(r.mean_power("electrical"), ref.means[0]) < 1e-6
    assert r.energy_balance_residual < 1e-9


# --- many diodes --------------------------------------------------------------------------------

def many_half_waves(n: int) -> str:
    lines = ["regshock: 1", f"name: {n}-half-wave-branches", "elements:",
             "  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 10, frequency: 50}}"]
    for k in range(n):
        lines += [f"  - {{name: rs{k}, type: resistor, nodes: [a, b{k}], R: 1}}",
                  f"  - {{name: d{k}, type: diode, nodes: [b{k}, o{k}], v_f: 0.3}}",
                  f"  - {{name: cap{k}, type: capacitor, nodes: [o{k}, ground], C: 1 mF}}",
                  f"  - {{name: load{k}, type: resistor, nodes: [o{k}, ground], R: {10 + 3 * k}}}"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("n", [10, 20])
def test_ten_and_twenty_independent_half_wave_branches(n):
    """An ideal source decouples the branches: each one's power is that of the lone circuit."""
    r = run(many_half_waves(n), 0.04, 0.02)
    for k in range(0, n, max(1, n // 5)):
        ref = half_wave_reference(R_L=10.0 + 3 * k, t_end=0.04, t0=0.02)
        assert rel(r.mean_power(f"load{k}"), ref.means[0]) < 1e-7, k
    assert r.energy_balance_residual < 1e-9


def test_three_bridges_with_a_shared_winding_interact_and_balance_energy():
    """Three bridges behind one winding resistance: 12 diodes that do interact."""
    lines = ["regshock: 1", "name: three-bridges", "elements:",
             "  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 12, frequency: 50}}",
             "  - {name: rs, type: resistor, nodes: [a, p], R: 0.3}"]
    for k in range(3):
        lines += [f"  - {{name: br{k}, type: bridge_rectifier, nodes: [p, ground, dc{k}, n{k}], v_f: 0.35}}",
                  f"  - {{name: cap{k}, type: capacitor, nodes: [dc{k}, n{k}], C: 1 mF}}",
                  f"  - {{name: load{k}, type: resistor, nodes: [dc{k}, n{k}], R: {4 + k}}}"]
    r = run("\n".join(lines) + "\n", 0.06, 0.04)
    assert r.energy_balance_residual < 1e-9
    assert all(r.mean_power(f"load{k}") > 0 for k in range(3))


# --- odd scales -------------------------------------------------------------------------------

@pytest.mark.parametrize("r_scale, v_scale", [(1e-6, 1e-6), (1e6, 1e-6), (1e6, 1e3), (1e-6, 1e3)])
def test_half_wave_at_extreme_scales_keeps_its_events_and_scales_its_power(r_scale, v_scale):
    """Resistances x s, capacitance / s, voltages x a: the same dimensionless circuit, so the
    same switching instants and a load power a^2 / s times the unscaled reference."""
    ref = half_wave_reference()
    r = run(HALF_WAVE, 0.1, 0.06, V=10 * v_scale, R_s=r_scale, v_f=0.3 * v_scale, C=1e-3 / r_scale,
            R_L=10 * r_scale)
    assert rel(r.mean_power("load"), ref.means[0] * v_scale ** 2 / r_scale) < 1e-7
    ons = [e.t for e in r.events if e.state == "on"]
    assert np.allclose(ons, [t for t, a, b in ref.events if b == "on"], rtol=0, atol=1e-9)


def test_milliamp_rectifier_next_to_a_kilonewton_suspension():
    """One netlist holding the quarter car with its MMR (kN, W) and a 10 mV, mA half-wave
    rectifier (uW): each part gives what it gives alone."""
    car = QUARTER_CAR.replace("SHAPE", "cosine")
    small = "\n".join(line for line in HALF_WAVE.splitlines()[3:])          # its elements
    text = car.replace("parameters: {", "parameters: {V: 10 mV, R_s: 1 ohm, v_f: 3 mV, r_on: 0 ohm, "
                       "C: 1 mF, R_L: 10 ohm, ") + small.replace("elements:\n", "") + "\n"
    both = run(text, 3.0, 2.0)
    alone_car = run(car, 3.0, 2.0)
    alone_small = run(HALF_WAVE, 3.0, 2.0, V=0.01, v_f=0.003)
    assert rel(both.mean_power("electrical"), alone_car.mean_power("electrical")) < 1e-9
    assert rel(both.mean_power("load"), alone_small.mean_power("load")) < 1e-9
    assert both.mean_power("load") < 1e-4 < 1 < both.mean_power("electrical")


# --- random circuits (hypothesis) -------------------------------------------------------------

from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402


def forward_drops(hi: float):
    """A diode's drop [V]: 0, or a physical value up to hi (a subnormal such as 2e-313 V is refused
    by name: element values lie within 1e-150 .. 1e150)."""
    return st.floats(0, hi).map(lambda v: 0.0 if v < 1e-6 else v)


@pytest.mark.slow          # 25 hypothesis examples of a rectifier against the hand-written reference: ~5 s
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=st.floats(0.5, 50), R_s=st.floats(0.05, 20), v_f=forward_drops(0.8), r_on=st.sampled_from([0.0, 0.01, 0.3]),
       C=st.floats(1e-5, 5e-3), R_L=st.floats(1, 200))
def test_random_half_wave_rectifiers_match_the_reference(V, R_s, v_f, r_on, C, R_L):
    # LSODA: the draws include stiff circuits (R_s C = 5e-7 s beside the 20 ms period) on which
    # DOP853 takes 8-12 s a run (its steps held by stability); the two agree to 1e-10 on them
    ref = half_wave_reference(V=V, R_s=R_s, v_f=v_f, r_on=r_on, C=C, R_L=R_L, t_end=0.06, t0=0.04, method="LSODA")
    r = run(HALF_WAVE, 0.06, 0.04, V=V, R_s=R_s, v_f=v_f, r_on=r_on, C=C, R_L=R_L)
    assert abs(r.mean_power("load") - ref.means[0]) <= 1e-6 * max(ref.means[0], 1e-3 * V * V / R_L)


def random_switched_netlist(draw) -> str:
    """A random small switched circuit: a sine source, a series R (and maybe L), then one to
    three diode branches of random orientation into R (and maybe C) loads, or a bridge."""
    V = draw(st.floats(1, 20))
    lines = ["regshock: 1", "name: random-switched", "elements:",
             f"  - {{name: src, type: voltage_source, nodes: [a, ground], waveform: "
             f"{{shape: {draw(st.sampled_from(['sine', 'cosine']))}, amplitude: {V}, frequency: 50}}}}",
             f"  - {{name: rs, type: resistor, nodes: [a, b], R: {draw(st.floats(0.1, 10))}}}"]
    feed = "b"
    if draw(st.booleans()):
        lines.append(f"  - {{name: ls, type: inductor, nodes: [b, c], L: {draw(st.floats(1e-4, 5e-3))}}}")
        feed = "c"
    if draw(st.booleans()):
        v_f, r_on = draw(forward_drops(0.7)), draw(st.sampled_from([0.0, 0.02]))
        lines.append(f"  - {{name: br, type: bridge_rectifier, nodes: [{feed}, ground, dc, dn], v_f: {v_f}, r_on: {r_on}}}")
        lines.append(f"  - {{name: load, type: resistor, nodes: [dc, dn], R: {draw(st.floats(1, 100))}}}")
        if draw(st.booleans()):
            lines.append(f"  - {{name: cap, type: capacitor, nodes: [dc, dn], C: {draw(st.floats(1e-5, 3e-3))}}}")
    else:
        for k in range(draw(st.integers(1, 3))):
            a, c = (feed, f"o{k}") if draw(st.booleans()) else (f"o{k}", feed)
            lines.append(f"  - {{name: d{k}, type: diode, nodes: [{a}, {c}], v_f: {draw(forward_drops(0.7))}, "
                         f"r_on: {draw(st.sampled_from([0.0, 0.05]))}}}")
            lines.append(f"  - {{name: load{k}, type: resistor, nodes: [o{k}, ground], R: {draw(st.floats(1, 100))}}}")
            if draw(st.booleans()):
                lines.append(f"  - {{name: cap{k}, type: capacitor, nodes: [o{k}, ground], C: {draw(st.floats(1e-5, 3e-3))}}}")
        if feed == "c":      # an inductor needs a path when every diode is off
            lines.append("  - {name: bleed, type: resistor, nodes: [c, ground], R: 1000}")
    return "\n".join(lines) + "\n"


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_random_switched_circuits_are_never_refused_and_conserve_energy(data):
    text = random_switched_netlist(data.draw)
    r = run(text, 0.045, 0.02)
    assert r.energy_balance_residual < 1e-9, text


# --- the pivoting against the enumeration oracle ------------------------------------------------

@pytest.mark.parametrize("text", [BRIDGE_L, HALF_WAVE_LC, MMR_TORQUE.replace("WAVE", WAVES["multisine"][0])],
                         ids=["bridge-LC", "half-wave-LC", "mmr"])
def test_pivoting_picks_the_mode_that_enumeration_finds(text, monkeypatch):
    """At every event of these runs the least-index pivoting lands on a state that enumerating
    every state of the cluster finds consistent; where several are (a diode 'on' that carries
    zero current in every derivative is the same as 'off'), on the one with fewest closed."""
    from regshock_net.sim.switching import SwitchingLogic
    seen = []
    original = SwitchingLogic._select

    def checked(self, state, cluster, before, start):
        got = original(self, state, cluster, before, start)
        members = self._members(cluster)
        found = self.selector.enumerate(state, members, before, self._stores_of(cluster))
        keys = [c.key for c in found]
        assert got.key in keys
        if len(keys) > 1:       # degenerate: the pivot keeps the fewest switches closed
            closed = lambda k: sum(dict(k)[n] in self.model.element_of[n].conducting_states() for n in members)  # noqa: E731
            assert closed(got.key) == min(closed(k) for k in keys)
        seen.append(len(keys))
        return got
    monkeypatch.setattr(SwitchingLogic, "_select", checked)
    from regshock_net.sim.switching import switching_logic
    model = rn.Model(rn.loads_netlist(text).network)
    rn.simulate(model, 0.1)
    assert len(seen) >= 4
    assert switching_logic(model).fallbacks == 0         # the pivoting never cycled


def test_ideal_bridge_with_dc_choke_is_the_limit_of_small_r_on():
    """With ideal diodes the overlap runs through three conducting diodes (the fourth would
    close a loop of ideal drops whose circulating current nothing fixes). Its load power is
    the r_on -> 0 limit of the resistive model (linear in r_on: Richardson extrapolation)."""
    base = BRIDGE_L.replace("  - {name: cap, type: capacitor, nodes: [dc, dcn], C: C}\n", "").replace(
        "nodes: [dc, dcn], R: R_L}", "nodes: [m, dcn], R: R_L}\n  - {name: choke, type: inductor, nodes: [dc, m], L: 0.1}")
    power = {r_on: run(base.replace("v_f: v_f}", f"v_f: v_f, r_on: {r_on}}}"), 0.1, 0.06).mean_power("load")
             for r_on in (0.0, 1e-4, 1e-3)}
    limit = power[1e-4] + (power[1e-4] - power[1e-3]) / 9
    assert rel(power[0.0], limit) < 1e-5


# --- circuits a user writes on day one: never refused, energy conserved ----------------------------

CORPUS = sorted((NETLISTS / "switching" / "corpus").glob("*.yaml"))


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_day_one_circuits_run_and_conserve_energy(path):
    """A stick-slip oscillator on a belt, a voltage doubler, a capacitor across a diode fed by
    a current source, and the quarter car with an MMR on an ISO 8608 road started from rest."""
    nl = rn.load_netlist(path)
    r = rn.simulate(nl, nl.analyses[0].t_end)
    assert r.events
    assert r.energy_balance_residual < 1e-9


def bridges_behind_a_winding(n: int, C_mF, R) -> str:
    lines = ["regshock: 1", f"name: {n}-bridges", "elements:",
             "  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 12, frequency: 50}}",
             "  - {name: rs, type: resistor, nodes: [a, b], R: 0.3}",
             "  - {name: ls, type: inductor, nodes: [b, p], L: 0.5 mH}"]
    for k in range(n):
        c = C_mF(k) if callable(C_mF) else C_mF
        r = R(k) if callable(R) else R
        lines += [f"  - {{name: br{k}, type: bridge_rectifier, nodes: [p, ground, dc{k}, n{k}], v_f: 0.35}}",
                  f"  - {{name: cap{k}, type: capacitor, nodes: [dc{k}, n{k}], C: {c} mF}}",
                  f"  - {{name: load{k}, type: resistor, nodes: [dc{k}, n{k}], R: {r}}}"]
    return "\n".join(lines) + "\n"


def test_five_identical_bridges_behind_one_winding_equal_one_bridge_with_their_sum():
    """20 ideal diodes switching together (a degenerate LCP: ties at every event): five
    identical bridges fed through one winding behave as one bridge with 5 C and R / 5."""
    five = run(bridges_behind_a_winding(5, 1, 10), 0.06, 0.04)
    one = run(bridges_behind_a_winding(1, 5, 2), 0.06, 0.04)
    total = sum(five.mean_power(f"load{k}") for k in range(5))
    assert rel(total, one.mean_power("load0")) < 1e-9
    assert five.energy_balance_residual < 1e-9


@pytest.mark.parametrize("n", [4, 5])
def test_sixteen_and_twenty_interacting_diodes_with_winding_inductance(n):
    """Bridges of different smoothing capacitors behind one winding R and L: each joins the
    conduction at its own instant; the run balances energy and is never refused."""
    r = run(bridges_behind_a_winding(n, lambda k: 1 + k, lambda k: 4 + k), 0.06, 0.04)
    assert r.energy_balance_residual < 1e-9
    assert all(r.mean_power(f"load{k}") > 0 for k in range(n))
