"""Self-checks of the independent reference solver against hand-derived closed forms."""
import math

import numpy as np
import pytest
from hypothesis import given, settings

from reference.phasor import frequencies, phasors, steady_state, steady_state_powers
from reference.random_networks import linear_netlists


def sine(amplitude, frequency, phase=0.0, shape="sine"):
    return {"shape": shape, "amplitude": amplitude, "frequency": frequency, "phase": phase}


def el(name, typ, nodes, **kw):
    return {"name": name, "type": typ, "nodes": nodes, **kw}


def test_a_force_source_into_damper_parallel_inerter():
    F0, f, c, b = 3.0, 1.3, 2.5, 0.7
    w = 2 * math.pi * f
    net = {"elements": [el("src", "force_source", ["x", "ground"], waveform=sine(F0, f, 0.4)),
                        el("d", "damper", ["x", "ground"], c=c),
                        el("i", "inerter", ["x", "ground"], b=b)]}
    p = steady_state_powers(net)
    expected = F0**2 * c / (2 * (c**2 + (b * w) ** 2))
    assert p["d"] == pytest.approx(expected, rel=1e-12)
    assert p["i"] == pytest.approx(0.0, abs=1e-12)
    assert p["src"] == pytest.approx(-expected, rel=1e-12)
    # the source's own flow a -> b is -s: F0 sin(wt + 0.4) -> -(-j F0 e^{0.4j})
    _, e = phasors(net, w)
    assert e["src"]["flow"] == pytest.approx(1j * F0 * np.exp(0.4j))
    assert e["d"]["flow"] + e["i"]["flow"] + e["src"]["flow"] == pytest.approx(0, abs=1e-12)
    # inerter to ground is a mass
    net2 = {"elements": net["elements"][:2] + [el("m", "mass", ["x"], m=b)]}
    assert steady_state_powers(net2)["d"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("shape", ["sine", "cosine"])
def test_b_velocity_source_across_damper(shape):
    V, f, c = 0.8, 2.0, 4.0
    net = {"elements": [el("v", "velocity_source", ["a", "b"], waveform=sine(V, f, 1.1, shape)),
                        el("d", "damper", ["a", "b"], c=c),
                        el("g", "damper", ["b", "ground"], c=1e6)]}
    p = steady_state_powers(net)
    assert p["d"] == pytest.approx(c * V**2 / 2, rel=1e-12)
    assert p["v"] == pytest.approx(-c * V**2 / 2, rel=1e-12)
    # displacement X sin -> velocity X w cos; electrical analogue
    X = 0.01
    w = 2 * math.pi * f
    net = {"elements": [el("x", "displacement_source", ["a", "ground"], waveform=sine(X, f)),
                        el("d", "damper", ["a", "ground"], c=c)]}
    _, e = phasors(net, w)
    assert e["x"]["across"] == pytest.approx(X * w)  # X w cos(wt) -> phasor X w
    assert steady_state_powers(net)["d"] == pytest.approx(c * (X * w) ** 2 / 2, rel=1e-12)
    net = {"elements": [el("u", "voltage_source", ["p", "ground"], waveform=sine(V, f)),
                        el("r", "resistor", ["p", "ground"], R=1 / c)]}
    assert steady_state_powers(net)["u"] == pytest.approx(-c * V**2 / 2, rel=1e-12)


@pytest.mark.parametrize("lead", [0.005, 0.025, 0.2])
def test_c_lead_screw_reflects_inertance(lead):
    F0, f, m, c, J, cr = 50.0, 0.9, 3.0, 20.0, 0.02, 0.05
    w = 2 * math.pi * f
    n = 2 * math.pi / lead
    src = el("F", "force_source", ["x", "ground"], waveform=sine(F0, f))
    net = {"elements": [src, el("m", "mass", ["x"], m=m), el("d", "damper", ["x", "ground"], c=c),
                        el("s", "lead_screw", ["x", "ground", "w", "ground"], l=lead),
                        el("J", "inertia", ["w"], J=J),
                        el("dr", "rotational_damper", ["w", "ground"], c=cr)]}
    eq = {"elements": [src, el("m", "mass", ["x"], m=m + n**2 * J),
                       el("d", "damper", ["x", "ground"], c=c + n**2 * cr)]}
    x, e = phasors(net, w)
    xe, ee = phasors(eq, w)
    V = -1j * F0 / (c + n**2 * cr + 1j * w * (m + n**2 * J))  # hand closed form
    assert x["x"] == pytest.approx(V, rel=1e-10)
    assert xe["x"] == pytest.approx(V, rel=1e-10)
    assert x["w"] == pytest.approx(n * V, rel=1e-10)
    f1, f2 = e["s"]["flow"]
    assert f1 == pytest.approx(-n * f2, rel=1e-10)
    assert f1 == pytest.approx(n**2 * (cr + 1j * w * J) * V, rel=1e-10)
    p, pe = steady_state_powers(net), steady_state_powers(eq)
    assert p["s"] == pytest.approx(0.0, abs=1e-9 * abs(p["F"]))
    assert p["F"] == pytest.approx(pe["F"], rel=1e-10)
    assert p["d"] + p["dr"] == pytest.approx(pe["d"], rel=1e-10)
    assert p["dr"] == pytest.approx(0.5 * cr * abs(n * V) ** 2, rel=1e-10)


@pytest.mark.parametrize("r", [3.0, -0.4, -1.0])
def test_e_gear_reflects_inertia_and_damping(r):
    T0, f, J1, J2, c = 2.0, 1.7, 0.3, 0.8, 1.5
    w = 2 * math.pi * f
    src = el("T", "torque_source", ["w1", "ground"], waveform=sine(T0, f, -0.3, "cosine"))
    net = {"elements": [src, el("J1", "inertia", ["w1"], J=J1),
                        el("g", "gear", ["w1", "ground", "w2", "ground"], r=r),
                        el("J2", "inertia", ["w2"], J=J2),
                        el("c", "rotational_damper", ["w2", "ground"], c=c)]}
    eq = {"elements": [src, el("J", "rotational_inerter", ["w1", "ground"], b=J1 + r**2 * J2),
                       el("c", "rotational_damper", ["w1", "ground"], c=r**2 * c)]}
    x, _ = phasors(net, w)
    xe, _ = phasors(eq, w)
    W = T0 * np.exp(-0.3j) / (r**2 * c + 1j * w * (J1 + r**2 * J2))
    assert x["w1"] == pytest.approx(W, rel=1e-10)
    assert xe["w1"] == pytest.approx(W, rel=1e-10)
    assert x["w2"] == pytest.approx(r * W, rel=1e-10)
    p, pe = steady_state_powers(net), steady_state_powers(eq)
    assert p["c"] == pytest.approx(pe["c"], rel=1e-10)
    assert p["T"] == pytest.approx(-p["c"], rel=1e-10)
    assert abs(p["g"]) < 1e-10 * p["c"]


def test_dc_machine_and_linear_machine_transform():
    # torque source -> dc machine -> resistor: reflected damping k^2 / R
    k, R, T0, f = 0.6, 2.0, 1.0, 1.0
    net = {"elements": [el("T", "torque_source", ["w", "ground"], waveform=sine(T0, f)),
                        el("m", "dc_machine", ["w", "ground", "e", "ground"], k=k),
                        el("R", "resistor", ["e", "ground"], R=R)]}
    p = steady_state_powers(net)
    assert p["R"] == pytest.approx(T0**2 / (2 * k**2 / R), rel=1e-12)
    assert p["m"] == pytest.approx(0.0, abs=1e-12)
    net["elements"][1] = el("m", "linear_machine", ["w", "ground", "e", "ground"], k=k)
    net["elements"][0] = el("T", "force_source", ["w", "ground"], waveform=sine(T0, f))
    assert steady_state_powers(net)["R"] == pytest.approx(T0**2 * R / (2 * k**2), rel=1e-12)


def test_superposition_and_same_frequency_interference():
    c, f = 2.0, 1.0
    comps = [{"amplitude": 1.0, "frequency": f, "phase": 0.2},
             {"amplitude": 2.0, "frequency": 2.5 * f, "phase": -1.0}]
    ms = {"elements": [el("F", "force_source", ["x", "ground"],
                          waveform={"shape": "multisine", "components": comps}),
                       el("d", "damper", ["x", "ground"], c=c), el("k", "spring", ["x", "ground"], k=9.0)]}
    assert len(frequencies(ms)) == 2 and len(steady_state(ms)) == 2
    singles = [steady_state_powers({"elements": [
        el("F", "force_source", ["x", "ground"], waveform=dict(shape="sine", **comp)),
        *ms["elements"][1:]]})["d"] for comp in comps]
    assert steady_state_powers(ms)["d"] == pytest.approx(sum(singles), rel=1e-12)
    # two equal sines in antiphase at the same frequency cancel (not orthogonal)
    anti = {"elements": [el("F1", "force_source", ["x", "ground"], waveform=sine(1.0, f)),
                         el("F2", "force_source", ["x", "ground"], waveform=sine(1.0, f, math.pi)),
                         el("d", "damper", ["x", "ground"], c=c)]}
    assert steady_state_powers(anti)["d"] == pytest.approx(0.0, abs=1e-20)


def test_errors():
    with pytest.raises(ValueError):
        steady_state_powers({"elements": [el("q", "coulomb_friction", ["x", "ground"], f_c=1.0)]})
    with pytest.raises(ValueError):  # node driven only by a force source: singular
        steady_state_powers({"elements": [
            el("F", "force_source", ["x", "ground"], waveform=sine(1.0, 1.0)),
            el("d", "damper", ["y", "ground"], c=1.0)]})
    with pytest.raises(ValueError):  # two velocity sources in parallel: singular
        steady_state_powers({"elements": [
            el("v1", "velocity_source", ["x", "ground"], waveform=sine(1.0, 1.0)),
            el("v2", "velocity_source", ["x", "ground"], waveform=sine(2.0, 1.0)),
            el("d", "damper", ["x", "ground"], c=1.0)]})


@settings(max_examples=30, deadline=None)
@given(linear_netlists())
def test_d_energy_conservation_random(net):
    p = steady_state_powers(net)
    scale = sum(abs(v) for v in p.values()) + 1e-300  # 0 if sources cancel exactly
    assert abs(sum(p.values())) <= 1e-8 * scale
    for e in net["elements"]:
        v = p[e["name"]]
        if e["type"] in ("damper", "resistor", "rotational_damper"):
            assert v >= -1e-12 * scale
        elif e["type"] in ("spring", "inerter", "mass", "capacitor", "inductor", "inertia",
                           "lead_screw"):
            assert abs(v) <= 1e-8 * scale
    # KCL holds at every node for every frequency
    for w, (x, elems) in steady_state(net).items():
        leaving = {n: 0j for n in x}
        for e in net["elements"]:
            d = elems[e["name"]]
            if e["type"] == "lead_screw":
                for (a, b), fl in zip((e["nodes"][:2], e["nodes"][2:]), d["flow"]):
                    leaving[a] += fl
                    leaving[b] -= fl
            else:
                a, b = (e["nodes"] + ["ground"])[:2]
                leaving[a] += d["flow"]
                leaving[b] -= d["flow"]
        big = max(abs(d["flow"]) if not isinstance(d["flow"], tuple) else max(map(abs, d["flow"]))
                  for d in elems.values())
        for n, s in leaving.items():
            if n != "ground":
                assert abs(s) <= 1e-9 * (big + 1e-30)
