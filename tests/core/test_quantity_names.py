"""One parser for quantity and metric names (issue 19 item 5, core.quantities): every form
resolves; the macro-scope readings of '.' resolve against the network's own names, the longest
subject first (a node `m.x` before the displacement of node `m`); an unknown name is a typed
error naming what exists; and each kind of caller (`outputs:`, `sweep --metric`, `transfer
--output`, a Result accessor) reads macro-scoped names the same way."""
from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.core.errors import AnalysisError, NetlistError
from regshock_net.core.quantities import (STATISTICS, SUFFIXES, Quantity, QuantityError, parse_quantity_name,
                                          resolve_quantity, split_metric_name)

from helpers import ROOT, csv_rows  # noqa: E402

# node `m` at the top and a macro `m` whose inner node `x` is `m.x`, whose inner element is named
# `flow` (`m.flow`) and which holds a two-port (`m.screw.port1`, `m.screw.port2`)
SCOPED = """\
regshock: 1
name: scoped-names
parameters:
  c_d: 10 N*s/m
subcircuits:
  cell:
    ports: [p, q]
    elements:
      - {name: flow, type: damper, nodes: [p, x], c: 2}
      - {name: k, type: spring, nodes: [x, q], k: 50}
      - {name: screw, type: lead_screw, nodes: [x, q, w, ground], l: 0.01}
      - {name: J, type: inertia, nodes: [w], J: 1e-4}
      - {name: c, type: rotational_damper, nodes: [w, ground], c: 1e-3}
elements:
  - {name: src, type: velocity_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 0.1, frequency: 1}}
  - {name: d0, type: damper, nodes: [a, m], c: c_d}
  - {name: body, type: mass, nodes: [m], m: 1}
  - {name: m, type: cell, nodes: [a, ground]}
outputs: [OUTPUTS]
analyses:
  - {type: transient, t_end: 2}
"""
OUTPUTS = "m.x, m.x.x, m.flow.flow, m.flow.across, m.screw.port1.flow, m.screw.port2.across, m.power, m, a, m.J.stored"


