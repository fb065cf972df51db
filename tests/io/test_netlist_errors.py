"""Bad netlists through loads_netlist / load_netlist (issue 2, DESIGN section 7): each is
rejected with a NetlistError / ParameterError / TopologyError (subclasses of RegshockError)
whose one-line message carries the line number and names the culprit; nothing in the file is
ever executed."""
from __future__ import annotations

from pathlib import Path

import pytest

import regshock_net as rn

from regshock_net import (NetlistError, ParameterError, RegshockError, TopologyError, load_netlist,
                          loads_netlist, simulate)

from helpers import MODELS, NETLISTS

# lines 1-7; the element under test goes on line 8
HEAD = """regshock: 1
name: t
parameters:
  m0: 2 kg
elements:
  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: d, type: damper, nodes: [x, ground], c: 1}
"""


def el(text: str) -> str:
    return HEAD + "  - " + text + "\n"


CASES = [
    # id, text, exception, line, words the message must contain
    ("unknown-type", el("{name: zz, type: sprung, nodes: [x, ground], k: 1}"), NetlistError, 8,
     ["'zz'", "sprung", "spring"]),
    ("type-not-a-string", el("{name: zz, type: 3, nodes: [x, ground], k: 1}"), NetlistError, 8, ["'zz'", "3"]),
    ("missing-parameter", el("{name: k1, type: spring, nodes: [x, ground]}"), ParameterError, 8, ["'k1'", " k"]),
    ("unknown-parameter", el("{name: k1, type: spring, nodes: [x, ground], k: 1, kk: 2}"), ParameterError, 8,
     ["'k1'", "kk"]),
    ("missing-waveform", el("{name: F2, type: force_source, nodes: [x, ground]}"), ParameterError, 8,
     ["'F2'", "waveform"]),
    ("waveform-on-damper", el("{name: d2, type: damper, nodes: [x, ground], c: 1, waveform: {shape: sine}}"),
     ParameterError, 8, ["'d2'", "waveform"]),
    ("negative-mass", el("{name: m1, type: mass, nodes: [x], m: -3}"), ParameterError, 8, ["'m1'", "m", "> 0"]),
    ("negative-mass-by-expression", el("{name: m1, type: mass, nodes: [x], m: 1 - m0}"), ParameterError, 8,
     ["'m1'", "> 0"]),
    ("zero-gear-ratio", el("{name: g1, type: gear, nodes: [w1, ground, w2, ground], r: 0}")
     + "  - {name: J, type: inertia, nodes: [w1], J: 1}\n", ParameterError, 8, ["'g1'", "r", "nonzero"]),
    ("zero-lead", el("{name: ls, type: lead_screw, nodes: [x, ground, w, ground], l: 0 mm}")
     + "  - {name: J, type: inertia, nodes: [w], J: 1}\n", ParameterError, 8, ["'ls'", "l"]),
    ("wrong-dimension", el("{name: m1, type: mass, nodes: [x], m: 3 m}"), ParameterError, 8,
     ["'m1'", "3 m", "kg"]),
    ("wrong-dimension-through-parameter",
     "regshock: 1\nparameters:\n  L: 3 m\nelements:\n"
     "  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine}}\n"
     "  - {name: m1, type: mass, nodes: [x], m: 2*L}\n", ParameterError, 6, ["'m1'", "2*L", "kg"]),
    ("unknown-unit", el("{name: m1, type: mass, nodes: [x], m: 3 blorg}"), NetlistError, 8, ["'m1'", "blorg"]),
    ("not-finite", el("{name: m1, type: mass, nodes: [x], m: .nan}"), NetlistError, 8, ["'m1'"]),
    ("bool-value", el("{name: m1, type: mass, nodes: [x], m: true}"), NetlistError, 8, ["'m1'"]),
    ("division-by-zero", el("{name: m1, type: mass, nodes: [x], m: 1/0}"), NetlistError, 8, ["'m1'", "1/0"]),
    ("huge-exponent", el("{name: m1, type: mass, nodes: [x], m: 10**10**10}"), NetlistError, 8, ["'m1'"]),
    # malformed YAML
    ("unclosed-flow-mapping", el("{name: m1, type: mass, nodes: [x], m: 3"), NetlistError, 9, ["YAML"]),
    ("bad-indentation", HEAD + "  - name: m1\n   type: mass\n", NetlistError, 9, ["YAML"]),
    ("tab-character", HEAD + "\t- {name: m1}\n", NetlistError, 8, ["YAML"]),
    ("duplicate-key", el("{name: m1, type: mass, nodes: [x], m: 1, m: 2}"), NetlistError, 8, ["duplicate", "m"]),
    ("nodes-not-a-list", el("{name: m1, type: mass, nodes: x, m: 1}"), NetlistError, 8, ["'m1'", "nodes"]),
    ("no-format-line", "name: t\nelements:\n  - {name: d, type: damper, nodes: [x, ground], c: 1}\n",
     NetlistError, 1, ["regshock: 1"]),
    ("unknown-top-level-key", HEAD + "extras: 1\n", NetlistError, 8, ["extras"]),
    ("transient-without-t_end", HEAD + "analyses:\n  - {type: transient}\n", NetlistError, 9, ["t_end"]),
    ("initial-for-unknown-element", HEAD + "initial: {zz: 1}\n", NetlistError, 8, ["zz"]),
    # Python tags
    ("python-tag-value", el("{name: m1, type: mass, nodes: [x], m: !!python/object/apply:os.system ['true']}"),
     NetlistError, 8, ["Python tag", "python/object/apply:os.system"]),
    ("python-tag-element", HEAD + "  - !!python/object/apply:os.system ['true']\n", NetlistError, 8, ["Python tag"]),
    ("python-tag-document", "!!python/object/apply:os.system ['true']\n", NetlistError, 1, ["Python tag"]),
    ("python-name-tag", el("{name: m1, type: mass, nodes: [x], m: !!python/name:os.system ''}"),
     NetlistError, 8, ["Python tag"]),
    ("unknown-tag", el("{name: m1, type: mass, nodes: [x], m: !custom 3}"), NetlistError, 8, ["tag"]),
    # code in expressions
    ("import-call", el("{name: m1, type: mass, nodes: [x], m: \"__import__('os').system('true')\"}"),
     NetlistError, 8, ["'m1'", "not allowed"]),
    ("bare-import-call", el("{name: m1, type: mass, nodes: [x], m: \"__import__('os')\"}"),
     NetlistError, 8, ["'m1'", "__import__"]),
    ("dunder-attribute", el("{name: m1, type: mass, nodes: [x], m: \"m0.__class__\"}"), NetlistError, 8,
     ["'m1'", "not allowed"]),
    ("lambda", el("{name: m1, type: mass, nodes: [x], m: \"(lambda: 1)()\"}"), NetlistError, 8,
     ["'m1'", "lambda"]),
    ("open-call", el("{name: m1, type: mass, nodes: [x], m: \"open('/etc/passwd')\"}"), NetlistError, 8,
     ["'m1'", "open"]),
    ("sympy-constructor", el("{name: m1, type: mass, nodes: [x], m: \"Symbol('x')\"}"), NetlistError, 8,
     ["'m1'", "Symbol"]),
    ("subscript", el("{name: m1, type: mass, nodes: [x], m: \"m0[0]\"}"), NetlistError, 8, ["'m1'"]),
    ("statement", el("{name: m1, type: mass, nodes: [x], m: \"1; import os\"}"), NetlistError, 8, ["'m1'"]),
    ("code-in-parameter", "regshock: 1\nparameters:\n  a: \"__import__('os').getcwd()\"\nelements:\n"
     "  - {name: d, type: damper, nodes: [x, ground], c: a}\n", NetlistError, 3, ["parameter a", "not allowed"]),
    ("code-in-waveform", el("{name: F2, type: force_source, nodes: [x, ground], "
                            "waveform: {shape: sine, amplitude: \"eval('1')\"}}"), NetlistError, 8,
     ["'F2'", "eval"]),
    # undefined names
    ("undefined-name", el("{name: m1, type: mass, nodes: [x], m: 2*mass0}"), NetlistError, 8,
     ["'m1'", "mass0"]),
    ("undefined-in-parameter", "regshock: 1\nparameters:\n  a: 2*b\nelements:\n"
     "  - {name: d, type: damper, nodes: [x, ground], c: a}\n", NetlistError, 3, ["parameter a", "'b'"]),
    ("undefined-in-waveform", el("{name: F2, type: force_source, nodes: [x, ground], "
                                 "waveform: {shape: sine, amplitude: Amp}}"), NetlistError, 8, ["'F2'", "Amp"]),
    ("reserved-time-name", el("{name: m1, type: mass, nodes: [x], m: 2*t}"), NetlistError, 8, ["'m1'", "t"]),
    ("reserved-parameter-name", "regshock: 1\nparameters:\n  pi: 3\nelements:\n"
     "  - {name: d, type: damper, nodes: [x, ground], c: 1}\n", NetlistError, 3, ["pi"]),
    ("unknown-waveform-shape", el("{name: F2, type: force_source, nodes: [x, ground], waveform: {shape: square}}"),
     NetlistError, 8, ["'F2'", "square"]),
    # topology
    ("wrong-terminal-count", el("{name: k1, type: spring, nodes: [x], k: 1}"), TopologyError, 8, ["'k1'", "nodes"]),
    ("floating-nodes", el("{name: loose, type: spring, nodes: [p, q], k: 1}"), TopologyError, 8,
     ["'loose'", "ground"]),
    ("mixed-domains", el("{name: J1, type: inertia, nodes: [x], J: 1}"), TopologyError, 8,
     ["'J1'", "'x'", "rotational"]),
    ("across-source-loop", el("{name: v1, type: velocity_source, nodes: [x, ground], waveform: {shape: sine}}")
     + "  - {name: v2, type: velocity_source, nodes: [x, ground], waveform: {shape: cosine}}\n",
     TopologyError, 9, ["'v1'", "'v2'", "loop"]),
    ("through-source-cut-set", el("{name: F3, type: force_source, nodes: [y, ground], waveform: {shape: sine}}"),
     TopologyError, 8, ["'F3'", "cut-set"]),
    ("duplicate-element-name", el("{name: d, type: mass, nodes: [x], m: 1}"), TopologyError, 8, ["'d'"]),
]


