"""analyses/static_load.py and `gravity:`: the static equilibrium under the weights gives each
tyre_contact its static load. Checked against statics written by hand: the quarter car carries
(m_s + m_u) g, a half car splits its body's weight by the lever arms, and a full car with
unequal corner stiffnesses (statically indeterminate) against its own 3x3 rigid-body equilibrium
with each corner's suspension and tyre springs in series."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from helpers import MODELS
from regshock_net.analyses.static_load import preload_symbol, static_equilibrium, static_loads, use_gravity
from regshock_net.core.errors import AnalysisError, NetlistError, ParameterError
from regshock_net.io.netlist import load_netlist, loads_netlist

G = 9.81
QUARTER = """
regshock: 1
name: qc
gravity: 9.81 m/s^2
parameters: {m_s: 240 kg, m_us: 36 kg, lead: 6.283185307179586 m}
elements:
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: sine, amplitude: 0.01, frequency: 1}}
  - {name: tyre, type: tyre_contact, nodes: [r, wheel], k: 160 kN/m%s}
  - {name: unsprung, type: mass, nodes: [wheel], m: m_us}
  - {name: suspension, type: spring, nodes: [body, wheel], k: 16 kN/m}
  - {name: mechanical, type: damper, nodes: [body, wheel], c: 750}
  - {name: primary, type: inerter, nodes: [body, wheel], b: 60}
  - {name: screw, type: lead_screw, nodes: [body, wheel, w, ground], l: lead}
  - {name: rectifier, type: mmr, nodes: [w, ground, w_g, ground]}
  - {name: generator, type: rotational_inerter, nodes: [w_g, ground], b: 70}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: 400}
  - {name: sprung, type: mass, nodes: [body], m: m_s}
