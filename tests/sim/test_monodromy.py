"""The exact monodromy of a switched period (sim/monodromy.py) against differences of the
period map, and the shooting that uses it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import shooting
from regshock_net.sim.model import Model
from regshock_net.sim.monodromy import monodromy
from regshock_net.sim.trajectory import run

from helpers import ROOT


def _on_orbit(model: Model):
    T = model.exo.period()
    names = list(model.store_names)
    traj, _ = shooting.periodic_orbit(model, T)
    s = shooting._store_vector(model, traj, 0.0, names)
    return T, names, s, run(model, T, stores=dict(zip(names, s)))


def _differences(model, T, names, s, sides, step=1e-5):
    """d s(T)/d s by differences of the period map: central (sides = 0) or one-sided, with
    steps of `step` times the stores (central: truncation ~step^2, rounding ~1e-16 / step)."""
    scale = max(np.linalg.norm(s), 1e-12)
    J = np.empty((len(s), len(s)))
    for j in range(len(s)):
        h = step * max(abs(s[j]), scale * 1e-3)
        up, down = s.copy(), s.copy()
        up[j] += h if sides >= 0 else 0.0
        down[j] -= h if sides <= 0 else 0.0
        J[:, j] = (shooting._period_map(model, T, names, up)[0] -
                   shooting._period_map(model, T, names, down)[0]) / (up[j] - down[j])
    return J


@pytest.mark.parametrize("model, values", [("mmr_rig_torque.yaml", {}), ("mmr_rig_torque.yaml", {"c_e": 10.0}),
                                           ("mmr_rig_torque.yaml", {"J_g": 0.02, "c_m": 2.0})])
def test_monodromy_of_the_torque_rig_equals_central_differences(model, values):
    m = Model(rn.load_netlist(ROOT / "models" / model, values).network)
    T, names, s, traj = _on_orbit(m)
    assert len(traj.events) >= 2
    mono = monodromy(m, traj, names)
    J = _differences(m, T, names, s, 0)
    assert np.abs(mono - J).max() <= 1e-6 * np.abs(J).max()


def test_monodromy_of_the_quarter_car_is_the_locked_side_derivative():
    """The orbit starts engaged, so the generator's store is dependent at t = 0 and the
    period map has a kink there (raised, it overruns; lowered, the clutch takes an impulse):
    the monodromy is the derivative on the locked side, the backward difference."""
    m = Model(rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml").network)
    T, names, s, traj = _on_orbit(m)
    mono = monodromy(m, traj, names)
    J = _differences(m, T, names, s, -1, step=1e-7)
    assert np.abs(mono - J).max() <= 1e-5 * np.abs(J).max()


def test_only_a_single_transversal_crossing_has_a_saltation_matrix():
    """The event's guard: the one row at zero going down; two rows at zero at once (clutches
    switching together) or a grazing touch leave the monodromy undefined (None: the shooting
    then differentiates numerically)."""
    from regshock_net.sim.monodromy import _fired
    G = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, -1.0]])
    z = np.array([0.0, 2.0, 1.0])
    assert _fired(G, z, np.array([-1.0, 0.0, 0.0]), 0.1) == 0
    assert _fired(G, np.array([0.0, 1.0, 1.0]), np.array([-1.0, -1.0, 0.0]), 0.1) is None     # both at zero
    assert _fired(G, z, np.array([1e-13, 0.0, 0.0]), 0.1) is None                             # not going down
    z = np.array([1.0, 0.0, 0.0])
    assert _fired(G, z, np.array([0.0, 1.0, 1.0 + 1e-15]), 0.1) is None                       # grazing
    assert _fired(G, z, np.array([0.0, 1.0, 1.5]), 0.1) == 1


BRIDGE_WITH_COIL = """
regshock: 1
name: generator-coil-bridge
parameters: {W: 100 rad/s, f: 50 Hz, k: 0.05 V*s/rad, L: 1 mH, R: 1 ohm, C: 1 uF}
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w, ground], waveform: {shape: sine, amplitude: W, frequency: f}}
  - {name: generator, type: dc_generator, nodes: [w, ground, p, n], k: k, l_i: L, r_i: 0.5}
  - {name: bridge, type: bridge_rectifier, nodes: [p, n, dc, ground], v_f: 0.3}
  - {name: cap, type: capacitor, nodes: [dc, ground], C: C}
  - {name: load, type: resistor, nodes: [dc, ground], R: R}