@pytest.mark.parametrize("text, cls, line, words", [pytest.param(*c[1:], id=c[0]) for c in CASES])
def test_bad_netlist_is_rejected_with_line_and_culprit(text, cls, line, words):
    with pytest.raises(cls) as info:
        loads_netlist(text)
    err = info.value
    assert isinstance(err, RegshockError)
    msg = str(err)
    assert "\n" not in msg, f"not one line: {msg!r}"
    assert f"<string>:{line}:" in msg, f"line {line} not in: {msg}"
    assert err.line == line
    for w in words:
        assert w in msg, f"{w!r} not in: {msg}"
    assert "Traceback" not in msg


def test_nothing_in_a_netlist_is_executed(tmp_path):
    canary = tmp_path / "pwned"
    payloads = [
        el(f"{{name: m1, type: mass, nodes: [x], m: !!python/object/apply:os.system ['touch {canary}']}}"),
        el(f"{{name: m1, type: mass, nodes: [x], m: \"__import__('os').system('touch {canary}')\"}}"),
        el(f"{{name: m1, type: mass, nodes: [x], m: \"exec('open(\\\"{canary}\\\", \\\"w\\\")')\"}}"),
        HEAD + f"  - !!python/object/new:subprocess.Popen [['touch', '{canary}']]\n",
        f"regshock: 1\nparameters:\n  a: \"__import__('pathlib').Path('{canary}').touch()\"\n"
        "elements:\n  - {name: d, type: damper, nodes: [x, ground], c: a}\n",
    ]
    for text in payloads:
        with pytest.raises(RegshockError):
            loads_netlist(text)
        assert not canary.exists(), text