"""


def _preloads(net, overrides=None):
    env = net.environment(overrides)
    return {str(k).split(".")[0]: v for k, v in env.items() if str(k).endswith(".static_load")}


def test_quarter_car_preload_is_the_weight_of_both_masses():
    net = loads_netlist(QUARTER % "").network
    assert _preloads(net)["tyre"] == pytest.approx((240 + 36) * G, rel=1e-13)
    # a new parameter value moves it (a sweep or a fit binds values without reloading)
    assert _preloads(net, {"m_s": 300.0})["tyre"] == pytest.approx((300 + 36) * G, rel=1e-13)
    model = rn.Model(net, {"m_us": 40.0})
    assert model.env[preload_symbol("tyre")] == pytest.approx((240 + 40) * G, rel=1e-13)


def test_an_explicit_preload_is_kept():
    net = loads_netlist(QUARTER % ", preload: 1234 N").network
    assert not _preloads(net)
    assert float(net.elements["tyre"].values["preload"]) == 1234.0


def test_half_car_front_and_rear_loads_follow_the_lever_arms():
    nl = load_netlist(MODELS / "half_car_mmr.yaml")
    p = nl.parameters
    m_b, a, b, m_us = p["m_b"], p["a"], p["b"], p["m_us"]
    loads = _preloads(nl.network)
    assert loads["tyre_f"] == pytest.approx(m_b * G * b / (a + b) + m_us * G, rel=1e-12)
    assert loads["tyre_r"] == pytest.approx(m_b * G * a / (a + b) + m_us * G, rel=1e-12)
    moved = _preloads(nl.network, {"a": 1.0, "b": 1.7, "m_b": 500.0})
    assert moved["tyre_f"] == pytest.approx(500 * G * 1.7 / 2.7 + m_us * G, rel=1e-12)
    assert moved["tyre_r"] == pytest.approx(500 * G * 1.0 / 2.7 + m_us * G, rel=1e-12)


def _full_car_by_hand(k_s: dict, k_t: float, m_b: float, m_us: float, a: float, b: float, w_t: float) -> dict:
    """Rigid body (heave z, pitch th, roll ph) on four corners, each a suspension spring and a
    tyre in series under the wheel's weight: F_i = -(z_i + m_us g / k_t) k_i with
    1/k_i = 1/k_s,i + 1/k_t and z_i = z + x_i th + y_i ph; sum F = m_b g, sum x F = sum y F = 0."""
    pos = {"fl": (a, w_t / 2), "fr": (a, -w_t / 2), "rl": (-b, w_t / 2), "rr": (-b, -w_t / 2)}
    K = np.zeros((3, 3))
    r = np.zeros(3)
    for c, (x, y) in pos.items():
        k = 1 / (1 / k_s[c] + 1 / k_t)
        arm = np.array([1.0, x, y])
        K -= k * np.outer(arm, arm)            # F_i = -k (arm . q) - k m_us g / k_t
        r += arm * k * m_us * G / k_t
    r += np.array([m_b * G, 0, 0])
    q = np.linalg.solve(K, r)
    out = {}
    for c, (x, y) in pos.items():
        k = 1 / (1 / k_s[c] + 1 / k_t)
        out[f"tyre_{c}"] = -k * (np.array([1.0, x, y]) @ q + m_us * G / k_t) + m_us * G
    return out


def test_full_car_statically_indeterminate_loads_come_from_the_stiffnesses():
    text = (MODELS / "full_car_mmr.yaml").read_text()
    stiff = {"fl": 2.0, "fr": 1.0, "rl": 1.0, "rr": 1.5}
    for c, f in stiff.items():
        text = text.replace(f"nodes: [body_{c}, wheel_{c}], k: k_s}}", f"nodes: [body_{c}, wheel_{c}], k: {f}*k_s}}")
    nl = loads_netlist(text, path=str(MODELS / "full_car_mmr.yaml"))
    p = nl.parameters
    got = _preloads(nl.network)
    want = _full_car_by_hand({c: f * p["k_s"] for c, f in stiff.items()}, p["k_t"], p["m_b"], p["m_us"], p["a"],
                             p["b"], p["w_t"])
    for name in want:
        assert got[name] == pytest.approx(want[name], rel=1e-11), name
    assert sum(got.values()) == pytest.approx((p["m_b"] + 4 * p["m_us"]) * G, rel=1e-12)
    assert got["tyre_fl"] > got["tyre_fr"]          # the stiffer corner carries more (a diagonal)
    # the shipped symmetric car: equal loads across each axle, split by the lever arms
    sym = _preloads(load_netlist(MODELS / "full_car_mmr.yaml").network)
    assert sym["tyre_fl"] == pytest.approx(p["m_b"] * G * p["b"] / (p["a"] + p["b"]) / 2 + p["m_us"] * G, rel=1e-12)
    assert sym["tyre_rr"] == pytest.approx(p["m_b"] * G * p["a"] / (p["a"] + p["b"]) / 2 + p["m_us"] * G, rel=1e-12)


def _lever_body(arm_2: float) -> rn.Network:
    """A weightless-lever body of 100 kg on two tyres at 1 m and at arm_2 from its centre."""
    net = rn.Network("levers")
    net.add(rn.components.Mass("body_mass", ["body"], m=100.0),
            rn.components.Inertia("pitch_inertia", ["pitch"], J=10.0),
            rn.components.LeadScrew("arm_1", ["p1", "body", "pitch", "ground"], l=2 * np.pi * 1.0),
            rn.components.LeadScrew("arm_2", ["p2", "body", "pitch", "ground"], l=2 * np.pi * arm_2),
            rn.components.DisplacementSource("road", ["r", "ground"], waveform=rn.Constant(0.0)),
            rn.components.TyreContact("tyre_1", ["r", "p1"], k=1e5, preload=1.0),
            rn.components.TyreContact("tyre_2", ["r", "p2"], k=1e5, preload=1.0))
    return net


def test_static_loads_and_the_refusal_of_a_pulling_tyre():
    # both contacts ahead of the centre of mass (at 1 m and 3 m): the far one must pull
    loads = static_loads(_lever_body(3.0), G, ["tyre_1", "tyre_2"])
    assert loads["tyre_1"] == pytest.approx(100 * G * 1.5, rel=1e-12)     # moments: F1 + 3 F2 = 0
    assert loads["tyre_2"] == pytest.approx(-100 * G * 0.5, rel=1e-12)
    net = _lever_body(3.0)
    use_gravity(net, G, ["tyre_1", "tyre_2"])
    with pytest.raises(ParameterError, match="not positive") as err:
        net.environment()
    assert err.value.element == "tyre_2"


def test_a_weight_nothing_carries_and_a_bad_gravity_are_refused():
    net = rn.Network("free")
    net.add(rn.components.Mass("floating", ["x"], m=1.0), rn.components.Damper("d", ["x", "ground"], c=1.0))
    with pytest.raises(AnalysisError, match="no static equilibrium"):
        static_equilibrium(net, G)
    with pytest.raises(ParameterError, match="gravity"):
        static_equilibrium(net, -1.0)


def test_equilibrium_displacements_are_those_of_the_springs():
    eq = static_equilibrium(loads_netlist(QUARTER % ", preload: 1 N").network, G, derived={"tyre": ("preload",)})
    assert eq.displacements["wheel"] == pytest.approx(-(276 * G) / 160e3, rel=1e-12)
    assert eq.displacements["body"] - eq.displacements["wheel"] == pytest.approx(-(240 * G) / 16e3, rel=1e-12)
    assert eq.load("suspension") == pytest.approx(-240 * G, rel=1e-12)    # body above wheel: a -> b < 0
    with pytest.raises(AnalysisError, match="no static force"):
        eq.load("mechanical")


@pytest.mark.parametrize("text, match", [
    (QUARTER.replace("gravity: 9.81 m/s^2\n", "") % "", r"tyre_contact has no 'preload'.*gravity"),
    ((QUARTER % "").replace("gravity: 9.81 m/s^2", "gravity: -9.81 m/s^2"), "gravity must be > 0"),
    ((QUARTER % "").replace("gravity: 9.81 m/s^2", "gravity: 9.81 m"), "gravity"),
])
def test_netlist_gravity_errors_name_the_line(text, match):
    with pytest.raises((NetlistError, ParameterError), match=match) as err:
        loads_netlist(text)
    assert err.value.line is not None


def test_a_tyre_without_preload_is_named():
    with pytest.raises(NetlistError) as err:
        loads_netlist(QUARTER.replace("gravity: 9.81 m/s^2\n", "") % "")
    assert err.value.element == "tyre"
    assert sp.Symbol("tyre.static_load") == preload_symbol("tyre")

