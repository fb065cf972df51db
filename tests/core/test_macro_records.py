"""YAML subcircuits become plain records when the netlist is loaded (issue 19: "the core calls
back into the YAML reader"): a use of a subcircuit is a ``core.network.Subcircuit`` holding
``ElementRecord``s (type, scoped name, mapped nodes, values in the user parameters, waveform,
line), checked once at load time; flattening instantiates them without the parser. Nested
subcircuits expand to the same elements as before, a shipped macro inside a subcircuit still
makes its structural choices (J_in = 0, r_i = 0) from the values of each Model, and errors
inside nested subcircuits still name their file and line."""
from __future__ import annotations

import pickle
import textwrap

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.core.network import ElementRecord, Subcircuit
from regshock_net.core.waveforms import Constant
from regshock_net.io.netlist_context import Context
from regshock_net.sim.model import Model

NESTED = """\
regshock: 1
name: nested
parameters:
  W: 0.55 rad/s
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 1 N*m*s/rad
  Jin: 0.01 kg*m^2
subcircuits:
  stage:
    ports: [in, ref, out]
    parameters: {Ji: 0 kg*m^2}
    elements:
      - {name: mmr, type: mmr, nodes: [in, ref, out, ground], J_in: Ji}
  unit:
    ports: [in, ref]
    parameters: {J: 2 kg*m^2, c: 1 N*m*s/rad, Ji: 0 kg*m^2}
    elements:
      - {name: st, type: stage, nodes: [in, ref, w], Ji: 2*Ji}
      - {name: rotor, type: inertia, nodes: [w], J: J}
      - {name: load, type: rotational_damper, nodes: [w, ground], c: c/2}
      - {name: drive, type: torque_source, nodes: [w, ground], waveform: {shape: constant, value: 0}}
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: cosine, amplitude: W, frequency: f}}
  - {name: u1, type: unit, nodes: [w_in, ground], J: J_g, c: c_e, Ji: Jin}
analyses:
  - {type: steady_state}
"""


def _nested(overrides=None) -> rn.Network:
    return rn.loads_netlist(NESTED, overrides, path="nested.yaml").network


