"""The ideal two-ports of components/transducers.py: each declares its terminals [a1, b1, a2,
b2] and domains, its ratio parameter with its unit, and stamps two law-less port branches
joined by one Coupling whose ratio n gives u2 = n u1, f1 = -n f2 (a lead screw 2 pi / l)."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.components.transducers import DcMachine, Gear, LeadScrew, LinearMachine, TwoPort
from regshock_net.core.elements import ELECTRICAL, REGISTRY, ROTATIONAL, TRANSLATIONAL, Coupling

T, R, E = TRANSLATIONAL, ROTATIONAL, ELECTRICAL
CASES = [  # class, type, domains of port 1 and port 2, parameter, unit, check
    (LeadScrew, "lead_screw", (T, R), "l", "m", "positive"),
    (Gear, "gear", (R, R), "r", "1", "nonzero"),
    (DcMachine, "dc_machine", (R, E), "k", "V*s/rad", "nonzero"),
    (LinearMachine, "linear_machine", (T, E), "k", "V*s/m", "nonzero"),
]


@pytest.mark.parametrize("cls,type_name,ports,param,unit,check", CASES, ids=[c[1] for c in CASES])
def test_two_port_declarations_and_stamp(cls, type_name, ports, param, unit, check):
    assert issubclass(cls, TwoPort) and REGISTRY[type_name] is cls
    assert cls.terminals == ("a1", "b1", "a2", "b2")
    assert cls.domains == (ports[0], ports[0], ports[1], ports[1])
    assert [(p.name, p.unit, p.check) for p in cls.params] == [(param, unit, check)]
    el = cls("t", ["p", "ground", "q", "ground"], **{param: 3})
    (p1, p2), (coupling,) = el.branches()
    assert [(b.name, b.a, b.b, b.kind) for b in (p1, p2)] == [("t.port1", "p", "ground", None),
                                                              ("t.port2", "q", "ground", None)]
    assert isinstance(coupling, Coupling) and (coupling.port1, coupling.port2) == ("t.port1", "t.port2")
    n = 2 * sp.pi / el.symbol("l") if cls is LeadScrew else el.symbol(param)
    assert sp.simplify(coupling.ratio - n) == 0 and coupling.ratio == el.ratio()


def test_a_gear_ratio_may_be_negative_but_not_zero():
    assert Gear("g", ["a", "ground", "b", "ground"], r=-1).values["r"] == -1
    with pytest.raises(rn.ParameterError, match="nonzero"):
        Gear.params[0].validate(0.0, "g")
