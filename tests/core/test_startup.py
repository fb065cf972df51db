"""Start-up of `regshock check` and `simulate`: what they import, and the two things that
replace a heavy import keep its behaviour.

- connectivity (core.network: DisjointSets, connected_components, the across-source forest)
  against networkx, the library it replaced, on random graphs: the same components in the
  same order, the same loop;
- coherent SI units read without pint (core.units._coherent) against pint itself, the
  authority: every symbol and thousands of generated unit expressions give the same SI factor
  (exactly 1), dimension and angle flag, and whatever pint refuses is left to pint;
- Dimension follows pint's dimensionality arithmetic and compares equal to it.
"""
from __future__ import annotations

import os
import pathlib
import random
import subprocess
import sys

import networkx as nx
import pytest

from regshock_net.core.elements import Branch, Kind
from regshock_net.core.errors import TopologyError
from regshock_net.core.network import DisjointSets, _Forest, check_topology, connected_components
from regshock_net.core.units import _COHERENT, Dimension, _coherent, registry

from helpers import ROOT


def _loaded_after(argv: list[str]) -> set[str]:
    code = ("import sys; from regshock_net.cli import main; rc = main(%r); "
            "print(rc, sorted(m for m in ('networkx', 'pint', 'scipy.optimize', 'scipy.special', 'matplotlib', 'dask') "
            "if m in sys.modules))" % (argv,))
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env=env).stdout.strip().splitlines()[-1]
    rc, _, mods = out.partition(" ")
    assert rc == "0", out
    return set(eval(mods))          # noqa: S307  (our own print of a list of names)


def test_check_loads_neither_networkx_nor_pint_for_coherent_si_units():
    assert _loaded_after(["check", "models/mmr_rig_velocity.yaml"]) == set()


def test_pint_still_reads_prefixed_units():
    """models/quarter_car_2dof.yaml gives '240 kg' (coherent) and '16 kN/m', '10 mm' (pint's)."""
    assert _loaded_after(["check", "models/quarter_car_2dof.yaml"]) == {"pint"}


# --- connectivity against networkx ----------------------------------------------------------------

def _random_graph(rng: random.Random):
    nodes = [f"n{i}" for i in range(rng.randint(1, 12))]
    extra = [f"x{i}" for i in range(rng.randint(0, 3))]           # edge ends not listed as nodes
    pool = nodes + extra
    edges = [(rng.choice(pool), rng.choice(pool)) for _ in range(rng.randint(0, 14))]
    return nodes, edges


def test_connected_components_match_networkx_in_content_and_order():
    rng = random.Random(2)
    for _ in range(500):
        nodes, edges = _random_graph(rng)
        g = nx.Graph()
        g.add_nodes_from(nodes)
        g.add_edges_from(edges)
        assert connected_components(nodes, edges) == list(nx.connected_components(g))
        sets = DisjointSets(nodes)
        for a, b in edges:
            sets.union(a, b)
        for a in g.nodes:
            for b in g.nodes:
                assert sets.connected(a, b) == nx.has_path(g, a, b)
        assert not sets.connected("n0", "nowhere")


def test_forest_path_is_the_tree_path_of_networkx():
    rng = random.Random(3)
    for _ in range(300):
        forest, g = _Forest(), nx.Graph()
        for k in range(rng.randint(1, 15)):
            a, b = f"n{rng.randint(0, 9)}", f"n{rng.randint(0, 9)}"
            path = forest.path(a, b)
            if g.has_node(a) and g.has_node(b) and nx.has_path(g, a, b):
                want = nx.shortest_path(g, a, b)
                assert path == [g.edges[u, v]["k"] for u, v in zip(want, want[1:])]
            else:
                assert path is None
                forest.add_edge(a, b, k)
                g.add_edge(a, b, k=k)


