"""Topology and parameter errors from the Python API (issue 2 item 4): typed exceptions
(subclasses of RegshockError) whose one-line message names the culprit element(s) and says
what to do. Each is checked where a user meets it: at construction, Network.check() or
simulate()."""
from __future__ import annotations

import math

import pytest

import regshock_net as rn

from regshock_net import (Cosine, Network, ParameterError, RegshockError, Sine, TopologyError,
                          simulate, steady_state)
from regshock_net.components import (AngularVelocitySource, Capacitor, CurrentSource, DcMachine, Damper, ForceSource,
                                     Gear, Inductor, Inertia, LeadScrew, LinearMachine, Mass, Resistor,
                                     RotationalDamper, Spring, TorqueSource, TorsionalSpring,
                                     VelocitySource, VoltageSource)


def base() -> Network:
    """A sound network (force on a damped mass) that the broken parts are added to."""
    return Network("base").add(ForceSource("F", ["x", "ground"], waveform=Sine(amplitude=1.0, frequency=1.0)),
                               Mass("m", ["x"], m=1.0), Damper("d", ["x", "ground"], c=1.0))


def raises_on_check(net: Network, cls, *names: str):
    """Network.check() and simulate() both raise `cls`; its message names every name."""
    for action in (net.check, lambda: simulate(net, 1.0)):
        with pytest.raises(cls) as info:
            action()
        assert isinstance(info.value, RegshockError)
        msg = str(info.value)
        assert "\n" not in msg, "one line"
        for n in names:
            assert f"'{n}'" in msg, f"{n!r} not named in: {msg}"
    return info.value


def test_the_base_network_is_sound():
    base().check()
    r = steady_state(base())
    assert r.mean_power("d") == pytest.approx(1 / (2 * (1 + (2 * math.pi) ** 2)), rel=1e-9)


# --- topology ----------------------------------------------------------------------------------

def test_floating_node_pair():
    """A spring whose two nodes touch nothing else: their potentials float."""
    err = raises_on_check(base().add(Spring("loose", ["p", "q"], k=10.0)), TopologyError, "loose")
    assert err.element == "loose"
    assert "'p'" in str(err) and "'q'" in str(err)
    assert "ground" in str(err)                     # says what to do: connect to ground


def test_subnetwork_with_no_path_to_ground_behind_a_transducer():
    """Electrical side of a linear machine wired [p, n] with nothing to ground."""
    net = base().add(LinearMachine("machine", ["x", "ground", "p", "n"], k=2.0),
                     Resistor("load", ["p", "n"], R=4.0), Capacitor("C", ["p", "n"], C=1e-3))
    err = raises_on_check(net, TopologyError, "load", "C")
    assert "ground" in str(err)


def test_rotational_island_with_no_bearing_reference():
    net = base().add(TorsionalSpring("shaft", ["w1", "w2"], k=5.0),
                     RotationalDamper("friction", ["w1", "w2"], c=0.1))
    raises_on_check(net, TopologyError, "shaft", "friction")


def test_loop_of_across_sources_in_parallel():
    net = base().add(VelocitySource("v1", ["x", "ground"], waveform=Sine()),
                     VelocitySource("v2", ["x", "ground"], waveform=Cosine()))
    err = raises_on_check(net, TopologyError, "v1", "v2")
    assert "loop" in str(err)


def test_loop_of_three_across_sources():
    net = base().add(VelocitySource("v1", ["x", "y"], waveform=Sine()),
                     VelocitySource("v2", ["y", "ground"], waveform=Sine()),
                     VelocitySource("v3", ["x", "ground"], waveform=Cosine()),
                     Damper("dy", ["y", "ground"], c=1.0))
    raises_on_check(net, TopologyError, "v1", "v2", "v3")


def test_loop_of_voltage_sources():
    net = Network("vv").add(VoltageSource("u1", ["p", "ground"], waveform=Sine()),
                            VoltageSource("u2", ["p", "ground"], waveform=Sine(amplitude=2.0)),
                            Resistor("R", ["p", "ground"], R=1.0))
    raises_on_check(net, TopologyError, "u1", "u2")


