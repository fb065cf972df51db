"""Hypothesis strategies for random passive linear networks in the reference dict form.

Uniqueness of the damped steady state is guaranteed by construction: every non-ground node
has a damper (resistor) to ground, so Re(Y) of the nodal admittance matrix is positive
definite; across sources never form a loop (no two on the same node pair, and at most two
sources in all) and no cut-set is made only of through sources (every node has a damper).
With the lead-screw variant the rotational node carries an inertia and a rotational damper
to ground, which keeps the reflected admittance damped as well.
"""
from __future__ import annotations

from hypothesis import strategies as st

_DOMAINS = {
    # passive types (grounding damper first), through source, across source
    "translational": (("damper", "c"), (("spring", "k"), ("damper", "c"), ("inerter", "b"),
                                        ("mass", "m")), "force_source", "velocity_source"),
    "electrical": (("resistor", "R"), (("resistor", "R"), ("capacitor", "C"),
                                       ("inductor", "L")), "current_source", "voltage_source"),
}


def log_uniform(lo: float, hi: float):
    return st.floats(0.0, 1.0).map(lambda u: lo * (hi / lo) ** u)


@st.composite
def sine_waveforms(draw):
    freq = log_uniform(0.2, 5.0)
    amp = log_uniform(0.1, 10.0)
    phase = st.floats(-3.14, 3.14)
    kind = draw(st.sampled_from(["sine", "cosine", "multisine"]))
    if kind != "multisine":
        return {"shape": kind, "amplitude": draw(amp), "frequency": draw(freq),
                "phase": draw(phase)}
    n = draw(st.integers(2, 3))
    return {"shape": "multisine", "components": [
        {"amplitude": draw(amp), "frequency": draw(freq), "phase": draw(phase)}
        for _ in range(n)]}


@st.composite
def linear_netlists(draw, domain: str | None = None, lead_screw: bool | None = None):
    """A random connected passive linear network with one or two sinusoidal sources.

    domain: 'translational' or 'electrical' (drawn if None); lead_screw: add a lead screw
    from a translational node to a rotational node with an inertia and a rotational damper
    (drawn if None; only for the translational domain).
    """
    if domain is None:
        domain = draw(st.sampled_from(sorted(_DOMAINS)))
    ground_el, passive, through, across = _DOMAINS[domain]
    n_nodes = draw(st.integers(2, 6))
    nodes = [f"n{i}" for i in range(n_nodes)]
    terminals = nodes + ["ground"]
    value = log_uniform(0.1, 100.0)
    elements = []

    def add(typ, ns, **kw):
        elements.append({"name": f"e{len(elements)}_{typ}", "type": typ, "nodes": ns, **kw})

    for n in nodes:  # damping of every node to ground
        add(ground_el[0], [n, "ground"], **{ground_el[1]: draw(value)})
    # a chain ties the nodes together so the network is one connected piece
    for i in range(1, n_nodes):
        j = draw(st.integers(0, i - 1))
        typ, key = draw(st.sampled_from(passive))
        add(typ, [nodes[i]] if typ == "mass" else [nodes[i], nodes[j]], **{key: draw(value)})
    for _ in range(draw(st.integers(0, max(0, 10 - len(elements))))):
        typ, key = draw(st.sampled_from(passive))
        if typ == "mass":
            ns = [draw(st.sampled_from(nodes))]
        else:
            a = draw(st.sampled_from(terminals))
            b = draw(st.sampled_from([t for t in terminals if t != a]))
            ns = [a, b]
        add(typ, ns, **{key: draw(value)})

    pairs = set()
    for _ in range(draw(st.integers(1, 2))):
        typ = draw(st.sampled_from([through, across]))
        a = draw(st.sampled_from(nodes))
        b = draw(st.sampled_from([t for t in terminals if t != a]))
        if typ == across:
            if frozenset((a, b)) in pairs:  # would close a loop of across sources
                typ = through
            else:
                pairs.add(frozenset((a, b)))
        add(typ, [a, b], waveform=draw(sine_waveforms()))

    if domain == "translational" and (lead_screw if lead_screw is not None
                                      else draw(st.booleans())):
        x = draw(st.sampled_from(nodes))
        add("lead_screw", [x, "ground", "w", "ground"], l=draw(log_uniform(0.005, 0.1)))
        add("inertia", ["w"], J=draw(log_uniform(1e-4, 1e-1)))
        add("rotational_damper", ["w", "ground"], c=draw(log_uniform(1e-4, 1e-1)))
    return {"elements": elements}