def test_scientific_notation_and_units_are_accepted():
    """PyYAML reads 1e-3 as text: the expression parser must accept it (DESIGN section 7)."""
    nl = loads_netlist(el("{name: m1, type: mass, nodes: [x], m: 1e-3}")
                       + "  - {name: k1, type: spring, nodes: [x, ground], k: 1.5e3 N/m}\n"
                       + "  - {name: m2, type: mass, nodes: [x], m: 0.5 + m0}\n")
    vals = {e.name: e for e in nl.network.flat_elements()}
    env = nl.network.environment()
    assert vals["m1"].numeric("m", env) == pytest.approx(1e-3)
    assert vals["k1"].numeric("k", env) == pytest.approx(1500.0)
    assert vals["m2"].numeric("m", env) == pytest.approx(2.5)


@pytest.mark.parametrize("fixture, cls, line, words", [
    ("bad_python_tag.yaml", NetlistError, 8, ["Python tag"]),
    ("bad_expression.yaml", NetlistError, 11, ["'hidden'", "not allowed"]),
    ("bad_topology.yaml", TopologyError, 8, ["'loose'", "ground"]),
])
def test_bad_netlist_files_name_file_and_line(fixture, cls, line, words):
    path = NETLISTS / fixture
    with pytest.raises(cls) as info:
        load_netlist(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}:{line}:"), msg
    for w in words:
        assert w in msg