def loop_through_lead_screw() -> Network:
    return base().add(VelocitySource("v1", ["x", "ground"], waveform=Sine()),
                      LeadScrew("screw", ["x", "ground", "w", "ground"], l=0.01),
                      AngularVelocitySource("w1", ["w", "ground"], waveform=Sine()))


def test_loop_of_across_sources_through_a_transformer_at_simulate():
    with pytest.raises(TopologyError) as info:
        simulate(loop_through_lead_screw(), 1.0)
    assert "'v1'" in str(info.value) and "'w1'" in str(info.value)


def test_loop_of_across_sources_through_a_transformer_when_compiled():
    """Network.check() sees topology only; the loop closed by the lead screw shows in the
    reduction, which compiling the network (Model) or loading its netlist runs."""
    with pytest.raises(TopologyError) as info:
        rn.Model(loop_through_lead_screw())
    assert "'v1'" in str(info.value) and "'w1'" in str(info.value)


def test_cut_set_of_through_sources_single_node():
    """A node reached only by a force source: its flow has nowhere to go."""
    net = base().add(ForceSource("F2", ["y", "ground"], waveform=Sine()))
    err = raises_on_check(net, TopologyError, "F2")
    assert "cut-set" in str(err)


def test_cut_set_of_through_sources_in_series():
    net = base().add(ForceSource("F2", ["y", "x"], waveform=Sine()),
                     ForceSource("F3", ["y", "ground"], waveform=Cosine()))
    raises_on_check(net, TopologyError, "F2", "F3")


def test_cut_set_of_current_sources():
    net = Network("ii").add(VoltageSource("u", ["p", "ground"], waveform=Sine()),
                            Resistor("R", ["p", "ground"], R=1.0),
                            CurrentSource("i1", ["q", "p"], waveform=Sine()),
                            CurrentSource("i2", ["q", "p"], waveform=Cosine()))
    raises_on_check(net, TopologyError, "i1", "i2")


def test_cut_set_of_through_sources_through_a_transformer_at_simulate():
    net = base().add(LeadScrew("screw", ["y", "ground", "w", "ground"], l=0.01),
                     ForceSource("F2", ["y", "ground"], waveform=Sine()),
                     TorqueSource("T", ["w", "ground"], waveform=Sine()))
    with pytest.raises(TopologyError) as info:
        simulate(net, 1.0)
    assert "'F2'" in str(info.value) and "'T'" in str(info.value)


def test_mixed_domains_at_one_node():
    err = raises_on_check(base().add(Inertia("J", ["x"], J=1.0)), TopologyError, "J")
    msg = str(err)
    assert "'x'" in msg and "translational" in msg and "rotational" in msg
    assert "lead_screw" in msg                       # says what to do


def test_mixed_domains_through_wrong_transducer_port():
    """A dc machine's port 1 is rotational: putting it on a translational node is an error."""
    net = base().add(DcMachine("gen", ["x", "ground", "p", "ground"], k=0.5), Resistor("R", ["p", "ground"], R=1.0))
    raises_on_check(net, TopologyError, "gen")


def test_element_on_one_node_twice():
    raises_on_check(base().add(Spring("k", ["x", "x"], k=1.0)), TopologyError, "k")


def test_duplicate_element_name():
    with pytest.raises(TopologyError) as info:
        base().add(Spring("m", ["x", "ground"], k=1.0))
    assert "'m'" in str(info.value)


# --- terminals and parameters ------------------------------------------------------------------

@pytest.mark.parametrize("make, name", [
    (lambda: Spring("k1", ["x"], k=1.0), "k1"),
    (lambda: Mass("m1", ["x", "ground"], m=1.0), "m1"),
    (lambda: Inertia("J1", [], J=1.0), "J1"),
    (lambda: Gear("g1", ["w1", "ground", "w2"], r=2.0), "g1"),
    (lambda: LeadScrew("ls1", ["x", "ground"], l=0.01), "ls1"),
    (lambda: VelocitySource("v1", ["x", "ground", "y"], waveform=Sine()), "v1"),
])
def test_wrong_terminal_count(make, name):
    with pytest.raises(TopologyError) as info:
        make()
    msg = str(info.value)
    assert f"'{name}'" in msg and "nodes" in msg


