"""Thesis chapter 6 (section 6.2): the source-isolator-receiver toolkit on the Table 6-1 car.

References: the closed forms of eqs 6-7 to 6-30 in the consistent forms of Appendix A(iv)
(Z_I = k/(jw) + c + jwb, Z_S = (k_t - w^2 m_us)/(jw), Y_R = 1/(jw m_s)), typed in here by
hand, and the numeric phasor solver of tests/reference (no code shared with regshock_net).
Then the features of Figures 6-5, 6-8 and 6-11 and the thesis's asymptotic claims, with the
claims that the model does not bear out recorded as such.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os

import numpy as np
import pytest
import sympy as sp
import yaml

from reference.phasor import phasors
from regshock_net import AnalysisError, load_netlist, loads_netlist
from regshock_net.cli.frequency_commands import add_frequency_commands
from regshock_net.analyses.frequency import S
from regshock_net.analyses.sir import FORCE, MIXED, VELOCITY, SourceIsolatorReceiver, verdict
from helpers import MODELS

MODEL = str(MODELS / "quarter_car_2dof.yaml")
ISOLATOR = "suspension,damper,inerter"
# Table 6-1 passenger car, b = 500 kg (section 6.2.1)
M_S, M_US, K_S, K_T, C, B = 240.0, 36.0, 16e3, 160e3, 980.0, 500.0
F = np.geomspace(0.05, 200.0, 61)


def closed_forms(f, b=B, c=C):
    """Appendix A(iv) with eqs 6-9, 6-11, 6-19, 6-20, 6-28, 6-30 (V = 1 m/s)."""
    w = 2 * np.pi * np.asarray(f, dtype=float)
    jw = 1j * w
    Z_I = K_S / jw + c + jw * b
    Z_S = (K_T - w**2 * M_US) / jw
    Y_I, Y_S, Y_R = 1 / Z_I, 1 / Z_S, 1 / (jw * M_S)
    T = K_T / (K_T - M_US * w**2)
    rel = T / (1 + (Y_R + Y_S) / Y_I)
    return {"Y_I": Y_I, "Y_S": Y_S, "Y_R": Y_R, "load": (Y_R + Y_I) / Y_S,
            "vel": 1 / (1 + Y_S / (Y_R + Y_I)), "force": 1 / (1 + (Y_R + Y_I) / Y_S), "T": T,
            "tr": T / (1 + (Y_S + Y_I) / Y_R), "rel": rel, "P": 0.5 * c * np.abs(rel) ** 2}


@pytest.fixture(scope="module")
def car():
    return SourceIsolatorReceiver(load_netlist(MODEL), ISOLATOR)


@pytest.fixture(scope="module")
def plain_car():
    return SourceIsolatorReceiver(load_netlist(MODEL), ISOLATOR, omit="inerter")


def rel_err(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b) / np.abs(b)))


# ---------------------------------------------------------------------------------------------
# the split and the closed forms
# ---------------------------------------------------------------------------------------------

def test_split_is_inferred(car):
    assert (car.source_node, car.receiver_node, car.input) == ("wheel", "body", "road")
    assert car.source_elements == ["road", "tyre", "unsprung"]
    assert car.receiver_elements == ["sprung"]
    assert car.harvesters == ["damper"]


def test_mobilities_are_appendix_a_iv(car):
    m_s, m_us, k_s, k_t, c, b = sp.symbols("m_s m_us k_s k_t c b")
    assert sp.simplify(car.Y_S.expression - S / (m_us * S**2 + k_t)) == 0
    assert sp.simplify(car.Y_I.expression - S / (b * S**2 + c * S + k_s)) == 0
    assert sp.simplify(car.Y_R.expression - 1 / (m_s * S)) == 0
    assert sp.simplify(car.Z_I.expression - (k_s / S + c + b * S)) == 0
    assert sp.simplify(car.Z_S.expression - (k_t + m_us * S**2) / S) == 0
    assert car.Y_I.latex() == r"\frac{s}{b s^{2} + c s + k_{s}}"
    ref = closed_forms(F)
    for name, resp in (("Y_I", car.Y_I), ("Y_S", car.Y_S), ("Y_R", car.Y_R)):
        assert rel_err(resp.evaluate(F), ref[name]) < 1e-12, name


def test_chapter6_ratios_match_closed_forms(car):
    ref = closed_forms(F)
    pairs = [("load", car.load_ratio), ("vel", car.velocity_ratio), ("force", car.force_ratio),
             ("T", car.free_transmissibility), ("tr", car.transmissibility), ("rel", car.relative_velocity)]
    for name, resp in pairs:
        assert rel_err(resp.evaluate(F), ref[name]) < 1e-10, name
    assert rel_err(car.harvested_power(F), ref["P"]) < 1e-10
    # eq 6-3: the blocked force is the source impedance times the free velocity
    eq = car.source_equivalent
    assert sp.simplify((eq.blocked_force - eq.impedance * eq.free_velocity).expression) == 0


def test_split_formulas_agree_with_the_whole_network(car):
    """Eqs 6-9, 6-11, 6-20, 6-30 from the split against the network solved at once."""
    for split, whole in ((car.transmissibility, car.direct_transmissibility),
                         (car.velocity_ratio, car.direct_velocity_ratio),
                         (car.force_ratio, car.direct_force_ratio)):
        assert sp.simplify((split - whole).expression) == 0, split.label
    assert rel_err(car.harvested_power_direct(F), car.harvested_power(F)) < 1e-9


def quarter_car_dict(c=C, b=B, parts=("source", "isolator", "receiver"), short=False, f_road=1.0):
    els = []
    if "source" in parts:
        els += [{"name": "road", "type": "velocity_source", "nodes": ["r", "ground"],
                 "waveform": {"shape": "cosine", "amplitude": 1.0, "frequency": f_road}},
                {"name": "tyre", "type": "spring", "nodes": ["r", "wheel"], "k": K_T},
                {"name": "unsprung", "type": "mass", "nodes": ["wheel"], "m": M_US}]
    if "isolator" in parts:
        els += [{"name": "suspension", "type": "spring", "nodes": ["wheel", "body"], "k": K_S},
                {"name": "damper", "type": "damper", "nodes": ["wheel", "body"], "c": c},
                {"name": "inerter", "type": "inerter", "nodes": ["wheel", "body"], "b": b}]
    if "receiver" in parts:
        els += [{"name": "sprung", "type": "mass", "nodes": ["body"], "m": M_S}]
    if short:
        els += [{"name": "block", "type": "velocity_source", "nodes": ["wheel", "ground"],
                 "waveform": {"shape": "sine", "amplitude": 1.0, "frequency": 977.0}}]
    return {"elements": els}


@pytest.mark.parametrize("f", [0.3, 0.74, 0.9, 4.5, 10.6, 40.0])
def test_against_phasor_reference(car, f):
    w = 2 * math.pi * f
    x, el = phasors(quarter_car_dict(f_road=f), w)              # V_o = 1 (cosine phasor)
    xs, _ = phasors(quarter_car_dict(parts=("source",), f_road=f), w)
    _, eb = phasors(quarter_car_dict(parts=("source",), short=True, f_road=f), w)
    v_free, f_b = xs["wheel"], eb["block"]["flow"]
    f_i = el["suspension"]["flow"] + el["damper"]["flow"] + el["inerter"]["flow"]
    assert rel_err(car.transmissibility.evaluate(f), x["body"]) < 1e-9
    assert rel_err(car.free_transmissibility.evaluate(f), v_free) < 1e-9
    assert rel_err(car.velocity_ratio.evaluate(f), x["wheel"] / v_free) < 1e-9
    assert rel_err(car.force_ratio.evaluate(f), f_i / f_b) < 1e-9
    assert rel_err(car.harvested_power(f), el["damper"]["power"]) < 1e-9


# ---------------------------------------------------------------------------------------------
# Figures 6-5, 6-8, 6-11
# ---------------------------------------------------------------------------------------------

def test_figure_6_5_source_characteristic(car):
    # velocity source at low frequency: |(Y_R+Y_I)/Y_S| >> 1 and V_us = V_free
    low = np.array([0.1, 0.3, 0.7, 1.0, 1.5])
    assert list(car.verdict(low)) == [VELOCITY] * 5
    assert np.all(np.abs(np.abs(car.velocity_ratio.evaluate([0.1, 0.3, 0.7])) - 1) < 0.05)
    # force source around the source natural frequency (|Y_S| -> infinity), F_I = F_b
    assert car.verdict(10.0)[()] == FORCE and abs(abs(car.force_ratio.evaluate(10.61)) - 1) < 1e-3
    # measured thresholds of the verdict (the thesis's 'f < 5 Hz velocity' is the ratio-1 point)
    assert np.allclose(car.crossover_hz(10.0), [1.6475], rtol=1e-3)
    assert np.allclose(car.crossover_hz(1.0), [4.5442], rtol=1e-3)
    assert np.allclose(car.crossover_hz(0.1), [8.814, 14.306], rtol=1e-3)
    # with the inerter the ratio tends to m_us (1/m_s + 1/b) = 0.222 at high frequency: mixed
    assert abs(abs(car.load_ratio.evaluate(1e4)) - M_US * (1 / M_S + 1 / B)) < 1e-4
    assert car.verdict(100.0)[()] == MIXED


def test_source_natural_frequency(car):
    f_s = math.sqrt(K_T / M_US) / (2 * math.pi)               # 10.61 Hz ("10 Hz" in the text)
    p = car.Y_S.poles_hz()
    assert np.allclose(np.abs(p), f_s, rtol=1e-12) and np.allclose(p.real, 0, atol=1e-9)
    assert abs(car.free_transmissibility.resonances_hz((1, 100))[0] - f_s) < 1e-6 * f_s


def test_figure_6_8_resonances_and_isolator_antiresonance(car, plain_car):
    # isolator natural frequency sqrt(k_s/b) = 0.900 Hz: |Y_I| -> max (infinite if undamped)
    f_i = math.sqrt(K_S / B) / (2 * math.pi)
    assert abs(car.Y_I.resonances_hz()[0] - f_i) < 1e-6 * f_i
    assert np.allclose(np.abs(car.transmissibility.zeros_hz()), f_i, rtol=1e-12)
    # primary resonance near 0.7 Hz (eq 6-25: sqrt(k_s/(m_s+b)) = 0.740 Hz undamped),
    # secondary at 4.5 Hz; with Table 6-1's c = 980 the dip of |V_r/V_o| sits at 1.008 Hz
    res = car.transmissibility.resonances_hz((0.05, 100))
    assert np.allclose(res, [0.6913, 4.5443], rtol=1e-3)
    assert np.allclose(car.transmissibility.antiresonances_hz((0.05, 100)), [1.0076], rtol=1e-3)
    # the Appendix's c = 98 puts the dip at the isolator frequency, as Figure 6-8 shows
    light = SourceIsolatorReceiver(load_netlist(MODEL, {"c": 98.0}), ISOLATOR)
    assert abs(light.transmissibility.antiresonances_hz((0.05, 100))[0] - f_i) < 0.002
    # without the inerter: primary 1.20 Hz and secondary 9.89 Hz (damped); the thesis's
    # "11.2 Hz" is the undamped secondary natural frequency 11.14 Hz
    assert np.allclose(plain_car.transmissibility.resonances_hz((0.05, 100)), [1.2025, 9.8875], rtol=1e-3)
    undamped = SourceIsolatorReceiver(load_netlist(MODEL), ISOLATOR, omit="inerter,damper")
    assert np.allclose(np.abs(undamped.transmissibility.poles_hz())[::2], [1.2382, 11.1352], rtol=1e-4)


def test_figure_6_11_harvested_power(car, plain_car):
    f = np.geomspace(0.05, 100, 20001)

    def peaks(sir):
        p = sir.harvested_power(f)
        i = np.nonzero((p[1:-1] > p[:-2]) & (p[1:-1] > p[2:]))[0] + 1
        return f[i], p[i]
    (fi, pi), (f0, p0) = peaks(car), peaks(plain_car)
    assert np.allclose(fi, [0.752, 4.544], rtol=2e-3) and np.allclose(f0, [1.316, 10.557], rtol=2e-3)
    # the inerter lowers both resonances, attenuates the primary peak, raises the secondary
    assert fi[0] < f0[0] and pi[0] < p0[0]
    assert fi[1] < f0[1] and pi[1] > p0[1]


def slope(resp_or_fn, f1=100.0, f2=1000.0):
    g = resp_or_fn if callable(resp_or_fn) else resp_or_fn.evaluate
    return math.log(abs(np.asarray(g(f2))[()]) / abs(np.asarray(g(f1))[()])) / math.log(f2 / f1)


def test_asymptotic_claims(car, plain_car):
    """Section 6.2.2/6.2.3 claims against the model.

    - |V_r/V_o| falls as w^-2 with the inerter: holds.
    - without it as w^-4: holds only for an undamped isolator; with Table 6-1's damper the
      damper force c V_us reaches the body and the model falls as w^-3 (thesis claim fails).
    - harvested power falls as w^-6 with the inerter, w^-4 without: fails; the damped model
      falls as w^-4 with and without the inerter (with it, Y_I, Y_S and Y_R all go as 1/w, so
      the relative velocity keeps the w^-2 of T).
    """
    assert abs(slope(car.transmissibility) + 2) < 0.01
    assert abs(slope(plain_car.transmissibility) + 3) < 0.01
    undamped = SourceIsolatorReceiver(load_netlist(MODEL), ISOLATOR, omit="inerter,damper")
    assert abs(slope(undamped.transmissibility) + 4) < 0.01
    assert abs(slope(car.harvested_power) + 4) < 0.01
    assert abs(slope(plain_car.harvested_power) + 4) < 0.02


# ---------------------------------------------------------------------------------------------
# verdict, split errors, CLI
# ---------------------------------------------------------------------------------------------

def test_verdict_thresholds():
    assert list(verdict([100, 10, 9.99, 1, 0.1001, 0.1, 0.01])) == \
        [VELOCITY, VELOCITY, MIXED, MIXED, MIXED, FORCE, FORCE]


SUBCIRCUIT_CAR = """
regshock: 1
name: car-with-isolator-macro
parameters: {m_s: 240, m_us: 36, k_t: 160000}
subcircuits:
  strut:
    ports: [top, bottom]
    parameters: {k: 16000, c: 980, b: 500}
    elements:
      - {name: spring, type: spring, nodes: [bottom, top], k: k}
      - {name: damper, type: damper, nodes: [bottom, top], c: c}
      - {name: inerter, type: inerter, nodes: [bottom, top], b: b}
