"""A mode's impulse balance at a jump, A [potentials after, impulses] = rhs (``Model._jump_system``):
impulse KCL at every node, P = C (u+ - u-) for across stores, the across sources' values and
the transformer ratios.

What depends only on the mode's structure (the rows' labels, the KCL and across-source rows,
which stores and sources feed the right-hand side, the states' rows) is a ``JumpTemplate``,
built once per mode system and kept in the network's cache (``NetworkCache.jump_templates``),
so a sweep's points fill in only the store rates, the sources' scales and the transformer
ratios and take the pseudo-inverse.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..core.laws import incidence, stored
from .numeric_mode import equilibrated_pinv


@dataclass
class JumpSystem:
    """A mode's impulse balance at a jump, with numbers bound."""
    size: int                    # equations
    solve: np.ndarray            # pseudo-inverse of the balance matrix
    store_terms: list            # (equation, store branch, factor of its value before)
    source_terms: list           # (equation, exosystem row giving the source's value)
    states: list                 # per state: (row of its across over the solution, None) or (None, store)
    impulses: list               # (across source, index of its impulse in the solution)
    A: np.ndarray                # the balance matrix
    across_rows: dict            # across source -> its equation u+ = s (an impact sets s)


@dataclass
class JumpTemplate:
    """The structure of one mode system's jump balance: every row but the transformers' over
    the unknowns [potentials, impulses] with the store rates left out (`base`), and what the
    values add."""
    nodes: int                   # the network's nodes (their potentials come first)
    width: int                   # unknowns: the nodes' potentials, then the impulse branches' P
    col: dict                    # ("e", node) | ("P", branch) -> column
    base: np.ndarray             # (rows, width): KCL, the stores' flow parts, the across sources
    store_rows: list             # (equation, store branch, its rate expression, its across row)
    sources: list                # (equation, channel, derivative order, law's signal factor, scale expression)
    ports: list                  # (port 1, port 2, ratio expression) of the couplings
    states: list                 # per state: (row of its across over the solution, None) or (None, store)
    impulses: list               # (across source, index of its impulse in the solution)
    across_rows: dict            # across source -> its equation

    def dense(self, row: dict) -> np.ndarray:
        """A row {label: coefficient} over the unknowns."""
        r = np.zeros(self.width)
        for lab, v in row.items():
            r[self.col[lab]] += v
        return r


def jump_template(system: Any, nodes: list[str], node_index: dict[str, int]) -> JumpTemplate:
    """The ``JumpTemplate`` of a reduction.ModeSystem over the network's `nodes`."""
    from ..symbolic.stamps import across_of, coupled_ports, impulse_stamp, scaled
    laws = {b.name: impulse_stamp(b) for b in system.branches if b.kind is not None}
    br = [b for b in system.branches if b.kind is None or laws[b.name] is not None]
    N = len(nodes)
    col = {("e", n): i for n, i in node_index.items()} | {("P", b.name): N + i for i, b in enumerate(br)}
    tpl = JumpTemplate(N, N + len(br), col, np.zeros((0, N + len(br))), [], [],
                       coupled_ports(system.couplings, system.by_name), [], [], {})
    rows = [tpl.dense({("P", b.name): v for b in br for m, v in incidence(b.a, b.b).items() if m == n})
            for n in nodes]                       # impulse KCL
    for b in br:
        law = laws.get(b.name)
        if law is None:
            continue
        if law.form == "store":                   # flow P + rate (u+ - u-) = 0
            tpl.store_rows.append((len(rows), b.name, law.rate, tpl.dense(across_of(b))))
            rows.append(tpl.dense({("P", b.name): law.flow}))
        else:                                     # across u+ = signal s
            tpl.across_rows[b.name] = len(rows)
            tpl.sources.append((len(rows), b.signal.channel, b.signal.order, law.signal, b.signal.scale))
            rows.append(tpl.dense(scaled(across_of(b), law.across)))
    tpl.base = np.array(rows).reshape(len(rows), tpl.width)
    tpl.states = [(tpl.dense(across_of(b)), None) if stored(b) == "across" else (None, b.name)
                  for b in system.states]
    tpl.impulses = [(b.name, col[("P", b.name)]) for b in br if laws.get(b.name) and laws[b.name].form == "across"]
    return tpl


def jump_system(tpl: JumpTemplate, coef: Callable[[Any], float], exo: Any) -> JumpSystem:
    """The jump balance of a template with the values bound: `coef` gives an expression's value,
    `exo` is the inputs' exosystem (its ``row(channel, order)``)."""
    from ..symbolic.stamps import transformer_stamp
    A = tpl.base.copy()
    store_terms = []
    for i, name, rate_expr, across in tpl.store_rows:
        rate = coef(rate_expr)
        store_terms.append((i, name, rate))
        if rate != 0:                             # a zero rate adds nothing (``stamps.scaled``)
            A[i] += rate * across
    source_terms = [(i, exo.row(channel, order) * signal * coef(scale))
                    for i, channel, order, signal, scale in tpl.sources]
    ports = [tpl.dense(r) for p1, p2, ratio in tpl.ports
             for r in transformer_stamp(p1, p2, coef(ratio), flow_label="P")]
    if ports:
        A = np.vstack([A, np.array(ports)])
    if not A.shape[0]:                            # nothing to balance (as ``np.array([])``)
        return JumpSystem(0, np.zeros((tpl.nodes, 0)), store_terms, source_terms, tpl.states, tpl.impulses,
                          np.zeros(0), tpl.across_rows)
    return JumpSystem(A.shape[0], equilibrated_pinv(A), store_terms, source_terms, tpl.states, tpl.impulses, A,
                      tpl.across_rows)