@pytest.mark.parametrize("make, name, param", [
    (lambda: Spring("k1", ["x", "ground"]), "k1", "k"),
    (lambda: Mass("m1", ["x"]), "m1", "m"),
    (lambda: Gear("g1", ["a", "ground", "b", "ground"]), "g1", "r"),
    (lambda: Resistor("R1", ["p", "ground"]), "R1", "R"),
])
def test_missing_parameter(make, name, param):
    with pytest.raises(ParameterError) as info:
        make()
    msg = str(info.value)
    assert f"'{name}'" in msg and param in msg


def test_missing_waveform_and_unknown_parameter():
    with pytest.raises(ParameterError, match="'F2'.*waveform"):
        ForceSource("F2", ["x", "ground"])
    with pytest.raises(ParameterError, match="'k1'.*stiffness|'k1'.*no parameter"):
        Spring("k1", ["x", "ground"], k=1.0, stiffness=2.0)


@pytest.mark.parametrize("extra, name, param", [
    (lambda: [Mass("m2", ["x"], m=-1.0)], "m2", "m"),
    (lambda: [Mass("m2", ["x"], m=0.0)], "m2", "m"),
    (lambda: [Spring("k2", ["x", "ground"], k=-5.0)], "k2", "k"),
    (lambda: [Damper("c2", ["x", "ground"], c=0.0)], "c2", "c"),
    (lambda: [Gear("g", ["w1", "ground", "w2", "ground"], r=0.0), Inertia("J1", ["w1"], J=1.0),
              Inertia("J2", ["w2"], J=1.0)], "g", "r"),
    (lambda: [LeadScrew("ls", ["x", "ground", "w", "ground"], l=-0.01), Inertia("J", ["w"], J=1.0)], "ls", "l"),
    (lambda: [LeadScrew("ls", ["x", "ground", "w", "ground"], l=0.0), Inertia("J", ["w"], J=1.0)], "ls", "l"),
    (lambda: [DcMachine("gen", ["w", "ground", "p", "ground"], k=0.0), Inertia("J", ["w"], J=1.0),
              Resistor("R", ["p", "ground"], R=1.0)], "gen", "k"),
    (lambda: [Inertia("J", ["w"], J=-2.0), RotationalDamper("cw", ["w", "ground"], c=1.0)], "J", "J"),
    (lambda: [Inductor("L", ["p", "ground"], L=-1.0), VoltageSource("u", ["p", "ground"], waveform=Sine())], "L", "L"),
])
def test_parameter_outside_its_range(extra, name, param):
    err = raises_on_check(base().add(*extra()), ParameterError, name)
    msg = str(err)
    assert f"parameter {param} " in msg and "range" in msg


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "1/0", True, None.__class__])
def test_non_finite_or_non_numeric_values_fail_where_the_element_is_made(bad):
    with pytest.raises(ParameterError) as info:
        Spring("k2", ["x", "ground"], k=bad)
    assert "k2" in str(info.value) and "spring k" in str(info.value)


def test_negative_gear_ratio_is_allowed_and_reverses():
    """r = -1 is a reversing gear (DESIGN section 3), not an error."""
    net = Network("rev").add(AngularVelocitySource("w", ["w1", "ground"], waveform=Sine(amplitude=2.0)),
                             Gear("g", ["w1", "ground", "w2", "ground"], r=-1.0),
                             RotationalDamper("c", ["w2", "ground"], c=1.0))
    r = steady_state(net)
    assert r.mean_power("c") == pytest.approx(2.0, rel=1e-9)


def test_symbolic_parameter_without_value():
    net = base().add(Spring("k2", ["x", "ground"], k="k_missing"))
    err = raises_on_check(net, ParameterError, "k2")
    assert "k_missing" in str(err)


def test_errors_are_typed_subclasses():
    assert issubclass(TopologyError, RegshockError) and issubclass(ParameterError, RegshockError)
    with pytest.raises(RegshockError):
        Network("empty").check()
