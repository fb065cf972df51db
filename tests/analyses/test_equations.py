"""analyses/equations.py: `state_equations` of a network's mode, by default the mode a run starts
in, in the user's parameters: a body m on a damper c over a base velocity u is
dv/dt = -(c/m) v + (c/m) u."""
from __future__ import annotations

import sympy as sp

import regshock_net as rn
from regshock_net.analyses.equations import state_equations
from regshock_net.sim.model import Model

NETLIST = """regshock: 1
name: md
parameters: {m: 2 kg, c: 30 N*s/m}
elements:
  - {name: base, type: velocity_source, nodes: [r, ground], waveform: {shape: sine, amplitude: 0.1, frequency: 2}}
  - {name: s, type: damper, nodes: [r, body], c: c}
  - {name: bm, type: mass, nodes: [body], m: m}
  - {name: src, type: voltage_source, nodes: [p, ground], waveform: {shape: sine, amplitude: 1, frequency: 1, phase: PHASE}}
  - {name: d, type: diode, nodes: [p, q]}
  - {name: load, type: resistor, nodes: [q, ground], R: 1}
"""


def test_state_equations_in_the_users_parameters():
    net = rn.loads_netlist(NETLIST.replace("PHASE", "1.5")).network
    eqs = state_equations(net)
    syms = {str(x): x for x in eqs.A.free_symbols | eqs.B.free_symbols}
    assert set(syms) == {"m", "c"}
    m, c = syms["m"], syms["c"]
    assert eqs.state_names == ["bm.across"]
    (x,) = eqs.states
    (u,) = eqs.inputs
    assert sp.simplify(eqs.A[0, 0] + c / m) == 0 and sp.simplify(eqs.B[0, 0] - c / m) == 0
    assert str(u) == "u_{base}(t)"
    # by default the mode a run starts in: the diode conducts where its source starts positive
    assert eqs.mode == {"d": "on"} and state_equations(Model(net)).mode == {"d": "on"}
    assert state_equations(rn.loads_netlist(NETLIST.replace("PHASE", "-1.5")).network).mode == {"d": "off"}
    assert state_equations(net, {"d": "off"}).mode == {"d": "off"}
    assert str(eqs).splitlines()[0] == "mode: d=on; 1 state(s): bm.across"