@pytest.fixture(scope="module")
def scoped(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("names") / "scoped.yaml"
    path.write_text(SCOPED.replace("OUTPUTS", OUTPUTS))
    return path


@pytest.fixture(scope="module")
def result(scoped):
    return rn.simulate(rn.load_netlist(scoped).network, 2.0)


def _cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "regshock_net", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


# --- the grammar -------------------------------------------------------------------------------

NODES = {"a", "body", "m", "m.x"}
ELEMENTS = {"load", "screw", "m.flow", "m.screw", "rect.forward", "m"}


@pytest.mark.parametrize("text, expected", [
    ("body", Quantity("body")),
    ("body.x", Quantity("body", "x")),
    ("load.flow", Quantity("load", "flow", "load")),
    ("load.across", Quantity("load", "across", "load")),
    ("load.power", Quantity("load", "power", "load")),
    ("load.stored", Quantity("load", "stored", "load")),
    ("m.power", Quantity("m", "power", "m")),                       # a macro's total
    ("rect.forward.flow", Quantity("rect.forward", "flow", "rect.forward")),
    ("screw.port1.flow", Quantity("screw.port1", "flow", "screw")),
    ("screw.port2.across", Quantity("screw.port2", "across", "screw")),
    ("m.screw.port1.flow", Quantity("m.screw.port1", "flow", "m.screw")),
])
def test_each_form_resolves(text, expected):
    q = resolve_quantity(text, NODES, ELEMENTS)
    assert q == expected and q.name == text


def test_the_longest_scoped_subject_is_read_first():
    assert resolve_quantity("m.x", NODES, ELEMENTS) == Quantity("m.x")          # the node m.x ...
    assert resolve_quantity("m.x.x", NODES, ELEMENTS) == Quantity("m.x", "x")   # ... and its displacement
    assert resolve_quantity("m.x", {"m"}, ELEMENTS) == Quantity("m", "x")       # no node m.x: m's displacement
    assert resolve_quantity("m.flow.flow", NODES, ELEMENTS).subject == "m.flow"   # an element named flow
    assert resolve_quantity("m.flow", NODES, ELEMENTS - {"m"}) is None              # a macro has no flow


def test_branch_names_and_limited_suffixes():
    q = resolve_quantity("g.port1.across", (), branches={"g.port1", "g.port2"}, whats=("flow", "across"))
    assert q == Quantity("g.port1", "across") and q.kind == "branch"
    assert resolve_quantity("screw.port3.flow", NODES, ELEMENTS) is None
    assert resolve_quantity("screw.flow.port1", NODES, ELEMENTS) is None
    assert resolve_quantity("load.power", NODES, ELEMENTS, whats=("flow", "across")) is None
    assert resolve_quantity("body.a", NODES, whats=("a", "acceleration")) == Quantity("body", "a")
    assert resolve_quantity("body.v", NODES, whats=("flow",)) == Quantity("body")    # NODE.v is NODE, always
    assert resolve_quantity("m.x.v", NODES) == Quantity("m.x")                      # the node 'm.x', longest first


def test_an_unknown_name_is_a_typed_error_naming_what_exists():
    with pytest.raises(QuantityError) as exc:
        parse_quantity_name("bdy.x", NODES, ELEMENTS)
    message = str(exc.value)
    assert isinstance(exc.value, AnalysisError) and "\n" not in message
    assert message.startswith("no quantity 'bdy.x': use NODE (NODE.v), NODE.x, ELEMENT.flow")
    assert "nodes: a, body, m, m.x" in message and "elements: load, m, m.flow, m.screw" in message


def test_one_table_of_suffixes_and_statistics():
    assert set(SUFFIXES) == {"v", "x", "a", "acceleration", "flow", "across", "power", "stored"}
    from regshock_net.analyses.comfort import COMFORT_METRICS
    from regshock_net.analyses.metrics import ELEMENT_STATS, QUANTITY_STATS, SWITCH_STATS, contact_metrics_table
    assert ELEMENT_STATS == ("mean_power", "energy") and SWITCH_STATS == ("on_fraction", "events")
    assert QUANTITY_STATS == ("mean", "rms", "peak", "min", "max")
    assert set(STATISTICS) == (set(ELEMENT_STATS + SWITCH_STATS + QUANTITY_STATS) | set(COMFORT_METRICS)
                               | set(contact_metrics_table()))
    m = split_metric_name("rectifier.forward.on_fraction")
    assert (m.subject, m.stat) == ("rectifier.forward", "on_fraction")
    assert split_metric_name("m.x.rms").subject == "m.x" and split_metric_name("load.power") is None


# --- the model's readings ------------------------------------------------------------------------

def test_metric_names_are_checked_with_the_same_grammar(scoped):
    from regshock_net.analyses.metrics import check_metrics
    from regshock_net.sim.model import Model
    model = Model(rn.load_netlist(scoped).network)
    check_metrics(model, ["m.mean_power", "m.flow.energy", "m.x.rms", "m.x.x.mean", "m.flow.flow.peak",
                          "m.screw.port1.flow.rms", "m.x.wk_rms"])
    for bad in ("m.screw.port3.flow.rms", "m.flow.rms", "m.screw.rms.flow"):
        with pytest.raises(AnalysisError, match=f"unknown metric '{bad}'"):
            check_metrics(model, [bad])


def test_plot_labels_follow_the_parser(result):
    from regshock_net.io.quantity_units import quantity_unit as _label
    model = result.model
    assert _label(model, "m.x") == ("velocity", "m/s")
    assert _label(model, "m.x.x") == ("displacement", "m")
    assert _label(model, "m.screw.port1.flow") == ("force", "N")
    assert _label(model, "m.flow.flow") == ("force", "N")
    assert _label(model, "m.power") == ("power", "W")
    assert _label(model, "m.x.a") == ("acceleration", "m/s^2")
    assert _label(model, "t") == ("time", "s")


# --- each caller, end to end, with macro-scoped names ------------------------------------------------

def test_result_accessors_read_scoped_names(result):
    t = np.linspace(0.5, 2.0, 7)
    s = result.series(["m.x", "a", "m.flow.across", "m.screw.port1.flow", "m.screw.port2.flow"], t)
    assert np.allclose(s["m.x"], s["a"] - s["m.flow.across"], rtol=0, atol=1e-14)   # the inner node's velocity
    assert np.allclose(s["m.screw.port1.flow"], -(2 * np.pi / 0.01) * s["m.screw.port2.flow"], rtol=1e-9, atol=0)
    dense = np.linspace(0.0, 2.0, 20001)
    v = result.series(["m.x"], dense)["m.x"]
    assert result.rms("m.x") == pytest.approx(np.sqrt(np.trapezoid(v ** 2, dense) / 2.0), rel=1e-6)
    assert result.mean_power("m") == pytest.approx(sum(result.mean_power(f"m.{e}") for e in
                                                       ("flow", "k", "screw", "J", "c")), rel=1e-12)
    with pytest.raises(AnalysisError, match="m.screw.flow"):
        result.series(["m.screw.flow"])


def test_outputs_list_in_a_netlist(scoped, tmp_path):
    nl = rn.load_netlist(scoped)
    assert nl.outputs == [o.strip() for o in OUTPUTS.split(",")]
    out = _cli("simulate", scoped, "--out", tmp_path / "o.csv")
    assert out.returncode == 0, out.stderr
    rows = csv_rows((tmp_path / "o.csv").read_text())
    assert list(rows[0]) == ["t"] + nl.outputs
    last = rows[-1]
    assert float(last["m.x"]) == pytest.approx(float(last["a"]) - float(last["m.flow.across"]), abs=1e-12)
    bad = tmp_path / "bad.yaml"
    bad.write_text(SCOPED.replace("OUTPUTS", "m.screw.port3.flow"))
    with pytest.raises(NetlistError, match="output 'm.screw.port3.flow' names no quantity"):
        rn.load_netlist(bad)


def test_transfer_output_reads_the_scoped_node(scoped):
    net = rn.load_netlist(scoped).network
    f = np.array([0.3, 1.0, 3.0])
    inner = rn.transfer(net, "src", "m.x").evaluate(f)
    assert np.allclose(inner, 1 - rn.transfer(net, "src", "m.flow.across").evaluate(f), rtol=1e-12)
    shaft = rn.transfer(net, "src", "m.x.x").evaluate(f)
    assert np.allclose(shaft, inner / (2j * np.pi * f), rtol=1e-12)
    out = _cli("transfer", scoped, "--input", "src", "--output", "m.screw.port1.flow", "--at", "1", "--json")
    assert out.returncode == 0, out.stderr
    out = _cli("transfer", scoped, "--input", "src", "--output", "m.screw.flow")
    assert out.returncode == 1 and "'m.screw' has several branches" in out.stderr


def test_sweep_metric_reads_scoped_names(scoped, result):
    metrics = ["m.mean_power", "m.x.rms", "m.flow.flow.peak"]
    out = _cli("sweep", scoped, "--grid", "c_d=10", *[a for m in metrics for a in ("--metric", m)],
               "--workers", "1")
    assert out.returncode == 0, out.stderr
    (row,) = list(csv.DictReader(out.stdout.splitlines()))
    assert row["status"] == "ok"
    assert float(row["m.mean_power"]) == pytest.approx(result.mean_power("m"), rel=1e-12)
    assert float(row["m.x.rms"]) == pytest.approx(result.rms("m.x"), rel=1e-12)
    out = _cli("sweep", scoped, "--grid", "c_d=10", "--metric", "m.screw.port3.flow.rms", "--workers", "1")
    assert out.returncode == 1 and "unknown metric 'm.screw.port3.flow.rms'" in out.stderr
