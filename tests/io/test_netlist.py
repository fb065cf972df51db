"""io/netlist.py: a YAML netlist (format 1) read into a Netlist: the network with its
parameters (units converted, --set overrides applied and unit-checked), the analyses with
their times resolved in seconds from expressions of the parameters, the outputs; a bad
value is an error at file:line naming the element."""
from __future__ import annotations

import pytest

from regshock_net.core.errors import ParameterError
from regshock_net.io.netlist import Analysis, Netlist, load_netlist, loads_netlist

TEXT = """regshock: 1
name: rig
parameters: {b: 10 kg, k: 0.394 N/mm, f: 1 Hz}
elements:
  - {name: force, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1 N, frequency: f}}
  - {name: inertance, type: inerter, nodes: [x, ground], b: b}
  - {name: spring, type: spring, nodes: [x, ground], k: k}
analyses:
  - {type: transient, t_end: 60/f, average_from: 59/f}
outputs: [x, spring.flow]
"""


def test_a_netlist_string_is_read_with_its_units_and_analyses():
    nl = loads_netlist(TEXT)
    assert isinstance(nl, Netlist) and nl.network.name == "rig"
    assert nl.parameters == {"b": 10.0, "k": pytest.approx(394.0, rel=1e-15), "f": 1.0}
    assert list(nl.network.elements) == ["force", "inertance", "spring"]
    assert nl.analyses == [Analysis(type="transient", t_end=60.0, average_from=59.0, points=None, periods=None, line=9)]
    assert nl.outputs == ["x", "spring.flow"]


def test_overrides_change_the_values_the_analyses_depend_on(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text(TEXT)
    nl = load_netlist(path, {"f": "2 Hz", "b": "20"})
    assert nl.parameters["f"] == 2.0 and nl.parameters["b"] == 20.0
    assert (nl.analyses[0].t_end, nl.analyses[0].average_from) == (30.0, 29.5)
    assert nl.path == str(path)
    with pytest.raises(ParameterError, match="kg"):                       # the override's unit is checked
        load_netlist(path, {"f": "3 kg"})


def test_an_out_of_range_value_is_located():
    with pytest.raises(ParameterError) as exc:
        loads_netlist(TEXT.replace("k: k}", "k: -k}"), path="rig.yaml")
    assert str(exc.value) == "rig.yaml:7: element 'spring': parameter k = -394 is out of range; it must be > 0 [N/m]"
