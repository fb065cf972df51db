"""The Modelica text of `io.export_modelica` (issue 24 item 3).

Structural: every element kind but the contacts maps to a Modelica Standard Library 4 component
(or the inerters and elastic contacts defined in the file), rigid contacts are refused by name,
the contact models' law, read from the text, gives the engine's contact flows, and the text is well
formed: brackets and quotes balance, every `model X` has its `end X;`, every component
declared is connected, every connect joins declared components through connectors their class
has (the MSL 4.0.0 connector names, read from its source when this test was written).
Simulation: where OpenModelica's `omc` is on PATH, the exported model of a shipped netlist is
simulated and its window energies compared with the engine's; skipped with the reason otherwise.
"""
from __future__ import annotations

import math
import re
import shutil
import subprocess

import numpy as np
import pytest

from helpers import MODELS, NETLISTS
import regshock_net.components  # noqa: F401  (registers every element type)
from regshock_net.analyses.results import simulate
from regshock_net.core.elements import REGISTRY
from regshock_net.core.errors import ParameterError
from regshock_net.io.export_common import export_view
from regshock_net.io.export_modelica import ident, modelica_model
from regshock_net.io.netlist import load_netlist, loads_netlist

EVERY = NETLISTS / "export" / "every_element.yaml"
CONTACTS_NET = NETLISTS / "export" / "contacts.yaml"
CONTACTS = {"end_stop", "rotational_end_stop", "backlash", "rotational_backlash", "tyre_contact"}
MACROS = {"mmr": "mmr_rig_torque", "bridge_rectifier": "rectifier_bridge", "dc_generator": "prototype_rig"}
# connectors of the MSL 4.0.0 classes (and the file's inerters) the exporter may use
CONNECTORS = {
    "Damper": {"flange_a", "flange_b"}, "Spring": {"flange_a", "flange_b"}, "Mass": {"flange_a", "flange_b"},
    "Inertia": {"flange_a", "flange_b"}, "Inerter": {"flange_a", "flange_b"},
    "RotationalInerter": {"flange_a", "flange_b"}, "Resistor": {"p", "n"}, "Capacitor": {"p", "n"},
    "Inductor": {"p", "n"}, "SignalVoltage": {"p", "n", "v"}, "SignalCurrent": {"p", "n", "i"},
    "Speed": {"flange", "support", "v_ref", "w_ref"}, "Position": {"flange", "support", "s_ref", "phi_ref"},
    "Force": {"flange", "support", "f"}, "Torque": {"flange", "support", "tau"},
    "IdealGear": {"flange_a", "flange_b", "support"},
    "IdealGearR2T": {"flangeR", "flangeT", "supportR", "supportT"},
    "RotationalEMF": {"flange", "support", "p", "n"}, "TranslationalEMF": {"flange", "support", "p", "n"},
    "OneWayClutch": {"flange_a", "flange_b", "f_normalized"}, "IdealDiode": {"p", "n"},
    "Brake": {"flange_a", "flange_b", "support", "f_normalized"}, "Fixed": {"flange"}, "Ground": {"p"},
    "RealExpression": {"y"}, "TimeTable": {"y"}, "Constant": {"y"},
    "Contact": {"flange_a", "flange_b"}, "RotationalContact": {"flange_a", "flange_b"},
}
DECLARATION = re.compile(r'^  ((?!Modelica\.Units\.)(?:Modelica\.[\w.]+)|Inerter|RotationalInerter|Contact|RotationalContact) (\w+)(\(.*\))?(?: "[^"]*")?;$', re.M)
CONNECT = re.compile(r"connect\((\w+)\.(\w+), (\w+)\.(\w+)\);")


def check_well_formed(text: str) -> dict[str, str]:
    """Assert the text is well formed; return its components {instance: class}."""
    body = re.sub(r'"[^"]*"', '""', text)            # strings out (each must close on its line)
    assert body.count('"') % 2 == 0
    code = re.sub(r"//.*", "", body)
    for a, b in ("()", "[]", "{}"):
        assert code.count(a) == code.count(b), f"unbalanced {a}{b}"
    opened = re.findall(r"^\s*model (\w+)", code, re.M)
    closed = re.findall(r"^\s*end (\w+);", code, re.M)
    assert sorted(opened) == sorted(closed) and len(opened) >= 1
    comps = {m.group(2): m.group(1).rsplit(".", 1)[-1] for m in DECLARATION.finditer(text)}
    assert len(comps) == len(DECLARATION.findall(text)), "an instance is declared twice"
    joined: set[str] = set()
    for a, pa, b, pb in CONNECT.findall(text):
        for inst, pin in ((a, pa), (b, pb)):
            assert inst in comps, f"connect names {inst}, which is not declared"
            assert pin in CONNECTORS[comps[inst]], f"{comps[inst]} has no connector {pin}"
            joined.add(inst)
    assert set(comps) == joined, f"not connected: {set(comps) - joined}"
    return comps