def test_topology_errors_name_the_same_elements():
    b = lambda name, a, c, kind: Branch(name, name, a, c, kind)          # noqa: E731
    cases = [
        ([b("s1", "x", "y", Kind.CONDUCTANCE), b("s2", "y", "ground", Kind.FLOW_STORE),
          b("lone", "p", "q", Kind.CONDUCTANCE)], r"nodes \['p', 'q'\] have no path to ground \(through 'lone'\)"),
        ([b("m", "x", "ground", Kind.ACROSS_STORE), b("f", "z", "x", Kind.FLOW_SOURCE),
          b("f2", "z", "ground", Kind.FLOW_SOURCE)], r"cut-set of through sources: node\(s\) \['z'\].*'f', 'f2'"),
        ([b("v1", "a", "ground", Kind.ACROSS_SOURCE), b("v2", "b", "a", Kind.ACROSS_SOURCE),
          b("r", "b", "c", Kind.CONDUCTANCE), b("v3", "c", "b", Kind.ACROSS_SOURCE),
          b("v4", "ground", "b", Kind.ACROSS_SOURCE)], r"loop of across sources 'v1', 'v2', 'v4'"),
    ]
    for branches, message in cases:
        with pytest.raises(TopologyError, match=message):
            check_topology(branches, [])


# --- coherent SI units against pint -----------------------------------------------------------------

def _pint(text: str):
    """(SI factor, dimensionality, angle flag) of a unit text by pint, or None if pint refuses it."""
    reg = registry()
    try:
        units = reg.parse_units(text)
        base = reg.Quantity(1.0, units).to_base_units()
    except Exception:
        return None
    return float(base.magnitude), units.dimensionality, "radian" in base._units


def _assert_agrees(text: str) -> bool:
    mine, ref = _coherent(text), _pint(text)
    if mine is None:
        return False
    assert ref is not None, f"pint refuses {text!r}, which is read as coherent SI"
    factor, dims, angle = ref
    assert factor == 1.0, text
    assert mine[0] == dims and dims == mine[0], (text, mine, dims)
    assert (mine[1] != 0) == angle, text
    return True


def test_every_coherent_symbol_is_pints():
    for symbol in _COHERENT:
        assert _assert_agrees(symbol), symbol
    assert _coherent("g") is None and _coherent("mm") is None and _coherent("kN/m") is None      # prefixes: pint's


def test_generated_unit_expressions_agree_with_pint():
    """Products, quotients, powers (^ and **, signed), '1/...', spaces around operators: every
    text read here is read the same by pint; some of every form are read here."""
    rng = random.Random(4)
    symbols = list(_COHERENT)
    read = 0
    for _ in range(4000):
        text = "1/" if rng.random() < 0.1 else ""
        for i in range(rng.randint(1, 5)):
            term = rng.choice(symbols)
            power = rng.choice([None, None, 2, 3, -1, -2, 0, "+2", "02", 12])
            if power is not None:
                term += rng.choice(["^", "**", " ^ ", "** "]) + str(power)
            if i:
                term = rng.choice(["*", "/", " * ", " /", "/ ", " "]) + term
            text += term
        read += _assert_agrees(text)
    assert read > 1000
    for text in ("N*m*s/rad", "kg*m^2", "rad/s", "1/s", "m/s**2", "V*s/rad", "N/m/s", "ohm"):
        assert _assert_agrees(text), text
    for text in ("m^0", "s^(1)", "N m", "m^2.5", "1 / s", "mm", "rpm", "deg", "degC", "N*", "", "m/"):
        assert _coherent(text) is None, text                  # left to pint, with its errors


def test_dimension_follows_pints_arithmetic():
    reg = registry()
    dl, dt = reg.parse_units("m").dimensionality, reg.parse_units("s").dimensionality
    length, time = Dimension(dl), Dimension(dt)
    assert length == dl and dl == length and hash(length) == hash(Dimension({"[length]": 1}))
    assert length * time ** -1 == dl * dt ** -1 == Dimension({"[length]": 1, "[time]": -1})
    assert length * length ** -1 == dl * dl ** -1 == Dimension()                  # a product drops zeros
    assert (length ** 0 == dl ** 0) and length ** 0 != Dimension()              # a power keeps them
    assert (length ** 1.5)["[length]"] == 1.5 and Dimension() != time
    assert str(Dimension({"[mass]": 1, "[time]": -2})) == "[mass]/[time]**2"
