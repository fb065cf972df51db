"""io/gravity_reader.py: `gravity:` read in SI, the contacts whose preload it computes marked
with a placeholder, a given preload kept, and the errors located at the netlist's lines (a tyre
with neither preload nor gravity; a static load that comes out <= 0, at the tyre's own line)."""
from __future__ import annotations

import pytest

from regshock_net.core.errors import NetlistError, ParameterError
from regshock_net.io.gravity_reader import GravitySpec, prepare_gravity
from regshock_net.io.netlist import loads_netlist
from regshock_net.io.netlist_context import Context

TYRES = [{"name": "tyre", "type": "tyre_contact", "nodes": ["r", "w"], "k": 1e5},
         {"name": "kept", "type": "tyre_contact", "nodes": ["r", "v"], "k": 1e5, "preload": 10},
         {"name": "s", "type": "spring", "nodes": ["w", "ground"], "k": 1}]


def test_prepare_gravity_reads_si_and_marks_the_computed_contacts():
    spec, elements = prepare_gravity(Context("<test>", {}), {"gravity": "981 cm/s^2"}, TYRES)
    assert spec == GravitySpec(pytest.approx(9.81, rel=1e-15), ("tyre",), None)
    assert elements[0]["preload"] == 1 and elements[1]["preload"] == 10 and elements[2] is TYRES[2]
    none, same = prepare_gravity(Context("<test>", {}), {}, TYRES[1:])
    assert none.gravity is None and none.elements == () and same == TYRES[1:]


def test_a_contact_without_preload_or_gravity_is_refused_by_name():
    with pytest.raises(NetlistError, match="no 'preload'") as err:
        prepare_gravity(Context("<test>", {}), {}, TYRES)
    assert err.value.element == "tyre"


LEVERS = """
regshock: 1
gravity: 9.81 m/s^2
elements:
  - {name: body_mass, type: mass, nodes: [body], m: 100}
  - {name: pitch_inertia, type: inertia, nodes: [pitch], J: 10}
  - {name: arm_1, type: lead_screw, nodes: [p1, body, pitch, ground], l: 2*pi*1}
  - {name: arm_2, type: lead_screw, nodes: [p2, body, pitch, ground], l: 2*pi*%s}
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: constant, value: 0}}
  - {name: tyre_1, type: tyre_contact, nodes: [r, p1], k: 1e5}
  - {name: tyre_2, type: tyre_contact, nodes: [r, p2], k: 1e5}
"""


def test_a_pulling_tyre_is_refused_at_its_line():
    with pytest.raises(ParameterError, match="not positive") as err:
        loads_netlist(LEVERS % "3")                 # both tyres ahead of the centre of mass
    assert err.value.element == "tyre_2" and err.value.line == 11
    behind = (LEVERS % "1").replace("nodes: [p2, body, pitch, ground]", "nodes: [p2, body, ground, pitch]")
    env = loads_netlist(behind).network.environment()     # 1 m either side of the centre: half each
    assert {str(k): v for k, v in env.items() if "static" in str(k)} == {
        "tyre_1.static_load": pytest.approx(490.5, rel=1e-12), "tyre_2.static_load": pytest.approx(490.5, rel=1e-12)}
