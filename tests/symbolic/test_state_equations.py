"""symbolic/state_equations.py: the state equations of one reduced mode in the user's
parameters, dx/dt = A x + B u. A torque T on an inertia J geared (ratio r) to a damper c:
J dw/dt = T - r^2 c w, so A = -r^2 c / J and B = 1 / J."""
from __future__ import annotations

import sympy as sp

import regshock_net as rn
from regshock_net.sim.model import Model
from regshock_net.symbolic.state_equations import StateEquations, mode_state_equations

NETLIST = """regshock: 1
name: geared
parameters: {J: 0.5 kg*m^2, r: 3, c: 2 N*m*s/rad}
elements:
  - {name: T, type: torque_source, nodes: [w, ground], waveform: {shape: sine, amplitude: 1 N*m, frequency: 1 Hz}}
  - {name: flywheel, type: inertia, nodes: [w], J: J}
  - {name: g, type: gear, nodes: [w, ground, o, ground], r: r}
  - {name: c, type: rotational_damper, nodes: [o, ground], c: c}
"""


def test_a_geared_damper_in_the_users_parameters():
    net = rn.loads_netlist(NETLIST).network
    model = Model(net)
    sysm = model.system(model.mode_key(None))
    eqs = mode_state_equations(sysm, net.symbolic_values(model.env), {e.name: e.domains[0] for e in model.elements})
    assert isinstance(eqs, StateEquations) and eqs.mode == {}
    assert eqs.state_names == ["flywheel.across"] and [str(x) for x in eqs.states] == [r"\omega_{flywheel}"]
    assert [str(u) for u in eqs.inputs] == ["u_{T}(t)"]
    syms = {str(x): x for x in eqs.A.free_symbols | eqs.B.free_symbols}
    J, r, c = syms["J"], syms["r"], syms["c"]
    assert sp.simplify(eqs.A[0, 0] + r**2 * c / J) == 0 and sp.simplify(eqs.B[0, 0] - 1 / J) == 0
    (eq,) = eqs.equations()
    assert sp.simplify(eq.rhs - (-r**2 * c / J * eqs.states[0] + eqs.inputs[0] / J)) == 0


def test_rhs_text_and_latex():
    x1, x2 = sp.symbols("v_{m} F_{k}")
    u = sp.Function("u_{f}")(sp.Symbol("t"))
    k, m = sp.symbols("k m", positive=True)
    eqs = StateEquations({"d": "on"}, [x1, x2], ["m.across", "k.flow"], [u], sp.Matrix([[0, -1 / m], [k, 0]]),
                         sp.Matrix([[1 / m], [0]]))
    assert list(eqs.rhs()) == [-x2 / m + u / m, k * x1]
    assert str(eqs) == ("mode: d=on; 2 state(s): m.across, k.flow\n"
                        "d/dt v_{m} = -F_{k}/m + u_{f}(t)/m\nd/dt F_{k} = k*v_{m}")
    latex = eqs.latex()
    assert latex.startswith("\\begin{aligned}\n\\dot{v_{m}} &= ") and latex.count("\\\\\n") == 1
    assert StateEquations({}, [], [], [], sp.zeros(0, 0), sp.zeros(0, 0)).latex() == \
        r"\text{no states (the network is algebraic in this mode)}"