"""


def test_a_coil_conducting_through_the_bridge_at_the_period_boundary_is_not_cut():
    """The orbit's state at T- has the coil's current flowing through two diodes; a period
    started afresh from it chose the rest state of the bridge at the impulse level and cut
    that current to zero, so s(T) = s held but s(0+) did not: 'no periodic orbit'. Each
    period now goes on in the mode the last one ended in. Against a 1 s transient (50
    periods; the slowest time constant is 0.7 ms)."""
    net = rn.loads_netlist(BRIDGE_WITH_COIL).network
    st = rn.steady_state(net)
    tr = rn.simulate(net, 1.0, average_from=0.98)
    assert st.mean_power("load") == pytest.approx(tr.mean_power("load"), rel=1e-10)
    assert st.steady_state_residual < 1e-12


@pytest.mark.parametrize("current, pair", [(0.5, ("d1", "d4")), (-0.5, ("d2", "d3"))])
def test_an_initial_coil_current_flows_on_through_the_bridge(current, pair):
    """A coil's current cannot be cut without an infinite voltage, which forward-biases the
    diodes that carry it: the start closes that pair instead of cutting the current (which
    reported L i^2 / 2 = 1.25e-4 J as a start-up jump). Right after t = 0 the coil sees its
    resistance, two diode drops and the uncharged capacitor at zero EMF:
    L di/dt = -(r_i |i| + 2 v_f) sign(i)."""
    net = rn.loads_netlist(BRIDGE_WITH_COIL + f"initial: {{generator.coil: {current}}}\n").network
    r = rn.simulate(net, 1e-3)
    assert abs(r.initial_jump_energy) < 1e-15
    on = sorted(k.split(".")[1] for k, v in r.trajectory.initial_modes.items() if v == "on")
    assert tuple(on) == pair
    t = np.array([0.0, 1e-10])
    i = r.series(["generator.coil.flow"], t)["generator.coil.flow"]
    assert i[0] == pytest.approx(current, rel=1e-12)
    slope = (i[1] - i[0]) / t[1]
    assert slope == pytest.approx(-np.sign(current) * (0.5 * abs(current) + 0.6) / 1e-3, rel=1e-4)
    assert r.energy_balance_residual < 1e-12


TWO_COILS = """
regshock: 1
name: two-coils
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 1, frequency: 50}}
  - {name: L1, type: inductor, nodes: [a, b], L: 1 mH}
  - {name: R1, type: resistor, nodes: [b, ground], R: 1 ohm}
  - {name: L2, type: inductor, nodes: [a, c], L: 1 mH}
  - {name: d, type: diode, nodes: [c, ground]}
"""


def test_rounding_in_a_flow_store_is_not_a_jump():
    """The start's flux check acts on flow stores that jump. Rounding left in a coil that an
    open diode fixes at zero (1e-17 A), beside a coil carrying 0.5 A, must not count: its flux
    impulse's sign would be noise. A coil that is cut does count."""
    from regshock_net.sim.flux_impulse import flow_store_jumps
    m = Model(rn.loads_netlist(TWO_COILS).network)
    key = m.mode_key({"d": "off"})
    assert flow_store_jumps(m, key, {"L1": 0.5, "L2": 0.0}, {"L1": 0.5, "L2": 1e-17}, 1e-9) == {}
    cut = flow_store_jumps(m, key, {"L1": 0.5, "L2": 0.2}, {"L1": 0.5, "L2": 0.0}, 1e-9)
    assert cut == {"L2": pytest.approx(-0.2e-3)}