def _plain(obj, seen=None) -> None:
    """Everything reachable from a record is plain data: no parser context, no YAML mapping."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return
    seen.add(id(obj))
    assert not isinstance(obj, Context), obj
    assert type(obj).__module__.split(".")[0] != "yaml", type(obj)
    assert "regshock_net.io" not in type(obj).__module__, type(obj)
    if isinstance(obj, (str, int, float, type(None), sp.Basic)):
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            _plain(k, seen)
            _plain(v, seen)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _plain(v, seen)
    elif hasattr(obj, "__dict__"):
        for v in vars(obj).values():
            _plain(v, seen)


def test_records_are_plain_data():
    net = _nested()
    unit = net.elements["u1"]
    assert type(unit) is Subcircuit and unit.terminals == ("in", "ref")
    assert not any(isinstance(v, Context) for v in vars(unit).values())
    J_g, c_e, Jin = sp.symbols("J_g c_e Jin")
    st, rotor, load, drive = unit.records
    assert all(isinstance(r, ElementRecord) for r in unit.records)
    assert (st.type_name, st.cls, st.name, st.nodes, st.ports, st.line) == \
        ("subcircuit", Subcircuit, "u1.st", ("w_in", "ground", "u1.w"), ("in", "ref", "out"), 19)
    (mmr,) = st.records
    assert (mmr.type_name, mmr.name, mmr.nodes, mmr.line) == \
        ("mmr", "u1.st.mmr", ("w_in", "ground", "u1.w", "ground"), 14)
    assert mmr.values == {"J_in": 2 * Jin}
    assert (rotor.type_name, rotor.name, rotor.nodes, rotor.values, rotor.line) == \
        ("inertia", "u1.rotor", ("u1.w",), {"J": J_g}, 20)
    assert (load.type_name, load.values, load.line) == ("rotational_damper", {"c": c_e / 2}, 21)
    assert (drive.type_name, drive.line, drive.waveform) == ("torque_source", 22, Constant(level=0.0))
    assert load.cls is rn.components.RotationalDamper
    _plain(unit)


def test_a_subcircuit_pickles_and_expands_the_same():
    net = _nested()
    unit = net.elements["u1"]
    back = pickle.loads(pickle.dumps(unit))          # records: plain data, any pickle
    assert back.records == unit.records
    flat = lambda els: [(type(e), e.name, e.nodes, e.values, e.line) for e in els]  # noqa: E731
    assert flat(back.expand()) == flat(unit.expand())


def test_the_network_pickles_as_dask_sends_it():
    cloudpickle = pytest.importorskip("cloudpickle")   # dask scatters the evaluator with it
    net = _nested()
    back = pickle.loads(cloudpickle.dumps(net))
    describe = lambda n: [(e.type_name, e.name, e.nodes, {k: str(v) for k, v in e.values.items()}, e.line)  # noqa
                          for e in n.flat_elements()]
    assert describe(back) == describe(net)
    assert back.macro_members() == net.macro_members()


def test_nested_subcircuits_expand_to_the_elements_written_by_hand():
    net = _nested()
    got = [(e.type_name, e.name, list(e.nodes), {k: str(v) for k, v in e.values.items()}, e.line)
           for e in net.flat_elements()]
    assert got == [
        ("angular_velocity_source", "shaft", ["w_in", "ground"], {}, 24),
        ("gear", "u1.st.mmr.direct", ["w_in", "ground", "u1.st.mmr.f", "ground"], {"r": "1"}, 14),
        ("sprag_clutch", "u1.st.mmr.forward", ["u1.st.mmr.f", "u1.w"], {}, 14),
        ("gear", "u1.st.mmr.reverser", ["w_in", "ground", "u1.st.mmr.rv", "ground"], {"r": "-1"}, 14),
        ("sprag_clutch", "u1.st.mmr.backward", ["u1.st.mmr.rv", "u1.w"], {}, 14),
        ("rotational_inerter", "u1.st.mmr.inertia_in", ["w_in", "ground"], {"b": "2*Jin"}, 14),
        ("inertia", "u1.rotor", ["u1.w"], {"J": "J_g"}, 20),
        ("rotational_damper", "u1.load", ["u1.w", "ground"], {"c": "c_e/2"}, 21),
        ("torque_source", "u1.drive", ["u1.w", "ground"], {}, 22),
    ]
    mmr = [f"u1.st.mmr.{n}" for n in ("direct", "forward", "reverser", "backward", "inertia_in")]
    assert net.macro_members() == {"u1.st.mmr": mmr, "u1.st": mmr,
                                   "u1": mmr + ["u1.rotor", "u1.load", "u1.drive"]}
    assert net.flat_elements()[-1].waveform == net.elements["u1"].records[-1].waveform


def test_an_override_drives_a_shipped_macros_choice_inside_nested_subcircuits():
    """Jin (outer) -> Ji of unit -> 2*Ji of stage -> J_in of the mmr: 0 leaves inertia_in out,
    per Model, and a later Model with a value brings it back."""
    net = _nested()
    names = lambda m: {e.name for e in m.elements}  # noqa: E731
    assert "u1.st.mmr.inertia_in" in names(Model(net))
    off = Model(net, {"Jin": 0})
    assert "u1.st.mmr.inertia_in" not in names(off)
    assert "u1.st.mmr.inertia_in" not in off.macro_members["u1"]
    on = Model(net, {"Jin": 0.02})
    assert "u1.st.mmr.inertia_in" in names(on)
    assert on.values[on.element_of["u1.st.mmr.inertia_in"].symbol("b")] == pytest.approx(0.04)
    assert "u1.st.mmr.inertia_in" not in {e.name for e in net.flat_elements(net.environment({"Jin": 0}))}
    # the same through the reader's overrides (--set)
    assert "u1.st.mmr.inertia_in" not in {e.name for e in _nested({"Jin": 0}).flat_elements()}


def test_an_override_joins_nodes_of_a_dc_generator_inside_a_subcircuit():
    text = textwrap.dedent("""\
        regshock: 1
        parameters: {R: 0.5 ohm, L: 1 mH, Rl: 10 ohm}
        subcircuits:
          harvester:
            ports: [w, p]
            parameters: {r: 1 ohm, l: 0 H}
            elements:
              - {name: gen, type: dc_generator, nodes: [w, ground, p, ground], k: 0.3, r_i: r, l_i: l}
              - {name: load, type: resistor, nodes: [p, ground], R: Rl}
        elements:
          - {name: shaft, type: angular_velocity_source, nodes: [w, ground], waveform: {shape: sine}}
          - {name: h, type: harvester, nodes: [w, p], r: R, l: L}
        """)
    net = rn.loads_netlist(text).network

    def machine(env):
        els = {e.name: e for e in net.flat_elements(net.environment(env))}
        return els["h.gen.machine"].nodes, sorted(n for n in els if n.startswith("h.gen."))
    assert machine({}) == (["w", "ground", "h.gen.e", "ground"], ["h.gen.coil", "h.gen.machine", "h.gen.winding"])
    assert machine({"R": 0}) == (["w", "ground", "h.gen.m", "ground"], ["h.gen.coil", "h.gen.machine"])
    assert machine({"R": 0, "L": 0}) == (["w", "ground", "p", "ground"], ["h.gen.machine"])
    assert machine({"R": 0.5}) == machine({})


def _write(tmp_path, name, text):
    (tmp_path / name).write_text(textwrap.dedent(text))
    return tmp_path / name


LIB = """\
    regshock: 1
    subcircuits:
      inner:
        ports: [a]
        parameters: {k: 1 N/m}
        elements:
          - {name: s, type: spring, nodes: [a, ground], k: k}
          - {name: bad, type: damper, nodes: [a, ground], cc: 1}
      outer:
        ports: [x]
        elements:
          - {name: m, type: mass, nodes: [x], m: 1}
          - {name: in1, type: inner, nodes: [x], k: 2 N/m}
    """

MAIN = """\
    regshock: 1
    include: [lib.yaml]
    elements:
      - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine}}
      - {name: o, type: outer, nodes: [x]}
    """


def test_an_error_inside_a_nested_subcircuit_names_its_file_and_line(tmp_path):
    _write(tmp_path, "lib.yaml", LIB)
    main = _write(tmp_path, "main.yaml", MAIN)
    with pytest.raises(rn.ParameterError) as err:
        rn.load_netlist(main)
    assert err.value.file == str(tmp_path / "lib.yaml") and err.value.line == 8
    assert err.value.element == "o.in1.bad"
    assert str(err.value).startswith(f"{tmp_path / 'lib.yaml'}:8:") and "'cc'" in str(err.value)


def test_a_bad_node_and_a_bad_parameter_inside_a_nested_subcircuit_keep_their_lines():
    text = NESTED.replace("{name: mmr, type: mmr, nodes: [in, ref, out, ground], J_in: Ji}",
                          "{name: mmr, type: mmr, nodes: [in, ref, out, ground], J_in: 3 m}")
    with pytest.raises(rn.ParameterError) as err:
        rn.loads_netlist(text, path="nested.yaml")
    assert (err.value.file, err.value.line, err.value.element) == ("nested.yaml", 14, "u1.st.mmr")
    text = NESTED.replace("nodes: [w], J: J}", "nodes: [w.x], J: J}")
    with pytest.raises(rn.NetlistError) as err:
        rn.loads_netlist(text, path="nested.yaml")
    assert (err.value.file, err.value.line) == ("nested.yaml", 20) and "'.'" in str(err.value)
