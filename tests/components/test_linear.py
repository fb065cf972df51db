"""The linear one-ports of components/linear.py, as declared: each class's YAML type name,
terminals and domain, parameter with its SI unit, the branch kind it stamps and its
coefficient (force-current analogy, DESIGN section 3), and the sources' waveform units."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.components import linear
from regshock_net.components.linear import DisplacementSource, Mass, Spring
from regshock_net.core.elements import (ELECTRICAL, REGISTRY, ROTATIONAL, TRANSLATIONAL, Kind, Signal)

A, F, G = Kind.ACROSS_STORE, Kind.FLOW_STORE, Kind.CONDUCTANCE
# class: (type, domain, parameter, unit, kind, coef as a function of the parameter's symbol, dissipative)
STORES = {
    "Spring": ("spring", TRANSLATIONAL, "k", "N/m", F, lambda x: 1 / x, False),
    "Damper": ("damper", TRANSLATIONAL, "c", "N*s/m", G, lambda x: x, True),
    "Inerter": ("inerter", TRANSLATIONAL, "b", "kg", A, lambda x: x, False),
    "TorsionalSpring": ("torsional_spring", ROTATIONAL, "k", "N*m/rad", F, lambda x: 1 / x, False),
    "RotationalDamper": ("rotational_damper", ROTATIONAL, "c", "N*m*s/rad", G, lambda x: x, True),
    "RotationalInerter": ("rotational_inerter", ROTATIONAL, "b", "kg*m^2", A, lambda x: x, False),
    "Resistor": ("resistor", ELECTRICAL, "R", "ohm", G, lambda x: 1 / x, True),
    "Capacitor": ("capacitor", ELECTRICAL, "C", "F", A, lambda x: x, False),
    "Inductor": ("inductor", ELECTRICAL, "L", "H", F, lambda x: x, False),
}
# class: (type, domain, kind, waveform unit)
SOURCES = {
    "VelocitySource": ("velocity_source", TRANSLATIONAL, Kind.ACROSS_SOURCE, "m/s"),
    "ForceSource": ("force_source", TRANSLATIONAL, Kind.FLOW_SOURCE, "N"),
    "AngularVelocitySource": ("angular_velocity_source", ROTATIONAL, Kind.ACROSS_SOURCE, "rad/s"),
    "TorqueSource": ("torque_source", ROTATIONAL, Kind.FLOW_SOURCE, "N*m"),
    "VoltageSource": ("voltage_source", ELECTRICAL, Kind.ACROSS_SOURCE, "V"),
    "CurrentSource": ("current_source", ELECTRICAL, Kind.FLOW_SOURCE, "A"),
}


@pytest.mark.parametrize("name", sorted(STORES))
def test_each_store_and_dissipator_stamps_its_kind_and_coefficient(name):
    type_name, domain, param, unit, kind, coef, dissipative = STORES[name]
    cls = getattr(linear, name)
    assert REGISTRY[type_name] is cls and cls.type_name == type_name
    assert cls.terminals == ("a", "b") and cls.domains == (domain, domain)
    assert [(p.name, p.unit, p.check) for p in cls.params] == [(param, unit, "positive")]
    assert not cls.has_waveform and not cls.switching
    el = cls("x1", ["p", "q"], **{param: 7})
    branches, couplings = el.branches()
    assert couplings == [] and len(branches) == 1
    b = branches[0]
    assert (b.name, b.element, b.a, b.b, b.kind, b.dissipative) == ("x1", "x1", "p", "q", kind, dissipative)
    assert sp.simplify(b.coef - coef(el.symbol(param))) == 0
    assert b.signal is None


def test_spring_stamps_flow_store_with_coef_one_over_k():
    """df/dt = k (v_a - v_b), i.e. u = (1/k) df/dt: FLOW_STORE with coef 1/k."""
    (b,), _ = Spring("s", ["a", "b"], k=2000).branches()
    assert b.kind is Kind.FLOW_STORE and b.coef == 1 / sp.Symbol("k_{s}", positive=True)


def test_mass_is_an_inerter_to_ground():
    assert Mass.terminals == ("a",) and Mass.domains == (TRANSLATIONAL,)
    (b,), _ = Mass("body", ["x"], m=250).branches()
    assert (b.a, b.b, b.kind, b.coef) == ("x", "ground", A, sp.Symbol("m_{body}", positive=True))
    assert linear.Inertia.terminals == ("a",) and linear.Inertia.params[0].unit == "kg*m^2"


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_each_source_stamps_its_waveform_as_the_signal(name):
    type_name, domain, kind, unit = SOURCES[name]
    cls = getattr(linear, name)
    assert REGISTRY[type_name] is cls and cls.domains == (domain, domain)
    assert cls.params == () and cls.has_waveform and cls.waveform_unit == unit
    (b,), _ = cls("src", ["p", "ground"], waveform=rn.Sine(amplitude=1, frequency=1)).branches()
    assert (b.kind, b.coef, b.signal, b.dissipative) == (kind, None, Signal("src", 0, 1), False)
    with pytest.raises(rn.ParameterError, match="needs a waveform"):
        cls("src", ["p", "ground"])


def test_displacement_source_drives_the_first_derivative_of_its_waveform():
    assert DisplacementSource.waveform_unit == "m"
    (b,), _ = DisplacementSource("road", ["w", "ground"], waveform=rn.Sine(amplitude=0.01, frequency=1)).branches()
    assert b.kind is Kind.ACROSS_SOURCE and b.signal == Signal("road", 1, 1)     # velocity ds/dt