def test_missing_file_is_a_netlist_error(tmp_path):
    with pytest.raises(NetlistError) as info:
        load_netlist(tmp_path / "nope.yaml")
    assert "nope.yaml" in str(info.value)


def test_override_that_makes_a_parameter_impossible():
    text = el("{name: m1, type: mass, nodes: [x], m: m0}")
    assert loads_netlist(text).network is not None
    with pytest.raises(ParameterError) as info:
        loads_netlist(text, overrides={"m0": -1.0})
    assert "<string>:8:" in str(info.value) and "'m1'" in str(info.value)
    with pytest.raises(NetlistError) as info:
        loads_netlist(text, overrides={"mzero": 1.0})
    assert "mzero" in str(info.value)


XLOOP = el("{name: v1, type: velocity_source, nodes: [x, ground], waveform: {shape: sine}}") + \
    "  - {name: screw, type: lead_screw, nodes: [x, ground, w, ground], l: 10 mm}\n" + \
    "  - {name: w1, type: angular_velocity_source, nodes: [w, ground], waveform: {shape: sine}}\n"


def test_across_source_loop_through_transformer_rejected_by_simulate():
    with pytest.raises(TopologyError) as info:
        simulate(loads_netlist(XLOOP).network, 1.0)
    assert "'v1'" in str(info.value) and "'w1'" in str(info.value)


def test_across_source_loop_through_transformer_rejected_at_load_with_line():
    with pytest.raises(TopologyError) as info:
        loads_netlist(XLOOP)
    assert "<string>:8:" in str(info.value) or "<string>:10:" in str(info.value)


def test_unknown_output_is_rejected_at_load_with_its_line():
    text = """regshock: 1
elements:
  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: c1, type: damper, nodes: [x, ground], c: 2}
outputs: [x, c1.power, c2.power]
"""
    with pytest.raises(rn.NetlistError) as exc:
        rn.loads_netlist(text)
    assert "c2.power" in str(exc.value) and "<string>:5" in str(exc.value)