def test_every_element_kind_maps_and_the_text_is_well_formed():
    view = export_view(load_netlist(EVERY))
    text = modelica_model(view, str(EVERY))
    comps = check_well_formed(text)
    kinds = {p.type_name for p in view.parts}
    primitives = set(REGISTRY) - CONTACTS - set(MACROS)      # contacts: contacts.yaml
    assert kinds == primitives, f"every_element.yaml misses {primitives - kinds}"
    assert {ident(p.name) for p in view.parts} <= set(comps)
    for p in view.parts:                              # each part has its power and window energy
        assert f"P_{ident(p.name)} = " in text and f"der(E_{ident(p.name)})" in text
    assert "model Inerter" in text and "OneWayClutch clutch" in text and "IdealDiode rd(" in text


@pytest.mark.parametrize("macro, model", sorted(MACROS.items()))
def test_shipped_models_with_each_macro_are_well_formed(macro, model):
    path = MODELS / f"{model}.yaml"
    assert f"type: {macro}," in path.read_text()
    view = export_view(load_netlist(path))
    assert view.macros
    check_well_formed(modelica_model(view))


def test_a_rigid_contact_is_refused_by_name():
    net = loads_netlist("""
regshock: 1
name: stop
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: body, type: mass, nodes: [x], m: 1}
  - {name: bump, type: end_stop, nodes: [x, ground], gap: 1 cm, restitution: 0.3}
analyses: [{type: transient, t_end: 1}]
""")
    with pytest.raises(ParameterError, match=r"bump \(end_stop, rigid: restitution\).*no Modelica") as err:
        modelica_model(export_view(net))
    assert err.value.element == "bump"


def contact_law(text: str, domain_force: str):
    """The flange force of a contact model, read from the exported text, as a Python function of
    its modifiers and (x, v)."""
    model = "RotationalContact" if domain_force == "tau" else "Contact"
    body = re.search(rf"model {model} .*?equation(.*?)end {model};", text, re.S).group(1)
    expr = re.search(rf"^\s*{domain_force} = (.*?);", body, re.S | re.M).group(1)
    expr = re.sub(r"\(if (.+?) then (.+?) else 0\)", r"((\2) if (\1) else 0)", " ".join(expr.split()))
    return lambda **names: eval(expr, {"max": max}, names)      # the test's own text, not user input


def test_contact_models_give_the_engines_contact_flows():
    """Along the engine's run of contacts.yaml (each contact opens and closes), the law the file
    writes, at the engine's x = x_a - x_b and v = v_a - v_b, is minus the engine's flow a -> b."""
    view = export_view(load_netlist(CONTACTS_NET))
    text = modelica_model(view)
    check_well_formed(text)
    laws = {"f": contact_law(text, "f"), "tau": contact_law(text, "tau")}
    result = simulate(view.model, 0.45, points=2)
    times = np.linspace(0, 0.45, 301)
    for p in view.parts:
        if p.type_name not in CONTACTS:
            continue
        decl = re.search(rf"^  (\w+) {p.name}\((.*)\);$", text, re.M)
        mods = {k: float(v) for k, v in re.findall(r"(\w+)=([-+0-9.eE]+)", decl.group(2))}
        mods.setdefault("lower", -math.inf)
        mods.setdefault("preload", 0.0)
        a, b = p.nodes
        names = [f"{n}.x" for n in (a, b) if n != "ground"] + [f"{p.name}.across", f"{p.name}.flow"]
        series = result.trajectory.series(names, times)
        x = (series[f"{a}.x"] if a != "ground" else 0) - (series[f"{b}.x"] if b != "ground" else 0)
        force = laws["tau" if decl.group(1) == "RotationalContact" else "f"]
        got = np.array([force(x=xi, v=vi, **mods) for xi, vi in zip(np.broadcast_to(x, times.shape),
                                                                    series[f"{p.name}.across"])])
        flow = series[f"{p.name}.flow"]
        assert np.ptp(flow) > 0, p.name                                # it acts
        assert np.allclose(-got, flow, rtol=1e-9, atol=1e-9 * np.max(np.abs(flow))), p.name


OMC = shutil.which("omc")


@pytest.mark.skipif(OMC is None, reason="no Modelica tool installed (OpenModelica's omc is not on PATH)")
def test_openmodelica_window_energies_match_the_engine(tmp_path):
    path = MODELS / "mmr_rig_torque_linear.yaml"
    view = export_view(load_netlist(path), 0.3, 0.2)
    mo = tmp_path / "Model.mo"
    mo.write_text(modelica_model(view))
    name = ident(view.name)
    names = [ident(p.name) for p in view.parts]
    script = tmp_path / "run.mos"
    script.write_text(f'loadModel(Modelica, {{"4.0.0"}}); loadFile("{mo}");\n'
                      f'simulate({name}, tolerance=1e-10, numberOfIntervals=3000);\n'
                      + "".join(f'val(E_{n}, 0.3, "{name}_res.mat");\n' for n in names))
    out = subprocess.run([OMC, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=600).stdout
    values = [float(x) for x in re.findall(r"^([-+0-9.eE]+)$", out, re.M)][-len(names):]
    result = simulate(view.model, 0.3, average_from=0.2, points=2)
    expected = [result.element_energies()[p.name] for p in view.parts]
    scale = max(abs(e) for e in expected)
    assert max(abs(v - e) for v, e in zip(values, expected)) <= 1e-4 * scale