elements:
  - {name: road, type: velocity_source, nodes: [r, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: tyre, type: spring, nodes: [r, wheel], k: k_t}
  - {name: wheel_mass, type: mass, nodes: [wheel], m: m_us}
  - {name: strut, type: strut, nodes: [body, wheel]}
  - {name: body_mass, type: mass, nodes: [body], m: m_s}
"""


def test_split_by_macro_name(car):
    sir = SourceIsolatorReceiver(loads_netlist(SUBCIRCUIT_CAR), "strut")
    assert (sir.source_node, sir.receiver_node) == ("wheel", "body")
    assert sir.harvesters == ["strut.damper"]
    assert rel_err(sir.transmissibility.evaluate(F), car.transmissibility.evaluate(F)) < 1e-12


def test_split_errors():
    nl = load_netlist(MODEL)
    with pytest.raises(AnalysisError, match="no element or macro named 'shock'"):
        SourceIsolatorReceiver(nl, "shock")
    with pytest.raises(AnalysisError, match="meet the rest of the network at two nodes"):
        SourceIsolatorReceiver(nl, "damper,inerter,suspension,sprung")
    with pytest.raises(AnalysisError, match="harvester 'inerter' must be a damper"):
        SourceIsolatorReceiver(nl, ISOLATOR, harvester="inerter")
    bypass = loads_netlist(yaml.safe_dump({"regshock": 1, "elements": [
        {"name": "v", "type": "velocity_source", "nodes": ["r", "ground"],
         "waveform": {"shape": "sine", "amplitude": 1, "frequency": 1}},
        {"name": "kt", "type": "spring", "nodes": ["r", "u"], "k": 1e5},
        {"name": "mu", "type": "mass", "nodes": ["u"], "m": 30},
        {"name": "iso", "type": "damper", "nodes": ["u", "s"], "c": 900},
        {"name": "skip", "type": "spring", "nodes": ["r", "s"], "k": 10},
        {"name": "ms", "type": "mass", "nodes": ["s"], "m": 200}]}))
    with pytest.raises(AnalysisError, match="joined other than through it"):
        SourceIsolatorReceiver(bypass, "iso", nodes="u,s")


def test_cli_sir(tmp_path):
    parser = argparse.ArgumentParser(prog="regshock")
    add_frequency_commands(parser.add_subparsers(dest="command", required=True))
    png = tmp_path / "sir.png"
    args = parser.parse_args(["sir", MODEL, "--isolator", ISOLATOR, "--at", "0.7,10", "--json", "--plot", str(png)])
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert args.func(args) == 0
    js = json.loads(buf.getvalue())
    assert js["Y_I"] == "s/(b*s**2 + c*s + k_s)"
    assert [r["source"] for r in js["rows"]] == [VELOCITY, FORCE]
    ref = closed_forms([0.7, 10.0])
    assert np.allclose([r["|V_r/V_o|"] for r in js["rows"]], np.abs(ref["tr"]), rtol=1e-10)
    assert np.allclose([r["P_e [W]"] for r in js["rows"]], ref["P"], rtol=1e-10)
    assert png.stat().st_size > 1000