def test_unknown_switch_or_state_in_a_mode_is_a_typed_error():
    net = rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network
    with pytest.raises(rn.ParameterError, match="has no state 'of'; its states are on, off"):
        rn.state_equations(net, {"rectifier.forward": "of"})
    with pytest.raises(rn.ParameterError, match="no switch 'rect'"):
        rn.state_equations(net, {"rect": "on"})


@pytest.mark.parametrize("value", ["1e-320", "1e-200", "1e200"])
def test_an_element_value_beyond_double_precision_is_refused_by_name(value):
    """R = 1e-320 passed the '> 0' check (a subnormal) and surfaced as numpy warnings and 'the
    network equations are singular in this mode ;'. A nonzero value must lie within
    1e-150 .. 1e150 SI, where products of element values stay in double precision."""
    from regshock_net import ParameterError, loads_netlist
    text = ("regshock: 1\nname: rc\nelements:\n"
            "  - {name: s, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}\n"
            f"  - {{name: r1, type: resistor, nodes: [a, b], R: {value}}}\n"
            "  - {name: c1, type: capacitor, nodes: [b, ground], C: 1}\n")
    with pytest.raises(ParameterError, match=r":5: element .r1.: parameter R = .* outside the magnitudes"):
        loads_netlist(text)


def test_parameters_may_use_each_other_in_any_order_but_not_in_a_cycle():
    """{R2: 2*R1, R1: 3 ohm} used to fail with "undefined name 'R1'; define it under
    parameters:" though R1 is defined one line later."""
    from regshock_net import loads_netlist
    body = ("elements:\n  - {name: s, type: current_source, nodes: [x, ground], waveform: {shape: constant, value: 1}}\n"
            "  - {name: r, type: resistor, nodes: [x, ground], R: R2}\n")
    nl = loads_netlist("regshock: 1\nname: fwd\nparameters: {R2: 2*R1, R1: 3 ohm}\n" + body)
    assert nl.parameters == {"R2": 6.0, "R1": 3.0}
    with pytest.raises(NetlistError, match=r":3: parameters R1 and R2 are defined through each other"):
        loads_netlist("regshock: 1\nname: cyc\nparameters: {R2: 2*R1, R1: R2/2}\n" + body)
    with pytest.raises(NetlistError, match="undefined name 'R3'"):
        loads_netlist("regshock: 1\nname: missing\nparameters: {R2: 2*R3, R1: 3 ohm}\n" + body)


@pytest.mark.parametrize("field, text, hint", [("R", "1k", "write 1e3 or '1 kohm'"), ("R", "2m", "write 2e-3 or '2 mohm'"),
                                               ("C", "10u", "write 10e-6 or '10 uF'")])
def test_a_spice_multiplier_is_named_as_such(field, text, hint):
    """'1k' is read as 1 times the Boltzmann constant and '2m' as 2 metres; the dimension error
    now says that a SPICE multiplier is not a unit here and what to write."""
    from regshock_net import loads_netlist
    kind = {"R": "resistor", "C": "capacitor"}[field]
    netlist = ("regshock: 1\nname: sp\nelements:\n"
               "  - {name: s, type: current_source, nodes: [x, ground], waveform: {shape: constant, value: 1}}\n"
               f"  - {{name: e, type: {kind}, nodes: [x, ground], {field}: {text}}}\n")
    with pytest.raises(ParameterError, match=f"not a SPICE multiplier: {hint}"):
        loads_netlist(netlist)


def test_python_api_times_and_periods_are_checked_first():
    """simulate(t_end=nan) said 'average_from = 0.0 must lie in [0, t_end = nan)', and
    steady_state(periods=0) 't_end must be a time from 1e-09 s ...'."""
    net = load_netlist(MODELS / "rectifier_bridge.yaml").network
    for bad in (float("nan"), -1.0, 0.0):
        with pytest.raises(rn.SimulationError, match="t_end must be a time from 1e-09 s"):
            rn.simulate(net, bad)
    with pytest.raises(rn.AnalysisError, match="periods must be a whole number from 1"):
        rn.steady_state(net, periods=0)
